//! Angles of directions and arcs: the one fold of a line's direction into half a turn, and the
//! exact bounding box of an arc.

use std::f64::consts::{FRAC_PI_2, PI};

use glam::DVec2;

use super::tol::REL;

/// A direction angle (radians, any value) folded into `[−REL, π − REL)`, the half turn a line's
/// carrier is keyed by, and whether the fold turned it by an odd number of half turns (so the
/// segment's ends swap to keep its direction). The window starts just below 0 so that a
/// direction within the angular tolerance of 0 and one within it of π land on the same side.
pub fn fold_direction(theta: f64) -> (f64, bool) {
    if (-REL..PI - REL).contains(&theta) {
        return (theta, false);
    }
    let mut t = theta.rem_euclid(PI);
    if t >= PI - REL {
        t -= PI;
    }
    let turns = ((theta - t) / PI).round();
    (t, turns.rem_euclid(2.0) == 1.0)
}

/// The folded direction angle of the vector `d` (see [`fold_direction`]).
pub fn direction_angle(d: DVec2) -> f64 {
    fold_direction(d.y.atan2(d.x)).0
}

/// The exact bounding box of the arc of the circle (`center`, `radius`) from angle `start` to
/// `end` (`start ≤ end`, counter-clockwise): its ends and every axis extreme it passes.
pub fn arc_bounds(center: DVec2, radius: f64, start: f64, end: f64) -> (DVec2, DVec2) {
    let at = |t: f64| center + radius * DVec2::new(t.cos(), t.sin());
    let (mut lo, mut hi) = (at(start).min(at(end)), at(start).max(at(end)));
    let mut k = (start / FRAC_PI_2).ceil();
    while k * FRAC_PI_2 <= end {
        let p = at(k * FRAC_PI_2);
        lo = lo.min(p);
        hi = hi.max(p);
        k += 1.0;
    }
    (lo, hi)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn folds_into_the_half_turn() {
        for (theta, want, flipped) in [
            (0.3, 0.3, false),
            (-0.3, PI - 0.3, true),
            (PI - 0.5 * REL, -0.5 * REL, true),
            (0.3 + 2.0 * PI, 0.3, false),
            (0.3 + 3.0 * PI, 0.3, true),
            (-0.5 * REL, -0.5 * REL, false),
        ] {
            let (t, f) = fold_direction(theta);
            assert!((t - want).abs() < 1e-12, "{theta}: {t} vs {want}");
            assert_eq!(f, flipped, "{theta}");
        }
    }

    #[test]
    fn a_segment_and_its_reverse_fold_alike() {
        for k in 0..64 {
            let a = k as f64 * 0.1;
            let d = DVec2::new(a.cos(), a.sin());
            let (t, u) = (direction_angle(d), direction_angle(-d));
            assert!((t - u).abs() < 1e-12, "{a}: {t} vs {u}");
        }
    }

    #[test]
    fn arc_bounds_take_the_extremes_it_passes() {
        let (lo, hi) = arc_bounds(DVec2::ZERO, 1.0, 0.0, PI);
        assert!((lo - DVec2::new(-1.0, 0.0)).length() < 1e-12);
        assert!((hi - DVec2::new(1.0, 1.0)).length() < 1e-12);
        let (lo, hi) = arc_bounds(DVec2::ZERO, 2.0, 0.1, 0.2);
        assert!(lo.x > 1.9 && hi.y < 0.41);
    }
}
