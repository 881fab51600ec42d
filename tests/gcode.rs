//! Toolpaths and G-code: offsets and stepovers against their definitions, GRBL's word set, and
//! LinuxCNC's own interpreter (`rs274`) reading every file back, its canonical moves compared
//! with the IR. Without `rs274` on the machine that check is skipped and says so, unless
//! `MGR_REQUIRE_RS274` is set (CI sets it), when a missing `rs274` fails.

use std::path::PathBuf;

use crate::common;

use glam::DVec3;
use mgr::diag::SourceFile;
use mgr::eval::{run_source, Loader, Value};
use mgr::making::Making;
use mgr::toolpath::gcode::{self, Dialect};
use mgr::toolpath::ir::{Move, Toolpath};

fn job(src: &str) -> Toolpath {
    let out = run_source(&SourceFile::new("job.mgr", src), Loader::default());
    let shown: String = out.diagnostics.iter().map(|d| d.render_plain()).collect();
    assert!(!out.has_errors(), "{shown}");
    match out.value {
        Some(Value::Making(m)) => match m.as_ref() {
            Making::Job(tp, _) => tp.clone(),
            _ => panic!("not a job"),
        },
        _ => panic!("the program's last expression is not a job"),
    }
}

fn cut_points(tp: &Toolpath) -> Vec<DVec3> {
    tp.blocks
        .iter()
        .flat_map(|b| b.moves.iter())
        .filter(|m| !matches!(m, Move::Rapid(_)))
        .map(|m| m.end())
        .collect()
}

const LINE: &str = r#"
let stone = block(100mm, 60mm, 20mm)
let t = flat(2mm)
carve(stone, [phase(1, "along", [engrave(segment((10, 30), (90, 30)), t, 1mm, distance: 3mm)])])
"#;

#[test]
fn engraving_at_a_distance_is_a_parallel_line_at_that_distance() {
    let tp = job(LINE);
    let pts = cut_points(&tp);
    assert!(!pts.is_empty());
    let mut ys: Vec<f64> = pts.iter().map(|p| (p.y * 1e6).round() / 1e6).collect();
    ys.sort_by(f64::total_cmp);
    ys.dedup();
    assert_eq!(ys, vec![27.0, 33.0], "both sides, 3 mm from y = 30");
    assert!(pts.iter().all(|p| (p.z + 1.0).abs() < 1e-9));
    assert!(pts.iter().all(|p| p.x >= 10.0 - 1e-9 && p.x <= 90.0 + 1e-9));
}

const SQUARE_POCKET: &str = r#"
let stone = block(60mm, 60mm, 20mm)
let t = flat(4mm)
let sq = polygon([(10, 10), (50, 10), (50, 50), (10, 50)])
carve(stone, [phase(1, "pocket", [pocket(sq, t, 3mm, stepover: 1.5mm, stepdown: 1mm)])])
"#;

#[test]
fn pocket_passes_stay_inside_the_region_and_respect_the_stepover() {
    let tp = job(SQUARE_POCKET);
    let pts = cut_points(&tp);
    // The tool's centre never comes nearer the boundary than its radius (2 mm).
    for p in &pts {
        let inside = p.x.min(60.0 - p.x).min(p.y).min(60.0 - p.y) - 10.0;
        assert!(inside >= 2.0 - 1e-6, "{p} is {inside} from the boundary");
    }
    // Three passes of 1 mm.
    let mut zs: Vec<i64> = pts.iter().map(|p| (p.z * 1e6).round() as i64).collect();
    zs.sort();
    zs.dedup();
    assert_eq!(zs, vec![-3_000_000, -2_000_000, -1_000_000]);
    // Rings of a square pocket are squares 1.5 mm apart: their x extents step by 1.5 mm.
    let mut xs: Vec<i64> = pts
        .iter()
        .filter(|p| p.z == -3.0 && p.x < 30.0)
        .map(|p| (p.x * 1e4).round() as i64)
        .collect();
    xs.sort();
    xs.dedup();
    assert_eq!(
        xs[0], 120_000,
        "first ring at the tool's radius from the side"
    );
    for w in xs.windows(2) {
        assert!(w[1] - w[0] <= 15_000, "gap {} > stepover", w[1] - w[0]);
    }
}

