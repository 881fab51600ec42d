//! The grooves' centre carriers, read from horizontal sections: the two walls of a groove are
//! parallel lines (or concentric circles) with carved stone between them, and its centre is
//! their midline. Then each carrier's extent: where the surface along it lies at the level.

use std::f64::consts::TAU;

use glam::DVec2;

use super::input::HeightMap;
use crate::shape::Geometry;
use crate::stone::Stone;

/// A centre carrier: a line through `p` along the unit `d`, or a circle.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Carrier {
    Line { p: DVec2, d: DVec2 },
    Circle { c: DVec2, r: f64 },
}

impl Carrier {
    /// The point at parameter `t` (arc length along a line from `p`, angle on a circle).
    pub fn at(&self, t: f64) -> DVec2 {
        match *self {
            Carrier::Line { p, d } => p + d * t,
            Carrier::Circle { c, r } => c + r * DVec2::new(t.cos(), t.sin()),
        }
    }

    /// The unit normal at parameter `t`.
    pub fn normal(&self, t: f64) -> DVec2 {
        match *self {
            Carrier::Line { d, .. } => DVec2::new(-d.y, d.x),
            Carrier::Circle { .. } => DVec2::new(t.cos(), t.sin()),
        }
    }

    /// Parameter of the point of the carrier nearest `q`.
    pub fn param(&self, q: DVec2) -> f64 {
        match *self {
            Carrier::Line { p, d } => (q - p).dot(d),
            Carrier::Circle { c, .. } => (q - c).y.atan2((q - c).x).rem_euclid(TAU),
        }
    }

    pub fn distance(&self, q: DVec2) -> f64 {
        match *self {
            Carrier::Line { p, d } => d.perp_dot(q - p).abs(),
            Carrier::Circle { c, r } => ((q - c).length() - r).abs(),
        }
    }

    /// Whether two carriers are one within `tol`.
    pub fn same(&self, o: &Carrier, tol: f64) -> bool {
        match (*self, *o) {
            (Carrier::Line { p, d }, Carrier::Line { p: q, d: e }) => {
                d.perp_dot(e).abs() < 0.01 && d.perp_dot(q - p).abs() < tol
            }
            (Carrier::Circle { c, r }, Carrier::Circle { c: k, r: s }) => {
                (c - k).length() < tol && (r - s).abs() < tol
            }
            _ => false,
        }
    }

    /// The unit tangent at a point on the carrier.
    pub fn tangent(&self, x: DVec2) -> DVec2 {
        match *self {
            Carrier::Line { d, .. } => d,
            Carrier::Circle { c, .. } => (x - c).normalize_or_zero().perp(),
        }
    }

    /// The points where two carriers cross (none for parallel lines).
    pub fn crossings(&self, o: &Carrier) -> Vec<DVec2> {
        use crate::geom::intersect;
        let tol = crate::geom::tol::Tol { eps: 1e-9 };
        match (*self, *o) {
            (Carrier::Line { p, d }, Carrier::Line { p: q, d: e }) => {
                intersect::line_line(p, d, q, e, &tol).into_iter().collect()
            }
            (Carrier::Line { p, d }, Carrier::Circle { c, r })
            | (Carrier::Circle { c, r }, Carrier::Line { p, d }) => {
                intersect::line_circle(p, d, c, r, &tol)
            }
            (Carrier::Circle { c, r }, Carrier::Circle { c: k, r: s }) => {
                intersect::circle_circle(c, r, k, s, &tol)
            }
        }
    }

    /// Length per unit of parameter.
    pub fn speed(&self) -> f64 {
        match *self {
            Carrier::Line { .. } => 1.0,
            Carrier::Circle { r, .. } => r,
        }
    }
}

/// A centre carrier found in a section, with half the distance between its walls there.
#[derive(Debug, Clone, Copy)]
pub struct Centre {
    pub carrier: Carrier,
    pub half: f64,
}

