//! Patterns X–XIX (thesis §3.2–§3.6): the emergent facts each example program asserts, counted
//! by the matcher and checked here from outside. Every example ends with the list of its counts
//! (or one count) and prints them; the independent reasoning for each number is in the
//! example's comments and in the notes below.

use mgr::diag::SourceFile;
use mgr::eval::{run_source, Loader, Outcome, Value};

fn run(name: &str) -> Outcome {
    let path = format!("examples/{name}.mgr");
    let text = std::fs::read_to_string(&path).expect("the example exists");
    let out = run_source(&SourceFile::new(path.clone(), text), Loader::default());
    let shown: String = out.diagnostics.iter().map(|d| d.render_plain()).collect();
    assert!(!out.has_errors(), "{path}:\n{shown}");
    out
}

/// The program's final value as whole numbers: a list of counts, or one count.
fn counts(out: &Outcome) -> Vec<u64> {
    fn whole(v: &Value) -> u64 {
        match v {
            Value::Num(n) if n.dim.is_scalar() && n.v >= 0.0 && n.v.fract() == 0.0 => n.v as u64,
            other => panic!("expected a count, found {other:?}"),
        }
    }
    match out
        .value
        .as_ref()
        .expect("the program ends with its counts")
    {
        Value::List(items) => items.iter().map(whole).collect(),
        v => vec![whole(v)],
    }
}

fn printed(out: &Outcome) -> String {
    out.printed.join("\n")
}

#[test]
fn pattern_x_one_star_of_two_triangles_and_twelve_small_ones() {
    // The translated lines lie on a triangular net of spacing a third of the edge: one star at
    // the centre, made of two large triangles; six small triangles are its points, six more sit
    // between the crossings near the edges and the edges' middle thirds.
    let out = run("pattern-10");
    assert_eq!(counts(&out), [1, 12, 2]);
    assert!(
        printed(&out).contains("six-pointed stars 1"),
        "{}",
        printed(&out)
    );
}

#[test]
fn pattern_xi_the_square_makes_four_triangles() {
    // The square through the dodecagons' inner corners cuts the hollow between them into itself
    // and one equilateral triangle on each side.
    let out = run("pattern-11");
    assert_eq!(counts(&out), [4, 1]);
}

#[test]
fn pattern_xii_stars_kept_and_small_squares_between_them() {
    // Four units in the band: four stars survive the removal of the octagons, and neighbouring
    // star points overlap in a small square between each pair, three.
    let out = run("pattern-12");
    assert_eq!(counts(&out), [4, 3]);
}

#[test]
fn pattern_xiii_twenty_rhombi_and_two_stars_are_kept() {
    // The two inner rings of the decagon rosette: ten thin rhombi, ten wide ones, and the two
    // ten-pointed stars they outline.
    let out = run("pattern-13");
    assert_eq!(counts(&out), [10, 10, 2]);
}

#[test]
fn pattern_xiv_six_pointed_stars_at_the_circles_with_six_neighbours() {
    // 19 circles in two rings: a star needs all six neighbours, which only the centre and the
    // first ring have (1 + 6); neighbouring pairs overlap in a rhombus, 9k² + 3k = 42 for k = 2.
    let out = run("pattern-14");
    assert_eq!(counts(&out), [7, 42]);
    assert!(
        printed(&out).contains("six-pointed stars 7"),
        "{}",
        printed(&out)
    );
}

#[test]
fn pattern_xv_extrusion_one_ten_pointed_star_at_the_centre() {
    let out = run("pattern-15-extrusion");
    assert_eq!(counts(&out), [1]);
}

#[test]
fn pattern_xvi_extrusion_eight_rhomboids() {
    // Two rhomboids in each of the four gaps between neighbouring octagons.
    let out = run("pattern-16-extrusion");
    assert_eq!(counts(&out), [8]);
}

#[test]
fn pattern_xvii_links_and_blades() {
    // A 3 × 3 lattice of touching circles has 2 · 3 · 2 = 12 touching pairs, each joined by one
    // straight line; each of the nine wheels has eight blades.
    let out = run("pattern-17");
    assert_eq!(counts(&out), [12, 72]);
}

#[test]
fn pattern_xviii_pairs_of_pentagons() {
    // One pair at each of the 16 inner corners of a 5 × 5 grid (32 pentagons), and 8 more
    // pentagons closed by the frame.
    let out = run("pattern-18");
    assert_eq!(counts(&out), [40, 16]);
}

#[test]
fn pattern_xix_star_hexagons_and_pairs_of_pentagons() {
    // Every closed part is one of the three kinds the thesis names: the star at the centre, the
    // six ring hexagons, and the six pairs of pentagons between the star's points — 13 parts.
    let out = run("pattern-19");
    assert_eq!(counts(&out), [1, 6, 6]);
    assert!(
        printed(&out).contains("closed parts 13"),
        "{}",
        printed(&out)
    );
}

#[test]
fn pattern_xv_rotation_six_zs_and_no_triangle() {
    // Six Zs kept around the centre; the neighbours' subtractions erase the central hexagon's
    // edges (they are the neighbours' edges too), so none of the 42 triangles is left.
    let out = run("pattern-15-rotation");
    assert_eq!(counts(&out), [6, 0]);
}

#[test]
fn pattern_xvi_curving_eight_lobes_and_eight_scallops() {
    let out = run("pattern-16-curving");
    assert_eq!(counts(&out), [8, 8]);
}