#[test]
fn grbl_output_uses_only_words_grbl_accepts() {
    for src in [LINE, SQUARE_POCKET, TWO_TOOLS] {
        let tp = job(src);
        for (_, text) in gcode::write(&tp, Dialect::Grbl) {
            for line in text.lines() {
                let code = line.split('(').next().unwrap_or("");
                for word in code.split_whitespace() {
                    let letter = word.chars().next().unwrap();
                    assert!(
                        "GMXYZIJFS".contains(letter),
                        "GRBL has no `{word}` ({line})"
                    );
                    if letter == 'G' {
                        assert!(
                            ["G0", "G1", "G2", "G3", "G17", "G21", "G90", "G94"].contains(&word),
                            "{word}"
                        );
                    }
                    if letter == 'M' {
                        assert!(["M2", "M3", "M5"].contains(&word), "{word}");
                    }
                }
            }
        }
    }
}

const TWO_TOOLS: &str = r#"
let stone = block(80mm, 80mm, 20mm)
let g = translate(grid((0, 0), 12mm, 6), vec(40, 40))
carve(stone, [
    phase(1, "lines", [engrave(g, vbit(60deg, 6mm), 1mm)]),
    phase(2, "holes", [drill_at(centers(g), drill(3mm), 4mm, stepdown: 2mm)]),
])
"#;

#[test]
fn grbl_gets_one_file_per_tool_and_linuxcnc_one_with_tool_changes() {
    let tp = job(TWO_TOOLS);
    let grbl = gcode::write(&tp, Dialect::Grbl);
    assert_eq!(grbl.len(), 2);
    let cnc = gcode::write(&tp, Dialect::LinuxCnc);
    assert_eq!(cnc.len(), 1);
    assert!(cnc[0].1.contains("T1 M6") && cnc[0].1.contains("T2 M6"));
    for (_, text) in cnc.iter().chain(&grbl) {
        let spindle = text.find(" M3").expect("spindle on");
        let first_cut = text.find("G1 ").expect("a cut");
        assert!(spindle < first_cut, "spindle on before cutting");
        assert!(text.trim_end().ends_with("M2"));
        assert!(text.starts_with("(mgr toolpath"));
    }
}

/// Parse `rs274`'s canonical output into end points of motions.
fn canon_moves(canon: &str) -> Vec<DVec3> {
    let mut out = Vec::new();
    for line in canon.lines() {
        for (name, xi, yi, zi) in [
            ("STRAIGHT_TRAVERSE(", 0, 1, 2),
            ("STRAIGHT_FEED(", 0, 1, 2),
            ("ARC_FEED(", 0, 1, 5),
        ] {
            if let Some(start) = line.find(name) {
                let args: Vec<f64> = line[start + name.len()..]
                    .trim_end_matches(')')
                    .split(',')
                    .filter_map(|a| a.trim().parse().ok())
                    .collect();
                out.push(DVec3::new(args[xi], args[yi], args[zi]));
            }
        }
    }
    out
}

/// The end points the G-code should move through: the IR's moves plus the writer's opening and
/// closing rises to the safe height.
fn expected_moves(tp: &Toolpath, tools: Option<usize>) -> Vec<DVec3> {
    let mut out = vec![DVec3::new(0.0, 0.0, tp.safe_z)];
    for b in &tp.blocks {
        if tools.is_some_and(|t| t != b.tool) {
            continue;
        }
        out.extend(b.moves.iter().map(|m| m.end()));
    }
    let last = *out.last().unwrap();
    out.push(DVec3::new(last.x, last.y, tp.safe_z));
    out
}

