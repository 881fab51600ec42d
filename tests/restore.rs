//! Restoration round trips: a known program is simulated into a height map, restored, and the
//! restored program simulated again. The oracle is the program the test started from: its
//! surface (RMS within the resolution), its tools (kind exact, diameter within a column, angle
//! within 2°) and its layout (every point of each within the tolerance of the other). Bad
//! surfaces are diagnostics with a code and exit status 1.

use crate::common;

use std::f64::consts::TAU;

use glam::{DVec2, DVec3};
use mgr::eval::Value;
use mgr::making::Making;
use mgr::restore::input::HeightMap;
use mgr::restore::tools::ToolFit;
use mgr::restore::Restoration;
use mgr::shape::{Geometry, Shape};
use mgr::stone::sim::{simulate, SimOptions};
use mgr::stone::Stone;
use mgr::toolpath::ir::{Move, ToolKind, Toolpath};

const MEMORY: u64 = 1 << 30;

/// The program's `layout` and `job` emits.
fn original(src: &str) -> (Shape, Toolpath) {
    let (layout, job) = emits(&common::program::ok(src), "job", Some("layout"), None);
    (layout.expect("the program emits its layout"), job)
}

/// A run's job named `job` (only the blocks of phase `phase` when given) and its shape named
/// `layout`.
fn emits(
    out: &mgr::eval::Outcome,
    job: &str,
    layout: Option<&str>,
    phase: Option<u32>,
) -> (Option<Shape>, Toolpath) {
    let mut found = (None, None);
    for e in &out.emits {
        match &e.value {
            Value::Shape(s) if Some(&e.name[..]) == layout => found.0 = Some(Shape::clone(s)),
            Value::Making(m) if e.name == job => {
                if let Making::Job(tp, _) = m.as_ref() {
                    let mut tp = tp.clone();
                    if let Some(p) = phase {
                        tp.blocks.retain(|b| b.phase == p);
                    }
                    found.1 = Some(tp);
                }
            }
            _ => {}
        }
    }
    (
        found.0,
        found.1.unwrap_or_else(|| panic!("the run emits {job}")),
    )
}

/// The surface a job carves, at `res`.
fn carved(job: &Toolpath, res: f64) -> HeightMap {
    let mut stone = Stone::new(&job.stock, res, MEMORY).expect("a stone");
    simulate(&mut stone, job, &SimOptions::quiet()).expect("the job simulates");
    HeightMap::of_stone(&stone, "MDF")
}

/// The surface the restored program carves, simulated here from its text.
fn remade(r: &Restoration) -> Vec<f32> {
    let job = mgr::eval::restored::job_of(&r.program).expect("the restored program makes a job");
    carved(&job, r.seen.res).z
}

fn rms_against(seen: &HeightMap, z: &[f32]) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for (a, b) in seen.z.iter().zip(z) {
        if a.is_finite() {
            s += ((a - b) as f64).powi(2);
            n += 1;
        }
    }
    (s / n as f64).sqrt()
}

/// Points along each element, about every `step` mm.
fn samples(shape: &Shape, step: f64) -> Vec<DVec2> {
    let mut out = Vec::new();
    for e in shape.elements() {
        match e.geometry {
            Geometry::Segment { a, b } => {
                let n = ((b - a).length() / step).ceil().max(1.0) as usize;
                out.extend((0..=n).map(|k| a.lerp(b, k as f64 / n as f64)));
            }
            Geometry::Circle { center, radius } => {
                let n = (TAU * radius / step).ceil().max(8.0) as usize;
                out.extend((0..n).map(|k| {
                    let t = TAU * k as f64 / n as f64;
                    center + radius * DVec2::new(t.cos(), t.sin())
                }));
            }
            Geometry::Arc {
                center,
                radius,
                start,
                end,
            } => {
                let sweep = (end - start).rem_euclid(TAU);
                let n = (sweep * radius / step).ceil().max(2.0) as usize;
                out.extend((0..=n).map(|k| {
                    let t = start + sweep * k as f64 / n as f64;
                    center + radius * DVec2::new(t.cos(), t.sin())
                }));
            }
            Geometry::Point(p) => out.push(p),
        }
    }
    out
}

/// The distance from `p` to the nearest element of `shape`.
fn distance(shape: &Shape, p: DVec2) -> f64 {
    let mut best = f64::INFINITY;
    for e in shape.elements() {
        let d = match e.geometry {
            Geometry::Segment { a, b } => {
                let t = ((p - a).dot(b - a) / (b - a).length_squared()).clamp(0.0, 1.0);
                (a.lerp(b, t) - p).length()
            }
            Geometry::Circle { center, radius } => ((p - center).length() - radius).abs(),
            Geometry::Arc {
                center,
                radius,
                start,
                end,
            } => {
                let sweep = (end - start).rem_euclid(TAU);
                let q = p - center;
                let t = (q.y.atan2(q.x) - start).rem_euclid(TAU);
                if t <= sweep {
                    (q.length() - radius).abs()
                } else {
                    let at = |a: f64| center + radius * DVec2::new(a.cos(), a.sin());
                    (at(start) - p).length().min((at(end) - p).length())
                }
            }
            Geometry::Point(q) => (q - p).length(),
        };
        best = best.min(d);
    }
    best
}

/// The largest distance from a point of `a` to `b`.
fn one_way(a: &Shape, b: &Shape) -> f64 {
    samples(a, 0.5)
        .into_iter()
        .map(|p| distance(b, p))
        .fold(0.0, f64::max)
}

