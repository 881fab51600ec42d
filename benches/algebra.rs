//! Benchmarks of the shape algebra: reduction to maximal form, sum and difference.
//!
//! A plain harness (no framework): each case runs a few times and prints the best and median
//! wall time. Run with `cargo bench --bench algebra`.

use std::time::{Duration, Instant};

use glam::DVec2;
use mgr::shape::{Element, Shape};

fn time<T>(name: &str, runs: usize, mut f: impl FnMut() -> T) {
    let mut times: Vec<Duration> = Vec::with_capacity(runs);
    for _ in 0..runs {
        let start = Instant::now();
        std::hint::black_box(f());
        times.push(start.elapsed());
    }
    times.sort();
    println!(
        "{name:<58} best {:>9.1} ms   median {:>9.1} ms",
        times[0].as_secs_f64() * 1e3,
        times[runs / 2].as_secs_f64() * 1e3
    );
}

/// A deterministic generator, so every run measures the same input.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
}

/// `n` segments on `carriers` lines through a 1000 mm square, many overlapping and collinear.
fn segments(n: usize, carriers: usize, seed: u64) -> Vec<Element> {
    let mut rng = Lcg(seed);
    let lines: Vec<(DVec2, DVec2)> = (0..carriers)
        .map(|_| {
            let angle = rng.next() * std::f64::consts::PI;
            let p = DVec2::new(rng.next() * 1000.0, rng.next() * 1000.0);
            (p, DVec2::new(angle.cos(), angle.sin()))
        })
        .collect();
    (0..n)
        .map(|i| {
            let (p, d) = lines[i % carriers];
            let t = rng.next() * 1000.0 - 500.0;
            let len = 1.0 + rng.next() * 20.0;
            Element::segment(p + t * d, p + (t + len) * d)
        })
        .collect()
}

fn main() {
    let million = segments(1_000_000, 10_000, 1);
    time("reduce 1,000,000 segments on 10,000 carriers", 5, || {
        Shape::from_elements(million.iter().cloned())
    });
    let a = Shape::from_elements(segments(100_000, 2_000, 2));
    let b = Shape::from_elements(segments(100_000, 2_000, 3));
    println!(
        "(operands: {} and {} maximal segments)",
        a.element_count(),
        b.element_count()
    );
    time("sum of two 100,000-segment shapes", 5, || a.sum(&b));
    time("difference of two 100,000-segment shapes", 5, || {
        a.difference(&b)
    });
    let shared = Shape::from_elements(
        segments(100_000, 2_000, 2)
            .into_iter()
            .chain(segments(100_000, 2_000, 3)),
    );
    time("difference, operands sharing their carriers", 5, || {
        shared.difference(&a)
    });
}
