//! Intersections of carriers: lines (a point and a direction) and circles.
//!
//! Results come in a documented, deterministic order so that programs that pick "the first
//! intersection" mean the same point every time:
//! - line–circle: in the order met when walking the line along its direction;
//! - circle–circle: first the point to the left of the way from the first centre to the second
//!   (counter-clockwise side), then the one to the right. Tangent carriers give one point.

use glam::DVec2;

use super::Tol;

/// The intersection of two lines, or `None` when they are parallel (within tolerance).
pub fn line_line(p1: DVec2, d1: DVec2, p2: DVec2, d2: DVec2, tol: &Tol) -> Option<DVec2> {
    let (u1, u2) = (d1.normalize_or_zero(), d2.normalize_or_zero());
    let denom = u1.perp_dot(u2);
    if denom.abs() <= tol.angle() {
        return None;
    }
    let s = (p2 - p1).perp_dot(u2) / denom;
    Some(p1 + s * u1)
}

/// The points where a line meets a circle.
pub fn line_circle(p: DVec2, d: DVec2, c: DVec2, r: f64, tol: &Tol) -> Vec<DVec2> {
    let u = d.normalize_or_zero();
    // Foot of the perpendicular from the centre.
    let s0 = (c - p).dot(u);
    let foot = p + s0 * u;
    let h = (c - foot).length();
    if h > r + tol.eps {
        Vec::new()
    } else if (h - r).abs() <= tol.eps {
        vec![foot]
    } else {
        let half = (r * r - h * h).max(0.0).sqrt();
        vec![foot - half * u, foot + half * u]
    }
}

/// The points where two circles meet; empty for concentric or separate circles.
pub fn circle_circle(c1: DVec2, r1: f64, c2: DVec2, r2: f64, tol: &Tol) -> Vec<DVec2> {
    let v = c2 - c1;
    let dist = v.length();
    if dist <= tol.eps {
        return Vec::new();
    }
    if dist > r1 + r2 + tol.eps || dist < (r1 - r2).abs() - tol.eps {
        return Vec::new();
    }
    let u = v / dist;
    let a = ((r1 * r1 - r2 * r2 + dist * dist) / (2.0 * dist)).clamp(-r1, r1);
    let mid = c1 + a * u;
    let h2 = r1 * r1 - a * a;
    let tangent = (dist - (r1 + r2)).abs() <= tol.eps || (dist - (r1 - r2).abs()).abs() <= tol.eps;
    if tangent || h2 <= 0.0 {
        return vec![mid];
    }
    let h = h2.sqrt();
    let left = DVec2::new(-u.y, u.x);
    vec![mid + h * left, mid - h * left]
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: Tol = Tol { eps: 1e-9 };

    #[test]
    fn lines_meet_or_are_parallel() {
        let p = line_line(
            DVec2::ZERO,
            DVec2::X,
            DVec2::new(2.0, -1.0),
            DVec2::new(0.0, 3.0),
            &T,
        );
        assert_eq!(p, Some(DVec2::new(2.0, 0.0)));
        assert!(line_line(DVec2::ZERO, DVec2::X, DVec2::Y, DVec2::X * 2.0, &T).is_none());
    }

    #[test]
    fn line_circle_cases() {
        let c = DVec2::ZERO;
        assert_eq!(
            line_circle(DVec2::new(-5.0, 0.0), DVec2::X, c, 1.0, &T).len(),
            2
        );
        let t = line_circle(DVec2::new(-5.0, 1.0), DVec2::X, c, 1.0, &T);
        assert_eq!(t, vec![DVec2::new(0.0, 1.0)]);
        assert!(line_circle(DVec2::new(-5.0, 2.0), DVec2::X, c, 1.0, &T).is_empty());
        let pts = line_circle(DVec2::new(-5.0, 0.0), DVec2::X, c, 1.0, &T);
        assert!(pts[0].x < pts[1].x, "ordered along the line");
    }

    #[test]
    fn vesica_piscis() {
        let pts = circle_circle(DVec2::ZERO, 1.0, DVec2::X, 1.0, &T);
        assert_eq!(pts.len(), 2);
        let h = 3f64.sqrt() / 2.0;
        assert!((pts[0] - DVec2::new(0.5, h)).length() < 1e-12, "left first");
        assert!((pts[1] - DVec2::new(0.5, -h)).length() < 1e-12);
        assert_eq!(
            circle_circle(DVec2::ZERO, 1.0, DVec2::X * 2.0, 1.0, &T).len(),
            1
        );
        assert!(circle_circle(DVec2::ZERO, 1.0, DVec2::ZERO, 2.0, &T).is_empty());
    }
}
