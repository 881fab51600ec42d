//! Placement tools (§4.1): paper, rope and compass, each taking a layout drawn in the unfolded
//! state (a [`Shape`] in the surface's layout coordinates, see [`super::surface`]) to curves on
//! the stone.
//!
//! - **Paper** is an isometric development: the layout's lines land where the development puts
//!   them. Exact on the column and the squinch ("since the cylindrical surface is developable,
//!   the folded and unfolded states of the pattern layout are identical"). A hemisphere "is not
//!   developable", so plain paper is refused there; *flexible* paper (the thesis: "if the
//!   material is flexible, the paper can be placed on an undevelopable curved surface … the
//!   layout geometry … would also be bent") is modelled as the azimuthal equidistant map about
//!   the top — lengths along meridians kept, lengths across them shrunk by `sin(α)/α` — and the
//!   placement reports its [`Distortion`].
//! - **Rope** (Figure 4.11): one hand presses the end on the centre, the other stretches the
//!   rope "so that it follows the curved surface" and turns: on a convex or flat stone the taut
//!   rope lies on the surface along a geodesic, so each circle is a *geodesic circle* of the
//!   rope's length (on the column: geodesics are helices and unroll to the development's lines,
//!   so rope circles equal paper circles; on the hemisphere: small circles of angular radius
//!   L/R). Over a concave surface — the squinch — a taut rope does not follow the surface: it
//!   runs straight through the air (Figure 4.15, "the stretched rope and the geodesic distance
//!   between the shape and the center"), so the marked points are at *straight* distance L and,
//!   where the rope crosses the curved part, farther along the surface than L: "the resulting
//!   shape is not a perfect circle". The placement measures that as a [`Deviation`].
//! - **Compass**: a rigid compass marks the points at straight (chord) distance from the
//!   centre: on the hemisphere a small circle of angular radius `2·asin(c / 2R)`, on the column
//!   the curve where a sphere of radius c meets the cylinder.
//!
//! Straight segments drawn by rope or compass (a taut string pressed onto the stone, a ruler
//! bent onto it) are geodesics between the images of their ends: the development's straight
//! line on developable stones, a great-circle arc on the hemisphere.
//!
//! Sampling: every curve is cut into pieces until the midpoint of each piece in space lies
//! within `rel × size` of the piece's chord (`size` the layout's diagonal, `rel = 1e-3` by
//! default). Circles start from 16 pieces per turn, segments from 4, so each piece turns by at
//! most a sixteenth of a turn and its largest chord error is at its midpoint (the sagitta).

use std::f64::consts::{FRAC_PI_2, PI, TAU};

use glam::{DVec2, DVec3};

use super::surface::Surface;
use crate::diag::Diagnostic;
use crate::shape::{Element, Geometry, Label, Shape};

/// The tool a layout is placed with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Tool {
    /// A paper template; `flexible` lets it stretch over a non-developable stone.
    Paper { flexible: bool },
    /// A rope held at the centre, its length the circle's radius.
    Rope,
    /// A rigid compass, its opening (a straight distance) the circle's radius.
    Compass,
}

impl Tool {
    pub fn name(self) -> &'static str {
        match self {
            Tool::Paper { flexible: false } => "paper",
            Tool::Paper { flexible: true } => "flexible paper",
            Tool::Rope => "rope",
            Tool::Compass => "compass",
        }
    }
}

/// How finely placed curves are sampled: chord error at most `rel ×` the layout's size.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sampling {
    pub rel: f64,
}

impl Default for Sampling {
    fn default() -> Sampling {
        Sampling { rel: 1e-3 }
    }
}

/// How a circle's radius is measured from its centre.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reach {
    /// Along the surface (a geodesic circle: rope on a convex stone, paper on a developable one).
    AlongSurface,
    /// Straight through space (a compass; a taut rope over a concave stone).
    Straight,
}

/// The reach of a tool's circles on a surface.
pub fn reach_of(tool: Tool, surface: &Surface) -> Reach {
    match tool {
        Tool::Paper { .. } => Reach::AlongSurface,
        Tool::Rope if surface.is_convex_or_flat() => Reach::AlongSurface,
        Tool::Rope | Tool::Compass => Reach::Straight,
    }
}

/// A circle drawn on the stone: its centre in layout coordinates, its radius (rope length or
/// compass opening) and how that radius is measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceCircle {
    pub centre: DVec2,
    pub radius: f64,
    pub reach: Reach,
}

impl SurfaceCircle {
    pub fn new(centre: DVec2, radius: f64, reach: Reach) -> SurfaceCircle {
        SurfaceCircle {
            centre,
            radius,
            reach,
        }
    }

    /// On the hemisphere: the circle's angular radius about the sphere's centre, or `None` for a
    /// compass opened wider than the sphere's diameter.
    pub fn angular_radius(&self, sphere_radius: f64) -> Option<f64> {
        match self.reach {
            Reach::AlongSurface => Some(self.radius / sphere_radius),
            Reach::Straight => {
                let s = self.radius / (2.0 * sphere_radius);
                (s <= 1.0).then(|| 2.0 * s.asin())
            }
        }
    }

