//! Matching plane shapes (U22): known counts worked out by hand, each also counted by a
//! brute-force oracle that shares nothing with `mgr::rules`: its frames are every ordered pair
//! of the design's points (labelled points and polygon corners, whatever their kind) as images
//! of two points of the left side; its containment is its own point sampling against the
//! rectangles the design was made of; its subshapes are images compared as point sets.

use glam::DVec2;
use mgr::geom::Similarity;
use mgr::rules::{find_plane_matches, Group, GroupKind, Indeterminate};
use mgr::shape::element::rectangle;
use mgr::shape::region::Region;
use mgr::shape::{Element, Geometry, Shape};

fn v(x: f64, y: f64) -> DVec2 {
    DVec2::new(x, y)
}

const ISO: Group = Group {
    kind: GroupKind::Isometry,
    reflections: true,
    scale: None,
};
const SIM: Group = Group {
    kind: GroupKind::Similarity,
    reflections: true,
    scale: None,
};

/// A plane design as the oracle knows it: rectangles (lo, hi, label) and labelled points.
#[derive(Clone)]
struct Design {
    rects: Vec<(DVec2, DVec2, Option<&'static str>)>,
    marks: Vec<(DVec2, &'static str)>,
}

impl Design {
    fn region(&self) -> Region {
        let r = self.rects.iter().fold(Region::empty(), |acc, (lo, hi, l)| {
            let one = Region::fill(&Shape::from_elements(rectangle(*lo, *hi)));
            acc.sum(&one.with_label(l.map(Into::into)))
        });
        let marks = Shape::from_elements(
            self.marks
                .iter()
                .map(|(p, l)| Element::labelled(Geometry::Point(*p), l)),
        );
        r.with_marks(&marks).expect("labelled points only")
    }

    fn corners(&self) -> Vec<DVec2> {
        self.rects
            .iter()
            .flat_map(|(lo, hi, _)| [*lo, v(hi.x, lo.y), *hi, v(lo.x, hi.y)])
            .collect()
    }

    fn inside(&self, p: DVec2, label: Option<&str>) -> bool {
        self.rects
            .iter()
            .any(|(lo, hi, l)| *l == label && p.x > lo.x && p.x < hi.x && p.y > lo.y && p.y < hi.y)
    }

    fn scaled(&self, k: f64) -> Design {
        Design {
            rects: self
                .rects
                .iter()
                .map(|(a, b, l)| (*a * k, *b * k, *l))
                .collect(),
            marks: self.marks.iter().map(|(p, l)| (*p * k, *l)).collect(),
        }
    }
}

fn similarity(a0: DVec2, a1: DVec2, c0: DVec2, c1: DVec2, reflect: bool) -> Similarity {
    let flip = |p: DVec2| if reflect { v(p.x, -p.y) } else { p };
    let (da, dc) = (flip(a1 - a0), c1 - c0);
    let k = dc.length() / da.length();
    let ang = dc.y.atan2(dc.x) - da.y.atan2(da.x);
    let (c, s) = (k * ang.cos(), k * ang.sin());
    // p ↦ c0 + R·flip(p − a0), written as the matrix and offset `Similarity` holds.
    let m = |p: DVec2| {
        let q = flip(p - a0);
        c0 + v(c * q.x - s * q.y, s * q.x + c * q.y)
    };
    let o = m(DVec2::ZERO);
    let ex = m(v(1.0, 0.0)) - o;
    let ey = m(v(0.0, 1.0)) - o;
    Similarity {
        m: glam::DMat2::from_cols(ex, ey),
        t: o,
    }
}

struct Oracle {
    transforms: usize,
    subshapes: usize,
}

/// Every similarity of the group with `t(A) ≤ C`, by brute force. `A` is one rectangle.
fn oracle(a: &Design, c: &Design, group: &Group) -> Oracle {
    let n = 12;
    let (lo, hi, label) = a.rects[0];
    let samples: Vec<DVec2> = (0..n)
        .flat_map(|i| (0..n).map(move |j| (i, j)))
        .map(|(i, j)| {
            let f = |k: usize| (k as f64 + 0.5) / n as f64;
            v(lo.x + f(i) * (hi.x - lo.x), lo.y + f(j) * (hi.y - lo.y))
        })
        .collect();
    // The left side's points: its marks, then its corners; the frame is the first and the
    // farthest from it.
    let pa: Vec<DVec2> = a.marks.iter().map(|m| m.0).chain(a.corners()).collect();
    let a0 = pa[0];
    let a1 = *pa
        .iter()
        .max_by(|p, q| (**p - a0).length().total_cmp(&(**q - a0).length()))
        .unwrap();
    let pc: Vec<DVec2> = c.marks.iter().map(|m| m.0).chain(c.corners()).collect();
    let size = pc.iter().fold(0.0f64, |m, p| m.max(p.length())).max(1.0);
    let near = |p: DVec2, q: DVec2| (p - q).length() <= 1e-7 * size;
    let mut found: Vec<Similarity> = Vec::new();
    let mut images: Vec<Vec<DVec2>> = Vec::new();
    for &c0 in &pc {
        for &c1 in &pc {
            if near(c0, c1) {
                continue;
            }
            for reflect in [false, true] {
                if reflect && !group.reflections {
                    continue;
                }
                let t = similarity(a0, a1, c0, c1, reflect);
                let k = (c1 - c0).length() / (a1 - a0).length();
                if group.kind == GroupKind::Isometry && (k - 1.0).abs() > 1e-9 {
                    continue;
                }
                let same_t = |s: &Similarity| {
                    pa.iter().all(|p| near(s.apply(*p), t.apply(*p)))
                        && (s.det() < 0.0) == (t.det() < 0.0)
                };
                if found.iter().any(same_t) {
                    continue;
                }
                let marks_ok = a
                    .marks
                    .iter()
                    .all(|(p, l)| c.marks.iter().any(|(q, m)| m == l && near(t.apply(*p), *q)));
                let inside = samples.iter().all(|p| c.inside(t.apply(*p), label));
                if marks_ok && inside {
                    found.push(t);
                    let img: Vec<DVec2> = pa.iter().map(|p| t.apply(*p)).collect();
                    let same = |o: &Vec<DVec2>| {
                        img.iter().all(|p| o.iter().any(|q| near(*p, *q)))
                            && o.iter().all(|p| img.iter().any(|q| near(*p, *q)))
                    };
                    if !images.iter().any(same) {
                        images.push(img);
                    }
                }
            }
        }
    }
    Oracle {
        transforms: found.len(),
        subshapes: images.len(),
    }
}

/// The matcher's counts, the oracle's, and the count by hand agree.
fn check(a: &Design, c: &Design, group: &Group, by_hand: (usize, usize)) {
    let m = find_plane_matches(&a.region(), &c.region(), group).expect("determinate");
    let o = oracle(a, c, group);
    assert_eq!(
        (o.subshapes, o.transforms),
        by_hand,
        "the oracle against the hand count"
    );
    assert_eq!((m.subshapes, m.transforms.len()), by_hand, "the matcher");
    // Every transformation embeds A in C.
    for t in &m.transforms {
        assert!(a.region().transform(t).is_part_of(&c.region()));
    }
}

fn unit_with_centre() -> Design {
    Design {
        rects: vec![(v(0.0, 0.0), v(1.0, 1.0), None)],
        marks: vec![(v(0.5, 0.5), "o")],
    }
}

/// An n × n field of unit squares two apart, each with a labelled point at its centre.
fn field(n: usize) -> Design {
    let mut d = Design {
        rects: Vec::new(),
        marks: Vec::new(),
    };
    for i in 0..n {
        for j in 0..n {
            let lo = v(2.0 * i as f64, 2.0 * j as f64);
            d.rects.push((lo, lo + v(1.0, 1.0), None));
            d.marks.push((lo + v(0.5, 0.5), "o"));
        }
    }
    d
}

#[test]
fn a_square_with_its_centre_in_a_field_of_such_squares() {
    // One subshape per square of the field; the square's eight symmetries each give it.
    for n in 1..=3 {
        check(&unit_with_centre(), &field(n), &ISO, (n * n, 8 * n * n));
    }
    let no_reflections = Group {
        reflections: false,
        ..ISO
    };
    check(&unit_with_centre(), &field(2), &no_reflections, (4, 16));
}

#[test]
fn a_smaller_square_does_not_fit_a_field_corner_on_corner() {
    // Half-size squares with a centre mark: under similarity each fits its field square
    // exactly at scale 2; under isometry there is nothing of its size.
    let small = Design {
        rects: vec![(v(0.0, 0.0), v(0.5, 0.5), None)],
        marks: vec![(v(0.25, 0.25), "o")],
    };
    check(&small, &field(2), &SIM, (4, 32));
    check(&small, &field(2), &ISO, (0, 0));
}

fn labelled_corners(lo: DVec2, hi: DVec2) -> Design {
    Design {
        rects: vec![(lo, hi, None)],
        marks: vec![
            (lo, "c"),
            (v(hi.x, lo.y), "c"),
            (hi, "c"),
            (v(lo.x, hi.y), "c"),
        ],
    }
}

/// A 3 × 3 square with a labelled point at each of its 16 lattice points.
fn board() -> Design {
    let mut marks = Vec::new();
    for i in 0..4 {
        for j in 0..4 {
            marks.push((v(i as f64, j as f64), "c"));
        }
    }
    Design {
        rects: vec![(v(0.0, 0.0), v(3.0, 3.0), None)],
        marks,
    }
}

#[test]
fn a_square_with_labelled_corners_inside_a_bigger_one() {
    let unit = labelled_corners(v(0.0, 0.0), v(1.0, 1.0));
    // Isometry: the nine unit cells.
    check(&unit, &board(), &ISO, (9, 72));
    // Similarity: every square on the 4 × 4 lattice, n²(n²−1)/12 = 20 for n = 4 (axis-aligned
    // 9 + 4 + 1, tilted by (1, 1): 4, by (1, 2) and (2, 1): 1 each), all inside the board.
    check(&unit, &board(), &SIM, (20, 160));
    // The same at 1e-3 and 1e3.
    for k in [1e-3, 1e3] {
        check(&unit.scaled(k), &board().scaled(k), &SIM, (20, 160));
    }
}

#[test]
fn labelled_points_without_the_plane_under_them_are_no_match() {
    // An L of three unit squares with a labelled point at every lattice point of [0, 2]²: the
    // fourth cell's corners are labelled but it is not part of the region; the tilted and the
    // large square cross it too.
    let mut marks = Vec::new();
    for i in 0..3 {
        for j in 0..3 {
            marks.push((v(i as f64, j as f64), "c"));
        }
    }
    let l_shape = Design {
        rects: vec![
            (v(0.0, 0.0), v(1.0, 1.0), None),
            (v(1.0, 0.0), v(2.0, 1.0), None),
            (v(0.0, 1.0), v(1.0, 2.0), None),
        ],
        marks,
    };
    let unit = labelled_corners(v(0.0, 0.0), v(1.0, 1.0));
    check(&unit, &l_shape, &SIM, (3, 24));
}

#[test]
fn region_labels_must_agree() {
    // A field of four squares, two labelled "a" and two "b"; an "a" square matches only those.
    let mut d = field(2);
    for (k, r) in d.rects.iter_mut().enumerate() {
        r.2 = Some(if k % 2 == 0 { "a" } else { "b" });
    }
    let mut a = unit_with_centre();
    a.rects[0].2 = Some("a");
    check(&a, &d, &ISO, (2, 16));
}

#[test]
fn a_bare_square_registers_by_its_corners_and_a_bare_disc_is_indeterminate() {
    let bare = Design {
        rects: vec![(v(0.0, 0.0), v(1.0, 1.0), None)],
        marks: Vec::new(),
    };
    let mut fld = field(2);
    fld.marks.clear();
    check(&bare, &fld, &ISO, (4, 32));
    let disc = Region::fill(&Shape::from_elements([Element::circle(v(0.0, 0.0), 1.0)]));
    assert_eq!(
        find_plane_matches(&disc, &disc, &ISO).err(),
        Some(Indeterminate::Plane)
    );
    // A labelled point on its rim fixes it: centre and mark.
    let marked = disc
        .with_marks(&Shape::from_elements([Element::labelled(
            Geometry::Point(v(1.0, 0.0)),
            "m",
        )]))
        .unwrap();
    let m = find_plane_matches(&marked, &marked, &ISO).unwrap();
    // The identity and the reflection in the x axis: one subshape.
    assert_eq!((m.subshapes, m.transforms.len()), (1, 2));
    let affine = Group {
        kind: GroupKind::Affine,
        ..ISO
    };
    assert_eq!(
        find_plane_matches(&marked, &marked, &affine).err(),
        Some(Indeterminate::PlaneGroup)
    );
}
