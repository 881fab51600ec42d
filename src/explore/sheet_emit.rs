//! The emit a sweep's contact sheet shows (`mgr explore --sheet NAME`), checked once before
//! the sweep starts, so a name that is not an emit is one refusal rather than a failure in
//! every run.

use std::sync::Arc;

use crate::diag::{Diagnostic, SourceFile};
use crate::eval::{self, Loader};
use crate::syntax::ast::{ExprKind, Program, StmtKind};

/// Whether `sheet` names an emit of the program. A top-level `emit … as "NAME"` (or `emit
/// NAME`) of that name settles it without running anything; otherwise the program is run at
/// `first` (the sweep's first point, nothing written) and its emits are those. A first run that
/// fails settles nothing: the sweep's runs report their own errors. The refusal is
/// `mgr::run::no-such-emit`, its help listing the emits.
pub fn check(
    file: &Arc<SourceFile>,
    program: &Program,
    sheet: &str,
    first: &[String],
) -> Result<(), Diagnostic> {
    if top_level_emits(program).iter().any(|n| n == sheet) {
        return Ok(());
    }
    let outcome = eval::run_with(file, Loader::default(), None, first);
    if outcome.has_errors() {
        return Ok(());
    }
    let names: Vec<&str> = outcome.emits.iter().map(|e| e.name.as_str()).collect();
    if names.contains(&sheet) {
        return Ok(());
    }
    Err(crate::output::thumbnail::no_such_emit(
        format!("`--sheet {sheet}`: the program emits nothing named `{sheet}`"),
        &names,
    ))
}

/// The names of the program's top-level emits that are written in it.
fn top_level_emits(program: &Program) -> Vec<String> {
    program
        .stmts
        .iter()
        .filter_map(|s| match &s.kind {
            StmtKind::Emit { name: Some(n), .. } => Some(n.value.clone()),
            StmtKind::Emit { value, .. } => match &value.kind {
                ExprKind::Name(n) => Some(n.clone()),
                _ => None,
            },
            _ => None,
        })
        .collect()
}
