//! The `linuxcnc` reader: LinuxCNC's standalone interpreter `rs274` (Debian package
//! linuxcnc-uspace) runs the file in batch mode, and its canonical calls — straight traverse
//! and feed, arc feed (helical too), plane, units, tool selection and change, feed and speed,
//! work and G92 offsets — become the IR. O-words, parameters, expressions, canned cycles,
//! cutter compensation and work offsets are all the real interpreter's.
//!
//! rs274 gets a tool table made from the tools (diameters in inches, as it reads them; lengths
//! zero, so the tip is where the program says, as in the native reader) and a parameter file
//! that puts the G28 and G30 homes at X0 Y0 and far above the work; a traverse that reaches
//! that height is read as a rise to the safe height, the native reader's home.

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use glam::{DVec2, DVec3};

use super::build::{Builder, Motion, Pending, Read, Tools};
use super::source::Problem;
use crate::diag::Diagnostic;
use crate::toolpath::ir::Stock;

/// The home height given to rs274, in its units; anything above `HOME_SEEN` is the home.
const HOME_Z: f64 = 100_000.0;
const HOME_SEEN: f64 = 3_000.0;

/// Longest rs274 may run (an O-word loop may never end).
const TIME_LIMIT: Duration = Duration::from_secs(600);

/// `rs274` on PATH (or where `MGR_RS274` says), if installed.
pub fn find_rs274() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("MGR_RS274") {
        let p = PathBuf::from(p);
        return p.is_file().then_some(p);
    }
    let paths = std::env::var_os("PATH")?;
    std::env::split_paths(&paths)
        .map(|d| d.join("rs274"))
        .find(|p| p.is_file())
}

fn linuxcnc_error(message: String) -> Diagnostic {
    Diagnostic::error("mgr::gcode::linuxcnc", message)
}

/// A folder of its own for one run of rs274 (it keeps files in its working folder and $HOME).
struct RunDir(PathBuf);

impl RunDir {
    fn new() -> Result<RunDir, Diagnostic> {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static COUNT: AtomicUsize = AtomicUsize::new(0);
        let dir = std::env::temp_dir().join(format!(
            "mgr-rs274-{}-{}",
            std::process::id(),
            COUNT.fetch_add(1, Ordering::Relaxed)
        ));
        std::fs::create_dir_all(&dir).map_err(|e| {
            linuxcnc_error(format!(
                "cannot make a folder for rs274 ({}): {e}",
                dir.display()
            ))
        })?;
        Ok(RunDir(dir))
    }
}

impl Drop for RunDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The tool numbers a file names with `T` words (for the tools `*=` gives).
fn tool_numbers(text: &str) -> Vec<u32> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    for (i, &c) in b.iter().enumerate() {
        if (c == b'T' || c == b't') && (i == 0 || !b[i - 1].is_ascii_alphabetic()) {
            let digits: String = b[i + 1..]
                .iter()
                .skip_while(|c| **c == b' ')
                .take_while(|c| c.is_ascii_digit())
                .map(|&c| c as char)
                .collect();
            if let Ok(n) = digits.parse::<u32>() {
                if n > 0 && !out.contains(&n) {
                    out.push(n);
                }
            }
        }
    }
    out
}

/// LinuxCNC's tool table for the tools: diameters in inches, lengths zero.
pub fn tool_table(tools: &Tools, text: &str) -> String {
    let mut listed: Vec<(u32, f64)> = tools.listed.iter().map(|(n, t)| (*n, t.diameter)).collect();
    if let Some(t) = &tools.others {
        // The numbers the file names, and the usual ones (a T word may be computed).
        for n in tool_numbers(text).into_iter().chain(1..=99) {
            if !listed.iter().any(|(m, _)| *m == n) {
                listed.push((n, t.diameter));
            }
        }
    }
    let mut out = String::new();
    for (n, d) in listed {
        out.push_str(&format!("T{n} P{n} D{:.6} Z0 ;\n", d / 25.4));
    }
    out
}

