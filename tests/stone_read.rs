//! Reading the carved stone back: height field, levels, sections, profiles, islands.
//!
//! The stones are carved directly, column by column, the way the tools would: a flat tool of
//! width w moving along a segment lowers every column whose centre is within w/2 of it.

use std::f64::consts::{FRAC_PI_2, PI};

use glam::DVec2;
use mgr::shape::{Element, Geometry, Shape};
use mgr::stone::read::{height_field, islands, levels, profile, section, summary, Island};
use mgr::stone::Stone;
use mgr::toolpath::ir::Stock;

fn stone(w: f64, d: f64, t: f64, res: f64) -> Stone {
    let stock = Stock::Block {
        width: w,
        depth: d,
        thickness: t,
        material: "test".into(),
    };
    Stone::new(&stock, res, 1 << 30).unwrap()
}

/// Lower every column whose centre satisfies `inside` to `z` (or cut it through).
fn carve(s: &mut Stone, z: f64, inside: impl Fn(DVec2) -> bool) {
    let g = s.grid;
    for iy in 0..g.ny {
        for ix in 0..g.nx {
            if inside(g.center(ix, iy)) {
                s.cut_from_above(g.index(ix, iy), z as f32);
            }
        }
    }
}

/// Lower every column to the surface `z(p)` where that is below the top.
fn carve_surface(s: &mut Stone, z: impl Fn(DVec2) -> Option<f64>) {
    let g = s.grid;
    for iy in 0..g.ny {
        for ix in 0..g.nx {
            if let Some(z) = z(g.center(ix, iy)) {
                if z < 0.0 {
                    s.cut_from_above(g.index(ix, iy), z as f32);
                }
            }
        }
    }
}

fn seg_dist(p: DVec2, a: DVec2, b: DVec2) -> f64 {
    let d = b - a;
    let t = ((p - a).dot(d) / d.length_squared()).clamp(0.0, 1.0);
    (p - (a + t * d)).length()
}

/// A flat tool of width `w` moving from `a` to `b` at depth `depth`.
fn groove(s: &mut Stone, a: DVec2, b: DVec2, w: f64, depth: f64) {
    carve(s, -depth, |p| seg_dist(p, a, b) <= 0.5 * w);
}

fn v2(x: f64, y: f64) -> DVec2 {
    DVec2::new(x, y)
}

struct Parts {
    segments: Vec<(DVec2, DVec2)>,
    arcs: Vec<(DVec2, f64, f64)>,
    circles: Vec<(DVec2, f64)>,
}

fn parts(shape: &Shape) -> Parts {
    let mut p = Parts {
        segments: vec![],
        arcs: vec![],
        circles: vec![],
    };
    for e in shape.elements() {
        match e.geometry {
            Geometry::Segment { a, b } => p.segments.push((a, b)),
            Geometry::Arc {
                center,
                radius,
                start,
                end,
            } => p.arcs.push((center, radius, end - start)),
            Geometry::Circle { center, radius } => p.circles.push((center, radius)),
            Geometry::Point(_) => {}
        }
    }
    p
}

/// Whether a segment lies along the stock's outline (`w` × `d`).
fn on_border(a: DVec2, b: DVec2, w: f64, d: f64) -> bool {
    let e = 1e-6;
    ((a.x.abs() < e || (a.x - w).abs() < e) && (a.x - b.x).abs() < e)
        || ((a.y.abs() < e || (a.y - d).abs() < e) && (a.y - b.y).abs() < e)
}

fn inner_segments(shape: &Shape, w: f64, d: f64) -> Vec<(DVec2, DVec2)> {
    parts(shape)
        .segments
        .into_iter()
        .filter(|(a, b)| !on_border(*a, *b, w, d))
        .collect()
}

#[test]
fn the_height_field_runs_row_by_row_from_y_zero() {
    let mut s = stone(3.0, 2.0, 5.0, 1.0);
    assert_eq!((s.grid.nx, s.grid.ny), (3, 2));
    s.cut_from_above(s.grid.index(2, 0), -1.5);
    s.cut_from_above(s.grid.index(0, 1), -9.0);
    s.cut_from_above(s.grid.index(1, 1), -0.25);
    assert_eq!(height_field(&s), vec![0.0, 0.0, -1.5, -5.0, -0.25, 0.0]);
}

