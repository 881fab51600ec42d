//! The shape algebra: labelled points, lines and arcs kept in maximal form.
//!
//! A [`Shape`] is always maximal: everything drawn on one carrier line (or carrier circle) with
//! one label is a single [`IntervalSet`] along that carrier, so two overlapping segments are
//! one segment, two arcs that meet are one arc, and a circle drawn as arcs is one circle.
//! Sum, difference, product and the part relation are interval operations per carrier; carriers
//! are matched up with the tolerance policy of [`crate::geom::tol`].

pub mod arrangement;
pub mod clip;
pub mod element;
pub mod intervals;
mod listing;
mod reduce;
pub mod region;

use glam::DVec2;

pub use element::{Element, Geometry, Label, DEFAULT_WEIGHT};
pub use intervals::{IntervalSet, Op, Run};
pub use listing::{element_line, num as listing_num};

use crate::geom::tol::Bounds;
use crate::geom::{Similarity, Tol};

/// The algebra `U_ij` a shape belongs to: elements of dimension `i` in a space of dimension `j`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Algebra {
    /// Points in the plane.
    U02,
    /// Lines and arcs in the plane.
    U12,
}

impl Algebra {
    pub fn name(self) -> &'static str {
        match self {
            Algebra::U02 => "U02",
            Algebra::U12 => "U12",
        }
    }
}

/// A point element, possibly labelled. Labelled points are the labels of the thesis's figures
/// (`+`, `x`, small circles) and may accompany a shape of any algebra.
#[derive(Debug, Clone, PartialEq)]
pub struct PointEl {
    pub pos: DVec2,
    pub label: Option<Label>,
    pub weight: f64,
}

/// Everything drawn on one carrier line with one label. The line is `base + t·dir` with `dir` a
/// unit vector and `base` the foot of the perpendicular from the origin; runs are in `t`.
#[derive(Debug, Clone, PartialEq)]
pub struct LineCarrier {
    pub label: Option<Label>,
    pub dir: DVec2,
    pub base: DVec2,
    pub runs: IntervalSet,
}

impl LineCarrier {
    pub fn at(&self, t: f64) -> DVec2 {
        self.base + t * self.dir
    }

    /// Signed distance of the line from the origin along its left normal.
    pub fn offset(&self) -> f64 {
        DVec2::new(-self.dir.y, self.dir.x).dot(self.base)
    }
}

/// Everything drawn on one carrier circle with one label; runs are angles in [0, 2π], an arc
/// across angle 0 being stored as two runs that touch 0 and 2π.
#[derive(Debug, Clone, PartialEq)]
pub struct CircleCarrier {
    pub label: Option<Label>,
    pub center: DVec2,
    pub radius: f64,
    pub arcs: IntervalSet,
}

impl CircleCarrier {
    pub fn at(&self, angle: f64) -> DVec2 {
        self.center + self.radius * DVec2::new(angle.cos(), angle.sin())
    }
}

/// A shape in maximal form. Build it from elements; combine with [`Shape::sum`],
/// [`Shape::difference`], [`Shape::product`]; compare with [`Shape::is_part_of`] and
/// [`Shape::same_as`] (tolerant, so there is deliberately no `Eq`).
#[derive(Debug, Clone, Default)]
pub struct Shape {
    points: Vec<PointEl>,
    lines: Vec<LineCarrier>,
    circles: Vec<CircleCarrier>,
}

impl Shape {
    pub fn empty() -> Shape {
        Shape::default()
    }

    /// The maximal form of any collection of elements. Degenerate pieces (zero length, zero
    /// radius, non-finite coordinates) carry no content and are dropped; constructions report
    /// them as diagnostics before they get here.
    pub fn from_elements(elements: impl IntoIterator<Item = Element>) -> Shape {
        let elements: Vec<Element> = elements.into_iter().collect();
        let mut bounds = Bounds::default();
        for e in &elements {
            let (lo, hi) = e.bounds();
            if lo.is_finite() && hi.is_finite() {
                bounds.add(lo, hi);
            }
        }
        let tol = bounds.tol();
        let mut raw = reduce::Raw::new(bounds);
        for e in elements {
            raw.push_element(e, 0, &tol);
        }
        raw.reduce(Op::Union, &tol)
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty() && self.lines.is_empty() && self.circles.is_empty()
    }