/// Whether the cut along `p` left no mark: moves of the job pass over `p` (within half a
/// column) and the surface there lies deeper than every one of them by more than 0.1 mm. A
/// later, shallower cut across an earlier, deeper groove takes nothing there, so no reading of
/// the surface can see that part of its line.
fn hidden(job: &Toolpath, surface: &HeightMap, p: DVec2) -> bool {
    let near = 0.5 * surface.res;
    let mut deepest = f64::INFINITY;
    for block in &job.blocks {
        let mut at: Option<DVec3> = None;
        for m in &block.moves {
            let to = m.end();
            if let (Some(from), Move::Linear(_)) = (at, m) {
                let (a, b) = (from.truncate(), to.truncate());
                let l2 = (b - a).length_squared();
                let t = if l2 > 0.0 {
                    ((p - a).dot(b - a) / l2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                if (a.lerp(b, t) - p).length() <= near {
                    deepest = deepest.min(from.z + (to.z - from.z) * t);
                }
            }
            if let (Some(from), Move::Arc { center, ccw, .. }) = (at, m) {
                let (qa, qb, q) = (
                    from.truncate() - *center,
                    to.truncate() - *center,
                    p - *center,
                );
                let ang = |v: DVec2| v.y.atan2(v.x);
                let sense = if *ccw { 1.0 } else { -1.0 };
                let mut sweep = (sense * (ang(qb) - ang(qa))).rem_euclid(TAU);
                if sweep == 0.0 {
                    sweep = TAU;
                }
                let t = (sense * (ang(q) - ang(qa))).rem_euclid(TAU);
                if t <= sweep && (q.length() - qa.length()).abs() <= near {
                    deepest = deepest.min(from.z + (to.z - from.z) * t / sweep);
                }
            }
            at = Some(to);
        }
    }
    deepest.is_finite() && surface.z_at(p) < deepest - 0.1
}

/// The largest distance from a point of `layout` whose cut left a mark (see [`hidden`]) to
/// `back`.
fn one_way_seen(layout: &Shape, back: &Shape, job: &Toolpath, surface: &HeightMap) -> f64 {
    samples(layout, 0.5)
        .into_iter()
        .filter(|&p| !hidden(job, surface, p))
        .map(|p| distance(back, p))
        .fold(0.0, f64::max)
}

/// The restored tools against the job's: kind exact, diameter within a column, angle within 2°.
fn assert_tools(job: &Toolpath, r: &Restoration, report: &str) {
    let res = r.seen.res;
    // The tools the job's blocks use (a job cut down to some phases keeps its whole table).
    let used: Vec<_> = (0..job.tools.len())
        .filter(|i| job.blocks.iter().any(|b| b.tool == *i))
        .map(|i| job.tools[i].clone())
        .collect();
    let mut found: Vec<ToolFit> = r.groups.iter().map(|g| g.tool).collect();
    found.dedup();
    assert_eq!(found.len(), used.len(), "one tool per original: {found:?}");
    for t in &used {
        let hit = found.iter().any(|f| match (t.kind, *f) {
            (ToolKind::Flat, ToolFit::Flat { diameter }) => (diameter - t.diameter).abs() <= res,
            (ToolKind::Ball, ToolFit::Ball { radius }) => (2.0 * radius - t.diameter).abs() <= res,
            (ToolKind::V { angle, .. }, ToolFit::V { angle: a }) => {
                (a - angle).abs().to_degrees() <= 2.0
            }
            _ => false,
        });
        assert!(hit, "the original {t:?} is not among {found:?}\n{report}");
    }
}

/// The whole round trip: restore the job's surface; the remade surface, tools and layout
/// against the original's.
fn round_trip(src: &str, res: f64, tol: f64) -> Restoration {
    damaged_round_trip(src, res, tol, |_| {})
}

/// The round trip of a surface damaged by `damage` (noise, missing parts): the remade stone is
/// compared with the undamaged one, missing parts included.
fn damaged_round_trip(
    src: &str,
    res: f64,
    tol: f64,
    damage: impl Fn(&mut HeightMap),
) -> Restoration {
    restored_round_trip(&original(src), res, tol, damage)
}

/// The round trip of a layout and the job that carves it: the job's surface damaged by
/// `damage` and restored; the remade stone within the resolution of the undamaged one, the
/// tools the job's, the layout the drawn one both ways within `tol` (where the drawn one left a mark:
/// see [`hidden`]).
fn restored_round_trip(
    (layout, job): &(Shape, Toolpath),
    res: f64,
    tol: f64,
    damage: impl Fn(&mut HeightMap),
) -> Restoration {
    let clean = carved(job, res);
    let mut seen = clean.clone();
    damage(&mut seen);
    let r = mgr::eval::restored::restore(seen, "a test surface", MEMORY).expect("restores");
    let report = mgr::restore::report::text(&r);
    let rms = rms_against(&clean, &remade(&r));
    assert!(
        rms <= res,
        "RMS {rms} mm above the resolution {res} mm\n{report}{}",
        r.program
    );
    assert_tools(job, &r, &report);
    let back = r.layout();
    let (to, from) = (
        one_way_seen(layout, &back, job, &clean),
        one_way(&back, layout),
    );
    assert!(
        to <= tol,
        "an original line is {to} mm from the restored layout\n{report}"
    );
    assert!(
        from <= tol,
        "a restored line is {from} mm from the original layout\n{report}{}",
        r.program
    );
    // The figures BENCHMARKS.md gives (`--nocapture` shows them).
    println!(
        "round trip: noise {:.3} mm, missing {:.1} %: RMS {rms:.4} mm, layout {to:.3} / {from:.3} mm, {} simulation(s), tools {:?}",
        r.noise,
        100.0 * r.seen.missing_fraction(),
        r.simulations,
        r.groups.iter().map(|g| g.tool).collect::<Vec<_>>()
    );
    r
}

const V_GRID: &str = r#"
let layout = grid((50, 50), 20mm, 6)
let stone = block(100mm, 100mm, 10mm, "MDF")
let job = carve(stone, [phase(1, "V-engrave the grid", [engrave(layout, vbit(60deg, 6mm), 3mm)])])
emit layout as "layout"
emit job as "job"
"#;

#[test]
fn a_v_engraved_grid_comes_back_as_its_grid_and_bit() {
    let r = round_trip(V_GRID, 0.25, 0.5);
    let g = r.groups[0].grid.expect("a circular grid");
    assert_eq!(g.n, 6);
    assert!((g.radius - 20.0).abs() <= 0.25, "radius {}", g.radius);
    assert!((g.centre - DVec2::new(50.0, 50.0)).length() <= 0.25);
    assert!((r.groups[0].depth - 3.0).abs() <= 0.25);
    insta::assert_snapshot!("v_grid_report", mgr::restore::report::text(&r));
    insta::assert_snapshot!("v_grid_program", r.program);
}

const FLAT_SQUARES: &str = r#"
let outer = polygon([point(10, 10), point(50, 10), point(50, 50), point(10, 50)])
let inner = polygon([point(20, 20), point(40, 20), point(40, 40), point(20, 40)])
let layout = outer + inner
let stone = block(60mm, 60mm, 10mm, "MDF")
let job = carve(stone, [phase(1, "engrave the squares", [engrave(layout, flat(3mm), 2mm)])])
emit layout as "layout"
emit job as "job"
"#;

#[test]
fn squares_engraved_with_a_flat_mill_come_back_with_its_diameter() {
    let r = round_trip(FLAT_SQUARES, 0.25, 0.5);
    assert!((r.groups[0].depth - 2.0).abs() <= 0.25);
}

const BALL_LINES: &str = r#"
let layout = segment(point(10, 15), point(50, 15)) + segment(point(10, 45), point(50, 30)) +
    arc(point(30, 30), 12mm, 200deg, 340deg)
let stone = block(60mm, 60mm, 10mm, "MDF")
let job = carve(stone, [phase(1, "engrave the lines", [engrave(layout, ball(4mm), 1.5mm)])])
emit layout as "layout"
emit job as "job"
"#;

#[test]
fn lines_and_an_arc_engraved_with_a_ball_come_back_with_its_radius() {
    let r = round_trip(BALL_LINES, 0.25, 0.5);
    assert!((r.groups[0].depth - 1.5).abs() <= 0.25);
}

const FLAT_HEXAGON: &str = r#"
let layout = polygon([
    point(50, 30), point(40, 47.3205), point(20, 47.3205),
    point(10, 30), point(20, 12.6795), point(40, 12.6795),
])
let stone = block(60mm, 60mm, 10mm, "MDF")
let job = carve(stone, [phase(1, "engrave the hexagon", [engrave(layout, flat(6mm), 2mm)])])
emit layout as "layout"
emit job as "job"
"#;

/// At a hexagon's corner the floor of one side runs on inside the next for 3/sin 60° mm, not
/// the 3 mm a line's end is pulled back by: the sides' ends are put on the corners (read
/// without, they stand 0.4 mm off the hexagon).
#[test]
fn a_flat_hexagon_comes_back_with_its_corners() {
    let (layout, _) = original(FLAT_HEXAGON);
    let r = round_trip(FLAT_HEXAGON, 0.25, 0.5);
    let from = one_way(&r.layout(), &layout);
    assert!(
        from <= 0.2,
        "a restored side's end is {from} mm off the hexagon\n{}",
        r.program
    );
}

/// A seeded generator (SplitMix64) of normal deviates (Box–Muller).
struct Gauss(u64);

impl Gauss {
    fn uniform(&mut self) -> f64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn normal(&mut self) -> f64 {
        let (u, v) = (self.uniform().max(1e-300), self.uniform());
        (-2.0 * u.ln()).sqrt() * (TAU * v).cos()
    }
}

/// Gaussian noise of σ on every column.
fn noise(sigma: f64) -> impl Fn(&mut HeightMap) {
    move |hm| {
        let mut g = Gauss(23);
        for z in hm.z.iter_mut() {
            *z += (sigma * g.normal()) as f32;
        }
    }
}

/// A round blob of the surface missing (NaN): `share` of the columns, about `at`.
fn blob(at: DVec2, share: f64) -> impl Fn(&mut HeightMap) {
    move |hm| {
        let r = (share * hm.width() * hm.depth() / std::f64::consts::PI).sqrt();
        for iy in 0..hm.ny {
            for ix in 0..hm.nx {
                if (hm.center(ix, iy) - at).length() < r {
                    let i = hm.index(ix, iy);
                    hm.z[i] = f32::NAN;
                }
            }
        }
    }
}

#[test]
fn a_noisy_v_grid_comes_back() {
    let r = damaged_round_trip(V_GRID, 0.25, 0.5, noise(0.05));
    assert!((r.noise - 0.05).abs() < 0.02, "noise read as {}", r.noise);
    let g = r.groups[0]
        .grid
        .expect("the noisy grid snapped to a circular grid");
    assert_eq!(g.n, 6);
    assert!((g.radius - 20.0).abs() <= 0.25, "radius {}", g.radius);
}

/// A height map from another program may name no material of mgr's table (`mgr sim` writes
/// "unnamed material"): the restored block has none, and its program still runs.
#[test]
fn a_surface_of_no_known_material_is_restored_on_a_plain_block() {
    let (_, job) = original(V_GRID);
    let mut seen = carved(&job, 0.5);
    seen.material = "unnamed material".into();
    let r = mgr::eval::restored::restore(seen, "a test surface", MEMORY).expect("restores");
    assert!(
        r.program
            .contains("let stone = block(100mm, 100mm, 10mm)\n"),
        "{}",
        r.program
    );
    assert!(r.program.contains("\"unnamed material\""), "{}", r.program);
}

/// Carving rule 9 (§4.3, §5.1): a triangle and a line across it engraved at m = 2.5 mm on both
/// sides with a 2 mm flat end mill; the inner passes meet short of the corners, the outer ones
/// turn round them.
const AT_DISTANCE: &str = r#"
let triangle = polygon([point(12, 12), point(58, 12), point(35, 52)])
let layout = triangle + segment(point(6, 30), point(64, 30))
let stone = block(70mm, 64mm, 10mm, "MDF")
let job = carve(stone, [phase(1, "engrave at m", [engrave(layout, flat(2mm), 1mm, distance: 2.5mm)])])
emit layout as "layout"
emit job as "job"
"#;

/// The passes are read back as the drawing's lines and their distance, not as four lines more.
fn assert_lines_at_distance(r: &Restoration) {
    let g = &r.groups[0];
    assert!((g.distance - 2.5).abs() <= 0.1, "m read as {}", g.distance);
    assert_eq!(
        g.paired.len(),
        4,
        "the triangle's sides and the line: {:?}",
        g.paired
    );
    assert!(g.pieces.is_empty(), "no pass left over: {:?}", g.pieces);
}

#[test]
fn passes_at_a_distance_come_back_as_their_lines() {
    let r = round_trip(AT_DISTANCE, 0.25, 0.5);
    assert_lines_at_distance(&r);
    insta::assert_snapshot!("at_distance_program", r.program);
}

#[test]
fn noisy_passes_at_a_distance_come_back_as_their_lines() {
    let r = damaged_round_trip(AT_DISTANCE, 0.25, 0.5, noise(0.05));
    assert_lines_at_distance(&r);
}

#[test]
fn a_v_grid_with_a_fifth_missing_is_completed_by_its_symmetry() {
    let r = damaged_round_trip(V_GRID, 0.25, 0.5, blob(DVec2::new(70.0, 35.0), 0.2));
    assert!((r.seen.missing_fraction() - 0.2).abs() < 0.01);
    assert_eq!(r.symmetry.map(|s| s.n), Some(6));
    insta::assert_snapshot!("v_grid_masked_report", mgr::restore::report::text(&r));
}

#[test]
fn a_noisy_v_grid_with_a_fifth_missing_comes_back() {
    damaged_round_trip(V_GRID, 0.25, 0.5, |hm| {
        noise(0.05)(hm);
        blob(DVec2::new(30.0, 70.0), 0.2)(hm);
    });
}

/// The two-tool making of the first workshop (thesis §5.2; its tools and depths), small: a
/// 10 mm flat mill engraves a frame of lines whose crossings leave an island, then a 2 mm one
/// cuts across the island's top, each line ending inside the frame's grooves. The island's
/// lines are short beside the wide grooves: read with the wide grooves' half width, their
/// profiles were all kept off as if near a crossing and the 2 mm phase was lost.
const TWO_TOOLS: &str = r#"
let frame = segment(point(20, 15), point(20, 65)) + segment(point(50, 15), point(50, 65)) +
    segment(point(15, 20), point(55, 20)) + segment(point(15, 60), point(55, 60))
let across = segment(point(18, 40), point(52, 40)) + segment(point(35, 18), point(35, 62))
let stone = block(70mm, 80mm, 10mm, "MDF")
let job = carve(stone, [
    phase(1, "engrave the frame", [engrave(frame, flat(10mm), 6mm)]),
    phase(2, "cut across the island", [engrave(across, flat(2mm), 3mm)]),
])
emit frame + across as "layout"
emit job as "job"
"#;

/// The restored stone at 0.5 mm: RMS within the resolution, both tools, and every restored
/// line on the original layout (the thin lines' ends inside the frame's grooves are not on the
/// surface, so the other way does not hold).
#[test]
fn a_thin_tool_across_a_wide_ones_islands_comes_back() {
    let res = 0.5;
    let (layout, job) = original(TWO_TOOLS);
    let seen = carved(&job, res);
    let r = mgr::eval::restored::restore(seen.clone(), "a test surface", MEMORY).expect("restores");
    let report = mgr::restore::report::text(&r);
    let rms = rms_against(&seen, &remade(&r));
    assert!(rms <= res, "RMS {rms} mm\n{report}{}", r.program);
    assert_tools(&job, &r, "");
    let from = one_way(&r.layout(), &layout);
    assert!(
        from <= 0.5,
        "a restored line is {from} mm from the original layout\n{report}"
    );
    let depths: Vec<f64> = r.groups.iter().map(|g| g.depth).collect();
    assert!(
        (depths[0] - 6.0).abs() <= 0.25 && (depths[1] - 3.0).abs() <= 0.25,
        "{depths:?}"
    );
}

/// Three phases: the two-tool making and, apart, a ring engraved with a third tool that meets
/// neither.
const THREE_PHASES: &str = r#"
let frame = segment(point(10, 5), point(10, 55)) + segment(point(40, 5), point(40, 55)) +
    segment(point(5, 10), point(45, 10)) + segment(point(5, 50), point(45, 50))
let across = segment(point(8, 30), point(42, 30)) + segment(point(25, 8), point(25, 52))
let ring = circle(point(70, 30), 12mm)
let stone = block(90mm, 60mm, 10mm, "MDF")
let job = carve(stone, [
    phase(1, "engrave the frame", [engrave(frame, flat(6mm), 4mm)]),
    phase(2, "cut across the island", [engrave(across, flat(2mm), 2mm)]),
    phase(3, "engrave the ring", [engrave(ring, flat(4mm), 1mm)]),
])
emit frame as "phase-1"
emit across as "phase-2"
emit ring as "phase-3"
emit job as "job"
"#;

/// The report's section on the cut order.
fn order_section(report: &str) -> String {
    report
        .lines()
        .skip_while(|l| !l.starts_with("cut order:"))
        .take_while(|l| !l.starts_with("refinement:"))
        .map(|l| format!("{l}\n"))
        .collect()
}

/// The order read from crossings against the program's own: an edge from each earlier phase to
/// each later one whose layout meets it, none between phases that never meet.
#[test]
fn the_cut_order_is_read_from_crossings_and_the_rest_is_free() {
    let res = 0.5;
    let out = common::program::ok(THREE_PHASES);
    let shape = |name: &str| {
        out.emits
            .iter()
            .find_map(|e| match (&e.value, e.name == name) {
                (Value::Shape(s), true) => Some(Shape::clone(s)),
                _ => None,
            })
            .expect("the phase's layout")
    };
    let phases = [shape("phase-1"), shape("phase-2"), shape("phase-3")];
    let job = out
        .emits
        .iter()
        .find_map(|e| match &e.value {
            Value::Making(m) => match m.as_ref() {
                Making::Job(tp, _) => Some(tp.clone()),
                _ => None,
            },
            _ => None,
        })
        .expect("the job");
    // The oracle: the program's phases, in its order; two meet where a point of one's centre
    // lines lies on the other's.
    let meets = |a: &Shape, b: &Shape| samples(a, 0.25).iter().any(|&p| distance(b, p) < 0.2);
    let mut expected = Vec::new();
    for p in 0..3 {
        for q in p + 1..3 {
            if meets(&phases[p], &phases[q]) {
                expected.push((p as u32 + 1, q as u32 + 1));
            }
        }
    }
    assert_eq!(expected, vec![(1, 2)], "the oracle itself");
    let r = mgr::eval::restored::restore(carved(&job, res), "a test surface", MEMORY)
        .expect("restores");
    let report = mgr::restore::report::text(&r);
    // Each restored group is the program's phase of its depth.
    let depth_of = [4.0, 2.0, 1.0];
    let phase_of = |i: usize| {
        let d = r.groups[i].depth;
        (0..3)
            .min_by(|&a, &b| (depth_of[a] - d).abs().total_cmp(&(depth_of[b] - d).abs()))
            .map_or(0, |k| k as u32 + 1)
    };
    assert_eq!(r.groups.len(), 3, "{report}");
    let mut found: Vec<(u32, u32)> = r
        .order
        .edges()
        .into_iter()
        .map(|(a, b)| (phase_of(a), phase_of(b)))
        .collect();
    found.sort();
    assert_eq!(found, expected, "{report}");
    // The order kept: every edge from an earlier phase to a later one.
    for (a, b) in r.order.edges() {
        assert!(r.groups[a].number < r.groups[b].number, "{report}");
    }
    let free = r
        .order
        .pairs
        .iter()
        .filter(|(_, _, k)| *k == mgr::restore::order::Reading::Free)
        .count();
    assert_eq!(free, 2, "{report}");
    assert!(
        r.program.contains("// order read from crossings"),
        "{}",
        r.program
    );
    assert!(r.program.contains("// order free"), "{}", r.program);
    insta::assert_snapshot!("three_phases_order", order_section(&report));
}

/// A scratch folder for one test's files.
fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("restore-{name}"));
    std::fs::create_dir_all(&dir).expect("a scratch folder");
    dir
}

