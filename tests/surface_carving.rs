//! Carving on the stones of §4.1 from programs: `carve` on a squinch, a dome, a column and an
//! archstone; the voxel stone along their normals read back unfolded; the 5-axis cutter
//! locations and the archstone's G-code; every diagnostic (snapshotted as the user sees it).

use crate::common;

use common::program::{numbers, ok, run};
use mgr::eval::Value;

const TOOLS: &str = r#"use placement
let v = vbit(90deg, 6mm, flute: 10mm, feed: 800, plunge: 200)
let f = flat(3mm, flute: 10mm, feed: 800, plunge: 200)
"#;

#[test]
fn a_cut_on_the_dome_is_as_deep_along_its_normal_as_asked() {
    // A circle about the top, 2 mm deep with a flat tool: under the tool's centre the stone is
    // 2 mm below the surface all round, and beside the groove it is untouched.
    let src = format!(
        "{TOOLS}let dome = hemisphere(200mm)
let job = carve(dome, [phase(1, \"ring\", [engrave(circle((0, 0), 80mm), f, 2mm)])], thickness: 25mm)
let s = simulate(job, resolution: 0.25mm)
[depth_at(s, (80mm, 0mm)), depth_at(s, (0mm, -80mm)), depth_at(s, polar((0, 0), 80mm, 1rad)), depth_at(s, (85mm, 0mm)), depth_at(s, (0mm, 0mm))]"
    );
    let d = numbers(&src);
    for x in &d[..3] {
        assert!((x - 2.0).abs() < 0.02, "{d:?}");
    }
    assert!(d[3].abs() < 1e-6 && d[4].abs() < 1e-6, "{d:?}");
}

#[test]
fn a_job_on_a_column_carves_what_the_rotary_job_carves() {
    // The same seven circles by `carve` on the column (tool on the normal) and by the rotary
    // job: both simulated along the column's normals, they leave the same closed shapes.
    let src = format!(
        "{TOOLS}let col = column(150mm, 900mm, proud: 0.75)
let r = col.circumference / 6
let seven = grid((0mm, 450mm), r, 6)
let a = simulate(carve(col, [phase(1, \"grid\", [engrave(seven, f, 2mm)])], thickness: 30mm), resolution: 0.5mm)
let b = simulate(carve_column(col, seven, f, 2mm), resolution: 0.5mm)
[len(islands(a, 1mm, closed: true)), len(islands(b, 1mm, closed: true)), abs(removed(a) - removed(b)) / removed(b)]"
    );
    let n = numbers(&src);
    assert_eq!(n[0], 24.0, "{n:?}");
    assert_eq!(n[1], 24.0, "{n:?}");
    assert!(n[2] < 0.01, "{n:?}");
}

#[test]
fn the_squinch_carved_by_rope_and_by_paper_differs_by_the_ropes_deviation() {
    let src = format!(
        "{TOOLS}let sq = squinch(600mm, 600mm, 90deg, 900mm)
let layout = grid((0mm, 300mm), 120mm, 6, angle: 90deg)
fn stone(l) {{ simulate(carve(sq, [phase(1, \"grid\", [engrave(l, v, 2mm)])], thickness: 30mm), resolution: 0.5mm) }}
let by_rope = rope(layout, sq)
[len(island_classes(stone(layout), 0.01mm, closed: true)), len(island_classes(stone(unfolded(by_rope)), 0.01mm, closed: true)), deviation(by_rope)]"
    );
    let n = numbers(&src);
    assert_eq!(&n[..2], &[4.0, 4.0], "{n:?}");
    assert!(n[2] > 0.1 && n[2] < 0.2, "{n:?}");
}

#[test]
fn unfolded_gives_the_layout_for_paper_and_fine_traces_for_rope() {
    let src = format!(
        "{TOOLS}let sq = squinch(600mm, 600mm, 90deg, 900mm)
let c = circle((0mm, 400mm), 120mm)
let traced = unfolded(rope(c, sq))
[unfolded(paper(c, sq)) == c, len(elements(traced)) > 100, surface_length(traced, sq) > surface_length(c, sq)]"
    );
    let out = ok(&src);
    match out.value {
        Some(Value::List(items)) => {
            for v in items.iter() {
                assert!(matches!(v, Value::Bool(true)), "{items:?}");
            }
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn a_curved_stones_job_writes_cutter_locations_on_its_normals() {
    let src = format!(
        "{TOOLS}let dome = hemisphere(200mm)
emit carve(dome, [phase(1, \"pentagon\", [engrave(polygon_on(circle((0, 0), 60mm), 5, dome, \"rope\"), f, 2mm)])]) as \"d\"
emit carve(square_tile(300mm), [phase(1, \"square\", [engrave(polygon([(-100, 50), (100, 50), (100, 250), (-100, 250)]), v, 2mm)])], thickness: 40mm) as \"t\""
    );
    let dir = std::env::temp_dir().join(format!("mgr-surface-{}", std::process::id()));
    let files = mgr::output::write_emits(&ok(&src).emits, &dir).unwrap();
    let names: Vec<String> = files
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().to_string())
        .collect();
    assert_eq!(
        names,
        [
            "d.svg",
            "d.png",
            "d.txt",
            "d.cl",
            "t.svg",
            "t.png",
            "t.txt",
            "t.ngc",
            "t.grbl.nc",
            "t.mach3.tap",
            "t.tbl",
            "t.job.json",
            "t.setup.html",
            "t.setup.png"
        ]
    );
    // Every cutting location is 2 mm inside the dome along its normal: |tip| = R − 2, and the
    // axis is the unit normal there.
    let cl = std::fs::read_to_string(dir.join("d.cl")).unwrap();
    assert!(cl.starts_with("$$ mgr cutter locations: d\n") && cl.ends_with("END\nFINI\n"));
    let mut cutting = 0;
    for l in cl.lines().filter_map(|l| l.strip_prefix("GOTO/")) {
        let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        let (tip, axis) = (
            glam::DVec3::new(v[0], v[1], v[2]),
            glam::DVec3::new(v[3], v[4], v[5]),
        );
        assert!((axis.length() - 1.0).abs() < 1e-5, "{l}");
        assert!((axis - tip.normalize()).length() < 1e-5, "{l}");
        if tip.length() < 199.0 {
            assert!((tip.length() - 198.0).abs() < 2e-4, "{l}");
            cutting += 1;
        }
    }
    assert!(cutting > 100, "{cutting} cutting locations");
    // The flat tile is carved lying face up: its G-code starts at the outline's corner.
    let ngc = std::fs::read_to_string(dir.join("t.ngc")).unwrap();
    assert!(ngc.contains("G1 X50.0000 Y50.0000 Z-2.0000"), "{ngc}");
    assert!(!ngc.contains("--"), "{ngc}");
}

#[test]
fn carved_curved_stones_emit_a_mesh_in_space() {
    let src = format!(
        "{TOOLS}let dome = hemisphere(100mm)
emit simulate(carve(dome, [phase(1, \"ring\", [engrave(circle((0, 0), 40mm), f, 2mm)])], thickness: 10mm), resolution: 1mm) as \"s\""
    );
    let dir = std::env::temp_dir().join(format!("mgr-surface-stl-{}", std::process::id()));
    mgr::output::write_emits(&ok(&src).emits, &dir).unwrap();
    let stl = std::fs::read(dir.join("s.stl")).unwrap();
    let n = u32::from_le_bytes(stl[80..84].try_into().unwrap()) as usize;
    assert_eq!(stl.len(), 84 + 50 * n);
    // Every vertex lies in the dome's shell: between the inner and the outer sphere.
    let mut far = 0.0f64;
    for t in 0..n {
        for k in 0..3 {
            let at = 84 + 50 * t + 12 + 12 * k;
            let c = |i: usize| {
                f32::from_le_bytes(stl[at + 4 * i..at + 4 * i + 4].try_into().unwrap()) as f64
            };
            let r = glam::DVec3::new(c(0), c(1), c(2)).length();
            assert!(r > 89.99 && r < 100.01, "vertex at radius {r}");
            far = far.max(r);
        }
    }
    assert!(far > 99.99);
}

#[test]
fn each_diagnostic_from_a_program() {
    let cases: &[(&str, &str)] = &[
        (
            "too-thick",
            "let j = carve(hemisphere(50mm), [phase(1, \"a\", [engrave(circle((0, 0), 10mm), f, 1mm)])], thickness: 60mm)",
        ),
        (
            "thickness-of-a-block",
            "let j = carve(block(100mm, 100mm, 20mm), [phase(1, \"a\", [engrave(circle((50, 50), 10mm), f, 1mm)])], thickness: 10mm)",
        ),
        (
            "off-the-stone",
            "let j = carve(squinch(600mm, 600mm, 90deg, 900mm), [phase(1, \"grid\", [engrave(circle((400, 300), 120mm), f, 1mm)])])",
        ),
        (
            "deeper-than-the-stone",
            "let j = carve(hemisphere(300mm), [phase(1, \"a\", [engrave(circle((0, 0), 10mm), f, 8mm)])], thickness: 5mm)",
        ),
        ("unfolded-not-placed", "let u = unfolded(circle((0, 0), 10mm))"),
        (
            "unfolded-tolerance",
            "let u = unfolded(rope(circle((0, 100), 40mm), column(100mm, 300mm)), 0mm)",
        ),
    ];
    for (name, body) in cases {
        let out = run(&format!("{TOOLS}{body}"));
        let d = out
            .diagnostics
            .iter()
            .find(|d| d.is_error())
            .unwrap_or_else(|| panic!("{name} should fail"));
        insta::assert_snapshot!(
            format!("surface_carving__{name}"),
            format!("[{}]\n{}", d.code, d.render_plain())
        );
    }
}

#[test]
fn odd_inputs_are_diagnostics_not_panics() {
    for body in [
        "carve(hemisphere(300mm), [], thickness: 10mm)",
        "carve(hemisphere(300mm), [phase(1, \"a\", [engrave(circle((0, 0), 10mm), f, 1mm)])], thickness: -1mm)",
        "carve(hemisphere(300mm), [phase(1, \"a\", [engrave(circle((0, 0), 10mm), f, 1mm)])], thickness: 1e308 * 10)",
        "simulate(carve(hemisphere(300mm), [phase(1, \"a\", [engrave(circle((0, 0), 10mm), f, 1mm)])]), resolution: 0.0001mm)",
        "simulate(carve(column(10mm, 10mm), [phase(1, \"a\", [engrave(point(0, 5), f, 1mm)])]), resolution: 1mm)",
        "unfolded(compass(empty, hemisphere(10mm)))",
        "unfolded(rope(circle((0, 0), 1mm), hemisphere(300mm)), 1e-300mm)",
    ] {
        let src = format!("{TOOLS}{body}");
        let out = std::panic::catch_unwind(|| run(&src));
        assert!(out.is_ok(), "panicked: {body}");
    }
}

#[test]
fn a_phase_on_a_curved_stone_reads_the_stone_the_phases_before_left() {
    // Phase 2 is made from the dome as phase 1 left it: the ring's groove is read back 1 mm deep
    // along the normal, and the closed island it encloses is engraved round again, deeper.
    let src = format!(
        "{TOOLS}let dome = hemisphere(200mm)
let job = carve(dome, [
  phase(1, \"ring\", [engrave(circle((0, 0), 40mm), f, 1mm)]),
  phase(2, \"round the island\", fn(carved) {{
    assert(abs(depth_at(carved, (40mm, 0mm)) - 1mm) < 0.02mm, \"phase 2 sees the ring 1 mm deep\")
    let inside = islands(carved, 0.5mm, closed: true)
    assert(len(inside) == 1, \"the ring encloses one island\")
    [engrave(inside[0], f, 2mm)]
  }}),
], resolution: 0.5mm, thickness: 20mm)
let s = simulate(job, resolution: 0.5mm)
[len(islands(s, 0.5mm, closed: true)), depth_at(s, (38.4mm, 0mm)), depth_at(s, (0mm, 0mm))]"
    );
    let n = numbers(&src);
    assert_eq!(n[0], 1.0, "{n:?}");
    assert!(n[1] > 1.5, "{n:?}");
    assert!(n[2].abs() < 1e-6, "{n:?}");
}
