//! Carving rules (thesis §4.3): drilling at points, engraving on or along lines at a distance
//! m, pocketing planar parts with a stepover — each made into toolpath blocks with step-down
//! passes, plunges and retracts, ordered to keep the rapid moves short.

use glam::{DVec2, DVec3};

use super::paths::{self, Path};
use crate::toolpath::ir::{Block, Move};

/// Which side of a line the tool runs at a distance m.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    Both,
    Left,
    Right,
    /// Of a closed shape.
    Inside,
    Outside,
}

impl Side {
    pub fn parse(s: &str) -> Option<Side> {
        Some(match s {
            "both" => Side::Both,
            "left" => Side::Left,
            "right" => Side::Right,
            "inside" => Side::Inside,
            "outside" => Side::Outside,
            _ => return None,
        })
    }

    pub fn name(self) -> &'static str {
        match self {
            Side::Both => "both sides",
            Side::Left => "left",
            Side::Right => "right",
            Side::Inside => "inside",
            Side::Outside => "outside",
        }
    }
}

/// A planned cut: 2-D paths to follow at each depth of `depths` (negative z, shallow first).
#[derive(Debug, Clone)]
pub struct Cut {
    pub paths: Vec<Path>,
    /// Drilling points (no path to follow).
    pub points: Vec<DVec2>,
    pub depths: Vec<f64>,
    pub rule: String,
    /// Run every open path in its own direction (linear passes); otherwise a path may be run
    /// backwards when its far end is nearer (zigzag).
    pub one_way: bool,
    /// The lowest z of each path, when paths go to different depths (V-carving and surfacing
    /// by rings): a pass at z cuts a path at `max(z, floor)`. Empty: every path to each pass.
    pub floors: Vec<f64>,
    /// When set, depths are measured down from this surface (the stone as earlier phases left
    /// it) instead of from the top face: every cutting move follows it.
    pub surface: Option<std::sync::Arc<crate::stone::Surface>>,
    /// How the tool goes down into the material at the start of each path.
    pub entry: Entry,
}

/// How a tool goes down into the material where a path starts: straight down at the plunge
/// feed, or at the feed along the path, descending at most at an angle (radians) from the
/// level the pass above left.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Entry {
    Plunge,
    /// Forward and back along the path's first piece, as often as the angle needs (zigzag).
    Ramp(f64),
    /// Down along a closed path, a lap or more at the angle (round a circle: a helix). An open
    /// path ramps instead.
    Helix(f64),
}

/// What joins an entry's name and its angle in a block's rule (see [`Entry::in_rule`]).
pub const ENTRY_AT: &str = " entry at ";

impl Entry {
    pub fn name(self) -> &'static str {
        match self {
            Entry::Plunge => "plunge",
            Entry::Ramp(_) => "ramp",
            Entry::Helix(_) => "helix",
        }
    }

    /// The entry a block's rule names (", helix entry at 10°": the name, [`ENTRY_AT`], the
    /// angle in degrees, as `carve` writes it), else a plunge: a toolpath keeps its blocks'
    /// rules, not their entries.
    pub fn in_rule(rule: &str) -> Entry {
        let at = |name: &str| -> Option<f64> {
            let key = format!("{name}{ENTRY_AT}");
            let rest = &rule[rule.find(&key)? + key.len()..];
            let deg: String = rest
                .chars()
                .take_while(|c| c.is_ascii_digit() || *c == '.')
                .collect();
            deg.parse::<f64>()
                .ok()
                .filter(|d| *d > 0.0 && *d < 90.0)
                .map(f64::to_radians)
        };
        if let Some(a) = at("helix") {
            Entry::Helix(a)
        } else if let Some(a) = at("ramp") {
            Entry::Ramp(a)
        } else {
            Entry::Plunge
        }
    }
}

/// The most step-down passes one cut may take.
pub const MAX_PASSES: usize = 10_000;
/// The most rings (or parallel passes) one pocket, V-carving or surfacing may follow.
pub const MAX_RINGS: usize = 100_000;
/// The most moves one operation may make (its paths' pieces times its passes).
pub const MAX_MOVES: usize = 20_000_000;

/// A job that would make more of something than its limit allows, counted before making it.
#[derive(Debug, Clone, Copy)]
pub struct TooMany {
    pub what: &'static str,
    pub count: f64,
    pub limit: usize,
}

impl TooMany {
    pub fn message(&self) -> String {
        format!(
            "this would make {} {}, more than the {} allowed",
            count_text(self.count),
            self.what,
            self.limit
        )
    }
}

