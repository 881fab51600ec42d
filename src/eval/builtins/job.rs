//! Phases and the carving job: the phases in program order on a stone, each operation's
//! cutting data settled from what the program gave and the stone's material, the toolpath
//! made block by block, and the stone simulated for phases that read it.

use std::rc::Rc;

use glam::{DVec2, DVec3};

use super::making::{making, named, opt_positive, R};
use super::{Args, DEGENERATE, RANGE, TYPE};
use crate::diag::Diagnostic;
use crate::eval::interp::Interp;
use crate::eval::value::{Number, Value};
use crate::making::carve::{self, Cut, Entry};
use crate::making::materials::Material;
use crate::making::{materials, Given, Making, Operation};
use crate::toolpath::ir::{Block, Stock, Tool, ToolKind, ToolSheet, Toolpath};

/// `phase(number, name, operations)`: operations with one tool, numbered as the thesis numbers
/// the phases of a carving. `operations` may be a function of the stone as the earlier phases
/// left it, returning the operations: definitions that read the carved stone.
pub(super) fn phase(_: &mut Interp, a: &Args) -> R {
    let number = a.int_in(a.slot("number"), 1, 1000)? as u32;
    let name = a.string(a.slot("name"))?.to_string();
    let at = a.slot("operations");
    if let Some(body @ (Value::Func(_) | Value::Builtin(_))) = a.value(at) {
        return making(Making::LaterPhase {
            number,
            name,
            body: crate::making::Later(Rc::new(body.clone())),
        });
    }
    let items = a.list(at)?;
    let (tool, ops) = phase_ops(a, at, number, &items)?;
    making(Making::Phase {
        number,
        name,
        tool,
        ops,
    })
}

/// The operations of phase `number`, checked: at least one, all with one tool.
fn phase_ops(
    a: &Args,
    at: usize,
    number: u32,
    items: &[Value],
) -> Result<(Tool, Vec<Operation>), Diagnostic> {
    let mut ops = Vec::new();
    for v in items {
        match v {
            Value::Making(m) if matches!(m.as_ref(), Making::Operation(_)) => {
                if let Making::Operation(o) = m.as_ref() {
                    ops.push(o.clone());
                }
            }
            other => {
                return Err(a.error(
                    at,
                    TYPE,
                    format!(
                        "phase {number} holds carving operations, found {}",
                        other.type_name()
                    ),
                ))
            }
        }
    }
    let Some(first) = ops.first() else {
        return Err(a.error(
            at,
            DEGENERATE,
            format!("phase {number} needs at least one operation"),
        ));
    };
    let tool = first.tool.clone();
    if let Some(o) = ops.iter().find(|o| o.tool != tool) {
        return Err(a
            .error(
                at,
                "mgr::making::phase-tools",
                format!(
                    "phase {number} uses two tools ({} and {}): each phase names one tool",
                    tool.describe(),
                    o.tool.describe()
                ),
            )
            .with_help("split it into two phases"));
    }
    Ok((tool, ops))
}

/// A job as it is made: the tools so far, the blocks in cut order, where the tool is, and the
/// stone the later phases read, simulated up to `simulated` blocks.
struct JobSoFar {
    tools: Vec<Tool>,
    /// The call of the first operation that used each tool, for diagnostics about the tools.
    first_use: Vec<Option<crate::diag::Span>>,
    /// What the setup sheet says of each tool, parallel to `tools`.
    sheets: Vec<ToolSheet>,
    blocks: Vec<Block>,
    at: DVec2,
    stone: Option<crate::stone::Stone>,
    simulated: usize,
    tool_at: DVec3,
}

/// What `carve` was given, read once.
struct Setting<'a> {
    stock: Stock,
    surface: Option<crate::place::Surface>,
    material: Option<&'static Material>,
    safe: f64,
    resolution: f64,
    args: &'a Args,
}

