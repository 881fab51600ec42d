//! Passes at a distance m on both sides of a line, read back as the line (carving rule 9's
//! "engraving at a particular distance", §4.3 and §5.1).
//!
//! An engraving at distance m cuts two passes, offsets of the line at ±m; the line itself stays
//! on the uncut top between them. Where the lines of a layout meet at a corner, the inner
//! passes meet short of it and the outer ones turn round it on an arc of radius m. So:
//! 1. candidates: pairs of parallel pieces (or concentric arcs) 2m apart with the uncut top
//!    along most of the middle between them;
//! 2. m: the candidates' median; those far from it dropped (two passes of different lines);
//! 3. the lines: candidates on one middle carrier gathered (a pass found in fragments), each
//!    pass in one line only, longest overlaps first; a line runs over both passes' extents;
//! 4. what is left: the turns round corners (arcs of radius m about a line's end) and
//!    fragments lying on a line's passes go; the rest stays engraved on the line;
//! 5. lines whose ends meet are snapped to their carriers' crossing, so the restored layout is
//!    joined where the original's was and its offsets turn the same corners.

use glam::DVec2;

use super::grooves::Carrier;
use super::input::HeightMap;
use super::layout::range_on;
use super::levels::median;
use super::tools::Piece;

/// The lines found between passes, their distance m, and the pieces engraved on their line.
pub struct Passes {
    pub lines: Vec<Piece>,
    pub m: f64,
    pub rest: Vec<Piece>,
}

/// A pair of pieces read as the two passes of one line.
struct Candidate {
    i: usize,
    j: usize,
    middle: Piece,
    m: f64,
    overlap: f64,
}

/// The least share of the middle between two passes that must be uncut top (lines crossing it
/// cut the rest).
const UNCUT_SHARE: f64 = 0.6;

/// Read pairs of passes `near`..`far` from their line (m) as lines engraved at distance m;
/// `half` is half a groove's width, `tol` the restoration's length tolerance.
pub fn lines_between(
    hm: &HeightMap,
    pieces: &[Piece],
    (near, far): (f64, f64),
    half: f64,
    tol: f64,
) -> Passes {
    let mut cands = candidates(hm, pieces, near, far, tol);
    let none = || Passes {
        lines: Vec::new(),
        m: 0.0,
        rest: pieces.to_vec(),
    };
    if cands.is_empty() {
        return none();
    }
    let mut ms: Vec<f64> = cands.iter().map(|c| c.m).collect();
    let m = median(&mut ms);
    let slack = (0.5 * tol).max(0.1 * m);
    cands.retain(|c| (c.m - m).abs() <= slack);
    cands.sort_by(|a, b| {
        b.overlap
            .total_cmp(&a.overlap)
            .then(a.i.cmp(&b.i))
            .then(a.j.cmp(&b.j))
    });
    // Each pass belongs to one line; fragments of a pass may pair on the same line.
    let mut owner: Vec<Option<usize>> = vec![None; pieces.len()];
    let mut lines: Vec<Piece> = Vec::new();
    for c in &cands {
        // One line of the layout: the same carrier and ranges that meet (collinear lines of a
        // layout are apart by more than their passes' turns).
        let k = lines.iter().position(|l| {
            l.carrier.same(&c.middle.carrier, tol) && {
                let (u, v) = range_on(&l.carrier, &c.middle);
                u <= l.hi + tol && v >= l.lo - tol
            }
        });
        let free = |p: usize| owner[p].is_none() || owner[p] == k;
        if !free(c.i) || !free(c.j) {
            continue;
        }
        let k = match k {
            Some(k) => {
                widen(&mut lines[k], &c.middle);
                k
            }
            None => {
                lines.push(c.middle);
                lines.len() - 1
            }
        };
        owner[c.i] = Some(k);
        owner[c.j] = Some(k);
    }
    if lines.is_empty() {
        return none();
    }
    // Corners first: a turn is told by its centre on a line's end.
    snap_corners(&mut lines, m, tol);
    let unowned: Vec<Piece> = (0..pieces.len())
        .filter(|&p| owner[p].is_none())
        .map(|p| pieces[p])
        .collect();
    let rest = not_passes(&unowned, &lines, m, half, tol);
    Passes { lines, m, rest }
}

