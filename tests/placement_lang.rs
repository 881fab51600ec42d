//! Placement in the language (thesis §4.1): the placement builtins and the `placement` library
//! from programs — the column's π/3, rope and paper on the column, chord and arc on the dome,
//! the squinch's rope, the dome's closing ring and the archstones' grid against the place
//! module's own cases — every placement diagnostic from a program (snapshotted as the user sees
//! it), odd inputs, and the files a placed layout's `emit` writes.

use std::f64::consts::PI;

use crate::common;

use common::program::{numbers, ok, run};
use mgr::eval::Value;
use mgr::place::cases::{buruciye_dome, mahperi_crown, mahperi_square, mama_hatun_squinch};
use mgr::place::Tool;

/// The program's last value, which must be a number.
fn number(src: &str) -> f64 {
    match ok(src).value {
        Some(Value::Num(n)) => n.v,
        other => panic!("{src}: not a number: {other:?}"),
    }
}

/// The first error of a program that must fail, with its code, rendered.
fn diagnostic(src: &str) -> String {
    let out = run(src);
    let d = out
        .diagnostics
        .iter()
        .find(|d| d.is_error())
        .unwrap_or_else(|| panic!("should fail:\n{src}"));
    format!("[{}]\n{}", d.code, d.render_plain())
}

fn code(src: &str) -> &'static str {
    let out = run(src);
    out.diagnostics
        .iter()
        .find(|d| d.is_error())
        .map(|d| d.code)
        .unwrap_or_else(|| panic!("should fail:\n{src}"))
}

#[test]
fn the_column_ratio_comes_out_of_the_wrapped_sheet() {
    // Six circles to a row of a sheet as long as the circumference, wrapped round the whole
    // column: it closes, and the placed circles' radius on the stone is π/3 of the column's.
    let ratio = number(
        r#"use placement
        let col = column(150mm, 900mm)
        let wrapped = paper(column_sheet(col, 6), col)
        assert(seam_gap(wrapped) < 0.000001mm)
        let whole = flatten(for c in curves(wrapped) { if c.layout.kind == "circle" { [c] } else { [] } })
        radius_on(whole[0])[1] / col.radius"#,
    );
    assert!((ratio - PI / 3.0).abs() < 1e-12, "{ratio}");
    // Other counts close at their own ratio, 2π/n; a radius that is not a whole fraction of the
    // circumference leaves the seam open.
    for n in [4, 5, 8] {
        let gap = number(&format!(
            "use placement\nlet col = column(100mm, 500mm)\nseam_gap(paper(column_sheet(col, {n}), col))"
        ));
        assert!(gap < 1e-9, "{n}: {gap}");
    }
    let open = number(
        "use placement\nlet col = column(100mm, 500mm)\nlet h = col.circumference / 2\nseam_gap(paper(six_fold_strip((-h, 0mm), (h, 500mm), 100mm), col))",
    );
    assert!(open > 1.0, "{open}");
}

#[test]
fn on_the_column_the_rope_draws_the_paper_circles() {
    let v = numbers(
        r#"use placement
        let col = column(150mm, 900mm, proud: 0.75)
        let layout = cut_to_stone(column_sheet(col, 6), col)
        let p = paper(layout, col)
        let q = rope(layout, col)
        let r = col.circumference / 6
        let seven = grid_on(col, (0mm, r + r * sqrt(3)), r, "rope")
        [gap(p, q), deviation(q), surface_length(p) - surface_length(q), len(curves(q)),
         len(seven), if sum(seven) <= column_sheet(col, 6) { 1 } else { 0 }]"#,
    );
    assert!(v[0] < 1e-9 && v[1] < 1e-9 && v[2].abs() < 1e-9, "{v:?}");
    assert!(v[3] > 40.0, "{v:?}");
    assert_eq!(v[4], 7.0);
    assert_eq!(
        v[5], 1.0,
        "the rope's seven circles are circles of the paper's grid"
    );
    // The compass is not the rope there: its opening is a chord of the column.
    let c = numbers(
        "let col = column(150mm, 900mm)\nlet p = place(circle((0, 400), 100mm), col, \"compass\")\n[deviation(p), radius_on(p, \"straight\")[0], radius_on(p)[1]]",
    );
    assert!(c[0] > 0.1, "{c:?}");
    assert!((c[1] - 100.0).abs() < 1e-9 && c[2] > 100.0, "{c:?}");
}

