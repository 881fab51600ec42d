//! Passes 5–6 of the module notes: fillets refitted between the lines they touch, and each
//! run's ends where its carrier meets the next one's; the loop's elements.

use super::*;

/// Where one run ends and the next begins.
#[derive(Debug, Clone, Copy)]
pub(super) enum Junction {
    At(DVec2),
    /// The previous run ends at the first point, the next begins at the second; a segment
    /// joins them.
    Gap(DVec2, DVec2),
}

impl Junction {
    pub(super) fn end_of_prev(self) -> DVec2 {
        match self {
            Junction::At(p) | Junction::Gap(p, _) => p,
        }
    }
    pub(super) fn start_of_next(self) -> DVec2 {
        match self {
            Junction::At(p) | Junction::Gap(_, p) => p,
        }
    }
}

pub(super) fn nearest(v: DVec2, cands: &[DVec2], within: f64) -> Option<DVec2> {
    cands
        .iter()
        .copied()
        .filter(|p| p.is_finite())
        .min_by(|a, b| (*a - v).length().total_cmp(&(*b - v).length()))
        .filter(|p| (*p - v).length() <= within)
}

/// The foot of the perpendicular from `c` on a line, and the distance.
pub(super) fn foot(p: DVec2, d: DVec2, c: DVec2) -> (DVec2, f64) {
    let f = p + d * (c - p).dot(d);
    (f, (c - f).length())
}

pub(super) fn junction(prev: &Curve, next: &Curve, v: DVec2, ft: &FitTol) -> Junction {
    let gap = || Junction::Gap(project(prev, v), project(next, v));
    let j = match (*prev, *next) {
        (Curve::Line { p: p1, d: d1 }, Curve::Line { p: p2, d: d2 }) => {
            let den = d1.perp_dot(d2);
            if den.abs() <= 1e-9 {
                None
            } else {
                let x = p1 + d1 * ((p2 - p1).perp_dot(d2) / den);
                nearest(v, &[x], ft.junction)
            }
        }
        (Curve::Line { p, d }, Curve::Circle { c, r })
        | (Curve::Circle { c, r }, Curve::Line { p, d }) => {
            let (f, h) = foot(p, d, c);
            if (h - r).abs() <= ft.tol {
                // Tangent: the two meet at the tangent point.
                Some(f)
            } else if h < r {
                let s = (r * r - h * h).sqrt();
                nearest(v, &[f - s * d, f + s * d], ft.junction)
            } else {
                None
            }
        }
        (Curve::Circle { c: c1, r: r1 }, Curve::Circle { c: c2, r: r2 }) => {
            let e = c2 - c1;
            let dist = e.length();
            if !positive(dist) {
                None
            } else {
                let u = e / dist;
                if (dist - (r1 + r2)).abs() <= ft.tol || (dist - (r1 - r2).abs()).abs() <= ft.tol {
                    // Tangent circles: midway between their points nearest the vertex.
                    let p1 = project(prev, v);
                    let p2 = project(next, p1);
                    nearest(v, &[0.5 * (p1 + p2)], ft.junction)
                } else if dist < r1 + r2 && dist > (r1 - r2).abs() {
                    let a = (r1 * r1 - r2 * r2 + dist * dist) / (2.0 * dist);
                    let h = (r1 * r1 - a * a).max(0.0).sqrt();
                    let m = c1 + a * u;
                    nearest(v, &[m + h * perp(u), m - h * perp(u)], ft.junction)
                } else {
                    None
                }
            }
        }
    };
    match j {
        Some(p) => Junction::At(p),
        None => gap(),
    }
}

