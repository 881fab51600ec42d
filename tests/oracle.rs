//! An independent oracle for emergent matching: slow and obviously correct, sharing nothing
//! with `mgr::rules`. Its frames are every ordered pair of the design's points (carrier
//! crossings, centres, labelled points, computed here) as images of two fixed points of the
//! left side; its containment is its own interval arithmetic on the design's maximal
//! elements; its subshapes are images compared element by element. Property tests compare it
//! with the matcher on random designs on a small lattice: counts, transformation lists and
//! `apply_all` results.

use std::f64::consts::{PI, TAU};

use glam::{DMat2, DVec2};
use mgr::geom::Similarity;
use mgr::rules::{find_matches, Group, GroupKind};
use mgr::shape::{Element, Geometry, Label, Shape};
use proptest::prelude::*;

fn v(x: f64, y: f64) -> DVec2 {
    DVec2::new(x, y)
}

/// The oracle's tolerance: far below the lattice's unit, far above rounding.
fn tol_of(c: &[Element]) -> f64 {
    let (mut lo, mut hi) = (v(f64::MAX, f64::MAX), v(f64::MIN, f64::MIN));
    for e in c {
        let (a, b) = e.bounds();
        lo = lo.min(a);
        hi = hi.max(b);
    }
    1e-7 * (hi - lo).length().max(1.0)
}

/// A line `p + s·d` through a segment, `d` a unit vector.
fn line_of(a: DVec2, b: DVec2) -> (DVec2, DVec2) {
    (a, (b - a).normalize())
}

fn circle_of(e: &Element) -> Option<(DVec2, f64)> {
    match e.geometry {
        Geometry::Circle { center, radius } | Geometry::Arc { center, radius, .. } => {
            Some((center, radius))
        }
        _ => None,
    }
}

/// The points every embedding maps onto the design's points of the same kind: crossings of
/// carrier lines, line–circle and circle–circle crossings, centres, labelled points.
fn key_points(es: &[Element], tol: f64) -> Vec<DVec2> {
    let lines: Vec<(DVec2, DVec2)> = es
        .iter()
        .filter_map(|e| match e.geometry {
            Geometry::Segment { a, b } => Some(line_of(a, b)),
            _ => None,
        })
        .collect();
    let circles: Vec<(DVec2, f64)> = es.iter().filter_map(circle_of).collect();
    let mut out: Vec<DVec2> = Vec::new();
    for (i, &(p, d)) in lines.iter().enumerate() {
        for &(q, e) in &lines[i + 1..] {
            let den = d.perp_dot(e);
            if den.abs() > 1e-9 {
                out.push(p + d * ((q - p).perp_dot(e) / den));
            }
        }
        for &(c, r) in &circles {
            // |p + s d − c|² = r²
            let f = p - c;
            let (b, cc) = (f.dot(d), f.length_squared() - r * r);
            let disc = b * b - cc;
            if disc >= -tol {
                let h = disc.max(0.0).sqrt();
                out.push(p + d * (-b - h));
                out.push(p + d * (-b + h));
            }
        }
    }
    for (i, &(c, r)) in circles.iter().enumerate() {
        out.push(c);
        for &(c2, r2) in &circles[i + 1..] {
            let dd = (c2 - c).length();
            if dd < 1e-9 || dd > r + r2 + tol || dd < (r - r2).abs() - tol {
                continue;
            }
            let a = (r * r - r2 * r2 + dd * dd) / (2.0 * dd);
            let h = (r * r - a * a).max(0.0).sqrt();
            let u = (c2 - c) / dd;
            let m = c + u * a;
            out.push(m + u.perp() * h);
            out.push(m - u.perp() * h);
        }
    }
    for e in es {
        if let (Geometry::Point(p), Some(_)) = (&e.geometry, &e.label) {
            out.push(*p);
        }
    }
    let mut uniq: Vec<DVec2> = Vec::new();
    for p in out {
        if !uniq.iter().any(|q| (*q - p).length() <= 10.0 * tol) {
            uniq.push(p);
        }
    }
    uniq
}

