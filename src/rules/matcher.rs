//! Emergent subshape matching: every transformation `t` of a group with `t(A) ≤ C`.
//!
//! A *frame* of `A` — two registration points, or one and a direction — fixes a transformation.
//! Candidates map the frame onto registration points of `C` of the same kind; each is verified
//! by interval containment of every element of `t(A)` in `C`. When the frame's two points lie
//! on one carrier line of `A`, their images lie on one carrier of `C`, so candidates are pairs
//! of points along each carrier of `C` rather than all pairs of points.

use std::f64::consts::{PI, TAU};

use std::collections::HashSet;
use std::hash::BuildHasherDefault;

use glam::DVec2;

use super::index::DesignIndex;
use super::registration::{registration, CellHasher, PointLookup, RegPoint, Registration};
use crate::geom::tol::REL;
use crate::geom::{Similarity, Tol};
use crate::shape::{Geometry, Label, Shape};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GroupKind {
    /// Rotations, translations (and reflections): sizes are kept.
    Isometry,
    /// Isometries and uniform scalings.
    Similarity,
}

/// The transformations a rule may apply its left side under.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Group {
    pub kind: GroupKind,
    pub reflections: bool,
    /// Allowed scale factors, inclusive (similarity only).
    pub scale: Option<(f64, f64)>,
}

impl Default for Group {
    /// Similarity with reflections: the thesis's default for shape rules.
    fn default() -> Self {
        Group {
            kind: GroupKind::Similarity,
            reflections: true,
            scale: None,
        }
    }
}

impl Group {
    pub fn describe(&self) -> String {
        let base = match self.kind {
            GroupKind::Isometry => "isometry",
            GroupKind::Similarity => "similarity",
        };
        let refl = if self.reflections {
            "with reflections"
        } else {
            "without reflections"
        };
        match self.scale {
            Some((lo, hi)) => format!("{base} {refl}, scale {lo}..{hi}"),
            None => format!("{base} {refl}"),
        }
    }

    fn allows_scale(&self, k: f64, rel: f64) -> bool {
        match self.kind {
            GroupKind::Isometry => (k - 1.0).abs() <= rel,
            GroupKind::Similarity => self
                .scale
                .is_none_or(|(lo, hi)| k >= lo * (1.0 - rel) && k <= hi * (1.0 + rel)),
        }
    }
}

/// Why a left side has infinitely many matches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Indeterminate {
    Empty,
    OneLine,
    ParallelLines,
    ThroughOnePoint,
    LoneCircle,
    OnePoint,
}

impl Indeterminate {
    pub fn message(self) -> &'static str {
        match self {
            Indeterminate::Empty => "the left side is empty: it is part of every shape",
            Indeterminate::OneLine => {
                "the left side is one line: it can slide along any line it fits, so it matches in infinitely many ways"
            }
            Indeterminate::ParallelLines => {
                "the left side has only parallel lines: they can slide along their direction, so they match in infinitely many ways"
            }
            Indeterminate::ThroughOnePoint => {
                "the left side's lines all pass through one point: under similarity it can be scaled about that point, so it matches in infinitely many ways"
            }
            Indeterminate::LoneCircle => {
                "the left side is a lone circle (or circles about one centre): it can turn about its centre, so it matches in infinitely many ways"
            }
            Indeterminate::OnePoint => {
                "the left side is a single point: it can turn and scale about it, so it matches in infinitely many ways"
            }
        }
    }

    pub fn help(self) -> &'static str {
        match self {
            Indeterminate::Empty => "give the rule a left side with lines, arcs or labelled points",
            Indeterminate::OneLine | Indeterminate::ParallelLines => {
                "add a labelled point to fix where it is, or a second line that crosses it"
            }
            Indeterminate::ThroughOnePoint => {
                "use `group: \"isometry\"`, or add a labelled point or a line that misses that point"
            }
            Indeterminate::LoneCircle => "add a labelled point on the circle, or a line",
            Indeterminate::OnePoint => "add a line through it, or a second labelled point",
        }
    }
}

