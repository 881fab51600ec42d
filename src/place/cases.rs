//! The thesis's placements (§4.1), computed from their constructions rather than typed in.
//!
//! - [`mama_hatun_column`]: the six-fold grid on paper wrapped round the engaged column
//!   (Figures 4.9–4.11); the ratio π/3 of grid radius to column radius comes out of the
//!   condition that the wrapped grid closes.
//! - [`mama_hatun_squinch`]: a six-fold grid on the curved squinch by paper and by rope
//!   (Figures 4.12–4.15), with how far the rope's circles are from the paper's.
//! - [`buruciye_dome`]: the pentagons and decagon on the hemisphere of the Buruciye Madrasa by
//!   rope and by compass (Figures 4.16–4.18), with the radius that closes.
//! - [`mahperi_square`], [`mahperi_crown`]: the nine-circle grid on the archstones of the
//!   Mahperi Huand Hatun Complex (Figures 4.19–4.20).

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use glam::{DVec2, DVec3};

use super::surface::{Archstone, Cylinder, Hemisphere, Squinch, Surface};
use super::tools::{
    intersect, place, reach_of, trace, trace_line, Deviation, PlacedCurve, Placement, Reach,
    Sampling, SurfaceCircle, Tool,
};
use crate::diag::Diagnostic;
use crate::shape::clip::clip;
use crate::shape::{Element, Geometry, Shape};

fn rectangle(lo: DVec2, hi: DVec2) -> Vec<Element> {
    let (a, b, c, d) = (lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y));
    vec![
        Element::segment(a, b),
        Element::segment(b, c),
        Element::segment(c, d),
        Element::segment(d, a),
    ]
}

/// A six-fold circular grid of circles of radius `r` — centres `r` apart along rows, rows
/// `r·√3/2` apart, every other row shifted by `r/2`, so each circle passes through its six
/// neighbours' centres — cut to the rectangle `lo..hi`. A row starts at `lo.x`, the first row
/// at `lo.y + r`. Empty for a degenerate rectangle or radius, or one that would take more than
/// 200 000 circles.
pub fn six_fold_strip(lo: DVec2, hi: DVec2, r: f64) -> Shape {
    let mut es = Vec::new();
    let dy = r * 3f64.sqrt() / 2.0;
    let (rows, cols) = ((hi.y - lo.y) / dy, (hi.x - lo.x) / r);
    let drawable =
        r.is_finite() && r > 0.0 && lo.is_finite() && hi.is_finite() && hi.x > lo.x && hi.y > lo.y;
    if !drawable || (rows + 3.0) * (cols + 5.0) > 200_000.0 {
        return Shape::empty();
    }
    let (rows, cols) = (rows.ceil() as i64 + 1, cols.ceil() as i64 + 2);
    for j in -1..=rows {
        let y = lo.y + r + j as f64 * dy;
        let shift = if j.rem_euclid(2) == 1 { 0.5 * r } else { 0.0 };
        for i in -2..=cols {
            es.push(Element::circle(
                DVec2::new(lo.x + shift + i as f64 * r, y),
                r,
            ));
        }
    }
    clip(&Shape::from_elements(es), &rectangle(lo, hi), true)
}

/// The paper strip for the column: a six-fold grid of radius `r` on a sheet as long as the
/// circumference ("a sheet of paper or tissue that has a length equal to the circumference of
/// the cylindrical surface"), centred on the front meridian.
pub fn column_strip(radius: f64, height: f64, r: f64) -> Shape {
    let half = PI * radius;
    six_fold_strip(DVec2::new(-half, 0.0), DVec2::new(half, height), r)
}

/// The Mama Hatun column, computed.
#[derive(Debug, Clone)]
pub struct ColumnCase {
    pub column: Cylinder,
    pub circles_per_turn: usize,
    /// The grid circles' radius, from the closure condition.
    pub grid_radius: f64,
    /// The grid circles' radius measured on the wrapped column (as helix lengths from the
    /// centre, in space), over the column's radius: π/3 for six circles per turn.
    pub ratio: f64,
    /// The largest gap in space between the strip's two ends once wrapped round a whole column
    /// (0 when the grid closes).
    pub seam_gap: f64,
    /// The strip as cut to the part standing proud.
    pub layout: Shape,
    pub placement: Placement,
}

