//! Snapping circles to an n-fold circular grid: a circle and n equal circles centred on it
//! (`grid(centre, radius, n, angle: …)` in the language).

use std::f64::consts::TAU;

use glam::DVec2;

use super::grooves::Carrier;
use super::tools::Piece;

/// A circular grid found among the circles.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridFit {
    pub centre: DVec2,
    pub radius: f64,
    pub n: usize,
    /// Angle of the first outer circle's centre, in [0, 2π/n).
    pub angle: f64,
}

/// The largest n-fold grid among the full circles (n ≥ 3), and the pieces it does not hold.
pub fn snap(pieces: &[Piece], tol: f64) -> (Option<GridFit>, Vec<Piece>) {
    let circles: Vec<(usize, DVec2, f64)> = pieces
        .iter()
        .enumerate()
        .filter_map(|(i, p)| match p.carrier {
            Carrier::Circle { c, r } if p.hi - p.lo >= TAU - 1e-9 => Some((i, c, r)),
            _ => None,
        })
        .collect();
    let mut best: Option<(GridFit, Vec<usize>)> = None;
    for &(i, c, r) in &circles {
        let ring: Vec<(usize, DVec2, f64)> = circles
            .iter()
            .copied()
            .filter(|&(j, k, s)| {
                j != i && (s - r).abs() < tol && ((k - c).length() - r).abs() < tol
            })
            .collect();
        let n = ring.len();
        if n < 3 || best.as_ref().is_some_and(|b| b.0.n >= n) {
            continue;
        }
        let step = TAU / n as f64;
        let mut angles: Vec<f64> = ring
            .iter()
            .map(|&(_, k, _)| (k - c).y.atan2((k - c).x).rem_euclid(step))
            .collect();
        angles.sort_by(f64::total_cmp);
        // Equally spaced: every centre's angle the same modulo the step (within tol / r).
        let a0 = angles[0];
        let spread = angles
            .iter()
            .map(|a| {
                let d = (a - a0).rem_euclid(step);
                d.min(step - d)
            })
            .fold(0.0, f64::max);
        if spread * r > tol {
            continue;
        }
        // The mean over all members, for the radius and centre.
        let all: Vec<usize> = std::iter::once(i).chain(ring.iter().map(|m| m.0)).collect();
        let radius = (r + ring.iter().map(|m| m.2).sum::<f64>()) / (n + 1) as f64;
        let centre = (c * n as f64 + ring.iter().map(|m| m.1).sum::<DVec2>()) / (2 * n) as f64;
        let angle = if a0 > step - spread - 1e-12 { 0.0 } else { a0 };
        best = Some((
            GridFit {
                centre,
                radius,
                n,
                angle,
            },
            all,
        ));
    }
    match best {
        Some((g, used)) => (
            Some(g),
            pieces
                .iter()
                .enumerate()
                .filter(|(i, _)| !used.contains(i))
                .map(|(_, p)| *p)
                .collect(),
        ),
        None => (None, pieces.to_vec()),
    }
}
