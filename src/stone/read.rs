//! Reading the carved stone back (thesis §4.3, §5.1–5.2): what the tools left, as numbers and
//! as shapes later rules can use.
//!
//! - [`height_field`]: the top of every column, row by row.
//! - [`levels`]: the plateaus — heights held by a flat area of some size.
//! - [`section`]: the boundary of the solid at a height, fitted to maximal lines and arcs.
//! - [`profile`]: the stone cut open along a line, in an (s, z) drawing.
//! - [`islands`]: the connected pieces standing to a height, with congruence classes.
//! - [`summary`]: removed volume, levels and islands per level, for `--json`.
//!
//! Everything is asked of column centres (see [`super`]) and is deterministic: the same stone
//! gives the same shapes in the same order.
//!
//! **Where a boundary runs between two centres.** A flat tool leaves vertical walls, which the
//! columns see as a step between two centres; the boundary is put midway. Where the surface is
//! sloped (a ball or V tool) — the two heights differ by at most two columns' width and the
//! surface keeps falling beyond one of them — the boundary goes where the straight line between
//! the two heights meets the level asked for. The edge of the stock counts as boundary (it lies
//! midway to the missing centre beyond, i.e. on the stock's edge), so a section inside the
//! stock includes the stock's outline and an island reaching the edge is closed along it.

use std::collections::HashMap;

use glam::DVec2;

use super::contour::{self, Window};
use super::fit::{fit_loops, positive, FitTol};
use super::Stone;
use crate::shape::{listing_num, Element, Geometry, Shape};

/// Heights within this (mm) are one level.
pub const LEVEL_TOL: f64 = 1e-3;

/// A level needs at least this many flat columns (fewer on stones of fewer than four times
/// as many columns: a quarter of them, at least one).
pub const MIN_LEVEL_CELLS: usize = 16;

/// Two neighbouring heights differing by more than this many column widths are a wall.
const MAX_SLOPE: f64 = 2.0;

/// The top of every column, row by row (row 0 at y = 0, `grid.index` order); a column cut
/// through gives the stock's bottom.
pub fn height_field(stone: &Stone) -> Vec<f32> {
    let bottom = -stone.stock.thickness() as f32;
    stone
        .top
        .iter()
        .map(|r| if r.is_empty() { bottom } else { r.hi })
        .collect()
}

/// A plateau of the carved stone.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Level {
    /// Its height (mm; 0 is the top of the stock).
    pub z: f64,
    /// The area of the columns whose top is at this level (mm²).
    pub area: f64,
}

/// The top of a column (of its highest run), `None` when cut through.
fn top(stone: &Stone, i: usize) -> Option<f32> {
    let r = stone.top[i];
    (!r.is_empty()).then_some(r.hi)
}

