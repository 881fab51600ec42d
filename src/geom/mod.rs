//! Plane geometry: tolerance, similarity transformations, intersections of lines and circles;
//! golden-section search and intervals of a line's parameter for the simulations.
//!
//! Points and vectors are both `glam::DVec2`; the language keeps them apart as different value
//! types (a point minus a point is a vector, there is no point plus point), the geometry code
//! keeps them apart by naming.

pub mod affine;
pub mod golden;
pub mod intersect;
pub mod interval;
pub mod tol;
pub mod transform;

pub use glam::DVec2;
pub use tol::Tol;
pub use transform::Similarity;
