//! The tool of a level, read from its grooves' cross-sections: profiles sampled across the
//! centre carriers (away from crossings and ends), fitted by a flat end mill (vertical walls),
//! a V-bit (walls straight at the half angle) and a ball (walls on a circle); the one that
//! leaves the least residual wins, the flat one whenever the walls are vertical within a column.

use glam::DVec2;

use super::grooves::{Carrier, Centre};
use super::input::HeightMap;
use super::levels::median;

/// The kind of tool a groove was cut with, and its size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ToolFit {
    Flat {
        diameter: f64,
    },
    /// Included angle (radians).
    V {
        angle: f64,
    },
    Ball {
        radius: f64,
    },
}

impl ToolFit {
    /// The groove's width at the top for a cut `depth` deep.
    pub fn width(&self, depth: f64) -> f64 {
        match *self {
            ToolFit::Flat { diameter } => diameter,
            ToolFit::V { angle } => 2.0 * depth * (0.5 * angle).tan(),
            ToolFit::Ball { radius } => {
                let h = depth.min(radius);
                2.0 * (2.0 * radius * h - h * h).max(0.0).sqrt()
            }
        }
    }

    /// How far past a groove's end the bottom stays within `tol` of the level (the tool's
    /// round end): what an extent read at the bottom is longer than the centre line.
    pub fn overrun(&self, tol: f64) -> f64 {
        match *self {
            ToolFit::Flat { diameter } => 0.5 * diameter,
            ToolFit::V { angle } => tol * (0.5 * angle).tan(),
            ToolFit::Ball { radius } => (2.0 * radius * tol - tol * tol).max(0.0).sqrt(),
        }
    }

    /// The overrun an extent read on a map of `res` columns is pulled back by: a flat end's
    /// floor is read a column short of its edge (the last column's mean with its neighbours
    /// along the carrier leaves the level a column in), so a column less than its radius.
    pub fn read_overrun(&self, tol: f64, res: f64) -> f64 {
        match *self {
            ToolFit::Flat { diameter } => (0.5 * diameter - res).max(0.0),
            _ => self.overrun(tol),
        }
    }

    pub fn describe(&self) -> String {
        match *self {
            ToolFit::Flat { diameter } => format!("flat end mill {diameter:.2} mm"),
            ToolFit::V { angle } => format!("V-bit {:.1}°", angle.to_degrees()),
            ToolFit::Ball { radius } => format!("ball end mill {:.2} mm", 2.0 * radius),
        }
    }
}

/// A piece of centre line: a carrier and a parameter range on it.
#[derive(Debug, Clone, Copy)]
pub struct Piece {
    pub carrier: Carrier,
    pub lo: f64,
    pub hi: f64,
}

impl Piece {
    /// Whether the point of the carrier nearest `q` lies in the range stretched by `slack` mm
    /// at its ends (a full circle holds every point).
    pub fn holds(&self, q: DVec2, slack: f64) -> bool {
        let t = self.carrier.param(q);
        let s = slack / self.carrier.speed();
        match self.carrier {
            Carrier::Line { .. } => t >= self.lo - s && t <= self.hi + s,
            Carrier::Circle { .. } => {
                let tau = std::f64::consts::TAU;
                self.hi - self.lo >= tau - 1e-9
                    || [t, t + tau, t - tau]
                        .iter()
                        .any(|&u| u >= self.lo - s && u <= self.hi + s)
            }
        }
    }
}

/// The half width of a level's grooves: the half of the centres that carry its pieces, the
/// median over their length. Not the widest centre in the level's section: a section above a
/// level also cuts the walls of the deeper, wider grooves, whose halves would keep the samples
/// of a narrow groove's short pieces all off as if near a crossing.
pub fn half_width(cs: &[Centre], pieces: &[Piece], tol: f64) -> f64 {
    let mut carried: Vec<(f64, f64)> = pieces
        .iter()
        .filter_map(|p| {
            cs.iter()
                .find(|c| c.carrier.same(&p.carrier, tol))
                .map(|c| (c.half, (p.hi - p.lo) * p.carrier.speed()))
        })
        .collect();
    carried.sort_by(|x, y| x.0.total_cmp(&y.0));
    let total: f64 = carried.iter().map(|c| c.1).sum();
    let mut run = 0.0;
    for &(half, len) in &carried {
        run += len;
        if run >= 0.5 * total {
            return half;
        }
    }
    cs.iter().fold(0.0f64, |m, c| m.max(c.half))
}

