//! Masks over a height map's columns: which lie within a reach of some marked ones.

use super::input::HeightMap;

/// The columns within `reach` of a marked one (a square about each: a little more than the
/// disc, which errs on the side of taking a column in).
pub fn grown(seen: &HeightMap, mut mask: Vec<bool>, reach: f64) -> Vec<bool> {
    let k = (reach / seen.res).ceil() as usize;
    let (nx, ny) = (seen.nx, seen.ny);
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
    fn a_marked_column_grows_by_its_reach() {
        let hm = HeightMap {
            nx: 10,
            ny: 10,
            res: 1.0,
            thickness: 10.0,
            material: "mdf".into(),
            z: vec![0.0f32; 100],
        };
        let mut seeds = vec![false; 100];
        seeds[55] = true;
        let g = grown(&hm, seeds, 2.0);
        assert_eq!(g.iter().filter(|b| **b).count(), 25);
        assert!(g[33] && g[77] && !g[32] && !g[88]);
    }
}