/// The plateaus of the stone, from the top down.
///
/// The rule: a column is *flat* when the tops of all its neighbours (4-neighbours on the grid)
/// are within [`LEVEL_TOL`] of its own. The tops of the flat columns are clustered, values
/// within [`LEVEL_TOL`] of the next joining one cluster; a cluster of at least
/// [`MIN_LEVEL_CELLS`] flat columns is a level. Its `z` is the height most of its flat columns
/// have (the higher of equals), its area that of all columns — flat or not, so a plateau's rim
/// counts — whose top lies within the cluster widened by half the tolerance. A curved surface
/// (ball, V) has no flat columns, not even at its lowest point or along a V groove's bottom
/// (where two rows may share a height but the rows beside them do not), so it adds no levels;
/// a flat floor needs to be three columns wide to be seen. Columns cut through have no top
/// and hold no level.
pub fn levels(stone: &Stone) -> Vec<Level> {
    let g = stone.grid;
    let (nx, ny) = (g.nx, g.ny);
    if g.is_empty() {
        return Vec::new();
    }
    let near =
        |i: usize, z: f32| top(stone, i).is_some_and(|w| ((w - z).abs() as f64) <= LEVEL_TOL);
    let mut counts: HashMap<u32, usize> = HashMap::new();
    let mut pending: Option<(u32, usize)> = None;
    for iy in 0..ny {
        for ix in 0..nx {
            let i = g.index(ix, iy);
            let Some(mut z) = top(stone, i) else { continue };
            if !z.is_finite() {
                continue;
            }
            if z == 0.0 {
                z = 0.0; // no negative zero
            }
            let flat = (ix == 0 || near(i - 1, z))
                && (ix + 1 == nx || near(i + 1, z))
                && (iy == 0 || near(i - nx, z))
                && (iy + 1 == ny || near(i + nx, z));
            if !flat {
                continue;
            }
            let bits = z.to_bits();
            match &mut pending {
                Some((b, c)) if *b == bits => *c += 1,
                _ => {
                    if let Some((b, c)) = pending.take() {
                        *counts.entry(b).or_default() += c;
                    }
                    pending = Some((bits, 1));
                }
            }
        }
    }
    if let Some((b, c)) = pending {
        *counts.entry(b).or_default() += c;
    }
    let mut vals: Vec<(f32, usize)> = counts
        .into_iter()
        .map(|(b, c)| (f32::from_bits(b), c))
        .collect();
    vals.sort_by(|a, b| b.0.total_cmp(&a.0));
    // Clusters as (highest, lowest, flat columns, mode, columns at the mode).
    let mut clusters: Vec<(f32, f32, usize, f32, usize)> = Vec::new();
    for (z, c) in vals {
        match clusters.last_mut() {
            Some(cl) if ((cl.1 - z) as f64) <= LEVEL_TOL => {
                cl.1 = z;
                cl.2 += c;
                if c > cl.4 {
                    cl.3 = z;
                    cl.4 = c;
                }
            }
            _ => clusters.push((z, z, c, z, c)),
        }
    }
    let min_cells = MIN_LEVEL_CELLS.min((g.len() / 4).max(1));
    clusters.retain(|cl| cl.2 >= min_cells);
    if clusters.is_empty() {
        return Vec::new();
    }
    // Area: every column whose top falls in a kept cluster (highest first, disjoint ranges).
    let half = (0.5 * LEVEL_TOL) as f32;
    // A column's area is its footprint within the block: at a coarse resolution the last
    // row and column of the grid may reach past the block's edge.
    let (width, depth) = match (&stone.development, &stone.stock) {
        (None, crate::toolpath::ir::Stock::Block { width, depth, .. }) => (*width, *depth),
        _ => (f64::INFINITY, f64::INFINITY),
    };
    let span = |k: usize, len: f64| {
        let end = (k + 1) as f64 * g.res;
        if end <= len * (1.0 + 1e-9) {
            g.res
        } else {
            (len - k as f64 * g.res).clamp(0.0, g.res)
        }
    };
    let mut areas = vec![0.0f64; clusters.len()];
    for i in 0..g.len() {
        let Some(z) = top(stone, i) else { continue };
        // First cluster whose lower end (widened) is at or below z.
        let k = clusters.partition_point(|cl| cl.1 - half > z);
        if k < clusters.len() && z <= clusters[k].0 + half {
            areas[k] += span(i % nx, width) * span(i / nx, depth);
        }
    }
    clusters
        .iter()
        .zip(areas)
        .map(|(cl, area)| Level {
            z: cl.3 as f64,
            area,
        })
        .collect()
}

/// The top of column `i` when its solid at a height is decided by its top run alone (it has no
/// lower runs), so the height field can place a boundary across it.
fn simple_top(stone: &Stone, i: usize) -> Option<f32> {
    if !stone.lower.is_empty() && stone.lower.contains_key(&i) {
        return None;
    }
    top(stone, i)
}

