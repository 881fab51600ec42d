//! Benchmarks of making: toolpaths and G-code for a large layout, and the G-code writer alone.
//! Run with `cargo bench --bench gcode`.

use std::time::Instant;

use mgr::diag::SourceFile;
use mgr::eval::{run_source, Loader, Value};
use mgr::making::Making;
use mgr::toolpath::gcode::{self, Dialect};

fn best<T>(runs: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..runs {
        let t = Instant::now();
        let v = f();
        best = best.min(t.elapsed().as_secs_f64());
        last = Some(v);
    }
    (best, last.expect("at least one run"))
}

fn main() {
    // 100,000 segments of layout
    // (short separate segments, as a drawing made of many strokes).
    let src = r#"
let cells = for i in 0..250 { for j in 0..200 { segment((i * 1.2, j * 1.2), (i * 1.2 + 1, j * 1.2 + 1)) + segment((i * 1.2 + 1.1, j * 1.2), (i * 1.2 + 1.1, j * 1.2 + 1)) } }
let layout = sum(cells)
let stone = block(320mm, 260mm, 20mm)
carve(stone, [phase(1, "engrave", [engrave(layout, flat(0.5mm), 0.5mm)])])
"#;
    let file = SourceFile::new("bench.mgr", src);
    let (t, out) = best(3, || run_source(&file, Loader::default()));
    let Some(Value::Making(m)) = out.value else {
        panic!(
            "no job: {:?}",
            out.diagnostics
                .iter()
                .map(|d| d.render_plain())
                .collect::<String>()
        );
    };
    let Making::Job(tp) = m.as_ref() else {
        panic!("no job")
    };
    let (tw, text) = best(3, || gcode::write(tp, Dialect::LinuxCnc));
    println!(
        "100,000-segment layout → toolpath ({} moves) and G-code: program {:.1} ms + writing {:.1} ms = {:.1} ms",
        tp.move_count(),
        t * 1e3,
        tw * 1e3,
        (t + tw) * 1e3
    );
    // The writer alone on a million moves.
    let mut big = tp.clone();
    while big.move_count() < 1_000_000 {
        let b = big.blocks[0].clone();
        big.blocks.push(b);
    }
    let (tb, out) = best(3, || gcode::write(&big, Dialect::LinuxCnc));
    println!(
        "G-code writing: {} moves in {:.1} ms = {:.2} million moves/s ({} MB)",
        big.move_count(),
        tb * 1e3,
        big.move_count() as f64 / tb / 1e6,
        out[0].1.len() / 1_000_000
    );
    let _ = text;
}