    /// The layout coordinates of the circle's point in direction `theta` (the layout angle at
    /// the centre, see [`Surface::direction`]), or `None` where the tool cannot reach.
    pub fn at(&self, surface: &Surface, theta: f64) -> Option<DVec2> {
        let dir = DVec2::new(theta.cos(), theta.sin());
        match surface {
            Surface::Hemisphere(h) => {
                let a = self.angular_radius(h.radius)?;
                let n = surface.point(self.centre) / h.radius;
                let t = surface.direction(self.centre, theta);
                Some(surface.to_layout(h.radius * (a.cos() * n + a.sin() * t)))
            }
            Surface::Archstone(_) => Some(self.centre + self.radius * dir),
            _ => match self.reach {
                Reach::AlongSurface => Some(self.centre + self.radius * dir),
                Reach::Straight => straight_reach(surface, self.centre, dir, self.radius)
                    .map(|d| self.centre + d * dir),
            },
        }
    }

    /// The distance of layout point `p` from the centre, measured as the circle measures it.
    pub fn measure(&self, surface: &Surface, p: DVec2) -> f64 {
        match (self.reach, surface) {
            (Reach::Straight, _) => (surface.point(p) - surface.point(self.centre)).length(),
            (Reach::AlongSurface, Surface::Hemisphere(h)) => {
                let (a, b) = (surface.point(self.centre), surface.point(p));
                h.radius * a.cross(b).length().atan2(a.dot(b))
            }
            (Reach::AlongSurface, _) => (p - self.centre).length(),
        }
    }
}

/// Along the development's ray from `c` in direction `dir`, the first distance `d` at which the
/// straight distance in space from the centre reaches `r`. A chord is never longer than the
/// way along the surface, so the search starts at `d = r`.
fn straight_reach(surface: &Surface, c: DVec2, dir: DVec2, r: f64) -> Option<f64> {
    let x0 = surface.point(c);
    let chord = |d: f64| (surface.point(c + d * dir) - x0).length();
    let mut lo = r;
    if chord(lo) >= r * (1.0 - 1e-15) {
        return Some(lo);
    }
    // March out in at most 4096 steps to a bound no reachable point lies beyond.
    let limit = 64.0 * r + 4.0 * surface.size();
    let step = (r / 16.0).max(limit / 4096.0);
    let mut hi = lo + step;
    while chord(hi) < r {
        lo = hi;
        hi += step;
        if hi > limit || !hi.is_finite() {
            return None;
        }
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if chord(mid) < r {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

/// A placed curve: samples in layout coordinates and in space, in order.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedCurve {
    /// Index of the layout element it came from (in `Shape::elements` order), or of the
    /// construction step that drew it.
    pub element: usize,
    pub label: Option<Label>,
    pub layout: Vec<DVec2>,
    pub points: Vec<DVec3>,
    /// Whether the curve is closed (its last sample is its first).
    pub closed: bool,
}

/// A placed point element.
#[derive(Debug, Clone, PartialEq)]
pub struct PlacedPoint {
    pub element: usize,
    pub label: Option<Label>,
    pub layout: DVec2,
    pub point: DVec3,
}

/// How far a paper placement is from isometric, measured on the layout's elements: lengths
/// from the surface metric (Gauss–Legendre quadrature of `|J c'|`), angles as the change in the
/// angle each element's tangent makes with the direction from the layout's origin (the
/// meridian on the hemisphere), at 4 points per quadrature panel and at the ends.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Distortion {
    /// Largest relative length error of an element, `|L_surface − L_layout| / L_layout`.
    pub max_length: f64,
    /// Mean relative length error over the elements.
    pub mean_length: f64,
    /// Largest absolute length error of an element, in mm.
    pub max_length_mm: f64,
    /// Largest angle error (radians).
    pub max_angle: f64,
    /// Mean angle error over the samples (radians).
    pub mean_angle: f64,
}

/// How far rope (or compass) circles are from the paper circles of the same layout, measured
/// along the surface on the development's rays from each centre (mm).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Deviation {
    pub max_mm: f64,
    pub mean_mm: f64,
    /// The element with the largest deviation, and where on the stone it is.
    pub worst_element: usize,
    pub worst_point: DVec3,
}

/// A layout placed on a stone.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    pub surface: Surface,
    pub tool: Tool,
    pub curves: Vec<PlacedCurve>,
    pub points: Vec<PlacedPoint>,
    /// Paper placements: how far from isometric (zero up to rounding on developable stones).
    pub distortion: Option<Distortion>,
    /// Rope and compass placements on developable stones: how far their circles are from
    /// paper's.
    pub deviation: Option<Deviation>,
}

impl Placement {
    /// The placed curves as polylines in space.
    pub fn polylines(&self) -> Vec<Vec<DVec3>> {
        self.curves.iter().map(|c| c.points.clone()).collect()
    }
}

