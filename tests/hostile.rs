//! Hostile inputs. Every file in `tests/hostile/` (and a few generated ones too large to keep)
//! is given to the binary under an address-space limit and a time limit; each must end with
//! exit 0 or a coded diagnostic and exit 1 — never an abort, a kill, a panic or a hang — and
//! with what its first line expects (`expect: ok` or `expect: CODE`). Then a deterministic
//! mutation test: thousands of mutants of the examples and the standard library are parsed,
//! checked and (the light ones) evaluated in process; none may panic.
//!
//! Kinds of file: `.mgr` is run (`// args:` adds options), `.svg` is rendered, `.cli` holds a
//! command line (`{dir}` is this folder, `{out}` a scratch folder); `.ngc` files are read by
//! the `.cli` cases.

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

/// The address space each run may take (`ulimit -v`, KiB): the memory budget's default
/// follows it, so a program is refused by the budget long before the allocator fails.
const ADDRESS_SPACE_KIB: u64 = 3 << 20;
/// Wall time for one input; the slowest case takes a few seconds on a loaded 2-core machine.
const TIME_LIMIT: Duration = Duration::from_secs(90);

fn hostile_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/hostile")
}

fn scratch(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("hostile")
        .join(name);
    let _ = std::fs::create_dir_all(&d);
    d
}

/// How a run ended.
struct Ended {
    /// The exit status; `None` when a signal ended it (an abort, a kill) or it timed out.
    code: Option<i32>,
    timed_out: bool,
    stderr: String,
    seconds: f64,
}