fn check_with_rs274(tp: &Toolpath, name: &str) {
    let Some(rs) = common::rs274::find() else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("mgr-rs274-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let tbl = dir.join("tools.tbl");
    std::fs::write(&tbl, gcode::tool_table(tp)).unwrap();
    // GRBL's stricter arc check: radii at both ends must agree within 0.005 mm.
    let ini = common::rs274::strict_ini(&dir);
    let mut files: Vec<(PathBuf, Option<usize>, bool)> = Vec::new();
    for (suffix, text) in gcode::write(tp, Dialect::LinuxCnc) {
        let p = dir.join(format!("{name}{suffix}.ngc"));
        std::fs::write(&p, text).unwrap();
        files.push((p, None, false));
    }
    let grbl = gcode::write(tp, Dialect::Grbl);
    let several = grbl.len() > 1;
    for (k, (suffix, text)) in grbl.into_iter().enumerate() {
        let p = dir.join(format!("{name}{suffix}.grbl.nc"));
        std::fs::write(&p, text).unwrap();
        // One file per tool: the k-th tool in order of first use.
        let mut used: Vec<usize> = Vec::new();
        for b in &tp.blocks {
            if !used.contains(&b.tool) {
                used.push(b.tool);
            }
        }
        files.push((p, several.then(|| used[k]), true));
    }
    for (file, tool, strict) in files {
        let canon = common::rs274::run(&rs, &dir, &tbl, strict.then_some(ini.as_path()), &file);
        let got = canon_moves(&canon);
        let want = expected_moves(tp, tool);
        assert_eq!(got.len(), want.len(), "{}: move count", file.display());
        for (g, w) in got.iter().zip(&want) {
            assert!((*g - *w).length() <= 1e-3, "{}: {g} vs {w}", file.display());
        }
    }
}

#[test]
fn linuxcnc_reads_the_g_code_back_as_the_ir() {
    for (name, src) in [
        ("line", LINE),
        ("pocket", SQUARE_POCKET),
        ("two-tools", TWO_TOOLS),
    ] {
        check_with_rs274(&job(src), name);
    }
}

#[test]
fn every_example_job_passes_linuxcnc() {
    for entry in std::fs::read_dir("examples").unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_none_or(|e| e != "mgr") {
            continue;
        }
        let text = std::fs::read_to_string(&p).unwrap();
        let out = run_source(
            &SourceFile::new(p.display().to_string(), text),
            Loader::default(),
        );
        for e in &out.emits {
            if let Value::Making(m) = &e.value {
                if let Making::Job(tp, _) = m.as_ref() {
                    check_with_rs274(tp, &e.name);
                }
                if let Making::SurfaceJob(j) = m.as_ref() {
                    if let Some(tp) = j.flat_job() {
                        check_with_rs274(&tp, &e.name);
                    }
                }
            }
        }
    }
}

