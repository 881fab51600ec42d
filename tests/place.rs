//! Placement on stones (§4.1): the thesis's cases computed, the tools' geometry against exact
//! formulas, the diagnostics, and the exports.

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use glam::{DVec2, DVec3};
use mgr::place::cases::{
    buruciye_dome, column_strip, mahperi_crown, mahperi_square, mama_hatun_column,
    mama_hatun_squinch, seam_gap,
};
use mgr::place::tools::surface_length;
use mgr::place::view::{obj, png, View};
use mgr::place::{
    intersect, place, Archstone, Cylinder, Hemisphere, Placement, Reach, Sampling, Squinch,
    Surface, SurfaceCircle, Tool,
};
use mgr::shape::{Element, Geometry, Shape};

const PAPER: Tool = Tool::Paper { flexible: false };
const FLEXIBLE: Tool = Tool::Paper { flexible: true };

fn column(radius: f64, proud: f64) -> Surface {
    Cylinder {
        radius,
        height: 400.0,
        proud,
    }
    .into()
}

/// Helix length between two points on a vertical cylinder about the z axis, from the points in
/// space alone: `√((R·Δφ)² + Δz²)`, `Δφ` the shorter turn between them.
fn helix(radius: f64, a: DVec3, b: DVec3) -> f64 {
    let dphi = (a.x * b.y - a.y * b.x).atan2(a.x * b.x + a.y * b.y);
    ((radius * dphi).powi(2) + (b.z - a.z).powi(2)).sqrt()
}

fn polyline_length(p: &[DVec3]) -> f64 {
    p.windows(2).map(|w| (w[1] - w[0]).length()).sum()
}

fn great_circle(radius: f64, a: DVec3, b: DVec3) -> f64 {
    radius * a.cross(b).length().atan2(a.dot(b))
}

#[test]
fn the_column_grid_closes_at_pi_over_three() {
    let (radius, height) = (150.0, 600.0);
    let case = mama_hatun_column(radius, height, 0.75, 6).unwrap();
    // Measured on the wrapped column, from the helix lengths in space.
    assert!((case.ratio - PI / 3.0).abs() < 1e-9, "{}", case.ratio);
    assert!(case.seam_gap < 1e-9 * radius, "{}", case.seam_gap);
    assert!(!case.placement.curves.is_empty());
    // A grid whose radius is not a whole fraction of the circumference does not close.
    let whole = column(radius, 1.0);
    let off = column_strip(radius, 400.0, radius);
    let p = place(&off, &whole, PAPER, Sampling::default()).unwrap();
    assert!(seam_gap(&p, PI * radius) > 1.0);
    // Other numbers of circles round the column close too, at their own ratio.
    let five = mama_hatun_column(radius, height, 1.0, 5).unwrap();
    assert!((five.ratio - TAU / 5.0).abs() < 1e-9);
    assert!(five.seam_gap < 1e-9 * radius);
}

fn test_layout() -> Shape {
    let o = DVec2::new(10.0, 120.0);
    Shape::from_elements([
        Element::segment(o, o + DVec2::new(180.0, 0.0)),
        Element::segment(o, o + DVec2::new(90.0, 150.0)),
        Element::segment(o, o + DVec2::new(-120.0, 60.0)),
        Element::segment(o, o + DVec2::new(0.0, -100.0)),
        Element::circle(DVec2::new(-40.0, 250.0), 70.0),
        Element::arc(DVec2::new(60.0, 200.0), 50.0, 0.3, 2.5),
    ])
}

