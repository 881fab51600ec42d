//! Placement in the language (thesis §4.1, "Placing on a Stone Surface"): stones as surface
//! values, a layout placed on one with paper, rope or compass, circles drawn and met on the
//! stone itself, and what can be read back from a placed layout — the paper's distortion, the
//! rope's deviation from paper, lengths and radii measured on the stone, the seam of a wrapped
//! strip. The geometry is `crate::place`; this file turns values into its arguments and its
//! diagnostics into ones that point at the call.

use std::f64::consts::PI;
use std::rc::Rc;

use glam::DVec2;

use super::{opt, req, Args, Builtin, Ty, RANGE, TYPE};
use crate::diag::Diagnostic;
use crate::eval::interp::Interp;
use crate::eval::value::{counted, Number, Value};
use crate::making::Making;
use crate::place::measure::{self, Measure};
use crate::place::{
    self, intersect, reach_of, Archstone, Cylinder, Hemisphere, Placed, Placement, Sampling,
    Squinch, Surface, SurfaceCircle, Tool,
};
use crate::shape::{Element, Shape};

type R = Result<Value, Diagnostic>;

const NOT_MEASURED: &str = "mgr::place::not-measured";
const NO_SEAM: &str = "mgr::place::no-seam";
const MISMATCH: &str = "mgr::place::mismatch";

fn surface_value(s: Surface, i: &Interp, a: &Args) -> R {
    s.validate().map_err(|d| blame(i, a, d, "this stone"))?;
    Ok(Value::Making(Rc::new(Making::Surface(s))))
}

fn placed_value(p: Placed) -> Value {
    Value::Making(Rc::new(Making::Placed(Box::new(p))))
}

/// A diagnostic of the place module, with a label on the call when it has none — or, when the
/// builtin runs inside a standard-library function, on the program's call of that function.
fn blame(i: &Interp, a: &Args, d: Diagnostic, what: &str) -> Diagnostic {
    if !d.labels.is_empty() {
        return d;
    }
    match i.library_caller() {
        Some((name, span, file)) => d
            .with_label(span, format!("{what}, in this call of `{name}`"))
            .in_file(&file),
        None => d.with_label(a.call, what),
    }
}

/// Argument `i` as a stone surface.
fn surface_arg(a: &Args, i: usize) -> Result<&Surface, Diagnostic> {
    let help = "make one with `column(radius, height)`, `squinch(a, b, angle, rise)`, `hemisphere(radius)`, `archstone(outline)`, `square_tile(width)` or `crown_tile(bottom, top, height)`";
    match a.value(i) {
        Some(Value::Making(m)) => match m.as_ref() {
            Making::Surface(s) => Ok(s),
            Making::Placed(p) => Err(a
                .error(
                    i,
                    TYPE,
                    format!(
                        "this is a layout placed on a {}, not a stone surface",
                        p.placement.surface.name()
                    ),
                )
                .with_help("the stone a placed layout `p` is on is `p.surface`")),
            other => Err(a
                .error(
                    i,
                    TYPE,
                    format!("a stone surface is needed, found {}", other.type_name()),
                )
                .with_help(help)),
        },
        Some(v) => Err(a
            .error(
                i,
                TYPE,
                format!("a stone surface is needed, found {}", v.type_name()),
            )
            .with_help(help)),
        None => Err(a
            .error(i, TYPE, "a stone surface is needed")
            .with_help(help)),
    }
}

/// Argument `i` as a placed layout.
fn placed_arg(a: &Args, i: usize) -> Result<&Placed, Diagnostic> {
    let help = "place a layout with `place(layout, surface, tool)`, or `paper`, `rope` or `compass` from `use placement`";
    match a.value(i) {
        Some(Value::Making(m)) => match m.as_ref() {
            Making::Placed(p) => Ok(p),
            other => Err(a
                .error(
                    i,
                    TYPE,
                    format!("a placed layout is needed, found {}", other.type_name()),
                )
                .with_help(help)),
        },
        Some(v) => Err(a
            .error(
                i,
                TYPE,
                format!("a placed layout is needed, found {}", v.type_name()),
            )
            .with_help(help)),
        None => Err(a
            .error(i, TYPE, "a placed layout is needed")
            .with_help(help)),
    }
}

