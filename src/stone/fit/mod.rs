//! Fitting traced loops back to maximal lines and arcs.
//!
//! A loop traced from the columns is a polygon of many short steps, a staircase within half a
//! column of the true outline. It is read back in six passes, all deterministic. Tolerances
//! (see [`FitTol::for_resolution`]) are in columns: a run lies within `tol` = ¾ column of its
//! line or circle.
//!
//! 1. **Break candidates.** Long steps are divided (so that fits see every stretch), the loop
//!    is smoothed over five points (the staircase averaged out) and simplified by a closed
//!    Douglas–Peucker at ⅓ column; its vertices are where runs may break. The loop is numbered
//!    from the start of the longest simplified step — a corner or the end of a straight
//!    stretch, not the middle of a round one. Turns at the vertices are measured on the raw
//!    points over 3 columns each way, so a corner shows and the staircase does not.
//! 2. **Runs: the fewest.** For every vertex, how far a least-squares line from it stays within
//!    `tol` of the points, and which later vertices a least-squares circle from it reaches
//!    within `tol` (a circle must turn one way only, at most 65° at an inner vertex, stray from
//!    its chord by more than `tol`, and span at least two simplified steps — so a small square
//!    is not a circle). Both look past up to three failing vertices, since a staircase's jog
//!    can spoil one end. Then a shortest path from the first vertex round to itself picks the
//!    fewest runs; an arc costs a little more than a line (lines are preferred), except an arc
//!    the loop enters and leaves tangentially (turning at its ends no more than the arc does),
//!    which costs a little less — a tool's round corner, which at the tolerance two or three
//!    lines may also cover, while a blunted sharp corner is a short step and a line. The last
//!    and the first run are joined when one curve fits both; a loop that is one circular run is
//!    a circle.
//! 3. **Refinement.** A run of at most 32 steps whose points its two neighbours, refitted, take
//!    within 1.5 `tol` is given to them (a staircase at a sharp corner reads as a tiny
//!    chamfer). The break between two lines moves (up to 8 steps) to where the two lines fitted
//!    on either side leave the least squared distance. Lines are then total-least-squares fits
//!    of the run as a polyline (exact segment moments), circles a Kåsa fit polished by
//!    Gauss–Newton on the geometric distance; both leave out the run's first and last step when
//!    it has enough others, since those are the ones a corner cuts off.
//! 4. **Merging.** Across all the loops of one reading, runs whose carriers agree within `tol`
//!    (a line: the ends of each lie within `tol` of the other; a circle: centres and radii within
//!    `tol`) get one common carrier fitted to all of them, so the pieces of a wall interrupted by
//!    a crossing groove come out on one carrier and fuse in the shape. Neighbouring runs of a
//!    loop on one carrier become one run.
//! 5. **Fillets.** An arc between two lines it nearly touches is refitted as the fillet that
//!    touches both: only its radius is free, fitted to the points around the corner against
//!    line, arc and line together (so it does not matter to which run the points near the
//!    tangent points went).
//! 6. **Ends.** Consecutive runs meet where their carriers cross, nearest the vertex between
//!    them (within `junction`); a circle meeting a line tangentially meets it at the tangent
//!    point. An arc whose ends are then off its circle is refitted through them. Where carriers
//!    do not meet near the vertex, a short segment joins them. So every loop stays closed and
//!    every line keeps its fitted carrier. A loop too small for two runs comes out as the
//!    polygon of its simplified vertices, so no loop is lost.
//!
//! What the resolution allows: round corners of less than about six columns' radius read as
//! chamfers or sharp corners; walls between column centres are read on the midline, so fillet
//! radii are good to about a column and a half.

use std::f64::consts::{PI, TAU};

use glam::DVec2;

use crate::shape::Element;

mod ends;
mod lsq;
mod merge;
mod refine;
mod runs;

use ends::*;
use lsq::*;
use merge::*;
use refine::*;
use runs::*;