#[test]
fn on_the_dome_rope_and_compass_differ_as_arc_and_chord() {
    let (r, setting): (f64, f64) = (300.0, 75.0);
    let v = numbers(
        r#"let dome = hemisphere(300mm)
        let rope = place(circle((0, 0), 75mm), dome, "rope")
        let compass = place(circle((0, 0), 75mm), dome, "compass")
        radius_on(rope) + radius_on(rope, "straight") + radius_on(compass) + radius_on(compass, "straight") +
          [surface_length(rope), surface_length(compass)]"#,
    );
    let arc = 2.0 * r * (setting / (2.0 * r)).asin();
    let chord = 2.0 * r * (setting / (2.0 * r)).sin();
    let close = |a: f64, b: f64| (a - b).abs() < 1e-9 * b;
    // The rope: its length along the dome, a shorter chord straight.
    assert!(close(v[0], setting) && close(v[1], setting), "{v:?}");
    assert!(close(v[2], chord) && close(v[3], chord), "{v:?}");
    // The compass: its opening straight, a longer arc along the dome.
    assert!(close(v[4], arc) && close(v[5], arc), "{v:?}");
    assert!(close(v[6], setting) && close(v[7], setting), "{v:?}");
    // The circles' lengths: small circles of angular radius L/R and 2·asin(c/2R).
    assert!(close(v[8], 2.0 * PI * r * (setting / r).sin()), "{v:?}");
    assert!(close(v[9], 2.0 * PI * r * (arc / r).sin()), "{v:?}");
}

#[test]
fn the_dome_closes_where_the_place_module_says() {
    for (tool, name) in [(Tool::Rope, "rope"), (Tool::Compass, "compass")] {
        let case = buruciye_dome(300.0, tool).unwrap();
        let ring = number(&format!(
            "use placement\nclosing_ring(75mm, 10, hemisphere(300mm), \"{name}\", 75mm, 225mm)"
        ));
        assert!(
            (ring - case.decagon_radius).abs() < 1e-9 * ring,
            "{name}: {ring} against {}",
            case.decagon_radius
        );
        let text = number(&format!(
            "use placement\nlet d = hemisphere(300mm)\ndegrees(turned(walk_round(circle((0, 0), 150mm), 75mm, 10, d, \"{name}\")))"
        ));
        assert!(
            (text - case.text_turn).abs() < 1e-9,
            "{text} {}",
            case.text_turn
        );
    }
}

#[test]
fn the_squinch_and_the_archstones_agree_with_the_place_module() {
    let case = mama_hatun_squinch().unwrap();
    let dev = number(
        "let sq = squinch(600mm, 600mm, 90deg, 900mm)\ndeviation(place(grid((0, 300), 120mm, 6, angle: 90deg), sq, \"rope\"))",
    );
    assert!((dev - case.deviation.max_mm).abs() < 1e-12, "{dev}");
    assert!(dev > 0.1 && dev < 0.2, "{dev}");
    let paper = numbers(
        "let sq = squinch(600mm, 600mm, 90deg, 900mm)\ndistortion(place(grid((0, 300), 120mm, 6, angle: 90deg), sq, \"paper\"))",
    );
    assert!(paper.iter().all(|x| *x < 1e-9), "{paper:?}");

    let square = mahperi_square(300.0).unwrap();
    let crown = mahperi_crown(300.0, 380.0, 320.0).unwrap();
    let v = numbers(
        r#"use placement
        let tile = square_tile(300mm)
        let crown = crown_tile(300mm, 380mm, 320mm)
        let b1 = compass(fit_to_stone(nine_circle_grid((0mm, 150mm), 75mm), tile), tile)
        let grid = flatten(for c in curves(b1) { if c.layout.kind == "circle" { [c] } else { [] } })
        [radius_on(grid[0], "straight")[0], len(grid), tile.outline.count, crown.outline.count]"#,
    );
    assert!((v[0] - square.grid_radius).abs() < 1e-9, "{v:?}");
    assert!((v[0] - crown.grid_radius).abs() < 1e-9, "{v:?}");
    assert_eq!(v[1], 9.0);
    assert_eq!((v[2], v[3]), (4.0, 4.0));
}