/// Argument `i` as a tool name: "paper", "rope" or "compass".
fn tool_arg(a: &Args, i: usize, flexible: bool) -> Result<Tool, Diagnostic> {
    let name = a.string(i)?;
    match &*name {
        "paper" => Ok(Tool::Paper { flexible }),
        "rope" | "compass" if flexible => Err(a
            .error(
                i,
                RANGE,
                format!("only paper can be flexible, not a {name}"),
            )
            .with_help("drop `flexible: true`, or place with \"paper\"")),
        "rope" => Ok(Tool::Rope),
        "compass" => Ok(Tool::Compass),
        other => Err(a
            .error(
                i,
                RANGE,
                format!("`tool` is \"paper\", \"rope\" or \"compass\", found \"{other}\""),
            )
            .with_help("the thesis's three placement tools (§4.1)")),
    }
}

/// Argument `i` as one circle: its centre and radius (the tool's setting).
fn circle_arg(a: &Args, i: usize) -> Result<(DVec2, f64), Diagnostic> {
    let s = a.shape(i)?;
    match (s.circles(), s.lines().is_empty()) {
        ([c], true) => Ok((c.center, c.radius)),
        _ => Err(a
            .error(
                i,
                TYPE,
                format!(
                    "`{}` needs a shape of one circle (a centre and the tool's setting), found {}",
                    a.builtin.name,
                    s.summary()
                ),
            )
            .with_help("e.g. `circle(origin, 75mm)`")),
    }
}

fn length(v: f64) -> Value {
    Value::Num(Number::length(v))
}

/// `column(radius, height, proud)`: an engaged column, `proud` of its circumference standing
/// out of the wall (1, a free-standing column, when not given).
fn column(i: &mut Interp, a: &Args) -> R {
    let proud = if a.has(2) { a.scalar(2)? } else { 1.0 };
    let s = Cylinder {
        radius: a.length(0)?,
        height: a.length(1)?,
        proud,
    };
    surface_value(s.into(), i, a)
}

/// `squinch(a, b, angle, rise)`: a curved squinch raised on a triangular plan cell.
fn squinch(i: &mut Interp, a: &Args) -> R {
    let s = Squinch::from_plan(a.length(0)?, a.length(1)?, a.angle(2)?, a.length(3)?)
        .map_err(|d| blame(i, a, d, "this squinch"))?;
    surface_value(s.into(), i, a)
}

fn hemisphere(i: &mut Interp, a: &Args) -> R {
    surface_value(
        Hemisphere {
            radius: a.length(0)?,
        }
        .into(),
        i,
        a,
    )
}

/// `archstone(outline)`: a flat stone whose face is a polygon: a list of its corners in order,
/// or a polygon shape.
fn archstone(i: &mut Interp, a: &Args) -> R {
    let corners = match a.value(0) {
        Some(Value::List(_)) => a.points(0)?,
        _ => super::constructions::vertex_list(&*a.shape(0)?),
    };
    surface_value(
        Archstone {
            outline: corners,
            plane: place::Plane::default(),
        }
        .into(),
        i,
        a,
    )
}

fn square_tile(i: &mut Interp, a: &Args) -> R {
    surface_value(Archstone::square(a.length(0)?).into(), i, a)
}

fn crown_tile(i: &mut Interp, a: &Args) -> R {
    let (b, t, h) = (a.length(0)?, a.length(1)?, a.length(2)?);
    surface_value(Archstone::crown(b, t, h).into(), i, a)
}

