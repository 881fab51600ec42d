//! The job that completes a broken stone (§6: restoration by the knowledge of the making).
//!
//! The restored job remakes the whole stone. On the stone as found, with its broken part made
//! good by a new piece, what is left to cut is where the job reaches the missing columns: any
//! other move of the same making runs where the stone is already carved and cuts air. So the
//! completion is the job's cutting moves that pass within the tool's radius (and a margin) of a
//! missing column, straight ones cut back to their stretches that do, each run of them entered
//! from and left to the safe height, down into the new piece the way the job enters its cuts
//! (a ramp or a helix at its angle, as the block's rule says; a plunge for V-bits and drills).

use glam::{DVec2, DVec3};

use super::input::HeightMap;
use crate::making::carve::{self, Entry};
use crate::toolpath::ir::{Block, Move, Toolpath};

/// How far beyond a tool's reach of a missing column its moves are kept (mm): the new piece is
/// set in by hand, so its joint is cut over.
pub const MARGIN: f64 = 1.0;

/// The completion of `job` over the missing columns of `seen`, `margin` mm beyond the tool's
/// reach; `None` when nothing is missing or no move reaches it.
pub fn completion(job: &Toolpath, seen: &HeightMap, margin: f64) -> Option<Toolpath> {
    if seen.missing_fraction() == 0.0 {
        return None;
    }
    let mut blocks = Vec::new();
    let mut at = DVec3::new(0.0, 0.0, job.safe_z);
    // One mask per tool: a job's blocks mostly share a few.
    let mut masks: Vec<(usize, Vec<bool>)> = Vec::new();
    for b in &job.blocks {
        if !masks.iter().any(|(t, _)| *t == b.tool) {
            let radius = job.tools.get(b.tool).map_or(0.0, |t| 0.5 * t.diameter);
            let missing = seen.z.iter().map(|z| z.is_nan()).collect();
            masks.push((b.tool, super::mask::grown(seen, missing, radius + margin)));
        }
        let Some((_, near)) = masks.iter().find(|(t, _)| *t == b.tool) else {
            continue;
        };
        let reaches = |p: DVec3| {
            seen.column_at(p.truncate())
                .is_some_and(|(ix, iy)| near[seen.index(ix, iy)])
        };
        let mut pen = Pen {
            moves: Vec::new(),
            open: false,
            safe_z: job.safe_z,
            entry: Entry::in_rule(&b.rule),
        };
        let step = 0.5 * seen.res;
        for m in &b.moves {
            let from = at;
            at = m.end();
            let cuts = !matches!(m, Move::Rapid(_)) && (from.z < 0.0 || at.z < 0.0);
            let kept = match m {
                _ if !cuts => Vec::new(),
                // A straight move is cut back to the stretches that reach the missing part.
                Move::Linear(to) => stretches(from, *to, step, &reaches),
                _ => {
                    let near = m
                        .points_from(from, |p| (p.length() / step).ceil() as usize)
                        .into_iter()
                        .any(reaches);
                    if near {
                        vec![(0.0, 1.0)]
                    } else {
                        Vec::new()
                    }
                }
            };
            for &(s, e) in &kept {
                let (a, b) = (from.lerp(at, s), from.lerp(at, e));
                if !(pen.open && s == 0.0) {
                    pen.lift(from);
                    let bulge = match *m {
                        Move::Arc { center, ccw, .. } if (s, e) == (0.0, 1.0) => {
                            bulge_of(from.truncate(), at.truncate(), center, ccw)
                        }
                        _ => 0.0,
                    };
                    pen.enter(&[(a.truncate(), bulge), (b.truncate(), 0.0)], a.z);
                }
                pen.moves.push(if (s, e) == (0.0, 1.0) {
                    *m
                } else {
                    Move::Linear(b)
                });
                if e < 1.0 {
                    pen.lift(b);
                }
            }
            if kept.is_empty() {
                pen.lift(from);
            }
        }
        pen.lift(at);
        let moves = pen.moves;
        if !moves.is_empty() {
            blocks.push(Block {
                moves,
                rule: format!("{} (where the stone is missing)", b.rule),
                ..b.clone()
            });
        }
    }
    (!blocks.is_empty()).then(|| Toolpath {
        blocks,
        ..job.clone()
    })
}

/// The bulge (tan of a quarter of the signed sweep) of the arc from `a` to `b` about `c`.
fn bulge_of(a: DVec2, b: DVec2, c: DVec2, ccw: bool) -> f64 {
    let (u, v) = (a - c, b - c);
    let mut sweep = u.perp_dot(v).atan2(u.dot(v));
    if ccw && sweep <= 0.0 {
        sweep += std::f64::consts::TAU;
    } else if !ccw && sweep >= 0.0 {
        sweep -= std::f64::consts::TAU;
    }
    (0.25 * sweep).tan()
}

/// The completion's moves as they are written: each run entered from the safe height and left
/// to it.
struct Pen {
    moves: Vec<Move>,
    open: bool,
    safe_z: f64,
    entry: Entry,
}

impl Pen {
    /// Over the start of `steps` at the safe height, then down to `z` there: straight, or below
    /// the top of the stone (z = 0, the new piece's face) by the block's entry along the steps
    /// ahead (a plunge from the safe height is its own first move).
    fn enter(&mut self, steps: &[(DVec2, f64)], z: f64) {
        let start = steps[0].0;
        let over = start.extend(self.safe_z);
        // Not again where the last lift left it (a ramp that leaves the reach and comes back).
        if self.moves.last().map(Move::end) != Some(over) {
            self.moves.push(Move::Rapid(over));
        }
        if z < 0.0 && self.entry != Entry::Plunge {
            carve::enter(&mut self.moves, steps, 0.0, z, self.entry);
        } else if z != self.safe_z {
            self.moves.push(Move::Linear(start.extend(z)));
        }
        self.open = true;
    }

    /// Up from `p` to the safe height, if a run is open and below it.
    fn lift(&mut self, p: DVec3) {
        if self.open {
            if p.z < self.safe_z {
                self.moves
                    .push(Move::Rapid(DVec3::new(p.x, p.y, self.safe_z)));
            }
            self.open = false;
        }
    }
}

/// The stretches of the straight move `a`→`b` (as fractions of it) with a point within reach,
/// sampled `step` apart: each sample's reach keeps the steps on both sides of it.
fn stretches(a: DVec3, b: DVec3, step: f64, reaches: &dyn Fn(DVec3) -> bool) -> Vec<(f64, f64)> {
    let n = ((b - a).truncate().length() / step).ceil().clamp(1.0, 1e7) as usize;
    let near: Vec<bool> = (0..=n)
        .map(|k| reaches(a.lerp(b, k as f64 / n as f64)))
        .collect();
    let mut out: Vec<(f64, f64)> = Vec::new();
    for k in 0..n {
        if near[k] || near[k + 1] {
            let (s, e) = (k as f64 / n as f64, (k + 1) as f64 / n as f64);
            match out.last_mut() {
                Some(last) if last.1 == s => last.1 = e,
                _ => out.push((s, e)),
            }
        }
    }
    out
}