/// `carve(stone, phases, safe, resolution, thickness)`: the phases in program order on the
/// stone, as one job. A phase given as a function is called with the stone as the phases
/// before it carved it (simulated at `resolution`), and carves what it returns.
pub(super) fn carve_job(i: &mut Interp, a: &Args) -> R {
    let (stock, surface) = carved_stone_arg(a, a.slot("stone"), a.slot("thickness"))?;
    let material = match &stock {
        Stock::Block { material, .. } => materials::find(material),
    };
    let set = Setting {
        safe: opt_positive(a, "safe", 5.0)?,
        resolution: opt_positive(a, "resolution", crate::stone::DEFAULT_RESOLUTION)?,
        stock,
        surface,
        material,
        args: a,
    };
    let at_phases = a.slot("phases");
    let items = a.list(at_phases)?;
    let mut job = JobSoFar {
        tools: Vec::new(),
        first_use: Vec::new(),
        sheets: Vec::new(),
        blocks: Vec::new(),
        at: DVec2::ZERO,
        stone: None,
        simulated: 0,
        tool_at: DVec3::new(0.0, 0.0, set.safe),
    };
    let mut last_number = 0u32;
    for v in items.iter() {
        let (number, name, ops) = phase_of(i, &set, &mut job, v)?;
        if number <= last_number {
            return Err(a.error(at_phases, "mgr::making::phase-order", format!("phase {number} comes after phase {last_number}: phases run in program order, numbered upwards")));
        }
        last_number = number;
        let settled = ops
            .iter()
            .map(|o| settle(o, set.material))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|m| m.with_label(a.span(at_phases), "the phases"))?;
        let Some((tool, _)) = settled.first() else {
            continue;
        };
        if let Some((other, _)) = settled.iter().find(|(t, _)| t != tool) {
            return Err(a
                .error(
                    at_phases,
                    "mgr::making::phase-tools",
                    format!(
                        "phase {number}'s operations ask for different cutting data ({} and {}): each phase runs one tool at one feed and speed",
                        feeds_text(tool),
                        feeds_text(other)
                    ),
                )
                .with_help("split it into two phases"));
        }
        let ti = match job.tools.iter().position(|t| t == tool) {
            Some(i) => i,
            None => {
                job.tools.push(tool.clone());
                job.first_use.push(ops.first().and_then(|o| o.at));
                job.sheets
                    .extend(ops.first().map(|o| tool_sheet(o, set.material)));
                job.tools.len() - 1
            }
        };
        let before = job.blocks.len();
        for (o, (_, cut)) in ops.iter().zip(&settled) {
            check_depth(&set, o, number)?;
            let b = carve::block(cut, ti, number, &name, set.safe, job.at);
            if let Some(end) = b.moves.last() {
                job.at = end.end().truncate();
            }
            job.blocks.push(b);
        }
        warn_if_empty(i, a, &job.blocks[before..], number, &name);
    }
    if job.blocks.is_empty() {
        return Err(a.error(at_phases, DEGENERATE, "a carving needs at least one phase"));
    }
    if let Some(surface) = &set.surface {
        off_the_stone(surface, &job.blocks)
            .map_err(|d| d.with_label(a.span(at_phases), "these phases"))?;
    }
    number_tools(&mut job.tools, &job.first_use, a.span(at_phases))?;
    let toolpath = Toolpath {
        stock: set.stock,
        tools: job.tools,
        safe_z: set.safe,
        blocks: job.blocks,
        sheets: job.sheets,
    };
    let machine = machine_arg(a)?;
    check_machine(i, a, &toolpath, &machine);
    match set.surface {
        Some(surface) => making(Making::SurfaceJob(Box::new(crate::making::SurfaceJob {
            surface,
            toolpath,
        }))),
        None => making(Making::Job(toolpath, Box::new(machine))),
    }
}

