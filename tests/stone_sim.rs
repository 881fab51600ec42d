//! The stone simulation against formulas: grooves, cusps, ridges, pocket corners, necks, arcs,
//! ramps, and the parallel run against the sequential one.

use std::f64::consts::PI;

use glam::{DVec2, DVec3};
use mgr::stone::sim::{
    simulate, simulate_blocks, simulate_blocks_sequential, SimOptions, SimReport,
};
use mgr::stone::Stone;
use mgr::toolpath::ir::{Block, Move, Stock, Tool, ToolKind, Toolpath};

const SAFE: f64 = 5.0;

fn stock(w: f64, d: f64, t: f64) -> Stock {
    Stock::Block {
        width: w,
        depth: d,
        thickness: t,
        material: "test".into(),
    }
}

fn tool(kind: ToolKind, d: f64) -> Tool {
    Tool {
        number: None,
        kind,
        diameter: d,
        flute_length: 20.0,
        feed: 1000.0,
        plunge: 300.0,
        spindle: 18000.0,
    }
}

fn flat(d: f64) -> Tool {
    tool(ToolKind::Flat, d)
}

fn vbit(deg: f64, tip: f64, d: f64) -> Tool {
    tool(
        ToolKind::V {
            angle: deg.to_radians(),
            tip,
        },
        d,
    )
}

fn job(stock: Stock, tools: Vec<Tool>, blocks: Vec<Vec<Move>>) -> Toolpath {
    Toolpath {
        stock,
        tools,
        sheets: Vec::new(),
        safe_z: SAFE,
        blocks: blocks
            .into_iter()
            .enumerate()
            .map(|(i, moves)| Block {
                phase: 1,
                phase_name: "test".into(),
                rule: format!("block {i}"),
                tool: 0,
                moves,
            })
            .collect(),
    }
}

fn p3(x: f64, y: f64, z: f64) -> DVec3 {
    DVec3::new(x, y, z)
}

/// Over, down, along the points at z, and up.
fn path(points: &[(f64, f64)], z: f64) -> Vec<Move> {
    let mut m = Vec::new();
    let (x0, y0) = points[0];
    m.push(Move::Rapid(p3(x0, y0, SAFE)));
    m.push(Move::Linear(p3(x0, y0, z)));
    for &(x, y) in &points[1..] {
        m.push(Move::Linear(p3(x, y, z)));
    }
    let (x1, y1) = points[points.len() - 1];
    m.push(Move::Rapid(p3(x1, y1, SAFE)));
    m
}

fn quiet() -> SimOptions {
    SimOptions { progress: None }
}

fn run(tp: &Toolpath, res: f64) -> (Stone, SimReport) {
    let mut stone = Stone::new(&tp.stock, res, 1 << 30).unwrap();
    let report = simulate(&mut stone, tp, &quiet()).unwrap();
    (stone, report)
}

fn top(stone: &Stone, ix: usize, iy: usize) -> f64 {
    stone.top_z(ix, iy).map_or(f64::NEG_INFINITY, |z| z as f64)
}

/// Index of the column whose centre is nearest `x` (along one axis).
fn col(stone: &Stone, x: f64) -> usize {
    ((x - stone.grid.origin.x) / stone.grid.res - 0.5).round() as usize
}

fn max_diff(a: &Stone, b: &Stone) -> f64 {
    let mut m = 0.0f64;
    for iy in 0..a.grid.ny {
        for ix in 0..a.grid.nx {
            m = m.max((top(a, ix, iy) - top(b, ix, iy)).abs());
        }
    }
    m
}

