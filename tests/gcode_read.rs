//! G-code read back into the toolpath IR: every example file mgr wrote reads back as the IR it
//! was written from; units, incremental moves, modal motion and arcs; every unsupported word a
//! diagnostic naming its line; the `--tool` and `--stock` specs.

use glam::{DVec2, DVec3};
use mgr::diag::SourceFile;
use mgr::eval::{run_source, Loader, Value};
use mgr::making::Making;
use mgr::toolpath::ir::{Move, Stock, Tool, ToolKind, Toolpath};
use mgr::toolpath::read::{parse_stock_spec, parse_tool_spec, read_gcode, read_gcode_named};

fn stock() -> Stock {
    parse_stock_spec("100x100x20").unwrap()
}

fn flat(d: f64) -> Tool {
    parse_tool_spec(&format!("1=flat:{d}")).unwrap().1
}

fn one_tool() -> Vec<(u32, Tool)> {
    vec![(1, flat(2.0))]
}

fn read(text: &str) -> Toolpath {
    match read_gcode(text, &one_tool(), stock()) {
        Ok(tp) => tp,
        Err(e) => panic!("{}", e.render_plain()),
    }
}

fn moves(tp: &Toolpath) -> Vec<Move> {
    tp.blocks.iter().flat_map(|b| b.moves.clone()).collect()
}

fn close(a: DVec3, b: DVec3, tol: f64) -> bool {
    (a - b).abs().max_element() <= tol
}

fn same_move(a: &Move, b: &Move, tol: f64) -> bool {
    match (a, b) {
        (Move::Rapid(p), Move::Rapid(q)) | (Move::Linear(p), Move::Linear(q)) => close(*p, *q, tol),
        (
            Move::Arc {
                to: p,
                center: c,
                ccw: d,
            },
            Move::Arc {
                to: q,
                center: e,
                ccw: f,
            },
        ) => d == f && close(*p, *q, tol) && (*c - *e).abs().max_element() <= tol,
        _ => false,
    }
}

/// The jobs the examples make, by emit name.
fn example_jobs() -> Vec<(String, Toolpath)> {
    let mut paths: Vec<_> = std::fs::read_dir("examples")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "mgr"))
        .collect();
    paths.sort();
    let mut jobs = Vec::new();
    for p in paths {
        let text = std::fs::read_to_string(&p).unwrap();
        let out = run_source(
            &SourceFile::new(p.display().to_string(), text),
            Loader::default(),
        );
        for e in &out.emits {
            if let Value::Making(m) = &e.value {
                if let Making::Job(tp, _) = m.as_ref() {
                    jobs.push((e.name.clone(), tp.clone()));
                }
                // A flat archstone's job is written for the tile lying face up.
                if let Making::SurfaceJob(j) = m.as_ref() {
                    if let Some(tp) = j.flat_job() {
                        jobs.push((e.name.clone(), tp));
                    }
                }
            }
        }
    }
    jobs
}

/// The moves a file written from `tp` for `tools` (indices) should read back as: the IR's
/// moves of those tools, and the writer's closing rise unless the IR ends at the safe height.
fn expected(tp: &Toolpath, tools: &[usize]) -> Vec<(usize, Move)> {
    let mut out: Vec<(usize, Move)> = Vec::new();
    for b in tp.blocks.iter().filter(|b| tools.contains(&b.tool)) {
        out.extend(b.moves.iter().map(|m| (b.tool, *m)));
    }
    if let Some(&(t, last)) = out.last() {
        let end = last.end();
        if end.z != tp.safe_z {
            out.push((t, Move::Rapid(DVec3::new(end.x, end.y, tp.safe_z))));
        }
    }
    out
}

fn check_file(path: &str, tp: &Toolpath, tools: &[usize]) {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let defs: Vec<(u32, Tool)> = tools
        .iter()
        .map(|&t| (t as u32 + 1, tp.tools[t].clone()))
        .collect();
    let got = match read_gcode_named(path, &text, &defs, tp.stock.clone()) {
        Ok(g) => g,
        Err(e) => panic!("{}", e.render_plain()),
    };
    assert_eq!(got.safe_z, tp.safe_z, "{path}: safe z");
    assert_eq!(got.stock, tp.stock);
    let want = expected(tp, tools);
    let have: Vec<(usize, Move)> = got
        .blocks
        .iter()
        .flat_map(|b| b.moves.iter().map(move |m| (tools[b.tool], *m)))
        .collect();
    assert_eq!(have.len(), want.len(), "{path}: move count");
    for (k, (h, w)) in have.iter().zip(&want).enumerate() {
        assert_eq!(
            h.0,
            w.0,
            "{path}: move {k} with tool {} not {}",
            h.0 + 1,
            w.0 + 1
        );
        assert!(
            same_move(&h.1, &w.1, 1e-4 + 1e-9),
            "{path}: move {k}: read {:?}, wrote {:?}",
            h.1,
            w.1
        );
    }
    // Feeds and speeds come back too.
    for (k, &t) in tools.iter().enumerate() {
        let (a, b) = (&got.tools[k], &tp.tools[t]);
        assert_eq!(
            (a.feed, a.plunge, a.spindle),
            (b.feed, b.plunge, b.spindle),
            "{path}: tool {}",
            t + 1
        );
        assert_eq!((a.kind, a.diameter), (b.kind, b.diameter));
    }
    // One block per tool change.
    let changes = text.matches(" M6").count().max(1);
    assert_eq!(got.blocks.len(), changes, "{path}: blocks");
    for (k, b) in got.blocks.iter().enumerate() {
        assert_eq!(b.phase, k as u32 + 1);
        assert!(b.rule.starts_with("G-code from line "), "{}", b.rule);
    }
}

