//! Benchmarks of the plane algebra (U22): unions that fuse and touch, products and differences
//! with arcs, a region's loops and parts, and plane rules matched in fields of regions.
//!
//! A plain harness (no framework): each case runs a few times and prints the best and median
//! wall time. Run with `cargo bench --bench regions`.

use std::f64::consts::PI;
use std::time::{Duration, Instant};

use glam::DVec2;
use mgr::rules::{find_plane_matches, Group, GroupKind};
use mgr::shape::element::rectangle;
use mgr::shape::region::Region;
use mgr::shape::{Element, Geometry, Shape};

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

/// An eight-pointed star about `c`, as a region.
fn star(c: DVec2) -> Region {
    let pts: Vec<DVec2> = (0..16)
        .map(|k| {
            let a = k as f64 * PI / 8.0;
            let r = if k % 2 == 0 { 1.0 } else { 0.55 };
            c + r * DVec2::new(a.cos(), a.sin())
        })
        .collect();
    Region::fill(&Shape::from_elements(
        (0..16).map(|k| Element::segment(pts[k], pts[(k + 1) % 16])),
    ))
}

/// A unit square at `lo` with a labelled point at its centre.
fn marked_cell(lo: DVec2) -> Region {
    let cell = Region::fill(&Shape::from_elements(rectangle(lo, lo + DVec2::ONE)));
    let mark = Element::labelled(Geometry::Point(lo + DVec2::splat(0.5)), "o");
    cell.with_marks(&Shape::from_elements([mark]))
        .unwrap_or(cell)
}

fn disc(c: DVec2, r: f64) -> Region {
    Region::fill(&Shape::from_elements([Element::circle(c, r)]))
}

fn main() {
    let grid = |n: usize| -> Vec<DVec2> {
        (0..n * n)
            .map(|k| DVec2::new(2.0 * (k / n) as f64, 2.0 * (k % n) as f64))
            .collect()
    };
    let stars: Vec<Region> = grid(4).into_iter().map(star).collect();
    time("union of 16 stars touching at their points", 5, || {
        stars.iter().fold(Region::empty(), |a, s| a.sum(s))
    });
    let squares: Vec<Region> = grid(6)
        .into_iter()
        .map(|c| Region::fill(&Shape::from_elements(rectangle(c, c + DVec2::splat(2.0)))))
        .collect();
    time(
        "union of 36 squares sharing their sides (one square)",
        5,
        || squares.iter().fold(Region::empty(), |a, s| a.sum(s)),
    );
    let discs: Vec<Region> = grid(5).into_iter().map(|c| disc(c, 1.3)).collect();
    let field = discs.iter().fold(Region::empty(), |a, s| a.sum(s));
    let plate = Region::fill(&Shape::from_elements(rectangle(
        DVec2::splat(1.0),
        DVec2::splat(7.0),
    )));
    time("union of 25 overlapping discs", 5, || {
        discs.iter().fold(Region::empty(), |a, s| a.sum(s))
    });
    time("product of the 25 discs' union and a square", 5, || {
        field.product(&plate)
    });
    time("difference of a square and the 25 discs' union", 5, || {
        plate.difference(&field)
    });
    let union = stars.iter().fold(Region::empty(), |a, s| a.sum(s));
    time("loops and parts of the 16 stars' union", 5, || {
        (union.loops().len(), union.parts().len())
    });
    let iso = Group {
        kind: GroupKind::Isometry,
        reflections: true,
        scale: None,
    };
    let cell = marked_cell(DVec2::ZERO);
    for n in [4, 8] {
        let field = grid(n)
            .into_iter()
            .fold(Region::empty(), |a, c| a.sum(&marked_cell(c)));
        let m = find_plane_matches(&cell, &field, &iso).map(|m| m.subshapes);
        time(
            &format!(
                "a marked unit square in a field of {} ({m:?} subshapes)",
                n * n
            ),
            3,
            || find_plane_matches(&cell, &field, &iso),
        );
    }
}
