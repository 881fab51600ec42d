//! Definition rules: the faces of a layout's arrangement, counted against what the figures
//! show, and selected by sides, area and a point inside.

use mgr::diag::SourceFile;
use mgr::eval::{run_source, Loader, Value};

fn value(src: &str) -> Value {
    let out = run_source(&SourceFile::new("def.mgr", src), Loader::default());
    let shown: String = out.diagnostics.iter().map(|d| d.render_plain()).collect();
    assert!(!out.has_errors(), "{shown}");
    out.value.expect("a value")
}

fn number(src: &str) -> f64 {
    match value(src) {
        Value::Num(n) => n.v,
        other => panic!("not a number: {other}"),
    }
}

#[test]
fn two_overlapping_squares_make_three_faces() {
    let src =
        "let a = polygon([(0, 0), (2, 0), (2, 2), (0, 2)])\nlet b = translate(a, vec(1, 1))\n";
    assert_eq!(number(&format!("{src}len(faces(a + b))")), 3.0);
    assert_eq!(
        number(&format!("{src}area(face_at(a + b, (1.5, 1.5)))")),
        1.0
    );
    assert_eq!(
        number(&format!("{src}len(faces(a + b, sides: 4))")),
        1.0,
        "the emergent square"
    );
    assert_eq!(
        number(&format!("{src}len(faces(a + b, sides: 6))")),
        2.0,
        "two L-shaped hexagons"
    );
}

#[test]
fn hexagons_on_the_six_fold_grid_give_triangles_and_rhombuses() {
    // Thesis §3: tessellating hexagons on the six-fold grid "generates triangles and rhombuses".
    // The seven hexagons fuse into 15 maximal lines in three directions; inside the outline
    // they bound 12 equilateral triangles and 6 rhombuses.
    let src = "let g = grid((0, 0), 20, 6)\nlet h = sum(for c in centers(g) { inscribed(circle(c, 20), 6) })\n";
    assert_eq!(number(&format!("{src}len(faces(h, sides: 3))")), 12.0);
    assert_eq!(number(&format!("{src}len(faces(h, sides: 4))")), 6.0);
    assert_eq!(number(&format!("{src}len(faces(h))")), 18.0);
    // All triangles are equilateral with side 20: area 100·√3.
    let tri = number(&format!("{src}area(faces(h, sides: 3)[0])"));
    assert!((tri - 100.0 * 3f64.sqrt()).abs() < 1e-6, "{tri}");
}

#[test]
fn the_seven_circle_grid_has_twenty_four_faces() {
    // Euler: 13 vertices (the centre, where all six ring circles meet; 6 points on the first
    // circle; 6 outer crossings of neighbouring ring circles) and 36 arcs (6 on the first
    // circle, 5 on each ring circle), so F = E − V + 2 = 25 regions, one of them unbounded. The only two-sided faces are the 6
    // petals through the centre (two arcs from the centre to a crossing on the first circle).
    let src = "let g = grid((0, 0), 20, 6)\n";
    assert_eq!(number(&format!("{src}len(faces(g))")), 24.0);
    assert_eq!(number(&format!("{src}len(faces(g, sides: 2))")), 6.0);
}

#[test]
fn a_point_outside_every_face_is_a_diagnostic() {
    let out = run_source(
        &SourceFile::new(
            "def.mgr",
            "face_at(polygon([(0, 0), (1, 0), (0, 1)]), (5, 5))",
        ),
        Loader::default(),
    );
    assert_eq!(out.diagnostics[0].code, "mgr::eval::degenerate-geometry");
}

/// `face_at` and `faces` keep the faces of the shape last asked about: asking about another
/// shape in between, or a shape equal to it but made anew, gives that shape's own faces.
#[test]
fn faces_of_shapes_asked_in_turn_are_each_their_own() {
    let src = "let a = polygon([(0, 0), (2, 0), (2, 2), (0, 2)])\n\
               let b = a + translate(a, vec(1, 1))\n\
               let areas = for s in [a, b, a, b, a + a] { area(face_at(s, (1.5, 1.5))) }\n\
               let counts = for s in [b, a, b] { len(faces(s)) }\n\
               areas + counts";
    let Value::List(items) = value(src) else {
        panic!("a list")
    };
    let shown: Vec<String> = items.iter().map(|v| v.to_string()).collect();
    assert_eq!(
        shown,
        ["4 mm^2", "1 mm^2", "4 mm^2", "1 mm^2", "4 mm^2", "3", "1", "3"]
    );
}

#[test]
fn faces_as_regions_keep_their_holes_and_their_boundaries() {
    // A 4 × 4 square with a 2 × 2 square inside: two faces, the ring (16 − 4) and the hole (4).
    let src = "let outer = polygon([(0, 0), (4, 0), (4, 4), (0, 4)])\nlet inner = polygon([(1, 1), (3, 1), (3, 3), (1, 3)])\nlet s = outer + inner\n";
    assert_eq!(number(&format!("{src}len(face_regions(s))")), 2.0);
    assert_eq!(number(&format!("{src}area(face_regions(s)[0])")), 12.0);
    assert_eq!(
        number(&format!("{src}area(face_regions(s, max_area: 5)[0])")),
        4.0
    );
    // The ring's boundary is both loops; the hole's is the face's closed boundary.
    assert!(matches!(
        value(&format!("{src}boundary(face_regions(s)[0]) == s and boundary(face_regions(s)[1]) == faces(s)[1]")),
        Value::Bool(true)
    ));
    // The ring holds (0.5, 0.5); the hole (2, 2).
    assert_eq!(
        number(&format!(
            "{src}area(regions_at(s, [(0.5, 0.5), (2, 2)])[0])"
        )),
        12.0
    );
    assert_eq!(
        number(&format!(
            "{src}area(sum(regions_at(s, [(0.5, 0.5), (2, 2)])))"
        )),
        16.0
    );
}
