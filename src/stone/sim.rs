//! Cutting the stone: each move of a toolpath subtracts its exact swept volume from the columns.
//!
//! **The tool.** A tool is a solid of revolution about a vertical axis, its tip at the tool
//! point, extending upward for ever (the shank). Its lower surface is a profile `h(r)` for
//! `0 ≤ r ≤ R = diameter / 2`: flat `0`; ball `R − √(R² − r²)`; V-bit
//! `max(0, r − tip/2) / tan(angle/2)`; bull nose (corner c) `0` up to `R − c`, then
//! `c − √(c² − (r − (R − c))²)`; drill `r / tan(point/2)`. Every profile is convex and
//! nondecreasing in r.
//!
//! **Exact per column.** The stone is a grid of columns and a column is cut where the swept
//! volume covers its centre line `q`. Because the tool goes up for ever, what a move from p0 to
//! p1 (tool point `c(t), z(t)`, t ∈ [0, 1]) takes from a column is everything above
//!
//! ```text
//! zmin(q) = min { z(t) + h(|c(t) − q|) : t ∈ [0, 1], |c(t) − q| ≤ R }
//! ```
//!
//! and the column is lowered to `zmin` (`Stone::cut_from_above`). No stamping of the tool at
//! sample points: `zmin` is computed for each column the move can reach.
//!
//! - The feasible t are one interval, the intersection of the XY segment with the disc of
//!   radius R about q (a quadratic).
//! - Horizontal moves: h is nondecreasing, so the minimum is at the point of the segment nearest
//!   q — closed form, exact for every tool. Plunges: `min(z0, z1) + h(|c − q|)`.
//! - Ramps: `|c(t) − q|` is convex in t and h is convex and nondecreasing, so `h(|c(t) − q|)` is
//!   convex, and adding the linear `z(t)` keeps it so: one minimum on the feasible interval.
//!   Flat tools: at an end of the interval. Ball: the lowest point of the capsule swept by the
//!   ball's centre on the vertical line through q (closed form). Others: golden-section search
//!   to about 1e-7 mm.
//! - Arcs at constant z: the nearest point of the arc to q is its radial projection when that
//!   lies within the sweep, else the nearer end — exact. Helical arcs are split into chords
//!   whose sagitta is at most res/20 — the only geometric approximation here (beyond
//!   heights kept as f32, about 4e-6 mm at 50 mm).
//!
//! Only columns that can be touched are visited: for each row, the x-range where the row's
//! centre line meets the move's R-neighbourhood (a capsule for a segment; for an arc, the annulus
//! `ρ ± R` inside the arc's bounding box grown by R).
//!
//! **Order and parallelism.** A cut from above only ever lowers a column, to the minimum of the
//! cuts made so far, so cuts commute: the stone after a job does not depend on the order in which
//! columns see moves. The rows are split into bands; each band is owned by one rayon task that
//! applies, in job order, every move whose bounding box meets it. Every column's value is
//! computed by the same code either way, so a parallel run gives the same bytes as a sequential
//! one. Per band the moves are applied in order, so "did this rapid cut stone?" is answered
//! against the state the stone really had at that moment. Moves are taken a chunk at a time
//! (a bounded amount of work and memory), which is also when progress is reported; small
//! chunks are run on the calling thread.
//!
//! Rapids cut too (a real machine would) and are reported. Moves with a non-finite coordinate
//! are skipped (counted, not cut, and the tool stays where it was).

use std::cmp::Ordering;
use std::ops::Range;
use std::time::Instant;

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use super::job::{profiles, Progress};
pub use super::job::{
    set_progress_reporter, Profile, ProgressReporter, SimOptions, SimProgress, SimReport,
};
use super::{Grid, Run, Stone};
use crate::diag::Diagnostic;
use crate::toolpath::ir::{Block, Move, Tool, Toolpath};

/// Simulate a whole job from the tool at (0, 0, safe_z).
pub fn simulate(
    stone: &mut Stone,
    path: &Toolpath,
    opts: &SimOptions,
) -> Result<SimReport, Diagnostic> {
    let start = DVec3::new(0.0, 0.0, path.safe_z);
    simulate_blocks(stone, &path.tools, &path.blocks, start, opts).map(|(r, _)| r)
}

/// Simulate some blocks from `start`; returns the report and where the tool ended. Used to run
/// a job phase by phase.
pub fn simulate_blocks(
    stone: &mut Stone,
    tools: &[Tool],
    blocks: &[Block],
    start: DVec3,
    opts: &SimOptions,
) -> Result<(SimReport, DVec3), Diagnostic> {
    run(stone, tools, blocks, start, opts, true)
}

/// The same as [`simulate_blocks`] on the calling thread, all rows in one band: the reference
/// a parallel run must equal byte for byte.
pub fn simulate_blocks_sequential(
    stone: &mut Stone,
    tools: &[Tool],
    blocks: &[Block],
    start: DVec3,
    opts: &SimOptions,
) -> Result<(SimReport, DVec3), Diagnostic> {
    run(stone, tools, blocks, start, opts, false)
}

// ---------------------------------------------------------------------------------------------
// Tool profiles

// ---------------------------------------------------------------------------------------------
// Primitives: straight moves and constant-z arcs, with what the per-column kernels need.

/// Lowering smaller than this (mm) does not count as cutting (f32 rounding of a column's top
/// when a retract re-enters the groove it just left).
const CUT_EPS: f32 = 1e-4;

/// Slack on the per-row column ranges, so rounding never drops a column on the boundary.
const PAD: f64 = 1e-9;