#[test]
fn a_square_pocket_with_round_corners_is_four_segments_and_four_quarter_arcs() {
    // A flat tool of diameter 2 clearing the square [11, 29]² with its centre: the pocket
    // [10, 30]² with corners of radius 1.
    square_pocket(11.0, 29.0, 1.0, 0.1, 1.0);
}

#[test]
fn a_square_pocket_off_the_grid_still_reads_as_four_segments_and_four_quarter_arcs() {
    // Walls between column centres (at 10.02 and 30.02) are read on the midlines, 0.02 off,
    // and the tangent points blur: the corner radius is good to about one and a half columns.
    square_pocket(11.02, 29.02, 1.0, 0.1, 1.5);
    square_pocket(11.07, 29.13, 1.5, 0.1, 1.5);
}

/// Carve the rounded square pocket and check its section; the radii within `rtol` columns.
fn square_pocket(lo: f64, hi: f64, r: f64, res: f64, rtol: f64) {
    let (w, d) = (40.0, 40.0);
    let mut s = stone(w, d, 10.0, res);
    carve(&mut s, -2.0, |p| {
        let q = p.clamp(DVec2::splat(lo), DVec2::splat(hi));
        (p - q).length() <= r
    });
    let sec = section(&s, -1.0);
    let p = parts(&sec);
    let inner = inner_segments(&sec, w, d);
    assert_eq!(inner.len(), 4, "{}", sec.listing());
    assert_eq!(p.arcs.len(), 4, "{}", sec.listing());
    assert!(p.circles.is_empty(), "{}", sec.listing());
    assert_eq!(
        p.segments.len(),
        8,
        "the stock's outline too: {}",
        sec.listing()
    );
    for (a, b) in &inner {
        assert!(
            ((*b - *a).length() - (hi - lo)).abs() <= 2.0 * res,
            "{a} {b}"
        );
        // Each wall is axis-parallel, one tool radius outside the cleared square.
        let m = 0.5 * (*a + *b);
        let off = (m - DVec2::splat(0.5 * (lo + hi))).abs().max_element();
        assert!((off - (0.5 * (hi - lo) + r)).abs() <= res, "{a} {b}");
    }
    for (c, rad, sweep) in &p.arcs {
        assert!(
            (rad - r).abs() <= rtol * res,
            "radius {rad}: {}",
            sec.listing()
        );
        assert!((sweep - FRAC_PI_2).abs() <= 0.1, "sweep {sweep}");
        let corner_near = [v2(lo, lo), v2(hi, lo), v2(hi, hi), v2(lo, hi)]
            .iter()
            .any(|k| (*k - *c).length() <= 1.5 * rtol * res);
        assert!(corner_near, "centre {c}");
    }
    // The loops are closed: every end is the end of another element.
    let ends: Vec<DVec2> = sec.elements().iter().flat_map(element_ends).collect();
    for p in &ends {
        let n = ends.iter().filter(|q| (**q - *p).length() < 1e-6).count();
        assert!(n >= 2, "open end at {p}: {}", sec.listing());
    }
}

fn element_ends(e: &Element) -> Vec<DVec2> {
    match e.geometry {
        Geometry::Segment { a, b } => vec![a, b],
        Geometry::Arc {
            center,
            radius,
            start,
            end,
        } => vec![
            center + radius * DVec2::new(start.cos(), start.sin()),
            center + radius * DVec2::new(end.cos(), end.sin()),
        ],
        _ => vec![],
    }
}

#[test]
fn a_round_pocket_is_one_circle() {
    let (w, d, res) = (40.0, 40.0, 0.1);
    let mut s = stone(w, d, 10.0, res);
    let (c, r) = (v2(20.03, 19.96), 7.0);
    carve(&mut s, -2.0, |p| (p - c).length() <= r);
    let sec = section(&s, -1.0);
    let p = parts(&sec);
    assert_eq!(p.circles.len(), 1, "{}", sec.listing());
    assert!(p.arcs.is_empty(), "{}", sec.listing());
    assert_eq!(p.segments.len(), 4, "{}", sec.listing());
    let (cc, rr) = p.circles[0];
    assert!((cc - c).length() <= res, "{cc}");
    assert!((rr - r).abs() <= res, "{rr}");
}

