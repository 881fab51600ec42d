//! Carving a curved stone with the tool along its normal (thesis §4.1: the carving rules follow
//! the surface; §5: the tool stands on the surface normal, depths are measured along it).
//!
//! **The job.** A toolpath on a developed stone (see [`super::develop`]) is written in the
//! development: x, y the layout coordinates, z the height of the tool's tip above the surface
//! along the normal (negative: into the stone) — the same IR as a flat job, so every carving
//! rule makes one unchanged. The tool at development point `(p, z)` stands with its tip at
//! `P(p) + z·N(p)` and its axis along `N(p)`; between the ends of a move it follows the
//! surface at the interpolated height (a 5-axis machine interpolating in the surface's
//! coordinates).
//!
//! **The cut.** Each move is sampled at tool positions (poses), and each pose subtracts the
//! posed tool exactly from every column it meets: a column is a segment of a normal, the tool a
//! convex solid of revolution, so the intersection is one interval along the segment, found in
//! closed form (flat: a cylinder and a plane; ball: with a sphere; V and drill: a cone, a
//! quadric) or, for the bull nose's torus, by minimising the convex distance to its core and
//! bisecting the two ends. The tool goes on for ever along its axis, as on a flat stone.
//!
//! **Level cuts slide.** Most of a carving is level — the tip at one depth below the surface —
//! and for a flat tool, a ball or a V-bit the poses of a level move are not samples but the ends of
//! slides: the tool moves straight across its axis from one pose to the next with its axis kept,
//! and what a slide sweeps (`0 ≤ u ≤ len`, `h ≥ 0`, `|w| ≤` the tool's section at height h,
//! with u along the slide and w across it) is linear in the column's parameter (a quadratic for
//! the ball's bottom), so it too is cut exactly. The poses are as far apart as the surface allows: the slide's middle within
//! res/20 of the tool's true path, its axis within res/20 / depth of the next pose's (so the
//! upright tool strays at most res/20 inside the stone), and no slide longer than twice the
//! tool's diameter. On a flat stone a level cut is then exact, as on the flat simulation.
//!
//! **Between samples.** Elsewhere (ramps, plunges, bull-nose tools) what lies between
//! two poses s apart is within res/20 of the exact swept surface, measured along that surface's
//! normal: a section of radius ρ swept by discs s apart is scalloped s²/8ρ, so s ≤ √(8ρ·res/20)
//! for the tool's section at the surface (the groove's edge) and, for a ball or a bull nose,
//! for its rounded bottom; a V-bit's bottom between two tips rises k·(√(a² + s²/4) − a)
//! (k = 1/tan(angle/2), a the tip's radius), cos(angle/2) of that along its flanks' normal.
//! Poses are never further apart than res, and on a ramp at most s/10 apart in z. Where a wall
//! is steep the height of a column beside it can differ more than res/20 from the exact one
//! (the wall is within res/20 sideways).

//! **Order.** A pose only removes solid, and removal commutes, so the result does not depend on
//! the order in which columns see the poses: rows are split into bands run in parallel, and a
//! parallel run gives the same bytes as a sequential one.

use std::collections::BTreeMap;
use std::time::Instant;

use glam::{DVec2, DVec3};
use rayon::prelude::*;

use super::develop::Development;
use super::job::{profiles, Profile, Progress, SimOptions, SimReport};
use super::{remove_from, Run, Stone};
use crate::diag::Diagnostic;
use crate::geom::interval::{at_least, quadratic, Span};
use crate::toolpath::ir::{Block, Move, Tool};

/// Poses per chunk (bounds the memory a long job takes).
const CHUNK_POSES: usize = 1 << 16;
/// Poses of one move, at most (a longer move is sampled more coarsely, and said so nowhere
/// else: at res 0.1 mm that is a move of 3 m).
const MAX_POSES_PER_MOVE: usize = 1 << 16;
/// Rows per band.
const BAND_ROWS: usize = 32;
/// Columns' rays are computed when a pose first needs them, a tile of TILE × TILE at a time,
/// and kept: a job touches only the columns near its paths.
const TILE: usize = 8;

