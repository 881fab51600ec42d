//! A design shape indexed for the one question matching asks millions of times: is this
//! transformed element part of the design?
//!
//! Line carriers are grouped in bundles of one direction (sorted by angle), each bundle sorted
//! by offset, so a segment is found by two binary searches and checked by one more in the
//! carrier's runs. Circles are sorted by centre x, points by x.

use std::f64::consts::{PI, TAU};

use glam::DVec2;

use crate::geom::tol::REL;
use crate::geom::Tol;
use crate::shape::{IntervalSet, Label, Shape};

struct Bundle {
    theta: f64,
    normal: DVec2,
    /// (offset along `normal`, carrier index), sorted by offset.
    entries: Vec<(f64, usize)>,
}

pub struct DesignIndex<'a> {
    pub shape: &'a Shape,
    pub tol: Tol,
    bundles: Vec<Bundle>,
    circles: Vec<(f64, usize)>,
    points: Vec<(f64, usize)>,
}

/// Direction angle folded into [−REL, π − REL), as the reduction does.
pub fn canonical_angle(d: DVec2) -> f64 {
    let mut t = d.y.atan2(d.x);
    if t < -REL {
        t += PI;
    } else if t >= PI - REL {
        t -= PI;
    }
    t
}

/// Whether the weighted set covers `[lo, hi]` with at least weight `w` (within `slack`).
pub fn covers(set: &IntervalSet, lo: f64, hi: f64, w: f64, slack: f64) -> bool {
    if hi - lo <= slack {
        // A sliver: what an arc ending within the tolerance of angle 0 leaves on one side.
        return true;
    }
    let runs = set.runs();
    let mut i = runs.partition_point(|r| r.hi < lo + slack);
    let mut reached = lo;
    while i < runs.len() {
        let r = &runs[i];
        if r.lo > reached + slack || r.w < w {
            return false;
        }
        reached = r.hi;
        if reached >= hi - slack {
            return true;
        }
        i += 1;
    }
    false
}

