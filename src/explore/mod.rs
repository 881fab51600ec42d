//! Design-space exploration: one run of a program at a point of its parameters
//! ([`run_one`], what `mgr run --set` and the language bindings call), and sweeps of many
//! runs kept in an SQLite database (`mgr explore`).
//!
//! A sweep runs each point as a child process (`mgr run --record`), never as a thread: the
//! memory budget (`crate::memory`) counts the whole process, so only a process of its own
//! keeps each run within the limits one `mgr run` has, and a run that aborts cannot take the
//! sweep with it. The parent alone writes the database.

pub mod canon;
pub mod db;
pub mod derive;
pub mod export;
pub mod page;
pub mod plan;
pub mod pool;
pub mod record;
pub mod sheet;
pub mod sheet_emit;

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::Instant;

use crate::diag::{Diagnostic, SourceFile};
use crate::eval::{self, Emit, Loader, Value};

/// What one run of a program gave.
pub struct RunResult {
    pub emits: Vec<Emit>,
    /// The parameters with the values they took, in program order.
    pub params: Vec<(String, Value)>,
    pub metrics: Vec<(String, Value)>,
    pub diagnostics: Vec<Diagnostic>,
    /// What was written for the emits (with `PROGRAM.run.json` when there are parameters or
    /// metrics).
    pub files: Vec<PathBuf>,
    /// Seconds spent evaluating (with parsing and checking) and writing.
    pub eval_seconds: f64,
    pub write_seconds: f64,
}

impl RunResult {
    pub fn failed(&self) -> bool {
        self.diagnostics.iter().any(Diagnostic::is_error)
    }
}

/// Run `file` with `sets` (`NAME=VALUE`, as `--set` takes them) and write its emits into
/// `out`, with `PROGRAM.run.json` (parameters and metrics) when it declares any. A run that fails
/// writes nothing and says why in its diagnostics.
pub fn run_one(
    file: &Arc<SourceFile>,
    sets: &[String],
    out: &Path,
    stream: Option<Box<dyn std::io::Write>>,
) -> RunResult {
    run_one_as(file, sets, out, stream, &crate::output::Formats::default())
}

/// [`run_one`], writing the extra formats `formats` asks for (`mgr run --dxf`).
pub fn run_one_as(
    file: &Arc<SourceFile>,
    sets: &[String],
    out: &Path,
    stream: Option<Box<dyn std::io::Write>>,
    formats: &crate::output::Formats,
) -> RunResult {
    let t0 = Instant::now();
    let outcome = eval::run_with(file, Loader::default(), stream, sets);
    let eval_seconds = t0.elapsed().as_secs_f64();
    let mut result = RunResult {
        emits: outcome.emits,
        params: outcome.params,
        metrics: outcome.metrics,
        diagnostics: outcome.diagnostics,
        files: Vec::new(),
        eval_seconds,
        write_seconds: 0.0,
    };
    if result.failed() {
        return result;
    }
    let t1 = Instant::now();
    match crate::output::write_emits_as(&result.emits, out, formats) {
        Ok(written) => result.files = written,
        Err(d) => result.diagnostics.push(d),
    }
    let has_values = !result.params.is_empty() || !result.metrics.is_empty();
    if has_values && !result.failed() {
        let stem = Path::new(&file.name).file_stem().map_or_else(
            || "program".to_string(),
            |s| s.to_string_lossy().to_string(),
        );
        let path = out.join(format!("{stem}.run.json"));
        let text = eval::params::run_json(&result.params, &result.metrics);
        match std::fs::write(&path, text) {
            Ok(()) => result.files.push(path),
            Err(e) => result.diagnostics.push(Diagnostic::error(
                "mgr::io::write",
                format!("cannot write `{}`: {e}", path.display()),
            )),
        }
    }
    result.write_seconds = t1.elapsed().as_secs_f64();
    result
}

/// What `mgr explore` was asked.
pub struct SweepRequest<'a> {
    pub program: &'a Path,
    pub out: &'a Path,
    pub mode: plan::Mode,
    pub jobs: usize,
    pub resume: bool,
    /// The `mgr` binary the runs are made with.
    pub exe: &'a Path,
    /// The emit whose picture the contact sheet and page show (default: each run's first).
    pub sheet: Option<&'a str>,
    /// What each run writes (`mgr explore --emit`).
    pub select: crate::output::thumbnail::Select,
}

