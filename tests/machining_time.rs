//! Machining time against cases computed by hand: the trapezoid of one rapid, the corners of a
//! square with GRBL's junction deviation, a plunge, a circle, tool changes; and the estimate
//! of a program's job in its listing, G-code header and JSON.

use glam::{DVec2, DVec3};
use mgr::toolpath::ir::{Block, Move, Stock, Tool, ToolKind, Toolpath};
use mgr::toolpath::time::{estimate, Machine};

fn tool(feed: f64, plunge: f64) -> Tool {
    Tool {
        number: None,
        kind: ToolKind::Flat,
        diameter: 6.0,
        flute_length: 20.0,
        feed,
        plunge,
        spindle: 12000.0,
    }
}

fn job(tools: Vec<Tool>, blocks: Vec<(usize, Vec<Move>)>) -> Toolpath {
    Toolpath {
        stock: Stock::Block {
            width: 200.0,
            depth: 200.0,
            thickness: 30.0,
            material: "marble".into(),
        },
        tools,
        sheets: Vec::new(),
        safe_z: 0.0,
        blocks: blocks
            .into_iter()
            .enumerate()
            .map(|(i, (tool, moves))| Block {
                phase: i as u32 + 1,
                phase_name: format!("p{i}"),
                rule: "test".into(),
                tool,
                moves,
            })
            .collect(),
    }
}

fn machine(feed: f64, accel: f64) -> Machine {
    Machine {
        max_feed: [feed, feed, feed],
        rapid: [feed, feed, feed],
        accel: [accel, accel, accel],
        tool_change: 0.0,
        spin_up: 0.0,
        ..Machine::default()
    }
}

fn within_1_percent(got: f64, want: f64) {
    assert!(
        (got - want).abs() <= 0.01 * want,
        "estimated {got} s, computed by hand {want} s"
    );
}

#[test]
fn a_rapid_accelerates_cruises_and_brakes() {
    // 100 mm at 6000 mm/min = 100 mm/s, 500 mm/s²: 10 mm to reach speed, 10 to stop, 80 at
    // speed: 0.2 + 0.8 + 0.2 s.
    let tp = job(
        vec![tool(600.0, 200.0)],
        vec![(0, vec![Move::Rapid(DVec3::new(100.0, 0.0, 0.0))])],
    );
    let e = estimate(&tp, &machine(6000.0, 500.0));
    within_1_percent(e.rapid, 1.2);
    assert_eq!(e.cutting, 0.0);
}

#[test]
fn a_short_rapid_never_reaches_its_speed() {
    // 4 mm at 500 mm/s²: a triangle, peak sqrt(500·4) = 44.7 mm/s, 2·44.7/500 s.
    let tp = job(
        vec![tool(600.0, 200.0)],
        vec![(0, vec![Move::Rapid(DVec3::new(0.0, 4.0, 0.0))])],
    );
    let e = estimate(&tp, &machine(6000.0, 500.0));
    within_1_percent(e.rapid, 2.0 * (2000.0f64).sqrt() / 500.0);
}

#[test]
fn a_square_slows_at_its_corners_as_grbl_plans_them() {
    // F1200 = 20 mm/s, 100 mm/s², junction deviation 0.01 mm. At a right angle the junction
    // acceleration is 100/cos 45° (along the diagonal), sin(θ/2) = √½, so
    // v² = a·δ·sin/(1 − sin); the first side starts and the last ends at rest.
    let (v, a, d, s) = (20.0f64, 100.0f64, 0.01f64, 100.0f64);
    let aj = a / 0.5f64.sqrt();
    let sh = 0.5f64.sqrt();
    let vj = (aj * d * sh / (1.0 - sh)).sqrt();
    let ramp = |from: f64| (v * v - from * from) / (2.0 * a);
    let side = |v0: f64, v1: f64| (v - v0) / a + (v - v1) / a + (s - ramp(v0) - ramp(v1)) / v;
    let want = side(0.0, vj) + 2.0 * side(vj, vj) + side(vj, 0.0);
    let square = vec![
        Move::Linear(DVec3::new(100.0, 0.0, 0.0)),
        Move::Linear(DVec3::new(100.0, 100.0, 0.0)),
        Move::Linear(DVec3::new(0.0, 100.0, 0.0)),
        Move::Linear(DVec3::new(0.0, 0.0, 0.0)),
    ];
    let tp = job(vec![tool(1200.0, 200.0)], vec![(0, square)]);
    let e = estimate(
        &tp,
        &Machine {
            junction_deviation: d,
            ..machine(6000.0, a)
        },
    );
    within_1_percent(e.cutting, want);
    // Not a stop at every corner, not no slowing at all.
    let stops = 4.0 * side(0.0, 0.0);
    let never = 4.0 * s / v;
    assert!(
        e.cutting < stops - 0.05 && e.cutting > never + 0.05,
        "{}",
        e.cutting
    );
}