/// Cross-section samples (distance from the centre, depth) of the pieces of one level, every
/// millimetre along them, out to `reach` each side and on each side only as far as the groove
/// goes (until the surface comes back to the top); none within `keep_off` of another piece.
pub fn profile_samples(
    hm: &HeightMap,
    mine: &[Piece],
    others: &[Piece],
    reach: f64,
    keep_off: f64,
    rise: f64,
) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let step = 0.25 * hm.res;
    // Near a crossing: another piece close by that is not on this one's carrier.
    let near_other = |q: DVec2, me: &Piece| {
        others
            .iter()
            .chain(mine.iter())
            .any(|o| !o.carrier.same(&me.carrier, keep_off) && within(o, q, keep_off))
    };
    for pc in mine {
        let len = (pc.hi - pc.lo) * pc.carrier.speed();
        let count = (len / 1.0).floor() as usize;
        for j in 1..count {
            let t = pc.lo + (pc.hi - pc.lo) * j as f64 / count as f64;
            let along = (t - pc.lo).min(pc.hi - t) * pc.carrier.speed();
            if along < keep_off {
                continue;
            }
            let (p, n) = (pc.carrier.at(t), pc.carrier.normal(t));
            if near_other(p, pc) {
                continue;
            }
            for side in [1.0, -1.0] {
                let mut s = 0.0;
                let mut least = f64::INFINITY;
                while s <= reach {
                    let z = hm.z_at(p + n * (side * s));
                    // Off the map, missing, or going down again into another groove.
                    if !z.is_finite() || -z > least + rise {
                        break;
                    }
                    least = least.min(-z);
                    out.push((s, -z));
                    if -z < 0.02 && s > hm.res {
                        break;
                    }
                    s += step;
                }
            }
        }
    }
    out
}

fn within(pc: &Piece, q: DVec2, d: f64) -> bool {
    pc.carrier.distance(q) <= d && pc.holds(q, d)
}

/// The tool and the depth that best explain the samples; `None` when there are too few.
pub fn fit_tool(samples: &[(f64, f64)], level: f64, res: f64) -> Option<(ToolFit, f64)> {
    let walls: Vec<(f64, f64)> = samples
        .iter()
        .copied()
        .filter(|&(_, z)| z > 0.15 * level && z < 0.85 * level)
        .collect();
    if walls.len() < 8 {
        return None;
    }
    // The walls' distance from the centre against the height above the bottom: a flat tool's
    // does not change with it.
    let (mut sh, mut sr, mut shh, mut shr) = (0.0, 0.0, 0.0, 0.0);
    for &(r, z) in &walls {
        let h = level - z;
        sh += h;
        sr += r;
        shh += h * h;
        shr += h * r;
    }
    let nw = walls.len() as f64;
    let var = shh - sh * sh / nw;
    let slope = if var > 1e-12 {
        (shr - sh * sr / nw) / var
    } else {
        0.0
    };
    if (slope * level).abs() < 1.5 * res {
        let mut mid: Vec<f64> = walls
            .iter()
            .filter(|&&(_, z)| z > 0.35 * level && z < 0.65 * level)
            .map(|s| s.0)
            .collect();
        if mid.is_empty() {
            mid = walls.iter().map(|s| s.0).collect();
        }
        let half = trimmed_mean(&mut mid);
        let mut floor: Vec<f64> = samples
            .iter()
            .filter(|s| s.0 < half - res)
            .map(|s| s.1)
            .collect();
        let depth = if floor.is_empty() {
            level
        } else {
            median(&mut floor)
        };
        return Some((
            ToolFit::Flat {
                diameter: 2.0 * half,
            },
            depth,
        ));
    }
    // A V: depth = d − k·ρ over the walls (and the bottom, away from its sharp line).
    let fitting: Vec<(f64, f64)> = samples
        .iter()
        .copied()
        .filter(|&(r, z)| z > 0.1 * level && r > res)
        .collect();
    let v = line_fit(&fitting);
    // The ball away from the groove's top edge, which the columns round off.
    let lower: Vec<(f64, f64)> = fitting
        .iter()
        .copied()
        .filter(|&(_, z)| z > 0.3 * level)
        .collect();
    let ball = ball_fit(&lower, level);
    match (v, ball) {
        (Some((d, k, ev)), Some((r, db, eb))) if eb < 0.8 * ev => {
            let _ = (d, k);
            Some((ToolFit::Ball { radius: r }, db))
        }
        // The V's slope and depth from the walls' distance against the height: the walls
        // are chosen by their height, so the height is the regressor (chosen by the measured
        // depth, a fit of depth against distance would flatten under noise).
        (Some(_), _) if slope > 0.0 => {
            let r0 = (sr - slope * sh) / nw;
            let (slope, depth) = v_by_distance(samples, slope, level + r0 / slope, level);
            Some((
                ToolFit::V {
                    angle: 2.0 * slope.atan(),
                },
                depth,
            ))
        }
        (_, Some((r, db, _))) => Some((ToolFit::Ball { radius: r }, db)),
        _ => None,
    }
}

