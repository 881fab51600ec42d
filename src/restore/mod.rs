//! Restoration: from a carved surface back to its making, and the job that remakes it.
//!
//! The passes, in order (each its own file):
//! 1. `input`: the surface as a height map (an `.npy` with its sidecar, a float TIFF DEM read by
//!    `tiff`, or an STL rasterised); missing parts are NaN.
//! 2. `levels`: the noise, and the depths of the groove bottoms (the lowest points, clustered).
//! 3. `grooves`: per level, a section just above its bottom; the grooves' walls in it paired
//!    into centre carriers (`refine`: each line refitted to the groove's middles along it), and
//!    each carrier's extent where the surface along it is at the level.
//! 4. `tools`: per level, cross-sections across the centres fitted by a flat end mill, a V-bit or
//!    a ball, which gives the depth too; extents read again knowing the tool's round end, and
//!    (`ends`) line ends that overrun a corner put on it.
//! 5. `symmetry`: where parts are missing, the layout's rotation read from the rest and the
//!    layout completed by it.
//! 6. `passes`: passes at a distance m on both sides of a line read as the line; `layout`:
//!    pieces merged on their carriers and fused; `grid`: circles snapped to an n-fold grid.
//! 7. `order`: the phases, from which groups' grooves cross which and whose floor runs through
//!    (the surface cannot tell more: removal commutes); the rest free, by fewest tool changes
//!    and deepest and widest first.
//! 8. `program`: the `.mgr` program; `tune` runs and simulates it (the simulator in the loop)
//!    and fits each phase's depth, tool size and distance m to what the remade stone misses.
//! 9. `report`: RMS and maximum deviation, per phase, and the residual picture; `complete`: the
//!    job's moves that reach the missing parts, to complete the stone as found.
//!
//! Tolerances are in columns of the map: what the surface can tell.

pub mod complete;
pub mod ends;
pub mod grid;
pub mod grooves;
pub mod input;
pub mod layout;
pub mod levels;
pub mod mask;
pub mod order;
pub mod passes;
pub mod program;
pub mod refine;
pub mod report;
pub mod symmetry;
pub mod tiff;
pub mod tools;
pub mod tune;

use glam::DVec2;

use crate::diag::Diagnostic;
use crate::stone::sim::{self, SimOptions};
use crate::stone::Stone;
use crate::toolpath::ir::Toolpath;
use input::HeightMap;
use report::Deviation;
use tools::{Piece, ToolFit};

/// One phase of the restored making: a level, its tool, and the centre lines cut to it.
#[derive(Debug, Clone)]
pub struct Group {
    pub number: u32,
    pub depth: f64,
    pub tool: ToolFit,
    /// Centre lines engraved on the line.
    pub pieces: Vec<Piece>,
    /// Lines engraved at `distance` on both sides.
    pub paired: Vec<Piece>,
    pub distance: f64,
    pub grid: Option<grid::GridFit>,
    /// What its place in the cut order rests on (the program's phase comment).
    pub note: String,
}

/// What restoration found and how well it remakes the stone.
pub struct Restoration {
    pub seen: HeightMap,
    pub noise: f64,
    pub levels: Vec<f64>,
    pub groups: Vec<Group>,
    pub symmetry: Option<symmetry::Symmetry>,
    pub program: String,
    /// The job the program makes.
    pub job: Toolpath,
    /// The remade surface, column by column.
    pub remade: Vec<f32>,
    pub deviation: Deviation,
    pub per_phase: Vec<(u32, Deviation)>,
    /// The simulations the fit ran, the first program's RMS deviation, and what it changed.
    pub simulations: usize,
    pub first_rms: f64,
    pub changes: Vec<tune::Change>,
    /// The cut order's evidence, by index into `groups`.
    pub order: order::Evidence,
}

impl Restoration {
    /// All centre lines of all phases, as one shape (grids drawn as their circles).
    pub fn layout(&self) -> crate::shape::Shape {
        let mut pieces = Vec::new();
        for g in &self.groups {
            pieces.extend(g.pieces.iter().copied());
            pieces.extend(g.paired.iter().copied());
            if let Some(gr) = g.grid {
                pieces.extend(grid_pieces(&gr));
            }
        }
        layout::shape_of(&pieces)
    }
}

pub(crate) fn grid_pieces(g: &grid::GridFit) -> Vec<Piece> {
    let tau = std::f64::consts::TAU;
    let circle = |c: DVec2| Piece {
        carrier: grooves::Carrier::Circle { c, r: g.radius },
        lo: 0.0,
        hi: tau,
    };
    let mut out = vec![circle(g.centre)];
    for k in 0..g.n {
        let a = g.angle + tau * k as f64 / g.n as f64;
        out.push(circle(g.centre + g.radius * DVec2::new(a.cos(), a.sin())));
    }
    out
}

