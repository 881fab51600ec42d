//! Emergent subshape matching: known counts, each checked against a formula or an independent
//! brute-force count.

use std::f64::consts::PI;

use glam::DVec2;
use mgr::geom::Similarity;
use mgr::rules::{find_matches, Group, GroupKind, Indeterminate};
use mgr::shape::{Element, Geometry, Shape};

fn v(x: f64, y: f64) -> DVec2 {
    DVec2::new(x, y)
}

fn square(x: f64, y: f64, s: f64) -> Shape {
    let p = [v(x, y), v(x + s, y), v(x + s, y + s), v(x, y + s)];
    Shape::from_elements((0..4).map(|i| Element::segment(p[i], p[(i + 1) % 4])))
}

/// The N×N grid as 2(N+1) maximal lines.
fn grid_lines(n: usize) -> Shape {
    let n_f = n as f64;
    let mut es = Vec::new();
    for i in 0..=n {
        let k = i as f64;
        es.push(Element::segment(v(0.0, k), v(n_f, k)));
        es.push(Element::segment(v(k, 0.0), v(k, n_f)));
    }
    Shape::from_elements(es)
}

/// The N×N grid as N·(N+1)·2 unit segments.
fn grid_units(n: usize) -> Shape {
    let mut es = Vec::new();
    for i in 0..=n {
        for j in 0..n {
            let (a, b) = (i as f64, j as f64);
            es.push(Element::segment(v(b, a), v(b + 1.0, a)));
            es.push(Element::segment(v(a, b), v(a, b + 1.0)));
        }
    }
    Shape::from_elements(es)
}

fn squares_formula(n: usize) -> usize {
    n * (n + 1) * (2 * n + 1) / 6
}

const SIM: Group = Group {
    kind: GroupKind::Similarity,
    reflections: true,
    scale: None,
};
const ISO: Group = Group {
    kind: GroupKind::Isometry,
    reflections: true,
    scale: None,
};

#[test]
fn squares_in_grids_under_similarity() {
    let unit = square(0.0, 0.0, 1.0);
    for n in 1..=6 {
        let m = find_matches(&unit, &grid_lines(n), &SIM).unwrap();
        assert_eq!(m.subshapes, squares_formula(n), "N = {n}");
        assert_eq!(m.transforms.len(), 8 * squares_formula(n), "N = {n}");
    }
}

#[test]
fn squares_in_grids_under_isometry() {
    let unit = square(0.0, 0.0, 1.0);
    for n in 1..=6 {
        let m = find_matches(&unit, &grid_lines(n), &ISO).unwrap();
        assert_eq!(m.subshapes, n * n, "N = {n}");
        assert_eq!(m.transforms.len(), 8 * n * n);
    }
}

#[test]
fn grid_drawn_as_unit_segments_scaled_or_jittered() {
    let n = 5;
    let unit = square(0.0, 0.0, 1.0);
    let design = grid_units(n);
    assert_eq!(design.element_count(), 2 * (n + 1));
    assert_eq!(
        find_matches(&unit, &design, &SIM).unwrap().subshapes,
        squares_formula(n)
    );
    for k in [1e-3, 1e3] {
        let t = Similarity::scale(k, DVec2::ZERO);
        let m = find_matches(&unit.transform(&t), &design.transform(&t), &SIM).unwrap();
        assert_eq!(m.subshapes, squares_formula(n), "scale {k}");
        assert_eq!(m.transforms.len(), 8 * squares_formula(n));
    }
    // Jitter every end by up to 1e-9 of the drawing's size.
    let mut state = 88172645463325252u64;
    let mut jit = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        ((state % 2001) as f64 / 1000.0 - 1.0) * 1e-9 * n as f64
    };
    let mut es = Vec::new();
    for e in grid_units(n).elements() {
        if let Geometry::Segment { a, b } = e.geometry {
            // Re-split into unit pieces so each jittered piece is separate input.
            let len = (b - a).length().round() as usize;
            for s in 0..len {
                let p = a.lerp(b, s as f64 / len as f64) + v(jit(), jit());
                let q = a.lerp(b, (s + 1) as f64 / len as f64) + v(jit(), jit());
                es.push(Element::segment(p, q));
            }
        }
    }
    let jittered = Shape::from_elements(es);
    assert_eq!(jittered.element_count(), 2 * (n + 1));
    let m = find_matches(&unit, &jittered, &SIM).unwrap();
    assert_eq!(m.subshapes, squares_formula(n));
    assert_eq!(m.transforms.len(), 8 * squares_formula(n));
}

