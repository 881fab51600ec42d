//! `mgr.run`: a program from a path or its text, its emits as Python objects.

use std::path::PathBuf;

use mgr::eval::{Loader, Value};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::error::{diagnostics, raise, raise_one, Diagnostic};
use crate::shape::{Rule, Shape};

/// What a program gave: its emits by name, the lines it printed, its metrics and its
/// diagnostics (warnings; a program with errors raises `MgrError` instead).
#[pyclass(module = "mgr", frozen, get_all)]
pub struct RunResult {
    /// `{name: value}` in the order emitted: shapes as `Shape`, rules as `Rule`, a derivation
    /// as the list of its shapes, a carved stone as `Stone`, numbers as floats (mm, radians),
    /// points and vectors as `(x, y)`, lists as lists; anything else as its description.
    pub emits: Py<PyDict>,
    pub prints: Vec<String>,
    /// `{name: value}` of the program's metrics (`metric NAME = EXPR`).
    pub metrics: Py<PyDict>,
    /// `{name: value}` of the program's parameters, with the values they took.
    pub params: Py<PyDict>,
    pub diagnostics: Vec<Diagnostic>,
    /// The files written when `out` was given.
    pub written: Vec<String>,
}

#[pymethods]
impl RunResult {
    fn __repr__(&self, py: Python<'_>) -> String {
        let names: Vec<String> = self
            .emits
            .bind(py)
            .keys()
            .iter()
            .filter_map(|k| k.extract::<String>().ok())
            .collect();
        format!("<mgr.RunResult emits: {}>", names.join(", "))
    }
}

/// The program's source: a path (`os.PathLike`, or a one-line string ending in `.mgr`) is read,
/// any other string is the program's text.
pub fn source_of(
    py: Python<'_>,
    program: &Bound<'_, PyAny>,
) -> PyResult<std::sync::Arc<mgr::diag::SourceFile>> {
    let path: Option<PathBuf> = match program.cast::<PyString>() {
        Ok(s) => {
            let s = s.to_cow()?;
            (!s.contains('\n') && s.trim_end().ends_with(".mgr"))
                .then(|| PathBuf::from(s.trim_end()))
        }
        Err(_) => Some(program.extract()?),
    };
    match path {
        Some(p) => {
            let text = std::fs::read_to_string(&p).map_err(|e| {
                raise_one(
                    py,
                    mgr::diag::Diagnostic::error(
                        "mgr::io::unreadable",
                        format!("cannot read `{}`: {e}", p.display()),
                    ),
                )
            })?;
            Ok(mgr::diag::SourceFile::new(p.display().to_string(), text))
        }
        None => Ok(mgr::diag::SourceFile::new(
            "<source>",
            program.extract::<String>()?,
        )),
    }
}

pub fn value_to_py(py: Python<'_>, v: &Value) -> PyResult<Py<PyAny>> {
    Ok(match v {
        Value::None => py.None(),
        Value::Bool(b) => b.into_pyobject(py)?.to_owned().into_any().unbind(),
        Value::Num(n) => n.v.into_pyobject(py)?.into_any().unbind(),
        Value::Str(s) => s.as_ref().into_pyobject(py)?.into_any().unbind(),
        Value::Point(p) | Value::Vector(p) => (p.x, p.y).into_pyobject(py)?.into_any().unbind(),
        Value::Shape(s) => Py::new(py, Shape { inner: s.clone() })?.into_any(),
        Value::Region(r) => Py::new(py, Shape::of(r.boundary()))?.into_any(),
        Value::List(items) => {
            let out = items
                .iter()
                .map(|i| value_to_py(py, i))
                .collect::<PyResult<Vec<_>>>()?;
            out.into_pyobject(py)?.into_any().unbind()
        }
        Value::Rule(r) => Py::new(
            py,
            Rule {
                inner: std::sync::Arc::new((**r).clone()),
            },
        )?
        .into_any(),
        Value::Derivation(d) => d
            .shapes()
            .into_iter()
            .map(|d| value_to_py(py, &d.value()))
            .collect::<PyResult<Vec<_>>>()?
            .into_pyobject(py)?
            .into_any()
            .unbind(),
        Value::Making(m) => match m.as_ref() {
            mgr::making::Making::Carved(stone) => {
                Py::new(py, crate::stone::Stone::of(stone.clone(), Vec::new()))?.into_any()
            }
            _ => v.to_string().into_pyobject(py)?.into_any().unbind(),
        },
        Value::Func(_) | Value::Builtin(_) => v.to_string().into_pyobject(py)?.into_any().unbind(),
    })
}