#[test]
fn every_example_file_reads_back_as_the_ir_that_wrote_it() {
    let jobs = example_jobs();
    assert!(!jobs.is_empty());
    let mut files = 0;
    for (name, tp) in &jobs {
        let mut used: Vec<usize> = Vec::new();
        for b in &tp.blocks {
            if !used.contains(&b.tool) {
                used.push(b.tool);
            }
        }
        check_file(&format!("examples/out/{name}.ngc"), tp, &used);
        check_file(&format!("examples/out/{name}.mach3.tap"), tp, &used);
        files += 2;
        if used.len() == 1 {
            check_file(&format!("examples/out/{name}.grbl.nc"), tp, &used);
            files += 1;
        } else {
            for &t in &used {
                check_file(&format!("examples/out/{name}-t{}.grbl.nc", t + 1), tp, &[t]);
                files += 1;
            }
        }
    }
    // Every 3-axis G-code file in examples/out was checked (rotary jobs, with their A axis,
    // are checked by rs274 in tests/rotary.rs).
    let on_disk = std::fs::read_dir("examples/out")
        .unwrap()
        .filter(|e| {
            let p = e.as_ref().unwrap().path();
            let n = p.file_name().unwrap().to_string_lossy().to_string();
            let rotary =
                std::fs::read_to_string(&p).is_ok_and(|t| t.starts_with("(mgr rotary toolpath"));
            (n.ends_with(".ngc") || n.ends_with(".grbl.nc") || n.ends_with(".mach3.tap")) && !rotary
        })
        .count();
    assert_eq!(files, on_disk);
}

#[test]
fn inches_become_millimetres() {
    let tp = read("G20 G90\nG0 X1 Y2 Z0.5\nG1 Z-0.1 F10\nG1 X2 F20\nG21\nG1 X60\n");
    let m = moves(&tp);
    assert!(same_move(
        &m[0],
        &Move::Rapid(DVec3::new(25.4, 50.8, 12.7)),
        1e-9
    ));
    assert!(same_move(
        &m[1],
        &Move::Linear(DVec3::new(25.4, 50.8, -2.54)),
        1e-9
    ));
    assert!(same_move(
        &m[2],
        &Move::Linear(DVec3::new(50.8, 50.8, -2.54)),
        1e-9
    ));
    assert!(same_move(
        &m[3],
        &Move::Linear(DVec3::new(60.0, 50.8, -2.54)),
        1e-9
    ));
    assert!((tp.safe_z - 12.7).abs() < 1e-9);
    assert!(
        (tp.tools[0].plunge - 254.0).abs() < 1e-9,
        "feeds in inches per minute"
    );
    assert!((tp.tools[0].feed - 508.0).abs() < 1e-9);
}

#[test]
fn incremental_moves_add_up() {
    let tp = read("G90 G0 Z5\nG0 X10 Y10\nG91\nG1 Z-6 F100\nX5\nY5 Z-1\nG90 G1 X0\n");
    let ends: Vec<DVec3> = moves(&tp).iter().map(Move::end).collect();
    assert_eq!(
        ends,
        vec![
            DVec3::new(10.0, 10.0, 5.0),
            DVec3::new(10.0, 10.0, -1.0),
            DVec3::new(15.0, 10.0, -1.0),
            DVec3::new(15.0, 15.0, -2.0),
            DVec3::new(0.0, 15.0, -2.0),
        ]
    );
}

#[test]
fn motion_is_modal_and_comments_numbers_and_case_are_ignored() {
    let text = "%\n(a job)\nn10 g0 z5 ; up\nN20 G0X1Y1\n\nN30 G1 Z-1 F100 (down)\nX2\nY2\n  x 3 y 3\ng0 z5\n%\n";
    let tp = read(text);
    let m = moves(&tp);
    // The first rise goes nowhere from the start at the safe height.
    assert_eq!(m.len(), 6, "{m:?}");
    assert!(matches!(m[1], Move::Linear(_)) && matches!(m[4], Move::Linear(_)));
    assert_eq!(m[4].end(), DVec3::new(3.0, 3.0, -1.0));
    assert!(matches!(m[5], Move::Rapid(p) if p == DVec3::new(3.0, 3.0, 5.0)));
}

