//! The shape algebra: reduction cases, operations, and its laws as properties.

use std::f64::consts::{PI, TAU};

use glam::DVec2;
use mgr::geom::Similarity;
use mgr::shape::{Element, Geometry, Shape};
use proptest::prelude::*;

fn v(x: f64, y: f64) -> DVec2 {
    DVec2::new(x, y)
}

fn seg(ax: f64, ay: f64, bx: f64, by: f64) -> Element {
    Element::segment(v(ax, ay), v(bx, by))
}

fn shape(es: Vec<Element>) -> Shape {
    Shape::from_elements(es)
}

fn lines_of(s: &Shape) -> Vec<String> {
    s.listing().lines().skip(1).map(str::to_string).collect()
}

/// Whether two maximal elements are the same within `eps`, compared from outside the algebra:
/// their kinds, labels and weights, and their ends (segments either way round, arcs by the
/// points they start and end at, so an arc near angle 0 is not two angles apart).
fn same_element(x: &Element, y: &Element, eps: f64) -> bool {
    let near = |p: DVec2, q: DVec2| (p - q).length() <= eps;
    let at = |c: DVec2, r: f64, t: f64| c + r * DVec2::new(t.cos(), t.sin());
    x.label == y.label
        && x.weight == y.weight
        && match (&x.geometry, &y.geometry) {
            (Geometry::Point(p), Geometry::Point(q)) => near(*p, *q),
            (Geometry::Segment { a, b }, Geometry::Segment { a: c, b: d }) => {
                (near(*a, *c) && near(*b, *d)) || (near(*a, *d) && near(*b, *c))
            }
            (
                Geometry::Circle { center, radius },
                Geometry::Circle {
                    center: c,
                    radius: r,
                },
            ) => near(*center, *c) && (radius - r).abs() <= eps,
            (
                Geometry::Arc {
                    center,
                    radius,
                    start,
                    end,
                },
                Geometry::Arc {
                    center: c,
                    radius: r,
                    start: s,
                    end: e,
                },
            ) => {
                near(*center, *c)
                    && (radius - r).abs() <= eps
                    && near(at(*center, *radius, *start), at(*c, *r, *s))
                    && near(at(*center, *radius, *end), at(*c, *r, *e))
                    && ((end - start) - (e - s)).abs() < PI
            }
            _ => false,
        }
}

/// Equality of shapes without the algebra (`same_as` is built on `difference`, which the laws
/// test): the same number of maximal elements, each matched by one of the other's within a
/// millionth of the drawing. Maximal form is canonical, so equal shapes list alike.
fn same_listing(a: &Shape, b: &Shape) -> Result<(), String> {
    let (ea, eb) = (a.elements(), b.elements());
    let show = || format!("{}\nvs\n{}", a.listing(), b.listing());
    if ea.len() != eb.len() {
        return Err(format!(
            "{} vs {} elements:\n{}",
            ea.len(),
            eb.len(),
            show()
        ));
    }
    let bounds = a.bounds().union(b.bounds());
    let size = if bounds.is_empty() {
        0.0
    } else {
        (bounds.hi - bounds.lo).length()
    };
    let eps = (1e-6 * size).max(1e-9);
    let mut used = vec![false; eb.len()];
    for x in &ea {
        match (0..eb.len()).find(|&j| !used[j] && same_element(x, &eb[j], eps)) {
            Some(j) => used[j] = true,
            None => return Err(format!("{x:?} has no match:\n{}", show())),
        }
    }
    Ok(())
}

#[test]
fn same_listing_tells_shapes_apart() {
    let a = shape(vec![
        seg(0.0, 0.0, 2.0, 0.0),
        Element::arc(v(0.0, 0.0), 1.0, 0.0, PI),
    ]);
    assert!(same_listing(&a, &a.transform(&Similarity::IDENTITY)).is_ok());
    let shorter = shape(vec![
        seg(0.0, 0.0, 1.9, 0.0),
        Element::arc(v(0.0, 0.0), 1.0, 0.0, PI),
    ]);
    assert!(same_listing(&a, &shorter).is_err());
    let other_arc = shape(vec![
        seg(0.0, 0.0, 2.0, 0.0),
        Element::arc(v(0.0, 0.0), 1.0, PI, TAU),
    ]);
    assert!(same_listing(&a, &other_arc).is_err());
    let heavier = a.with_weight(2.0);
    assert!(same_listing(&a, &heavier).is_err());
}

#[test]
fn embedded_segment_is_absorbed() {
    let s = shape(vec![seg(0.0, 0.0, 10.0, 0.0), seg(2.0, 0.0, 5.0, 0.0)]);
    assert_eq!(lines_of(&s), ["segment (0.0000, 0.0000) (10.0000, 0.0000)"]);
}

