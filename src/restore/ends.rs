//! Line ends at a corner: where two grooves of one level meet and one ends there (a polygon's
//! corner, a T), the floor along the ending one runs on inside the other groove. Where the
//! other runs on from the corner at an angle φ < 90° to the ending one's way out, its floor
//! reaches e/sin φ past the corner (e: how far past a line's end the tool's round end keeps the
//! floor at the level), not the e that an extent's end is pulled back by: such an end is
//! `e·(1/sin φ − 1)` too long (a hexagon's corner: 0.15·e). Where the carriers meet at that
//! distance from the read end, the end is put on the meeting point.

use super::grooves::Carrier;
use super::tools::Piece;

/// The line pieces' ends moved onto the corners they overrun; `overrun` is e, `tol` how far the
/// read end may be from where the corner puts it.
pub fn snap_corners(pieces: &mut [Piece], overrun: f64, tol: f64) {
    let others: Vec<Piece> = pieces.to_vec();
    for pc in pieces.iter_mut() {
        let Carrier::Line { d, .. } = pc.carrier else {
            continue;
        };
        let (mut lo, mut hi) = (pc.lo, pc.hi);
        for q in &others {
            if q.carrier.same(&pc.carrier, tol) {
                continue;
            }
            for x in pc.carrier.crossings(&q.carrier) {
                if !q.holds(x, tol) {
                    continue;
                }
                let t = pc.carrier.param(x);
                let excess = |out: glam::DVec2| {
                    // The ways the other groove runs on from the corner.
                    let v = q.carrier.tangent(x);
                    [v, -v]
                        .into_iter()
                        .filter(|&w| {
                            q.holds(x + w * overrun, 0.0)
                                && q.carrier.distance(x + w * overrun) < 0.5 * overrun.max(tol)
                        })
                        .filter(|&w| out.dot(w) > 0.0)
                        .map(|w| overrun * (1.0 / out.perp_dot(w).abs().max(0.3) - 1.0))
                        .fold(0.0f64, f64::max)
                };
                if ((pc.hi - excess(d)) - t).abs() <= tol {
                    hi = t;
                }
                if ((pc.lo + excess(-d)) - t).abs() <= tol {
                    lo = t;
                }
            }
        }
        if hi - lo > 2.0 * tol {
            (pc.lo, pc.hi) = (lo, hi);
        }
    }
}