/// A band's tiles of rays, row of tiles by row of tiles.
type Tiles = Vec<Option<Box<[Ray]>>>;

/// One position of the tool.
#[derive(Debug, Clone, Copy)]
struct Pose {
    tip: DVec3,
    axis: DVec3,
    profile: Profile,
    /// The columns it can reach: centres within `reach` of `at` in the layout.
    at: DVec2,
    reach: f64,
    /// For a level move: the tool also slides from here to the next pose, its axis kept.
    sweep: Option<Slide>,
    /// Index into the chunk's move table.
    tag: u32,
}

/// A slide of the tool across its axis: `len` along `along`, `side` the other way across.
#[derive(Debug, Clone, Copy)]
struct Slide {
    along: DVec3,
    side: DVec3,
    len: f64,
}

impl Pose {
    fn lo(&self) -> DVec2 {
        self.at - DVec2::splat(self.reach)
    }

    fn hi(&self) -> DVec2 {
        self.at + DVec2::splat(self.reach)
    }

    /// Make the pose slide to the next one, and reach the columns the slide can.
    fn slide_to(&mut self, next: &Pose) {
        let v = next.tip - self.tip;
        let across = v - v.dot(self.axis) * self.axis;
        let len = across.length();
        if len.is_nan() || len <= 1e-12 {
            return;
        }
        let along = across / len;
        self.sweep = Some(Slide {
            along,
            side: self.axis.cross(along),
            len,
        });
        let half = 0.5 * (next.at - self.at).length();
        self.at = 0.5 * (self.at + next.at);
        self.reach = self.reach.max(next.reach) + half;
    }
}

/// A column's segment of the normal: `origin + s·dir` for `0 ≤ s ≤ thickness` is the point at
/// z = −s.
#[derive(Debug, Clone, Copy)]
struct Ray {
    origin: DVec3,
    dir: DVec3,
}