/// Every tool of a job numbered: a library's tools keep their numbers, the others take the
/// lowest numbers left, in order of use. Two different tools of one number are an error (one
/// tool at two feeds keeps its number), labelled at the first operation of each of the two
/// (`first_use`, parallel to `tools`), or at `phases` where an operation has no call.
fn number_tools(
    tools: &mut [Tool],
    first_use: &[Option<crate::diag::Span>],
    phases: crate::diag::Span,
) -> Result<(), Diagnostic> {
    let at = |i: usize| first_use.get(i).copied().flatten().unwrap_or(phases);
    for (i, t) in tools.iter().enumerate() {
        let Some(n) = t.number else { continue };
        if let Some((oi, o)) = tools[..i].iter().enumerate().find(|(_, o)| {
            o.number == Some(n)
                && (o.kind != t.kind
                    || o.diameter != t.diameter
                    || o.flute_length != t.flute_length)
        }) {
            return Err(Diagnostic::error(
                "mgr::tools::duplicate-number",
                format!(
                    "two tools of the job are numbered {n}: {} and {}",
                    o.describe(),
                    t.describe()
                ),
            )
            .with_label(at(oi), "first used here")
            .with_label(at(i), "and here, with a different tool")
            .with_help("give each tool of the library its own number"));
        }
    }
    let mut next = 1;
    for i in 0..tools.len() {
        if tools[i].number.is_some() {
            continue;
        }
        while tools.iter().any(|t| t.number == Some(next)) {
            next += 1;
        }
        tools[i].number = Some(next);
    }
    Ok(())
}

/// "feed 600 mm/min, plunge 200 mm/min, 18000 rpm".
fn feeds_text(t: &Tool) -> String {
    format!(
        "feed {} mm/min, plunge {} mm/min, {} rpm",
        crate::eval::value::trim(t.feed),
        crate::eval::value::trim(t.plunge),
        crate::eval::value::trim(t.spindle)
    )
}

/// A phase of the list: its number, name and operations, a phase given as a function called
/// with the stone as the phases before it left it.
fn phase_of(
    i: &mut Interp,
    set: &Setting,
    job: &mut JobSoFar,
    v: &Value,
) -> Result<(u32, String, Vec<Operation>), Diagnostic> {
    let a = set.args;
    let at = a.slot("phases");
    let Value::Making(m) = v else {
        return Err(a.error(
            at,
            TYPE,
            format!("`phases` holds phases, found {}", v.type_name()),
        ));
    };
    match m.as_ref() {
        Making::Phase {
            number, name, ops, ..
        } => Ok((*number, name.clone(), ops.clone())),
        Making::LaterPhase { number, name, body } => {
            let carved = match job.stone.as_mut() {
                Some(s) => s,
                None => job.stone.insert(
                    fresh_stone(&set.stock, set.surface.as_ref(), set.resolution)
                        .map_err(|d| relabel(d, a, a.slot("resolution")))?,
                ),
            };
            let opts = crate::stone::sim::SimOptions::reporting();
            let (_, end) = crate::stone::sim::simulate_blocks(
                carved,
                &job.tools,
                &job.blocks[job.simulated..],
                job.tool_at,
                &opts,
            )
            .map_err(|d| relabel(d, a, at))?;
            job.simulated = job.blocks.len();
            job.tool_at = end;
            let Some(f) = body.0.downcast_ref::<Value>() else {
                return Err(a.error(at, TYPE, "a phase's body must be a function"));
            };
            let arg = super::ArgVal {
                value: Value::Making(Rc::new(Making::Carved(carved.clone()))),
                span: a.span(at),
            };
            let made = i.call(f, vec![(None, arg)], a.span(at), a.span(at))?;
            let Value::List(items) = made else {
                return Err(a.error(
                    at,
                    TYPE,
                    format!(
                        "phase {number}'s function must return a list of carving operations, returned {}",
                        made.type_name()
                    ),
                ));
            };
            let (_, ops) = phase_ops(a, at, *number, &items)?;
            Ok((*number, name.clone(), ops))
        }
        other => Err(a
            .error(
                at,
                TYPE,
                format!("`phases` holds phases, found {}", other.type_name()),
            )
            .with_help("wrap operations in `phase(1, \"name\", [...])`")),
    }
}

