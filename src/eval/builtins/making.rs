//! Making rules in the language: stones, tools, carving operations on defined parts, phases in
//! cut order, and the job that becomes G-code.

use std::rc::Rc;

use glam::DVec2;

use super::{opt, req, Args, Builtin, Ty, DEGENERATE, RANGE, TYPE};
use crate::diag::Diagnostic;
use crate::eval::interp::Interp;
use crate::eval::value::{Number, Value};
use crate::making::carve::Entry;
use crate::making::carve::{self, Cut, Side};
use crate::making::planes::{self, Part};
use crate::making::{materials, paths, Given, Making, Operation};
use crate::shape::Geometry;
use crate::toolpath::ir::{Stock, Tool, ToolKind, Toolpath};

pub(super) type R = Result<Value, Diagnostic>;

pub(super) fn making(m: Making) -> R {
    Ok(Value::Making(Rc::new(m)))
}

/// The length argument `name`, which must be greater than 0.
fn positive(a: &Args, name: &str) -> Result<f64, Diagnostic> {
    let i = a.slot(name);
    let what = name;
    let x = a.length(i)?;
    if !(x.is_finite() && x > 0.0) {
        return Err(a.error(
            i,
            RANGE,
            format!(
                "`{what}` must be greater than 0, found {}",
                Number::length(x)
            ),
        ));
    }
    Ok(x)
}

pub(super) fn opt_positive(a: &Args, name: &str, default: f64) -> Result<f64, Diagnostic> {
    if a.has(a.slot(name)) {
        positive(a, name)
    } else {
        Ok(default)
    }
}

/// `block(width, depth, thickness, material)`: a stone block, top face at z = 0.
fn block(_: &mut Interp, a: &Args) -> R {
    let (w, d, t) = (
        positive(a, "width")?,
        positive(a, "depth")?,
        positive(a, "thickness")?,
    );
    let at = a.slot("material");
    let material = if a.has(at) {
        let name = a.string(at)?;
        match materials::find(&name) {
            Some(m) => m.name.to_string(),
            None => {
                return Err(a
                    .error(
                        at,
                        "mgr::making::unknown-material",
                        format!("there is no material \"{name}\" in mgr's table"),
                    )
                    .with_help(format!(
                        "the table has {}; leave the material out to give every feed yourself",
                        materials::names()
                    )))
            }
        }
    } else {
        "stone".into()
    };
    making(Making::Stock(Stock::Block {
        width: w,
        depth: d,
        thickness: t,
        material,
    }))
}

/// A positive number argument `name`, when given.
fn opt_number(a: &Args, name: &str) -> Result<Option<f64>, Diagnostic> {
    let Some(i) = named(a, name) else {
        return Ok(None);
    };
    let v = a.scalar(i)?;
    if !(v.is_finite() && v > 0.0) {
        return Err(a.error(
            i,
            RANGE,
            format!("`{name}` must be greater than 0, found {v}"),
        ));
    }
    Ok(Some(v))
}

/// The slot of parameter `name` when this builtin has it and the call gave it.
pub(super) fn named(a: &Args, name: &str) -> Option<usize> {
    let i = a.builtin.params.iter().position(|p| p.name == name)?;
    a.has(i).then_some(i)
}

/// The cutting data a call gives by name — `feed`, `plunge`, `spindle` (numbers: mm/min and
/// rpm), `flutes`, `stepdown`, `entry` and `ramp` — for those of them its builtin has.
pub(super) fn given(a: &Args) -> Result<Given, Diagnostic> {
    let flutes = match named(a, "flutes") {
        Some(i) => Some(a.int_in(i, 1, 16)? as u32),
        None => None,
    };
    let stepdown = match named(a, "stepdown") {
        Some(_) => Some(positive(a, "stepdown")?),
        None => None,
    };
    let ramp = match named(a, "ramp") {
        Some(i) => {
            let r = a.angle(i)?;
            if !(r > 0.0 && r <= std::f64::consts::FRAC_PI_2) {
                return Err(a.error(i, RANGE, "`ramp` is an angle above 0° and at most 90°"));
            }
            Some(r)
        }
        None => None,
    };
    let entry = match named(a, "entry") {
        Some(i) => {
            let s = a.string(i)?;
            Some(match &*s {
                "plunge" => Entry::Plunge,
                "ramp" => Entry::Ramp(0.0),
                "helix" => Entry::Helix(0.0),
                other => {
                    return Err(a.error(
                        i,
                        RANGE,
                        format!("`entry` is \"plunge\", \"ramp\" or \"helix\", found \"{other}\""),
                    ))
                }
            })
        }
        None => None,
    };
    Ok(Given {
        feed: opt_number(a, "feed")?,
        plunge: opt_number(a, "plunge")?,
        spindle: opt_number(a, "spindle")?,
        flutes,
        stepdown,
        entry,
        ramp,
        stepover: None,
    })
}