#[test]
fn a_straight_groove_has_two_parallel_walls_half_its_width_off_its_axis() {
    let (w, d, res) = (40.0, 30.0, 0.1);
    let mut s = stone(w, d, 10.0, res);
    groove(&mut s, v2(-5.0, 15.0), v2(45.0, 15.0), 2.0, 1.0);
    let sec = section(&s, -0.5);
    let inner = inner_segments(&sec, w, d);
    assert_eq!(inner.len(), 2, "{}", sec.listing());
    let mut ys: Vec<f64> = inner.iter().map(|(a, _)| a.y).collect();
    ys.sort_by(f64::total_cmp);
    for (a, b) in &inner {
        assert!((a.y - b.y).abs() < 1e-9, "parallel to the axis");
        assert!((b.x - a.x).abs() > w - 1e-6, "across the stone");
    }
    assert!(
        (ys[0] - 14.0).abs() <= res && (ys[1] - 16.0).abs() <= res,
        "{ys:?}"
    );
    // The outline's sides are cut by the groove: two runs on each.
    assert_eq!(
        parts(&sec).segments.len(),
        2 + 2 + 2 * 2,
        "{}",
        sec.listing()
    );
}

#[test]
fn an_oblique_groove_ending_inside_is_two_parallel_segments_and_two_half_circles() {
    let (w, d, res) = (40.0, 40.0, 0.1);
    let mut s = stone(w, d, 10.0, res);
    let (a, b, width) = (v2(7.0, 9.0), v2(33.0, 28.0), 3.0);
    groove(&mut s, a, b, width, 1.0);
    let sec = section(&s, -0.5);
    let inner = inner_segments(&sec, w, d);
    let p = parts(&sec);
    assert_eq!(inner.len(), 2, "{}", sec.listing());
    assert_eq!(p.arcs.len(), 2, "{}", sec.listing());
    let axis = (b - a).normalize();
    for (p0, p1) in &inner {
        let dir = (*p1 - *p0).normalize();
        assert!(dir.perp_dot(axis).abs() < 0.005, "parallel: {dir}");
        let off = (0.5 * (*p0 + *p1) - a).perp_dot(axis).abs();
        assert!((off - 0.5 * width).abs() <= res, "offset {off}");
        assert!(((*p1 - *p0).length() - (b - a).length()).abs() <= 2.0 * res);
    }
    for (c, r, sweep) in &p.arcs {
        assert!((r - 0.5 * width).abs() <= res, "radius {r}");
        assert!((sweep - PI).abs() <= 0.1, "sweep {sweep}");
        assert!(
            (*c - a).length().min((*c - b).length()) <= res,
            "centre {c}"
        );
    }
}

/// The island whose centroid is nearest `p`.
fn island_near(isl: &[Island], p: DVec2) -> &Island {
    isl.iter()
        .min_by(|a, b| {
            (a.centroid - p)
                .length()
                .total_cmp(&(b.centroid - p).length())
        })
        .unwrap()
}

#[test]
fn two_crossing_grooves_leave_four_islands_with_a_corner_each() {
    let (w, res) = (30.0, 0.1);
    let mut s = stone(w, w, 10.0, res);
    groove(&mut s, v2(-1.0, 15.0), v2(31.0, 15.0), 2.0, 1.0);
    groove(&mut s, v2(15.0, -1.0), v2(15.0, 31.0), 2.0, 1.0);
    let isl = islands(&s, 0.0);
    assert_eq!(isl.len(), 4);
    let corners = [v2(0.0, 0.0), v2(w, 0.0), v2(w, w), v2(0.0, w)];
    let mut seen = [false; 4];
    for i in &isl {
        assert!(i.touches_border);
        assert!(
            (i.area - 14.0 * 14.0).abs() <= 14.0 * 2.0 * res,
            "{}",
            i.area
        );
        let ends: Vec<DVec2> = i
            .boundary
            .elements()
            .iter()
            .flat_map(element_ends)
            .collect();
        let mine: Vec<usize> = (0..4)
            .filter(|&k| {
                ends.iter()
                    .filter(|e| (**e - corners[k]).length() < 1e-6)
                    .count()
                    == 2
            })
            .collect();
        assert_eq!(mine.len(), 1, "one corner each: {}", i.boundary.listing());
        seen[mine[0]] = true;
        // A square: two sides along the stock, two along the grooves.
        assert_eq!(i.boundary.element_count(), 4, "{}", i.boundary.listing());
        assert_eq!(i.class, 0, "the four are congruent");
    }
    assert_eq!(seen, [true; 4]);
    // Row-major order of first columns: bottom left, bottom right, top left, top right.
    assert!(isl[0].centroid.x < 15.0 && isl[0].centroid.y < 15.0);
    assert!(isl[1].centroid.x > 15.0 && isl[1].centroid.y < 15.0);
    assert!(isl[2].centroid.x < 15.0 && isl[2].centroid.y > 15.0);
}

