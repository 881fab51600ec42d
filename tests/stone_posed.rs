//! Carving curved stones with the tool along the normal (`stone::posed`), against the flat
//! simulation and against formulas: a flat archstone carves as a flat block does, a groove
//! round or along a column has the width and the bottom the geometry gives, the dome's
//! removed volume follows its volume element, and a parallel run equals a sequential one.

use std::f64::consts::PI;
use std::sync::Arc;

use glam::{DVec2, DVec3};
use mgr::place::{Archstone, Cylinder, Hemisphere, Squinch, Surface};
use mgr::stone::sim::{simulate_blocks, simulate_blocks_sequential, SimOptions};
use mgr::stone::Stone;
use mgr::toolpath::ir::{Block, Move, Stock, Tool, ToolKind};

const SAFE: f64 = 5.0;
const QUIET: SimOptions = SimOptions { progress: None };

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

fn block(moves: Vec<Move>) -> Block {
    Block {
        phase: 1,
        phase_name: "test".into(),
        rule: "test".into(),
        tool: 0,
        moves,
    }
}

/// Down at `a` to depth `d`, along to `b`, up again.
fn groove(a: DVec2, b: DVec2, d: f64) -> Vec<Move> {
    vec![
        Move::Rapid(a.extend(SAFE)),
        Move::Linear(a.extend(-d)),
        Move::Linear(b.extend(-d)),
        Move::Rapid(b.extend(SAFE)),
    ]
}

fn developed(s: Surface, thickness: f64, res: f64) -> Stone {
    Stone::developed(Arc::new(s), thickness, res, 1 << 30).unwrap()
}

/// Run the moves; the rapids among them never cut (a level cut's last pose is its own).
fn run(stone: &mut Stone, t: &Tool, moves: Vec<Move>) {
    let (report, _) = simulate_blocks(
        stone,
        std::slice::from_ref(t),
        &[block(moves)],
        DVec3::new(0.0, 0.0, SAFE),
        &QUIET,
    )
    .unwrap();
    assert!(report.rapid_cuts.is_empty(), "{:?}", report.rapid_cuts);
}

/// The column holding `p`.
fn column(s: &Stone, p: DVec2) -> (usize, usize) {
    let g = s.grid;
    let ix = ((p.x - g.origin.x) / g.res).floor() as usize;
    let iy = ((p.y - g.origin.y) / g.res).floor() as usize;
    (ix, iy)
}

/// The centre of the column holding `p`.
fn centre(s: &Stone, p: DVec2) -> DVec2 {
    let (ix, iy) = column(s, p);
    s.grid.center(ix, iy)
}

/// Depth below the surface of the column holding `p`.
fn depth_at(s: &Stone, p: DVec2) -> f64 {
    let (ix, iy) = column(s, p);
    -(s.top_z(ix, iy).unwrap_or(-(s.stock.thickness() as f32)) as f64)
}

