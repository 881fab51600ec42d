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

/// Weighted moments of a polyline (or points), for line fits that can be added up.
#[derive(Debug, Clone, Copy, Default)]
struct Moments {
    w: f64,
    sx: f64,
    sy: f64,
    sxx: f64,
    sxy: f64,
    syy: f64,
}

impl Moments {
    /// Add the segment `a`–`b` as a uniform density along it.
    fn add_segment(&mut self, a: DVec2, b: DVec2) {
        let l = (b - a).length();
        if !positive(l) {
            return;
        }
        let m = 0.5 * (a + b);
        let h = b - a;
        self.w += l;
        self.sx += l * m.x;
        self.sy += l * m.y;
        self.sxx += l * (m.x * m.x + h.x * h.x / 12.0);
        self.sxy += l * (m.x * m.y + h.x * h.y / 12.0);
        self.syy += l * (m.y * m.y + h.y * h.y / 12.0);
    }

    fn add(&mut self, o: &Moments) {
        self.add_scaled(o, 1.0);
    }

    fn add_scaled(&mut self, o: &Moments, k: f64) {
        self.w += k * o.w;
        self.sx += k * o.sx;
        self.sy += k * o.sy;
        self.sxx += k * o.sxx;
        self.sxy += k * o.sxy;
        self.syy += k * o.syy;
    }

    /// The same moments about an origin `o` lower (moments of `p` → moments of `p + o`).
    fn shifted(&self, o: DVec2) -> Moments {
        Moments {
            w: self.w,
            sx: self.sx + self.w * o.x,
            sy: self.sy + self.w * o.y,
            sxx: self.sxx + 2.0 * o.x * self.sx + self.w * o.x * o.x,
            sxy: self.sxy + o.x * self.sy + o.y * self.sx + self.w * o.x * o.y,
            syy: self.syy + 2.0 * o.y * self.sy + self.w * o.y * o.y,
        }
    }

    /// The integral of the squared distance from the total-least-squares line.
    fn line_residual(&self) -> f64 {
        if !positive(self.w) {
            return 0.0;
        }
        let m = DVec2::new(self.sx, self.sy) / self.w;
        let a = self.sxx / self.w - m.x * m.x;
        let b = self.sxy / self.w - m.x * m.y;
        let c = self.syy / self.w - m.y * m.y;
        let lmin = 0.5 * (a + c) - (0.25 * (a - c) * (a - c) + b * b).sqrt();
        self.w * lmin.max(0.0)
    }