/// The outline of the square `[lo, lo + side]²` as four segments.
fn square_outline(lo: DVec2, side: f64) -> [(DVec2, DVec2); 4] {
    let c = [
        lo,
        lo + v2(side, 0.0),
        lo + v2(side, side),
        lo + v2(0.0, side),
    ];
    [(c[0], c[1]), (c[1], c[2]), (c[2], c[3]), (c[3], c[0])]
}

#[test]
fn carving_two_overlapping_squares_outlines_leaves_three_closed_islands_in_two_classes() {
    let (w, res, tool) = (60.0, 0.25, 1.0);
    let mut s = stone(w, w, 10.0, res);
    let (s1, s2, side) = (v2(10.1, 10.1), v2(20.3, 20.3), 30.0);
    let segs: Vec<(DVec2, DVec2)> = square_outline(s1, side)
        .into_iter()
        .chain(square_outline(s2, side))
        .collect();
    carve(&mut s, -1.0, |p| {
        segs.iter().any(|(a, b)| seg_dist(p, *a, *b) <= 0.5 * tool)
    });
    let isl = islands(&s, 0.0);
    let closed: Vec<&Island> = isl.iter().filter(|i| !i.touches_border).collect();
    assert_eq!(
        closed.len(),
        3,
        "{:?}",
        isl.iter().map(|i| i.area).collect::<Vec<_>>()
    );
    assert_eq!(isl.len(), 4, "and the field around them");
    // The L of the first square alone, the L of the second, the overlap.
    let l1 = island_near(&isl, v2(17.0, 17.0));
    let l2 = island_near(&isl, v2(43.0, 43.0));
    let overlap = island_near(&isl, v2(30.2, 30.2));
    assert!(!l1.touches_border && !l2.touches_border && !overlap.touches_border);
    assert_eq!(l1.class, l2.class, "the two Ls are congruent");
    assert_ne!(l1.class, overlap.class);
    let outer = isl.iter().find(|i| i.touches_border).unwrap();
    assert_ne!(outer.class, l1.class);
    assert_ne!(outer.class, overlap.class);
    // Classes are numbered by first appearance: the field (from the corner at the origin), the
    // first L (lowest rows), then the overlap (left of the second L in its first row).
    assert_eq!((outer.class, l1.class, overlap.class), (0, 1, 2));
    // The overlap is a square of side 30 − 10.2 − tool; the Ls have six sides each.
    let inner_side = side - 10.2 - tool;
    assert!((overlap.area - inner_side * inner_side).abs() <= 4.0 * inner_side * res);
    assert_eq!(
        overlap.boundary.element_count(),
        4,
        "{}",
        overlap.boundary.listing()
    );
    // Each L has six sides; its inner corner faces the outside of the other square's groove
    // corner, rounded with the tool's radius — two columns here, so it reads as a chamfer.
    for l in [l1, l2] {
        let els = l.boundary.elements();
        let long = els.iter().filter(|e| element_length(e) > 4.0 * res).count();
        assert_eq!(long, 6, "{}", l.boundary.listing());
        assert!(els.len() <= 7, "{}", l.boundary.listing());
    }
}

fn element_length(e: &Element) -> f64 {
    match e.geometry {
        Geometry::Segment { a, b } => (b - a).length(),
        Geometry::Arc {
            radius, start, end, ..
        } => radius * (end - start),
        Geometry::Circle { radius, .. } => 2.0 * PI * radius,
        Geometry::Point(_) => 0.0,
    }
}