/// An NPY (version 1, little-endian f4, C order) of `nx × ny` values.
fn npy(nx: usize, ny: usize, z: &[f32]) -> Vec<u8> {
    let mut header = format!("{{'descr': '<f4', 'fortran_order': False, 'shape': ({ny}, {nx}), }}");
    while (10 + header.len() + 1) % 64 != 0 {
        header.push(' ');
    }
    header.push('\n');
    let mut out = b"\x93NUMPY\x01\x00".to_vec();
    out.extend((header.len() as u16).to_le_bytes());
    out.extend(header.as_bytes());
    for v in z {
        out.extend(v.to_le_bytes());
    }
    out
}

const SIDECAR: &str = r#"{"resolution": 0.5, "z_bottom": -10}"#;

/// `mgr restore` on a file written into a scratch folder: its exit status and what it printed.
fn restore_file(name: &str, file: &str, bytes: &[u8], sidecar: Option<&str>) -> (i32, String) {
    let dir = scratch(name);
    let path = dir.join(file);
    std::fs::write(&path, bytes).expect("the surface is written");
    if let Some(json) = sidecar {
        std::fs::write(path.with_extension("json"), json).expect("the sidecar is written");
    }
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mgr"))
        .arg("restore")
        .arg(&path)
        .arg("--out")
        .arg(dir.join("out"))
        .output()
        .expect("mgr runs");
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!err.contains("panicked"), "{err}");
    (out.status.code().unwrap_or(-1), err)
}

