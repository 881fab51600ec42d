//! Stones as surfaces (§4.1 "Placing on a Stone Surface"): each with a parametrisation by its
//! *layout coordinates* — the unfolded state a layout is drawn in — its normal, its domain and
//! the intrinsic facts placement needs.
//!
//! Layout coordinates, surface by surface:
//! - [`Cylinder`]: the development. `x` is arc length round the column from its front meridian
//!   (the one facing the viewer, −y), `y` is height above the base. Isometric.
//! - [`Squinch`]: the development. `x` along the bottom edge from its middle, `y` arc length up
//!   the profile. Isometric.
//! - [`Hemisphere`]: azimuthal equidistant about the top (the pole): `|p|` is the distance from
//!   the top measured along the surface, `atan2(p)` the azimuth. Not isometric — no map of a
//!   sphere is — but radial lengths are kept (Figure 4.17's "unfolded state").
//! - [`Archstone`]: coordinates in the plane of the stone's face.
//!
//! World axes: z up, the viewer in front at −y. The normal is the one on the free side of the
//! stone, where the pattern is drawn and seen.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use glam::{DVec2, DVec3};

use crate::diag::Diagnostic;

/// An engaged column (the Tomb of Mama Hatun's entrance, Figures 4.9–4.11): a vertical circular
/// cylinder about the z axis, base at z = 0, of which the part `proud` of a full turn, centred on
/// the front, stands out of the wall (1 for a free-standing column).
#[derive(Debug, Clone, PartialEq)]
pub struct Cylinder {
    pub radius: f64,
    pub height: f64,
    /// The fraction of the circumference standing proud of the wall, in (0, 1].
    pub proud: f64,
}

/// A curved squinch (Figures 4.12–4.15), modelled as a developable sweep.
///
/// The thesis: muqarnas cells "are constructed according to the triangular cell structure of
/// their plane projections … The cells are then raised and the curved surfaces expand between
/// the edge of the lower cell and the corner of the cell above" (after Dold-Samplonius), and
/// Figure 4.13 shows "the developable surface inside this particular squinch … that develops
/// upwards then curves". The model: a planar profile swept along the straight bottom edge (the
/// lower cell's edge), a generalised cylinder and so developable. The profile rises vertically
/// for `flat` (the flat area most of the pattern lies on), then turns towards the viewer on a
/// quarter circle of radius `curve`, ending horizontal at the depth of the cell's corner. The
/// surface is concave: its free side (where the mason stands) is the side its profile turns to.
/// The thesis adds that a *curved* bottom edge would make the surface non-developable; that case
/// is not modelled.
#[derive(Debug, Clone, PartialEq)]
pub struct Squinch {
    /// Length of the bottom edge.
    pub width: f64,
    /// Height of the vertical part.
    pub flat: f64,
    /// Radius of the curved part.
    pub curve: f64,
}

/// A hemispherical stone (the Buruciye Madrasa in Sivas, Figures 4.16–4.18), centre at the
/// origin, top (pole) at z = radius, rim in the plane z = 0. Convex: drawn on the outside.
#[derive(Debug, Clone, PartialEq)]
pub struct Hemisphere {
    pub radius: f64,
}

/// An orthonormal frame of a plane in space.
#[derive(Debug, Clone, PartialEq)]
pub struct Plane {
    pub origin: DVec3,
    pub x_axis: DVec3,
    pub y_axis: DVec3,
}

impl Default for Plane {
    /// The vertical plane y = 0 facing the viewer: layout x along world x, layout y up.
    fn default() -> Plane {
        Plane {
            origin: DVec3::ZERO,
            x_axis: DVec3::X,
            y_axis: DVec3::Z,
        }
    }
}

/// A flat archstone (the arch of the Mahperi Huand Hatun Complex, Figures 4.19–4.20): a polygon
/// in a plane, a square for the ordinary tiles, an acute trapezoid at the crown.
#[derive(Debug, Clone, PartialEq)]
pub struct Archstone {
    /// Corners of the face in order, in plane coordinates.
    pub outline: Vec<DVec2>,
    pub plane: Plane,
}

