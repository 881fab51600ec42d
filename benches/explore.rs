//! Benchmarks of design-space exploration. Target: the corner-square grammar (a square gets a
//! square of its size at a corner) enumerated from one square to depth 3 in under 2 s. The
//! sweep target (200 runs of the Pattern I CNC example within 1.2× of one run × 200 / 2 on two
//! cores) is measured by command, see BENCHMARKS.md. Run with `cargo bench --bench explore`.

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

fn main() {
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
                &square,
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