/// Simulate blocks on a developed stone from `start` (development coordinates); the report and
/// where the tool ended.
pub(crate) fn run(
    stone: &mut Stone,
    tools: &[Tool],
    blocks: &[Block],
    start: DVec3,
    opts: &SimOptions,
    parallel: bool,
) -> Result<(SimReport, DVec3), Diagnostic> {
    let Some(dev) = stone.development.clone() else {
        return Err(Diagnostic::error(
            "mgr::stone::not-developed",
            "this stone is flat: it is carved from above",
        ));
    };
    let t0 = Instant::now();
    let profiles = profiles(tools, blocks)?;
    let before = stone.solid_volume();
    let total: usize = blocks.iter().map(|b| b.moves.len()).sum();
    let mut report = SimReport {
        moves: total,
        ..SimReport::default()
    };
    let mut progress = Progress::new(opts.progress, total);
    let thickness = stone.stock.thickness();
    let tiles_per_band = stone.grid.nx.div_ceil(TILE) * BAND_ROWS.div_ceil(TILE);
    let mut rays: Vec<Tiles> = vec![vec![None; tiles_per_band]; stone.grid.ny.div_ceil(BAND_ROWS)];
    let mut poses: Vec<Pose> = Vec::new();
    let mut moves: Vec<(usize, usize, bool)> = Vec::new();
    let mut pos = start;
    let flush = |poses: &mut Vec<Pose>,
                 moves: &mut Vec<(usize, usize, bool)>,
                 stone: &mut Stone,
                 rays: &mut Vec<Tiles>,
                 report: &mut SimReport| {
        let cut = apply(stone, dev.as_ref(), rays, poses, moves.len(), parallel);
        for (&(bi, mi, rapid), &c) in moves.iter().zip(&cut) {
            if c {
                report.cutting_moves += 1;
                if rapid {
                    report.rapid_cuts.push((bi, mi));
                }
            }
        }
        poses.clear();
        moves.clear();
    };
    for (bi, b) in blocks.iter().enumerate() {
        let Some(profile) = profiles.get(b.tool).copied().flatten() else {
            continue;
        };
        for (mi, m) in b.moves.iter().enumerate() {
            let end = m.end();
            if !m.is_finite() {
                continue;
            }
            if !pos.is_finite() {
                pos = end;
                continue;
            }
            let tag = moves.len() as u32;
            moves.push((bi, mi, matches!(m, Move::Rapid(_))));
            let res = stone.grid.res;
            let depth = (-pos.z).min(-end.z).max(0.0);
            let slides = !matches!(profile, Profile::Bull { .. });
            if slides && pos.z == end.z && pos.z < 0.0 {
                // A level cut: the tool slides between poses, as far apart as the surface's
                // bend allows.
                let points =
                    sliding_samples(dev.as_ref(), pos, m, res / 20.0, 4.0 * profile.radius());
                let mut here: Vec<Pose> = points
                    .iter()
                    .filter_map(|&p| pose_at(dev.as_ref(), p, profile, thickness, res, tag))
                    .collect();
                // Each pose slides to the next; the last is the tool at the end, kept unless the
                // next move goes on cutting at this depth from here with a pose of its own (a
                // rapid or a retract is not charged with this move's cut).
                let goes_on = match b.moves.get(mi + 1) {
                    Some(Move::Linear(p)) => p.z == end.z,
                    Some(Move::Arc { to, .. }) => to.z == end.z,
                    _ => false,
                };
                for k in 1..here.len() {
                    let next = here[k];
                    here[k - 1].slide_to(&next);
                }
                if goes_on && here.len() > 1 {
                    here.pop();
                }
                poses.extend(here);
            } else {
                let stretch = dev.stretch(pos.z.max(end.z));
                for p in samples(pos, m, step(&profile, res, depth, stretch)) {
                    poses.extend(pose_at(dev.as_ref(), p, profile, thickness, res, tag));
                }
            }
            pos = end;
            if poses.len() >= CHUNK_POSES {
                // The bar counts the moves cut so far (those in the chunk, before it is cleared).
                progress.inc(moves.len());
                flush(&mut poses, &mut moves, stone, &mut rays, &mut report);
            }
        }
    }
    flush(&mut poses, &mut moves, stone, &mut rays, &mut report);
    progress.finish();
    report.removed_volume = before - stone.solid_volume();
    report.seconds = t0.elapsed().as_secs_f64();
    Ok((report, pos))
}

/// The largest distance between poses for a tool whose tip is `depth` below the surface (see
/// the module docs): what is left between two poses stays within res/20 of the exact sweep,
/// measured along the swept surface's normal.
fn step(p: &Profile, res: f64, depth: f64, stretch: f64) -> f64 {
    let e = res / 20.0;
    // Discs of radius ρ, s apart, leave scallops s²/8ρ deep between them.
    let scallop = |rho: f64| (8.0 * rho.max(res) * e).sqrt();
    // The groove's edge at the surface, the narrowest section that matters for its walls.
    let edge = scallop(p.radius_at(depth));
    let s = match *p {
        // A flat bottom is exact.
        Profile::Flat { .. } => edge,
        Profile::Ball { r } => edge.min(scallop(r)),
        Profile::Bull { c, .. } => edge.min(scallop(c)),
        // Between two tips the cone's bottom rises by k(√(a² + s²/4) − a), cos(angle/2) of
        // that along the normal of its flanks.
        Profile::Cone { a, k, .. } => {
            let cos = k / (1.0 + k * k).sqrt();
            edge.min(2.0 * ((a + e / cos).powi(2) - a * a).sqrt())
        }
    };
    s.min(res) / stretch.max(1.0)
}