/// The tool and cut an operation carves with on a stone of `material`: every figure the
/// program gave stands; the material gives the rest — feed, plunge, spindle, passes no deeper
/// than its depth per pass, and a ramped or helical entry for a flat, ball or bull-nose tool —
/// and a stone of no known material keeps mgr's defaults, one pass and a plunge.
fn settle(o: &Operation, material: Option<&Material>) -> Result<(Tool, Cut), Diagnostic> {
    // The library's cutting data for the material come under what the program gave.
    let g = match material {
        Some(m) => o.given.or(crate::making::feeds_for(&o.feeds, m.name)),
        None => o.given,
    };
    let cutting = material.map(|m| {
        m.cutting(
            o.tool.kind,
            o.tool.diameter,
            g.flutes.unwrap_or(Given::DEFAULT_FLUTES),
        )
    });
    let mut tool = o.tool.clone();
    // The table's figures in whole mm/min and rpm, as a workshop writes them (and as the
    // G-code's four decimals read them back exactly).
    tool.feed = g
        .feed
        .or(cutting.map(|c| c.feed.round()))
        .unwrap_or(tool.feed);
    tool.plunge = g
        .plunge
        .or(cutting.map(|c| c.plunge.round()))
        .unwrap_or(tool.plunge);
    tool.spindle = g
        .spindle
        .or(cutting.map(|c| c.spindle.round()))
        .unwrap_or(tool.spindle);
    let mut cut = o.cut.clone();
    // A pocket that left its stepover out: the library's for the material, else the table's.
    if let (Some(plan), Some(step)) = (&o.pocket, g.stepover.or(cutting.map(|c| c.stepover))) {
        let step = step.min(tool.diameter);
        let mut notes = Vec::new();
        let (paths, _) = crate::making::pocket::plan(plan, tool.diameter / 2.0, step, &mut notes)
            .map_err(|t| {
            Diagnostic::error("mgr::making::too-many-moves", t.message())
                .with_help("give the pocket a larger `stepover`")
        })?;
        cut.paths = paths;
        cut.rule = format!(
            "pocket ({}), stepover {}, depth {}",
            plan.pattern,
            Number::length(step),
            Number::length(o.depth)
        );
    }
    if let (None, Some(c)) = (g.stepdown, cutting) {
        let target = -cut.depths.iter().fold(0.0f64, |m, z| m.min(*z));
        if target > c.depth_per_pass * (1.0 + 1e-9) {
            cut.depths = carve::passes(0.0, target, Some(c.depth_per_pass)).map_err(|t| {
                Diagnostic::error("mgr::making::too-many-moves", t.message())
                    .with_help("give the operation a larger `stepdown`")
            })?;
            carve::check_moves(&cut).map_err(|t| {
                Diagnostic::error("mgr::making::too-many-moves", t.message())
                    .with_help("give the operation a larger `stepdown`")
            })?;
        }
    }
    let ramp = g.ramp.or(cutting.map(|c| c.ramp)).unwrap_or(DEFAULT_RAMP);
    let rampable = matches!(
        tool.kind,
        ToolKind::Flat | ToolKind::Ball | ToolKind::Bull { .. }
    );
    cut.entry = match g.entry {
        Some(Entry::Plunge) => Entry::Plunge,
        Some(Entry::Ramp(_)) if rampable => Entry::Ramp(ramp),
        Some(Entry::Helix(_)) if rampable => Entry::Helix(ramp),
        Some(_) => Entry::Plunge,
        None if rampable && cutting.is_some() => Entry::Helix(ramp),
        None => Entry::Plunge,
    };
    if cut.entry != Entry::Plunge && cut.points.is_empty() {
        cut.rule.push_str(&format!(
            ", {}{}{}°",
            cut.entry.name(),
            carve::ENTRY_AT,
            crate::eval::value::trim(ramp.to_degrees())
        ));
    }
    Ok((tool, cut))
}