/// Whether the union of `[lo, hi]` intervals covers `[a, b]` (within `tol`).
fn covered(mut runs: Vec<(f64, f64)>, a: f64, b: f64, tol: f64) -> bool {
    runs.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut reached = a;
    for (lo, hi) in runs {
        if lo > reached + tol {
            break;
        }
        reached = reached.max(hi);
    }
    reached >= b - tol
}

fn same_label(a: &Option<Label>, b: &Option<Label>) -> bool {
    a.as_deref() == b.as_deref()
}

/// Whether the element `x` lies in the design `c` (its maximal elements), by the oracle's own
/// interval arithmetic.
fn contains(c: &[Element], x: &Element, tol: f64) -> bool {
    match x.geometry {
        Geometry::Point(p) => c.iter().any(|e| {
            matches!(e.geometry, Geometry::Point(q) if (q - p).length() <= tol)
                && same_label(&e.label, &x.label)
                && e.weight >= x.weight - 1e-12
        }),
        Geometry::Segment { a, b } => {
            let d = (b - a).normalize();
            let runs: Vec<(f64, f64)> = c
                .iter()
                .filter(|e| same_label(&e.label, &x.label) && e.weight >= x.weight - 1e-12)
                .filter_map(|e| match e.geometry {
                    Geometry::Segment { a: p, b: q }
                        if d.perp_dot(p - a).abs() <= tol && d.perp_dot(q - a).abs() <= tol =>
                    {
                        let (s, t) = ((p - a).dot(d), (q - a).dot(d));
                        Some((s.min(t), s.max(t)))
                    }
                    _ => None,
                })
                .collect();
            covered(runs, 0.0, (b - a).length(), tol)
        }
        Geometry::Circle { center, radius } => arc_contained(c, x, center, radius, 0.0, TAU, tol),
        Geometry::Arc {
            center,
            radius,
            start,
            end,
        } => arc_contained(c, x, center, radius, start, end, tol),
    }
}

fn arc_contained(
    c: &[Element],
    x: &Element,
    center: DVec2,
    r: f64,
    s: f64,
    e: f64,
    tol: f64,
) -> bool {
    let mut runs = Vec::new();
    for el in c {
        if !same_label(&el.label, &x.label) || el.weight < x.weight - 1e-12 {
            continue;
        }
        let (lo, hi) = match el.geometry {
            Geometry::Circle {
                center: c2,
                radius: r2,
            } if (c2 - center).length() <= tol && (r2 - r).abs() <= tol => (0.0, TAU),
            Geometry::Arc {
                center: c2,
                radius: r2,
                start,
                end,
            } if (c2 - center).length() <= tol && (r2 - r).abs() <= tol => (start, end),
            _ => continue,
        };
        // Each arc over two turns, so that any arc of `x` within [s, s + 2π) can be covered.
        for k in -2..=2 {
            let off = k as f64 * TAU;
            runs.push((lo + off, hi + off));
        }
    }
    covered(runs, s, e, tol / r)
}

/// The image of an element under a similarity, by the oracle's own formulas.
fn image(e: &Element, t: &Similarity) -> Element {
    let geometry = match e.geometry {
        Geometry::Point(p) => Geometry::Point(t.apply(p)),
        Geometry::Segment { a, b } => Geometry::Segment {
            a: t.apply(a),
            b: t.apply(b),
        },
        Geometry::Circle { center, radius } => Geometry::Circle {
            center: t.apply(center),
            radius: radius * t.det().abs().sqrt(),
        },
        Geometry::Arc {
            center,
            radius,
            start,
            end,
        } => {
            let at = |a: f64| t.apply(center + radius * v(a.cos(), a.sin())) - t.apply(center);
            let (p, q) = if t.det() < 0.0 {
                (at(end), at(start))
            } else {
                (at(start), at(end))
            };
            let s = p.y.atan2(p.x).rem_euclid(TAU);
            let mut f = q.y.atan2(q.x).rem_euclid(TAU);
            if f <= s {
                f += TAU;
            }
            Geometry::Arc {
                center: t.apply(center),
                radius: radius * t.det().abs().sqrt(),
                start: s,
                end: f,
            }
        }
    };
    Element {
        geometry,
        label: e.label.clone(),
        weight: e.weight,
    }
}