/// Refit a circle through `s` and `e` (its centre on their bisector) to the samples.
pub(super) fn circle_through(
    c0: DVec2,
    r0: f64,
    s: DVec2,
    e: DVec2,
    samples: &[(DVec2, f64)],
) -> (DVec2, f64) {
    let chord = e - s;
    let half = 0.5 * chord.length();
    if !positive(half) {
        return (c0, r0);
    }
    let m = 0.5 * (s + e);
    let n = perp(chord / (2.0 * half));
    let mut t = (c0 - m).dot(n);
    for _ in 0..20 {
        let c = m + t * n;
        let r = (half * half + t * t).sqrt();
        let (mut num, mut den) = (0.0, 0.0);
        for &(p, w) in samples {
            let v = p - c;
            let l = v.length();
            if !positive(l) {
                continue;
            }
            let res = l - r;
            let dres = -v.dot(n) / l - t / r;
            num += w * res * dres;
            den += w * dres * dres;
        }
        if !positive(den) {
            break;
        }
        let step = -num / den;
        if !step.is_finite() {
            break;
        }
        t += step;
        if step.abs() < 1e-12 * (1.0 + r) {
            break;
        }
    }
    let c = m + t * n;
    let r = (half * half + t * t).sqrt();
    if c.is_finite() && r.is_finite() {
        (c, r)
    } else {
        (c0, r0)
    }
}

/// The centre of the circle of radius `r` touching both lines, on the side of `near`.
pub(super) fn fillet_centre(
    p1: DVec2,
    d1: DVec2,
    p2: DVec2,
    d2: DVec2,
    r: f64,
    near: DVec2,
) -> DVec2 {
    let (n1, n2) = (perp(d1), perp(d2));
    let q1 = p1 + n1 * ((near - p1).dot(n1).signum() * r);
    let q2 = p2 + n2 * ((near - p2).dot(n2).signum() * r);
    q1 + d1 * ((q2 - q1).perp_dot(d2) / d1.perp_dot(d2))
}

/// Distance of `q` from a filleted corner: the ray along the first line from the tangent point
/// `t1` away from the corner `x`, the arc of centre `c` from `t1` to `t2`, the ray from `t2`.
pub(super) fn fillet_distance(q: DVec2, x: DVec2, c: DVec2, r: f64, t1: DVec2, t2: DVec2) -> f64 {
    let ray = |t: DVec2| {
        let u = (t - x).normalize_or_zero();
        let s = (q - t).dot(u);
        if s >= 0.0 {
            u.perp_dot(q - t).abs()
        } else {
            (q - t).length()
        }
    };
    let (v1, v2, w) = (t1 - c, t2 - c, q - c);
    let sense = v1.perp_dot(v2);
    let on_arc = if sense * v1.perp_dot(w) >= 0.0 && sense * w.perp_dot(v2) >= 0.0 {
        (w.length() - r).abs()
    } else {
        (q - t1).length().min((q - t2).length())
    };
    ray(t1).min(ray(t2)).min(on_arc)
}

/// An arc between two lines it nearly touches, refitted as the fillet touching both: the
/// radius that best fits the points around the corner (`samples`) to line, arc and line
/// together — so it does not matter which run the points near the tangent points went to.
/// `None` when the arc does not fit that picture.
pub(super) fn fillet(
    prev: &Curve,
    arc: &Curve,
    next: &Curve,
    samples: &[DVec2],
    ft: &FitTol,
) -> Option<Curve> {
    let (Curve::Line { p: p1, d: d1 }, Curve::Circle { c, r }, Curve::Line { p: p2, d: d2 }) =
        (*prev, *arc, *next)
    else {
        return None;
    };
    let (_, h1) = foot(p1, d1, c);
    let (_, h2) = foot(p2, d2, c);
    let den = d1.perp_dot(d2);
    if (h1 - r).abs() > 2.0 * ft.tol || (h2 - r).abs() > 2.0 * ft.tol || den.abs() < 0.05 {
        return None;
    }
    let x = p1 + d1 * ((p2 - p1).perp_dot(d2) / den);
    let shape = |rr: f64| {
        let cc = fillet_centre(p1, d1, p2, d2, rr, c);
        let (t1, _) = foot(p1, d1, cc);
        let (t2, _) = foot(p2, d2, cc);
        (cc, t1, t2)
    };
    let cost = |rr: f64| {
        let (cc, t1, t2) = shape(rr);
        samples
            .iter()
            .map(|q| fillet_distance(*q, x, cc, rr, t1, t2).powi(2))
            .sum::<f64>()
    };
    // Golden-section search for the radius.
    let rr = crate::geom::golden::golden_section(0.25 * r, 2.0 * r, 60, cost).mid();
    let (cc, t1, t2) = shape(rr);
    let fits = samples
        .iter()
        .all(|q| fillet_distance(*q, x, cc, rr, t1, t2) <= ft.tol);
    (fits && cc.is_finite() && rr.is_finite()).then_some(Curve::Circle { c: cc, r: rr })
}

