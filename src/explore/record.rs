//! The record of one run, as JSON: what `mgr run --record FILE` writes (also when the run
//! fails) and a sweep reads back into its database. Numbers are in their units (mm, degrees).

use std::path::Path;
use std::time::Instant;

use super::RunResult;
use crate::diag::{Diagnostic, Severity};
use crate::eval::params::{json_number, json_string, json_unit, json_value};
use crate::eval::Value;

/// A parameter or metric value as the database keeps it.
#[derive(Clone, Debug, PartialEq)]
pub struct Datum {
    pub name: String,
    /// As mgr prints it (`2 mm`, `60°`, `tool: flat 2 mm`).
    pub text: String,
    /// The number in its unit, when it is one.
    pub number: Option<f64>,
    pub unit: String,
}

/// A diagnostic as the database keeps it.
#[derive(Clone, Debug, PartialEq)]
pub struct DiagRow {
    pub severity: String,
    pub code: String,
    pub message: String,
    /// The diagnostic drawn as `mgr` prints it, without colour.
    pub rendered: String,
}

/// What a sweep learns of a run.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Record {
    pub ok: bool,
    pub params: Vec<Datum>,
    pub metrics: Vec<Datum>,
    /// `(emit name, file name)`, the files in the run's folder.
    pub files: Vec<(String, String)>,
    pub diagnostics: Vec<DiagRow>,
    /// `(phase, seconds)`: `eval` (parse, check, evaluate), `write`, `total`.
    pub timings: Vec<(String, f64)>,
}

fn datum_json(name: &str, v: &Value) -> String {
    let number = match v {
        Value::Num(_) => json_value(v),
        _ => "null".into(),
    };
    format!(
        "{{\"name\": {}, \"text\": {}, \"number\": {}, \"unit\": {}}}",
        json_string(name),
        json_string(&v.to_string()),
        number,
        json_string(json_unit(v))
    )
}

fn diag_json(d: &Diagnostic) -> String {
    let severity = match d.severity {
        Severity::Error => "error",
        Severity::Warning => "warning",
    };
    format!(
        "{{\"severity\": {}, \"code\": {}, \"message\": {}, \"rendered\": {}}}",
        json_string(severity),
        json_string(d.code),
        json_string(&d.message),
        json_string(&d.render_plain())
    )
}

/// The emit a file was written for: the longest emit name the file name continues with a dot
/// (an emit may have dots in its name, `tile-1.5mm.png`, and a file more than one extension,
/// `stone.heightmap.json`).
fn emit_of(file: &str, emits: &[crate::eval::Emit]) -> String {
    emits
        .iter()
        .map(|e| e.name.as_str())
        .filter(|n| {
            file.strip_prefix(n)
                .is_some_and(|rest| rest.starts_with('.'))
        })
        .max_by_key(|n| n.len())
        .unwrap_or_else(|| file.split('.').next().unwrap_or_default())
        .to_string()
}

fn to_json(ok: bool, run: Option<&RunResult>, diags: &[Diagnostic], total: f64) -> String {
    let list = |items: Vec<String>| format!("[{}]", items.join(", "));
    let (params, metrics, files, timings) = match run {
        Some(r) => (
            r.params.iter().map(|(k, v)| datum_json(k, v)).collect(),
            r.metrics.iter().map(|(k, v)| datum_json(k, v)).collect(),
            r.files
                .iter()
                .map(|p| {
                    let name = p
                        .file_name()
                        .map(|n| n.to_string_lossy().to_string())
                        .unwrap_or_default();
                    let emit = if name.ends_with(".run.json") {
                        "run".to_string()
                    } else {
                        emit_of(&name, &r.emits)
                    };
                    format!("[{}, {}]", json_string(&emit), json_string(&name))
                })
                .collect(),
            vec![
                format!("[\"eval\", {}]", json_number(r.eval_seconds)),
                format!("[\"write\", {}]", json_number(r.write_seconds)),
                format!("[\"total\", {}]", json_number(total)),
            ],
        ),
        None => (
            Vec::new(),
            Vec::new(),
            Vec::new(),
            vec![format!("[\"total\", {}]", json_number(total))],
        ),
    };
    format!(
        "{{\"ok\": {ok}, \"params\": {}, \"metrics\": {}, \"files\": {}, \"diagnostics\": {}, \"timings\": {}}}\n",
        list(params),
        list(metrics),
        list(files),
        list(diags.iter().map(diag_json).collect()),
        list(timings)
    )
}

/// Write the record of a finished run to `path` (when given). A record that cannot be
/// written is reported on stderr: the sweep then records the run as failed.
pub fn write(path: Option<&Path>, run: &RunResult, started: Instant) {
    if let Some(p) = path {
        let text = to_json(
            !run.failed(),
            Some(run),
            &run.diagnostics,
            started.elapsed().as_secs_f64(),
        );
        save(p, &text);
    }
}

/// Write the record of a run that failed before it started (an unreadable file).
pub fn write_failure(path: Option<&Path>, diags: &[Diagnostic], started: Instant) {
    if let Some(p) = path {
        save(
            p,
            &to_json(false, None, diags, started.elapsed().as_secs_f64()),
        );
    }
}

fn save(p: &Path, text: &str) {
    if let Err(e) = std::fs::write(p, text) {
        eprintln!("mgr: cannot write the run record `{}`: {e}", p.display());
    }
}

/// Read a record back; `None` when the file is missing or not a record.
pub fn read(path: &Path) -> Option<Record> {
    let text = std::fs::read_to_string(path).ok()?;
    let v: serde_json::Value = serde_json::from_str(&text).ok()?;
    let str_of = |v: &serde_json::Value, k: &str| {
        v.get(k)
            .and_then(|x| x.as_str())
            .unwrap_or_default()
            .to_string()
    };
    let data = |k: &str| -> Vec<Datum> {
        v.get(k)
            .and_then(|x| x.as_array())
            .map(|a| {
                a.iter()
                    .map(|d| Datum {
                        name: str_of(d, "name"),
                        text: str_of(d, "text"),
                        number: d.get("number").and_then(|n| n.as_f64()),
                        unit: str_of(d, "unit"),
                    })
                    .collect()
            })
            .unwrap_or_default()
    };
    let pairs = |k: &str| -> Vec<(serde_json::Value, serde_json::Value)> {
        v.get(k)
            .and_then(|x| x.as_array())
            .map(|a| {
                a.iter()
                    .filter_map(|p| Some((p.get(0)?.clone(), p.get(1)?.clone())))
                    .collect()
            })
            .unwrap_or_default()
    };
    Some(Record {
        ok: v.get("ok")?.as_bool()?,
        params: data("params"),
        metrics: data("metrics"),
        files: pairs("files")
            .into_iter()
            .map(|(a, b)| {
                (
                    a.as_str().unwrap_or_default().to_string(),
                    b.as_str().unwrap_or_default().to_string(),
                )
            })
            .collect(),
        diagnostics: v
            .get("diagnostics")
            .and_then(|x| x.as_array())
            .map(|a| {
                a.iter()
                    .map(|d| DiagRow {
                        severity: str_of(d, "severity"),
                        code: str_of(d, "code"),
                        message: str_of(d, "message"),
                        rendered: str_of(d, "rendered"),
                    })
                    .collect()
            })
            .unwrap_or_default(),
        timings: pairs("timings")
            .into_iter()
            .map(|(a, b)| {
                (
                    a.as_str().unwrap_or_default().to_string(),
                    b.as_f64().unwrap_or(0.0),
                )
            })
            .collect(),
    })
}