#[test]
fn properly_embedded_with_and_without_shared_end() {
    for inner in [
        seg(0.0, 0.0, 4.0, 0.0),
        seg(6.0, 0.0, 10.0, 0.0),
        seg(3.0, 0.0, 4.0, 0.0),
    ] {
        let s = shape(vec![seg(10.0, 0.0, 0.0, 0.0), inner]);
        assert_eq!(s.element_count(), 1, "{}", s.listing());
    }
}

#[test]
fn overlapping_and_touching_segments_fuse() {
    let s = shape(vec![seg(0.0, 1.0, 6.0, 4.0), seg(4.0, 3.0, 10.0, 6.0)]);
    assert_eq!(lines_of(&s), ["segment (0.0000, 1.0000) (10.0000, 6.0000)"]);
    let t = shape(vec![seg(0.0, 0.0, 0.0, 5.0), seg(0.0, 5.0, 0.0, 9.0)]);
    assert_eq!(lines_of(&t), ["segment (0.0000, 0.0000) (0.0000, 9.0000)"]);
}

#[test]
fn separate_and_parallel_segments_stay_apart() {
    let s = shape(vec![
        seg(0.0, 0.0, 1.0, 0.0),
        seg(2.0, 0.0, 3.0, 0.0),
        seg(0.0, 1.0, 3.0, 1.0),
    ]);
    assert_eq!(s.element_count(), 3);
    assert_eq!(s.lines().len(), 2);
}

#[test]
fn arcs_across_angle_zero_fuse() {
    let c = v(1.0, 2.0);
    let s = shape(vec![
        Element::arc(c, 3.0, -PI / 4.0, PI / 8.0),
        Element::arc(c, 3.0, PI / 8.0, PI / 2.0),
    ]);
    assert_eq!(
        lines_of(&s),
        ["arc (1.0000, 2.0000) r 3.0000 from 315.0000° to 450.0000°"]
    );
    let full = shape(vec![
        Element::arc(c, 3.0, 0.5, 3.0),
        Element::arc(c, 3.0, 3.0, 0.5 + TAU),
    ]);
    assert_eq!(lines_of(&full), ["circle (1.0000, 2.0000) r 3.0000"]);
}

#[test]
fn arc_embedded_in_circle_is_absorbed() {
    let s = shape(vec![
        Element::circle(v(0.0, 0.0), 2.0),
        Element::arc(v(0.0, 0.0), 2.0, 5.0, 7.0),
    ]);
    assert_eq!(lines_of(&s), ["circle (0.0000, 0.0000) r 2.0000"]);
}

#[test]
fn difference_of_circle_and_arc_is_the_rest() {
    let circle = shape(vec![Element::circle(v(0.0, 0.0), 1.0)]);
    let arc = shape(vec![Element::arc(v(0.0, 0.0), 1.0, -0.5, 0.5)]);
    let rest = circle.difference(&arc);
    assert_eq!(
        lines_of(&rest),
        ["arc (0.0000, 0.0000) r 1.0000 from 28.6479° to 331.3521°"]
    );
    assert_eq!(same_listing(&rest.sum(&arc), &circle), Ok(()));
}

#[test]
fn labels_keep_elements_apart_and_fuse_alike() {
    let a = Element::labelled(
        Geometry::Segment {
            a: v(0.0, 0.0),
            b: v(2.0, 0.0),
        },
        "a",
    );
    let b = Element::labelled(
        Geometry::Segment {
            a: v(1.0, 0.0),
            b: v(3.0, 0.0),
        },
        "b",
    );
    let a2 = Element::labelled(
        Geometry::Segment {
            a: v(1.5, 0.0),
            b: v(4.0, 0.0),
        },
        "a",
    );
    let s = shape(vec![a, b, a2]);
    assert_eq!(
        lines_of(&s),
        [
            "segment (0.0000, 0.0000) (4.0000, 0.0000) label \"a\"",
            "segment (1.0000, 0.0000) (3.0000, 0.0000) label \"b\""
        ]
    );
}

#[test]
fn weights_sum_max_product_min() {
    let heavy = Element {
        weight: 3.0,
        ..seg(0.0, 0.0, 4.0, 0.0)
    };
    let a = shape(vec![heavy]);
    let b = shape(vec![seg(2.0, 0.0, 6.0, 0.0)]);
    assert_eq!(
        lines_of(&a.sum(&b)),
        [
            "segment (0.0000, 0.0000) (4.0000, 0.0000) weight 3.0000",
            "segment (4.0000, 0.0000) (6.0000, 0.0000)"
        ]
    );
    assert_eq!(
        lines_of(&a.product(&b)),
        ["segment (2.0000, 0.0000) (4.0000, 0.0000)"]
    );
}

