//! Affine maps fixed by three points. They are held in [`Similarity`]'s `m` and `t`, which
//! apply any linear part; only the similarity-specific queries (scale factor, rotation angle)
//! lose their meaning for them.

use glam::{DMat2, DVec2};

use super::Similarity;

/// The affine map taking `a[i]` to `c[i]`; `None` when the `a` are collinear.
pub fn from_triples(a: [DVec2; 3], c: [DVec2; 3]) -> Option<Similarity> {
    let src = DMat2::from_cols(a[1] - a[0], a[2] - a[0]);
    let det = src.determinant();
    let size = (a[1] - a[0]).length() * (a[2] - a[0]).length();
    // NaN fails the comparison too.
    if det.abs().partial_cmp(&(1e-12 * size)) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let dst = DMat2::from_cols(c[1] - c[0], c[2] - c[0]);
    let m = dst * src.inverse();
    let t = c[0] - m * a[0];
    (m.is_finite() && t.is_finite()).then_some(Similarity { m, t })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn maps_the_three_points() {
        let a = [
            DVec2::new(0.0, 0.0),
            DVec2::new(1.0, 0.0),
            DVec2::new(0.0, 1.0),
        ];
        let c = [
            DVec2::new(2.0, 1.0),
            DVec2::new(5.0, 1.0),
            DVec2::new(3.0, 3.0),
        ];
        let t = from_triples(a, c).unwrap();
        for i in 0..3 {
            assert!((t.apply(a[i]) - c[i]).length() < 1e-12);
        }
        assert!(from_triples([a[0], a[1], DVec2::new(2.0, 0.0)], c).is_none());
    }
}
