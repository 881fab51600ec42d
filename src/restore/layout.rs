//! Pieces of centre line gathered on their carriers: merged where they overlap, fused into
//! maximal lines and arcs.

use std::f64::consts::TAU;

use super::grooves::Carrier;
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

/// The pieces with every two on one carrier whose ranges meet made one: adding a piece can
/// widen one so far that it meets another already there.
pub fn merged(pieces: Vec<Piece>, tol: f64) -> Vec<Piece> {
    let mut cur = pieces;
    loop {
        let mut out = Vec::with_capacity(cur.len());
        for pc in &cur {
            add_piece(&mut out, *pc, tol);
        }
        if out.len() == cur.len() {
            return out;
        }
        cur = out;
    }
}

/// The range of `pc` in the parameters of `carrier` (the same carrier within a tolerance).
pub(super) fn range_on(carrier: &Carrier, pc: &Piece) -> (f64, f64) {
    match (*carrier, pc.carrier) {
        (Carrier::Line { .. }, Carrier::Line { .. }) => {
            let (a, b) = (
                carrier.param(pc.carrier.at(pc.lo)),
                carrier.param(pc.carrier.at(pc.hi)),
            );
            (a.min(b), a.max(b))
        }
        (Carrier::Circle { .. }, Carrier::Circle { .. }) => {
            if pc.hi - pc.lo >= TAU - 1e-9 {
                return (0.0, TAU);
            }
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
