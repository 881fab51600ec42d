//! The cut order: one phase per level and tool. Removing stone is the same in any order, so
//! the surface shows no order by itself; what it shows is which grooves cross which. A
//! shallower, narrower groove that crosses a deeper one's walls is taken as cut after it
//! (roughing, then the detail that cuts through the islands the first left), so the phases run
//! from the deepest and widest cut to the shallowest.

use super::tools::ToolFit;

/// A group's place in the order: its depth and its tool's width at that depth.
pub fn order(groups: &[(f64, ToolFit)]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..groups.len()).collect();
    idx.sort_by(|&a, &b| {
        let (da, ta) = groups[a];
        let (db, tb) = groups[b];
        db.total_cmp(&da)
            .then(tb.width(db).total_cmp(&ta.width(da)))
            .then(a.cmp(&b))
    });
    idx
}