/// Where the boundary at height `z` crosses from column `a` (inside) towards `b` (outside):
/// the fraction of the way (see the module notes).
fn crossing(stone: &Stone, z: f32, a: (usize, usize), b: (i64, i64)) -> f64 {
    let g = &stone.grid;
    let at = |c: (i64, i64)| -> Option<f32> {
        if c.0 < 0 || c.1 < 0 || c.0 as usize >= g.nx || c.1 as usize >= g.ny {
            return None;
        }
        simple_top(stone, g.index(c.0 as usize, c.1 as usize))
    };
    let a = (a.0 as i64, a.1 as i64);
    let (Some(ha), Some(hb)) = (at(a), at(b)) else {
        return 0.5;
    };
    if !(ha >= z && hb < z) {
        return 0.5;
    }
    let dh = (ha - hb) as f64;
    if dh > MAX_SLOPE * g.res {
        return 0.5;
    }
    let step = (b.0 - a.0, b.1 - a.1);
    let rising = at((a.0 - step.0, a.1 - step.1)).is_some_and(|h| (h - ha) as f64 > LEVEL_TOL);
    let falling = at((b.0 + step.0, b.1 + step.1)).is_some_and(|h| (hb - h) as f64 > LEVEL_TOL);
    if !(rising || falling) {
        return 0.5;
    }
    ((ha - z) as f64 / dh).clamp(0.02, 0.98)
}

/// The fitting tolerances for this stone.
fn fit_tol(stone: &Stone) -> FitTol {
    FitTol::for_resolution(stone.grid.res)
}

/// The boundary of the solid at height `z` as traced loops (inside on the left), before
/// fitting.
fn section_loops(stone: &Stone, z: f64) -> Vec<Vec<DVec2>> {
    if !z.is_finite() || stone.grid.is_empty() {
        return Vec::new();
    }
    let zf = z as f32;
    let g = stone.grid;
    let simple = stone.lower.is_empty();
    let inside = |ix: usize, iy: usize| {
        let i = g.index(ix, iy);
        if simple {
            let r = stone.top[i];
            r.lo <= zf && zf <= r.hi
        } else {
            stone.solid_at(ix, iy, zf)
        }
    };
    contour::trace(&g, Window::all(&g), inside, |a, b| {
        crossing(stone, zf, a, b)
    })
}

/// The horizontal section at height `z`: the boundary of the solid there (columns solid at `z`,
/// see [`Stone::solid_at`]), fitted to maximal lines and arcs (see [`super::fit`]). The stock's
/// outline is part of it whenever the section is inside the stock. A floor exactly at `z` is
/// solid at `z`, so to see a pocket whose floor is at `z` cut a little above it.
pub fn section(stone: &Stone, z: f64) -> Shape {
    let loops = section_loops(stone, z);
    Shape::from_elements(fit_loops(&loops, &fit_tol(stone)))
}

/// The vertical section along the line from `a` to `b`, drawn in an (s, z) plane: x is the
/// distance s from `a` along the line, y is z (0 at the top of the stock, negative below).
///
/// The line is clipped to the stock and sampled at the stone's resolution, each sample reading
/// the top of the column under it. The drawing is the outline of the solid cut open: the top
/// surface (a step between two samples becomes a vertical wall midway between them, a slope
/// a straight connection), the bottom of the stock, and vertical ends where the line leaves
/// the stock or a column is cut through — fitted like a section. Runs of solid below a column's
/// highest one (undercuts) are not drawn.
pub fn profile(stone: &Stone, a: DVec2, b: DVec2) -> Shape {
    let loops = profile_loops(stone, a, b);
    Shape::from_elements(fit_loops(&loops, &fit_tol(stone)))
}