/// Brute force: all triples of registration points that form a triangle whose three sides
/// are drawn.
fn brute_triangles(c: &Shape, pts: &[DVec2], equilateral_only: bool) -> usize {
    let mut count = 0;
    for i in 0..pts.len() {
        for j in i + 1..pts.len() {
            for k in j + 1..pts.len() {
                let (a, b, d) = (pts[i], pts[j], pts[k]);
                let area = ((b - a).perp_dot(d - a)).abs();
                if area < 1e-9 {
                    continue;
                }
                if equilateral_only {
                    let (x, y, z) = ((b - a).length(), (d - b).length(), (a - d).length());
                    if (x - y).abs() > 1e-9 || (y - z).abs() > 1e-9 {
                        continue;
                    }
                }
                let tri = Shape::from_elements([
                    Element::segment(a, b),
                    Element::segment(b, d),
                    Element::segment(d, a),
                ]);
                if tri.is_part_of(c) {
                    count += 1;
                }
            }
        }
    }
    count
}

fn hexagram() -> (Shape, Vec<DVec2>) {
    let corner = |k: usize, off: f64| {
        let t = off + k as f64 * 2.0 * PI / 3.0;
        v(t.cos(), t.sin())
    };
    let mut es = Vec::new();
    for off in [PI / 2.0, -PI / 2.0] {
        for k in 0..3 {
            es.push(Element::segment(corner(k, off), corner(k + 1, off)));
        }
    }
    let star = Shape::from_elements(es);
    // The registration points: every intersection of the six carriers.
    let lines = star.lines();
    let mut pts: Vec<DVec2> = Vec::new();
    for i in 0..lines.len() {
        for j in i + 1..lines.len() {
            let (a, b) = (&lines[i], &lines[j]);
            let d = a.dir.perp_dot(b.dir);
            if d.abs() > 1e-9 {
                let s = (b.base - a.base).perp_dot(b.dir) / d;
                let p = a.base + s * a.dir;
                if !pts.iter().any(|q| (*q - p).length() < 1e-9) {
                    pts.push(p);
                }
            }
        }
    }
    (star, pts)
}

#[test]
fn triangles_of_a_hexagram() {
    let (star, pts) = hexagram();
    let expected = brute_triangles(&star, &pts, true);
    // Two large triangles and six small points of the star.
    assert_eq!(expected, 8);
    let tri = Shape::from_elements([
        Element::segment(v(0.0, 0.0), v(1.0, 0.0)),
        Element::segment(v(1.0, 0.0), v(0.5, 3f64.sqrt() / 2.0)),
        Element::segment(v(0.5, 3f64.sqrt() / 2.0), v(0.0, 0.0)),
    ]);
    let m = find_matches(&tri, &star, &SIM).unwrap();
    assert_eq!(m.subshapes, expected);
    assert_eq!(
        m.transforms.len(),
        6 * expected,
        "an equilateral triangle has 6 symmetries"
    );
}

#[test]
fn emergent_square_where_two_squares_overlap() {
    // Two 2×2 squares overlapping in a 1×1 square that nobody drew.
    let design = square(0.0, 0.0, 2.0).sum(&square(1.0, 1.0, 2.0));
    let m = find_matches(&square(0.0, 0.0, 1.0), &design, &ISO).unwrap();
    assert_eq!(m.subshapes, 1);
    let sim = find_matches(&square(0.0, 0.0, 1.0), &design, &SIM).unwrap();
    assert_eq!(
        sim.subshapes, 3,
        "the two drawn squares and the emergent one"
    );
    let t = m.transforms[0];
    let found = square(0.0, 0.0, 1.0).transform(&t);
    assert!(found.same_as(&square(1.0, 1.0, 1.0)));
}

#[test]
fn extended_side_gives_no_false_squares() {
    // A unit square with its bottom side extended to the right by 3: only one square.
    let design = square(0.0, 0.0, 1.0).sum(&Shape::from_elements([Element::segment(
        v(1.0, 0.0),
        v(4.0, 0.0),
    )]));
    let m = find_matches(&square(0.0, 0.0, 1.0), &design, &SIM).unwrap();
    assert_eq!(m.subshapes, 1);
    assert_eq!(m.transforms.len(), 8);
}

