//! Weighted interval sets along one carrier: the maximal form of everything drawn on one line
//! (parameter `t` = distance along the line) or one circle (parameter = angle in [0, 2π]).
//!
//! Invariant of an [`IntervalSet`]: runs sorted by `lo`, pairwise disjoint, each longer than
//! the tolerance, and two neighbours of equal weight separated by more than the tolerance
//! (otherwise they would be one maximal run). The runs are private: a set is made only by
//! [`IntervalSet::from_raw`] and [`IntervalSet::combine`], which establish it (and check it in
//! debug builds).
//!
//! Weights are exact, not tolerant: the algebra never computes a weight, it only chooses one of
//! its operands' (sum the larger, product the smaller, difference `a`'s), so two runs have the
//! same weight exactly when they came from the same number, and [`same_weight`] compares bits.

/// One maximal run `[lo, hi]` with a weight.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Run {
    pub lo: f64,
    pub hi: f64,
    pub w: f64,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct IntervalSet {
    runs: Vec<Run>,
}

/// Whether two weights are one: exactly the same number (see the module's note on weights).
pub fn same_weight(a: f64, b: f64) -> bool {
    a.total_cmp(&b).is_eq()
}

/// How two weighted sets combine, point by point.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Op {
    /// Sum: present where either is, with the larger weight.
    Union,
    /// Product: present where both are, with the smaller weight.
    Intersect,
    /// Difference `a − b`: `a` where `b` is absent or lighter than `a`.
    Difference,
}

impl Op {
    pub(crate) fn weight(self, a: Option<f64>, b: Option<f64>) -> Option<f64> {
        match (self, a, b) {
            (Op::Union, Some(x), Some(y)) => Some(x.max(y)),
            (Op::Union, x, None) | (Op::Union, None, x) => x,
            (Op::Intersect, Some(x), Some(y)) => Some(x.min(y)),
            (Op::Intersect, _, _) => None,
            (Op::Difference, Some(x), Some(y)) => (y < x).then_some(x),
            (Op::Difference, x, None) => x,
            (Op::Difference, None, _) => None,
        }
    }
}

impl IntervalSet {
    pub fn is_empty(&self) -> bool {
        self.runs.is_empty()
    }

    /// The maximal runs, sorted.
    pub fn runs(&self) -> &[Run] {
        &self.runs
    }

    /// Whether the set is in maximal form at tolerance `eps` (the module's invariant).
    fn is_maximal(&self, eps: f64) -> bool {
        self.runs.iter().all(|r| r.hi - r.lo > eps)
            && self.runs.windows(2).all(|p| {
                p[1].lo >= p[0].hi && (!same_weight(p[0].w, p[1].w) || p[1].lo > p[0].hi + eps)
            })
    }

    fn checked(runs: Vec<Run>, eps: f64) -> IntervalSet {
        let set = IntervalSet { runs };
        debug_assert!(set.is_maximal(eps), "not maximal at {eps}: {:?}", set.runs);
        set
    }

    /// The maximal form of arbitrary runs (overlapping, unsorted, any weights).
    pub fn from_raw(mut runs: Vec<Run>, eps: f64) -> IntervalSet {
        runs.retain(|r| r.hi - r.lo > eps);
        if runs.is_empty() {
            return IntervalSet::default();
        }
        runs.sort_by(|a, b| a.lo.total_cmp(&b.lo).then(a.hi.total_cmp(&b.hi)));
        let w0 = runs[0].w;
        if runs.iter().all(|r| same_weight(r.w, w0)) {
            // The common case: one weight, a single sweep merges overlaps and touching ends.
            let mut out: Vec<Run> = Vec::with_capacity(runs.len().min(16));
            for r in runs {
                match out.last_mut() {
                    Some(last) if r.lo <= last.hi + eps => last.hi = last.hi.max(r.hi),
                    _ => out.push(r),
                }
            }
            return IntervalSet::checked(out, eps);
        }
        // Mixed weights: fold runs into the set one by one with the weighted union.
        let mut acc = IntervalSet::default();
        for r in runs {
            let single = IntervalSet { runs: vec![r] };
            acc = acc.combine(&single, Op::Union, eps);
        }
        acc
    }