/// The profile as loops of points in the (s, z) plane, before fitting.
fn profile_loops(stone: &Stone, a: DVec2, b: DVec2) -> Vec<Vec<DVec2>> {
    let g = stone.grid;
    let d = b - a;
    let len = d.length();
    if !(len > 0.0 && len.is_finite() && a.is_finite()) || g.is_empty() {
        return Vec::new();
    }
    let u = d / len;
    let lo = g.origin;
    let hi = g.origin + DVec2::new(g.nx as f64 * g.res, g.ny as f64 * g.res);
    let (mut s0, mut s1) = (0.0f64, len);
    for (p, v, l, h) in [(a.x, u.x, lo.x, hi.x), (a.y, u.y, lo.y, hi.y)] {
        if v.abs() < 1e-15 {
            if p < l || p > h {
                return Vec::new();
            }
        } else {
            let (t1, t2) = ((l - p) / v, (h - p) / v);
            s0 = s0.max(t1.min(t2));
            s1 = s1.min(t1.max(t2));
        }
    }
    if !positive(s1 - s0) {
        return Vec::new();
    }
    let n = ((s1 - s0) / g.res).ceil().clamp(1.0, 1e9) as usize;
    let step = (s1 - s0) / n as f64;
    let heights: Vec<Option<f64>> = (0..n)
        .map(|k| {
            let p = a + u * (s0 + (k as f64 + 0.5) * step);
            let ix = (((p.x - lo.x) / g.res).floor().max(0.0) as usize).min(g.nx - 1);
            let iy = (((p.y - lo.y) / g.res).floor().max(0.0) as usize).min(g.ny - 1);
            stone.top_z(ix, iy).map(|z| z as f64)
        })
        .collect();
    let bottom = -stone.stock.thickness();
    let s_at = |k: usize| s0 + (k as f64 + 0.5) * step;
    let h_at = |k: isize| -> Option<f64> {
        if k < 0 {
            None
        } else {
            heights.get(k as usize).copied().flatten()
        }
    };
    let mut loops = Vec::new();
    let mut k = 0;
    while k < n {
        let Some(h0) = heights[k] else {
            k += 1;
            continue;
        };
        let k0 = k;
        let mut k1 = k;
        while k1 + 1 < n && heights[k1 + 1].is_some() {
            k1 += 1;
        }
        let (sl, sr) = (s0 + k0 as f64 * step, s0 + (k1 + 1) as f64 * step);
        let mut pts = vec![
            DVec2::new(sl, bottom),
            DVec2::new(sl, h0),
            DVec2::new(s_at(k0), h0),
        ];
        for j in k0..k1 {
            let (ha, hb) = (
                heights[j].unwrap_or(bottom),
                heights[j + 1].unwrap_or(bottom),
            );
            let dh = (ha - hb).abs();
            let sloped = dh <= LEVEL_TOL
                || (dh <= MAX_SLOPE * step && {
                    let sense = (hb - ha).signum();
                    let before = h_at(j as isize - 1).is_some_and(|h| (ha - h) * sense > LEVEL_TOL);
                    let after = h_at(j as isize + 2).is_some_and(|h| (h - hb) * sense > LEVEL_TOL);
                    before || after
                });
            if !sloped {
                let sm = s0 + (j + 1) as f64 * step;
                pts.push(DVec2::new(sm, ha));
                pts.push(DVec2::new(sm, hb));
            }
            pts.push(DVec2::new(s_at(j + 1), hb));
        }
        let hr = heights[k1].unwrap_or(bottom);
        pts.push(DVec2::new(sr, hr));
        pts.push(DVec2::new(sr, bottom));
        loops.push(pts);
        k = k1 + 1;
    }
    loops
}

/// A connected piece of the stone standing to a height.
#[derive(Debug, Clone)]
pub struct Island {
    /// Number of columns.
    pub cells: usize,
    /// Area (mm²): columns × column area.
    pub area: f64,
    /// Centre of the columns' centres.
    pub centroid: DVec2,
    /// Its outline (outer boundary and any holes), fitted like a section; an island reaching
    /// the stock's edge is closed along it.
    pub boundary: Shape,
    /// Length of the outline (mm).
    pub perimeter: f64,
    /// Principal second moments of area about the centroid (mm⁴), larger first.
    pub moments: [f64; 2],
    /// Whether it reaches the edge of the stock; the closed islands inside do not.
    pub touches_border: bool,
    /// Congruence class: islands equal under rotation, reflection and translation share it.
    /// Classes are numbered in the order their first island appears.
    pub class: usize,
    /// Quantiles of the distance of the outline from the centroid.
    signature: Vec<f64>,
}

/// Height below `z` (mm) down to which a column still stands to `z`, so that the f32 tops of a
/// plateau at `z` all count.
const STAND_TOL: f32 = 0.5 * LEVEL_TOL as f32;