impl Archstone {
    /// A square tile of side `width`, its bottom edge centred on the origin.
    pub fn square(width: f64) -> Archstone {
        // A trapezoid whose two widths and height are equal.
        Archstone::crown(width, width, width)
    }

    /// The crown stone: a symmetric trapezoid, `bottom` wide at the intrados (its narrowest, where
    /// Figure 4.20 starts the grid), `top` wide at the extrados, `height` tall.
    pub fn crown(bottom: f64, top: f64, height: f64) -> Archstone {
        let (b, t) = (0.5 * bottom, 0.5 * top);
        Archstone {
            outline: vec![
                DVec2::new(-b, 0.0),
                DVec2::new(b, 0.0),
                DVec2::new(t, height),
                DVec2::new(-t, height),
            ],
            plane: Plane::default(),
        }
    }

    /// The closed outline as segments.
    pub fn edges(&self) -> Vec<(DVec2, DVec2)> {
        let n = self.outline.len();
        (0..n)
            .map(|i| (self.outline[i], self.outline[(i + 1) % n]))
            .collect()
    }

    /// The width of the face along the horizontal line at height `y` (the sum of the lengths
    /// inside), from the outline.
    pub fn width_at(&self, y: f64) -> f64 {
        let mut xs: Vec<f64> = self
            .edges()
            .into_iter()
            .filter(|(a, b)| (a.y - y) * (b.y - y) <= 0.0 && a.y != b.y)
            .map(|(a, b)| a.x + (b.x - a.x) * (y - a.y) / (b.y - a.y))
            .collect();
        xs.sort_by(f64::total_cmp);
        xs.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * (1.0 + a.abs()));
        xs.chunks(2)
            .filter(|c| c.len() == 2)
            .map(|c| c[1] - c[0])
            .sum()
    }

    fn inside(&self, p: DVec2) -> bool {
        let mut inside = false;
        for (a, b) in self.edges() {
            if (a.y > p.y) != (b.y > p.y) {
                let x = a.x + (p.y - a.y) * (b.x - a.x) / (b.y - a.y);
                if p.x < x {
                    inside = !inside;
                }
            }
        }
        inside
    }

    fn distance_to_outline(&self, p: DVec2) -> f64 {
        self.edges()
            .into_iter()
            .map(|(a, b)| {
                let d = b - a;
                let t =
                    ((p - a).dot(d) / d.length_squared().max(f64::MIN_POSITIVE)).clamp(0.0, 1.0);
                (p - (a + t * d)).length()
            })
            .fold(f64::INFINITY, f64::min)
    }
}

impl Squinch {
    /// A squinch raised on a triangular plan cell: two edges `a` and `b` meeting at the corner at
    /// `angle` (radians; usually 90°, 45° or 135°, after Dold-Samplonius) and a `rise`. The bottom
    /// edge is the cell's third side; the curved part reaches back to the corner, so its radius is
    /// the cell's depth (the corner's distance from that side) and the flat part is what remains
    /// of the rise.
    pub fn from_plan(a: f64, b: f64, angle: f64, rise: f64) -> Result<Squinch, Diagnostic> {
        let w = (a * a + b * b - 2.0 * a * b * angle.cos()).max(0.0).sqrt();
        let depth = a * b * angle.sin() / w;
        let s = Squinch {
            width: w,
            flat: rise - depth,
            curve: depth,
        };
        if !(a > 0.0 && b > 0.0 && angle > 0.0 && angle < PI && rise.is_finite()) {
            return Err(bad_surface(format!(
                "a plan cell needs two positive edges and an angle between 0° and 180°, not {a}, {b} and {:.1}°",
                angle.to_degrees()
            )));
        }
        if s.flat < 0.0 {
            return Err(bad_surface(format!(
                "a rise of {rise:.1} mm is less than the plan cell's depth of {depth:.1} mm: the curved part would not reach the corner"
            )));
        }
        Ok(s)
    }