/// Whether a count passes its limit (a count that is not a number does).
fn over(count: f64, limit: usize) -> bool {
    count.is_nan() || count > limit as f64
}

fn count_text(n: f64) -> String {
    if n < 1e15 {
        format!("{}", n.ceil())
    } else {
        format!("{n:.1e}")
    }
}

/// Depths of the passes down to `depth` (positive, below the surface `top`) taking at most
/// `step` each: `[top − step, top − 2·step, ..., top − depth]`; refused (with the count)
/// beyond [`MAX_PASSES`].
pub fn passes(top: f64, depth: f64, step: Option<f64>) -> Result<Vec<f64>, TooMany> {
    match step {
        Some(s) if s > 0.0 && s < depth => {
            let count = (depth / s).ceil();
            if over(count, MAX_PASSES) {
                return Err(TooMany {
                    what: "step-down passes",
                    count,
                    limit: MAX_PASSES,
                });
            }
            let n = count as usize;
            Ok((1..=n)
                .map(|k| top - (depth * k as f64 / n as f64))
                .collect())
        }
        _ => Ok(vec![top - depth]),
    }
}

/// The bounding box of a path's vertices.
fn vertex_box(p: &Path) -> (DVec2, DVec2) {
    paths::steps(p).iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), (v, _)| (lo.min(*v), hi.max(*v)),
    )
}

/// Refuse rings inset from `boundary` every `step` from `first` that would number more than
/// [`MAX_RINGS`] (at most half the boundary's narrower side over the step), before any is made.
pub fn check_rings(boundary: &Path, first: f64, step: f64) -> Result<(), TooMany> {
    let (lo, hi) = vertex_box(boundary);
    let half = 0.5 * (hi - lo).min_element();
    let count = ((half - first).max(0.0) / step).floor() + 1.0;
    if over(count, MAX_RINGS) {
        return Err(TooMany {
            what: "rings",
            count,
            limit: MAX_RINGS,
        });
    }
    Ok(())
}

/// Refuse parallel passes `step` apart across `boundary` that would number more than
/// [`MAX_RINGS`].
pub fn check_lines(boundary: &Path, step: f64) -> Result<(), TooMany> {
    let (lo, hi) = vertex_box(boundary);
    let count = ((hi - lo).length() / step).floor() + 1.0;
    if over(count, MAX_RINGS) {
        return Err(TooMany {
            what: "parallel passes",
            count,
            limit: MAX_RINGS,
        });
    }
    Ok(())
}

/// Refuse an operation whose paths, times its passes, make more than [`MAX_MOVES`] moves.
pub fn check_moves(cut: &Cut) -> Result<(), TooMany> {
    use cavalier_contours::polyline::PlineSource;
    let pieces: usize =
        cut.paths.iter().map(|p| p.vertex_count()).sum::<usize>() + cut.points.len();
    let count = pieces as f64 * cut.depths.len().max(1) as f64;
    if over(count, MAX_MOVES) {
        return Err(TooMany {
            what: "moves",
            count,
            limit: MAX_MOVES,
        });
    }
    Ok(())
}

/// Say what a cap left out: `what` was stopped at `limit` pieces.
fn cut_short(notes: &mut Vec<String>, what: &str, limit: usize) {
    notes.push(format!(
        "the {what} stopped at {limit}: the middle of the region is left uncut"
    ));
}

/// Engraving on a line (m = 0) or along it at distance m.
pub fn engrave_paths(chains: &[Path], m: f64, side: Side) -> Vec<Path> {
    let mut out = Vec::new();
    for c in chains {
        if m == 0.0 {
            out.push(c.clone());
            continue;
        }
        let c = paths::counter_clockwise(c);
        // Loops run counter-clockwise, so their left is their inside.
        let sides: &[f64] = match side {
            Side::Both => &[1.0, -1.0],
            Side::Left | Side::Inside => &[1.0],
            Side::Right | Side::Outside => &[-1.0],
        };
        for s in sides {
            out.extend(paths::offset(&c, s * m));
        }
    }
    out
}

/// The rings of an offset pocket inside closed loops: the first at the tool's radius from the
/// boundary, then every `stepover`, until nothing is left. `None` when the tool does not fit.
pub fn pocket_paths(
    boundary: &Path,
    radius: f64,
    stepover: f64,
    notes: &mut Vec<String>,
) -> Option<Vec<Path>> {
    let b = paths::counter_clockwise(boundary);
    let mut rings: Vec<Path> = paths::offset(&b, radius);
    if rings.is_empty() {
        return None;
    }
    let mut out = Vec::new();
    let mut d = radius;
    while !rings.is_empty() {
        if out.len() >= MAX_RINGS {
            cut_short(notes, "pocket's rings", MAX_RINGS);
            break;
        }
        out.extend(rings.iter().cloned());
        d += stepover;
        rings = paths::offset(&b, d);
    }
    // Innermost rings first: cutting from the middle out leaves the boundary for last, as a
    // finishing pass.
    out.reverse();
    Some(out)
}

