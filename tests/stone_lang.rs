//! The carved stone as a program sees it: phases that read the stone, depths below a carved
//! surface, sections and islands as values, carving-rule diagrams.

use mgr::diag::SourceFile;
use mgr::eval::{run_source, Loader};

/// Run a program; its printed lines, or the rendered diagnostics on failure.
fn run(src: &str) -> Result<Vec<String>, String> {
    let file = SourceFile::new("test.mgr", src);
    let out = run_source(&file, Loader::default());
    if out.has_errors() {
        return Err(out.diagnostics.iter().map(|d| d.render_plain()).collect());
    }
    Ok(out.printed)
}

const GROOVE: &str = r#"
let tool = flat(2mm, flute: 10mm)
let stone = block(40mm, 40mm, 10mm)
let line = segment((5, 20), (35, 20))
"#;

#[test]
fn a_phase_reads_the_boundaries_the_phase_before_made() {
    // Phase 1 engraves the outline of a square; phase 2 pockets what it left standing inside,
    // found on the stone, not in the drawing.
    let src = r#"
let tool = flat(2mm, flute: 10mm)
let square = polygon([(10, 10), (30, 10), (30, 30), (10, 30)])
let job = carve(block(40mm, 40mm, 10mm), [
    phase(1, "engrave the outline", [engrave(square, tool, 1mm)]),
    phase(2, "pocket what stands inside", fn(carved) {
        let inside = islands(carved, 0.5mm, closed: true)
        print(len(inside), area(inside[0]))
        [pocket(inside[0], tool, 2mm)]
    }),
], resolution: 0.1mm)
let s = simulate(job, resolution: 0.1mm)
print(levels(s))
print(depth_at(s, (20, 20)), depth_at(s, (10, 20)), depth_at(s, (5, 5)))
"#;
    let out = run(src).unwrap();
    // The island inside the 2 mm groove is the square inset by 1 mm: 18 × 18 mm.
    let first: Vec<&str> = out[0].split_whitespace().collect();
    assert_eq!(first[0], "1");
    let a: f64 = first[1].parse().unwrap();
    assert!((a - 324.0).abs() < 4.0, "{a}");
    assert_eq!(out[1], "[0 mm, 1 mm, 2 mm]");
    assert_eq!(out[2], "2 mm 1 mm 0 mm");
}

#[test]
fn a_depth_below_the_carved_surface_follows_it() {
    // A pocket 2 mm deep, then a line engraved 1 mm below the surface across it: 3 mm in the
    // pocket, 1 mm outside it.
    let src = format!(
        "{GROOVE}{}",
        r#"
let pocketed = simulate(carve(stone, [phase(1, "pocket", [pocket(polygon([(15, 10), (25, 10), (25, 30), (15, 30)]), tool, 2mm)])]), resolution: 0.1mm)
let job = carve(stone, [
    phase(1, "pocket", [pocket(polygon([(15, 10), (25, 10), (25, 30), (15, 30)]), tool, 2mm)]),
    phase(2, "engrave below the surface", fn(carved) { [engrave(line, tool, 1mm, surface: carved)] }),
], resolution: 0.1mm)
let s = simulate(job, resolution: 0.1mm)
print(depth_at(s, (20, 20)), depth_at(s, (8, 20)), depth_at(s, (20, 15)))
"#
    );
    let out = run(&src).unwrap();
    assert_eq!(out[0], "3 mm 1 mm 2 mm");
}

#[test]
fn sections_come_back_as_maximal_lines_and_arcs() {
    let src = format!(
        "{GROOVE}{}",
        r#"
let s = simulate(carve(stone, [phase(1, "engrave", [engrave(line, tool, 1mm)])]), resolution: 0.1mm)
let walls = section(s, 0.5mm)
let kinds = for e in elements(walls) { e.kind }
print(len(walls), len(flatten(for k in kinds { if k == "arc" { [k] } else { [] } })))
print(removed(s) > 60, removed(s) < 66)
"#
    );
    let out = run(&src).unwrap();
    // The stone's outline (4), the groove's two walls, its two round ends.
    assert_eq!(out[0], "8 2");
    // 2·1·30 + π·1²·1 ≈ 63.1 mm³.
    assert_eq!(out[1], "true true");
}

#[test]
fn a_carving_rule_diagram_shows_one_line_becoming_two() {
    let src = r#"
let r = carving_rule("carving rule 1", flat(4mm), 2mm)
emit r as "rule"
"#;
    let file = SourceFile::new("test.mgr", src);
    let out = run_source(&file, Loader::default());
    assert!(!out.has_errors());
    let (_, listing) = mgr::output::drawing_of(&out.emits[0]).unwrap();
    // Before: the construction line. After: two parallel walls 4 mm apart; the vertical section
    // gains the groove's walls and floor, with the x mark on the line's axis.
    insta::assert_snapshot!(listing);
}

#[test]
fn the_same_job_gives_the_same_stone() {
    let src = format!(
        "{GROOVE}{}",
        r#"
let job = carve(stone, [phase(1, "engrave", [engrave(line, tool, 1mm)])])
print(removed(simulate(job, resolution: 0.1mm)) == removed(simulate(job, resolution: 0.1mm)))
"#
    );
    assert_eq!(run(&src).unwrap()[0], "true");
}
