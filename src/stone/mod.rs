//! The voxel stone (thesis §4.3, §5.1–5.2): what the tools leave, as opposed to the drawing.
//!
//! The stock is a grid of vertical columns, each a sorted list of disjoint runs of solid in z
//! (not a dense 3-D bitmap). A 3-axis cut only ever removes an interval of a column, so a block
//! carved from above keeps one run per column: 8 bytes per column, 72 MB for a 300 × 300 mm
//! block at 0.1 mm. Columns with more than one run (curved stocks, undercuts) keep the rest in a
//! side table, so the common case pays nothing for the rare one.
//!
//! The grid: column (ix, iy) has its centre at `origin + ((ix + 0.5) res, (iy + 0.5) res)`. Every
//! question the stone answers (height, section, volume) is asked of column centres; a column is
//! cut where the tool's swept volume covers its centre line.
//!
//! - `sim` — subtracting the exact swept volume of each move (see there);
//! - `develop` — curved stones as the development of their surface, columns along its normals;
//! - `posed` — carving them with the tool along the normal;
//! - `read` — height field, levels, sections as shapes, profiles, islands, volume;
//! - `export` — binary STL, `.npy` height maps, hillshade PNG;
//! - `view` — a shaded 3-D picture of the stone along any direction (its own z-buffer).

pub mod contour;
pub mod develop;
pub mod export;
pub mod fit;
pub mod job;
pub mod posed;
pub mod read;
pub mod sim;
pub mod view;

use std::cmp::Ordering;
use std::collections::BTreeMap;

use glam::DVec2;

use crate::diag::Diagnostic;
use crate::toolpath::ir::Stock;

/// Resolution used when a program names none: fine enough for pieces up to about 300 mm.
pub const DEFAULT_RESOLUTION: f64 = 0.1;

/// The finest resolution a stone may have (mm).
pub const MIN_RESOLUTION: f64 = 1e-4;

/// The coarsest resolution a stone may have (mm).
pub const MAX_RESOLUTION: f64 = 1e5;

/// Memory the stone may take when nothing else is said (bytes).
pub const DEFAULT_MEMORY_LIMIT: u64 = 4 << 30;

/// A run of solid in one column: `lo ≤ z ≤ hi`, in millimetres.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Run {
    pub lo: f32,
    pub hi: f32,
}

impl Run {
    /// The marker for a column with no solid left.
    pub const EMPTY: Run = Run {
        lo: f32::INFINITY,
        hi: f32::NEG_INFINITY,
    };

    pub fn is_empty(self) -> bool {
        // NaN bounds count as empty.
        self.lo.partial_cmp(&self.hi).is_none_or(Ordering::is_gt)
    }

    /// The run left of a column's only run after everything above `z` is cut away: the one
    /// rule for a cut from above, shared by [`Stone::remove`] and the simulation's bands.
    pub(crate) fn cut_from_above(self, z: f32) -> Run {
        if self.is_empty() || z.is_nan() {
            self
        } else if z <= self.lo {
            Run::EMPTY
        } else {
            Run {
                lo: self.lo,
                hi: self.hi.min(z),
            }
        }
    }
}

/// The columns' layout in the plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Grid {
    /// Corner of column (0, 0).
    pub origin: DVec2,
    /// Column width in mm (square columns).
    pub res: f64,
    pub nx: usize,
    pub ny: usize,
}

impl Grid {
    /// Centre of column (ix, iy).
    pub fn center(&self, ix: usize, iy: usize) -> DVec2 {
        self.origin + DVec2::new((ix as f64 + 0.5) * self.res, (iy as f64 + 0.5) * self.res)
    }

    /// The columns whose centres have x in `[x0, x1]` (clamped to the grid; empty when none).
    pub fn columns_between_x(&self, x0: f64, x1: f64) -> std::ops::Range<usize> {
        index_range(x0 - self.origin.x, x1 - self.origin.x, self.res, self.nx)
    }

    /// The rows whose centres have y in `[y0, y1]`.
    pub fn rows_between_y(&self, y0: f64, y1: f64) -> std::ops::Range<usize> {
        index_range(y0 - self.origin.y, y1 - self.origin.y, self.res, self.ny)
    }