/// What runs a restored program and gives back the job it makes: the evaluator, which sits
/// above this module (the layers of ARCHITECTURE.md), hands it in.
pub type JobOf<'a> = &'a dyn Fn(&str) -> Result<Toolpath, Diagnostic>;

/// Restore a surface; `source` names it in the program and the report; `job_of` runs the
/// restored program (the simulator in the loop).
pub fn restore(
    seen: HeightMap,
    source: &str,
    memory: u64,
    job_of: JobOf,
) -> Result<Restoration, Diagnostic> {
    check_surface(&seen)?;
    let res = seen.res;
    let sm = levels::smoothed(&seen);
    let noise = levels::noise(&seen, &sm);
    let depths = levels::groove_depths(&seen, &sm, noise);
    let stone = seen.to_stone(memory)?;
    let tol = (2.0 * res).max(0.3);
    // Centre carriers per level, deepest first.
    let mut found: Vec<(f64, Vec<grooves::Centre>, f64)> = Vec::new();
    for (k, &d) in depths.iter().enumerate() {
        let next = depths.get(k + 1).copied().unwrap_or(0.0);
        let delta = (0.5 * (d - next)).min(0.5 * d);
        let tol_d = (0.25f64)
            .max(5.0 * noise)
            .max(0.1 * d)
            .min(0.45 * (d - next));
        let z = -(d - delta);
        let centres = grooves::centres(&stone, &seen, z, 30.0)
            .into_iter()
            .map(|c| refine::refit(&seen, c, z))
            .collect();
        found.push((d, centres, tol_d));
    }
    drop(stone);
    let first_pieces = |d: f64, cs: &[grooves::Centre], tol_d: f64, overrun: f64| -> Vec<Piece> {
        let mut out = Vec::new();
        for c in cs {
            for (lo, hi) in grooves::extents(&seen, &c.carrier, d, tol_d, overrun) {
                layout::add_piece(
                    &mut out,
                    Piece {
                        carrier: c.carrier,
                        lo,
                        hi,
                    },
                    tol,
                );
            }
        }
        out
    };
    let rough: Vec<Vec<Piece>> = found
        .iter()
        .map(|(d, cs, t)| first_pieces(*d, cs, *t, 0.0))
        .collect();
    let mut groups: Vec<Group> = Vec::new();
    for (k, (d, cs, tol_d)) in found.iter().enumerate() {
        if rough[k].is_empty() {
            continue;
        }
        let half = tools::half_width(cs, &rough[k], tol);
        let others: Vec<Piece> = rough
            .iter()
            .enumerate()
            .filter(|(j, _)| *j != k)
            .flat_map(|(_, p)| p.iter().copied())
            .collect();
        let samples = tools::profile_samples(
            &seen,
            &rough[k],
            &others,
            3.0 * half + 3.0 * res + 0.1 * d,
            1.2 * half + 2.0 * res + 0.1 * d,
            0.1 + 4.0 * noise,
        );
        let Some((tool, depth)) = tools::fit_tool(&samples, *d, res) else {
            continue;
        };
        if depth < 0.05 || (depth - d).abs() > *tol_d {
            continue;
        }
        // Along the axis the columns see the level, not the tool's depth (a V's sharp bottom lies
        // between their centres).
        let mut pieces = first_pieces(*d, cs, *tol_d, tool.read_overrun(*tol_d, res));
        ends::snap_corners(&mut pieces, tool.overrun(*tol_d), res.max(0.25));
        groups.push(Group {
            number: 0,
            depth,
            tool,
            pieces,
            paired: Vec::new(),
            distance: 0.0,
            grid: None,
            note: String::new(),
        });
    }
    if groups.is_empty() {
        return Err(Diagnostic::error(
            "mgr::restore::no-grooves",
            "no groove was found on the surface: it is flat, or its cuts fit no tool",
        )
        .with_help(
            "restoration reads stones carved with flat, ball and V-bit grooves below a flat top",
        ));
    }
    // Symmetry: about the centre of the largest grid-like circle set, or the middle of the map.
    let mut centres = vec![DVec2::new(0.5 * seen.width(), 0.5 * seen.depth())];
    for g in &groups {
        if let (Some(gr), _) = grid::snap(&g.pieces, tol) {
            centres.insert(0, gr.centre);
        }
    }
    let all: Vec<Piece> = groups
        .iter()
        .flat_map(|g| g.pieces.iter().copied())
        .collect();
    let symmetry = symmetry::find(&seen, &all, &centres, tol);
    for g in &mut groups {
        // Passes at m on both sides of a line read as the line, from what the stone shows;
        // then both completed by the symmetry, so the lines are read where the surface is.
        let w = g.tool.width(g.depth);
        let found = passes::lines_between(&seen, &g.pieces, (0.45 * w, 1.5 * w), 0.5 * w, tol);
        if !found.lines.is_empty() && found.lines.len() * 2 >= found.rest.len() {
            g.paired = found.lines;
            g.distance = found.m;
            g.pieces = found.rest;
        }
        if seen.missing_fraction() > 0.0 {
            if let Some(sy) = &symmetry {
                g.pieces = symmetry::complete(&g.pieces, sy, tol);
                g.paired = symmetry::complete(&g.paired, sy, tol);
            }
            // A line runs on across a missing part where no copy of it shows a gap.
            symmetry::close_gaps(&mut g.pieces, &seen, symmetry.as_ref(), tol);
            symmetry::close_gaps(&mut g.paired, &seen, symmetry.as_ref(), tol);
            if symmetry.is_some() {
                passes::snap_corners(&mut g.paired, g.distance, tol);
            }
            if !g.paired.is_empty() {
                g.pieces = passes::not_passes(&g.pieces, &g.paired, g.distance, 0.5 * w, tol);
            }
        }
        let (gr, rest) = grid::snap(&g.pieces, tol);
        g.grid = gr;
        g.pieces = rest;
    }
    let evidence = order::evidence(&seen, &groups, noise);
    let order = order::order(&groups, &evidence, res);
    let mut groups: Vec<Group> = order.iter().map(|&i| groups[i].clone()).collect();
    let mut place = vec![0; order.len()];
    for (k, &i) in order.iter().enumerate() {
        place[i] = k;
    }
    let evidence = evidence.renumbered(&place);
    for (i, g) in groups.iter_mut().enumerate() {
        g.number = i as u32 + 1;
    }
    for i in 0..groups.len() {
        groups[i].note = order::phase_note(&groups, &evidence, i);
    }
    // The simulator in the loop: depths, tool sizes and distances fitted to the surface.
    let ctx = tune::Context {
        seen: &seen,
        source,
        noise,
        memory,
        job_of,
    };
    let tuned = tune::tune(&ctx, &mut groups)?;
    let tune::Made {
        program,
        job,
        remade,
        phase_of,
        ..
    } = tuned.made;
    let phases: Vec<u32> = groups.iter().map(|g| g.number).collect();
    let (deviation, per_phase) = report::deviations(&seen, &remade, &phase_of, &phases);
    Ok(Restoration {
        seen,
        noise,
        levels: depths,
        groups,
        symmetry,
        program,
        job,
        remade,
        deviation,
        per_phase,
        simulations: tuned.simulations,
        first_rms: tuned.first_rms,
        changes: tuned.changes,
        order: evidence,
    })
}

