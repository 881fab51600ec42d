//! Emergent subshape matching: every transformation `t` of a group with `t(A) ≤ C`.
//!
//! A *frame* of `A` (see [`super::frame`]) fixes a transformation. Candidates map the frame
//! onto registration points of `C` of the same kind — one generator per kind of frame — and
//! each is verified by interval containment of every element of `t(A)` in `C`. When the
//! frame's two points lie on one carrier line of `A`, their images lie on one carrier of `C`,
//! so candidates are pairs of points along each carrier of `C` rather than all pairs of points.
//! Which transformations give the same subshape is decided in [`super::classes`].

use std::collections::HashSet;
use std::f64::consts::{PI, TAU};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

use glam::DVec2;
use rayon::prelude::*;

pub use super::classes::Matches;
use super::classes::Symmetry;
use super::classes::{ClassRule, Found, Item, MIN_IMAGE};
use super::frame::{frame, Frame};
use super::group::{Group, GroupKind, Indeterminate};
use super::index::{canonical_angle, covers, DesignIndex};
use super::registration::{registration, PointLookup, RegPoint, Registration};
use crate::geom::tol::REL;
use crate::geom::{affine, Similarity, Tol};
use crate::shape::{Geometry, Label, Shape};

/// What one element of `A` must find in `C`.
pub(super) enum Need {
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

/// Whether `t(A) ≤ C` for the needs of `A`. `similar` says `t` is a similarity, so image
/// directions follow from its angle (no arctangent per segment).
fn verify(t: &Similarity, needs: &[Need], idx: &DesignIndex, similar: bool) -> bool {
    let k = t.scale_factor();
    let phi = t.rotation_angle();
    let refl = t.is_reflection();
    needs.iter().all(|n| match n {
        Need::Segment(p, q, l, w, theta) => {
            let (p, q) = (t.apply(*p), t.apply(*q));
            let dir = if similar {
                fold_angle(if refl { phi - theta } else { phi + theta })
            } else {
                canonical_angle(q - p)
            };
            idx.has_segment_at(p, q, dir, l, *w)
        }
        Need::Arc(c, r, s, sweep, l, w) => {
            let center = t.apply(*c);
            let (start, sweep) = if *sweep >= TAU {
                (0.0, TAU)
            } else {
                // The image of the arc's start (or, under a reflection, of its end).
                let from = if refl { *s + *sweep } else { *s };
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

/// Check that a left side has finitely many matches under a group.
pub fn check_determinate(a: &Shape, group: &Group) -> Result<(), Indeterminate> {
    let reg = registration(a, &a.tol());
    frame(a, &reg, group).map(|_| ())
}

/// Every transformation in `group` that embeds `a` in `c`, unordered and without the help
/// of `a`'s symmetries: what the symmetries themselves are found with.
pub(super) fn embeddings(
    a: &Shape,
    c: &Shape,
    group: &Group,
) -> Result<Vec<Similarity>, Indeterminate> {
    let search = Search::new(a, c, group, &[])?;
    let found = search.run();
    Ok(found
        .items
        .iter()
        .map(|it| search.transform(it, std::slice::from_ref(found.root(it.root))))
        .collect())
}

/// One search of `A` in `C`: everything the candidate generators share.
pub(super) struct Search<'a> {
    a: &'a Shape,
    c: &'a Shape,
    group: &'a Group,
    reg_a: Registration,
    reg_c: Registration,
    ta: Tol,
    tc: Tol,
    idx: DesignIndex<'a>,
    lookup: PointLookup,
    fr: Frame,
    /// The segments of `A` on the frame's carrier, checked against the candidate carrier.
    on_frame: Vec<Need>,
    needs: Vec<Need>,
    reflections: &'static [bool],
    syms: &'a [Symmetry],
    /// The symmetries expand each verified transformation (they permute the registration
    /// points and the frame is a pair of points).
    expand: bool,
    /// The smallest distance between two registration points of `A`.
    feature: f64,
    done: Done,
}

impl<'a> Search<'a> {
    pub(super) fn new(
        a: &'a Shape,
        c: &'a Shape,
        group: &'a Group,
        syms: &'a [Symmetry],
    ) -> Result<Search<'a>, Indeterminate> {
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
        // With a frame on a line of `A`, the segments on that line land on the candidate's
        // carrier by construction: check them against its runs directly, the rest through
        // the index.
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
        let lookup = PointLookup::new(&reg_c, &tc);
        let expand =
            fr.pair().is_some() && !syms.is_empty() && syms.iter().all(|s| s.perm.is_some());
        let mut feature = f64::INFINITY;
        for (i, p) in reg_a.points.iter().enumerate() {
            for q in &reg_a.points[i + 1..] {
                feature = feature.min((p.pos - q.pos).length());
            }
        }
        for circle in a.circles() {
            feature = feature.min(circle.radius);
        }
        if !feature.is_finite() {
            feature = (a.bounds().hi - a.bounds().lo).length();
        }
        let done = Done::new(reg_c.points.len());
        Ok(Search {
            a,
            c,
            group,
            reg_a,
            reg_c,
            ta,
            tc,
            idx,
            lookup,
            fr,
            on_frame,
            needs,
            reflections: if group.reflections {
                &[false, true]
            } else {
                &[false]
            },
            syms,
            expand,
            feature,
            done,
        })
    }

    pub(super) fn classes(&self) -> ClassRule<'a> {
        let pts = &self.reg_a.points;
        let mut probes: Vec<DVec2> = pts.iter().map(|p| p.pos).collect();
        if let Frame::PointDir { a1, line, .. } = self.fr {
            // One registration point: a second probe along the frame's line fixes the map.
            let size = (self.a.bounds().hi - self.a.bounds().lo)
                .length()
                .max(self.feature);
            probes.push(pts[a1].pos + self.a.lines()[line].dir * size);
        }
        ClassRule {
            syms: self.syms,
            probes,
            eps: self.tc.eps,
            full: self.expand.then_some(self.syms.len() + 1),
            k: pts.len(),
        }
    }

    /// Every candidate of the frame, verified; in parallel over the design where it pays.
    pub(super) fn run(&self) -> Found {
        let parts: Vec<Found> = match self.fr {
            Frame::OnLine { line, a1, a2 } => self.each(self.reg_c.on_line.len(), |m, out| {
                self.on_line_candidates(m, line, a1, a2, out)
            }),
            Frame::Pair { a1, a2 } => self.each(self.reg_c.points.len(), |c1, out| {
                self.pair_candidates(c1, a1, a2, out)
            }),
            Frame::PointDir { a1, line, circle } => self
                .each(self.reg_c.points.len(), |c1, out| {
                    self.point_dir_candidates(c1, a1, line, circle, out)
                }),
            Frame::Triple { a, lines } => self.each(self.reg_c.points.len(), |c1, out| {
                self.triple_candidates(c1, a, lines, out)
            }),
            Frame::Origin { a1, a2 } => self.each(self.reg_c.points.len(), |c1, out| {
                self.origin_candidates(c1, a1, a2, out)
            }),
        };
        Found::concat(parts, self.reg_a.points.len())
    }

    /// Run `f` on `0..n`, collecting what it finds: sequentially for small designs, else in
    /// parallel chunks. Which chunk finds a transformation first does not change what is
    /// found (see [`Done`]), and the order is made canonical afterwards.
    fn each(&self, n: usize, f: impl Fn(usize, &mut Found) + Sync) -> Vec<Found> {
        if n < 64 || rayon::current_num_threads() < 2 {
            let mut out = Found::default();
            for i in 0..n {
                f(i, &mut out);
            }
            return vec![out];
        }
        (0..n)
            .into_par_iter()
            .with_min_len(16)
            .fold(Found::default, |mut out, i| {
                f(i, &mut out);
                out
            })
            .collect()
    }

    /// Frame on a carrier of `A`: pairs of points along each carrier `m` of `C`.
    fn on_line_candidates(&self, m: usize, line: usize, a1: usize, a2: usize, out: &mut Found) {
        let (ra1, ra2) = (&self.reg_a.points[a1], &self.reg_a.points[a2]);
        let carrier = &self.c.lines()[m];
        if carrier.label != self.a.lines()[line].label {
            return;
        }
        let on = &self.reg_c.on_line[m];
        let ts: Vec<f64> = on
            .iter()
            .map(|&k| self.reg_c.points[k].pos.dot(carrier.dir))
            .collect();
        let da = (ra2.pos - ra1.pos).length();
        let slack = 4.0 * self.tc.eps;
        for (i, &c1) in on.iter().enumerate() {
            if !ra1.fits_into(&self.reg_c.points[c1]) {
                continue;
            }
            if self.group.kind == GroupKind::Isometry {
                // Only the points at the frame's length along the carrier.
                for target in [ts[i] - da, ts[i] + da] {
                    let lo = ts.partition_point(|&t| t < target - slack);
                    for j in lo..ts.len() {
                        if ts[j] > target + slack {
                            break;
                        }
                        if j != i && ra2.fits_into(&self.reg_c.points[on[j]]) {
                            self.try_pair(c1, on[j], Some(m), out);
                        }
                    }
                }
            } else {
                for (j, &c2) in on.iter().enumerate() {
                    if j != i && ra2.fits_into(&self.reg_c.points[c2]) {
                        self.try_pair(c1, c2, Some(m), out);
                    }
                }
            }
        }
    }

    /// Frame of two points anywhere: every pair of fitting points of `C` from `c1`.
    fn pair_candidates(&self, c1: usize, a1: usize, a2: usize, out: &mut Found) {
        let (ra1, ra2) = (&self.reg_a.points[a1], &self.reg_a.points[a2]);
        if !ra1.fits_into(&self.reg_c.points[c1]) {
            return;
        }
        for c2 in 0..self.reg_c.points.len() {
            if c2 != c1 && ra2.fits_into(&self.reg_c.points[c2]) {
                self.try_pair(c1, c2, None, out);
            }
        }
    }

    /// The segments of `A` on the frame's carrier, against the candidate carrier `m`.
    fn frame_ok(&self, t: &Similarity, m: Option<usize>) -> bool {
        let Some(m) = m else { return true };
        let carrier = &self.c.lines()[m];
        let slack = 4.0 * self.tc.eps;
        self.on_frame.iter().all(|need| match need {
            Need::Segment(p, q, _, w, _) => {
                let (t0, t1) = (carrier.dir.dot(t.apply(*p)), carrier.dir.dot(t.apply(*q)));
                covers(&carrier.runs, t0.min(t1), t0.max(t1), *w, slack)
            }
            _ => true,
        })
    }

    /// The frame's two points onto `c1`, `c2` (on carrier `m` when the frame is on a line):
    /// verify, record, and expand by the symmetries of `A`.
    fn try_pair(&self, c1: usize, c2: usize, m: Option<usize>, out: &mut Found) {
        let Some((fa1, fa2)) = self.fr.pair() else {
            return;
        };
        let (a1, a2) = (self.reg_a.points[fa1].pos, self.reg_a.points[fa2].pos);
        let (p1, p2) = (self.reg_c.points[c1].pos, self.reg_c.points[c2].pos);
        let k = (p2 - p1).length() / (a2 - a1).length();
        if !self.group.allows_scale(k) || k * self.feature <= MIN_IMAGE * self.tc.eps {
            return;
        }
        for &refl in self.reflections {
            if self.done.contains(c1 as u32, c2 as u32, refl) {
                continue;
            }
            let Some(t) = Similarity::from_pairs(a1, a2, p1, p2, refl) else {
                continue;
            };
            if !(self.frame_ok(&t, m) && verify(&t, &self.needs, &self.idx, true)) {
                continue;
            }
            // Marked, so that no symmetric image of a later root repeats it.
            self.done.insert(c1 as u32, c2 as u32, refl);
            let root = out.push_root(t, self.image_ids(&t, &[(fa1, c1), (fa2, c2)]));
            out.items.push(Item {
                tie: [c1 as u32, c2 as u32, refl as u32],
                root,
            });
            if !self.expand || out.root_ids(root).contains(&u32::MAX) {
                continue;
            }
            // `t∘s` for each symmetry `s` gives the same subshape and needs no verification;
            // it is built from its own frame, as a direct verification would build it, so
            // every transformation comes out the same whichever way it was reached.
            for sym in self.syms {
                let Some(perm) = &sym.perm else { continue };
                let ids = out.root_ids(root);
                let (d1, d2) = (ids[perm[fa1]], ids[perm[fa2]]);
                let r = refl != sym.s.is_reflection();
                if d1 != d2 && self.done.insert(d1, d2, r) {
                    out.items.push(Item {
                        tie: [d1, d2, r as u32],
                        root,
                    });
                }
            }
        }
    }

    /// The design's registration point each of `A`'s lands on under `t` (`u32::MAX` when
    /// none), with some already known.
    fn image_ids(&self, t: &Similarity, known: &[(usize, usize)]) -> Vec<u32> {
        self.reg_a
            .points
            .iter()
            .enumerate()
            .map(|(j, p)| match known.iter().find(|(a, _)| *a == j) {
                Some(&(_, c)) => c as u32,
                None => self.lookup.find(t.apply(p.pos)).unwrap_or(u32::MAX),
            })
            .collect()
    }

    /// The transformation of an item: for a pair frame rebuilt from the frame's images, as a
    /// verification builds it, so it comes out the same whichever way it was reached; else
    /// its root's (`roots` holds the root, or all of them).
    pub(super) fn transform(&self, it: &Item, roots: &[Similarity]) -> Similarity {
        let root = roots.get(it.root as usize).or(roots.first());
        match self.fr.pair() {
            Some((fa1, fa2)) => {
                let (a1, a2) = (self.reg_a.points[fa1].pos, self.reg_a.points[fa2].pos);
                let [c1, c2, refl] = it.tie;
                let (p1, p2) = (
                    self.reg_c.points[c1 as usize].pos,
                    self.reg_c.points[c2 as usize].pos,
                );
                Similarity::from_pairs(a1, a2, p1, p2, refl == 1)
                    .or(root.copied())
                    .unwrap_or_default()
            }
            None => root.copied().unwrap_or_default(),
        }
    }

    /// Record a transformation found without expansion (its own subshape until the classes
    /// are decided).
    fn record(&self, t: Similarity, tie: [u32; 3], out: &mut Found) {
        let root = out.push_root(t, self.image_ids(&t, &[]));
        out.items.push(Item { tie, root });
    }

    /// One registration point and a line: the point onto `c1`, the line onto a carrier of
    /// `C` (through `c1` when the line passes through the point).
    fn point_dir_candidates(
        &self,
        c1: usize,
        a1: usize,
        line: usize,
        circle: Option<usize>,
        out: &mut Found,
    ) {
        let ra1: &RegPoint = &self.reg_a.points[a1];
        let rp = &self.reg_c.points[c1];
        if !ra1.fits_into(rp) {
            return;
        }
        let l = &self.a.lines()[line];
        let through = (DVec2::new(-l.dir.y, l.dir.x).dot(ra1.pos - l.base)).abs() <= self.ta.eps;
        let scales: Vec<f64> = match (self.group.kind, circle) {
            (GroupKind::Isometry, _) => vec![1.0],
            (_, Some(ci)) => self
                .idx
                .circles_at(rp.pos)
                .into_iter()
                .map(|k| self.c.circles()[k].radius / self.a.circles()[ci].radius)
                .filter(|&k| self.group.allows_scale(k))
                .collect(),
            (_, None) => Vec::new(),
        };
        let all: Vec<usize>;
        let candidates = if through {
            &rp.lines
        } else {
            all = (0..self.c.lines().len()).collect();
            &all
        };
        for &m in candidates {
            let d = self.c.lines()[m].dir;
            for (si, sign) in [1.0, -1.0].into_iter().enumerate() {
                for (ki, &k) in scales.iter().enumerate() {
                    if k * self.feature <= MIN_IMAGE * self.tc.eps {
                        continue;
                    }
                    for &refl in self.reflections {
                        let c2 = rp.pos + sign * k * d;
                        let Some(t) =
                            Similarity::from_pairs(ra1.pos, ra1.pos + l.dir, rp.pos, c2, refl)
                        else {
                            continue;
                        };
                        if verify(&t, &self.needs, &self.idx, true) {
                            let extra = ((ki as u32) << 2) | ((si as u32) << 1) | refl as u32;
                            self.record(t, [c1 as u32, m as u32, extra], out);
                        }
                    }
                }
            }
        }
    }

    /// Affine: the frame's first point onto `c1`, its carriers onto carriers through `c1`
    /// and its other two points along them (or, without carriers, onto any two points).
    fn triple_candidates(
        &self,
        c1: usize,
        a: [usize; 3],
        lines: Option<(usize, usize)>,
        out: &mut Found,
    ) {
        let ra: [&RegPoint; 3] = a.map(|i| &self.reg_a.points[i]);
        let rc1 = &self.reg_c.points[c1];
        if !ra[0].fits_into(rc1) {
            return;
        }
        let mut try3 = |c2: usize, c3: usize| {
            if c2 == c1 || c3 == c1 || c2 == c3 {
                return;
            }
            let pa = ra.map(|p| p.pos);
            let pc = [c1, c2, c3].map(|i| self.reg_c.points[i].pos);
            if let Some(t) = affine::from_triples(pa, pc) {
                if (self.group.reflections || !t.is_reflection())
                    && self.big_enough(&t, pa)
                    && verify(&t, &self.needs, &self.idx, false)
                {
                    self.record(t, [c1 as u32, c2 as u32, c3 as u32], out);
                }
            }
        };
        match lines {
            Some((l1, l2)) => {
                let (label1, label2) = (&self.a.lines()[l1].label, &self.a.lines()[l2].label);
                for &m1 in &rc1.lines {
                    if &self.c.lines()[m1].label != label1 {
                        continue;
                    }
                    for &m2 in &rc1.lines {
                        if m2 == m1 || &self.c.lines()[m2].label != label2 {
                            continue;
                        }
                        for &c2 in &self.reg_c.on_line[m1] {
                            if !ra[1].fits_into(&self.reg_c.points[c2]) {
                                continue;
                            }
                            for &c3 in &self.reg_c.on_line[m2] {
                                if ra[2].fits_into(&self.reg_c.points[c3]) {
                                    try3(c2, c3);
                                }
                            }
                        }
                    }
                }
            }
            None => {
                let n = self.reg_c.points.len();
                for c2 in 0..n {
                    if !ra[1].fits_into(&self.reg_c.points[c2]) {
                        continue;
                    }
                    for c3 in 0..n {
                        if ra[2].fits_into(&self.reg_c.points[c3]) {
                            try3(c2, c3);
                        }
                    }
                }
            }
        }
    }

    /// Linear: the frame's two points onto `c1` and any other point, the origin fixed.
    fn origin_candidates(&self, c1: usize, a1: usize, a2: usize, out: &mut Found) {
        let (ra1, ra2) = (&self.reg_a.points[a1], &self.reg_a.points[a2]);
        if !ra1.fits_into(&self.reg_c.points[c1]) {
            return;
        }
        for c2 in 0..self.reg_c.points.len() {
            if c2 == c1 || !ra2.fits_into(&self.reg_c.points[c2]) {
                continue;
            }
            let pa = [DVec2::ZERO, ra1.pos, ra2.pos];
            let pc = [
                DVec2::ZERO,
                self.reg_c.points[c1].pos,
                self.reg_c.points[c2].pos,
            ];
            if let Some(t) = affine::from_triples(pa, pc) {
                if (self.group.reflections || !t.is_reflection())
                    && self.big_enough(&t, pa)
                    && verify(&t, &self.needs, &self.idx, false)
                {
                    self.record(t, [c1 as u32, c2 as u32, 0], out);
                }
            }
        }
    }

    /// Whether the images of `A`'s registration points under an affine `t` stay apart, and
    /// off one line: a map that squashes `A` flat is no match.
    fn big_enough(&self, t: &Similarity, frame: [DVec2; 3]) -> bool {
        let img: Vec<DVec2> = self.reg_a.points.iter().map(|p| t.apply(p.pos)).collect();
        let min = MIN_IMAGE * self.tc.eps;
        let [p, q, r] = frame.map(|x| t.apply(x));
        let longest = (q - p).length().max((r - q).length()).max((p - r).length());
        (q - p).perp_dot(r - p).abs() > min * longest
            && img
                .iter()
                .enumerate()
                .all(|(i, p)| img[i + 1..].iter().all(|q| (*p - *q).length() > min))
    }
}

/// The frames `(c1, c2, reflection)` reached by expansion, shared by the parallel chunks: a
/// bitmap when the design has few enough registration points (its zeroed pages cost nothing
/// until touched), else a locked set. A frame is only ever skipped because a verified
/// transformation's symmetric image already took it, so whether a frame is in the result does
/// not depend on which chunk came first.
enum Done {
    Bits { bits: Vec<AtomicU64>, n: usize },
    Set(Mutex<HashSet<u64>>),
}

impl Done {
    fn new(points: usize) -> Done {
        let slots = points.saturating_mul(points).saturating_mul(2);
        if slots <= 1 << 31 {
            Done::Bits {
                bits: (0..slots.div_ceil(64)).map(|_| AtomicU64::new(0)).collect(),
                n: points,
            }
        } else {
            Done::Set(Mutex::new(HashSet::new()))
        }
    }

    fn slot(n: usize, c1: u32, c2: u32, refl: bool) -> usize {
        (c1 as usize * n + c2 as usize) * 2 + refl as usize
    }

    fn key(c1: u32, c2: u32, refl: bool) -> u64 {
        ((c1 as u64) << 33) | ((c2 as u64) << 1) | refl as u64
    }

    fn contains(&self, c1: u32, c2: u32, refl: bool) -> bool {
        match self {
            Done::Bits { bits, n } => {
                let i = Self::slot(*n, c1, c2, refl);
                bits[i / 64].load(Ordering::Relaxed) >> (i % 64) & 1 == 1
            }
            Done::Set(set) => set
                .lock()
                .map(|s| s.contains(&Self::key(c1, c2, refl)))
                .unwrap_or(false),
        }
    }

    /// Mark; `false` when it was marked already.
    fn insert(&self, c1: u32, c2: u32, refl: bool) -> bool {
        match self {
            Done::Bits { bits, n } => {
                let i = Self::slot(*n, c1, c2, refl);
                let old = bits[i / 64].fetch_or(1 << (i % 64), Ordering::Relaxed);
                old >> (i % 64) & 1 == 0
            }
            Done::Set(set) => set
                .lock()
                .map(|mut s| s.insert(Self::key(c1, c2, refl)))
                .unwrap_or(true),
        }
    }
}