/// The six-fold grid wrapped round the engaged column of the Tomb of Mama Hatun (§4.1,
/// Figures 4.9–4.10). The strip is as long as the circumference; the wrapped grid closes only
/// if that length is a whole number of the grid's periods, and a row of the six-fold grid
/// repeats every grid radius `r` — so `n·r = 2πR`. With the thesis's six circles round the
/// column (its six-fold grid), `r = 2πR/6` and `r/R = π/3`: the text's ratio. The ratio reported
/// is measured on the placed curves, and the seam gap checks that the grid does close. On an
/// engaged column only the part `proud` of the turn is reachable; the paper is cut to it (for a
/// column of radius 150 mm standing 3/4 proud: `r` = 157.08 mm, 706.9 mm of the 942.5 mm strip;
/// the whole strip on that column is `mgr::place::does-not-fit`, by 235.6 mm, 90°).
pub fn mama_hatun_column(
    radius: f64,
    height: f64,
    proud: f64,
    circles_per_turn: usize,
) -> Result<ColumnCase, Diagnostic> {
    let column = Cylinder {
        radius,
        height,
        proud,
    };
    Surface::Cylinder(column.clone()).validate()?;
    if !(1..=1000).contains(&circles_per_turn) {
        return Err(Diagnostic::error(
            "mgr::place::case",
            format!("a grid needs 1 to 1000 circles round the column, not {circles_per_turn}"),
        ));
    }
    let turn = TAU * radius;
    let r = turn / circles_per_turn as f64;
    // Rows of the grid times circles per row, bounded so that the strip stays drawable.
    let circles = (height / (0.5 * 3f64.sqrt() * r) + 4.0) * (circles_per_turn as f64 + 5.0);
    if circles > 200_000.0 {
        return Err(Diagnostic::error(
            "mgr::place::case",
            format!("a column {height:.1} mm tall with {circles_per_turn} circles round it would need {circles:.0} grid circles"),
        )
        .with_help("use a shorter column or fewer circles round it"));
    }
    let strip = column_strip(radius, height, r);
    let whole: Surface = Cylinder {
        proud: 1.0,
        ..column.clone()
    }
    .into();
    let wrapped = place(
        &strip,
        &whole,
        Tool::Paper { flexible: false },
        Sampling::default(),
    )?;
    let seam_gap = seam_gap(&wrapped, 0.5 * turn);
    let ratio = measured_radius(&wrapped, &strip, radius) / radius;
    let half = PI * radius * proud;
    let layout = clip(
        &strip,
        &rectangle(DVec2::new(-half, 0.0), DVec2::new(half, height)),
        true,
    );
    let placement = place(
        &layout,
        &column.clone().into(),
        Tool::Paper { flexible: false },
        Sampling::default(),
    )?;
    Ok(ColumnCase {
        column,
        circles_per_turn,
        grid_radius: r,
        ratio,
        seam_gap,
        layout,
        placement,
    })
}

/// The largest distance in space from an end of a curve on one edge of the strip (layout
/// x = ±half) to the nearest end on the other edge; infinite if some end has no partner.
pub fn seam_gap(p: &Placement, half: f64) -> f64 {
    let ends = |side: f64| -> Vec<DVec3> {
        p.curves
            .iter()
            .filter(|c| !c.closed)
            .flat_map(|c| {
                [
                    (c.layout.first(), c.points.first()),
                    (c.layout.last(), c.points.last()),
                ]
            })
            .filter_map(|(l, x)| match (l, x) {
                (Some(l), Some(x)) if (l.x - side * half).abs() <= 1e-9 * half => Some(*x),
                _ => None,
            })
            .collect()
    };
    let (left, right) = (ends(-1.0), ends(1.0));
    if left.len() != right.len() {
        return f64::INFINITY;
    }
    left.iter()
        .map(|a| {
            right
                .iter()
                .map(|b| (*a - *b).length())
                .fold(f64::INFINITY, f64::min)
        })
        .fold(0.0, f64::max)
}