/// A tool of a kind and diameter with the parameters every tool takes, by name: `flute`
/// (its cutting length), `flutes`, `feed`, `plunge`, `spindle`. What the call leaves out
/// comes from the stone's material when the tool carves.
pub(super) fn tool(a: &Args, kind: ToolKind, diameter: f64) -> R {
    tool_numbered(a, kind, diameter, None, Vec::new())
}

/// [`tool`], with a library's number and feeds per material.
pub(super) fn tool_numbered(
    a: &Args,
    kind: ToolKind,
    diameter: f64,
    number: Option<u32>,
    feeds: Vec<crate::making::MaterialFeeds>,
) -> R {
    let flute = opt_positive(a, "flute", (diameter * 3.0).max(10.0))?;
    let g = given(a)?;
    making(Making::Tool(
        Tool {
            number,
            kind,
            diameter,
            flute_length: flute,
            feed: g.feed.unwrap_or(Given::DEFAULT_FEED),
            plunge: g.plunge.unwrap_or(Given::DEFAULT_PLUNGE),
            spindle: g.spindle.unwrap_or(Given::DEFAULT_SPINDLE),
        },
        g,
        feeds,
    ))
}

fn flat(_: &mut Interp, a: &Args) -> R {
    let d = positive(a, "diameter")?;
    tool(a, ToolKind::Flat, d)
}

fn ball(_: &mut Interp, a: &Args) -> R {
    let d = positive(a, "diameter")?;
    tool(a, ToolKind::Ball, d)
}

fn drill_tool(_: &mut Interp, a: &Args) -> R {
    let d = positive(a, "diameter")?;
    tool(
        a,
        ToolKind::Drill {
            point: 118f64.to_radians(),
        },
        d,
    )
}

fn vbit(_: &mut Interp, a: &Args) -> R {
    let at_angle = a.slot("angle");
    let angle = a.angle(at_angle)?;
    if !(angle > 0.0 && angle < std::f64::consts::PI) {
        return Err(a.error(
            at_angle,
            RANGE,
            "`angle` (the included angle) must be between 0° and 180°",
        ));
    }
    let d = positive(a, "diameter")?;
    let at_tip = a.slot("tip");
    let tip = if a.has(at_tip) {
        a.length(at_tip)?
    } else {
        0.0
    };
    if !(0.0..d).contains(&tip) {
        return Err(a.error(
            at_tip,
            RANGE,
            "`tip` must be from 0 to less than the diameter",
        ));
    }
    tool(a, ToolKind::V { angle, tip }, d)
}

fn bull(_: &mut Interp, a: &Args) -> R {
    let d = positive(a, "diameter")?;
    let corner = positive(a, "corner")?;
    if corner > d / 2.0 {
        return Err(a.error(
            a.slot("corner"),
            RANGE,
            "`corner` must be at most half the diameter",
        ));
    }
    tool(a, ToolKind::Bull { corner }, d)
}

/// Argument `i` as a tool.
pub(super) fn tool_arg(a: &Args, i: usize) -> Result<Tool, Diagnostic> {
    tool_given(a, i).map(|(t, ..)| t)
}

/// A tool, the cutting data its call gave, and its library's per material.
type ToolGiven = (Tool, Given, Vec<crate::making::MaterialFeeds>);

/// Argument `i` as a tool, with the cutting data its call gave.
fn tool_given(a: &Args, i: usize) -> Result<ToolGiven, Diagnostic> {
    match a.value(i) {
        Some(Value::Making(m)) => match m.as_ref() {
            Making::Tool(t, g, f) => Ok((t.clone(), *g, f.clone())),
            other => Err(a.error(i, TYPE, format!("`tool` must be a tool, found {}", other.type_name()))),
        },
        Some(v) => Err(a.error(i, TYPE, format!("`tool` must be a tool, found {}", v.type_name()))
            .with_help("make one with `flat(2mm)`, `ball(3mm)`, `vbit(60deg, 6mm)`, `bull(6mm, 1mm)` or `drill(3mm)`")),
        None => Err(a.error(i, TYPE, "a tool is needed")),
    }
}

/// Depth of cut (positive, below the surface); a negative one would add material.
pub(super) fn depth_arg(a: &Args, i: usize, tool: &Tool) -> Result<f64, Diagnostic> {
    let d = a.length(i)?;
    if d < 0.0 {
        return Err(a
            .error(
                i,
                "mgr::making::adds-material",
                "a negative depth would put material back: carving only takes it away",
            )
            .with_help("depths are measured down from the surface and are positive"));
    }
    if d == 0.0 || !d.is_finite() {
        return Err(a.error(i, RANGE, "`depth` must be greater than 0"));
    }
    if d > tool.flute_length {
        return Err(a.error(
            i,
            "mgr::making::too-deep",
            format!(
                "the depth {} is beyond the tool's flute length {}",
                Number::length(d),
                Number::length(tool.flute_length)
            ),
        ));
    }
    Ok(d)
}

