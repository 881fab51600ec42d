//! Benchmarks of design-space exploration. Targets: the corner-square grammar (a square gets a
//! square of its size at a corner) enumerated from one square to depth 3 in under 2 s; a sweep
//! of the Pattern I CNC example at 0.25 mm on two jobs within 1.2× of (one run × runs / 2),
//! the one run made with the same outputs as the sweep's (`--emit thumb`: the stone's picture
//! and the metrics). The sweep has 200 runs; this one has 20 (about a minute per 20
//! on two cores), `MGR_BENCH_SWEEP_RUNS=200` for the full count. Run with
//! `cargo bench --bench explore`.

use std::path::Path;
use std::process::Command;
use std::sync::Arc;
use std::time::Instant;

use glam::DVec2;
use mgr::eval::rule_value::Rule;
use mgr::rules::Group;
use mgr::shape::{Element, Shape};

fn square_at(x: f64, y: f64) -> Vec<Element> {
    let p = [
        DVec2::new(x, y),
        DVec2::new(x + 1.0, y),
        DVec2::new(x + 1.0, y + 1.0),
        DVec2::new(x, y + 1.0),
    ];
    (0..4)
        .map(|i| Element::segment(p[i], p[(i + 1) % 4]))
        .collect()
}

/// The Pattern I CNC example at 0.25 mm with a parameter `k` of `runs` values that the
/// program does not read, so every run of the sweep does the same work as the single run.
fn sweep_program(dir: &Path, runs: usize) -> std::path::PathBuf {
    let _ = std::fs::remove_dir_all(dir);
    std::fs::create_dir_all(dir).expect("bench folder");
    std::fs::copy(
        "examples/pattern-1-2-process-a.mgr",
        dir.join("pattern-1-2-process-a.mgr"),
    )
    .expect("copies the layout");
    let text = std::fs::read_to_string("examples/cnc-pattern-1.mgr").expect("reads the example");
    assert_eq!(
        text.matches("resolution: 0.2mm").count(),
        2,
        "the carving's and the simulation's"
    );
    let program = format!(
        "param k = 0 in 0..{runs} step 1\n{}",
        text.replace("resolution: 0.2mm", "resolution: 0.25mm")
    );
    let path = dir.join("cnc-pattern-1-sweep.mgr");
    std::fs::write(&path, program).expect("writes the program");
    path
}

fn load() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|l| l.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into())
}

/// The CPU seconds (user and system) of this process's waited-for children and their own
/// children, from /proc/self/stat (Linux; 0 elsewhere).
fn children_cpu() -> f64 {
    let ticks = Command::new("getconf")
        .arg("CLK_TCK")
        .output()
        .ok()
        .and_then(|o| {
            String::from_utf8_lossy(&o.stdout)
                .trim()
                .parse::<f64>()
                .ok()
        })
        .unwrap_or(100.0);
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // The fields after the command's closing parenthesis, from the state (field 3 of the
    // line): cutime and cstime are fields 16 and 17.
    let fields: Vec<&str> = stat
        .rsplit_once(')')
        .map(|(_, rest)| rest.split_whitespace().collect())
        .unwrap_or_default();
    let field = |n: usize| {
        fields
            .get(n - 3)
            .and_then(|f| f.parse::<f64>().ok())
            .unwrap_or(0.0)
    };
    (field(16) + field(17)) / ticks
}

/// Wall and CPU seconds of a command that must succeed.
fn timed(cmd: &mut Command) -> (f64, f64) {
    let cpu = children_cpu();
    let start = Instant::now();
    let out = cmd.output().expect("mgr starts");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    (start.elapsed().as_secs_f64(), children_cpu() - cpu)
}

fn median(mut v: Vec<(f64, f64)>) -> (f64, f64) {
    v.sort_by(|a, b| a.0.total_cmp(&b.0));
    v[v.len() / 2]
}

const STONE: &str = "cnc-pattern-1-stone";

fn bench_sweep() {
    let exe = env!("CARGO_BIN_EXE_mgr");
    let runs: usize = std::env::var("MGR_BENCH_SWEEP_RUNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(20);
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("bench-explore");
    let program = sweep_program(&dir, runs);
    println!("load average before the sweep: {}", load());
    let single = |threads: usize, emit: &[&str]| {
        let times = (0..3)
            .map(|_| {
                timed(
                    Command::new(exe)
                        .arg("run")
                        .arg(&program)
                        .arg("--out")
                        .arg(dir.join("single"))
                        .args(["--set", "k=0"])
                        .args(emit)
                        .env("RAYON_NUM_THREADS", threads.to_string()),
                )
            })
            .collect();
        median(times)
    };
    let thumb = format!("--thumbnail={STONE}");
    let (one_thread, one_cpu) = single(1, &[thumb.as_str()]);
    let (two_threads, _) = single(2, &[thumb.as_str()]);
    let (everything, everything_cpu) = single(2, &[]);
    println!(
        "one run (median of 3): --thumbnail, 1 thread {one_thread:.2} s ({one_cpu:.2} s CPU); 2 threads {two_threads:.2} s; every file, 2 threads {everything:.2} s ({everything_cpu:.2} s CPU)"
    );
    let (sweep, sweep_cpu) = timed(
        Command::new(exe)
            .arg("explore")
            .arg(&program)
            .arg("--out")
            .arg(dir.join("sweep"))
            .args(["--jobs", "2", "--emit", "thumb", "--sheet", STONE]),
    );
    for (what, t) in [("1 thread", one_thread), ("2 threads", two_threads)] {
        let ideal = t * runs as f64 / 2.0;
        println!(
            "sweep of {runs} runs, --jobs 2 --emit thumb: {sweep:.1} s; ideal from one run on {what} {ideal:.1} s: {:.2}x",
            sweep / ideal
        );
    }
    // On a machine other work shares, the wall ratio also measures that work; the CPU ratio is
    // what the sweep itself costs beyond its runs (process starts, records, the database, the
    // sheet and the page).
    println!(
        "sweep CPU {sweep_cpu:.1} s against {runs} x one run's {one_cpu:.2} s: {:.2}x",
        sweep_cpu / (one_cpu * runs as f64)
    );
    println!("load average after the sweep: {}", load());
}

fn main() {
    bench_sweep();
    let square = Shape::from_elements(square_at(0.0, 0.0));
    let mut rhs = square_at(0.0, 0.0);
    rhs.extend(square_at(1.0, 1.0));
    let rule = Rule {
        name: "corner".into(),
        lhs: Arc::new(square.clone()),
        rhs: Arc::new(Shape::from_elements(rhs)),
        group: Group::default(),
        span: mgr::diag::Span::default(),
        file: mgr::diag::SourceFile::new("bench.mgr", ""),
        parallel: false,
        planes: None,
    };
    println!("threads: {}", rayon::current_num_threads());
    for depth in [3, 4] {
        let runs = if depth == 3 { 10 } else { 3 };
        let mut times = Vec::new();
        let mut counts = Vec::new();
        for _ in 0..runs {
            let start = Instant::now();
            let lang = mgr::explore::derive::enumerate(
                &mgr::eval::design::Design::Lines(std::sync::Arc::new(square.clone())),
                std::slice::from_ref(&rule),
                depth,
                100_000,
            )
            .expect("enumerates");
            times.push(start.elapsed().as_secs_f64());
            counts = lang.counts;
        }
        times.sort_by(f64::total_cmp);
        println!(
            "corner squares to depth {depth}: designs per depth {counts:?}   best {:>8.1} ms   median {:>8.1} ms",
            times[0] * 1e3,
            times[times.len() / 2] * 1e3
        );
    }
}