/// What the setup sheet says of an operation's tool: the flutes the program or the library
/// gave, and where its feed, plunge and spindle speed came from, in the order `settle` takes
/// them: the program, the library's feeds for the material, the material table, mgr's defaults.
fn tool_sheet(o: &Operation, material: Option<&Material>) -> ToolSheet {
    let library = material.map_or(Given::default(), |m| {
        crate::making::feeds_for(&o.feeds, m.name)
    });
    let source = |program: Option<f64>, lib: Option<f64>| match (program, lib, material) {
        (Some(_), _, _) => "the program".to_string(),
        (None, Some(_), Some(m)) => format!("the library's {} feeds", m.name),
        (None, None, Some(m)) => format!("mgr's {} table", m.name),
        _ => "mgr's defaults".to_string(),
    };
    let parts = [
        ("feed", source(o.given.feed, library.feed)),
        ("plunge", source(o.given.plunge, library.plunge)),
        ("spindle", source(o.given.spindle, library.spindle)),
    ];
    // One source for all three is said once; else each source with what it gave ("the
    // library's marble feeds for the feed, mgr's marble table for the plunge and spindle").
    let mut groups: Vec<(Vec<&str>, &str)> = Vec::new();
    for (what, from) in &parts {
        match groups.iter_mut().find(|(_, f)| f == from) {
            Some((whats, _)) => whats.push(what),
            None => groups.push((vec![what], from)),
        }
    }
    let cutting_data = match groups.as_slice() {
        [(_, from)] => from.to_string(),
        _ => groups
            .iter()
            .map(|(whats, from)| format!("{from} for the {}", whats.join(" and ")))
            .collect::<Vec<_>>()
            .join(", "),
    };
    ToolSheet {
        flutes: o.given.or(library).flutes,
        cutting_data,
    }
}

/// The ramp of an entry the program asks for on a stone of no known material.
const DEFAULT_RAMP: f64 = 3.0 * std::f64::consts::PI / 180.0;

/// An operation deeper than the stone is thick.
fn check_depth(set: &Setting, o: &Operation, number: u32) -> Result<(), Diagnostic> {
    let a = set.args;
    let thick = set.stock.thickness();
    if o.depth <= thick {
        return Ok(());
    }
    Err(Diagnostic::error(
        "mgr::making::too-deep",
        format!(
            "phase {number} cuts {} deep into a stone {} thick",
            Number::length(o.depth),
            Number::length(thick)
        ),
    )
    .with_label(o.at.unwrap_or(a.span(a.slot("phases"))), "this operation")
    .with_label(
        a.span(a.slot("stone")),
        format!("the stone, {} thick", Number::length(thick)),
    )
    .with_help(format!(
        "cut at most {} deep, or carve a thicker stone",
        Number::length(thick)
    )))
}

/// A warning for a phase whose blocks make no cutting move.
fn warn_if_empty(i: &mut Interp, a: &Args, blocks: &[Block], number: u32, name: &str) {
    let cuts = blocks
        .iter()
        .flat_map(|b| &b.moves)
        .any(|m| !matches!(m, crate::toolpath::ir::Move::Rapid(_)));
    if !cuts {
        i.warnings.push(
            Diagnostic::warning(
                "mgr::making::empty-phase",
                format!("phase {number} (\"{name}\") cuts nothing: its operations make no moves"),
            )
            .with_label(a.span(a.slot("phases")), "the phases")
            .with_help("an earlier warning may say why (a part narrower than the tool); otherwise drop the phase"),
        );
    }
}

/// A cut on a stone surface whose tool centre leaves the stone: there is no stone there to
/// carve (and no surface to stand the tool on).
fn off_the_stone(
    surface: &crate::place::Surface,
    blocks: &[crate::toolpath::ir::Block],
) -> Result<(), Diagnostic> {
    let slack = 1e-6 * surface.size();
    for b in blocks {
        let mut from = glam::DVec3::new(0.0, 0.0, 1.0);
        for m in &b.moves {
            let to = m.end();
            let cutting = to.z < 0.0 || from.z < 0.0;
            // The ends, and for an arc points between them a tenth of its sweep apart.
            let at = m.points_from(from, |p| match p {
                crate::toolpath::ir::Piece::Arc { .. } => 10,
                _ => 1,
            });
            if cutting {
                for p in at.iter().map(|p| p.truncate()) {
                    let off = surface.outside_by(p);
                    if off > slack {
                        return Err(Diagnostic::error(
                            "mgr::place::does-not-fit",
                            format!(
                                "phase {} ({}) cuts {} off the {}, at ({:.3}, {:.3}) of its unfolded state",
                                b.phase,
                                b.rule,
                                Number::length(off),
                                surface.name(),
                                p.x,
                                p.y
                            ),
                        )
                        .with_help("cut the layout to the stone first: `cut_to_stone(layout, stone)` from `use placement`"));
                    }
                }
            }
            from = to;
        }
    }
    Ok(())
}