fn assert_diagnostic(got: (i32, String), code: &str) {
    assert_eq!(got.0, 1, "{}", got.1);
    assert!(got.1.contains(code), "expected {code}:\n{}", got.1);
}

#[test]
fn a_missing_surface_is_a_diagnostic() {
    let dir = scratch("missing");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mgr"))
        .args(["restore", "no-such-surface.npy", "--out"])
        .arg(dir.join("out"))
        .output()
        .expect("mgr runs");
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_diagnostic(
        (out.status.code().unwrap_or(-1), err),
        "mgr::restore::input",
    );
}

#[test]
fn malformed_height_maps_are_diagnostics() {
    let good = npy(16, 16, &[0.0; 256]);
    let cases: &[(&str, &[u8], Option<&str>)] = &[
        ("not-npy", b"not a height map", Some(SIDECAR)),
        ("cut-short", &good[..good.len() - 100], Some(SIDECAR)),
        ("no-sidecar", &good, None),
        ("bad-sidecar", &good, Some("{\"resolution\": \"fine\"}")),
        ("not-json", &good, Some("[[[")),
    ];
    for (name, bytes, sidecar) in cases {
        assert_diagnostic(
            restore_file(name, "surface.npy", bytes, *sidecar),
            "mgr::restore::input",
        );
    }
    assert_diagnostic(
        restore_file("wrong-kind", "surface.png", &good, None),
        "mgr::restore::input",
    );
}

