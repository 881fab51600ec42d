//! The simulator in the loop: the restored program is run and its job simulated on the map's
//! columns, and its numbers are fitted to the surface by what the simulated stone misses.
//!
//! - Each phase's depth is corrected in one step, by the mean gap between the seen floor and
//!   the remade one where both are at the phase's level.
//! - Each tool's size (a flat mill's diameter, a ball's radius, a V-bit's angle) and each
//!   phase's distance m are fitted one at a time by a parabola through the deviation at three
//!   values a column of width apart, moved on while the least lies at an end.
//!
//! A change is kept only where the walls it is fitted on come closer and the whole remade stone
//! no farther: the fit cannot make the restoration worse than what the surface's reading gave.

use super::input::HeightMap;
use glam::DVec2;

use super::tools::{Piece, ToolFit};
use super::{program, remake, Group, JobOf};
use crate::diag::Diagnostic;
use crate::toolpath::ir::Toolpath;

/// What the fit works with: the surface, how the program is named, written and run.
pub struct Context<'a> {
    pub seen: &'a HeightMap,
    pub source: &'a str,
    pub noise: f64,
    pub memory: u64,
    pub job_of: JobOf<'a>,
}

/// A restored program, its job, and the stone it makes.
pub struct Made {
    pub program: String,
    pub job: Toolpath,
    pub remade: Vec<f32>,
    /// Which phase last lowered each column (0: none).
    pub phase_of: Vec<u32>,
    /// The sum of squared deviations from the seen surface over its known columns.
    pub sse: f64,
}

/// The number of a phase the fit changes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Param {
    Depth,
    Diameter,
    Radius,
    Angle,
    Distance,
}

impl Param {
    fn name(self) -> &'static str {
        match self {
            Param::Depth => "depth",
            Param::Diameter => "diameter",
            Param::Radius => "ball radius",
            Param::Angle => "V angle",
            Param::Distance => "distance m",
        }
    }
}

/// One kept change: phase, number, from and to (angles in degrees, lengths in mm).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Change {
    pub phase: u32,
    pub param: Param,
    pub from: f64,
    pub to: f64,
}

impl Change {
    pub fn describe(&self) -> String {
        let unit = if self.param == Param::Angle {
            "°"
        } else {
            " mm"
        };
        format!(
            "phase {} {} {:.3}{unit} → {:.3}{unit}",
            self.phase,
            self.param.name(),
            self.from,
            self.to
        )
    }
}

/// What the fit did.
pub struct Tuned {
    pub made: Made,
    pub changes: Vec<Change>,
    pub simulations: usize,
    /// The RMS deviation of the first program, before any change.
    pub first_rms: f64,
}

impl Context<'_> {
    /// Write, run and simulate the program of `groups`.
    pub fn make(&self, groups: &[Group]) -> Result<Made, Diagnostic> {
        let seen = self.seen;
        let stock = (
            seen.width(),
            seen.depth(),
            seen.thickness,
            &seen.material[..],
        );
        let text = program::write(self.source, stock, groups, seen.res);
        let (job, remade, phase_of) = remake(&text, seen, self.memory, self.job_of)?;
        let sse = sse_where(seen, &remade, |_| true);
        Ok(Made {
            program: text,
            job,
            remade,
            phase_of,
            sse,
        })
    }

    fn rms(&self, made: &Made) -> f64 {
        let known = self.seen.z.iter().filter(|z| z.is_finite()).count().max(1);
        (made.sse / known as f64).sqrt()
    }
}

/// Fit the groups' depths, tool sizes and distances to the surface.
pub fn tune(ctx: &Context, groups: &mut [Group]) -> Result<Tuned, Diagnostic> {
    let mut best = ctx.make(groups)?;
    let first_rms = ctx.rms(&best);
    let mut simulations = 1;
    let mut changes = Vec::new();
    simulations += depths(ctx, groups, &mut best, &mut changes)?;
    for i in 0..groups.len() {
        // The distance first: passes put apart wrongly would pull the tool wider to cover
        // both; a second sweep where the first moved anything, as the two numbers interact.
        let mut params = Vec::new();
        if !groups[i].paired.is_empty() {
            params.push(Param::Distance);
        }
        params.push(size_param(&groups[i].tool));
        for sweep in 0..2 {
            let mut moved = false;
            for &p in &params {
                let (change, sims) = fit_one(ctx, groups, i, p, &mut best)?;
                simulations += sims;
                moved |= change.is_some();
                changes.extend(change);
            }
            if !moved || (sweep == 0 && params.len() == 1) {
                break;
            }
        }
    }
    // A tool read too wide or too narrow had its floor read off as well: the depths again.
    if changes.iter().any(|c| c.param != Param::Depth) {
        simulations += depths(ctx, groups, &mut best, &mut changes)?;
    }
    merge_changes(&mut changes);
    Ok(Tuned {
        made: best,
        changes,
        simulations,
        first_rms,
    })
}

