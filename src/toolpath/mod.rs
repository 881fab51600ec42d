//! The toolpath IR, the G-code written from it, and G-code read back into it; rotary (A axis)
//! toolpaths for carving round a column; toolpaths as DXF drawings.

pub mod cldata;
pub mod dxf;
pub mod gcode;
pub mod ir;
pub mod read;
pub mod rotary;
pub mod table;
pub mod table_units;
pub mod time;