/// The offset rings of a pocket joined into one continuous path, from the middle outwards:
/// each ring is entered at its vertex nearest to where the last one ended, by a straight link
/// no longer than about the stepover, so the tool stays down in cleared stone. Where the rings
/// split into islands the path is broken into one spiral per nest (`None`: the tool does not
/// fit).
pub fn pocket_spiral(
    boundary: &Path,
    radius: f64,
    stepover: f64,
    notes: &mut Vec<String>,
) -> Option<Vec<Path>> {
    let rings = pocket_paths(boundary, radius, stepover, notes)?;
    Some(spiral_of(rings, stepover, &|_, _| true))
}

/// Rings (innermost first) joined into spirals as [`pocket_spiral`] joins them; a link is
/// made only where `clear` says the tool may run straight from one point to the other (round
/// a region's holes it may not), else the spiral is broken there.
pub fn spiral_of(
    rings: Vec<Path>,
    stepover: f64,
    clear: &dyn Fn(DVec2, DVec2) -> bool,
) -> Vec<Path> {
    use cavalier_contours::polyline::{PlineSource, PlineSourceMut, Polyline};
    let mut out: Vec<Path> = Vec::new();
    let mut current: Option<(Polyline<f64>, DVec2)> = None;
    for ring in rings {
        let st = paths::steps(&ring);
        if st.len() < 2 {
            continue;
        }
        // Vertices of the closed ring (the last step repeats the first).
        let verts = &st[..st.len() - 1];
        let link_ok = |at: DVec2| {
            verts
                .iter()
                .map(|(p, _)| (*p - at).length())
                .fold(f64::INFINITY, f64::min)
                <= 2.5 * stepover
        };
        let nearest = |at: DVec2| {
            (0..verts.len())
                .min_by(|&i, &j| {
                    (verts[i].0 - at)
                        .length()
                        .total_cmp(&(verts[j].0 - at).length())
                        .then(i.cmp(&j))
                })
                .unwrap_or(0)
        };
        match &mut current {
            Some((path, at)) if link_ok(*at) && clear(*at, verts[nearest(*at)].0) => {
                let k = nearest(*at);
                // The link from the last end is straight: its vertex has bulge 0.
                if let Some(mut last) = path.last() {
                    last.bulge = 0.0;
                    path.set_last(last);
                }
                for i in 0..=verts.len() {
                    let (p, b) = verts[(k + i) % verts.len()];
                    path.add(p.x, p.y, if i == verts.len() { 0.0 } else { b });
                }
                *at = verts[k].0;
            }
            _ => {
                if let Some((path, _)) = current.take() {
                    out.push(path);
                }
                let mut path: Polyline<f64> = Polyline::new();
                for (i, (p, b)) in st.iter().enumerate() {
                    path.add(p.x, p.y, if i + 1 == st.len() { 0.0 } else { *b });
                }
                current = Some((path, verts[0].0));
            }
        }
    }
    if let Some((path, _)) = current {
        out.push(path);
    }
    out
}

/// Rings inset from a closed boundary every `step`, with the inset of each, innermost first —
/// what V-carving and surfacing by depth profile follow.
pub fn inset_rings(
    boundary: &Path,
    first: f64,
    step: f64,
    notes: &mut Vec<String>,
) -> Vec<(Path, f64)> {
    let b = paths::counter_clockwise(boundary);
    let mut out = Vec::new();
    let mut d = first;
    loop {
        let rings = paths::offset(&b, d);
        if rings.is_empty() {
            break;
        }
        if out.len() > MAX_RINGS {
            cut_short(notes, "rings", MAX_RINGS);
            break;
        }
        out.extend(rings.into_iter().map(|r| (r, d)));
        d += step;
    }
    out.reverse();
    out
}

/// Pocket pattern of parallel passes at `angle`, `stepover` apart, clipped to the region the
/// tool's centre may reach (the boundary offset inward by its radius), then that inner
/// boundary once round as a finishing pass. `None` when the tool does not fit.
pub fn pocket_lines(
    boundary: &Path,
    radius: f64,
    stepover: f64,
    angle: f64,
    notes: &mut Vec<String>,
) -> Option<Vec<Path>> {
    let b = paths::counter_clockwise(boundary);
    lines_within(paths::offset(&b, radius), stepover, angle, notes)
}