/// Columns whose tops differ by more than `tol`.
fn differing(a: &Stone, b: &Stone, tol: f64) -> usize {
    let mut n = 0;
    for iy in 0..a.grid.ny {
        for ix in 0..a.grid.nx {
            if (top(a, ix, iy) - top(b, ix, iy)).abs() > tol {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn a_flat_groove_has_the_tools_width_and_volume() {
    let (w, d, l, res) = (2.0, 1.0, 10.0, 0.05);
    let tp = job(
        stock(20.0, 10.0, 5.0),
        vec![flat(w)],
        vec![path(&[(5.0, 5.0), (5.0 + l, 5.0)], -d)],
    );
    let (stone, report) = run(&tp, res);
    let ix = col(&stone, 10.0);
    let cut = (0..stone.grid.ny)
        .filter(|&iy| top(&stone, ix, iy) < -0.5)
        .count();
    let width = cut as f64 * res;
    assert!((width - w).abs() <= 2.0 * res, "width {width}");
    let expect = w * d * l + PI * (w / 2.0).powi(2) * d;
    let rel = (report.removed_volume - expect).abs() / expect;
    assert!(rel < 0.02, "volume {} vs {expect}", report.removed_volume);
    assert!((stone.removed_volume() - report.removed_volume).abs() < 1e-6);
    // Flat bottom at exactly the depth.
    assert_eq!(top(&stone, ix, col(&stone, 5.0)), -d);
    assert_eq!(report.moves, 4);
    assert!(report.rapid_cuts.is_empty(), "{:?}", report.rapid_cuts);
}

#[test]
fn v_grooves_have_the_vs_width_and_section() {
    let res = 0.05;
    for (deg, tip) in [(60.0, 0.0), (90.0, 0.0), (60.0, 0.4), (90.0, 0.3)] {
        let d = 1.0;
        let t = vbit(deg, tip, 6.0);
        let tp = job(
            stock(20.0, 10.0, 5.0),
            vec![t],
            vec![path(&[(3.0, 5.0), (17.0, 5.0)], -d)],
        );
        let (stone, _) = run(&tp, res);
        let ix = col(&stone, 10.0);
        let half = (deg.to_radians() / 2.0).tan();
        let expect_w = 2.0 * d * half + tip;
        let cut = (0..stone.grid.ny)
            .filter(|&iy| top(&stone, ix, iy) < -1e-4)
            .count();
        let width = cut as f64 * res;
        assert!(
            (width - expect_w).abs() <= 2.0 * res,
            "{deg}° tip {tip}: width {width} vs {expect_w}"
        );
        // The section: exact at the columns' centres.
        for iy in 0..stone.grid.ny {
            let y = stone.grid.center(ix, iy).y;
            let off = (y - 5.0).abs();
            let expect = (-d + (off - tip / 2.0).max(0.0) / half).min(0.0);
            let got = top(&stone, ix, iy);
            assert!(
                (got - expect).abs() < 1e-4,
                "{deg}° tip {tip} at y {y}: {got} vs {expect}"
            );
        }
    }
}

#[test]
fn ball_passes_leave_cusps_of_the_formulas_height() {
    let (dia, s, z, res) = (4.0, 1.0, -1.5, 0.05);
    let r = dia / 2.0;
    // Passes at y = 3.025 + k: the midpoints between them are column centres.
    let ys: Vec<f64> = (0..5).map(|k| 3.025 + k as f64 * s).collect();
    let blocks = ys
        .iter()
        .map(|&y| path(&[(2.0, y), (14.0, y)], z))
        .collect();
    let tp = job(
        stock(16.0, 10.0, 5.0),
        vec![tool(ToolKind::Ball, dia)],
        blocks,
    );
    let (stone, _) = run(&tp, res);
    let ix = col(&stone, 8.0);
    let cusp = r - (r * r - (s / 2.0).powi(2)).sqrt();
    for w in ys.windows(2) {
        let (a, b) = (col(&stone, w[0]), col(&stone, w[1]));
        let highest = (a..=b)
            .map(|iy| top(&stone, ix, iy))
            .fold(f64::NEG_INFINITY, f64::max);
        let got = highest - z;
        assert!(
            (got - cusp).abs() < (res / 2.0).min(0.01),
            "cusp {got} vs {cusp}"
        );
        // The bottom of each pass is at the pass's depth.
        assert!((top(&stone, ix, a) - z).abs() < 1e-5);
    }
}

#[test]
fn flat_passes_wider_apart_than_the_tool_leave_ridges() {
    let (w, s, res) = (2.0, 3.0, 0.05);
    let ys: Vec<f64> = (0..4).map(|k| 2.0 + k as f64 * s).collect();
    let blocks = ys
        .iter()
        .map(|&y| path(&[(2.0, y), (14.0, y)], -1.0))
        .collect();
    let tp = job(stock(16.0, 14.0, 5.0), vec![flat(w)], blocks);
    let (stone, _) = run(&tp, res);
    let ix = col(&stone, 8.0);
    for pair in ys.windows(2) {
        let (a, b) = (col(&stone, pair[0]), col(&stone, pair[1]));
        let ridge = (a..=b).filter(|&iy| top(&stone, ix, iy) == 0.0).count();
        let width = ridge as f64 * res;
        assert!(
            (width - (s - w)).abs() <= 2.0 * res,
            "ridge {width} vs {}",
            s - w
        );
    }
}

/// A square pocket `[lo, hi]²` with a flat tool of diameter `dia`: rings inward from the inset
/// square, the tool staying down between them.
fn square_pocket(lo: (f64, f64), hi: (f64, f64), dia: f64, step: f64, z: f64) -> Vec<Move> {
    let r = dia / 2.0;
    let mut inset = r;
    let mut pts = Vec::new();
    loop {
        let (x0, y0, x1, y1) = (lo.0 + inset, lo.1 + inset, hi.0 - inset, hi.1 - inset);
        if x0 > x1 || y0 > y1 {
            break;
        }
        pts.extend([(x0, y0), (x1, y0), (x1, y1), (x0, y1), (x0, y0)]);
        inset += step;
    }
    // The centre, for the last uncovered bit.
    pts.push(((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0));
    path(&pts, z)
}

#[test]
fn a_square_pockets_corners_keep_the_tools_rounding() {
    let (dia, res) = (2.0, 0.025);
    let r = dia / 2.0;
    let tp = job(
        stock(12.0, 12.0, 5.0),
        vec![flat(dia)],
        vec![square_pocket((1.0, 1.0), (11.0, 11.0), dia, 0.8, -1.0)],
    );
    let (stone, _) = run(&tp, res);
    let g = stone.grid;
    let expect = (1.0 - PI / 4.0) * r * r;
    // Tolerance: half a column along the quarter circle's length. A square corner (r² kept)
    // or a cut-away one (nothing kept) is well outside it.
    let tol = 0.5 * (PI / 2.0 * r) * res;
    assert!(tol < (r * r - expect) / 1.5);
    let corners = [
        ((1.0, 2.0), (1.0, 2.0)),
        ((10.0, 11.0), (1.0, 2.0)),
        ((10.0, 11.0), (10.0, 11.0)),
        ((1.0, 2.0), (10.0, 11.0)),
    ];
    for ((x0, x1), (y0, y1)) in corners {
        let mut kept = 0usize;
        for iy in g.rows_between_y(y0, y1) {
            for ix in g.columns_between_x(x0, x1) {
                if top(&stone, ix, iy) == 0.0 {
                    kept += 1;
                }
            }
        }
        let area = kept as f64 * g.cell_area();
        assert!(
            (area - expect).abs() < tol,
            "corner at ({x0}, {y0}) keeps {area} mm², expected {expect} ± {tol}"
        );
    }
    // Everything else inside is cut to the depth, everything outside is left.
    for iy in 0..g.ny {
        for ix in 0..g.nx {
            let c = g.center(ix, iy);
            let inside = (1.0..=11.0).contains(&c.x) && (1.0..=11.0).contains(&c.y);
            let z = top(&stone, ix, iy);
            if !inside {
                assert_eq!(z, 0.0, "outside at {c}");
            } else if (2.0..=10.0).contains(&c.x) || (2.0..=10.0).contains(&c.y) {
                assert_eq!(z, -1.0, "inside at {c}");
            }
        }
    }
}

#[test]
fn a_neck_narrower_than_the_tool_stays_uncut() {
    let (dia, res) = (2.0, 0.05);
    // Two pockets 0.8 mm apart: the tool (2 mm) cannot enter the neck between them.
    let tp = job(
        stock(14.0, 8.0, 5.0),
        vec![flat(dia)],
        vec![
            square_pocket((1.0, 1.0), (6.0, 6.0), dia, 0.7, -1.0),
            square_pocket((6.8, 1.0), (11.8, 6.0), dia, 0.7, -1.0),
        ],
    );
    let (stone, _) = run(&tp, res);
    let g = stone.grid;
    let neck = g.columns_between_x(6.0 + 1e-9, 6.8 - 1e-9);
    assert!(neck.len() >= 10);
    for iy in 0..g.ny {
        for ix in neck.clone() {
            assert_eq!(top(&stone, ix, iy), 0.0, "neck cut at {}", g.center(ix, iy));
        }
    }
    // The pockets reach their walls on each side.
    for iy in g.rows_between_y(2.0, 5.0) {
        assert_eq!(top(&stone, col(&stone, 5.95), iy), -1.0);
        assert_eq!(top(&stone, col(&stone, 6.85), iy), -1.0);
    }
}

#[test]
fn a_full_circle_cuts_the_annulus() {
    let (dia, rho, res) = (1.0, 4.0, 0.05);
    let r = dia / 2.0;
    let c = DVec2::new(6.0, 6.0);
    let moves = vec![
        Move::Rapid(p3(10.0, 6.0, SAFE)),
        Move::Linear(p3(10.0, 6.0, -0.5)),
        Move::Arc {
            to: p3(10.0, 6.0, -0.5),
            center: c,
            ccw: true,
        },
        Move::Rapid(p3(10.0, 6.0, SAFE)),
    ];
    let tp = job(stock(12.0, 12.0, 5.0), vec![flat(dia)], vec![moves]);
    let (stone, report) = run(&tp, res);
    let area = PI * ((rho + r).powi(2) - (rho - r).powi(2));
    let cut_area = report.removed_volume / 0.5;
    assert!(
        (cut_area - area).abs() / area < 0.01,
        "{cut_area} vs {area}"
    );
    // The centre is left; the circle is cut all round.
    assert_eq!(top(&stone, col(&stone, 6.0), col(&stone, 6.0)), 0.0);
    assert_eq!(top(&stone, col(&stone, 6.0), col(&stone, 6.0 + rho)), -0.5);
    assert_eq!(top(&stone, col(&stone, 6.0 - rho), col(&stone, 6.0)), -0.5);
    assert_eq!(top(&stone, col(&stone, 6.0), col(&stone, 6.0 - rho)), -0.5);
}

/// The points of an arc about c from angle a0 to a1, n pieces.
fn arc_points(c: DVec2, rho: f64, a0: f64, a1: f64, n: usize) -> Vec<(f64, f64)> {
    (0..=n)
        .map(|k| {
            let a = a0 + (a1 - a0) * k as f64 / n as f64;
            (c.x + rho * a.cos(), c.y + rho * a.sin())
        })
        .collect()
}

#[test]
fn an_arc_groove_matches_the_same_groove_made_of_short_segments() {
    let res = 0.05;
    let c = DVec2::new(8.0, 4.0);
    let (rho, a0, a1) = (5.0, 20f64.to_radians(), 150f64.to_radians());
    let start = (c.x + rho * a0.cos(), c.y + rho * a0.sin());
    let end = (c.x + rho * a1.cos(), c.y + rho * a1.sin());
    for t in [tool(ToolKind::Ball, 2.0), vbit(90.0, 0.2, 3.0), flat(1.5)] {
        let z = -0.6;
        // Counter-clockwise as one arc; clockwise from the other end; as 600 segments.
        let ccw = vec![
            Move::Rapid(p3(start.0, start.1, SAFE)),
            Move::Linear(p3(start.0, start.1, z)),
            Move::Arc {
                to: p3(end.0, end.1, z),
                center: c,
                ccw: true,
            },
            Move::Rapid(p3(end.0, end.1, SAFE)),
        ];
        let cw = vec![
            Move::Rapid(p3(end.0, end.1, SAFE)),
            Move::Linear(p3(end.0, end.1, z)),
            Move::Arc {
                to: p3(start.0, start.1, z),
                center: c,
                ccw: false,
            },
            Move::Rapid(p3(start.0, start.1, SAFE)),
        ];
        let segs = path(&arc_points(c, rho, a0, a1, 600), z);
        let s = stock(16.0, 12.0, 5.0);
        let (a, _) = run(&job(s.clone(), vec![t.clone()], vec![ccw]), res);
        let (b, _) = run(&job(s.clone(), vec![t.clone()], vec![cw]), res);
        let (d, _) = run(&job(s, vec![t.clone()], vec![segs]), res);
        assert!(max_diff(&a, &b) < 1e-6, "{:?}: cw and ccw differ", t.kind);
        // A flat tool's walls are vertical: a column whose centre lies on the wall (within
        // the segments' chord error) may go either way.
        let allowed = if t.kind == ToolKind::Flat { 3 } else { 0 };
        let n = differing(&a, &d, res);
        assert!(
            n <= allowed,
            "{:?}: arc and segments differ by more than {res} in {n} columns",
            t.kind
        );
        assert!(a.removed_volume() > 1.0);
    }
}

#[test]
fn a_helical_arc_matches_its_segments() {
    let res = 0.05;
    let c = DVec2::new(6.0, 6.0);
    let rho = 3.0;
    let moves = vec![
        Move::Rapid(p3(9.0, 6.0, SAFE)),
        Move::Linear(p3(9.0, 6.0, 0.0)),
        Move::Arc {
            to: p3(6.0, 9.0, -0.75),
            center: c,
            ccw: true,
        },
        Move::Rapid(p3(6.0, 9.0, SAFE)),
    ];
    let mut segs = vec![
        Move::Rapid(p3(9.0, 6.0, SAFE)),
        Move::Linear(p3(9.0, 6.0, 0.0)),
    ];
    let n = 150;
    for (k, (x, y)) in arc_points(c, rho, 0.0, PI / 2.0, n)
        .into_iter()
        .enumerate()
        .skip(1)
    {
        segs.push(Move::Linear(p3(x, y, -0.75 * k as f64 / n as f64)));
    }
    segs.push(Move::Rapid(p3(6.0, 9.0, SAFE)));
    // Chords with a sagitta of res/20 under a wall of slope under 2: well within res.
    let t = tool(ToolKind::Ball, 3.0);
    let s = stock(12.0, 12.0, 5.0);
    let (a, _) = run(&job(s.clone(), vec![t.clone()], vec![moves]), res);
    let (b, _) = run(&job(s, vec![t], vec![segs]), res);
    let m = max_diff(&a, &b);
    assert!(m < res, "helix differs by {m}");
    assert!(a.removed_volume() > 1.0);
}

/// Brute force: the lowest tool surface over a dense sampling of the move.
fn brute(t: &Tool, a: DVec3, b: DVec3, q: DVec2) -> f64 {
    let r = t.diameter / 2.0;
    let h = |rho: f64| match t.kind {
        ToolKind::Flat => 0.0,
        ToolKind::Ball => r - (r * r - rho * rho).max(0.0).sqrt(),
        ToolKind::V { angle, tip } => (rho - tip / 2.0).max(0.0) / (angle / 2.0).tan(),
        ToolKind::Bull { corner } => {
            let e = rho - (r - corner);
            if e <= 0.0 {
                0.0
            } else {
                corner - (corner * corner - e * e).max(0.0).sqrt()
            }
        }
        ToolKind::Drill { point } => rho / (point / 2.0).tan(),
    };
    let n = 100_000;
    let mut best = f64::INFINITY;
    for k in 0..=n {
        let p = a.lerp(b, k as f64 / n as f64);
        let rho = (p.truncate() - q).length();
        if rho <= r {
            best = best.min(p.z + h(rho));
        }
    }
    best
}

#[test]
fn a_ramp_cuts_the_exact_lowest_point_of_the_swept_tool() {
    let res = 0.1;
    let (a, b) = (p3(2.0, 3.0, 0.5), p3(12.0, 6.0, -2.0));
    for t in [
        tool(ToolKind::Ball, 3.0),
        vbit(60.0, 0.3, 4.0),
        tool(ToolKind::Bull { corner: 0.5 }, 3.0),
        flat(2.0),
        tool(
            ToolKind::Drill {
                point: 118f64.to_radians(),
            },
            2.5,
        ),
    ] {
        let moves = vec![
            Move::Rapid(p3(a.x, a.y, SAFE)),
            Move::Linear(a),
            Move::Linear(b),
            Move::Linear(p3(b.x, b.y, SAFE)),
        ];
        let tp = job(stock(16.0, 10.0, 5.0), vec![t.clone()], vec![moves]);
        let (stone, _) = run(&tp, res);
        let g = stone.grid;
        let mut checked = 0;
        for (x, y) in [
            (4.0, 3.6),
            (7.05, 4.55),
            (9.0, 6.3),
            (11.9, 6.9),
            (2.6, 2.2),
            (5.0, 5.2),
        ] {
            let (ix, iy) = (col(&stone, x), col(&stone, y));
            let q = g.center(ix, iy);
            // Only where the ramp cuts lower than the retract at its end (the plunge at its
            // start is above the stone).
            let expect = brute(&t, a, b, q).min(0.0);
            let retract = brute(&t, b, b, q);
            if retract <= expect {
                continue;
            }
            let got = top(&stone, ix, iy);
            assert!(
                (got - expect).abs() < 1e-3,
                "{:?} at {q}: {got} vs {expect}",
                t.kind
            );
            checked += 1;
        }
        assert!(checked >= 4, "{:?}: only {checked} columns checked", t.kind);
    }
}

#[test]
fn an_unknown_tool_is_a_diagnostic_and_far_moves_cut_nothing() {
    let mut tp = job(
        stock(10.0, 10.0, 5.0),
        vec![flat(2.0)],
        vec![path(&[(2.0, 2.0), (8.0, 2.0)], -1.0)],
    );
    tp.blocks[0].tool = 3;
    let mut stone = Stone::new(&tp.stock, 0.1, 1 << 30).unwrap();
    let e = simulate(&mut stone, &tp, &quiet()).unwrap_err();
    assert_eq!(e.code, "mgr::stone::unknown-tool");
    assert!(
        e.message.contains("block 1") && e.message.contains("tool 4"),
        "{}",
        e.message
    );
    assert!(stone.removed_volume().abs() < 1e-9);

    // Far outside the stock, and moves with NaN: nothing cut, no failure.
    let far = vec![
        Move::Rapid(p3(1000.0, 1000.0, SAFE)),
        Move::Linear(p3(1000.0, 1000.0, -3.0)),
        Move::Linear(p3(-500.0, 1000.0, -3.0)),
        Move::Arc {
            to: p3(-500.0, 1200.0, -3.0),
            center: DVec2::new(-500.0, 1100.0),
            ccw: true,
        },
        Move::Linear(p3(f64::NAN, 5.0, -3.0)),
        Move::Arc {
            to: p3(5.0, 5.0, -1.0),
            center: DVec2::new(f64::INFINITY, 0.0),
            ccw: false,
        },
        Move::Rapid(p3(-500.0, 1200.0, SAFE)),
    ];
    let tp = job(stock(10.0, 10.0, 5.0), vec![flat(2.0)], vec![far]);
    let (stone, report) = run(&tp, 0.1);
    assert!(stone.removed_volume().abs() < 1e-9);
    assert_eq!(report.removed_volume, 0.0);
    assert_eq!(report.moves, 7);
    assert_eq!(report.cutting_moves, 0);
}

#[test]
fn rapids_that_cut_are_reported() {
    let mut moves = path(&[(2.0, 2.0), (8.0, 2.0)], -1.0);
    // A rapid down through the stone, then back up.
    moves.push(Move::Rapid(p3(8.0, 6.0, -0.5)));
    moves.push(Move::Rapid(p3(8.0, 6.0, SAFE)));
    let tp = job(stock(10.0, 10.0, 5.0), vec![flat(2.0)], vec![moves]);
    let (stone, report) = run(&tp, 0.1);
    assert_eq!(report.rapid_cuts, vec![(0, 4)]);
    // The plunge, the feed, and the rapid through the stone.
    assert_eq!(report.cutting_moves, 3);
    assert_eq!(top(&stone, col(&stone, 8.0), col(&stone, 6.0)), -0.5);
}

#[test]
fn blocks_run_phase_by_phase_give_the_whole_jobs_stone() {
    let tp = job(
        stock(20.0, 20.0, 5.0),
        vec![flat(2.0)],
        vec![
            path(&[(2.0, 2.0), (18.0, 2.0), (18.0, 18.0)], -1.0),
            path(&[(2.0, 18.0), (18.0, 3.0)], -2.0),
        ],
    );
    let (whole, _) = run(&tp, 0.1);
    let mut parts = Stone::new(&tp.stock, 0.1, 1 << 30).unwrap();
    let start = p3(0.0, 0.0, SAFE);
    let (r1, at) =
        simulate_blocks(&mut parts, &tp.tools, &tp.blocks[..1], start, &quiet()).unwrap();
    assert_eq!(at, p3(18.0, 18.0, SAFE));
    let (r2, at) = simulate_blocks(&mut parts, &tp.tools, &tp.blocks[1..], at, &quiet()).unwrap();
    assert_eq!(at, p3(18.0, 3.0, SAFE));
    assert_eq!(max_diff(&whole, &parts), 0.0);
    assert!((r1.removed_volume + r2.removed_volume - whole.removed_volume()).abs() < 1e-6);
}

#[test]
fn parallel_and_sequential_give_the_same_columns() {
    let res = 0.1;
    let s = stock(30.0, 30.0, 10.0);
    let mut blocks = Vec::new();
    // Ball zigzag over most of the block.
    let mut zig = Vec::new();
    for k in 0..45 {
        let y = 3.0 + k as f64 * 0.55;
        if k % 2 == 0 {
            zig.extend([(3.0, y), (27.0, y)]);
        } else {
            zig.extend([(27.0, y), (3.0, y)]);
        }
    }
    blocks.push((1, path(&zig, -2.0)));
    // V-carving ramps, a rapid through the stone, a helix and a full circle.
    let mut v = path(&[(5.0, 5.0), (25.0, 22.0), (10.0, 27.0)], -1.0);
    v.insert(2, Move::Linear(p3(15.0, 13.5, -3.5)));
    v.push(Move::Rapid(p3(12.0, 15.0, -4.0)));
    v.push(Move::Arc {
        to: p3(20.0, 15.0, -2.5),
        center: DVec2::new(16.0, 15.0),
        ccw: false,
    });
    v.push(Move::Arc {
        to: p3(20.0, 15.0, -2.5),
        center: DVec2::new(14.0, 15.0),
        ccw: true,
    });
    v.push(Move::Rapid(p3(20.0, 15.0, SAFE)));
    blocks.push((2, v));
    let tools = vec![flat(3.0), tool(ToolKind::Ball, 3.0), vbit(60.0, 0.2, 6.0)];
    let blocks: Vec<Block> = blocks
        .into_iter()
        .map(|(t, moves)| Block {
            phase: 1,
            phase_name: "test".into(),
            rule: "mixed".into(),
            tool: t,
            moves,
        })
        .collect();
    let start = p3(0.0, 0.0, SAFE);
    let mut seq = Stone::new(&s, res, 1 << 30).unwrap();
    let (rs, at_s) =
        simulate_blocks_sequential(&mut seq, &tools, &blocks, start, &quiet()).unwrap();
    // Four threads, so the bands run in parallel even on a one-core machine.
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(4)
        .build()
        .unwrap();
    let mut par = Stone::new(&s, res, 1 << 30).unwrap();
    let (rp, at_p) = pool
        .install(|| simulate_blocks(&mut par, &tools, &blocks, start, &quiet()))
        .unwrap();
    assert_eq!(at_s, at_p);
    for iy in 0..seq.grid.ny {
        for ix in 0..seq.grid.nx {
            let a: Vec<(u32, u32)> = seq
                .runs(ix, iy)
                .map(|r| (r.lo.to_bits(), r.hi.to_bits()))
                .collect();
            let b: Vec<(u32, u32)> = par
                .runs(ix, iy)
                .map(|r| (r.lo.to_bits(), r.hi.to_bits()))
                .collect();
            assert_eq!(a, b, "column ({ix}, {iy})");
        }
    }
    assert_eq!(rs.rapid_cuts, rp.rapid_cuts);
    assert_eq!(rs.cutting_moves, rp.cutting_moves);
    assert_eq!(rs.removed_volume.to_bits(), rp.removed_volume.to_bits());
    assert!(!rs.rapid_cuts.is_empty());
    assert!(rs.removed_volume > 1000.0);
}

#[test]
fn columns_with_several_runs_are_cut_from_above() {
    let tp = job(
        stock(10.0, 10.0, 5.0),
        vec![flat(2.0)],
        vec![path(&[(2.0, 5.0), (8.0, 5.0)], -2.0)],
    );
    let mut stone = Stone::new(&tp.stock, 0.1, 1 << 30).unwrap();
    // A void inside a column the groove crosses, and one in a column it does not.
    let (ix, iy, jy) = (col(&stone, 5.0), col(&stone, 5.0), col(&stone, 8.0));
    let (i, j) = (stone.grid.index(ix, iy), stone.grid.index(ix, jy));
    stone.remove(i, -1.5, -1.0);
    stone.remove(j, -3.0, -2.5);
    let before = stone.solid_volume();
    let report = simulate(&mut stone, &tp, &quiet()).unwrap();
    let runs = |iy| -> Vec<(f32, f32)> { stone.runs(ix, iy).map(|r| (r.lo, r.hi)).collect() };
    assert_eq!(runs(iy), vec![(-5.0, -2.0)]);
    assert_eq!(runs(jy), vec![(-2.5, 0.0), (-5.0, -3.0)]);
    assert!((before - stone.solid_volume() - report.removed_volume).abs() < 1e-9);
    // Beside the voids, the groove is the same as in a plain stone.
    let (plain, _) = run(&tp, 0.1);
    assert_eq!(differing(&plain, &stone, 0.0), 0);
}
