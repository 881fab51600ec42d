//! Matching with what it needs from around the search: the left side's symmetries (found by
//! matching it in itself, `symmetry`), the search (`matcher`) and the classes and canonical
//! order of what it found (`classes`). Here so that the search and the symmetries need not
//! import each other.

use super::classes::{order, Matches};
use super::group::{Group, Indeterminate};
use super::matcher::Search;
use super::symmetry::symmetries_in;
use crate::shape::Shape;

/// Every transformation in `group` that embeds `a` in `c`, in canonical order, with the
/// distinct subshape each gives.
pub fn find_matches(a: &Shape, c: &Shape, group: &Group) -> Result<Matches, Indeterminate> {
    let syms = symmetries_in(a, group);
    let search = Search::new(a, c, group, &syms)?;
    let found = search.run();
    Ok(order(found, &search.classes(), |it, roots| {
        search.transform(it, roots)
    }))
}