/// Why sampling stopped.
enum Stop {
    /// The tool cannot reach the curve's point at this parameter.
    Unreachable(f64),
    /// Too many samples.
    Budget,
}

/// The most samples one placement may make.
const BUDGET: usize = 2_000_000;

type Sample = (DVec2, DVec3);

fn refine<F: Fn(f64) -> Option<Sample>>(
    f: &F,
    (a, fa): (f64, Sample),
    (b, fb): (f64, Sample),
    tol: f64,
    depth: u32,
    out: &mut Vec<Sample>,
    budget: &mut usize,
) -> Result<(), Stop> {
    let m = 0.5 * (a + b);
    let fm = f(m).ok_or(Stop::Unreachable(m))?;
    let err = (fm.1 - 0.5 * (fa.1 + fb.1)).length();
    if err > tol && depth < 40 {
        if *budget == 0 {
            return Err(Stop::Budget);
        }
        *budget -= 1;
        refine(f, (a, fa), (m, fm), tol, depth + 1, out, budget)?;
        refine(f, (m, fm), (b, fb), tol, depth + 1, out, budget)
    } else {
        out.push(fb);
        Ok(())
    }
}

/// Samples of `f` over `[t0, t1]`, starting from `pieces` equal pieces.
fn sample<F: Fn(f64) -> Option<Sample>>(
    f: F,
    t0: f64,
    t1: f64,
    pieces: usize,
    tol: f64,
    budget: &mut usize,
) -> Result<Vec<Sample>, Stop> {
    let pieces = pieces.max(1);
    let at = |i: usize| {
        if i == pieces {
            t1
        } else {
            t0 + (t1 - t0) * i as f64 / pieces as f64
        }
    };
    let first = f(t0).ok_or(Stop::Unreachable(t0))?;
    let mut out = vec![first];
    let mut prev = (t0, first);
    for i in 1..=pieces {
        let t = at(i);
        let ft = f(t).ok_or(Stop::Unreachable(t))?;
        refine(&f, prev, (t, ft), tol, 0, &mut out, budget)?;
        prev = (t, ft);
    }
    if *budget < out.len() {
        return Err(Stop::Budget);
    }
    *budget -= out.len();
    Ok(out)
}

/// The sweep `(start, end)` of a circle or arc and the number of initial pieces.
fn sweep(g: &Geometry) -> (f64, f64, usize) {
    match g {
        Geometry::Arc { start, end, .. } => {
            let n = ((end - start) / TAU * 16.0).ceil().clamp(2.0, 16.0) as usize;
            (*start, *end, n)
        }
        _ => (0.0, TAU, 16),
    }
}

fn layout_error(message: String) -> Diagnostic {
    Diagnostic::error("mgr::place::bad-layout", message)
        .with_help("place a shape of finite lines, arcs and points")
}

/// The tolerance the curves of a layout of this size are sampled to.
fn sampling_tol(size: f64, sampling: Sampling) -> Result<f64, Diagnostic> {
    if !(sampling.rel.is_finite() && sampling.rel >= 1e-12 && sampling.rel <= 1.0) {
        return Err(Diagnostic::error(
            "mgr::place::sampling",
            format!(
                "a sampling tolerance of {} of the layout's size is out of range",
                sampling.rel
            ),
        )
        .with_help("choose between 1e-12 and 1 (the default is 1e-3)"));
    }
    Ok(sampling.rel * size)
}

/// The layout's size: the diagonal of its carriers' box (arcs with their whole circles), or
/// the stone's for a single point.
fn layout_size(layout: &Shape, surface: &Surface) -> f64 {
    let b = layout.carrier_bounds();
    let d = if b.is_empty() {
        0.0
    } else {
        (b.hi - b.lo).length()
    };
    if d.is_finite() && d > 0.0 {
        d
    } else {
        surface.size()
    }
}

