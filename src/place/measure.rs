//! Reading placed curves back (§4.1): what can be measured on the stone once a layout is on it —
//! a curve's length along the surface, how far a circle reaches from its centre (along the
//! surface, as a rope measures, or straight, as a compass does), how far two placements of one
//! layout lie apart, and whether a strip wrapped round a column meets itself.
//!
//! Every measure here works from the placed points in space (the surface's inverse map is used
//! only to unroll a developable stone), so it checks the placement rather than restating the
//! layout.

use std::f64::consts::TAU;

use glam::{DVec2, DVec3};

use super::surface::Surface;
use super::tools::{reach_of, surface_length, Placement, Reach, SurfaceCircle, Tool};
use crate::shape::{Geometry, Shape};

/// The distance along the surface between two of its points in space: the length of the
/// shortest way on the stone — on a column the shorter helix (round the back only on a
/// free-standing column: an engaged one has the wall there), on the hemisphere the great-circle
/// arc, on the squinch the straight line of its development, on an archstone the straight line.
pub fn along(surface: &Surface, x: DVec3, y: DVec3) -> f64 {
    match surface {
        Surface::Hemisphere(h) => h.radius * x.cross(y).length().atan2(x.dot(y)),
        Surface::Cylinder(c) => {
            let (a, b) = (surface.to_layout(x), surface.to_layout(y));
            let mut dx = b.x - a.x;
            if c.proud >= 1.0 {
                let turn = TAU * c.radius;
                dx -= turn * (dx / turn).round();
            }
            dx.hypot(b.y - a.y)
        }
        Surface::Squinch(_) => (surface.to_layout(y) - surface.to_layout(x)).length(),
        Surface::Archstone(_) => (y - x).length(),
    }
}

/// How far a placed circle is from its centre.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Measure {
    /// Along the surface (what a rope pressed onto the stone measures).
    Along,
    /// Straight through space (what a compass's opening measures).
    Straight,
}

/// The shortest and longest distance of the placed circles' and arcs' samples from their
/// centres (the image of the layout element's centre), measured along the surface or
/// straight; `None` when the placement has no circle or arc.
pub fn reach_range(p: &Placement, layout: &Shape, how: Measure) -> Option<(f64, f64)> {
    let elements = layout.elements();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for c in &p.curves {
        let Some(Geometry::Circle { center, .. } | Geometry::Arc { center, .. }) =
            elements.get(c.element).map(|e| &e.geometry)
        else {
            continue;
        };
        let x0 = p.surface.point(*center);
        for x in &c.points {
            let d = match how {
                Measure::Along => along(&p.surface, x0, *x),
                Measure::Straight => (*x - x0).length(),
            };
            lo = lo.min(d);
            hi = hi.max(d);
        }
    }
    (lo <= hi).then_some((lo, hi))
}

/// The length of a polyline through `f(t)` at `n` equal steps of `t ∈ [0, 1]`.
fn polyline(f: &dyn Fn(f64) -> Option<DVec3>, n: usize) -> Option<f64> {
    let mut prev = f(0.0)?;
    let mut sum = 0.0;
    for k in 1..=n {
        let x = f(k as f64 / n as f64)?;
        sum += (x - prev).length();
        prev = x;
    }
    Some(sum)
}

/// The length of the smooth curve `f` on `[0, 1]`: polylines of `n` and `2n` pieces combined by
/// Richardson's rule (their errors fall as `1/n²`), so the result is good to about `1/n⁴`.
fn richardson(f: &dyn Fn(f64) -> Option<DVec3>, n: usize) -> Option<f64> {
    let (a, b) = (polyline(f, n)?, polyline(f, 2 * n)?);
    Some((4.0 * b - a) / 3.0)
}

/// The length along the stone of the curve `tool` draws from the layout element `g` (0 for a
/// point): paper takes the element through the surface's map (its length by quadrature of the
/// surface metric); a rope or compass draws circles about the element's centre with its radius
/// as the setting, and lines as geodesics. Exact where the curve is known in closed form (great
/// circles and small circles on the hemisphere, circles in the plane, geodesic circles on a
/// developable stone, which are the paper's), otherwise from the drawn curve by Richardson's
/// rule on 2048 and 4096 pieces a turn. `None` when the tool cannot draw it.
pub fn drawn_length(surface: &Surface, tool: Tool, g: &Geometry) -> Option<f64> {
    let paper = matches!(tool, Tool::Paper { .. });
    let reach = reach_of(tool, surface);
    let (center, radius, s, e) = match *g {
        Geometry::Point(_) => return Some(0.0),
        Geometry::Segment { a, b } => {
            return Some(match surface {
                Surface::Hemisphere(h) if !paper => {
                    let (x, y) = (surface.point(a), surface.point(b));
                    h.radius * x.cross(y).length().atan2(x.dot(y))
                }
                _ => surface_length(surface, g),
            });
        }
        Geometry::Circle { center, radius } => (center, radius, 0.0, TAU),
        Geometry::Arc {
            center,
            radius,
            start,
            end,
        } => (center, radius, start, end),
    };
    if paper {
        return Some(surface_length(surface, g));
    }
    let c = SurfaceCircle::new(center, radius, reach);
    match surface {
        Surface::Hemisphere(h) => {
            let a = c.angular_radius(h.radius)?;
            Some(h.radius * a.sin() * (e - s))
        }
        Surface::Archstone(_) => Some(radius * (e - s)),
        _ if reach == Reach::AlongSurface => Some(surface_length(surface, g)),
        _ => {
            let f = |t: f64| c.at(surface, s + t * (e - s)).map(|p| surface.point(p));
            let n = ((e - s) / TAU * 2048.0).ceil().max(64.0) as usize;
            richardson(&f, n)
        }
    }
}