/// A V-bit asked to cut deeper than its cone: below the cone the groove would go on as wide
/// as the tool with straight walls, cut by the shank's edge — an error, with the deepest the
/// cone reaches.
fn past_the_cone(a: &Args, tool: &Tool, depth: f64) -> Result<(), Diagnostic> {
    let ToolKind::V { angle, tip } = tool.kind else {
        return Ok(());
    };
    let cone = (tool.diameter - tip).max(0.0) / 2.0 / (angle / 2.0).tan();
    if depth <= cone * (1.0 + 1e-9) {
        return Ok(());
    }
    Err(Diagnostic::error(
        "mgr::making::past-the-cone",
        format!(
            "the depth {} is past the V-bit's cone ({} deep at {} across): below it the groove would be {} wide with straight walls",
            Number::length(depth),
            Number::length(cone),
            Number::length(tool.diameter),
            Number::length(tool.diameter)
        ),
    )
    .with_label(a.span(a.slot("depth")), "this depth")
    .with_help(format!(
        "the largest depth this V-bit cuts is {} (its diameter / (2 tan(angle / 2))); engrave at most that deep, or use a wider V-bit",
        Number::length(cone)
    )))
}

fn stepdown(a: &Args) -> Result<Option<f64>, Diagnostic> {
    match named(a, "stepdown") {
        Some(_) => Ok(Some(positive(a, "stepdown")?)),
        None => Ok(None),
    }
}

/// A count refused before the moves are made, said on argument `i`.
fn too_many(a: &Args, i: usize, t: carve::TooMany, help: &str) -> Diagnostic {
    a.error(i, "mgr::making::too-many-moves", t.message())
        .with_help(help.to_string())
}

/// The step-down passes to `depth` with the call's `stepdown`, counted first.
fn passes_arg(a: &Args, depth: f64) -> Result<Vec<f64>, Diagnostic> {
    carve::passes(0.0, depth, stepdown(a)?)
        .map_err(|t| too_many(a, a.slot("stepdown"), t, "use a larger `stepdown`"))
}

/// Warnings for what the ring and pass caps left out.
fn warn_cut_short(i: &mut Interp, a: &Args, notes: Vec<String>) {
    for n in notes {
        i.warnings.push(
            Diagnostic::warning("mgr::making::cut-short", n)
                .with_label(a.call, "in this operation")
                .with_help("use a larger stepover, or carve the region in parts"),
        );
    }
}

/// The operation a call makes: its cut with the tool of argument `tool`, the cutting data the
/// tool's call gave overridden by this call's.
fn op(a: &Args, cut: Cut, tool: Tool, depth: f64) -> R {
    let (_, on_tool, feeds) = tool_given(a, a.slot("tool"))?;
    let given = given(a)?.or(on_tool);
    if let Err(t) = carve::check_moves(&cut) {
        return Err(
            Diagnostic::error("mgr::making::too-many-moves", t.message())
                .with_help("use a larger stepover or stepdown, or carve fewer lines at once"),
        );
    }
    making(Making::Operation(Operation {
        cut,
        tool,
        depth,
        at: Some(a.call),
        given,
        feeds,
        pocket: None,
    }))
}

/// `drill_at(points, tool, depth, stepdown)`: a hole at each point (a list or a shape's points).
fn drill_at(_: &mut Interp, a: &Args) -> R {
    let tool = tool_arg(a, a.slot("tool"))?;
    let depth = depth_arg(a, a.slot("depth"), &tool)?;
    let at = a.slot("points");
    let points: Vec<DVec2> = match a.value(at) {
        Some(Value::List(_)) => a.points(at)?,
        _ => a.shape(at)?.points().iter().map(|p| p.pos).collect(),
    };
    if points.is_empty() {
        return Err(a.error(at, DEGENERATE, "there are no points to drill"));
    }
    let cut = Cut {
        paths: Vec::new(),
        points,
        depths: passes_arg(a, depth)?,
        rule: format!("drill, depth {}", Number::length(depth)),
        one_way: false,
        floors: Vec::new(),
        surface: None,
        entry: Entry::Plunge,
    };
    op(a, cut, tool, depth)
}

pub(super) fn side_arg(a: &Args, i: usize) -> Result<Side, Diagnostic> {
    if !a.has(i) {
        return Ok(Side::Both);
    }
    let s = a.string(i)?;
    Side::parse(&s).ok_or_else(|| {
        a.error(
            i,
            RANGE,
            format!(
                "`side` is \"both\", \"left\", \"right\", \"inside\" or \"outside\", found \"{s}\""
            ),
        )
    })
}

/// `lead: r` on a profile (`side: "inside"` or `"outside"`): quarter circles of radius r into
/// and out of each closed path, on the side of its waste.
fn lead_arg(a: &Args, side: Side) -> Result<Option<f64>, Diagnostic> {
    let Some(i) = named(a, "lead") else {
        return Ok(None);
    };
    let r = positive(a, "lead")?;
    if !matches!(side, Side::Inside | Side::Outside) {
        return Err(a
            .error(
                i,
                RANGE,
                "a lead-in is for a profile: `side: \"inside\"` or `\"outside\"`",
            )
            .with_help("a groove along the lines has no waste side to lead in from"));
    }
    Ok(Some(r))
}