/// Parallel passes clipped to the loops the tool's centre may reach (`rings`: an outer loop
/// and the loops round holes, even–odd, so the passes stop short of every hole), then those
/// loops once round. `None` when there are none.
pub fn lines_within(
    rings: Vec<Path>,
    stepover: f64,
    angle: f64,
    notes: &mut Vec<String>,
) -> Option<Vec<Path>> {
    use cavalier_contours::polyline::{PlineSourceMut, Polyline};
    if rings.is_empty() {
        return None;
    }
    let mut edges = Vec::new();
    let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
    for r in &rings {
        for e in paths::elements(r) {
            let (a, b) = e.bounds();
            lo = lo.min(a);
            hi = hi.max(b);
            edges.push(e);
        }
    }
    let d = DVec2::new(angle.cos(), angle.sin());
    let n = DVec2::new(-d.y, d.x);
    let corners = [lo, DVec2::new(hi.x, lo.y), hi, DVec2::new(lo.x, hi.y)];
    let (nmin, nmax) = corners
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), c| {
            (a.min(n.dot(*c)), b.max(n.dot(*c)))
        });
    let (dmin, dmax) = corners
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), c| {
            (a.min(d.dot(*c)), b.max(d.dot(*c)))
        });
    let count = ((nmax - nmin) / stepover).floor() as usize + 1;
    let offset0 = nmin + 0.5 * ((nmax - nmin) - stepover * (count - 1) as f64);
    let mut out = Vec::new();
    if count > MAX_RINGS {
        cut_short(notes, "parallel passes", MAX_RINGS);
    }
    for k in 0..count.min(MAX_RINGS) {
        let c = offset0 + stepover * k as f64;
        let line = crate::shape::Shape::from_elements([crate::shape::Element::segment(
            n * c + d * (dmin - 1.0),
            n * c + d * (dmax + 1.0),
        )]);
        let inside = crate::shape::clip::clip(&line, &edges, true);
        let mut pieces: Vec<(DVec2, DVec2)> = inside
            .elements()
            .into_iter()
            .filter_map(|e| match e.geometry {
                crate::shape::Geometry::Segment { a, b } => {
                    Some(if d.dot(b - a) >= 0.0 { (a, b) } else { (b, a) })
                }
                _ => None,
            })
            .collect();
        pieces.sort_by(|x, y| d.dot(x.0).total_cmp(&d.dot(y.0)));
        for (a, b) in pieces {
            let mut pl: Polyline<f64> = Polyline::new();
            pl.add(a.x, a.y, 0.0);
            pl.add(b.x, b.y, 0.0);
            out.push(pl);
        }
    }
    out.extend(rings);
    Some(out)
}

/// The moves of a cut: passes in depth order, paths in nearest-first order (open paths may be
/// run backwards when their end is nearer), rapids only at `safe_z`.
pub fn moves(cut: &Cut, safe_z: f64, from: DVec2) -> Vec<Move> {
    let mut out = Vec::new();
    let mut at = from;
    let mut above = 0.0f64;
    for &z in &cut.depths {
        // Drilling.
        let mut left: Vec<DVec2> = cut.points.clone();
        while !left.is_empty() {
            let i = nearest(&left, at);
            let p = left.swap_remove(i);
            let over = Move::Rapid(DVec3::new(p.x, p.y, safe_z));
            if out.last() != Some(&over) {
                out.push(over);
            }
            out.push(Move::Linear(DVec3::new(p.x, p.y, z)));
            out.push(Move::Rapid(DVec3::new(p.x, p.y, safe_z)));
            at = p;
        }
        // Paths still above their floor, nearest end first.
        let active: Vec<usize> = (0..cut.paths.len())
            .filter(|&i| cut.floors.get(i).is_none_or(|f| *f < above - 1e-9))
            .collect();
        let all: Vec<Vec<(DVec2, f64)>> = active
            .iter()
            .map(|&i| paths::steps(&cut.paths[i]))
            .collect();
        let mut index = EndIndex::new(&all);
        let pass_z = z;
        while let Some((i, reverse)) = index.take_nearest(at) {
            let z = cut.floors.get(active[i]).map_or(pass_z, |f| pass_z.max(*f));
            let mut steps = all[i].clone();
            if reverse && !cut.one_way {
                steps = reversed(&steps);
            }
            let Some(&(start, _)) = steps.first() else {
                continue;
            };
            // Straight up and over at the safe height: a rapid to where we already are is dropped.
            let over = Move::Rapid(DVec3::new(start.x, start.y, safe_z));
            if out.last() != Some(&over) {
                out.push(over);
            }
            enter(&mut out, &steps, above.max(z), z, cut.entry);
            for w in steps.windows(2) {
                let ((a, bulge), (b, _)) = (w[0], w[1]);
                let to = DVec3::new(b.x, b.y, z);
                if bulge == 0.0 || (b - a).length() < 1e-9 {
                    out.push(Move::Linear(to));
                } else {
                    out.push(Move::Arc {
                        to,
                        center: paths::arc_center(a, b, bulge),
                        ccw: bulge > 0.0,
                    });
                }
            }
            let end = steps.last().map_or(start, |s| s.0);
            out.push(Move::Rapid(DVec3::new(end.x, end.y, safe_z)));
            at = end;
        }
        above = pass_z;
    }
    out
}

