//! The symmetries of a left side, and whether a rule's right side shares them.

pub use super::classes::Symmetry;
use super::group::Group;
use super::matcher::embeddings;
use super::registration::{registration, PointLookup};
use crate::geom::tol::REL;
use crate::geom::Similarity;
use crate::shape::Shape;

/// The symmetries of `a` within `group`, the identity left out: its embeddings in itself that
/// keep its size (so `s(A) ≤ A` is `s(A) = A`), checked once more as shapes.
pub fn symmetries_in(a: &Shape, group: &Group) -> Vec<Symmetry> {
    let Ok(found) = embeddings(a, a, group) else {
        return Vec::new();
    };
    let ta = a.tol();
    let reg = registration(a, &ta);
    let lookup = PointLookup::new(&reg, &ta);
    let identity = |s: &Similarity| {
        reg.points
            .iter()
            .all(|p| (s.apply(p.pos) - p.pos).length() <= 4.0 * ta.eps)
            && !s.is_reflection()
            && (s.m - glam::DMat2::IDENTITY)
                .to_cols_array()
                .iter()
                .all(|x| x.abs() <= 4.0 * REL)
    };
    let mut out: Vec<Symmetry> = Vec::new();
    for s in found {
        if (s.det().abs() - 1.0).abs() > 4.0 * REL || identity(&s) {
            continue;
        }
        if !a.transform(&s).same_as(a) {
            continue;
        }
        let perm: Option<Vec<usize>> = reg
            .points
            .iter()
            .map(|p| lookup.find(s.apply(p.pos)).map(|i| i as usize))
            .collect();
        out.push(Symmetry { s, perm });
    }
    out
}

/// How many different right sides one subshape can give: the images of `rhs` under the
/// symmetries of `lhs` (and the identity), counted as shapes.
pub fn results_per_subshape(lhs: &Shape, rhs: &Shape, group: &Group) -> usize {
    // Compared at the rule's size: the left side rides along under a label of its own (labels
    // never fuse), so a right side of one point is not compared at a point's tolerance.
    let scale = lhs.with_label(Some("\u{0}left side".into()));
    let mut distinct: Vec<Shape> = vec![rhs.sum(&scale)];
    for sym in symmetries_in(lhs, group) {
        let image = rhs.transform(&sym.s).sum(&scale);
        if !distinct.iter().any(|d| d.same_as(&image)) {
            distinct.push(image);
        }
    }
    distinct.len()
}