/// Place `layout` on `surface` with `tool`.
pub fn place(
    layout: &Shape,
    surface: &Surface,
    tool: Tool,
    sampling: Sampling,
) -> Result<Placement, Diagnostic> {
    surface.validate()?;
    if tool == (Tool::Paper { flexible: false }) && !surface.is_developable() {
        return Err(Diagnostic::error(
            "mgr::place::not-developable",
            format!(
                "paper cannot lie on a {} without creasing or stretching: the surface is not developable",
                surface.name()
            ),
        )
        .with_help(
            "use flexible paper (it reports how much the layout is distorted), or draw the circles with a rope or a compass",
        ));
    }
    let elements = layout.elements();
    if let Some(bad) = elements.iter().position(|e| !e.geometry.is_finite()) {
        return Err(layout_error(format!(
            "element {bad} of the layout has coordinates that are not finite numbers"
        )));
    }
    let size = layout_size(layout, surface);
    let tol = sampling_tol(size, sampling)?;
    let reach = reach_of(tool, surface);
    let mut budget = BUDGET;
    let mut curves = Vec::new();
    let mut points = Vec::new();
    for (i, e) in elements.iter().enumerate() {
        if let Geometry::Point(p) = e.geometry {
            points.push(PlacedPoint {
                element: i,
                label: e.label.clone(),
                layout: p,
                point: surface.point(p),
            });
            continue;
        }
        let samples = match tool {
            Tool::Paper { .. } => paper_curve(surface, &e.geometry, tol, &mut budget),
            Tool::Rope | Tool::Compass => {
                drawn_curve(surface, tool, reach, &e.geometry, tol, &mut budget)?
            }
        };
        let samples = samples.map_err(|s| stop_error(s, tool, i))?;
        let closed = matches!(e.geometry, Geometry::Circle { .. });
        curves.push(PlacedCurve {
            element: i,
            label: e.label.clone(),
            layout: samples.iter().map(|s| s.0).collect(),
            points: samples.iter().map(|s| s.1).collect(),
            closed,
        });
    }
    let all = curves
        .iter()
        .flat_map(|c| c.layout.iter().copied())
        .chain(points.iter().map(|p| p.layout));
    if let Some(d) = fit_error(surface, all, 1e-9 * size) {
        return Err(d);
    }
    let distortion = matches!(tool, Tool::Paper { .. }).then(|| distortion(surface, &elements));
    let deviation = (matches!(tool, Tool::Rope | Tool::Compass) && surface.is_developable())
        .then(|| deviation(surface, &elements, reach));
    Ok(Placement {
        surface: surface.clone(),
        tool,
        curves,
        points,
        distortion,
        deviation,
    })
}

fn stop_error(s: Stop, tool: Tool, element: usize) -> Diagnostic {
    match s {
        Stop::Budget => Diagnostic::error(
            "mgr::place::sampling",
            format!("placing the layout would take more than {BUDGET} samples"),
        )
        .with_help("sample more coarsely, or place a smaller layout"),
        Stop::Unreachable(t) => Diagnostic::error(
            if tool == Tool::Rope {
                "mgr::place::rope-too-long"
            } else {
                "mgr::place::compass-too-wide"
            },
            format!(
                "the {} cannot reach element {element}'s point at {:.1}° from its centre: no point of the stone is that far away in that direction",
                tool.name(),
                t.to_degrees()
            ),
        )
        .with_help("draw a smaller circle"),
    }
}

/// Paper: the layout element through the surface's map.
fn paper_curve(
    surface: &Surface,
    g: &Geometry,
    tol: f64,
    budget: &mut usize,
) -> Result<Vec<Sample>, Stop> {
    let map = |p: DVec2| Some((p, surface.point(p)));
    match *g {
        Geometry::Segment { a, b } => sample(|t| map(a.lerp(b, t)), 0.0, 1.0, 4, tol, budget),
        Geometry::Circle { center, radius } | Geometry::Arc { center, radius, .. } => {
            let (s, e, n) = sweep(g);
            sample(
                |t| map(center + radius * DVec2::new(t.cos(), t.sin())),
                s,
                e,
                n,
                tol,
                budget,
            )
        }
        Geometry::Point(p) => Ok(vec![(p, surface.point(p))]),
    }
}

/// The geodesic between two layout points: the development's line, or a great-circle arc.
fn geodesic_segment(
    surface: &Surface,
    a: DVec2,
    b: DVec2,
    tol: f64,
    budget: &mut usize,
) -> Result<Result<Vec<Sample>, Stop>, Diagnostic> {
    match surface {
        Surface::Hemisphere(h) => {
            let (pa, pb) = (surface.point(a) / h.radius, surface.point(b) / h.radius);
            let w = pa.cross(pb).length().atan2(pa.dot(pb));
            if w > PI - 1e-9 {
                return Err(Diagnostic::error(
                    "mgr::place::ambiguous-line",
                    "the ends of a line are opposite each other on the sphere: every great circle joins them",
                )
                .with_help("draw it as two lines through a point between"));
            }
            let at = move |t: f64| {
                let x = if w < 1e-9 {
                    pa.lerp(pb, t).normalize()
                } else {
                    (((1.0 - t) * w).sin() * pa + (t * w).sin() * pb) / w.sin()
                };
                let x = h.radius * x;
                Some((surface.to_layout(x), x))
            };
            Ok(sample(at, 0.0, 1.0, 4, tol, budget))
        }
        _ => Ok(sample(
            |t| {
                let p = a.lerp(b, t);
                Some((p, surface.point(p)))
            },
            0.0,
            1.0,
            4,
            tol,
            budget,
        )),
    }
}

/// Rope or compass: circles and arcs drawn about their centres, segments as geodesics.
fn drawn_curve(
    surface: &Surface,
    tool: Tool,
    reach: Reach,
    g: &Geometry,
    tol: f64,
    budget: &mut usize,
) -> Result<Result<Vec<Sample>, Stop>, Diagnostic> {
    match *g {
        Geometry::Segment { a, b } => geodesic_segment(surface, a, b, tol, budget),
        Geometry::Circle { center, radius } | Geometry::Arc { center, radius, .. } => {
            let c = SurfaceCircle::new(center, radius, reach);
            check_reach(surface, tool, &c)?;
            let (s, e, n) = sweep(g);
            Ok(sample(
                |t| c.at(surface, t).map(|p| (p, surface.point(p))),
                s,
                e,
                n,
                tol,
                budget,
            ))
        }
        Geometry::Point(p) => Ok(Ok(vec![(p, surface.point(p))])),
    }
}