#[test]
fn points_fuse_and_keep_the_larger_weight() {
    let p = Element::labelled(Geometry::Point(v(1.0, 1.0)), "x");
    let q = Element {
        weight: 2.0,
        ..Element::labelled(Geometry::Point(v(1.0, 1.0 + 1e-12)), "x")
    };
    // 1e-12 apart in a drawing 10 long: one point.
    let s = shape(vec![p, q, seg(0.0, 0.0, 10.0, 0.0)]);
    assert_eq!(
        lines_of(&s),
        [
            "point (1.0000, 1.0000) label \"x\" weight 2.0000",
            "segment (0.0000, 0.0000) (10.0000, 0.0000)"
        ]
    );
}

#[test]
fn degenerate_pieces_are_dropped() {
    let s = shape(vec![
        seg(1.0, 1.0, 1.0, 1.0),
        Element::circle(v(0.0, 0.0), 0.0),
    ]);
    assert!(s.is_empty());
    let nan = shape(vec![seg(f64::NAN, 0.0, 1.0, 1.0)]);
    assert!(nan.is_empty());
}

#[test]
fn reflection_reverses_arcs() {
    let arc = shape(vec![Element::arc(v(0.0, 0.0), 1.0, 0.0, PI / 2.0)]);
    let m = arc.transform(&Similarity::reflect(v(0.0, 0.0), v(1.0, 0.0)));
    assert_eq!(
        lines_of(&m),
        ["arc (0.0000, 0.0000) r 1.0000 from 270.0000° to 360.0000°"]
    );
}

#[test]
fn algebra_of_shapes() {
    use mgr::shape::Algebra;
    assert_eq!(
        shape(vec![seg(0.0, 0.0, 1.0, 0.0)]).algebra(),
        Some(Algebra::U12)
    );
    assert_eq!(
        shape(vec![Element::point(v(0.0, 0.0))]).algebra(),
        Some(Algebra::U02)
    );
    let label = Element::labelled(Geometry::Point(v(0.0, 0.0)), "x");
    assert_eq!(shape(vec![label]).algebra(), None);
}

// ---- properties ----

/// A random shape of segments on a few carriers (so that overlaps are common), arcs on a few
/// circles, and labelled points on a small lattice.
fn arb_shape() -> impl Strategy<Value = Shape> {
    let segment = (0..6usize, -4i32..4, -4i32..4).prop_map(|(k, s, l)| {
        let dirs = [
            v(1.0, 0.0),
            v(0.0, 1.0),
            v(1.0, 1.0),
            v(1.0, -2.0),
            v(3.0, 1.0),
            v(-1.0, 4.0),
        ];
        let bases = [
            v(0.0, 0.0),
            v(1.0, 2.0),
            v(-2.0, 1.0),
            v(0.5, -1.5),
            v(2.0, 2.0),
            v(-1.0, -3.0),
        ];
        let d = dirs[k].normalize();
        let (s, l) = (s as f64 * 0.75, (l as f64 * 0.5).abs() + 0.5);
        Element::segment(bases[k] + s * d, bases[k] + (s + l) * d)
    });
    let arc = (0..3usize, 0..8i32, 1..8i32).prop_map(|(k, s, sweep)| {
        let centers = [v(0.0, 0.0), v(1.0, 0.0), v(-1.0, 2.0)];
        let start = s as f64 * PI / 4.0;
        Element::arc(
            centers[k],
            1.5 + k as f64,
            start,
            start + sweep as f64 * PI / 4.0,
        )
    });
    let point = (-3i32..3, -3i32..3)
        .prop_map(|(x, y)| Element::labelled(Geometry::Point(v(x as f64, y as f64)), "x"));
    (
        prop::collection::vec(segment, 0..8),
        prop::collection::vec(arc, 0..4),
        prop::collection::vec(point, 0..3),
    )
        .prop_map(|(s, a, p)| Shape::from_elements(s.into_iter().chain(a).chain(p)))
}

