//! The job that completes a broken stone (§6: restoration by the knowledge of the making).
//!
//! The restored job remakes the whole stone. On the stone as found, with its broken part made
//! good by a new piece, what is left to cut is where the job reaches the missing columns: any
//! other move of the same making runs where the stone is already carved and cuts air. So the
//! completion is the job's cutting moves that pass within the tool's radius (and a margin) of a
//! missing column, each run of them entered from and left to the safe height.

use glam::DVec3;

use super::input::HeightMap;
use crate::toolpath::ir::{Block, Move, Toolpath};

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
            masks.push((b.tool, grown(seen, radius + margin)));
        }
        let Some((_, near)) = masks.iter().find(|(t, _)| *t == b.tool) else {
            continue;
        };
        let reaches = |p: DVec3| {
            seen.column_at(p.truncate())
                .is_some_and(|(ix, iy)| near[seen.index(ix, iy)])
        };
        let mut moves = Vec::new();
        let mut open = false;
        for m in &b.moves {
            let from = at;
            at = m.end();
            let cuts = !matches!(m, Move::Rapid(_)) && (from.z < 0.0 || at.z < 0.0);
            let step = 0.5 * seen.res;
            let keep = cuts
                && m.points_from(from, |p| (p.length() / step).ceil() as usize)
                    .into_iter()
                    .any(reaches);
            if keep && !open {
                // Over the run's start at the safe height, then down to it.
                moves.push(Move::Rapid(DVec3::new(from.x, from.y, job.safe_z)));
                moves.push(Move::Linear(from));
                open = true;
            }
            if keep {
                moves.push(*m);
            } else if open {
                moves.push(Move::Rapid(DVec3::new(from.x, from.y, job.safe_z)));
                open = false;
            }
        }
        if open {
            moves.push(Move::Rapid(DVec3::new(at.x, at.y, job.safe_z)));
        }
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

/// The columns within `reach` of a missing one (a square about each: a little more than the
/// disc, which errs on the side of cutting).
fn grown(seen: &HeightMap, reach: f64) -> Vec<bool> {
    let k = (reach / seen.res).ceil() as usize;
    let (nx, ny) = (seen.nx, seen.ny);
    let mut mask: Vec<bool> = seen.z.iter().map(|z| z.is_nan()).collect();
    // Separable: every row, then every column.
    for iy in 0..ny {
        dilate(&mut mask, iy * nx, 1, nx, k);
    }
    for ix in 0..nx {
        dilate(&mut mask, ix, nx, ny, k);
    }
    mask
}

/// Grow the set cells of the line of `n` cells from `start`, `stride` apart, by `k` each way.
fn dilate(mask: &mut [bool], start: usize, stride: usize, n: usize, k: usize) {
    let line: Vec<bool> = (0..n).map(|i| mask[start + i * stride]).collect();
    let (mut last, mut next) = (None::<usize>, vec![None::<usize>; n]);
    for i in (0..n).rev() {
        next[i] = if line[i] {
            Some(i)
        } else {
            next.get(i + 1).copied().flatten()
        };
    }
    for i in 0..n {
        if line[i] {
            last = Some(i);
        }
        let near = last.is_some_and(|l| i - l <= k) || next[i].is_some_and(|x| x - i <= k);
        mask[start + i * stride] = near;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_missing_column_grows_by_its_reach() {
        let mut z = vec![0.0f32; 100];
        z[55] = f32::NAN;
        let hm = HeightMap {
            nx: 10,
            ny: 10,
            res: 1.0,
            thickness: 10.0,
            material: "mdf".into(),
            z,
        };
        let g = grown(&hm, 2.0);
        assert_eq!(g.iter().filter(|b| **b).count(), 25);
        assert!(g[33] && g[77] && !g[32] && !g[88]);
    }
}