    pub fn len(&self) -> usize {
        self.nx * self.ny
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    pub fn index(&self, ix: usize, iy: usize) -> usize {
        iy * self.nx + ix
    }

    /// Area of one column's footprint (mm²).
    pub fn cell_area(&self) -> f64 {
        self.res * self.res
    }
}

/// Indices i in 0..n with (i + 0.5) res in [a, b].
fn index_range(a: f64, b: f64, res: f64, n: usize) -> std::ops::Range<usize> {
    if a.partial_cmp(&b).is_none_or(Ordering::is_gt) {
        return 0..0;
    }
    let lo = (a / res - 0.5).ceil().max(0.0);
    let hi = ((b / res - 0.5).floor() + 1.0).min(n as f64);
    if hi <= lo {
        return 0..0;
    }
    lo as usize..hi as usize
}

/// The carved stone: the stock's columns as runs of solid.
#[derive(Debug, Clone)]
pub struct Stone {
    pub grid: Grid,
    /// What the stone was before carving.
    pub stock: Stock,
    /// The highest run of each column (`Run::EMPTY` when nothing is left), row by row.
    pub(crate) top: Vec<Run>,
    /// Further runs below the top one, for the few columns that have them, highest first.
    pub(crate) lower: BTreeMap<usize, Vec<Run>>,
    /// For a curved stone: the surface whose development the grid is (see [`develop`]).
    pub development: Option<std::sync::Arc<dyn develop::Development>>,
    /// A developed stone's volume before carving (its columns are not all alike).
    pub(crate) stock_volume_cache: Option<f64>,
}

/// Bytes one column costs.
const BYTES_PER_COLUMN: u64 = std::mem::size_of::<Run>() as u64;

impl Stone {
    /// The memory a stock at a resolution needs, in bytes (before any cut splits a column).
    fn memory_needed(stock: &Stock, res: f64) -> u64 {
        let (nx, ny) = grid_size(stock, res);
        (nx as u64)
            .saturating_mul(ny as u64)
            .saturating_mul(BYTES_PER_COLUMN)
    }

    /// A fresh stock at resolution `res` (mm), refusing one that would need more than `limit`
    /// bytes.
    pub fn new(stock: &Stock, res: f64, limit: u64) -> Result<Stone, Diagnostic> {
        check_resolution(stock, res)?;
        check_memory(stock, res, limit, |r| Stone::memory_needed(stock, r))?;
        let (nx, ny) = grid_size(stock, res);
        let grid = Grid {
            origin: DVec2::ZERO,
            res,
            nx,
            ny,
        };
        let full = match stock {
            Stock::Block { thickness, .. } => Run {
                lo: -*thickness as f32,
                hi: 0.0,
            },
        };
        Ok(Stone {
            grid,
            stock: stock.clone(),
            top: vec![full; grid.len()],
            lower: BTreeMap::new(),
            development: None,
            stock_volume_cache: None,
        })
    }

    /// The z of the top surface of column (ix, iy); `None` when the column is cut through.
    pub fn top_z(&self, ix: usize, iy: usize) -> Option<f32> {
        let r = self.top[self.grid.index(ix, iy)];
        (!r.is_empty()).then_some(r.hi)
    }

    /// The runs of a column, highest first.
    pub fn runs(&self, ix: usize, iy: usize) -> impl Iterator<Item = Run> + '_ {
        let i = self.grid.index(ix, iy);
        let top = self.top[i];
        std::iter::once(top)
            .filter(|r| !r.is_empty())
            .chain(self.lower.get(&i).into_iter().flatten().copied())
    }

    /// Whether the centre line of column (ix, iy) is solid at height z.
    pub fn solid_at(&self, ix: usize, iy: usize, z: f32) -> bool {
        self.runs(ix, iy).any(|r| r.lo <= z && z <= r.hi)
    }

    /// Remove `lo ≤ z ≤ hi` from column `i` (row-major index).
    pub fn remove(&mut self, i: usize, lo: f32, hi: f32) {
        remove_from(&mut self.top[i], &mut self.lower, i, lo, hi);
    }

    /// Lower column `i`'s solid to nothing above `z` (a cut from above: the tool and its shank).
    pub fn cut_from_above(&mut self, i: usize, z: f32) {
        self.remove(i, z, f32::INFINITY);
    }

    /// Volume of solid left (mm³).
    pub fn solid_volume(&self) -> f64 {
        if let Some(d) = &self.development {
            return develop::developed_volume(d.as_ref(), &self.grid, &self.top, &self.lower);
        }
        let mut v = 0.0f64;
        for r in &self.top {
            if !r.is_empty() {
                v += (r.hi - r.lo) as f64;
            }
        }
        for runs in self.lower.values() {
            for r in runs {
                v += (r.hi - r.lo) as f64;
            }
        }
        v * self.grid.cell_area()
    }