/// Run rs274 on `text`: its canonical output.
pub fn run_rs274(
    rs274: &Path,
    name: &str,
    text: &str,
    tools: &Tools,
) -> Result<String, Diagnostic> {
    let dir = RunDir::new()?;
    let write = |file: &str, body: &str| {
        std::fs::write(dir.0.join(file), body)
            .map_err(|e| linuxcnc_error(format!("cannot write {file} for rs274: {e}")))
    };
    write("program.ngc", text)?;
    write("tools.tbl", &tool_table(tools, text))?;
    write(
        "params.var",
        &format!("5161\t0\n5162\t0\n5163\t{HOME_Z}\n5181\t0\n5182\t0\n5183\t{HOME_Z}\n5220\t1\n"),
    )?;
    let mut child = Command::new(rs274)
        .current_dir(&dir.0)
        .env("HOME", &dir.0)
        .args([
            "-g",
            "-v",
            "params.var",
            "-t",
            "tools.tbl",
            "program.ngc",
            "out.canon",
        ])
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| linuxcnc_error(format!("cannot run `{}`: {e}", rs274.display())))?;
    let start = Instant::now();
    let status = loop {
        match child.try_wait() {
            Ok(Some(s)) => break s,
            Ok(None) if start.elapsed() > TIME_LIMIT => {
                let _ = child.kill();
                let _ = child.wait();
                return Err(linuxcnc_error(format!(
                    "{name}: LinuxCNC's interpreter ran for more than {} s (an endless loop?)",
                    TIME_LIMIT.as_secs()
                )));
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(5)),
            Err(e) => return Err(linuxcnc_error(format!("rs274 failed: {e}"))),
        }
    };
    let out = child
        .wait_with_output()
        .map_err(|e| linuxcnc_error(format!("rs274 failed: {e}")))?;
    if !status.success() {
        // rs274 prints "executing", then its message and the line it stopped at.
        let said = String::from_utf8_lossy(&out.stdout).to_string()
            + &String::from_utf8_lossy(&out.stderr);
        let said: Vec<&str> = said
            .lines()
            .map(str::trim)
            .filter(|l| !l.is_empty() && *l != "executing")
            .collect();
        let message = said.first().copied().unwrap_or("it stopped");
        let mut d = linuxcnc_error(format!(
            "{name}: LinuxCNC's interpreter refuses the file: {}",
            cut(message, 200)
        ));
        if let Some(at) = said.get(1) {
            d = d.with_help(format!("at the line `{}`", cut(at, 120)));
        }
        return Err(d);
    }
    std::fs::read_to_string(dir.0.join("out.canon"))
        .map_err(|e| linuxcnc_error(format!("cannot read rs274's output: {e}")))
}

fn cut(s: &str, n: usize) -> String {
    match s.char_indices().nth(n) {
        Some((k, _)) => format!("{}…", &s[..k]),
        None => s.to_string(),
    }
}

/// Read `text` (file `name`) through LinuxCNC's interpreter at `rs274`.
pub fn read(
    rs274: &Path,
    name: &str,
    text: &str,
    tools: &Tools,
    stock: Stock,
) -> Result<Read, Diagnostic> {
    let canon = run_rs274(rs274, name, text, tools)?;
    read_canon(name, &canon, tools, stock)
}

/// One canonical call: its sequence number, name and numeric arguments (and the word
/// arguments, such as `CANON_PLANE_XZ`).
struct Call<'a> {
    seq: u32,
    name: &'a str,
    args: Vec<f64>,
    words: &'a str,
}

fn parse_call(line: &str) -> Option<Call<'_>> {
    // "   12 N..... NAME(args)"
    let mut it = line.split_whitespace();
    let seq = it.next()?.parse().ok()?;
    let _n = it.next()?;
    let body = it.next()?;
    let start = line.find(body)?;
    let text = &line[start..];
    let open = text.find('(')?;
    let name = &text[..open];
    let inner = text[open + 1..].trim_end().trim_end_matches(')');
    let args = inner
        .split([',', ' '])
        .filter_map(|a| a.trim().parse().ok())
        .collect();
    Some(Call {
        seq,
        name,
        args,
        words: inner,
    })
}

