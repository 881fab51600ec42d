//! The faces of a shape's arrangement: the regions its lines and arcs divide the plane into.
//!
//! A definition rule picks planar parts of a layout to carve (thesis §4.2); those parts are the
//! bounded faces of the arrangement of its maximal elements. Elements are split where they
//! cross, the pieces become half-edges around their end points sorted by tangent direction (and
//! curvature for arcs leaving in the same direction), and each face is traced by turning as far
//! right as possible at every vertex. Bounded faces come out counter-clockwise.

use std::f64::consts::{PI, TAU};

use glam::DVec2;

use super::{Element, Geometry, Shape};
use crate::geom::{intersect, Tol};

/// One piece of the arrangement between two vertices.
#[derive(Debug, Clone, Copy)]
enum Edge {
    Line {
        a: DVec2,
        b: DVec2,
    },
    /// Counter-clockwise from `start` to `end` (radians).
    Arc {
        c: DVec2,
        r: f64,
        start: f64,
        end: f64,
    },
}

impl Edge {
    fn ends(&self) -> (DVec2, DVec2) {
        match *self {
            Edge::Line { a, b } => (a, b),
            Edge::Arc { c, r, start, end } => (
                c + r * DVec2::new(start.cos(), start.sin()),
                c + r * DVec2::new(end.cos(), end.sin()),
            ),
        }
    }

    /// Direction leaving the start (or the end, walking backwards), and the signed curvature
    /// seen walking that way (positive turning left).
    fn leaving(&self, backwards: bool) -> (DVec2, f64) {
        match *self {
            Edge::Line { a, b } => {
                let d = (b - a).normalize();
                (if backwards { -d } else { d }, 0.0)
            }
            Edge::Arc { r, start, end, .. } => {
                let t = if backwards { end } else { start };
                let tangent = DVec2::new(-t.sin(), t.cos());
                if backwards {
                    (-tangent, -1.0 / r)
                } else {
                    (tangent, 1.0 / r)
                }
            }
        }
    }

    fn element(&self) -> Element {
        match *self {
            Edge::Line { a, b } => Element::segment(a, b),
            Edge::Arc { c, r, start, end } => Element::arc(c, r, start, end),
        }
    }

    /// ∮ x dy contribution walking the edge forwards (or backwards): sums to the enclosed area.
    fn area_term(&self, backwards: bool) -> f64 {
        let v = match *self {
            Edge::Line { a, b } => 0.5 * (a.x * b.y - b.x * a.y),
            Edge::Arc { c, r, start, end } => {
                // ½∮(x dy − y dx) over the arc.
                let (s, e) = (start, end);
                0.5 * (r * r * (e - s)
                    + r * (c.x * (e.sin() - s.sin()) - c.y * (e.cos() - s.cos())))
            }
        };
        if backwards {
            -v
        } else {
            v
        }
    }
}

