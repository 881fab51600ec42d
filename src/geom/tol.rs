//! The one tolerance policy of mgr.
//!
//! Every fuzzy comparison — two carriers being one line or one circle, two interval ends
//! touching, two points coinciding — uses a [`Tol`] derived from the *size of the drawing* being
//! worked on: `eps = REL × extent`, where extent is the diagonal of the bounding box of all the
//! operands. Angles use `REL` directly (a direction error of `REL` moves a line by at most `eps`
//! across the drawing). So results are the same when a drawing is scaled by 1e-3 or 1e3, and
//! jitter well below `REL` of the drawing's size (e.g. 1e-9) does not change them.

use glam::DVec2;

/// Relative tolerance: one millionth of the drawing's size.
pub const REL: f64 = 1e-6;

/// Relative precision floor, against the magnitude of the coordinates.
pub const FLOOR: f64 = 1e-12;

/// Tolerances for one operation, in the units of the drawing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tol {
    /// Distance below which two positions are the same.
    pub eps: f64,
}

impl Tol {
    /// The tolerance for a drawing whose bounding box is `(lo, hi)`.
    fn for_bounds(lo: DVec2, hi: DVec2) -> Tol {
        let extent = (hi - lo).length();
        // Floating point cannot resolve much below 1e-12 of the coordinates' magnitude; a
        // drawing far smaller than its distance from the origin (or of a single point) gets
        // that floor instead.
        let magnitude = lo.abs().max(hi.abs()).max_element();
        let eps = (REL * extent).max(FLOOR * magnitude).max(f64::MIN_POSITIVE);
        Tol { eps }
    }

    /// The floor alone, for a computation at `magnitude` with no drawing to be relative to (a
    /// ray cast against one arc, two circles met on a stone): what floating point resolves there.
    pub fn floor(magnitude: f64) -> Tol {
        Tol {
            eps: FLOOR * magnitude,
        }
    }

    /// Angular tolerance for directions of lines (radians).
    pub fn angle(&self) -> f64 {
        REL
    }

    /// Angular tolerance along a circle of radius `r` (radians).
    pub fn along_circle(&self, r: f64) -> f64 {
        (self.eps / r.max(f64::MIN_POSITIVE)).min(std::f64::consts::PI)
    }

    pub fn same_point(&self, a: DVec2, b: DVec2) -> bool {
        (a - b).length() <= self.eps
    }

    pub fn zero(&self, x: f64) -> bool {
        x.abs() <= self.eps
    }
}

/// Bounding-box accumulator.
#[derive(Debug, Clone, Copy)]
pub struct Bounds {
    pub lo: DVec2,
    pub hi: DVec2,
}

impl Default for Bounds {
    fn default() -> Self {
        Bounds {
            lo: DVec2::splat(f64::INFINITY),
            hi: DVec2::splat(f64::NEG_INFINITY),
        }
    }
}

impl Bounds {
    pub fn add(&mut self, lo: DVec2, hi: DVec2) {
        self.lo = self.lo.min(lo);
        self.hi = self.hi.max(hi);
    }

    pub fn union(mut self, other: Bounds) -> Bounds {
        self.add(other.lo, other.hi);
        self
    }

    pub fn is_empty(&self) -> bool {
        self.lo.x > self.hi.x
    }

    pub fn tol(&self) -> Tol {
        if self.is_empty() {
            Tol { eps: REL }
        } else {
            Tol::for_bounds(self.lo, self.hi)
        }
    }
}