/// Tolerances of a fit, in the units of the drawing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FitTol {
    /// Points of a run lie within this of its line or circle.
    pub tol: f64,
    /// Douglas–Peucker tolerance for the candidate break points.
    pub dp: f64,
    /// How far from the traced vertex two carriers may meet.
    pub junction: f64,
}

impl FitTol {
    /// The tolerances for a trace on columns `res` apart: a run within ¾ of a column of its
    /// curve, breaks found at 0.35 of a column, corners restored up to 10 columns away.
    pub fn for_resolution(res: f64) -> FitTol {
        FitTol {
            tol: 0.75 * res,
            dp: 0.35 * res,
            junction: 10.0 * res,
        }
    }
}

/// Largest turn at an inner vertex of a circular run (measured over [`TURN_SCALE`]).
const MAX_ARC_TURN: f64 = 65.0 * PI / 180.0;
/// Turns against the sense of a circular run up to this are noise.
const BACK_TURN: f64 = 25.0 * PI / 180.0;
/// How much more than the arc's own turn the loop may turn where a tangent arc begins or ends
/// (the staircase of the columns shows in turns measured over a few of them).
const TANGENT_NOISE: f64 = 20.0 * PI / 180.0;
/// Turns are measured over this many fit tolerances (4 × ¾ = 3 columns) each way.
const TURN_SCALE: f64 = 4.0;
/// Arcs of up to this many points get a geometric fit when their ends are chosen.
const POLISH_POINTS: usize = 400;
/// How many failing vertices a run may look past for a farther one that fits.
const LOOKAHEAD: usize = 3;
/// A step between two simplified vertices up to this many fit tolerances long is a corner's
/// chamfer as the columns cut it (see [`runs`]' line cost).
const CHAMFER: f64 = 3.0;
/// Directions within this (radians) may be one carrier, when their ends agree.
const MERGE_ANGLE: f64 = 0.05;

#[derive(Debug, Clone, Copy, PartialEq)]
enum Curve {
    /// Through `p` with unit direction `d`.
    Line {
        p: DVec2,
        d: DVec2,
    },
    Circle {
        c: DVec2,
        r: f64,
    },
}

/// `x > 0`, false for NaN.
pub(crate) fn positive(x: f64) -> bool {
    x > 0.0
}

fn perp(d: DVec2) -> DVec2 {
    DVec2::new(-d.y, d.x)
}

/// Distance of `q` from a curve (unsigned).
fn distance(curve: &Curve, q: DVec2) -> f64 {
    match *curve {
        Curve::Line { p, d } => d.perp_dot(q - p).abs(),
        Curve::Circle { c, r } => ((q - c).length() - r).abs(),
    }
}

/// The point of a curve nearest `q`.
fn project(curve: &Curve, q: DVec2) -> DVec2 {
    match *curve {
        Curve::Line { p, d } => p + d * (q - p).dot(d),
        Curve::Circle { c, r } => {
            let v = q - c;
            let l = v.length();
            if l > 0.0 {
                c + v * (r / l)
            } else {
                c + DVec2::new(r, 0.0)
            }
        }
    }
}

/// One loop being read: its points and, after the runs pass, its runs.
struct Loop {
    pts: Vec<DVec2>,
    /// Turns are measured between points this far (along the loop) before and after.
    scale: f64,
    /// The turn at each vertex of the simplification.
    turns: Vec<f64>,
    /// `prefix[i]`: moments of the steps from point 0 to point i, about `origin`.
    prefix: Vec<Moments>,
    origin: DVec2,
    /// Point indices of the simplified vertices, ascending, the first 0.
    verts: Vec<usize>,
    runs: Vec<RunFit>,
}

#[derive(Debug, Clone, Copy)]
struct RunFit {
    curve: Curve,
    /// Points `lo ..= hi` (indices taken modulo the loop's length; `hi` may pass it).
    lo: usize,
    hi: usize,
    /// The carrier after merging.
    carrier: usize,
}

impl Loop {
    fn n(&self) -> usize {
        self.pts.len()
    }

