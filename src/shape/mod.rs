//! The shape algebra: labelled points, lines and arcs kept in maximal form.

pub mod element;

pub use element::{Element, Geometry, Label};
