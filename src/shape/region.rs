//! U22: plane shapes — regions bounded by lines and circular arcs, holes allowed.
//!
//! A region is kept as its *essential boundary*: the maximal U12 shape of exactly those lines
//! and arcs that have the region on one side and not on the other. The region is then the
//! even–odd fill of that boundary (crossing it always changes inside to outside), so the
//! boundary is a canonical, maximal form: two regions that touch along an edge fuse because the
//! shared edge has the region on both sides and drops out, as collinear lines fuse in U12.
//!
//! Every boolean operation works the same way: the operands' boundaries are summed (so shared
//! edges become one carrier, under the one tolerance policy) and cut where they cross; each
//! piece is kept when the result differs on its two sides, judged by sampling a point just off
//! its midpoint on either side. Arcs stay arcs throughout.
//!
//! Labels partition regions, as in U12; weights combine as in U12 (sum the larger, product the
//! smaller, difference keeps `a` where `b` is lighter). A [`Region`] holds one layer per
//! (label, weight), layers of one label never overlapping.
//!
//! Labelled points may accompany a region, as they accompany a shape of any algebra: they are
//! its *marks* (the registration points a plane rule is matched by) and take part in every
//! operation as points do in U02.

use std::f64::consts::TAU;

use glam::DVec2;

use super::element::angle_from;
use super::{arrangement, Element, Geometry, Label, Shape, DEFAULT_WEIGHT};
use crate::geom::tol::Bounds;
use crate::geom::Similarity;

/// The part of a plane shape with one label and one weight.
#[derive(Debug, Clone)]
pub struct Layer {
    pub label: Option<Label>,
    pub weight: f64,
    /// The essential boundary: unlabelled lines and arcs of weight 1, in maximal form.
    pub boundary: Shape,
}

/// A plane shape in maximal form. Layers are sorted by label, then weight; none is empty.
#[derive(Debug, Clone, Default)]
pub struct Region {
    layers: Vec<Layer>,
    /// Labelled points only (unlabelled points are U02, another algebra).
    marks: Shape,
}

/// Ray directions for the even–odd test, at angles no drawn pattern is likely to share; one
/// that passes too close to a vertex or touches a circle is skipped for the next.
const RAYS: [f64; 5] = [
    0.615_479_7,
    1.920_371_3,
    2.813_422_1,
    4.009_137_7,
    5.371_650_9,
];

/// Whether `p` is inside the even–odd fill of `edges` (lines and arcs; points are ignored).
fn inside_fill(p: DVec2, edges: &[Element], guard: f64) -> bool {
    let mut result = None;
    for &angle in &RAYS {
        let dir = DVec2::new(angle.cos(), angle.sin());
        if let Some(n) = crossings(p, dir, edges, guard) {
            result = Some(n % 2 == 1);
            break;
        }
    }
    // Every ray grazed something (only possible within `guard` of the boundary): any answer
    // is within the tolerance; take the first ray's.
    result.unwrap_or_else(|| {
        let dir = DVec2::new(RAYS[0].cos(), RAYS[0].sin());
        crossings(p, dir, edges, 0.0).unwrap_or(0) % 2 == 1
    })
}

/// Crossings of the ray `p + t·dir` (t > 0) with `edges`, or `None` when the ray passes within
/// `guard` of an end point or touches a circle, where counting would be ambiguous.
fn crossings(p: DVec2, dir: DVec2, edges: &[Element], guard: f64) -> Option<usize> {
    let near_ray = |q: DVec2| {
        let v = q - p;
        v.dot(dir) > -guard && dir.perp_dot(v).abs() <= guard
    };
    let mut n = 0;
    for e in edges {
        match e.geometry {
            Geometry::Point(_) => {}
            Geometry::Segment { a, b } => {
                if near_ray(a) || near_ray(b) {
                    return None;
                }
                let (sa, sb) = (dir.perp_dot(a - p), dir.perp_dot(b - p));
                if (sa > 0.0) != (sb > 0.0) {
                    // Where the segment meets the ray's line, along the ray.
                    let w = sa / (sa - sb);
                    let q = a + w * (b - a);
                    if (q - p).dot(dir) > 0.0 {
                        n += 1;
                    }
                }
            }
            Geometry::Circle { center, radius } | Geometry::Arc { center, radius, .. } => {
                let arc = match e.geometry {
                    Geometry::Arc { start, end, .. } => {
                        let at = |t: f64| center + radius * DVec2::new(t.cos(), t.sin());
                        if near_ray(at(start)) || near_ray(at(end)) {
                            return None;
                        }
                        Some((start, end))
                    }
                    _ => None,
                };
                let f = p - center;
                let off = dir.perp_dot(f).abs();
                if (off - radius).abs() <= guard {
                    return None;
                }
                if off > radius {
                    continue;
                }
                let along = -f.dot(dir);
                let half = (radius * radius - off * off).max(0.0).sqrt();
                for t in [along - half, along + half] {
                    if t <= 0.0 {
                        continue;
                    }
                    let q = f + t * dir;
                    let on = match arc {
                        Some((s, e)) => angle_from(s, q.y.atan2(q.x)) <= e,
                        None => true,
                    };
                    if on {
                        n += 1;
                    }
                }
            }
        }
    }
    Some(n)
}