    /// Total length of the profile (the development's height).
    pub fn profile_length(&self) -> f64 {
        self.flat + FRAC_PI_2 * self.curve
    }

    /// The profile at arc length `s`: (depth y, height z) and the unit tangent. Extended below
    /// the base vertically and above the top horizontally, so the map is total.
    fn profile(&self, s: f64) -> (DVec2, DVec2) {
        let (f, r) = (self.flat, self.curve);
        if s <= f {
            (DVec2::new(0.0, s), DVec2::new(0.0, 1.0))
        } else if s <= self.profile_length() && r > 0.0 {
            let phi = (s - f) / r;
            (
                DVec2::new(-r * (1.0 - phi.cos()), f + r * phi.sin()),
                DVec2::new(-phi.sin(), phi.cos()),
            )
        } else {
            let over = s - self.profile_length();
            (DVec2::new(-r - over, f + r), DVec2::new(-1.0, 0.0))
        }
    }
}

/// A stone surface.
#[derive(Debug, Clone, PartialEq)]
pub enum Surface {
    Cylinder(Cylinder),
    Squinch(Squinch),
    Hemisphere(Hemisphere),
    Archstone(Archstone),
}

impl From<Cylinder> for Surface {
    fn from(s: Cylinder) -> Surface {
        Surface::Cylinder(s)
    }
}
impl From<Squinch> for Surface {
    fn from(s: Squinch) -> Surface {
        Surface::Squinch(s)
    }
}
impl From<Hemisphere> for Surface {
    fn from(s: Hemisphere) -> Surface {
        Surface::Hemisphere(s)
    }
}
impl From<Archstone> for Surface {
    fn from(s: Archstone) -> Surface {
        Surface::Archstone(s)
    }
}

pub(crate) fn bad_surface(message: String) -> Diagnostic {
    Diagnostic::error("mgr::place::bad-surface", message)
        .with_help("give the stone finite, positive dimensions")
}

fn positive(x: f64) -> bool {
    x.is_finite() && x > 0.0
}