    /// The total-least-squares line.
    fn line(&self) -> Option<Curve> {
        if !positive(self.w) {
            return None;
        }
        let m = DVec2::new(self.sx, self.sy) / self.w;
        let a = self.sxx / self.w - m.x * m.x;
        let b = self.sxy / self.w - m.x * m.y;
        let c = self.syy / self.w - m.y * m.y;
        let theta = 0.5 * (2.0 * b).atan2(a - c);
        let d = DVec2::new(theta.cos(), theta.sin());
        (m.is_finite() && d.is_finite()).then_some(Curve::Line { p: m, d })
    }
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

/// Solve a 3 × 3 system by Gaussian elimination with partial pivoting.
fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
    for col in 0..3 {
        let piv = (col..3).max_by(|&i, &j| a[i][col].abs().total_cmp(&a[j][col].abs()))?;
        if !positive(a[piv][col].abs() - 1e-300) {
            return None;
        }
        a.swap(col, piv);
        b.swap(col, piv);
        let pivot_row = a[col];
        for row in col + 1..3 {
            let f = a[row][col] / pivot_row[col];
            for (x, p) in a[row].iter_mut().zip(pivot_row).skip(col) {
                *x -= f * p;
            }
            b[row] -= f * b[col];
        }
    }
    let mut x = [0.0; 3];
    for row in (0..3).rev() {
        let mut s = b[row];
        for k in row + 1..3 {
            s -= a[row][k] * x[k];
        }
        x[row] = s / a[row][row];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

/// Running sums for Kåsa's algebraic circle fit (unweighted), about a point near the data.
#[derive(Clone)]
struct Kasa {
    o: DVec2,
    m: [[f64; 3]; 3],
    rhs: [f64; 3],
}

impl Kasa {
    fn new(o: DVec2) -> Kasa {
        Kasa {
            o,
            m: [[0.0; 3]; 3],
            rhs: [0.0; 3],
        }
    }

    fn add(&mut self, p: DVec2) {
        let q = p - self.o;
        let z = q.length_squared();
        let v = [q.x, q.y, 1.0];
        for (row, vi) in self.m.iter_mut().zip(v) {
            for (x, vj) in row.iter_mut().zip(v) {
                *x += vi * vj;
            }
        }
        for (x, vi) in self.rhs.iter_mut().zip(v) {
            *x -= vi * z;
        }
    }

    fn solve(&self) -> Option<(DVec2, f64)> {
        let [dd, ee, ff] = solve3(self.m, self.rhs)?;
        let c = DVec2::new(-0.5 * dd, -0.5 * ee);
        let r2 = c.length_squared() - ff;
        positive(r2).then(|| (c + self.o, r2.sqrt()))
    }
}

/// Least-squares circle through weighted points: Kåsa's algebraic fit, then Gauss–Newton on
/// the geometric distances.
fn fit_circle(samples: &[(DVec2, f64)]) -> Option<(DVec2, f64)> {
    if samples.len() < 3 {
        return None;
    }
    let wsum: f64 = samples.iter().map(|s| s.1).sum();
    if !positive(wsum) {
        return None;
    }
    let o = samples.iter().map(|s| s.0 * s.1).sum::<DVec2>() / wsum;
    let mut m = [[0.0; 3]; 3];
    let mut rhs = [0.0; 3];
    for &(p, w) in samples {
        let q = p - o;
        let z = q.length_squared();
        let v = [q.x, q.y, 1.0];
        for i in 0..3 {
            for j in 0..3 {
                m[i][j] += w * v[i] * v[j];
            }
            rhs[i] -= w * v[i] * z;
        }
    }
    let [dd, ee, ff] = solve3(m, rhs)?;
    let mut c = DVec2::new(-0.5 * dd, -0.5 * ee);
    let r2 = c.length_squared() - ff;
    if !positive(r2) {
        return None;
    }
    let mut r = r2.sqrt();
    for _ in 0..8 {
        let mut jtj = [[0.0; 3]; 3];
        let mut jtr = [0.0; 3];
        for &(p, w) in samples {
            let v = p - o - c;
            let l = v.length();
            if !positive(l) {
                continue;
            }
            let res = l - r;
            let j = [-v.x / l, -v.y / l, -1.0];
            for a in 0..3 {
                for b in 0..3 {
                    jtj[a][b] += w * j[a] * j[b];
                }
                jtr[a] -= w * j[a] * res;
            }
        }
        let Some(step) = solve3(jtj, jtr) else { break };
        c += DVec2::new(step[0], step[1]);
        r += step[2];
        if step.iter().map(|s| s.abs()).sum::<f64>() < 1e-12 * (1.0 + r) {
            break;
        }
    }
    (c.is_finite() && r.is_finite() && r > 0.0).then_some((c + o, r))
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

/// Whether an arc of radius `r` sweeping `sweep` strays far enough from its chord to be told
/// from a line: by more than the tolerance.
fn arc_enough(r: f64, sweep: f64, ft: &FitTol) -> bool {
    let sagitta = if sweep.abs() >= PI {
        r
    } else {
        r * (1.0 - (0.5 * sweep).cos())
    };
    sagitta > ft.tol
}

/// Indices of the closed Douglas–Peucker simplification of `pts` at `eps`, ascending.
fn simplify(pts: &[DVec2], eps: f64) -> Vec<usize> {
    let n = pts.len();
    if n < 4 {
        return (0..n).collect();
    }
    let i0 = (0..n)
        .min_by(|&a, &b| {
            pts[a]
                .x
                .total_cmp(&pts[b].x)
                .then(pts[a].y.total_cmp(&pts[b].y))
        })
        .unwrap_or(0);
    let i1 = (0..n)
        .max_by(|&a, &b| {
            let (da, db) = (
                (pts[a] - pts[i0]).length_squared(),
                (pts[b] - pts[i0]).length_squared(),
            );
            // The first of equally far points.
            da.total_cmp(&db).then(b.cmp(&a))
        })
        .unwrap_or(0);
    let mut keep = vec![false; n];
    keep[i0] = true;
    keep[i1] = true;
    let j1 = if i1 > i0 { i1 } else { i1 + n };
    let mut stack = vec![(i0, j1), (j1, i0 + n)];
    while let Some((a, b)) = stack.pop() {
        if b <= a + 1 {
            continue;
        }
        let (pa, pb) = (pts[a % n], pts[b % n]);
        let d = pb - pa;
        let l2 = d.length_squared();
        let mut best = (0.0, a);
        for k in a + 1..b {
            let q = pts[k % n] - pa;
            let dist = if l2 > 0.0 {
                let t = (q.dot(d) / l2).clamp(0.0, 1.0);
                (q - t * d).length()
            } else {
                q.length()
            };
            if dist > best.0 {
                best = (dist, k);
            }
        }
        if best.0 > eps {
            keep[best.1 % n] = true;
            stack.push((a, best.1));
            stack.push((best.1, b));
        }
    }
    (0..n).filter(|&i| keep[i]).collect()
}

/// Drop repeated points (and a last point equal to the first).
fn clean(pts: &[DVec2], eps: f64) -> Vec<DVec2> {
    let mut out: Vec<DVec2> = Vec::with_capacity(pts.len());
    for &p in pts {
        if !p.is_finite() {
            continue;
        }
        if out.last().is_none_or(|q| (p - *q).length() > eps) {
            out.push(p);
        }
    }
    while out.len() > 1 && (out[0] - out[out.len() - 1]).length() <= eps {
        out.pop();
    }
    out
}

/// Read one loop into runs (passes 1–3 of the module notes); `None` for a degenerate loop.
fn read_loop(raw: &[DVec2], ft: &FitTol) -> Option<Loop> {
    let pts = clean(raw, 1e-9 * ft.tol.max(f64::MIN_POSITIVE));
    if pts.len() < 3 {
        return None;
    }
    let (lo, hi) = pts.iter().fold(
        (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
        |(lo, hi), p| (lo.min(*p), hi.max(*p)),
    );
    let size = (hi - lo).length();
    let rmax = 100.0 * size.max(ft.tol);
    let pts = densified(&pts, ft.tol);
    let perimeter: f64 = (0..pts.len())
        .map(|i| (pts[(i + 1) % pts.len()] - pts[i]).length())
        .sum();
    let mut verts = simplify(&smoothed(&pts), ft.dp);
    if verts.len() < 3 {
        // A loop of a column or two: every point is a vertex.
        verts = (0..pts.len()).collect();
    }
    let mut lp = Loop {
        pts,
        scale: (TURN_SCALE * ft.tol).min(0.25 * perimeter),
        verts,
        turns: Vec::new(),
        prefix: Vec::new(),
        origin: DVec2::ZERO,
        runs: Vec::new(),
    };
    // Start where the longest step of the simplification starts (the first of equals): a
    // corner or the end of a straight stretch, not the middle of a round one. The points are
    // renumbered from there.
    let m = lp.verts.len();
    let step = |k: usize| (lp.pt(lp.vert(k + 1)) - lp.pt(lp.vert(k))).length();
    let start = (0..m)
        .max_by(|&a, &b| step(a).total_cmp(&step(b)).then(b.cmp(&a)))
        .unwrap_or(0);
    let shift = lp.verts[start];
    let n = lp.n();
    lp.pts.rotate_left(shift);
    lp.verts = lp.verts.iter().map(|&v| (v + n - shift) % n).collect();
    lp.verts.sort_unstable();
    lp.turns = lp.verts.iter().map(|&v| lp.turn_at(v)).collect();
    lp.origin = lp.pts[0];
    lp.prefix = Vec::with_capacity(n + 1);
    let mut acc = Moments::default();
    lp.prefix.push(acc);
    for i in 0..n {
        acc.add_segment(lp.pt(i) - lp.origin, lp.pt(i + 1) - lp.origin);
        lp.prefix.push(acc);
    }

    // Where a line from each vertex can reach (two pointers: a line that fits from k to j
    // fits from k + 1 to j), looking past a vertex or two that fail (a staircase's jog can
    // spoil one end); and every vertex an arc from each vertex can end at.
    let mut line_to = vec![0usize; m];
    let mut reach = 1;
    for (k, to) in line_to.iter_mut().enumerate() {
        let mut jl = reach.max(k + 1);
        let mut j = jl + 1;
        while j <= m && j <= jl + LOOKAHEAD {
            if lp.line_within(lp.vert(k), lp.vert(j), ft.tol).is_some() {
                jl = j;
            }
            j += 1;
        }
        *to = jl;
        reach = jl;
    }
    // The ends an arc from vertex k can reach, from `floor` on. Kåsa's sums grow with the arc:
    // each candidate end costs a solve and a check.
    let half = FitTol {
        tol: 0.5 * ft.tol,
        ..*ft
    };
    let arc_ends = |k: usize, floor: usize| -> Vec<(usize, f64)> {
        let mut ends = Vec::new();
        let first = floor.max(k + 2);
        if first > m {
            return ends;
        }
        let mut kasa = Kasa::new(lp.pt(lp.vert(k)));
        for i in lp.vert(k)..lp.vert(first - 1) {
            kasa.add(lp.pt(i));
        }
        let mut last = first - 1;
        let mut j = first;
        while j <= m && j <= last + LOOKAHEAD {
            for i in lp.vert(j - 1)..lp.vert(j) {
                kasa.add(lp.pt(i));
            }
            let (lo, hi) = (lp.vert(k), lp.vert(j));
            let mut with_end = kasa.clone();
            with_end.add(lp.pt(hi));
            let mut fit = with_end.solve();
            // Kåsa's fit is biased on short arcs: polish it there, and where it misses
            // narrowly.
            if let Some((c, r)) = fit {
                // Not for what is plainly a line (a huge circle, or one that hardly bends).
                let bends = r <= 2.0 * rmax && {
                    let (u, v) = (lp.pt(lo) - c, lp.pt(hi) - c);
                    let chord = u.perp_dot(v).atan2(u.dot(v)).abs();
                    hi - lo > lp.n() / 2 || arc_enough(r, chord, &half)
                };
                let miss = lp.max_distance(&Curve::Circle { c, r }, lo, hi);
                if bends && miss <= 2.0 * ft.tol && (miss > ft.tol || hi - lo <= POLISH_POINTS) {
                    fit = match lp.fit_circle(lo, hi, false) {
                        Some(Curve::Circle { c, r }) => Some((c, r)),
                        _ => None,
                    };
                }
            }
            if let Some((c, r)) = fit {
                if lp.arc_over(k, j, c, r, ft, rmax) {
                    ends.push((j, r));
                    last = j;
                }
            }
            j += 1;
        }
        ends
    };
    // The fewest runs from vertex 0 round to vertex m. A line costs 1; an arc costs a little
    // more, so lines win a tie, unless it leaves and ends the way the loop runs on either side
    // (a tool's round corner, which at the tolerance two or three lines may cover as well) —
    // a blunted sharp corner is then a short step and a line, not an arc.
    //
    // An arc from a vertex inside an arc already found (from a start no dearer) lies on the same
    // circle, so only its ends beyond that one's can help: `cover` skips the rest, which keeps
    // a big circle from being fitted again from each of its vertices.
    const NONE: usize = usize::MAX;
    let mut best = vec![(f64::INFINITY, NONE, false); m + 1];
    best[0] = (0.0, NONE, false);
    let mut cover: Option<(f64, usize)> = None;
    for k in 0..m {
        let here = best[k].0;
        if !here.is_finite() {
            continue;
        }
        for slot in &mut best[k + 1..=line_to[k]] {
            if here + 1.0 < slot.0 {
                *slot = (here + 1.0, k, false);
            }
        }
        let floor = match cover {
            Some((cost, end)) if cost <= here && end > k => end + 1,
            _ => 0,
        };
        let ends = arc_ends(k, floor);
        if let Some(&(far, _)) = ends.last() {
            if cover.is_none_or(|(cost, end)| far > end || here < cost) {
                cover = Some((here, far));
            }
        }
        for (j, r) in ends {
            // Tangent: turning at its ends no more than the arc itself turns over the
            // measuring scale, give or take the staircase's noise.
            let limit = lp.scale / r + TANGENT_NOISE;
            let tangent = lp.turn(k).abs() <= limit && lp.turn(j).abs() <= limit;
            let cost = here + if tangent { 0.99 } else { 1.01 };
            if cost < best[j].0 {
                best[j] = (cost, k, true);
            }
        }
    }
    let mut pieces: Vec<(usize, usize, bool)> = Vec::new();
    let mut j = m;
    while j > 0 && best[j].1 != NONE {
        let (_, k, arc) = best[j];
        pieces.push((k, j, arc));
        j = k;
    }
    pieces.reverse();
    let mut runs: Vec<RunFit> = Vec::new();
    for (k, j, arc) in pieces {
        let (lo, hi) = (lp.vert(k), lp.vert(j));
        let curve = if arc {
            lp.fit_circle(lo, hi, true)
                .or_else(|| lp.fit_circle(lo, hi, false))
        } else {
            lp.fit_line(lo, hi, true)
        };
        if let Some(curve) = curve {
            runs.push(RunFit {
                curve,
                lo,
                hi,
                carrier: 0,
            });
        }
    }
    // Join the last run and the first across the start when one curve fits both.
    if runs.len() >= 2 {
        let (first, last) = (runs[0], runs[runs.len() - 1]);
        let (lo, hi) = (last.lo, first.hi + n);
        let fits = |c: &Curve| lp.within(c, lo, hi, ft.tol);
        let joined = match (first.curve, last.curve) {
            (Curve::Line { .. }, Curve::Line { .. }) => lp
                .line_within(lo, hi, ft.tol)
                .and(lp.fit_line(lo, hi, true)),
            (Curve::Circle { .. }, Curve::Circle { .. }) => lp
                .fit_circle(lo, hi, false)
                .filter(fits)
                .and(lp.fit_circle(lo, hi, true)),
            _ => None,
        };
        if let Some(curve) = joined {
            runs.remove(0);
            let l = runs.len() - 1;
            runs[l] = RunFit {
                curve,
                lo,
                hi,
                carrier: 0,
            };
        }
    }
    lp.runs = runs;
    refine_runs(&mut lp, ft);
    Some(lp)
}

/// Steps a break may move each way when refined, and the longest run (in steps) that may be
/// given away to its neighbours.
const BREAK_WINDOW: usize = 8;
const SHORT_RUN: usize = 32;
/// A short run is given away when its neighbours take its points within this many tolerances
/// (the tip of a sharp corner is cut off by up to half a column from each side).
const ABSORB: f64 = 1.5;

/// Refine the runs: drop short runs whose points the neighbouring curves can take within the
/// tolerance (a staircase at a sharp corner reads as a tiny chamfer), then move every break to
/// where the two refitted curves on either side leave the least sum of squared distances.
/// A line that ran on into a tangent arc within the tolerance gives those points back, so an
/// arc is fitted to arc points only. Finally every run is refitted leaving out its end steps.
fn refine_runs(lp: &mut Loop, ft: &FitTol) {
    let n = lp.n();
    // Short runs.
    let mut k = 0;
    while lp.runs.len() >= 3 && k < lp.runs.len() {
        let q = lp.runs.len();
        let run = lp.runs[k];
        if run.hi - run.lo > SHORT_RUN {
            k += 1;
            continue;
        }
        let (p, nx) = ((k + q - 1) % q, (k + 1) % q);
        let (prev, next) = (lp.runs[p], lp.runs[nx]);
        // In prev's numbering: run starts at prev.hi, next starts at prev.hi + run length.
        let start = prev.hi;
        let len = run.hi - run.lo;
        let next_len = next.hi - next.lo;
        let mut best: Option<(f64, usize, Curve, Curve)> = None;
        for t in 0..=len {
            let b = start + t;
            let (Some((c1, e1)), Some((c2, e2))) = (
                lp.refit_cost(&prev.curve, prev.lo, b, ABSORB * ft.tol),
                lp.refit_cost(&next.curve, b, start + len + next_len, ABSORB * ft.tol),
            ) else {
                continue;
            };
            if best.as_ref().is_none_or(|x| e1 + e2 < x.0) {
                best = Some((e1 + e2, t, c1, c2));
            }
        }
        match best {
            Some((_, t, c1, c2)) => {
                let b = start + t;
                lp.runs[p].hi = b;
                lp.runs[p].curve = c1;
                let nlo = b % n;
                lp.runs[nx].lo = nlo;
                lp.runs[nx].hi = nlo + (start + len + next_len - b);
                lp.runs[nx].curve = c2;
                lp.runs.remove(k);
                // The removal renumbers; look again from the start of what changed.
                k = k.saturating_sub(1);
            }
            None => k += 1,
        }
    }
    // Breaks.
    let q = lp.runs.len();
    if q >= 2 {
        for _ in 0..4 {
            let mut moved = false;
            for i in 0..q {
                let p = (i + q - 1) % q;
                let (prev, next) = (lp.runs[p], lp.runs[i]);
                // Only between lines: moving the break between a line and an arc by least
                // squares starves the arc (fewer points always fit a circle better), and the
                // round corners are refitted as fillets later anyway.
                if !matches!(
                    (prev.curve, next.curve),
                    (Curve::Line { .. }, Curve::Line { .. })
                ) {
                    continue;
                }
                let (l1, l2) = (prev.hi - prev.lo, next.hi - next.lo);
                let back = BREAK_WINDOW.min(l1 / 2).min(l1.saturating_sub(2));
                let fwd = BREAK_WINDOW.min(l2 / 2).min(l2.saturating_sub(2));
                if back + fwd == 0 {
                    continue;
                }
                let at = prev.hi; // the break, in prev's numbering
                let mut best: Option<(f64, usize, Curve, Curve)> = None;
                for t in 0..=back + fwd {
                    let b = at - back + t;
                    let (Some((c1, e1)), Some((c2, e2))) = (
                        lp.line_and_residual(prev.lo, b),
                        lp.line_and_residual(b, at + l2),
                    ) else {
                        continue;
                    };
                    let better = match &best {
                        None => true,
                        Some(x) => {
                            e1 + e2 < x.0 * (1.0 - 1e-12)
                                || (e1 + e2 <= x.0 * (1.0 + 1e-12)
                                    && t.abs_diff(back) < x.1.abs_diff(back))
                        }
                    };
                    if better {
                        best = Some((e1 + e2, t, c1, c2));
                    }
                }
                let Some((_, t, c1, c2)) = best else { continue };
                if t != back {
                    moved = true;
                }
                let b = at - back + t;
                lp.runs[p].hi = b;
                lp.runs[p].curve = c1;
                let nlo = b % n;
                lp.runs[i].lo = nlo;
                lp.runs[i].hi = nlo + (at + l2 - b);
                lp.runs[i].curve = c2;
            }
            if !moved {
                break;
            }
        }
    }
    for i in 0..lp.runs.len() {
        let r = lp.runs[i];
        let refit = match r.curve {
            Curve::Line { .. } => lp.fit_line(r.lo, r.hi, true),
            Curve::Circle { .. } => lp.fit_circle(r.lo, r.hi, true).filter(|c| match c {
                Curve::Circle { c, r: rad } => arc_enough(*rad, lp.sweep_about(*c, r.lo, r.hi), ft),
                _ => false,
            }),
        };
        // An arc refitted too flat to be one becomes a line.
        let refit = refit.or_else(|| lp.fit_line(r.lo, r.hi, true));
        if let Some(c) = refit {
            lp.runs[i].curve = c;
        }
    }
}

/// The loop with steps longer than `step` divided evenly, so that fits see every stretch.
fn densified(pts: &[DVec2], step: f64) -> Vec<DVec2> {
    let n = pts.len();
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let (a, b) = (pts[i], pts[(i + 1) % n]);
        out.push(a);
        let k = ((b - a).length() / step).ceil();
        if k > 1.0 && k < 1e7 {
            let k = k as usize;
            for j in 1..k {
                out.push(a + (b - a) * (j as f64 / k as f64));
            }
        }
    }
    out
}

/// A moving average over five points along a closed loop (the points themselves when there
/// are fewer than eight).
fn smoothed(pts: &[DVec2]) -> Vec<DVec2> {
    let n = pts.len();
    if n < 8 {
        return pts.to_vec();
    }
    (0..n)
        .map(|i| {
            (pts[(i + n - 2) % n]
                + pts[(i + n - 1) % n]
                + pts[i]
                + pts[(i + 1) % n]
                + pts[(i + 2) % n])
                / 5.0
        })
        .collect()
}

/// Union–find over carrier indices.
fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

fn union(parent: &mut [usize], a: usize, b: usize) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        // The smaller index stays the root, so roots do not depend on the order of unions.
        let (lo, hi) = (ra.min(rb), ra.max(rb));
        parent[hi] = lo;
    }
}

/// Give runs on one carrier (within `tol`) one common carrier (pass 4); returns the carriers.
fn merge_carriers(loops: &mut [Loop], ft: &FitTol) -> Vec<Curve> {
    struct Item {
        lp: usize,
        run: usize,
        curve: Curve,
        /// Ends of the fitted run (on its own carrier).
        a: DVec2,
        b: DVec2,
        moments: Moments,
        weight: f64,
    }
    let mut items: Vec<Item> = Vec::new();
    for (li, lp) in loops.iter().enumerate() {
        for (ri, run) in lp.runs.iter().enumerate() {
            let (a, b) = (
                project(&run.curve, lp.pt(run.lo)),
                project(&run.curve, lp.pt(run.hi)),
            );
            let moments = lp.line_moments(run.lo, run.hi, true);
            let weight = match run.curve {
                Curve::Line { .. } => moments.w,
                Curve::Circle { .. } => lp
                    .circle_samples(run.lo, run.hi, true)
                    .iter()
                    .map(|s| s.1)
                    .sum(),
            };
            items.push(Item {
                lp: li,
                run: ri,
                curve: run.curve,
                a,
                b,
                moments,
                weight,
            });
        }
    }
    let mut parent: Vec<usize> = (0..items.len()).collect();
    // Lines, by direction angle in [0, π).
    let mut lines: Vec<(f64, usize)> = items
        .iter()
        .enumerate()
        .filter_map(|(i, it)| match it.curve {
            Curve::Line { d, .. } => Some((d.y.atan2(d.x).rem_euclid(PI), i)),
            _ => None,
        })
        .collect();
    lines.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    let same_line = |x: &Item, y: &Item| match (x.curve, y.curve) {
        (Curve::Line { d: dx, .. }, Curve::Line { d: dy, .. }) => {
            dx.perp_dot(dy).abs() <= MERGE_ANGLE.sin()
                && distance(&x.curve, y.a) <= ft.tol
                && distance(&x.curve, y.b) <= ft.tol
                && distance(&y.curve, x.a) <= ft.tol
                && distance(&y.curve, x.b) <= ft.tol
        }
        _ => false,
    };
    let nl = lines.len();
    for s in 0..nl {
        let (ts, i) = lines[s];
        for &(tt, j) in &lines[s + 1..] {
            if tt - ts > MERGE_ANGLE {
                break;
            }
            if same_line(&items[i], &items[j]) {
                union(&mut parent, i, j);
            }
        }
        // Directions near π meet those near 0.
        if ts > PI - MERGE_ANGLE {
            for &(tt, j) in &lines[..s] {
                if tt + PI - ts > MERGE_ANGLE {
                    break;
                }
                if same_line(&items[i], &items[j]) {
                    union(&mut parent, i, j);
                }
            }
        }
    }
    // Circles, by centre x.
    let mut circles: Vec<(f64, usize)> = items
        .iter()
        .enumerate()
        .filter_map(|(i, it)| match it.curve {
            Curve::Circle { c, .. } => Some((c.x, i)),
            _ => None,
        })
        .collect();
    circles.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    for s in 0..circles.len() {
        let (xs, i) = circles[s];
        for &(xt, j) in &circles[s + 1..] {
            if xt - xs > ft.tol {
                break;
            }
            if let (Curve::Circle { c: ci, r: ri }, Curve::Circle { c: cj, r: rj }) =
                (items[i].curve, items[j].curve)
            {
                if (ci - cj).length() <= ft.tol && (ri - rj).abs() <= ft.tol {
                    union(&mut parent, i, j);
                }
            }
        }
    }
    // One carrier per root, from all its members.
    let mut carrier_of_root = vec![usize::MAX; items.len()];
    let mut carriers: Vec<Curve> = Vec::new();
    let mut members: Vec<Vec<usize>> = Vec::new();
    for (i, item) in items.iter().enumerate() {
        let r = find(&mut parent, i);
        if carrier_of_root[r] == usize::MAX {
            carrier_of_root[r] = carriers.len();
            carriers.push(item.curve);
            members.push(Vec::new());
        }
        members[carrier_of_root[r]].push(i);
    }
    for (k, ms) in members.iter().enumerate() {
        if ms.len() < 2 {
            continue;
        }
        match carriers[k] {
            Curve::Line { .. } => {
                let mut m = Moments::default();
                for &i in ms {
                    m.add(&items[i].moments);
                }
                if let Some(line) = m.line() {
                    carriers[k] = line;
                }
            }
            Curve::Circle { .. } => {
                let (mut w, mut c, mut r) = (0.0, DVec2::ZERO, 0.0);
                for &i in ms {
                    if let Curve::Circle { c: ci, r: ri } = items[i].curve {
                        w += items[i].weight;
                        c += items[i].weight * ci;
                        r += items[i].weight * ri;
                    }
                }
                if w > 0.0 {
                    carriers[k] = Curve::Circle { c: c / w, r: r / w };
                }
            }
        }
    }
    for (i, it) in items.iter().enumerate() {
        let r = find(&mut parent, i);
        let k = carrier_of_root[r];
        let run = &mut loops[it.lp].runs[it.run];
        run.carrier = k;
        run.curve = carriers[k];
    }
    // Neighbouring runs of a loop on one carrier are one run.
    for lp in loops.iter_mut() {
        let mut runs: Vec<RunFit> = Vec::with_capacity(lp.runs.len());
        for run in lp.runs.drain(..) {
            match runs.last_mut() {
                Some(last) if last.carrier == run.carrier => last.hi += run.hi - run.lo,
                _ => runs.push(run),
            }
        }
        if runs.len() >= 2 && runs[0].carrier == runs[runs.len() - 1].carrier {
            let first = runs.remove(0);
            let l = runs.len() - 1;
            runs[l].hi += first.hi - first.lo;
        }
        lp.runs = runs;
    }
    carriers
}

/// Where one run ends and the next begins.
#[derive(Debug, Clone, Copy)]
enum Junction {
    At(DVec2),
    /// The previous run ends at the first point, the next begins at the second; a segment
    /// joins them.
    Gap(DVec2, DVec2),
}

impl Junction {
    fn end_of_prev(self) -> DVec2 {
        match self {
            Junction::At(p) | Junction::Gap(p, _) => p,
        }
    }
    fn start_of_next(self) -> DVec2 {
        match self {
            Junction::At(p) | Junction::Gap(_, p) => p,
        }
    }
}

fn nearest(v: DVec2, cands: &[DVec2], within: f64) -> Option<DVec2> {
    cands
        .iter()
        .copied()
        .filter(|p| p.is_finite())
        .min_by(|a, b| (*a - v).length().total_cmp(&(*b - v).length()))
        .filter(|p| (*p - v).length() <= within)
}

/// The foot of the perpendicular from `c` on a line, and the distance.
fn foot(p: DVec2, d: DVec2, c: DVec2) -> (DVec2, f64) {
    let f = p + d * (c - p).dot(d);
    (f, (c - f).length())
}

fn junction(prev: &Curve, next: &Curve, v: DVec2, ft: &FitTol) -> Junction {
    let gap = || Junction::Gap(project(prev, v), project(next, v));
    let j = match (*prev, *next) {
        (Curve::Line { p: p1, d: d1 }, Curve::Line { p: p2, d: d2 }) => {
            let den = d1.perp_dot(d2);
            if den.abs() <= 1e-9 {
                None
            } else {
                let x = p1 + d1 * ((p2 - p1).perp_dot(d2) / den);
                nearest(v, &[x], ft.junction)
            }
        }
        (Curve::Line { p, d }, Curve::Circle { c, r })
        | (Curve::Circle { c, r }, Curve::Line { p, d }) => {
            let (f, h) = foot(p, d, c);
            if (h - r).abs() <= ft.tol {
                // Tangent: the two meet at the tangent point.
                Some(f)
            } else if h < r {
                let s = (r * r - h * h).sqrt();
                nearest(v, &[f - s * d, f + s * d], ft.junction)
            } else {
                None
            }
        }
        (Curve::Circle { c: c1, r: r1 }, Curve::Circle { c: c2, r: r2 }) => {
            let e = c2 - c1;
            let dist = e.length();
            if !positive(dist) {
                None
            } else {
                let u = e / dist;
                if (dist - (r1 + r2)).abs() <= ft.tol || (dist - (r1 - r2).abs()).abs() <= ft.tol {
                    // Tangent circles: midway between their points nearest the vertex.
                    let p1 = project(prev, v);
                    let p2 = project(next, p1);
                    nearest(v, &[0.5 * (p1 + p2)], ft.junction)
                } else if dist < r1 + r2 && dist > (r1 - r2).abs() {
                    let a = (r1 * r1 - r2 * r2 + dist * dist) / (2.0 * dist);
                    let h = (r1 * r1 - a * a).max(0.0).sqrt();
                    let m = c1 + a * u;
                    nearest(v, &[m + h * perp(u), m - h * perp(u)], ft.junction)
                } else {
                    None
                }
            }
        }
    };
    match j {
        Some(p) => Junction::At(p),
        None => gap(),
    }
}

/// Refit a circle through `s` and `e` (its centre on their bisector) to the samples.
fn circle_through(
    c0: DVec2,
    r0: f64,
    s: DVec2,
    e: DVec2,
    samples: &[(DVec2, f64)],
) -> (DVec2, f64) {
    let chord = e - s;
    let half = 0.5 * chord.length();
    if !positive(half) {
        return (c0, r0);
    }
    let m = 0.5 * (s + e);
    let n = perp(chord / (2.0 * half));
    let mut t = (c0 - m).dot(n);
    for _ in 0..20 {
        let c = m + t * n;
        let r = (half * half + t * t).sqrt();
        let (mut num, mut den) = (0.0, 0.0);
        for &(p, w) in samples {
            let v = p - c;
            let l = v.length();
            if !positive(l) {
                continue;
            }
            let res = l - r;
            let dres = -v.dot(n) / l - t / r;
            num += w * res * dres;
            den += w * dres * dres;
        }
        if !positive(den) {
            break;
        }
        let step = -num / den;
        if !step.is_finite() {
            break;
        }
        t += step;
        if step.abs() < 1e-12 * (1.0 + r) {
            break;
        }
    }
    let c = m + t * n;
    let r = (half * half + t * t).sqrt();
    if c.is_finite() && r.is_finite() {
        (c, r)
    } else {
        (c0, r0)
    }
}

/// The centre of the circle of radius `r` touching both lines, on the side of `near`.
fn fillet_centre(p1: DVec2, d1: DVec2, p2: DVec2, d2: DVec2, r: f64, near: DVec2) -> DVec2 {
    let (n1, n2) = (perp(d1), perp(d2));
    let q1 = p1 + n1 * ((near - p1).dot(n1).signum() * r);
    let q2 = p2 + n2 * ((near - p2).dot(n2).signum() * r);
    q1 + d1 * ((q2 - q1).perp_dot(d2) / d1.perp_dot(d2))
}

/// Distance of `q` from a filleted corner: the ray along the first line from the tangent point
/// `t1` away from the corner `x`, the arc of centre `c` from `t1` to `t2`, the ray from `t2`.
fn fillet_distance(q: DVec2, x: DVec2, c: DVec2, r: f64, t1: DVec2, t2: DVec2) -> f64 {
    let ray = |t: DVec2| {
        let u = (t - x).normalize_or_zero();
        let s = (q - t).dot(u);
        if s >= 0.0 {
            u.perp_dot(q - t).abs()
        } else {
            (q - t).length()
        }
    };
    let (v1, v2, w) = (t1 - c, t2 - c, q - c);
    let sense = v1.perp_dot(v2);
    let on_arc = if sense * v1.perp_dot(w) >= 0.0 && sense * w.perp_dot(v2) >= 0.0 {
        (w.length() - r).abs()
    } else {
        (q - t1).length().min((q - t2).length())
    };
    ray(t1).min(ray(t2)).min(on_arc)
}

/// An arc between two lines it nearly touches, refitted as the fillet touching both: the
/// radius that best fits the points around the corner (`samples`) to line, arc and line
/// together — so it does not matter which run the points near the tangent points went to.
/// `None` when the arc does not fit that picture.
fn fillet(
    prev: &Curve,
    arc: &Curve,
    next: &Curve,
    samples: &[DVec2],
    ft: &FitTol,
) -> Option<Curve> {
    let (Curve::Line { p: p1, d: d1 }, Curve::Circle { c, r }, Curve::Line { p: p2, d: d2 }) =
        (*prev, *arc, *next)
    else {
        return None;
    };
    let (_, h1) = foot(p1, d1, c);
    let (_, h2) = foot(p2, d2, c);
    let den = d1.perp_dot(d2);
    if (h1 - r).abs() > 2.0 * ft.tol || (h2 - r).abs() > 2.0 * ft.tol || den.abs() < 0.05 {
        return None;
    }
    let x = p1 + d1 * ((p2 - p1).perp_dot(d2) / den);
    let shape = |rr: f64| {
        let cc = fillet_centre(p1, d1, p2, d2, rr, c);
        let (t1, _) = foot(p1, d1, cc);
        let (t2, _) = foot(p2, d2, cc);
        (cc, t1, t2)
    };
    let cost = |rr: f64| {
        let (cc, t1, t2) = shape(rr);
        samples
            .iter()
            .map(|q| fillet_distance(*q, x, cc, rr, t1, t2).powi(2))
            .sum::<f64>()
    };
    // Golden-section search for the radius.
    let rr = crate::geom::golden::golden_section(0.25 * r, 2.0 * r, 60, cost).mid();
    let (cc, t1, t2) = shape(rr);
    let fits = samples
        .iter()
        .all(|q| fillet_distance(*q, x, cc, rr, t1, t2) <= ft.tol);
    (fits && cc.is_finite() && rr.is_finite()).then_some(Curve::Circle { c: cc, r: rr })
}

/// The elements of one loop (pass 5).
fn emit(lp: &Loop, ft: &FitTol, out: &mut Vec<Element>) {
    let q = lp.runs.len();
    if q == 1 {
        if let Curve::Circle { c, r } = lp.runs[0].curve {
            out.push(Element::circle(c, r));
            return;
        }
    }
    if q < 3
        && lp
            .runs
            .iter()
            .all(|r| matches!(r.curve, Curve::Line { .. }))
    {
        // Too small to read as lines: the polygon of its corners, so no loop is lost.
        let m = lp.verts.len();
        for k in 0..m {
            let (a, b) = (lp.pt(lp.verts[k]), lp.pt(lp.verts[(k + 1) % m]));
            if (b - a).length() > 0.0 {
                out.push(Element::segment(a, b));
            }
        }
        return;
    }
    let mut curves: Vec<Curve> = lp.runs.iter().map(|r| r.curve).collect();
    if q >= 3 {
        for (i, curve) in curves.iter_mut().enumerate() {
            let (p, n) = ((i + q - 1) % q, (i + 1) % q);
            // The arc's points and as many again from each line (at most half of it).
            let (rp, ri, rn) = (lp.runs[p], lp.runs[i], lp.runs[n]);
            let len = ri.hi - ri.lo;
            let before = len.min((rp.hi - rp.lo) / 2);
            let after = len.min((rn.hi - rn.lo) / 2);
            let samples: Vec<DVec2> = (ri.lo + lp.n() - before..=ri.hi + lp.n() + after)
                .map(|k| lp.pt(k))
                .collect();
            if let Some(c) = fillet(&rp.curve, &ri.curve, &rn.curve, &samples, ft) {
                *curve = c;
            }
        }
    }
    // junctions[i]: between run i − 1 and run i.
    let junctions: Vec<Junction> = (0..q)
        .map(|i| {
            let p = (i + q - 1) % q;
            junction(&curves[p], &curves[i], lp.pt(lp.runs[i].lo), ft)
        })
        .collect();
    for i in 0..q {
        let run = lp.runs[i];
        let s = junctions[i].start_of_next();
        let e = junctions[(i + 1) % q].end_of_prev();
        match curves[i] {
            Curve::Line { .. } => {
                if (e - s).length() > 0.0 {
                    out.push(Element::segment(s, e));
                }
            }
            Curve::Circle { c, r } => {
                let off = |p: DVec2| ((p - c).length() - r).abs() > 1e-9 * (1.0 + r);
                let (c, r) = if off(s) || off(e) {
                    circle_through(c, r, s, e, &lp.circle_samples(run.lo, run.hi, true))
                } else {
                    (c, r)
                };
                let expected = lp.sweep_about(c, run.lo, run.hi);
                let (ts, te) = ((s - c).y.atan2((s - c).x), (e - c).y.atan2((e - c).x));
                let ccw = expected >= 0.0;
                let sweep = if ccw {
                    (te - ts).rem_euclid(TAU)
                } else {
                    (ts - te).rem_euclid(TAU)
                };
                if (sweep - expected.abs()).abs() > PI {
                    if expected.abs() > sweep {
                        out.push(Element::circle(c, r));
                    } else if (e - s).length() > 0.0 {
                        out.push(Element::segment(s, e));
                    }
                } else if sweep > 0.0 {
                    let start = if ccw { ts } else { te };
                    out.push(Element::arc(c, r, start, start + sweep));
                }
            }
        }
        if let Junction::Gap(a, b) = junctions[(i + 1) % q] {
            if (b - a).length() > 0.0 {
                out.push(Element::segment(a, b));
            }
        }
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