/// The piece from `a` to `b` (a bulge's arc, or straight): its length, and the point and
/// the move at arc length `l` along it.
struct Along {
    a: DVec2,
    b: DVec2,
    bulge: f64,
}

impl Along {
    fn arc(&self) -> Option<(DVec2, f64, f64)> {
        if self.bulge == 0.0 || (self.b - self.a).length() < 1e-9 {
            return None;
        }
        let c = paths::arc_center(self.a, self.b, self.bulge);
        let sweep = 4.0 * self.bulge.abs().atan();
        Some((c, (self.a - c).length(), sweep))
    }

    fn length(&self) -> f64 {
        match self.arc() {
            Some((_, r, sweep)) => r * sweep,
            None => (self.b - self.a).length(),
        }
    }

    fn point_at(&self, l: f64) -> DVec2 {
        match self.arc() {
            Some((c, r, _)) => {
                let th = (self.a - c).to_angle() + self.bulge.signum() * l / r;
                c + r * DVec2::from_angle(th)
            }
            None => {
                let len = (self.b - self.a).length();
                self.a + (self.b - self.a) * (l / len)
            }
        }
    }

    /// The move from the point at `from` (arc length) to the point at `to`, ending at height z.
    fn step(&self, from: f64, to: f64, z: f64) -> Move {
        let p = self.point_at(to).extend(z);
        match self.arc() {
            Some((center, _, _)) => Move::Arc {
                to: p,
                center,
                ccw: (self.bulge > 0.0) == (to > from),
            },
            None => Move::Linear(p),
        }
    }
}

/// The tool goes down into the material at the start of `steps`, from the level `top` the
/// passes above left to `z`: straight down, or at the feed along the path (see [`Entry`]).
/// It ends at the path's start at `z`.
pub(crate) fn enter(out: &mut Vec<Move>, steps: &[(DVec2, f64)], top: f64, z: f64, entry: Entry) {
    let Some(&(start, bulge)) = steps.first() else {
        return;
    };
    let drop = top - z;
    let angle = match entry {
        Entry::Ramp(a) | Entry::Helix(a) if drop > 1e-9 && a > 0.0 && steps.len() > 1 => a,
        _ => {
            out.push(Move::Linear(start.extend(z)));
            return;
        }
    };
    let run = drop / angle.tan();
    let closed = steps.len() > 2 && steps.last().is_some_and(|l| (l.0 - start).length() < 1e-9);
    if matches!(entry, Entry::Helix(_)) && closed {
        let pieces: Vec<Along> = steps
            .windows(2)
            .map(|w| Along {
                a: w[0].0,
                b: w[1].0,
                bulge: w[0].1,
            })
            .collect();
        let lap: f64 = pieces.iter().map(Along::length).sum();
        if lap > 1e-9 {
            out.push(Move::Linear(start.extend(top)));
            let laps = (run / lap).ceil().max(1.0);
            let mut gone = 0.0;
            for _ in 0..laps as usize {
                for p in &pieces {
                    let l = p.length();
                    if l < 1e-12 {
                        continue;
                    }
                    gone += l;
                    let h = top - drop * (gone / (laps * lap)).min(1.0);
                    out.push(p.step(0.0, l, h));
                }
            }
            // The last lap ends at `z` exactly, whatever rounding the sum of lengths made.
            if let Some(m) = out.last_mut() {
                *m = match *m {
                    Move::Arc { center, ccw, .. } => Move::Arc {
                        to: start.extend(z),
                        center,
                        ccw,
                    },
                    _ => Move::Linear(start.extend(z)),
                };
            }
            return;
        }
    }
    let first = Along {
        a: start,
        b: steps[1].0,
        bulge,
    };
    let s = first.length();
    if s < 1e-9 {
        out.push(Move::Linear(start.extend(z)));
        return;
    }
    // Out and back in an even number of legs, each at most the first piece long.
    let legs = ((run / s).ceil().max(2.0) / 2.0).ceil() * 2.0;
    let leg = (run / legs).min(s);
    out.push(Move::Linear(start.extend(top)));
    for k in 0..legs as usize {
        let h = top - drop * (k + 1) as f64 / legs;
        let h = if k + 1 == legs as usize { z } else { h };
        out.push(if k % 2 == 0 {
            first.step(0.0, leg, h)
        } else {
            first.step(leg, 0.0, h)
        });
    }
}

