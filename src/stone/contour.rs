//! Marching squares on the column centres: the boundary of a set of columns as closed loops.
//!
//! The squares of the dual grid have column centres at their corners; a corner is *inside* or
//! not. Each square whose corners differ holds one or two pieces of boundary, from one of its
//! edges to another; every crossed edge belongs to exactly two squares, so the pieces chain into
//! closed loops. Where an edge's two centres differ, the boundary crosses it at a fraction `t`
//! from the inside centre that the caller chooses (½ for a step, the iso-level of a sloped
//! surface otherwise).
//!
//! - Loops run with the inside on their left: outer boundaries counter-clockwise, holes
//!   clockwise.
//! - A square with two diagonal inside corners (a saddle) keeps them apart, so loops follow
//!   4-connectivity of the inside, like the islands do.
//! - Columns outside the window count as outside, so a region reaching the edge of the stock is
//!   closed along it (at the stock's edge, midway to the next, missing, centre).
//! - The order is deterministic: loops start at their smallest edge key (row-major), and every
//!   loop starts at that edge.

use glam::DVec2;

use super::Grid;

/// A rectangle of columns: `x0 .. x0 + w` by `y0 .. y0 + h`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Window {
    pub x0: usize,
    pub y0: usize,
    pub w: usize,
    pub h: usize,
}

impl Window {
    /// The whole grid.
    pub fn all(grid: &Grid) -> Window {
        Window {
            x0: 0,
            y0: 0,
            w: grid.nx,
            h: grid.ny,
        }
    }
}

/// One piece of boundary inside one square, from the edge `from` to the edge `to`; `at` is the
/// point where it crosses `from`.
#[derive(Debug, Clone, Copy)]
struct Piece {
    from: u64,
    to: u64,
    at: DVec2,
}

/// The boundary of the inside columns of `win` as closed loops (see the module notes).
///
/// `inside(ix, iy)` is asked of columns in the window only. `crossing(a, b)` gives the fraction
/// in (0, 1) from the centre of inside column `a` towards the centre of its outside neighbour
/// `b` (grid coordinates, possibly off the grid by one) where the boundary crosses.
pub fn trace(
    grid: &Grid,
    win: Window,
    inside: impl Fn(usize, usize) -> bool,
    crossing: impl Fn((usize, usize), (i64, i64)) -> f64,
) -> Vec<Vec<DVec2>> {
    if win.w == 0 || win.h == 0 {
        return Vec::new();
    }
    // Padded coordinates: column (x0 + i − 1, y0 + j − 1) is (i, j), i in 0..w + 2.
    let pw = win.w + 2;
    let ph = win.h + 2;
    let key = |i: usize, j: usize, vertical: bool| ((j * pw + i) as u64) << 1 | vertical as u64;
    let cell = |i: usize, j: usize| -> (i64, i64) {
        (win.x0 as i64 + i as i64 - 1, win.y0 as i64 + j as i64 - 1)
    };
    let centre = |c: (i64, i64)| -> DVec2 {
        grid.origin + DVec2::new((c.0 as f64 + 0.5) * grid.res, (c.1 as f64 + 0.5) * grid.res)
    };
    // The point where the boundary crosses from inside padded cell p to outside padded cell q.
    let point = |p: (usize, usize), q: (usize, usize)| -> DVec2 {
        let (a, b) = (cell(p.0, p.1), cell(q.0, q.1));
        let t = crossing((a.0 as usize, a.1 as usize), b);
        let t = if t.is_finite() {
            t.clamp(0.0, 1.0)
        } else {
            0.5
        };
        let (ca, cb) = (centre(a), centre(b));
        ca + t * (cb - ca)
    };
    // Two rows of inside flags, padded: `below` is row j, `above` row j + 1.
    let row = |j: usize, buf: &mut Vec<bool>| {
        buf.clear();
        buf.resize(pw, false);
        if j == 0 || j > win.h {
            return;
        }
        let iy = win.y0 + j - 1;
        for (i, slot) in buf.iter_mut().enumerate().take(win.w + 1).skip(1) {
            *slot = inside(win.x0 + i - 1, iy);
        }
    };
    let mut below = Vec::with_capacity(pw);
    let mut above = Vec::with_capacity(pw);
    row(0, &mut below);
    let mut pieces: Vec<Piece> = Vec::new();
    for j in 0..ph - 1 {
        row(j + 1, &mut above);
        for i in 0..pw - 1 {
            // Corners counter-clockwise: BL, BR, TR, TL.
            let c = [below[i], below[i + 1], above[i + 1], above[i]];
            let case = c[0] as u8 | (c[1] as u8) << 1 | (c[2] as u8) << 2 | (c[3] as u8) << 3;
            if case == 0 || case == 15 {
                continue;
            }
            let corners = [(i, j), (i + 1, j), (i + 1, j + 1), (i, j + 1)];
            // Edge k runs from corner k to corner k + 1.
            let edge = |k: usize| match k {
                0 => key(i, j, false),
                1 => key(i + 1, j, true),
                2 => key(i, j + 1, false),
                _ => key(i, j, true),
            };
            let starts = (0..4).filter(|&k| c[k] && !c[(k + 1) % 4]);
            let ends: Vec<usize> = (0..4).filter(|&k| !c[k] && c[(k + 1) % 4]).collect();
            for s in starts {
                // A saddle pairs each start with the end just before it, cutting each inside
                // corner off on its own; otherwise there is a single end.
                let e = if ends.len() == 1 {
                    ends[0]
                } else {
                    (s + 3) % 4
                };
                pieces.push(Piece {
                    from: edge(s),
                    to: edge(e),
                    at: point(corners[s], corners[(s + 1) % 4]),
                });
            }
        }
        std::mem::swap(&mut below, &mut above);
    }
    chain(pieces)
}

