//! Matching plane shapes (U22): every transformation `t` of a group with `t(A) ≤ C` for a
//! region `A` with its marks (labelled points).
//!
//! For planes `t(A) ≤ C` is containment, so a region alone fits a larger one wherever it can
//! slide. What fixes a match is a *frame* of two registration points of `A` mapped onto
//! points of `C` of the same kind: labelled points onto labelled points with the label,
//! corners of a region's boundary (the ends of its maximal lines and arcs) onto corners of the
//! design's regions of the label, arc centres onto arc centres. Labelled points are preferred,
//! since a labelled point of `A` must land on one of `C` in every match; a frame that uses a
//! corner finds the matches where that corner lands on a corner of the design (a square of
//! a field of equal squares, not a small square anywhere inside a large one). Each candidate
//! is verified by the marks' part relation and by region containment (labels and weights as
//! the algebra has them), and the subshapes are the distinct images `t(A)`, compared as
//! regions — by geometry, not by transformation, as for lines.

use glam::DVec2;

use super::classes::Matches;
use super::group::{Group, Indeterminate};
use crate::geom::tol::Bounds;
use crate::geom::{Similarity, Tol};
use crate::shape::region::Region;
use crate::shape::{Geometry, Label};

/// What a registration point of a plane shape is.
#[derive(Debug, Clone, PartialEq)]
enum Kind {
    /// A labelled point, with its label.
    Mark(Label),
    /// A corner of a layer's boundary, with the layer's label.
    Corner(Option<Label>),
    /// The centre of an arc of a layer's boundary.
    Centre(Option<Label>),
}

impl Kind {
    fn rank(&self) -> u8 {
        match self {
            Kind::Mark(_) => 0,
            Kind::Corner(_) => 1,
            Kind::Centre(_) => 2,
        }
    }
}

#[derive(Debug, Clone)]
struct Point {
    pos: DVec2,
    kind: Kind,
}

/// The registration points of a plane shape, each kind deduplicated within the tolerance, in
/// canonical order: by kind, then by position.
fn points(r: &Region, tol: &Tol) -> Vec<Point> {
    let mut out: Vec<Point> = Vec::new();
    let mut add = |pos: DVec2, kind: Kind| {
        if !out
            .iter()
            .any(|p| p.kind == kind && tol.same_point(p.pos, pos))
        {
            out.push(Point { pos, kind });
        }
    };
    for p in r.marks().points() {
        if let Some(l) = &p.label {
            add(p.pos, Kind::Mark(l.clone()));
        }
    }
    for layer in r.layers() {
        for e in layer.boundary.elements() {
            let label = &layer.label;
            match e.geometry {
                Geometry::Segment { a, b } => {
                    add(a, Kind::Corner(label.clone()));
                    add(b, Kind::Corner(label.clone()));
                }
                Geometry::Arc {
                    center,
                    radius,
                    start,
                    end,
                } => {
                    let at = |t: f64| center + radius * DVec2::new(t.cos(), t.sin());
                    add(at(start), Kind::Corner(label.clone()));
                    add(at(end), Kind::Corner(label.clone()));
                    add(center, Kind::Centre(label.clone()));
                }
                Geometry::Circle { center, .. } => add(center, Kind::Centre(label.clone())),
                Geometry::Point(_) => {}
            }
        }
    }
    out.sort_by(|a, b| {
        (a.kind.rank())
            .cmp(&b.kind.rank())
            .then(a.pos.x.total_cmp(&b.pos.x))
            .then(a.pos.y.total_cmp(&b.pos.y))
    });
    out
}

/// The frame of `A`: its first registration point and the one farthest from it, labelled
/// points first (two labelled points need no corner).
fn frame(pts: &[Point], tol: &Tol) -> Option<(usize, usize)> {
    let first = pts.first()?;
    let marks = pts.iter().filter(|p| p.kind.rank() == 0).count();
    let pool = if marks >= 2 { marks } else { pts.len() };
    let (far, d) = pts[..pool]
        .iter()
        .enumerate()
        .map(|(i, p)| (i, (p.pos - first.pos).length()))
        .fold((0, 0.0), |best, x| if x.1 > best.1 { x } else { best });
    (d > 8.0 * tol.eps).then_some((0, far))
}

/// Check that a plane left side has finitely many matches of the kind this module finds.
pub fn check_plane_determinate(a: &Region, group: &Group) -> Result<(), Indeterminate> {
    if a.is_empty() {
        return Err(Indeterminate::Empty);
    }
    if group.kind.is_affine() {
        return Err(Indeterminate::PlaneGroup);
    }
    let tol = a.bounds().tol();
    frame(&points(a, &tol), &tol)
        .map(|_| ())
        .ok_or(Indeterminate::Plane)
}

/// A few points well inside `A`'s layers, whose images must be inside `C`: a cheap test
/// before the containment of regions.
fn probes(a: &Region) -> Vec<DVec2> {
    a.parts().iter().filter_map(|p| p.label_point()).collect()
}