/// A closed path opened where it starts, with a quarter circle of radius `r` into it and
/// another out of it, both on the side of its waste: outside the loop when `outside` (a part
/// cut free), inside otherwise (a hole). The path runs counter-clockwise or not as it did.
pub fn with_leads(p: &Path, r: f64, outside: bool) -> Path {
    use cavalier_contours::polyline::{PlineSource, PlineSourceMut, Polyline};
    let st = paths::steps(p);
    if !p.is_closed() || st.len() < 3 || r <= 0.0 {
        return p.clone();
    }
    // Counter-clockwise loops have their outside on the right of the way they run.
    let ccw = p.area() > 0.0;
    let waste = |t: DVec2| {
        let right = DVec2::new(t.y, -t.x);
        if ccw == outside {
            right
        } else {
            -right
        }
    };
    let tangent = |a: DVec2, b: DVec2, bulge: f64, at_end: bool| -> DVec2 {
        if bulge == 0.0 {
            return (b - a).normalize_or_zero();
        }
        let c = paths::arc_center(a, b, bulge);
        let radial = if at_end { b - c } else { a - c };
        let t = DVec2::new(-radial.y, radial.x).normalize_or_zero();
        if bulge > 0.0 {
            t
        } else {
            -t
        }
    };
    let n = st.len();
    let start = st[0].0;
    let t_in = tangent(st[0].0, st[1].0, st[0].1, false);
    let t_out = tangent(st[n - 2].0, st[n - 1].0, st[n - 2].1, true);
    let quarter = (std::f64::consts::FRAC_PI_8).tan();
    let (w_in, w_out) = (waste(t_in), waste(t_out));
    let from = start + w_in * r - t_in * r;
    let to = start + w_out * r + t_out * r;
    let sign = |t: DVec2, w: DVec2| if t.perp_dot(w) > 0.0 { 1.0 } else { -1.0 };
    let mut out: Polyline<f64> = Polyline::new();
    out.add(from.x, from.y, sign(t_in, w_in) * quarter);
    for &(v, b) in &st[..n - 1] {
        out.add(v.x, v.y, b);
    }
    out.add(start.x, start.y, sign(t_out, w_out) * quarter);
    out.add(to.x, to.y, 0.0);
    out
}

fn nearest(points: &[DVec2], at: DVec2) -> usize {
    (0..points.len())
        .min_by(|&i, &j| {
            (points[i] - at)
                .length_squared()
                .total_cmp(&(points[j] - at).length_squared())
                .then(i.cmp(&j))
        })
        .unwrap_or(0)
}

/// A chain of steps run the other way: each bulge belongs to the piece that now starts at the
/// other end, with its sign turned.
fn reversed(steps: &[(DVec2, f64)]) -> Vec<(DVec2, f64)> {
    let n = steps.len();
    (0..n)
        .map(|k| {
            let i = n - 1 - k;
            let bulge = if i > 0 { -steps[i - 1].1 } else { 0.0 };
            (steps[i].0, bulge)
        })
        .collect()
}

