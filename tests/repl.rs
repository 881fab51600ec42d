//! The REPL: scripts under `tests/fixtures/repl/` run through the engine (with each input
//! echoed, so the transcript reads as a session) and through the `mgr` binary with the script
//! piped to standard input; both transcripts are snapshotted, and they must agree.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use mgr::diag::SourceFile;
use mgr::eval::{run_source, Loader, Value};
use mgr::repl::{needs_more, run_script, Engine, Options};

const FIXTURES: &str = "tests/fixtures/repl";

/// A fresh, empty folder for one test, removed when the test is done with it.
struct Scratch(PathBuf);

impl std::ops::Deref for Scratch {
    type Target = Path;

    fn deref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn scratch(name: &str) -> Scratch {
    let dir = std::env::temp_dir().join(format!("mgr-repl-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    Scratch(dir)
}

fn engine_in(dir: &Path) -> Engine {
    let mut opts = Options::new(dir);
    opts.names_only = true;
    opts.base_dir = Some(PathBuf::from(FIXTURES));
    Engine::new(opts)
}

fn script(name: &str) -> String {
    std::fs::read_to_string(Path::new(FIXTURES).join(format!("{name}.txt"))).unwrap()
}

/// The inputs of a script, split as a terminal session would: a line continues an unfinished
/// input; an empty line or a `:command` ends it.
fn inputs(script: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut pending = String::new();
    for line in script.lines() {
        let blank = line.trim().is_empty();
        if !pending.is_empty() {
            if blank || line.trim_start().starts_with(':') {
                out.push(std::mem::take(&mut pending));
                if blank {
                    continue;
                }
            } else {
                pending.push('\n');
                pending.push_str(line);
                if !needs_more(&pending) {
                    out.push(std::mem::take(&mut pending));
                }
                continue;
            }
        }
        if blank {
            continue;
        }
        pending.push_str(line);
        if !needs_more(&pending) {
            out.push(std::mem::take(&mut pending));
        }
    }
    if !pending.is_empty() {
        out.push(pending);
    }
    out
}

/// Run a script through the engine; the transcript shows each input (`> `, then `. ` for its
/// further lines) before what the engine answered.
fn transcript(engine: &mut Engine, script: &str) -> String {
    let mut t = String::new();
    for input in inputs(script) {
        for (k, line) in input.lines().enumerate() {
            t.push_str(if k == 0 { "> " } else { ". " });
            t.push_str(line);
            t.push('\n');
        }
        let reply = engine.input(&input);
        t.push_str(&reply.text);
        if reply.quit {
            break;
        }
    }
    t
}

/// The transcript without the echoed inputs: what the binary prints.
fn answers(transcript: &str) -> String {
    transcript
        .lines()
        .filter(|l| !l.starts_with("> ") && !l.starts_with(". "))
        .map(|l| format!("{l}\n"))
        .collect()
}

/// Run `mgr repl ARGS --out out` in `dir` with `stdin` piped in.
fn run_binary(dir: &Path, args: &[&str], stdin: &str) -> (i32, String, String) {
    use std::io::Write;
    let mut child = Command::new(env!("CARGO_BIN_EXE_mgr"))
        .arg("repl")
        .args(args)
        .args(["--out", "out"])
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    child
        .stdin
        .take()
        .unwrap()
        .write_all(stdin.as_bytes())
        .unwrap();
    let out = child.wait_with_output().unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

const SCRIPTS: &[&str] = &["emergent-squares", "errors", "multiline", "plane-field"];

#[test]
fn engine_transcripts() {
    for name in SCRIPTS {
        let dir = scratch(&format!("engine-{name}"));
        let mut engine = engine_in(&dir);
        let t = transcript(&mut engine, &script(name));
        insta::assert_snapshot!(format!("engine__{name}"), t);
    }
}

#[test]
fn binary_transcripts_match_the_engine() {
    for name in SCRIPTS {
        let dir = scratch(&format!("binary-{name}"));
        let (code, stdout, stderr) = run_binary(&dir, &[], &script(name));
        assert_eq!(code, 0, "{name}: {stderr}");
        assert_eq!(stderr, "", "{name}");
        insta::assert_snapshot!(format!("binary__{name}"), stdout);

        let edir = scratch(&format!("binary-engine-{name}"));
        let expected = answers(&transcript(&mut engine_in(&edir), &script(name)));
        assert_eq!(
            stdout.replace("out/", ""),
            expected,
            "{name}: the binary and the engine disagree"
        );
    }
}

#[test]
fn run_script_splits_inputs_as_a_terminal_would() {
    for name in SCRIPTS {
        let dir = scratch(&format!("script-{name}"));
        let mut out = Vec::new();
        run_script(&mut engine_in(&dir), script(name).as_bytes(), &mut out).unwrap();
        let edir = scratch(&format!("script-engine-{name}"));
        let expected = answers(&transcript(&mut engine_in(&edir), &script(name)));
        assert_eq!(String::from_utf8(out).unwrap(), expected, "{name}");
    }
}

#[test]
fn saved_derivation_replays_to_the_same_shape() {
    let dir = scratch("replay");
    let mut engine = engine_in(&dir);
    transcript(&mut engine, &script("emergent-squares"));
    assert_eq!(engine.history(), vec![("inscribe".to_string(), None)]);
    let last = engine.current().unwrap();

    let path = dir.join("derivation.mgr");
    let text = std::fs::read_to_string(&path).unwrap();
    let out = run_source(
        &SourceFile::new(path.display().to_string(), text),
        Loader::default(),
    );
    let rendered: String = out.diagnostics.iter().map(|d| d.render_plain()).collect();
    assert!(!out.has_errors(), "{rendered}");
    let Some(Value::List(shapes)) = out.emits.last().map(|e| e.value.clone()) else {
        panic!("the saved program emits its steps");
    };
    let count = shapes
        .iter()
        .filter(|v| matches!(v, Value::Shape(_)))
        .count();
    assert_eq!(count, 2, "the start and one step");
    assert!(
        matches!(&shapes[1], Value::Rule(r) if r.name == "inscribe_all"),
        "the strip names the step's rule"
    );
    let Some(Value::Shape(replayed)) = shapes.last() else {
        panic!("steps are shapes");
    };
    assert!(
        replayed.same_as(&last.outline()),
        "the replay ends where the session did"
    );

    let json = std::fs::read_to_string(dir.join("derivation.json")).unwrap();
    assert!(json.starts_with('{') && json.contains("\"steps\""));
    for name in [
        "matches-inscribe.svg",
        "matches-inscribe.png",
        "step-1.svg",
        "step-1.png",
    ] {
        assert!(dir.join(name).is_file(), "{name} was written");
    }
}

#[test]
fn single_steps_replay_too() {
    // Match by match (not all at once), across undo and redo.
    let dir = scratch("replay-single");
    let mut engine = engine_in(&dir);
    let session = "fn square(x, y, s) { polygon([(x, y), (x + s, y), (x + s, y + s), (x, y + s)]) }\n\
        rule inscribe: square(0, 0, 1) => square(0, 0, 1) + polygon([(0.5, 0), (1, 0.5), (0.5, 1), (0, 0.5)])\n\
        :current square(0, 0, 2) + square(1, 1, 2)\n\
        :apply inscribe 8\n:apply inscribe 3\n:undo\n:apply inscribe 17\n:apply inscribe\n:undo\n:redo\n\
        :save steps.mgr\n";
    let t = transcript(&mut engine, session);
    assert!(!t.contains('×'), "{t}");
    assert_eq!(
        engine.history(),
        vec![
            ("inscribe".to_string(), Some(8)),
            ("inscribe".to_string(), Some(17)),
            ("inscribe".to_string(), Some(0)),
        ]
    );
    let path = dir.join("steps.mgr");
    let text = std::fs::read_to_string(&path).unwrap();
    let out = run_source(
        &SourceFile::new(path.display().to_string(), text),
        Loader::default(),
    );
    let rendered: String = out.diagnostics.iter().map(|d| d.render_plain()).collect();
    assert!(!out.has_errors(), "{rendered}");
    let Some(Value::List(shapes)) = out.emits.last().map(|e| e.value.clone()) else {
        panic!("the saved program emits its steps");
    };
    let Some(Value::Shape(replayed)) = shapes.last() else {
        panic!("steps are shapes");
    };
    assert!(replayed.same_as(&engine.current().unwrap().outline()));
}

#[test]
fn a_plane_session_replays_to_the_same_region() {
    let dir = scratch("replay-planes");
    let mut engine = engine_in(&dir);
    transcript(&mut engine, &script("plane-field"));
    assert_eq!(
        engine.history(),
        vec![("mark".to_string(), Some(0)), ("mark".to_string(), None),]
    );
    let Some(mgr::eval::design::Design::Plane(last)) = engine.current() else {
        panic!("the session ends on a region");
    };
    let path = dir.join("planes.mgr");
    let text = std::fs::read_to_string(&path).unwrap();
    let out = run_source(
        &SourceFile::new(path.display().to_string(), text),
        Loader::default(),
    );
    let rendered: String = out.diagnostics.iter().map(|d| d.render_plain()).collect();
    assert!(!out.has_errors(), "{rendered}");
    let Some(Value::List(steps)) = out.emits.last().map(|e| e.value.clone()) else {
        panic!("the saved program emits its steps");
    };
    let Some(Value::Region(replayed)) = steps.last() else {
        panic!("steps are regions");
    };
    assert!(
        replayed.same_as(&last),
        "the replay ends where the session did"
    );
    for name in ["matches-mark.png", "step-1.png"] {
        assert!(dir.join(name).is_file(), "{name} was written");
    }
}

#[test]
fn save_writes_both_files_and_never_outside_the_output_folder() {
    let dir = scratch("save-paths");
    let out = dir.0.join("out");
    let mut engine = engine_in(&out);
    engine.input(":current polygon([(0, 0), (2, 0), (2, 2), (0, 2)])");
    engine.input("rule r: polygon([(0, 0), (1, 0), (1, 1), (0, 1)]) => polygon([(0, 0), (1, 0), (1, 1), (0, 1)]) + segment((0, 0), (1, 1))");
    assert!(!engine.input(":apply r").failed);
    for (name, stem) in [
        ("plain", "plain"),
        ("named.mgr", "named"),
        ("rec.json", "rec"),
        ("sub/deep", "sub/deep"),
    ] {
        let reply = engine.input(&format!(":save {name}"));
        assert!(!reply.failed, "{name}: {}", reply.text);
        for ext in ["mgr", "json"] {
            assert!(
                out.join(format!("{stem}.{ext}")).is_file(),
                "{name}: {stem}.{ext}"
            );
        }
    }
    for name in ["../../x.mgr", "a/../../../x.json", "../x", "./../y"] {
        let reply = engine.input(&format!(":save {name}"));
        assert!(reply.failed, "{name} was accepted");
        assert!(
            reply.text.contains("mgr::repl::bad-file-name"),
            "{}",
            reply.text
        );
    }
    assert!(!dir.0.join("x.mgr").exists() && !out.join("x.json").exists());
    // An absolute path goes where it says.
    let abs = dir.0.join("elsewhere").join("abs");
    let reply = engine.input(&format!(":save {}", abs.display()));
    assert!(!reply.failed, "{}", reply.text);
    assert!(
        dir.0.join("elsewhere/abs.mgr").is_file() && dir.0.join("elsewhere/abs.json").is_file()
    );
}

#[test]
fn a_rule_bound_by_let_is_called_by_its_name() {
    let dir = scratch("let-rule");
    let mut engine = engine_in(&dir);
    let t = transcript(
        &mut engine,
        "let r = rule polygon([(0, 0), (1, 0), (0, 1)]) => polygon([(0, 0), (1, 0), (0, 1)]) + segment((0, 0), (0.5, 0.5))\n\
         :current polygon([(0, 0), (2, 0), (0, 2)])\n:apply r\n:history\n:save let.mgr\n",
    );
    assert!(t.contains("r, match 0"), "{t}");
    let text = std::fs::read_to_string(dir.join("let.mgr")).unwrap();
    assert!(text.contains("rule r:"), "{text}");
}

#[test]
fn the_current_shape_is_a_name_unless_the_session_takes_it() {
    let dir = scratch("current-name");
    let mut engine = engine_in(&dir);
    assert!(engine.input("current").failed, "no current shape yet");
    assert!(!engine.input(":current circle((0, 0), 10)").failed);
    assert_eq!(engine.input("current").text, "U12: 1 circle\n");
    engine.input("let current = 5");
    engine.input(":current circle((0, 0), 20) + circle((5, 0), 20)");
    assert_eq!(engine.input("current").text, "5\n");
}

#[test]
fn no_input_panics() {
    let dir = scratch("fuzz");
    let mut engine = engine_in(&dir);
    engine.input(":current polygon([(0, 0), (1, 0), (1, 1), (0, 1)])");
    engine.input("rule r: polygon([(0, 0), (1, 0), (1, 1), (0, 1)]) => empty");
    let nasty = [
        ":",
        ": ",
        "::",
        ":apply",
        ":apply r r r",
        ":apply r 18446744073709551616",
        ":apply r all",
        ":matches r",
        ":undo",
        ":undo",
        ":redo",
        ":redo",
        ":show",
        ":show .",
        ":show a/b",
        ":save",
        ":save /",
        ":save .json",
        ":list",
        ":list (",
        ":current )",
        ":current",
        ":history",
        "(",
        ")",
        "}",
        "{",
        "[[[[",
        "\"",
        "/*",
        "é",
        "\u{0}",
        "let",
        "fn",
        "rule",
        "1/0",
        "-",
        "emit 3",
        "emit current as \"\"",
        ":é é",
        ":apply é",
        ":rules",
    ];
    for input in nasty {
        let _ = engine.input(input);
        let _ = needs_more(input);
    }
    // An unfinished input that is submitted anyway, and deep nesting.
    let deep = format!("{}1{}", "(".repeat(1000), ")".repeat(1000));
    let _ = engine.input(&deep);
    let _ = needs_more(&deep);
    assert!(!engine.input("1 + 1").failed, "the session goes on");
}

#[test]
fn the_binary_loads_a_file_and_starts_from_its_last_emit() {
    let dir = scratch("binary-load");
    std::fs::copy(
        Path::new(FIXTURES).join("two-squares.mgr"),
        dir.join("two-squares.mgr"),
    )
    .unwrap();
    let (code, stdout, stderr) = run_binary(&dir, &["two-squares.mgr"], &script("load"));
    assert_eq!(code, 0, "{stderr}");
    assert_eq!(stderr, "");
    insta::assert_snapshot!("binary__load", stdout);
    assert!(dir.join("out/after-one-step.png").is_file());
}

#[test]
fn the_binary_exits_1_only_when_the_file_fails_to_load() {
    let dir = scratch("binary-fail");
    std::fs::write(dir.join("broken.mgr"), "let a = circle((0, 0), 0)\n").unwrap();
    for file in ["broken.mgr", "missing.mgr"] {
        let (code, stdout, stderr) = run_binary(&dir, &[file], ":rules\n");
        assert_eq!(code, 1, "{file}: {stdout}");
        assert!(stderr.contains("mgr::"), "{file}: a diagnostic: {stderr}");
    }
    // Errors in the session itself do not change the exit status.
    let (code, _, _) = run_binary(&dir, &[], "let a = circle((0, 0), 0)\n:nonsense\n");
    assert_eq!(code, 0);
}