#[test]
fn an_empty_or_flat_surface_is_a_diagnostic() {
    let empty = npy(16, 16, &[f32::NAN; 256]);
    assert_diagnostic(
        restore_file("empty", "surface.npy", &empty, Some(SIDECAR)),
        "mgr::restore::empty",
    );
    let flat = npy(16, 16, &[0.0; 256]);
    assert_diagnostic(
        restore_file("flat", "surface.npy", &flat, Some(SIDECAR)),
        "mgr::restore::no-grooves",
    );
}

/// A binary STL of some triangles.
fn stl(tris: &[[[f32; 3]; 3]]) -> Vec<u8> {
    let mut out = vec![0u8; 80];
    out.extend((tris.len() as u32).to_le_bytes());
    for t in tris {
        out.extend([0u8; 12]);
        for v in t {
            for c in v {
                out.extend(c.to_le_bytes());
            }
        }
        out.extend([0u8; 2]);
    }
    out
}

#[test]
fn a_stl_that_is_not_a_flat_stone_is_a_diagnostic() {
    // A square pyramid 20 mm across and 10 mm high: no flat top.
    let (a, b, c, d, apex) = (
        [0.0, 0.0, 0.0],
        [20.0, 0.0, 0.0],
        [20.0, 20.0, 0.0],
        [0.0, 20.0, 0.0],
        [10.0, 10.0, 10.0],
    );
    let pyramid = stl(&[[a, b, apex], [b, c, apex], [c, d, apex], [d, a, apex]]);
    assert_diagnostic(
        restore_file("pyramid", "surface.stl", &pyramid, None),
        "mgr::restore::not-flat",
    );
    assert_diagnostic(
        restore_file("short-stl", "surface.stl", &pyramid[..100], None),
        "mgr::restore::input",
    );
}

/// `restore` in the language: the V grid simulated, a corner broken off, restored; what it gives
/// back against the program's own layout and tool.
#[test]
fn the_restore_builtin_gives_the_layout_the_tools_and_the_job() {
    let src = format!(
        "{V_GRID}
let carved = simulate(job, resolution: 0.25mm)
let back = restore(carved, missing: region(circle(point(80, 80), 15mm)))
let remade = simulate(back[2], resolution: 0.25mm)
[len(back[1]), abs(depth_at(remade, point(62, 50)) - depth_at(carved, point(62, 50)))]
"
    );
    let out = common::program::ok(&src);
    let (layout, _) = original(V_GRID);
    let Some(Value::List(items)) = out.value else {
        panic!("a list")
    };
    let nums: Vec<f64> = items
        .iter()
        .map(|v| match v {
            Value::Num(n) => n.v,
            _ => f64::NAN,
        })
        .collect();
    assert_eq!(nums[0], 1.0, "one tool");
    assert!(nums[1] <= 0.25, "the remade groove is {} mm off", nums[1]);
    let back = common::program::ok(&format!(
        "{V_GRID}\nrestore(simulate(job, resolution: 0.25mm))[0]"
    ));
    let Some(Value::Shape(s)) = back.value else {
        panic!("a shape")
    };
    assert!(one_way(&layout, &s) <= 0.5 && one_way(&s, &layout) <= 0.5);
}