    pub fn points(&self) -> &[PointEl] {
        &self.points
    }

    pub fn lines(&self) -> &[LineCarrier] {
        &self.lines
    }

    pub fn circles(&self) -> &[CircleCarrier] {
        &self.circles
    }

    /// The algebra of the shape, or `None` for a shape of labels only (or nothing), which
    /// combines with shapes of any algebra.
    pub fn algebra(&self) -> Option<Algebra> {
        if !self.lines.is_empty() || !self.circles.is_empty() {
            Some(Algebra::U12)
        } else if self.points.iter().any(|p| p.label.is_none()) {
            Some(Algebra::U02)
        } else {
            None
        }
    }

    /// The maximal elements, in canonical order: points, segments, then arcs and circles.
    pub fn elements(&self) -> Vec<Element> {
        let mut out = Vec::new();
        for p in &self.points {
            out.push(Element {
                geometry: Geometry::Point(p.pos),
                label: p.label.clone(),
                weight: p.weight,
            });
        }
        for l in &self.lines {
            for r in l.runs.runs() {
                out.push(Element {
                    geometry: Geometry::Segment {
                        a: l.at(r.lo),
                        b: l.at(r.hi),
                    },
                    label: l.label.clone(),
                    weight: r.w,
                });
            }
        }
        for c in &self.circles {
            for (start, end, w) in arcs_of(c) {
                let geometry = if end - start >= std::f64::consts::TAU {
                    Geometry::Circle {
                        center: c.center,
                        radius: c.radius,
                    }
                } else {
                    Geometry::Arc {
                        center: c.center,
                        radius: c.radius,
                        start,
                        end,
                    }
                };
                out.push(Element {
                    geometry,
                    label: c.label.clone(),
                    weight: w,
                });
            }
        }
        out
    }

    /// Number of maximal elements (points, segments, arcs and circles).
    pub fn element_count(&self) -> usize {
        self.points.len()
            + self
                .lines
                .iter()
                .map(|l| l.runs.runs().len())
                .sum::<usize>()
            + self.circles.iter().map(|c| arcs_of(c).len()).sum::<usize>()
    }

    pub fn bounds(&self) -> Bounds {
        let mut b = Bounds::default();
        for p in &self.points {
            b.add(p.pos, p.pos);
        }
        for l in &self.lines {
            for r in l.runs.runs() {
                let (p, q) = (l.at(r.lo), l.at(r.hi));
                b.add(p.min(q), p.max(q));
            }
        }
        // Arcs by their exact boxes, as `Element::bounds` has them: a shape and its elements
        // give the same tolerance.
        for c in &self.circles {
            for r in c.arcs.runs() {
                let (lo, hi) = crate::geom::angle::arc_bounds(c.center, c.radius, r.lo, r.hi);
                b.add(lo, hi);
            }
        }
        b
    }

    /// An outer box, cheaper than [`Shape::bounds`]: arcs count with their whole circles. The
    /// measure placements are sampled relative to (their sampling tolerance is a fraction of
    /// this box's diagonal), not a tolerance of the algebra.
    pub fn carrier_bounds(&self) -> Bounds {
        let mut b = Bounds::default();
        for p in &self.points {
            b.add(p.pos, p.pos);
        }
        for l in &self.lines {
            for r in l.runs.runs() {
                let (p, q) = (l.at(r.lo), l.at(r.hi));
                b.add(p.min(q), p.max(q));
            }
        }
        for c in &self.circles {
            let rr = DVec2::splat(c.radius);
            b.add(c.center - rr, c.center + rr);
        }
        b
    }

    /// The tolerance this shape is reduced with.
    pub fn tol(&self) -> Tol {
        self.bounds().tol()
    }

    fn combine(&self, other: &Shape, op: Op) -> Shape {
        let bounds = self.bounds().union(other.bounds());
        let tol = bounds.tol();
        let mut raw = reduce::Raw::new(bounds);
        raw.push_shape(self, 0);
        raw.push_shape(other, 1);
        raw.reduce(op, &tol)
    }