/// Development points along a move from `from`, both ends included, at most `step` apart in
/// the layout, and `step / 10` in z (a ramp's bottom between two poses stands half a z step
/// above the exact one).
fn samples(from: DVec3, m: &Move, step: f64) -> Vec<DVec3> {
    m.points_from(from, |piece| {
        let n = (piece.length() / step)
            .max(10.0 * piece.rise().abs() / step)
            .ceil();
        if n.is_finite() {
            (n as usize).clamp(1, MAX_POSES_PER_MOVE)
        } else {
            1
        }
    })
}

/// Development points along a level move from `from` between which the tool can slide with its
/// axis kept: each piece's middle in space within `e` of the chord between its ends, the axis at
/// its ends within `e / depth` of each other (so the tool, kept upright, strays at most `e`
/// where it is in the stone), and no piece longer than `longest`.
fn sliding_samples(
    dev: &dyn Development,
    from: DVec3,
    m: &Move,
    e: f64,
    longest: f64,
) -> Vec<DVec3> {
    let depth = (-from.z).max(0.0);
    // The move as points res/2 apart (e is res/20), the candidates for the pieces' ends.
    let fine = samples(from, m, 10.0 * e);
    let at = |k: usize| fine[k];
    let tip = |p: DVec3| {
        let q = p.truncate();
        dev.point(q) + p.z * dev.normal(q)
    };
    let too_far = |i: usize, j: usize| {
        let (a, b) = (at(i), at(j));
        let (ta, tb) = (tip(a), tip(b));
        let mid = tip(at((i + j) / 2));
        (ta - tb).length() > longest
            || (mid - 0.5 * (ta + tb)).length() > e
            || (dev.normal(a.truncate()) - dev.normal(b.truncate())).length() * depth > e
    };
    // Greedy: from each kept point, the furthest fine point that is not too far (by halving).
    let mut out = vec![at(0)];
    let last = fine.len() - 1;
    let mut i = 0;
    while i < last {
        let mut step = last - i;
        while step > 1 && too_far(i, i + step) {
            step /= 2;
        }
        i += step.max(1);
        out.push(at(i));
    }
    out
}

/// The tool at development point `p`, or `None` when it cannot reach the stone.
///
/// Which columns it can reach: stone inside the tool lies below the tangent plane at `P(p)`,
/// or above it by at most the sag `σ` of a concave surface under the tool. So it is no higher
/// above the tip than `hmax = −z + σ`, and within the tool's section there (`radius_at(hmax)`)
/// of the axis — the normal line at `p`; a tip higher above the surface than `σ` meets nothing.
fn pose_at(
    dev: &dyn Development,
    p: DVec3,
    profile: Profile,
    thickness: f64,
    res: f64,
    tag: u32,
) -> Option<Pose> {
    let r = profile.radius();
    let rc = dev.concave_radius();
    let sag = if rc.is_finite() {
        rc - (rc * rc - r * r).max(0.0).sqrt()
    } else {
        0.0
    };
    if p.z > sag {
        return None;
    }
    let q = p.truncate();
    let n = dev.normal(q);
    let lateral = profile.radius_at(-p.z + sag + res) + res;
    Some(Pose {
        tip: dev.point(q) + p.z * n,
        axis: n,
        profile,
        at: q,
        reach: dev.reach(q, lateral, thickness) + res,
        sweep: None,
        tag,
    })
}