/// The similarity taking `a0, b0` to `a1, b1`, reflecting when asked.
fn similarity(a0: DVec2, b0: DVec2, a1: DVec2, b1: DVec2, reflect: bool) -> Similarity {
    let (u, w) = (b0 - a0, b1 - a1);
    let u = if reflect { v(u.x, -u.y) } else { u };
    // w = k·u with k complex: k = w / u.
    let k = v(u.x * w.x + u.y * w.y, u.x * w.y - u.y * w.x) / u.length_squared();
    let rot = DMat2::from_cols(v(k.x, k.y), v(-k.y, k.x));
    let m = if reflect {
        rot * DMat2::from_cols(v(1.0, 0.0), v(0.0, -1.0))
    } else {
        rot
    };
    Similarity { m, t: a1 - m * a0 }
}

fn affine(a: [DVec2; 3], c: [DVec2; 3]) -> Option<Similarity> {
    let s = DMat2::from_cols(a[1] - a[0], a[2] - a[0]);
    if s.determinant().abs() < 1e-9 {
        return None;
    }
    let m = DMat2::from_cols(c[1] - c[0], c[2] - c[0]) * s.inverse();
    Some(Similarity {
        m,
        t: c[0] - m * a[0],
    })
}

struct Oracle {
    transforms: Vec<Similarity>,
    /// Distinct images, each as its elements.
    subshapes: Vec<Vec<Element>>,
}

/// Every transformation of the group with `t(A) ≤ C`, by brute force.
fn oracle(a: &Shape, c: &Shape, group: &Group) -> Option<Oracle> {
    let (ea, ec) = (a.elements(), c.elements());
    let tol = tol_of(&ec);
    let pa = key_points(&ea, 1e-9);
    let pc = key_points(&ec, tol);
    let affine_group = group.kind == GroupKind::Affine;
    // The frame: two points far apart (and a third far off their line for affine maps).
    let a0 = *pa.first()?;
    let a1 = *pa
        .iter()
        .max_by(|p, q| (**p - a0).length().total_cmp(&(**q - a0).length()))?;
    if (a1 - a0).length() < 1e-6 {
        return None;
    }
    let d = (a1 - a0).normalize();
    let a2 = *pa.iter().max_by(|p, q| {
        d.perp_dot(**p - a0)
            .abs()
            .total_cmp(&d.perp_dot(**q - a0).abs())
    })?;
    if affine_group && d.perp_dot(a2 - a0).abs() < 1e-6 {
        return None;
    }
    let dmin = pa
        .iter()
        .enumerate()
        .flat_map(|(i, p)| pa[i + 1..].iter().map(move |q| (*p - *q).length()))
        .fold(f64::INFINITY, f64::min);
    let mut candidates = Vec::new();
    for &c0 in &pc {
        for &c1 in &pc {
            if (c1 - c0).length() <= tol {
                continue;
            }
            if affine_group {
                for &c2 in &pc {
                    if let Some(t) = affine([a0, a1, a2], [c0, c1, c2]) {
                        candidates.push(t);
                    }
                }
            } else {
                for reflect in [false, true] {
                    candidates.push(similarity(a0, a1, c0, c1, reflect));
                }
            }
        }
    }
    let close = |s: &Similarity, t: &Similarity| {
        pa.iter()
            .all(|p| (s.apply(*p) - t.apply(*p)).length() <= 10.0 * tol)
            && (s.det() < 0.0) == (t.det() < 0.0)
    };
    let mut transforms: Vec<Similarity> = Vec::new();
    for t in candidates {
        let k = t.det().abs().sqrt();
        let allowed = match group.kind {
            GroupKind::Isometry => (k - 1.0).abs() < 1e-6,
            _ => true,
        } && (group.reflections || t.det() > 0.0);
        let big = pa.iter().enumerate().all(|(i, p)| {
            pa[i + 1..]
                .iter()
                .all(|q| (t.apply(*p) - t.apply(*q)).length() > 1e-4)
        }) && k * dmin > 1e-4
            && t.det().abs() > 1e-4;
        if !allowed || !big || transforms.iter().any(|s| close(s, &t)) {
            continue;
        }
        if ea.iter().all(|e| contains(&ec, &image(e, &t), tol)) {
            transforms.push(t);
        }
    }
    let mut subshapes: Vec<Vec<Element>> = Vec::new();
    for t in &transforms {
        let img: Vec<Element> = ea.iter().map(|e| image(e, t)).collect();
        let same = |other: &Vec<Element>| {
            img.iter().all(|e| contains(other, e, tol))
                && other.iter().all(|e| contains(&img, e, tol))
        };
        if !subshapes.iter().any(same) {
            subshapes.push(img);
        }
    }
    Some(Oracle {
        transforms,
        subshapes,
    })
}

