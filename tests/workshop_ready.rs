//! Workshop-ready carving: a pocket's stepover from the stone's material (an operation's own
//! still wins), and a V-bit asked to cut deeper than its cone refused with the largest depth.

use crate::common;

use mgr::eval::Value;
use mgr::making::Making;

/// The rule and the number of moves of the first block of the job a program binds to `job`.
fn first_block(src: &str) -> (String, usize) {
    let out = common::program::ok(src);
    match out.env.and_then(|e| e.own("job")) {
        Some(Value::Making(m)) => match m.as_ref() {
            Making::Job(tp, _) => (tp.blocks[0].rule.clone(), tp.blocks[0].moves.len()),
            other => panic!("not a job: {}", other.type_name()),
        },
        _ => panic!("no job"),
    }
}

fn pocket_in(material: &str, stepover: &str) -> (String, usize) {
    first_block(&format!(
        "let square = polygon([(10, 10), (50, 10), (50, 50), (10, 50)])\n\
         let job = carve(block(60mm, 60mm, 20mm, \"{material}\"), [\n\
             phase(1, \"pocket\", [pocket(square, flat(6mm), 1mm{stepover})]),\n\
         ])\n"
    ))
}

#[test]
fn a_pocket_steps_over_as_its_material_says_unless_it_says_itself() {
    // The table: marble 30 % of the diameter, MDF 40 % (docs/materials.md).
    let (marble, marble_moves) = pocket_in("marble", "");
    let (mdf, mdf_moves) = pocket_in("mdf", "");
    assert!(
        marble.starts_with("pocket (offset), stepover 1.8 mm, depth 1 mm"),
        "{marble}"
    );
    assert!(
        mdf.starts_with("pocket (offset), stepover 2.4 mm, depth 1 mm"),
        "{mdf}"
    );
    // Closer passes, more rings: a 40 mm square less the 6 mm tool leaves 17 mm to clear
    // from the outer ring inwards, 10 rings at 1.8 mm and 8 at 2.4 mm.
    assert!(marble_moves > mdf_moves, "{marble_moves} vs {mdf_moves}");
    let (own, _) = pocket_in("marble", ", stepover: 2mm");
    assert!(own.starts_with("pocket (offset), stepover 2 mm"), "{own}");
    let (ratio, _) = pocket_in("marble", ", stepover_ratio: 0.5");
    assert!(
        ratio.starts_with("pocket (offset), stepover 3 mm"),
        "{ratio}"
    );
    // A stone of no known material keeps mgr's 40 %.
    let (plain, _) = first_block(
        "let job = carve(block(60mm, 60mm, 20mm), [phase(1, \"p\", [pocket(polygon([(10, 10), (50, 10), (50, 50), (10, 50)]), flat(6mm), 1mm)])])\n",
    );
    assert!(
        plain.starts_with("pocket (offset), stepover 2.4 mm"),
        "{plain}"
    );
}

#[test]
fn a_v_bit_past_its_cone_is_an_error_that_gives_the_largest_depth() {
    let out = common::program::run(
        "let v = vbit(60deg, 6mm, flute: 12mm)\n\
         let job = carve(block(60mm, 60mm, 20mm), [\n\
             phase(1, \"engrave\", [engrave(polygon([(10, 10), (50, 10), (50, 50)]), v, 6mm)]),\n\
         ])\n",
    );
    assert!(out.has_errors());
    let text: String = out.diagnostics.iter().map(|d| d.render_plain()).collect();
    // 6 / (2 tan 30°) = 5.196152 mm.
    assert!(text.contains("5.1962 mm"), "{text}");
    insta::assert_snapshot!("past-the-cone", text);
    // At the cone's depth it cuts.
    common::program::ok(
        "let v = vbit(60deg, 6mm, flute: 12mm)\n\
         let job = carve(block(60mm, 60mm, 20mm), [\n\
             phase(1, \"engrave\", [engrave(polygon([(10, 10), (50, 10), (50, 50)]), v, 5.19mm)]),\n\
         ])\n",
    );
}

/// The arcs of a shape as (centre, radius, sweep): a circle sweeps a whole turn.
fn arcs(s: &mgr::shape::Shape) -> Vec<(glam::DVec2, f64, f64)> {
    use mgr::shape::Geometry;
    s.elements()
        .into_iter()
        .filter_map(|e| match e.geometry {
            Geometry::Circle { center, radius } => Some((center, radius, std::f64::consts::TAU)),
            Geometry::Arc {
                center,
                radius,
                start,
                end,
            } => Some((
                center,
                radius,
                (end - start).rem_euclid(std::f64::consts::TAU),
            )),
            _ => None,
        })
        .collect()
}

#[test]
fn a_program_imports_a_four_bezier_circle_fitted_as_fit_says() {
    let run = |fit: &str| {
        let src = format!("let s = drawing(\"bezier-circle.svg\"{fit})\n");
        let loader = mgr::eval::Loader {
            base_dir: Some("tests/fixtures/svg".into()),
        };
        mgr::eval::run_source(&mgr::diag::SourceFile::new("import.mgr", src), loader)
    };
    let out = run(", fit: 0.01mm");
    let text: String = out.diagnostics.iter().map(|d| d.render_plain()).collect();
    assert!(!out.has_errors(), "{text}");
    let Some(Value::Shape(s)) = out.env.and_then(|e| e.own("s")) else {
        panic!("no shape");
    };
    let found = arcs(&s);
    assert!(!found.is_empty(), "{}", s.listing());
    assert_eq!(s.lines().len(), 0, "{}", s.listing());
    // Within the tolerance of the circle the curves approximate (radius 50 about the centre).
    let sweep: f64 = found.iter().map(|a| a.2).sum();
    assert!((sweep - std::f64::consts::TAU).abs() < 1e-6, "{found:?}");
    let centre = found[0].0;
    for (c, r, _) in &found {
        assert!(
            c.distance(centre) < 0.1 && (r - 50.0).abs() < 0.1,
            "{found:?}"
        );
    }
    insta::assert_snapshot!("bezier-circle-fitted", s.listing());
}