/// Chain pieces into loops: each edge starts exactly one piece and ends exactly one.
fn chain(mut pieces: Vec<Piece>) -> Vec<Vec<DVec2>> {
    pieces.sort_unstable_by_key(|p| p.from);
    let mut used = vec![false; pieces.len()];
    let mut loops = Vec::new();
    for first in 0..pieces.len() {
        if used[first] {
            continue;
        }
        let mut lp = Vec::new();
        let mut k = first;
        loop {
            used[k] = true;
            lp.push(pieces[k].at);
            let to = pieces[k].to;
            match pieces.binary_search_by_key(&to, |p| p.from) {
                Ok(n) if !used[n] => k = n,
                _ => break,
            }
        }
        loops.push(lp);
    }
    loops
}

#[cfg(test)]
/// Twice the signed area of a closed polygon (positive counter-clockwise).
fn signed_area2(pts: &[DVec2]) -> f64 {
    let n = pts.len();
    let mut s = 0.0;
    for i in 0..n {
        let (a, b) = (pts[i], pts[(i + 1) % n]);
        s += a.x * b.y - b.x * a.y;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(nx: usize, ny: usize) -> Grid {
        Grid {
            origin: DVec2::ZERO,
            res: 1.0,
            nx,
            ny,
        }
    }

    #[test]
    fn one_column_is_a_diamond_through_the_edge_midpoints() {
        let g = grid(1, 1);
        let loops = trace(&g, Window::all(&g), |_, _| true, |_, _| 0.5);
        assert_eq!(loops.len(), 1);
        assert_eq!(loops[0].len(), 4);
        assert!(
            signed_area2(&loops[0]) > 0.0,
            "outer loops run counter-clockwise"
        );
        for p in &loops[0] {
            let d = (*p - DVec2::splat(0.5)).abs();
            assert!((d.x + d.y - 0.5).abs() < 1e-12, "{p}");
        }
    }

    #[test]
    fn a_ring_gives_an_outer_loop_and_a_clockwise_hole() {
        let g = grid(5, 5);
        let inside = |x: usize, y: usize| !(x == 2 && y == 2);
        let loops = trace(&g, Window::all(&g), inside, |_, _| 0.5);
        assert_eq!(loops.len(), 2);
        let areas: Vec<f64> = loops.iter().map(|l| signed_area2(l)).collect();
        assert!(areas.iter().any(|&a| a > 0.0) && areas.iter().any(|&a| a < 0.0));
    }

    #[test]
    fn diagonal_neighbours_stay_apart() {
        let g = grid(2, 2);
        let inside = |x: usize, y: usize| x == y;
        let loops = trace(&g, Window::all(&g), inside, |_, _| 0.5);
        assert_eq!(loops.len(), 2);
    }

    #[test]
    fn a_window_treats_the_columns_around_it_as_outside() {
        let g = grid(6, 6);
        let win = Window {
            x0: 2,
            y0: 2,
            w: 2,
            h: 2,
        };
        let loops = trace(&g, win, |_, _| true, |_, _| 0.5);
        assert_eq!(loops.len(), 1);
        let (lo, hi) = loops[0].iter().fold(
            (DVec2::splat(f64::INFINITY), DVec2::splat(f64::NEG_INFINITY)),
            |(lo, hi), p| (lo.min(*p), hi.max(*p)),
        );
        assert_eq!((lo, hi), (DVec2::splat(2.0), DVec2::splat(4.0)));
    }
}