/// Islands spanning fewer columns than this both ways are pins below the resolution.
const MIN_ISLAND_SPAN: usize = 2;

/// Quantiles in an island's signature.
const SIGNATURE_LEN: usize = 32;

/// The islands at height `z`: the connected components (4-connectivity) of columns whose top
/// stands at least to `z` (within half of [`LEVEL_TOL`]), in row-major order of their first
/// column (row 0 at y = 0). The top surface decides: a void below it does not split an island.
/// Pins no more than two columns across both ways are left out: the grid cannot resolve them.
///
/// Congruence: two islands are congruent when their areas agree within half a column along
/// their perimeter, their perimeters within 5% + 4 columns, their principal second moments
/// within what moving the outline by half a column can change (½ res × perimeter × r²max), and
/// the distances of their fitted outlines from their centroids — sampled every half column
/// along the outline, as 32 quantiles — within 1.5 columns and 1 % of the island's size each. All of these are invariant
/// under rotation, reflection and translation and insensitive to how the grid falls on the
/// island. Each island joins the class of the first earlier class representative it is
/// congruent to, or starts a new class.
pub fn islands(stone: &Stone, z: f64) -> Vec<Island> {
    let g = stone.grid;
    if !z.is_finite() || g.is_empty() {
        return Vec::new();
    }
    let zf = z as f32 - STAND_TOL;
    let (nx, ny) = (g.nx, g.ny);
    let stands = |i: usize| top(stone, i).is_some_and(|h| h >= zf);
    let mut label = vec![u32::MAX; g.len()];
    let mut stack: Vec<usize> = Vec::new();
    let mut out: Vec<Island> = Vec::new();
    let ft = fit_tol(stone);
    let res = g.res;
    let mut next_id = 0u32;
    for start in 0..g.len() {
        if label[start] != u32::MAX || !stands(start) {
            continue;
        }
        // Ids count every component, reported or not, so a skipped pin never shares one.
        let id = next_id;
        next_id += 1;
        label[start] = id;
        stack.push(start);
        let (mut cells, mut touches) = (0usize, false);
        let (mut x0, mut x1, mut y0, mut y1) = (usize::MAX, 0, usize::MAX, 0);
        // Sums of centres relative to the first column, for the moments.
        let (sx0, sy0) = (start % nx, start / nx);
        let (mut sx, mut sy, mut sxx, mut sxy, mut syy) = (0.0f64, 0.0, 0.0, 0.0, 0.0);
        while let Some(i) = stack.pop() {
            let (ix, iy) = (i % nx, i / nx);
            cells += 1;
            touches |= ix == 0 || iy == 0 || ix + 1 == nx || iy + 1 == ny;
            x0 = x0.min(ix);
            x1 = x1.max(ix);
            y0 = y0.min(iy);
            y1 = y1.max(iy);
            let (dx, dy) = (
                (ix as f64 - sx0 as f64) * res,
                (iy as f64 - sy0 as f64) * res,
            );
            sx += dx;
            sy += dy;
            sxx += dx * dx;
            sxy += dx * dy;
            syy += dy * dy;
            let mut visit = |j: usize| {
                if label[j] == u32::MAX && stands(j) {
                    label[j] = id;
                    stack.push(j);
                }
            };
            if ix > 0 {
                visit(i - 1);
            }
            if ix + 1 < nx {
                visit(i + 1);
            }
            if iy > 0 {
                visit(i - nx);
            }
            if iy + 1 < ny {
                visit(i + nx);
            }
        }
        // A pin no more than two columns across either way is below what the grid resolves (one
        // column is one sample): where two passes only just meet, exact geometry leaves such
        // hairline remnants, which no one would call an island.
        let whole_stone = x1 - x0 + 1 == nx && y1 - y0 + 1 == ny;
        if x1 - x0 < MIN_ISLAND_SPAN && y1 - y0 < MIN_ISLAND_SPAN && !whole_stone {
            continue;
        }
        let nc = cells as f64;
        let (mx, my) = (sx / nc, sy / nc);
        let centroid = g.center(sx0, sy0) + DVec2::new(mx, my);
        let area = nc * g.cell_area();
        let own = res * res * res * res / 12.0;
        let a = g.cell_area() * (sxx - nc * mx * mx) + nc * own;
        let c = g.cell_area() * (syy - nc * my * my) + nc * own;
        let b = g.cell_area() * (sxy - nc * mx * my);
        let mean = 0.5 * (a + c);
        let rad = (0.25 * (a - c) * (a - c) + b * b).sqrt();
        let moments = [mean + rad, (mean - rad).max(0.0)];
        let win = Window {
            x0,
            y0,
            w: x1 + 1 - x0,
            h: y1 + 1 - y0,
        };
        let label_ref = &label;
        let loops = contour::trace(
            &g,
            win,
            |ix, iy| label_ref[g.index(ix, iy)] == id,
            |a, b| crossing(stone, z as f32, a, b),
        );
        let boundary = Shape::from_elements(fit_loops(&loops, &ft));
        let (perimeter, signature) = outline_measures(&boundary, centroid, res);
        out.push(Island {
            cells,
            area,
            centroid,
            boundary,
            perimeter,
            moments,
            touches_border: touches,
            class: 0,
            signature,
        });
    }
    classify(&mut out, res);
    out
}

