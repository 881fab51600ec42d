//! Registration points: the points of a shape that every embedding preserves.
//!
//! If `t(A) ≤ C` then every carrier of `A` lies on a carrier of `C`, so `t` maps intersections
//! of `A`'s carriers to intersections of `C`'s carriers, centres of `A`'s circles to centres of
//! `C`'s, and labelled points to labelled points. Segment ends are *not* preserved — a segment
//! of `A` may sit in the middle of a longer one of `C` — which is why matching on registration
//! points finds emergent parts.

use std::collections::HashMap;
use std::hash::BuildHasherDefault;

use glam::DVec2;

use crate::geom::{intersect, Tol};
use crate::shape::{Label, Shape};

/// What kind of registration point a point is; a point may be several at once.
pub mod kind {
    pub const LINE_LINE: u8 = 1;
    pub const LINE_CIRCLE: u8 = 2;
    pub const CIRCLE_CIRCLE: u8 = 4;
    pub const CENTER: u8 = 8;
    pub const LABEL: u8 = 16;
}

#[derive(Debug, Clone)]
pub struct RegPoint {
    pub pos: DVec2,
    /// Bit set of [`kind`]s.
    pub kinds: u8,
    /// Labels of labelled points here, sorted.
    pub labels: Vec<Label>,
    /// Line carriers (indices into `Shape::lines()`) through this point.
    pub lines: Vec<usize>,
}

impl RegPoint {
    /// Whether a point of kind `self` (in a left side) may be mapped onto `other` (in a design).
    pub fn fits_into(&self, other: &RegPoint) -> bool {
        self.kinds & other.kinds == self.kinds
            && self.labels.iter().all(|l| other.labels.contains(l))
    }
}

/// The registration points of a shape, deduplicated within the tolerance and in canonical
/// order (see [`registration`]), with for each line carrier the indices of the points on it, sorted along
/// the carrier.
pub struct Registration {
    pub points: Vec<RegPoint>,
    pub on_line: Vec<Vec<usize>>,
}

struct Raw {
    pos: DVec2,
    kind: u8,
    label: Option<Label>,
    lines: [Option<usize>; 2],
}

/// The registration points of `shape`, in canonical order: columns of equal x (within the
/// tolerance) from left to right, each from bottom to top. The order depends on the positions
/// only up to the tolerance, so two builds of one maximal shape number their points alike.
pub fn registration(shape: &Shape, tol: &Tol) -> Registration {
    let mut points = cluster(raw_points(shape, tol), tol);
    attach_lines(&mut points, shape, tol);
    let on_line = points_on_lines(&points, shape);
    Registration { points, on_line }
}

/// Every intersection of carriers, every centre and every labelled point, before
/// deduplication.
fn raw_points(shape: &Shape, tol: &Tol) -> Vec<Raw> {
    let lines = shape.lines();
    let circles = shape.circles();
    let mut raw: Vec<Raw> = Vec::new();
    let plain = |pos, kind, lines| Raw {
        pos,
        kind,
        label: None,
        lines,
    };
    for i in 0..lines.len() {
        for j in i + 1..lines.len() {
            let (a, b) = (&lines[i], &lines[j]);
            if let Some(p) = intersect::line_line(a.base, a.dir, b.base, b.dir, tol) {
                raw.push(plain(p, kind::LINE_LINE, [Some(i), Some(j)]));
            }
        }
        for c in circles {
            for p in intersect::line_circle(lines[i].base, lines[i].dir, c.center, c.radius, tol) {
                raw.push(plain(p, kind::LINE_CIRCLE, [Some(i), None]));
            }
        }
    }
    for (i, c) in circles.iter().enumerate() {
        raw.push(plain(c.center, kind::CENTER, [None, None]));
        for d in &circles[i + 1..] {
            for p in intersect::circle_circle(c.center, c.radius, d.center, d.radius, tol) {
                raw.push(plain(p, kind::CIRCLE_CIRCLE, [None, None]));
            }
        }
    }
    for p in shape.points() {
        if p.label.is_some() {
            raw.push(Raw {
                pos: p.pos,
                kind: kind::LABEL,
                label: p.label.clone(),
                lines: [None, None],
            });
        }
    }
    raw
}

/// Deduplicate within the tolerance: sort by x, cut into columns where x jumps by more than
/// `eps`, then sort each column by y and merge runs closer than `eps`. The result stays in
/// that (column, y) order.
fn cluster(mut raw: Vec<Raw>, tol: &Tol) -> Vec<RegPoint> {
    raw.sort_by(|a, b| {
        a.pos
            .x
            .total_cmp(&b.pos.x)
            .then(a.pos.y.total_cmp(&b.pos.y))
    });
    let mut points: Vec<RegPoint> = Vec::new();
    let mut start = 0;
    while start < raw.len() {
        let mut end = start + 1;
        while end < raw.len() && raw[end].pos.x - raw[end - 1].pos.x <= tol.eps {
            end += 1;
        }
        let group = &mut raw[start..end];
        group.sort_by(|a, b| {
            a.pos
                .y
                .total_cmp(&b.pos.y)
                .then(a.pos.x.total_cmp(&b.pos.x))
        });
        let mut s = 0;
        while s < group.len() {
            let mut e = s + 1;
            while e < group.len() && group[e].pos.y - group[e - 1].pos.y <= tol.eps {
                e += 1;
            }
            let mut rp = RegPoint {
                pos: group[s].pos,
                kinds: 0,
                labels: Vec::new(),
                lines: Vec::new(),
            };
            for r in &group[s..e] {
                rp.kinds |= r.kind;
                if let Some(l) = &r.label {
                    rp.labels.push(l.clone());
                }
                rp.lines.extend(r.lines.iter().flatten());
            }
            rp.labels.sort();
            rp.labels.dedup();
            points.push(rp);
            s = e;
        }
        start = end;
    }
    points
}

