//! Rotary (A axis) jobs: a six-fold grid wrapped round a column (thesis §4.1) written as
//! LinuxCNC G-code and read back by LinuxCNC's own interpreter `rs274`, whose canonical moves
//! must be the rotary IR's (X, A, Z) within 1e-3 (mm, degrees) and whose feed rates must make
//! every cut take the time its inverse-time F says. Without `rs274` that check is skipped and
//! says so, unless `MGR_REQUIRE_RS274` is set, when a missing `rs274` fails.

use std::f64::consts::{PI, TAU};

use glam::DVec2;
use mgr::place::cases;
use mgr::place::surface::Cylinder;
use mgr::shape::{Element, Shape};
use mgr::toolpath::gcode::Dialect;
use mgr::toolpath::ir::{Tool, ToolKind};
use mgr::toolpath::rotary::{self, Axes, RotaryMove, RotaryToolpath, Wrap};

mod common;

fn vbit() -> Tool {
    Tool {
        kind: ToolKind::V {
            angle: 60f64.to_radians(),
            tip: 0.2,
        },
        diameter: 6.0,
        flute_length: 10.0,
        feed: 600.0,
        plunge: 200.0,
        spindle: 18000.0,
    }
}

/// The six-fold grid strip of §4.1 round a column of radius 30 mm, 60 mm long: six circles
/// round (grid radius 2πR/6), the paper's height along the axis.
fn grid_column() -> RotaryToolpath {
    let (r, h) = (30.0, 60.0);
    let strip = cases::column_strip(r, h, TAU * r / 6.0);
    assert!(!strip.is_empty());
    let column = Cylinder {
        radius: r,
        height: h,
        proud: 1.0,
    };
    let mut spec = Wrap::on(&column, vbit(), 1.0);
    spec.stepdown = Some(0.5);
    rotary::wrap(&rotary::from_column_layout(&strip), &spec).expect("the strip fits")
}

/// The positions the G-code should move through: the writer's rise to the safe radius and
/// its move over the axis (Y = 0), the IR's moves, and the closing rise.
fn expected(tp: &RotaryToolpath) -> Vec<Axes> {
    let start = Axes::new(0.0, 0.0, tp.safe_z);
    let mut out = vec![start, start];
    out.extend(
        tp.blocks
            .iter()
            .flat_map(|b| b.moves.iter().map(|m| m.end())),
    );
    let last = *out.last().unwrap();
    out.push(Axes {
        z: tp.safe_z,
        ..last
    });
    out
}