#[test]
fn a_flat_archstone_carves_as_a_flat_block() {
    // The tile's face is the plane y = 0 facing −y; its development is the face itself. A job
    // on it and the same job on a block from above leave the same columns.
    let tile = Archstone::square(40.0);
    let moves: Vec<Move> = [
        groove(DVec2::new(-15.0, 5.0), DVec2::new(12.0, 31.0), 2.0),
        vec![
            Move::Rapid(DVec3::new(8.0, 20.0, SAFE)),
            Move::Linear(DVec3::new(8.0, 20.0, -1.5)),
            Move::Arc {
                to: DVec3::new(-8.0, 20.0, -1.5),
                center: DVec2::new(0.0, 20.0),
                ccw: true,
            },
            Move::Linear(DVec3::new(-12.0, 36.0, -0.5)),
            Move::Rapid(DVec3::new(-12.0, 36.0, SAFE)),
        ],
    ]
    .concat();
    let tools = [
        (tool(ToolKind::Flat, 3.0), 0.25 / 20.0),
        (tool(ToolKind::Ball, 4.0), 0.25 / 20.0),
        (
            tool(
                ToolKind::V {
                    angle: 60f64.to_radians(),
                    tip: 0.2,
                },
                6.0,
            ),
            0.25 / 20.0,
        ),
        (tool(ToolKind::Bull { corner: 0.5 }, 3.0), 0.25 / 20.0),
    ];
    for (t, tol) in tools {
        let res = 0.25;
        let mut curved = developed(Surface::Archstone(tile.clone()), 10.0, res);
        run(&mut curved, &t, moves.clone());
        let mut flat = Stone::new(
            &Stock::Block {
                width: 40.0,
                depth: 40.0,
                thickness: 10.0,
                material: "test".into(),
            },
            res,
            1 << 30,
        )
        .unwrap();
        flat.grid.origin = DVec2::new(-20.0, 0.0);
        run(&mut flat, &t, moves.clone());
        let g = flat.grid;
        assert_eq!((g.nx, g.ny), (curved.grid.nx, curved.grid.ny));
        // Within res/20 of the exact stone along the surface's normal: a column's height is
        // within tol of the exact heights of the column or its neighbours (on a steep wall
        // a column can stand on the other side of it, within tol sideways).
        let exact = |ix: usize, iy: usize| flat.top_z(ix, iy).unwrap() as f64;
        let mut worst = 0.0f64;
        let mut off = 0usize;
        for iy in 0..g.ny {
            for ix in 0..g.nx {
                let z = curved.top_z(ix, iy).unwrap() as f64;
                let here = (z - exact(ix, iy)).abs();
                if here <= tol {
                    continue;
                }
                off += 1;
                let near = (iy.saturating_sub(1)..(iy + 2).min(g.ny))
                    .flat_map(|j| (ix.saturating_sub(1)..(ix + 2).min(g.nx)).map(move |i| (i, j)))
                    .map(|(i, j)| exact(i, j));
                let (lo, hi) = near.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                    (a.min(v), b.max(v))
                });
                let beside = (lo - tol - z).max(z - hi - tol).max(0.0);
                worst = worst.max(beside);
            }
        }
        assert!(worst <= 1e-9, "{}: {worst} mm off", t.describe());
        // Only columns on walls differ by more than tol.
        assert!(off < g.len() / 100, "{}: {off} columns off", t.describe());
        let (va, vb) = (curved.removed_volume(), flat.removed_volume());
        assert!((va / vb - 1.0).abs() < 0.01, "{va} vs {vb}");
    }
}

#[test]
fn a_groove_along_a_column_is_as_wide_and_as_deep_as_the_geometry_gives() {
    // A 3 mm flat tool 2 mm deep along the column, its axis radial: on the surface the groove
    // is 2R·asin(1.5/R) wide (arc length); its flat bottom is the plane R − 2 from the axis,
    // which a normal at angle θ meets R − (R − 2)/cos θ below the surface.
    let r = 40.0;
    let col = Surface::Cylinder(Cylinder {
        radius: r,
        height: 60.0,
        proud: 0.5,
    });
    let res = 0.05;
    let mut s = developed(col, 10.0, res);
    run(
        &mut s,
        &tool(ToolKind::Flat, 3.0),
        groove(DVec2::new(0.0, 10.0), DVec2::new(0.0, 50.0), 2.0),
    );
    let width = 2.0 * r * (1.5 / r).asin();
    let (_, row) = column(&s, DVec2::new(0.0, 30.0));
    let cut = (0..s.grid.nx)
        .filter(|&ix| s.top_z(ix, row).is_some_and(|z| z < -1e-6))
        .count();
    let measured = cut as f64 * res;
    assert!((measured - width).abs() <= res, "{measured} vs {width}");
    for x in [0.0, 0.5, 1.0, 1.4] {
        let c = centre(&s, DVec2::new(x, 30.0));
        let want = r - (r - 2.0) / (c.x / r).cos();
        let got = depth_at(&s, c);
        assert!((got - want).abs() < 1e-4, "at {x}: {got} vs {want}");
    }
}

