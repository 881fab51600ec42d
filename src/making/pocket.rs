//! A pocket's passes planned at a stepover: what `pocket` does when it is called, and again
//! when the job settles an operation whose stepover the program left to the stone's material
//! or the tool's library.

use super::carve::{self, TooMany};
use super::paths::Path;
use super::planes::Part;

/// What a pocket needs to be planned again at another stepover.
#[derive(Debug, Clone)]
pub struct PocketPlan {
    pub parts: Vec<Part>,
    /// "offset", "spiral", "zigzag" or "linear".
    pub pattern: String,
    /// The passes' angle for zigzag and linear pockets, radians.
    pub angle: f64,
}

/// The pocket's paths at `step` with a tool of radius `r`, and the parts too narrow for the
/// tool (by index); `notes` gets what the caps left out. Counted before anything is made.
pub fn plan(
    p: &PocketPlan,
    r: f64,
    step: f64,
    notes: &mut Vec<String>,
) -> Result<(Vec<Path>, Vec<usize>), TooMany> {
    let mut paths = Vec::new();
    let mut skipped = Vec::new();
    for (k, part) in p.parts.iter().enumerate() {
        let l = &part.outer;
        if matches!(p.pattern.as_str(), "offset" | "spiral") {
            carve::check_rings(l, r, step)?;
        } else {
            carve::check_lines(l, step)?;
        }
        let planned = match p.pattern.as_str() {
            "offset" => part.pocket_rings(r, step, notes),
            "spiral" => part.pocket_spiral(r, step, notes),
            _ => part.pocket_lines(r, step, p.angle, notes),
        };
        match planned {
            Some(rings) => paths.extend(rings),
            None => skipped.push(k),
        }
    }
    Ok((paths, skipped))
}