/// Rope and compass limits known before drawing.
pub fn check_reach(surface: &Surface, tool: Tool, c: &SurfaceCircle) -> Result<(), Diagnostic> {
    if !(c.radius.is_finite() && c.radius > 0.0 && c.centre.is_finite()) {
        return Err(layout_error(format!(
            "a circle needs a finite centre and a positive radius, not {}",
            c.radius
        )));
    }
    match surface {
        Surface::Hemisphere(h) => {
            let from_top = c.centre.length();
            let rim = FRAC_PI_2 * h.radius;
            let Some(a) = c.angular_radius(h.radius) else {
                return Err(Diagnostic::error(
                    "mgr::place::compass-too-wide",
                    format!(
                        "a compass opened {:.1} mm is wider than the hemisphere's diameter of {:.1} mm",
                        c.radius,
                        2.0 * h.radius
                    ),
                )
                .with_help("open the compass less"));
            };
            let past = from_top + a * h.radius - rim;
            if tool == Tool::Rope && past > 1e-9 * h.radius && from_top <= rim {
                let limit = rim - from_top;
                return Err(Diagnostic::error(
                    "mgr::place::rope-too-long",
                    format!(
                        "a rope of {:.1} mm about a point {from_top:.1} mm from the top of the hemisphere reaches {past:.1} mm past its rim",
                        c.radius
                    ),
                )
                .with_help(format!(
                    "from that centre the longest rope that stays on the dome is {limit:.1} mm; from the top it is a quarter great circle, {rim:.1} mm"
                )));
            }
        }
        Surface::Cylinder(col) if tool == Tool::Rope => {
            let half = PI * col.radius;
            if c.radius > half * (1.0 + 1e-12) {
                return Err(Diagnostic::error(
                    "mgr::place::rope-too-long",
                    format!(
                        "a rope of {:.1} mm is longer than half the column's circumference ({half:.1} mm): stretched round it, it would slip to the shorter side",
                        c.radius
                    ),
                )
                .with_help(format!("use a rope of at most {half:.1} mm")));
            }
        }
        _ => {}
    }
    Ok(())
}

/// `None` when every point is on the stone, else the `does-not-fit` diagnostic, saying by how
/// much and where.
fn fit_error(
    surface: &Surface,
    points: impl IntoIterator<Item = DVec2>,
    slack: f64,
) -> Option<Diagnostic> {
    let mut worst = 0.0f64;
    let (mut lo, mut hi) = (DVec2::INFINITY, DVec2::NEG_INFINITY);
    let mut unplaceable = false;
    for p in points {
        if !p.is_finite() {
            unplaceable = true;
            continue;
        }
        worst = worst.max(surface.outside_by(p));
        lo = lo.min(p);
        hi = hi.max(p);
    }
    if worst <= slack && !unplaceable {
        return None;
    }
    let mut parts = Vec::new();
    if unplaceable {
        parts.push(
            "some of it has no place on the surface (coordinates that are not finite numbers)"
                .to_string(),
        );
    }
    let mut help = "make the layout smaller or move it onto the stone".to_string();
    let off = worst > slack;
    match surface {
        _ if !off => {}
        Surface::Cylinder(c) => {
            let turn = TAU * c.radius;
            let arc = turn * c.proud;
            let deg = |mm: f64| (mm / c.radius).to_degrees();
            let width = hi.x - lo.x;
            if width > arc + slack {
                let ex = width - arc;
                if c.proud >= 1.0 {
                    parts.push(format!(
                        "the layout is {width:.1} mm round but the column's circumference is {turn:.1} mm: it wraps past itself by {ex:.1} mm ({:.1}°)",
                        deg(ex)
                    ));
                } else {
                    parts.push(format!(
                        "the layout is {width:.1} mm round but the column stands proud of the wall for only {arc:.1} mm ({:.1}°) of its circumference: it wraps past that by {ex:.1} mm ({:.1}°)",
                        deg(arc),
                        deg(ex)
                    ));
                    help = format!(
                        "cut the paper to the part standing proud ({arc:.1} mm), or use a grid that closes within it"
                    );
                }
            } else {
                let half = 0.5 * arc;
                for (over, side) in [(-half - lo.x, "left"), (hi.x - half, "right")] {
                    if over > slack {
                        parts.push(format!(
                            "it reaches {over:.1} mm ({:.1}°) past the {} on the {side}",
                            deg(over),
                            if c.proud >= 1.0 { "back seam" } else { "wall" }
                        ));
                    }
                }
            }
            if -lo.y > slack {
                parts.push(format!("it reaches {:.1} mm below the base", -lo.y));
            }
            if hi.y - c.height > slack {
                parts.push(format!(
                    "it reaches {:.1} mm above the top",
                    hi.y - c.height
                ));
            }
        }
        Surface::Squinch(s) => {
            let half = 0.5 * s.width;
            let side = (-half - lo.x).max(hi.x - half);
            if side > slack {
                parts.push(format!(
                    "it reaches {side:.1} mm past a side of the squinch"
                ));
            }
            if -lo.y > slack {
                parts.push(format!("it reaches {:.1} mm below the bottom edge", -lo.y));
            }
            if hi.y - s.profile_length() > slack {
                parts.push(format!(
                    "it reaches {:.1} mm past the top of the curved part",
                    hi.y - s.profile_length()
                ));
            }
        }
        Surface::Hemisphere(_) => parts.push(format!(
            "it reaches {worst:.1} mm (along the surface) past the rim of the hemisphere"
        )),
        Surface::Archstone(_) => {
            parts.push(format!(
                "parts of it lie up to {worst:.1} mm outside the stone's outline"
            ));
            help = "clip the layout to the stone's outline (erase what does not fit, or merge it into the edge) or make it smaller".to_string();
        }
    }
    if off && parts.len() == usize::from(unplaceable) {
        parts.push(format!("it reaches {worst:.1} mm off the stone"));
    }
    Some(
        Diagnostic::error(
            "mgr::place::does-not-fit",
            format!(
                "the layout does not fit on the {}: {}",
                surface.name(),
                parts.join("; ")
            ),
        )
        .with_help(help),
    )
}