#[test]
fn arcs_take_their_centres_from_i_j_or_r() {
    let tp = read("G0 X10 Y0 Z0\nG1 Z-1 F100\nG3 X0 Y10 I-10 J0\nG2 X10 Y0 R10\nG2 X-10 Y0 R-10\nG3 X-10 Y0 I10 Z-2\n");
    let m = moves(&tp);
    let arc = |k: usize| match m[k] {
        Move::Arc { to, center, ccw } => (to, center, ccw),
        _ => panic!("move {k} is not an arc"),
    };
    assert_eq!(arc(2), (DVec3::new(0.0, 10.0, -1.0), DVec2::ZERO, true));
    // From (0, 10) clockwise to (10, 0), the short way: about the origin.
    let (_, c, ccw) = arc(3);
    assert!(!ccw && c.length() < 1e-9, "{c}");
    // From (10, 0) clockwise to (-10, 0) with R -10: a half circle, centre at the origin.
    let (_, c, _) = arc(4);
    assert!(c.length() < 1e-6, "{c}");
    // A full helical circle.
    let (to, c, ccw) = arc(5);
    assert!(ccw && to == DVec3::new(-10.0, 0.0, -2.0) && c == DVec2::ZERO);
    let e = read_gcode("G1 X10 F100\nG2 X20 Y0 I3 J0\n", &one_tool(), stock()).unwrap_err();
    assert_eq!(e.code, "mgr::gcode::arc");
    let e = read_gcode("G1 X10 F100\nG2 X20\n", &one_tool(), stock()).unwrap_err();
    assert_eq!(e.code, "mgr::gcode::arc");
    let e = read_gcode("G1 X10 F100\nG2 X10 R5\n", &one_tool(), stock()).unwrap_err();
    assert_eq!(e.code, "mgr::gcode::arc");
    let e = read_gcode("G1 X10 F100\nG2 X30 R5\n", &one_tool(), stock()).unwrap_err();
    assert_eq!(e.code, "mgr::gcode::arc");
}

#[test]
fn tools_start_blocks_and_the_start_is_at_the_safe_height() {
    let tools = vec![(1, flat(2.0)), (7, parse_tool_spec("7=v:6:60").unwrap().1)];
    let text = "G0 Z8\nT7 M6\nS12000 M3\nG0 X1 Y1\nG1 Z-1 F200\nG1 X5 F700\nG0 Z8\nT1 M6\nG0 X2\nG1 Z-2 F100\nG0 Z8\nM5\nM30\nG1 X100\n";
    let tp = read_gcode(text, &tools, stock()).unwrap();
    assert_eq!(tp.safe_z, 8.0);
    assert_eq!(tp.blocks.len(), 2);
    assert_eq!((tp.blocks[0].tool, tp.blocks[0].phase), (1, 1));
    assert_eq!((tp.blocks[1].tool, tp.blocks[1].phase), (0, 2));
    assert_eq!(tp.blocks[0].rule, "G-code from line 2");
    assert!(tp.blocks[0].phase_name.starts_with("T7: V-bit"));
    // The opening rise goes nowhere from (0, 0, safe z); nothing after M30 is read.
    assert_eq!(
        tp.blocks[0].moves[0],
        Move::Rapid(DVec3::new(1.0, 1.0, 8.0))
    );
    assert!(moves(&tp).iter().all(|m| m.end().x < 100.0));
    assert_eq!(
        (tp.tools[1].plunge, tp.tools[1].feed, tp.tools[1].spindle),
        (200.0, 700.0, 12000.0)
    );

    // With several tools and none chosen, a cut is an error; with one, it is that one.
    let e = read_gcode("G1 X1 F100\n", &tools, stock()).unwrap_err();
    assert_eq!(e.code, "mgr::gcode::no-tool");
    assert!(
        e.help.as_deref().unwrap_or("").contains("T1, T7"),
        "{:?}",
        e.help
    );
    assert_eq!(read("G1 X1 F100\n").blocks[0].tool, 0);
    // Rapids alone never need a tool; with no Z anywhere the safe height is 5 mm.
    let tp = read_gcode("G0 X1\n", &tools, stock()).unwrap();
    assert!(tp.blocks.is_empty() && tp.safe_z == 5.0);
    let tp = read("G0 X1\n");
    assert_eq!(moves(&tp), vec![Move::Rapid(DVec3::new(1.0, 0.0, 5.0))]);
}

fn error_of(text: &str) -> mgr::diag::Diagnostic {
    let tools = vec![(1, flat(2.0)), (2, flat(6.0))];
    match read_gcode_named("job.ngc", text, &tools, stock()) {
        Ok(_) => panic!("{text:?} was read"),
        Err(e) => e,
    }
}