/// Correct the depths by what the floors miss, kept only where the stone comes closer; gives
/// the simulations run.
fn depths(
    ctx: &Context,
    groups: &mut [Group],
    best: &mut Made,
    changes: &mut Vec<Change>,
) -> Result<usize, Diagnostic> {
    let Some((moved, made)) = correct_depths(ctx, groups, best)? else {
        return Ok(0);
    };
    if made.sse < best.sse {
        *best = made;
        changes.extend(moved);
    } else {
        for c in &moved {
            if let Some(g) = groups.iter_mut().find(|g| g.number == c.phase) {
                g.depth = c.from;
            }
        }
    }
    Ok(1)
}

/// One change per phase and number, from its first value to its last.
fn merge_changes(changes: &mut Vec<Change>) {
    let mut out: Vec<Change> = Vec::new();
    for c in changes.drain(..) {
        match out
            .iter_mut()
            .find(|o| o.phase == c.phase && o.param == c.param)
        {
            Some(o) => o.to = c.to,
            None => out.push(c),
        }
    }
    out.retain(|c| (c.to - c.from).abs() > 1e-12);
    *changes = out;
}

/// The parameter that sizes a tool.
fn size_param(t: &ToolFit) -> Param {
    match t {
        ToolFit::Flat { .. } => Param::Diameter,
        ToolFit::Ball { .. } => Param::Radius,
        ToolFit::V { .. } => Param::Angle,
    }
}

/// A parameter's value in the fit's units (radians for the angle).
fn get(g: &Group, p: Param) -> f64 {
    match (p, g.tool) {
        (Param::Depth, _) => g.depth,
        (Param::Distance, _) => g.distance,
        (_, ToolFit::Flat { diameter }) => diameter,
        (_, ToolFit::Ball { radius }) => radius,
        (_, ToolFit::V { angle }) => angle,
    }
}

fn set(g: &mut Group, p: Param, v: f64) {
    match (p, &mut g.tool) {
        (Param::Depth, _) => g.depth = v,
        (Param::Distance, _) => g.distance = v,
        (_, ToolFit::Flat { diameter }) => *diameter = v,
        (_, ToolFit::Ball { radius }) => *radius = v,
        (_, ToolFit::V { angle }) => *angle = v,
    }
}

/// The value as a change reports it.
fn shown(p: Param, v: f64) -> f64 {
    if p == Param::Angle {
        v.to_degrees()
    } else {
        v
    }
}

/// The step that widens the group's groove (or moves its passes) by about a column a side.
fn step(g: &Group, p: Param, res: f64) -> f64 {
    match (p, g.tool) {
        (Param::Depth, _) => 0.5 * res,
        // A flat wall or a pass moves by whole columns: on a line along the map's rows the
        // stone changes only as a radius crosses a column's centre, every column's width.
        (Param::Distance, _) => res,
        (_, ToolFit::Flat { .. }) => 2.0 * res,
        (_, ToolFit::Ball { radius }) => {
            // The width 2√(2rh − h²) at depth h grows by h/√(2rh − h²) per unit of radius.
            let h = g.depth.min(radius);
            let half = (2.0 * radius * h - h * h).max(1e-9).sqrt();
            (res * half / h.max(1e-9)).clamp(0.25 * res, 2.0 * res)
        }
        (_, ToolFit::V { angle }) => {
            // The width 2d·tan(θ/2) grows by d/cos²(θ/2) per radian.
            let c = (0.5 * angle).cos();
            (res * c * c / g.depth.max(1e-9)).min(5f64.to_radians())
        }
    }
}

/// Whether a value is one the program can make.
fn valid(g: &Group, p: Param, v: f64) -> bool {
    match (p, g.tool) {
        (Param::Depth, _) => v > 0.0,
        // Passes closer than a tool's half overlap into one groove.
        (Param::Distance, t) => v > 0.25 * t.width(g.depth),
        (_, ToolFit::V { .. }) => v > 5f64.to_radians() && v < 175f64.to_radians(),
        _ => v > 0.0,
    }
}

