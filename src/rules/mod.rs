//! Shape rules `lhs => rhs`: emergent subshape matching, application, derivations.

pub mod budget;
mod classes;
mod find;
mod frame;
pub mod group;
pub mod index;
pub mod matcher;
pub mod planes;
pub mod registration;
pub mod symmetry;

pub use classes::Matches;
pub use find::find_matches;
pub use group::{Group, GroupKind, Indeterminate};
pub use matcher::check_determinate;
pub use planes::{
    apply_plane_once, apply_plane_parallel, check_plane_determinate, find_plane_matches,
};
pub use symmetry::{results_per_subshape, symmetries_in};

use crate::geom::Similarity;
use crate::shape::Shape;

/// `C' = (C − t(lhs)) + t(rhs)`: one application of a rule under `t`.
pub fn apply_once(c: &Shape, lhs: &Shape, rhs: &Shape, t: &Similarity) -> Shape {
    c.difference(&lhs.transform(t)).sum(&rhs.transform(t))
}

/// All matches at once on the same `C`: `C − Σ t(lhs) + Σ t(rhs)`.
pub fn apply_parallel(c: &Shape, lhs: &Shape, rhs: &Shape, ts: &[Similarity]) -> Shape {
    let mut removed = Vec::new();
    let mut added = Vec::new();
    for t in ts {
        removed.extend(lhs.transform(t).elements());
        added.extend(rhs.transform(t).elements());
    }
    c.difference(&Shape::from_elements(removed))
        .sum(&Shape::from_elements(added))
}