#[test]
fn bad_carving_parameters_are_diagnostics() {
    let code = |src: &str| {
        let out = run_source(&SourceFile::new("bad.mgr", src), Loader::default());
        out.diagnostics
            .iter()
            .find(|d| d.is_error())
            .map(|d| d.code)
            .unwrap_or("no error")
    };
    let base = "let stone = block(50mm, 50mm, 10mm)\nlet t = flat(2mm, flute: 8mm)\nlet sq = polygon([(5, 5), (45, 5), (45, 45), (5, 45)])\n";
    assert_eq!(
        code(&format!("{base}engrave(sq, t, 9mm)")),
        "mgr::making::too-deep"
    );
    assert_eq!(
        code(&format!(
            "{base}carve(stone, [phase(1, \"x\", [engrave(sq, flat(2mm, flute: 30mm), 12mm)])])"
        )),
        "mgr::making::too-deep"
    );
    assert_eq!(
        code(&format!("{base}engrave(sq, t, -1mm)")),
        "mgr::making::adds-material"
    );
    assert_eq!(
        code(&format!("{base}pocket(sq, t, 1mm, stepover_ratio: 0)")),
        "mgr::eval::out-of-range"
    );
    assert_eq!(
        code(&format!("{base}pocket(sq, t, 1mm, stepover_ratio: 1.5)")),
        "mgr::eval::out-of-range"
    );
    assert_eq!(
        code(&format!("{base}pocket(sq, t, 1mm, stepover: 3mm)")),
        "mgr::eval::out-of-range"
    );
    assert_eq!(code(&format!("{base}carve(stone, [phase(2, \"a\", [engrave(sq, t, 1mm)]), phase(1, \"b\", [engrave(sq, t, 1mm)])])")), "mgr::making::phase-order");
    assert_eq!(
        code(&format!(
            "{base}phase(1, \"a\", [engrave(sq, t, 1mm), engrave(sq, flat(3mm), 1mm)])"
        )),
        "mgr::making::phase-tools"
    );
    // A tool wider than a part: the part is skipped with a warning that names it.
    let out = run_source(
        &SourceFile::new("wide.mgr", format!("{base}let small = polygon([(1, 1), (2, 1), (2, 2), (1, 2)])\npocket(small + sq, flat(3mm), 1mm)")),
        Loader::default(),
    );
    assert!(!out.has_errors());
    let w = out
        .diagnostics
        .iter()
        .find(|d| d.code == "mgr::making::tool-too-wide")
        .expect("a warning");
    assert!(w.message.contains("part 1"), "{}", w.message);
}

#[test]
fn large_jobs_write_every_move() {
    // Speed is measured by `cargo bench --bench gcode`; this checks a large job writes in full.
    let mut tp = job(LINE);
    let b = tp.blocks[0].clone();
    for _ in 0..200 {
        tp.blocks.push(b.clone());
    }
    let text = &gcode::write(&tp, Dialect::LinuxCnc)[0].1;
    assert_eq!(
        text.matches("\nG1 ").count(),
        201 * b
            .moves
            .iter()
            .filter(|m| matches!(m, Move::Linear(_)))
            .count()
    );
}

#[test]
fn the_g_code_of_every_example_is_snapshotted() {
    let mut paths: Vec<_> = std::fs::read_dir("examples")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "mgr"))
        .collect();
    paths.sort();
    for p in paths {
        let text = std::fs::read_to_string(&p).unwrap();
        let out = run_source(
            &SourceFile::new(p.display().to_string(), text),
            Loader::default(),
        );
        for e in &out.emits {
            let Value::Making(m) = &e.value else { continue };
            let Making::Job(tp, _) = m.as_ref() else {
                continue;
            };
            for dialect in [Dialect::LinuxCnc, Dialect::Grbl] {
                for (suffix, text) in gcode::write(tp, dialect) {
                    insta::assert_snapshot!(format!("{}{suffix}.{}", e.name, dialect.name()), text);
                }
            }
        }
    }
}

