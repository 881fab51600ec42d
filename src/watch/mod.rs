//! `mgr watch FILE --out DIR [--serve 127.0.0.1:PORT]`: run a program again whenever it or a
//! file it `use`s is saved, print the diagnostics, rewrite what changed in the output folder,
//! and optionally serve a page that shows every emitted picture and reloads the changed ones.
//!
//! The folders holding the program's files are watched (not the files: editors save by
//! replacing them); events for other files are ignored, and a burst of events (one save is
//! several) becomes one run. A run that fails keeps the last good pictures on the page, with
//! the diagnostics above them. Runs are numbered; each picture's content is hashed, so only a
//! picture whose bytes changed is reported and reloaded (`output` leaves identical files
//! untouched on disk too).

mod deps;
pub mod serve;

use std::collections::{BTreeSet, HashMap};
use std::hash::{Hash, Hasher};
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::mpsc;
use std::time::Duration;

use notify::Watcher;

use crate::cli::report;
use crate::diag::{Diagnostic, SourceFile};
use crate::eval::{self, Loader};
use serve::{Server, State};

/// What `mgr watch` is asked to do.
pub struct Options<'a> {
    pub file: &'a Path,
    pub out: &'a Path,
    /// `ADDRESS:PORT` to serve the preview on (loopback only).
    pub serve: Option<&'a str>,
    pub color: bool,
}

/// How long the files must be quiet after an event before the program runs again.
const SETTLE: Duration = Duration::from_millis(100);

/// Watch until interrupted; returns only when watching is impossible (exit 1).
pub fn watch(o: &Options) -> ExitCode {
    let server = match o.serve {
        None => None,
        Some(addr) => match serve::loopback(addr).and_then(|a| Server::start(a, o.out.into())) {
            Ok(s) => {
                eprintln!("serving the preview at http://{}/", s.addr);
                Some(s)
            }
            Err(d) => return fail(&d, o.color),
        },
    };
    let (tx, rx) = mpsc::channel();
    let mut watcher = match notify::recommended_watcher(move |e| {
        let _ = tx.send(e);
    }) {
        Ok(w) => w,
        Err(e) => return fail(&watch_error(&e), o.color),
    };
    let mut dirs = BTreeSet::new();
    let mut run = Run::default();
    loop {
        let files = deps::files_of(o.file);
        for dir in files.iter().filter_map(|f| f.parent()) {
            if dirs.insert(dir.to_path_buf()) {
                if let Err(e) = watcher.watch(dir, notify::RecursiveMode::NonRecursive) {
                    return fail(&watch_error(&e), o.color);
                }
            }
        }
        let (state, summary) = run.once(o);
        // The page's state first, then the line saying the run is done: whoever reads the
        // line (a person, a test) finds the page already showing it.
        if let Some(s) = &server {
            s.publish(state);
        }
        eprintln!("{summary}");
        eprintln!("watching {} file(s) for changes", files.len());
        loop {
            match rx.recv() {
                Ok(Ok(event)) if concerns(&event, &files) => break,
                Ok(_) => {}
                Err(_) => return ExitCode::FAILURE,
            }
        }
        while rx.recv_timeout(SETTLE).is_ok() {}
    }
}

fn fail(d: &Diagnostic, color: bool) -> ExitCode {
    report(std::slice::from_ref(d), color);
    ExitCode::FAILURE
}

fn watch_error(e: &notify::Error) -> Diagnostic {
    Diagnostic::error(
        "mgr::watch::watch",
        format!("cannot watch the program's files: {e}"),
    )
    .with_help("on Linux, raise fs.inotify.max_user_watches if it is the limit")
}

/// Is this a change (not a read) of one of the program's files?
fn concerns(event: &notify::Event, files: &BTreeSet<PathBuf>) -> bool {
    use notify::EventKind;
    matches!(
        event.kind,
        EventKind::Create(_) | EventKind::Modify(_) | EventKind::Remove(_)
    ) && event
        .paths
        .iter()
        .any(|p| files.contains(p) || files.contains(&deps::canonical(p)))
}