    /// `self + other`: everything in either (weights: the larger).
    pub fn sum(&self, other: &Shape) -> Shape {
        if other.is_empty() {
            return self.clone();
        }
        if self.is_empty() {
            return other.clone();
        }
        self.combine(other, Op::Union)
    }

    /// `self − other`: what of `self` is not in `other`.
    pub fn difference(&self, other: &Shape) -> Shape {
        if self.is_empty() || other.is_empty() {
            return self.clone();
        }
        self.combine(other, Op::Difference)
    }

    /// `self · other`: what the two have in common (weights: the smaller).
    pub fn product(&self, other: &Shape) -> Shape {
        if self.is_empty() || other.is_empty() {
            return Shape::empty();
        }
        self.combine(other, Op::Intersect)
    }

    /// The part relation `self ≤ other`.
    pub fn is_part_of(&self, other: &Shape) -> bool {
        self.is_empty() || self.difference(other).is_empty()
    }

    /// Equality up to the tolerance: each is a part of the other.
    pub fn same_as(&self, other: &Shape) -> bool {
        self.is_part_of(other) && other.is_part_of(self)
    }

    /// The image under a similarity transformation, in maximal form.
    pub fn transform(&self, t: &Similarity) -> Shape {
        Shape::from_elements(
            self.elements()
                .into_iter()
                .map(|e| transform_element(&e, t)),
        )
    }

    /// Every element given `label` (or none); elements that now share label and carrier fuse.
    pub fn with_label(&self, label: Option<Label>) -> Shape {
        Shape::from_elements(self.elements().into_iter().map(|mut e| {
            e.label = label.clone();
            e
        }))
    }

    /// Every element given weight `w`.
    pub fn with_weight(&self, w: f64) -> Shape {
        Shape::from_elements(self.elements().into_iter().map(|mut e| {
            e.weight = w;
            e
        }))
    }

    /// The canonical text listing of the maximal elements (used by snapshot tests and `:show`).
    pub fn listing(&self) -> String {
        listing::listing(self)
    }

    /// One-line summary, e.g. `U12: 7 circles, 12 segments, 3 labelled points`.
    pub fn summary(&self) -> String {
        listing::summary(self)
    }

    pub(crate) fn from_parts(
        points: Vec<PointEl>,
        lines: Vec<LineCarrier>,
        circles: Vec<CircleCarrier>,
    ) -> Shape {
        Shape {
            points,
            lines,
            circles,
        }
    }
}

/// The arcs of a carrier circle as `(start, end, weight)` with `start` in [0, 2π) and runs that
/// meet across angle 0 joined into one arc.
pub(crate) fn arcs_of(c: &CircleCarrier) -> Vec<(f64, f64, f64)> {
    let tau = std::f64::consts::TAU;
    let runs = c.arcs.runs();
    let mut out: Vec<(f64, f64, f64)> = runs.iter().map(|r| (r.lo, r.hi, r.w)).collect();
    if out.len() >= 2 {
        let first = out[0];
        let last = out[out.len() - 1];
        if first.0 <= 0.0 && last.1 >= tau && first.2 == last.2 {
            out.pop();
            out[0] = (last.0, first.1 + tau, first.2);
        }
    }
    if let [(s, e, w)] = out[..] {
        if s <= 0.0 && e >= tau {
            return vec![(0.0, tau, w)];
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

pub fn transform_element(e: &Element, t: &Similarity) -> Element {
    let geometry = match &e.geometry {
        Geometry::Point(p) => Geometry::Point(t.apply(*p)),
        Geometry::Segment { a, b } => Geometry::Segment {
            a: t.apply(*a),
            b: t.apply(*b),
        },
        Geometry::Circle { center, radius } => Geometry::Circle {
            center: t.apply(*center),
            radius: radius * t.scale_factor(),
        },
        Geometry::Arc {
            center,
            radius,
            start,
            end,
        } => {
            let sweep = end - start;
            let (c, r, s) = t.arc_image(*center, *radius, *start, *end);
            let s = s.rem_euclid(std::f64::consts::TAU);
            Geometry::Arc {
                center: c,
                radius: r,
                start: s,
                end: s + sweep,
            }
        }
    };
    Element {
        geometry,
        label: e.label.clone(),
        weight: e.weight,
    }
}