#[test]
fn a_plunge_runs_at_the_plunge_feed() {
    // 10 mm down at 60 mm/min = 1 mm/s: 10 s and 1/a to speed up and to stop.
    let tp = job(
        vec![tool(1200.0, 60.0)],
        vec![(0, vec![Move::Linear(DVec3::new(0.0, 0.0, -10.0))])],
    );
    let e = estimate(&tp, &machine(6000.0, 50.0));
    within_1_percent(e.cutting, 10.0 + 1.0 / 50.0);
}

#[test]
fn a_circle_runs_at_its_feed_in_grbl_segments() {
    // r = 10 at 600 mm/min = 10 mm/s: 2π·10/10 s, and 10/500 s to start and stop.
    let tp = job(
        vec![tool(600.0, 200.0)],
        vec![(
            0,
            vec![
                Move::Linear(DVec3::new(10.0, 0.0, 0.0)),
                Move::Arc {
                    to: DVec3::new(10.0, 0.0, 0.0),
                    center: DVec2::ZERO,
                    ccw: true,
                },
            ],
        )],
    );
    let e = estimate(&tp, &machine(6000.0, 500.0));
    let line = 10.0 / 10.0 + 10.0 / 500.0;
    within_1_percent(e.cutting, line + std::f64::consts::TAU + 10.0 / 500.0);
}

#[test]
fn tool_changes_stop_the_machine_and_cost_their_time() {
    // Two tools: one spin-up, then a change and a spin-up; each 10 mm rapid from rest to rest,
    // a triangle peaking at sqrt(500·10) mm/s.
    let tp = job(
        vec![tool(600.0, 200.0), tool(300.0, 100.0)],
        vec![
            (0, vec![Move::Rapid(DVec3::new(10.0, 0.0, 0.0))]),
            (1, vec![Move::Rapid(DVec3::new(20.0, 0.0, 0.0))]),
        ],
    );
    let m = Machine {
        tool_change: 30.0,
        spin_up: 2.0,
        ..machine(6000.0, 500.0)
    };
    let e = estimate(&tp, &m);
    assert!((e.changes - 34.0).abs() < 1e-9, "{}", e.changes);
    let leg = 2.0 * (500.0f64 * 10.0).sqrt() / 500.0;
    within_1_percent(e.rapid, 2.0 * leg);
    within_1_percent(e.blocks[1], 32.0 + leg);
}

#[test]
fn an_axis_limit_caps_a_diagonal_feed() {
    // z at most 60 mm/min: a move 10 down and 10 across runs at 60·√2 mm/min along itself.
    let tp = job(
        vec![tool(6000.0, 6000.0)],
        vec![(0, vec![Move::Linear(DVec3::new(10.0, 0.0, -10.0))])],
    );
    let m = Machine {
        max_feed: [6000.0, 6000.0, 60.0],
        ..machine(6000.0, 1000.0)
    };
    let e = estimate(&tp, &m);
    let v = 2.0f64.sqrt();
    within_1_percent(e.cutting, 200.0f64.sqrt() / v + v / 1000.0);
}