/// Apply a chunk of poses; which of the chunk's `moves` removed stone.
fn apply(
    stone: &mut Stone,
    dev: &dyn Development,
    rays: &mut [Tiles],
    poses: &[Pose],
    moves: usize,
    parallel: bool,
) -> Vec<bool> {
    let grid = stone.grid;
    let thickness = stone.stock.thickness();
    let bands = grid.ny.div_ceil(BAND_ROWS);
    // The poses each band can see.
    let mut lists: Vec<Vec<u32>> = vec![Vec::new(); bands];
    for (k, p) in poses.iter().enumerate() {
        let rows = grid.rows_between_y(p.lo().y, p.hi().y);
        if rows.is_empty() || grid.columns_between_x(p.lo().x, p.hi().x).is_empty() {
            continue;
        }
        for list in &mut lists[rows.start / BAND_ROWS..rows.end.div_ceil(BAND_ROWS)] {
            list.push(k as u32);
        }
    }
    // Each band owns its rows' top runs and its share of the lower runs.
    let mut lowers: Vec<BTreeMap<usize, Vec<Run>>> = Vec::with_capacity(bands);
    let mut rest = std::mem::take(&mut stone.lower);
    for b in 0..bands {
        let tail = rest.split_off(&((b + 1) * BAND_ROWS * grid.nx));
        lowers.push(std::mem::replace(&mut rest, tail));
    }
    let work = |b: usize,
                top: &mut [Run],
                lower: &mut BTreeMap<usize, Vec<Run>>,
                tiles: &mut Tiles,
                list: &[u32]|
     -> Vec<u32> {
        let mut tags = Vec::new();
        if list.is_empty() {
            return tags;
        }
        let row0 = b * BAND_ROWS;
        let row1 = (row0 + BAND_ROWS).min(grid.ny);
        let tiles_x = grid.nx.div_ceil(TILE);
        let mut ray_at = |ix: usize, iy: usize| -> Ray {
            let (tx, ty) = (ix / TILE, (iy - row0) / TILE);
            let tile = tiles[ty * tiles_x + tx].get_or_insert_with(|| {
                (0..TILE * TILE)
                    .map(|k| {
                        let q = grid.center(tx * TILE + k % TILE, row0 + ty * TILE + k / TILE);
                        Ray {
                            origin: dev.point(q),
                            dir: -dev.normal(q),
                        }
                    })
                    .collect()
            });
            tile[(iy - row0) % TILE * TILE + ix % TILE]
        };
        let base = row0 * grid.nx;
        for &k in list {
            let p = &poses[k as usize];
            let rows = grid.rows_between_y(p.lo().y, p.hi().y);
            let mut cut = false;
            for iy in rows.start.max(row0)..rows.end.min(row1) {
                // The row's columns within `reach` of the pose: a disc, not its box.
                let dy = grid.origin.y + (iy as f64 + 0.5) * grid.res - p.at.y;
                let half = (p.reach * p.reach - dy * dy).max(0.0).sqrt();
                for ix in grid.columns_between_x(p.at.x - half, p.at.x + half) {
                    let i = grid.index(ix, iy);
                    if top[i - base].is_empty() {
                        continue;
                    }
                    let ray = ray_at(ix, iy);
                    if let Some((s0, s1)) = interval(p, ray, thickness) {
                        cut |= remove_from(&mut top[i - base], lower, i, -s1 as f32, -s0 as f32);
                    }
                }
            }
            if cut {
                tags.push(p.tag);
            }
        }
        tags
    };
    let band_len = BAND_ROWS * grid.nx;
    let tags: Vec<Vec<u32>> = if parallel && rayon::current_num_threads() > 1 {
        stone
            .top
            .par_chunks_mut(band_len)
            .zip(lowers.par_iter_mut())
            .zip(rays.par_iter_mut())
            .zip(lists.par_iter())
            .enumerate()
            .map(|(b, (((top, lower), rays), list))| work(b, top, lower, rays, list))
            .collect()
    } else {
        stone
            .top
            .chunks_mut(band_len)
            .zip(lowers.iter_mut())
            .zip(rays.iter_mut())
            .zip(lists.iter())
            .enumerate()
            .map(|(b, (((top, lower), rays), list))| work(b, top, lower, rays, list))
            .collect()
    };
    for l in lowers {
        stone.lower.extend(l);
    }
    let mut cut = vec![false; moves];
    for t in tags.into_iter().flatten() {
        cut[t as usize] = true;
    }
    cut
}

// ---------------------------------------------------------------------------------------------
// A line against a posed tool