#[test]
fn congruence_sees_through_rotation_and_reflection_but_not_a_change_of_size() {
    let (w, d, res) = (80.0, 60.0, 0.2);
    let mut s = stone(w, d, 10.0, res);
    let tri = [v2(0.0, 0.0), v2(12.0, 0.0), v2(3.0, 8.0)];
    let place = |k: f64, angle: f64, mirror: bool, at: DVec2| -> Vec<DVec2> {
        tri.iter()
            .map(|p| {
                let p = if mirror { v2(-p.x, p.y) } else { *p } * k;
                let (c, sn) = (angle.cos(), angle.sin());
                at + v2(c * p.x - sn * p.y, sn * p.x + c * p.y)
            })
            .collect()
    };
    let tris = [
        place(1.0, 0.0, false, v2(5.0, 5.0)),
        place(1.0, 0.65, false, v2(45.0, 8.0)),
        place(1.0, 2.0, true, v2(20.0, 40.0)),
        place(1.15, 0.3, false, v2(55.0, 35.0)),
    ];
    let inside_tri = |p: DVec2, t: &[DVec2]| {
        let s = |a: DVec2, b: DVec2| (b - a).perp_dot(p - a);
        let (a, b, c) = (s(t[0], t[1]), s(t[1], t[2]), s(t[2], t[0]));
        (a >= 0.0 && b >= 0.0 && c >= 0.0) || (a <= 0.0 && b <= 0.0 && c <= 0.0)
    };
    carve(&mut s, -1.0, |p| !tris.iter().any(|t| inside_tri(p, t)));
    let isl = islands(&s, 0.0);
    assert_eq!(isl.len(), 4);
    let centroid = |t: &[DVec2]| (t[0] + t[1] + t[2]) / 3.0;
    let classes: Vec<usize> = tris
        .iter()
        .map(|t| island_near(&isl, centroid(t)).class)
        .collect();
    assert_eq!(classes[0], classes[1], "rotated");
    assert_eq!(classes[0], classes[2], "reflected");
    assert_ne!(classes[0], classes[3], "larger");
    for i in &isl {
        assert!(!i.touches_border);
        assert_eq!(i.boundary.element_count(), 3, "{}", i.boundary.listing());
    }
}

#[test]
fn levels_are_the_plateaus_and_a_ball_dish_or_a_v_groove_adds_none() {
    let res = 0.2;
    let mut s = stone(60.0, 40.0, 10.0, res);
    groove(&mut s, v2(-1.0, 8.0), v2(61.0, 8.0), 3.0, 1.0);
    carve(&mut s, -2.0, |p| (p - v2(20.0, 25.0)).length() <= 6.0);
    let base = levels(&s);
    let zs: Vec<f64> = base.iter().map(|l| l.z).collect();
    assert_eq!(zs, vec![0.0, -1.0, -2.0]);
    let pocket = std::f64::consts::PI * 36.0;
    assert!(
        (base[2].area - pocket).abs() <= 2.0 * PI * 6.0 * res,
        "{}",
        base[2].area
    );
    assert!(
        (base[1].area - 60.0 * 3.0).abs() <= 2.0 * 60.0 * res,
        "{}",
        base[1].area
    );
    // A ball of radius 5 sunk 2.5 deep, and a 90° V groove 1.5 deep along x.
    let (bc, br, bd) = (v2(45.0, 25.0), 5.0, 2.5);
    carve_surface(&mut s, |p| {
        let r2 = (p - bc).length_squared();
        (r2 < br * br).then(|| -bd + br - (br * br - r2).sqrt())
    });
    carve_surface(&mut s, |p| Some(-1.5 + (p.y - 36.0).abs()));
    let more = levels(&s);
    let zs: Vec<f64> = more.iter().map(|l| l.z).collect();
    assert_eq!(zs, vec![0.0, -1.0, -2.0], "{more:?}");
}

#[test]
fn a_profile_across_a_groove_steps_down_and_up_where_the_walls_are() {
    let (w, d, t, res) = (40.0, 20.0, 10.0, 0.1);
    let mut s = stone(w, d, t, res);
    groove(&mut s, v2(15.0, -1.0), v2(15.0, 21.0), 4.0, 2.0);
    // From outside the stock, so s starts at 5 where the line enters.
    let pr = profile(&s, v2(-5.0, 10.03), v2(45.0, 10.03));
    let p = parts(&pr);
    assert!(
        p.arcs.is_empty() && p.circles.is_empty(),
        "{}",
        pr.listing()
    );
    let vertical: Vec<&(DVec2, DVec2)> = p
        .segments
        .iter()
        .filter(|(a, b)| (a.x - b.x).abs() < 1e-9)
        .collect();
    let walls: Vec<f64> = vertical
        .iter()
        .filter(|(a, b)| a.y.max(b.y) > -1e-9 && (a.y.min(b.y) + 2.0).abs() < 1e-6)
        .map(|(a, _)| a.x)
        .collect();
    assert_eq!(walls.len(), 2, "{}", pr.listing());
    let (lo, hi) = (walls[0].min(walls[1]), walls[0].max(walls[1]));
    assert!(
        (lo - (5.0 + 13.0)).abs() <= res && (hi - (5.0 + 17.0)).abs() <= res,
        "{walls:?}"
    );
    // The ends of the stock, full height.
    let ends: Vec<f64> = vertical
        .iter()
        .filter(|(a, b)| (a.y - b.y).abs() > t - 1e-6)
        .map(|(a, _)| a.x)
        .collect();
    assert_eq!(ends.len(), 2, "{}", pr.listing());
    assert!(
        ends.iter().any(|x| (x - 5.0).abs() < 1e-9) && ends.iter().any(|x| (x - 45.0).abs() < 1e-9)
    );
    // Top (two runs on one carrier), floor, bottom.
    let horizontal: Vec<&(DVec2, DVec2)> = p
        .segments
        .iter()
        .filter(|(a, b)| (a.y - b.y).abs() < 1e-9)
        .collect();
    assert_eq!(horizontal.len(), 4, "{}", pr.listing());
    assert_eq!(
        pr.lines().iter().filter(|l| l.dir.y.abs() < 1e-9).count(),
        3
    );
    let floor = horizontal
        .iter()
        .find(|(a, _)| (a.y + 2.0).abs() < 1e-9)
        .unwrap();
    assert!(((floor.1.x - floor.0.x).abs() - 4.0).abs() <= 2.0 * res);
}

