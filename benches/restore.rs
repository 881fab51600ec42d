//! Benchmark of restoration: a 200 × 200 mm stone at 0.1 mm (4 million columns), a six-fold
//! grid V-engraved on it, simulated into a height map and restored (the restored program run
//! and simulated twice inside, the simulator in the loop). Target: under a minute on 2 cores.
//! Run with `cargo bench --bench restore`.

use std::time::Instant;

use mgr::diag::SourceFile;
use mgr::eval::{run_source, Loader, Value};
use mgr::making::Making;
use mgr::restore::input::HeightMap;
use mgr::stone::sim::{simulate, SimOptions};
use mgr::stone::Stone;

const PROGRAM: &str = r#"
let layout = grid((100, 100), 40mm, 6)
let stone = block(200mm, 200mm, 20mm, "MDF")
let job = carve(stone, [phase(1, "V-engrave the grid", [engrave(layout, vbit(60deg, 8mm), 4mm)])])
emit job as "job"
"#;

fn main() {
    let out = run_source(&SourceFile::new("bench.mgr", PROGRAM), Loader::default());
    let job = out
        .emits
        .iter()
        .find_map(|e| match &e.value {
            Value::Making(m) => match m.as_ref() {
                Making::Job(tp, _) => Some(tp.clone()),
                _ => None,
            },
            _ => None,
        })
        .expect("the program makes a job");
    let memory = mgr::memory::limit() as u64;
    let start = Instant::now();
    let mut stone = Stone::new(&job.stock, 0.1, memory).expect("a stone");
    simulate(&mut stone, &job, &SimOptions::quiet()).expect("the job simulates");
    let seen = HeightMap::of_stone(&stone, "MDF");
    drop(stone);
    println!(
        "{:<58} {:>9.1} s",
        "simulate the original, 200 x 200 mm at 0.1 mm",
        start.elapsed().as_secs_f64()
    );
    let start = Instant::now();
    let r = mgr::eval::restored::restore(seen, "the bench", memory).expect("restores");
    println!(
        "{:<58} {:>9.1} s",
        format!("restore it ({} simulations inside)", r.simulations),
        start.elapsed().as_secs_f64()
    );
    println!("{}", r.deviation.line());
    for c in &r.changes {
        println!("fitted: {}", c.describe());
    }
}