/// Labelled points and centres that lie on a line carrier belong to it too.
fn attach_lines(points: &mut [RegPoint], shape: &Shape, tol: &Tol) {
    for rp in points {
        if rp.kinds & (kind::LABEL | kind::CENTER | kind::CIRCLE_CIRCLE) != 0 {
            for (i, l) in shape.lines().iter().enumerate() {
                let n = DVec2::new(-l.dir.y, l.dir.x);
                if (n.dot(rp.pos - l.base)).abs() <= tol.eps {
                    rp.lines.push(i);
                }
            }
        }
        rp.lines.sort_unstable();
        rp.lines.dedup();
    }
}

/// For each line carrier, the points on it, sorted along it.
fn points_on_lines(points: &[RegPoint], shape: &Shape) -> Vec<Vec<usize>> {
    let lines = shape.lines();
    let mut on_line: Vec<Vec<usize>> = vec![Vec::new(); lines.len()];
    for (k, rp) in points.iter().enumerate() {
        for &i in &rp.lines {
            on_line[i].push(k);
        }
    }
    for (i, v) in on_line.iter_mut().enumerate() {
        let d = lines[i].dir;
        v.sort_by(|&a, &b| points[a].pos.dot(d).total_cmp(&points[b].pos.dot(d)));
    }
    on_line
}

/// A fast hasher for small integer keys (grid cells); std's SipHash guards against hostile
/// keys, which cell coordinates are not, and costs most of a lookup.
#[derive(Default)]
pub struct CellHasher(u64);

impl std::hash::Hasher for CellHasher {
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }

    fn write_u64(&mut self, i: u64) {
        self.0 = (self.0.rotate_left(5) ^ i).wrapping_mul(0x517c_c1b7_2722_0a95);
    }

    fn write_i64(&mut self, i: i64) {
        self.write_u64(i as u64);
    }

    fn finish(&self) -> u64 {
        self.0
    }
}

/// A map keyed by integer grid cells, hashed with [`CellHasher`].
pub type CellMap<V> = HashMap<(i64, i64), V, BuildHasherDefault<CellHasher>>;

/// Finds the registration point at a position (within the tolerance) through a grid of cells
/// a few tolerances wide; the cells are integers, so no float is ever hashed.
pub struct PointLookup {
    cells: CellMap<Vec<u32>>,
    points: Vec<DVec2>,
    cell: f64,
    radius: f64,
}

impl PointLookup {
    pub fn new(reg: &Registration, tol: &Tol) -> PointLookup {
        let radius = tol.eps * 4.0;
        let cell = radius * 4.0;
        let mut cells: CellMap<Vec<u32>> = HashMap::default();
        for (i, p) in reg.points.iter().enumerate() {
            let key = (
                (p.pos.x / cell).floor() as i64,
                (p.pos.y / cell).floor() as i64,
            );
            cells.entry(key).or_default().push(i as u32);
        }
        PointLookup {
            cells,
            points: reg.points.iter().map(|p| p.pos).collect(),
            cell,
            radius,
        }
    }

    pub fn find(&self, p: DVec2) -> Option<u32> {
        let (gx, gy) = (p.x / self.cell, p.y / self.cell);
        let (cx, cy) = (gx.floor(), gy.floor());
        let r = self.radius / self.cell;
        // Neighbouring cells only when the point is near a cell's edge.
        let xs: &[i64] = match (gx - cx < r, cx + 1.0 - gx < r) {
            (true, _) => &[0, -1],
            (_, true) => &[0, 1],
            _ => &[0],
        };
        let ys: &[i64] = match (gy - cy < r, cy + 1.0 - gy < r) {
            (true, _) => &[0, -1],
            (_, true) => &[0, 1],
            _ => &[0],
        };
        let mut best: Option<(f64, u32)> = None;
        for &dx in xs {
            for &dy in ys {
                let Some(ids) = self.cells.get(&(cx as i64 + dx, cy as i64 + dy)) else {
                    continue;
                };
                for &i in ids {
                    let d = (self.points[i as usize] - p).length();
                    if d <= self.radius && best.is_none_or(|(bd, _)| d < bd) {
                        best = Some((d, i));
                    }
                }
            }
        }
        best.map(|(_, i)| i)
    }
}
