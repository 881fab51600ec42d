//! LinuxCNC's own interpreter, `rs274` (Debian package linuxcnc-uspace), for the tests that read
//! mgr's G-code back: found on PATH, run one at a time with a working folder and $HOME of its
//! own, its canonical output parsed into calls. Without `rs274` the checks are skipped and say
//! so, unless `MGR_REQUIRE_RS274` is set (CI sets it), when a missing `rs274` fails.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The `rs274` on PATH, or `None` (having said that the check is skipped).
pub fn find() -> Option<PathBuf> {
    // Looked up on PATH without running it: every run of rs274 shares a tool file in $HOME,
    // so runs must not overlap (see `RS274`).
    let found = std::env::var_os("PATH").and_then(|paths| {
        std::env::split_paths(&paths)
            .map(|d| d.join("rs274"))
            .find(|p| p.is_file())
    });
    if let Some(p) = found {
        return Some(p);
    }
    if std::env::var_os("MGR_REQUIRE_RS274").is_some() {
        panic!(
            "MGR_REQUIRE_RS274 is set but rs274 (Debian package linuxcnc-uspace) is not installed"
        );
    }
    eprintln!("SKIPPED: rs274 is not installed (apt-get install linuxcnc-uspace): LinuxCNC's check of the G-code did not run");
    None
}

/// rs274 runs one at a time: it keeps its tool table in a file under $HOME, and parallel runs
/// were seen to lose their tools.
static RS274: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// The INI that makes rs274 check arcs as strictly as GRBL: radii at both ends must agree
/// within 0.005 mm. Written into `dir`.
pub fn strict_ini(dir: &Path) -> PathBuf {
    let ini = dir.join("grbl.ini");
    std::fs::write(&ini, "[RS274NGC]\nCENTER_ARC_RADIUS_TOLERANCE_MM = 0.005\n").unwrap();
    ini
}

/// Run `rs274 -g [-i INI] -t TOOLS file out.canon` in `dir` (also its $HOME, where it keeps
/// its memory-mapped tool table, so no run sees another's tools): the canonical output. Panics
/// with rs274's messages when it rejects the file.
pub fn run(rs: &Path, dir: &Path, tools: &Path, ini: Option<&Path>, file: &Path) -> String {
    let _one_at_a_time = RS274.lock().unwrap_or_else(|e| e.into_inner());
    let canon = dir.join("out.canon");
    let mut cmd = Command::new(rs);
    // rs274 keeps a parameter file in its working folder and a memory-mapped tool table
    // in $HOME: both per run.
    cmd.current_dir(dir).env("HOME", dir);
    cmd.arg("-g");
    if let Some(ini) = ini {
        cmd.arg("-i").arg(ini);
    }
    let out = cmd
        .arg("-t")
        .arg(tools)
        .arg(file)
        .arg(&canon)
        .stdin(Stdio::null())
        .output()
        .expect("rs274 runs");
    assert!(
        out.status.success(),
        "rs274 rejected {}: {}{}",
        file.display(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    std::fs::read_to_string(&canon).unwrap()
}

/// The canonical calls of rs274's output, in order: each call's name and its numeric
/// arguments (`STRAIGHT_FEED(x, y, z, a, b, c)` → `("STRAIGHT_FEED", [x, y, z, a, b, c])`).
pub fn calls(canon: &str) -> Vec<(String, Vec<f64>)> {
    canon
        .lines()
        .filter_map(|line| {
            // "   12 N..... NAME(args)"
            let body = line.split_whitespace().nth(2)?;
            let start = line.find(body)?;
            let text = &line[start..];
            let open = text.find('(')?;
            let name = text[..open].to_string();
            let args = text[open + 1..]
                .trim_end()
                .trim_end_matches(')')
                .split(',')
                .filter_map(|a| a.trim().parse().ok())
                .collect();
            Some((name, args))
        })
        .collect()
}
