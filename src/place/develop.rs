//! The stones of §4.1 as voxel stones: each [`Surface`] is a [`Development`], so a carving on
//! it is simulated along its normals (`crate::stone::posed`) and read back in its unfolded
//! state.

use std::f64::consts::{FRAC_PI_2, PI};

use glam::{DVec2, DVec3};

use super::surface::Surface;
use crate::geom::develop::Development;

/// `a / sin(a)`, the azimuthal map's stretch across the meridians at polar angle `a`.
fn a_over_sin(a: f64) -> f64 {
    if a < 1e-4 {
        1.0 + a * a / 6.0
    } else {
        a / a.sin()
    }
}

impl Development for Surface {
    fn describe(&self) -> String {
        Surface::describe(self)
    }

    fn point(&self, p: DVec2) -> DVec3 {
        Surface::point(self, p)
    }

    fn normal(&self, p: DVec2) -> DVec3 {
        Surface::normal(self, p)
    }

    fn on_stone(&self, p: DVec2) -> bool {
        self.outside_by(p) == 0.0
    }

    fn bounds(&self) -> (DVec2, DVec2) {
        match self {
            Surface::Cylinder(c) => {
                let half = PI * c.radius * c.proud;
                (DVec2::new(-half, 0.0), DVec2::new(half, c.height))
            }
            Surface::Squinch(s) => {
                let half = 0.5 * s.width;
                (DVec2::new(-half, 0.0), DVec2::new(half, s.profile_length()))
            }
            Surface::Hemisphere(h) => {
                let r = FRAC_PI_2 * h.radius;
                (DVec2::splat(-r), DVec2::splat(r))
            }
            Surface::Archstone(a) => {
                let lo = a.outline.iter().fold(DVec2::INFINITY, |m, p| m.min(*p));
                let hi = a.outline.iter().fold(DVec2::NEG_INFINITY, |m, p| m.max(*p));
                (lo, hi)
            }
        }
    }

    fn reach(&self, p: DVec2, d: f64, depth: f64) -> f64 {
        // A point within d of the normal line at p, at least `inner` from the axis or centre the
        // normals meet at, is at most θ = asin(d / inner) round from it; its column is at most
        // R θ = d · (R / inner) · (θ / sin θ) away in the layout.
        let round = |radius: f64| {
            let inner = radius - depth;
            if inner <= d {
                return PI * radius;
            }
            let th = (d / inner).asin();
            d * (radius / inner) * a_over_sin(th)
        };
        match self {
            Surface::Cylinder(c) => round(c.radius) * 1.01,
            // On the dome, also stretched across the meridians by the azimuthal map.
            Surface::Hemisphere(h) => {
                let g = round(h.radius);
                let a = ((p.length() + g) / h.radius).min(FRAC_PI_2);
                g * a_over_sin(a) * 1.01
            }
            // The stone is on the convex side of the curve, where its normals spread: layout
            // distance is at most the arc over the chord of a quarter circle, π / 2√2, times d.
            Surface::Squinch(_) => d * 1.12,
            Surface::Archstone(_) => d,
        }
    }

    fn stretch(&self, z: f64) -> f64 {
        match self {
            Surface::Cylinder(c) => (c.radius + z) / c.radius,
            Surface::Hemisphere(h) => (h.radius + z) / h.radius,
            Surface::Squinch(s) if s.curve > 0.0 => (s.curve - z) / s.curve,
            _ => 1.0,
        }
        .max(1.0)
    }

    fn volume_element(&self, p: DVec2) -> [f64; 3] {
        match self {
            // (R + z) / R.
            Surface::Cylinder(c) => [1.0, 1.0 / c.radius, 0.0],
            // ((R + z) / R)² over the azimuthal map's stretch across the meridians.
            Surface::Hemisphere(h) => {
                let g = 1.0 / a_over_sin(p.length() / h.radius);
                let r = h.radius;
                [g, 2.0 * g / r, g / (r * r)]
            }
            // (r − z) / r on the curved part: the stone is on the curve's outside.
            Surface::Squinch(s) => {
                let on_curve = p.y > s.flat && p.y < s.profile_length() && s.curve > 0.0;
                if on_curve {
                    [1.0, -1.0 / s.curve, 0.0]
                } else {
                    [1.0, 0.0, 0.0]
                }
            }
            Surface::Archstone(_) => [1.0, 0.0, 0.0],
        }
    }

    fn concave_radius(&self) -> f64 {
        match self {
            Surface::Squinch(s) if s.curve > 0.0 => s.curve,
            _ => f64::INFINITY,
        }
    }

    fn view_direction(&self) -> DVec3 {
        super::view::View::for_surface(self, 1).toward
    }

    fn max_thickness(&self) -> f64 {
        match self {
            Surface::Cylinder(c) => c.radius,
            Surface::Hemisphere(h) => h.radius,
            _ => f64::INFINITY,
        }
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::place::{Cylinder, Hemisphere, Squinch};
    use crate::stone::Stone;

    #[test]
    fn the_stock_volume_of_a_developed_stone_is_the_solid_shell() {
        let (r, t) = (100.0, 20.0);
        let dome = Arc::new(Surface::Hemisphere(Hemisphere { radius: r }));
        let s = Stone::developed(dome, t, 1.0, 1 << 30).unwrap();
        let shell = 2.0 / 3.0 * PI * (r * r * r - (r - t).powi(3));
        let v = s.stock_volume();
        assert!((v / shell - 1.0).abs() < 0.01, "{v} vs {shell}");

        let col = Arc::new(Surface::Cylinder(Cylinder {
            radius: r,
            height: 50.0,
            proud: 0.5,
        }));
        let s = Stone::developed(col, t, 0.5, 1 << 30).unwrap();
        let half_shell = 0.5 * PI * (r * r - (r - t).powi(2)) * 50.0;
        assert!((s.stock_volume() / half_shell - 1.0).abs() < 1e-3);

        let sq = Squinch {
            width: 100.0,
            flat: 50.0,
            curve: 80.0,
        };
        let s = Stone::developed(Arc::new(Surface::Squinch(sq.clone())), t, 0.5, 1 << 30).unwrap();
        let want =
            100.0 * (50.0 * t + FRAC_PI_2 * ((sq.curve + t).powi(2) - sq.curve.powi(2)) / 2.0);
        assert!(
            (s.stock_volume() / want - 1.0).abs() < 2e-3,
            "{} vs {want}",
            s.stock_volume()
        );
    }

    #[test]
    fn a_stone_too_thick_for_its_curvature_is_refused() {
        let dome = Arc::new(Surface::Hemisphere(Hemisphere { radius: 50.0 }));
        let e = Stone::developed(dome, 60.0, 1.0, 1 << 30).unwrap_err();
        assert_eq!(e.code, "mgr::stone::thickness");
        assert!(
            e.message.contains("50 mm behind the surface"),
            "{}",
            e.message
        );
    }
}
