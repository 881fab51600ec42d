//! Passes 1–2 of the module notes: break candidates (densified, smoothed, simplified) and the
//! fewest runs by a shortest path; `read_loop` runs them and the refinement.

use super::*;

/// Whether an arc of radius `r` sweeping `sweep` strays far enough from its chord to be told
/// from a line: by more than the tolerance.
pub(super) fn arc_enough(r: f64, sweep: f64, ft: &FitTol) -> bool {
    let sagitta = if sweep.abs() >= PI {
        r
    } else {
        r * (1.0 - (0.5 * sweep).cos())
    };
    sagitta > ft.tol
}

/// Indices of the closed Douglas–Peucker simplification of `pts` at `eps`, ascending.
pub(super) fn simplify(pts: &[DVec2], eps: f64) -> Vec<usize> {
    let n = pts.len();
    if n < 4 {
        return (0..n).collect();
    }
    let i0 = (0..n)
        .min_by(|&a, &b| {
            pts[a]
                .x
                .total_cmp(&pts[b].x)
                .then(pts[a].y.total_cmp(&pts[b].y))
        })
        .unwrap_or(0);
    let i1 = (0..n)
        .max_by(|&a, &b| {
            let (da, db) = (
                (pts[a] - pts[i0]).length_squared(),
                (pts[b] - pts[i0]).length_squared(),
            );
            // The first of equally far points.
            da.total_cmp(&db).then(b.cmp(&a))
        })
        .unwrap_or(0);
    let mut keep = vec![false; n];
    keep[i0] = true;
    keep[i1] = true;
    let j1 = if i1 > i0 { i1 } else { i1 + n };
    let mut stack = vec![(i0, j1), (j1, i0 + n)];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (pa, pb) = (pts[a % n], pts[b % n]);
        let d = pb - pa;
        let l2 = d.length_squared();
        let mut best = (0.0, a);
        for k in a + 1..b {
            let q = pts[k % n] - pa;
            let dist = if l2 > 0.0 {
                let t = (q.dot(d) / l2).clamp(0.0, 1.0);
                (q - t * d).length()
            } else {
                q.length()
            };
            if dist > best.0 {
                best = (dist, k);
            }
        }
        if best.0 > eps {
            keep[best.1 % n] = true;
            stack.push((a, best.1));
            stack.push((best.1, b));
        }
    }
    (0..n).filter(|&i| keep[i]).collect()
}

/// Drop repeated points (and a last point equal to the first).
pub(super) fn clean(pts: &[DVec2], eps: f64) -> Vec<DVec2> {
    let mut out: Vec<DVec2> = Vec::with_capacity(pts.len());
    for &p in pts {
        if !p.is_finite() {
            continue;
        }
        if out.last().is_none_or(|q| (p - *q).length() > eps) {
            out.push(p);
        }
    }
    while out.len() > 1 && (out[0] - out[out.len() - 1]).length() <= eps {
        out.pop();
    }
    out
}

/// Read one loop into runs (passes 1–3 of the module notes); `None` for a degenerate loop.
pub(super) fn read_loop(raw: &[DVec2], ft: &FitTol) -> Option<Loop> {
    let (mut lp, rmax) = break_candidates(raw, ft)?;
    let line_to = line_reach(&lp, ft);
    let pieces = fewest_runs(&lp, &line_to, ft, rmax);
    let runs = fitted_runs(&lp, &pieces);
    lp.runs = joined_across_start(&lp, runs, ft);
    refine_runs(&mut lp, ft);
    Some(lp)
}

/// Pass 1: the loop cleaned and densified, its simplified vertices (where runs may break), the
/// points numbered from the start of the longest simplified step, the turns at the vertices and
/// the prefix moments; with the largest radius an arc of it may have.
fn break_candidates(raw: &[DVec2], ft: &FitTol) -> Option<(Loop, f64)> {
    let pts = clean(raw, 1e-9 * ft.tol.max(f64::MIN_POSITIVE));
    if pts.len() < 3 {
        return None;
    }
    let (lo, hi) = pts.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let size = (hi - lo).length();
    let rmax = 100.0 * size.max(ft.tol);
    let pts = densified(&pts, ft.tol);
    let perimeter: f64 = (0..pts.len())
        .map(|i| (pts[(i + 1) % pts.len()] - pts[i]).length())
        .sum();
    let mut verts = simplify(&smoothed(&pts), ft.dp);
    if verts.len() < 3 {
        // A loop of a column or two: every point is a vertex.
        verts = (0..pts.len()).collect();
    }
    let mut lp = Loop {
        pts,
        scale: (TURN_SCALE * ft.tol).min(0.25 * perimeter),
        verts,
        turns: Vec::new(),
        prefix: Vec::new(),
        origin: DVec2::ZERO,
        runs: Vec::new(),
    };
    // Start where the longest step of the simplification starts (the first of equals): a
    // corner or the end of a straight stretch, not the middle of a round one. The points are
    // renumbered from there.
    let m = lp.verts.len();
    let step = |k: usize| (lp.pt(lp.vert(k + 1)) - lp.pt(lp.vert(k))).length();
    let start = (0..m)
        .max_by(|&a, &b| step(a).total_cmp(&step(b)).then(b.cmp(&a)))
        .unwrap_or(0);
    let shift = lp.verts[start];
    let n = lp.n();
    lp.pts.rotate_left(shift);
    lp.verts = lp.verts.iter().map(|&v| (v + n - shift) % n).collect();
    lp.verts.sort_unstable();
    lp.turns = lp.verts.iter().map(|&v| lp.turn_at(v)).collect();
    lp.origin = lp.pts[0];
    lp.prefix = Vec::with_capacity(n + 1);
    let mut acc = Moments::default();
    lp.prefix.push(acc);
    for i in 0..n {
        acc.add_segment(lp.pt(i) - lp.origin, lp.pt(i + 1) - lp.origin);
        lp.prefix.push(acc);
    }
    Some((lp, rmax))
}