/// The surface must have columns, and a flat top: a carved stone is mostly its uncut face.
fn check_surface(seen: &HeightMap) -> Result<(), Diagnostic> {
    let known = seen.z.iter().filter(|z| z.is_finite()).count();
    if known == 0 {
        return Err(Diagnostic::error(
            "mgr::restore::empty",
            "the surface has no known column: all of it is missing",
        )
        .with_help("a mask or NaN marks missing parts; some of the stone must be left"));
    }
    let top = seen
        .z
        .iter()
        .filter(|z| z.is_finite() && z.abs() <= 0.05)
        .count();
    if (top as f64) < TOP_SHARE * known as f64 {
        return Err(Diagnostic::error(
            "mgr::restore::not-flat",
            format!(
                "the surface is not a carved flat stone: {:.1} % of it lies at its top, less than {:.0} %",
                100.0 * top as f64 / known as f64,
                100.0 * TOP_SHARE
            ),
        )
        .with_help("restoration reads the grooves cut into a flat face, its top at z = 0"));
    }
    Ok(())
}

/// The least share of the known columns at the top for a surface to be a carved flat stone.
const TOP_SHARE: f64 = 0.05;

/// Run a restored program and simulate its job phase by phase on the map's columns: the job,
/// the remade surface, and which phase last lowered each column (0: none).
pub fn remake(
    program: &str,
    seen: &HeightMap,
    memory: u64,
    job_of: JobOf,
) -> Result<(Toolpath, Vec<f32>, Vec<u32>), Diagnostic> {
    let job = job_of(program)?;
    let mut stone = Stone::new(&job.stock, seen.res, memory)?;
    let mut before = crate::stone::read::height_field(&stone);
    let mut phase_of = vec![0u32; before.len()];
    let mut at = glam::DVec3::new(0.0, 0.0, job.safe_z);
    let mut numbers: Vec<u32> = job.blocks.iter().map(|b| b.phase).collect();
    numbers.dedup();
    for p in numbers {
        let blocks: Vec<_> = job
            .blocks
            .iter()
            .filter(|b| b.phase == p)
            .cloned()
            .collect();
        let (_, end) =
            sim::simulate_blocks(&mut stone, &job.tools, &blocks, at, &SimOptions::quiet())?;
        at = end;
        let after = crate::stone::read::height_field(&stone);
        for i in 0..after.len() {
            if after[i] < before[i] {
                phase_of[i] = p;
            }
        }
        before = after;
    }
    Ok((job, before, phase_of))
}