    fn pt(&self, i: usize) -> DVec2 {
        self.pts[i % self.pts.len()]
    }

    /// Vertex `k` of the simplification, counting on past the end (`verts.len()` is the first
    /// again, one loop later).
    fn vert(&self, k: usize) -> usize {
        let m = self.verts.len();
        self.verts[k % m] + (k / m) * self.n()
    }

    /// The fitting samples of points `lo ..= hi`; trimmed, without the end steps when there
    /// are at least eight others (a corner cuts those off).
    fn inner(&self, lo: usize, hi: usize, trim: bool) -> (usize, usize) {
        if trim && hi >= lo + 10 {
            (lo + 1, hi - 1)
        } else {
            (lo, hi)
        }
    }

    /// Moments of the steps from point `a` to point `b` (indices counting on round the loop),
    /// about `origin`, from the prefix sums.
    fn steps(&self, a: usize, b: usize) -> Moments {
        let n = self.n();
        let (qa, ra, qb, rb) = (a / n, a % n, b / n, b % n);
        let mut m = self.prefix[rb];
        m.add_scaled(&self.prefix[ra], -1.0);
        m.add_scaled(&self.prefix[n], qb as f64 - qa as f64);
        m
    }

    /// Moments of points `lo ..= hi` as a polyline, in the drawing's coordinates.
    fn line_moments(&self, lo: usize, hi: usize, trim: bool) -> Moments {
        let (a, b) = self.inner(lo, hi, trim);
        self.steps(a, b).shifted(self.origin)
    }

    /// The line through points `lo ..= hi` and the integral of the squared distance from it.
    fn line_and_residual(&self, lo: usize, hi: usize) -> Option<(Curve, f64)> {
        let m = self.steps(lo, hi);
        let Curve::Line { p, d } = m.line()? else {
            return None;
        };
        Some((
            Curve::Line {
                p: p + self.origin,
                d,
            },
            m.line_residual(),
        ))
    }

    fn circle_samples(&self, lo: usize, hi: usize, trim: bool) -> Vec<(DVec2, f64)> {
        let (a, b) = self.inner(lo, hi, trim);
        (a..=b)
            .map(|i| {
                let p = self.pt(i);
                let w = 0.5
                    * ((p - self.pt(i + self.n() - 1)).length() + (self.pt(i + 1) - p).length());
                (p, w.max(1e-12))
            })
            .collect()
    }

    fn max_distance(&self, curve: &Curve, lo: usize, hi: usize) -> f64 {
        (lo..=hi).fold(0.0, |m, i| m.max(distance(curve, self.pt(i))))
    }

    fn within(&self, curve: &Curve, lo: usize, hi: usize, tol: f64) -> bool {
        (lo..=hi).all(|i| distance(curve, self.pt(i)) <= tol)
    }

    fn fit_line(&self, lo: usize, hi: usize, trim: bool) -> Option<Curve> {
        self.line_moments(lo, hi, trim).line()
    }

    fn fit_circle(&self, lo: usize, hi: usize, trim: bool) -> Option<Curve> {
        fit_circle(&self.circle_samples(lo, hi, trim)).map(|(c, r)| Curve::Circle { c, r })
    }

    /// The curve of the same kind as `kind` fitted to points `lo ..= hi` (untrimmed) and the sum
    /// of squared distances from it, if every point lies within `tol` of it.
    fn refit_cost(&self, kind: &Curve, lo: usize, hi: usize, tol: f64) -> Option<(Curve, f64)> {
        if hi < lo + 1 {
            return None;
        }
        let curve = match kind {
            Curve::Line { .. } => self.fit_line(lo, hi, false)?,
            Curve::Circle { .. } => self.fit_circle(lo, hi, false)?,
        };
        let mut sum = 0.0;
        for i in lo..=hi {
            let d = distance(&curve, self.pt(i));
            if d > tol {
                return None;
            }
            sum += d * d;
        }
        Some((curve, sum))
    }