/// `place(layout, surface, tool, flexible, sampling)`: the layout, drawn in the unfolded state,
/// taken onto the stone by the tool.
fn place_fn(i: &mut Interp, a: &Args) -> R {
    let layout = a.shape(0)?;
    let surface = surface_arg(a, 1)?.clone();
    let flexible = if a.has(3) { a.bool(3)? } else { false };
    let tool = tool_arg(a, 2, flexible)?;
    let sampling = if a.has(4) {
        Sampling { rel: a.scalar(4)? }
    } else {
        Sampling::default()
    };
    let placement = place::place(&layout, &surface, tool, sampling).map_err(|d| {
        if d.code == "mgr::place::sampling" && a.has(4) && i.library_caller().is_none() {
            d.with_label(a.span(4), "this sampling")
        } else {
            blame(i, a, d, "placing this layout")
        }
    })?;
    Ok(placed_value(Placed {
        layout: (*layout).clone(),
        placement,
        sampling,
    }))
}

/// `distortion(placed)`: [largest relative length error, largest angle error, largest length
/// error in mm] of a paper placement.
fn distortion(_: &mut Interp, a: &Args) -> R {
    let p = placed_arg(a, 0)?;
    let Some(d) = p.placement.distortion else {
        return Err(a
            .error(
                0,
                NOT_MEASURED,
                format!(
                    "distortion is measured for paper placements; this layout was placed by {}",
                    p.placement.tool.name()
                ),
            )
            .with_help(
                "`deviation(p)` compares a rope's or a compass's circles with paper's; `radius_on(p)` measures the circles",
            ));
    };
    Ok(Value::list(vec![
        Value::Num(Number::scalar(d.max_length)),
        Value::Num(Number::angle(d.max_angle)),
        length(d.max_length_mm),
    ]))
}

/// `deviation(placed)`: how far a rope's (or a compass's) circles are from the paper's, at
/// most, along the surface (mm).
fn deviation(_: &mut Interp, a: &Args) -> R {
    let p = placed_arg(a, 0)?;
    let Some(d) = p.placement.deviation else {
        let why = match p.placement.tool {
            Tool::Paper { .. } => {
                "this layout was placed by paper, which draws paper's circles".to_string()
            }
            _ => format!(
                "paper cannot lie on a {}, so there are no paper circles to compare with",
                p.placement.surface.name()
            ),
        };
        return Err(a
            .error(
                0,
                NOT_MEASURED,
                format!("the deviation from paper's circles is measured for a rope or a compass on a stone paper can lie on: {why}"),
            )
            .with_help(
                "`radius_on(p, \"surface\")` and `radius_on(p, \"straight\")` measure how far the circles reach along the stone and straight",
            ));
    };
    Ok(length(d.max_mm))
}

/// A placed layout's curves and points one by one, each as a placed layout of one element.
fn split(p: &Placed) -> Vec<Placed> {
    let elements = p.layout.elements();
    let pl = &p.placement;
    let reach = reach_of(pl.tool, &pl.surface);
    let one = |e: &Element| -> (Shape, Vec<Element>) {
        let single = vec![e.clone()];
        (Shape::from_elements(single.clone()), single)
    };
    let mut out: Vec<(usize, Placed)> = Vec::new();
    for c in &pl.curves {
        let Some(e) = elements.get(c.element) else {
            continue;
        };
        let (layout, single) = one(e);
        let mut curve = c.clone();
        curve.element = 0;
        out.push((
            c.element,
            Placed {
                layout,
                placement: Placement {
                    surface: pl.surface.clone(),
                    tool: pl.tool,
                    curves: vec![curve],
                    points: Vec::new(),
                    distortion: pl
                        .distortion
                        .map(|_| place::tools::distortion(&pl.surface, &single)),
                    deviation: pl
                        .deviation
                        .map(|_| place::tools::deviation(&pl.surface, &single, reach)),
                },
                sampling: p.sampling,
            },
        ));
    }
    for q in &pl.points {
        let Some(e) = elements.get(q.element) else {
            continue;
        };
        let (layout, _) = one(e);
        let mut point = q.clone();
        point.element = 0;
        out.push((
            q.element,
            Placed {
                layout,
                placement: Placement {
                    surface: pl.surface.clone(),
                    tool: pl.tool,
                    curves: Vec::new(),
                    points: vec![point],
                    distortion: pl.distortion.map(|_| Default::default()),
                    deviation: pl.deviation.map(|_| Default::default()),
                },
                sampling: p.sampling,
            },
        ));
    }
    out.sort_by_key(|(k, _)| *k);
    out.into_iter().map(|(_, p)| p).collect()
}