/// How thick a curved stone is behind its surface when a program does not say.
const SURFACE_THICKNESS: f64 = 20.0;

/// Argument `i` as what `carve` works on: a block, or a stone surface of §4.1 (whose voxel
/// stock is `thickness` — argument `t` — deep behind it).
fn carved_stone_arg(
    a: &Args,
    i: usize,
    t: usize,
) -> Result<(Stock, Option<crate::place::Surface>), Diagnostic> {
    if let Some(Value::Making(m)) = a.value(i) {
        if let Making::Surface(s) = m.as_ref() {
            use crate::stone::develop::Development;
            let thickness = opt_positive(
                a,
                "thickness",
                SURFACE_THICKNESS.min(0.5 * s.max_thickness()),
            )?;
            let stock = crate::stone::develop::stock_of(s, thickness)
                .map_err(|d| d.with_label(a.span(t), "`thickness`"))?;
            return Ok((stock, Some(s.clone())));
        }
    }
    if a.has(t) {
        return Err(a
            .error(
                t,
                RANGE,
                "`thickness` is for a stone surface; a block has its own",
            )
            .with_help("give the block's thickness to `block(width, depth, thickness)`"));
    }
    Ok((stock_arg(a, i)?, None))
}

/// A fresh voxel stone of a stock, or of a surface's development.
pub(super) fn fresh_stone(
    stock: &Stock,
    surface: Option<&crate::place::Surface>,
    res: f64,
) -> Result<crate::stone::Stone, Diagnostic> {
    // The stone is held to what the evaluation's memory budget has left (and to the
    // documented default, so messages do not depend on the machine).
    let limit = crate::stone::DEFAULT_MEMORY_LIMIT.min(crate::memory::remaining() as u64);
    match surface {
        Some(s) => crate::stone::Stone::developed(
            std::sync::Arc::new(s.clone()),
            stock.thickness(),
            res,
            limit,
        ),
        None => crate::stone::Stone::new(stock, res, limit),
    }
}

/// A diagnostic from below the evaluator, pointed at argument `i`.
fn relabel(d: Diagnostic, a: &Args, i: usize) -> Diagnostic {
    if d.labels.is_empty() {
        d.with_label(a.span(i), "here")
    } else {
        d
    }
}

/// Argument `i` as a stone (a stock).
fn stock_arg(a: &Args, i: usize) -> Result<Stock, Diagnostic> {
    match a.value(i) {
        Some(Value::Making(m)) => match m.as_ref() {
            Making::Stock(s) => Ok(s.clone()),
            other => Err(a.error(
                i,
                TYPE,
                format!("`stone` must be a stone, found {}", other.type_name()),
            )),
        },
        Some(v) => Err(a
            .error(
                i,
                TYPE,
                format!("`stone` must be a stone, found {}", v.type_name()),
            )
            .with_help("make one with `block(width, depth, thickness)`")),
        None => Err(a.error(i, TYPE, "a stone is needed")),
    }
}