/// `engrave(shape, tool, depth, distance, side, stepdown)`: the tool on the lines (distance 0)
/// or along them at a distance m, to one side, both, or inside/outside closed shapes.
fn engrave(_: &mut Interp, a: &Args) -> R {
    let s = a.shape(a.slot("shape"))?;
    let tool = tool_arg(a, a.slot("tool"))?;
    let depth = depth_arg(a, a.slot("depth"), &tool)?;
    past_the_cone(a, &tool, depth)?;
    let at_m = a.slot("distance");
    let m = if a.has(at_m) { a.length(at_m)? } else { 0.0 };
    if m < 0.0 {
        return Err(a.error(at_m, RANGE, "`distance` must not be negative"));
    }
    let side = side_arg(a, a.slot("side"))?;
    let chains = paths::chains(&s);
    if chains.is_empty() {
        return Err(a.error(
            a.slot("shape"),
            DEGENERATE,
            "there are no lines or arcs to engrave",
        ));
    }
    let lead = lead_arg(a, side)?;
    let rule = if m == 0.0 {
        format!("engrave on the lines, depth {}", Number::length(depth))
    } else {
        format!(
            "engrave along the lines at {}, {}, depth {}",
            Number::length(m),
            side.name(),
            Number::length(depth)
        )
    };
    let cut = Cut {
        paths: carve::engrave_paths(&chains, m, side)
            .iter()
            .map(|p| match lead {
                Some(r) => carve::with_leads(p, r, side == Side::Outside),
                None => p.clone(),
            })
            .collect(),
        points: Vec::new(),
        depths: passes_arg(a, depth)?,
        rule,
        one_way: false,
        floors: Vec::new(),
        surface: None,
        entry: Entry::Plunge,
    };
    relative(a, a.slot("surface"), cut, tool, depth)
}

/// `pocket(shape, tool, depth, stepover, stepover_ratio, stepdown)`: clear the inside of each
/// closed loop of the shape with offset rings `stepover` apart (default 40 % of the diameter).
/// A loop the tool cannot enter is skipped with a warning naming it.
fn pocket(i: &mut Interp, a: &Args) -> R {
    let tool = tool_arg(a, a.slot("tool"))?;
    let depth = depth_arg(a, a.slot("depth"), &tool)?;
    let (at_over, at_ratio) = (a.slot("stepover"), a.slot("stepover_ratio"));
    let step = match (a.has(at_over), a.has(at_ratio)) {
        (true, true) => {
            return Err(a.error(
                at_ratio,
                TYPE,
                "give `stepover` or `stepover_ratio`, not both",
            ))
        }
        (true, false) => {
            let s = positive(a, "stepover")?;
            if s > tool.diameter {
                return Err(a.error(at_over, RANGE, format!(
                    "a stepover of {} is more than the tool's diameter {}: ridges would be left between the passes",
                    Number::length(s),
                    Number::length(tool.diameter)
                )).with_help("to leave ridges on purpose, engrave the lines instead"));
            }
            s
        }
        (false, true) => {
            let r = a.scalar(at_ratio)?;
            if !(r > 0.0 && r <= 1.0) {
                return Err(a.error(at_ratio, RANGE, format!("`stepover_ratio` is a fraction of the diameter above 0 and at most 1 (100 %), found {r}")));
            }
            r * tool.diameter
        }
        (false, false) => 0.4 * tool.diameter,
    };
    let loops = closed_parts(a, a.slot("shape"), "a pocket")?;
    let (at_pattern, at_angle) = (a.slot("pattern"), a.slot("angle"));
    let pattern = if a.has(at_pattern) {
        a.string(at_pattern)?.to_string()
    } else {
        "offset".into()
    };
    let angle = if a.has(at_angle) {
        a.angle(at_angle)?
    } else {
        0.0
    };
    if !matches!(pattern.as_str(), "offset" | "spiral" | "zigzag" | "linear") {
        return Err(a.error(
            at_pattern,
            RANGE,
            format!("`pattern` is \"offset\", \"spiral\", \"zigzag\" or \"linear\", found \"{pattern}\""),
        ));
    }
    let plan = crate::making::pocket::PocketPlan {
        parts: loops.clone(),
        pattern: pattern.clone(),
        angle,
    };
    let mut notes = Vec::new();
    let (rings, skipped) =
        crate::making::pocket::plan(&plan, tool.diameter / 2.0, step, &mut notes)
            .map_err(|t| too_many(a, at_over, t, "use a larger `stepover`"))?;
    for k in skipped {
        i.warnings.push(
            Diagnostic::warning(
                "mgr::making::tool-too-wide",
                format!(
                    "part {} of the pocket{} is narrower than the tool ({}): it is skipped",
                    k + 1,
                    where_is(&loops[k].outer),
                    Number::length(tool.diameter)
                ),
            )
            .with_label(a.span(a.slot("shape")), "the shape with this part")
            .with_label(a.span(a.slot("tool")), "this tool")
            .with_help("use a smaller tool for it"),
        );
    }
    warn_cut_short(i, a, notes);
    if let Some(s) = a.value(a.slot("shape")).and_then(super::to_shape) {
        if let Some(w) = union_of_faces(a, &s, loops.len()) {
            i.warnings.push(w);
        }
    }
    let cut = Cut {
        paths: rings,
        points: Vec::new(),
        depths: passes_arg(a, depth)?,
        rule: format!(
            "pocket ({pattern}), stepover {}, depth {}",
            Number::length(step),
            Number::length(depth)
        ),
        one_way: pattern == "linear",
        floors: Vec::new(),
        surface: None,
        entry: Entry::Plunge,
    };
    let made = relative(a, a.slot("surface"), cut, tool, depth)?;
    // Without a stepover of its own or a surface to follow, the stone's material decides it.
    let left_out = !a.has(at_over) && !a.has(at_ratio) && !a.has(a.slot("surface"));
    match &made {
        Value::Making(m) if left_out => match m.as_ref() {
            Making::Operation(o) => {
                let mut o = o.clone();
                o.pocket = Some(Rc::new(plan));
                making(Making::Operation(o))
            }
            _ => Ok(made),
        },
        _ => Ok(made),
    }
}