/// Run a program: `program` is a path or the program's text; `out` a folder to write its
/// emits into as `mgr run --out` does. Raises `MgrError` when the program has errors.
#[pyfunction]
#[pyo3(signature = (program, params=None, out=None))]
pub fn run(
    py: Python<'_>,
    program: &Bound<'_, PyAny>,
    params: Option<&Bound<'_, PyDict>>,
    out: Option<PathBuf>,
) -> PyResult<RunResult> {
    let file = source_of(py, program)?;
    let sets = match params {
        Some(p) => sets_of(p)?,
        None => Vec::new(),
    };
    // With `out`, as `mgr run --set ... --out` (emits and `run.json`); otherwise nothing is written.
    let (outcome, written) = match &out {
        Some(dir) => {
            let stream = Lines::default();
            let run = mgr::explore::run_one(&file, &sets, dir, Some(Box::new(stream.clone())));
            let printed = String::from_utf8_lossy(&stream.0.borrow())
                .lines()
                .map(str::to_string)
                .collect();
            let files = run.files.iter().map(|p| p.display().to_string()).collect();
            (
                mgr::eval::Outcome {
                    emits: run.emits,
                    printed,
                    diagnostics: run.diagnostics,
                    value: None,
                    params: run.params,
                    metrics: run.metrics,
                    env: None,
                },
                files,
            )
        }
        None => (
            mgr::eval::run_with(&file, Loader::default(), None, &sets),
            Vec::new(),
        ),
    };
    if outcome.has_errors() {
        return Err(raise(py, &outcome.diagnostics));
    }
    let dict = |items: &[(String, Value)]| -> PyResult<Py<PyDict>> {
        let d = PyDict::new(py);
        for (k, v) in items {
            d.set_item(k, value_to_py(py, v)?)?;
        }
        Ok(d.unbind())
    };
    let emits = PyDict::new(py);
    for e in &outcome.emits {
        emits.set_item(&e.name, value_to_py(py, &e.value)?)?;
    }
    Ok(RunResult {
        emits: emits.unbind(),
        prints: outcome.printed,
        metrics: dict(&outcome.metrics)?,
        params: dict(&outcome.params)?,
        diagnostics: diagnostics(&outcome.diagnostics),
        written,
    })
}

/// The value of a parameter as `--set` takes it: a string is an mgr expression (`"2mm"`,
/// `"flat(6mm)"`), numbers and booleans are written as mgr writes them.
pub fn literal(v: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(b) = v.cast::<pyo3::types::PyBool>() {
        return Ok(if b.is_true() { "true" } else { "false" }.into());
    }
    if let Ok(s) = v.cast::<PyString>() {
        return Ok(s.to_cow()?.into_owned());
    }
    if let Ok(i) = v.extract::<i64>() {
        return Ok(i.to_string());
    }
    if let Ok(f) = v.extract::<f64>() {
        return Ok(f.to_string());
    }
    Err(pyo3::exceptions::PyTypeError::new_err(format!(
        "a parameter's value is a string (an mgr expression), a number or a boolean, found {}",
        v.get_type().name()?
    )))
}

/// `{name: value}` as `NAME=LITERAL` arguments.
fn sets_of(params: &Bound<'_, PyDict>) -> PyResult<Vec<String>> {
    params
        .iter()
        .map(|(k, v)| Ok(format!("{}={}", k.extract::<String>()?, literal(&v)?)))
        .collect()
}

/// What a run prints, kept (the bytes the interpreter streams).
#[derive(Clone, Default)]
struct Lines(std::rc::Rc<std::cell::RefCell<Vec<u8>>>);

impl std::io::Write for Lines {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.0.borrow_mut().extend_from_slice(buf);
        Ok(buf.len())
    }

    fn flush(&mut self) -> std::io::Result<()> {
        Ok(())
    }
}