    /// Combine two sets in maximal form into a third.
    pub fn combine(&self, other: &IntervalSet, op: Op, eps: f64) -> IntervalSet {
        // Fast paths that keep the common cases linear.
        match op {
            Op::Union if other.is_empty() => return self.clone(),
            Op::Union if self.is_empty() => return other.clone(),
            Op::Intersect if self.is_empty() || other.is_empty() => return IntervalSet::default(),
            Op::Difference if self.is_empty() || other.is_empty() => return self.clone(),
            _ => {}
        }
        let mut cuts: Vec<f64> = Vec::with_capacity(2 * (self.runs.len() + other.runs.len()));
        for r in self.runs.iter().chain(&other.runs) {
            cuts.push(r.lo);
            cuts.push(r.hi);
        }
        cuts.sort_by(f64::total_cmp);
        cuts.dedup();
        let (mut i, mut j) = (0usize, 0usize);
        let mut pieces: Vec<Run> = Vec::new();
        for w in cuts.windows(2) {
            let (lo, hi) = (w[0], w[1]);
            let mid = 0.5 * (lo + hi);
            while i < self.runs.len() && self.runs[i].hi <= mid {
                i += 1;
            }
            while j < other.runs.len() && other.runs[j].hi <= mid {
                j += 1;
            }
            let wa = self.runs.get(i).filter(|r| r.lo <= mid).map(|r| r.w);
            let wb = other.runs.get(j).filter(|r| r.lo <= mid).map(|r| r.w);
            if let Some(w) = op.weight(wa, wb) {
                match pieces.last_mut() {
                    Some(last) if same_weight(last.w, w) && lo <= last.hi + eps => last.hi = hi,
                    _ => pieces.push(Run { lo, hi, w }),
                }
            }
        }
        normalize_sorted(pieces, eps)
    }

    /// Whether every point of `self` lies in `other` with at least its weight.
    pub fn is_part_of(&self, other: &IntervalSet, eps: f64) -> bool {
        self.combine(other, Op::Difference, eps).is_empty()
    }
}

/// Re-establish the invariant for runs already sorted and disjoint: drop slivers no longer than
/// `eps` (what a difference of nearly equal runs leaves) and fuse equal-weight neighbours.
fn normalize_sorted(pieces: Vec<Run>, eps: f64) -> IntervalSet {
    let mut out: Vec<Run> = Vec::with_capacity(pieces.len());
    for r in pieces.into_iter().filter(|r| r.hi - r.lo > eps) {
        match out.last_mut() {
            Some(last) if same_weight(last.w, r.w) && r.lo <= last.hi + eps => {
                last.hi = last.hi.max(r.hi)
            }
            _ => out.push(r),
        }
    }
    IntervalSet::checked(out, eps)
}

#[cfg(test)]
mod tests {
    use super::*;

    const EPS: f64 = 1e-9;

    fn set(runs: &[(f64, f64)]) -> IntervalSet {
        IntervalSet::from_raw(
            runs.iter()
                .map(|&(lo, hi)| Run { lo, hi, w: 1.0 })
                .collect(),
            EPS,
        )
    }

    fn spans(s: &IntervalSet) -> Vec<(f64, f64)> {
        s.runs.iter().map(|r| (r.lo, r.hi)).collect()
    }

    #[test]
    fn embedded_run_is_absorbed() {
        assert_eq!(spans(&set(&[(0.0, 10.0), (2.0, 3.0)])), vec![(0.0, 10.0)]);
    }

    #[test]
    fn properly_embedded_with_shared_end() {
        assert_eq!(spans(&set(&[(0.0, 10.0), (0.0, 3.0)])), vec![(0.0, 10.0)]);
        assert_eq!(spans(&set(&[(0.0, 10.0), (7.0, 10.0)])), vec![(0.0, 10.0)]);
    }

    #[test]
    fn overlapping_runs_fuse() {
        assert_eq!(spans(&set(&[(0.0, 5.0), (3.0, 8.0)])), vec![(0.0, 8.0)]);
    }

    #[test]
    fn touching_end_to_end_fuse() {
        assert_eq!(spans(&set(&[(0.0, 5.0), (5.0, 8.0)])), vec![(0.0, 8.0)]);
        // Within tolerance counts as touching.
        assert_eq!(
            spans(&set(&[(0.0, 5.0), (5.0 + 1e-10, 8.0)])),
            vec![(0.0, 8.0)]
        );
    }