#[derive(Debug, Clone, Copy, PartialEq)]
enum LineKind {
    /// No XY motion: a plunge, a retract, or a dwell.
    Vertical,
    /// Constant z.
    Horizontal,
    Ramp,
}

#[derive(Debug, Clone, Copy)]
struct Line {
    a: DVec3,
    b: DVec3,
    /// XY direction b − a, its squared length and that's inverse.
    d: DVec2,
    l2: f64,
    inv_l2: f64,
    kind: LineKind,
}

impl Line {
    fn new(a: DVec3, b: DVec3) -> Line {
        let d = b.truncate() - a.truncate();
        let l2 = d.length_squared();
        let kind = if l2 < 1e-18 {
            LineKind::Vertical
        } else if (b.z - a.z).abs() < 1e-12 {
            LineKind::Horizontal
        } else {
            LineKind::Ramp
        };
        Line {
            a,
            b,
            d,
            l2,
            inv_l2: 1.0 / l2,
            kind,
        }
    }

    /// The cut's lower end at column centre q, or +∞ when the move cannot reach q (the row
    /// loops call the three kinds directly).
    #[cfg(test)]
    fn zmin(&self, p: &Profile, q: DVec2) -> f64 {
        match self.kind {
            LineKind::Vertical => self.zmin_vertical(p, q),
            LineKind::Horizontal => self.zmin_horizontal(p, q),
            LineKind::Ramp => self.zmin_ramp(p, q),
        }
    }

    /// A plunge or retract: the tool's lowest position, over q's distance from the axis.
    #[inline(always)]
    fn zmin_vertical(&self, p: &Profile, q: DVec2) -> f64 {
        let r = p.radius();
        let d2 = (q - self.a.truncate()).length_squared();
        if d2 > r * r {
            f64::INFINITY
        } else {
            self.a.z.min(self.b.z) + p.h2(d2)
        }
    }

    /// Constant z: h is nondecreasing, so the nearest point of the segment is the lowest.
    #[inline(always)]
    fn zmin_horizontal(&self, p: &Profile, q: DVec2) -> f64 {
        let r = p.radius();
        let w = q - self.a.truncate();
        let t = (w.dot(self.d) * self.inv_l2).clamp(0.0, 1.0);
        let d2 = (w - self.d * t).length_squared();
        if d2 > r * r {
            f64::INFINITY
        } else {
            self.a.z + p.h2(d2)
        }
    }

    /// A ramp: z(t) + h(|c(t) − q|) is convex in t; its minimum on the feasible interval.
    fn zmin_ramp(&self, p: &Profile, q: DVec2) -> f64 {
        let r = p.radius();
        let r2 = r * r;
        let w = q - self.a.truncate();
        // The feasible interval: |w − t d| ≤ R, a quadratic in t about the nearest point tc.
        let tc = w.dot(self.d) * self.inv_l2;
        let perp2 = (w - self.d * tc).length_squared();
        if perp2 > r2 {
            return f64::INFINITY;
        }
        let half = ((r2 - perp2) * self.inv_l2).sqrt();
        let (lo, hi) = ((tc - half).max(0.0), (tc + half).min(1.0));
        if lo.partial_cmp(&hi).is_none_or(Ordering::is_gt) {
            return f64::INFINITY;
        }
        let dz = self.b.z - self.a.z;
        match *p {
            // z(t) alone: lowest at one end of the interval.
            Profile::Flat { .. } => self.a.z + dz * if dz > 0.0 { lo } else { hi },
            Profile::Ball { r } => ball_ramp(self.a, self.b - self.a, r, q),
            _ => {
                let len = (hi - lo) * (self.b - self.a).length();
                golden_min(lo, hi, len, |t| {
                    self.a.z + dz * t + p.h2((w - self.d * t).length_squared())
                })
            }
        }
    }
}

/// Lowest point, on the vertical line through q, of the capsule swept by a ball of radius r
/// whose tip goes from `a` along `dd` (not vertical). That is min z(t) + h(|c(t) − q|) for the
/// ball: the lower surface of the ball is its tip plus h.
fn ball_ramp(a: DVec3, dd: DVec3, r: f64, q: DVec2) -> f64 {
    let r2 = r * r;
    let mut best = f64::INFINITY;
    // The end spheres.
    for e in [a, a + dd] {
        let d2 = (e.truncate() - q).length_squared();
        if d2 <= r2 {
            best = best.min(e.z + r - (r2 - d2).sqrt());
        }
    }
    // The infinite cylinder about the centres' line: with the centre c0 = a + r ẑ and
    // u = z − c0.z, the distance from (q, z) to the axis is R where
    // lxy² u² − 2 k dz u + (L² |w|² − k² − R² L²) = 0  (w = q − c0.xy, k = w · dd.xy).
    // Its lower root is on the capsule when its foot lies on the segment, and nothing of the
    // capsule (a subset of the cylinder) is lower.
    let c0z = a.z + r;
    let w = q - a.truncate();
    let dxy = dd.truncate();
    let lxy2 = dxy.length_squared();
    let l2 = dd.length_squared();
    let k = w.dot(dxy);
    let qa = lxy2;
    let qb = -2.0 * k * dd.z;
    let qc = l2 * w.length_squared() - k * k - r2 * l2;
    let lower = if qa > 0.0 {
        crate::geom::roots::solve_quadratic(qc, qb, qa).smallest()
    } else {
        None
    };
    if let Some(u) = lower {
        let t = (k + u * dd.z) / l2;
        if (0.0..=1.0).contains(&t) {
            best = best.min(c0z + u);
        }
    }
    best
}

