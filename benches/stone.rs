//! Benchmarks of the stone simulation: 10 m of engraving on a 300 × 300 mm block, and a
//! 100 × 100 mm pocket, both with a 2 mm flat tool at 0.1 mm. Run with
//! `cargo bench --bench stone`.

use std::time::Instant;

use glam::DVec3;
use mgr::diag::SourceFile;
use mgr::eval::{run_source, Loader, Value};
use mgr::making::Making;
use mgr::stone::sim::{simulate, SimOptions, SimReport};
use mgr::stone::Stone;
use mgr::toolpath::ir::{Block, Move, Stock, Tool, ToolKind, Toolpath};

const RES: f64 = 0.1;
const RUNS: usize = 5;

/// Best wall time of the simulation alone (a fresh block each run, made untimed).
fn best(tp: &Toolpath) -> (f64, SimReport, Stone) {
    best_on(tp, &|| {
        Stone::new(&tp.stock, RES, 4 << 30).expect("a stone")
    })
}

/// Best wall time of the simulation alone on fresh stones from `make`.
fn best_on(tp: &Toolpath, make: &dyn Fn() -> Stone) -> (f64, SimReport, Stone) {
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..RUNS {
        // One stone at a time, so that the peak memory is one job's.
        drop(last.take());
        let mut stone = make();
        let t = Instant::now();
        let report = simulate(&mut stone, tp, &SimOptions { progress: None }).expect("a run");
        best = best.min(t.elapsed().as_secs_f64());
        last = Some((report, stone));
    }
    let (report, stone) = last.expect("at least one run");
    (best, report, stone)
}

fn peak_memory() -> String {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmHWM:"))
                .map(|l| l["VmHWM:".len()..].trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into())
}