#[test]
fn surfaces_and_placed_layouts_have_fields() {
    let v = numbers(
        r#"let col = column(150mm, 600mm, proud: 0.75)
        let sq = squinch(600mm, 600mm, 90deg, 900mm)
        let d = hemisphere(300mm)
        let p = place(circle((0, 300), 50mm), col, "rope")
        [col.radius, col.height, col.proud, col.circumference, sq.width, sq.flat, sq.curve,
         sq.profile, d.radius, d.rim, p.count, p.surface.radius, p.layout.count,
         if p.tool == "rope" and col.kind == "column" { 1 } else { 0 }]"#,
    );
    let s2 = 2f64.sqrt();
    let expected = [
        150.0,
        600.0,
        0.75,
        300.0 * PI,
        600.0 * s2,
        900.0 - 300.0 * s2,
        300.0 * s2,
        900.0 - 300.0 * s2 + PI / 2.0 * 300.0 * s2,
        300.0,
        150.0 * PI,
        1.0,
        150.0,
        1.0,
        1.0,
    ];
    for (a, b) in v.iter().zip(expected) {
        assert!((a - b).abs() < 1e-9 * b.abs().max(1.0), "{v:?}");
    }
    let out = run("print(column(100mm, 200mm))\nprint(place(circle((0, 100), 30mm), column(100mm, 200mm), \"paper\"))");
    assert_eq!(
        out.printed,
        [
            "surface: column of radius 100.0000 mm, 200.0000 mm tall, 1.0000 of its circumference proud of the wall",
            "placed layout: 1 curve and 0 points on a column by paper"
        ]
    );
}

#[test]
fn flexible_paper_reports_its_distortion_on_the_dome() {
    let d = numbers(
        "distortion(place(circle((100, 0), 75mm), hemisphere(300mm), \"paper\", flexible: true))",
    );
    assert!(d[0] > 0.01 && d[1] > 0.0 && d[2] > 1.0, "{d:?}");
}

/// Every placement diagnostic, from a program, as the user sees it.
#[test]
fn each_diagnostic_from_a_program() {
    let cases: &[(&str, &str)] = &[
        ("bad-surface", "let c = column(0mm, 300mm)"),
        ("bad-proud", "let c = column(100mm, 300mm, proud: 1.5)"),
        ("squinch-too-low", "let s = squinch(600mm, 600mm, 90deg, 100mm)"),
        ("archstone-degenerate", "let s = archstone([(0, 0), (10, 0), (20, 0)])"),
        (
            "not-developable",
            "let p = place(circle((0, 0), 50mm), hemisphere(300mm), \"paper\")",
        ),
        (
            "does-not-fit",
            "let p = place(circle((300, 100), 80mm), column(100mm, 400mm, proud: 0.5), \"paper\")",
        ),
        (
            "does-not-fit-in-library",
            "use placement\nlet p = paper(circle((0, 0), 80mm), square_tile(100mm))",
        ),
        (
            "rope-too-long",
            "let p = place(circle((0, 100), 400mm), column(100mm, 900mm), \"rope\")",
        ),
        (
            "rope-past-the-rim",
            "let p = place(circle((300, 0), 200mm), hemisphere(300mm), \"rope\")",
        ),
        (
            "compass-too-wide",
            "let p = place(circle((0, 0), 700mm), hemisphere(300mm), \"compass\")",
        ),
        (
            "sampling",
            "let p = place(circle((0, 100), 40mm), column(100mm, 300mm), \"paper\", sampling: 0)",
        ),
        (
            "ambiguous-line",
            "let d = hemisphere(300mm)\nlet p = place(segment((d.rim, 0mm), (-d.rim, 0mm)), d, \"rope\")",
        ),
        (
            "unknown-tool",
            "let p = place(circle((0, 100), 40mm), column(100mm, 300mm), \"chisel\")",
        ),
        (
            "flexible-rope",
            "let p = place(circle((0, 100), 40mm), column(100mm, 300mm), \"rope\", flexible: true)",
        ),
        (
            "not-a-surface",
            "let p = place(circle((0, 100), 40mm), 5mm, \"paper\")",
        ),
        ("not-placed", "let d = distortion(circle((0, 0), 10mm))"),
        (
            "no-distortion",
            "let d = distortion(place(circle((0, 100), 40mm), column(100mm, 300mm), \"rope\"))",
        ),
        (
            "no-deviation-paper",
            "let d = deviation(place(circle((0, 100), 40mm), column(100mm, 300mm), \"paper\"))",
        ),
        (
            "no-deviation-dome",
            "let d = deviation(place(circle((0, 0), 40mm), hemisphere(300mm), \"rope\"))",
        ),
        (
            "seam-not-a-column",
            "let g = seam_gap(place(circle((0, 0), 40mm), hemisphere(300mm), \"rope\"))",
        ),
        (
            "seam-engaged",
            "let g = seam_gap(place(circle((0, 100), 40mm), column(100mm, 300mm, proud: 0.75), \"paper\"))",
        ),
        (
            "seam-short",
            "let g = seam_gap(place(circle((0, 100), 40mm), column(100mm, 300mm), \"paper\"))",
        ),
        (
            "gap-mismatch",
            "let c = column(100mm, 300mm)\nlet g = gap(place(circle((0, 100), 40mm), c, \"paper\"), place(grid((0, 150), 40mm, 6), c, \"paper\"))",
        ),
        (
            "gap-too-fine",
            "let c = column(100mm, 300mm)\nlet g = gap(place(circle((0, 100), 40mm), c, \"paper\", sampling: 1e-10), place(circle((0, 100), 40mm), c, \"rope\", sampling: 1e-10))",
        ),
        (
            "radius-of-lines",
            "let r = radius_on(place(segment((0, 10), (50, 60)), column(100mm, 300mm), \"paper\"))",
        ),
        (
            "radius-measure",
            "let r = radius_on(place(circle((0, 100), 40mm), column(100mm, 300mm), \"paper\"), \"diagonal\")",
        ),
        (
            "length-needs-a-surface",
            "let l = surface_length(circle((0, 0), 10mm))",
        ),
        (
            "meet-needs-circles",
            "let m = meet(segment((0, 0), (1, 1)), circle((0, 0), 10mm), hemisphere(300mm), \"rope\")",
        ),
        (
            "divide-too-long",
            "let p = divide_on(circle((0, 100), 400mm), 5, column(100mm, 900mm), \"rope\")",
        ),
        (
            "walk-does-not-meet",
            "use placement\nlet w = walk_round(circle((0, 0), 20mm), 75mm, 10, hemisphere(300mm), \"rope\")",
        ),
        ("emit-a-surface", "emit column(100mm, 300mm)"),
    ];
    for (name, src) in cases {
        insta::assert_snapshot!(name.to_string(), diagnostic(src));
    }
}

