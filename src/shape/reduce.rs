//! Reduction to maximal form: group raw pieces by carrier, then fuse each carrier's intervals.
//!
//! Carriers are found by sorting, never by hashing floats: line pieces are sorted by (label,
//! direction angle) and split where the angle jumps by more than the angular tolerance, each
//! such bundle is sorted by offset and split where the offset jumps by more than `eps`. Circles
//! go the same way by centre x, centre y and radius; points by x and y. Every sort breaks ties
//! on all fields, so the result does not depend on the order the pieces came in.
//!
//! Pieces carry a tag (0 for the left operand, 1 for the right) so that sum, difference and
//! product are all one pass: group both operands' pieces together, then combine per carrier.

use std::cmp::Ordering;
use std::f64::consts::{PI, TAU};

use glam::DVec2;

use super::intervals::{IntervalSet, Op, Run};
use super::{CircleCarrier, Element, Geometry, Label, LineCarrier, PointEl, Shape};
use crate::geom::tol::Bounds;
use crate::geom::{fold_direction, Tol};

struct LinePiece {
    label: Option<Label>,
    /// Direction angle of `b − a`, in [−REL, π − REL).
    theta: f64,
    /// Offset of the line from the middle of the drawing, along its left normal.
    c: f64,
    a: DVec2,
    b: DVec2,
    w: f64,
    tag: u8,
}

struct CirclePiece {
    label: Option<Label>,
    center: DVec2,
    r: f64,
    /// Start angle and sweep; a full circle has sweep 2π.
    start: f64,
    sweep: f64,
    w: f64,
    tag: u8,
}

struct PointPiece {
    label: Option<Label>,
    pos: DVec2,
    w: f64,
    tag: u8,
}

#[derive(Default)]
pub(super) struct Raw {
    mid: DVec2,
    lines: Vec<LinePiece>,
    circles: Vec<CirclePiece>,
    points: Vec<PointPiece>,
}

fn finite(p: DVec2) -> bool {
    p.is_finite()
}

fn cmp_label(a: &Option<Label>, b: &Option<Label>) -> Ordering {
    match (a, b) {
        (None, None) => Ordering::Equal,
        (None, Some(_)) => Ordering::Less,
        (Some(_), None) => Ordering::Greater,
        (Some(x), Some(y)) => x.as_ref().cmp(y.as_ref()),
    }
}

fn cmp_vec(a: DVec2, b: DVec2) -> Ordering {
    a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y))
}

/// Split `0..len` into maximal runs where `key(i + 1) − key(i) ≤ tol` (and `same(i, i + 1)`).
fn runs_by(
    len: usize,
    tol: f64,
    key: impl Fn(usize) -> f64,
    same: impl Fn(usize, usize) -> bool,
) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..=len {
        if i == len || !same(i - 1, i) || key(i) - key(i - 1) > tol {
            if start < i {
                out.push((start, i));
            }
            start = i;
        }
    }
    out
}

impl Raw {
    pub(super) fn new(bounds: Bounds) -> Raw {
        let mid = if bounds.is_empty() {
            DVec2::ZERO
        } else {
            0.5 * (bounds.lo + bounds.hi)
        };
        Raw {
            mid,
            ..Raw::default()
        }
    }

    fn push_line(&mut self, mut a: DVec2, mut b: DVec2, label: Option<Label>, w: f64, tag: u8) {
        let d = b - a;
        let (theta, turned) = fold_direction(d.y.atan2(d.x));
        if turned {
            std::mem::swap(&mut a, &mut b);
        }
        let u = (b - a).normalize();
        let n = DVec2::new(-u.y, u.x);
        let c = n.dot(a - self.mid);
        self.lines.push(LinePiece {
            label,
            theta,
            c,
            a,
            b,
            w,
            tag,
        });
    }

    /// Add a raw element; degenerate or non-finite ones are skipped.
    pub(super) fn push_element(&mut self, e: Element, tag: u8, tol: &Tol) {
        let Element {
            geometry,
            label,
            weight,
        } = e;
        if !weight.is_finite() || weight <= 0.0 {
            return;
        }
        match geometry {
            Geometry::Point(p) if finite(p) => self.points.push(PointPiece {
                label,
                pos: p,
                w: weight,
                tag,
            }),
            Geometry::Segment { a, b } if finite(a) && finite(b) && (b - a).length() > tol.eps => {
                self.push_line(a, b, label, weight, tag)
            }
            Geometry::Circle { center, radius }
                if finite(center) && radius.is_finite() && radius > tol.eps =>
            {
                self.circles.push(CirclePiece {
                    label,
                    center,
                    r: radius,
                    start: 0.0,
                    sweep: TAU,
                    w: weight,
                    tag,
                })
            }
            Geometry::Arc {
                center,
                radius,
                start,
                end,
            } if finite(center)
                && radius.is_finite()
                && radius > tol.eps
                && start.is_finite()
                && end.is_finite()
                && end > start =>
            {
                let sweep = (end - start).min(TAU);
                self.circles.push(CirclePiece {
                    label,
                    center,
                    r: radius,
                    start: start.rem_euclid(TAU),
                    sweep,
                    w: weight,
                    tag,
                })
            }
            _ => {}
        }
    }