/// Gauss–Legendre nodes and weights on [0, 1], 5 points (from those on [−1, 1]).
const GL5: [(f64, f64); 5] = [
    (
        0.5 * (1.0 - 0.906_179_845_938_664),
        0.5 * 0.236_926_885_056_189_1,
    ),
    (
        0.5 * (1.0 - 0.538_469_310_105_683_1),
        0.5 * 0.478_628_670_499_366_5,
    ),
    (0.5, 0.5 * 0.568_888_888_888_888_9),
    (
        0.5 * (1.0 + 0.538_469_310_105_683_1),
        0.5 * 0.478_628_670_499_366_5,
    ),
    (
        0.5 * (1.0 + 0.906_179_845_938_664),
        0.5 * 0.236_926_885_056_189_1,
    ),
];

/// `t ↦ (c(t), c'(t))` for a layout element on `t ∈ [0, 1]`.
type Param<'a> = Box<dyn Fn(f64) -> (DVec2, DVec2) + 'a>;

/// A layout element as `t ∈ [0, 1] ↦ (c(t), c'(t))`, with its number of quadrature panels.
fn parametrise(g: &Geometry) -> Option<(Param<'_>, usize)> {
    match *g {
        Geometry::Segment { a, b } => Some((Box::new(move |t| (a.lerp(b, t), b - a)), 32)),
        Geometry::Circle { center, radius } | Geometry::Arc { center, radius, .. } => {
            let (s, e, n) = sweep(g);
            Some((
                Box::new(move |t| {
                    let th = s + t * (e - s);
                    let u = DVec2::new(th.cos(), th.sin());
                    (
                        center + radius * u,
                        radius * (e - s) * DVec2::new(-u.y, u.x),
                    )
                }),
                4 * n,
            ))
        }
        Geometry::Point(_) => None,
    }
}

/// The length on the surface of a layout element under the paper map (exact up to quadrature).
pub fn surface_length(surface: &Surface, g: &Geometry) -> f64 {
    let Some((c, panels)) = parametrise(g) else {
        return 0.0;
    };
    let mut sum = 0.0;
    for k in 0..panels {
        for (x, w) in GL5 {
            let t = (k as f64 + x) / panels as f64;
            let (p, v) = c(t);
            let (jx, jy) = surface.jacobian(p);
            sum += w * (jx * v.x + jy * v.y).length();
        }
    }
    sum / panels as f64
}

fn layout_length(g: &Geometry) -> f64 {
    match *g {
        Geometry::Segment { a, b } => (b - a).length(),
        Geometry::Circle { radius, .. } => TAU * radius,
        Geometry::Arc {
            radius, start, end, ..
        } => radius * (end - start),
        Geometry::Point(_) => 0.0,
    }
}

fn unsigned_angle(a: DVec3, b: DVec3) -> f64 {
    a.cross(b).length().atan2(a.dot(b))
}