#[test]
fn the_restore_builtin_reports_bad_surfaces() {
    let bad = |src: &str, code: &str| {
        let out = common::program::run(src);
        assert!(
            out.diagnostics.iter().any(|d| d.code == code),
            "{src}: {:?}",
            out.diagnostics
        );
    };
    bad("restore(3)", "mgr::eval::type-mismatch");
    bad("restore(\"no-such-surface.npy\")", "mgr::restore::input");
    bad(
        &format!("{V_GRID}\nrestore(simulate(job, resolution: 0.5mm), missing: 3)"),
        "mgr::eval::type-mismatch",
    );
}

/// A one-band float TIFF of a height map as a scanner would give it: absolute heights (the top
/// at `top`), the first row the top edge, the column width in the GeoTIFF pixel scale.
fn dem(hm: &HeightMap, top: f32) -> Vec<u8> {
    use tiff::encoder::{colortype::Gray32Float, TiffEncoder};
    let mut rows: Vec<f32> = Vec::with_capacity(hm.z.len());
    for iy in (0..hm.ny).rev() {
        rows.extend(hm.z[iy * hm.nx..(iy + 1) * hm.nx].iter().map(|z| z + top));
    }
    let mut bytes = std::io::Cursor::new(Vec::new());
    let mut enc = TiffEncoder::new(&mut bytes).expect("an encoder");
    let mut image = enc
        .new_image::<Gray32Float>(hm.nx as u32, hm.ny as u32)
        .expect("an image");
    image
        .encoder()
        .write_tag(
            tiff::tags::Tag::ModelPixelScaleTag,
            &[hm.res, hm.res, 0.0][..],
        )
        .expect("the pixel scale");
    image.write_data(&rows).expect("the rows");
    bytes.into_inner()
}

/// A DEM from a scan: absolute heights, a missing blob (NaN), rows from the top edge; read with
/// its own pixel scale (the resolution asked for differs) and restored as the `.npy` would be.
#[test]
fn a_float_tiff_dem_is_restored_as_its_height_map() {
    let (_, job) = original(V_GRID);
    let clean = carved(&job, 0.5);
    let mut seen = clean.clone();
    blob(DVec2::new(70.0, 35.0), 0.1)(&mut seen);
    let dir = scratch("dem");
    let path = dir.join("scan.tif");
    std::fs::write(&path, dem(&seen, 112.5)).expect("the DEM is written");
    let read = mgr::restore::input::read(&path, 0.2).expect("the DEM reads");
    assert_eq!((read.nx, read.ny, read.res), (seen.nx, seen.ny, 0.5));
    for (a, b) in read.z.iter().zip(&seen.z) {
        assert!(
            a.is_nan() == b.is_nan() && (a.is_nan() || (a - b).abs() < 1e-4),
            "{a} {b}"
        );
    }
    let r = mgr::eval::restored::restore(read, "a DEM", MEMORY).expect("restores");
    assert_tools(&job, &r, "");
    assert!(
        r.program.contains("let stone = block(100mm, 100mm,"),
        "{}",
        r.program
    );
    let rms = rms_against(&clean, &remade(&r));
    assert!(
        rms <= 0.5,
        "RMS {rms} mm\n{}{}",
        mgr::restore::report::text(&r),
        r.program
    );
}

#[test]
fn tiffs_that_are_no_dem_are_diagnostics() {
    use tiff::encoder::{colortype::Gray8, TiffEncoder};
    let mut gray = std::io::Cursor::new(Vec::new());
    TiffEncoder::new(&mut gray)
        .and_then(|mut e| e.write_image::<Gray8>(4, 4, &[0u8; 16]))
        .expect("an 8-bit TIFF");
    let gray = gray.into_inner();
    let (_, job) = original(V_GRID);
    let good = dem(&carved(&job, 1.0), 0.0);
    let cases: &[(&str, &[u8])] = &[
        ("tiff-not", b"II*\0 not a tiff at all"),
        ("tiff-short", &good[..good.len() / 2]),
        ("tiff-gray8", &gray),
    ];
    for (name, bytes) in cases {
        assert_diagnostic(
            restore_file(name, "scan.tif", bytes, None),
            "mgr::restore::input",
        );
    }
}

/// A program's job carved at 0.25 mm, a tenth of it broken off in a blob at `at`, restored and
/// completed: the clean surface, the broken one, the restoration and the completion.
fn broken_and_completed(src: &str, at: DVec2) -> (HeightMap, HeightMap, Restoration, Toolpath) {
    let (_, job) = original(src);
    let clean = carved(&job, 0.25);
    let mut seen = clean.clone();
    blob(at, 0.1)(&mut seen);
    let r = mgr::eval::restored::restore(seen.clone(), "a test surface", MEMORY).expect("restores");
    let done = mgr::restore::complete::completion(&r.job, &r.seen, 1.0).expect("a completion");
    (clean, seen, r, done)
}

/// The broken stone with a new piece set in (its missing columns uncut), carved by `done`.
fn patched_by(seen: &HeightMap, done: &Toolpath) -> HeightMap {
    let mut patched = seen.clone();
    for z in patched.z.iter_mut().filter(|z| z.is_nan()) {
        *z = 0.0;
    }
    let mut stone = patched.to_stone(MEMORY).expect("a stone");
    simulate(&mut stone, done, &SimOptions::quiet()).expect("the completion simulates");
    HeightMap::of_stone(&stone, "MDF")
}

/// The completion of a broken stone: on the stone as found with a new piece where it broke
/// (the missing columns uncut), the completion's moves alone carve it to the original; it
/// makes fewer moves than the whole job and leaves the kept stone as it was.
#[test]
fn the_completion_carves_only_the_broken_part_back() {
    let (clean, seen, r, done) = broken_and_completed(V_GRID, DVec2::new(70.0, 35.0));
    let moves = |tp: &Toolpath| tp.blocks.iter().map(|b| b.moves.len()).sum::<usize>();
    // The grid's circles are whole arcs: those that reach the blob are kept whole.
    assert!(
        moves(&done) < moves(&r.job),
        "{} of {} moves",
        moves(&done),
        moves(&r.job)
    );
    let after = patched_by(&seen, &done);
    assert!(
        rms_against(&clean, &after.z) <= 0.25,
        "RMS {}",
        rms_against(&clean, &after.z)
    );
    // The kept stone is not cut again where the completion does not reach.
    let (mut kept, mut moved) = (0, 0);
    for i in 0..seen.z.len() {
        if seen.z[i].is_finite() {
            kept += 1;
            if (after.z[i] - seen.z[i]).abs() > 0.3 {
                moved += 1;
            }
        }
    }
    assert!(
        moved * 100 <= kept,
        "{moved} of {kept} kept columns cut again"
    );
    // Nothing missing, nothing to complete.
    assert!(mgr::restore::complete::completion(&r.job, &clean, 1.0).is_none());
}