/// How far the fit moves a number from where it started, in steps: about eight columns of
/// groove width, more than the surface's reading is ever off, and a bound on the band it sees.
const REACH_STEPS: f64 = 8.0;

/// The fewest columns a fit sees to move a number.
const MIN_COLUMNS: usize = 50;

/// The columns a fit of group `i`'s number `p` sees: those within reach of just one of its
/// lines and away from that line's ends, the reach taken as the number moves by up to
/// `REACH_STEPS` steps. There a groove's walls are the tool's and the distance's alone: at
/// crossings and ends a layout that stops a little short (an arc read up to a crossing, a line
/// across a broken part) would pull the tool wider to fill the gap, and another's walls cut in.
fn band(seen: &HeightMap, groups: &[Group], i: usize, p: Param) -> Vec<bool> {
    let mut widest = groups[i].clone();
    let far = get(&widest, p) + REACH_STEPS * step(&widest, p, seen.res);
    if valid(&widest, p, far) {
        set(&mut widest, p, far);
    }
    let margin = 2.0 * seen.res;
    let mut count = vec![0u8; seen.z.len()];
    let mut inner = vec![false; seen.z.len()];
    for (j, g) in groups.iter().enumerate() {
        let g = if j == i { &widest } else { g };
        let half = 0.5 * g.tool.width(g.depth) + margin;
        let mut lines: Vec<Piece> = g.pieces.clone();
        lines.extend(g.grid.iter().flat_map(super::grid_pieces));
        let paired = g.paired.iter().map(|pc| (pc, g.distance + half));
        for (pc, reach) in lines.iter().map(|pc| (pc, half)).chain(paired) {
            mark(seen, pc, reach, &mut count, (j == i).then_some(&mut inner));
        }
    }
    inner
        .iter()
        .zip(&count)
        .map(|(&n, &c)| n && c == 1)
        .collect()
}

/// Count the columns within `reach` of a piece; mark in `inner` those whose foot on it lies
/// `reach` from its ends too.
fn mark(seen: &HeightMap, pc: &Piece, reach: f64, count: &mut [u8], inner: Option<&mut Vec<bool>>) {
    // The piece's bounding box, from points along it a millimetre apart at most.
    let n = ((pc.hi - pc.lo) * pc.carrier.speed()).clamp(8.0, 1e5) as usize;
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for k in 0..=n {
        let q = pc.carrier.at(pc.lo + (pc.hi - pc.lo) * k as f64 / n as f64);
        (lo, hi) = (lo.min(q), hi.max(q));
    }
    let pad = reach + 2.0 * seen.res;
    let span = |a: f64, b: f64, n: usize| {
        let f = |v: f64| (v / seen.res).floor().clamp(0.0, n as f64 - 1.0) as usize;
        f(a - pad)..=f(b + pad)
    };
    let mut inner = inner;
    for iy in span(lo.y, hi.y, seen.ny) {
        for ix in span(lo.x, hi.x, seen.nx) {
            let q = seen.center(ix, iy);
            if pc.carrier.distance(q) > reach || !pc.holds(q, reach) {
                continue;
            }
            let k = seen.index(ix, iy);
            count[k] = count[k].saturating_add(1);
            if let Some(inner) = inner.as_deref_mut() {
                inner[k] |= pc.holds(q, -reach);
            }
        }
    }
}

/// The sum of squared deviations over the known columns `keep` takes.
fn sse_where(seen: &HeightMap, remade: &[f32], keep: impl Fn(usize) -> bool) -> f64 {
    seen.z
        .iter()
        .zip(remade)
        .enumerate()
        .filter(|&(i, (s, _))| s.is_finite() && keep(i))
        .map(|(_, (s, r))| ((s - r) as f64).powi(2))
        .sum()
}