/// Length of an element.
fn element_length(e: &Element) -> f64 {
    match e.geometry {
        Geometry::Point(_) => 0.0,
        Geometry::Segment { a, b } => (b - a).length(),
        Geometry::Arc {
            radius, start, end, ..
        } => radius * (end - start),
        Geometry::Circle { radius, .. } => std::f64::consts::TAU * radius,
    }
}

/// The point at fraction `t` along an element.
fn element_at(e: &Element, t: f64) -> DVec2 {
    match e.geometry {
        Geometry::Point(p) => p,
        Geometry::Segment { a, b } => a + (b - a) * t,
        Geometry::Arc {
            center,
            radius,
            start,
            end,
        } => {
            let th = start + (end - start) * t;
            center + radius * DVec2::new(th.cos(), th.sin())
        }
        Geometry::Circle { center, radius } => {
            let th = std::f64::consts::TAU * t;
            center + radius * DVec2::new(th.cos(), th.sin())
        }
    }
}

/// Perimeter of an outline and the quantiles of its distance from `centroid`.
fn outline_measures(boundary: &Shape, centroid: DVec2, res: f64) -> (f64, Vec<f64>) {
    let mut samples: Vec<(f64, f64)> = Vec::new();
    let mut perimeter = 0.0;
    for e in boundary.elements() {
        let l = element_length(&e);
        if !(l > 0.0 && l.is_finite()) {
            continue;
        }
        perimeter += l;
        let k = (l / (0.5 * res)).ceil().clamp(1.0, 1e7) as usize;
        for j in 0..k {
            let p = element_at(&e, (j as f64 + 0.5) / k as f64);
            samples.push(((p - centroid).length(), l / k as f64));
        }
    }
    samples.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: f64 = samples.iter().map(|s| s.1).sum();
    let mut sig = Vec::with_capacity(SIGNATURE_LEN);
    if total > 0.0 {
        let (mut acc, mut k) = (0.0, 0);
        for q in 0..SIGNATURE_LEN {
            let target = (q as f64 + 0.5) / SIGNATURE_LEN as f64 * total;
            while k + 1 < samples.len() && acc + samples[k].1 < target {
                acc += samples[k].1;
                k += 1;
            }
            sig.push(samples[k].0);
        }
    }
    (perimeter, sig)
}

