//! Placing a layout on a stone (thesis §4.1, "Placing on a Stone Surface").
//!
//! "The computation of the making process starts with the application of a layout geometry on
//! a stone surface with particular tools." A layout is drawn in the unfolded state, in the
//! stone's layout coordinates; a [`tools::Tool`] — paper, rope or compass — takes it onto a
//! [`surface::Surface`] as curves in space, and reports what the tool does to it (the distortion
//! of flexible paper, how far a rope's circles are from paper's). [`cases`] computes the
//! thesis's four stones; [`view`] draws placed curves and writes them as OBJ polylines.
//!
//! [`measure`] reads placed curves back: lengths on the stone, how far a circle reaches from
//! its centre, how far two placements are apart, whether a wrapped strip closes.
//!
//! Lengths are millimetres, angles radians; world z is up and the viewer stands at −y.

pub mod cases;
pub mod develop;
pub mod measure;
pub mod surface;
pub mod tools;
pub mod view;

pub use surface::{Archstone, Cylinder, Hemisphere, Plane, Squinch, Surface};
pub use tools::{
    intersect, place, reach_of, trace, trace_line, Deviation, Distortion, PlacedCurve, PlacedPoint,
    Placement, Reach, Sampling, SurfaceCircle, Tool,
};

/// A layout placed on a stone, as the language holds it: the layout in the unfolded state (what
/// was drawn on the paper, or the centres and settings the rope or compass was set to), the
/// placement it gave, and the sampling it was made with.
#[derive(Debug, Clone)]
pub struct Placed {
    pub layout: crate::shape::Shape,
    pub placement: Placement,
    pub sampling: Sampling,
}