/// Every pair of pieces that could be the two passes of one line.
fn candidates(hm: &HeightMap, pieces: &[Piece], near: f64, far: f64, tol: f64) -> Vec<Candidate> {
    let mut out = Vec::new();
    for i in 0..pieces.len() {
        for j in i + 1..pieces.len() {
            if let Some((middle, m, overlap)) = pair(hm, &pieces[i], &pieces[j], near, far, tol) {
                out.push(Candidate {
                    i,
                    j,
                    middle,
                    m,
                    overlap,
                });
            }
        }
    }
    out
}

/// The middle of two pieces, if they are passes at `near`..`far` on both sides of it with the
/// top uncut between them: the middle piece over both, m, and the length they share.
fn pair(
    hm: &HeightMap,
    a: &Piece,
    b: &Piece,
    near: f64,
    far: f64,
    tol: f64,
) -> Option<(Piece, f64, f64)> {
    match (a.carrier, b.carrier) {
        (Carrier::Line { p, d }, Carrier::Line { p: q, d: e }) if d.perp_dot(e).abs() < 0.01 => {
            let s = d.perp_dot(q - p);
            let m = 0.5 * s.abs();
            if m < near || m > far {
                return None;
            }
            let (u, v) = range_on(&a.carrier, b);
            let (lo, hi) = (a.lo.max(u), a.hi.min(v));
            if hi - lo < 2.0 * m.max(tol) {
                return None;
            }
            let n = DVec2::new(-d.y, d.x);
            let carrier = Carrier::Line {
                p: p + n * (0.5 * s),
                d,
            };
            uncut_along(hm, &carrier, lo, hi).then_some((
                Piece {
                    carrier,
                    lo: a.lo.min(u),
                    hi: a.hi.max(v),
                },
                m,
                hi - lo,
            ))
        }
        (Carrier::Circle { c, r }, Carrier::Circle { c: k, r: s }) if (c - k).length() < tol => {
            let m = 0.5 * (r - s).abs();
            let (a_len, b_len) = (a.hi - a.lo, b.hi - b.lo);
            let same_span = (a_len - b_len).abs() < 0.2 * a_len;
            if m < near || m > far || !same_span {
                return None;
            }
            let carrier = Carrier::Circle {
                c: 0.5 * (c + k),
                r: 0.5 * (r + s),
            };
            let len = a_len.min(b_len) * 0.5 * (r + s);
            uncut_along(hm, &carrier, a.lo, a.hi).then_some((
                Piece {
                    carrier,
                    lo: a.lo,
                    hi: a.hi,
                },
                m,
                len,
            ))
        }
        _ => None,
    }
}

/// Whether most of the known surface along `carrier` from `lo` to `hi` is the uncut top.
fn uncut_along(hm: &HeightMap, carrier: &Carrier, lo: f64, hi: f64) -> bool {
    let step = hm.res / carrier.speed();
    let n = (((hi - lo) / step).ceil() as usize).clamp(1, 100_000);
    let (mut known, mut top) = (0usize, 0usize);
    for k in 0..=n {
        let z = hm.z_at(carrier.at(lo + (hi - lo) * k as f64 / n as f64));
        if z.is_finite() {
            known += 1;
            if z > -0.05 {
                top += 1;
            }
        }
    }
    known > 0 && top as f64 >= UNCUT_SHARE * known as f64
}

/// Widen `line` to cover `more`, a piece on the same carrier.
fn widen(line: &mut Piece, more: &Piece) {
    let (u, v) = range_on(&line.carrier, more);
    line.lo = line.lo.min(u);
    line.hi = line.hi.max(v);
}

/// The ends of a line piece.
fn ends(pc: &Piece) -> [DVec2; 2] {
    [pc.carrier.at(pc.lo), pc.carrier.at(pc.hi)]
}

/// The pieces that are not the passes of `lines` (turns round their corners, fragments on
/// their passes): after completion, a pass whose partner was in a missing part, left over
/// when the lines were read, lies on the passes of a line that a turned copy brought.
pub fn not_passes(pieces: &[Piece], lines: &[Piece], m: f64, half: f64, tol: f64) -> Vec<Piece> {
    pieces
        .iter()
        .copied()
        .filter(|pc| !is_turn(pc, lines, m, tol) && !on_passes(pc, lines, m, half, tol))
        .collect()
}