/// A V's wall slope (distance out per depth up) and depth refitted with the depth as what is
/// measured: the samples chosen by their distance from the centre, which the columns give
/// exactly, between 15 % and 85 % of the way from the bottom to where the walls meet the top
/// (by the estimate so far), and the depth fitted against the distance (trimmed of outliers),
/// twice. Chosen by their measured depth, as the first estimate is, the walls of a shallow
/// groove under noise lean: a 1.5 mm deep 60° groove with σ = 0.05 mm read 65°.
fn v_by_distance(samples: &[(f64, f64)], slope: f64, depth: f64, level: f64) -> (f64, f64) {
    let (mut slope, mut depth) = (slope, depth);
    for _ in 0..2 {
        let top = depth * slope;
        let wall: Vec<(f64, f64)> = samples
            .iter()
            .copied()
            .filter(|&(r, _)| r > 0.15 * top && r < 0.85 * top)
            .collect();
        let Some((d, k, _)) = line_fit(&wall).filter(|_| wall.len() >= 8) else {
            break;
        };
        // Crossings and neighbouring grooves leave samples off the wall: those more than three
        // robust deviations (at least 0.02 mm) from the first fit are left out.
        let mut dev: Vec<f64> = wall.iter().map(|&(r, z)| (z - (d - k * r)).abs()).collect();
        let cut = (3.0 * 1.4826 * median(&mut dev)).max(0.02);
        let kept: Vec<(f64, f64)> = wall
            .iter()
            .copied()
            .filter(|&(r, z)| (z - (d - k * r)).abs() <= cut)
            .collect();
        let Some((d, k, _)) = line_fit(&kept).filter(|_| kept.len() >= 8) else {
            break;
        };
        if !(k > 0.0 && d > 0.5 * level && d < 2.0 * level) {
            break;
        }
        (slope, depth) = (1.0 / k, d);
    }
    (slope, depth)
}

/// The mean of the middle 80 % of some values (0 for none). A flat groove's walls: where the
/// columns cross mid-height moves by up to half a column with the groove's place on the grid,
/// evenly on a slanted groove, fixed on one along the grid; the median picks a grid-aligned
/// groove's rounded value when those are many, the mean of the middle keeps the slanted ones'
/// evenness and drops the ends (crossings, rounded corners).
fn trimmed_mean(v: &mut [f64]) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    let cut = v.len() / 10;
    let mid = &v[cut..v.len() - cut];
    mid.iter().sum::<f64>() / mid.len() as f64
}

/// Least squares z = d − k·ρ: `(d, k, rms)`.
fn line_fit(s: &[(f64, f64)]) -> Option<(f64, f64, f64)> {
    let n = s.len() as f64;
    if s.len() < 4 {
        return None;
    }
    let (mut sx, mut sy, mut sxx, mut sxy) = (0.0, 0.0, 0.0, 0.0);
    for &(x, y) in s {
        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
    }
    let var = sxx - sx * sx / n;
    if var <= 1e-12 {
        return None;
    }
    let b = (sxy - sx * sy / n) / var;
    let a = (sy - b * sx) / n;
    let rms = (s.iter().map(|&(x, y)| (y - a - b * x).powi(2)).sum::<f64>() / n).sqrt();
    Some((a, -b, rms))
}

/// The ball z = d − R + √(R² − ρ²) that fits best: `(R, d, rms)`.
fn ball_fit(s: &[(f64, f64)], level: f64) -> Option<(f64, f64, f64)> {
    let rmax = s.iter().fold(0.0f64, |m, p| m.max(p.0));
    if s.len() < 4 || rmax <= 0.0 {
        return None;
    }
    let cost = |r: f64| {
        let pts: Vec<f64> = s
            .iter()
            .map(|&(x, z)| z + r - (r * r - x * x).max(0.0).sqrt())
            .collect();
        let d = pts.iter().sum::<f64>() / pts.len() as f64;
        let rms = (pts.iter().map(|v| (v - d).powi(2)).sum::<f64>() / pts.len() as f64).sqrt();
        (d, rms)
    };
    let lo = rmax.max(0.5 * level);
    let (mut a, mut b) = (lo, 20.0 * lo);
    let g = 0.618_033_988_75;
    for _ in 0..60 {
        let (c, d) = (b - g * (b - a), a + g * (b - a));
        if cost(c).1 < cost(d).1 {
            b = d;
        } else {
            a = c;
        }
    }
    let r = 0.5 * (a + b);
    let (d, rms) = cost(r);
    Some((r, d, rms))
}