/// The distortion of the paper map on these layout elements.
pub fn distortion(surface: &Surface, elements: &[Element]) -> Distortion {
    let mut d = Distortion::default();
    let (mut count, mut angle_samples, mut angle_sum) = (0usize, 0usize, 0.0);
    for e in elements {
        let Some((c, panels)) = parametrise(&e.geometry) else {
            continue;
        };
        let ll = layout_length(&e.geometry);
        if ll <= 0.0 {
            continue;
        }
        let ls = surface_length(surface, &e.geometry);
        let rel = (ls - ll).abs() / ll;
        d.max_length = d.max_length.max(rel);
        d.max_length_mm = d.max_length_mm.max((ls - ll).abs());
        d.mean_length += rel;
        count += 1;
        let samples = 4 * panels;
        for k in 0..=samples {
            let (p, v) = c(k as f64 / samples as f64);
            let rho = p.length();
            if rho <= 1e-9 * ll || v.length() == 0.0 {
                continue;
            }
            let r = p / rho;
            let (jx, jy) = surface.jacobian(p);
            let j = |w: DVec2| jx * w.x + jy * w.y;
            let flat = unsigned_angle(r.extend(0.0), v.extend(0.0));
            let err = (unsigned_angle(j(r), j(v)) - flat).abs();
            d.max_angle = d.max_angle.max(err);
            angle_sum += err;
            angle_samples += 1;
        }
    }
    if count > 0 {
        d.mean_length /= count as f64;
    }
    if angle_samples > 0 {
        d.mean_angle = angle_sum / angle_samples as f64;
    }
    d
}

/// Rope or compass circles against paper circles on a developable stone, 720 rays per turn.
pub fn deviation(surface: &Surface, elements: &[Element], reach: Reach) -> Deviation {
    let mut dev = Deviation::default();
    let (mut n, mut sum) = (0usize, 0.0);
    for (i, e) in elements.iter().enumerate() {
        let (center, radius) = match e.geometry {
            Geometry::Circle { center, radius } | Geometry::Arc { center, radius, .. } => {
                (center, radius)
            }
            _ => continue,
        };
        let (s, t, _) = sweep(&e.geometry);
        let rays = ((t - s) / TAU * 720.0).ceil().max(2.0) as usize;
        let c = SurfaceCircle::new(center, radius, reach);
        for k in 0..=rays {
            let th = s + (t - s) * k as f64 / rays as f64;
            let Some(p) = c.at(surface, th) else { continue };
            let d = ((p - center).length() - radius).abs();
            sum += d;
            n += 1;
            if d > dev.max_mm {
                dev.max_mm = d;
                dev.worst_element = i;
                dev.worst_point = surface.point(p);
            }
        }
    }
    if n > 0 {
        dev.mean_mm = sum / n as f64;
    }
    dev
}

/// Trace a circle (or the arc of it from `start` to `end`, layout angles at the centre) drawn
/// on the stone with `tool`, sampled to `tol` (mm).
pub fn trace(
    surface: &Surface,
    tool: Tool,
    circle: &SurfaceCircle,
    arc: Option<(f64, f64)>,
    tol: f64,
) -> Result<PlacedCurve, Diagnostic> {
    surface.validate()?;
    check_reach(surface, tool, circle)?;
    let (s, e) = arc.unwrap_or((0.0, TAU));
    if !(s.is_finite() && e.is_finite() && e > s && tol.is_finite() && tol > 0.0) {
        return Err(layout_error(format!(
            "an arc needs finite angles, increasing, and a positive tolerance, not {s}, {e}, {tol}"
        )));
    }
    let pieces = ((e - s) / TAU * 16.0).ceil().clamp(2.0, 16.0) as usize;
    let mut budget = BUDGET;
    let samples = sample(
        |t| circle.at(surface, t).map(|p| (p, surface.point(p))),
        s,
        e,
        pieces,
        tol,
        &mut budget,
    )
    .map_err(|st| stop_error(st, tool, 0))?;
    if let Some(d) = fit_error(surface, samples.iter().map(|s| s.0), 1e-9 * surface.size()) {
        return Err(d);
    }
    Ok(PlacedCurve {
        element: 0,
        label: None,
        layout: samples.iter().map(|s| s.0).collect(),
        points: samples.iter().map(|s| s.1).collect(),
        closed: arc.is_none(),
    })
}

/// Trace the geodesic between two layout points (a line drawn with a taut string).
pub fn trace_line(
    surface: &Surface,
    a: DVec2,
    b: DVec2,
    tol: f64,
) -> Result<PlacedCurve, Diagnostic> {
    surface.validate()?;
    if !(a.is_finite() && b.is_finite() && tol.is_finite() && tol > 0.0) {
        return Err(layout_error("a line needs finite ends".to_string()));
    }
    let mut budget = BUDGET;
    let samples = geodesic_segment(surface, a, b, tol, &mut budget)?
        .map_err(|st| stop_error(st, Tool::Rope, 0))?;
    if let Some(d) = fit_error(surface, samples.iter().map(|s| s.0), 1e-9 * surface.size()) {
        return Err(d);
    }
    Ok(PlacedCurve {
        element: 0,
        label: None,
        layout: samples.iter().map(|s| s.0).collect(),
        points: samples.iter().map(|s| s.1).collect(),
        closed: false,
    })
}