/// `machine(name, feed, feed_z, rapid, rapid_z, accel, accel_z, junction, spindle_min,
/// spindle_max, travel_x, travel_y, travel_z, tool_change, spin_up)`: the machine a job's time
/// is estimated on; what the call leaves out is a generic router's
/// ([`crate::toolpath::time::Machine::default`]).
pub(super) fn machine(_: &mut Interp, a: &Args) -> R {
    let mut m = crate::toolpath::time::Machine::default();
    if let Some(i) = named(a, "name") {
        m.name = a.string(i)?.to_string();
    }
    let number = |name: &str, into: &mut f64| -> Result<(), Diagnostic> {
        if let Some(i) = named(a, name) {
            let v = a.scalar(i)?;
            if !(v.is_finite() && v > 0.0) {
                return Err(a.error(
                    i,
                    RANGE,
                    format!("`{name}` must be greater than 0, found {v}"),
                ));
            }
            *into = v;
        }
        Ok(())
    };
    let length = |name: &str, into: &mut f64| -> Result<(), Diagnostic> {
        if named(a, name).is_some() {
            *into = opt_positive(a, name, *into)?;
        }
        Ok(())
    };
    let [mut fx, mut fz] = [m.max_feed[0], m.max_feed[2]];
    number("feed", &mut fx)?;
    number("feed_z", &mut fz)?;
    m.max_feed = [fx, fx, fz];
    let [mut rx, mut rz] = [fx, fz];
    number("rapid", &mut rx)?;
    number("rapid_z", &mut rz)?;
    m.rapid = [rx, rx, rz];
    let [mut ax, mut az] = [m.accel[0], m.accel[2]];
    number("accel", &mut ax)?;
    number("accel_z", &mut az)?;
    m.accel = [ax, ax, az];
    length("junction", &mut m.junction_deviation)?;
    number("spindle_min", &mut m.spindle.0)?;
    number("spindle_max", &mut m.spindle.1)?;
    if m.spindle.0 > m.spindle.1 {
        return Err(a.error(
            a.slot("spindle_min"),
            RANGE,
            "`spindle_min` is above `spindle_max`",
        ));
    }
    let [mut tx, mut ty, mut tz] = m.travel;
    length("travel_x", &mut tx)?;
    length("travel_y", &mut ty)?;
    length("travel_z", &mut tz)?;
    m.travel = [tx, ty, tz];
    number("tool_change", &mut m.tool_change)?;
    number("spin_up", &mut m.spin_up)?;
    making(Making::Machine(Box::new(m)))
}

/// The `machine` argument of `carve`, or a generic router.
fn machine_arg(a: &Args) -> Result<crate::toolpath::time::Machine, Diagnostic> {
    let Some(i) = named(a, "machine") else {
        return Ok(crate::toolpath::time::Machine::default());
    };
    match a.value(i) {
        Some(Value::Making(m)) => match m.as_ref() {
            Making::Machine(m) => Ok((**m).clone()),
            other => Err(a.error(
                i,
                TYPE,
                format!("`machine` must be a machine, found {}", other.type_name()),
            )),
        },
        Some(v) => Err(a
            .error(
                i,
                TYPE,
                format!("`machine` must be a machine, found {}", v.type_name()),
            )
            .with_help("make one with `machine(feed: 5000, accel: 500)`")),
        None => Ok(crate::toolpath::time::Machine::default()),
    }
}

/// Warnings for a job the machine cannot run as written: a spindle speed outside its range,
/// a stone larger than its travel.
fn check_machine(i: &mut Interp, a: &Args, tp: &Toolpath, m: &crate::toolpath::time::Machine) {
    let at = a.span(a.slot("phases"));
    for (k, t) in tp.tools.iter().enumerate() {
        if t.spindle < m.spindle.0 || t.spindle > m.spindle.1 {
            i.warnings.push(
                Diagnostic::warning(
                    "mgr::making::spindle-range",
                    format!(
                        "tool {} turns at {} rpm, outside {}'s spindle range {} to {} rpm",
                        k + 1,
                        crate::eval::value::trim(t.spindle),
                        m.name,
                        crate::eval::value::trim(m.spindle.0),
                        crate::eval::value::trim(m.spindle.1)
                    ),
                )
                .with_label(at, "these phases")
                .with_help("give the tool a `spindle:` the machine has"),
            );
        }
    }
    let Stock::Block { width, depth, .. } = &tp.stock;
    if *width > m.travel[0] || *depth > m.travel[1] {
        i.warnings.push(
            Diagnostic::warning(
                "mgr::making::beyond-travel",
                format!(
                    "the stone, {} by {}, is larger than {}'s travel, {} by {}",
                    Number::length(*width),
                    Number::length(*depth),
                    m.name,
                    Number::length(m.travel[0]),
                    Number::length(m.travel[1])
                ),
            )
            .with_label(a.span(a.slot("stone")), "this stone")
            .with_help("carve it in parts, or on a larger machine"),
        );
    }
}