/// " (from (x0, y0) to (x1, y1))": where a loop lies, for a warning about it.
fn where_is(l: &paths::Path) -> String {
    use cavalier_contours::polyline::PlineSource;
    match l.extents() {
        Some(b) => format!(
            " (from {} to {})",
            Value::Point(DVec2::new(b.min_x, b.min_y)),
            Value::Point(DVec2::new(b.max_x, b.max_y))
        ),
        None => String::new(),
    }
}

/// A pocket clears the inside of its outlines whole: when they hold more closed faces of the
/// shape than outlines (stars touching at their points enclose the crosses between them), lines
/// inside were meant as walls, most likely.
fn union_of_faces(a: &Args, s: &crate::shape::Shape, outlines: usize) -> Option<Diagnostic> {
    let faces = crate::shape::arrangement::faces(s).len();
    (faces > outlines).then(|| {
        Diagnostic::warning(
            "mgr::making::pocket-holds-faces",
            format!(
                "the pocket clears {} as a whole: they hold {faces} closed faces of the shape, and the lines between them are cut away",
                crate::eval::value::counted(outlines, "outline")
            ),
        )
        .with_label(a.span(a.slot("shape")), "this shape")
        .with_help("to pocket each face alone, pocket the faces one by one: `for f in faces(shape) { pocket(f, tool, depth) }` as the phase's operations (`faces(shape, sides: n)` picks some)")
    })
}

/// The operation, with its depth measured from the surface of the carved stone given as
/// argument `i` (when it is): the deepest point is then the depth plus how far the surface under
/// the paths lies below the top face.
fn relative(a: &Args, i: usize, mut cut: Cut, tool: Tool, depth: f64) -> R {
    let Some(v) = a.value(i) else {
        return op(a, cut, tool, depth);
    };
    let stone = match v {
        Value::Making(m) => match m.as_ref() {
            Making::Carved(s) => s,
            other => {
                return Err(a.error(
                    i,
                    TYPE,
                    format!(
                        "`surface` must be a carved stone, found {}",
                        other.type_name()
                    ),
                ))
            }
        },
        other => {
            return Err(a
                .error(
                    i,
                    TYPE,
                    format!(
                        "`surface` must be a carved stone, found {}",
                        other.type_name()
                    ),
                )
                .with_help("the stone a phase function receives, or `simulate(job)`"))
        }
    };
    let surface = stone.surface();
    let lowest = cut
        .paths
        .iter()
        .flat_map(paths::steps)
        .map(|(p, _)| surface.z_at(p))
        .fold(0.0f64, f64::min);
    let deepest = depth - lowest;
    if deepest > tool.flute_length {
        return Err(a.error(
            a.slot("depth"),
            "mgr::making::too-deep",
            format!(
                "{} below the carved surface reaches {} below the top face, beyond the tool's flute length {}",
                Number::length(depth),
                Number::length(deepest),
                Number::length(tool.flute_length)
            ),
        ));
    }
    cut.rule.push_str(", from the carved surface");
    cut.surface = Some(std::sync::Arc::new(surface));
    op(a, cut, tool, deepest)
}

/// The parts a carving rule clears: a region's connected parts with their holes, or a U12
/// shape's closed loops.
fn closed_parts(a: &Args, i: usize, what: &str) -> Result<Vec<Part>, Diagnostic> {
    use cavalier_contours::polyline::PlineSource;
    let loops: Vec<Part> = match a.value(i) {
        Some(Value::Region(r)) => planes::parts(r),
        _ => paths::chains(&*a.shape(i)?)
            .into_iter()
            .filter(|p| p.is_closed())
            .map(Part::of_loop)
            .collect(),
    };
    if loops.is_empty() {
        return Err(a.error(
            i,
            DEGENERATE,
            format!("{what} needs closed shapes: there is no closed loop in this one"),
        ).with_help("a planar part is a region, or is bounded by a closed chain of lines and arcs, e.g. `polygon(...)` or `circle(...)`"));
    }
    Ok(loops)
}