impl<'a> DesignIndex<'a> {
    pub fn new(shape: &'a Shape, tol: Tol) -> DesignIndex<'a> {
        let mut lines: Vec<(f64, usize)> = shape
            .lines()
            .iter()
            .enumerate()
            .map(|(i, l)| (canonical_angle(l.dir), i))
            .collect();
        lines.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut bundles: Vec<Bundle> = Vec::new();
        for (theta, i) in lines {
            let fresh = bundles.last().is_none_or(|b| theta - b.theta > 2.0 * REL);
            if fresh {
                let d = DVec2::new(theta.cos(), theta.sin());
                bundles.push(Bundle {
                    theta,
                    normal: DVec2::new(-d.y, d.x),
                    entries: Vec::new(),
                });
            }
            let b = bundles.last_mut().expect("a bundle was just pushed");
            let c = b.normal.dot(shape.lines()[i].base);
            b.entries.push((c, i));
        }
        for b in &mut bundles {
            b.entries.sort_by(|x, y| x.0.total_cmp(&y.0));
        }
        let mut circles: Vec<(f64, usize)> = shape
            .circles()
            .iter()
            .enumerate()
            .map(|(i, c)| (c.center.x, i))
            .collect();
        circles.sort_by(|a, b| a.0.total_cmp(&b.0));
        let mut points: Vec<(f64, usize)> = shape
            .points()
            .iter()
            .enumerate()
            .map(|(i, p)| (p.pos.x, i))
            .collect();
        points.sort_by(|a, b| a.0.total_cmp(&b.0));
        DesignIndex {
            shape,
            tol,
            bundles,
            circles,
            points,
        }
    }

    fn bundle_for(&self, theta: f64) -> Option<&Bundle> {
        let slack = 4.0 * REL;
        let i = self.bundles.partition_point(|b| b.theta < theta - slack);
        let b = self.bundles.get(i)?;
        (b.theta <= theta + slack).then_some(b)
    }

    /// Whether the segment `p q` (label, weight) is part of the design.
    pub fn has_segment(&self, p: DVec2, q: DVec2, label: &Option<Label>, w: f64) -> bool {
        self.has_segment_at(p, q, canonical_angle(q - p), label, w)
    }

    /// [`Self::has_segment`] when the folded direction angle of `q − p` is already known.
    pub fn has_segment_at(
        &self,
        p: DVec2,
        q: DVec2,
        theta: f64,
        label: &Option<Label>,
        w: f64,
    ) -> bool {
        // Near the fold at 0 / π a direction may sit in the bundle at the other end.
        let other = if theta < 4.0 * REL {
            self.bundle_for(theta + PI)
        } else if theta > PI - 6.0 * REL {
            self.bundle_for(theta - PI)
        } else {
            None
        };
        let bundles = [self.bundle_for(theta), other];
        let eps = self.tol.eps * 4.0;
        for b in bundles.into_iter().flatten() {
            let c = b.normal.dot(p);
            let start = b.entries.partition_point(|e| e.0 < c - eps);
            for &(ec, idx) in &b.entries[start..] {
                if ec > c + eps {
                    break;
                }
                let carrier = &self.shape.lines()[idx];
                if &carrier.label != label {
                    continue;
                }
                // Both ends must lie on the carrier, not just the start.
                let n = DVec2::new(-carrier.dir.y, carrier.dir.x);
                if (n.dot(q - carrier.base)).abs() > eps {
                    continue;
                }
                let (t0, t1) = (carrier.dir.dot(p), carrier.dir.dot(q));
                if covers(&carrier.runs, t0.min(t1), t0.max(t1), w, eps) {
                    return true;
                }
            }
        }
        false
    }

    /// Whether the counter-clockwise arc from `start` sweeping `sweep` (2π: the full circle)
    /// is part of the design.
    pub fn has_arc(
        &self,
        center: DVec2,
        r: f64,
        start: f64,
        sweep: f64,
        label: &Option<Label>,
        w: f64,
    ) -> bool {
        let eps = self.tol.eps * 4.0;
        let lo = self.circles.partition_point(|e| e.0 < center.x - eps);
        for &(cx, idx) in &self.circles[lo..] {
            if cx > center.x + eps {
                break;
            }
            let c = &self.shape.circles()[idx];
            if (c.center - center).length() > eps || (c.radius - r).abs() > eps || &c.label != label
            {
                continue;
            }
            let slack = eps / c.radius;
            if sweep >= TAU - slack {
                return covers(&c.arcs, 0.0, TAU, w, slack);
            }
            // Re-express the start about the design circle's centre.
            let sp = center + r * DVec2::new(start.cos(), start.sin()) - c.center;
            let s = sp.y.atan2(sp.x).rem_euclid(TAU);
            let e = s + sweep;
            return if e <= TAU + slack {
                covers(&c.arcs, s, e.min(TAU), w, slack)
            } else {
                covers(&c.arcs, s, TAU, w, slack) && covers(&c.arcs, 0.0, e - TAU, w, slack)
            };
        }
        false
    }

    pub fn has_point(&self, p: DVec2, label: &Option<Label>, w: f64) -> bool {
        let eps = self.tol.eps * 4.0;
        let lo = self.points.partition_point(|e| e.0 < p.x - eps);
        self.points[lo..]
            .iter()
            .take_while(|e| e.0 <= p.x + eps)
            .any(|&(_, i)| {
                let q = &self.shape.points()[i];
                (q.pos - p).length() <= eps && &q.label == label && q.weight >= w
            })
    }

    /// Indices of the circles centred at `p`.
    pub fn circles_at(&self, p: DVec2) -> Vec<usize> {
        let eps = self.tol.eps * 4.0;
        let lo = self.circles.partition_point(|e| e.0 < p.x - eps);
        self.circles[lo..]
            .iter()
            .take_while(|e| e.0 <= p.x + eps)
            .filter(|&&(_, i)| (self.shape.circles()[i].center - p).length() <= eps)
            .map(|&(_, i)| i)
            .collect()
    }
}