/// A flat mill's completion goes down into the new piece the way the job does (a helix or a
/// ramp at the job's angle, which its rule names), never straight down below the stone's top;
/// and it still carves the broken part back.
#[test]
fn a_flat_mills_completion_ramps_into_the_new_piece() {
    let (clean, seen, _, done) = broken_and_completed(FLAT_SQUARES, DVec2::new(45.0, 30.0));
    let rule = &done.blocks[0].rule;
    assert!(rule.contains("entry at"), "{rule}");
    let (mut at, mut entries, mut sloped) = (DVec3::new(0.0, 0.0, done.safe_z), 0, 0);
    for m in done.blocks.iter().flat_map(|b| &b.moves) {
        let to = m.end();
        if let Move::Linear(_) = m {
            let straight_down = (to.truncate() - at.truncate()).length() < 1e-9 && to.z < at.z;
            assert!(
                !(straight_down && to.z < -1e-9),
                "a plunge from {at} to {to} below the top, rule {rule}"
            );
            if straight_down {
                entries += 1;
            } else if to.z < at.z - 1e-9 {
                sloped += 1;
            }
        }
        at = to;
    }
    assert!(
        entries > 0 && sloped >= entries,
        "{entries} entries, {sloped} sloped moves"
    );
    let after = patched_by(&seen, &done);
    let rms = rms_against(&clean, &after.z);
    assert!(rms <= 0.25, "RMS {rms}");
}

/// The simulator in the loop: a restoration whose tool size or distance m is put off by several
/// columns is brought back by fitting against the simulated stone, and the remade stone comes
/// closer; a fit started from the right values changes nothing that matters.
fn retuned(
    src: &str,
    res: f64,
    spoil: impl Fn(&mut mgr::restore::Group),
) -> (
    Restoration,
    Vec<mgr::restore::Group>,
    mgr::restore::tune::Tuned,
) {
    let (_, job) = original(src);
    let seen = carved(&job, res);
    let r = mgr::eval::restored::restore(seen, "a test surface", MEMORY).expect("restores");
    let mut groups = r.groups.clone();
    for g in &mut groups {
        spoil(g);
    }
    let ctx = mgr::restore::tune::Context {
        seen: &r.seen,
        source: "a test surface",
        noise: r.noise,
        memory: MEMORY,
        job_of: &mgr::eval::restored::job_of,
    };
    let start = std::time::Instant::now();
    let tuned = mgr::restore::tune::tune(&ctx, &mut groups).expect("the fit runs");
    // The figures BENCHMARKS.md gives (`-- --nocapture`).
    let changes: Vec<String> = tuned.changes.iter().map(|c| c.describe()).collect();
    println!(
        "fit: [{}], {} simulations, RMS {:.3} → {:.3} mm, {:.2} s",
        changes.join("; "),
        tuned.simulations,
        tuned.first_rms,
        final_rms(&r, &tuned),
        start.elapsed().as_secs_f64()
    );
    (r, groups, tuned)
}

fn final_rms(r: &Restoration, t: &mgr::restore::tune::Tuned) -> f64 {
    let known = r.seen.z.iter().filter(|z| z.is_finite()).count();
    (t.made.sse / known as f64).sqrt()
}

#[test]
fn the_fit_brings_a_flat_mills_diameter_back() {
    let (r, groups, t) = retuned(FLAT_SQUARES, 0.25, |g| {
        if let ToolFit::Flat { diameter } = &mut g.tool {
            *diameter += 1.0;
        }
    });
    let (ToolFit::Flat { diameter: was }, ToolFit::Flat { diameter: now }) =
        (r.groups[0].tool, groups[0].tool)
    else {
        panic!("a flat mill: {:?}", groups[0].tool);
    };
    assert!(
        (now - was).abs() <= 0.25,
        "{was} mm read, {now} mm after the fit"
    );
    assert!(
        t.first_rms > 2.0 * final_rms(&r, &t),
        "{} → {}",
        t.first_rms,
        final_rms(&r, &t)
    );
    assert!(final_rms(&r, &t) <= r.deviation.rms + 1e-3);
    assert!(t
        .changes
        .iter()
        .any(|c| c.param == mgr::restore::tune::Param::Diameter));
}

#[test]
fn the_fit_brings_a_v_bits_angle_back() {
    let (r, groups, t) = retuned(V_GRID, 0.25, |g| {
        if let ToolFit::V { angle } = &mut g.tool {
            *angle += 8f64.to_radians();
        }
    });
    let (ToolFit::V { angle: was }, ToolFit::V { angle: now }) = (r.groups[0].tool, groups[0].tool)
    else {
        panic!("a V-bit: {:?}", groups[0].tool);
    };
    assert!(
        (now - was).abs().to_degrees() <= 2.0,
        "{}° read, {}° after the fit",
        was.to_degrees(),
        now.to_degrees()
    );
    assert!(
        t.first_rms > 2.0 * final_rms(&r, &t),
        "{} → {}",
        t.first_rms,
        final_rms(&r, &t)
    );
}

#[test]
fn the_fit_brings_the_distance_m_back() {
    let (r, groups, t) = retuned(AT_DISTANCE, 0.25, |g| g.distance += 0.75);
    assert!(
        (groups[0].distance - 2.5).abs() <= 0.25,
        "m {} after the fit",
        groups[0].distance
    );
    assert!(
        t.first_rms > 2.0 * final_rms(&r, &t),
        "{} → {}",
        t.first_rms,
        final_rms(&r, &t)
    );
}

#[test]
fn the_fit_from_the_right_values_keeps_them() {
    let (r, groups, t) = retuned(FLAT_SQUARES, 0.25, |_| {});
    let (ToolFit::Flat { diameter: was }, ToolFit::Flat { diameter: now }) =
        (r.groups[0].tool, groups[0].tool)
    else {
        panic!("a flat mill");
    };
    assert!((now - was).abs() <= 0.25);
    assert!(final_rms(&r, &t) <= t.first_rms);
}

/// An example's emits: its job named `job` (only the blocks of phase `phase` when given) and
/// its layout named `layout`, the file run from `examples/` so that its `use` is found.
fn example(file: &str, job: &str, layout: &str, phase: Option<u32>) -> (Shape, Toolpath) {
    let (shape, tp) = example_emits(file, job, Some(layout), phase);
    (shape.unwrap_or_else(|| panic!("{file} emits {layout}")), tp)
}

