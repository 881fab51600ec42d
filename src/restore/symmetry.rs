//! The layout's rotational symmetry, read where the stone is there, and the layout completed
//! by it across the missing parts.

use std::f64::consts::TAU;

use glam::DVec2;

use super::grooves::Carrier;
use super::input::HeightMap;
use super::tools::Piece;

/// A rotation the layout has: n-fold about `centre`, with the share of the tested points that
/// it maps onto the layout.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Symmetry {
    pub centre: DVec2,
    pub n: usize,
    pub support: f64,
    pub tested: usize,
}

fn rotate(v: DVec2, a: f64) -> DVec2 {
    let (s, c) = a.sin_cos();
    DVec2::new(c * v.x - s * v.y, s * v.x + c * v.y)
}

/// The piece turned by `a` about `o`.
pub fn rotated(pc: &Piece, o: DVec2, a: f64) -> Piece {
    match pc.carrier {
        Carrier::Line { p, d } => Piece {
            carrier: Carrier::Line {
                p: o + rotate(p - o, a),
                d: rotate(d, a),
            },
            lo: pc.lo,
            hi: pc.hi,
        },
        Carrier::Circle { c, r } => {
            let full = pc.hi - pc.lo >= TAU - 1e-9;
            Piece {
                carrier: Carrier::Circle {
                    c: o + rotate(c - o, a),
                    r,
                },
                lo: if full { 0.0 } else { pc.lo + a },
                hi: if full { TAU } else { pc.hi + a },
            }
        }
    }
}

fn on_pieces(pieces: &[Piece], q: DVec2, tol: f64) -> bool {
    pieces.iter().any(|pc| {
        if pc.carrier.distance(q) > tol {
            return false;
        }
        let t = pc.carrier.param(q);
        let slack = tol / pc.carrier.speed();
        [t, t + TAU, t - TAU]
            .iter()
            .take(if matches!(pc.carrier, Carrier::Circle { .. }) {
                3
            } else {
                1
            })
            .any(|&u| u >= pc.lo - slack && u <= pc.hi + slack)
    })
}

/// The highest n-fold rotation (of 12, 8, 6, 4, 3, 2) about one of `centres` that maps at
/// least 90 % of the visible points of the pieces (every millimetre) onto visible pieces.
pub fn find(hm: &HeightMap, pieces: &[Piece], centres: &[DVec2], tol: f64) -> Option<Symmetry> {
    let mut samples = Vec::new();
    for pc in pieces {
        let len = (pc.hi - pc.lo) * pc.carrier.speed();
        let k = (len.floor() as usize).max(1);
        for j in 0..=k {
            samples.push(pc.carrier.at(pc.lo + (pc.hi - pc.lo) * j as f64 / k as f64));
        }
    }
    let margin = 2.0 * tol;
    let visible = |q: DVec2| {
        q.x > margin
            && q.y > margin
            && q.x < hm.width() - margin
            && q.y < hm.depth() - margin
            && !hm.missing_near(q)
    };
    for n in [12usize, 8, 6, 4, 3, 2] {
        for &o in centres {
            let (mut tested, mut matched) = (0usize, 0usize);
            for &p in &samples {
                if !visible(p) {
                    continue;
                }
                for k in 1..n {
                    let q = o + rotate(p - o, TAU * k as f64 / n as f64);
                    if !visible(q) {
                        continue;
                    }
                    tested += 1;
                    if on_pieces(pieces, q, tol) {
                        matched += 1;
                    }
                }
            }
            let support = matched as f64 / tested.max(1) as f64;
            if tested >= 50 && support >= 0.9 {
                return Some(Symmetry {
                    centre: o,
                    n,
                    support,
                    tested,
                });
            }
        }
    }
    None
}

/// The pieces with their turned copies under the symmetry, merged on their carriers.
pub fn complete(pieces: &[Piece], sym: &Symmetry, tol: f64) -> Vec<Piece> {
    let mut out: Vec<Piece> = pieces.to_vec();
    for pc in pieces {
        for k in 1..sym.n {
            let r = rotated(pc, sym.centre, TAU * k as f64 / sym.n as f64);
            super::layout::add_piece(&mut out, r, tol);
        }
    }
    super::layout::merged(out, tol)
}

/// Pieces on one line carrier joined across a gap that the stone does not show anywhere: the
/// gap's points missing, and so are their turned copies under the symmetry when there is one.
/// Completion brings a line up to the edge of a missing part from its turned copies; where the
/// missing part covers the same stretch in every copy (the centre of the rotation, say), or
/// where there is no symmetry to tell, a line that reaches the missing part from both sides
/// runs on across it. Where any copy of the gap shows, that copy says whether the line runs
/// on (its piece is there) or stops (it is not).
pub fn close_gaps(pieces: &mut Vec<Piece>, hm: &HeightMap, sym: Option<&Symmetry>, tol: f64) {
    let (n, centre) = sym.map_or((1, DVec2::ZERO), |s| (s.n, s.centre));
    let unseen = |q: DVec2| {
        (0..n).all(|k| {
            let r = centre + rotate(q - centre, TAU * k as f64 / n as f64);
            hm.missing_near(r)
        })
    };
    let mut k = 0;
    while k < pieces.len() {
        if !matches!(pieces[k].carrier, Carrier::Line { .. }) {
            k += 1;
            continue;
        }
        let carrier = pieces[k].carrier;
        let speed = carrier.speed();
        let hi = pieces[k].hi;
        // A piece after k's end on its carrier, across a gap that no copy shows.
        let next = (0..pieces.len()).find_map(|j| {
            if j == k || !carrier.same(&pieces[j].carrier, tol) {
                return None;
            }
            let (a, b) = super::layout::range_on(&carrier, &pieces[j]);
            if a <= hi {
                return None;
            }
            let (g0, g1) = (hi + tol / speed, a - tol / speed);
            let n = ((g1 - g0) * speed / (0.5 * hm.res)).ceil().max(1.0) as usize;
            let unseen_gap = g1 <= g0
                || (0..=n).all(|i| unseen(carrier.at(g0 + (g1 - g0) * i as f64 / n as f64)));
            unseen_gap.then_some((j, b))
        });
        match next {
            // k runs on to j's end; k is tried again, for the piece after that.
            Some((j, b)) => {
                pieces[k].hi = b;
                pieces.remove(j);
                if j < k {
                    k -= 1;
                }
            }
            None => k += 1,
        }
    }
}