/// What the runs so far leave: their count, the hash of every file written, the pictures of
/// the last good run.
#[derive(Default)]
struct Run {
    version: u64,
    hashes: HashMap<PathBuf, u64>,
    pictures: Vec<String>,
}

impl Run {
    /// Run the program once, write its outputs, and say what the page should show and the
    /// line that sums the run up.
    fn once(&mut self, o: &Options) -> (State, String) {
        self.version += 1;
        let mut state = State {
            version: self.version,
            pictures: self.pictures.clone(),
            ..State::default()
        };
        let diags = match self.evaluate(o) {
            Ok((diags, changed)) => {
                state.pictures = self.pictures.clone();
                state.changed = changed;
                diags
            }
            Err(diags) => diags,
        };
        report(&diags, o.color);
        state.diagnostics = diags.iter().map(Diagnostic::render_plain).collect();
        let errors = diags.iter().filter(|d| d.is_error()).count();
        let summary = format!(
            "run {}: {}",
            self.version,
            if errors > 0 {
                format!("{errors} error(s); the outputs are as they were")
            } else {
                format!("{} picture(s) changed", state.changed.len())
            }
        );
        (state, summary)
    }

    /// The diagnostics and the pictures that changed, or the diagnostics of a failed run.
    #[allow(clippy::type_complexity)]
    fn evaluate(&mut self, o: &Options) -> Result<(Vec<Diagnostic>, Vec<String>), Vec<Diagnostic>> {
        let text = std::fs::read_to_string(o.file).map_err(|e| {
            vec![Diagnostic::error(
                "mgr::io::unreadable",
                format!("cannot read `{}`: {e}", o.file.display()),
            )]
        })?;
        let file = SourceFile::new(o.file.display().to_string(), text);
        let outcome =
            eval::run_source_printing(&file, Loader::default(), Some(Box::new(std::io::stdout())));
        if outcome.has_errors() {
            return Err(outcome.diagnostics);
        }
        let written = crate::output::write_emits(&outcome.emits, o.out).map_err(|d| vec![d])?;
        let mut changed = Vec::new();
        let mut names = Vec::new();
        for path in &written {
            let hash = std::fs::read(path).map_or(0, |bytes| {
                let mut h = std::collections::hash_map::DefaultHasher::new();
                bytes.hash(&mut h);
                h.finish()
            });
            let name = path
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            if self.hashes.insert(path.clone(), hash) != Some(hash) {
                eprintln!("wrote {}", path.display());
                changed.push(name.clone());
            }
            names.push(name);
        }
        self.pictures = pictures(&names);
        changed.retain(|n| self.pictures.contains(n));
        Ok((outcome.diagnostics, changed))
    }
}

/// The files of a run worth showing: every SVG, and every PNG without an SVG of the same name
/// (the emit's picture is drawn once).
fn pictures(names: &[String]) -> Vec<String> {
    names
        .iter()
        .filter(|n| {
            n.ends_with(".svg")
                || n.strip_suffix(".png")
                    .is_some_and(|stem| !names.iter().any(|m| m.strip_suffix(".svg") == Some(stem)))
        })
        .cloned()
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_picture_is_shown_once_preferring_its_svg() {
        let names: Vec<String> = ["a.svg", "a.png", "a.txt", "b.view.png", "c.ngc"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        assert_eq!(pictures(&names), ["a.svg", "b.view.png"]);
    }

    #[test]
    fn requested_names_are_percent_decoded() {
        assert_eq!(serve::percent_decoded("a%20b.svg"), "a b.svg");
        assert_eq!(serve::percent_decoded("..%2Fx%"), "../x%");
    }

    #[test]
    fn only_loopback_addresses_are_served() {
        assert!(serve::loopback("127.0.0.1:0").is_ok());
        assert!(serve::loopback("[::1]:0").is_ok());
        for bad in ["0.0.0.0:8000", "192.168.1.2:80", "nonsense"] {
            let d = serve::loopback(bad).expect_err(bad);
            assert_eq!(d.code, "mgr::watch::not-loopback");
        }
    }
}