#[test]
fn vesicas_of_the_six_fold_grid() {
    // The seven-circle grid of thesis figure 3.3.
    let r = 1.0;
    let mut es = vec![Element::circle(DVec2::ZERO, r)];
    for k in 0..6 {
        let t = k as f64 * PI / 3.0;
        es.push(Element::circle(v(t.cos(), t.sin()) * r, r));
    }
    let grid = Shape::from_elements(es);
    // A vesica: the lens of two unit circles whose centres are one radius apart.
    let lens = Shape::from_elements([
        Element::arc(DVec2::ZERO, 1.0, -PI / 3.0, PI / 3.0),
        Element::arc(v(1.0, 0.0), 1.0, 2.0 * PI / 3.0, 4.0 * PI / 3.0),
    ]);
    assert_eq!(lens.element_count(), 2);
    let m = find_matches(&lens, &grid, &ISO).unwrap();
    // Brute force: every pair of grid circles whose centres are one radius apart bounds one
    // lens; there are 6 (centre with ring) + 6 (neighbours on the ring) = 12 such pairs.
    let centers: Vec<DVec2> = grid.circles().iter().map(|c| c.center).collect();
    let mut pairs = 0;
    for i in 0..centers.len() {
        for j in i + 1..centers.len() {
            if ((centers[i] - centers[j]).length() - r).abs() < 1e-9 {
                pairs += 1;
            }
        }
    }
    assert_eq!(pairs, 12);
    assert_eq!(m.subshapes, pairs);
    assert_eq!(m.transforms.len(), 4 * pairs, "a vesica has 4 symmetries");
}

#[test]
fn indeterminate_left_sides_are_reported() {
    let one = Shape::from_elements([Element::segment(v(0.0, 0.0), v(1.0, 0.0))]);
    assert_eq!(
        find_matches(&one, &grid_lines(2), &SIM).unwrap_err(),
        Indeterminate::OneLine
    );
    let parallel = one.sum(&Shape::from_elements([Element::segment(
        v(0.0, 1.0),
        v(1.0, 1.0),
    )]));
    assert_eq!(
        find_matches(&parallel, &grid_lines(2), &SIM).unwrap_err(),
        Indeterminate::ParallelLines
    );
    let cross = Shape::from_elements([
        Element::segment(v(-1.0, 0.0), v(1.0, 0.0)),
        Element::segment(v(0.0, -1.0), v(0.0, 1.0)),
    ]);
    assert_eq!(
        find_matches(&cross, &grid_lines(2), &SIM).unwrap_err(),
        Indeterminate::ThroughOnePoint
    );
    // Under isometry the cross is determinate: it fits at every inner crossing of the grid.
    let m = find_matches(&cross, &grid_lines(2), &ISO).unwrap();
    assert_eq!(
        m.subshapes, 1,
        "only the centre of a 2×2 grid has room on all four arms"
    );
    assert_eq!(m.transforms.len(), 8);
    let circle = Shape::from_elements([Element::circle(DVec2::ZERO, 1.0)]);
    assert_eq!(
        find_matches(&circle, &grid_lines(2), &ISO).unwrap_err(),
        Indeterminate::LoneCircle
    );
}

#[test]
fn reflections_can_be_excluded() {
    let m = find_matches(
        &square(0.0, 0.0, 1.0),
        &grid_lines(3),
        &Group {
            reflections: false,
            ..SIM
        },
    )
    .unwrap();
    assert_eq!(m.subshapes, squares_formula(3));
    assert_eq!(m.transforms.len(), 4 * squares_formula(3));
}

#[test]
fn matches_come_out_in_the_same_order_every_time() {
    let a = find_matches(&square(0.0, 0.0, 1.0), &grid_lines(4), &SIM).unwrap();
    let b = find_matches(&square(0.0, 0.0, 1.0), &grid_lines(4), &SIM).unwrap();
    assert_eq!(
        a.transforms.iter().map(|t| t.to_rows()).collect::<Vec<_>>(),
        b.transforms.iter().map(|t| t.to_rows()).collect::<Vec<_>>()
    );
    // Subshape indices are non-decreasing: all transformations of one subshape together.
    assert!(a.subshape_of.windows(2).all(|w| w[0] <= w[1]));
}

fn path(pts: &[(f64, f64)]) -> Vec<Element> {
    pts.windows(2)
        .map(|w| Element::segment(v(w[0].0, w[0].1), v(w[1].0, w[1].1)))
        .collect()
}

#[test]
fn free_end_tells_two_subshapes_apart() {
    // A unit square whose bottom runs on past a corner; the design's bottom runs on both ways,
    // so the square and its mirror image are two different subshapes on the same corners.
    let mut lhs = path(&[(0.0, 0.0), (1.5, 0.0)]);
    lhs.extend(path(&[(1.0, 0.0), (1.0, 1.0), (0.0, 1.0), (0.0, 0.0)]));
    let mut design = path(&[(-0.5, 0.0), (1.5, 0.0)]);
    design.extend(path(&[(1.0, 0.0), (1.0, 1.0), (0.0, 1.0), (0.0, 0.0)]));
    let m = find_matches(
        &Shape::from_elements(lhs),
        &Shape::from_elements(design),
        &SIM,
    )
    .unwrap();
    assert_eq!((m.subshapes, m.transforms.len()), (2, 2));
    assert_eq!(m.subshape_of, vec![0, 1]);
}

