//! Checking and evaluating programs.
//!
//! `parse` (syntax) → [`check`] (names, arity, types that the text shows) → [`interp`]
//! (evaluation, with run-time checks and spans) → an [`Outcome`]: the `emit`ted values, the
//! printed lines, the diagnostics.

mod bind;
pub mod builtins;
pub mod check;
pub mod design;
mod fields;
pub mod interp;
pub mod modules;
pub mod ops;
pub mod params;
mod plane_rule;
pub mod replay;
pub mod restored;
pub mod rule_value;
pub mod value;

use std::sync::Arc;

pub use interp::{Emit, Env, Interp};
pub use modules::Loader;
pub use value::{Dim, Number, Value};

use crate::diag::{Diagnostic, SourceFile};
use crate::syntax::ast::Unit;

/// The scope every module starts from. Builtins and constants are looked up after it, so a
/// program may shadow them.
pub fn root_env() -> Env {
    Env::root()
}

/// The value of a number literal with its unit: lengths in mm, angles in radians.
pub fn number_literal(v: f64, unit: Option<Unit>) -> Number {
    match unit {
        None => Number::scalar(v),
        Some(Unit::Mm) => Number::length(v),
        Some(Unit::Cm) => Number::length(v * 10.0),
        Some(Unit::M) => Number::length(v * 1000.0),
        Some(Unit::Deg) => Number::angle(v.to_radians()),
        Some(Unit::Rad) => Number::angle(v),
    }
}

/// What running a program gave.
pub struct Outcome {
    pub emits: Vec<Emit>,
    pub printed: Vec<String>,
    /// Errors and warnings, in the order found.
    pub diagnostics: Vec<Diagnostic>,
    /// The value of the program's last expression statement.
    pub value: Option<Value>,
    /// The parameters the program declared, with the values they took.
    pub params: Vec<(String, Value)>,
    /// The metrics the program recorded (`metric NAME = EXPR`).
    pub metrics: Vec<(String, Value)>,
    /// The program's top-level scope after it ran (`None` when it did not run).
    pub env: Option<Env>,
}

impl Outcome {
    pub fn has_errors(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }
}

/// Parse and check a program without running it.
pub fn check_source(file: &Arc<SourceFile>, loader: &Loader) -> Vec<Diagnostic> {
    check_source_kinds(file, loader).diagnostics
}

/// What checking a program without running it finds: the tree, the diagnostics `mgr check`
/// prints, and the kind of value each defined name holds where the text shows it.
pub struct Checked {
    pub program: crate::syntax::ast::Program,
    pub diagnostics: Vec<Diagnostic>,
    pub kinds: Vec<(crate::diag::Span, builtins::Ty)>,
}

/// [`check_source`], keeping the tree and the names' kinds (for an editor).
pub fn check_source_kinds(file: &Arc<SourceFile>, loader: &Loader) -> Checked {
    let (program, mut diagnostics) = crate::syntax::parse(file);
    if diagnostics.iter().any(Diagnostic::is_error) {
        return Checked {
            program,
            diagnostics,
            kinds: Vec::new(),
        };
    }
    let (found, kinds) = check::check_kinds(&program, file, loader, &[]);
    diagnostics.extend(found);
    Checked {
        program,
        diagnostics: crate::diag::cap(diagnostics, 0),
        kinds,
    }
}

/// Parse, check and evaluate a program.
pub fn run_source(file: &Arc<SourceFile>, loader: Loader) -> Outcome {
    run_source_printing(file, loader, None)
}

/// [`run_source`], writing what `print` prints to `stream` as it runs (when given) instead of
/// keeping it: a program may print more than it could hold.
pub fn run_source_printing(
    file: &Arc<SourceFile>,
    loader: Loader,
    stream: Option<Box<dyn std::io::Write>>,
) -> Outcome {
    run_with(file, loader, stream, &[])
}

/// Run a program with parameter values set: each of `sets` is `NAME=VALUE`, the value an mgr
/// expression (`depth=2mm`, `tool=flat(6mm)`), as `mgr run --set` takes them. A name the
/// program does not declare, a value of the wrong kind or outside the domain is an error
/// diagnostic and nothing runs (or the run stops at that `param`). The library's entry point
/// for running one point of a design space.
pub fn run_with(
    file: &Arc<SourceFile>,
    loader: Loader,
    stream: Option<Box<dyn std::io::Write>>,
    sets: &[String],
) -> Outcome {
    let failed = |diagnostics: Vec<Diagnostic>| Outcome {
        emits: Vec::new(),
        printed: Vec::new(),
        diagnostics: crate::diag::cap(diagnostics, 0),
        value: None,
        params: Vec::new(),
        metrics: Vec::new(),
        env: None,
    };
    let mut overrides = Vec::new();
    let mut bad = Vec::new();
    for s in sets {
        match params::parse_override(s) {
            Ok(o) => overrides.push(o),
            Err(d) => bad.extend(d),
        }
    }
    if !bad.is_empty() {
        return failed(bad);
    }
    let (program, mut diagnostics) = crate::syntax::parse(file);
    if !diagnostics.iter().any(Diagnostic::is_error) {
        diagnostics.extend(check::check(&program, file, &loader));
        diagnostics.extend(params::check_overrides(&program, &overrides));
    }
    if diagnostics.iter().any(Diagnostic::is_error) {
        return failed(diagnostics);
    }
    let mut interp = Interp::new(loader);
    interp.stream = stream;
    interp.overrides = overrides;
    let env = root_env();
    let result = interp.run_program(&program, file, &env);
    diagnostics.append(&mut interp.warnings);
    let value = match result {
        Ok(v) => Some(v),
        Err(d) => {
            diagnostics.push(d.in_file(file));
            None
        }
    };
    Outcome {
        emits: std::mem::take(&mut interp.emits),
        printed: std::mem::take(&mut interp.printed),
        diagnostics,
        value,
        params: std::mem::take(&mut interp.params),
        metrics: std::mem::take(&mut interp.metrics),
        env: Some(env),
    }
}