    /// Volume of the stock before carving, at this resolution (mm³).
    pub fn stock_volume(&self) -> f64 {
        if let Some(v) = self.stock_volume_cache {
            return v;
        }
        match &self.stock {
            Stock::Block { thickness, .. } => {
                self.grid.len() as f64 * self.grid.cell_area() * thickness
            }
        }
    }

    /// Volume the tools removed (mm³).
    pub fn removed_volume(&self) -> f64 {
        self.stock_volume() - self.solid_volume()
    }

    /// Bytes the columns take now.
    pub fn memory_used(&self) -> u64 {
        let lower: u64 = self
            .lower
            .values()
            .map(|v| 48 + v.len() as u64 * BYTES_PER_COLUMN)
            .sum();
        self.top.len() as u64 * BYTES_PER_COLUMN + lower
    }
}

/// A snapshot of a stone's top surface, for cuts whose depth is measured from it.
#[derive(Debug, Clone, PartialEq)]
pub struct Surface {
    pub grid: Grid,
    /// Top z per column, row-major (the stock's bottom where a column is cut through).
    pub top: Vec<f32>,
}

impl Surface {
    /// The surface's z under a point: the column whose footprint holds it (the nearest column
    /// for points off the stone, which is what a tool overhanging the edge meets).
    pub fn z_at(&self, p: DVec2) -> f64 {
        let g = &self.grid;
        if g.is_empty() {
            return 0.0;
        }
        let fx = ((p.x - g.origin.x) / g.res).floor();
        let fy = ((p.y - g.origin.y) / g.res).floor();
        let ix = if fx.is_finite() {
            fx.clamp(0.0, (g.nx - 1) as f64) as usize
        } else {
            0
        };
        let iy = if fy.is_finite() {
            fy.clamp(0.0, (g.ny - 1) as f64) as usize
        } else {
            0
        };
        self.top[g.index(ix, iy)] as f64
    }
}

impl Stone {
    /// The top surface as it is now.
    pub fn surface(&self) -> Surface {
        let bottom = -(self.stock.thickness() as f32);
        Surface {
            grid: self.grid,
            top: self
                .top
                .iter()
                .map(|r| if r.is_empty() { bottom } else { r.hi })
                .collect(),
        }
    }
}

/// Remove `lo ≤ z ≤ hi` from column `i`, whose top run is `top` and whose further runs (if
/// any) are `lower[i]`; whether more than rounding was removed. Shared by [`Stone::remove`] and
/// simulations that own a band of the columns.
pub(crate) fn remove_from(
    top: &mut Run,
    lower: &mut BTreeMap<usize, Vec<Run>>,
    i: usize,
    lo: f32,
    hi: f32,
) -> bool {
    if lo.partial_cmp(&hi).is_none_or(Ordering::is_gt) || top.is_empty() {
        return false;
    }
    // The common case: a cut from above into the only run.
    if hi >= top.hi && !lower.contains_key(&i) {
        let before = *top;
        *top = before.cut_from_above(lo);
        return length(before) - length(*top) > REMOVAL_EPS;
    }
    let runs: Vec<Run> = std::iter::once(*top)
        .chain(lower.get(&i).into_iter().flatten().copied())
        .collect();
    let before: f32 = runs.iter().map(|r| length(*r)).sum();
    let mut it = subtract_runs(&runs, lo, hi).into_iter();
    *top = it.next().unwrap_or(Run::EMPTY);
    let rest: Vec<Run> = it.collect();
    let after = length(*top) + rest.iter().map(|r| length(*r)).sum::<f32>();
    if rest.is_empty() {
        lower.remove(&i);
    } else {
        lower.insert(i, rest);
    }
    before - after > REMOVAL_EPS
}

/// Less than this (mm) taken off a column does not count as cutting (f32 rounding).
const REMOVAL_EPS: f32 = 1e-4;

fn length(r: Run) -> f32 {
    if r.is_empty() {
        0.0
    } else {
        r.hi - r.lo
    }
}