#[test]
fn a_profile_through_a_ball_dish_is_an_arc_of_the_ball() {
    let res = 0.1;
    let mut s = stone(30.0, 30.0, 10.0, res);
    let (bc, br, bd) = (v2(15.0, 15.0), 6.0, 3.0);
    carve_surface(&mut s, |p| {
        let r2 = (p - bc).length_squared();
        (r2 < br * br).then(|| -bd + br - (br * br - r2).sqrt())
    });
    let pr = profile(&s, v2(0.0, 15.05), v2(30.0, 15.05));
    let p = parts(&pr);
    assert_eq!(p.arcs.len(), 1, "{}", pr.listing());
    let (c, r, _) = p.arcs[0];
    assert!((r - br).abs() <= 2.0 * res, "{r}");
    assert!((c - v2(15.0, -bd + br)).length() <= 2.0 * res, "{c}");
}

#[test]
fn degenerate_stones_do_not_panic() {
    // Fully cut through.
    let mut s = stone(5.0, 4.0, 3.0, 0.25);
    carve(&mut s, -10.0, |_| true);
    assert!(height_field(&s).iter().all(|&z| z == -3.0));
    assert!(levels(&s).is_empty());
    assert!(section(&s, -1.0).is_empty());
    assert!(islands(&s, -1.0).is_empty());
    assert!(profile(&s, v2(0.0, 0.0), v2(5.0, 4.0)).is_empty());
    let j = summary(&s).to_json();
    assert!(j.contains("\"levels\": []"), "{j}");

    // One column.
    let one = stone(0.01, 0.01, 1.0, 0.1);
    assert_eq!((one.grid.nx, one.grid.ny), (1, 1));
    assert_eq!(height_field(&one), vec![0.0]);
    assert_eq!(levels(&one).len(), 1);
    let _ = section(&one, -0.5);
    assert_eq!(islands(&one, 0.0).len(), 1);
    let _ = profile(&one, v2(0.0, 0.05), v2(0.1, 0.05));
    let _ = summary(&one).to_json();

    // Odd questions of an ordinary stone.
    let mut s = stone(10.0, 10.0, 2.0, 0.25);
    groove(&mut s, v2(0.0, 5.0), v2(10.0, 5.0), 1.0, 0.5);
    assert!(section(&s, 1.0).is_empty(), "above the stone");
    assert!(section(&s, -5.0).is_empty(), "below it");
    assert!(section(&s, f64::NAN).is_empty());
    assert!(islands(&s, 1.0).is_empty());
    assert!(islands(&s, f64::NAN).is_empty());
    assert!(profile(&s, v2(3.0, 3.0), v2(3.0, 3.0)).is_empty());
    assert!(
        profile(&s, v2(20.0, 20.0), v2(30.0, 20.0)).is_empty(),
        "outside"
    );
    assert!(profile(&s, v2(f64::NAN, 0.0), v2(3.0, 3.0)).is_empty());
    // Checkerboard of single columns: many tiny loops.
    let mut c = stone(3.0, 3.0, 1.0, 0.25);
    let g = c.grid;
    for iy in 0..g.ny {
        for ix in 0..g.nx {
            if (ix + iy) % 2 == 0 {
                c.cut_from_above(g.index(ix, iy), -0.5);
            }
        }
    }
    let _ = section(&c, -0.25);
    // Each standing column is a pin below the resolution, not an island.
    assert!(islands(&c, 0.0).is_empty());
    let _ = levels(&c);
    let _ = profile(&c, v2(0.0, 0.0), v2(3.0, 3.0));
}