/// Where a line from each vertex can reach (two pointers: a line that fits from k to j fits
/// from k + 1 to j), looking past a vertex or two that fail (a staircase's jog can spoil one
/// end).
fn line_reach(lp: &Loop, ft: &FitTol) -> Vec<usize> {
    let m = lp.verts.len();
    let mut line_to = vec![0usize; m];
    let mut reach = 1;
    for (k, to) in line_to.iter_mut().enumerate() {
        let mut jl = reach.max(k + 1);
        let mut j = jl + 1;
        while j <= m && j <= jl + LOOKAHEAD {
            if lp.line_within(lp.vert(k), lp.vert(j), ft.tol).is_some() {
                jl = j;
            }
            j += 1;
        }
        *to = jl;
        reach = jl;
    }
    line_to
}

/// The ends an arc from vertex k can reach, from `floor` on, with the radius of each. Kåsa's
/// sums grow with the arc: each candidate end costs a solve and a check.
fn arc_ends(lp: &Loop, k: usize, floor: usize, ft: &FitTol, rmax: f64) -> Vec<(usize, f64)> {
    let m = lp.verts.len();
    let half = FitTol {
        tol: 0.5 * ft.tol,
        ..*ft
    };
    let mut ends = Vec::new();
    let first = floor.max(k + 2);
    if first > m {
        return ends;
    }
    let mut kasa = Kasa::new(lp.pt(lp.vert(k)));
    for i in lp.vert(k)..lp.vert(first - 1) {
        kasa.add(lp.pt(i));
    }
    let mut last = first - 1;
    let mut j = first;
    while j <= m && j <= last + LOOKAHEAD {
        for i in lp.vert(j - 1)..lp.vert(j) {
            kasa.add(lp.pt(i));
        }
        let (lo, hi) = (lp.vert(k), lp.vert(j));
        let mut with_end = kasa.clone();
        with_end.add(lp.pt(hi));
        let mut fit = with_end.solve();
        // Kåsa's fit is biased on short arcs: polish it there, and where it misses narrowly.
        if let Some((c, r)) = fit {
            // Not for what is plainly a line (a huge circle, or one that hardly bends).
            let bends = r <= 2.0 * rmax && {
                let (u, v) = (lp.pt(lo) - c, lp.pt(hi) - c);
                let chord = u.perp_dot(v).atan2(u.dot(v)).abs();
                hi - lo > lp.n() / 2 || arc_enough(r, chord, &half)
            };
            let miss = lp.max_distance(&Curve::Circle { c, r }, lo, hi);
            if bends && miss <= 2.0 * ft.tol && (miss > ft.tol || hi - lo <= POLISH_POINTS) {
                fit = match lp.fit_circle(lo, hi, false) {
                    Some(Curve::Circle { c, r }) => Some((c, r)),
                    _ => None,
                };
            }
        }
        if let Some((c, r)) = fit {
            if lp.arc_over(k, j, c, r, ft, rmax) {
                ends.push((j, r));
                last = j;
            }
        }
        j += 1;
    }
    ends
}

/// What a line from vertex `k` to vertex `j` costs in [`fewest_runs`]: 1, or 0.6 for a step
/// of at most [`CHAMFER`] fit tolerances — the staircase cutting a sharp corner, which the
/// refinement gives to its neighbours. At full price, two such steps at the ends of a wall
/// between two cusps made the arc that reads the wall (1.01) cost as much as the three lines
/// that cover it chord by chord within the tolerance.
fn line_cost(lp: &Loop, k: usize, j: usize, ft: &FitTol) -> f64 {
    if j == k + 1 && (lp.pt(lp.vert(j)) - lp.pt(lp.vert(k))).length() <= CHAMFER * ft.tol {
        0.6
    } else {
        1.0
    }
}