/// The distance from `x` to the nearest point of the polyline `line`.
fn to_polyline(x: DVec3, line: &[DVec3]) -> f64 {
    match line {
        [] => f64::INFINITY,
        [only] => (x - *only).length(),
        _ => line
            .windows(2)
            .map(|w| {
                let d = w[1] - w[0];
                let t =
                    ((x - w[0]).dot(d) / d.length_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
                (x - (w[0] + t * d)).length()
            })
            .fold(f64::INFINITY, f64::min),
    }
}

/// The most sample-to-piece distances [`gap`] computes (it compares every sample of a curve with
/// every piece of its partner).
pub const GAP_BUDGET: usize = 200_000_000;

/// How many sample-to-piece distances [`gap`] would compute for two placements.
pub fn gap_work(a: &Placement, b: &Placement) -> usize {
    a.curves
        .iter()
        .zip(&b.curves)
        .map(|(p, q)| {
            2usize
                .saturating_mul(p.points.len())
                .saturating_mul(q.points.len())
        })
        .fold(0usize, usize::saturating_add)
}

/// How far apart two placements are in space: curve by curve in order (and point by point),
/// the largest distance from a sample of one to the other's curve, both ways. 0 when they draw
/// the same curves; `None` when they do not have as many curves and points. The caller checks
/// [`gap_work`] against [`GAP_BUDGET`] first.
pub fn gap(a: &Placement, b: &Placement) -> Option<f64> {
    if a.curves.len() != b.curves.len() || a.points.len() != b.points.len() {
        return None;
    }
    let mut worst = 0.0f64;
    for (p, q) in a.curves.iter().zip(&b.curves) {
        for x in &p.points {
            worst = worst.max(to_polyline(*x, &q.points));
        }
        for x in &q.points {
            worst = worst.max(to_polyline(*x, &p.points));
        }
    }
    for (p, q) in a.points.iter().zip(&b.points) {
        worst = worst.max((p.point - q.point).length());
    }
    Some(worst)
}

/// The ends of the placed open curves whose layout x is `side` (within `slack`), in space.
fn ends_at(p: &Placement, side: f64, slack: f64) -> Vec<DVec3> {
    p.curves
        .iter()
        .filter(|c| !c.closed)
        .flat_map(|c| {
            [
                (c.layout.first(), c.points.first()),
                (c.layout.last(), c.points.last()),
            ]
        })
        .filter_map(|(l, x)| match (l, x) {
            (Some(l), Some(x)) if (l.x - side).abs() <= slack => Some(*x),
            _ => None,
        })
        .collect()
}

/// Where a strip placed round a whole column meets itself: the curve ends on its left end
/// (layout x = `lo`) and on its right end (`hi`), and the largest distance in space from an end
/// on one to the nearest end on the other, both ways — 0 when the wrapped grid closes. `None`
/// when curves reach one end and none the other.
pub fn seam(p: &Placement, lo: f64, hi: f64) -> Option<(usize, usize, f64)> {
    let slack = 1e-9 * (hi - lo).abs().max(1.0);
    let (left, right) = (ends_at(p, lo, slack), ends_at(p, hi, slack));
    if left.is_empty() != right.is_empty() {
        return None;
    }
    let one_way = |from: &[DVec3], to: &[DVec3]| {
        from.iter()
            .map(|a| {
                to.iter()
                    .map(|b| (*a - *b).length())
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max)
    };
    let g = one_way(&left, &right).max(one_way(&right, &left));
    Some((left.len(), right.len(), g))
}

/// The points dividing the circle a tool draws about `centre` with setting `radius` into `n`
/// equal angles at the centre, from `start` (a layout angle at the centre; on the hemisphere
/// relative to the meridian, so the direction away from the top is the centre's azimuth).
/// `None` where the tool cannot reach.
pub fn divide_on(
    surface: &Surface,
    tool: Tool,
    centre: DVec2,
    radius: f64,
    n: usize,
    start: f64,
) -> Option<Vec<DVec2>> {
    let c = SurfaceCircle::new(centre, radius, reach_of(tool, surface));
    (0..n)
        .map(|k| c.at(surface, start + TAU * k as f64 / n as f64))
        .collect()
}