/// Run `mgr ARGS` under the address-space limit (set in the shell that execs it) and the time
/// limit.
fn run_limited(args: &[String]) -> Ended {
    let script = format!("ulimit -v {ADDRESS_SPACE_KIB} && exec \"$0\" \"$@\"");
    let start = Instant::now();
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(script)
        .arg(env!("CARGO_BIN_EXE_mgr"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("sh runs");
    let mut pipe = child.stderr.take().expect("stderr is piped");
    // Read stderr beside the wait, so a long report cannot fill the pipe and stall the child.
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = pipe.read_to_string(&mut s);
        s
    });
    let mut timed_out = false;
    let status = loop {
        if let Some(st) = child.try_wait().expect("wait") {
            break Some(st);
        }
        if start.elapsed() > TIME_LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            timed_out = true;
            break None;
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    Ended {
        code: status.and_then(|s| s.code()),
        timed_out,
        stderr: reader.join().unwrap_or_default(),
        seconds: start.elapsed().as_secs_f64(),
    }
}

/// The value after `key:` on the first lines of a file (`// expect: ...`, `# args: ...`).
fn header(text: &str, key: &str) -> Option<String> {
    text.lines().take(5).find_map(|l| {
        let at = l.find(&format!("{key}:"))?;
        let v = l[at + key.len() + 1..].trim();
        Some(v.trim_end_matches("-->").trim().to_string())
    })
}

/// What is wrong with how a run ended, if anything.
fn judge(name: &str, expect: &str, e: &Ended) -> Option<String> {
    let coded = e.stderr.contains("mgr::");
    let panicked = e.stderr.contains("panicked") || e.stderr.contains("internal error");
    let problem = if e.timed_out {
        format!("did not end within {TIME_LIMIT:?}")
    } else if panicked {
        "panicked".to_string()
    } else {
        match (e.code, expect) {
            (None, _) => "was killed by a signal (an abort or the memory limit)".to_string(),
            (Some(0), "ok") => return None,
            (Some(1), code) if code != "ok" && e.stderr.contains(code) => return None,
            (Some(1), _) if !coded => "exit 1 without a coded diagnostic".to_string(),
            (Some(c), _) => format!("exit {c}, expected {expect}"),
        }
    };
    let tail: String = e.stderr.chars().take(600).collect();
    Some(format!(
        "{name}: {problem} after {:.1} s\n{tail}",
        e.seconds
    ))
}

/// The command line for one file of the folder, and what it expects; `None` for support files.
fn case(path: &Path, out: &Path) -> Option<(Vec<String>, String)> {
    let text = std::fs::read_to_string(path).ok()?;
    let expect = header(&text, "expect").unwrap_or_else(|| "ok".into());
    let p = path.display().to_string();
    let o = out.display().to_string();
    let args = match path.extension()?.to_str()? {
        "mgr" => {
            let mut a = vec!["run".into(), p, "--out".into(), o];
            if let Some(extra) = header(&text, "args") {
                a.extend(extra.split_whitespace().map(String::from));
            }
            a
        }
        "svg" => vec!["render".into(), p, "-o".into(), format!("{o}/drawing.svg")],
        "cli" => {
            let line = text.lines().find(|l| !l.starts_with('#'))?;
            line.replace("{dir}", &hostile_dir().display().to_string())
                .replace("{out}", &o)
                .split_whitespace()
                .map(String::from)
                .collect()
        }
        _ => return None,
    };
    Some((args, expect))
}

#[test]
fn every_hostile_input_ends_in_success_or_its_coded_diagnostic() {
    let mut files: Vec<PathBuf> = std::fs::read_dir(hostile_dir())
        .expect("tests/hostile exists")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    files.sort();
    let out = scratch("out");
    let mut failures = Vec::new();
    let mut ran = 0;
    for f in &files {
        let Some((args, expect)) = case(f, &out) else {
            continue;
        };
        ran += 1;
        let name = f
            .file_name()
            .unwrap_or_default()
            .to_string_lossy()
            .to_string();
        if let Some(why) = judge(&name, &expect, &run_limited(&args)) {
            failures.push(why);
        }
    }
    assert!(ran >= 30, "only {ran} hostile cases ran");
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// Inputs too large to keep in the repository, made here: checking is linear in the file and
/// the report is capped.
#[test]
fn generated_floods_of_mistakes_are_reported_capped_and_quickly() {
    let dir = scratch("generated");
    let cases: Vec<(&str, String)> = vec![
        (
            "undefined-names.mgr",
            (0..20_000).map(|i| format!("let a{i} = b{i}\n")).collect(),
        ),
        ("unreadable-lines.mgr", "let a = )\n".repeat(200_000)),
    ];
    let mut failures = Vec::new();
    for (name, text) in &cases {
        let path = dir.join(name);
        std::fs::write(&path, text).expect("scratch is writable");
        let e = run_limited(&["check".into(), path.display().to_string()]);
        if let Some(why) = judge(name, "mgr::diag::more", &e) {
            failures.push(why);
        }
        let shown = e.stderr.matches("mgr::").count();
        if shown > 110 {
            failures.push(format!(
                "{name}: {shown} diagnostics shown, more than the cap"
            ));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}

/// A small deterministic generator (splitmix64).
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// Numbers a mutant may put in place of one of the source's.
const HOSTILE_NUMBERS: &[&str] = &[
    "0",
    "-1",
    "1e308",
    "1e-320",
    "1e30",
    "0.0000001",
    "4294967296",
    "-0",
    "1e9",
    "3.5",
];
/// Tokens a mutant may insert.
const TOKENS: &[&str] = &[
    "(", ")", "{", "}", "[", "]", ",", "=>", "emit", "fn", "let", "..", "+", "*", "^", "\"", "//",
    "/*", ";", "\n", "rule", "with", "if", "for", "in", "not", "-", "1e400", "mm", "deg",
];

/// One mutant of `src`: a grammar-aware edit (a number made hostile, a token inserted, a line
/// duplicated or swapped or dropped, a name replaced by another, a span deleted, the file cut).
fn mutate(src: &str, rng: &mut Rng) -> String {
    let lines: Vec<&str> = src.lines().collect();
    let numbers: Vec<(usize, usize)> = {
        let b = src.as_bytes();
        let mut v = Vec::new();
        let mut i = 0;
        while i < b.len() {
            if b[i].is_ascii_digit() && (i == 0 || !b[i - 1].is_ascii_alphanumeric()) {
                let s = i;
                while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                    i += 1;
                }
                v.push((s, i));
            }
            i += 1;
        }
        v
    };
    let names: Vec<&str> = src
        .split(|c: char| !(c.is_alphanumeric() || c == '_'))
        .filter(|w| w.chars().next().is_some_and(char::is_alphabetic))
        .collect();
    let at = |rng: &mut Rng| {
        let mut k = rng.below(src.len() + 1);
        while !src.is_char_boundary(k) {
            k -= 1;
        }
        k
    };
    match rng.below(8) {
        0 if !numbers.is_empty() => {
            let (s, e) = numbers[rng.below(numbers.len())];
            let n = HOSTILE_NUMBERS[rng.below(HOSTILE_NUMBERS.len())];
            format!("{}{n}{}", &src[..s], &src[e..])
        }
        1 => {
            let k = at(rng);
            let t = TOKENS[rng.below(TOKENS.len())];
            format!("{} {t} {}", &src[..k], &src[k..])
        }
        2 if !lines.is_empty() => {
            let mut l = lines.clone();
            let k = rng.below(l.len());
            l.insert(k, lines[k]);
            l.join("\n")
        }
        3 if lines.len() > 1 => {
            let mut l = lines.clone();
            let (a, b) = (rng.below(l.len()), rng.below(l.len()));
            l.swap(a, b);
            l.join("\n")
        }
        4 if lines.len() > 1 => {
            let mut l = lines.clone();
            l.remove(rng.below(l.len()));
            l.join("\n")
        }
        5 if names.len() > 1 => {
            let (from, to) = (names[rng.below(names.len())], names[rng.below(names.len())]);
            src.replacen(from, to, 1 + rng.below(3))
        }
        6 => {
            let s = at(rng);
            let mut e = (s + 1 + rng.below(30)).min(src.len());
            while !src.is_char_boundary(e) {
                e += 1;
            }
            format!("{}{}", &src[..s], &src[e..])
        }
        _ => src[..at(rng)].to_string(),
    }
}

/// Examples light enough to evaluate a few hundred mutants of each.
const LIGHT: &[&str] = &[
    "six-fold-grid.mgr",
    "pattern-10.mgr",
    "pattern-11.mgr",
    "pattern-12.mgr",
    "hexagons-on-grid.mgr",
    "pattern-15-extrusion.mgr",
    "pattern-5.mgr",
    "pattern-6.mgr",
    "pattern-19.mgr",
];

#[test]
fn mutants_of_the_examples_and_the_stdlib_never_panic() {
    use mgr::diag::SourceFile;
    use mgr::eval::{check, Interp, Loader};
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut sources: Vec<PathBuf> = ["examples", "stdlib"]
        .iter()
        .flat_map(|d| std::fs::read_dir(root.join(d)).expect("folder exists"))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "mgr"))
        .collect();
    sources.sort();
    // The process's budget, so that no mutant can take the machine (the binary's default is
    // three quarters of it).
    mgr::memory::set_limit(2 << 30);
    let mut mutants = 0;
    let mut evaluated = 0;
    let mut failures = Vec::new();
    for (k, path) in sources.iter().enumerate() {
        let text = std::fs::read_to_string(path).expect("readable");
        let name = path
            .file_name()
            .unwrap_or_default()
            .to_string_lossy()
            .to_string();
        let light =
            LIGHT.contains(&name.as_str()) || path.parent().is_some_and(|p| p.ends_with("stdlib"));
        let count = if light { 150 } else { 60 };
        let mut rng = Rng(0x5eed_0000 + k as u64);
        for m in 0..count {
            let mutant = mutate(&text, &mut rng);
            mutants += 1;
            let file = SourceFile::new(path.display().to_string(), mutant.clone());
            let outcome = std::panic::catch_unwind(|| {
                let (program, diags) = mgr::syntax::parse(&file);
                if diags.iter().any(|d| d.is_error()) {
                    return false;
                }
                let loader = Loader::default();
                let diags = check::check(&program, &file, &loader);
                if !light || diags.iter().any(|d| d.is_error()) {
                    return false;
                }
                let mut interp = Interp::new(loader);
                interp.set_step_limit(2_000_000);
                let _ = interp.run_program(&program, &file, &mgr::eval::root_env());
                true
            });
            match outcome {
                Ok(ran) => evaluated += usize::from(ran),
                Err(_) => failures.push(format!("{name} mutant {m} panicked:\n{mutant}")),
            }
        }
    }
    assert!(mutants >= 3000, "only {mutants} mutants");
    assert!(evaluated >= 200, "only {evaluated} mutants were evaluated");
    assert!(failures.is_empty(), "{}", failures.join("\n\n"));
}