/// Pass 2: the fewest runs from vertex 0 round to vertex m, as `(from, to, is_arc)` vertex
/// ranges. A line costs 1; an arc costs a little more, so lines win a tie, unless it leaves and
/// ends the way the loop runs on either side (a tool's round corner, which at the tolerance two
/// or three lines may cover as well) — a blunted sharp corner is then a short step and a line,
/// not an arc.
///
/// An arc from a vertex inside an arc already found (from a start no dearer) lies on the same
/// circle, so only its ends beyond that one's can help: `cover` skips the rest, which keeps a
/// big circle from being fitted again from each of its vertices.
fn fewest_runs(lp: &Loop, line_to: &[usize], ft: &FitTol, rmax: f64) -> Vec<(usize, usize, bool)> {
    const NONE: usize = usize::MAX;
    let m = lp.verts.len();
    let mut best = vec![(f64::INFINITY, NONE, false); m + 1];
    best[0] = (0.0, NONE, false);
    let mut cover: Option<(f64, usize)> = None;
    for k in 0..m {
        let here = best[k].0;
        if !here.is_finite() {
            continue;
        }
        for (j, slot) in best.iter_mut().enumerate().take(line_to[k] + 1).skip(k + 1) {
            let cost = here + line_cost(lp, k, j, ft);
            if cost < slot.0 {
                *slot = (cost, k, false);
            }
        }
        let floor = match cover {
            Some((cost, end)) if cost <= here && end > k => end + 1,
            _ => 0,
        };
        let ends = arc_ends(lp, k, floor, ft, rmax);
        if let Some(&(far, _)) = ends.last() {
            if cover.is_none_or(|(cost, end)| far > end || here < cost) {
                cover = Some((here, far));
            }
        }
        for (j, r) in ends {
            // Tangent: turning at its ends no more than the arc itself turns over the
            // measuring scale, give or take the staircase's noise.
            let limit = lp.scale / r + TANGENT_NOISE;
            let tangent = lp.turn(k).abs() <= limit && lp.turn(j).abs() <= limit;
            let cost = here + if tangent { 0.99 } else { 1.01 };
            if cost < best[j].0 {
                best[j] = (cost, k, true);
            }
        }
    }
    let mut pieces: Vec<(usize, usize, bool)> = Vec::new();
    let mut j = m;
    while j > 0 && best[j].1 != NONE {
        let (_, k, arc) = best[j];
        pieces.push((k, j, arc));
        j = k;
    }
    pieces.reverse();
    pieces
}

/// Each chosen piece fitted (trimmed where it has points enough) to its line or circle.
fn fitted_runs(lp: &Loop, pieces: &[(usize, usize, bool)]) -> Vec<RunFit> {
    let mut runs: Vec<RunFit> = Vec::new();
    for &(k, j, arc) in pieces {
        let (lo, hi) = (lp.vert(k), lp.vert(j));
        let curve = if arc {
            lp.fit_circle(lo, hi, true)
                .or_else(|| lp.fit_circle(lo, hi, false))
        } else {
            lp.fit_line(lo, hi, true)
        };
        if let Some(curve) = curve {
            runs.push(RunFit {
                curve,
                lo,
                hi,
                carrier: 0,
            });
        }
    }
    runs
}

/// The last run and the first joined across the start when one curve fits both.
fn joined_across_start(lp: &Loop, mut runs: Vec<RunFit>, ft: &FitTol) -> Vec<RunFit> {
    if runs.len() < 2 {
        return runs;
    }
    let (first, last) = (runs[0], runs[runs.len() - 1]);
    let (lo, hi) = (last.lo, first.hi + lp.n());
    let fits = |c: &Curve| lp.within(c, lo, hi, ft.tol);
    let joined = match (first.curve, last.curve) {
        (Curve::Line { .. }, Curve::Line { .. }) => lp
            .line_within(lo, hi, ft.tol)
            .and(lp.fit_line(lo, hi, true)),
        (Curve::Circle { .. }, Curve::Circle { .. }) => lp
            .fit_circle(lo, hi, false)
            .filter(fits)
            .and(lp.fit_circle(lo, hi, true)),
        _ => None,
    };
    if let Some(curve) = joined {
        runs.remove(0);
        let l = runs.len() - 1;
        runs[l] = RunFit {
            curve,
            lo,
            hi,
            carrier: 0,
        };
    }
    runs
}

/// The loop with steps longer than `step` divided evenly, so that fits see every stretch.
pub(super) fn densified(pts: &[DVec2], step: f64) -> Vec<DVec2> {
    let n = pts.len();
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let (a, b) = (pts[i], pts[(i + 1) % n]);
        out.push(a);
        let k = ((b - a).length() / step).ceil();
        if k > 1.0 && k < 1e7 {
            let k = k as usize;
            for j in 1..k {
                out.push(a + (b - a) * (j as f64 / k as f64));
            }
        }
    }
    out
}

/// A moving average over five points along a closed loop (the points themselves when there
/// are fewer than eight).
pub(super) fn smoothed(pts: &[DVec2]) -> Vec<DVec2> {
    let n = pts.len();
    if n < 8 {
        return pts.to_vec();
    }
    (0..n)
        .map(|i| {
            (pts[(i + n - 2) % n]
                + pts[(i + n - 1) % n]
                + pts[i]
                + pts[(i + 1) % n]
                + pts[(i + 2) % n])
                / 5.0
        })
        .collect()
}
