//! Frames: the few registration points of a left side whose images fix a transformation, and
//! the reasons a left side has none for a group (it is indeterminate).

use glam::DVec2;

use super::group::{Group, GroupKind, Indeterminate};
use super::registration::Registration;
use crate::shape::Shape;

pub(super) enum Frame {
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
    /// Affine: three registration points off one line; with `lines`, `a[1]` on the first
    /// carrier through `a[0]` and `a[2]` on the second.
    Triple {
        a: [usize; 3],
        lines: Option<(usize, usize)>,
    },
    /// Linear: two registration points whose vectors from the origin are independent (the
    /// origin is the third point of the frame).
    Origin { a1: usize, a2: usize },
}

impl Frame {
    /// The registration points of `A` the frame maps directly (the rest are looked up).
    pub(super) fn pair(&self) -> Option<(usize, usize)> {
        match *self {
            Frame::OnLine { a1, a2, .. } | Frame::Pair { a1, a2 } => Some((a1, a2)),
            _ => None,
        }
    }
}

/// Choose a frame, or say why the left side is indeterminate for the group.
pub(super) fn frame(a: &Shape, reg: &Registration, group: &Group) -> Result<Frame, Indeterminate> {
    if a.is_empty() {
        return Err(Indeterminate::Empty);
    }
    match group.kind {
        GroupKind::Affine => {
            if !a.circles().is_empty() {
                return Err(Indeterminate::NeedsLines);
            }
            affine_frame(a, reg)
        }
        GroupKind::Linear => {
            if !a.circles().is_empty() {
                return Err(Indeterminate::NeedsLines);
            }
            linear_frame(a, reg)
        }
        _ => similarity_frame(a, reg, group),
    }
}

fn similarity_frame(a: &Shape, reg: &Registration, group: &Group) -> Result<Frame, Indeterminate> {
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
        let a2 = farthest(pts.iter().map(|p| p.pos), pts[0].pos).unwrap_or(1);
        return Ok(Frame::Pair { a1: 0, a2 });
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

/// The index of the point farthest from `from` (the first of equals).
fn farthest(points: impl Iterator<Item = DVec2>, from: DVec2) -> Option<usize> {
    let mut best: Option<(f64, usize)> = None;
    for (i, p) in points.enumerate() {
        let d = (p - from).length();
        if best.is_none_or(|(bd, _)| d > bd) {
            best = Some((d, i));
        }
    }
    best.map(|(_, i)| i)
}

/// A crossing with the two carriers through it that hold the most registration points, each
/// frame point the farthest along its carrier; else any three points off one line.
fn affine_frame(a: &Shape, reg: &Registration) -> Result<Frame, Indeterminate> {
    let pts = &reg.points;
    let eps = a.tol().eps;
    let mut best: Option<(usize, [usize; 3], (usize, usize))> = None;
    for (i, p) in pts.iter().enumerate() {
        let mut lines = p.lines.clone();
        lines.sort_by(|&x, &y| {
            reg.on_line[y]
                .len()
                .cmp(&reg.on_line[x].len())
                .then(x.cmp(&y))
        });
        if lines.len() < 2 {
            continue;
        }
        let (l1, l2) = (lines[0], lines[1]);
        let far = |l: usize| {
            let on = &reg.on_line[l];
            farthest(on.iter().map(|&k| pts[k].pos), p.pos).map(|j| on[j])
        };
        let (Some(a2), Some(a3)) = (far(l1), far(l2)) else {
            continue;
        };
        if a2 == i || a3 == i {
            continue;
        }
        let score = reg.on_line[l1].len() + reg.on_line[l2].len();
        if best.is_none_or(|(s, ..)| score > s) {
            best = Some((score, [i, a2, a3], (l1, l2)));
        }
    }
    if let Some((_, a, lines)) = best {
        return Ok(Frame::Triple {
            a,
            lines: Some(lines),
        });
    }
    if pts.len() >= 3 {
        let a2 = farthest(pts.iter().map(|p| p.pos), pts[0].pos).unwrap_or(1);
        let d = (pts[a2].pos - pts[0].pos).normalize_or_zero();
        let off = |p: DVec2| d.perp_dot(p - pts[0].pos).abs();
        let a3 = (0..pts.len())
            .max_by(|&x, &y| off(pts[x].pos).total_cmp(&off(pts[y].pos)).then(y.cmp(&x)));
        if let Some(a3) = a3.filter(|&k| off(pts[k].pos) > eps) {
            return Ok(Frame::Triple {
                a: [0, a2, a3],
                lines: None,
            });
        }
    }
    Err(Indeterminate::Collinear)
}

fn linear_frame(a: &Shape, reg: &Registration) -> Result<Frame, Indeterminate> {
    let pts = &reg.points;
    let eps = a.tol().eps;
    let Some(a1) = farthest(pts.iter().map(|p| p.pos), DVec2::ZERO) else {
        return Err(Indeterminate::Collinear);
    };
    let p1 = pts[a1].pos;
    let d = p1.normalize_or_zero();
    let off = |p: DVec2| d.perp_dot(p).abs();
    let a2 =
        (0..pts.len()).max_by(|&x, &y| off(pts[x].pos).total_cmp(&off(pts[y].pos)).then(y.cmp(&x)));
    match a2 {
        Some(a2) if p1.length() > eps && off(pts[a2].pos) > eps => Ok(Frame::Origin { a1, a2 }),
        _ => Err(Indeterminate::Collinear),
    }
}