fn example_emits(
    file: &str,
    job: &str,
    layout: Option<&str>,
    phase: Option<u32>,
) -> (Option<Shape>, Toolpath) {
    let path = format!("examples/{file}");
    let text = std::fs::read_to_string(&path).expect("the example is readable");
    let out = mgr::eval::run_source(
        &mgr::diag::SourceFile::new(path.clone(), text),
        mgr::eval::Loader::default(),
    );
    assert!(!out.has_errors(), "{path} runs");
    emits(&out, job, layout, phase)
}

#[test]
fn the_v_grid_example_comes_back_clean_and_noisy() {
    let ex = example("cnc-v-grid.mgr", "cnc-v-grid", "cnc-v-grid-layout", None);
    restored_round_trip(&ex, 0.25, 0.5, |_| {});
    restored_round_trip(&ex, 0.25, 0.5, noise(0.05));
}

#[test]
fn the_v_grid_example_with_a_fifth_missing_comes_back() {
    let ex = example("cnc-v-grid.mgr", "cnc-v-grid", "cnc-v-grid-layout", None);
    let r = restored_round_trip(&ex, 0.25, 0.5, blob(DVec2::new(70.0, 35.0), 0.2));
    assert_eq!(r.symmetry.map(|s| s.n), Some(6));
}

#[test]
fn the_workshop_example_comes_back_clean_noisy_and_broken() {
    let ex = example(
        "cnc-workshop-1.mgr",
        "cnc-workshop-1",
        "cnc-workshop-1-layout",
        None,
    );
    restored_round_trip(&ex, 0.25, 0.5, |_| {});
    restored_round_trip(&ex, 0.25, 0.5, noise(0.05));
    restored_round_trip(&ex, 0.25, 0.5, blob(DVec2::new(140.0, 70.0), 0.2));
}

/// Pattern II's first phase (carving rule 11, §4.3, §5.1): every line V-engraved at m on both
/// sides; the stars' curved surfaces of its second phase are no grooves and are left out.
#[test]
fn pattern_iis_v_engraving_at_a_distance_comes_back() {
    let (_, job) = example_emits("cnc-pattern-2.mgr", "cnc-pattern-2", None, Some(1));
    // The example's layout, as it makes it.
    let out = common::program::ok(
        "use \"examples/pattern-1-2-process-a.mgr\"\n\
         emit translate(scale(final, 2.5), vec(150, 150)) as \"layout\"\n",
    );
    let layout = match &out.emits[0].value {
        Value::Shape(s) => Shape::clone(s),
        other => panic!("a shape: {other:?}"),
    };
    engraved_at_a_distance_comes_back(&(layout, job), 1.25, 1.5, DVec2::new(220.0, 200.0));
}

/// The round trips of a job engraved at distance `m`, `depth` deep: clean, noisy, and with a
/// fifth missing in a blob at `at`; each reads m and the depth back.
fn engraved_at_a_distance_comes_back(ex: &(Shape, Toolpath), m: f64, depth: f64, at: DVec2) {
    let read = |r: &Restoration| {
        let g = &r.groups[0];
        assert!((g.distance - m).abs() <= 0.25, "m read as {}", g.distance);
        assert!((g.depth - depth).abs() <= 0.1, "depth read as {}", g.depth);
    };
    read(&restored_round_trip(ex, 0.25, 0.5, |_| {}));
    read(&restored_round_trip(ex, 0.25, 0.5, noise(0.05)));
    read(&restored_round_trip(ex, 0.25, 0.5, blob(at, 0.2)));
}

/// Pattern I's first phase as `restore-pattern-1.mgr` carves it (carving rule 9, §5.1): every
/// line engraved at m = 2 mm on both sides with the 2 mm flat tool, 1 mm deep; clean, noisy,
/// and with a fifth of the stone missing in a blob off its centre. (The example itself asserts
/// its broken corner.)
#[test]
fn pattern_is_flat_engraving_at_a_distance_comes_back() {
    let out = common::program::ok(
        "use \"examples/pattern-1-2-process-a.mgr\"\n\
         let layout = translate(scale(final, 2.5), vec(150, 150))\n\
         let job = carve(block(300mm, 300mm, 18mm, \"MDF\"), [phase(1, \"engrave\", \
         [engrave(layout, flat(2mm, flute: 8mm), 1mm, distance: 2mm)])], resolution: 0.25mm)\n\
         emit layout as \"layout\"\n\
         emit job as \"job\"\n",
    );
    let (layout, job) = emits(&out, "job", Some("layout"), None);
    let ex = (layout.expect("the layout"), job);
    engraved_at_a_distance_comes_back(&ex, 2.0, 1.0, DVec2::new(90.0, 100.0));
}

/// Another program's G-code: LinuxCNC's `arcspiral.ngc` (a spiral of arcs, 0.1 in deep) cut
/// with a 60° V-bit, simulated by `mgr sim` and restored. Its layout is not read well (turns
/// of the spiral pair as passes at a distance), and the fit must not make the stone worse for
/// it: a wider bit fills the band's walls better and cuts more where the layout is wrong.
#[test]
fn another_programs_spiral_is_restored_no_worse_by_the_fit() {
    let Some(dir) = crate::gcode_read::samples_dir() else {
        return;
    };
    let scratch = scratch("arcspiral");
    let map = scratch.join("arcspiral.npy");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mgr"))
        .args([
            "sim",
            "--stock",
            "auto",
            "--tool",
            "*=v:6:60",
            "--resolution",
            "0.25",
        ])
        .arg(dir.join("arcspiral.ngc"))
        .arg("--heightmap")
        .arg(&map)
        .output()
        .expect("mgr runs");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let seen = mgr::restore::input::read(&map, 0.25).expect("the map reads");
    let r = mgr::eval::restored::restore(seen, "arcspiral", MEMORY).expect("restores");
    let report = mgr::restore::report::text(&r);
    assert!(r.deviation.rms <= r.first_rms, "{report}");
    let angles: Vec<f64> = r
        .groups
        .iter()
        .filter_map(|g| match g.tool {
            ToolFit::V { angle } => Some(angle.to_degrees()),
            _ => None,
        })
        .collect();
    assert!(
        !angles.is_empty() && angles.iter().all(|a| (a - 60.0).abs() <= 2.0),
        "{report}"
    );
}