/// The part of a column's segment (`s` from 0 to `len`) inside the posed tool, or swept by it
/// sliding to the next pose, if any.
fn interval(pose: &Pose, ray: Ray, len: f64) -> Option<(f64, f64)> {
    let mut span = tool_span(pose, ray, len);
    if let Some(slide) = &pose.sweep {
        span = span.hull(slide_span(pose, slide, ray, len));
    }
    (!span.is_empty()).then_some((span.lo, span.hi))
}

/// The part of the segment inside the tool sliding across its axis, past its start: with h the
/// height above the tip, u the distance along the slide and w across it, `0 ≤ u ≤ len`,
/// `h ≥ 0` and `|w| ≤` the tool's section at h — all linear in s for a flat tool
/// (`|w| ≤ R`) and a cone (`|w| ≤ a + h/k`, and R), a quadratic for a ball's bottom. Together
/// with the tool at either end this is the swept volume (the section across a slide is the
/// tool's at that height).
fn slide_span(pose: &Pose, slide: &Slide, ray: Ray, len: f64) -> Span {
    let w = ray.origin - pose.tip;
    let u = ray.dir;
    let lin = |d: DVec3| (w.dot(d), u.dot(d));
    let (h0, hd) = lin(pose.axis);
    let (a0, ad) = lin(slide.along);
    let (s0, sd) = lin(slide.side);
    let r = pose.profile.radius();
    let span = Span { lo: 0.0, hi: len }
        .and(at_least(hd, h0))
        .and(at_least(ad, a0))
        .and(at_least(-ad, slide.len - a0))
        .and(at_least(-sd, r - s0))
        .and(at_least(sd, r + s0));
    match pose.profile {
        Profile::Flat { .. } => span,
        // |side| ≤ a + h/k.
        Profile::Cone { a, k, .. } => span
            .and(at_least(hd / k - sd, a + h0 / k - s0))
            .and(at_least(hd / k + sd, a + h0 / k + s0)),
        // Above the ball's centre the section is the whole width; below it, side² + (R − h)²
        // ≤ R² (the ball's centre sliding along a line: a cylinder about it).
        Profile::Ball { r } => {
            let above = span.and(at_least(hd, h0 - r));
            let (c0, cd) = (r - h0, -hd);
            let [round, _] = quadratic(
                sd * sd + cd * cd,
                s0 * sd + c0 * cd,
                s0 * s0 + c0 * c0 - r * r,
            );
            above.hull(round.and(span))
        }
        Profile::Bull { .. } => Span::NONE,
    }
}

/// The part of the segment inside the tool at its pose.
fn tool_span(pose: &Pose, ray: Ray, len: f64) -> Span {
    let a = pose.axis;
    let w = ray.origin - pose.tip;
    let u = ray.dir;
    // Height above the tip along the axis: h0 + hd·s. Squared distance from the axis:
    // A s² + 2B s + C.
    let (h0, hd) = (w.dot(a), u.dot(a));
    let (wp, up) = (w - h0 * a, u - hd * a);
    let (qa, qb, qc) = (up.dot(up), wp.dot(up), wp.dot(wp));
    let seg = Span { lo: 0.0, hi: len };
    let r = pose.profile.radius();
    let [cyl, _] = quadratic(qa, qb, qc - r * r);
    let base = cyl.and(seg);
    if base.is_empty() {
        return Span::NONE;
    }
    match pose.profile {
        Profile::Flat { .. } => base.and(at_least(hd, h0)),
        Profile::Ball { r } => {
            let above = base.and(at_least(hd, h0 - r));
            let v = w - r * a;
            let [ball, _] = quadratic(u.dot(u), v.dot(u), v.dot(v) - r * r);
            above.hull(ball.and(seg))
        }
        Profile::Cone { a: a0, k, .. } => {
            // ρ ≤ a0 + h/k = g0 + gd·s, with g ≥ 0 and h ≥ 0.
            let (g0, gd) = (a0 + h0 / k, hd / k);
            let ok = base.and(at_least(hd, h0)).and(at_least(gd, g0));
            let [p1, p2] = quadratic(qa - gd * gd, qb - g0 * gd, qc - g0 * g0);
            p1.and(ok).hull(p2.and(ok))
        }
        Profile::Bull { flat, c, .. } => bull(base.and(at_least(hd, h0)), flat, c, |s| {
            let rho = (qa * s * s + 2.0 * qb * s + qc).max(0.0).sqrt();
            (rho, h0 + hd * s)
        }),
    }
}