/// A 2 mm flat, ball and sharp 60° V-bit.
fn three_tools() -> [(&'static str, Tool); 3] {
    let v = ToolKind::V {
        angle: 60f64.to_radians(),
        tip: 0.0,
    };
    [
        ("2 mm flat", flat(2.0)),
        ("2 mm ball", tool(ToolKind::Ball, 2.0)),
        ("2 mm 60° V-bit", tool(v, 2.0)),
    ]
}

fn flat(d: f64) -> Tool {
    tool(ToolKind::Flat, d)
}

fn tool(kind: ToolKind, d: f64) -> Tool {
    Tool {
        number: None,
        kind,
        diameter: d,
        flute_length: 10.0,
        feed: 1000.0,
        plunge: 300.0,
        spindle: 18000.0,
    }
}

/// Strokes over the block, each over, down, along its points and up.
fn engraving(strokes: &[Vec<(f64, f64)>], depth: f64, tool: Tool) -> Toolpath {
    let safe = 5.0;
    let mut moves = Vec::new();
    for s in strokes {
        let (x0, y0) = s[0];
        moves.push(Move::Rapid(DVec3::new(x0, y0, safe)));
        moves.push(Move::Linear(DVec3::new(x0, y0, -depth)));
        for &(x, y) in &s[1..] {
            moves.push(Move::Linear(DVec3::new(x, y, -depth)));
        }
        let (x1, y1) = s[s.len() - 1];
        moves.push(Move::Rapid(DVec3::new(x1, y1, safe)));
    }
    Toolpath {
        stock: Stock::Block {
            width: 300.0,
            depth: 300.0,
            thickness: 20.0,
            material: "bench".into(),
        },
        tools: vec![tool],
        sheets: Vec::new(),
        safe_z: safe,
        blocks: vec![Block {
            phase: 1,
            phase_name: "engrave".into(),
            rule: "bench".into(),
            tool: 0,
            moves,
        }],
    }
}

fn stroke_length(strokes: &[Vec<(f64, f64)>]) -> f64 {
    strokes
        .iter()
        .flat_map(|s| s.windows(2))
        .map(|w| ((w[1].0 - w[0].0).powi(2) + (w[1].1 - w[0].1).powi(2)).sqrt())
        .sum()
}

fn report(name: &str, t: f64, tp: &Toolpath, r: &SimReport, stone: &Stone, target: f64) {
    println!(
        "{name}: {} moves, {:.0} mm³ removed, best of {RUNS}: {:.1} ms (target {:.0} ms: {}), stone {} columns, {:.1} MB",
        tp.move_count(),
        r.removed_volume,
        t * 1e3,
        target * 1e3,
        if t <= target { "met" } else { "MISSED" },
        stone.grid.len(),
        stone.memory_used() as f64 / 1e6,
    );
}

fn pocket_job(pattern: &str) -> Toolpath {
    let src = format!(
        r#"
let sq = polygon([(10, 10), (110, 10), (110, 110), (10, 110)])
let stone = block(120mm, 120mm, 10mm)
carve(stone, [phase(1, "pocket", [pocket(sq, flat(2mm), 1mm, stepover_ratio: 0.3, pattern: "{pattern}")])])
"#
    );
    let file = SourceFile::new("bench.mgr", src);
    let out = run_source(&file, Loader::default());
    let Some(Value::Making(m)) = out.value else {
        panic!(
            "no job: {}",
            out.diagnostics
                .iter()
                .map(|d| d.render_plain())
                .collect::<String>()
        );
    };
    let Making::Job(tp, _) = m.as_ref() else {
        panic!("no job")
    };
    tp.clone()
}

fn main() {
    println!(
        "stone simulation, {} threads, resolution {RES} mm",
        rayon::current_num_threads()
    );
    let t = Instant::now();
    let big = Stone::new(
        &Stock::Block {
            width: 300.0,
            depth: 300.0,
            thickness: 20.0,
            material: "bench".into(),
        },
        RES,
        4 << 30,
    )
    .expect("a stone");
    println!(
        "a fresh 300 × 300 mm stone ({} columns): {:.1} ms",
        big.grid.len(),
        t.elapsed().as_secs_f64() * 1e3
    );
    drop(big);

    // 10 m of straight lines: 34 lines of 294 mm across the block, 8.8 mm apart.
    let lines: Vec<Vec<(f64, f64)>> = (0..34)
        .map(|k| {
            let y = 4.0 + k as f64 * 8.8;
            vec![(3.0, y), (297.0, y)]
        })
        .collect();
    let tp = engraving(&lines, 1.0, flat(2.0));
    let (t, r, stone) = best(&tp);
    report(
        &format!(
            "engraving {:.1} m of straight lines",
            stroke_length(&lines) / 1e3
        ),
        t,
        &tp,
        &r,
        &stone,
        2.0,
    );
    // Reading it back: a section, the islands (35 strips), levels; and the exports.
    let timed = |name: &str, f: &mut dyn FnMut() -> String| {
        let t = Instant::now();
        let what = f();
        println!(
            "  {name}: {what}, {:.1} ms",
            t.elapsed().as_secs_f64() * 1e3
        );
    };
    timed("section at 0.5 mm", &mut || {
        format!(
            "{} elements",
            mgr::stone::read::section(&stone, -0.5).element_count()
        )
    });
    timed("islands at 0.5 mm", &mut || {
        format!("{} islands", mgr::stone::read::islands(&stone, -0.5).len())
    });
    timed("levels", &mut || {
        format!("{} levels", mgr::stone::read::levels(&stone).len())
    });
    timed("binary STL", &mut || {
        format!("{} bytes", mgr::stone::export::stl(&stone).len())
    });
    timed("height map .npy", &mut || {
        format!("{} bytes", mgr::stone::export::npy_height_map(&stone).len())
    });
    timed("shaded 3-D view PNG (800 px)", &mut || {
        let png = mgr::stone::view::shaded_png(&stone, DVec3::new(-0.45, -1.0, 0.6), 800);
        format!("{} bytes", png.map(|p| p.len()).unwrap_or(0))
    });
    timed("hillshade PNG", &mut || {
        let png = mgr::stone::export::hillshade_png(&stone, &Default::default());
        format!("{} bytes", png.map(|p| p.len()).unwrap_or(0))
    });
    drop(stone);

    // 10 m as short strokes of 0.5 mm segments in every direction (as a drawing is made):
    // 2000 wavy strokes of 5 mm.
    let mut strokes = Vec::new();
    for i in 0..50 {
        for j in 0..40 {
            let (x0, y0) = (5.0 + i as f64 * 5.8, 5.0 + j as f64 * 7.2);
            let a = (i * 40 + j) as f64 * 0.7;
            let (dx, dy) = (a.cos(), a.sin());
            let s: Vec<(f64, f64)> = (0..=10)
                .map(|k| {
                    let u = k as f64 * 0.5;
                    let wave = 0.3 * (u * 2.0).sin();
                    (x0 + dx * u - dy * wave, y0 + dy * u + dx * wave)
                })
                .collect();
            strokes.push(s);
        }
    }
    // The same with a ball and a V-bit: every column's depth computed, not only a flat bottom.
    for (name, t) in three_tools() {
        let tp = engraving(&strokes, 1.0, t);
        let (t, r, stone) = best(&tp);
        report(
            &format!(
                "engraving {:.1} m of short segments, {name}",
                stroke_length(&strokes) / 1e3
            ),
            t,
            &tp,
            &r,
            &stone,
            2.0,
        );
    }

    for pattern in ["offset", "zigzag"] {
        let tp = pocket_job(pattern);
        let (t, r, stone) = best(&tp);
        report(
            &format!("100 × 100 mm pocket ({pattern}), 30 % stepover"),
            t,
            &tp,
            &r,
            &stone,
            3.0,
        );
        // The pocket is cleared to its depth (a check that the benchmark cut what it should).
        let expect = 100.0 * 100.0 - (4.0 - std::f64::consts::PI) * 1.0;
        assert!(
            (r.removed_volume - expect).abs() / expect < 0.01,
            "pocket removed {} mm³, expected about {expect}",
            r.removed_volume
        );
    }
    curved_stones();
    println!("peak memory (VmHWM): {}", peak_memory());
}

/// Engraving along the normals of a curved stone (`stone::posed`): 10 m of circles about the
/// top of a dome of radius 100 mm (its development 314 mm square, 9.9 million columns), and the
/// same moves on a flat archstone's development against the flat simulation.
fn curved_stones() {
    use mgr::place::{Archstone, Hemisphere, Surface};
    use std::sync::Arc;
    // Twenty circles about the top, 7.5 mm apart, as 0.5 mm chords.
    let circles: Vec<Vec<(f64, f64)>> = (1..=20)
        .map(|k| {
            let r = 7.5 * k as f64;
            let n = (std::f64::consts::TAU * r / 0.5).ceil() as usize;
            (0..=n)
                .map(|i| {
                    let a = std::f64::consts::TAU * i as f64 / n as f64;
                    (r * a.cos(), r * a.sin())
                })
                .collect()
        })
        .collect();
    let dome = Arc::new(Surface::Hemisphere(Hemisphere { radius: 100.0 }));
    for (name, t) in three_tools() {
        let tp = engraving(&circles, 1.0, t);
        let (best, r, stone) = best_on(&tp, &|| {
            Stone::developed(dome.clone(), 20.0, RES, 4 << 30).expect("a stone")
        });
        report(
            &format!(
                "dome of radius 100 mm, {:.1} m of circles along the normals, {name}",
                stroke_length(&circles) / 1e3
            ),
            best,
            &tp,
            &r,
            &stone,
            4.0,
        );
    }
    // The flat archstone: the posed simulation of the straight lines above, against `sim`.
    let lines: Vec<Vec<(f64, f64)>> = (0..34)
        .map(|k| {
            let y = 4.0 + k as f64 * 8.8;
            vec![(-147.0, y), (147.0, y)]
        })
        .collect();
    let tp = engraving(&lines, 1.0, flat(2.0));
    let tile = Arc::new(Surface::Archstone(Archstone::square(300.0)));
    let mut stone = Stone::developed(tile, 20.0, RES, 4 << 30).expect("a stone");
    let t = Instant::now();
    let r = simulate(&mut stone, &tp, &SimOptions { progress: None }).expect("a run");
    report(
        "a flat archstone along its normal, the 10 m of straight lines (one run)",
        t.elapsed().as_secs_f64(),
        &tp,
        &r,
        &stone,
        2.0,
    );
}