#[test]
fn every_unsupported_word_names_its_line() {
    let cases = [
        ("G41", "mgr::gcode::unsupported"),
        ("G42 D1", "mgr::gcode::unsupported"),
        ("G84 X1 Y1 Z-3 R1", "mgr::gcode::unsupported"),
        ("O100 sub", "mgr::gcode::unsupported"),
        ("#1=5", "mgr::gcode::unsupported"),
        ("G0 A10", "mgr::gcode::unsupported"),
        ("G1 X#1", "mgr::gcode::unsupported"),
        ("G1 X[1+2]", "mgr::gcode::unsupported"),
        ("G0 @1 ^30", "mgr::gcode::unsupported"),
        ("G95", "mgr::gcode::unsupported"),
        ("G18 G81 X1 Z-1 R1", "mgr::gcode::unsupported"),
        ("M98 P100", "mgr::gcode::unsupported"),
        ("G1 X1.2.3", "mgr::gcode::syntax"),
        ("G1 X", "mgr::gcode::syntax"),
        ("G1 X99999999999", "mgr::gcode::syntax"),
        ("G1 X1 X2", "mgr::gcode::syntax"),
        ("G0 G1 X1", "mgr::gcode::syntax"),
        ("G1 X1 (no end", "mgr::gcode::syntax"),
        ("G1 X1 (a (nested) comment)", "mgr::gcode::syntax"),
        ("G4", "mgr::gcode::syntax"),
        ("G81 X1 Y1 Z-1", "mgr::gcode::syntax"),
        ("G83 X1 Y1 Z-1 R1", "mgr::gcode::syntax"),
        (
            "G10 L2 P1 X1\nG0 X1\nG18 G2 X5 Z-1 I2 K0",
            "mgr::gcode::arc",
        ),
        ("G17 G2 X5 Y0 I2 K1", "mgr::gcode::syntax"),
        ("G80\nX1", "mgr::gcode::syntax"),
        ("G1 X1 I2", "mgr::gcode::syntax"),
        ("T1.5", "mgr::gcode::syntax"),
        ("T9 M6", "mgr::gcode::unknown-tool"),
        ("M6", "mgr::gcode::no-tool"),
    ];
    let mut shown = String::new();
    for (body, code) in cases {
        // Two lines before the one at fault.
        let text = format!("G21 G90\nG0 Z5\n{body}\n");
        let e = error_of(&text);
        assert_eq!(e.code, code, "{body}: {}", e.render_plain());
        let line = 3 + body.matches('\n').count();
        assert!(
            e.message.starts_with(&format!("line {line}: ")),
            "{body}: {}",
            e.message
        );
        assert!(!e.labels.is_empty(), "{body}: points at the word");
        shown.push_str(&format!("── {body:?}\n{}\n", e.render_plain()));
    }
    insta::assert_snapshot!(shown);
}

#[test]
fn an_unknown_tool_lists_the_defined_ones() {
    let e = error_of("T3 M6\n");
    assert_eq!(e.code, "mgr::gcode::unknown-tool");
    assert!(e.message.contains("tool 3"));
    assert!(e.help.unwrap().contains("T1, T2"));
    let e = read_gcode("T1\n", &[], stock()).unwrap_err();
    assert!(e.help.unwrap().contains("no tools are defined"));
}

#[test]
fn no_input_makes_it_panic() {
    let long = "G1 X".to_string() + &"9".repeat(400);
    let inputs = [
        "",
        "\n\n\n",
        "%",
        "garbage",
        "G1 XNaN",
        "G1 X1e400",
        "G1 X-",
        "G1 X.",
        long.as_str(),
        "G2 X0 Y0 I0 J0",
        "G2 X1 Y0 R0.4",
        "G1 X1e3 F-5",
        "(",
        ")",
        "G1 X1 ; (",
        "\u{feff}G0 X1",
        "G0 X1 é",
        "Ü",
        "G9999999999999999999",
        "M-3",
        "T-1",
        "G1 Z-1\r\nG1 X5\r\n",
        "G91 G0 Z1\nG0 Z1\n",
    ];
    for text in inputs {
        let _ = read_gcode(text, &one_tool(), stock());
        let _ = read_gcode(text, &[], stock());
    }
    // Random lines of G-code's own characters.
    let alphabet = b"GXYZIJRFMSTNgx0123456789012345678901234567.-+ ()%;#\n";
    let mut seed = 12345u64;
    for _ in 0..3000 {
        let mut text = String::new();
        for _ in 0..40 {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            text.push(alphabet[(seed >> 33) as usize % alphabet.len()] as char);
        }
        let _ = read_gcode(&text, &one_tool(), stock());
    }
    // A byte-order mark is skipped; CRLF line ends read like plain ones.
    assert_eq!(moves(&read("\u{feff}G0 X1\n")).len(), 1);
    assert_eq!(moves(&read("G1 Z-1 F9\r\nG1 X5\r\n")).len(), 2);
}