    /// The line through points `lo ..= hi` if they all lie within `tol` of it.
    fn line_within(&self, lo: usize, hi: usize, tol: f64) -> Option<Curve> {
        self.fit_line(lo, hi, false)
            .filter(|c| self.within(c, lo, hi, tol))
    }

    /// Signed turn at vertex `k` (from the step before it to the step after it).
    fn turn(&self, k: usize) -> f64 {
        self.turns[k % self.turns.len()]
    }

    /// Signed turn at point `i`, between the directions from the point `scale` before it (along
    /// the loop) and to the point `scale` after it: measured over a few columns, so the
    /// staircase of the columns does not show but a corner does.
    fn turn_at(&self, i: usize) -> f64 {
        let n = self.n();
        let i = i % n;
        let walk = |fwd: bool| {
            let (mut j, mut acc) = (i, 0.0);
            for _ in 0..n {
                let k = if fwd { (j + 1) % n } else { (j + n - 1) % n };
                acc += (self.pts[k] - self.pts[j]).length();
                j = k;
                if acc >= self.scale {
                    break;
                }
            }
            self.pts[j]
        };
        let (a, b, c) = (walk(false), self.pts[i], walk(true));
        let (u, v) = (b - a, c - b);
        u.perp_dot(v).atan2(u.dot(v))
    }

    /// The sense (+1 counter-clockwise, −1 clockwise) of points `lo ..= hi` around `c`, and
    /// the angle they sweep.
    fn sweep_about(&self, c: DVec2, lo: usize, hi: usize) -> f64 {
        let mut s = 0.0;
        for i in lo..hi {
            let (u, v) = (self.pt(i) - c, self.pt(i + 1) - c);
            s += u.perp_dot(v).atan2(u.dot(v));
        }
        s
    }

    /// Whether the circle `(c, r)` (fitted to them) is an arc through vertices `k ..= j` of the
    /// simplification (see the module notes).
    fn arc_over(&self, k: usize, j: usize, c: DVec2, r: f64, ft: &FitTol, rmax: f64) -> bool {
        self.arc_checks(k, j, c, r, ft, rmax).is_some()
    }

    fn arc_checks(
        &self,
        k: usize,
        j: usize,
        c: DVec2,
        r: f64,
        ft: &FitTol,
        rmax: f64,
    ) -> Option<()> {
        if j < k + 2 {
            return None;
        }
        let (lo, hi) = (self.vert(k), self.vert(j));
        let curve = Curve::Circle { c, r };
        if !(r >= ft.tol && r <= rmax) {
            return None;
        }
        if !self.within(&curve, lo, hi, ft.tol) {
            return None;
        }
        let sweep = self.sweep_about(c, lo, hi);
        if sweep.abs() > TAU + 1e-9 {
            return None;
        }
        if !arc_enough(r, sweep, ft) {
            return None;
        }
        let sense = sweep.signum();
        for v in k + 1..j {
            let t = self.turn(v) * sense;
            if !(-BACK_TURN..=MAX_ARC_TURN).contains(&t) {
                return None;
            }
        }
        Some(())
    }
}

