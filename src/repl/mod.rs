//! `mgr repl`: explore derivations interactively.

pub mod engine;

pub use engine::{needs_more, Engine, Options, Reply};