/// The matches of a left side in a design, in canonical order.
#[derive(Debug, Clone)]
pub struct Matches {
    pub transforms: Vec<Similarity>,
    /// For each transformation, the index of the distinct subshape (image) it gives.
    pub subshape_of: Vec<usize>,
    pub subshapes: usize,
}

enum Frame {
    /// Two registration points on one line carrier of `A`.
    OnLine { line: usize, a1: usize, a2: usize },
    /// Two registration points anywhere.
    Pair { a1: usize, a2: usize },
    /// One registration point and the direction of a line through or beside it; the scale, if
    /// the group lets it vary, from a circle about the point.
    PointDir {
        a1: usize,
        line: usize,
        circle: Option<usize>,
    },
}

/// What one element of `A` must find in `C`.
enum Need {
    /// Ends, label, weight, and the direction angle of `b − a`.
    Segment(DVec2, DVec2, Option<Label>, f64, f64),
    Arc(DVec2, f64, f64, f64, Option<Label>, f64),
    Point(DVec2, Option<Label>, f64),
}

fn needs(a: &Shape) -> Vec<Need> {
    let mut out = Vec::new();
    for e in a.elements() {
        out.push(match e.geometry {
            Geometry::Segment { a, b } => {
                let d = b - a;
                Need::Segment(a, b, e.label, e.weight, d.y.atan2(d.x))
            }
            Geometry::Circle { center, radius } => {
                Need::Arc(center, radius, 0.0, TAU, e.label, e.weight)
            }
            Geometry::Arc {
                center,
                radius,
                start,
                end,
            } => Need::Arc(center, radius, start, end - start, e.label, e.weight),
            Geometry::Point(p) => Need::Point(p, e.label, e.weight),
        });
    }
    // Segments first: they are the most selective and cheapest to check.
    out.sort_by_key(|n| match n {
        Need::Segment(..) => 0,
        Need::Arc(..) => 1,
        Need::Point(..) => 2,
    });
    out
}

fn verify(t: &Similarity, needs: &[Need], idx: &DesignIndex) -> bool {
    let k = t.scale_factor();
    // Image directions follow from the transformation's angle: no arctangent per segment.
    let phi = t.rotation_angle();
    let refl = t.is_reflection();
    needs.iter().all(|n| match n {
        Need::Segment(p, q, l, w, theta) => {
            let image = if refl { phi - theta } else { phi + theta };
            idx.has_segment_at(t.apply(*p), t.apply(*q), fold_angle(image), l, *w)
        }
        Need::Arc(c, r, s, sweep, l, w) => {
            let center = t.apply(*c);
            let (start, sweep) = if *sweep >= TAU {
                (0.0, TAU)
            } else {
                // The image of the arc's start (or, under a reflection, of its end).
                let from = if t.is_reflection() { *s + *sweep } else { *s };
                let p = t.apply(*c + *r * DVec2::new(from.cos(), from.sin())) - center;
                (p.y.atan2(p.x), *sweep)
            };
            idx.has_arc(center, r * k, start, sweep, l, *w)
        }
        Need::Point(p, l, w) => idx.has_point(t.apply(*p), l, *w),
    })
}

/// A direction angle folded into [−REL, π − REL), as the design's bundles are.
fn fold_angle(theta: f64) -> f64 {
    let t = theta.rem_euclid(PI);
    if t >= PI - REL {
        t - PI
    } else {
        t
    }
}