/// The minimum of a convex function on [lo, hi] by golden-section search, until the bracket
/// is about 1e-7 mm long (`len`: the interval's length in mm).
fn golden_min(lo: f64, hi: f64, len: f64, f: impl Fn(f64) -> f64) -> f64 {
    use crate::geom::golden::{golden_section, INV_PHI};
    let best = f(lo).min(f(hi));
    if hi.partial_cmp(&lo) != Some(Ordering::Greater)
        || len.partial_cmp(&1e-7) != Some(Ordering::Greater)
    {
        return best;
    }
    let iters = ((len / 1e-7).ln() / (1.0 / INV_PHI).ln())
        .ceil()
        .clamp(1.0, 200.0) as usize;
    best.min(golden_section(lo, hi, iters, f).min)
}

/// The x-range of the points of the line y = const within distance r of segment ab: the hull
/// of the two end discs' chords and the strip's (the capsule is convex).
fn capsule_row(a: DVec2, b: DVec2, r: f64, y: f64) -> Option<(f64, f64)> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for c in [a, b] {
        let dy = y - c.y;
        let s = r * r - dy * dy;
        if s >= 0.0 {
            let w = s.sqrt();
            lo = lo.min(c.x - w);
            hi = hi.max(c.x + w);
        }
    }
    let d = b - a;
    let l = d.length();
    if l > 0.0 {
        // u = x − a.x with |n · (u, y − a.y)| ≤ r and 0 ≤ d · (u, y − a.y) ≤ l².
        let n = DVec2::new(-d.y, d.x) / l;
        let dy = y - a.y;
        use crate::geom::interval::within;
        let range = within(n.x, dy * n.y, -r, r).and(within(d.x, dy * d.y, 0.0, l * l));
        if !range.is_empty() {
            lo = lo.min(a.x + range.lo);
            hi = hi.max(a.x + range.hi);
        }
    }
    (lo <= hi).then_some((lo - PAD, hi + PAD))
}

/// An arc in the plane z = const, counter-clockwise from `u0` through `sweep` radians.
#[derive(Debug, Clone, Copy)]
struct ArcZ {
    c: DVec2,
    rho: f64,
    /// Unit vector from the centre to the start.
    u0: DVec2,
    /// In (0, 2π].
    sweep: f64,
    z: f64,
    /// The ends (counter-clockwise order).
    p0: DVec2,
    p1: DVec2,
    /// The arc's bounding box.
    lo: DVec2,
    hi: DVec2,
}

impl ArcZ {
    fn new(c: DVec2, rho: f64, start: f64, sweep: f64, z: f64) -> ArcZ {
        let u0 = DVec2::new(start.cos(), start.sin());
        let u1 = DVec2::new((start + sweep).cos(), (start + sweep).sin());
        let (p0, p1) = (c + u0 * rho, c + u1 * rho);
        let (mut lo, mut hi) = (p0.min(p1), p0.max(p1));
        // The axis extremes the sweep passes.
        for (k, dir) in [DVec2::X, DVec2::Y, -DVec2::X, -DVec2::Y]
            .iter()
            .enumerate()
        {
            let ang = k as f64 * std::f64::consts::FRAC_PI_2;
            if (ang - start).rem_euclid(std::f64::consts::TAU) <= sweep {
                let p = c + *dir * rho;
                lo = lo.min(p);
                hi = hi.max(p);
            }
        }
        ArcZ {
            c,
            rho,
            u0,
            sweep,
            z,
            p0,
            p1,
            lo,
            hi,
        }
    }

    /// Squared distance from q to the arc.
    #[inline]
    fn dist2(&self, q: DVec2) -> f64 {
        let v = q - self.c;
        let mut ang = self.u0.perp_dot(v).atan2(self.u0.dot(v));
        if ang < 0.0 {
            ang += std::f64::consts::TAU;
        }
        if ang <= self.sweep {
            let s = v.length() - self.rho;
            s * s
        } else {
            (q - self.p0)
                .length_squared()
                .min((q - self.p1).length_squared())
        }
    }

    /// The x-ranges (at most two) of row y that can be within r of the arc: the annulus
    /// ρ ± r, inside the arc's bounding box grown by r.
    fn row(&self, r: f64, y: f64) -> [Option<(f64, f64)>; 2] {
        let dy = y - self.c.y;
        let outer = (self.rho + r) * (self.rho + r) - dy * dy;
        if outer < 0.0 || y < self.lo.y - r - PAD || y > self.hi.y + r + PAD {
            return [None, None];
        }
        let wo = outer.sqrt();
        let lo = (self.c.x - wo).max(self.lo.x - r) - PAD;
        let hi = (self.c.x + wo).min(self.hi.x + r) + PAD;
        if lo > hi {
            return [None, None];
        }
        let inner = if self.rho > r {
            (self.rho - r) * (self.rho - r) - dy * dy
        } else {
            -1.0
        };
        if inner <= 0.0 {
            return [Some((lo, hi)), None];
        }
        let wi = inner.sqrt();
        let (a, b) = (self.c.x - wi + PAD, self.c.x + wi - PAD);
        let left = (lo <= a.min(hi)).then_some((lo, a.min(hi)));
        let right = (b.max(lo) <= hi).then_some((b.max(lo), hi));
        [left, right]
    }
}

#[derive(Debug, Clone, Copy)]
enum Shape {
    Line(Line),
    Arc(ArcZ),
}

/// One piece of a move with its tool, the rows it can touch and the move it belongs to.
#[derive(Debug, Clone, Copy)]
struct Prim {
    shape: Shape,
    profile: Profile,
    /// Rows `rows.0 .. rows.1`.
    rows: (usize, usize),
    /// Index into the chunk's move table.
    tag: u32,
}

