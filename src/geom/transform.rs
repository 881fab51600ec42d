//! Similarity transformations of the plane: `p ↦ M p + t` with `M` a rotation (or reflection)
//! times a uniform scale.

use glam::{DMat2, DVec2};

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Similarity {
    /// The linear part, a scaled rotation or scaled reflection.
    pub m: DMat2,
    pub t: DVec2,
}

impl Default for Similarity {
    fn default() -> Self {
        Similarity::IDENTITY
    }
}

impl Similarity {
    pub const IDENTITY: Similarity = Similarity {
        m: DMat2::IDENTITY,
        t: DVec2::ZERO,
    };

    pub fn translate(v: DVec2) -> Similarity {
        Similarity {
            m: DMat2::IDENTITY,
            t: v,
        }
    }

    /// Rotation by `angle` (radians, counter-clockwise) about `center`.
    pub fn rotate(angle: f64, center: DVec2) -> Similarity {
        let m = DMat2::from_angle(angle);
        Similarity {
            m,
            t: center - m * center,
        }
    }

    /// Uniform scaling by `k` about `center`.
    pub fn scale(k: f64, center: DVec2) -> Similarity {
        let m = DMat2::from_diagonal(DVec2::splat(k));
        Similarity {
            m,
            t: center - m * center,
        }
    }

    /// Reflection in the line through `p` with direction `dir` (need not be unit length).
    pub fn reflect(p: DVec2, dir: DVec2) -> Similarity {
        let d = dir.normalize();
        // Householder form: 2 d dᵀ − I.
        let m = DMat2::from_cols(
            DVec2::new(2.0 * d.x * d.x - 1.0, 2.0 * d.x * d.y),
            DVec2::new(2.0 * d.x * d.y, 2.0 * d.y * d.y - 1.0),
        );
        Similarity { m, t: p - m * p }
    }

    /// The similarity that maps `a0 → a1` and `b0 → b1`, orientation-preserving, or with a
    /// reflection when `reflect` is set. `None` when `a0 = b0` or `a1 = b1`.
    pub fn from_pairs(a0: DVec2, b0: DVec2, a1: DVec2, b1: DVec2, reflect: bool) -> Option<Self> {
        let u = b0 - a0;
        let v = b1 - a1;
        let uu = u.length_squared();
        if uu == 0.0 || v.length_squared() == 0.0 {
            return None;
        }
        // Complex arithmetic: z ↦ k z (or k z̄) with k = v / u (or v / ū).
        let u = if reflect { DVec2::new(u.x, -u.y) } else { u };
        let k = DVec2::new(u.x * v.x + u.y * v.y, u.x * v.y - u.y * v.x) / uu;
        let rot = DMat2::from_cols(DVec2::new(k.x, k.y), DVec2::new(-k.y, k.x));
        let m = if reflect {
            rot * DMat2::from_diagonal(DVec2::new(1.0, -1.0))
        } else {
            rot
        };
        Some(Similarity { m, t: a1 - m * a0 })
    }

    pub fn apply(&self, p: DVec2) -> DVec2 {
        self.m * p + self.t
    }

    pub fn apply_vector(&self, v: DVec2) -> DVec2 {
        self.m * v
    }

    /// `self ∘ other`: first `other`, then `self`.
    pub fn then_after(&self, other: &Similarity) -> Similarity {
        Similarity {
            m: self.m * other.m,
            t: self.m * other.t + self.t,
        }
    }

    /// First `self`, then `next`.
    pub fn then(&self, next: &Similarity) -> Similarity {
        next.then_after(self)
    }

    pub fn inverse(&self) -> Similarity {
        let mi = self.m.inverse();
        Similarity {
            m: mi,
            t: -(mi * self.t),
        }
    }

    /// The image of the arc of circle (`center`, `radius`) from angle `start` to `end`
    /// (counter-clockwise): its centre, radius and start angle in (−π, π]; its sweep is the
    /// arc's. A reflection reverses the arc's sense, so its image starts at the image of its end.
    pub fn arc_image(&self, center: DVec2, radius: f64, start: f64, end: f64) -> (DVec2, f64, f64) {
        let c = self.apply(center);
        let from = if self.is_reflection() { end } else { start };
        let p = self.apply(center + radius * DVec2::new(from.cos(), from.sin())) - c;
        (c, radius * self.scale_factor(), p.y.atan2(p.x))
    }

    pub fn det(&self) -> f64 {
        self.m.determinant()
    }

    pub fn is_reflection(&self) -> bool {
        self.det() < 0.0
    }

    /// The uniform scale factor.
    pub fn scale_factor(&self) -> f64 {
        self.det().abs().sqrt()
    }

    /// The angle the image of the x axis makes (radians, in (−π, π]).
    pub fn rotation_angle(&self) -> f64 {
        let c = self.m.x_axis;
        c.y.atan2(c.x)
    }

    /// Row-major 2×3 matrix `[[a, b, tx], [c, d, ty]]`.
    pub fn to_rows(&self) -> [[f64; 3]; 2] {
        [
            [self.m.x_axis.x, self.m.y_axis.x, self.t.x],
            [self.m.x_axis.y, self.m.y_axis.y, self.t.y],
        ]
    }

    #[cfg(test)]
    /// Whether the matrix is a similarity within `rel` (columns orthogonal, equal length).
    fn is_similarity(&self, rel: f64) -> bool {
        let (a, b) = (self.m.x_axis, self.m.y_axis);
        let s = a.length().max(b.length());
        s > 0.0 && (a.length() - b.length()).abs() <= rel * s && a.dot(b).abs() <= rel * s * s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: DVec2, b: DVec2) -> bool {
        (a - b).length() < 1e-12
    }

    #[test]
    fn from_pairs_maps_both_points() {
        let (a0, b0) = (DVec2::new(1.0, 2.0), DVec2::new(3.0, 5.0));
        let (a1, b1) = (DVec2::new(-1.0, 0.0), DVec2::new(4.0, -2.0));
        for reflect in [false, true] {
            let t = Similarity::from_pairs(a0, b0, a1, b1, reflect).unwrap();
            assert!(close(t.apply(a0), a1) && close(t.apply(b0), b1));
            assert_eq!(t.is_reflection(), reflect);
            assert!(t.is_similarity(1e-12));
        }
    }

    #[test]
    fn inverse_and_composition() {
        let t = Similarity::rotate(0.7, DVec2::new(1.0, 1.0))
            .then(&Similarity::scale(2.5, DVec2::new(-3.0, 0.5)))
            .then(&Similarity::reflect(DVec2::ZERO, DVec2::new(1.0, 2.0)));
        let p = DVec2::new(0.3, -4.0);
        assert!(close(t.inverse().apply(t.apply(p)), p));
        assert!((t.scale_factor() - 2.5).abs() < 1e-12);
        assert!(t.is_reflection());
    }

    #[test]
    fn reflection_fixes_its_line() {
        let r = Similarity::reflect(DVec2::new(1.0, 0.0), DVec2::new(1.0, 1.0));
        assert!(close(r.apply(DVec2::new(3.0, 2.0)), DVec2::new(3.0, 2.0)));
        assert!(close(r.apply(DVec2::new(1.0, 1.0)), DVec2::new(2.0, 0.0)));
    }
}