/// The mean geodesic (helix) distance from the centre of each whole placed circle to its
/// samples, measured in space: `√((R·Δφ)² + Δz²)` from the 3-D points alone.
fn measured_radius(p: &Placement, layout: &Shape, radius: f64) -> f64 {
    let elements = layout.elements();
    let (mut sum, mut n) = (0.0, 0usize);
    for c in p.curves.iter().filter(|c| c.closed) {
        let Some(Geometry::Circle { center, .. }) = elements.get(c.element).map(|e| &e.geometry)
        else {
            continue;
        };
        let x0 = p.surface.point(*center);
        for x in &c.points {
            let dphi = (x0.x * x.y - x0.y * x.x).atan2(x0.x * x.x + x0.y * x.y);
            sum += ((radius * dphi).powi(2) + (x.z - x0.z).powi(2)).sqrt();
            n += 1;
        }
    }
    if n == 0 {
        f64::NAN
    } else {
        sum / n as f64
    }
}

/// The squinch of the Tomb of Mama Hatun, computed.
#[derive(Debug, Clone)]
pub struct SquinchCase {
    pub squinch: Squinch,
    pub layout: Shape,
    pub paper: Placement,
    pub rope: Placement,
    /// How far the rope's circles are from the paper's, along the surface (mm).
    pub deviation: Deviation,
    /// How far the layout reaches up into the curved part, along the surface (mm).
    pub into_curve: f64,
}

/// A six-fold grid — a circle and six circles through its centre (Figure 4.12) — on the curved
/// squinch, by paper and by rope (Figures 4.14–4.15). The squinch is raised on a right-angled
/// plan cell of 600 mm edges with a rise of 900 mm ([`Squinch::from_plan`]: bottom edge
/// 848.5 mm, flat part 475.7 mm, curve radius 424.3 mm); the grid of radius 120 mm is centred
/// 300 mm up the flat part, so its top circle reaches 64.3 mm into the curved part — "the main
/// part of the geometry is located on the flat area of the surface and the curved area is
/// relatively small". The rope's deviation from the paper circles is reported: zero on the flat
/// part, at most 0.148 mm (at the top of the top circle, mean 0.003 mm over all the circles) —
/// "the distortion of the geometry is hard to recognize at this scale".
pub fn mama_hatun_squinch() -> Result<SquinchCase, Diagnostic> {
    let squinch = Squinch::from_plan(600.0, 600.0, FRAC_PI_2, 900.0)?;
    let (c, r) = (DVec2::new(0.0, 300.0), 120.0);
    let mut es = vec![Element::circle(c, r)];
    for k in 0..6 {
        let a = FRAC_PI_2 + k as f64 * PI / 3.0;
        es.push(Element::circle(c + r * DVec2::new(a.cos(), a.sin()), r));
    }
    let layout = Shape::from_elements(es);
    let surface: Surface = squinch.clone().into();
    let paper = place(
        &layout,
        &surface,
        Tool::Paper { flexible: false },
        Sampling::default(),
    )?;
    let rope = place(&layout, &surface, Tool::Rope, Sampling::default())?;
    let deviation = rope.deviation.unwrap_or_default();
    let into_curve = (layout.bounds().hi.y - squinch.flat).max(0.0);
    Ok(SquinchCase {
        squinch,
        layout,
        paper,
        rope,
        deviation,
        into_curve,
    })
}

/// The Buruciye dome, computed.
#[derive(Debug, Clone)]
pub struct DomeCase {
    pub tool: Tool,
    pub radius: f64,
    /// The pentagon circle's tool setting (rope length or compass opening): R/4.
    pub pentagon_radius: f64,
    /// The decagon circle's tool setting that makes the ten circles close.
    pub decagon_radius: f64,
    /// Its angular radius about the sphere's centre.
    pub decagon_angle: f64,
    /// The smallest circles' setting: half the pentagon circle's.
    pub small_radius: f64,
    /// How far round (degrees) the ten circles reach with the text's decagon radius R/2.
    pub text_turn: f64,
    /// The distance in space between the first centre and the one an eleventh step finds.
    pub closure_mm: f64,
    /// The ten centres on the decagon circle, in layout coordinates, counter-clockwise.
    pub centres: Vec<DVec2>,
    /// The smallest circles' centres: the outer meetings of neighbouring circles.
    pub small_centres: Vec<DVec2>,
    /// Every circle drawn, in order: pentagon circle, decagon circle, the ten, the ten small.
    pub circles: Vec<SurfaceCircle>,
    pub placement: Placement,
}

fn no_meeting(what: &str) -> Diagnostic {
    Diagnostic::error(
        "mgr::place::no-intersection",
        format!("{what} do not meet, so the construction cannot go on"),
    )
    .with_help("change the radii so that the circles cross")
}

