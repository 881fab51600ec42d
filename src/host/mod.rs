//! Entry points for programs that embed mgr rather than run it (the Python bindings in
//! `python/`): rules made and applied outside a program, and a simulation that returns its
//! stone rather than writing files. Each is what a command or builtin does, as values.

pub mod explore;
pub mod library;
pub mod rule;
pub mod sim;