/// Runs (highest first) minus `[lo, hi]`, highest first.
pub(crate) fn subtract_runs(runs: &[Run], lo: f32, hi: f32) -> Vec<Run> {
    let mut out = Vec::with_capacity(runs.len() + 1);
    for &r in runs {
        if r.hi < lo || r.lo > hi {
            out.push(r);
            continue;
        }
        if r.hi > hi {
            out.push(Run { lo: hi, hi: r.hi });
        }
        if r.lo < lo {
            out.push(Run { lo: r.lo, hi: lo });
        }
    }
    out
}

/// What `mgr sim` reads back from the stone once it is carved: each read's buffers come on
/// top of the stone's columns at the memory peak.
#[derive(Debug, Clone, Copy, Default)]
pub struct Reads {
    /// Levels and islands, as JSON.
    pub json: bool,
    pub height_map: bool,
    pub png: bool,
    pub stl: bool,
}

/// Bytes the process holds besides the stone and what it has read (code, threads, tables).
const PEAK_FIXED: f64 = 8e6;

impl Reads {
    /// The largest (bytes per column, fixed bytes) any one read adds: the reads run one after
    /// another, each freeing its buffers. Measured as resident peaks (`/usr/bin/time -v`) at
    /// two resolutions and solved for the two terms; the mesh depends on what was carved, and
    /// its figure is for an engraved and pocketed panel (see BENCHMARKS.md).
    fn extra(&self) -> (f64, f64) {
        let each = [
            (self.json, 7.4, 28e6),
            (self.height_map, 12.0, 0.0),
            (self.png, 8.0, 41e6),
            (self.stl, 11.8, 73e6),
        ];
        each.iter()
            .filter(|(on, ..)| *on)
            .fold((0.0, 0.0), |(c, f), (_, pc, pf)| {
                (f64::max(c, *pc), f64::max(f, *pf))
            })
    }
}

impl Stone {
    /// The resident peak of simulating a stock at `res` and reading it back as `reads`, in
    /// bytes, when `held` bytes are already in use (the toolpath read in).
    pub fn peak_needed(stock: &Stock, res: f64, reads: Reads, held: u64) -> u64 {
        let (nx, ny) = grid_size(stock, res);
        let columns = nx as f64 * ny as f64;
        let (per_column, fixed) = reads.extra();
        // 3 % above the measured terms, so that the estimate stays above the peak it was
        // measured against (it came within 1 % of it).
        let peak = 1.03
            * (held as f64 + PEAK_FIXED + fixed + columns * (BYTES_PER_COLUMN as f64 + per_column));
        if peak < u64::MAX as f64 {
            peak as u64
        } else {
            u64::MAX
        }
    }

    /// Refuse, before a stone is made, a simulation whose peak (see [`Stone::peak_needed`])
    /// would pass `limit`.
    pub fn check_peak(
        stock: &Stock,
        res: f64,
        reads: Reads,
        held: u64,
        limit: u64,
    ) -> Result<(), Diagnostic> {
        check_resolution(stock, res)?;
        check_memory(stock, res, limit, |r| {
            Stone::peak_needed(stock, r, reads, held)
        })
    }
}

/// A resolution is a positive length from [`MIN_RESOLUTION`] to [`MAX_RESOLUTION`].
pub fn check_resolution(stock: &Stock, res: f64) -> Result<(), Diagnostic> {
    if !(res.is_finite() && res > 0.0) {
        return Err(Diagnostic::error(
            "mgr::stone::resolution",
            format!("the stone's resolution must be a positive length, not {res} mm"),
        ));
    }
    // Below 0.1 µm the column count overflows long before memory is asked for (1e-320 mm
    // made one column); far above any stone a column's area overflows (1e308 mm made its
    // volume NaN).
    if !(MIN_RESOLUTION..=MAX_RESOLUTION).contains(&res) {
        return Err(Diagnostic::error(
            "mgr::stone::resolution",
            format!(
                "a resolution of {res} mm is {} for a stone of {}",
                if res < MIN_RESOLUTION {
                    "finer than 0.1 µm, too fine"
                } else {
                    "coarser than 100 m, too coarse"
                },
                stock.describe()
            ),
        )
        .with_help(format!(
            "a resolution is between {MIN_RESOLUTION} mm and {MAX_RESOLUTION} mm; 0.1 mm suits pieces up to about 300 mm"
        )));
    }
    Ok(())
}