#[test]
fn tool_specs_read_and_bad_ones_say_why() {
    let (n, t) = parse_tool_spec("1=flat:2").unwrap();
    assert_eq!((n, t.kind, t.diameter), (1, ToolKind::Flat, 2.0));
    assert_eq!(t.flute_length, 10.0);
    let (n, t) = parse_tool_spec("2=v:6:60").unwrap();
    assert_eq!(n, 2);
    assert!(
        matches!(t.kind, ToolKind::V { angle, tip } if (angle.to_degrees() - 60.0).abs() < 1e-9 && tip == 0.0)
    );
    let (_, t) = parse_tool_spec("3=v:6").unwrap();
    assert!(
        matches!(t.kind, ToolKind::V { angle, .. } if (angle.to_degrees() - 90.0).abs() < 1e-9)
    );
    let (_, t) = parse_tool_spec("3=v:6:30:0.2").unwrap();
    assert!(matches!(t.kind, ToolKind::V { tip, .. } if tip == 0.2));
    let (_, t) = parse_tool_spec("4=bull:8").unwrap();
    assert_eq!(t.kind, ToolKind::Bull { corner: 2.0 });
    let (_, t) = parse_tool_spec("4=bull:8:1").unwrap();
    assert_eq!(t.kind, ToolKind::Bull { corner: 1.0 });
    let (_, t) = parse_tool_spec("5=drill:3").unwrap();
    assert!(
        matches!(t.kind, ToolKind::Drill { point } if (point.to_degrees() - 118.0).abs() < 1e-9)
    );
    let (_, t) = parse_tool_spec("6=ball:12.7").unwrap();
    assert_eq!(t.kind, ToolKind::Ball);
    assert!((t.flute_length - 38.1).abs() < 1e-9);

    let err = |s: &str| parse_tool_spec(s).unwrap_err();
    assert_eq!(
        err("1=cone:3"),
        "unknown tool kind 'cone': expected flat, ball, v, bull or drill"
    );
    insta::assert_snapshot!([
        "flat:2",
        "x=flat:2",
        "1=flat",
        "1=flat:",
        "1=flat:-2",
        "1=flat:abc",
        "1=flat:2:3",
        "1=v:6:200",
        "1=v:6:60:7",
        "1=bull:6:4",
        "1=drill:3:0",
        "1=ball:NaN",
        "1=v:6:60:0:1",
    ]
    .iter()
    .map(|s| format!("{s:14} → {}", err(s)))
    .collect::<Vec<_>>()
    .join("\n"));
}

#[test]
fn stock_specs_read_and_bad_ones_say_why() {
    assert_eq!(
        parse_stock_spec("300x300x18").unwrap(),
        Stock::Block {
            width: 300.0,
            depth: 300.0,
            thickness: 18.0,
            material: "unnamed material".into()
        }
    );
    assert!(
        matches!(parse_stock_spec(" 120.5 X 80 x 6.35 ").unwrap(), Stock::Block { width, thickness, .. } if width == 120.5 && thickness == 6.35)
    );
    for bad in [
        "300x300",
        "300x300x0",
        "axbxc",
        "",
        "1x2x3x4",
        "-1x2x3",
        "inf x 2 x 3",
    ] {
        let e = parse_stock_spec(bad).unwrap_err();
        assert!(e.contains("stock"), "{bad}: {e}");
    }
    assert_eq!(
        parse_stock_spec("300x300").unwrap_err(),
        "expected the stock as WIDTHxDEPTHxTHICKNESS in mm, e.g. 300x300x18, not '300x300'"
    );
}

// ---------------------------------------------------------------------------------------------
// Other programs' G-code: LinuxCNC's samples through both readers, post-processors' styles.

use crate::common;

use mgr::stone::{sim, Stone};
use mgr::toolpath::read::{read_with, ReadBy, Reader, Tools};

/// LinuxCNC's milling samples, read from the installed package at test time (they are GPL:
/// never copied here).
const SAMPLES: &[&str] = &[
    "3D_Chips",
    "arcspiral",
    "daisy",
    "flowsnake",
    "spiral",
    "tort",
    "hole-circle",
    "g881",
    "comp",
    "polar",
    "skeleton",
];

/// Where linuxcnc-uspace puts its sample programs; `None` (the test skipped) when rs274 or
/// they are missing, a failure when CI requires them.
pub(crate) fn samples_dir() -> Option<std::path::PathBuf> {
    common::rs274::find()?;
    let dir = std::path::PathBuf::from("/usr/share/linuxcnc/ncfiles");
    if SAMPLES
        .iter()
        .all(|s| dir.join(format!("{s}.ngc")).is_file())
    {
        return Some(dir);
    }
    if std::env::var_os("MGR_REQUIRE_RS274").is_some() {
        panic!(
            "MGR_REQUIRE_RS274 is set but LinuxCNC's sample programs are not in {}",
            dir.display()
        );
    }
    eprintln!("SKIPPED: LinuxCNC's sample programs are not installed");
    None
}

fn any_flat(d: f64) -> Tools {
    Tools {
        listed: Vec::new(),
        others: Some(flat(d)),
    }
}

fn read_as(reader: Reader, name: &str, text: &str, tools: &Tools) -> (Toolpath, ReadBy) {
    match read_with(reader, name, text, tools, stock()) {
        Ok((r, by, _)) => (r.toolpath, by),
        Err(e) => panic!("{name}: {}", e.render_plain()),
    }
}

fn same_moves(name: &str, a: &Toolpath, b: &Toolpath, tol: f64) {
    let (ma, mb) = (moves(a), moves(b));
    assert_eq!(ma.len(), mb.len(), "{name}: move counts");
    for (k, (x, y)) in ma.iter().zip(&mb).enumerate() {
        assert!(
            same_move(x, y, tol),
            "{name}: move {k}: {x:?} against {y:?}"
        );
    }
}

