//! What a match will cost, counted before it starts: matching a left side with many elements
//! against a design with many carriers grows as their product, and the design's registration
//! points as the square of its carriers.

use crate::shape::Shape;

/// The most work one match may take (see [`match_work`]).
pub const MAX_MATCH_WORK: u64 = 2_000_000_000;

/// An upper bound on the work of matching `lhs` in `design`: the design's registration points
/// (every pair of carriers meets at most twice; centres; points) times the left side's
/// elements, each of which a candidate is checked against.
pub fn match_work(lhs: &Shape, design: &Shape) -> u64 {
    let carriers = (design.lines().len() + design.circles().len()) as u64;
    let registration = carriers
        .saturating_mul(carriers.saturating_sub(1))
        .saturating_add((design.circles().len() + design.points().len()) as u64)
        .saturating_add(1);
    let needs = (lhs.lines().len() + lhs.circles().len() + lhs.points().len()) as u64 + 1;
    registration.saturating_mul(needs)
}

/// `Err` with a message when a match would take more than [`MAX_MATCH_WORK`].
pub fn check(lhs: &Shape, design: &Shape) -> Result<u64, String> {
    let work = match_work(lhs, design);
    if work > MAX_MATCH_WORK {
        return Err(format!(
            "matching a left side of {} in a design of {} would try about {work:.1e} candidates, more than the {MAX_MATCH_WORK:.0e} allowed",
            lhs.summary(),
            design.summary(),
            work = work as f64,
            MAX_MATCH_WORK = MAX_MATCH_WORK as f64,
        ));
    }
    Ok(work)
}