/// Every transformation in `group` with `t(A) ≤ C`, in canonical order (by the design's
/// registration points the frame lands on), with the distinct subshape each gives.
pub fn find_plane_matches(a: &Region, c: &Region, group: &Group) -> Result<Matches, Indeterminate> {
    check_plane_determinate(a, group)?;
    let ta = a.bounds().tol();
    let tc = Tol {
        eps: c.bounds().union(a.bounds()).tol().eps,
    };
    let pa = points(a, &ta);
    let pc = points(c, &tc);
    let (f1, f2) = frame(&pa, &ta).ok_or(Indeterminate::Plane)?;
    let (a1, a2) = (pa[f1].pos, pa[f2].pos);
    let probes = probes(a);
    let reflections: &[bool] = if group.reflections {
        &[false, true]
    } else {
        &[false]
    };
    let fits = |i: usize, c: &Point| pa[i].kind == c.kind;
    let local = Local::new(c, &tc);
    let mut transforms: Vec<Similarity> = Vec::new();
    for p1 in pc.iter().filter(|p| fits(f1, p)) {
        for p2 in pc.iter().filter(|p| fits(f2, p)) {
            let k = (p2.pos - p1.pos).length() / (a2 - a1).length();
            if !group.allows_scale(k) || (p2.pos - p1.pos).length() <= 8.0 * tc.eps {
                continue;
            }
            for &refl in reflections {
                let Some(t) = Similarity::from_pairs(a1, a2, p1.pos, p2.pos, refl) else {
                    continue;
                };
                if probes.iter().all(|q| c.contains(t.apply(*q)))
                    && a.marks().transform(&t).is_part_of(c.marks())
                    && local.contains(&a.transform(&t))
                {
                    transforms.push(t);
                }
            }
        }
    }
    Ok(classes(a, transforms, &tc))
}

/// Containment in the design, decided against its connected parts near the image: a
/// connected region inside `C` lies inside one of `C`'s parts, so where one part's box holds
/// the image's, that part alone decides; otherwise (several overlap: layers of one label at
/// different weights) the whole design does.
struct Local<'c> {
    c: &'c Region,
    parts: Vec<(Region, Bounds)>,
    slack: f64,
}

impl<'c> Local<'c> {
    fn new(c: &'c Region, tol: &Tol) -> Local<'c> {
        let parts = c
            .unmarked()
            .parts()
            .into_iter()
            .map(|p| {
                let b = p.bounds();
                (p, b)
            })
            .collect();
        Local {
            c,
            parts,
            slack: 4.0 * tol.eps,
        }
    }

    /// Whether `image` (without its marks, checked apart) is part of the design.
    fn contains(&self, image: &Region) -> bool {
        let image = image.unmarked();
        let ib = image.bounds();
        let overlaps = |b: &Bounds| {
            ib.lo.x <= b.hi.x + self.slack
                && ib.hi.x >= b.lo.x - self.slack
                && ib.lo.y <= b.hi.y + self.slack
                && ib.hi.y >= b.lo.y - self.slack
        };
        let near: Vec<&Region> = self
            .parts
            .iter()
            .filter(|(_, b)| overlaps(b))
            .map(|(p, _)| p)
            .collect();
        if image.parts().len() == 1 {
            if near.iter().any(|p| image.is_part_of(p)) {
                return true;
            }
            if near.len() <= 1 {
                return false;
            }
        }
        image.is_part_of(&self.c.unmarked())
    }
}

/// Which transformations give one subshape: equal images of `A`'s registration points first
/// (cheap), then equal regions. Subshapes in order of their first transformation; members
/// in the order found.
fn classes(a: &Region, transforms: Vec<Similarity>, tol: &Tol) -> Matches {
    let pa = points(a, &a.bounds().tol());
    let key = |t: &Similarity| -> Vec<DVec2> { pa.iter().map(|p| t.apply(p.pos)).collect() };
    let same_points = |x: &[DVec2], y: &[DVec2]| {
        x.iter()
            .all(|p| y.iter().any(|q| (*p - *q).length() <= 4.0 * tol.eps))
    };
    let mut reps: Vec<(Vec<DVec2>, Region)> = Vec::new();
    let mut of: Vec<usize> = Vec::with_capacity(transforms.len());
    for t in &transforms {
        let (k, image) = (key(t), a.transform(t));
        let found = reps
            .iter()
            .position(|(rk, rr)| same_points(&k, rk) && same_points(rk, &k) && rr.same_as(&image));
        of.push(match found {
            Some(i) => i,
            None => {
                reps.push((k, image));
                reps.len() - 1
            }
        });
    }
    let mut order: Vec<usize> = (0..transforms.len()).collect();
    order.sort_by_key(|&i| of[i]);
    Matches {
        transforms: order.iter().map(|&i| transforms[i]).collect(),
        subshape_of: order.iter().map(|&i| of[i]).collect(),
        subshapes: reps.len(),
    }
}

/// `C' = (C − t(A)) + t(B)`: one application of a plane rule under `t`.
pub fn apply_plane_once(c: &Region, lhs: &Region, rhs: &Region, t: &Similarity) -> Region {
    c.difference(&lhs.transform(t)).sum(&rhs.transform(t))
}

/// All matches at once on the same `C`: `C − Σ t(A) + Σ t(B)`.
pub fn apply_plane_parallel(c: &Region, lhs: &Region, rhs: &Region, ts: &[Similarity]) -> Region {
    let removed = ts
        .iter()
        .fold(Region::empty(), |acc, t| acc.sum(&lhs.transform(t)));
    let added = ts
        .iter()
        .fold(Region::empty(), |acc, t| acc.sum(&rhs.transform(t)));
    c.difference(&removed).sum(&added)
}