    /// Add the maximal elements of a shape.
    pub(super) fn push_shape(&mut self, s: &Shape, tag: u8) {
        for p in &s.points {
            self.points.push(PointPiece {
                label: p.label.clone(),
                pos: p.pos,
                w: p.weight,
                tag,
            });
        }
        for l in &s.lines {
            for r in l.runs.runs() {
                self.push_line(l.at(r.lo), l.at(r.hi), l.label.clone(), r.w, tag);
            }
        }
        for c in &s.circles {
            for r in c.arcs.runs() {
                let full = r.lo <= 0.0 && r.hi >= TAU;
                self.circles.push(CirclePiece {
                    label: c.label.clone(),
                    center: c.center,
                    r: c.radius,
                    start: if full { 0.0 } else { r.lo },
                    sweep: if full { TAU } else { r.hi - r.lo },
                    w: r.w,
                    tag,
                });
            }
        }
    }

    pub(super) fn reduce(mut self, op: Op, tol: &Tol) -> Shape {
        let lines = reduce_lines(&mut self.lines, op, tol);
        let circles = reduce_circles(&mut self.circles, op, tol);
        let points = reduce_points(&mut self.points, op, tol);
        Shape::from_parts(points, lines, circles)
    }
}

fn combine_tagged(runs: [Vec<Run>; 2], op: Op, eps: f64) -> IntervalSet {
    let [ra, rb] = runs;
    let a = IntervalSet::from_raw(ra, eps);
    let b = IntervalSet::from_raw(rb, eps);
    a.combine(&b, op, eps)
}

fn reduce_lines(pieces: &mut [LinePiece], op: Op, tol: &Tol) -> Vec<LineCarrier> {
    let full_cmp = |p: &LinePiece, q: &LinePiece| {
        cmp_label(&p.label, &q.label)
            .then(p.theta.total_cmp(&q.theta))
            .then(p.c.total_cmp(&q.c))
            .then(cmp_vec(p.a, q.a))
            .then(cmp_vec(p.b, q.b))
            .then(p.w.total_cmp(&q.w))
            .then(p.tag.cmp(&q.tag))
    };
    pieces.sort_unstable_by(full_cmp);
    if fold_across_wrap(pieces, tol.angle()) {
        pieces.sort_unstable_by(full_cmp);
    }
    let mut out = Vec::new();
    let bundles = runs_by(
        pieces.len(),
        tol.angle(),
        |i| pieces[i].theta,
        |i, j| pieces[i].label == pieces[j].label,
    );
    for (s, e) in bundles {
        let bundle = &mut pieces[s..e];
        bundle.sort_unstable_by(|p, q| p.c.total_cmp(&q.c).then(full_cmp(p, q)));
        for (cs, ce) in runs_by(bundle.len(), tol.eps, |i| bundle[i].c, |_, _| true) {
            let group = &bundle[cs..ce];
            // The longest piece fixes the carrier: it carries the most reliable direction.
            let mut rep = &group[0];
            for p in group {
                if (p.b - p.a).length_squared() > (rep.b - rep.a).length_squared() {
                    rep = p;
                }
            }
            let dir = (rep.b - rep.a).normalize();
            let base = rep.a - rep.a.dot(dir) * dir;
            let mut runs: [Vec<Run>; 2] = [Vec::new(), Vec::new()];
            for p in group {
                let (t0, t1) = (p.a.dot(dir), p.b.dot(dir));
                runs[p.tag as usize].push(Run {
                    lo: t0.min(t1),
                    hi: t0.max(t1),
                    w: p.w,
                });
            }
            let set = combine_tagged(runs, op, tol.eps);
            if !set.is_empty() {
                out.push(LineCarrier {
                    label: rep.label.clone(),
                    dir,
                    base,
                    runs: set,
                });
            }
        }
    }
    out
}

/// Directions are folded at angle 0 (mod π), so pieces of one line jittered across the fold
/// sit at both ends of the sort. When a label's directions chain across the fold, move the
/// fold into their widest gap: the pieces above that gap turn round (θ − π) to the front.
/// Returns whether any piece turned. `pieces` is sorted by (label, θ).
fn fold_across_wrap(pieces: &mut [LinePiece], tol: f64) -> bool {
    let mut turned = false;
    let mut start = 0;
    while start < pieces.len() {
        let mut end = start + 1;
        while end < pieces.len() && pieces[end].label == pieces[start].label {
            end += 1;
        }
        let group = &mut pieces[start..end];
        let wrap = group[0].theta + PI - group[group.len() - 1].theta;
        if group.len() > 1 && wrap <= tol {
            let (gap, at) = (1..group.len())
                .map(|i| (group[i].theta - group[i - 1].theta, i))
                .fold(
                    (wrap, group.len()),
                    |best, g| if g.0 > best.0 { g } else { best },
                );
            if gap > tol {
                for p in &mut group[at..] {
                    p.theta -= PI;
                    std::mem::swap(&mut p.a, &mut p.b);
                    p.c = -p.c;
                    turned = true;
                }
            }
        }
        start = end;
    }
    turned
}