/// An outer pass turning round a corner: an arc of radius m about a line's end.
fn is_turn(pc: &Piece, lines: &[Piece], m: f64, tol: f64) -> bool {
    let Carrier::Circle { c, r } = pc.carrier else {
        return false;
    };
    (r - m).abs() <= tol
        && lines
            .iter()
            .filter(|l| matches!(l.carrier, Carrier::Line { .. }))
            .any(|l| ends(l).iter().any(|e| (*e - c).length() <= 2.0 * tol))
}

/// A piece inside the grooves of the found lines' passes (half their width `half` each side)
/// along nearly all of it: a fragment of a pass, or a carrier that wanders across passes.
fn on_passes(pc: &Piece, lines: &[Piece], m: f64, half: f64, tol: f64) -> bool {
    let len = (pc.hi - pc.lo) * pc.carrier.speed();
    let n = (len.ceil() as usize).clamp(2, 10_000);
    let inside = |q: DVec2| {
        lines.iter().any(|l| {
            matches!(l.carrier, Carrier::Line { .. })
                && (l.carrier.distance(q) - m).abs() <= half + 0.5 * tol
                && {
                    let t = l.carrier.param(q);
                    t >= l.lo - m - half && t <= l.hi + m + half
                }
        })
    };
    let covered = (0..=n)
        .filter(|&k| inside(pc.carrier.at(pc.lo + (pc.hi - pc.lo) * k as f64 / n as f64)))
        .count();
    covered as f64 >= 0.9 * (n + 1) as f64
}

/// Join lines whose ends meet near a corner at their carriers' crossing: the inner passes stop
/// short of a corner and the outer ones reach it, so the ends read from them differ by up to
/// about m.
pub fn snap_corners(lines: &mut [Piece], m: f64, tol: f64) {
    let reach = m + 2.0 * tol;
    for a in 0..lines.len() {
        for b in a + 1..lines.len() {
            let (Carrier::Line { p, d }, Carrier::Line { p: q, d: e }) =
                (lines[a].carrier, lines[b].carrier)
            else {
                continue;
            };
            let cross = d.perp_dot(e);
            if cross.abs() < 0.05 {
                continue;
            }
            // The crossing of the two carriers.
            let t = (q - p).perp_dot(e) / cross;
            let x = p + d * t;
            let near_end = |pc: &Piece| -> Option<bool> {
                let [lo, hi] = ends(pc);
                if (lo - x).length() <= reach {
                    Some(false)
                } else if (hi - x).length() <= reach {
                    Some(true)
                } else {
                    None
                }
            };
            let (Some(ha), Some(hb)) = (near_end(&lines[a]), near_end(&lines[b])) else {
                continue;
            };
            for (k, high) in [(a, ha), (b, hb)] {
                let s = lines[k].carrier.param(x);
                if high {
                    lines[k].hi = s;
                } else {
                    lines[k].lo = s;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(p: DVec2, d: DVec2, lo: f64, hi: f64) -> Piece {
        Piece {
            carrier: Carrier::Line { p, d },
            lo,
            hi,
        }
    }

    #[test]
    fn two_lines_meeting_at_a_corner_are_snapped_to_it() {
        // A horizontal line ending 1 mm short of (10, 0) and a vertical one 1 mm past it.
        let mut ls = vec![
            line(DVec2::ZERO, DVec2::X, 0.0, 9.0),
            line(DVec2::new(10.0, 0.0), DVec2::Y, -1.0, 10.0),
        ];
        snap_corners(&mut ls, 2.0, 0.5);
        assert!((ls[0].hi - 10.0).abs() < 1e-9);
        assert!(ls[1].lo.abs() < 1e-9);
    }

    #[test]
    fn an_end_far_from_the_crossing_is_left() {
        let mut ls = vec![
            line(DVec2::ZERO, DVec2::X, 0.0, 5.0),
            line(DVec2::new(10.0, 0.0), DVec2::Y, -1.0, 10.0),
        ];
        snap_corners(&mut ls, 2.0, 0.5);
        assert_eq!(ls[0].hi, 5.0);
        assert_eq!(ls[1].lo, -1.0);
    }
}
