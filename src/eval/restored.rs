//! Restoration with the evaluator in the loop: `crate::restore` finds the making of a carved
//! surface and writes it as a program; this runs that program (the restorer sits below the
//! evaluator and is handed this function) and gives back the job it makes.

use super::{run_source, Loader, Value};
use crate::diag::{Diagnostic, SourceFile};
use crate::making::Making;
use crate::restore::input::HeightMap;
use crate::restore::Restoration;
use crate::toolpath::ir::Toolpath;

/// The job a restored program makes (its emit `restored`).
pub fn job_of(program: &str) -> Result<Toolpath, Diagnostic> {
    let file = SourceFile::new("restored.mgr", program.to_string());
    let outcome = run_source(&file, Loader::default());
    if let Some(d) = outcome.diagnostics.into_iter().find(Diagnostic::is_error) {
        return Err(d);
    }
    outcome
        .emits
        .iter()
        .find_map(|e| match (&e.name[..], &e.value) {
            ("restored", Value::Making(m)) => match m.as_ref() {
                Making::Job(tp, _) => Some(tp.clone()),
                _ => None,
            },
            _ => None,
        })
        .ok_or_else(|| {
            Diagnostic::error("mgr::restore::program", "the restored program made no job")
        })
}

/// Restore a surface, its program run by the evaluator; `source` names the surface.
pub fn restore(seen: HeightMap, source: &str, memory: u64) -> Result<Restoration, Diagnostic> {
    crate::restore::restore(seen, source, memory, &job_of)
}