fn reduce_circles(pieces: &mut [CirclePiece], op: Op, tol: &Tol) -> Vec<CircleCarrier> {
    let full_cmp = |p: &CirclePiece, q: &CirclePiece| {
        cmp_label(&p.label, &q.label)
            .then(cmp_vec(p.center, q.center))
            .then(p.r.total_cmp(&q.r))
            .then(p.start.total_cmp(&q.start))
            .then(p.sweep.total_cmp(&q.sweep))
            .then(p.w.total_cmp(&q.w))
            .then(p.tag.cmp(&q.tag))
    };
    pieces.sort_unstable_by(full_cmp);
    let eps = tol.eps;
    let mut out = Vec::new();
    let by_x = runs_by(
        pieces.len(),
        eps,
        |i| pieces[i].center.x,
        |i, j| pieces[i].label == pieces[j].label,
    );
    for (xs, xe) in by_x {
        let xg = &mut pieces[xs..xe];
        xg.sort_unstable_by(|p, q| p.center.y.total_cmp(&q.center.y).then(full_cmp(p, q)));
        for (ys, ye) in runs_by(xg.len(), eps, |i| xg[i].center.y, |_, _| true) {
            let yg = &mut xg[ys..ye];
            yg.sort_unstable_by(|p, q| p.r.total_cmp(&q.r).then(full_cmp(p, q)));
            for (rs, re) in runs_by(yg.len(), eps, |i| yg[i].r, |_, _| true) {
                let group = &yg[rs..re];
                if let Some(c) = fuse_circle_group(group, op, tol) {
                    out.push(c);
                }
            }
        }
    }
    // Centre x, then y, then radius: the canonical order of carrier circles.
    out.sort_by(|p, q| {
        cmp_label(&p.label, &q.label)
            .then(cmp_vec(p.center, q.center))
            .then(p.radius.total_cmp(&q.radius))
    });
    out
}

fn fuse_circle_group(group: &[CirclePiece], op: Op, tol: &Tol) -> Option<CircleCarrier> {
    let mut rep = &group[0];
    for p in group {
        if p.sweep > rep.sweep {
            rep = p;
        }
    }
    let (center, r) = (rep.center, rep.r);
    let eps = tol.along_circle(r);
    let mut runs: [Vec<Run>; 2] = [Vec::new(), Vec::new()];
    for p in group {
        let bucket = &mut runs[p.tag as usize];
        if p.sweep >= TAU {
            bucket.push(Run {
                lo: 0.0,
                hi: TAU,
                w: p.w,
            });
            continue;
        }
        // Re-express the arc about the representative centre.
        let start_pt = p.center + p.r * DVec2::new(p.start.cos(), p.start.sin());
        let s = (start_pt - center)
            .y
            .atan2((start_pt - center).x)
            .rem_euclid(TAU);
        let e = s + p.sweep;
        if e <= TAU {
            bucket.push(Run {
                lo: s,
                hi: e,
                w: p.w,
            });
        } else {
            bucket.push(Run {
                lo: s,
                hi: TAU,
                w: p.w,
            });
            bucket.push(Run {
                lo: 0.0,
                hi: e - TAU,
                w: p.w,
            });
        }
    }
    let set = combine_tagged(runs, op, eps);
    (!set.is_empty()).then(|| CircleCarrier {
        label: rep.label.clone(),
        center,
        radius: r,
        arcs: set,
    })
}

fn reduce_points(pieces: &mut [PointPiece], op: Op, tol: &Tol) -> Vec<PointEl> {
    let full_cmp = |p: &PointPiece, q: &PointPiece| {
        cmp_label(&p.label, &q.label)
            .then(cmp_vec(p.pos, q.pos))
            .then(p.w.total_cmp(&q.w))
            .then(p.tag.cmp(&q.tag))
    };
    pieces.sort_unstable_by(full_cmp);
    let mut out = Vec::new();
    let by_x = runs_by(
        pieces.len(),
        tol.eps,
        |i| pieces[i].pos.x,
        |i, j| pieces[i].label == pieces[j].label,
    );
    for (xs, xe) in by_x {
        let xg = &mut pieces[xs..xe];
        xg.sort_unstable_by(|p, q| p.pos.y.total_cmp(&q.pos.y).then(full_cmp(p, q)));
        for (ys, ye) in runs_by(xg.len(), tol.eps, |i| xg[i].pos.y, |_, _| true) {
            let group = &xg[ys..ye];
            let mut w = [None::<f64>, None];
            for p in group {
                let slot = &mut w[p.tag as usize];
                *slot = Some(slot.map_or(p.w, |x: f64| x.max(p.w)));
            }
            if let Some(weight) = op.weight(w[0], w[1]) {
                out.push(PointEl {
                    pos: group[0].pos,
                    label: group[0].label.clone(),
                    weight,
                });
            }
        }
    }
    out.sort_by(|p, q| cmp_label(&p.label, &q.label).then(cmp_vec(p.pos, q.pos)));
    out
}