/// Choose a frame, or say why the left side is indeterminate for the group.
fn frame(a: &Shape, reg: &Registration, group: &Group) -> Result<Frame, Indeterminate> {
    if a.is_empty() {
        return Err(Indeterminate::Empty);
    }
    let pts = &reg.points;
    if pts.len() >= 2 {
        // The carrier with the most registration points; its two extreme points.
        let best = (0..reg.on_line.len())
            .filter(|&i| reg.on_line[i].len() >= 2)
            .max_by(|&i, &j| {
                reg.on_line[i]
                    .len()
                    .cmp(&reg.on_line[j].len())
                    .then(j.cmp(&i))
            });
        if let Some(line) = best {
            let on = &reg.on_line[line];
            return Ok(Frame::OnLine {
                line,
                a1: on[0],
                a2: on[on.len() - 1],
            });
        }
        let a1 = 0;
        let a2 = (1..pts.len())
            .max_by(|&i, &j| {
                (pts[i].pos - pts[0].pos)
                    .length()
                    .total_cmp(&(pts[j].pos - pts[0].pos).length())
                    .then(j.cmp(&i))
            })
            .unwrap_or(1);
        return Ok(Frame::Pair { a1, a2 });
    }
    let has_lines = !a.lines().is_empty();
    if pts.len() == 1 {
        let p = pts[0].pos;
        let circle = a
            .circles()
            .iter()
            .position(|c| (c.center - p).length() <= a.tol().eps);
        if has_lines && (group.kind == GroupKind::Isometry || circle.is_some()) {
            return Ok(Frame::PointDir {
                a1: 0,
                line: 0,
                circle,
            });
        }
        return Err(if has_lines {
            Indeterminate::ThroughOnePoint
        } else if !a.circles().is_empty() {
            Indeterminate::LoneCircle
        } else {
            Indeterminate::OnePoint
        });
    }
    if has_lines {
        return Err(if a.lines().len() == 1 {
            Indeterminate::OneLine
        } else {
            Indeterminate::ParallelLines
        });
    }
    Err(Indeterminate::Empty)
}

/// Check that a left side has finitely many matches under a group.
pub fn check_determinate(a: &Shape, group: &Group) -> Result<(), Indeterminate> {
    let reg = registration(a, &a.tol());
    frame(a, &reg, group).map(|_| ())
}

/// Every transformation in `group` that embeds `a` in `c`.
pub fn find_matches(a: &Shape, c: &Shape, group: &Group) -> Result<Matches, Indeterminate> {
    find_matches_in(a, c, group, false)
}