/// A lattice element from small integers: kind, two lattice points, label, weight.
fn lattice_element(kind: u8, p: (i8, i8), q: (i8, i8), label: u8, heavy: bool) -> Element {
    let (a, b) = (v(p.0 as f64, p.1 as f64), v(q.0 as f64, q.1 as f64));
    let geometry = match kind {
        0..=5 => {
            if a == b {
                Geometry::Segment {
                    a,
                    b: a + v(1.0, 0.0),
                }
            } else {
                Geometry::Segment { a, b }
            }
        }
        6 => Geometry::Circle {
            center: a,
            radius: 1.0,
        },
        7 => {
            let s = (q.0.rem_euclid(4)) as f64 * PI / 2.0;
            Geometry::Arc {
                center: a,
                radius: 1.0,
                start: s,
                end: s + PI,
            }
        }
        _ => Geometry::Point(a),
    };
    let label: Option<Label> = match (kind, label) {
        (8.., l) => Some(["x", "y"][l as usize % 2].into()),
        (_, 1) => Some("x".into()),
        _ => None,
    };
    Element {
        geometry,
        label,
        weight: if heavy { 2.0 } else { 1.0 },
    }
}

fn element() -> impl Strategy<Value = Element> {
    (
        0u8..10,
        (0i8..3, 0i8..3),
        (0i8..3, 0i8..3),
        0u8..6,
        proptest::bool::weighted(0.1),
    )
        .prop_map(|(k, p, q, l, h)| lattice_element(k, p, q, l, h))
}

fn group_of(kind: u8, reflections: bool) -> Group {
    Group {
        kind: if kind == 0 {
            GroupKind::Isometry
        } else {
            GroupKind::Similarity
        },
        reflections,
        scale: None,
    }
}

/// Compare the matcher with the oracle on `a` in `c`: counts and the transformations (each
/// of the matcher's within the tolerance of one of the oracle's, one to one).
fn compare(a: &Shape, c: &Shape, group: &Group) -> Result<(), TestCaseError> {
    let Ok(m) = find_matches(a, c, group) else {
        return Ok(());
    };
    let Some(o) = oracle(a, c, group) else {
        return Ok(());
    };
    prop_assert_eq!(m.transforms.len(), o.transforms.len(), "transformations");
    prop_assert_eq!(m.subshapes, o.subshapes.len(), "subshapes");
    let tol = 1e-5 * (c.bounds().hi - c.bounds().lo).length().max(1.0);
    let probes: Vec<DVec2> = key_points(&a.elements(), 1e-9);
    for t in &m.transforms {
        let hit = o.transforms.iter().any(|s| {
            (s.det() < 0.0) == (t.det() < 0.0)
                && probes
                    .iter()
                    .all(|p| (s.apply(*p) - t.apply(*p)).length() <= tol)
        });
        prop_assert!(
            hit,
            "a transformation the oracle does not have: {:?}",
            t.to_rows()
        );
    }
    // Transformations of one subshape give one image.
    for (i, t) in m.transforms.iter().enumerate() {
        let first = m
            .subshape_of
            .iter()
            .position(|&s| s == m.subshape_of[i])
            .unwrap_or(0);
        let (x, y) = (a.transform(t), a.transform(&m.transforms[first]));
        prop_assert!(x.same_as(&y), "one subshape, two images");
    }
    // `apply_all` under every transformation: the same result from both lists.
    let rhs = a.transform(&Similarity::scale(0.5, a.bounds().lo));
    let ours = mgr::rules::apply_parallel(c, a, &rhs, &m.transforms);
    let mut removed = Vec::new();
    let mut added = Vec::new();
    for t in &o.transforms {
        removed.extend(a.elements().iter().map(|e| image(e, t)));
        added.extend(rhs.elements().iter().map(|e| image(e, t)));
    }
    let theirs = c
        .difference(&Shape::from_elements(removed))
        .sum(&Shape::from_elements(added));
    prop_assert!(ours.same_as(&theirs), "apply_all differs");
    Ok(())
}