    #[test]
    fn disjoint_runs_stay_apart() {
        assert_eq!(
            spans(&set(&[(6.0, 8.0), (0.0, 5.0)])),
            vec![(0.0, 5.0), (6.0, 8.0)]
        );
    }

    #[test]
    fn difference_splits_and_drops_slivers() {
        let a = set(&[(0.0, 10.0)]);
        let b = set(&[(3.0, 4.0)]);
        assert_eq!(
            spans(&a.combine(&b, Op::Difference, EPS)),
            vec![(0.0, 3.0), (4.0, 10.0)]
        );
        let almost = set(&[(0.0, 10.0 - 1e-12)]);
        assert!(a.combine(&almost, Op::Difference, EPS).is_empty());
    }

    #[test]
    fn weights_max_on_sum_min_on_product() {
        let a = IntervalSet::from_raw(
            vec![Run {
                lo: 0.0,
                hi: 4.0,
                w: 1.0,
            }],
            EPS,
        );
        let b = IntervalSet::from_raw(
            vec![Run {
                lo: 2.0,
                hi: 6.0,
                w: 3.0,
            }],
            EPS,
        );
        let sum = a.combine(&b, Op::Union, EPS);
        assert_eq!(
            sum.runs,
            vec![
                Run {
                    lo: 0.0,
                    hi: 2.0,
                    w: 1.0
                },
                Run {
                    lo: 2.0,
                    hi: 6.0,
                    w: 3.0
                }
            ]
        );
        let prod = a.combine(&b, Op::Intersect, EPS);
        assert_eq!(
            prod.runs,
            vec![Run {
                lo: 2.0,
                hi: 4.0,
                w: 1.0
            }]
        );
        // A lighter run does not take away a heavier one.
        assert_eq!(a.combine(&b, Op::Difference, EPS).runs.len(), 1);
        assert_eq!(b.combine(&a, Op::Difference, EPS).runs, b.runs);
    }

    #[test]
    fn mixed_weights_from_raw() {
        let s = IntervalSet::from_raw(
            vec![
                Run {
                    lo: 0.0,
                    hi: 4.0,
                    w: 1.0,
                },
                Run {
                    lo: 2.0,
                    hi: 6.0,
                    w: 3.0,
                },
                Run {
                    lo: 5.0,
                    hi: 9.0,
                    w: 1.0,
                },
            ],
            EPS,
        );
        assert_eq!(
            s.runs,
            vec![
                Run {
                    lo: 0.0,
                    hi: 2.0,
                    w: 1.0
                },
                Run {
                    lo: 2.0,
                    hi: 6.0,
                    w: 3.0
                },
                Run {
                    lo: 6.0,
                    hi: 9.0,
                    w: 1.0
                }
            ]
        );
    }

    #[test]
    fn every_constructor_leaves_maximal_form() {
        let mixed: Vec<Run> = [
            (0.0, 4.0, 1.0),
            (3.0, 6.0, 2.0),
            (6.0, 9.0, 2.0),
            (9.0 + 1e-10, 12.0, 1.0),
            (20.0, 20.0 + 1e-10, 1.0),
        ]
        .iter()
        .map(|&(lo, hi, w)| Run { lo, hi, w })
        .collect();
        let a = IntervalSet::from_raw(mixed, EPS);
        assert!(a.is_maximal(EPS), "{:?}", a.runs());
        let b = set(&[(1.0, 2.0), (5.0, 10.0)]);
        for op in [Op::Union, Op::Intersect, Op::Difference] {
            for (x, y) in [(&a, &b), (&b, &a)] {
                let c = x.combine(y, op, EPS);
                assert!(c.is_maximal(EPS), "{op:?}: {:?}", c.runs());
            }
        }
        // And the check does reject what is not maximal.
        let touching = IntervalSet {
            runs: vec![
                Run {
                    lo: 0.0,
                    hi: 1.0,
                    w: 1.0,
                },
                Run {
                    lo: 1.0,
                    hi: 2.0,
                    w: 1.0,
                },
            ],
        };
        assert!(!touching.is_maximal(EPS));
    }
}
