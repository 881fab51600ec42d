//! Rotary (A axis) jobs: a six-fold grid wrapped round a column (thesis §4.1) written as
//! LinuxCNC G-code and read back by LinuxCNC's own interpreter `rs274`, whose canonical moves
//! must be the rotary IR's (X, A, Z) within 1e-3 (mm, degrees) and whose feed rates must make
//! every cut take the time its inverse-time F says. Without `rs274` that check is skipped and
//! says so, unless `MGR_REQUIRE_RS274` is set, when a missing `rs274` fails.

use std::f64::consts::{PI, TAU};

use glam::DVec2;
use mgr::making::rotary::{from_column_layout, wrap, Wrap};
use mgr::place::cases;
use mgr::place::surface::Cylinder;
use mgr::shape::{Element, Shape};
use mgr::toolpath::gcode::Dialect;
use mgr::toolpath::ir::{Tool, ToolKind};
use mgr::toolpath::rotary::{self, ASense, Axes, RotaryMove, RotaryToolpath};

use crate::common;

fn vbit() -> Tool {
    Tool {
        number: None,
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
    grid_column_for(ASense::StockCcw)
}

/// [`grid_column`] for a machine whose A turns the stock the given way.
fn grid_column_for(sense: ASense) -> RotaryToolpath {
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
    spec.a_sense = sense;
    wrap(&from_column_layout(&strip), &spec).expect("the strip fits")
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
    let tp = wrap(&from_column_layout(&case.layout), &spec).unwrap();
    for b in &tp.blocks {
        for m in &b.moves {
            let p = m.end();
            assert!(p.a.abs() <= 135.0 + 1e-6, "{p:?} in the wall");
        }
    }
    check_with_rs274(&tp, "mama-hatun");
    let whole = cases::column_strip(150.0, 300.0, case.grid_radius);
    let e = wrap(&from_column_layout(&whole), &spec).unwrap_err();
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
    tp.append(wrap(&s, &spec).unwrap()).unwrap();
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
    wrap(&s, &spec).unwrap()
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

/// The G-code of a job, its lines split into words.
fn words(tp: &RotaryToolpath) -> Vec<Vec<String>> {
    rotary::write(tp, Dialect::LinuxCnc).unwrap()[0]
        .1
        .lines()
        .map(|l| l.split_whitespace().map(str::to_string).collect())
        .collect()
}

/// `cw` is `ccw` for a machine of the other sense: the same moves with every A negated, and the
/// same development move for move; the files differ only in their A words and the two header
/// lines that say the sense; rs274 reads the clockwise one back as its IR.
fn check_senses(ccw: &RotaryToolpath, cw: &RotaryToolpath, name: &str) {
    assert_eq!(
        (ccw.a_sense, cw.a_sense),
        (ASense::StockCcw, ASense::StockCw)
    );
    assert_eq!(ccw.blocks.len(), cw.blocks.len());
    let mut turned = 0;
    for (b, c) in ccw.blocks.iter().zip(&cw.blocks) {
        assert_eq!(b.moves.len(), c.moves.len(), "{name}: move count");
        for (m, n) in b.moves.iter().zip(&c.moves) {
            let (p, q) = (m.end(), n.end());
            assert_eq!(
                matches!(m, RotaryMove::Feed(_)),
                matches!(n, RotaryMove::Feed(_))
            );
            assert!(
                p.x == q.x && p.z == q.z && p.a == -q.a,
                "{name}: {p:?} against {q:?}"
            );
            turned += usize::from(p.a.abs() > 1.0);
        }
    }
    assert!(turned > 10, "{name}: the job goes round the column");
    // The development is the layout whichever way A turns.
    let (d, e) = (rotary::development(ccw), rotary::development(cw));
    assert_eq!(d.stock, e.stock);
    assert_eq!(d.blocks.len(), e.blocks.len());
    for (b, c) in d.blocks.iter().zip(&e.blocks) {
        assert_eq!(b.moves.len(), c.moves.len());
        for (m, n) in b.moves.iter().zip(&c.moves) {
            assert_eq!(std::mem::discriminant(m), std::mem::discriminant(n));
            assert!(
                (m.end() - n.end()).abs().max_element() <= 1e-9,
                "{name}: development {m:?} against {n:?}"
            );
        }
    }
    // The files: word for word the same but for A (negated) and the sense in the header.
    let (f, g) = (words(ccw), words(cw));
    assert_eq!(f.len(), g.len());
    let mut header = Vec::new();
    for (i, (l, k)) in f.iter().zip(&g).enumerate() {
        if l.first().is_some_and(|w| w.starts_with('(')) {
            if l != k {
                header.push(i);
            }
            continue;
        }
        assert_eq!(l.len(), k.len(), "{name}: line {i}");
        for (u, v) in l.iter().zip(k) {
            match (u.strip_prefix('A'), v.strip_prefix('A')) {
                (Some(a), Some(b)) => {
                    let (a, b): (f64, f64) = (a.parse().unwrap(), b.parse().unwrap());
                    assert_eq!(a, -b, "{name}: line {i}: {u} against {v}");
                }
                _ => assert_eq!(u, v, "{name}: line {i}"),
            }
        }
    }
    assert_eq!(
        header,
        [2, 4],
        "{name}: the header lines that say the sense"
    );
    let text = |w: &[String]| w.join(" ");
    assert_eq!(
        text(&g[4]),
        "(the layout reads unmirrored when positive A turns the stock clockwise seen from +X)"
    );
    assert_eq!(
        text(&f[4]),
        "(the layout reads unmirrored when positive A turns the stock counter-clockwise seen from +X)"
    );
    assert!(text(&g[2]).starts_with("(A turns about X; A = -y/R in degrees"));
    assert!(text(&f[2]).starts_with("(A turns about X; A = y/R in degrees"));
    check_with_rs274(cw, &format!("{name}-cw"));
}

#[test]
fn a_job_for_a_stock_turning_clockwise_has_every_a_negated_and_passes_linuxcnc() {
    check_senses(
        &grid_column(),
        &grid_column_for(ASense::StockCw),
        "grid-column",
    );
    // On the engaged column, the proud part centred on A = 0 fits either way.
    let case = cases::mama_hatun_column(150.0, 300.0, 0.75, 6).unwrap();
    let layout = from_column_layout(&case.layout);
    let mut spec = Wrap::on(&case.column, vbit(), 1.5);
    let ccw = wrap(&layout, &spec).unwrap();
    spec.a_sense = ASense::StockCw;
    let cw = wrap(&layout, &spec).unwrap();
    check_senses(&ccw, &cw, "mama-hatun");
    // Two tools on one column, joined for the same machine.
    let mut two = Vec::new();
    for sense in ASense::ALL {
        let mut tp = grid_column_for(sense);
        let flat = Tool {
            kind: ToolKind::Flat,
            diameter: 1.0,
            feed: 300.0,
            plunge: 100.0,
            ..vbit()
        };
        let s = Shape::from_elements([Element::circle(DVec2::new(10.0, 20.0), 3.0)]);
        let mut spec = Wrap::new(30.0, flat, 0.3);
        spec.a_sense = sense;
        tp.append(wrap(&s, &spec).unwrap()).unwrap();
        two.push(tp);
    }
    check_senses(&two[0], &two[1], "two-tools");
}

/// The rotary job a program ends with.
fn job_of(src: &str) -> RotaryToolpath {
    use mgr::diag::SourceFile;
    use mgr::eval::{run_source, Loader, Value};
    use mgr::making::Making;
    let out = run_source(&SourceFile::new("test.mgr", src), Loader::default());
    let rendered: String = out.diagnostics.iter().map(|d| d.render_plain()).collect();
    assert!(!out.has_errors(), "{src}\n{rendered}");
    match out.value {
        Some(Value::Making(m)) => match m.as_ref() {
            Making::RotaryJob(tp) => (**tp).clone(),
            other => panic!("not a rotary job: {}", other.type_name()),
        },
        other => panic!("not a rotary job: {other:?}"),
    }
}

/// The first error of a program that must fail, with its code, rendered.
fn diagnostic(src: &str) -> String {
    use mgr::diag::SourceFile;
    use mgr::eval::{run_source, Loader};
    let out = run_source(&SourceFile::new("test.mgr", src), Loader::default());
    let d = out
        .diagnostics
        .iter()
        .find(|d| d.is_error())
        .unwrap_or_else(|| panic!("should fail:\n{src}"));
    format!("[{}]\n{}", d.code, d.render_plain())
}

const CARVE: &str = "let col = column(30mm, 60mm, proud: 0.75)\ncarve_column(col, circle((10mm, 30mm), 8mm) + segment((-20mm, 10mm), (25mm, 50mm)), flat(2mm, flute: 10mm, feed: 600, plunge: 200), 1mm";

#[test]
fn a_program_chooses_the_sense_of_a_and_a_bad_one_is_a_diagnostic() {
    let default = job_of(&format!("{CARVE})"));
    let ccw = job_of(&format!("{CARVE}, a_axis: \"stock-ccw\")"));
    let cw = job_of(&format!("{CARVE}, a_axis: \"stock-cw\")"));
    assert_eq!(default, ccw, "stock-ccw is the default");
    check_senses(&ccw, &cw, "program");
    insta::assert_snapshot!(
        "bad-a-axis",
        diagnostic(&format!("{CARVE}, a_axis: \"clockwise\")"))
    );
    // Not a string at all: a type mismatch, not a panic.
    let d = diagnostic(&format!("{CARVE}, a_axis: 1)"));
    assert!(d.contains("type-mismatch"), "{d}");
}
