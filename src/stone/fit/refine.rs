//! Pass 3 of the module notes: short runs given to their neighbours, breaks moved to where
//! the lines on either side fit best, final fits of every run.

use super::*;

/// Steps a break may move each way when refined, and the longest run (in steps) that may be
/// given away to its neighbours.
pub(super) const BREAK_WINDOW: usize = 8;
pub(super) const SHORT_RUN: usize = 32;
/// A short run is given away when its neighbours take its points within this many tolerances
/// (the tip of a sharp corner is cut off by up to half a column from each side).
pub(super) const ABSORB: f64 = 1.5;

/// Refine the runs: drop short runs whose points the neighbouring curves can take within the
/// tolerance (a staircase at a sharp corner reads as a tiny chamfer), then move every break to
/// where the two refitted curves on either side leave the least sum of squared distances.
/// A line that ran on into a tangent arc within the tolerance gives those points back, so an
/// arc is fitted to arc points only. Finally every run is refitted leaving out its end steps.
pub(super) fn refine_runs(lp: &mut Loop, ft: &FitTol) {
    let n = lp.n();
    // Short runs.
    let mut k = 0;
    while lp.runs.len() >= 3 && k < lp.runs.len() {
        let q = lp.runs.len();
        let run = lp.runs[k];
        if run.hi - run.lo > SHORT_RUN {
            k += 1;
            continue;
        }
        let (p, nx) = ((k + q - 1) % q, (k + 1) % q);
        let (prev, next) = (lp.runs[p], lp.runs[nx]);
        // In prev's numbering: run starts at prev.hi, next starts at prev.hi + run length.
        let start = prev.hi;
        let len = run.hi - run.lo;
        let next_len = next.hi - next.lo;
        let mut best: Option<(f64, usize, Curve, Curve)> = None;
        for t in 0..=len {
            let b = start + t;
            let (Some((c1, e1)), Some((c2, e2))) = (
                lp.refit_cost(&prev.curve, prev.lo, b, ABSORB * ft.tol),
                lp.refit_cost(&next.curve, b, start + len + next_len, ABSORB * ft.tol),
            ) else {
                continue;
            };
            if best.as_ref().is_none_or(|x| e1 + e2 < x.0) {
                best = Some((e1 + e2, t, c1, c2));
            }
        }
        match best {
            Some((_, t, c1, c2)) => {
                let b = start + t;
                lp.runs[p].hi = b;
                lp.runs[p].curve = c1;
                let nlo = b % n;
                lp.runs[nx].lo = nlo;
                lp.runs[nx].hi = nlo + (start + len + next_len - b);
                lp.runs[nx].curve = c2;
                lp.runs.remove(k);
                // The removal renumbers; look again from the start of what changed.
                k = k.saturating_sub(1);
            }
            None => k += 1,
        }
    }
    // Breaks.
    let q = lp.runs.len();
    if q >= 2 {
        for _ in 0..4 {
            let mut moved = false;
            for i in 0..q {
                let p = (i + q - 1) % q;
                let (prev, next) = (lp.runs[p], lp.runs[i]);
                // Only between lines: moving the break between a line and an arc by least
                // squares starves the arc (fewer points always fit a circle better), and the
                // round corners are refitted as fillets later anyway.
                if !matches!(
                    (prev.curve, next.curve),
                    (Curve::Line { .. }, Curve::Line { .. })
                ) {
                    continue;
                }
                let (l1, l2) = (prev.hi - prev.lo, next.hi - next.lo);
                let back = BREAK_WINDOW.min(l1 / 2).min(l1.saturating_sub(2));
                let fwd = BREAK_WINDOW.min(l2 / 2).min(l2.saturating_sub(2));
                if back + fwd == 0 {
                    continue;
                }
                let at = prev.hi; // the break, in prev's numbering
                let mut best: Option<(f64, usize, Curve, Curve)> = None;
                for t in 0..=back + fwd {
                    let b = at - back + t;
                    let (Some((c1, e1)), Some((c2, e2))) = (
                        lp.line_and_residual(prev.lo, b),
                        lp.line_and_residual(b, at + l2),
                    ) else {
                        continue;
                    };
                    let better = match &best {
                        None => true,
                        Some(x) => {
                            e1 + e2 < x.0 * (1.0 - 1e-12)
                                || (e1 + e2 <= x.0 * (1.0 + 1e-12)
                                    && t.abs_diff(back) < x.1.abs_diff(back))
                        }
                    };
                    if better {
                        best = Some((e1 + e2, t, c1, c2));
                    }
                }
                let Some((_, t, c1, c2)) = best else { continue };
                if t != back {
                    moved = true;
                }
                let b = at - back + t;
                lp.runs[p].hi = b;
                lp.runs[p].curve = c1;
                let nlo = b % n;
                lp.runs[i].lo = nlo;
                lp.runs[i].hi = nlo + (at + l2 - b);
                lp.runs[i].curve = c2;
            }
            if !moved {
                break;
            }
        }
    }
    for i in 0..lp.runs.len() {
        let r = lp.runs[i];
        let refit = match r.curve {
            Curve::Line { .. } => lp.fit_line(r.lo, r.hi, true),
            Curve::Circle { .. } => lp.fit_circle(r.lo, r.hi, true).filter(|c| match c {
                Curve::Circle { c, r: rad } => arc_enough(*rad, lp.sweep_about(*c, r.lo, r.hi), ft),
                _ => false,
            }),
        };
        // An arc refitted too flat to be one becomes a line.
        let refit = refit.or_else(|| lp.fit_line(r.lo, r.hi, true));
        if let Some(c) = refit {
            lp.runs[i].curve = c;
        }
    }
}