#[test]
fn the_summary_lists_volume_levels_and_islands_in_a_fixed_order() {
    let mut s = stone(20.0, 20.0, 5.0, 0.25);
    groove(&mut s, v2(-1.0, 10.0), v2(21.0, 10.0), 2.0, 1.0);
    let sum = summary(&s);
    assert_eq!(sum.levels.len(), 2);
    assert_eq!(sum.islands.len(), 2);
    assert_eq!(sum.islands[0].len(), 2, "the groove splits the top");
    assert_eq!(sum.islands[1].len(), 1);
    assert!((sum.removed_volume - 20.0 * 2.0 * 1.0).abs() <= 20.0 * 0.25 * 2.0);
    let j = sum.to_json();
    assert_eq!(j, summary(&s).to_json(), "deterministic");
    assert!(j.starts_with("{\"removed_volume\": "), "{j}");
    let order = [
        "\"levels\"",
        "\"z\": 0.0000",
        "\"islands\"",
        "\"class\": 0",
        "\"z\": -1.0000",
    ];
    let mut at = 0;
    for key in order {
        let k = j[at..]
            .find(key)
            .unwrap_or_else(|| panic!("{key} after {at} in {j}"));
        at += k;
    }
}

#[test]
fn readings_are_deterministic() {
    let mut s = stone(30.0, 30.0, 5.0, 0.2);
    groove(&mut s, v2(3.0, 4.0), v2(26.0, 21.0), 2.5, 1.0);
    carve(&mut s, -2.0, |p| (p - v2(10.0, 20.0)).length() < 4.0);
    let a = section(&s, -0.5).listing();
    let b = section(&s, -0.5).listing();
    assert_eq!(a, b);
    let ia: Vec<String> = islands(&s, 0.0)
        .iter()
        .map(|i| i.boundary.listing())
        .collect();
    let ib: Vec<String> = islands(&s, 0.0)
        .iter()
        .map(|i| i.boundary.listing())
        .collect();
    assert_eq!(ia, ib);
}

#[test]
fn the_walls_of_oblique_crossing_grooves_come_out_on_one_carrier_each() {
    let (w, res) = (40.0, 0.1);
    let mut s = stone(w, w, 10.0, res);
    let c = v2(20.02, 19.97);
    for angle in [0.5f64, 0.5 + FRAC_PI_2] {
        let u = v2(angle.cos(), angle.sin());
        groove(&mut s, c - u * 40.0, c + u * 40.0, 3.0, 1.0);
    }
    let sec = section(&s, -0.5);
    // Four walls, each interrupted by the other groove: one carrier, two runs.
    let walls: Vec<_> = sec
        .lines()
        .iter()
        .filter(|l| l.dir.x.abs() > 1e-6 && l.dir.y.abs() > 1e-6)
        .collect();
    assert_eq!(walls.len(), 4, "{}", sec.listing());
    for l in walls {
        assert_eq!(l.runs.runs().len(), 2, "{}", sec.listing());
        // 1.5 from the axis through c.
        let off = (c - l.base).perp_dot(l.dir).abs();
        assert!((off - 1.5).abs() <= res, "{off}");
    }
}

#[test]
fn a_grid_of_grooves_leaves_squares_of_three_classes() {
    let (w, res) = (60.0, 0.25);
    let mut s = stone(w, w, 5.0, res);
    // Grooves 2 wide at x, y = 5, 15, …, 55: 8 × 8 squares inside, 4 × 8 along the edges,
    // 4 × 4 in the corners.
    let near = |t: f64| ((t - 5.0).rem_euclid(10.0) - 5.0).abs() > 4.0;
    carve(&mut s, -1.0, |p| near(p.x) || near(p.y + 0.03));
    let isl = islands(&s, 0.0);
    assert_eq!(isl.len(), 49);
    let count = |c: usize| isl.iter().filter(|i| i.class == c).count();
    assert_eq!((count(0), count(1), count(2)), (4, 20, 25));
    assert!(isl.iter().all(|i| i.class <= 2));
    // The corner island comes first (row-major), then an edge piece.
    assert_eq!((isl[0].class, isl[1].class), (0, 1));
    for i in &isl {
        assert_eq!(i.touches_border, i.class != 2);
        assert_eq!(i.boundary.element_count(), 4, "{}", i.boundary.listing());
    }
}