/// `curves(placed)`: one placed layout per element, in the layout's element order.
fn curves(_: &mut Interp, a: &Args) -> R {
    let p = placed_arg(a, 0)?;
    Ok(Value::list(
        split(p).into_iter().map(placed_value).collect(),
    ))
}

/// `unfolded(placed, tolerance)`: where the placed curves lie in the stone's unfolded state —
/// what a carving on the stone follows. Paper puts the layout's own points on the stone, so it
/// is the layout; the rope's and the compass's circles are traced again, as polylines whose
/// chords stay within `tolerance` (0.01 mm) of the curves in space (a placement's own samples
/// are as fine as a picture needs, not a cut).
fn unfolded(_: &mut Interp, a: &Args) -> R {
    let p = placed_arg(a, 0)?;
    if let crate::place::Tool::Paper { .. } = p.placement.tool {
        return Ok(Value::Shape(std::sync::Arc::new(p.layout.clone())));
    }
    let tol = if a.has(1) {
        let t = a.length(1)?;
        if !(t.is_finite() && t > 0.0) {
            return Err(a.error(1, RANGE, "`tolerance` must be greater than 0"));
        }
        t
    } else {
        0.01
    };
    let surface = &p.placement.surface;
    let fine = crate::place::place(
        &p.layout,
        surface,
        p.placement.tool,
        crate::place::Sampling {
            rel: tol / surface.size(),
        },
    )
    .map_err(|d| d.with_label(a.span(0), "placed here"))?;
    let mut elements = Vec::new();
    for c in &fine.curves {
        for w in c.layout.windows(2) {
            if (w[1] - w[0]).length() > 1e-9 {
                elements.push(crate::shape::Element::segment(w[0], w[1]));
            }
        }
    }
    for q in &fine.points {
        elements.push(crate::shape::Element::point(q.layout));
    }
    Ok(Value::Shape(std::sync::Arc::new(
        crate::shape::Shape::from_elements(elements),
    )))
}

/// `surface_length(x, surface)`: the length on the stone of a placed layout's curves, or of a
/// shape's elements under the paper map of a surface.
fn surface_length(_: &mut Interp, a: &Args) -> R {
    if let Some(Value::Making(m)) = a.value(0) {
        if let Making::Placed(p) = m.as_ref() {
            if a.has(1) {
                return Err(a.error(
                    1,
                    TYPE,
                    "a placed layout is measured on the stone it is placed on: give no `surface`",
                ));
            }
            let pl = &p.placement;
            let elements = p.layout.elements();
            let mut sum = 0.0;
            for c in &pl.curves {
                let Some(e) = elements.get(c.element) else {
                    continue;
                };
                let Some(l) = measure::drawn_length(&pl.surface, pl.tool, &e.geometry) else {
                    return Err(a.error(
                        0,
                        NOT_MEASURED,
                        format!(
                            "the {} cannot draw element {} of the layout, so its length is unknown",
                            pl.tool.name(),
                            c.element
                        ),
                    ));
                };
                sum += l;
            }
            return Ok(length(sum));
        }
    }
    let s = a.shape(0)?;
    if !a.has(1) {
        return Err(a
            .error(
                0,
                TYPE,
                "a shape's length on a stone needs the stone",
            )
            .with_help("`surface_length(shape, surface)` measures it under the paper map; or measure a placed layout"));
    }
    let surface = surface_arg(a, 1)?;
    let sum: f64 = s
        .elements()
        .iter()
        .map(|e| place::tools::surface_length(surface, &e.geometry))
        .sum();
    Ok(length(sum))
}