#[test]
fn paper_on_the_column_keeps_lengths_and_angles() {
    let radius = 100.0;
    let s = column(radius, 1.0);
    let layout = test_layout();
    let p = place(&layout, &s, PAPER, Sampling::default()).unwrap();
    let d = p.distortion.unwrap();
    assert!(d.max_length < 1e-9 && d.max_angle < 1e-9, "{d:?}");
    let elements = layout.elements();
    let o = DVec2::new(10.0, 120.0);
    let x0 = s.point(o);
    let mut tangents = Vec::new();
    for c in &p.curves {
        let Geometry::Segment { a, b } = elements[c.element].geometry else {
            continue;
        };
        // Maximal form may turn a segment round: start it at the common point.
        let (a, b, pts) = if (b - o).length() < 1e-9 {
            (b, a, c.points.iter().rev().copied().collect::<Vec<_>>())
        } else {
            (a, b, c.points.clone())
        };
        // Lengths: helices measured in space against the layout.
        let (pa, pb) = (pts[0], pts[pts.len() - 1]);
        let l = helix(radius, pa, pb);
        assert!(((l - (b - a).length()) / l).abs() < 1e-9, "{l}");
        // Angles: the helix's tangent at the common end, from the points in space.
        if (a - o).length() < 1e-9 {
            let out = DVec3::Z.cross(x0).normalize();
            let dphi = (pa.x * pb.y - pa.y * pb.x).atan2(pa.x * pb.x + pa.y * pb.y);
            let t = (radius * dphi * out + (pb.z - pa.z) * DVec3::Z).normalize();
            tangents.push((b - a, t));
        }
    }
    assert_eq!(tangents.len(), 4);
    for (u, tu) in &tangents {
        for (v, tv) in &tangents {
            let flat = u.angle_to(*v).abs();
            let placed = tu.angle_between(*tv);
            assert!((flat - placed).abs() < 1e-9, "{flat} {placed}");
        }
    }
    // Circles and arcs: the surface metric against the layout, and the polyline in space.
    for e in &elements {
        let (l, exact) = match e.geometry {
            Geometry::Circle { radius: r, .. } => (surface_length(&s, &e.geometry), TAU * r),
            Geometry::Arc {
                radius: r,
                start,
                end,
                ..
            } => (surface_length(&s, &e.geometry), r * (end - start)),
            _ => continue,
        };
        assert!(((l - exact) / exact).abs() < 1e-12, "{l} {exact}");
    }
    let fine = place(&layout, &s, PAPER, Sampling { rel: 1e-8 }).unwrap();
    for c in &fine.curves {
        if let Geometry::Circle { radius: r, .. } = elements[c.element].geometry {
            let l = polyline_length(&c.points);
            assert!(((l - TAU * r) / (TAU * r)).abs() < 1e-7, "{l}");
        }
    }
}

#[test]
fn rope_circles_on_the_column_are_the_paper_circles() {
    let radius = 100.0;
    let s = column(radius, 0.9);
    let layout = Shape::from_elements([
        Element::circle(DVec2::new(0.0, 200.0), 90.0),
        Element::circle(DVec2::new(120.0, 150.0), 60.0),
        Element::arc(DVec2::new(-100.0, 250.0), 80.0, 1.0, 4.0),
    ]);
    let paper = place(&layout, &s, PAPER, Sampling::default()).unwrap();
    let rope = place(&layout, &s, Tool::Rope, Sampling::default()).unwrap();
    assert_eq!(paper.curves.len(), rope.curves.len());
    let elements = layout.elements();
    for (a, b) in paper.curves.iter().zip(&rope.curves) {
        assert_eq!(a.points.len(), b.points.len());
        for (x, y) in a.points.iter().zip(&b.points) {
            assert!((*x - *y).length() < 1e-9 * radius);
        }
        let (Geometry::Circle { center, radius: r }
        | Geometry::Arc {
            center, radius: r, ..
        }) = elements[b.element].geometry
        else {
            panic!("not a circle")
        };
        // The rope's length, measured as a helix in space.
        for x in &b.points {
            assert!((helix(radius, s.point(center), *x) - r).abs() < 1e-9 * r);
        }
    }
    assert!(rope.deviation.unwrap().max_mm < 1e-9);
    // A compass marks where a sphere of its opening meets the column.
    let compass = place(&layout, &s, Tool::Compass, Sampling::default()).unwrap();
    for c in &compass.curves {
        let (Geometry::Circle { center, radius: r }
        | Geometry::Arc {
            center, radius: r, ..
        }) = elements[c.element].geometry
        else {
            panic!("not a circle")
        };
        for x in &c.points {
            assert!(((*x - s.point(center)).length() - r).abs() < 1e-9 * r);
            assert!((x.truncate().length() - radius).abs() < 1e-9 * radius);
        }
    }
}