#[test]
fn zigzag_and_linear_pockets_stay_inside_with_their_stepover() {
    for pattern in ["zigzag", "linear"] {
        let src = format!(
            r#"
let stone = block(60mm, 60mm, 20mm)
let hex = translate(inscribed(circle((0, 0), 20), 6), vec(30, 30))
carve(stone, [phase(1, "pocket", [pocket(hex, flat(4mm), 2mm, stepover: 1.6mm, pattern: "{pattern}", angle: 30deg)])])
"#
        );
        let tp = job(&src);
        let pts = cut_points(&tp);
        let (c, inradius) = (glam::DVec2::new(30.0, 30.0), 20.0 * 3f64.sqrt() / 2.0);
        for p in &pts {
            // Distance to the hexagon's sides (apothem directions at 30° + k·60°) ≥ tool radius.
            let q = p.truncate() - c;
            let worst = (0..6)
                .map(|k| {
                    let t = (30.0 + 60.0 * k as f64).to_radians();
                    inradius - q.dot(glam::DVec2::new(t.cos(), t.sin()))
                })
                .fold(f64::INFINITY, f64::min);
            assert!(worst >= 2.0 - 1e-6, "{pattern}: {p} is {worst} from a side");
        }
        // Passes run along 30°: across that direction no gap between them (or the finishing
        // ring's corners) is wider than the 1.6 mm stepover.
        let n = glam::DVec2::new(-(30f64.to_radians().sin()), 30f64.to_radians().cos());
        let mut offs: Vec<i64> = pts
            .iter()
            .map(|p| (n.dot(p.truncate()) * 1e3).round() as i64)
            .collect();
        offs.sort();
        offs.dedup();
        let lines: Vec<i64> = offs
            .windows(2)
            .map(|w| w[1] - w[0])
            .filter(|g| *g > 1000)
            .collect();
        assert!(lines.iter().all(|g| *g <= 1602), "{pattern}: {lines:?}");
        assert!(
            lines.iter().filter(|g| (**g - 1600).abs() <= 2).count() >= 15,
            "{pattern}: {lines:?}"
        );
        check_with_rs274(&tp, &format!("pocket-{pattern}"));
    }
}

#[test]
fn v_carving_goes_deepest_on_the_medial_axis() {
    // A 20 mm square: inscribed radius 10 mm; a 90° V-bit 30 mm wide reaches 10 mm deep there.
    let tp = job(r#"
let stone = block(40mm, 40mm, 20mm)
let sq = polygon([(10, 10), (30, 10), (30, 30), (10, 30)])
carve(stone, [phase(1, "v", [vcarve(sq, vbit(90deg, 30mm), stepover: 0.5mm)])])
"#);
    let pts = cut_points(&tp);
    let deepest = pts.iter().map(|p| p.z).fold(f64::INFINITY, f64::min);
    assert!((deepest + 10.0).abs() <= 0.5, "deepest {deepest}");
    // Depth equals the inset from the boundary (tan 45° = 1) everywhere.
    for p in &pts {
        let inset = (p.x - 10.0).min(30.0 - p.x).min(p.y - 10.0).min(30.0 - p.y);
        assert!((inset + p.z).abs() <= 1e-6, "{p}: inset {inset}");
    }
    check_with_rs274(&tp, "vcarve");
}

#[test]
fn surfacing_follows_the_depth_profile() {
    let tp = job(r#"
let stone = block(40mm, 40mm, 20mm)
let disc = circle((20, 20), 15)
carve(stone, [phase(1, "dome", [surface(disc, ball(4mm), fn(s) { s / 4 }, 1mm)])])
"#);
    for p in cut_points(&tp) {
        let s = 15.0 - (p.truncate() - glam::DVec2::new(20.0, 20.0)).length();
        assert!((p.z + s / 4.0).abs() <= 1e-6, "{p}: inset {s}");
    }
    check_with_rs274(&tp, "surface");
}

#[test]
fn a_spiral_pocket_is_one_path_that_stays_inside() {
    let tp = job(r#"
let stone = block(60mm, 60mm, 20mm)
let sq = polygon([(10, 10), (50, 10), (50, 50), (10, 50)])
carve(stone, [phase(1, "pocket", [pocket(sq, flat(4mm), 2mm, stepover: 1.5mm, pattern: "spiral")])])
"#);
    let plunges = tp.blocks[0]
        .moves
        .iter()
        .filter(|m| matches!(m, Move::Rapid(p) if p.z > 0.0))
        .count();
    assert_eq!(
        plunges, 2,
        "one rapid in, one rapid out: the spiral never lifts"
    );
    for p in cut_points(&tp) {
        let inside = p.x.min(60.0 - p.x).min(p.y).min(60.0 - p.y) - 10.0;
        assert!(inside >= 2.0 - 1e-6, "{p} is {inside} from the boundary");
    }
    check_with_rs274(&tp, "spiral");
}