/// Moves made to follow a surface: every move below the top face is cut into pieces at most
/// `step` long whose ends sit as far below the surface as the move was below z = 0. Arcs become
/// straight pieces, since their z now varies.
fn follow_surface(moves: &[Move], surface: &crate::stone::Surface, step: f64) -> Vec<Move> {
    let mut out = Vec::with_capacity(moves.len() * 4);
    let mut at: Option<DVec3> = None;
    for &m in moves {
        let end = m.end();
        let from = at.unwrap_or(end);
        at = Some(end);
        let below = |p: DVec2, z: f64| DVec3::new(p.x, p.y, surface.z_at(p) + z);
        match m {
            Move::Rapid(_) => out.push(m),
            Move::Linear(to) if to.z >= 0.0 && from.z >= 0.0 => out.push(m),
            Move::Linear(to) => {
                let (a, b) = (from.truncate(), to.truncate());
                let n = ((b - a).length() / step).ceil().max(1.0) as usize;
                for k in 1..=n {
                    let t = k as f64 / n as f64;
                    let z = from.z + (to.z - from.z) * t;
                    let p = a.lerp(b, t);
                    out.push(Move::Linear(if z < 0.0 {
                        below(p, z)
                    } else {
                        DVec3::new(p.x, p.y, z)
                    }));
                }
            }
            Move::Arc { to, center, ccw } => {
                let r = (from.truncate() - center).length();
                let a0 = (from.truncate() - center).to_angle();
                let mut sweep = (to.truncate() - center).to_angle() - a0;
                if ccw && sweep <= 0.0 {
                    sweep += std::f64::consts::TAU;
                } else if !ccw && sweep >= 0.0 {
                    sweep -= std::f64::consts::TAU;
                }
                let n = ((sweep.abs() * r) / step).ceil().max(1.0) as usize;
                for k in 1..=n {
                    let t = k as f64 / n as f64;
                    let p = center + DVec2::from_angle(a0 + sweep * t) * r;
                    let z = from.z + (to.z - from.z) * t;
                    out.push(Move::Linear(below(p, z)));
                }
            }
        }
    }
    out
}

/// A block of moves for one cut.
pub fn block(
    cut: &Cut,
    tool: usize,
    phase: u32,
    phase_name: &str,
    safe_z: f64,
    from: DVec2,
) -> Block {
    Block {
        phase,
        phase_name: phase_name.to_string(),
        rule: cut.rule.clone(),
        tool,
        moves: match &cut.surface {
            Some(surface) => follow_surface(
                &moves(cut, safe_z, from),
                surface,
                surface.grid.res.max(0.25),
            ),
            None => moves(cut, safe_z, from),
        },
    }
}

/// The start and end points of paths in grid cells, for finding the nearest one quickly (the
/// greedy order of a million short engraving strokes would otherwise be quadratic).
struct EndIndex {
    cell: f64,
    cells: crate::rules::registration::CellMap<Vec<(usize, bool)>>,
    ends: Vec<(DVec2, DVec2, bool)>,
    done: Vec<bool>,
    left: usize,
    lo: DVec2,
    hi: DVec2,
}