/// Ten steps round the decagon circle: each next centre where the circle about the last one
/// meets the decagon circle, counter-clockwise. The centres and the angle turned (radians).
fn walk(
    surface: &Surface,
    reach: Reach,
    step: f64,
    decagon: f64,
    steps: usize,
) -> Result<(Vec<DVec2>, f64), Diagnostic> {
    let ring = SurfaceCircle::new(DVec2::ZERO, decagon, reach);
    let first = ring
        .at(surface, 0.0)
        .ok_or_else(|| no_meeting("the decagon circle and the stone"))?;
    let mut centres = vec![first];
    let mut turned = 0.0;
    for _ in 0..steps {
        let last = centres[centres.len() - 1];
        let next = *intersect(surface, &ring, &SurfaceCircle::new(last, step, reach))?
            .first()
            .ok_or_else(|| no_meeting("the decagon circle and the last circle"))?;
        turned += (last.perp_dot(next)).atan2(last.dot(next));
        centres.push(next);
    }
    Ok((centres, turned))
}

/// The pattern of the Buruciye Madrasa's hemisphere (§4.1, Figures 4.16–4.18), drawn with a
/// rope or a compass on a dome of `radius`.
///
/// The text: a circle "with a diameter 1/2 the radius of the hemisphere" about the top for the
/// central pentagon (setting R/4), a bigger concentric one for the decagon, then circles of the
/// pentagon circle's size, the first about a point on the big circle and "each time the next
/// circle intersects at the center of the latest drawn circle", ten in all; the smallest
/// circles about the meetings of those ten; and "the diameter of the smallest circle is equal
/// to the radius of the intermediate circle and the diameter of the intermediate circle is
/// equal to the radius of the largest circle".
///
/// These relations do not close round the dome as written. With the decagon circle at R/2
/// (twice R/4), each step turns 30.15° by rope, so ten steps reach 301.5° and fall 58.5° short
/// (by compass, 299.3°); even in the plane the ratio that closes is the golden ratio 1.618, not
/// 2. What closes: keep the pentagon circle (R/4, the one size given against the hemisphere)
/// and the stepping rule, and solve for the decagon circle that ten steps close round — found
/// here by bisection on the construction itself. By rope its angular radius is 0.41529 rad
/// (rope length 0.4153 R, 1.661 × R/4); by compass 0.41644 rad (opening 0.4134 R, 1.654 × R/4).
/// (Keeping the decagon at R/2 instead would need a pentagon circle of 0.2974 R.) The smallest
/// circles keep the text's half of the pentagon circle, R/8. The ten pentagons are turned with a
/// corner away from the top, the central one with a corner towards the first centre; the
/// figure's orientation is not stated in the text.
pub fn buruciye_dome(radius: f64, tool: Tool) -> Result<DomeCase, Diagnostic> {
    if !matches!(tool, Tool::Rope | Tool::Compass) {
        return Err(Diagnostic::error(
            "mgr::place::case",
            format!(
                "the dome is drawn by rope or by compass (Figure 4.18), not by {}",
                tool.name()
            ),
        ));
    }
    let surface: Surface = Hemisphere { radius }.into();
    surface.validate()?;
    let reach = reach_of(tool, &surface);
    let step = radius / 4.0;
    let small = step / 2.0;
    let (_, text_turn) = walk(&surface, reach, step, 2.0 * step, 10)?;
    // The turn falls as the decagon circle grows: bisect for a whole turn in ten steps.
    let (mut lo, mut hi) = (0.55 * step, 4.0 * step);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        let (_, t) = walk(&surface, reach, step, mid, 10)?;
        if t > TAU {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let decagon = 0.5 * (lo + hi);
    let (mut centres, _) = walk(&surface, reach, step, decagon, 10)?;
    let eleventh = centres.pop().unwrap_or(DVec2::ZERO);
    let closure_mm = (surface.point(eleventh) - surface.point(centres[0])).length();
    let ring = SurfaceCircle::new(DVec2::ZERO, decagon, reach);
    let decagon_angle = match reach {
        Reach::AlongSurface => decagon / radius,
        Reach::Straight => 2.0 * (decagon / (2.0 * radius)).asin(),
    };
    let tens: Vec<SurfaceCircle> = centres
        .iter()
        .map(|c| SurfaceCircle::new(*c, step, reach))
        .collect();
    let mut small_centres = Vec::new();
    for k in 0..tens.len() {
        let pts = intersect(&surface, &tens[k], &tens[(k + 1) % tens.len()])?;
        let outer = pts
            .into_iter()
            .max_by(|a, b| a.length().total_cmp(&b.length()))
            .ok_or_else(|| no_meeting("neighbouring circles of the ten"))?;
        small_centres.push(outer);
    }
    let smalls: Vec<SurfaceCircle> = small_centres
        .iter()
        .map(|c| SurfaceCircle::new(*c, small, reach))
        .collect();
    let centre = SurfaceCircle::new(DVec2::ZERO, step, reach);
    let mut circles = vec![centre, ring];
    circles.extend(tens.iter().copied());
    circles.extend(smalls.iter().copied());

    let tol = 1e-3 * radius;
    let mut curves: Vec<PlacedCurve> = Vec::new();
    for c in &circles {
        curves.push(trace(&surface, tool, c, None, tol)?);
    }
    let mut polygon = |c: &SurfaceCircle, n: usize, from: f64| -> Result<(), Diagnostic> {
        let corners: Vec<DVec2> = (0..n)
            .map(|k| c.at(&surface, from + TAU * k as f64 / n as f64))
            .collect::<Option<_>>()
            .ok_or_else(|| no_meeting("a polygon's circle and the stone"))?;
        for k in 0..n {
            curves.push(trace_line(&surface, corners[k], corners[(k + 1) % n], tol)?);
        }
        Ok(())
    };
    polygon(&centre, 5, 0.0)?;
    for c in tens.iter().chain(smalls.iter()) {
        polygon(c, 5, c.centre.y.atan2(c.centre.x))?;
    }
    for k in 0..centres.len() {
        curves.push(trace_line(
            &surface,
            centres[k],
            centres[(k + 1) % centres.len()],
            tol,
        )?);
    }
    for (i, c) in curves.iter_mut().enumerate() {
        c.element = i;
    }
    Ok(DomeCase {
        tool,
        radius,
        pentagon_radius: step,
        decagon_radius: decagon,
        decagon_angle,
        small_radius: small,
        text_turn: text_turn.to_degrees(),
        closure_mm,
        centres,
        small_centres,
        circles,
        placement: Placement {
            surface,
            tool,
            curves,
            points: Vec::new(),
            distortion: None,
            deviation: None,
        },
    })
}

/// An archstone of the Mahperi Huand Hatun arch, computed.
#[derive(Debug, Clone)]
pub struct ArchCase {
    pub stone: Archstone,
    /// The grid circles' radius: a quarter of the width the grid is set out on.
    pub grid_radius: f64,
    /// The grid's width measured on the placed circles.
    pub grid_width: f64,
    /// The layout after the parts that do not fit are erased and the rest merged into the
    /// tile's edge.
    pub layout: Shape,
    /// Length of layout erased because it did not fit on the stone (mm).
    pub erased_mm: f64,
    pub placement: Placement,
}

fn length_of(s: &Shape) -> f64 {
    s.elements()
        .iter()
        .map(|e| match e.geometry {
            Geometry::Segment { a, b } => (b - a).length(),
            Geometry::Circle { radius, .. } => TAU * radius,
            Geometry::Arc {
                radius, start, end, ..
            } => radius * (end - start),
            Geometry::Point(_) => 0.0,
        })
        .sum()
}

/// The nine-circle grid with its shapes, set out from the grid's middle `m` with radius `r`:
/// three circles in each row and column, `r` apart; the square round them (the carved square,
/// the same on every tile); the eight-pointed star of two squares through the outer circles'
/// centres; the outer square turned by 45°; and the grid's axes and diagonals, long enough to
/// reach any edge of the tile.
fn nine_circle_pattern(m: DVec2, r: f64, reach: f64) -> (Vec<Element>, Vec<Element>) {
    let mut grid = Vec::new();
    for j in -1..=1 {
        for i in -1..=1 {
            grid.push(Element::labelled(
                Geometry::Circle {
                    center: m + r * DVec2::new(i as f64, j as f64),
                    radius: r,
                },
                "grid",
            ));
        }
    }
    let square = |half: f64, turn: f64| -> Vec<Element> {
        let corner = |k: usize| {
            let a = turn + FRAC_PI_2 * k as f64 + PI / 4.0;
            m + half * 2f64.sqrt() * DVec2::new(a.cos(), a.sin())
        };
        (0..4)
            .map(|k| Element::segment(corner(k), corner(k + 1)))
            .collect()
    };
    let mut shapes = square(2.0 * r, 0.0);
    shapes.extend(square(r, 0.0));
    shapes.extend(square(r, PI / 4.0));
    shapes.extend(square(2.0 * r, PI / 4.0));
    for k in 0..4 {
        let a = PI / 4.0 * k as f64;
        let d = reach * DVec2::new(a.cos(), a.sin());
        shapes.push(Element::segment(m - d, m + d));
    }
    (grid, shapes)
}

/// Erase what lies off the stone, merge the rest into its edge, and place it by compass.
fn arch_case(stone: Archstone, m: DVec2, r: f64) -> Result<ArchCase, Diagnostic> {
    let surface: Surface = stone.clone().into();
    let (grid, shapes) = nine_circle_pattern(m, r, 2.0 * surface.size());
    let drawn = Shape::from_elements(grid.iter().chain(shapes.iter()).cloned());
    let edges: Vec<Element> = stone
        .edges()
        .into_iter()
        .map(|(a, b)| Element::segment(a, b))
        .collect();
    let kept = clip(&drawn, &edges, true);
    let erased_mm = (length_of(&drawn) - length_of(&kept)).max(0.0);
    let layout = kept.sum(&Shape::from_elements(edges));
    let placement = place(&layout, &surface, Tool::Compass, Sampling::default())?;
    let along = |x: DVec3| (x - stone.plane.origin).dot(stone.plane.x_axis);
    let (lo, hi) = placement
        .curves
        .iter()
        .filter(|c| c.label.as_deref() == Some("grid"))
        .flat_map(|c| c.points.iter())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
            (lo.min(along(*x)), hi.max(along(*x)))
        });
    Ok(ArchCase {
        stone,
        grid_radius: r,
        grid_width: hi - lo,
        layout,
        erased_mm,
        placement,
    })
}