/// The canonical calls of rs274 written back as plain moves (G0 G1, arcs with absolute
/// centres) in millimetres: LinuxCNC's expansion of the program, for the native reader. Units
/// and planes are read from the call's words, the rest through `common::rs274::calls`.
fn plain_expansion(canon: &str) -> String {
    let mut out = String::from("G21 G90 G90.1\n");
    let mut unit = 1.0;
    let mut off = DVec3::ZERO;
    let mut g92 = DVec3::ZERO;
    let mut plane = 0;
    let f = |v: f64| format!("{v:.6}");
    for line in canon.lines() {
        if line.contains("USE_LENGTH_UNITS") {
            unit = if line.contains("INCHES") { 25.4 } else { 1.0 };
        }
        if line.contains("SELECT_PLANE") {
            plane = if line.contains("XZ") {
                1
            } else if line.contains("YZ") {
                2
            } else {
                0
            };
        }
        let Some((name, args)) = common::rs274::calls(line).into_iter().next() else {
            continue;
        };
        match name.as_str() {
            "SET_G5X_OFFSET" if args.len() >= 4 => {
                off = DVec3::new(args[1], args[2], args[3]) * unit
            }
            "SET_G92_OFFSET" if args.len() >= 3 => {
                g92 = DVec3::new(args[0], args[1], args[2]) * unit
            }
            "SELECT_TOOL" => out.push_str(&format!("T{}\n", args[0])),
            "CHANGE_TOOL" => out.push_str("M6\n"),
            "STRAIGHT_TRAVERSE" | "STRAIGHT_FEED" => {
                let p = DVec3::new(args[0], args[1], args[2]) * unit + off + g92;
                if name == "STRAIGHT_TRAVERSE" && args[2] >= 3000.0 {
                    // The home rs274 was given: the safe height.
                    out.push_str(&format!("G0 X{} Y{}\nG91 G28 Z0\nG90\n", f(p.x), f(p.y)));
                    continue;
                }
                let g = if name == "STRAIGHT_TRAVERSE" {
                    "G0"
                } else {
                    "G1"
                };
                out.push_str(&format!("{g} X{} Y{} Z{}\n", f(p.x), f(p.y), f(p.z)));
            }
            "ARC_FEED" => {
                let o = off + g92;
                // First and second axis of the plane, the third, and the centre's letters.
                let ([a, b, c], [ca, cb], code) = [
                    ([0, 1, 2], ["I", "J"], "G17"),
                    ([2, 0, 1], ["K", "I"], "G18"),
                    ([1, 2, 0], ["J", "K"], "G19"),
                ][plane];
                let axis = ["X", "Y", "Z"];
                let g = if args[4] > 0.0 { "G3" } else { "G2" };
                let turns = args[4].abs().round() as i64;
                out.push_str(&format!(
                    "{code} {g} {}{} {}{} {}{} {ca}{} {cb}{}{}\n",
                    axis[a],
                    f(args[0] * unit + o[a]),
                    axis[b],
                    f(args[1] * unit + o[b]),
                    axis[c],
                    f(args[5] * unit + o[c]),
                    f(args[2] * unit + o[a]),
                    f(args[3] * unit + o[b]),
                    if turns > 1 {
                        format!(" P{turns}")
                    } else {
                        String::new()
                    }
                ));
            }
            _ => {}
        }
    }
    out
}

fn volume(tp: &Toolpath, res: f64) -> f64 {
    let mut s = Stone::new(&tp.stock, res, 1 << 30).unwrap();
    sim::simulate(&mut s, tp, &sim::SimOptions { progress: None }).unwrap();
    s.removed_volume()
}

/// Centre the job on a block that holds it all.
fn on_block(tp: &Toolpath) -> Toolpath {
    use mgr::toolpath::read::place;
    let (stock, zero) = place::auto_stock(tp, 0.0).expect("it cuts");
    let mut t = place::translated(tp, zero.extend(0.0));
    t.stock = stock;
    t
}

