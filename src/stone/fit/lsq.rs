//! Least-squares fits for the loop reader: segment moments for lines (exact for a polyline)
//! and the Kåsa circle polished by Gauss–Newton.

use super::*;

/// Weighted moments of a polyline (or points), for line fits that can be added up.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Moments {
    pub(super) w: f64,
    pub(super) sx: f64,
    pub(super) sy: f64,
    pub(super) sxx: f64,
    pub(super) sxy: f64,
    pub(super) syy: f64,
}

impl Moments {
    /// Add the segment `a`–`b` as a uniform density along it.
    pub(super) fn add_segment(&mut self, a: DVec2, b: DVec2) {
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

    pub(super) fn add(&mut self, o: &Moments) {
        self.add_scaled(o, 1.0);
    }

    pub(super) fn add_scaled(&mut self, o: &Moments, k: f64) {
        self.w += k * o.w;
        self.sx += k * o.sx;
        self.sy += k * o.sy;
        self.sxx += k * o.sxx;
        self.sxy += k * o.sxy;
        self.syy += k * o.syy;
    }

    /// The same moments about an origin `o` lower (moments of `p` → moments of `p + o`).
    pub(super) fn shifted(&self, o: DVec2) -> Moments {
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
    pub(super) fn line_residual(&self) -> f64 {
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
    pub(super) fn line(&self) -> Option<Curve> {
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

/// Solve a 3 × 3 system by Gaussian elimination with partial pivoting.
pub(super) fn solve3(mut a: [[f64; 3]; 3], mut b: [f64; 3]) -> Option<[f64; 3]> {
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
pub(super) struct Kasa {
    pub(super) o: DVec2,
    pub(super) m: [[f64; 3]; 3],
    pub(super) rhs: [f64; 3],
}

impl Kasa {
    pub(super) fn new(o: DVec2) -> Kasa {
        Kasa {
            o,
            m: [[0.0; 3]; 3],
            rhs: [0.0; 3],
        }
    }

    pub(super) fn add(&mut self, p: DVec2) {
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

    pub(super) fn solve(&self) -> Option<(DVec2, f64)> {
        let [dd, ee, ff] = solve3(self.m, self.rhs)?;
        let c = DVec2::new(-0.5 * dd, -0.5 * ee);
        let r2 = c.length_squared() - ff;
        positive(r2).then(|| (c + self.o, r2.sqrt()))
    }
}

/// Least-squares circle through weighted points: Kåsa's algebraic fit, then Gauss–Newton on
/// the geometric distances.
pub(super) fn fit_circle(samples: &[(DVec2, f64)]) -> Option<(DVec2, f64)> {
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