#[test]
fn on_the_hemisphere_rope_and_compass_differ_as_arc_and_chord() {
    let radius = 300.0;
    let s: Surface = Hemisphere { radius }.into();
    let c = 100.0 * DVec2::new(0.5f64.cos(), 0.5f64.sin());
    let r = 80.0;
    let layout = Shape::from_elements([Element::circle(c, r)]);
    let centre = s.point(c);
    let rope = place(&layout, &s, Tool::Rope, Sampling::default()).unwrap();
    let compass = place(&layout, &s, Tool::Compass, Sampling::default()).unwrap();
    let angle = |x: DVec3| centre.angle_between(x);
    for x in &rope.curves[0].points {
        assert!((x.length() - radius).abs() < 1e-9 * radius);
        assert!((angle(*x) - r / radius).abs() < 1e-12, "arc");
        assert!((great_circle(radius, centre, *x) - r).abs() < 1e-9 * r);
    }
    for x in &compass.curves[0].points {
        assert!(
            (angle(*x) - 2.0 * (r / (2.0 * radius)).asin()).abs() < 1e-12,
            "chord"
        );
        assert!(((*x - centre).length() - r).abs() < 1e-9 * r);
    }
    // The compass's circle is the wider one along the surface.
    let compass_arc = radius * 2.0 * (r / (2.0 * radius)).asin();
    assert!(compass_arc - r > 0.1);
}

#[test]
fn circles_meet_where_both_tools_say() {
    // Compass circles on a column meet in the development, checked in space.
    let s = column(100.0, 1.0);
    let a = SurfaceCircle::new(DVec2::new(0.0, 200.0), 90.0, Reach::Straight);
    let b = SurfaceCircle::new(DVec2::new(70.0, 230.0), 80.0, Reach::Straight);
    let pts = intersect(&s, &a, &b).unwrap();
    assert_eq!(pts.len(), 2);
    for p in &pts {
        for c in [&a, &b] {
            assert!(((s.point(*p) - s.point(c.centre)).length() - c.radius).abs() < 1e-9);
        }
    }
    // The first is on the left of the way from a's centre to b's.
    assert!((b.centre - a.centre).perp_dot(pts[0] - a.centre) > 0.0);
    // Rope circles on the hemisphere: two small circles.
    let h: Surface = Hemisphere { radius: 300.0 }.into();
    let a = SurfaceCircle::new(DVec2::ZERO, 75.0, Reach::AlongSurface);
    let b = SurfaceCircle::new(DVec2::new(120.0, 10.0), 75.0, Reach::AlongSurface);
    let pts = intersect(&h, &a, &b).unwrap();
    assert_eq!(pts.len(), 2);
    for p in &pts {
        for c in [&a, &b] {
            let d = great_circle(300.0, h.point(*p), h.point(c.centre));
            assert!((d - 75.0).abs() < 1e-9, "{d}");
        }
    }
    // Circles too far apart do not meet.
    let far = SurfaceCircle::new(DVec2::new(400.0, 0.0), 75.0, Reach::AlongSurface);
    assert!(intersect(&h, &a, &far).unwrap().is_empty());
}

#[test]
fn the_archstone_grid_spans_the_tile() {
    let b1 = mahperi_square(400.0).unwrap();
    assert!((b1.grid_radius - 100.0).abs() < 1e-12);
    assert!((b1.grid_width - 400.0).abs() < 1e-9, "{}", b1.grid_width);
    // The corners of the turned outer square reach off the tile and are erased.
    assert!(b1.erased_mm > 1.0);
    let b2 = mahperi_crown(300.0, 380.0, 340.0).unwrap();
    assert!((b2.grid_width - 300.0).abs() < 1e-9, "{}", b2.grid_width);
    assert!(b2.grid_width < b2.stone.width_at(150.0));
    assert!(b2.erased_mm > 1.0);
    // Everything left lies on the stone.
    for c in &b2.placement.curves {
        for l in &c.layout {
            assert!(b2.placement.surface.outside_by(*l) < 1e-9);
        }
    }
}