fn pieces_of(s: &Shape, tol: &Tol) -> Vec<Edge> {
    let els: Vec<Element> = s
        .elements()
        .into_iter()
        .filter(|e| !matches!(e.geometry, Geometry::Point(_)))
        .collect();
    // Cut parameters per element: where the others cross it.
    let mut cuts: Vec<Vec<DVec2>> = vec![Vec::new(); els.len()];
    for i in 0..els.len() {
        for j in i + 1..els.len() {
            for p in crossings(&els[i].geometry, &els[j].geometry, tol) {
                cuts[i].push(p);
                cuts[j].push(p);
            }
        }
    }
    let mut out = Vec::new();
    for (e, pts) in els.iter().zip(cuts) {
        match e.geometry {
            Geometry::Segment { a, b } => {
                let d = b - a;
                let mut ts: Vec<f64> = pts
                    .iter()
                    .map(|p| (*p - a).dot(d) / d.length_squared())
                    .collect();
                ts.extend([0.0, 1.0]);
                ts.sort_by(f64::total_cmp);
                ts.dedup_by(|x, y| (*x - *y).abs() * d.length() <= tol.eps);
                for w in ts.windows(2) {
                    out.push(Edge::Line {
                        a: a + w[0] * d,
                        b: a + w[1] * d,
                    });
                }
            }
            Geometry::Circle { center, radius } | Geometry::Arc { center, radius, .. } => {
                let (s0, s1, full) = match e.geometry {
                    Geometry::Arc { start, end, .. } => (start, end, false),
                    _ => (0.0, TAU, true),
                };
                let mut ts: Vec<f64> = pts
                    .iter()
                    .map(|p| {
                        super::element::angle_from(
                            s0 - 1e-12,
                            (p.y - center.y).atan2(p.x - center.x),
                        )
                    })
                    .filter(|t| *t <= s1 + 1e-12)
                    .collect();
                if full {
                    // A circle needs at least two vertices to be made of edges.
                    if ts.is_empty() {
                        ts.push(0.0);
                    }
                    ts.sort_by(f64::total_cmp);
                    let first = ts[0];
                    ts.push(first + TAU);
                    if ts.len() == 2 {
                        ts.insert(1, first + PI);
                    }
                } else {
                    ts.extend([s0, s1]);
                    ts.sort_by(f64::total_cmp);
                }
                ts.dedup_by(|x, y| (*x - *y).abs() * radius <= tol.eps);
                for w in ts.windows(2) {
                    out.push(Edge::Arc {
                        c: center,
                        r: radius,
                        start: w[0],
                        end: w[1],
                    });
                }
            }
            Geometry::Point(_) => {}
        }
    }
    out
}

fn crossings(x: &Geometry, y: &Geometry, tol: &Tol) -> Vec<DVec2> {
    let carrier = |g: &Geometry| match *g {
        Geometry::Segment { a, b } => Some((Some((a, b - a)), None)),
        Geometry::Circle { center, radius } | Geometry::Arc { center, radius, .. } => {
            Some((None, Some((center, radius))))
        }
        Geometry::Point(_) => None,
    };
    let (Some(cx), Some(cy)) = (carrier(x), carrier(y)) else {
        return Vec::new();
    };
    let pts = match (cx, cy) {
        ((Some((p, d)), _), (Some((q, e)), _)) => {
            intersect::line_line(p, d, q, e, tol).into_iter().collect()
        }
        ((Some((p, d)), _), (_, Some((c, r)))) | ((_, Some((c, r))), (Some((p, d)), _)) => {
            intersect::line_circle(p, d, c, r, tol)
        }
        ((_, Some((c, r))), (_, Some((k, s)))) => intersect::circle_circle(c, r, k, s, tol),
        _ => Vec::new(),
    };
    pts.into_iter()
        .filter(|p| x.spans(*p, tol.eps) && y.spans(*p, tol.eps))
        .collect()
}

/// A bounded face: its boundary (as a shape) and its area.
#[derive(Debug, Clone)]
pub struct Face {
    pub boundary: Shape,
    pub area: f64,
    /// Number of boundary pieces between corners where the direction changes.
    pub sides: usize,
    pub centroid: DVec2,
}