#[test]
fn linuxcnc_samples_read_alike_by_both_readers_and_by_rs274s_expansion() {
    let Some(dir) = samples_dir() else { return };
    let rs = common::rs274::find().unwrap();
    let tools = any_flat(3.0);
    let tmp = std::env::temp_dir().join(format!("mgr-samples-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let mut table = String::new();
    for n in 1..=99 {
        table.push_str(&format!("T{n} P{n} D{:.6} Z0 ;\n", 3.0 / 25.4));
    }
    std::fs::write(tmp.join("tools.tbl"), table).unwrap();
    let mut summary = String::new();
    for name in SAMPLES {
        let path = dir.join(format!("{name}.ngc"));
        let text = std::fs::read_to_string(&path).unwrap();
        let (by_lcnc, _) = read_as(Reader::Linuxcnc, name, &text, &tools);
        let (by_auto, by) = read_as(Reader::Auto, name, &text, &tools);
        // Both readers agree where the native one reads the file (to rs274's 4 decimals).
        if by == ReadBy::Native {
            same_moves(name, &by_auto, &by_lcnc, 3e-3);
        } else {
            same_moves(name, &by_auto, &by_lcnc, 0.0);
        }
        // rs274's expansion into plain moves, read natively, is the same job.
        let canon = common::rs274::run(&rs, &tmp, &tmp.join("tools.tbl"), None, &path);
        let plain = plain_expansion(&canon);
        let (by_plain, _) = read_as(Reader::Native, "expansion", &plain, &tools);
        same_moves(name, &by_plain, &by_lcnc, 3e-3);
        let n = by_lcnc.move_count();
        if n == 0 {
            summary.push_str(&format!("{name}: no moves\n"));
            continue;
        }
        let Some(_) = mgr::toolpath::read::place::cutting_extent(&by_lcnc, 0.0) else {
            summary.push_str(&format!("{name}: {n} moves, none below z = 0\n"));
            continue;
        };
        // Simulated alike: the native (or expanded) reading against LinuxCNC's.
        let (a, b) = (on_block(&by_lcnc), on_block(&by_plain));
        let (va, vb) = (volume(&a, 0.5), volume(&b, 0.5));
        assert!(
            (va - vb).abs() <= 1e-3 * va.max(1.0),
            "{name}: {va} mm^3 by LinuxCNC's reading, {vb} by its expansion"
        );
        summary.push_str(&format!(
            "{name}: {n} moves, read {} by auto\n",
            if by == ReadBy::Native {
                "natively"
            } else {
                "by LinuxCNC"
            }
        ));
    }
    let _ = std::fs::remove_dir_all(&tmp);
    insta::assert_snapshot!(summary);
}

/// The post-processors' files cut round x 5..35, y 5..15, 1 mm deep, with a 3 mm flat end
/// mill: Fusion 360's style a stadium (round ends of radius 5, x 15..45), VCarve's and
/// Estlcam's a rectangle on the tool's centre, FreeCAD's (made by FreeCAD 0.20 itself,
/// `make_freecad_post.py`) a profile outside the 30 × 10 box. Swept areas: 2 r L for the
/// stadium (its radius 5 ≥ r); 2 r L + π r² − 4 r² for the centred rectangle (round outer
/// corners, sharp inner ones); 2 r L + π (2r)² for the outside profile.
#[test]
fn post_processors_files_read_and_cut_what_they_say() {
    let r: f64 = 1.5;
    let stadium = 2.0 * r * (60.0 + std::f64::consts::TAU * 5.0);
    let rectangle = 2.0 * r * 80.0 + std::f64::consts::PI * r * r - 4.0 * r * r;
    let outside = 2.0 * r * 80.0 + std::f64::consts::PI * 4.0 * r * r;
    let tools = Tools::of(&[(1, flat(3.0))]);
    let rs = mgr::toolpath::read::find_rs274().is_some() || common::rs274::find().is_some();
    for (file, want) in [
        ("fusion360.ngc", stadium),
        ("vcarve.tap", rectangle),
        ("estlcam.nc", rectangle),
        ("freecad.ngc", outside),
    ] {
        let path = format!("tests/fixtures/gcode/posts/{file}");
        let text = std::fs::read_to_string(&path).unwrap();
        let (tp, by) = read_as(Reader::Native, file, &text, &tools);
        assert_eq!(by, ReadBy::Native);
        let v = volume(&tp, 0.05);
        assert!(
            (v - want).abs() <= 0.01 * want,
            "{file}: removed {v:.2} mm^3, the band is {want:.2}"
        );
        // LinuxCNC's interpreter reads them as the same job (it starts at z = 0, not at the
        // safe height, so a first `G28 G91 Z0` is one rapid more there).
        if rs {
            let (lc, _) = read_as(Reader::Linuxcnc, file, &text, &tools);
            let vl = volume(&lc, 0.05);
            assert!(
                (v - vl).abs() <= 1e-6 * v,
                "{file}: {v} natively, {vl} by LinuxCNC"
            );
        }
    }
}

/// Drilling cycles expand as LinuxCNC's interpreter expands them.
#[test]
fn drilling_cycles_match_linuxcnc() {
    let text = "G21 G90\nG0 Z5\nG0 X0 Y0\nG81 X1 Y1 Z-2 R1 F100\nX3 Y1\nG99 X5 Z-3\nG98 G83 X7 Z-3 R2 Q1\nG80\nG0 Z1\nG73 X9 Z-2 R0.5 Q0.8\nG91 G81 X2 Z-1 R-0.5 L3\nG90 G85 X20 Y5 Z-1 R1\nG89 X22 Z-1 R1 P1\nG82 X24 Z-1 R1 P0.5\nM2\n";
    let tools = Tools::of(&[(1, flat(1.0))]);
    let (native, _) = read_as(Reader::Native, "cycles", text, &tools);
    // LinuxCNC's expansion of the first eleven lines has 64 motions (see the canonical output
    // of rs274); the last three cycles add 4 + 4 + 3.
    assert!(native.move_count() > 40, "{}", native.move_count());
    if common::rs274::find().is_none() {
        return;
    }
    let (lc, _) = read_as(Reader::Linuxcnc, "cycles", text, &tools);
    same_moves("cycles", &native, &lc, 1e-4);
}

/// Work offsets, G92, G53, homes, arcs in G18 and G19 and turns: as LinuxCNC reads them.
#[test]
fn offsets_homes_and_planes_match_linuxcnc() {
    let text = "G21 G90\nG0 Z5\nT1 M6\nG10 L2 P2 X10 Y5\nG55 G0 X0 Y0\nG1 Z-1 F100\nG18 G2 X4 Z-1 I2 K0\nG19 G3 Y4 Z-1 J2 K0\nG17 G2 X0 Y0 I-2 J-2 P2\nG0 Z5\nG92 X0 Y0\nG1 X3 Z-0.5\nG92.1\nG53 G0 Z3\nG28 G91 Z0\nG90\nG54 G0 X1\nG10 L20 P1 X0\nG1 X2 Z-1\nG28.1\nG0 Z4\nG28\nT0 M6\nG0 X1\nM30\n";
    let tools = Tools::of(&[(1, flat(1.0))]);
    let (native, _) = read_as(Reader::Native, "offsets", text, &tools);
    assert!(native.move_count() > 20, "{}", native.move_count());
    if common::rs274::find().is_none() {
        return;
    }
    let (lc, _) = read_as(Reader::Linuxcnc, "offsets", text, &tools);
    same_moves("offsets", &native, &lc, 1e-4);
}

#[test]
fn a_very_long_line_is_shown_cut() {
    let e = error_of(&format!("G21 G90\nG0 Z5 {} #1\n", "N1 ".repeat(22_000)));
    let shown = e.render(false);
    assert!(shown.contains('…'), "{shown}");
    assert!(shown.len() < 4_000, "{}", shown.len());
    let e = error_of(&format!("G21\nG1 X1 {}Q(\n", " ".repeat(65_536)));
    assert!(e.render(false).len() < 4_000);
}

/// arcspiral, LinuxCNC's sample with its zero at its centre, on a block with the zero at the
/// corner: three quarters of its cut fall beyond the block and are reported, and what is
/// inside plus what is beyond is exactly what the centred job removes.
#[test]
fn what_falls_beyond_the_block_is_counted_and_adds_up() {
    use mgr::toolpath::read::place::Origin;
    let Some(dir) = samples_dir() else { return };
    let text = std::fs::read_to_string(dir.join("arcspiral.ngc")).unwrap();
    let (tp, _) = read_as(Reader::Native, "arcspiral", &text, &any_flat(3.0));
    let block = parse_stock_spec("110x110x10").unwrap();
    let run = |origin: Origin| {
        let zero = origin.offset(&block);
        let mut t = mgr::toolpath::read::place::translated(&tp, zero.extend(0.0));
        t.stock = block.clone();
        sim::simulate_on_block(
            &block,
            0.5,
            1 << 30,
            &t,
            &sim::SimOptions { progress: None },
        )
        .unwrap()
    };
    let (corner, _, beyond) = run(Origin::Corner);
    let (centred, _, none) = run(Origin::Centre);
    assert!(none.leaving.is_empty() && none.below.is_empty());
    assert!(beyond.leaving.len() > 100, "{}", beyond.leaving.len());
    let (inside, all) = (corner.removed_volume(), centred.removed_volume());
    assert!(
        (inside + beyond.outside_volume - all).abs() <= 1e-6 * all,
        "{inside} + {} against {all}",
        beyond.outside_volume
    );
    let lost = beyond.outside_volume / all;
    eprintln!(
        "arcspiral at the corner: {inside:.1} mm^3 inside, {:.1} beyond ({:.0} %)",
        beyond.outside_volume,
        lost * 100.0
    );
    assert!((0.7..0.8).contains(&lost), "{lost}");
}

#[test]
fn tool_tables_give_numbers_diameters_and_kinds() {
    let text = std::fs::read_to_string("tests/fixtures/gcode/tools.tbl").unwrap();
    let tools = mgr::toolpath::read::parse_tool_table(&text, false).unwrap();
    let kinds: Vec<(u32, String)> = tools.iter().map(|(n, t)| (*n, t.describe())).collect();
    assert_eq!(
        kinds,
        [
            (1, "flat end mill 2.000 mm".to_string()),
            (2, "V-bit 6.000 mm, 60° with tip 0.000 mm".to_string()),
            (3, "ball end mill 3.000 mm".to_string()),
        ]
    );
    let inch = mgr::toolpath::read::parse_tool_table("T4 P4 D0.125 ;\n", true).unwrap();
    assert!((inch[0].1.diameter - 3.175).abs() < 1e-12);
    assert!(mgr::toolpath::read::parse_tool_table("T5 P5 Z0\n", false).is_err());
    assert!(mgr::toolpath::read::parse_tool_table("P5 D1\n", false).is_err());
}