/// The bull nose: within `c` of its core `{ρ ≤ flat, h ≥ c}`. The squared excess distance is
/// convex along a line: its minimum by golden section, then each end by bisection.
fn bull(within: Span, flat: f64, c: f64, at: impl Fn(f64) -> (f64, f64)) -> Span {
    if within.is_empty() {
        return Span::NONE;
    }
    let g = |s: f64| {
        let (rho, h) = at(s);
        let e = (rho - flat).max(0.0);
        let f = (c - h).max(0.0);
        e * e + f * f - c * c
    };
    let m = crate::geom::golden::golden_section(within.lo, within.hi, 80, g);
    let s_min = m.mid();
    if g(s_min) > 0.0 {
        return Span::NONE;
    }
    let edge = |mut inside: f64, mut outside: f64| {
        if g(outside) <= 0.0 {
            return outside;
        }
        for _ in 0..60 {
            let mid = 0.5 * (inside + outside);
            if g(mid) <= 0.0 {
                inside = mid;
            } else {
                outside = mid;
            }
        }
        inside
    };
    Span {
        lo: edge(s_min, within.lo),
        hi: edge(s_min, within.hi),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(profile: Profile) -> Pose {
        Pose {
            tip: DVec3::ZERO,
            axis: DVec3::Z,
            profile,
            at: DVec2::ZERO,
            reach: 0.0,
            sweep: None,
            tag: 0,
        }
    }

    /// Whether the point at `s` along `ray` is inside the tool `p` with its tip at `tip`.
    fn inside_tool(p: &Profile, tip: DVec3, axis: DVec3, ray: &Ray, s: f64) -> bool {
        let q = ray.origin + s * ray.dir - tip;
        let h = q.dot(axis);
        let rho = (q - h * axis).length();
        rho <= p.radius() && h >= p.h(rho)
    }

    /// The values of s in [0, 5] at `n` even steps where `inside` holds.
    fn hits(n: usize, inside: impl Fn(f64) -> bool) -> Vec<f64> {
        (0..=n)
            .map(|i| 5.0 * i as f64 / n as f64)
            .filter(|&s| inside(s))
            .collect()
    }

    /// A vertical column at (x, 0) from z = 0 down: s is the depth.
    fn down(x: f64, top: f64) -> Ray {
        Ray {
            origin: DVec3::new(x, 0.0, top),
            dir: -DVec3::Z,
        }
    }

    #[test]
    fn a_vertical_tool_cuts_a_vertical_column_to_its_profile() {
        // Tip 1 mm below the column's top: the column is cut from its top to 1 − h(x).
        let profiles = [
            Profile::Flat { r: 1.0 },
            Profile::Ball { r: 1.0 },
            Profile::Cone {
                r: 1.0,
                a: 0.1,
                k: 3f64.sqrt(),
            },
            Profile::Bull {
                r: 1.0,
                flat: 0.6,
                c: 0.4,
            },
        ];
        for p in profiles {
            for x in [0.0, 0.05, 0.3, 0.7, 0.95] {
                if p.h(x) >= 1.0 {
                    // The tool is no lower than the column's top there.
                    assert!(interval(&pose(p), down(x, 1.0), 10.0).is_none());
                    continue;
                }
                let Some((s0, s1)) = interval(&pose(p), down(x, 1.0), 10.0) else {
                    panic!("{p:?} at {x}: no cut");
                };
                assert!(s0.abs() < 1e-12, "{p:?} at {x}: {s0}");
                let want = 1.0 - p.h(x);
                assert!((s1 - want).abs() < 1e-9, "{p:?} at {x}: {s1} vs {want}");
            }
            assert!(interval(&pose(p), down(1.01, 1.0), 10.0).is_none());
        }
    }

    #[test]
    fn a_tilted_column_meets_the_tool_where_dense_sampling_says() {
        let profiles = [
            Profile::Flat { r: 1.5 },
            Profile::Ball { r: 1.5 },
            Profile::Cone {
                r: 1.5,
                a: 0.0,
                k: 1.0 / 59f64.to_radians().tan(),
            },
            Profile::Bull {
                r: 1.5,
                flat: 1.0,
                c: 0.5,
            },
        ];
        let axis = DVec3::new(0.3, -0.2, 1.0).normalize();
        for p in profiles {
            let pose = Pose { axis, ..pose(p) };
            for k in 0..40 {
                let t = k as f64 * 0.37;
                let ray = Ray {
                    origin: DVec3::new(1.2 * t.cos(), 1.2 * t.sin(), 2.0),
                    dir: DVec3::new(0.1 * t.sin(), -0.2, -1.0).normalize(),
                };
                let hits = hits(20000, |s| inside_tool(&p, pose.tip, axis, &ray, s));
                match interval(&pose, ray, 5.0) {
                    None => assert!(hits.is_empty(), "{p:?} ray {k}: missed {hits:?}"),
                    Some((s0, s1)) => {
                        let (a, b) = (hits[0], hits[hits.len() - 1]);
                        assert!(
                            (s0 - a).abs() < 5e-4 && (s1 - b).abs() < 5e-4,
                            "{p:?} ray {k}: {s0}..{s1} vs {a}..{b}"
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn a_sliding_tool_sweeps_what_its_positions_along_the_slide_cover() {
        let axis = DVec3::new(0.2, -0.1, 1.0).normalize();
        let along = axis.cross(DVec3::new(0.3, 1.0, 0.1)).normalize();
        let slide = Slide {
            along,
            side: axis.cross(along),
            len: 2.5,
        };
        for p in [
            Profile::Flat { r: 1.5 },
            Profile::Ball { r: 1.5 },
            Profile::Cone {
                r: 3.0,
                a: 0.1,
                k: 3f64.sqrt(),
            },
            Profile::Cone {
                r: 3.0,
                a: 0.0,
                k: 1.0,
            },
        ] {
            let pose = Pose {
                axis,
                sweep: Some(slide),
                ..pose(p)
            };
            for k in 0..60 {
                let t = k as f64 * 0.61;
                let ray = Ray {
                    origin: DVec3::new(1.5 * t.cos() + 1.0, 1.5 * t.sin(), 2.0),
                    dir: DVec3::new(0.15 * t.sin(), -0.1, -1.0).normalize(),
                };
                // Inside the tool at some position along the slide (the end one included: the
                // next pose's tool is its own).
                let hits = hits(4000, |s| {
                    (0..=400).any(|j| {
                        let tip = pose.tip + along * slide.len * j as f64 / 400.0;
                        inside_tool(&p, tip, axis, &ray, s)
                    })
                });
                let end = Pose {
                    tip: pose.tip + along * slide.len,
                    sweep: None,
                    ..pose
                };
                let got = [interval(&pose, ray, 5.0), interval(&end, ray, 5.0)];
                let (lo, hi) = got
                    .iter()
                    .flatten()
                    .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &(x, y)| {
                        (a.min(x), b.max(y))
                    });
                match hits.first() {
                    None => assert!(lo > hi, "{p:?} ray {k}: cut {lo}..{hi}, nothing inside"),
                    Some(&a) => {
                        let b = hits[hits.len() - 1];
                        assert!(
                            (lo - a).abs() < 3e-3 && (hi - b).abs() < 3e-3,
                            "{p:?} ray {k}: {lo}..{hi} vs {a}..{b}"
                        );
                    }
                }
            }
        }
    }
}