/// The centre carriers of the grooves cut below `z` (a section of `stone` at `z`): pairs of
/// walls at most `widest` apart with the stone between them carved below `z`.
pub fn centres(stone: &Stone, hm: &HeightMap, z: f64, widest: f64) -> Vec<Centre> {
    let shape = crate::stone::read::section(stone, z);
    let carved = |q: DVec2| hm.z_at(q) < z;
    let mut lines: Vec<(DVec2, DVec2)> = Vec::new();
    let mut arcs: Vec<(DVec2, f64, f64, f64)> = Vec::new();
    for e in shape.elements() {
        match e.geometry {
            Geometry::Segment { a, b } if (b - a).length() > 2.0 * hm.res => lines.push((a, b)),
            Geometry::Arc {
                center,
                radius,
                start,
                end,
            } => arcs.push((center, radius, start, end)),
            Geometry::Circle { center, radius } => arcs.push((center, radius, 0.0, TAU)),
            _ => {}
        }
    }
    let tol = (2.0 * hm.res).max(0.3);
    // Candidates on one carrier are averaged, weighted by how long the walls run together.
    let mut acc: Vec<(Centre, f64)> = Vec::new();
    let mut add = |c: Centre, w: f64| {
        if let Some((o, ow)) = acc
            .iter_mut()
            .find(|(o, _)| o.carrier.same(&c.carrier, tol))
        {
            let t = w / (*ow + w);
            o.half += t * (c.half - o.half);
            o.carrier = match (o.carrier, c.carrier) {
                (Carrier::Line { p, d }, Carrier::Line { p: q, d: e }) => {
                    let e = if d.dot(e) < 0.0 { -e } else { e };
                    let n = DVec2::new(-d.y, d.x);
                    Carrier::Line {
                        p: p + n * (t * n.dot(q - p)),
                        d: (d + t * (e - d)).normalize(),
                    }
                }
                (Carrier::Circle { c, r }, Carrier::Circle { c: k, r: s }) => Carrier::Circle {
                    c: c + t * (k - c),
                    r: r + t * (s - r),
                },
                (o, _) => o,
            };
            *ow += w;
        } else {
            acc.push((c, w));
        }
    };
    for (i, &(a, b)) in lines.iter().enumerate() {
        let d = (b - a).normalize();
        let n = DVec2::new(-d.y, d.x);
        for &(a2, b2) in &lines[i + 1..] {
            let d2 = (b2 - a2).normalize();
            if d.perp_dot(d2).abs() > 0.02 {
                continue;
            }
            let s = n.dot(a2 - a);
            if !(s.abs() >= hm.res && s.abs() <= widest) {
                continue;
            }
            let (t0, t1) = (0.0f64, (b - a).length());
            let (u0, u1) = {
                let (x, y) = ((a2 - a).dot(d), (b2 - a).dot(d));
                (x.min(y), x.max(y))
            };
            let (lo, hi) = (t0.max(u0), t1.min(u1));
            if hi - lo < 2.0 * hm.res {
                continue;
            }
            // Carved between the walls and not just beyond them: the two walls of one groove.
            let at = |f: f64, off: f64| a + d * (lo + f * (hi - lo)) + n * off;
            let e = s.signum() * hm.res;
            // Carved across the whole gap (not only at its middle, which may be another groove).
            let bounds = |f: f64| {
                [0.25, 0.5, 0.75].iter().all(|&k| carved(at(f, k * s)))
                    && !carved(at(f, -e))
                    && !carved(at(f, s + e))
            };
            if (1..8).filter(|k| bounds(*k as f64 / 8.0)).count() >= 2 {
                add(
                    Centre {
                        carrier: Carrier::Line {
                            p: a + n * (0.5 * s),
                            d,
                        },
                        half: 0.5 * s.abs(),
                    },
                    hi - lo,
                );
            }
        }
    }
    for (i, &(c, r, s0, e0)) in arcs.iter().enumerate() {
        for &(c2, r2, s2, e2) in &arcs[i + 1..] {
            let dr = (r2 - r).abs();
            if (c - c2).length() > tol || !(dr >= hm.res && dr <= widest) {
                continue;
            }
            let rm = 0.5 * (r + r2);
            let cm = 0.5 * (c + c2);
            // Where the two arcs overlap in angle.
            let Some((lo, hi)) = [0.0, TAU, -TAU]
                .iter()
                .map(|sh| (s0.max(s2 + sh), e0.min(e2 + sh)))
                .find(|(lo, hi)| hi > lo)
            else {
                continue;
            };
            let (ri, ro) = (r.min(r2), r.max(r2));
            let bounds = |f: f64| {
                let t = lo + f * (hi - lo);
                let u = DVec2::new(t.cos(), t.sin());
                [-0.25, 0.0, 0.25]
                    .iter()
                    .all(|&k| carved(cm + (rm + k * dr) * u))
                    && !carved(cm + (ri - hm.res) * u)
                    && !carved(cm + (ro + hm.res) * u)
            };
            if (1..8).filter(|k| bounds(*k as f64 / 8.0)).count() >= 2 {
                add(
                    Centre {
                        carrier: Carrier::Circle { c: cm, r: rm },
                        half: 0.5 * dr,
                    },
                    (hi - lo) * rm,
                );
            }
        }
    }
    acc.into_iter().map(|(c, _)| c).collect()
}

/// The carrier's parameters on the map: a line clipped to it, a circle whole.
pub fn clipped(hm: &HeightMap, carrier: &Carrier) -> Option<(f64, f64)> {
    match *carrier {
        Carrier::Line { p, d } => {
            let (mut lo, mut hi) = (f64::NEG_INFINITY, f64::INFINITY);
            for (pc, dc, max) in [(p.x, d.x, hm.width()), (p.y, d.y, hm.depth())] {
                if dc.abs() < 1e-12 {
                    if pc < 0.0 || pc > max {
                        return None;
                    }
                    continue;
                }
                let (a, b) = ((0.0 - pc) / dc, (max - pc) / dc);
                lo = lo.max(a.min(b));
                hi = hi.min(a.max(b));
            }
            Some((lo, hi))
        }
        Carrier::Circle { .. } => Some((0.0, TAU)),
    }
}