/// `radius_on(placed, measure)`: [shortest, longest] distance of the placed circles' points
/// from their centres, "surface" (along the stone, as a rope measures; the default) or
/// "straight" (as a compass's opening).
fn radius_on(_: &mut Interp, a: &Args) -> R {
    let p = placed_arg(a, 0)?;
    let how = if a.has(1) {
        match &*a.string(1)? {
            "surface" => Measure::Along,
            "straight" => Measure::Straight,
            other => {
                return Err(a.error(
                    1,
                    RANGE,
                    format!("`measure` is \"surface\" or \"straight\", found \"{other}\""),
                ))
            }
        }
    } else {
        Measure::Along
    };
    let Some((lo, hi)) = measure::reach_range(&p.placement, &p.layout, how) else {
        return Err(a
            .error(
                0,
                TYPE,
                "`radius_on` measures placed circles and arcs; this placed layout has none",
            )
            .with_help("take one circle of a placed layout with `curves(p)[k]`"));
    };
    Ok(Value::list(vec![length(lo), length(hi)]))
}

/// `gap(a, b)`: the largest distance in space between two placements' curves, curve by curve.
fn gap(_: &mut Interp, a: &Args) -> R {
    let (p, q) = (placed_arg(a, 0)?, placed_arg(a, 1)?);
    let work = measure::gap_work(&p.placement, &q.placement);
    if work > measure::GAP_BUDGET {
        return Err(a
            .error(
                1,
                "mgr::place::sampling",
                format!(
                    "comparing these placements would take {work} distance computations, more than {}",
                    measure::GAP_BUDGET
                ),
            )
            .with_help("place the layouts with a coarser `sampling` to compare them"));
    }
    measure::gap(&p.placement, &q.placement)
        .map(length)
        .ok_or_else(|| {
            a.error(
                1,
                MISMATCH,
                format!(
                    "the placements do not match curve for curve: {} and {} against {} and {}",
                    counted(p.placement.curves.len(), "curve"),
                    counted(p.placement.points.len(), "point"),
                    counted(q.placement.curves.len(), "curve"),
                    counted(q.placement.points.len(), "point")
                ),
            )
            .with_help("compare two placements of the same layout")
        })
}

/// `seam_gap(placed)`: for a strip wrapped round a whole column, the largest gap in space
/// between its curves' ends on its two ends (0 when the wrapped grid closes).
fn seam_gap(_: &mut Interp, a: &Args) -> R {
    let p = placed_arg(a, 0)?;
    let Surface::Cylinder(c) = &p.placement.surface else {
        return Err(a
            .error(
                0,
                NO_SEAM,
                format!(
                    "only a strip wrapped round a column meets itself; this layout is on a {}",
                    p.placement.surface.name()
                ),
            )
            .with_help("place the strip on a `column`"));
    };
    let turn = 2.0 * PI * c.radius;
    if c.proud < 1.0 {
        return Err(a
            .error(
                0,
                NO_SEAM,
                format!(
                    "the column stands proud of the wall for {:.1} mm of its {turn:.1} mm circumference: a strip on it cannot meet itself",
                    turn * c.proud
                ),
            )
            .with_help("wrap the strip round a whole column, `column(radius, height)`, to see whether it closes"));
    }
    // The drawn extent (arcs as drawn, not their whole circles).
    let (lo, hi) = p
        .layout
        .elements()
        .iter()
        .map(|e| e.bounds())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), (a, b)| {
            (lo.min(a.x), hi.max(b.x))
        });
    let (lo, hi) = if lo <= hi { (lo, hi) } else { (0.0, 0.0) };
    if ((hi - lo) - turn).abs() > 1e-9 * turn {
        return Err(a
            .error(
                0,
                NO_SEAM,
                format!(
                    "the layout runs {:.3} mm round the column but its circumference is {turn:.3} mm: its ends do not meet",
                    hi - lo
                ),
            )
            .with_help("a strip as long as the circumference, from −πR to πR, meets itself at the back"));
    }
    match measure::seam(&p.placement, lo, hi) {
        Some((_, _, g)) => Ok(length(g)),
        None => Err(a.error(
            0,
            NO_SEAM,
            "curves reach one end of the strip and none reach the other: the wrapped grid cannot close",
        )),
    }
}