/// `self_search` is set when looking for the symmetries of `a` (in `a` itself).
fn find_matches_in(
    a: &Shape,
    c: &Shape,
    group: &Group,
    self_search: bool,
) -> Result<Matches, Indeterminate> {
    let ta = a.tol();
    let reg_a = registration(a, &ta);
    let fr = frame(a, &reg_a, group)?;
    let tc: Tol = c.bounds().union(a.bounds()).tol();
    let tc = Tol {
        eps: tc.eps.max(c.tol().eps),
    };
    let reg_c = registration(c, &tc);
    let idx = DesignIndex::new(c, tc);
    let all_needs = needs(a);
    // With a frame on a line of `A`, the segments on that line land on the candidate's carrier
    // by construction: check them against its runs directly, and the rest through the index.
    let (on_frame, needs): (Vec<Need>, Vec<Need>) = match fr {
        Frame::OnLine { line, .. } => {
            let l = &a.lines()[line];
            let n = DVec2::new(-l.dir.y, l.dir.x);
            all_needs.into_iter().partition(|need| match need {
                Need::Segment(p, q, label, ..) => {
                    label == &l.label
                        && n.dot(*p - l.base).abs() <= ta.eps
                        && n.dot(*q - l.base).abs() <= ta.eps
                }
                _ => false,
            })
        }
        _ => (Vec::new(), all_needs),
    };
    let reflections: &[bool] = if group.reflections {
        &[false, true]
    } else {
        &[false]
    };
    let rel = 1e-6;
    let lookup = PointLookup::new(&reg_c, &tc);
    let slack = 4.0 * tc.eps;
    let frame_ok = |t: &Similarity, m: Option<usize>| {
        let Some(m) = m else { return true };
        let carrier = &c.lines()[m];
        on_frame.iter().all(|need| match need {
            Need::Segment(p, q, _, w, _) => {
                let (t0, t1) = (carrier.dir.dot(t.apply(*p)), carrier.dir.dot(t.apply(*q)));
                super::index::covers(&carrier.runs, t0.min(t1), t0.max(t1), *w, slack)
            }
            _ => true,
        })
    };
    // Symmetries of the left side: once one transformation of a subshape is verified, the
    // others follow as t∘s without verifying them again.
    let syms = match fr {
        Frame::OnLine { .. } | Frame::Pair { .. } if !self_search => {
            symmetries(a, &reg_a, &ta, group)
        }
        _ => Vec::new(),
    };
    let (fa1, fa2) = match fr {
        Frame::OnLine { a1, a2, .. } | Frame::Pair { a1, a2 } => (a1, a2),
        Frame::PointDir { a1, .. } => (a1, usize::MAX),
    };
    let k_reg = reg_a.points.len();
    let mut found = Found {
        items: Vec::new(),
        ids: Vec::new(),
        done: Done::new(reg_c.points.len()),
    };
    let try_pair = |c1: usize,
                    c2: usize,
                    a1: &RegPoint,
                    a2: &RegPoint,
                    m: Option<usize>,
                    found: &mut Found| {
        let (p1, p2) = (reg_c.points[c1].pos, reg_c.points[c2].pos);
        let k = (p2 - p1).length() / (a2.pos - a1.pos).length();
        if !group.allows_scale(k, rel) {
            return;
        }
        for &refl in reflections {
            if found.done.contains(c1 as u32, c2 as u32, refl) {
                continue;
            }
            let Some(t) = Similarity::from_pairs(a1.pos, a2.pos, p1, p2, refl) else {
                continue;
            };
            if !(frame_ok(&t, m) && verify(&t, &needs, &idx)) {
                continue;
            }
            let start = found.ids.len();
            for j in 0..k_reg {
                let id = if j == fa1 {
                    c1 as u32
                } else if j == fa2 {
                    c2 as u32
                } else {
                    lookup
                        .find(t.apply(reg_a.points[j].pos))
                        .unwrap_or(u32::MAX)
                };
                found.ids.push(id);
            }
            found.items.push((t, c1 as u32, c2 as u32, refl));
            if found.ids[start..].contains(&u32::MAX) {
                continue;
            }
            for (sym, perm) in &syms {
                let u = t.then_after(sym);
                let (d1, d2) = (found.ids[start + perm[fa1]], found.ids[start + perm[fa2]]);
                if found.done.insert(d1, d2, u.is_reflection()) {
                    for &j in perm {
                        let id = found.ids[start + j];
                        found.ids.push(id);
                    }
                    found.items.push((u, d1, d2, u.is_reflection()));
                }
            }
        }
    };
    match fr {
        Frame::OnLine { line, a1, a2 } => {
            let (ra1, ra2) = (&reg_a.points[a1], &reg_a.points[a2]);
            let label = &a.lines()[line].label;
            let da = (ra2.pos - ra1.pos).length();
            for (m, on) in reg_c.on_line.iter().enumerate() {
                if &c.lines()[m].label != label {
                    continue;
                }
                let dir = c.lines()[m].dir;
                let ts: Vec<f64> = on.iter().map(|&k| reg_c.points[k].pos.dot(dir)).collect();
                for (i, &c1) in on.iter().enumerate() {
                    if !ra1.fits_into(&reg_c.points[c1]) {
                        continue;
                    }
                    if group.kind == GroupKind::Isometry {
                        // Only the points at the frame's length along the carrier.
                        for target in [ts[i] - da, ts[i] + da] {
                            let lo = ts.partition_point(|&t| t < target - 4.0 * tc.eps);
                            for j in lo..ts.len() {
                                if ts[j] > target + 4.0 * tc.eps {
                                    break;
                                }
                                if j != i && ra2.fits_into(&reg_c.points[on[j]]) {
                                    try_pair(c1, on[j], ra1, ra2, Some(m), &mut found);
                                }
                            }
                        }
                    } else {
                        for (j, &c2) in on.iter().enumerate() {
                            if j != i && ra2.fits_into(&reg_c.points[c2]) {
                                try_pair(c1, c2, ra1, ra2, Some(m), &mut found);
                            }
                        }
                    }
                }
            }
        }
        Frame::Pair { a1, a2 } => {
            let (ra1, ra2) = (&reg_a.points[a1], &reg_a.points[a2]);
            for c1 in 0..reg_c.points.len() {
                if !ra1.fits_into(&reg_c.points[c1]) {
                    continue;
                }
                for c2 in 0..reg_c.points.len() {
                    if c2 != c1 && ra2.fits_into(&reg_c.points[c2]) {
                        try_pair(c1, c2, ra1, ra2, None, &mut found);
                    }
                }
            }
        }
        Frame::PointDir { a1, line, circle } => {
            let ra1 = &reg_a.points[a1];
            let l = &a.lines()[line];
            // The image of the line is a carrier of the design: through c1 when the line passes
            // through the frame point, otherwise any carrier.
            let through = (DVec2::new(-l.dir.y, l.dir.x).dot(ra1.pos - l.base)).abs() <= ta.eps;
            let all: Vec<usize> = (0..c.lines().len()).collect();
            for (c1, rp) in reg_c.points.iter().enumerate() {
                if !ra1.fits_into(rp) {
                    continue;
                }
                let scales: Vec<f64> = match (group.kind, circle) {
                    (GroupKind::Isometry, _) => vec![1.0],
                    (GroupKind::Similarity, Some(ci)) => idx
                        .circles_at(rp.pos)
                        .into_iter()
                        .map(|k| c.circles()[k].radius / a.circles()[ci].radius)
                        .filter(|&k| group.allows_scale(k, rel))
                        .collect(),
                    (GroupKind::Similarity, None) => Vec::new(),
                };
                let candidates = if through { &rp.lines } else { &all };
                for &m in candidates {
                    let d = c.lines()[m].dir;
                    for sign in [1.0, -1.0] {
                        for &k in &scales {
                            for &refl in reflections {
                                let a2 = ra1.pos + l.dir;
                                let c2 = rp.pos + sign * k * d;
                                if let Some(t) =
                                    Similarity::from_pairs(ra1.pos, a2, rp.pos, c2, refl)
                                {
                                    if verify(&t, &needs, &idx) {
                                        let ids: Vec<u32> = reg_a
                                            .points
                                            .iter()
                                            .map(|p| {
                                                lookup.find(t.apply(p.pos)).unwrap_or(u32::MAX)
                                            })
                                            .collect();
                                        found.push(t, c1 as u32, m as u32, refl, &ids);
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    Ok(order(found, k_reg, tc.eps))
}

fn same_key(a: &[u32], b: &[u32]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x == y)
}

/// Whether two transformations are the same within the tolerance (`eps` at the design's size).
fn same_transform(s: &Similarity, t: &Similarity, eps: f64) -> bool {
    let k = s.scale_factor().max(t.scale_factor());
    (s.m - t.m)
        .abs()
        .to_cols_array()
        .iter()
        .all(|&x| x <= 1e-9 * k)
        && (s.t - t.t).length() <= eps
}

/// Transformations found so far, with the design's registration point that each of `A`'s
/// registration points lands on.
struct Found {
    items: Vec<(Similarity, u32, u32, bool)>,
    ids: Vec<u32>,
    done: Done,
}

/// The frames `(c1, c2, reflection)` already accounted for: a bitmap when the design has few
/// enough registration points (its zeroed pages cost nothing until touched), else a hash set.
enum Done {
    Bits { bits: Vec<u64>, n: usize },
    Set(HashSet<u64, BuildHasherDefault<CellHasher>>),
}

impl Done {
    fn new(points: usize) -> Done {
        let slots = points.saturating_mul(points).saturating_mul(2);
        if slots <= 1 << 31 {
            Done::Bits {
                bits: vec![0; slots.div_ceil(64)],
                n: points,
            }
        } else {
            Done::Set(HashSet::default())
        }
    }

    fn slot(n: usize, c1: u32, c2: u32, refl: bool) -> usize {
        (c1 as usize * n + c2 as usize) * 2 + refl as usize
    }

    fn contains(&self, c1: u32, c2: u32, refl: bool) -> bool {
        match self {
            Done::Bits { bits, n } => {
                let i = Self::slot(*n, c1, c2, refl);
                bits[i / 64] >> (i % 64) & 1 == 1
            }
            Done::Set(set) => set.contains(&tie_key(c1, c2, refl)),
        }
    }

    /// Mark; `false` when it was marked already.
    fn insert(&mut self, c1: u32, c2: u32, refl: bool) -> bool {
        match self {
            Done::Bits { bits, n } => {
                let i = Self::slot(*n, c1, c2, refl);
                let fresh = bits[i / 64] >> (i % 64) & 1 == 0;
                bits[i / 64] |= 1 << (i % 64);
                fresh
            }
            Done::Set(set) => set.insert(tie_key(c1, c2, refl)),
        }
    }
}

impl Found {
    fn push(&mut self, t: Similarity, c1: u32, c2: u32, refl: bool, ids: &[u32]) {
        self.items.push((t, c1, c2, refl));
        self.ids.extend_from_slice(ids);
    }
}

fn tie_key(c1: u32, c2: u32, refl: bool) -> u64 {
    ((c1 as u64) << 33) | ((c2 as u64) << 1) | refl as u64
}

/// The symmetries of `a` within the group (other than the identity), each with the permutation
/// it makes of `a`'s registration points.
fn symmetries(
    a: &Shape,
    reg_a: &Registration,
    ta: &Tol,
    group: &Group,
) -> Vec<(Similarity, Vec<usize>)> {
    let Ok(m) = find_matches_in(a, a, group, true) else {
        return Vec::new();
    };
    let lookup = PointLookup::new(reg_a, ta);
    let mut out = Vec::new();
    for s in m.transforms {
        if (s.scale_factor() - 1.0).abs() > 1e-6 {
            continue;
        }
        let perm: Option<Vec<usize>> = reg_a
            .points
            .iter()
            .map(|p| lookup.find(s.apply(p.pos)).map(|i| i as usize))
            .collect();
        let Some(perm) = perm else {
            // A symmetry that does not permute the registration points: do without them all.
            return Vec::new();
        };
        if perm.iter().enumerate().all(|(i, &j)| i == j) {
            continue;
        }
        out.push((s, perm));
    }
    out
}

/// Canonical order and subshape classes. Two transformations give the same subshape when they
/// map `A`'s registration points onto the same set of the design's registration points; the
/// design's points are numbered, so classes are found by exact integer keys, not float hashing.
fn order(found: Found, k: usize, eps: f64) -> Matches {
    let Found {
        items: found, ids, ..
    } = found;
    let mut keys = ids;
    for chunk in keys.chunks_mut(k.max(1)) {
        chunk.sort_unstable();
    }
    let key = |i: usize| &keys[i * k..(i + 1) * k];
    let tie =
        |i: usize| ((found[i].1 as u64) << 33) | ((found[i].2 as u64) << 1) | found[i].3 as u64;
    let ids: Vec<usize> = if k <= 4 {
        // Pack the key into one integer: one comparison per step of the sort.
        let mut packed: Vec<(u128, u64, usize)> = (0..found.len())
            .map(|i| {
                let mut p = 0u128;
                for j in 0..4 {
                    p = (p << 32) | key(i).get(j).copied().unwrap_or(0) as u128;
                }
                (p, tie(i), i)
            })
            .collect();
        packed.sort_unstable();
        packed.into_iter().map(|(_, _, i)| i).collect()
    } else {
        let mut ids: Vec<usize> = (0..found.len()).collect();
        ids.sort_unstable_by(|&i, &j| key(i).cmp(key(j)).then(tie(i).cmp(&tie(j))));
        ids
    };
    let mut transforms = Vec::with_capacity(found.len());
    let mut subshape_of = Vec::with_capacity(found.len());
    let mut subshapes = 0usize;
    let mut class_start = 0usize;
    for (n, &i) in ids.iter().enumerate() {
        if n == 0 || !same_key(key(i), key(ids[n - 1])) {
            subshapes += 1;
            class_start = transforms.len();
        }
        // Identical transformations found through different frames are one match.
        let t = found[i].0;
        if transforms[class_start..]
            .iter()
            .any(|s| same_transform(s, &t, eps))
        {
            continue;
        }
        transforms.push(t);
        subshape_of.push(subshapes - 1);
    }
    Matches {
        transforms,
        subshape_of,
        subshapes,
    }
}
