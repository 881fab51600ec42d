//! The worker pool of a sweep: `workers` threads, each taking the next run and making it as a
//! child process (`mgr run --record`), so each run has the memory budget and limits of one
//! `mgr run` (see the module notes of `explore`). The finished runs come back on a channel, in
//! the order they finish, to the one thread that writes the database.

use std::collections::VecDeque;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::{mpsc, Mutex};
use std::time::Instant;

use super::plan::Point;
use super::record::{self, DiagRow, Record};

pub const CODE_CRASHED: &str = "mgr::explore::run-crashed";

/// A run to make.
#[derive(Clone, Debug)]
pub struct Job {
    pub id: i64,
    pub point: Point,
    /// Its folder, and that folder relative to the sweep's.
    pub dir: PathBuf,
    pub rel: String,
}

/// How each child runs.
pub struct Child<'a> {
    /// The `mgr` binary.
    pub exe: &'a Path,
    pub program: &'a Path,
    /// `--memory-limit` of each run, in MiB.
    pub memory_mib: u64,
    /// Threads each run may use for its parallel parts (`RAYON_NUM_THREADS`).
    pub threads: usize,
    /// What each run writes.
    pub select: &'a crate::output::thumbnail::Select,
}

/// A run made.
pub struct Done {
    pub job: Job,
    pub record: Record,
    pub exit_code: Option<i32>,
}

/// Make one run and read its record; a child that left none (it was killed, or aborted) is a
/// failed run whose diagnostic holds the end of what it printed.
pub fn make(child: &Child, job: &Job) -> Done {
    let started = Instant::now();
    // The run's folder first: a run that fails writes only its record there.
    let _ = std::fs::create_dir_all(&job.dir);
    let record_path = job.dir.join("record.json");
    let _ = std::fs::remove_file(&record_path);
    let mut cmd = Command::new(child.exe);
    cmd.arg("run")
        .arg(child.program)
        .arg("--out")
        .arg(&job.dir)
        .arg("--record")
        .arg(&record_path)
        .arg("--memory-limit")
        .arg(child.memory_mib.to_string());
    for s in &job.point.sets {
        cmd.arg("--set").arg(s);
    }
    use crate::output::thumbnail::Select;
    match child.select {
        Select::All => {}
        Select::Thumbnail(None) => {
            cmd.arg("--thumbnail");
        }
        Select::Thumbnail(Some(name)) => {
            cmd.arg(format!("--thumbnail={name}"));
        }
        Select::Nothing => {
            cmd.arg("--metrics-only");
        }
    }
    cmd.env("RAYON_NUM_THREADS", child.threads.to_string())
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped());
    let (exit_code, stderr) = match cmd.output() {
        Ok(out) => (
            out.status.code(),
            String::from_utf8_lossy(&out.stderr).to_string(),
        ),
        Err(e) => (None, format!("cannot start `{}`: {e}", child.exe.display())),
    };
    let process = started.elapsed().as_secs_f64();
    let mut rec = match record::read(&record_path) {
        Some(r) => r,
        None => {
            let tail: String = {
                let lines: Vec<&str> = stderr.lines().collect();
                lines[lines.len().saturating_sub(20)..].join("\n")
            };
            Record {
                ok: false,
                diagnostics: vec![DiagRow {
                    severity: "error".into(),
                    code: CODE_CRASHED.into(),
                    message: match exit_code {
                        Some(c) => format!("the run stopped with exit status {c} and no record"),
                        None => "the run was stopped by a signal".into(),
                    },
                    rendered: tail,
                }],
                ..Record::default()
            }
        }
    };
    rec.timings.push(("process".into(), process));
    Done {
        job: job.clone(),
        record: rec,
        exit_code,
    }
}

/// Make every job on `workers` threads; `done` is called on the calling thread for each run
/// as it finishes.
pub fn run_all(child: &Child, jobs: Vec<Job>, workers: usize, mut done: impl FnMut(Done)) {
    let queue = Mutex::new(VecDeque::from(jobs));
    let (tx, rx) = mpsc::channel();
    std::thread::scope(|scope| {
        for _ in 0..workers.max(1) {
            let tx = tx.clone();
            let queue = &queue;
            scope.spawn(move || loop {
                let next = match queue.lock() {
                    Ok(mut q) => q.pop_front(),
                    Err(_) => None,
                };
                let Some(job) = next else { break };
                if tx.send(make(child, &job)).is_err() {
                    break;
                }
            });
        }
        drop(tx);
        for d in rx {
            done(d);
        }
    });
}
