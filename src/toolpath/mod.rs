//! The toolpath IR, the G-code written from it, and G-code read back into it.

pub mod gcode;
pub mod ir;
pub mod read;