fn labelled_point(x: f64, y: f64, l: &str) -> Element {
    Element::labelled(Geometry::Point(v(x, y)), l)
}

#[test]
fn labelled_corner_gives_four_subshapes() {
    // A square with `x` at one corner has two symmetries (the diagonal through `x`); in a
    // square with `x` at every corner it matches at each corner: 4 subshapes, 8 maps.
    let lhs = square(0.0, 0.0, 1.0).sum(&Shape::from_elements([labelled_point(0.0, 0.0, "x")]));
    let design = square(0.0, 0.0, 1.0).sum(&Shape::from_elements(
        [(0.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.0, 1.0)].map(|(x, y)| labelled_point(x, y, "x")),
    ));
    let m = find_matches(&lhs, &design, &SIM).unwrap();
    assert_eq!((m.subshapes, m.transforms.len()), (4, 8));
    for k in 0..4 {
        assert_eq!(m.subshape_of.iter().filter(|&&s| s == k).count(), 2);
    }
}

#[test]
fn tolerance_sized_images_are_never_matches() {
    // The bottom bends by 1e-6 at its middle: two carriers, and registration points a
    // tolerance apart. Squares that small are not matches; the bent square is not one either.
    let design = Shape::from_elements(path(&[
        (0.0, 0.0),
        (0.5, 1e-6),
        (1.0, 0.0),
        (1.0, 1.0),
        (0.0, 1.0),
        (0.0, 0.0),
    ]));
    let m = find_matches(&square(0.0, 0.0, 1.0), &design, &SIM).unwrap();
    assert_eq!((m.subshapes, m.transforms.len()), (0, 0));
}

/// A 4×4 grid drawn as unit pieces, every end moved by `jitter` (a fraction of the drawing's
/// size) in a direction from `seed`.
fn jittered_pieces(n: usize, jitter: f64, seed: u64) -> Shape {
    let size = (2.0f64).sqrt() * n as f64;
    let mut state = seed | 1;
    let mut jit = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        let a = (state % 100_000) as f64 / 100_000.0 * 2.0 * PI;
        v(a.cos(), a.sin()) * jitter * size
    };
    let mut es = Vec::new();
    for i in 0..=n {
        for j in 0..n {
            let (a, b) = (i as f64, j as f64);
            es.push(Element::segment(v(b, a) + jit(), v(b + 1.0, a) + jit()));
            es.push(Element::segment(v(a, b) + jit(), v(a, b + 1.0) + jit()));
        }
    }
    Shape::from_elements(es)
}

#[test]
fn grid_of_jittered_pieces_keeps_its_thirty_squares() {
    for (k, jitter) in [3e-8, 5e-8, 7e-8, 1e-7].into_iter().enumerate() {
        for seed in 0..8u64 {
            let design = jittered_pieces(4, jitter, 0x9e37_79b9 * (seed + 1) + k as u64);
            assert_eq!(design.lines().len(), 10, "jitter {jitter}, seed {seed}");
            let m = find_matches(&square(0.0, 0.0, 1.0), &design, &SIM).unwrap();
            assert_eq!(
                (m.subshapes, m.transforms.len()),
                (30, 240),
                "jitter {jitter}, seed {seed}"
            );
        }
    }
}

#[test]
fn affine_square_matches_every_rectangle_of_a_grid() {
    // A 3×3 grid of horizontal and vertical lines: C(4,2)² = 36 rectangles, and a square has
    // 8 affine self-maps.
    let affine = Group {
        kind: GroupKind::Affine,
        reflections: true,
        scale: None,
    };
    let m = find_matches(&square(0.0, 0.0, 1.0), &grid_lines(3), &affine).unwrap();
    assert_eq!((m.subshapes, m.transforms.len()), (36, 288));
    let linear = Group {
        kind: GroupKind::Linear,
        ..affine
    };
    // Fixing the origin: the rectangles with a corner at the origin, each in two ways (the
    // corner at the origin stays there: identity or the diagonal flip of the square).
    let m = find_matches(&square(0.0, 0.0, 1.0), &grid_lines(3), &linear).unwrap();
    assert_eq!((m.subshapes, m.transforms.len()), (9, 18));
    assert!(
        m.transforms.iter().all(|t| t.det().abs() >= 1.0),
        "no map squashes the square"
    );
    let circle = Shape::from_elements([Element::circle(v(0.5, 0.5), 0.5)]);
    assert_eq!(
        find_matches(&square(0.0, 0.0, 1.0).sum(&circle), &grid_lines(3), &affine).unwrap_err(),
        Indeterminate::NeedsLines
    );
}