/// Writes the job, runs rs274 on it and compares.
fn check_with_rs274(tp: &RotaryToolpath, name: &str) {
    let Some(rs) = common::rs274::find() else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("mgr-rs274-rotary-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let tbl = dir.join("tools.tbl");
    std::fs::write(&tbl, rotary::tool_table(tp)).unwrap();
    let files = rotary::write(tp, Dialect::LinuxCnc).unwrap();
    assert_eq!(files.len(), 1);
    let file = dir.join(format!("{name}.ngc"));
    std::fs::write(&file, &files[0].1).unwrap();
    let canon = common::rs274::run(&rs, &dir, &tbl, None, &file);
    assert!(
        canon.contains("feed mode set to inverse time"),
        "{name}: cutting in G93"
    );
    let calls = common::rs274::calls(&canon);
    // Each motion with the feed rate in force (rs274 turns inverse time into a rate over the
    // move's XYZ length, or over its A travel when X, Y and Z stay).
    let mut rate = 0.0;
    let mut got: Vec<(bool, [f64; 6], f64)> = Vec::new();
    for (name, args) in &calls {
        match name.as_str() {
            "SET_FEED_RATE" => rate = args[0],
            "STRAIGHT_TRAVERSE" | "STRAIGHT_FEED" => {
                assert_eq!(args.len(), 6, "{name}{args:?}: x, y, z, a, b, c");
                let mut a = [0.0; 6];
                a.copy_from_slice(args);
                got.push((name == "STRAIGHT_FEED", a, rate));
            }
            "ARC_FEED" => panic!("a rotary job has no arcs in a machine plane"),
            _ => {}
        }
    }
    let want = expected(tp);
    assert_eq!(got.len(), want.len(), "{name}: move count");
    // What the IR says each move is: a rapid (None) or a feed with the tool it cuts with.
    let kinds: Vec<Option<&Tool>> = [None, None]
        .into_iter()
        .chain(tp.blocks.iter().flat_map(|b| {
            b.moves.iter().map(|m| match m {
                RotaryMove::Rapid(_) => None,
                RotaryMove::Feed(_) => Some(&tp.tools[b.tool]),
            })
        }))
        .chain([None])
        .collect();
    let mut timed = 0;
    for (i, ((feed, g, rate), w)) in got.iter().zip(&want).enumerate() {
        assert_eq!(*feed, kinds[i].is_some(), "{name}: move {i} rapid or feed");
        assert!(
            (g[0] - w.x).abs() <= 1e-3 && (g[3] - w.a).abs() <= 1e-3 && (g[2] - w.z).abs() <= 1e-3,
            "{name}: move {i}: rs274 X {} A {} Z {} vs {w:?}",
            g[0],
            g[3],
            g[2]
        );
        assert!(
            g[1].abs() <= 1e-9 && g[4] == 0.0 && g[5] == 0.0,
            "{name}: Y, B, C stay 0"
        );
        let Some(tool) = kinds[i] else {
            continue;
        };
        // The minutes rs274's rate gives the move against the minutes its tip needs at the
        // tool's feed (where the file's four decimals leave enough digits to tell).
        let p = got[i - 1].1;
        let xyz = ((g[0] - p[0]).powi(2) + (g[1] - p[1]).powi(2) + (g[2] - p[2]).powi(2)).sqrt();
        let travel = if xyz > 1e-9 { xyz } else { (g[3] - p[3]).abs() };
        if travel < 0.2 || *rate < 1.0 {
            continue;
        }
        let (from, to) = (want[i - 1], want[i]);
        let speed = if rotary::is_plunge(from, to) {
            tool.plunge
        } else {
            tool.feed
        };
        let minutes = rotary::tip_length(from, to) / speed;
        let theirs = travel / rate;
        assert!(
            (theirs - minutes).abs() <= 2e-3 * minutes,
            "{name}: move {i} takes {theirs} min in rs274, {minutes} min at the feed"
        );
        timed += 1;
    }
    let feeds = kinds.iter().filter(|k| k.is_some()).count();
    assert!(
        timed * 2 > feeds,
        "{name}: only {timed} of {feeds} feeds timed"
    );
}

#[test]
fn linuxcnc_reads_the_wrapped_grid_back_as_the_rotary_ir() {
    let tp = grid_column();
    // Two passes; the whole turn of the grid, and nothing past the column.
    let feeds: Vec<Axes> = tp.blocks[0]
        .moves
        .iter()
        .filter_map(|m| match m {
            RotaryMove::Feed(p) => Some(*p),
            _ => None,
        })
        .collect();
    let (lo, hi) = feeds
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
            (l.min(p.a), h.max(p.a))
        });
    assert!(
        (lo + 180.0).abs() < 1e-6 && (hi - 180.0).abs() < 1e-6,
        "{lo} {hi}"
    );
    assert!(feeds.iter().all(|p| p.x >= -1e-9 && p.x <= 60.0 + 1e-9));
    let mut zs: Vec<i64> = feeds.iter().map(|p| (p.z * 1e6).round() as i64).collect();
    zs.sort();
    zs.dedup();
    assert_eq!(zs, vec![29_000_000, 29_500_000]);
    check_with_rs274(&tp, "grid-column");
}

