//! mgr — a making-grammar language and its interpreter.
//!
//! Source text flows `syntax` (lex, parse) → `eval` (check, evaluate) → values, among them
//! shapes of the `shape` algebra (maximal lines, arcs and labelled points), which `render` draws
//! and `io` reads from drawings made elsewhere. See ARCHITECTURE.md for the map.

pub mod assist;
pub mod cli;
pub mod diag;
pub mod eval;
pub mod explore;
pub mod fmt;
pub mod geom;
pub mod host;
pub mod io;
pub mod lsp;
pub mod making;
pub mod memory;
pub mod output;
pub mod place;
pub mod render;
pub mod repl;
pub mod restore;
pub mod rules;
pub mod shape;
pub mod stone;
pub mod syntax;
pub mod toolpath;
pub mod watch;

/// Every allocation is counted, so evaluation can stop at its memory budget (see `memory`).
#[global_allocator]
static ALLOCATOR: memory::Counting = memory::Counting;