fn arb_similarity() -> impl Strategy<Value = Similarity> {
    (
        -3.0..3.0f64,
        0.2..4.0f64,
        any::<bool>(),
        -5.0..5.0f64,
        -5.0..5.0f64,
    )
        .prop_map(|(angle, k, reflect, tx, ty)| {
            let mut t = Similarity::rotate(angle, DVec2::ZERO)
                .then(&Similarity::scale(k, DVec2::ZERO))
                .then(&Similarity::translate(v(tx, ty)));
            if reflect {
                t = t.then(&Similarity::reflect(v(0.3, 0.1), v(1.0, 0.4)));
            }
            t
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    #[test]
    fn sum_is_commutative(a in arb_shape(), b in arb_shape()) {
        prop_assert_eq!(same_listing(&a.sum(&b), &b.sum(&a)), Ok(()));
    }

    #[test]
    fn sum_is_associative(a in arb_shape(), b in arb_shape(), c in arb_shape()) {
        prop_assert_eq!(same_listing(&a.sum(&b).sum(&c), &a.sum(&b.sum(&c))), Ok(()));
    }

    #[test]
    fn sum_is_idempotent(a in arb_shape()) {
        prop_assert_eq!(same_listing(&a.sum(&a), &a), Ok(()));
        prop_assert_eq!(a.sum(&a).listing(), a.listing());
    }

    #[test]
    fn difference_is_a_part(a in arb_shape(), b in arb_shape()) {
        prop_assert!(a.difference(&b).is_part_of(&a));
    }

    #[test]
    fn difference_and_product_rebuild_the_whole(a in arb_shape(), b in arb_shape()) {
        let whole = a.difference(&b).sum(&a.product(&b));
        prop_assert_eq!(same_listing(&whole, &a), Ok(()));
    }

    #[test]
    fn a_shape_is_part_of_a_sum(a in arb_shape(), b in arb_shape()) {
        prop_assert!(a.is_part_of(&a.sum(&b)));
        prop_assert!(a.product(&b).is_part_of(&a));
    }

    #[test]
    fn transformations_preserve_the_part_relation(
        a in arb_shape(), b in arb_shape(), t in arb_similarity()
    ) {
        let whole = a.sum(&b);
        prop_assert!(a.transform(&t).is_part_of(&whole.transform(&t)));
        let back = a.transform(&t).transform(&t.inverse());
        prop_assert_eq!(same_listing(&back, &a), Ok(()));
    }

    #[test]
    fn fusing_is_independent_of_order(a in arb_shape(), seed in any::<u64>()) {
        let mut els = a.elements();
        // Split each segment in two and shuffle the pieces deterministically from the seed.
        let mut pieces = Vec::new();
        for e in els.drain(..) {
            match e.geometry {
                Geometry::Segment { a: p, b: q } => {
                    let m = p.lerp(q, 0.37);
                    pieces.push(Element::segment(q, m));
                    pieces.push(Element::segment(p, m));
                }
                _ => pieces.push(e),
            }
        }
        let mut state = seed | 1;
        for i in (1..pieces.len()).rev() {
            state ^= state << 13; state ^= state >> 7; state ^= state << 17;
            pieces.swap(i, (state % (i as u64 + 1)) as usize);
        }
        let rebuilt = Shape::from_elements(pieces);
        prop_assert_eq!(rebuilt.element_count(), a.element_count());
        prop_assert_eq!(same_listing(&rebuilt, &a), Ok(()));
    }

    #[test]
    fn scale_and_jitter_leave_the_maximal_form(a in arb_shape(), k in prop::sample::select(vec![1e-3, 1e3]), seed in any::<u64>()) {
        let scaled = Shape::from_elements(
            a.elements().into_iter().map(|e| mgr::shape::transform_element(&e, &Similarity::scale(k, DVec2::ZERO))),
        );
        prop_assert_eq!(scaled.element_count(), a.element_count());
        prop_assert_eq!(same_listing(&scaled, &a.transform(&Similarity::scale(k, DVec2::ZERO))), Ok(()));
        // Jitter every coordinate by up to 1e-9 of the drawing's size.
        let size = if a.is_empty() { 0.0 } else { (a.bounds().hi - a.bounds().lo).length() };
        let mut state = seed | 1;
        let mut jit = || {
            state ^= state << 13; state ^= state >> 7; state ^= state << 17;
            ((state % 2001) as f64 / 1000.0 - 1.0) * 1e-9 * size
        };
        let jittered: Vec<Element> = a.elements().into_iter().map(|mut e| {
            e.geometry = match e.geometry {
                Geometry::Point(p) => Geometry::Point(p + v(jit(), jit())),
                Geometry::Segment { a: p, b: q } => Geometry::Segment { a: p + v(jit(), jit()), b: q + v(jit(), jit()) },
                Geometry::Arc { center, radius, start, end } => Geometry::Arc { center: center + v(jit(), jit()), radius: radius + jit(), start, end },
                Geometry::Circle { center, radius } => Geometry::Circle { center: center + v(jit(), jit()), radius: radius + jit() },
            };
            e
        }).collect();
        let j = Shape::from_elements(jittered);
        prop_assert_eq!(j.element_count(), a.element_count());
        prop_assert_eq!(same_listing(&j, &a), Ok(()));
    }
}
