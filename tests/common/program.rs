//! Running a program from a test: its outcome, or its outcome checked free of errors.

use mgr::diag::SourceFile;
use mgr::eval::{run_source, Loader, Outcome, Value};

/// The outcome of a program named `test.mgr`.
pub fn run(src: &str) -> Outcome {
    run_source(&SourceFile::new("test.mgr", src), Loader::default())
}

/// The outcome of a program that must run without an error (the diagnostics shown if not).
pub fn ok(src: &str) -> Outcome {
    let out = run(src);
    let rendered: String = out.diagnostics.iter().map(|d| d.render_plain()).collect();
    assert!(!out.has_errors(), "{src}\n{rendered}");
    out
}

/// The last value of a program that must run cleanly, as numbers: a number, or a list of them.
pub fn numbers(src: &str) -> Vec<f64> {
    let num = |v: &Value| match v {
        Value::Num(n) => n.v,
        other => panic!("{src}: not a number: {other:?}"),
    };
    match ok(src).value {
        Some(Value::List(items)) => items.iter().map(num).collect(),
        Some(v) => vec![num(&v)],
        None => panic!("{src}: no value"),
    }
}