#[test]
fn the_codes_are_the_documented_ones() {
    let reference = std::fs::read_to_string("grammar/README.md").unwrap();
    for src in [
        "let c = column(0mm, 300mm)",
        "let p = place(circle((0, 0), 50mm), hemisphere(300mm), \"paper\")",
        "let p = place(circle((300, 100), 80mm), column(100mm, 400mm, proud: 0.5), \"paper\")",
        "let p = place(circle((0, 100), 400mm), column(100mm, 900mm), \"rope\")",
        "let p = place(circle((0, 0), 700mm), hemisphere(300mm), \"compass\")",
        "let p = place(circle((0, 100), 40mm), column(100mm, 300mm), \"paper\", sampling: 0)",
        "let d = hemisphere(300mm)\nlet p = place(segment((d.rim, 0mm), (-d.rim, 0mm)), d, \"rope\")",
        "let d = distortion(place(circle((0, 100), 40mm), column(100mm, 300mm), \"rope\"))",
        "let g = seam_gap(place(circle((0, 100), 40mm), column(100mm, 300mm), \"paper\"))",
        "let c = column(100mm, 300mm)\nlet g = gap(place(circle((0, 100), 40mm), c, \"paper\"), place(grid((0, 150), 40mm, 6), c, \"paper\"))",
    ] {
        let c = code(src);
        assert!(c.starts_with("mgr::place::"), "{src}: {c}");
        assert!(reference.contains(c), "{c} is not in grammar/README.md");
    }
}