/// `meet(a, b, surface, tool)`: where two circles drawn on the stone by the tool meet.
fn meet(i: &mut Interp, a: &Args) -> R {
    let (ca, ra) = circle_arg(a, 0)?;
    let (cb, rb) = circle_arg(a, 1)?;
    let surface = surface_arg(a, 2)?;
    let tool = tool_arg(a, 3, false)?;
    let reach = reach_of(tool, surface);
    let (x, y) = (
        SurfaceCircle::new(ca, ra, reach),
        SurfaceCircle::new(cb, rb, reach),
    );
    let pts = intersect(surface, &x, &y).map_err(|d| blame(i, a, d, "these circles"))?;
    Ok(Value::list(pts.into_iter().map(Value::Point).collect()))
}

/// `divide_on(circle, n, surface, tool, angle)`: n points dividing the circle the tool draws on
/// the stone into equal angles at its centre.
fn divide_on(i: &mut Interp, a: &Args) -> R {
    let (c, r) = circle_arg(a, 0)?;
    let n = a.int_in(1, 1, 10_000)? as usize;
    let surface = surface_arg(a, 2)?;
    let tool = tool_arg(a, 3, false)?;
    let start = if a.has(4) { a.angle(4)? } else { 0.0 };
    let sc = SurfaceCircle::new(c, r, reach_of(tool, surface));
    place::tools::check_reach(surface, tool, &sc).map_err(|d| blame(i, a, d, "this circle"))?;
    let pts = measure::divide_on(surface, tool, c, r, n, start).ok_or_else(|| {
        blame(
            i,
            a,
            Diagnostic::error(
                if tool == Tool::Rope {
                    "mgr::place::rope-too-long"
                } else {
                    "mgr::place::compass-too-wide"
                },
                format!(
                    "the {} cannot reach all the way round this circle on the {}",
                    tool.name(),
                    surface.name()
                ),
            )
            .with_help("draw a smaller circle"),
            "this circle",
        )
    })?;
    Ok(Value::list(pts.into_iter().map(Value::Point).collect()))
}