#[test]
fn a_void_below_the_surface_shows_in_the_section_at_its_depth() {
    let res = 0.1;
    let mut s = stone(20.0, 20.0, 10.0, res);
    let g = s.grid;
    let c = v2(10.0, 10.0);
    for iy in 0..g.ny {
        for ix in 0..g.nx {
            if (g.center(ix, iy) - c).length() < 4.0 {
                s.remove(g.index(ix, iy), -6.0, -3.0);
            }
        }
    }
    let p = parts(&section(&s, -4.5));
    assert_eq!((p.segments.len(), p.arcs.len(), p.circles.len()), (4, 0, 1));
    assert!((p.circles[0].1 - 4.0).abs() <= res);
    assert!(parts(&section(&s, -1.0)).circles.is_empty());
    // The top is untouched: one level, one island.
    assert_eq!(levels(&s).len(), 1);
    assert_eq!(islands(&s, -4.5).len(), 1);
}

#[test]
fn pins_below_the_resolution_are_not_islands() {
    // Where two passes only just meet, a column or two can stay at the top: no island.
    let mut s = stone(10.0, 10.0, 2.0, 0.25);
    carve(&mut s, -1.0, |p| {
        (p - v2(5.0, 5.0)).length() > 0.3 && (p - v2(5.0, 5.0)).length() < 3.0
    });
    let all = islands(&s, -0.5);
    assert_eq!(all.len(), 1, "only the stone round the ring");
    // Three columns across is an island.
    let mut s = stone(10.0, 10.0, 2.0, 0.25);
    carve(&mut s, -1.0, |p| {
        (p - v2(5.0, 5.0)).length() > 0.4 && (p - v2(5.0, 5.0)).length() < 3.0
    });
    assert_eq!(
        islands(&s, -0.5).len(),
        2,
        "the pin three columns across stands"
    );
}

/// Found by restoring Pattern II's first phase (tests/restore.rs): a 60° V pass 1.5 mm deep on
/// the diagonal through Pattern I's layout, sectioned at 0.7158 mm, must show both its walls,
/// 2·0.7842·tan 30° ≈ 0.905 mm apart, about its axis 2.5 mm off the other pass. Runs far apart
/// along the long wall, each a little tilted, once chained the two walls into one line on the
/// axis (stone::fit::merge now tests a run against its cluster as a whole).
#[test]
fn a_v_pass_sectioned_near_its_middle_shows_both_walls() {
    let out = crate::common::program::ok(
        "use \"examples/pattern-1-2-process-a.mgr\"\n\
         let layout = translate(scale(final, 2.5), vec(150, 150))\n\
         let job = carve(block(300mm, 300mm, 18mm, \"MDF\"), [phase(1, \"v\", \
         [engrave(layout, vbit(60deg, 6mm), 1.5mm, distance: 1.25mm)])], resolution: 0.25mm)\n\
         section(simulate(job, resolution: 0.25mm), 0.7158mm)\n",
    );
    let Some(mgr::eval::Value::Shape(s)) = out.value else {
        panic!("a section");
    };
    // Offsets from the first pass's axis of the walls parallel to the diagonal near (110, 58).
    let (o, d) = (
        DVec2::new(104.4916, 45.5829),
        DVec2::new(0.5, 0.75f64.sqrt()),
    );
    let n = d.perp();
    let mut offsets: Vec<f64> = s
        .elements()
        .iter()
        .filter_map(|e| match e.geometry {
            Geometry::Segment { a, b }
                if (b - a).normalize().perp_dot(d).abs() < 0.01
                    && (0.5 * (a + b) - DVec2::new(110.0, 58.0)).length() < 10.0 =>
            {
                Some(n.dot(a - o))
            }
            _ => None,
        })
        .collect();
    offsets.sort_by(f64::total_cmp);
    offsets.dedup_by(|a, b| (*a - *b).abs() < 0.05);
    let near = |x: f64| offsets.iter().any(|o| (o - x).abs() < 0.1);
    assert!(
        near(2.5 - 0.4527) && near(2.5 + 0.4527),
        "walls at {offsets:?}"
    );
}