/// A cut along rings that go to different depths; its deepest point, or `None` when no ring
/// goes below the surface.
fn ring_cut(
    rings: Vec<(paths::Path, f64)>,
    floors: Vec<f64>,
    step: Option<f64>,
    rule: impl FnOnce(f64) -> String,
) -> Result<Option<(Cut, f64)>, carve::TooMany> {
    let deepest = floors.iter().fold(0.0f64, |m, f| m.max(-f));
    if deepest <= 0.0 {
        return Ok(None);
    }
    let cut = Cut {
        paths: rings.into_iter().map(|(p, _)| p).collect(),
        points: Vec::new(),
        depths: carve::passes(0.0, deepest, step)?,
        rule: rule(deepest),
        one_way: false,
        floors,
        surface: None,
        entry: Entry::Plunge,
    };
    Ok(Some((cut, deepest)))
}

/// `vcarve(shape, tool, stepover, stepdown)`: V-carve the regions inside the closed loops: the
/// tip follows rings inset by s from the boundary at depth (s − tip/2) / tan(angle/2), so the
/// groove's edge meets the boundary and the deepest cut lies on the medial axis, at the
/// inscribed radius over tan(angle/2) — clamped to where the V reaches its full diameter.
fn vcarve(i: &mut Interp, a: &Args) -> R {
    let tool = tool_arg(a, a.slot("tool"))?;
    let ToolKind::V { angle, tip } = tool.kind else {
        return Err(a.error(
            a.slot("tool"),
            TYPE,
            format!("`vcarve` needs a V-bit, found a {}", tool.kind.name()),
        ));
    };
    let loops = closed_parts(a, a.slot("shape"), "V-carving")?;
    let at_over = a.slot("stepover");
    let step = if a.has(at_over) {
        positive(a, "stepover")?
    } else {
        (tool.diameter / 20.0).max(0.05)
    };
    let slope = (angle / 2.0).tan();
    let max_depth = (((tool.diameter - tip) / 2.0) / slope).min(tool.flute_length);
    let mut rings = Vec::new();
    let mut notes = Vec::new();
    for l in &loops {
        let first = (tip / 2.0).max(step / 2.0);
        carve::check_rings(&l.outer, first, step)
            .map_err(|t| too_many(a, at_over, t, "use a larger `stepover`"))?;
        rings.extend(l.inset_rings(first, step, &mut notes));
    }
    warn_cut_short(i, a, notes);
    let floors: Vec<f64> = rings
        .iter()
        .map(|(_, s)| -(((s - tip / 2.0).max(0.0)) / slope).min(max_depth))
        .collect();
    let step_down = stepdown(a)?;
    let rule = |deepest: f64| {
        format!(
            "V-carve the regions, {:.0}° tool, deepest {}",
            angle.to_degrees(),
            Number::length(deepest)
        )
    };
    let planned = ring_cut(rings, floors, step_down, rule)
        .map_err(|t| too_many(a, a.slot("stepdown"), t, "use a larger `stepdown`"))?;
    let Some((cut, deepest)) = planned else {
        return Err(a.error(
            a.slot("shape"),
            DEGENERATE,
            "the regions are too narrow to V-carve with this stepover",
        ));
    };
    op(a, cut, tool, deepest)
}

/// `surface(shape, tool, profile, stepover, stepdown)`: shape the regions inside the closed
/// loops by a depth profile — `profile(s)` gives the depth (a length) at distance s from the
/// boundary; the tool follows rings `stepover` apart at those depths.
fn surface(i: &mut Interp, a: &Args) -> R {
    let tool = tool_arg(a, a.slot("tool"))?;
    let loops = closed_parts(a, a.slot("shape"), "surfacing")?;
    let at_p = a.slot("profile");
    let profile = a.value(at_p).cloned().unwrap_or(Value::None);
    if !matches!(profile, Value::Func(_) | Value::Builtin(_)) {
        return Err(a
            .error(
                at_p,
                TYPE,
                format!(
                    "`profile` must be a function of the distance from the boundary, found {}",
                    profile.type_name()
                ),
            )
            .with_help("e.g. `surface(part, ball(3mm), fn(s) { min(s, 4mm) / 2 }, 0.5mm)`"));
    }
    let at_over = a.slot("stepover");
    let step = if a.has(at_over) {
        positive(a, "stepover")?
    } else {
        0.3 * tool.diameter
    };
    let r = tool.diameter / 2.0;
    let mut rings = Vec::new();
    let mut notes = Vec::new();
    for l in &loops {
        carve::check_rings(&l.outer, r, step)
            .map_err(|t| too_many(a, at_over, t, "use a larger `stepover`"))?;
        rings.extend(l.inset_rings(r, step, &mut notes));
    }
    warn_cut_short(i, a, notes);
    let mut floors = Vec::with_capacity(rings.len());
    for (_, s) in &rings {
        let arg = super::ArgVal {
            value: Value::Num(Number::length(*s)),
            span: a.span(at_p),
        };
        let v = i.call(&profile, vec![(None, arg)], a.span(at_p), a.span(at_p))?;
        let d = super::coerce_number(&v, crate::eval::Dim::LENGTH).ok_or_else(|| {
            a.error(
                at_p,
                TYPE,
                format!(
                    "`profile` must give a depth (a length), gave {}",
                    v.type_name()
                ),
            )
        })?;
        if d < 0.0 {
            return Err(a.error(at_p, "mgr::making::adds-material", format!("`profile` gives a negative depth ({}) at {} from the boundary: carving only takes material away", Number::length(d), Number::length(*s))));
        }
        if d > tool.flute_length {
            return Err(a.error(
                at_p,
                "mgr::making::too-deep",
                format!(
                    "`profile` goes to {}, beyond the tool's flute length",
                    Number::length(d)
                ),
            ));
        }
        floors.push(-d);
    }
    let step_down = stepdown(a)?;
    let rule = |deepest: f64| {
        format!(
            "surface by a depth profile, stepover {}, deepest {}",
            Number::length(step),
            Number::length(deepest)
        )
    };
    let planned = ring_cut(rings, floors, step_down, rule)
        .map_err(|t| too_many(a, a.slot("stepdown"), t, "use a larger `stepdown`"))?;
    let Some((cut, deepest)) = planned else {
        return Err(a.error(at_p, DEGENERATE, "the profile never goes below the surface"));
    };
    op(a, cut, tool, deepest)
}