impl Surface {
    pub fn name(&self) -> &'static str {
        match self {
            Surface::Cylinder(_) => "column",
            Surface::Squinch(_) => "squinch",
            Surface::Hemisphere(_) => "hemisphere",
            Surface::Archstone(_) => "archstone",
        }
    }

    /// Whether the dimensions make a surface; every placement checks this first.
    pub fn validate(&self) -> Result<(), Diagnostic> {
        match self {
            Surface::Cylinder(c) => {
                if !(positive(c.radius) && positive(c.height)) {
                    return Err(bad_surface(format!(
                        "a column needs a positive radius and height, not {} and {}",
                        c.radius, c.height
                    )));
                }
                if !(c.proud > 0.0 && c.proud <= 1.0) {
                    return Err(bad_surface(format!(
                        "the part of a column standing proud of the wall is a fraction of its circumference in (0, 1], not {}",
                        c.proud
                    )));
                }
            }
            Surface::Squinch(s) => {
                if !(positive(s.width) && s.flat.is_finite() && s.flat >= 0.0 && positive(s.curve))
                {
                    return Err(bad_surface(format!(
                        "a squinch needs a positive width and curve radius and a flat part of zero or more, not {}, {} and {}",
                        s.width, s.curve, s.flat
                    )));
                }
            }
            Surface::Hemisphere(h) => {
                if !positive(h.radius) {
                    return Err(bad_surface(format!(
                        "a hemisphere needs a positive radius, not {}",
                        h.radius
                    )));
                }
            }
            Surface::Archstone(a) => {
                let n = a.outline.len();
                let area: f64 = (0..n)
                    .map(|i| a.outline[i].perp_dot(a.outline[(i + 1) % n]))
                    .sum::<f64>()
                    * 0.5;
                let p = &a.plane;
                let frame_ok = (p.x_axis.length() - 1.0).abs() < 1e-9
                    && (p.y_axis.length() - 1.0).abs() < 1e-9
                    && p.x_axis.dot(p.y_axis).abs() < 1e-9
                    && p.origin.is_finite();
                let encloses = area.abs() > 0.0;
                if n < 3 || !a.outline.iter().all(|q| q.is_finite()) || !encloses {
                    return Err(bad_surface(format!(
                        "an archstone's outline needs at least three corners enclosing an area ({n} given)"
                    )));
                }
                if !frame_ok {
                    return Err(bad_surface(
                        "an archstone's plane needs two perpendicular unit axes".to_string(),
                    ));
                }
            }
        }
        Ok(())
    }

    /// A one-line description with fixed decimals (listings, `print`).
    pub fn describe(&self) -> String {
        use crate::shape::listing_num as num;
        match self {
            Surface::Cylinder(c) => format!(
                "column of radius {} mm, {} mm tall, {} of its circumference proud of the wall",
                num(c.radius),
                num(c.height),
                num(c.proud)
            ),
            Surface::Squinch(s) => format!(
                "squinch {} mm wide, flat for {} mm, then curved on a radius of {} mm",
                num(s.width),
                num(s.flat),
                num(s.curve)
            ),
            Surface::Hemisphere(h) => format!("hemisphere of radius {} mm", num(h.radius)),
            Surface::Archstone(a) => {
                let corners: Vec<String> = a
                    .outline
                    .iter()
                    .map(|p| format!("({}, {})", num(p.x), num(p.y)))
                    .collect();
                format!("archstone with corners {}", corners.join(", "))
            }
        }
    }

    /// The stone's boundary in layout coordinates (its unfolded outline): the development's
    /// rectangle on the column (the part standing proud) and the squinch, the rim on the
    /// hemisphere (a circle of radius πR/2 in the azimuthal map), the face's polygon on an
    /// archstone.
    pub fn outline(&self) -> Vec<crate::shape::Element> {
        use crate::shape::element::rectangle;
        use crate::shape::Element;
        match self {
            Surface::Cylinder(c) => {
                let half = PI * c.radius * c.proud;
                rectangle(DVec2::new(-half, 0.0), DVec2::new(half, c.height))
            }
            Surface::Squinch(s) => {
                let half = 0.5 * s.width;
                rectangle(DVec2::new(-half, 0.0), DVec2::new(half, s.profile_length()))
            }
            Surface::Hemisphere(h) => vec![Element::circle(DVec2::ZERO, FRAC_PI_2 * h.radius)],
            Surface::Archstone(a) => a
                .edges()
                .into_iter()
                .map(|(p, q)| Element::segment(p, q))
                .collect(),
        }
    }

    /// Lines of the unfolded outline where the surface changes (the squinch's fold, where the
    /// flat part turns into the curved one); none on the other stones.
    pub fn folds(&self) -> Vec<crate::shape::Element> {
        match self {
            Surface::Squinch(s) if s.flat > 0.0 => {
                let half = 0.5 * s.width;
                vec![crate::shape::Element::segment(
                    DVec2::new(-half, s.flat),
                    DVec2::new(half, s.flat),
                )]
            }
            _ => Vec::new(),
        }
    }

    /// Whether paper lies on the surface without stretching.
    pub fn is_developable(&self) -> bool {
        !matches!(self, Surface::Hemisphere(_))
    }

    /// Whether the free side is convex everywhere, so that a taut rope lies on the surface (it
    /// follows a geodesic); over a concave part a taut rope runs straight through the air.
    pub fn is_convex_or_flat(&self) -> bool {
        !matches!(self, Surface::Squinch(_))
    }

    /// A characteristic size: the diagonal of the stone's bounding box.
    pub fn size(&self) -> f64 {
        match self {
            Surface::Cylinder(c) => (4.0 * c.radius * c.radius + c.height * c.height).sqrt(),
            Surface::Squinch(s) => {
                let (w, h, d) = (s.width, s.flat + s.curve, s.curve);
                (w * w + h * h + d * d).sqrt()
            }
            Surface::Hemisphere(h) => 2.0 * h.radius * 2f64.sqrt(),
            Surface::Archstone(a) => {
                let lo = a.outline.iter().fold(DVec2::INFINITY, |m, p| m.min(*p));
                let hi = a.outline.iter().fold(DVec2::NEG_INFINITY, |m, p| m.max(*p));
                (hi - lo).length()
            }
        }
    }

    /// The point of the surface at layout coordinates `p`. Defined everywhere (the surfaces are
    /// continued past their edges); [`Surface::outside_by`] tells whether `p` is on the stone.
    pub fn point(&self, p: DVec2) -> DVec3 {
        match self {
            Surface::Cylinder(c) => {
                let t = p.x / c.radius;
                DVec3::new(c.radius * t.sin(), -c.radius * t.cos(), p.y)
            }
            Surface::Squinch(s) => {
                let (q, _) = s.profile(p.y);
                DVec3::new(p.x, q.x, q.y)
            }
            Surface::Hemisphere(h) => {
                let rho = p.length();
                let a = rho / h.radius;
                // R sin(a) / rho, continued smoothly to 1 at the pole.
                let k = if a > 1e-4 {
                    h.radius * a.sin() / rho
                } else {
                    1.0 - a * a / 6.0
                };
                DVec3::new(k * p.x, k * p.y, h.radius * a.cos())
            }
            Surface::Archstone(a) => a.plane.origin + p.x * a.plane.x_axis + p.y * a.plane.y_axis,
        }
    }

    /// The partial derivatives of [`Surface::point`] along layout x and y.
    pub fn jacobian(&self, p: DVec2) -> (DVec3, DVec3) {
        match self {
            Surface::Cylinder(c) => {
                let t = p.x / c.radius;
                (DVec3::new(t.cos(), t.sin(), 0.0), DVec3::Z)
            }
            Surface::Squinch(s) => {
                let (_, t) = s.profile(p.y);
                (DVec3::X, DVec3::new(0.0, t.x, t.y))
            }
            Surface::Hemisphere(h) => {
                let rho = p.length();
                let a = rho / h.radius;
                let k = if a > 1e-4 {
                    h.radius * a.sin() / rho
                } else {
                    1.0 - a * a / 6.0
                };
                let e = if rho > 0.0 { p / rho } else { DVec2::X };
                let n = DVec2::new(-e.y, e.x);
                // Radially: along the meridian, unit speed. Across: scaled by k.
                let radial = DVec3::new(a.cos() * e.x, a.cos() * e.y, -a.sin());
                let across = DVec3::new(n.x, n.y, 0.0) * k;
                let j = |v: DVec2| radial * v.dot(e) + across * v.dot(n);
                (j(DVec2::X), j(DVec2::Y))
            }
            Surface::Archstone(a) => (a.plane.x_axis, a.plane.y_axis),
        }
    }

    /// The unit normal on the free side at layout coordinates `p`.
    pub fn normal(&self, p: DVec2) -> DVec3 {
        match self {
            Surface::Cylinder(c) => {
                let t = p.x / c.radius;
                DVec3::new(t.sin(), -t.cos(), 0.0)
            }
            Surface::Squinch(s) => {
                let (_, t) = s.profile(p.y);
                DVec3::new(0.0, -t.y, t.x)
            }
            Surface::Hemisphere(h) => self.point(p) / h.radius,
            Surface::Archstone(a) => a.plane.x_axis.cross(a.plane.y_axis),
        }
    }

    /// The layout coordinates of the surface point nearest to `x` (the inverse of
    /// [`Surface::point`] on the stone).
    pub fn to_layout(&self, x: DVec3) -> DVec2 {
        match self {
            Surface::Cylinder(c) => DVec2::new(c.radius * x.x.atan2(-x.y), x.z),
            Surface::Squinch(s) => {
                let (f, r) = (s.flat, s.curve);
                let (y, z) = (x.y, x.z);
                let s_of = if z <= f {
                    z
                } else if y <= -r {
                    s.profile_length() + (-r - y)
                } else {
                    // On the quarter circle about (−r, f).
                    let phi = (z - f).atan2(y + r).clamp(0.0, FRAC_PI_2);
                    f + r * phi
                };
                DVec2::new(x.x, s_of)
            }
            Surface::Hemisphere(h) => {
                let rxy = (x.x * x.x + x.y * x.y).sqrt();
                let a = rxy.atan2(x.z);
                let b = x.y.atan2(x.x);
                h.radius * a * DVec2::new(b.cos(), b.sin())
            }
            Surface::Archstone(a) => {
                let d = x - a.plane.origin;
                DVec2::new(d.dot(a.plane.x_axis), d.dot(a.plane.y_axis))
            }
        }
    }

    /// How far (in layout units, i.e. along the surface) `p` lies outside the stone; 0 on it.
    pub fn outside_by(&self, p: DVec2) -> f64 {
        let excess = |v: f64, lo: f64, hi: f64| (lo - v).max(v - hi).max(0.0);
        match self {
            Surface::Cylinder(c) => {
                let half = PI * c.radius * c.proud;
                DVec2::new(excess(p.x, -half, half), excess(p.y, 0.0, c.height)).length()
            }
            Surface::Squinch(s) => {
                let half = 0.5 * s.width;
                DVec2::new(
                    excess(p.x, -half, half),
                    excess(p.y, 0.0, s.profile_length()),
                )
                .length()
            }
            Surface::Hemisphere(h) => (p.length() - FRAC_PI_2 * h.radius).max(0.0),
            Surface::Archstone(a) => {
                if a.inside(p) {
                    0.0
                } else {
                    a.distance_to_outline(p)
                }
            }
        }
    }

    /// The unit vector in space of the direction at angle `theta` (from layout x) at the
    /// surface point with layout coordinates `c`, for drawing circles and arcs about `c`.
    ///
    /// On developable stones this is the development's direction. On the hemisphere the angle
    /// is kept relative to the meridian through `c` (the azimuthal map keeps the meridians), so
    /// what lies "outwards" on the layout lies outwards on the dome.
    pub fn direction(&self, c: DVec2, theta: f64) -> DVec3 {
        let (jx, jy) = self.jacobian(c);
        match self {
            Surface::Hemisphere(h) => {
                let rho = c.length();
                let a = rho / h.radius;
                let b = if rho > 0.0 { c.y.atan2(c.x) } else { 0.0 };
                let phi = theta - b;
                let e_a = DVec3::new(a.cos() * b.cos(), a.cos() * b.sin(), -a.sin());
                let e_b = DVec3::new(-b.sin(), b.cos(), 0.0);
                phi.cos() * e_a + phi.sin() * e_b
            }
            _ => (theta.cos() * jx + theta.sin() * jy).normalize_or_zero(),
        }
    }

    /// Lines of the parameter mesh in layout coordinates, for pictures of the stone: about
    /// `n` lines each way.
    pub fn mesh(&self, n: usize) -> Vec<Vec<DVec2>> {
        let n = n.clamp(2, 200);
        let steps = 96;
        let line = |a: DVec2, b: DVec2| -> Vec<DVec2> {
            (0..=steps)
                .map(|i| a.lerp(b, i as f64 / steps as f64))
                .collect()
        };
        let mut out = Vec::new();
        match self {
            Surface::Cylinder(c) => {
                let half = PI * c.radius * c.proud;
                for i in 0..=2 * n {
                    let x = -half + 2.0 * half * i as f64 / (2 * n) as f64;
                    out.push(line(DVec2::new(x, 0.0), DVec2::new(x, c.height)));
                }
                for j in 0..=n {
                    let y = c.height * j as f64 / n as f64;
                    out.push(line(DVec2::new(-half, y), DVec2::new(half, y)));
                }
            }
            Surface::Squinch(s) => {
                let (half, top) = (0.5 * s.width, s.profile_length());
                for i in 0..=n {
                    let x = -half + s.width * i as f64 / n as f64;
                    out.push(line(DVec2::new(x, 0.0), DVec2::new(x, top)));
                }
                for j in 0..=n {
                    let y = top * j as f64 / n as f64;
                    out.push(line(DVec2::new(-half, y), DVec2::new(half, y)));
                }
            }
            Surface::Hemisphere(h) => {
                let rim = FRAC_PI_2 * h.radius;
                for i in 0..2 * n {
                    let b = TAU * i as f64 / (2 * n) as f64;
                    out.push(line(DVec2::ZERO, rim * DVec2::new(b.cos(), b.sin())));
                }
                for j in 1..=n {
                    let rho = rim * j as f64 / n as f64;
                    out.push(
                        (0..=steps * 2)
                            .map(|i| {
                                let b = TAU * i as f64 / (steps * 2) as f64;
                                rho * DVec2::new(b.cos(), b.sin())
                            })
                            .collect(),
                    );
                }
            }
            Surface::Archstone(a) => {
                let mut ring = a.outline.clone();
                if let Some(first) = a.outline.first() {
                    ring.push(*first);
                }
                out.push(ring);
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn surfaces() -> Vec<Surface> {
        vec![
            Cylinder {
                radius: 100.0,
                height: 400.0,
                proud: 0.75,
            }
            .into(),
            Squinch {
                width: 800.0,
                flat: 300.0,
                curve: 200.0,
            }
            .into(),
            Hemisphere { radius: 300.0 }.into(),
            Archstone::crown(300.0, 380.0, 320.0).into(),
        ]
    }

    #[test]
    fn the_jacobian_is_the_derivative_of_the_map() {
        let h = 1e-5;
        for s in surfaces() {
            for p in [
                DVec2::new(10.0, 20.0),
                DVec2::new(-40.0, 330.0),
                DVec2::new(3.0, 420.0),
            ] {
                let (jx, jy) = s.jacobian(p);
                let dx = (s.point(p + DVec2::X * h) - s.point(p - DVec2::X * h)) / (2.0 * h);
                let dy = (s.point(p + DVec2::Y * h) - s.point(p - DVec2::Y * h)) / (2.0 * h);
                assert!((jx - dx).length() < 1e-6, "{} {p}", s.name());
                assert!((jy - dy).length() < 1e-6, "{} {p}", s.name());
                let n = s.normal(p);
                assert!(n.dot(jx).abs() < 1e-9 && n.dot(jy).abs() < 1e-9);
            }
        }
    }

    #[test]
    fn layout_coordinates_come_back() {
        for s in surfaces() {
            for p in [DVec2::new(10.0, 20.0), DVec2::new(-40.0, 330.0)] {
                let q = s.to_layout(s.point(p));
                assert!((p - q).length() < 1e-9, "{} {p} {q}", s.name());
            }
        }
    }

    #[test]
    fn a_right_angled_cell_gives_its_hypotenuse_and_depth() {
        let s = Squinch::from_plan(600.0, 600.0, FRAC_PI_2, 900.0).unwrap();
        assert!((s.width - 600.0 * 2f64.sqrt()).abs() < 1e-9);
        assert!((s.curve - 300.0 * 2f64.sqrt()).abs() < 1e-9);
        assert!(Squinch::from_plan(600.0, 600.0, FRAC_PI_2, 100.0).is_err());
    }
}