fn random_similarity() -> impl Strategy<Value = Similarity> {
    (
        0.0..TAU,
        0.3f64..3.0,
        -5.0f64..5.0,
        -5.0f64..5.0,
        any::<bool>(),
    )
        .prop_map(|(a, k, x, y, r)| {
            let t = Similarity::rotate(a, DVec2::ZERO)
                .then(&Similarity::scale(k, DVec2::ZERO))
                .then(&Similarity::translate(v(x, y)));
            if r {
                t.then(&Similarity::reflect(DVec2::ZERO, v(1.0, 0.3)))
            } else {
                t
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 500, ..ProptestConfig::default() })]

    #[test]
    fn left_sides_cut_from_the_design(
        design in proptest::collection::vec(element(), 2..9),
        pick in proptest::collection::vec(any::<bool>(), 9),
        t in random_similarity(),
        kind in 0u8..2,
        reflections in any::<bool>(),
    ) {
        let c = Shape::from_elements(design.clone());
        let lhs: Vec<Element> = design.iter().zip(&pick).filter(|(_, &p)| p).map(|(e, _)| e.clone()).collect();
        let a = Shape::from_elements(lhs);
        prop_assume!(!a.is_empty());
        compare(&a, &c.transform(&t), &group_of(kind, reflections))?;
    }

    #[test]
    fn random_left_sides(
        design in proptest::collection::vec(element(), 3..10),
        lhs in proptest::collection::vec(element(), 2..4),
        t in random_similarity(),
        kind in 0u8..2,
    ) {
        let c = Shape::from_elements(design);
        let a = Shape::from_elements(lhs);
        compare(&a, &c.transform(&t), &group_of(kind, true))?;
    }

    #[test]
    fn affine_on_line_lattices(
        design in proptest::collection::vec((0u8..6, (0i8..3, 0i8..3), (0i8..3, 0i8..3)), 3..10),
        pick in proptest::collection::vec(any::<bool>(), 10),
    ) {
        let es: Vec<Element> = design.iter().map(|&(k, p, q)| lattice_element(k, p, q, 0, false)).collect();
        let c = Shape::from_elements(es.clone());
        let a = Shape::from_elements(es.iter().zip(&pick).filter(|(_, &p)| p).map(|(e, _)| e.clone()));
        prop_assume!(!a.is_empty());
        let group = Group { kind: GroupKind::Affine, reflections: true, scale: None };
        compare(&a, &c, &group)?;
    }
}

/// Equal up to `group`, by the oracle: a transformation of `a` into `b` whose image is all of
/// `b` (same number of maximal elements, each of `b`'s covered by the image).
fn similar(a: &Shape, b: &Shape, group: &Group) -> bool {
    let (ea, eb) = (a.elements(), b.elements());
    if ea.len() != eb.len() {
        return false;
    }
    let Some(o) = oracle(a, b, group) else {
        return false;
    };
    let tol = tol_of(&eb);
    o.transforms.iter().any(|t| {
        let img: Vec<Element> = ea.iter().map(|e| image(e, t)).collect();
        eb.iter().all(|e| contains(&img, e, tol))
    })
}

/// A language by the oracle alone: breadth first, the rule applied under every transformation
/// the oracle finds (with the shape algebra), designs told apart pairwise by `similar`. The new
/// designs of each depth.
fn oracle_language(
    initial: &Shape,
    lhs: &Shape,
    rhs: &Shape,
    group: &Group,
    depth: usize,
) -> Vec<Vec<Shape>> {
    let mut levels = vec![vec![initial.clone()]];
    let mut all = vec![initial.clone()];
    for _ in 0..depth {
        let mut new = Vec::new();
        for c in levels.last().unwrap() {
            let o = oracle(lhs, c, group).expect("the oracle finds frames");
            for t in &o.transforms {
                let removed: Vec<Element> = lhs.elements().iter().map(|e| image(e, t)).collect();
                let added: Vec<Element> = rhs.elements().iter().map(|e| image(e, t)).collect();
                let next = c
                    .difference(&Shape::from_elements(removed))
                    .sum(&Shape::from_elements(added));
                if similar(&next, c, group) || all.iter().any(|d| similar(&next, d, group)) {
                    continue;
                }
                all.push(next.clone());
                new.push(next);
            }
        }
        levels.push(new);
    }
    levels
}

