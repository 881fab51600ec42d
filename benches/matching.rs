//! Benchmarks of emergent subshape matching: squares in an N×N grid of 2(N+1) maximal lines
//! under similarity with reflections, on every core rayon finds (set `RAYON_NUM_THREADS` to
//! compare). Targets: N = 40 in ≤ 30 ms, N = 100 in ≤ 0.4 s on 2 cores. Run with
//! `cargo bench --bench matching`.

use std::time::Instant;

use glam::DVec2;
use mgr::rules::{find_matches, Group};
use mgr::shape::{Element, Shape};

fn grid(n: usize) -> Shape {
    let n_f = n as f64;
    let mut es = Vec::new();
    for i in 0..=n {
        let k = i as f64;
        es.push(Element::segment(DVec2::new(0.0, k), DVec2::new(n_f, k)));
        es.push(Element::segment(DVec2::new(k, 0.0), DVec2::new(k, n_f)));
    }
    Shape::from_elements(es)
}

fn main() {
    let p = [
        DVec2::new(0.0, 0.0),
        DVec2::new(1.0, 0.0),
        DVec2::new(1.0, 1.0),
        DVec2::new(0.0, 1.0),
    ];
    let square = Shape::from_elements((0..4).map(|i| Element::segment(p[i], p[(i + 1) % 4])));
    println!("threads: {}", rayon::current_num_threads());
    for (n, runs) in [(10, 10), (40, 15), (100, 5)] {
        let design = grid(n);
        let mut best = f64::INFINITY;
        let mut times = Vec::new();
        let mut subshapes = 0;
        let mut transforms = 0;
        for _ in 0..runs {
            let start = Instant::now();
            let m = find_matches(&square, &design, &Group::default()).expect("determinate");
            let t = start.elapsed().as_secs_f64();
            subshapes = m.subshapes;
            transforms = m.transforms.len();
            best = best.min(t);
            times.push(t);
        }
        times.sort_by(f64::total_cmp);
        println!(
            "squares in a {n}×{n} grid: {subshapes} subshapes, {transforms} transformations   best {:>8.1} ms   median {:>8.1} ms",
            best * 1e3,
            times[runs / 2] * 1e3
        );
    }
}
