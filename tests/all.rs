//! The integration tests, in one binary: one link of the library instead of one per file,
//! which on a two-core machine is most of a clean build's time and most of its disk. Each file
//! is a module; `common` holds the helpers they share. `hostile.rs` is its own binary, as it
//! sets the process's memory budget, which every test in a process would share.

mod common;

mod algebra;
mod browser;
mod cli;
mod curves;
mod definition;
mod diagnostic_codes;
mod docs;
mod dxf;
mod editors;
mod examples;
mod explore;
mod fmt;
mod gcode;
mod gcode_read;
mod layers;
mod lsp;
mod machining_time;
mod matching;
mod oracle;
mod patterns;
mod patterns_b;
mod place;
mod placement_lang;
mod plane_derive;
mod plane_matching;
mod planes;
mod programs;
mod regions;
mod render;
mod repl;
mod restore;
mod rotary;
mod rules;
mod setup_sheet;
mod stone_export;
mod stone_lang;
mod stone_posed;
mod stone_read;
mod stone_sim;
mod surface_carving;
mod syntax;
mod tool_library;
mod watch;
mod workshop_ready;
