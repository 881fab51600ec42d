//! Elements as users see them: the unit the shape algebra is read from and written to.
//!
//! A [`crate::shape::Shape`] stores its elements fused per carrier (maximal form); an
//! [`Element`] is one maximal piece of it — or, on the way in, any raw piece a construction or an
//! SVG file produced. Renderers, the SVG reader and listings speak only in elements.

use glam::DVec2;

/// A label: a short name such as `"x"`, `"+"`, `"o"` or `"A"`. Elements with the same label
/// (and carrier) fuse; elements with different labels never do.
pub type Label = std::sync::Arc<str>;

/// The default weight of an element. Sum takes the larger weight, product the smaller.
pub const DEFAULT_WEIGHT: f64 = 1.0;

#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    /// A point (U0).
    Point(DVec2),
    /// A straight segment from `a` to `b` (U1).
    Segment { a: DVec2, b: DVec2 },
    /// A circular arc, counter-clockwise from angle `start` to angle `end` (radians), with
    /// `start` in [0, 2π) and `start < end < start + 2π` (U1).
    Arc {
        center: DVec2,
        radius: f64,
        start: f64,
        end: f64,
    },
    /// A full circle (U1).
    Circle { center: DVec2, radius: f64 },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Element {
    pub geometry: Geometry,
    pub label: Option<Label>,
    pub weight: f64,
}

impl Element {
    pub fn new(geometry: Geometry) -> Element {
        Element {
            geometry,
            label: None,
            weight: DEFAULT_WEIGHT,
        }
    }

    pub fn labelled(geometry: Geometry, label: &str) -> Element {
        Element {
            geometry,
            label: Some(label.into()),
            weight: DEFAULT_WEIGHT,
        }
    }

    pub fn point(p: DVec2) -> Element {
        Element::new(Geometry::Point(p))
    }

    pub fn segment(a: DVec2, b: DVec2) -> Element {
        Element::new(Geometry::Segment { a, b })
    }

    pub fn circle(center: DVec2, radius: f64) -> Element {
        Element::new(Geometry::Circle { center, radius })
    }

    /// An arc; `start` is normalised into [0, 2π) and `end` follows it.
    pub fn arc(center: DVec2, radius: f64, start: f64, end: f64) -> Element {
        let tau = std::f64::consts::TAU;
        let mut s = start.rem_euclid(tau);
        // A tiny negative angle rounds to exactly 2π; keep the start in [0, 2π).
        if s >= tau {
            s -= tau;
        }
        let e = s + (end - start);
        Element::new(Geometry::Arc {
            center,
            radius,
            start: s,
            end: e,
        })
    }

    /// The axis-aligned bounding box `(min, max)` of the element.
    pub fn bounds(&self) -> (DVec2, DVec2) {
        match &self.geometry {
            Geometry::Point(p) => (*p, *p),
            Geometry::Segment { a, b } => (a.min(*b), a.max(*b)),
            Geometry::Circle { center, radius } => {
                let r = DVec2::splat(*radius);
                (*center - r, *center + r)
            }
            Geometry::Arc {
                center,
                radius,
                start,
                end,
            } => crate::geom::angle::arc_bounds(*center, *radius, *start, *end),
        }
    }
}

impl Geometry {
    /// Whether every coordinate of the element is a finite number.
    pub fn is_finite(&self) -> bool {
        match self {
            Geometry::Point(p) => p.is_finite(),
            Geometry::Segment { a, b } => a.is_finite() && b.is_finite(),
            Geometry::Arc {
                center,
                radius,
                start,
                end,
            } => center.is_finite() && radius.is_finite() && start.is_finite() && end.is_finite(),
            Geometry::Circle { center, radius } => center.is_finite() && radius.is_finite(),
        }
    }

    /// Whether a point on the element's carrier lies within the element — its span along a
    /// line, its sweep along a circle — allowing `eps` at the ends.
    pub fn spans(&self, p: DVec2, eps: f64) -> bool {
        match self {
            Geometry::Point(q) => (p - *q).length() <= eps,
            Geometry::Segment { a, b } => {
                let d = *b - *a;
                let t = (p - *a).dot(d) / d.length_squared();
                let slack = eps / d.length();
                (-slack..=1.0 + slack).contains(&t)
            }
            Geometry::Circle { .. } => true,
            Geometry::Arc {
                center,
                radius,
                start,
                end,
            } => {
                let slack = eps / radius;
                let t = angle_from(*start - slack, (p - *center).y.atan2((p - *center).x));
                t <= *end + slack
            }
        }
    }
}

/// The angle `t` turned by whole turns to the first value at or after `from`.
/// The four sides of the axis-aligned rectangle with corners `lo` and `hi`, counter-clockwise.
pub fn rectangle(lo: DVec2, hi: DVec2) -> Vec<Element> {
    let c = [lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y)];
    (0..4)
        .map(|i| Element::segment(c[i], c[(i + 1) % 4]))
        .collect()
}

pub fn angle_from(from: f64, t: f64) -> f64 {
    let tau = std::f64::consts::TAU;
    from + (t - from).rem_euclid(tau)
}
