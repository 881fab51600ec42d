//! Clipping a shape by a closed boundary of segments and arcs: the pieces inside (or outside).
//! Elements are cut where the boundary crosses them, and each piece is kept or dropped by its
//! midpoint (even–odd rule), so clipping stays within lines and arcs.

use std::f64::consts::TAU;

use glam::DVec2;

use super::{Element, Geometry, Shape};
use crate::geom::{intersect, Tol};

/// Whether `p` is inside the closed boundary made of `edges` (even–odd rule on a ray).
fn inside(p: DVec2, edges: &[Element]) -> bool {
    let mut crossings = 0usize;
    // A ray in a direction unlikely to pass through vertices of drawn patterns.
    let dir = DVec2::new(0.8191520442889918, 0.5735764363510462);
    for e in edges {
        match e.geometry {
            Geometry::Segment { a, b } => {
                let v = b - a;
                let den = dir.perp_dot(v);
                if den.abs() < 1e-300 {
                    continue;
                }
                let t = (a - p).perp_dot(v) / den;
                let w = (a - p).perp_dot(dir) / den;
                if t > 0.0 && (0.0..1.0).contains(&w) {
                    crossings += 1;
                }
            }
            Geometry::Circle { center, radius } => {
                if (p - center).length() < radius {
                    crossings += 1;
                }
            }
            Geometry::Arc { center, radius, .. } => {
                let tol = Tol::floor(radius);
                for pt in intersect::line_circle(p, dir, center, radius, &tol) {
                    if (pt - p).dot(dir) > 0.0 && e.geometry.spans(pt, tol.eps) {
                        crossings += 1;
                    }
                }
            }
            Geometry::Point(_) => {}
        }
    }
    crossings % 2 == 1
}

/// Cut parameters along an element where the boundary crosses it.
fn cuts(g: &Geometry, boundary: &[Element], tol: &Tol) -> Vec<f64> {
    let mut ts = Vec::new();
    for b in boundary {
        match (g, &b.geometry) {
            (Geometry::Segment { a, b: q }, Geometry::Segment { a: c, b: d }) => {
                let (u, v) = (*q - *a, *d - *c);
                let den = u.perp_dot(v);
                if den.abs() <= 1e-12 * u.length() * v.length() {
                    continue;
                }
                let t = (*c - *a).perp_dot(v) / den;
                let w = (*c - *a).perp_dot(u) / den;
                if (0.0..=1.0).contains(&t) && (-1e-12..=1.0 + 1e-12).contains(&w) {
                    ts.push(t);
                }
            }
            (
                Geometry::Segment { a, b: q },
                Geometry::Circle { center, radius } | Geometry::Arc { center, radius, .. },
            ) => {
                let d = *q - *a;
                for pt in intersect::line_circle(*a, d, *center, *radius, tol) {
                    let t = (pt - *a).dot(d) / d.length_squared();
                    // Only crossings on the segment itself cut it.
                    if (0.0..=1.0).contains(&t) && b.geometry.spans(pt, tol.eps) {
                        ts.push(t);
                    }
                }
            }
            (Geometry::Circle { center, radius } | Geometry::Arc { center, radius, .. }, other) => {
                let pts = match other {
                    Geometry::Segment { a: c, b: d } => {
                        intersect::line_circle(*c, *d - *c, *center, *radius, tol)
                            .into_iter()
                            .filter(|pt| {
                                let t = (*pt - *c).dot(*d - *c) / (*d - *c).length_squared();
                                (-1e-12..=1.0 + 1e-12).contains(&t)
                            })
                            .collect::<Vec<_>>()
                    }
                    Geometry::Circle {
                        center: k,
                        radius: s,
                    }
                    | Geometry::Arc {
                        center: k,
                        radius: s,
                        ..
                    } => intersect::circle_circle(*center, *radius, *k, *s, tol)
                        .into_iter()
                        .filter(|pt| other.spans(*pt, tol.eps))
                        .collect(),
                    Geometry::Point(_) => Vec::new(),
                };
                for pt in pts {
                    ts.push((pt - *center).y.atan2((pt - *center).x).rem_euclid(TAU));
                }
            }
            _ => {}
        }
    }
    ts
}

/// The parts of `s` inside (or outside) the closed boundary made of `edges`.
pub fn clip(s: &Shape, edges: &[Element], keep_inside: bool) -> Shape {
    let mut b = crate::geom::tol::Bounds::default();
    for e in edges {
        let (lo, hi) = e.bounds();
        b.add(lo, hi);
    }
    let tol = s.bounds().union(b).tol();
    let edges = edges.to_vec();
    let mut out = Vec::new();
    for e in s.elements() {
        let keep = |p: DVec2| inside(p, &edges) == keep_inside;
        match e.geometry {
            Geometry::Point(p) => {
                if keep(p) {
                    out.push(e);
                }
            }
            Geometry::Segment { a: p, b: q } => {
                let mut ts = cuts(&e.geometry, &edges, &tol);
                ts.extend([0.0, 1.0]);
                ts.sort_by(f64::total_cmp);
                for w in ts.windows(2) {
                    if w[1] - w[0] <= 1e-12 {
                        continue;
                    }
                    let mid = p.lerp(q, 0.5 * (w[0] + w[1]));
                    if keep(mid) {
                        out.push(Element {
                            geometry: Geometry::Segment {
                                a: p.lerp(q, w[0]),
                                b: p.lerp(q, w[1]),
                            },
                            ..e.clone()
                        });
                    }
                }
            }
            Geometry::Circle { center, radius } | Geometry::Arc { center, radius, .. } => {
                let (s0, s1) = match e.geometry {
                    Geometry::Arc { start, end, .. } => (start, end),
                    _ => (0.0, TAU),
                };
                let mut ts: Vec<f64> = cuts(&e.geometry, &edges, &tol)
                    .into_iter()
                    .map(|t| crate::shape::element::angle_from(s0, t))
                    .filter(|t| *t < s1)
                    .collect();
                ts.extend([s0, s1]);
                ts.sort_by(f64::total_cmp);
                for w in ts.windows(2) {
                    if w[1] - w[0] <= 1e-12 {
                        continue;
                    }
                    let m = 0.5 * (w[0] + w[1]);
                    if keep(center + radius * DVec2::new(m.cos(), m.sin())) {
                        let geometry = if w[1] - w[0] >= TAU - 1e-12 {
                            Geometry::Circle { center, radius }
                        } else {
                            Element::arc(center, radius, w[0], w[1]).geometry
                        };
                        out.push(Element {
                            geometry,
                            ..e.clone()
                        });
                    }
                }
            }
        }
    }
    Shape::from_elements(out)
}