/// Fit one parameter of group `i` by parabolas through the deviation in its band, the bracket
/// doubled while the least lies at its end; `best` is the stone as it stands and is replaced
/// by a closer one. Gives the kept change and the simulations run.
fn fit_one(
    ctx: &Context,
    groups: &mut [Group],
    i: usize,
    p: Param,
    best: &mut Made,
) -> Result<(Option<Change>, usize), Diagnostic> {
    let seen = ctx.seen;
    let start = get(&groups[i], p);
    let h0 = step(&groups[i], p, seen.res);
    let within = band(seen, groups, i, p);
    // Too few plain walls to tell the number by.
    if within
        .iter()
        .zip(&seen.z)
        .filter(|(b, z)| **b && z.is_finite())
        .count()
        < MIN_COLUMNS
    {
        return Ok((None, 0));
    }
    let mut sims = 0;
    let mut at = start;
    let mut f0 = sse_where(seen, &best.remade, |i| within[i]);
    let mut h = h0;
    let try_at = |groups: &mut [Group],
                  v: f64,
                  sims: &mut usize|
     -> Result<Option<(f64, f64, Made)>, Diagnostic> {
        if !valid(&groups[i], p, v) || (v - start).abs() > REACH_STEPS * h0 + 1e-12 {
            return Ok(None);
        }
        set(&mut groups[i], p, v);
        let made = ctx.make(groups)?;
        *sims += 1;
        Ok(Some((
            v,
            sse_where(seen, &made.remade, |i| within[i]),
            made,
        )))
    };
    // Out while the least lies past the bracket's end, doubling it; then in, halving it, down
    // to a column's step where the stone moves by whole columns (flat walls, passes), and to a
    // quarter of it where a wall's slope moves it smoothly (V-bits, balls).
    let finest = match (p, groups[i].tool) {
        (Param::Angle | Param::Radius, _) => 0.25 * h0,
        _ => h0,
    };
    let mut outward = true;
    loop {
        let lo = try_at(groups, at - h, &mut sims)?;
        let hi = try_at(groups, at + h, &mut sims)?;
        let fl = lo.as_ref().map_or(f64::INFINITY, |c| c.1);
        let fh = hi.as_ref().map_or(f64::INFINITY, |c| c.1);
        let mut candidates: Vec<(f64, f64, Made)> = lo.into_iter().chain(hi).collect();
        // The parabola's least, when it curves up and lies inside the bracket.
        let curve = fl - 2.0 * f0 + fh;
        if curve.is_finite() && curve > 0.0 {
            let x = 0.5 * h * (fl - fh) / curve;
            if x.abs() > 0.2 * h && x.abs() < 0.8 * h {
                candidates.extend(try_at(groups, at + x, &mut sims)?);
            }
        }
        // Closer on the band's walls, and no farther over the whole stone: a wider tool can
        // fill the band better and cut more where the layout is wrong outside it.
        let closest = candidates
            .into_iter()
            .filter(|c| c.1 < f0 && c.2.sse <= best.sse)
            .min_by(|a, b| a.1.total_cmp(&b.1));
        if let Some((v, f, made)) = closest {
            let at_end = (v - at).abs() >= 0.99 * h;
            (at, f0, *best) = (v, f, made);
            if outward && at_end {
                h *= 2.0;
                continue;
            }
        }
        outward = false;
        if h <= 1.01 * finest {
            break;
        }
        h *= 0.5;
    }
    set(&mut groups[i], p, at);
    let change = ((at - start).abs() > 1e-12).then(|| Change {
        phase: groups[i].number,
        param: p,
        from: shown(p, start),
        to: shown(p, at),
    });
    Ok((change, sims))
}

/// Each phase's depth moved by the mean gap between the seen floor and the remade one, where
/// both lie at its level; the remade stone of the moved depths, or `None` when none moves.
fn correct_depths(
    ctx: &Context,
    groups: &mut [Group],
    made: &Made,
) -> Result<Option<(Vec<Change>, Made)>, Diagnostic> {
    let seen = ctx.seen;
    // The gap summed per phase in one pass over the columns: (sum, count) by group.
    let mut gaps = vec![(0.0f64, 0usize); groups.len()];
    let near = (0.25f64).max(5.0 * ctx.noise);
    for (i, &z) in seen.z.iter().enumerate() {
        let (r, p) = (made.remade[i], made.phase_of[i]);
        let Some(k) = groups.iter().position(|g| g.number == p) else {
            continue;
        };
        if z.is_finite()
            && ((-r as f64) - groups[k].depth).abs() < 0.05
            // Where the seen floor is near it too: not where a width error cuts the top.
            && ((z - r) as f64).abs() < near
        {
            gaps[k].0 += (r - z) as f64;
            gaps[k].1 += 1;
        }
    }
    let mut moved = Vec::new();
    for (g, &(s, n)) in groups.iter_mut().zip(&gaps) {
        if n > 20 {
            let c = s / n as f64;
            if c.abs() > 0.005 {
                moved.push(Change {
                    phase: g.number,
                    param: Param::Depth,
                    from: g.depth,
                    to: g.depth + c,
                });
                g.depth += c;
            }
        }
    }
    if moved.is_empty() {
        return Ok(None);
    }
    Ok(Some((moved, ctx.make(groups)?)))
}