/// The bounded faces of the arrangement, largest first (ties by centroid, x then y).
pub fn faces(s: &Shape) -> Vec<Face> {
    let tol = s.tol();
    let edges = pieces_of(s, &tol);
    // Vertices.
    let mut verts: Vec<DVec2> = Vec::new();
    let mut vid = |p: DVec2| -> usize {
        if let Some(i) = verts.iter().position(|q| tol.same_point(p, *q)) {
            i
        } else {
            verts.push(p);
            verts.len() - 1
        }
    };
    // Half-edge h = 2·e (forwards) or 2·e + 1 (backwards).
    let mut from = Vec::with_capacity(edges.len() * 2);
    let mut to = Vec::with_capacity(edges.len() * 2);
    for e in &edges {
        let (a, b) = e.ends();
        let (i, j) = (vid(a), vid(b));
        from.push(i);
        to.push(j);
        from.push(j);
        to.push(i);
    }
    let n_half = from.len();
    let mut out_of: Vec<Vec<usize>> = vec![Vec::new(); verts.len()];
    for h in 0..n_half {
        // Drop pieces that start and end at one vertex but are not loops (slivers).
        out_of[from[h]].push(h);
    }
    // Angle of leaving (a direction just short of +π counts as −π), then curvature.
    let key = |h: usize| {
        let (d, k) = edges[h / 2].leaving(h % 2 == 1);
        let a = d.y.atan2(d.x);
        (if a > PI - 1e-9 { a - TAU } else { a }, k)
    };
    for v in out_of.iter_mut() {
        v.sort_by(|&x, &y| key(x).0.total_cmp(&key(y).0).then(x.cmp(&y)));
        // Edges leaving in one direction (tangent arcs, an arc along a line) are ordered by how
        // they curve: rightmost first. Runs are found against their first member, so the order
        // stays a strict one.
        let mut i = 0;
        while i < v.len() {
            let a0 = key(v[i]).0;
            let mut j = i + 1;
            while j < v.len() && key(v[j]).0 - a0 <= 1e-9 {
                j += 1;
            }
            v[i..j].sort_by(|&x, &y| key(x).1.total_cmp(&key(y).1).then(x.cmp(&y)));
            i = j;
        }
    }
    // next(h): at the end vertex of h, the outgoing half-edge just clockwise of h's twin.
    let next = |h: usize| -> usize {
        let twin = h ^ 1;
        let around = &out_of[to[h]];
        let pos = around.iter().position(|&x| x == twin).unwrap_or(0);
        around[(pos + around.len() - 1) % around.len()]
    };
    let mut seen = vec![false; n_half];
    let mut found = Vec::new();
    for start in 0..n_half {
        if seen[start] {
            continue;
        }
        let mut cycle = Vec::new();
        let mut h = start;
        while !seen[h] {
            seen[h] = true;
            cycle.push(h);
            h = next(h);
            if cycle.len() > n_half {
                break;
            }
        }
        if h != start {
            continue;
        }
        let area: f64 = cycle
            .iter()
            .map(|&h| edges[h / 2].area_term(h % 2 == 1))
            .sum();
        if area <= tol.eps * tol.eps * 10.0 {
            continue; // the outer boundary of a component, or a sliver
        }
        let elements: Vec<Element> = cycle.iter().map(|&h| edges[h / 2].element()).collect();
        let boundary = Shape::from_elements(elements);
        let corners = cycle
            .iter()
            .enumerate()
            .filter(|(k, &h)| {
                let prev = cycle[(k + cycle.len() - 1) % cycle.len()];
                let (d_in, _) = edges[prev / 2].leaving(prev % 2 == 0);
                let (d_out, _) = edges[h / 2].leaving(h % 2 == 1);
                // Arriving direction is the reverse of leaving backwards.
                (-d_in).perp_dot(d_out).abs() > 1e-9 || (-d_in).dot(d_out) < 0.0
            })
            .count();
        let pts: Vec<DVec2> = cycle.iter().map(|&h| verts[from[h]]).collect();
        let centroid = pts.iter().copied().sum::<DVec2>() / pts.len() as f64;
        found.push(Face {
            sides: corners.max(1),
            boundary,
            area,
            centroid,
        });
    }
    found.sort_by(|a, b| {
        b.area
            .total_cmp(&a.area)
            .then(a.centroid.x.total_cmp(&b.centroid.x))
            .then(a.centroid.y.total_cmp(&b.centroid.y))
    });
    found
}

/// The arrangement's pieces as elements: every line and arc cut where another crosses it
/// (the plane algebra classifies each piece by what lies on either side of it).
pub(crate) fn pieces(s: &Shape) -> Vec<Element> {
    pieces_of(s, &s.tol()).iter().map(Edge::element).collect()
}
