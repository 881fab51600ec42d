//! Roots of polynomials, in the manner of kurbo's `solve_quadratic`: the coefficients are scaled
//! by the leading one, every intermediate is checked for finiteness, and the two roots are taken
//! without cancellation (one from the sum of like-signed terms, the other from the product).

/// The real roots of `c0 + c1·x + c2·x² = 0`, sorted, at most two. A leading coefficient too
/// small to divide by leaves the linear equation; `0 = 0` gives the single root 0.
pub fn solve_quadratic(c0: f64, c1: f64, c2: f64) -> Roots {
    let sc0 = c0 / c2;
    let sc1 = c1 / c2;
    if !sc0.is_finite() || !sc1.is_finite() {
        let root = -c0 / c1;
        return if root.is_finite() {
            Roots::one(root)
        } else if c0 == 0.0 && c1 == 0.0 {
            Roots::one(0.0)
        } else {
            Roots::NONE
        };
    }
    let arg = sc1 * sc1 - 4.0 * sc0;
    let root1 = if !arg.is_finite() {
        // sc1² overflowed: one root of x² + sc1·x ≈ 0, the other from the product sc0.
        -sc1
    } else if arg < 0.0 {
        return Roots::NONE;
    } else if arg == 0.0 {
        return Roots::one(-0.5 * sc1);
    } else {
        -0.5 * (sc1 + arg.sqrt().copysign(sc1))
    };
    let root2 = sc0 / root1;
    if root2.is_finite() {
        Roots {
            n: 2,
            r: [root1.min(root2), root1.max(root2)],
        }
    } else {
        Roots::one(root1)
    }
}

/// At most two real roots, in ascending order.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Roots {
    n: usize,
    r: [f64; 2],
}

impl Roots {
    pub const NONE: Roots = Roots { n: 0, r: [0.0; 2] };

    fn one(x: f64) -> Roots {
        Roots { n: 1, r: [x, 0.0] }
    }

    pub fn as_slice(&self) -> &[f64] {
        &self.r[..self.n]
    }

    /// The largest root, if any.
    pub fn largest(&self) -> Option<f64> {
        self.as_slice().last().copied()
    }

    /// The smallest root, if any.
    pub fn smallest(&self) -> Option<f64> {
        self.as_slice().first().copied()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(got: Roots, want: &[f64]) -> bool {
        got.as_slice().len() == want.len()
            && got
                .as_slice()
                .iter()
                .zip(want)
                .all(|(a, b)| (a - b).abs() < 1e-12)
    }

    #[test]
    fn two_roots_sorted() {
        // (x − 1)(x − 3) = x² − 4x + 3
        assert!(close(solve_quadratic(3.0, -4.0, 1.0), &[1.0, 3.0]));
        // −2(x + 1)(x − 2) = −2x² + 2x + 4
        assert!(close(solve_quadratic(4.0, 2.0, -2.0), &[-1.0, 2.0]));
    }

    #[test]
    fn no_cancellation_for_a_small_root() {
        // x² − 1e8 x + 1: roots ≈ 1e-8 and 1e8; the textbook formula loses the small one.
        let r = solve_quadratic(1.0, -1e8, 1.0);
        let small = r.smallest().unwrap();
        assert!((small - 1e-8).abs() < 1e-20, "{small}");
    }

    #[test]
    fn degenerate_and_complex_cases() {
        assert_eq!(solve_quadratic(2.0, 4.0, 0.0).as_slice(), &[-0.5]);
        assert_eq!(solve_quadratic(0.0, 0.0, 0.0).as_slice(), &[0.0]);
        assert_eq!(solve_quadratic(1.0, 0.0, 0.0).as_slice(), &[] as &[f64]);
        assert_eq!(solve_quadratic(1.0, 0.0, 1.0).as_slice(), &[] as &[f64]);
        assert_eq!(solve_quadratic(1.0, 2.0, 1.0).as_slice(), &[-1.0]);
        // A vanishing leading coefficient: the linear root, and the far one, both finite.
        let r = solve_quadratic(-1.0, 1.0, 1e-300);
        assert!((r.largest().unwrap() - 1.0).abs() < 1e-12);
        assert!(r.as_slice().iter().all(|x| x.is_finite()));
    }
}