/// Where two circles drawn on the stone meet, in layout coordinates: the centres of the next
/// circles of a construction (§4.1: "the circles are drawn one by one based on the
/// intersection points of the former circles"). Intrinsic to the surface: on the hemisphere the
/// meeting of two small circles (exact), on developable stones in the development (exact for
/// geodesic circles; Newton's method from the crossings of sampled curves for circles of
/// straight reach). Ordered as [`crate::geom::intersect::circle_circle`]: first the point to
/// the left of the way from `a`'s centre to `b`'s, then the one to the right; tangent circles
/// give one point, separate or concentric ones none.
pub fn intersect(
    surface: &Surface,
    a: &SurfaceCircle,
    b: &SurfaceCircle,
) -> Result<Vec<DVec2>, Diagnostic> {
    surface.validate()?;
    for c in [a, b] {
        if !(c.radius.is_finite() && c.radius > 0.0 && c.centre.is_finite()) {
            return Err(layout_error(format!(
                "a circle needs a finite centre and a positive radius, not {}",
                c.radius
            )));
        }
    }
    let scale = a.radius + b.radius + (a.centre - b.centre).length();
    let mut pts = match surface {
        Surface::Hemisphere(h) => sphere_meet(surface, h.radius, a, b),
        _ if matches!(surface, Surface::Archstone(_))
            || (a.reach == Reach::AlongSurface && b.reach == Reach::AlongSurface) =>
        {
            let tol = crate::geom::Tol::floor(scale);
            crate::geom::intersect::circle_circle(a.centre, a.radius, b.centre, b.radius, &tol)
        }
        _ => numeric_meet(surface, a, b, scale),
    };
    let side = |p: DVec2| (b.centre - a.centre).perp_dot(p - a.centre);
    pts.sort_by(|p, q| side(*q).total_cmp(&side(*p)));
    Ok(pts)
}

fn sphere_meet(surface: &Surface, r: f64, a: &SurfaceCircle, b: &SurfaceCircle) -> Vec<DVec2> {
    let (Some(aa), Some(ab)) = (a.angular_radius(r), b.angular_radius(r)) else {
        return Vec::new();
    };
    let (n1, n2) = (surface.point(a.centre) / r, surface.point(b.centre) / r);
    let (d1, d2) = (aa.cos(), ab.cos());
    let n3 = n1.cross(n2);
    let nn = n3.length_squared();
    if nn < 1e-24 {
        return Vec::new();
    }
    // The line where the two circles' planes meet (unit sphere), then the sphere.
    let x0 = (d1 * n2.cross(n3) + d2 * n3.cross(n1)) / nn;
    let disc = (1.0 - x0.length_squared()) / nn;
    if disc < -1e-12 {
        return Vec::new();
    }
    if disc <= 1e-24 {
        return vec![surface.to_layout(r * x0.normalize())];
    }
    let t = disc.sqrt();
    vec![
        surface.to_layout(r * (x0 + t * n3)),
        surface.to_layout(r * (x0 - t * n3)),
    ]
}

fn numeric_meet(surface: &Surface, a: &SurfaceCircle, b: &SurfaceCircle, scale: f64) -> Vec<DVec2> {
    let n = 512;
    let ring = |c: &SurfaceCircle| -> Vec<Option<DVec2>> {
        (0..=n)
            .map(|k| c.at(surface, TAU * k as f64 / n as f64))
            .collect()
    };
    let (ra, rb) = (ring(a), ring(b));
    let f = |p: DVec2| {
        DVec2::new(
            a.measure(surface, p) - a.radius,
            b.measure(surface, p) - b.radius,
        )
    };
    let mut out: Vec<DVec2> = Vec::new();
    for wa in ra.windows(2) {
        let (Some(p0), Some(p1)) = (wa[0], wa[1]) else {
            continue;
        };
        for wb in rb.windows(2) {
            let (Some(q0), Some(q1)) = (wb[0], wb[1]) else {
                continue;
            };
            let (u, v) = (p1 - p0, q1 - q0);
            let den = u.perp_dot(v);
            if den == 0.0 {
                continue;
            }
            let s = (q0 - p0).perp_dot(v) / den;
            let t = (q0 - p0).perp_dot(u) / den;
            if !((0.0..=1.0).contains(&s) && (0.0..=1.0).contains(&t)) {
                continue;
            }
            // Newton's method on (|a| − ra, |b| − rb) = 0, derivatives by central differences.
            let mut p = p0 + s * u;
            let h = 1e-7 * scale;
            let mut ok = false;
            for _ in 0..60 {
                let fp = f(p);
                if fp.length() <= 1e-11 * scale {
                    ok = true;
                    break;
                }
                let dx = (f(p + DVec2::X * h) - f(p - DVec2::X * h)) / (2.0 * h);
                let dy = (f(p + DVec2::Y * h) - f(p - DVec2::Y * h)) / (2.0 * h);
                let det = dx.x * dy.y - dy.x * dx.y;
                if det.abs() < 1e-300 || !det.is_finite() {
                    break;
                }
                let step = DVec2::new(fp.x * dy.y - dy.x * fp.y, dx.x * fp.y - fp.x * dx.y) / det;
                p -= step;
            }
            if ok && !out.iter().any(|q| (*q - p).length() <= 1e-8 * scale) {
                out.push(p);
            }
        }
    }
    out
}