/// The elements of one loop (pass 5).
pub(super) fn emit(lp: &Loop, ft: &FitTol, out: &mut Vec<Element>) {
    let q = lp.runs.len();
    if q == 1 {
        if let Curve::Circle { c, r } = lp.runs[0].curve {
            out.push(Element::circle(c, r));
            return;
        }
    }
    if q < 3
        && lp
            .runs
            .iter()
            .all(|r| matches!(r.curve, Curve::Line { .. }))
    {
        // Too small to read as lines: the polygon of its corners, so no loop is lost.
        let m = lp.verts.len();
        for k in 0..m {
            let (a, b) = (lp.pt(lp.verts[k]), lp.pt(lp.verts[(k + 1) % m]));
            if (b - a).length() > 0.0 {
                out.push(Element::segment(a, b));
            }
        }
        return;
    }
    let mut curves: Vec<Curve> = lp.runs.iter().map(|r| r.curve).collect();
    if q >= 3 {
        for (i, curve) in curves.iter_mut().enumerate() {
            let (p, n) = ((i + q - 1) % q, (i + 1) % q);
            // The arc's points and as many again from each line (at most half of it).
            let (rp, ri, rn) = (lp.runs[p], lp.runs[i], lp.runs[n]);
            let len = ri.hi - ri.lo;
            let before = len.min((rp.hi - rp.lo) / 2);
            let after = len.min((rn.hi - rn.lo) / 2);
            let samples: Vec<DVec2> = (ri.lo + lp.n() - before..=ri.hi + lp.n() + after)
                .map(|k| lp.pt(k))
                .collect();
            if let Some(c) = fillet(&rp.curve, &ri.curve, &rn.curve, &samples, ft) {
                *curve = c;
            }
        }
    }
    // junctions[i]: between run i − 1 and run i.
    let junctions: Vec<Junction> = (0..q)
        .map(|i| {
            let p = (i + q - 1) % q;
            junction(&curves[p], &curves[i], lp.pt(lp.runs[i].lo), ft)
        })
        .collect();
    for i in 0..q {
        let run = lp.runs[i];
        let s = junctions[i].start_of_next();
        let e = junctions[(i + 1) % q].end_of_prev();
        match curves[i] {
            Curve::Line { .. } => {
                if (e - s).length() > 0.0 {
                    out.push(Element::segment(s, e));
                }
            }
            Curve::Circle { c, r } => {
                let off = |p: DVec2| ((p - c).length() - r).abs() > 1e-9 * (1.0 + r);
                let (c, r) = if off(s) || off(e) {
                    circle_through(c, r, s, e, &lp.circle_samples(run.lo, run.hi, true))
                } else {
                    (c, r)
                };
                let expected = lp.sweep_about(c, run.lo, run.hi);
                let (ts, te) = ((s - c).y.atan2((s - c).x), (e - c).y.atan2((e - c).x));
                let ccw = expected >= 0.0;
                let sweep = if ccw {
                    (te - ts).rem_euclid(TAU)
                } else {
                    (ts - te).rem_euclid(TAU)
                };
                if (sweep - expected.abs()).abs() > PI {
                    if expected.abs() > sweep {
                        out.push(Element::circle(c, r));
                    } else if (e - s).length() > 0.0 {
                        out.push(Element::segment(s, e));
                    }
                } else if sweep > 0.0 {
                    let start = if ccw { ts } else { te };
                    out.push(Element::arc(c, r, start, start + sweep));
                }
            }
        }
        if let Junction::Gap(a, b) = junctions[(i + 1) % q] {
            if (b - a).length() > 0.0 {
                out.push(Element::segment(a, b));
            }
        }
    }
}
