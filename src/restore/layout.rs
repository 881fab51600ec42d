//! Pieces of centre line gathered on their carriers: merged where they overlap, fused into
//! maximal lines and arcs; pairs of passes at a distance m from one line found and replaced by
//! the line.

use std::f64::consts::TAU;

use glam::DVec2;

use super::grooves::Carrier;
use super::input::HeightMap;
use super::tools::Piece;
use crate::shape::{Element, Shape};

/// Add a piece to a list, merged with a piece on the same carrier where their ranges meet.
pub fn add_piece(pieces: &mut Vec<Piece>, pc: Piece, tol: f64) {
    for q in pieces.iter_mut() {
        if !q.carrier.same(&pc.carrier, tol) {
            continue;
        }
        let (a, b) = range_on(&q.carrier, &pc);
        let slack = tol / q.carrier.speed();
        let overlaps = |lo: f64, hi: f64| a <= hi + slack && b >= lo - slack;
        let full = matches!(q.carrier, Carrier::Circle { .. });
        if full && (b - a >= TAU - 1e-9 || q.hi - q.lo >= TAU - 1e-9) {
            if b - a >= TAU - 1e-9 {
                q.lo = 0.0;
                q.hi = TAU;
            }
            return;
        }
        let shifts: &[f64] = if full { &[0.0, TAU, -TAU] } else { &[0.0] };
        for &s in shifts {
            if overlaps(q.lo + s, q.hi + s) {
                q.lo = q.lo.min(a - s);
                q.hi = q.hi.max(b - s);
                if full && q.hi - q.lo >= TAU - slack {
                    q.lo = 0.0;
                    q.hi = TAU;
                }
                return;
            }
        }
    }
    pieces.push(pc);
}

/// The range of `pc` in the parameters of `carrier` (the same carrier within a tolerance).
fn range_on(carrier: &Carrier, pc: &Piece) -> (f64, f64) {
    match (*carrier, pc.carrier) {
        (Carrier::Line { .. }, Carrier::Line { .. }) => {
            let (a, b) = (
                carrier.param(pc.carrier.at(pc.lo)),
                carrier.param(pc.carrier.at(pc.hi)),
            );
            (a.min(b), a.max(b))
        }
        (Carrier::Circle { c, .. }, Carrier::Circle { c: k, r }) => {
            if pc.hi - pc.lo >= TAU - 1e-9 {
                return (0.0, TAU);
            }
            let _ = (c, k, r);
            let a = carrier.param(pc.carrier.at(pc.lo));
            (a, a + (pc.hi - pc.lo))
        }
        _ => (pc.lo, pc.hi),
    }
}

/// The pieces as elements (segments, arcs, circles), in maximal form.
pub fn shape_of(pieces: &[Piece]) -> Shape {
    Shape::from_elements(pieces.iter().filter_map(element_of))
}

pub fn element_of(pc: &Piece) -> Option<Element> {
    match pc.carrier {
        Carrier::Line { .. } => Some(Element::segment(pc.carrier.at(pc.lo), pc.carrier.at(pc.hi))),
        Carrier::Circle { c, r } => {
            if pc.hi - pc.lo >= TAU - 1e-9 {
                Some(Element::circle(c, r))
            } else if pc.hi > pc.lo {
                let s = pc.lo.rem_euclid(TAU);
                Some(Element::arc(c, r, s, s + (pc.hi - pc.lo)))
            } else {
                None
            }
        }
    }
}

/// Pairs of pieces parallel (or concentric) at a distance between `near` and `far`, with the
/// uncut top between them: the two passes of an engraving at a distance m on both sides of
/// one line. Returns the lines (on the middle carrier, covering both), the distance m, and the
/// pieces that have no partner.
pub fn pairs_at_distance(
    hm: &HeightMap,
    pieces: &[Piece],
    near: f64,
    far: f64,
) -> (Vec<Piece>, f64, Vec<Piece>) {
    let mut used = vec![false; pieces.len()];
    let mut middles = Vec::new();
    let mut dists = Vec::new();
    let uncut = |q: DVec2| hm.z_at(q) > -0.05;
    for i in 0..pieces.len() {
        if used[i] {
            continue;
        }
        for j in i + 1..pieces.len() {
            if used[j] {
                continue;
            }
            let (a, b) = (pieces[i], pieces[j]);
            let found = match (a.carrier, b.carrier) {
                (Carrier::Line { p, d }, Carrier::Line { p: q, d: e })
                    if d.perp_dot(e).abs() < 0.01 =>
                {
                    let s = d.perp_dot(q - p);
                    let (u, v) = range_on(&a.carrier, &b);
                    let (lo, hi) = (a.lo.max(u), a.hi.min(v));
                    let short = (a.hi - a.lo).min(v - u);
                    let n = DVec2::new(-d.y, d.x);
                    if s.abs() >= near && s.abs() <= far && hi - lo >= 0.8 * short {
                        let mid = Carrier::Line {
                            p: p + n * (0.5 * s),
                            d,
                        };
                        let t = 0.5 * (lo + hi);
                        uncut(mid.at(t)).then_some((
                            Piece {
                                carrier: mid,
                                lo: a.lo.min(u),
                                hi: a.hi.max(v),
                            },
                            0.5 * s.abs(),
                        ))
                    } else {
                        None
                    }
                }
                (Carrier::Circle { c, r }, Carrier::Circle { c: k, r: s })
                    if (c - k).length() < (2.0 * hm.res).max(0.3) =>
                {
                    let dr = (r - s).abs();
                    let same_span = ((a.hi - a.lo) - (b.hi - b.lo)).abs() < 0.2 * (a.hi - a.lo);
                    let mid = Carrier::Circle {
                        c: 0.5 * (c + k),
                        r: 0.5 * (r + s),
                    };
                    (dr >= 2.0 * near
                        && dr <= 2.0 * far
                        && same_span
                        && uncut(mid.at(0.5 * (a.lo + a.hi))))
                    .then_some((
                        Piece {
                            carrier: mid,
                            lo: a.lo,
                            hi: a.hi,
                        },
                        0.5 * dr,
                    ))
                }
                _ => None,
            };
            if let Some((pc, m)) = found {
                used[i] = true;
                used[j] = true;
                middles.push(pc);
                dists.push(m);
                break;
            }
        }
    }
    let single: Vec<Piece> = (0..pieces.len())
        .filter(|&i| !used[i])
        .map(|i| pieces[i])
        .collect();
    let m = super::levels::median(&mut dists);
    (middles, m, single)
}