/// Where the cuts go: a band of rows of the top runs, or the whole stone (when some column has
/// runs below its top one, which the bands do not carry).
trait Columns {
    /// Lower each column `ix` of `xs` in row `iy` to `z(ix)` (+∞: not reached); whether that
    /// removed stone.
    fn cut_row(&mut self, iy: usize, xs: Range<usize>, z: impl FnMut(usize) -> f64) -> bool;
}

/// Whether lowering `before` to z removes stone (more than rounding).
#[inline]
fn removes(before: Run, z: f32) -> bool {
    !before.is_empty() && before.hi - z > CUT_EPS
}

struct Band<'a> {
    top: &'a mut [Run],
    row0: usize,
    nx: usize,
}

impl Columns for Band<'_> {
    #[inline]
    fn cut_row(&mut self, iy: usize, xs: Range<usize>, mut z: impl FnMut(usize) -> f64) -> bool {
        let start = (iy - self.row0) * self.nx;
        let row = &mut self.top[start..start + self.nx][xs.clone()];
        let mut cut = false;
        for (r, ix) in row.iter_mut().zip(xs) {
            let z = z(ix);
            if z < f64::INFINITY {
                let z = z as f32;
                let before = *r;
                *r = before.cut_from_above(z);
                cut |= removes(before, z);
            }
        }
        cut
    }
}

struct Whole<'a>(&'a mut Stone);

impl Columns for Whole<'_> {
    fn cut_row(&mut self, iy: usize, xs: Range<usize>, mut z: impl FnMut(usize) -> f64) -> bool {
        let mut cut = false;
        for ix in xs {
            let z = z(ix);
            if z < f64::INFINITY {
                let z = z as f32;
                let i = self.0.grid.index(ix, iy);
                let before = self.0.top[i];
                self.0.cut_from_above(i, z);
                cut |= removes(before, z);
            }
        }
        cut
    }
}

/// Apply one primitive to the rows `rows` (already within the grid and the columns' owner).
fn apply(prim: &Prim, grid: &Grid, rows: Range<usize>, cols: &mut impl Columns) -> bool {
    let p = &prim.profile;
    let r = p.radius();
    let r2 = r * r;
    let mut cut = false;
    let x_of = |ix: usize| grid.origin.x + (ix as f64 + 0.5) * grid.res;
    for iy in rows {
        let y = grid.origin.y + (iy as f64 + 0.5) * grid.res;
        match &prim.shape {
            Shape::Line(l) => {
                let Some((x0, x1)) = capsule_row(l.a.truncate(), l.b.truncate(), r, y) else {
                    continue;
                };
                let range = grid.columns_between_x(x0, x1);
                let q = |ix| DVec2::new(x_of(ix), y);
                // One loop per kind of move, so that each is compiled on its own.
                cut |= match l.kind {
                    LineKind::Horizontal if matches!(p, Profile::Flat { .. }) => {
                        // Every column the flat bottom reaches is cut to the move's z.
                        cols.cut_row(iy, range, |_| l.a.z)
                    }
                    LineKind::Horizontal => {
                        cols.cut_row(iy, range, |ix| l.zmin_horizontal(p, q(ix)))
                    }
                    LineKind::Vertical => cols.cut_row(iy, range, |ix| l.zmin_vertical(p, q(ix))),
                    LineKind::Ramp => cols.cut_row(iy, range, |ix| l.zmin_ramp(p, q(ix))),
                };
            }
            Shape::Arc(a) => {
                for (x0, x1) in a.row(r, y).into_iter().flatten() {
                    cut |= cols.cut_row(iy, grid.columns_between_x(x0, x1), |ix| {
                        let d2 = a.dist2(DVec2::new(x_of(ix), y));
                        if d2 <= r2 {
                            a.z + p.h2(d2)
                        } else {
                            f64::INFINITY
                        }
                    });
                }
            }
        }
    }
    cut
}

// ---------------------------------------------------------------------------------------------
// Chunks of primitives, applied in bands.

/// Primitives per chunk, and the estimated column visits after which a chunk is run: bounds
/// the memory a long job takes and lets the progress bar move.
const CHUNK_PRIMS: usize = 1 << 15;
const CHUNK_MOVES: usize = 1 << 16;
const CHUNK_WORK: f64 = 8e6;
/// Below this many estimated column visits a chunk is run on one thread.
const PARALLEL_WORK: f64 = 2e5;
/// Helical arcs are split into at most this many chords.
const MAX_CHORDS: usize = 1 << 16;

struct Chunk {
    prims: Vec<Prim>,
    /// (block, move, is a rapid) for each move with primitives in this chunk.
    moves: Vec<(usize, usize, bool)>,
    work: f64,
}

impl Chunk {
    fn new() -> Chunk {
        Chunk {
            prims: Vec::new(),
            moves: Vec::new(),
            work: 0.0,
        }
    }

    fn push(&mut self, grid: &Grid, shape: Shape, profile: Profile, tag: u32) {
        let r = profile.radius();
        let (lo, hi, area, cost) = match &shape {
            Shape::Line(l) => {
                let (a, b) = (l.a.truncate(), l.b.truncate());
                let len = l.l2.sqrt();
                let cost = if l.kind == LineKind::Ramp && !matches!(profile, Profile::Flat { .. }) {
                    30.0
                } else {
                    1.0
                };
                (
                    a.min(b),
                    a.max(b),
                    2.0 * r * len + std::f64::consts::PI * r * r,
                    cost,
                )
            }
            Shape::Arc(a) => (
                a.lo,
                a.hi,
                2.0 * r * a.rho * a.sweep + std::f64::consts::PI * r * r,
                3.0,
            ),
        };
        let rows = grid.rows_between_y(lo.y - r - PAD, hi.y + r + PAD);
        if rows.is_empty()
            || grid
                .columns_between_x(lo.x - r - PAD, hi.x + r + PAD)
                .is_empty()
        {
            // Off the stone: nothing to cut.
            return;
        }
        let cells = (area / grid.cell_area()).min(grid.len() as f64);
        self.work += cells.max(rows.len() as f64) * cost;
        self.prims.push(Prim {
            shape,
            profile,
            rows: (rows.start, rows.end),
            tag,
        });
    }