#[test]
fn the_mama_hatun_column_fits_cut_to_its_proud_part_and_the_whole_strip_does_not() {
    let case = cases::mama_hatun_column(150.0, 300.0, 0.75, 6).unwrap();
    let spec = Wrap::on(&case.column, vbit(), 1.5);
    let tp = rotary::wrap(&rotary::from_column_layout(&case.layout), &spec).unwrap();
    for b in &tp.blocks {
        for m in &b.moves {
            let p = m.end();
            assert!(p.a.abs() <= 135.0 + 1e-6, "{p:?} in the wall");
        }
    }
    check_with_rs274(&tp, "mama-hatun");
    let whole = cases::column_strip(150.0, 300.0, case.grid_radius);
    let e = rotary::wrap(&rotary::from_column_layout(&whole), &spec).unwrap_err();
    assert_eq!(e.code, "mgr::rotary::does-not-fit");
    assert!(
        e.message.contains("235.619 mm") && e.message.contains("90.000 deg"),
        "{}",
        e.message
    );
}

#[test]
fn two_tools_round_one_column_pass_linuxcnc() {
    let mut tp = tiny();
    let flat = Tool {
        kind: ToolKind::Flat,
        diameter: 1.0,
        feed: 300.0,
        plunge: 100.0,
        ..vbit()
    };
    let s = Shape::from_elements([Element::circle(DVec2::new(10.0, 0.0), 3.0)]);
    let mut spec = Wrap::new(10.0, flat, 0.3);
    spec.length = Some(20.0);
    tp.append(rotary::wrap(&s, &spec).unwrap()).unwrap();
    assert_eq!(tp.tools.len(), 2);
    check_with_rs274(&tp, "two-tools");
}

#[test]
fn grbl_is_refused_for_a_rotary_job() {
    let e = rotary::write(&grid_column(), Dialect::Grbl).unwrap_err();
    assert_eq!(e.code, "mgr::rotary::no-a-axis");
}

/// A line along the axis, one round it and a quarter arc, two passes.
fn tiny() -> RotaryToolpath {
    let r = 10.0;
    let s = Shape::from_elements([
        Element::segment(DVec2::new(2.0, 0.0), DVec2::new(12.0, 0.0)),
        Element::segment(DVec2::new(14.0, 0.0), DVec2::new(14.0, 0.25 * TAU * r)),
        Element::arc(DVec2::new(6.0, 5.0), 2.0, 0.0, 0.5 * PI),
    ]);
    let mut spec = Wrap::on(
        &Cylinder {
            radius: r,
            height: 20.0,
            proud: 1.0,
        },
        vbit(),
        1.0,
    );
    spec.stepdown = Some(0.5);
    spec.safe = 2.0;
    rotary::wrap(&s, &spec).unwrap()
}

#[test]
fn the_g_code_of_a_tiny_rotary_job_is_snapshotted() {
    let tp = tiny();
    let text = &rotary::write(&tp, Dialect::LinuxCnc).unwrap()[0].1;
    insta::assert_snapshot!("tiny-rotary.linuxcnc", text);
    insta::assert_snapshot!("tiny-rotary.tbl", rotary::tool_table(&tp));
    check_with_rs274(&tp, "tiny");
}

#[test]
fn every_rotary_job_of_the_examples_passes_linuxcnc() {
    use mgr::diag::SourceFile;
    use mgr::eval::{run_source, Loader, Value};
    use mgr::making::Making;
    let mut found = 0;
    for entry in std::fs::read_dir("examples").unwrap() {
        let path = entry.unwrap().path();
        if path.extension().is_none_or(|e| e != "mgr") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap();
        if !text.contains("carve_column") {
            continue;
        }
        let file = SourceFile::new(path.display().to_string(), text);
        let out = run_source(&file, Loader::default());
        assert!(!out.has_errors(), "{}", path.display());
        for e in &out.emits {
            if let Value::Making(m) = &e.value {
                if let Making::RotaryJob(tp) = m.as_ref() {
                    check_with_rs274(tp, &e.name);
                    // And the checked-in file is this job's G-code.
                    let on_disk =
                        std::fs::read_to_string(format!("examples/out/{}.ngc", e.name)).unwrap();
                    assert_eq!(on_disk, rotary::write(tp, Dialect::LinuxCnc).unwrap()[0].1);
                    found += 1;
                }
            }
        }
    }
    assert!(found > 0, "the column example carves round its column");
}