/// Fit closed loops (as traced) to lines and arcs; the elements of all of them, loop by loop.
pub fn fit_loops(loops: &[Vec<DVec2>], ft: &FitTol) -> Vec<Element> {
    if !(ft.tol > 0.0 && ft.tol.is_finite()) {
        return Vec::new();
    }
    let mut read: Vec<Loop> = loops.iter().filter_map(|l| read_loop(l, ft)).collect();
    merge_carriers(&mut read, ft);
    let mut out = Vec::new();
    for lp in &read {
        emit(lp, ft, &mut out);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::Geometry;

    fn polygon(corners: &[DVec2], step: f64) -> Vec<DVec2> {
        let mut out = Vec::new();
        for i in 0..corners.len() {
            let (a, b) = (corners[i], corners[(i + 1) % corners.len()]);
            let k = ((b - a).length() / step).ceil().max(1.0) as usize;
            for j in 0..k {
                out.push(a + (b - a) * (j as f64 / k as f64));
            }
        }
        out
    }

    #[test]
    fn a_dense_square_is_four_segments_with_exact_corners() {
        let sq = [
            DVec2::new(0.0, 0.0),
            DVec2::new(10.0, 0.0),
            DVec2::new(10.0, 10.0),
            DVec2::new(0.0, 10.0),
        ];
        let els = fit_loops(&[polygon(&sq, 0.1)], &FitTol::for_resolution(0.1));
        assert_eq!(els.len(), 4, "{els:?}");
        for e in &els {
            let Geometry::Segment { a, b } = e.geometry else {
                panic!("{e:?}")
            };
            assert!(sq.iter().any(|c| (*c - a).length() < 1e-9), "{a}");
            assert!(((b - a).length() - 10.0).abs() < 1e-9);
        }
    }

    #[test]
    fn a_sampled_circle_is_one_circle() {
        let pts: Vec<DVec2> = (0..400)
            .map(|i| {
                let t = i as f64 / 400.0 * TAU;
                // Wobble by a few hundredths, as a trace would.
                let r = 5.0 + 0.03 * ((7.0 * t).sin());
                DVec2::new(20.0 + r * t.cos(), 10.0 + r * t.sin())
            })
            .collect();
        let els = fit_loops(&[pts], &FitTol::for_resolution(0.1));
        assert_eq!(els.len(), 1, "{els:?}");
        let Geometry::Circle { center, radius } = els[0].geometry else {
            panic!("{els:?}")
        };
        assert!((center - DVec2::new(20.0, 10.0)).length() < 0.02);
        assert!((radius - 5.0).abs() < 0.02);
    }

    #[test]
    fn a_small_square_is_not_a_circle() {
        // Ten columns wide: a circle cannot come within ¾ of a column of all its sides.
        let sq = [
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(1.0, 1.0),
            DVec2::new(0.0, 1.0),
        ];
        let els = fit_loops(&[polygon(&sq, 0.1)], &FitTol::for_resolution(0.1));
        assert!(
            els.iter()
                .all(|e| matches!(e.geometry, Geometry::Segment { .. })),
            "{els:?}"
        );
    }

    #[test]
    fn degenerate_loops_give_nothing_and_do_not_panic() {
        let ft = FitTol::for_resolution(0.1);
        assert!(fit_loops(&[], &ft).is_empty());
        assert!(fit_loops(&[vec![]], &ft).is_empty());
        assert!(fit_loops(&[vec![DVec2::ZERO; 5]], &ft).is_empty());
        let _ = fit_loops(&[vec![DVec2::ZERO, DVec2::X, DVec2::ZERO]], &ft);
        let _ = fit_loops(&[vec![DVec2::ZERO, DVec2::X, DVec2::Y]], &ft);
        let _ = fit_loops(&[vec![DVec2::new(f64::NAN, 0.0), DVec2::X, DVec2::Y]], &ft);
    }

    #[test]
    fn collinear_pieces_of_different_loops_share_a_carrier() {
        // Two rectangles with their bottoms on one slanted line, traced with jitter.
        let dir = DVec2::new(1.0, 0.3).normalize();
        let up = perp(dir);
        let rect = |s0: f64| {
            let a = dir * s0;
            [a, a + dir * 8.0, a + dir * 8.0 + up * 4.0, a + up * 4.0]
        };
        let jitter = |pts: Vec<DVec2>| -> Vec<DVec2> {
            pts.into_iter()
                .enumerate()
                .map(|(i, p)| p + up * (0.02 * ((i as f64) * 1.7).sin()))
                .collect()
        };
        let loops = vec![
            jitter(polygon(&rect(0.0), 0.1)),
            jitter(polygon(&rect(12.0), 0.1)),
        ];
        let els = fit_loops(&loops, &FitTol::for_resolution(0.1));
        let shape = crate::shape::Shape::from_elements(els);
        // Bottoms on one carrier, tops on another, plus four sides.
        assert_eq!(shape.lines().len(), 6, "{}", shape.listing());
    }
}