    /// The primitives of a move from `from`.
    fn push_move(&mut self, grid: &Grid, from: DVec3, m: &Move, profile: Profile, tag: u32) {
        match *m {
            Move::Rapid(p) | Move::Linear(p) => {
                self.push(grid, Shape::Line(Line::new(from, p)), profile, tag)
            }
            Move::Arc { to, center, ccw } => {
                // The radius is the start's (the end's may differ by rounding; G-code
                // controllers refuse arcs whose ends disagree by more than a few microns).
                let rho = (from.truncate() - center).length();
                if !rho.is_finite() {
                    // Finite coordinates, but too far apart to measure: nothing sensible to cut.
                    return;
                }
                if rho <= 1e-9 {
                    self.push(grid, Shape::Line(Line::new(from, to)), profile, tag);
                    return;
                }
                let v0 = from.truncate() - center;
                let v1 = to.truncate() - center;
                let (th0, th1) = (v0.y.atan2(v0.x), v1.y.atan2(v1.x));
                let tau = std::f64::consts::TAU;
                let mut sweep = if ccw { th1 - th0 } else { th0 - th1 }.rem_euclid(tau);
                // Same start and end: a full circle, as G-code reads it.
                if sweep < 1e-12 {
                    sweep = tau;
                }
                if (to.z - from.z).abs() < 1e-12 {
                    // Counter-clockwise from the start, or from the end of a clockwise arc:
                    // the same set of points.
                    let start = if ccw { th0 } else { th1 };
                    let arc = ArcZ::new(center, rho, start, sweep, from.z);
                    self.push(grid, Shape::Arc(arc), profile, tag);
                    return;
                }
                // A helix: chords with a sagitta of at most res/20.
                let s = (grid.res / 20.0 / rho).min(1.0);
                let step = (2.0 * (1.0 - s).acos()).clamp(1e-9, std::f64::consts::FRAC_PI_4);
                let n = ((sweep / step).ceil() as usize).clamp(1, MAX_CHORDS);
                let dir = if ccw { 1.0 } else { -1.0 };
                let mut at = from;
                for k in 1..=n {
                    let next = if k == n {
                        to
                    } else {
                        let f = k as f64 / n as f64;
                        let th = th0 + dir * sweep * f;
                        let xy = center + DVec2::new(th.cos(), th.sin()) * rho;
                        DVec3::new(xy.x, xy.y, from.z + (to.z - from.z) * f)
                    };
                    self.push(grid, Shape::Line(Line::new(at, next)), profile, tag);
                    at = next;
                }
            }
        }
    }

    fn full(&self) -> bool {
        self.prims.len() >= CHUNK_PRIMS
            || self.moves.len() >= CHUNK_MOVES
            || self.work >= CHUNK_WORK
    }

    /// Apply the chunk to the stone; the moves (by tag) that removed stone.
    fn run(&self, stone: &mut Stone, parallel: bool) -> Vec<bool> {
        let mut cut = vec![false; self.moves.len()];
        let grid = stone.grid;
        let threads = rayon::current_num_threads();
        if stone.lower.is_empty() && parallel && threads > 1 && self.work >= PARALLEL_WORK {
            // Bands of rows: a few per thread, at most 64 rows each.
            let band_rows = (grid.ny / (4 * threads)).clamp(8, 64);
            let bands = grid.ny.div_ceil(band_rows);
            if bands >= 2 {
                let mut lists: Vec<Vec<u32>> = vec![Vec::new(); bands];
                for (k, p) in self.prims.iter().enumerate() {
                    for list in &mut lists[p.rows.0 / band_rows..p.rows.1.div_ceil(band_rows)] {
                        list.push(k as u32);
                    }
                }
                let per_band: Vec<Vec<u32>> = stone
                    .top
                    .par_chunks_mut(band_rows * grid.nx)
                    .zip(lists.par_iter())
                    .enumerate()
                    .map(|(b, (top, list))| {
                        let row0 = b * band_rows;
                        let row1 = (row0 + band_rows).min(grid.ny);
                        let mut band = Band {
                            top,
                            row0,
                            nx: grid.nx,
                        };
                        let mut tags = Vec::new();
                        for &k in list {
                            let p = &self.prims[k as usize];
                            let rows = p.rows.0.max(row0)..p.rows.1.min(row1);
                            if apply(p, &grid, rows, &mut band) {
                                tags.push(p.tag);
                            }
                        }
                        tags
                    })
                    .collect();
                for t in per_band.into_iter().flatten() {
                    cut[t as usize] = true;
                }
                return cut;
            }
        }
        if stone.lower.is_empty() {
            let mut band = Band {
                top: &mut stone.top,
                row0: 0,
                nx: grid.nx,
            };
            for p in &self.prims {
                if apply(p, &grid, p.rows.0..p.rows.1, &mut band) {
                    cut[p.tag as usize] = true;
                }
            }
        } else {
            let mut whole = Whole(stone);
            for p in &self.prims {
                if apply(p, &grid, p.rows.0..p.rows.1, &mut whole) {
                    cut[p.tag as usize] = true;
                }
            }
        }
        cut
    }
}