/// How a sweep went.
#[derive(Debug, Default)]
pub struct SweepSummary {
    pub planned: usize,
    /// Runs already in the database (`--resume`).
    pub skipped: usize,
    pub ok: usize,
    pub failed: usize,
    pub written: Vec<PathBuf>,
}

/// Run a sweep: plan its points, make the runs not yet done on a pool of child processes,
/// store each as it finishes, then write the contact sheet and the page. `progress` is told
/// `(finished, to do)` after each run.
pub fn sweep(
    req: &SweepRequest,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<SweepSummary, Vec<Diagnostic>> {
    let text = std::fs::read_to_string(req.program).map_err(|e| {
        vec![Diagnostic::error(
            "mgr::io::unreadable",
            format!("cannot read `{}`: {e}", req.program.display()),
        )]
    })?;
    let file = SourceFile::new(req.program.display().to_string(), text.clone());
    let diags = eval::check_source(&file, &Loader::default());
    if diags.iter().any(Diagnostic::is_error) {
        return Err(diags);
    }
    let (program, _) = crate::syntax::parse(&file);
    let params = eval::params::declared(&program, &file).map_err(|d| vec![d])?;
    let points = plan::plan(&params, &req.mode).map_err(|d| vec![d.in_file(&file)])?;
    if let (Some(sheet), Some(first)) = (req.sheet, points.first()) {
        sheet_emit::check(&file, &program, sheet, &first.sets).map_err(|d| vec![d])?;
    }
    let mut conn = db::open(req.out).map_err(|d| vec![d])?;
    if !req.resume {
        db::clear_runs(&conn).map_err(|d| vec![d])?;
    }
    let (mode, seed) = match req.mode {
        plan::Mode::Grid => ("grid", String::new()),
        plan::Mode::Random { seed, .. } => ("random", seed.to_string()),
    };
    for (k, v) in [
        ("program", req.program.display().to_string()),
        ("program_hash", fnv_hex(text.as_bytes())),
        ("mode", mode.to_string()),
        ("seed", seed),
        ("planned", points.len().to_string()),
    ] {
        db::set_meta(&conn, k, &v).map_err(|d| vec![d])?;
    }
    let done = db::done_keys(&conn).map_err(|d| vec![d])?;
    let width = points.len().to_string().len().max(4);
    let mut jobs = Vec::new();
    for (i, p) in points.iter().enumerate() {
        if done.contains(&p.key()) {
            continue;
        }
        let rel = format!("runs/{:0width$}", i + 1);
        jobs.push(pool::Job {
            id: i as i64 + 1,
            point: p.clone(),
            dir: req.out.join(&rel),
            rel,
        });
    }
    let mut summary = SweepSummary {
        planned: points.len(),
        skipped: points.len() - jobs.len(),
        ..SweepSummary::default()
    };
    let jobs_n = req.jobs.max(1);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let child = pool::Child {
        exe: req.exe,
        program: req.program,
        memory_mib: ((crate::memory::limit() >> 20) as u64 / jobs_n as u64).max(64),
        threads: (cores / jobs_n).max(1),
        select: &req.select,
    };
    let todo = jobs.len();
    let mut finished = 0;
    let mut store_error = None;
    progress(0, todo);
    pool::run_all(&child, jobs, jobs_n, |d| {
        finished += 1;
        if d.record.ok {
            summary.ok += 1;
        } else {
            summary.failed += 1;
        }
        let row = db::Finished {
            id: d.job.id,
            key: &d.job.point.key(),
            dir: &d.job.rel,
            exit_code: d.exit_code,
            literals: &d.job.point.sets,
            record: &d.record,
        };
        if let Err(e) = db::insert(&mut conn, &row) {
            store_error.get_or_insert(e);
        }
        progress(finished, todo);
    });
    if let Some(e) = store_error {
        return Err(vec![e]);
    }
    let rows = db::runs(&conn).map_err(|d| vec![d])?;
    summary
        .written
        .extend(sheet::write_sheet(&rows, req.out, req.sheet).map_err(|d| vec![d])?);
    summary
        .written
        .extend(page::write_page(&rows, req.out, req.sheet).map_err(|d| vec![d])?);
    Ok(summary)
}

/// A short hash of the program's text (FNV-1a, 64 bits), to tell sweeps of changed programs.
pub fn fnv_hex(bytes: &[u8]) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in bytes {
        h ^= u64::from(*b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// What `mgr explore --derive` was asked.
pub struct DeriveRequest<'a> {
    pub program: &'a Path,
    pub out: &'a Path,
    /// The name of the initial shape in the program.
    pub from: &'a str,
    pub rules: &'a [String],
    pub depth: usize,
    pub max: usize,
}

pub const CODE_NOT_FOUND: &str = "mgr::explore::no-such-value";

/// Enumerate the designs a program's rules generate from one of its shapes, and write the
/// derivation graph (`language.json`, `language.dot`), a picture per design (`designs/`) and
/// a contact sheet per depth (`depth-K.png`), recording the designs in the database.
pub fn derive(req: &DeriveRequest) -> Result<(derive::Language, Vec<PathBuf>), Vec<Diagnostic>> {
    let text = std::fs::read_to_string(req.program).map_err(|e| {
        vec![Diagnostic::error(
            "mgr::io::unreadable",
            format!("cannot read `{}`: {e}", req.program.display()),
        )]
    })?;
    let file = SourceFile::new(req.program.display().to_string(), text);
    let outcome = eval::run_with(&file, Loader::default(), None, &[]);
    if outcome.has_errors() {
        return Err(outcome.diagnostics);
    }
    let env = outcome.env.ok_or_else(Vec::new)?;
    let missing = |name: &str, what: &str| {
        vec![Diagnostic::error(
            CODE_NOT_FOUND,
            format!("`{}` defines no {what} `{name}`", req.program.display()),
        )
        .with_help(format!("name a top-level {what} of the program"))]
    };
    let initial = env
        .get(req.from)
        .and_then(|v| eval::design::Design::of_value(&v))
        .ok_or_else(|| missing(req.from, "shape"))?;
    let mut rules = Vec::new();
    for name in req.rules {
        match env.get(name) {
            Some(Value::Rule(r)) => rules.push((*r).clone()),
            _ => return Err(missing(name, "rule")),
        }
    }
    let lang = derive::enumerate(&initial, &rules, req.depth, req.max).map_err(|d| vec![d])?;
    let mut written = Vec::new();
    let designs_dir = req.out.join("designs");
    let name_of = |d: &derive::Design| format!("d{}-{:04}", d.depth, d.id);
    let emits: Vec<Emit> = lang
        .designs
        .iter()
        .map(|d| Emit {
            name: name_of(d),
            value: d.shape.value(),
            over: None,
            span: crate::diag::Span::default(),
            file: file.clone(),
        })
        .collect();
    crate::output::write_emits(&emits, &designs_dir).map_err(|d| vec![d])?;
    let picture = |d: &derive::Design| format!("designs/{}.png", name_of(d));
    let save = |name: &str, text: String| -> Result<PathBuf, Vec<Diagnostic>> {
        let path = req.out.join(name);
        std::fs::write(&path, text).map_err(|e| {
            vec![Diagnostic::error(
                "mgr::io::write",
                format!("cannot write `{}`: {e}", path.display()),
            )]
        })?;
        Ok(path)
    };
    written.push(save("language.json", derive::graph_json(&lang, &picture))?);
    written.push(save("language.dot", derive::graph_dot(&lang))?);
    for depth in 0..lang.counts.len() {
        let rows: Vec<db::RunRow> = lang
            .designs
            .iter()
            .filter(|d| d.depth == depth)
            .map(|d| db::RunRow {
                id: d.id as i64,
                status: "ok".into(),
                dir: String::new(),
                params: Vec::new(),
                metrics: vec![record::Datum {
                    name: "depth".into(),
                    text: depth.to_string(),
                    number: Some(depth as f64),
                    unit: String::new(),
                }],
                error: None,
                files: vec![(name_of(d), picture(d))],
                seconds: None,
            })
            .collect();
        if rows.is_empty() {
            continue;
        }
        let png = sheet::render(&rows, req.out, None).map_err(|d| vec![d])?;
        let path = req.out.join(format!("depth-{depth}.png"));
        std::fs::write(&path, png).map_err(|e| {
            vec![Diagnostic::error(
                "mgr::io::write",
                format!("cannot write `{}`: {e}", path.display()),
            )]
        })?;
        written.push(path);
    }
    let mut conn = db::open(req.out).map_err(|d| vec![d])?;
    db::store_language(&mut conn, &lang, &|d| picture(d)).map_err(|d| vec![d])?;
    db::set_meta(&conn, "mode", "derive").map_err(|d| vec![d])?;
    db::set_meta(&conn, "program", &req.program.display().to_string()).map_err(|d| vec![d])?;
    Ok((lang, written))
}