/// `mgr::stone::memory` when `need(res)` passes `limit`, with the resolution that would fit.
fn check_memory(
    stock: &Stock,
    res: f64,
    limit: u64,
    need: impl Fn(f64) -> u64,
) -> Result<(), Diagnostic> {
    let needed = need(res);
    if needed <= limit {
        return Ok(());
    }
    let coarse = coarse_enough(res, limit, &need);
    Err(Diagnostic::error(
        "mgr::stone::memory",
        format!(
            "a stone of {} at {res} mm needs {} of memory, over the limit of {}",
            stock.describe(),
            crate::memory::human_bytes(needed),
            crate::memory::human_bytes(limit)
        ),
    )
    .with_help(format!(
        "use a coarser resolution (at {coarse} mm it needs {}) or raise the limit",
        crate::memory::human_bytes(need(coarse))
    )))
}

/// The finest resolution of two significant digits at or above `res` that fits in `limit`.
fn coarse_enough(res: f64, limit: u64, need: &impl Fn(f64) -> u64) -> f64 {
    let need_at = |r: f64| need(r);
    let need = need_at(res) as f64;
    let guess = res * (need / limit.max(1) as f64).sqrt();
    // Two significant digits as an integer over a power of ten, so the number prints cleanly.
    let e = 1 - guess.log10().floor() as i32;
    let p = 10f64.powi(e.abs());
    let at = |m: f64| if e >= 0 { m / p } else { m * p };
    let mut m = if e >= 0 {
        (guess * p).ceil()
    } else {
        (guess / p).ceil()
    };
    // Rounding of the column count can leave it just over: step up until it fits.
    for _ in 0..100 {
        if need_at(at(m)) <= limit {
            break;
        }
        m += 1.0;
    }
    at(m)
}

fn grid_size(stock: &Stock, res: f64) -> (usize, usize) {
    match stock {
        Stock::Block { width, depth, .. } => (cells(*width, res), cells(*depth, res)),
    }
}

/// Columns across a length: at least one, rounded to the nearest whole number.
fn cells(len: f64, res: f64) -> usize {
    let n = (len / res).round();
    if n.is_finite() && n >= 1.0 {
        n.min(usize::MAX as f64 / 2.0) as usize
    } else {
        1
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn block(w: f64, d: f64, t: f64) -> Stock {
        Stock::Block {
            width: w,
            depth: d,
            thickness: t,
            material: "test".into(),
        }
    }

    #[test]
    fn a_300mm_block_at_a_tenth_fits_in_72_megabytes() {
        let need = Stone::memory_needed(&block(300.0, 300.0, 50.0), 0.1);
        assert_eq!(need, 3000 * 3000 * 8);
    }

    #[test]
    fn too_fine_a_resolution_is_refused_with_the_memory_it_needs() {
        let e = Stone::new(&block(300.0, 300.0, 50.0), 0.001, 1 << 30).unwrap_err();
        assert_eq!(e.code, "mgr::stone::memory");
        assert!(e.message.contains("670.6 GiB"), "{}", e.message);
        assert!(e.message.contains("1.0 GiB"), "{}", e.message);
    }

    #[test]
    fn index_ranges_take_the_centres_inside() {
        assert_eq!(index_range(0.0, 1.0, 0.1, 100), 0..10);
        assert_eq!(index_range(0.04, 0.16, 0.1, 100), 0..2);
        assert_eq!(index_range(0.06, 0.14, 0.1, 100).len(), 0);
        assert_eq!(index_range(-5.0, 0.0, 0.1, 100), 0..0);
        assert_eq!(index_range(9.0, 20.0, 0.1, 100), 90..100);
    }

    #[test]
    fn removing_from_the_middle_splits_a_column_and_the_volume_follows() {
        let mut s = Stone::new(&block(1.0, 1.0, 10.0), 0.5, 1 << 20).unwrap();
        s.remove(0, -6.0, -4.0);
        let runs: Vec<Run> = s.runs(0, 0).collect();
        assert_eq!(
            runs,
            vec![
                Run { lo: -4.0, hi: 0.0 },
                Run {
                    lo: -10.0,
                    hi: -6.0
                }
            ]
        );
        assert!(s.solid_at(0, 0, -2.0) && !s.solid_at(0, 0, -5.0) && s.solid_at(0, 0, -8.0));
        s.cut_from_above(0, -7.0);
        assert_eq!(s.top_z(0, 0), Some(-7.0));
        assert!((s.removed_volume() - 7.0 * 0.25).abs() < 1e-9);
        s.cut_from_above(1, -20.0);
        assert_eq!(s.top_z(1, 0), None);
    }
}