fn square_at(x: f64, y: f64, side: f64) -> Vec<Element> {
    let p = [
        v(x, y),
        v(x + side, y),
        v(x + side, y + side),
        v(x, y + side),
    ];
    (0..4)
        .map(|i| Element {
            geometry: Geometry::Segment {
                a: p[i],
                b: p[(i + 1) % 4],
            },
            label: None,
            weight: 1.0,
        })
        .collect()
}

/// The corner-square grammar (a square gets a square of its size at a corner): from one
/// square, 1, 1, 2 and 5 designs first reached at depths 0–3, up to similarity. By hand: the
/// pair touching at a corner; then the straight chain of three and the bent one (one square
/// with two at adjacent corners); then from the straight chain the chain of four, the chain
/// bent at its end, and the middle square with three corners taken — which the bent chain
/// also gives — and from the bent chain the zigzag of four and the ring of four around an
/// emergent fifth square. The oracle's count agrees, and so does `mgr explore --derive`'s
/// enumeration, whose canonical keys are equal exactly when the oracle's matching finds two
/// designs similar.
#[test]
fn corner_square_language_by_hand_by_the_oracle_and_by_the_enumeration() {
    let square = Shape::from_elements(square_at(0.0, 0.0, 10.0));
    let mut rhs = square_at(0.0, 0.0, 10.0);
    rhs.extend(square_at(10.0, 10.0, 10.0));
    let rhs = Shape::from_elements(rhs);
    let group = group_of(1, true);
    let levels = oracle_language(&square, &square, &rhs, &group, 3);
    let counts: Vec<usize> = levels.iter().map(Vec::len).collect();
    assert_eq!(counts, [1, 1, 2, 5], "the oracle's count");

    let rule = mgr::eval::rule_value::Rule {
        name: "corner".into(),
        lhs: std::sync::Arc::new(square.clone()),
        rhs: std::sync::Arc::new(rhs.clone()),
        group,
        span: mgr::diag::Span::default(),
        file: mgr::diag::SourceFile::new("test.mgr", ""),
        parallel: false,
        planes: None,
    };
    let lang = mgr::explore::derive::enumerate(
        &mgr::eval::design::Design::Lines(std::sync::Arc::new(square.clone())),
        &[rule],
        3,
        1000,
    )
    .expect("enumerates");
    assert_eq!(lang.counts, [1, 1, 2, 5], "the enumeration's count");

    // Keys against pairwise matching: every design of the two lists, and an image of each
    // under a similarity with a reflection.
    let t = Similarity::rotate(0.7, v(3.0, -2.0))
        .then(&Similarity::scale(1.7, DVec2::ZERO))
        .then(&Similarity::reflect(v(1.0, 1.0), v(0.3, 1.0)));
    let mut shapes: Vec<Shape> = levels.iter().flatten().cloned().collect();
    shapes.extend(lang.designs.iter().map(|d| d.shape.outline()));
    shapes.extend(levels.iter().flatten().map(|s| s.transform(&t)));
    let key = |s: &Shape| mgr::explore::canon::key(s, &group).expect("a key");
    for (i, a) in shapes.iter().enumerate() {
        for b in &shapes[i + 1..] {
            assert_eq!(
                key(a) == key(b),
                similar(a, b, &group),
                "{}\n{}",
                a.listing(),
                b.listing()
            );
        }
    }
    // Under isometry, a scaled copy is another design.
    let iso = group_of(0, true);
    let big = square.transform(&Similarity::scale(2.0, DVec2::ZERO));
    assert_ne!(
        mgr::explore::canon::key(&square, &iso),
        mgr::explore::canon::key(&big, &iso)
    );
    assert!(!similar(&square, &big, &iso));
}
