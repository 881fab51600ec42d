//! The front end: a logos lexer feeding a LALRPOP parser (grammar/mgr.lalrpop).
//!
//! [`parse`] is the entry point. Lexical and syntax errors are converted to [`Diagnostic`]s in
//! one place, [`errors`]; [`print`] renders a program as S-expressions for tests.
//!
//! Guarantees to later passes: every node's span lies within the source and covers its
//! children's spans; no expression nests deeper than [`errors::MAX_DEPTH`] (deeper statements
//! become `StmtKind::Error` with a diagnostic), so passes over the tree may recurse.

pub mod ast;
pub mod errors;
pub mod lexer;
mod node;
pub mod print;

lalrpop_util::lalrpop_mod!(
    #[allow(clippy::all, clippy::pedantic, unused_parens, dead_code)]
    grammar,
    "/mgr.rs"
);

use std::sync::Arc;

use crate::diag::{Diagnostic, SourceFile, Span};

/// Parse one source file. Always returns a program — statements that could not be read are
/// `StmtKind::Error` — together with every syntax diagnostic found (the parser recovers).
pub fn parse(file: &Arc<SourceFile>) -> (ast::Program, Vec<Diagnostic>) {
    // A pathological input (a chain of a million `-`) builds a tree whose drop recurses once per
    // level; parse on a thread whose stack grows with the input, so that never overflows.
    let stack = (16usize << 20)
        .saturating_add(file.text.len().saturating_mul(256))
        .min(1 << 32);
    let outcome = std::thread::scope(|scope| {
        std::thread::Builder::new()
            .name("mgr-parse".into())
            .stack_size(stack)
            .spawn_scoped(scope, || parse_here(file))
            .map(|handle| handle.join())
    });
    match outcome {
        Ok(Ok(result)) => result,
        Ok(Err(panic)) => std::panic::resume_unwind(panic),
        // No thread could be started: parse on this one.
        Err(_) => parse_here(file),
    }
}

fn parse_here(file: &Arc<SourceFile>) -> (ast::Program, Vec<Diagnostic>) {
    let mut lexer = lexer::Lexer::new(&file.text);
    let mut recovered = Vec::new();
    let result = grammar::ProgramParser::new().parse(&mut recovered, lexer.by_ref());
    let (program, fatal) = match result {
        Ok(program) => (program, None),
        // Recovery failed (possible only at the end of the input): keep only the error.
        Err(e) => (
            ast::Program {
                stmts: vec![ast::Stmt {
                    kind: ast::StmtKind::Error,
                    span: Span::new(0, file.text.len()),
                }],
            },
            Some(e),
        ),
    };
    let mut diags = errors::collect(file, &lexer, recovered, fatal);
    let (program, deep) = errors::limit_depth(file, program);
    diags.extend(deep);
    (program, diags)
}