/// Where the surface along a carrier is at a level, as parameter runs `(lo, hi)`; a circle
/// carved all round is one run of `(0, 2π)`. Depths within `tol` of `level` are the level's;
/// deeper stretches (crossings with deeper grooves) between two runs are bridged. Missing
/// stretches are not: what runs on across a missing part is the layout's to say, by its
/// symmetry, once it is read (see [`super::symmetry::close_gaps`]); bridged here, a line ran
/// on to whatever floor of the level lay beyond — another groove's corner, or the next of a
/// row of collinear lines. A run's end that stops on shallower stone is pulled back by
/// `overrun` (the length over which the tool's round end stays at the level).
pub fn extents(
    hm: &HeightMap,
    carrier: &Carrier,
    level: f64,
    tol: f64,
    overrun: f64,
) -> Vec<(f64, f64)> {
    #[derive(Clone, Copy, PartialEq)]
    enum S {
        On,
        Deeper,
        Missing,
        Off,
    }
    let step = 0.5 * hm.res;
    let Some((t0, t1)) = clipped(hm, carrier) else {
        return Vec::new();
    };
    let closed = matches!(carrier, Carrier::Circle { .. });
    let dt = step / carrier.speed();
    if t1.partial_cmp(&t0) != Some(std::cmp::Ordering::Greater) || !dt.is_finite() || dt <= 0.0 {
        return Vec::new();
    }
    let n = (((t1 - t0) / dt).ceil() as usize).clamp(1, 4_000_000);
    let dt = (t1 - t0) / n as f64;
    let raw: Vec<f64> = (0..=n)
        .map(|k| hm.z_at(carrier.at(t0 + k as f64 * dt)))
        .collect();
    // Averaged along the carrier: the noise goes, the profile across does not blur.
    let states: Vec<S> = (0..=n)
        .map(|k| {
            let p = carrier.at(t0 + k as f64 * dt);
            if hm.missing_near(p) {
                return S::Missing;
            }
            let (a, b) = (k.saturating_sub(2), (k + 2).min(n));
            let vals: Vec<f64> = raw[a..=b]
                .iter()
                .copied()
                .filter(|z| z.is_finite())
                .collect();
            let depth = -vals.iter().sum::<f64>() / vals.len().max(1) as f64;
            if (depth - level).abs() <= tol {
                S::On
            } else if depth > level {
                S::Deeper
            } else {
                S::Off
            }
        })
        .collect();
    // Runs of On (over up to two Off samples), each at least a millimetre long; then joined
    // across Deeper stretches between two of them.
    let least = ((4.0 * hm.res).max(1.0) / step).ceil() as usize;
    let mut on_runs: Vec<(usize, usize)> = Vec::new();
    let mut k = 0;
    while k <= n {
        if states[k] != S::On {
            k += 1;
            continue;
        }
        let (start, mut end, mut j) = (k, k, k + 1);
        while j <= n {
            if states[j] == S::On {
                end = j;
                j += 1;
            } else if states[j] == S::Off
                && j + 2 <= n
                && (states[j + 1] == S::On || states[j + 2] == S::On)
            {
                j += 1;
            } else {
                break;
            }
        }
        if end - start >= least {
            on_runs.push((start, end));
        }
        k = end + 1;
    }
    let mut runs: Vec<(usize, usize)> = Vec::new();
    for (s, e) in on_runs {
        match runs.last_mut() {
            Some(last) if (last.1 + 1..s).all(|i| states[i] == S::Deeper) => last.1 = e,
            _ => runs.push((s, e)),
        }
    }
    let cut_back = |i: usize, fwd: bool| -> f64 {
        // Pulled back where the run ends on shallower stone (not at a deeper groove or a gap).
        let next = if fwd {
            i.checked_add(1)
        } else {
            i.checked_sub(1)
        };
        match next.and_then(|j| states.get(j)) {
            Some(S::Off) => overrun / carrier.speed(),
            _ => 0.0,
        }
    };
    let mut out: Vec<(f64, f64)> = Vec::new();
    for (s, e) in runs {
        let lo = t0 + s as f64 * dt + cut_back(s, false);
        let hi = t0 + e as f64 * dt - cut_back(e, true);
        if (hi - lo) * carrier.speed() >= (4.0 * hm.res).max(1.0) {
            out.push((lo, hi));
        }
    }
    if closed && out.len() >= 2 {
        // Joined across angle 0.
        let (f, l) = (out[0], out[out.len() - 1]);
        if f.0 <= t0 + 3.0 * dt && l.1 >= t1 - 3.0 * dt {
            out.remove(0);
            let last = out.len() - 1;
            out[last].1 = f.1 + TAU;
        }
    }
    if closed && out.len() == 1 && out[0].1 - out[0].0 >= TAU - 6.0 * dt {
        return vec![(0.0, TAU)];
    }
    out
}
