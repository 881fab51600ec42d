//! Centre lines refitted to the groove along them.
//!
//! A section's walls come as maximal lines of a raster contour: where grooves cross, a wall is
//! broken into short runs whose directions are off by a degree or more, and a carrier paired
//! from them drifts off its groove over a long line (its extent then breaks into fragments).
//! So each line carrier is fitted again to the groove itself: at every column along it, the
//! two walls are found across it (bilinear, to a fraction of a column) and their middle taken;
//! where the width is not the groove's (a crossing, another groove, the top) the sample is
//! left out; a least-squares line through the middles is the carrier. Twice, as the carrier
//! moves onto the groove.

use glam::DVec2;

use super::grooves::{Carrier, Centre};
use super::input::HeightMap;

/// The least number of middles a refit needs.
const LEAST: usize = 12;

/// `c` refitted to the groove cut below `z` along it; unchanged where the groove does not say.
pub fn refit(hm: &HeightMap, c: Centre, z: f64) -> Centre {
    let Carrier::Line { .. } = c.carrier else {
        return c;
    };
    let mut cur = c;
    for round in 0..3 {
        let mut found = middles(hm, &cur, z);
        if round == 0 {
            // A carrier off by a degree crosses from one groove to a parallel one over a long
            // line: the first fit is to the longest stretch of one groove's middles.
            found = longest_stretch(&cur.carrier, found, 0.5 * cur.half);
        } else {
            found.retain(|(q, _)| cur.carrier.distance(*q) <= 0.5 * cur.half);
        }
        if found.len() < LEAST {
            break;
        }
        let Some((centroid, d)) = trimmed_fit(&found) else {
            break;
        };
        let Carrier::Line { d: old, .. } = cur.carrier else {
            break;
        };
        let d = if d.dot(old) < 0.0 { -d } else { d };
        // A refit is a correction: a carrier that turns or moves far was another groove's.
        if d.perp_dot(old).abs() > 0.05 || cur.carrier.distance(centroid) > cur.half {
            break;
        }
        let mut halves: Vec<f64> = found.iter().map(|(_, h)| *h).collect();
        cur = Centre {
            carrier: Carrier::Line { p: centroid, d },
            half: super::levels::median(&mut halves),
        };
    }
    cur
}

/// The middles between the groove's walls across the carrier, with half the width there.
fn middles(hm: &HeightMap, c: &Centre, z: f64) -> Vec<(DVec2, f64)> {
    let Some((t0, t1)) = super::grooves::clipped(hm, &c.carrier) else {
        return Vec::new();
    };
    let step = hm.res;
    let n = (((t1 - t0) / step).ceil() as usize).min(4_000_000);
    let slack = 2.0 * hm.res;
    let reach = c.half + 3.0 * hm.res;
    let mut out = Vec::new();
    for k in 0..=n {
        let t = t0 + k as f64 * step;
        let q = c.carrier.at(t);
        if hm.z_at(q).partial_cmp(&z) != Some(std::cmp::Ordering::Less) {
            continue;
        }
        let nrm = c.carrier.normal(t);
        let (Some(a), Some(b)) = (wall(hm, q, nrm, z, reach), wall(hm, q, -nrm, z, reach)) else {
            continue;
        };
        let half = 0.5 * (a + b);
        if (half - c.half).abs() <= slack {
            out.push((q + nrm * (0.5 * (a - b)), half));
        }
    }
    out
}

/// The distance from `q` (carved below `z`) along `dir` to where the surface comes up to `z`,
/// interpolated between samples; `None` past `reach` or where the surface is missing.
fn wall(hm: &HeightMap, q: DVec2, dir: DVec2, z: f64, reach: f64) -> Option<f64> {
    let step = 0.25 * hm.res;
    let mut prev = (0.0, hm.z_at(q));
    let mut s = step;
    while s <= reach {
        let h = hm.z_at(q + dir * s);
        if !h.is_finite() {
            return None;
        }
        if h >= z {
            let f = (z - prev.1) / (h - prev.1);
            return Some(prev.0 + f.clamp(0.0, 1.0) * (s - prev.0));
        }
        prev = (s, h);
        s += step;
    }
    None
}

/// The longest stretch of middles (in order along the carrier) whose offsets from it run on
/// without a jump of more than `jump`.
fn longest_stretch(c: &Carrier, found: Vec<(DVec2, f64)>, jump: f64) -> Vec<(DVec2, f64)> {
    let off = |q: DVec2| match *c {
        Carrier::Line { p, d } => d.perp_dot(q - p),
        Carrier::Circle { .. } => 0.0,
    };
    let (mut best, mut start) = ((0, 0), 0);
    for k in 1..=found.len() {
        let breaks = k == found.len() || (off(found[k].0) - off(found[k - 1].0)).abs() > jump;
        if breaks {
            if k - start > best.1 - best.0 {
                best = (start, k);
            }
            start = k;
        }
    }
    found[best.0..best.1].to_vec()
}

/// The least-squares line through the middles (its centroid and direction), fitted again
/// without those far from the first fit (samples where a crossing groove widened the cut).
fn trimmed_fit(found: &[(DVec2, f64)]) -> Option<(DVec2, DVec2)> {
    let centroid =
        |pts: &[(DVec2, f64)]| pts.iter().map(|(q, _)| *q).sum::<DVec2>() / pts.len() as f64;
    let (m, d) = (centroid(found), principal(found)?);
    let off = |q: DVec2| d.perp_dot(q - m).abs();
    let mut res: Vec<f64> = found.iter().map(|(q, _)| off(*q)).collect();
    let limit = 3.0 * super::levels::median(&mut res) + 0.02;
    let kept: Vec<(DVec2, f64)> = found
        .iter()
        .copied()
        .filter(|(q, _)| off(*q) <= limit)
        .collect();
    if kept.len() < LEAST {
        return Some((m, d));
    }
    Some((centroid(&kept), principal(&kept)?))
}

/// The direction of least squares through the points (their principal axis).
fn principal(pts: &[(DVec2, f64)]) -> Option<DVec2> {
    let n = pts.len() as f64;
    let m = pts.iter().map(|(q, _)| *q).sum::<DVec2>() / n;
    let (mut sxx, mut sxy, mut syy) = (0.0, 0.0, 0.0);
    for (q, _) in pts {
        let r = *q - m;
        sxx += r.x * r.x;
        sxy += r.x * r.y;
        syy += r.y * r.y;
    }
    let angle = 0.5 * (2.0 * sxy).atan2(sxx - syy);
    let d = DVec2::new(angle.cos(), angle.sin());
    d.is_finite().then_some(d)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_principal_axis_of_points_on_a_line_is_the_line() {
        let pts: Vec<(DVec2, f64)> = (0..20)
            .map(|k| {
                (
                    DVec2::new(1.0, 2.0) + DVec2::new(0.5, 0.866) * k as f64,
                    1.0,
                )
            })
            .collect();
        let d = principal(&pts).unwrap();
        assert!(d.perp_dot(DVec2::new(0.5, 0.866).normalize()).abs() < 1e-9);
    }
}