/// Whether two islands are congruent (see [`islands`]).
fn congruent(a: &Island, b: &Island, res: f64) -> bool {
    let p = 0.5 * (a.perimeter + b.perimeter);
    let cell = res * res;
    if (a.area - b.area).abs() > 0.5 * res * p + 2.0 * cell {
        return false;
    }
    if (a.perimeter - b.perimeter).abs() > 0.05 * p + 4.0 * res {
        return false;
    }
    if a.signature.len() != b.signature.len() {
        return false;
    }
    let rmax = a
        .signature
        .iter()
        .chain(&b.signature)
        .fold(0.0f64, |m, &d| m.max(d));
    let tol_m = 0.5 * res * p * rmax * rmax + 2.0 * cell * rmax * rmax;
    if (0..2).any(|k| (a.moments[k] - b.moments[k]).abs() > tol_m) {
        return false;
    }
    a.signature
        .iter()
        .zip(&b.signature)
        .all(|(x, y)| (x - y).abs() <= 1.5 * res + SIGNATURE_REL * rmax)
}

/// Relative part of the signature tolerance: the fitted outlines of two large congruent
/// islands differ by a little more than a column where their arcs fall differently on the grid.
const SIGNATURE_REL: f64 = 0.01;

/// Number the congruence classes in order of first appearance.
fn classify(islands: &mut [Island], res: f64) {
    let mut reps: Vec<usize> = Vec::new();
    for i in 0..islands.len() {
        let class = reps
            .iter()
            .position(|&r| congruent(&islands[r], &islands[i], res));
        islands[i].class = match class {
            Some(c) => c,
            None => {
                reps.push(i);
                reps.len() - 1
            }
        };
    }
}

/// What the tools left, for `--json`.
#[derive(Debug, Clone)]
pub struct Summary {
    /// Volume removed (mm³).
    pub removed_volume: f64,
    /// The plateaus, from the top down.
    pub levels: Vec<Level>,
    /// `islands[k]`: the islands standing to `levels[k]`.
    pub islands: Vec<Vec<Island>>,
}

/// Removed volume, levels, and the islands at each level.
pub fn summary(stone: &Stone) -> Summary {
    let levels = levels(stone);
    let islands = levels.iter().map(|l| islands(stone, l.z)).collect();
    Summary {
        removed_volume: stone.removed_volume(),
        levels,
        islands,
    }
}

impl Summary {
    /// JSON with fixed key order and four decimals (mm, mm², mm³):
    /// `{"removed_volume": v, "levels": [{"z", "area", "islands": [{"class", "cells", "area",
    /// "centroid": [x, y], "perimeter", "touches_border", "segments", "arcs", "circles"}]}]}`.
    pub fn to_json(&self) -> String {
        use std::fmt::Write;
        let mut s = String::new();
        let _ = write!(
            s,
            "{{\"removed_volume\": {}, \"levels\": [",
            listing_num(self.removed_volume)
        );
        for (k, level) in self.levels.iter().enumerate() {
            if k > 0 {
                s.push_str(", ");
            }
            let _ = write!(
                s,
                "{{\"z\": {}, \"area\": {}, \"islands\": [",
                listing_num(level.z),
                listing_num(level.area)
            );
            let none = Vec::new();
            for (j, isl) in self.islands.get(k).unwrap_or(&none).iter().enumerate() {
                if j > 0 {
                    s.push_str(", ");
                }
                let (mut segs, mut arcs, mut circles) = (0, 0, 0);
                for e in isl.boundary.elements() {
                    match e.geometry {
                        Geometry::Segment { .. } => segs += 1,
                        Geometry::Arc { .. } => arcs += 1,
                        Geometry::Circle { .. } => circles += 1,
                        Geometry::Point(_) => {}
                    }
                }
                let _ = write!(
                    s,
                    "{{\"class\": {}, \"cells\": {}, \"area\": {}, \"centroid\": [{}, {}], \
                     \"perimeter\": {}, \"touches_border\": {}, \"segments\": {segs}, \
                     \"arcs\": {arcs}, \"circles\": {circles}}}",
                    isl.class,
                    isl.cells,
                    listing_num(isl.area),
                    listing_num(isl.centroid.x),
                    listing_num(isl.centroid.y),
                    listing_num(isl.perimeter),
                    isl.touches_border
                );
            }
            s.push_str("]}");
        }
        s.push_str("]}");
        s
    }
}
