//! The toolpath IR and the G-code written from it.

pub mod gcode;
pub mod ir;