/// The segments and arcs a job cuts, for pictures: `(phase, geometry)`.
pub fn cut_geometry(tp: &Toolpath) -> Vec<(u32, Geometry)> {
    use crate::toolpath::ir::Move;
    let mut out = Vec::new();
    for b in &tp.blocks {
        let mut from = glam::DVec3::new(0.0, 0.0, tp.safe_z);
        for m in &b.moves {
            match *m {
                Move::Linear(p) if (p.truncate() - from.truncate()).length() > 1e-9 => {
                    out.push((
                        b.phase,
                        Geometry::Segment {
                            a: from.truncate(),
                            b: p.truncate(),
                        },
                    ));
                }
                Move::Arc { to, center, ccw } => {
                    let r = (from.truncate() - center).length();
                    let ang = |p: DVec2| (p - center).y.atan2((p - center).x);
                    let (s, e) = if ccw {
                        (ang(from.truncate()), ang(to.truncate()))
                    } else {
                        (ang(to.truncate()), ang(from.truncate()))
                    };
                    let sweep = (e - s).rem_euclid(std::f64::consts::TAU);
                    let sweep = if sweep < 1e-12 {
                        std::f64::consts::TAU
                    } else {
                        sweep
                    };
                    out.push((
                        b.phase,
                        crate::shape::Element::arc(center, r, s, s + sweep).geometry,
                    ));
                }
                _ => {}
            }
            from = m.end();
        }
    }
    out
}

