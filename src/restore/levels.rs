//! The levels the grooves were cut to: the depths of the lowest points of the carved surface,
//! read on a lightly smoothed copy so that noise does not make minima everywhere.

use super::input::HeightMap;

/// The map averaged over each column's 3 × 3 neighbourhood (missing columns left out; NaN
/// where all nine are missing).
pub fn smoothed(hm: &HeightMap) -> Vec<f32> {
    let mut out = vec![f32::NAN; hm.z.len()];
    for iy in 0..hm.ny {
        for ix in 0..hm.nx {
            let (mut s, mut n) = (0.0f64, 0usize);
            for jy in iy.saturating_sub(1)..(iy + 2).min(hm.ny) {
                for jx in ix.saturating_sub(1)..(ix + 2).min(hm.nx) {
                    let z = hm.z[hm.index(jx, jy)];
                    if z.is_finite() {
                        s += z as f64;
                        n += 1;
                    }
                }
            }
            if n > 0 {
                out[hm.index(ix, iy)] = (s / n as f64) as f32;
            }
        }
    }
    out
}

/// The noise of the surface: the robust spread (1.4826 × median absolute deviation) of the map
/// about its smoothed copy on the uncut top.
pub fn noise(hm: &HeightMap, sm: &[f32]) -> f64 {
    let mut dev: Vec<f64> =
        hm.z.iter()
            .zip(sm)
            .filter(|(z, s)| z.is_finite() && s.is_finite() && s.abs() < 0.3)
            .map(|(z, s)| (z - s).abs() as f64)
            .collect();
    if dev.is_empty() {
        return 0.0;
    }
    let mid = dev.len() / 2;
    dev.select_nth_unstable_by(mid, f64::total_cmp);
    // The 3 × 3 mean keeps a ninth of each column's own noise: undo that share.
    1.4826 * dev[mid] * 1.06
}

/// The median of some values (0 for none).
pub fn median(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    let mid = v.len() / 2;
    v.select_nth_unstable_by(mid, f64::total_cmp);
    v[mid]
}

/// The depths of the groove bottoms, deepest first: the columns that are lowest in their
/// 3 × 3 neighbourhood of the smoothed map, clustered by depth; a cluster of fewer columns than
/// 3 mm of groove is not a level. Each depth is the median of the raw values of its columns.
pub fn groove_depths(hm: &HeightMap, sm: &[f32], sigma: f64) -> Vec<f64> {
    let floor = (0.2f64).max(6.0 * sigma);
    let mut minima: Vec<f64> = Vec::new();
    for iy in 1..hm.ny.saturating_sub(1) {
        for ix in 1..hm.nx.saturating_sub(1) {
            let i = hm.index(ix, iy);
            let s = sm[i];
            if !(s.is_finite() && hm.z[i].is_finite()) || (-s as f64) < floor {
                continue;
            }
            let lowest = (iy - 1..iy + 2).all(|jy| {
                (ix - 1..ix + 2).all(|jx| {
                    let t = sm[hm.index(jx, jy)];
                    !t.is_finite() || s <= t + 1e-6
                })
            });
            if lowest {
                minima.push(-hm.z[i] as f64);
            }
        }
    }
    minima.sort_by(f64::total_cmp);
    let gap = (0.25f64).max(4.0 * sigma);
    let least = ((3.0 / hm.res) as usize).max(12);
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..=minima.len() {
        if i == minima.len() || minima[i] - minima[i - 1] > gap {
            if i - start >= least {
                out.push(median(&mut minima[start..i].to_vec()));
            }
            start = i;
        }
    }
    out.reverse();
    out
}
