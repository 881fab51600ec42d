//! Golden-section search: the minimum of a unimodal function on an interval without
//! derivatives. The simulation uses it for ramps with V, bull and drill tools (a convex
//! function of the move's parameter), the section fitter for the radius of a fillet.

/// 1/φ: each step keeps this fraction of the bracket.
pub const INV_PHI: f64 = 0.618_033_988_749_894_9;

/// Where a search ended: the bracket `[a, b]` and the lower of the two values inside it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bracket {
    pub a: f64,
    pub b: f64,
    pub min: f64,
}

impl Bracket {
    /// The middle of the bracket: the minimiser, to within half its length.
    pub fn mid(&self) -> f64 {
        0.5 * (self.a + self.b)
    }
}

/// `iters` steps of golden-section search for the minimum of `f` on `[a, b]`. On a tie the
/// bracket keeps its left part.
pub fn golden_section(mut a: f64, mut b: f64, iters: usize, f: impl Fn(f64) -> f64) -> Bracket {
    let mut x1 = b - INV_PHI * (b - a);
    let mut x2 = a + INV_PHI * (b - a);
    let (mut f1, mut f2) = (f(x1), f(x2));
    for _ in 0..iters {
        if f1 <= f2 {
            b = x2;
            x2 = x1;
            f2 = f1;
            x1 = b - INV_PHI * (b - a);
            f1 = f(x1);
        } else {
            a = x1;
            x1 = x2;
            f1 = f2;
            x2 = a + INV_PHI * (b - a);
            f2 = f(x2);
        }
    }
    Bracket {
        a,
        b,
        min: f1.min(f2),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_minimum_of_a_parabola() {
        let r = golden_section(0.0, 1.0, 60, |t| (t - 0.3) * (t - 0.3));
        assert!((r.mid() - 0.3).abs() < 1e-9, "{r:?}");
        assert!(r.min < 1e-18, "{r:?}");
        assert!(r.b - r.a < 1e-12);
    }

    #[test]
    fn inv_phi_is_one_over_the_golden_ratio() {
        assert_eq!(INV_PHI, 0.5 * (5f64.sqrt() - 1.0));
    }
}