impl EndIndex {
    fn new(all: &[Vec<(DVec2, f64)>]) -> EndIndex {
        let mut ends = Vec::with_capacity(all.len());
        let (mut lo, mut hi) = (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY));
        for s in all {
            let (a, b) = match (s.first(), s.last()) {
                (Some(a), Some(b)) => (a.0, b.0),
                _ => (DVec2::ZERO, DVec2::ZERO),
            };
            lo = lo.min(a).min(b);
            hi = hi.max(a).max(b);
            ends.push((a, b, a == b));
        }
        // About one end per cell, and never so small that the rings to search are many: a
        // drawing of one long line has no area but still a length.
        let extent = (hi - lo).max_element().max(1e-9);
        let cell = (extent / (all.len().max(1) as f64).sqrt()).max(extent * 1e-4);
        let mut cells: std::collections::HashMap<(i64, i64), Vec<(usize, bool)>, _> =
            Default::default();
        let key = |p: DVec2| ((p.x / cell).floor() as i64, (p.y / cell).floor() as i64);
        for (i, &(a, b, closed)) in ends.iter().enumerate() {
            cells
                .entry(key(a))
                .or_insert_with(Vec::new)
                .push((i, false));
            if !closed {
                cells.entry(key(b)).or_insert_with(Vec::new).push((i, true));
            }
        }
        EndIndex {
            cell,
            cells,
            done: vec![false; ends.len()],
            left: ends.len(),
            ends,
            lo,
            hi,
        }
    }

    /// The nearest path end not yet taken: the path and whether to run it backwards.
    fn take_nearest(&mut self, at: DVec2) -> Option<(usize, bool)> {
        if self.left == 0 {
            return None;
        }
        let (cx, cy) = (
            (at.x / self.cell).floor() as i64,
            (at.y / self.cell).floor() as i64,
        );
        // The farthest ring that can hold an end: the bounds' corners, in cells.
        let cell_of = |v: f64| (v / self.cell).floor() as i64;
        let span = [
            (cell_of(self.lo.x) - cx).abs(),
            (cell_of(self.hi.x) - cx).abs(),
            (cell_of(self.lo.y) - cy).abs(),
            (cell_of(self.hi.y) - cy).abs(),
        ]
        .into_iter()
        .max()
        .unwrap_or(0)
            + 1;
        let mut best: Option<(f64, usize, bool)> = None;
        let mut ring = 0i64;
        while ring <= span {
            if ring > 64 && best.is_none() {
                // Far from everything that is left: a plain scan is cheaper than more rings.
                best = (0..self.ends.len())
                    .filter(|&i| !self.done[i])
                    .flat_map(|i| {
                        let (a, b, closed) = self.ends[i];
                        let mut v = vec![((a - at).length_squared(), i, false)];
                        if !closed {
                            v.push(((b - at).length_squared(), i, true));
                        }
                        v
                    })
                    .min_by(|x, y| x.0.total_cmp(&y.0).then((x.1, x.2).cmp(&(y.1, y.2))));
                break;
            }
            // The cells on the border of the square ring `ring` around (cx, cy).
            let border: Vec<(i64, i64)> = if ring == 0 {
                vec![(0, 0)]
            } else {
                let mut v = Vec::with_capacity(8 * ring as usize);
                for d in -ring..=ring {
                    v.push((d, -ring));
                    v.push((d, ring));
                }
                for d in -ring + 1..ring {
                    v.push((-ring, d));
                    v.push((ring, d));
                }
                v
            };
            for (dx, dy) in border {
                if let Some(v) = self.cells.get(&(cx + dx, cy + dy)) {
                    for &(i, rev) in v {
                        if self.done[i] {
                            continue;
                        }
                        let p = if rev { self.ends[i].1 } else { self.ends[i].0 };
                        let d = (p - at).length_squared();
                        let better = match best {
                            None => true,
                            Some((bd, bi, br)) => d < bd || (d == bd && (i, rev) < (bi, br)),
                        };
                        if better {
                            best = Some((d, i, rev));
                        }
                    }
                }
            }
            // Anything in a further ring is at least `ring` cells away.
            if let Some((bd, _, _)) = best {
                let reach = ring as f64 * self.cell;
                if bd <= reach * reach {
                    break;
                }
            }
            ring += 1;
        }
        let (_, i, rev) = best?;
        self.done[i] = true;
        self.left -= 1;
        Some((i, rev))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(side: f64) -> Path {
        use cavalier_contours::polyline::{PlineSourceMut, Polyline};
        let mut p: Polyline<f64> = Polyline::new_closed();
        for (x, y) in [(0.0, 0.0), (side, 0.0), (side, side), (0.0, side)] {
            p.add(x, y, 0.0);
        }
        p
    }

    #[test]
    fn passes_are_counted_before_they_are_made() {
        assert_eq!(passes(0.0, 9.0, Some(3.0)).map(|p| p.len()).ok(), Some(3));
        let e = passes(0.0, 9.0, Some(1e-7)).unwrap_err();
        assert_eq!((e.count, e.limit), (9e7, MAX_PASSES));
        assert!(
            e.message().contains("90000000 step-down passes"),
            "{}",
            e.message()
        );
        // At the limit exactly, the passes are made.
        assert_eq!(
            passes(0.0, 10.0, Some(10.0 / MAX_PASSES as f64))
                .map(|p| p.len())
                .ok(),
            Some(MAX_PASSES)
        );
    }

    #[test]
    fn rings_and_parallel_passes_are_counted_from_the_boundary() {
        // Half of 50 mm, less the tool's radius of 1 mm, every 1e-6 mm: 24 million rings.
        let e = check_rings(&square(50.0), 1.0, 1e-6).unwrap_err();
        assert_eq!(e.count, 24_000_001.0);
        assert!(check_rings(&square(50.0), 1.0, 0.5).is_ok());
        let e = check_lines(&square(50.0), 1e-6).unwrap_err();
        assert!(e.count > 7e7 && e.what == "parallel passes", "{e:?}");
        assert!(check_lines(&square(50.0), 0.5).is_ok());
    }

    #[test]
    fn a_pocket_at_its_ring_cap_says_what_was_cut() {
        let mut notes = Vec::new();
        let rings = pocket_paths(&square(20.0), 1.0, 4.0, &mut notes).unwrap_or_default();
        assert!(!rings.is_empty() && notes.is_empty(), "{notes:?}");
        cut_short(&mut notes, "pocket's rings", MAX_RINGS);
        assert!(notes[0].contains("stopped at 100000"), "{notes:?}");
    }
}
