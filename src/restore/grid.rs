//! Snapping circles to an n-fold circular grid: a circle and n equal circles centred on it
//! (`grid(centre, radius, n, angle: …)` in the language). A circle is whole or nearly so: the
//! arcs read on one carrier cover most of it.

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

/// The least share of a circle its arcs must cover to be taken as whole: on a noisy or
/// damaged stone a groove's extent breaks where the surface strays from the level.
const WHOLE: f64 = 0.75;

/// Circles among the pieces: arcs on one carrier gathered, and those covering most of it
/// taken as the circle (`(index of the circle, centre, radius)`, with the members of each).
fn circles_of(pieces: &[Piece], tol: f64) -> Vec<((usize, DVec2, f64), Vec<usize>)> {
    let mut carriers: Vec<(usize, DVec2, f64, Vec<usize>)> = Vec::new();
    for (i, p) in pieces.iter().enumerate() {
        let Carrier::Circle { c, r } = p.carrier else {
            continue;
        };
        match carriers
            .iter_mut()
            .find(|(_, k, s, _)| (*k - c).length() < tol && (s - r).abs() < tol)
        {
            Some(m) => m.3.push(i),
            None => carriers.push((i, c, r, vec![i])),
        }
    }
    carriers
        .into_iter()
        .filter(|(_, _, _, members)| {
            let spans: Vec<(f64, f64)> = members
                .iter()
                .map(|&i| (pieces[i].lo, pieces[i].hi))
                .collect();
            covered(&spans) >= WHOLE * TAU
        })
        .map(|(i, c, r, members)| ((i, c, r), members))
        .collect()
}

/// The angle a set of arcs (`lo`..`hi`, any turn) covers on their circle.
fn covered(spans: &[(f64, f64)]) -> f64 {
    if spans.iter().any(|(lo, hi)| hi - lo >= TAU - 1e-9) {
        return TAU;
    }
    // Cut at 0: each arc as one or two intervals in [0, 2π), then their union.
    let mut parts: Vec<(f64, f64)> = Vec::new();
    for &(lo, hi) in spans {
        let a = lo.rem_euclid(TAU);
        let b = a + (hi - lo).max(0.0);
        if b <= TAU {
            parts.push((a, b));
        } else {
            parts.push((a, TAU));
            parts.push((0.0, b - TAU));
        }
    }
    parts.sort_by(|x, y| x.0.total_cmp(&y.0));
    let (mut total, mut end) = (0.0, 0.0f64);
    for (a, b) in parts {
        let a = a.max(end);
        if b > a {
            total += b - a;
            end = b;
        }
    }
    total
}

/// The largest n-fold grid among the circles (n ≥ 3), and the pieces it does not hold.
pub fn snap(pieces: &[Piece], tol: f64) -> (Option<GridFit>, Vec<Piece>) {
    let whole = circles_of(pieces, tol);
    let circles: Vec<(usize, DVec2, f64)> = whole.iter().map(|(c, _)| *c).collect();
    let members = |i: usize| -> Vec<usize> {
        whole
            .iter()
            .find(|(c, _)| c.0 == i)
            .map(|(_, m)| m.clone())
            .unwrap_or_default()
    };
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
        let all: Vec<usize> = std::iter::once(i)
            .chain(ring.iter().map(|m| m.0))
            .flat_map(members)
            .collect();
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn arcs_cover_their_union_across_the_start() {
        let spans = [(5.5, 7.0), (0.2, 1.0), (0.9, 2.0)];
        // 5.5..2π and 0..0.717 (7.0 − 2π), 0.2..2.0: the union is 2π − 5.5 + 2.0.
        assert!((covered(&spans) - (TAU - 5.5 + 2.0)).abs() < 1e-9);
    }
}