pub static BUILTINS: &[Builtin] = &[
    Builtin { name: "block", params: &[req("width", Ty::Length), req("depth", Ty::Length), req("thickness", Ty::Length), opt("material", Ty::Str)], variadic: false, ret: Ty::Any, doc: "a stone block, corner at x = y = 0, top face at z = 0; a `material` from mgr's table (marble, limestone, travertine, sandstone, granite, mdf, hardwood, softwood) gives its tools' feeds, speeds, passes and entries", run: block },
    Builtin { name: "flat", params: TOOL, variadic: false, ret: Ty::Any, doc: "a flat end mill (feed and plunge in mm/min, spindle in rpm; what is left out comes from the stone's material)", run: flat },
    Builtin { name: "ball", params: TOOL, variadic: false, ret: Ty::Any, doc: "a ball end mill", run: ball },
    Builtin { name: "vbit", params: &[req("angle", Ty::Angle), req("diameter", Ty::Length), opt("flute", Ty::Length), opt("feed", Ty::Number), opt("plunge", Ty::Number), opt("spindle", Ty::Number), opt("tip", Ty::Length), opt("flutes", Ty::Number)], variadic: false, ret: Ty::Any, doc: "a V-bit of an included angle, with an optional flat tip", run: vbit },
    Builtin { name: "bull", params: &[req("diameter", Ty::Length), req("corner", Ty::Length), opt("flute", Ty::Length), opt("feed", Ty::Number), opt("plunge", Ty::Number), opt("spindle", Ty::Number), opt("flutes", Ty::Number)], variadic: false, ret: Ty::Any, doc: "a bull-nose mill with a corner radius", run: bull },
    Builtin { name: "drill", params: TOOL, variadic: false, ret: Ty::Any, doc: "a drill", run: drill_tool },
    Builtin { name: "drill_at", params: &[req("points", Ty::Any), req("tool", Ty::Any), req("depth", Ty::Length), opt("stepdown", Ty::Length), opt("feed", Ty::Number), opt("plunge", Ty::Number), opt("spindle", Ty::Number)], variadic: false, ret: Ty::Any, doc: "carving rule: a hole at each point (a list, or a shape's points)", run: drill_at },
    Builtin { name: "engrave", params: &[req("shape", Ty::Shape), req("tool", Ty::Any), req("depth", Ty::Length), opt("distance", Ty::Length), opt("side", Ty::Str), opt("stepdown", Ty::Length), opt("surface", Ty::Any), opt("feed", Ty::Number), opt("plunge", Ty::Number), opt("spindle", Ty::Number), opt("entry", Ty::Str), opt("ramp", Ty::Angle), opt("lead", Ty::Length)], variadic: false, ret: Ty::Any, doc: "carving rule: the tool on the lines (distance 0) or along them at a distance m: \"both\", \"left\", \"right\", \"inside\", \"outside\"; with `surface: STONE` the depth is below that carved stone's surface; `entry: \"plunge\"`, `\"ramp\"` or `\"helix\"` at `ramp` degrees; `lead: r` leads a profile in and out on quarter circles", run: engrave },
    Builtin { name: "pocket", params: &[req("shape", Ty::Shape), req("tool", Ty::Any), req("depth", Ty::Length), opt("stepover", Ty::Length), opt("stepover_ratio", Ty::Number), opt("stepdown", Ty::Length), opt("pattern", Ty::Str), opt("angle", Ty::Angle), opt("surface", Ty::Any), opt("feed", Ty::Number), opt("plunge", Ty::Number), opt("spindle", Ty::Number), opt("entry", Ty::Str), opt("ramp", Ty::Angle)], variadic: false, ret: Ty::Any, doc: "carving rule: clear the inside of each closed loop: \"offset\" rings (default), one \"spiral\" path through them, \"zigzag\" or \"linear\" passes at `angle`, then a finishing pass; stepover default 40 % of the diameter; with `surface: STONE` the depth is below that carved stone's surface", run: pocket },
    Builtin { name: "vcarve", params: &[req("shape", Ty::Shape), req("tool", Ty::Any), opt("stepover", Ty::Length), opt("stepdown", Ty::Length), opt("feed", Ty::Number), opt("plunge", Ty::Number), opt("spindle", Ty::Number)], variadic: false, ret: Ty::Any, doc: "carving rule: V-carve the regions of closed loops, deepest on their medial axis (inscribed radius / tan(angle/2), clamped to the tool)", run: vcarve },
    Builtin { name: "surface", params: &[req("shape", Ty::Shape), req("tool", Ty::Any), req("profile", Ty::Func), opt("stepover", Ty::Length), opt("stepdown", Ty::Length), opt("feed", Ty::Number), opt("plunge", Ty::Number), opt("spindle", Ty::Number), opt("entry", Ty::Str), opt("ramp", Ty::Angle)], variadic: false, ret: Ty::Any, doc: "carving rule: shape the regions of closed loops by a depth profile, a function of the distance from the boundary", run: surface },
    Builtin { name: "phase", params: &[req("number", Ty::Number), req("name", Ty::Str), req("operations", Ty::Any)], variadic: false, ret: Ty::Any, doc: "a phase of the cut order: operations with one tool, or a function of the stone as the earlier phases left it that returns them", run: super::job::phase },
    Builtin { name: "machine", params: &[opt("name", Ty::Str), opt("feed", Ty::Number), opt("feed_z", Ty::Number), opt("rapid", Ty::Number), opt("rapid_z", Ty::Number), opt("accel", Ty::Number), opt("accel_z", Ty::Number), opt("junction", Ty::Length), opt("spindle_min", Ty::Number), opt("spindle_max", Ty::Number), opt("travel_x", Ty::Length), opt("travel_y", Ty::Length), opt("travel_z", Ty::Length), opt("tool_change", Ty::Number), opt("spin_up", Ty::Number)], variadic: false, ret: Ty::Any, doc: "a machine for a job's time estimate: highest feeds and rapids (mm/min, x and y, then z), accelerations (mm/s²), GRBL's junction deviation, spindle range (rpm), travel, seconds for a tool change and a spin-up; left out: a generic router's", run: super::job::machine },
    Builtin { name: "carve", params: &[req("stone", Ty::Any), req("phases", Ty::List), opt("safe", Ty::Length), opt("resolution", Ty::Length), opt("thickness", Ty::Length), opt("machine", Ty::Any)], variadic: false, ret: Ty::Any, doc: "the phases in order on a stone: a job that `emit` writes as G-code (LinuxCNC, GRBL, Mach3), a toolpath picture, a setup sheet and its time on `machine`; phases that read the stone see it simulated at `resolution` (0.1 mm). On a stone surface (`squinch`, `hemisphere`, `archstone`, `column`) the layout is its unfolded state, the tool stands on its normal and depths are measured along it; the stone is `thickness` (20 mm) deep behind the surface", run: super::job::carve_job },
];

/// The parameters of a tool with only a diameter.
const TOOL: &[super::Param] = &[
    req("diameter", Ty::Length),
    opt("flute", Ty::Length),
    opt("feed", Ty::Number),
    opt("plunge", Ty::Number),
    opt("spindle", Ty::Number),
    opt("flutes", Ty::Number),
];