fn run(
    stone: &mut Stone,
    tools: &[Tool],
    blocks: &[Block],
    start: DVec3,
    opts: &SimOptions,
    parallel: bool,
) -> Result<(SimReport, DVec3), Diagnostic> {
    if stone.is_developed() {
        // A curved stone: the tool stands on its normals.
        return super::posed::run(stone, tools, blocks, start, opts, parallel);
    }
    let t0 = Instant::now();
    let profiles = profiles(tools, blocks)?;
    let before = stone.solid_volume();
    let total: usize = blocks.iter().map(|b| b.moves.len()).sum();
    let mut progress = Progress::new(opts.progress, total);
    let grid = stone.grid;
    let mut report = SimReport {
        moves: total,
        ..SimReport::default()
    };
    let mut chunk = Chunk::new();
    let mut chunk_moves = 0usize;
    let flush = |chunk: &mut Chunk, report: &mut SimReport, stone: &mut Stone| {
        let cut = chunk.run(stone, parallel);
        for (&(bi, mi, rapid), &c) in chunk.moves.iter().zip(&cut) {
            if c {
                report.cutting_moves += 1;
                if rapid {
                    report.rapid_cuts.push((bi, mi));
                }
            }
        }
        chunk.prims.clear();
        chunk.moves.clear();
        chunk.work = 0.0;
    };
    let mut pos = start;
    for (bi, b) in blocks.iter().enumerate() {
        let Some(profile) = profiles.get(b.tool).copied().flatten() else {
            continue;
        };
        for (mi, m) in b.moves.iter().enumerate() {
            chunk_moves += 1;
            if !m.is_finite() {
                continue;
            }
            if !pos.is_finite() {
                // Starting from nowhere (a non-finite `start`): the move only says where the
                // tool is now.
                pos = m.end();
                continue;
            }
            let tag = chunk.moves.len() as u32;
            chunk.moves.push((bi, mi, matches!(m, Move::Rapid(_))));
            chunk.push_move(&grid, pos, m, profile, tag);
            pos = m.end();
            if chunk.full() {
                flush(&mut chunk, &mut report, stone);
                progress.inc(chunk_moves);
                chunk_moves = 0;
            }
        }
    }
    flush(&mut chunk, &mut report, stone);
    progress.inc(chunk_moves);
    progress.finish();
    report.removed_volume = before - stone.solid_volume();
    report.seconds = t0.elapsed().as_secs_f64();
    Ok((report, pos))
}

// ---------------------------------------------------------------------------------------------
// Cuts beyond the block

/// What a job cut beyond its block.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Beyond {
    /// Cutting moves whose tool leaves the block's sides below its top: (block, move).
    pub leaving: Vec<(usize, usize)>,
    /// Cutting moves whose tip goes below the block's bottom.
    pub below: Vec<(usize, usize)>,
    /// Volume the tools swept beyond the block's sides (mm³): what a large enough block
    /// would have lost there.
    pub outside_volume: f64,
    /// Volume swept below the block's bottom, within its sides (mm³).
    pub below_volume: f64,
}

