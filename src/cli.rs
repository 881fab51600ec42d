//! The commands behind the `mgr` binary, as library functions (so tests can drive them).

use std::path::Path;
use std::process::ExitCode;
use std::sync::Arc;

use crate::diag::{Diagnostic, SourceFile};
use crate::eval::{self, Loader};
use crate::output;

/// Print diagnostics to stderr; returns whether any was an error.
pub fn report(diags: &[Diagnostic], color: bool) -> bool {
    for d in diags {
        eprint!("{}", d.render(color));
    }
    diags.iter().any(Diagnostic::is_error)
}

fn load(path: &Path) -> Result<Arc<SourceFile>, Diagnostic> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        Diagnostic::error(
            "mgr::io::unreadable",
            format!("cannot read `{}`: {e}", path.display()),
        )
    })?;
    Ok(SourceFile::new(path.display().to_string(), text))
}

fn exit(failed: bool) -> ExitCode {
    if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

pub fn check(path: &Path, color: bool) -> ExitCode {
    let file = match load(path) {
        Ok(f) => f,
        Err(d) => return exit(report(&[d], color)),
    };
    let diags = eval::check_source(&file, &Loader::default());
    let failed = report(&diags, color);
    if !failed {
        eprintln!("{}: no problems found", path.display());
    }
    exit(failed)
}

pub fn run(path: &Path, out: &Path, color: bool) -> ExitCode {
    let file = match load(path) {
        Ok(f) => f,
        Err(d) => return exit(report(&[d], color)),
    };
    let outcome = eval::run_source(&file, Loader::default());
    for line in &outcome.printed {
        println!("{line}");
    }
    if report(&outcome.diagnostics, color) {
        return ExitCode::FAILURE;
    }
    match output::write_emits(&outcome.emits, out) {
        Ok(written) => {
            for w in written {
                eprintln!("wrote {}", w.display());
            }
            ExitCode::SUCCESS
        }
        Err(d) => exit(report(&[d], color)),
    }
}

pub fn render(path: &Path, to: &Path, name: Option<&str>, size: u32, color: bool) -> ExitCode {
    match output::render_file(path, to, name, size) {
        Ok(()) => {
            eprintln!("wrote {}", to.display());
            ExitCode::SUCCESS
        }
        Err(diags) => exit(report(&diags, color)),
    }
}

/// `mgr repl`: a session on the terminal, or over a script piped to standard input.
pub fn repl(file: Option<&Path>, out: &Path) -> ExitCode {
    crate::repl::run(file, out)
}