/// The IR from rs274's canonical output.
pub fn read_canon(
    name: &str,
    canon: &str,
    tools: &Tools,
    stock: Stock,
) -> Result<Read, Diagnostic> {
    let mut b = Builder::new(tools)?;
    let mut unit = 1.0;
    let mut g5x = DVec3::ZERO;
    let mut g92 = DVec3::ZERO;
    let mut plane = [0usize, 1, 2];
    let mut pos = DVec3::ZERO;
    let mut z_from_start = true;
    let problem = |seq: u32, p: Problem| {
        linuxcnc_error(format!(
            "{name}: canonical call {seq} from LinuxCNC's interpreter: {}",
            p.message.replace("{word}", "")
        ))
        .with_help(p.help.unwrap_or_default())
    };
    for line in canon.lines() {
        let Some(c) = parse_call(line) else { continue };
        let xyz = |args: &[f64]| -> Option<DVec3> {
            (args.len() >= 3).then(|| DVec3::new(args[0], args[1], args[2]))
        };
        let bad = || {
            linuxcnc_error(format!(
                "{name}: canonical call {} from LinuxCNC's interpreter could not be read: `{}`",
                c.seq,
                cut(line.trim(), 120)
            ))
        };
        match c.name {
            "USE_LENGTH_UNITS" => {
                unit = if c.words.contains("INCHES") {
                    25.4
                } else if c.words.contains("CM") {
                    10.0
                } else {
                    1.0
                }
            }
            "SET_G5X_OFFSET" => {
                g5x = c
                    .args
                    .get(1..4)
                    .map_or(g5x, |a| DVec3::new(a[0], a[1], a[2]) * unit)
            }
            "SET_G92_OFFSET" => g92 = xyz(&c.args).map_or(g92, |v| v * unit),
            "SET_XY_ROTATION" if c.args.first().is_some_and(|&r| r != 0.0) => {
                return Err(linuxcnc_error(format!(
                    "{name}: a rotated coordinate system (G10 L2 R) is not simulated"
                )));
            }
            "SELECT_PLANE" => {
                plane = if c.words.contains("XZ") {
                    [2, 0, 1]
                } else if c.words.contains("YZ") {
                    [1, 2, 0]
                } else {
                    [0, 1, 2]
                }
            }
            "SET_FEED_RATE" => b.feed = c.args.first().map(|f| f * unit),
            "SET_SPINDLE_SPEED" => b.spindle = c.args.last().copied(),
            "SELECT_TOOL" => {
                if let Some(&n) = c.args.first() {
                    b.select(n as u32, (0, 0)).map_err(|p| problem(c.seq, p))?;
                }
            }
            "CHANGE_TOOL" => b
                .change(c.seq as usize, (0, 0))
                .map_err(|p| problem(c.seq, p))?,
            "STRAIGHT_TRAVERSE" | "STRAIGHT_FEED" => {
                let v = xyz(&c.args).ok_or_else(bad)?;
                let rapid = c.name == "STRAIGHT_TRAVERSE";
                let mut to = v * unit + g5x + g92;
                let mut rel = false;
                if rapid && v.z >= HOME_SEEN {
                    to.z = 0.0;
                    rel = true;
                }
                let kind = if rapid { Motion::Rapid } else { Motion::Linear };
                push(&mut b, pos, to, rel, kind, DVec2::ZERO, c.seq)
                    .map_err(|p| problem(c.seq, p))?;
                pos = to;
                z_from_start = rel;
            }
            "ARC_FEED" => {
                if c.args.len() < 6 {
                    return Err(bad());
                }
                let [a, bb, n] = plane;
                let mut to = pos;
                let off = g5x + g92;
                to[a] = c.args[0] * unit + off[a];
                to[bb] = c.args[1] * unit + off[bb];
                to[n] = c.args[5] * unit + off[n];
                let center = DVec2::new(c.args[2] * unit + off[a], c.args[3] * unit + off[bb]);
                let rotation = c.args[4];
                let ccw = rotation > 0.0;
                let turns = (rotation.abs().round() as u32).saturating_sub(1);
                if z_from_start {
                    return Err(linuxcnc_error(format!(
                        "{name}: canonical call {}: an arc from a height not yet known",
                        c.seq
                    ))
                    .with_help("give an absolute Z first (e.g. `G0 Z5`)"));
                }
                let template = Pending {
                    kind: if ccw { Motion::Ccw } else { Motion::Cw },
                    to,
                    z_from_start: false,
                    center,
                    line: c.seq,
                };
                let r = if plane == [0, 1, 2] && turns == 0 {
                    b.push(pos, template, (0, 0))
                } else {
                    b.push_arc_chords(pos, to, center, plane, ccw, turns, template, (0, 0))
                };
                r.map_err(|p| problem(c.seq, p))?;
                pos = to;
            }
            "STRAIGHT_PROBE" | "RIGID_TAP" => {
                return Err(linuxcnc_error(format!(
                    "{name}: canonical call {}: {} is not simulated",
                    c.seq, c.name
                )))
            }
            _ => {}
        }
    }
    Ok(b.finish(stock))
}

fn push(
    b: &mut Builder,
    from: DVec3,
    to: DVec3,
    z_from_start: bool,
    kind: Motion,
    center: DVec2,
    line: u32,
) -> Result<(), Problem> {
    b.push(
        from,
        Pending {
            kind,
            to,
            z_from_start,
            center,
            line,
        },
        (0, 0),
    )
}
