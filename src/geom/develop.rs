//! The development of a curved surface: what the voxel stone (`crate::stone::develop`), the
//! posed simulation and the 5-axis writer (`crate::toolpath::cldata`) need of a stone surface,
//! without knowing which surface it is (the surfaces live in `crate::place`). It sits in `geom`
//! so that the stone and the toolpath writers, which both read it, need not reach into each
//! other.

use glam::{DVec2, DVec3};

/// A stone surface as the development of a voxel stone needs it.
pub trait Development: Send + Sync + std::fmt::Debug {
    /// What the stone is, for listings and messages ("a hemisphere of radius 150 mm").
    fn describe(&self) -> String;
    /// The surface point at layout coordinates `p`.
    fn point(&self, p: DVec2) -> DVec3;
    /// The unit normal at `p`, on the free side (out of the stone).
    fn normal(&self, p: DVec2) -> DVec3;
    /// Whether `p` lies on the stone.
    fn on_stone(&self, p: DVec2) -> bool;
    /// The layout coordinates' bounding box of the stone: (low corner, high corner).
    fn bounds(&self) -> (DVec2, DVec2);
    /// An upper bound on the layout distance from `p` of the column through any point of the
    /// stone (within `depth` of its surface) that lies within `d` of the normal line at `p`.
    fn reach(&self, p: DVec2, d: f64, depth: f64) -> f64;
    /// An upper bound on how far apart in space two points at offset `z` are, per unit of
    /// layout distance between them.
    fn stretch(&self, z: f64) -> f64;
    /// The ratio of the volume element at `(p, z)` to `dx dy dz` in layout coordinates, as the
    /// coefficients `[c0, c1, c2]` of `c0 + c1·z + c2·z²` (offset surfaces of the stones' kinds
    /// scale areas by at most a quadratic in z).
    fn volume_element(&self, p: DVec2) -> [f64; 3];
    /// The smallest radius of curvature of the free side where it is concave (where a tool
    /// whose tip is above the surface can still reach the stone beside it); `f64::INFINITY`
    /// for a convex or flat surface.
    fn concave_radius(&self) -> f64;
    /// The direction towards the viewer of the stone's pictures in space.
    fn view_direction(&self) -> DVec3;
    /// The deepest the stone can be before its normals meet (the smallest radius of curvature
    /// of the side the stone is on); `f64::INFINITY` when they never do.
    fn max_thickness(&self) -> f64;
}