/// A piece's midpoint, unit normal (to its left, walking it forwards) and length.
fn mid_normal(e: &Element) -> Option<(DVec2, DVec2, f64)> {
    match e.geometry {
        Geometry::Segment { a, b } => {
            let d = b - a;
            let len = d.length();
            (len > 0.0).then(|| (a.lerp(b, 0.5), d.perp() / len, len))
        }
        Geometry::Arc {
            center,
            radius,
            start,
            end,
        } => {
            let m = 0.5 * (start + end);
            let u = DVec2::new(m.cos(), m.sin());
            // Counter-clockwise: the centre is on the left.
            Some((center + radius * u, -u, radius * (end - start)))
        }
        Geometry::Circle { center, radius } => Some((
            center + DVec2::new(radius, 0.0),
            DVec2::new(-1.0, 0.0),
            radius * TAU,
        )),
        Geometry::Point(_) => None,
    }
}

/// Distance from `p` to an element.
fn distance(p: DVec2, e: &Element) -> f64 {
    match e.geometry {
        Geometry::Point(q) => (p - q).length(),
        Geometry::Segment { a, b } => {
            let d = b - a;
            let t = ((p - a).dot(d) / d.length_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
            (p - (a + t * d)).length()
        }
        Geometry::Circle { center, radius } => ((p - center).length() - radius).abs(),
        Geometry::Arc {
            center,
            radius,
            start,
            end,
        } => {
            let v = p - center;
            if angle_from(start, v.y.atan2(v.x)) <= end {
                (v.length() - radius).abs()
            } else {
                let at = |t: f64| center + radius * DVec2::new(t.cos(), t.sin());
                (p - at(start)).length().min((p - at(end)).length())
            }
        }
    }
}

/// The lines and arcs of a shape, unlabelled and of unit weight (a boundary's content).
fn plain_edges(s: &Shape) -> Vec<Element> {
    s.elements()
        .into_iter()
        .filter(|e| !matches!(e.geometry, Geometry::Point(_)))
        .map(|e| Element::new(e.geometry))
        .collect()
}

/// Sample points just left and right of each piece, at a distance small against the piece and
/// its neighbours but well above the tolerance's noise.
fn side_samples(pieces: &[Element], eps: f64) -> Vec<Option<(DVec2, DVec2)>> {
    pieces
        .iter()
        .enumerate()
        .map(|(i, e)| {
            let (m, n, len) = mid_normal(e)?;
            let nearest = pieces
                .iter()
                .enumerate()
                .filter(|(j, _)| *j != i)
                .map(|(_, o)| distance(m, o))
                .fold(f64::INFINITY, f64::min);
            let d = (0.5 * nearest).min(0.25 * len).min(100.0 * eps);
            Some((m + d * n, m - d * n))
        })
        .collect()
}

/// The shape without its loose ends: pieces with an end that meets no other piece are dropped
/// until none is left, so that every crossing of what remains changes inside to outside.
fn prune(s: &Shape) -> Shape {
    let tol = s.tol();
    let mut pieces = arrangement::pieces(s);
    let ends = |e: &Element| match e.geometry {
        Geometry::Segment { a, b } => Some((a, b)),
        Geometry::Arc {
            center,
            radius,
            start,
            end,
        } => Some((
            center + radius * DVec2::new(start.cos(), start.sin()),
            center + radius * DVec2::new(end.cos(), end.sin()),
        )),
        _ => None,
    };
    loop {
        let all: Vec<DVec2> = pieces
            .iter()
            .filter_map(ends)
            .flat_map(|(a, b)| [a, b])
            .collect();
        let degree = |p: DVec2| all.iter().filter(|q| tol.same_point(p, **q)).count();
        let before = pieces.len();
        pieces.retain(|e| match ends(e) {
            Some((a, b)) => tol.same_point(a, b) || (degree(a) > 1 && degree(b) > 1),
            None => true,
        });
        if pieces.len() == before {
            break;
        }
    }
    Shape::from_elements(pieces)
}

/// The essential boundary of the set that `keep` makes of the even–odd fills of `operands`.
fn boolean(operands: &[&Shape], keep: impl Fn(&[bool]) -> bool) -> Shape {
    let mut fused = Shape::empty();
    let mut bounds = Bounds::default();
    for s in operands {
        fused = fused.sum(&Shape::from_elements(plain_edges(s)));
        bounds = bounds.union(s.bounds());
    }
    if fused.is_empty() {
        return Shape::empty();
    }
    let eps = bounds.tol().eps;
    let guard = 1e-3 * eps;
    let edges: Vec<Vec<Element>> = operands.iter().map(|s| plain_edges(s)).collect();
    let pieces = arrangement::pieces(&fused);
    let samples = side_samples(&pieces, eps);
    let fill_at = |p: DVec2| {
        let ins: Vec<bool> = edges.iter().map(|e| inside_fill(p, e, guard)).collect();
        keep(&ins)
    };
    let kept = pieces.into_iter().zip(samples).filter_map(|(e, s)| {
        let (l, r) = s?;
        (fill_at(l) != fill_at(r)).then_some(e)
    });
    Shape::from_elements(kept)
}

fn union2(a: &Shape, b: &Shape) -> Shape {
    boolean(&[a, b], |v| v[0] || v[1])
}

fn intersect2(a: &Shape, b: &Shape) -> Shape {
    boolean(&[a, b], |v| v[0] && v[1])
}

fn minus2(a: &Shape, b: &Shape) -> Shape {
    boolean(&[a, b], |v| v[0] && !v[1])
}

fn union_all(shapes: &[&Shape]) -> Shape {
    boolean(shapes, |v| v.iter().any(|x| *x))
}

/// `½∮(x dy − y dx)` along an element walked forwards (counter-clockwise for arcs).
fn area_term(e: &Element) -> f64 {
    match e.geometry {
        Geometry::Segment { a, b } => 0.5 * a.perp_dot(b),
        Geometry::Circle { center, radius } => {
            let _ = center;
            std::f64::consts::PI * radius * radius
        }
        Geometry::Arc {
            center: c,
            radius: r,
            start: s,
            end: e,
        } => 0.5 * (r * r * (e - s) + r * (c.x * (e.sin() - s.sin()) - c.y * (e.cos() - s.cos()))),
        Geometry::Point(_) => 0.0,
    }
}

/// The area enclosed by an essential boundary: each piece counts with the sign that puts the
/// region on its left.
fn fill_area(boundary: &Shape) -> f64 {
    let edges = plain_edges(boundary);
    let eps = boundary.tol().eps;
    // Cut where lines cross (regions touching at a point make an X), so that no sample is taken
    // at a crossing.
    let pieces = arrangement::pieces(boundary);
    side_samples(&pieces, eps)
        .into_iter()
        .zip(&pieces)
        .map(|(s, e)| match s {
            Some((l, _)) if inside_fill(l, &edges, 1e-3 * eps) => area_term(e),
            Some(_) => -area_term(e),
            None => 0.0,
        })
        .sum()
}

/// One piece of a region's loop: a segment walked from `a` to `b`, or an arc walked
/// counter-clockwise (`reversed`: clockwise, from its end to its start).
#[derive(Debug, Clone)]
pub struct LoopPiece {
    pub element: Element,
    pub reversed: bool,
}

impl LoopPiece {
    /// Where the piece starts and ends, walked its way.
    pub fn ends(&self) -> Option<(DVec2, DVec2)> {
        let (a, b) = match self.element.geometry {
            Geometry::Segment { a, b } => (a, b),
            Geometry::Arc {
                center,
                radius,
                start,
                end,
            } => (
                center + radius * DVec2::new(start.cos(), start.sin()),
                center + radius * DVec2::new(end.cos(), end.sin()),
            ),
            _ => return None,
        };
        Some(if self.reversed { (b, a) } else { (a, b) })
    }

    /// The unit tangents where the piece starts and where it ends, walked its way.
    fn tangents(&self) -> (DVec2, DVec2) {
        let (s, e) = match self.element.geometry {
            Geometry::Segment { a, b } => {
                let d = (b - a).normalize_or_zero();
                (d, d)
            }
            Geometry::Arc { start, end, .. } => {
                let t = |x: f64| DVec2::new(-x.sin(), x.cos());
                (t(start), t(end))
            }
            _ => (DVec2::ZERO, DVec2::ZERO),
        };
        if self.reversed {
            (-e, -s)
        } else {
            (s, e)
        }
    }
}

/// The essential boundary of one layer cut into simple closed loops with the fill on their left.
/// Where loops meet at a point (regions touching at a corner), each leaves by the sharpest
/// left turn, so it hugs its own region and the loops do not cross.
fn layer_loops(boundary: &Shape) -> Vec<Vec<LoopPiece>> {
    let tol = boundary.tol();
    let eps = tol.eps;
    let edges = plain_edges(boundary);
    let pieces = arrangement::pieces(boundary);
    let samples = side_samples(&pieces, eps);
    let oriented: Vec<LoopPiece> = pieces
        .into_iter()
        .zip(samples)
        .filter_map(|(element, s)| {
            let (l, _) = s?;
            Some(LoopPiece {
                element,
                reversed: !inside_fill(l, &edges, 1e-3 * eps),
            })
        })
        .collect();
    // Nodes: piece ends within the tolerance are one node.
    let mut nodes: Vec<DVec2> = Vec::new();
    let mut node_of = |p: DVec2| match nodes.iter().position(|q| tol.same_point(p, *q)) {
        Some(i) => i,
        None => {
            nodes.push(p);
            nodes.len() - 1
        }
    };
    let ends: Vec<(usize, usize)> = oriented
        .iter()
        .map(|p| {
            let (a, b) = p.ends().unwrap_or_default();
            (node_of(a), node_of(b))
        })
        .collect();
    // A piece shorter than the tolerance (where edges cross within it) joins a node to
    // itself: it bounds nothing.
    let mut used: Vec<bool> = ends.iter().map(|(a, b)| a == b).collect();
    let mut out = Vec::new();
    for first in 0..oriented.len() {
        if used[first] {
            continue;
        }
        let mut lp = Vec::new();
        let mut at = first;
        loop {
            used[at] = true;
            lp.push(oriented[at].clone());
            let (start, end) = (ends[first].0, ends[at].1);
            if end == start {
                break;
            }
            let arriving = oriented[at].tangents().1;
            let turn = |j: usize| {
                let leaving = oriented[j].tangents().0;
                arriving.perp_dot(leaving).atan2(arriving.dot(leaving))
            };
            let next = (0..oriented.len())
                .filter(|&j| !used[j] && ends[j].0 == end)
                .max_by(|&x, &y| turn(x).total_cmp(&turn(y)).then(y.cmp(&x)));
            match next {
                Some(j) => at = j,
                // An essential boundary always closes; an open end is noise: drop it.
                None => {
                    lp.clear();
                    break;
                }
            }
        }
        if !lp.is_empty() {
            out.push(lp);
        }
    }
    out
}

impl Region {
    /// Every layer's boundary as simple closed loops with the region on their left: outer
    /// loops counter-clockwise, holes clockwise. Regions that touch at a point keep a loop
    /// each (sixteen stars touching at their points are sixteen loops, not the crosses between
    /// them).
    pub fn loops(&self) -> Vec<Vec<LoopPiece>> {
        self.layers
            .iter()
            .flat_map(|l| layer_loops(&l.boundary))
            .collect()
    }

    /// A point well inside the region, to write its label at: of a grid over its bounds, the
    /// inside point farthest from the boundary.
    pub fn label_point(&self) -> Option<DVec2> {
        let b = self.bounds();
        if self.is_empty() || !(b.lo.is_finite() && b.hi.is_finite()) {
            return None;
        }
        let edges: Vec<Element> = self
            .layers
            .iter()
            .flat_map(|l| plain_edges(&l.boundary))
            .collect();
        const N: usize = 24;
        let size = b.hi - b.lo;
        let mut best: Option<(f64, DVec2)> = None;
        for i in 0..N {
            for j in 0..N {
                let p = b.lo
                    + DVec2::new(
                        size.x * (i as f64 + 0.5) / N as f64,
                        size.y * (j as f64 + 0.5) / N as f64,
                    );
                if !self.contains(p) {
                    continue;
                }
                let d = edges
                    .iter()
                    .map(|e| distance(p, e))
                    .fold(f64::INFINITY, f64::min);
                if best.is_none_or(|(bd, _)| d > bd) {
                    best = Some((d, p));
                }
            }
        }
        best.map(|(_, p)| p)
    }

    /// The connected parts: each outer loop with the holes inside it, as a region of its own,
    /// largest first.
    pub fn parts(&self) -> Vec<Region> {
        let mut out = Vec::new();
        for l in &self.layers {
            let loops = layer_loops(&l.boundary);
            let shape_of =
                |lp: &[LoopPiece]| Shape::from_elements(lp.iter().map(|p| p.element.clone()));
            let signed = |lp: &[LoopPiece]| {
                lp.iter()
                    .map(|p| {
                        let a = area_term(&p.element);
                        if p.reversed {
                            -a
                        } else {
                            a
                        }
                    })
                    .sum::<f64>()
            };
            let (outers, holes): (Vec<_>, Vec<_>) = loops.iter().partition(|lp| signed(lp) > 0.0);
            let outer_edges: Vec<Vec<Element>> =
                outers.iter().map(|lp| plain_edges(&shape_of(lp))).collect();
            let mut boundaries: Vec<Shape> = outers.iter().map(|lp| shape_of(lp)).collect();
            let eps = l.boundary.tol().eps;
            for h in holes {
                // A hole belongs to the smallest outer loop holding a point just inside it.
                let probe = h.first().and_then(|p| {
                    let (m, n, _) = mid_normal(&p.element)?;
                    let n = if p.reversed { -n } else { n };
                    Some(m - 10.0 * eps * n)
                });
                let Some(probe) = probe else { continue };
                let owner = (0..outers.len())
                    .filter(|&k| inside_fill(probe, &outer_edges[k], 1e-3 * eps))
                    .min_by(|&x, &y| signed(outers[x]).total_cmp(&signed(outers[y])));
                if let Some(k) = owner {
                    boundaries[k] = boundaries[k].sum(&shape_of(h));
                }
            }
            out.extend(
                boundaries
                    .into_iter()
                    .map(|b| Region::from_boundary(b, l.label.clone(), l.weight)),
            );
        }
        out.sort_by(|a, b| b.area().total_cmp(&a.area()));
        out
    }

    pub fn empty() -> Region {
        Region::default()
    }

    /// The region a closed U12 shape bounds: every bounded face of its arrangement, filled
    /// (lines that bound no face — a loose end, a line across nothing — add nothing).
    pub fn fill(s: &Shape) -> Region {
        let faces: Vec<Shape> = arrangement::faces(s)
            .iter()
            .map(|f| prune(&f.boundary))
            .collect();
        let boundaries: Vec<&Shape> = faces.iter().collect();
        Region::from_boundary(union_all(&boundaries), None, DEFAULT_WEIGHT)
    }

    /// The even–odd fill of `boundary` (nested loops make holes), with one label and weight.
    pub fn even_odd(boundary: &Shape, label: Option<Label>, weight: f64) -> Region {
        Region::from_boundary(boolean(&[&prune(boundary)], |v| v[0]), label, weight)
    }

    fn from_boundary(boundary: Shape, label: Option<Label>, weight: f64) -> Region {
        let layers = if boundary.is_empty() {
            Vec::new()
        } else {
            vec![Layer {
                label,
                weight,
                boundary,
            }]
        };
        Region {
            layers,
            marks: Shape::empty(),
        }
    }

    fn from_layers(mut layers: Vec<Layer>) -> Region {
        layers.retain(|l| !l.boundary.is_empty());
        layers.sort_by(|a, b| a.label.cmp(&b.label).then(a.weight.total_cmp(&b.weight)));
        Region {
            layers,
            marks: Shape::empty(),
        }
    }

    /// The region with the labelled points of `s` added to its marks; `None` when `s` has
    /// anything but labelled points (lines, arcs or plain points are another algebra).
    pub fn with_marks(&self, s: &Shape) -> Option<Region> {
        if s.algebra().is_some() {
            return None;
        }
        Some(Region {
            layers: self.layers.clone(),
            marks: self.marks.sum(s),
        })
    }

    /// The labelled points that accompany the region.
    pub fn marks(&self) -> &Shape {
        &self.marks
    }

    /// The region without its marks.
    pub fn unmarked(&self) -> Region {
        Region {
            layers: self.layers.clone(),
            marks: Shape::empty(),
        }
    }

    pub fn is_empty(&self) -> bool {
        self.layers.is_empty() && self.marks.is_empty()
    }

    pub fn layers(&self) -> &[Layer] {
        &self.layers
    }

    /// The labels present, sorted, each once.
    fn labels(&self, other: &Region) -> Vec<Option<Label>> {
        let mut ls: Vec<Option<Label>> = self
            .layers
            .iter()
            .chain(&other.layers)
            .map(|l| l.label.clone())
            .collect();
        ls.sort();
        ls.dedup();
        ls
    }

    /// Layers of one label, as (weight, boundary).
    fn of_label<'a>(&'a self, label: &Option<Label>) -> Vec<(f64, &'a Shape)> {
        self.layers
            .iter()
            .filter(|l| &l.label == label)
            .map(|l| (l.weight, &l.boundary))
            .collect()
    }

    /// Per label, combine the layers of `self` and `other` with `op`.
    fn combine(
        &self,
        other: &Region,
        marks: Shape,
        op: impl Fn(&[(f64, &Shape)], &[(f64, &Shape)]) -> Vec<(f64, Shape)>,
    ) -> Region {
        let mut layers = Vec::new();
        for label in self.labels(other) {
            let (a, b) = (self.of_label(&label), other.of_label(&label));
            for (weight, boundary) in op(&a, &b) {
                layers.push(Layer {
                    label: label.clone(),
                    weight,
                    boundary,
                });
            }
        }
        Region {
            marks,
            ..Region::from_layers(layers)
        }
    }

    /// `self + other`: the union (weights: the larger).
    pub fn sum(&self, other: &Region) -> Region {
        self.combine(other, self.marks.sum(&other.marks), |a, b| {
            let mut heavier = Shape::empty();
            let mut out = Vec::new();
            for w in weights_of(a, b).into_iter().rev() {
                let here = union2(&at_weight(a, w), &at_weight(b, w));
                out.push((w, minus2(&here, &heavier)));
                heavier = union2(&heavier, &here);
            }
            out
        })
    }

    /// `self · other`: the intersection (weights: the smaller).
    pub fn product(&self, other: &Region) -> Region {
        self.combine(other, self.marks.product(&other.marks), |a, b| {
            weights_of(a, b)
                .into_iter()
                .map(|w| {
                    let (aw, bw) = (at_weight(a, w), at_weight(b, w));
                    let (ag, bg) = (at_least(a, w), at_least(b, w));
                    let x = intersect2(&aw, &bg);
                    let y = intersect2(&bw, &ag);
                    (w, union2(&x, &y))
                })
                .collect()
        })
    }

    /// `self − other`: what of `self` is not under an equal or heavier part of `other`.
    pub fn difference(&self, other: &Region) -> Region {
        self.combine(other, self.marks.difference(&other.marks), |a, b| {
            a.iter()
                .map(|&(w, s)| (w, minus2(s, &at_least(b, w))))
                .collect()
        })
    }

    /// The part relation `self ≤ other`.
    pub fn is_part_of(&self, other: &Region) -> bool {
        self.difference(other).is_empty()
    }

    /// Equality up to the tolerance.
    pub fn same_as(&self, other: &Region) -> bool {
        self.is_part_of(other) && other.is_part_of(self)
    }

    /// Whether `p` lies inside some layer (on the boundary counts as either).
    pub fn contains(&self, p: DVec2) -> bool {
        self.layers.iter().any(|l| {
            let eps = l.boundary.tol().eps;
            inside_fill(p, &plain_edges(&l.boundary), 1e-3 * eps)
        })
    }

    /// The total area (mm²), by Green's theorem on the boundary.
    pub fn area(&self) -> f64 {
        self.layers.iter().map(|l| fill_area(&l.boundary)).sum()
    }

    /// U22 → U12: the boundary, each layer's lines and arcs with its label and weight.
    pub fn boundary(&self) -> Shape {
        Shape::from_elements(
            self.layers
                .iter()
                .flat_map(|l| {
                    plain_edges(&l.boundary).into_iter().map(|e| Element {
                        label: l.label.clone(),
                        weight: l.weight,
                        ..e
                    })
                })
                .chain(self.marks.elements()),
        )
    }

    pub fn bounds(&self) -> Bounds {
        self.layers
            .iter()
            .fold(self.marks.bounds(), |b, l| b.union(l.boundary.bounds()))
    }

    /// The image under a similarity (regions map to regions).
    pub fn transform(&self, t: &Similarity) -> Region {
        Region {
            marks: self.marks.transform(t),
            ..Region::from_layers(
                self.layers
                    .iter()
                    .map(|l| Layer {
                        boundary: l.boundary.transform(t),
                        ..l.clone()
                    })
                    .collect(),
            )
        }
    }

    /// Every layer given `label`; layers that now share a label fuse.
    pub fn with_label(&self, label: Option<Label>) -> Region {
        let unlabelled = Region {
            layers: Vec::new(),
            marks: self.marks.clone(),
        };
        self.layers.iter().fold(unlabelled, |acc, l| {
            acc.sum(&Region::from_boundary(
                l.boundary.clone(),
                label.clone(),
                l.weight,
            ))
        })
    }

    /// Every layer given weight `w`.
    pub fn with_weight(&self, w: f64) -> Region {
        let mut by_label: Vec<Layer> = Vec::new();
        for l in &self.layers {
            match by_label.iter_mut().find(|x| x.label == l.label) {
                Some(x) => x.boundary = union2(&x.boundary, &l.boundary),
                None => by_label.push(Layer {
                    weight: w,
                    ..l.clone()
                }),
            }
        }
        Region {
            marks: self.marks.clone(),
            ..Region::from_layers(by_label)
        }
    }

    /// One-line summary, e.g. `U22: 2 regions, 12 boundary elements, area 41.5 mm²`.
    pub fn summary(&self) -> String {
        let elements: usize = self.layers.iter().map(|l| l.boundary.element_count()).sum();
        let labels = self.layers.iter().filter(|l| l.label.is_some()).count();
        let mut s = format!(
            "U22: {} boundary element{}, area {} mm²",
            elements,
            if elements == 1 { "" } else { "s" },
            super::listing_num(self.area())
        );
        if labels > 0 {
            s.push_str(&format!(
                ", {labels} labelled layer{}",
                if labels == 1 { "" } else { "s" }
            ));
        }
        let marks = self.marks.points().len();
        if marks > 0 {
            s.push_str(&format!(
                ", {marks} labelled point{}",
                if marks == 1 { "" } else { "s" }
            ));
        }
        s
    }

    /// The canonical listing: per layer its label, weight and boundary listing.
    pub fn listing(&self) -> String {
        let mut out = String::new();
        for l in &self.layers {
            out.push_str(&format!(
                "region label={} weight={} area={}\n",
                l.label.as_deref().unwrap_or("-"),
                super::listing_num(l.weight),
                super::listing_num(fill_area(&l.boundary))
            ));
            for line in l.boundary.listing().lines() {
                out.push_str("  ");
                out.push_str(line);
                out.push('\n');
            }
        }
        if !self.marks.is_empty() {
            out.push_str("marks\n");
            for line in self.marks.listing().lines() {
                out.push_str("  ");
                out.push_str(line);
                out.push('\n');
            }
        }
        out
    }
}

/// The distinct weights of two layer lists, ascending.
fn weights_of(a: &[(f64, &Shape)], b: &[(f64, &Shape)]) -> Vec<f64> {
    let mut w: Vec<f64> = a.iter().chain(b).map(|l| l.0).collect();
    w.sort_by(f64::total_cmp);
    w.dedup();
    w
}

fn at_weight(a: &[(f64, &Shape)], w: f64) -> Shape {
    let v: Vec<&Shape> = a.iter().filter(|l| l.0 == w).map(|l| l.1).collect();
    union_all(&v)
}

fn at_least(a: &[(f64, &Shape)], w: f64) -> Shape {
    let v: Vec<&Shape> = a.iter().filter(|l| l.0 >= w).map(|l| l.1).collect();
    union_all(&v)
}