#[rustfmt::skip]
pub static BUILTINS: &[Builtin] = &[
    Builtin { name: "column", params: &[req("radius", Ty::Length), req("height", Ty::Length), opt("proud", Ty::Number)], variadic: false, ret: Ty::Any, doc: "a column's surface (thesis §4.1): a vertical cylinder, base at height 0, `proud` of its circumference (default 1) standing out of the wall, centred on the front; layout x is arc length round it, y height", run: column },
    Builtin { name: "squinch", params: &[req("a", Ty::Length), req("b", Ty::Length), req("angle", Ty::Angle), req("rise", Ty::Length)], variadic: false, ret: Ty::Any, doc: "a curved squinch raised on a triangular plan cell (two edges meeting at an angle, and a rise): flat, then curving towards the viewer back to the cell's corner; layout x along the bottom edge, y up the profile", run: squinch },
    Builtin { name: "hemisphere", params: &[req("radius", Ty::Length)], variadic: false, ret: Ty::Any, doc: "a hemispherical stone; layout coordinates are the azimuthal equidistant map about its top (distance from the top along the surface, azimuth)", run: hemisphere },
    Builtin { name: "archstone", params: &[req("outline", Ty::Any)], variadic: false, ret: Ty::Any, doc: "a flat stone whose face is a polygon (a list of its corners, or a polygon shape); layout coordinates are the face's", run: archstone },
    Builtin { name: "square_tile", params: &[req("width", Ty::Length)], variadic: false, ret: Ty::Any, doc: "a square archstone of a width, its bottom edge centred on the origin", run: square_tile },
    Builtin { name: "crown_tile", params: &[req("bottom", Ty::Length), req("top", Ty::Length), req("height", Ty::Length)], variadic: false, ret: Ty::Any, doc: "the acute crown archstone: a symmetric trapezoid `bottom` wide at the intrados, `top` wide at the extrados, its bottom edge centred on the origin", run: crown_tile },
    Builtin { name: "place", params: &[req("layout", Ty::Shape), req("surface", Ty::Any), req("tool", Ty::Str), opt("flexible", Ty::Bool), opt("sampling", Ty::Number)], variadic: false, ret: Ty::Any, doc: "a layout drawn in the unfolded state placed on a stone by \"paper\" (its lines through the development; `flexible: true` stretches it over a hemisphere), \"rope\" (circles of the rope's length along the surface, lines as taut strings) or \"compass\" (circles of a straight opening); sampled to `sampling` (1e-3) of the layout's size", run: place_fn },
    Builtin { name: "unfolded", params: &[req("placed", Ty::Any), opt("tolerance", Ty::Length)], variadic: false, ret: Ty::Shape, doc: "where a placed layout's curves lie in the stone's unfolded state, for carving on the stone: the layout itself for paper, the circles traced again as polylines within `tolerance` (0.01 mm) of them in space for rope and compass", run: unfolded },
    Builtin { name: "distortion", params: &[req("placed", Ty::Any)], variadic: false, ret: Ty::List, doc: "of a paper placement: [largest relative length error, largest angle error, largest length error in mm] of its elements on the stone", run: distortion },
    Builtin { name: "deviation", params: &[req("placed", Ty::Any)], variadic: false, ret: Ty::Length, doc: "of a rope or compass placement on a stone paper can lie on: how far its circles are from paper's at most, along the surface", run: deviation },
    Builtin { name: "curves", params: &[req("placed", Ty::Any)], variadic: false, ret: Ty::List, doc: "a placed layout's elements one by one, each a placed layout of one element, in the layout's element order", run: curves },
    Builtin { name: "surface_length", params: &[req("x", Ty::Any), opt("surface", Ty::Any)], variadic: false, ret: Ty::Length, doc: "the length on the stone of a placed layout's curves, or of a shape under a surface's paper map", run: surface_length },
    Builtin { name: "radius_on", params: &[req("placed", Ty::Any), opt("measure", Ty::Str)], variadic: false, ret: Ty::List, doc: "[shortest, longest] distance of placed circles' points from their centres: along the \"surface\" (default, as a rope measures) or \"straight\" (as a compass opens)", run: radius_on },
    Builtin { name: "gap", params: &[req("a", Ty::Any), req("b", Ty::Any)], variadic: false, ret: Ty::Length, doc: "the largest distance in space between two placements' curves, curve by curve (0 when they draw the same curves)", run: gap },
    Builtin { name: "seam_gap", params: &[req("placed", Ty::Any)], variadic: false, ret: Ty::Length, doc: "for a strip as long as the circumference wrapped round a whole column: the largest gap in space where its two ends meet (0 when the grid closes)", run: seam_gap },
    Builtin { name: "meet", params: &[req("a", Ty::Shape), req("b", Ty::Shape), req("surface", Ty::Any), req("tool", Ty::Str)], variadic: false, ret: Ty::List, doc: "where two circles (centre and setting) drawn on the stone by a tool meet, in layout coordinates: first the one left of the way from a's centre to b's", run: meet },
    Builtin { name: "divide_on", params: &[req("circle", Ty::Shape), req("n", Ty::Number), req("surface", Ty::Any), req("tool", Ty::Str), opt("angle", Ty::Angle)], variadic: false, ret: Ty::List, doc: "n points dividing the circle a tool draws on the stone into equal angles at its centre, from `angle` (on a hemisphere measured from the meridian: the centre's azimuth points away from the top)", run: divide_on },
];