/// Pattern B1 on a square tile of side `width` (Figure 4.20, first row): the first circle at
/// the tile's centre, its radius "one-quarter of the horizontal line" drawn between the
/// midpoints of opposite edges — so the nine circles span the tile's width.
pub fn mahperi_square(width: f64) -> Result<ArchCase, Diagnostic> {
    let stone = Archstone::square(width);
    Surface::Archstone(stone.clone()).validate()?;
    let n = stone.outline.len() as f64;
    let centre = stone.outline.iter().copied().sum::<DVec2>() / n;
    let line = stone.width_at(centre.y);
    arch_case(stone, centre, line / 4.0)
}

/// Pattern B2 on the acute crown stone (Figure 4.20, second row): the grid is started "from
/// the bottom row of the grid, where the stone tile has the minimum width", so its radius is a
/// quarter of the bottom edge and the pattern comes out smaller than the tile; what reaches off
/// the tile is erased and the lines that reach its edge are merged into it.
pub fn mahperi_crown(bottom: f64, top: f64, height: f64) -> Result<ArchCase, Diagnostic> {
    let stone = Archstone::crown(bottom, top, height);
    Surface::Archstone(stone.clone()).validate()?;
    let base = stone
        .outline
        .iter()
        .map(|p| p.y)
        .fold(f64::INFINITY, f64::min);
    let tops = stone
        .outline
        .iter()
        .map(|p| p.y)
        .fold(f64::NEG_INFINITY, f64::max);
    // The narrowest horizontal line of the face is at a corner's height; the grid starts at
    // the bottom, so that must be the bottom.
    let (bw, tw) = (stone.width_at(base), stone.width_at(tops));
    if !(bw > 0.0 && bw <= tw) {
        return Err(Diagnostic::error(
            "mgr::place::case",
            format!(
                "the crown stone is meant to be narrowest at the bottom, but it is {bw:.1} mm wide there and {tw:.1} mm at the top"
            ),
        ));
    }
    let r = bw / 4.0;
    if 4.0 * r > tops - base {
        return Err(Diagnostic::error(
            "mgr::place::does-not-fit",
            format!(
                "the grid set out from the bottom is {:.1} mm tall but the stone only {:.1} mm",
                4.0 * r,
                tops - base
            ),
        ));
    }
    // The first circle: the middle of the bottom row, on the bottom edge; the grid's middle is
    // one row above it.
    let first = DVec2::new(0.0, base + r);
    arch_case(stone, first + DVec2::new(0.0, r), r)
}