#[test]
fn a_ring_round_a_column_keeps_its_depth_along_the_normal() {
    // A groove round the column (x round, constant height): every column under the tool's
    // centre line is cut exactly `d` deep.
    let col = Surface::Cylinder(Cylinder {
        radius: 30.0,
        height: 40.0,
        proud: 1.0,
    });
    let mut s = developed(col, 8.0, 0.2);
    let half = PI * 30.0 - 1.0;
    run(
        &mut s,
        &tool(ToolKind::Ball, 4.0),
        groove(DVec2::new(-half, 20.1), DVec2::new(half, 20.1), 1.5),
    );
    for x in [-80.0, -10.0, 0.1, 33.3, 90.0] {
        let d = depth_at(&s, DVec2::new(x, 20.1));
        // Within res/20 (the scallops between tool positions).
        assert!((d - 1.5).abs() <= 0.2 / 20.0, "at {x}: {d}");
    }
    // 2 mm to the side of the line, the ball leaves R − √(R² − 2²) less: 0 (its edge).
    let edge = depth_at(&s, DVec2::new(5.0, 22.3));
    assert!(edge < 1e-3, "{edge}");
}

#[test]
fn a_dome_cut_at_its_top_removes_a_spherical_cap_of_the_shell() {
    // A flat 10 mm tool plunged 3 mm at the pole: the cylinder of radius 5 about the vertical
    // axis, cut down to the plane 3 mm below the top.
    let r = 100.0;
    let mut s = developed(Surface::Hemisphere(Hemisphere { radius: r }), 20.0, 0.1);
    run(
        &mut s,
        &tool(ToolKind::Flat, 10.0),
        vec![
            Move::Rapid(DVec3::new(0.0, 0.0, SAFE)),
            Move::Linear(DVec3::new(0.0, 0.0, -3.0)),
            Move::Rapid(DVec3::new(0.0, 0.0, SAFE)),
        ],
    );
    // Exact: ∫ over the disc ρ ≤ 5 of (√(R² − ρ²) − (R − 3)) dA.
    let n = 20000;
    let exact: f64 = (0..n)
        .map(|i| {
            let rho = 5.0 * (i as f64 + 0.5) / n as f64;
            2.0 * PI * rho * ((r * r - rho * rho).sqrt() - (r - 3.0)) * 5.0 / n as f64
        })
        .sum();
    let v = s.removed_volume();
    assert!((v / exact - 1.0).abs() < 0.01, "{v} vs {exact}");
    // A normal at polar angle a meets the plane z = R − 3 at depth R − (R − 3)/cos a.
    for p in [DVec2::new(4.0, 0.0), DVec2::new(-2.0, 3.0)] {
        let c = centre(&s, p);
        let want = r - (r - 3.0) / (c.length() / r).cos();
        let d = depth_at(&s, c);
        assert!((d - want).abs() < 1e-4, "at {p}: {d} vs {want}");
    }
}

#[test]
fn a_parallel_run_equals_a_sequential_one_byte_for_byte() {
    let sq = Surface::Squinch(Squinch {
        width: 120.0,
        flat: 40.0,
        curve: 60.0,
    });
    let t = tool(ToolKind::Ball, 3.0);
    let mut moves = Vec::new();
    for k in 0..12 {
        let x = -50.0 + 9.0 * k as f64;
        moves.extend(groove(
            DVec2::new(x, 5.0),
            DVec2::new(x + 4.0, 125.0),
            1.0 + 0.1 * k as f64,
        ));
    }
    let start = DVec3::new(0.0, 0.0, SAFE);
    let mut a = developed(sq.clone(), 10.0, 0.25);
    let mut b = developed(sq, 10.0, 0.25);
    let blocks = [block(moves)];
    let ra = simulate_blocks(&mut a, std::slice::from_ref(&t), &blocks, start, &QUIET).unwrap();
    let rb = simulate_blocks_sequential(&mut b, std::slice::from_ref(&t), &blocks, start, &QUIET)
        .unwrap();
    assert_eq!(ra.0.cutting_moves, rb.0.cutting_moves);
    assert!(ra.0.rapid_cuts.is_empty());
    let bytes = |s: &Stone| mgr::stone::export::npy_height_map(s);
    assert_eq!(bytes(&a), bytes(&b));
    // Every groove reaches its depth on the curved part too (the tool along the normal there).
    for k in 0..12 {
        let x = -50.0 + 9.0 * k as f64 + 4.0 * (85.0 / 120.0);
        let d = depth_at(&a, DVec2::new(x, 90.0));
        assert!((d - (1.0 + 0.1 * k as f64)).abs() < 0.03, "groove {k}: {d}");
    }
}