/// Simulate a job on a block, and what it cut beyond it: the moves that leave the block, and
/// the volume there, from one run on a block grown to hold every cut (its columns aligned with
/// the block's, so the block's columns are the same bytes as a run on the block alone).
pub fn simulate_on_block(
    stock: &crate::toolpath::ir::Stock,
    res: f64,
    limit: u64,
    path: &Toolpath,
    opts: &SimOptions,
) -> Result<(Stone, SimReport, Beyond), Diagnostic> {
    let crate::toolpath::ir::Stock::Block {
        width,
        depth,
        thickness,
        material,
    } = stock;
    let block = Stone::new(stock, res, limit)?;
    let mut beyond = Beyond::default();
    // Which cutting moves leave the block (the tool's footprint, below the top).
    let mut at = DVec3::new(0.0, 0.0, path.safe_z);
    let (mut lo, mut hi) = (DVec3::splat(f64::INFINITY), DVec3::splat(f64::NEG_INFINITY));
    for (bi, b) in path.blocks.iter().enumerate() {
        let r = path.tools.get(b.tool).map_or(0.0, |t| t.diameter / 2.0);
        for (mi, m) in b.moves.iter().enumerate() {
            if !m.is_finite() {
                continue;
            }
            let (l, h) = crate::toolpath::read::place::move_box(at, m);
            at = m.end();
            if l.z >= 0.0 {
                continue;
            }
            let (l, h) = (l - DVec3::new(r, r, 0.0), h + DVec3::new(r, r, 0.0));
            lo = lo.min(l);
            hi = hi.max(h);
            if matches!(m, Move::Rapid(_)) {
                continue;
            }
            if l.x < 0.0 || l.y < 0.0 || h.x > *width || h.y > *depth {
                beyond.leaving.push((bi, mi));
            }
            if l.z < -thickness {
                beyond.below.push((bi, mi));
            }
        }
    }
    let g = block.grid;
    let cells = |v: f64| (v.max(0.0) / res).ceil() as usize;
    let (left, front) = (cells(-lo.x), cells(-lo.y));
    let (right, back) = (
        cells(hi.x - g.nx as f64 * res),
        cells(hi.y - g.ny as f64 * res),
    );
    let extra = (-thickness - lo.z).max(0.0);
    if left + front + right + back == 0 && extra == 0.0 {
        let mut stone = block;
        let report = simulate(&mut stone, path, opts)?;
        return Ok((stone, report, beyond));
    }
    let grown = crate::toolpath::ir::Stock::Block {
        width: (g.nx + left + right) as f64 * res,
        depth: (g.ny + front + back) as f64 * res,
        thickness: thickness + extra + 1.0,
        material: material.clone(),
    };
    let mut halo = Stone::new(&grown, res, limit)?;
    let by = DVec2::new(left as f64 * res, front as f64 * res);
    let shifted = path.shifted(by);
    // The same start as on the block alone.
    let start = by.extend(path.safe_z);
    let (mut report, _) = simulate_blocks(&mut halo, &shifted.tools, &shifted.blocks, start, opts)?;
    // The block: the grown stone's columns over it, cut to its thickness.
    let mut stone = block;
    let (t, bottom) = (-*thickness as f32, -(thickness + extra + 1.0) as f32);
    let mut below_solid = 0.0f64;
    for iy in 0..g.ny {
        for ix in 0..g.nx {
            let i = g.index(ix, iy);
            let runs: Vec<Run> = halo.runs(ix + left, iy + front).collect();
            let mut kept = runs.iter().filter_map(|r| {
                let c = Run {
                    lo: r.lo.max(t),
                    hi: r.hi.min(0.0),
                };
                (c.lo < c.hi).then_some(c)
            });
            stone.top[i] = kept.next().unwrap_or(Run::EMPTY);
            let rest: Vec<Run> = kept.collect();
            if !rest.is_empty() {
                stone.lower.insert(i, rest);
            }
            below_solid += runs
                .iter()
                .map(|r| (r.hi.min(t) - r.lo.max(bottom)).max(0.0) as f64)
                .sum::<f64>();
        }
    }
    let area = g.cell_area();
    beyond.below_volume = (g.len() as f64 * (t - bottom) as f64 - below_solid) * area;
    let block_removed = stone.removed_volume();
    beyond.outside_volume = (report.removed_volume - block_removed - beyond.below_volume).max(0.0);
    report.removed_volume = block_removed;
    Ok((stone, report, beyond))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::toolpath::ir::ToolKind;

    fn tool(kind: ToolKind, d: f64) -> Tool {
        Tool {
            number: None,
            kind,
            diameter: d,
            flute_length: 10.0,
            feed: 1000.0,
            plunge: 300.0,
            spindle: 18000.0,
        }
    }

    #[test]
    fn profiles_follow_their_formulas() {
        let flat = Profile::of(&tool(ToolKind::Flat, 4.0)).unwrap();
        assert_eq!(flat.h(0.0), 0.0);
        assert_eq!(flat.h(2.0), 0.0);
        let ball = Profile::of(&tool(ToolKind::Ball, 4.0)).unwrap();
        assert!((ball.h(0.0)).abs() < 1e-12);
        assert!((ball.h(2.0) - 2.0).abs() < 1e-12);
        assert!((ball.h(1.0) - (2.0 - 3f64.sqrt())).abs() < 1e-12);
        let v = Profile::of(&tool(
            ToolKind::V {
                angle: 90f64.to_radians(),
                tip: 1.0,
            },
            6.0,
        ))
        .unwrap();
        assert_eq!(v.h(0.3), 0.0);
        assert!((v.h(2.5) - 2.0).abs() < 1e-12);
        let v60 = Profile::of(&tool(
            ToolKind::V {
                angle: 60f64.to_radians(),
                tip: 0.0,
            },
            6.0,
        ))
        .unwrap();
        assert!((v60.h(1.0) - 3f64.sqrt()).abs() < 1e-12);
        let bull = Profile::of(&tool(ToolKind::Bull { corner: 1.0 }, 6.0)).unwrap();
        assert_eq!(bull.h(1.9), 0.0);
        assert!((bull.h(3.0) - 1.0).abs() < 1e-12);
        assert!((bull.h(2.5) - (1.0 - 0.75f64.sqrt())).abs() < 1e-12);
        let drill = Profile::of(&tool(
            ToolKind::Drill {
                point: 90f64.to_radians(),
            },
            3.0,
        ))
        .unwrap();
        assert!((drill.h(1.5) - 1.5).abs() < 1e-12);
        // Beyond R the profile is clamped.
        assert!((ball.h(5.0) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn every_profile_is_convex_and_nondecreasing() {
        let kinds = [
            ToolKind::Flat,
            ToolKind::Ball,
            ToolKind::V {
                angle: 1.0,
                tip: 0.5,
            },
            ToolKind::Bull { corner: 0.7 },
            ToolKind::Drill { point: 2.0 },
        ];
        for k in kinds {
            let p = Profile::of(&tool(k, 3.0)).unwrap();
            let n = 300;
            let h: Vec<f64> = (0..=n).map(|i| p.h(1.5 * i as f64 / n as f64)).collect();
            for i in 1..n {
                assert!(h[i] >= h[i - 1] - 1e-12, "{k:?} decreases at {i}");
                assert!(
                    h[i - 1] + h[i + 1] >= 2.0 * h[i] - 1e-12,
                    "{k:?} not convex at {i}"
                );
            }
        }
    }

    #[test]
    fn bad_tools_have_no_profile() {
        assert!(Profile::of(&tool(ToolKind::Flat, 0.0)).is_err());
        assert!(Profile::of(&tool(ToolKind::Flat, f64::NAN)).is_err());
        assert!(Profile::of(&tool(
            ToolKind::V {
                angle: 0.0,
                tip: 0.0
            },
            3.0
        ))
        .is_err());
        assert!(Profile::of(&tool(ToolKind::Drill { point: 4.0 }, 3.0)).is_err());
    }

    #[test]
    fn nearest_point_of_a_segment() {
        let flat = Profile::Flat { r: 1.0 };
        let l = Line::new(DVec3::new(0.0, 0.0, -1.0), DVec3::new(10.0, 0.0, -1.0));
        assert_eq!(l.kind, LineKind::Horizontal);
        assert_eq!(l.zmin(&flat, DVec2::new(5.0, 0.99)), -1.0);
        assert_eq!(l.zmin(&flat, DVec2::new(5.0, 1.01)), f64::INFINITY);
        // Beyond the end: the end disc.
        assert_eq!(l.zmin(&flat, DVec2::new(10.7, 0.7)), -1.0);
        assert_eq!(l.zmin(&flat, DVec2::new(10.8, 0.8)), f64::INFINITY);
        let ball = Profile::Ball { r: 1.0 };
        let z = l.zmin(&ball, DVec2::new(-0.6, 0.0));
        assert!((z - (-1.0 + 1.0 - 0.64f64.sqrt())).abs() < 1e-12);
        let z = l.zmin(&ball, DVec2::new(3.0, 0.6));
        assert!((z - (-1.0 + 1.0 - 0.64f64.sqrt())).abs() < 1e-12);
    }

    #[test]
    fn capsule_rows_cover_exactly_the_capsule() {
        let (a, b, r) = (DVec2::new(1.0, 2.0), DVec2::new(7.0, 5.0), 1.3);
        let dist = |p: DVec2| {
            let d = b - a;
            let t = ((p - a).dot(d) / d.length_squared()).clamp(0.0, 1.0);
            (p - a - d * t).length()
        };
        for k in 0..200 {
            let y = -0.5 + k as f64 * 0.05;
            let row = capsule_row(a, b, r, y);
            for j in 0..400 {
                let x = -1.0 + j as f64 * 0.025;
                let inside = dist(DVec2::new(x, y)) <= r;
                let in_row = row.is_some_and(|(x0, x1)| x0 <= x && x <= x1);
                if (dist(DVec2::new(x, y)) - r).abs() > 1e-6 {
                    assert_eq!(inside, in_row, "({x}, {y})");
                }
            }
        }
        // Horizontal and vertical segments.
        assert_eq!(
            capsule_row(a, DVec2::new(5.0, 2.0), 1.0, 2.5).map(|r| r.0.round()),
            Some(0.0)
        );
        assert!(capsule_row(a, DVec2::new(1.0, 8.0), 1.0, 5.0).is_some());
        assert!(capsule_row(a, DVec2::new(1.0, 8.0), 1.0, 9.5).is_none());
    }

    #[test]
    fn nearest_point_of_an_arc() {
        // The upper half of the unit circle about (0, 0), counter-clockwise from (1, 0).
        let arc = ArcZ::new(DVec2::ZERO, 1.0, 0.0, std::f64::consts::PI, 0.0);
        assert!((arc.dist2(DVec2::new(0.0, 2.0)) - 1.0).abs() < 1e-12);
        assert!((arc.dist2(DVec2::new(0.0, 0.5)) - 0.25).abs() < 1e-12);
        assert!((arc.dist2(DVec2::ZERO) - 1.0).abs() < 1e-12);
        // Below: the nearer end.
        assert!((arc.dist2(DVec2::new(1.0, -1.0)) - 1.0).abs() < 1e-12);
        assert!((arc.dist2(DVec2::new(-2.0, -1.0)) - 2.0).abs() < 1e-12);
        assert!((arc.lo - DVec2::new(-1.0, 0.0)).length() < 1e-12);
        assert!((arc.hi - DVec2::new(1.0, 1.0)).length() < 1e-12);
        // Row y = 0.5 with r = 0.2: two pieces of the annulus.
        let [l, r] = arc.row(0.2, 0.5);
        let (l, r) = (l.unwrap(), r.unwrap());
        assert!(l.1 < -0.5 && r.0 > 0.5, "{l:?} {r:?}");
    }

    #[test]
    fn the_ball_ramp_closed_form_agrees_with_the_search() {
        let a = DVec3::new(0.0, 0.0, 0.0);
        let b = DVec3::new(6.0, 2.0, -3.0);
        let l = Line::new(a, b);
        let ball = Profile::Ball { r: 1.5 };
        for i in 0..40 {
            for j in 0..20 {
                let q = DVec2::new(-2.0 + i as f64 * 0.25, -2.0 + j as f64 * 0.3);
                let exact = l.zmin(&ball, q);
                // Dense sampling.
                let mut brute = f64::INFINITY;
                for k in 0..=20000 {
                    let t = k as f64 / 20000.0;
                    let c = a.lerp(b, t);
                    let d2 = (c.truncate() - q).length_squared();
                    if d2 <= 2.25 {
                        brute = brute.min(c.z + ball.h2(d2));
                    }
                }
                if brute.is_finite() {
                    assert!((exact - brute).abs() < 1e-3, "{q}: {exact} vs {brute}");
                    assert!(exact <= brute + 1e-12, "{q}: {exact} above {brute}");
                } else {
                    assert!(exact == f64::INFINITY || exact > 1e9 || (exact - brute).abs() < 1e-3);
                }
            }
        }
    }

    #[test]
    fn golden_section_finds_a_convex_minimum() {
        let m = golden_min(0.0, 1.0, 10.0, |t| (t - 0.3) * (t - 0.3) + 2.0);
        assert!((m - 2.0).abs() < 1e-12);
        let m = golden_min(0.2, 0.9, 10.0, |t| (t - 0.05).abs());
        assert!((m - 0.15).abs() < 1e-12);
    }
}