#[test]
fn on_the_squinch_the_rope_is_not_a_perfect_circle() {
    let case = mama_hatun_squinch().unwrap();
    let d = case.deviation;
    assert!(case.into_curve > 60.0, "{}", case.into_curve);
    assert!(d.max_mm > 0.1, "{d:?}");
    // Small against the circles' size: "the distortion of the geometry is hard to recognize".
    assert!(d.max_mm < 1.0, "{d:?}");
    // The rope is stretched straight: every mark is a rope's length from its centre in space.
    let elements = case.layout.elements();
    let s: Surface = case.squinch.clone().into();
    for c in &case.rope.curves {
        let Geometry::Circle { center, radius } = elements[c.element].geometry else {
            panic!()
        };
        let x0 = s.point(center);
        let top = center.y + radius;
        let mut furthest = 0.0f64;
        for (x, l) in c.points.iter().zip(&c.layout) {
            assert!(((*x - x0).length() - radius).abs() < 1e-9 * radius);
            furthest = furthest.max((*l - center).length() - radius);
        }
        // On the flat part rope and paper agree; over the curve the rope reaches further.
        if top <= case.squinch.flat {
            assert!(furthest < 1e-9, "{furthest}");
        } else {
            assert!(furthest > 0.0);
        }
    }
    // Straight up from the top circle's centre the rope crosses the curve: where its straight
    // length reaches the radius, solved here on the profile by bisection.
    let (f, rho) = (case.squinch.flat, case.squinch.curve);
    let (c, r) = (300.0 + 120.0, 120.0);
    let chord = |s: f64| {
        let phi = (s - f) / rho;
        let (y, z) = (-rho * (1.0 - phi.cos()), f + rho * phi.sin());
        (y * y + (z - c) * (z - c)).sqrt()
    };
    let (mut lo, mut hi) = (c + r, c + 2.0 * r);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if chord(mid) < r {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let up = lo - c - r;
    assert!((d.max_mm - up).abs() < 1e-9, "{} {up}", d.max_mm);
    assert!(d.worst_point.z > f);
    let paper = case.paper.distortion.unwrap();
    assert!(paper.max_length < 1e-9 && paper.max_angle < 1e-9);
}

#[test]
fn flexible_paper_on_the_hemisphere_reports_its_distortion() {
    let radius = 300.0;
    let s: Surface = Hemisphere { radius }.into();
    // A circle about the top: its circumference shrinks by sin(α)/α, angles are kept.
    let rho = 30.0;
    let a = rho / radius;
    let circle = Shape::from_elements([Element::circle(DVec2::ZERO, rho)]);
    let d = place(&circle, &s, FLEXIBLE, Sampling::default())
        .unwrap()
        .distortion
        .unwrap();
    let expected = 1.0 - a.sin() / a;
    assert!((d.max_length - expected).abs() < 1e-12, "{d:?} {expected}");
    assert!((d.max_length_mm - expected * TAU * rho).abs() < 1e-9);
    assert!(d.max_angle < 1e-12);
    // A radial line keeps its length and its angle.
    let radial = Shape::from_elements([Element::segment(DVec2::ZERO, DVec2::new(200.0, 0.0))]);
    let d = place(&radial, &s, FLEXIBLE, Sampling::default())
        .unwrap()
        .distortion
        .unwrap();
    assert!(d.max_length < 1e-12 && d.max_angle < 1e-12, "{d:?}");
    // A line across the meridians, x = 60, y from 0 to 80: the angle with the meridian changes
    // as tan ψ' = (sin α / α) tan ψ.
    let (x, h) = (60.0, 80.0);
    let across = Shape::from_elements([Element::segment(DVec2::new(x, 0.0), DVec2::new(x, h))]);
    let d = place(&across, &s, FLEXIBLE, Sampling::default())
        .unwrap()
        .distortion
        .unwrap();
    let worst = (0..=10_000)
        .map(|i| {
            let y = h * i as f64 / 10_000.0;
            let rho = (x * x + y * y).sqrt();
            let k = (rho / radius).sin() / (rho / radius);
            let flat = x.atan2(y);
            ((k * x).atan2(y) - flat).abs()
        })
        .fold(0.0, f64::max);
    assert!(worst > 1e-3);
    assert!(
        ((d.max_angle - worst) / worst).abs() < 1e-3,
        "{} {worst}",
        d.max_angle
    );
    assert!(d.max_length > 0.0 && d.mean_angle > 0.0 && d.mean_angle < d.max_angle);
}

#[test]
fn the_dome_closes_by_rope_and_by_compass() {
    let radius = 300.0;
    for tool in [Tool::Rope, Tool::Compass] {
        let case = buruciye_dome(radius, tool).unwrap();
        assert_eq!(case.centres.len(), 10);
        assert!(case.closure_mm < 1e-9 * radius, "{}", case.closure_mm);
        // As written (decagon circle R/2) the ten circles fall well short of a whole turn.
        assert!(
            case.text_turn < 305.0 && case.text_turn > 295.0,
            "{}",
            case.text_turn
        );
        let step = match tool {
            Tool::Rope => 0.25,
            _ => 2.0 * (1.0f64 / 8.0).asin(),
        };
        let closing = ((1.0 - step.cos()) / (1.0 - (PI / 5.0).cos()))
            .sqrt()
            .asin();
        assert!(
            (case.decagon_angle - closing).abs() < 1e-9,
            "{}",
            case.decagon_angle
        );
        // Neighbouring centres are one pentagon circle apart, as the tool measures.
        let s = case.placement.surface.clone();
        for k in 0..10 {
            let (a, b) = (case.centres[k], case.centres[(k + 1) % 10]);
            let c = SurfaceCircle::new(a, case.pentagon_radius, case.circles[0].reach);
            assert!((c.measure(&s, b) - case.pentagon_radius).abs() < 1e-9 * radius);
        }
        // Everything is on the dome.
        for c in &case.placement.curves {
            for x in &c.points {
                assert!((x.length() - radius).abs() < 1e-9 * radius && x.z > 0.0);
            }
        }
    }
    let rope = buruciye_dome(radius, Tool::Rope).unwrap();
    assert!((rope.text_turn - 301.46).abs() < 0.01, "{}", rope.text_turn);
}

#[test]
fn samples_are_within_the_chord_tolerance() {
    let radius = 300.0;
    let s: Surface = Hemisphere { radius }.into();
    let layout = Shape::from_elements([
        Element::circle(DVec2::new(80.0, 40.0), 120.0),
        Element::segment(DVec2::new(-300.0, -100.0), DVec2::new(250.0, 200.0)),
    ]);
    let size = {
        let b = layout.bounds();
        (b.hi - b.lo).length()
    };
    let coarse = place(&layout, &s, FLEXIBLE, Sampling::default()).unwrap();
    let fine = place(&layout, &s, FLEXIBLE, Sampling { rel: 1e-7 }).unwrap();
    for (c, f) in coarse.curves.iter().zip(&fine.curves) {
        for x in &f.points {
            let d = c
                .points
                .windows(2)
                .map(|w| {
                    let v = w[1] - w[0];
                    let t = ((*x - w[0]).dot(v) / v.length_squared()).clamp(0.0, 1.0);
                    (*x - (w[0] + t * v)).length()
                })
                .fold(f64::INFINITY, f64::min);
            assert!(d < 1e-3 * size, "{d} > {}", 1e-3 * size);
        }
    }
}

#[test]
fn a_strip_longer_than_the_proud_part_does_not_fit() {
    let radius = 150.0;
    let engaged = Cylinder {
        radius,
        height: 600.0,
        proud: 0.75,
    };
    let strip = column_strip(radius, 600.0, TAU * radius / 6.0);
    let e = place(&strip, &engaged.clone().into(), PAPER, Sampling::default()).unwrap_err();
    assert_eq!(e.code, "mgr::place::does-not-fit");
    let excess = 0.25 * TAU * radius;
    assert!(
        e.message.contains(&format!("by {excess:.1} mm (90.0°)")),
        "{}",
        e.message
    );
    // A free-standing column takes the whole strip; a longer one wraps past itself.
    let free = Cylinder {
        proud: 1.0,
        ..engaged
    };
    assert!(place(&strip, &free.into(), PAPER, Sampling::default()).is_ok());
    let long = Shape::from_elements([Element::segment(
        DVec2::new(-500.0, 10.0),
        DVec2::new(500.0, 10.0),
    )]);
    let e = place(&long, &column(radius, 1.0), PAPER, Sampling::default()).unwrap_err();
    assert_eq!(e.code, "mgr::place::does-not-fit");
    assert!(
        e.message.contains("wraps past itself by 57.5 mm (22.0°)"),
        "{}",
        e.message
    );
}

#[test]
fn each_diagnostic_fires_with_its_code() {
    let dome: Surface = Hemisphere { radius: 300.0 }.into();
    let circle = |c: DVec2, r: f64| Shape::from_elements([Element::circle(c, r)]);
    let code = |r: Result<Placement, mgr::diag::Diagnostic>| r.unwrap_err();

    // A rope longer than a quarter great circle from the top.
    let e = code(place(
        &circle(DVec2::ZERO, 500.0),
        &dome,
        Tool::Rope,
        Sampling::default(),
    ));
    assert_eq!(e.code, "mgr::place::rope-too-long");
    assert!(
        e.help.as_deref().unwrap_or("").contains("471.2 mm"),
        "{:?}",
        e.help
    );
    // From a centre 100 mm down the dome the limit is shorter.
    let e = code(place(
        &circle(DVec2::new(100.0, 0.0), 400.0),
        &dome,
        Tool::Rope,
        Sampling::default(),
    ));
    assert!(
        e.help.as_deref().unwrap_or("").contains("371.2 mm"),
        "{:?}",
        e.help
    );
    // A rope that would slip round a free-standing column.
    let e = code(place(
        &circle(DVec2::new(0.0, 200.0), 350.0),
        &column(100.0, 1.0),
        Tool::Rope,
        Sampling::default(),
    ));
    assert_eq!(e.code, "mgr::place::rope-too-long");

    let e = code(place(
        &circle(DVec2::ZERO, 50.0),
        &dome,
        PAPER,
        Sampling::default(),
    ));
    assert_eq!(e.code, "mgr::place::not-developable");
    assert!(place(
        &circle(DVec2::ZERO, 50.0),
        &dome,
        FLEXIBLE,
        Sampling::default()
    )
    .is_ok());

    let e = code(place(
        &circle(DVec2::ZERO, 700.0),
        &dome,
        Tool::Compass,
        Sampling::default(),
    ));
    assert_eq!(e.code, "mgr::place::compass-too-wide");
    let e = code(place(
        &circle(DVec2::new(300.0, 0.0), 250.0),
        &dome,
        Tool::Compass,
        Sampling::default(),
    ));
    assert_eq!(e.code, "mgr::place::does-not-fit");

    let tile: Surface = Archstone::square(400.0).into();
    let e = code(place(
        &circle(DVec2::new(0.0, 200.0), 250.0),
        &tile,
        Tool::Compass,
        Sampling::default(),
    ));
    assert_eq!(e.code, "mgr::place::does-not-fit");
    assert!(e.message.contains("50.0 mm outside"), "{}", e.message);

    let squinch: Surface = Squinch {
        width: 800.0,
        flat: 300.0,
        curve: 200.0,
    }
    .into();
    let e = code(place(
        &circle(DVec2::new(350.0, 200.0), 100.0),
        &squinch,
        PAPER,
        Sampling::default(),
    ));
    assert_eq!(e.code, "mgr::place::does-not-fit");

    let bad: Surface = Cylinder {
        radius: -1.0,
        height: 10.0,
        proud: 1.0,
    }
    .into();
    let e = code(place(
        &circle(DVec2::ZERO, 1.0),
        &bad,
        PAPER,
        Sampling::default(),
    ));
    assert_eq!(e.code, "mgr::place::bad-surface");
    let bad: Surface = Archstone {
        outline: vec![DVec2::ZERO, DVec2::X],
        plane: Default::default(),
    }
    .into();
    assert_eq!(
        code(place(
            &circle(DVec2::ZERO, 1.0),
            &bad,
            PAPER,
            Sampling::default()
        ))
        .code,
        "mgr::place::bad-surface"
    );
    let e = code(place(
        &circle(DVec2::new(0.0, 200.0), 10.0),
        &column(100.0, 1.0),
        PAPER,
        Sampling { rel: 0.0 },
    ));
    assert_eq!(e.code, "mgr::place::sampling");
    assert!(mgr::place::Squinch::from_plan(1.0, 1.0, FRAC_PI_2, 0.1).is_err());
}

#[test]
fn odd_inputs_are_diagnostics_not_panics() {
    let surfaces: Vec<Surface> = vec![
        column(100.0, 0.5),
        Hemisphere { radius: 300.0 }.into(),
        Squinch {
            width: 800.0,
            flat: 0.0,
            curve: 200.0,
        }
        .into(),
        Archstone::crown(300.0, 380.0, 340.0).into(),
    ];
    let layouts = [
        Shape::empty(),
        Shape::from_elements([Element::point(DVec2::new(1.0, 2.0))]),
        Shape::from_elements([Element::circle(DVec2::new(1e9, 0.0), 1e9)]),
        Shape::from_elements([Element::segment(
            DVec2::new(-1e6, 0.0),
            DVec2::new(1e6, 5.0),
        )]),
        Shape::from_elements([Element::circle(DVec2::new(0.0, 100.0), 1e-9)]),
    ];
    for s in &surfaces {
        for l in &layouts {
            for tool in [PAPER, FLEXIBLE, Tool::Rope, Tool::Compass] {
                let _ = place(l, s, tool, Sampling::default());
            }
        }
    }
    let nan = Surface::Hemisphere(Hemisphere { radius: f64::NAN });
    assert!(buruciye_dome(f64::NAN, Tool::Rope).is_err());
    assert!(place(&layouts[1], &nan, Tool::Rope, Sampling::default()).is_err());
    assert!(mama_hatun_column(100.0, 400.0, 1.5, 6).is_err());
    assert!(mahperi_crown(400.0, 300.0, 340.0).is_err());
    assert!(mama_hatun_column(1.0, 1e12, 1.0, 6).is_err());
    assert!(column_strip(100.0, 400.0, 0.0).is_empty());
    assert!(column_strip(1.0, 1e12, 1e-6).is_empty());
}

fn tiny() -> Placement {
    let s = column(100.0, 1.0);
    let layout = Shape::from_elements([
        Element::segment(DVec2::new(0.0, 10.0), DVec2::new(60.0, 90.0)),
        Element::labelled(Geometry::Point(DVec2::new(-20.0, 50.0)), "x"),
    ]);
    place(&layout, &s, PAPER, Sampling { rel: 1e-2 }).unwrap()
}

#[test]
fn obj_of_a_tiny_case() {
    insta::assert_snapshot!(obj(&tiny()));
}

fn header_size(png: &[u8]) -> (u32, u32) {
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&png[16..20]), be(&png[20..24]))
}

#[test]
fn pictures_decode_at_their_size_and_repeat() {
    let col = mama_hatun_column(150.0, 600.0, 0.75, 6).unwrap();
    let dome = buruciye_dome(300.0, Tool::Rope).unwrap();
    let squinch = mama_hatun_squinch().unwrap();
    for p in [&col.placement, &dome.placement, &squinch.rope, &tiny()] {
        let view = View::for_surface(&p.surface, 400);
        let bytes = png(p, &view).unwrap();
        let pm = tiny_skia::Pixmap::decode_png(&bytes).unwrap();
        assert_eq!(pm.width().max(pm.height()), 400);
        assert_eq!(header_size(&bytes), (pm.width(), pm.height()));
        assert_eq!(bytes, png(p, &view).unwrap(), "same bytes");
        // Something dark was drawn (near-side curves) and something light (mesh, far side).
        let px = pm.pixels();
        assert!(px.iter().any(|c| c.red() < 80));
        assert!(px.iter().any(|c| c.red() > 150 && c.red() < 250));
    }
    let e = png(&tiny(), &View::for_surface(&column(1.0, 1.0), 0)).unwrap_err();
    assert_eq!(e.code, "mgr::render::size");
}
