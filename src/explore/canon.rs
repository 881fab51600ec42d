//! A canonical form of a shape up to a rule group: two shapes get the same key exactly when a
//! transformation of the group maps one onto the other (tested against matching the two
//! shapes in each other).
//!
//! The shape is put in each of a few standard frames — its registration points' centroid at
//! the origin; under similarity, their root-mean-square distance from it made 1; one of the
//! points farthest from the centroid on the positive x axis; mirrored too when the group has
//! reflections — and its elements are written in that frame with coordinates rounded to 1e-6,
//! sorted. The key is the least of those texts. The centroid, the distances and the farthest
//! points are the same for every image of the shape, so congruent shapes share the frames,
//! and a frame's text is the shape itself, so different shapes never share a text.
//!
//! A plane design (U22) is keyed by its boundary with its labels and weights, and its labelled
//! points: each layer of a region in maximal form is the even–odd fill of its boundary, so the
//! boundary says which region it is, and its image under a transformation is the image's.

use glam::DVec2;

use crate::eval::design::Design;
use crate::geom::Similarity;
use crate::rules::{Group, GroupKind};
use crate::shape::{transform_element, Element, Geometry, Shape};

/// Coordinates are rounded to this in the canonical frame (where the shape's size is about 1).
const GRID: f64 = 1e-6;
/// Points this close (relative) to the farthest distance are farthest too.
const FAR: f64 = 1e-9;

fn q(x: f64) -> i64 {
    let v = (x / GRID).round() as i64;
    if v == 0 {
        0
    } else {
        v
    }
}

fn qp(p: DVec2) -> (i64, i64) {
    (q(p.x), q(p.y))
}

/// The registration points the frames are built from: ends, centres, points.
fn points(elements: &[Element]) -> Vec<DVec2> {
    let mut out = Vec::new();
    for e in elements {
        match &e.geometry {
            Geometry::Point(p) => out.push(*p),
            Geometry::Segment { a, b } => out.extend([*a, *b]),
            Geometry::Circle { center, .. } => out.push(*center),
            Geometry::Arc {
                center,
                radius,
                start,
                end,
            } => {
                out.push(*center);
                out.push(*center + *radius * DVec2::new(start.cos(), start.sin()));
                out.push(*center + *radius * DVec2::new(end.cos(), end.sin()));
            }
        }
    }
    out
}

/// One element's text in a frame.
fn text(e: &Element) -> String {
    let g = match &e.geometry {
        Geometry::Point(p) => format!("P{:?}", qp(*p)),
        Geometry::Segment { a, b } => {
            let (a, b) = (qp(*a), qp(*b));
            let (a, b) = if a <= b { (a, b) } else { (b, a) };
            format!("L{a:?}{b:?}")
        }
        Geometry::Circle { center, radius } => format!("C{:?}{}", qp(*center), q(*radius)),
        Geometry::Arc {
            center,
            radius,
            start,
            end,
        } => {
            let s = *center + *radius * DVec2::new(start.cos(), start.sin());
            let t = *center + *radius * DVec2::new(end.cos(), end.sin());
            format!("A{:?}{}{:?}{:?}", qp(*center), q(*radius), qp(s), qp(t))
        }
    };
    let label = e.label.as_deref().unwrap_or("");
    if label.is_empty() && e.weight == crate::shape::DEFAULT_WEIGHT {
        g
    } else {
        format!("{g}[{label}|{}]", q(e.weight))
    }
}

/// The canonical key of `shape` under `group` (`None` for affine and linear groups, whose
/// images this form does not cover).
pub fn key(shape: &Shape, group: &Group) -> Option<String> {
    if matches!(group.kind, GroupKind::Affine | GroupKind::Linear) {
        return None;
    }
    let elements = shape.elements();
    let pts = points(&elements);
    if pts.is_empty() {
        return Some(String::new());
    }
    let c = pts.iter().copied().sum::<DVec2>() / pts.len() as f64;
    let rms =
        (pts.iter().map(|p| (*p - c).length_squared()).sum::<f64>() / pts.len() as f64).sqrt();
    let k = match group.kind {
        GroupKind::Similarity if rms > 0.0 => 1.0 / rms,
        _ => 1.0,
    };
    let far = pts.iter().map(|p| (*p - c).length()).fold(0.0, f64::max);
    let mut dirs: Vec<DVec2> = pts
        .iter()
        .filter(|p| far > 0.0 && (**p - c).length() >= far * (1.0 - FAR))
        .map(|p| (*p - c) / (*p - c).length())
        .collect();
    if dirs.is_empty() {
        dirs.push(DVec2::X);
    }
    let mut best: Option<String> = None;
    for u in dirs {
        for mirror in [false, true] {
            if mirror && !group.reflections {
                continue;
            }
            let mut t = Similarity::translate(-c)
                .then(&Similarity::rotate(-u.y.atan2(u.x), DVec2::ZERO))
                .then(&Similarity::scale(k, DVec2::ZERO));
            if mirror {
                t = t.then(&Similarity::reflect(DVec2::ZERO, DVec2::X));
            }
            let mut texts: Vec<String> = elements
                .iter()
                .map(|e| text(&transform_element(e, &t)))
                .collect();
            texts.sort();
            let s = texts.join(" ");
            if best.as_ref().is_none_or(|b| s < *b) {
                best = Some(s);
            }
        }
    }
    best
}

/// The canonical key of a design, lines or regions, under `group`.
pub fn design_key(d: &Design, group: &Group) -> Option<String> {
    match d {
        Design::Lines(s) => key(s, group),
        Design::Plane(r) => key(&r.boundary(), group).map(|k| format!("U22 {k}")),
    }
}