#[test]
fn odd_inputs_are_diagnostics_not_panics() {
    for src in [
        "column(1e308 * 10, 100mm)",
        "column(-1mm, 100mm)",
        "hemisphere(0mm)",
        "hemisphere(1e308 * 10)",
        "squinch(0mm, 1mm, 90deg, 10mm)",
        "squinch(10mm, 10mm, 180deg, 10mm)",
        "squinch(10mm, 10mm, 90deg, 1e308 * 10)",
        "archstone([])",
        "archstone(circle((0, 0), 10mm))",
        "crown_tile(300mm, 100mm, -5mm)",
        "square_tile(0mm)",
        "place(empty, column(100mm, 300mm), \"rope\")",
        "place(circle((0, 100), 40mm), column(100mm, 300mm), \"paper\", sampling: 1e-300)",
        "place(circle((0, 100), 40mm), column(100mm, 300mm), \"paper\", sampling: -1)",
        "place(circle((0, 0), 1e-300mm), hemisphere(300mm), \"compass\")",
        "place(grid((0, 0), 0.01mm, 6, rings: 20), hemisphere(300mm), \"rope\", sampling: 1e-12)",
        "meet(circle((0, 0), 10mm), circle((0, 0), 10mm), hemisphere(300mm), \"rope\")",
        "meet(circle((0, 0), 10mm), circle((5, 0), 10mm), squinch(600mm, 600mm, 90deg, 900mm), \"compass\")",
        "divide_on(circle((0, 0), 10mm), 0, hemisphere(300mm), \"rope\")",
        "divide_on(circle((500, 0), 10mm), 3, hemisphere(300mm), \"compass\")",
        "surface_length(place(point(0, 0), column(100mm, 300mm), \"paper\"))",
        "curves(place(point(0, 100), column(100mm, 300mm), \"paper\"))",
        "seam_gap(place(point(0, 100), column(100mm, 300mm), \"paper\"))",
        "gap(place(point(0, 100), column(100mm, 300mm), \"paper\"), place(point(0, 100), column(100mm, 300mm), \"rope\"))",
        "radius_on(place(empty, hemisphere(10mm), \"rope\"))",
        "let s = column(100mm, 300mm)\ns.nothing",
        "let p = place(circle((0, 100), 40mm), column(100mm, 300mm), \"paper\")\np.nothing",
        "use placement\nsix_fold_strip((0, 0), (1e9, 1e9), 1mm)",
        "use placement\nclosing_ring(75mm, 10, hemisphere(300mm), \"rope\", 200mm, 225mm)",
    ] {
        let out = std::panic::catch_unwind(|| run(src));
        assert!(out.is_ok(), "panicked: {src}");
    }
}

#[test]
fn an_emitted_placement_writes_its_files_the_same_twice() {
    let src = r#"use placement
    let col = column(100mm, 400mm, proud: 0.75)
    let sq = squinch(600mm, 600mm, 90deg, 900mm)
    emit paper(grid((0, 200), 50mm, 6), col) as "p"
    emit rope(grid((0, 300), 120mm, 6, angle: 90deg), sq) as "q"
    emit compass(circle((0, 0), 75mm) + polygon_on(circle((100, 0), 60mm), 5, hemisphere(300mm), "compass"), hemisphere(300mm)) as "r"
    emit rope(nine_circle_grid((0, 150), 75mm), square_tile(300mm)) as "s" over square_tile(300mm).outline"#;
    let dir =
        |k: u32| std::env::temp_dir().join(format!("mgr-placement-{}-{k}", std::process::id()));
    let a = mgr::output::write_emits(&run(src).emits, &dir(1)).unwrap();
    let b = mgr::output::write_emits(&run(src).emits, &dir(2)).unwrap();
    let names: Vec<String> = a
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().to_string())
        .collect();
    assert_eq!(
        names,
        [
            "p.png", "p.svg", "p.obj", "p.txt", "q.png", "q.svg", "q.obj", "q.txt", "r.png",
            "r.svg", "r.obj", "r.txt", "s.png", "s.svg", "s.obj", "s.txt"
        ]
    );
    for (x, y) in a.iter().zip(&b) {
        let (bx, by) = (std::fs::read(x).unwrap(), std::fs::read(y).unwrap());
        assert!(!bx.is_empty(), "{} is empty", x.display());
        assert_eq!(bx, by, "{}", x.display());
    }
    // The OBJ holds one polyline per placed curve; the listing names the stone and the tool.
    let obj = std::fs::read_to_string(dir(1).join("q.obj")).unwrap();
    assert_eq!(obj.lines().filter(|l| l.starts_with("l ")).count(), 7);
    let txt = std::fs::read_to_string(dir(1).join("q.txt")).unwrap();
    assert!(txt.starts_with("surface: squinch"), "{txt}");
    assert!(
        txt.contains("tool: rope\n")
            && txt.contains("deviation from paper's circles: at most 0.147885 mm"),
        "{txt}"
    );
    let png = std::fs::read(dir(1).join("r.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    // `over` replaces the stone's outline beneath the unfolded layout.
    let svg = std::fs::read_to_string(dir(1).join("s.svg")).unwrap();
    assert!(svg.contains("data-mgr-layer=\"reference\""), "{svg}");
}
