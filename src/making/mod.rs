//! Making rules (thesis chapter 4, chapter 5): tools, stones, the definition of parts and the
//! carving rules that turn them into a toolpath, in cut order.
//!
//! The values a program builds — a tool, a stock, a cut, a phase, a job — are [`Making`]s; a
//! job holds the [`crate::toolpath::ir::Toolpath`] that the G-code writers print.

pub mod carve;
pub mod paths;

use crate::toolpath::ir::{Stock, Tool, Toolpath};

/// A carving rule applied to a defined part, with the tool it needs.
#[derive(Debug, Clone)]
pub struct Operation {
    pub cut: carve::Cut,
    pub tool: Tool,
    /// The deepest point it cuts to (positive, below the top).
    pub depth: f64,
}

#[derive(Debug, Clone)]
pub enum Making {
    Tool(Tool),
    Stock(Stock),
    Operation(Operation),
    Phase {
        number: u32,
        name: String,
        tool: Tool,
        ops: Vec<Operation>,
    },
    Job(Toolpath),
}

impl Making {
    pub fn type_name(&self) -> &'static str {
        match self {
            Making::Tool(_) => "a tool",
            Making::Stock(_) => "a stone",
            Making::Operation(_) => "a carving operation",
            Making::Phase { .. } => "a phase",
            Making::Job(_) => "a carving job",
        }
    }
}
