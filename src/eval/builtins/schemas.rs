//! Primitives the seven transformation schemas of `stdlib/` are written with: parallel offsets
//! and extensions of lines (translation, extrusion), circles moved towards their centres,
//! clipping by a boundary (planar tessellation, subtraction by a region), arcs through points
//! (curving), and the symmetry of a shape.

use std::f64::consts::{PI, TAU};

use glam::DVec2;

use super::{opt, req, Args, Builtin, Ty, DEGENERATE, RANGE, TYPE};
use crate::diag::Diagnostic;
use crate::eval::interp::Interp;
use crate::eval::value::{Number, Value};
use crate::geom::{intersect, solve_quadratic, Similarity};
use crate::shape::{Element, Geometry, Shape};

type R = Result<Value, Diagnostic>;

fn side_of(a: &Args, i: usize) -> Result<&'static str, Diagnostic> {
    if !a.has(i) {
        return Ok("both");
    }
    let s = a.string(i)?;
    match s.as_ref() {
        "both" => Ok("both"),
        "left" => Ok("left"),
        "right" => Ok("right"),
        other => Err(a.error(
            i,
            RANGE,
            format!("`side` is \"both\", \"left\" or \"right\", found \"{other}\""),
        )),
    }
}

/// `offset(shape, distance, side)`: every segment moved parallel to itself by the distance, to
/// its left, right or both sides (the thesis's translation of lines, e.g. by a third of a
/// hexagon's edge); the segments themselves are not kept.
fn offset(_: &mut Interp, a: &Args) -> R {
    let s = a.shape(0)?;
    let d = a.length(1)?;
    if !(d.is_finite() && d > 0.0) {
        return Err(a.error(
            1,
            RANGE,
            format!(
                "`distance` must be greater than 0, found {}",
                Number::length(d)
            ),
        ));
    }
    let side = side_of(a, 2)?;
    let mut out = Vec::new();
    for e in s.elements() {
        match e.geometry {
            Geometry::Segment { a: p, b: q } => {
                let u = (q - p).normalize();
                let n = DVec2::new(-u.y, u.x) * d;
                let mut add = |v: DVec2| {
                    out.push(Element {
                        geometry: Geometry::Segment { a: p + v, b: q + v },
                        ..e.clone()
                    })
                };
                if side != "right" {
                    add(n);
                }
                if side != "left" {
                    add(-n);
                }
            }
            Geometry::Point(_) => out.push(e),
            _ => {
                return Err(a.error(
                    0,
                    TYPE,
                    "`offset` moves lines; for circles use `shrink` (towards their centres)",
                ))
            }
        }
    }
    Ok(Value::shape(Shape::from_elements(out)))
}

/// `shrink(shape, distance)`: every circle and arc moved towards its centre by the distance
/// (the thesis's translation of circles, which is also a scaling about each centre).
fn shrink(_: &mut Interp, a: &Args) -> R {
    let s = a.shape(0)?;
    let d = a.length(1)?;
    let mut out = Vec::new();
    for mut e in s.elements() {
        match &mut e.geometry {
            Geometry::Circle { radius, .. } | Geometry::Arc { radius, .. } => {
                let r = *radius - d;
                if !(r.is_finite() && r > 0.0) {
                    return Err(a.error(
                        1,
                        RANGE,
                        format!(
                            "moving a circle of radius {} by {} leaves nothing: the distance must be less than every radius",
                            Number::length(*radius),
                            Number::length(d)
                        ),
                    ));
                }
                *radius = r;
            }
            _ => {}
        }
        out.push(e);
    }
    Ok(Value::shape(Shape::from_elements(out)))
}

/// `extend(shape, by?, until?, ends?)`: segments lengthened at their ends ("both", "start",
/// "end") by a length, or until they meet the nearest line or circle of `until`.
fn extend(_: &mut Interp, a: &Args) -> R {
    let s = a.shape(0)?;
    let by = if a.has(1) { Some(a.length(1)?) } else { None };
    let until = if a.has(2) { Some(a.shape(2)?) } else { None };
    let ends = if a.has(3) {
        a.string(3)?.to_string()
    } else {
        "both".into()
    };
    if !matches!(ends.as_str(), "both" | "start" | "end") {
        return Err(a.error(
            3,
            RANGE,
            format!("`ends` is \"both\", \"start\" or \"end\", found \"{ends}\""),
        ));
    }
    if by.is_none() == until.is_none() {
        return Err(a.error(
            1,
            TYPE,
            "give `by` (a length) or `until` (a shape), one of them",
        ));
    }
    if let Some(b) = by {
        if !(b.is_finite() && b > 0.0) {
            return Err(a.error(
                1,
                RANGE,
                format!("`by` must be greater than 0, found {}", Number::length(b)),
            ));
        }
    }
    let tol = match &until {
        Some(u) => s.bounds().union(u.bounds()).tol(),
        None => s.tol(),
    };
    let mut out = Vec::new();
    for e in s.elements() {
        let Geometry::Segment { a: p, b: q } = e.geometry else {
            out.push(e);
            continue;
        };
        let u = (q - p).normalize();
        // How far to go beyond an end in direction `dir` from `from`.
        let reach = |from: DVec2, dir: DVec2| -> Option<f64> {
            if let Some(b) = by {
                return Some(b);
            }
            let target = until.as_ref()?;
            let mut best: Option<f64> = None;
            let mut consider = |pt: DVec2| {
                let t = (pt - from).dot(dir);
                if t > tol.eps && best.is_none_or(|b| t < b) {
                    best = Some(t);
                }
            };
            for el in target.elements() {
                match el.geometry {
                    Geometry::Segment { a: c, b: d } => {
                        let v = d - c;
                        let den = dir.perp_dot(v);
                        if den.abs() <= 1e-12 * v.length() {
                            continue;
                        }
                        let t = (c - from).perp_dot(v) / den;
                        let w = (c - from).perp_dot(dir) / den;
                        if (-1e-9..=1.0 + 1e-9).contains(&w) {
                            consider(from + t * dir);
                        }
                    }
                    Geometry::Circle { center, radius } | Geometry::Arc { center, radius, .. } => {
                        for pt in intersect::line_circle(from, dir, center, radius, &tol) {
                            if el.geometry.spans(pt, tol.eps) {
                                consider(pt);
                            }
                        }
                    }
                    Geometry::Point(_) => {}
                }
            }
            best
        };
        let start = if ends != "end" {
            reach(p, -u).unwrap_or(0.0)
        } else {
            0.0
        };
        let end = if ends != "start" {
            reach(q, u).unwrap_or(0.0)
        } else {
            0.0
        };
        out.push(Element {
            geometry: Geometry::Segment {
                a: p - start * u,
                b: q + end * u,
            },
            ..e
        });
    }
    Ok(Value::shape(Shape::from_elements(out)))
}

/// `clip(shape, boundary, keep)`: the parts of a shape inside (or outside) a closed boundary
/// of segments and arcs — for a tessellation kept within a stone's outline, or subtraction by a
/// region. Pieces are cut where the boundary crosses them and kept by their midpoints.
fn clip(_: &mut Interp, a: &Args) -> R {
    let s = a.shape(0)?;
    let boundary = a.shape(1)?;
    let keep_inside = if a.has(2) {
        match a.string(2)?.as_ref() {
            "inside" => true,
            "outside" => false,
            other => {
                return Err(a.error(
                    2,
                    RANGE,
                    format!("`keep` is \"inside\" or \"outside\", found \"{other}\""),
                ))
            }
        }
    } else {
        true
    };
    let edges: Vec<Element> = boundary
        .elements()
        .into_iter()
        .filter(|e| !matches!(e.geometry, Geometry::Point(_)))
        .collect();
    if edges.is_empty() {
        return Err(a.error(
            1,
            DEGENERATE,
            "the boundary has no lines or arcs to enclose anything",
        ));
    }
    Ok(Value::shape(crate::shape::clip::clip(
        &s,
        &edges,
        keep_inside,
    )))
}

/// The circle through three points, or `None` when they are on a line.
fn circumcircle(p: DVec2, q: DVec2, r: DVec2) -> Option<(DVec2, f64)> {
    let d = 2.0 * (q - p).perp_dot(r - p);
    if d.abs() <= 1e-12 * (q - p).length_squared().max((r - p).length_squared()) {
        return None;
    }
    let (b, c) = (q - p, r - p);
    let ux = (c.y * b.length_squared() - b.y * c.length_squared()) / d;
    let uy = (b.x * c.length_squared() - c.x * b.length_squared()) / d;
    let center = p + DVec2::new(ux, uy);
    Some((center, (p - center).length()))
}

/// The arc from `p` through `q` to `r`.
fn arc_element(p: DVec2, q: DVec2, r: DVec2) -> Option<Element> {
    let (c, rad) = circumcircle(p, q, r)?;
    let ang = |x: DVec2| (x - c).y.atan2((x - c).x);
    let (a0, a1, a2) = (ang(p), ang(q), ang(r));
    // Counter-clockwise from p: does it meet q before r?
    let ccw = |from: f64, to: f64| (to - from).rem_euclid(TAU);
    let (s, e) = if ccw(a0, a1) < ccw(a0, a2) {
        (a0, a0 + ccw(a0, a2))
    } else {
        (a2, a2 + ccw(a2, a0))
    };
    Some(Element::arc(c, rad, s, e))
}

fn arc_through(_: &mut Interp, a: &Args) -> R {
    let (p, q, r) = (a.point(0)?, a.point(1)?, a.point(2)?);
    match arc_element(p, q, r) {
        Some(e) => Ok(Value::shape(Shape::from_elements([e]))),
        None => Err(a.error(
            1,
            DEGENERATE,
            "the three points are on one line: no arc passes through them",
        )),
    }
}

/// The arc from `p` to `q` leaving `p` in direction `t`.
fn arc_with_tangent(p: DVec2, t: DVec2, q: DVec2) -> Option<Element> {
    let chord = q - p;
    let n = DVec2::new(-t.y, t.x);
    let den = 2.0 * n.dot(chord);
    if den.abs() <= 1e-12 * chord.length() {
        // Tangent along the chord: a straight piece.
        return Some(Element::segment(p, q));
    }
    let rad_signed = chord.length_squared() / den;
    let c = p + n * rad_signed;
    let r = rad_signed.abs();
    let ang = |x: DVec2| (x - c).y.atan2((x - c).x);
    let (a0, a1) = (ang(p), ang(q));
    Some(if rad_signed > 0.0 {
        // Centre to the left: the arc turns counter-clockwise from p to q.
        Element::arc(c, r, a0, a0 + (a1 - a0).rem_euclid(TAU))
    } else {
        Element::arc(c, r, a1, a1 + (a0 - a1).rem_euclid(TAU))
    })
}

/// Tangent-continuous arcs through points: a biarc between each pair of neighbours, with the
/// tangent at each point along the line from its previous to its next neighbour.
fn smooth_chain(pts: &[DVec2], closed: bool) -> Vec<Element> {
    let n = pts.len();
    let tangent = |i: usize| -> DVec2 {
        let (prev, next) = if closed {
            (pts[(i + n - 1) % n], pts[(i + 1) % n])
        } else if i == 0 {
            (pts[0], pts[1])
        } else if i == n - 1 {
            (pts[n - 2], pts[n - 1])
        } else {
            (pts[i - 1], pts[i + 1])
        };
        (next - prev).normalize()
    };
    let mut out = Vec::new();
    let pieces = if closed { n } else { n - 1 };
    for i in 0..pieces {
        let (p, q) = (pts[i], pts[(i + 1) % n]);
        let (t0, t1) = (tangent(i), tangent((i + 1) % n));
        // Biarc with the joint where the two arcs have equal tangent length d.
        let v = q - p;
        let tt = t0 + t1;
        let a_coef = 2.0 * (1.0 - t0.dot(t1));
        let b_coef = 2.0 * v.dot(tt);
        let c_coef = -v.length_squared();
        // The positive root (the roots' product c/a is negative); parallel tangents leave
        // the linear equation, and a degenerate pair the half chord.
        let d = solve_quadratic(c_coef, b_coef, a_coef)
            .largest()
            .unwrap_or(v.length() / 2.0);
        let joint = 0.5 * (p + d * t0 + q - d * t1);
        let tj = (q - d * t1 - (p + d * t0)).normalize_or_zero();
        if let Some(e) = arc_with_tangent(p, t0, joint) {
            out.push(e);
        }
        if tj != DVec2::ZERO {
            if let Some(e) = arc_with_tangent(joint, tj, q) {
                out.push(e);
            }
        }
    }
    out
}

/// `curve(points, closed, tangent, bulge)`: circular arcs through the points in order. With
/// `tangent: true` (default) the arcs join without corners (biarcs); otherwise each pair of
/// neighbours is joined by one arc bulging by `bulge` × its chord (outwards for a
/// counter-clockwise polygon when positive).
fn curve(_: &mut Interp, a: &Args) -> R {
    let pts = a.points(0)?;
    let closed = if a.has(1) { a.bool(1)? } else { true };
    let tangent = if a.has(2) { a.bool(2)? } else { true };
    let bulge = if a.has(3) { a.scalar(3)? } else { 0.25 };
    let need = if closed { 3 } else { 2 };
    if pts.len() < need {
        return Err(a.error(
            0,
            DEGENERATE,
            format!("a curve needs at least {need} points, found {}", pts.len()),
        ));
    }
    let n = pts.len();
    let els = if tangent && n >= 3 {
        smooth_chain(&pts, closed)
    } else {
        if !(bulge.is_finite() && bulge.abs() <= 0.5 && bulge != 0.0) {
            return Err(a.error(
                3,
                RANGE,
                format!(
                    "`bulge` is a fraction of the chord from -0.5 to 0.5, not 0; found {bulge}"
                ),
            ));
        }
        let pieces = if closed { n } else { n - 1 };
        (0..pieces)
            .filter_map(|i| {
                let (p, q) = (pts[i], pts[(i + 1) % n]);
                let v = q - p;
                // Outwards of a counter-clockwise polygon is to the right of each edge.
                let mid = 0.5 * (p + q) + DVec2::new(v.y, -v.x) * bulge;
                arc_element(p, mid, q)
            })
            .collect()
    };
    Ok(Value::shape(Shape::from_elements(els)))
}

/// The centre symmetry is measured about: given, or the centroid of the shape — elements
/// weighted by length at their midpoints (circles and arcs at their centres), which every
/// symmetry of the shape keeps in place.
fn center_of(a: &Args, s: &Shape, i: usize) -> Result<DVec2, Diagnostic> {
    if a.has(i) {
        return a.point(i);
    }
    let (mut sum, mut total) = (DVec2::ZERO, 0.0);
    let (mut psum, mut pcount) = (DVec2::ZERO, 0.0);
    for e in s.elements() {
        let (p, w) = match e.geometry {
            Geometry::Point(p) => {
                psum += p;
                pcount += 1.0;
                continue;
            }
            Geometry::Segment { a, b } => (0.5 * (a + b), (b - a).length()),
            Geometry::Circle { center, radius } => (center, TAU * radius),
            Geometry::Arc {
                center,
                radius,
                start,
                end,
            } => (center, (end - start) * radius),
        };
        sum += p * w;
        total += w;
    }
    if total > 0.0 {
        Ok(sum / total)
    } else if pcount > 0.0 {
        Ok(psum / pcount)
    } else {
        Err(a.error(0, DEGENERATE, "an empty shape has no symmetry to measure"))
    }
}

/// The order of rotational symmetry about `c`: the largest n with a turn of 360°/n mapping the
/// shape onto itself (1 when only the full turn does).
fn rotation_order(s: &Shape, c: DVec2) -> usize {
    // The farthest ends, centres and points from `c` must be permuted by any symmetry: only
    // orders that map that small set onto itself are worth the full test.
    let mut pts: Vec<DVec2> = Vec::new();
    for e in s.elements() {
        match e.geometry {
            Geometry::Point(p) => pts.push(p),
            Geometry::Segment { a, b } => pts.extend([a, b]),
            Geometry::Circle { center, .. } => pts.push(center),
            Geometry::Arc {
                center,
                radius,
                start,
                end,
            } => pts.extend([
                center,
                center + radius * DVec2::new(start.cos(), start.sin()),
                center + radius * DVec2::new(end.cos(), end.sin()),
            ]),
        }
    }
    let eps = s.tol().eps * 16.0;
    let far = pts.iter().map(|p| (*p - c).length()).fold(0.0f64, f64::max);
    let rim: Vec<DVec2> = pts
        .into_iter()
        .filter(|p| (*p - c).length() >= far - eps)
        .collect();
    let keeps_rim = |n: usize| {
        let t = Similarity::rotate(TAU / n as f64, c);
        rim.iter().all(|p| {
            let q = t.apply(*p);
            rim.iter().any(|r| (*r - q).length() <= eps)
        })
    };
    (2..=360usize)
        .rev()
        .filter(|&n| far > eps && keeps_rim(n))
        .find(|&n| {
            s.transform(&Similarity::rotate(TAU / n as f64, c))
                .same_as(s)
        })
        .unwrap_or(1)
}

/// The mirror lines through `c`, as angles in [0°, 180°).
fn mirror_angles(s: &Shape, c: DVec2) -> Vec<f64> {
    // Candidate axes: towards each element's end or midpoint and half-way between those.
    let mut dirs: Vec<f64> = Vec::new();
    for e in s.elements() {
        let pts: Vec<DVec2> = match e.geometry {
            Geometry::Point(p) => vec![p],
            Geometry::Segment { a, b } => vec![a, b, 0.5 * (a + b)],
            Geometry::Circle { center, .. } => vec![center],
            Geometry::Arc {
                center,
                radius,
                start,
                end,
            } => {
                let m = 0.5 * (start + end);
                vec![center, center + radius * DVec2::new(m.cos(), m.sin())]
            }
        };
        for p in pts {
            if (p - c).length() > s.tol().eps {
                dirs.push((p - c).y.atan2((p - c).x).rem_euclid(PI));
            }
        }
    }
    dirs.sort_by(f64::total_cmp);
    dirs.dedup_by(|x, y| (*x - *y).abs() < 1e-9);
    let mut candidates = dirs.clone();
    for w in dirs.windows(2) {
        candidates.push(0.5 * (w[0] + w[1]));
    }
    if let (Some(f), Some(l)) = (dirs.first(), dirs.last()) {
        candidates.push((0.5 * (f + l + PI)).rem_euclid(PI));
    }
    candidates.push(0.0);
    candidates.push(PI / 2.0);
    candidates.sort_by(f64::total_cmp);
    candidates.dedup_by(|x, y| (*x - *y).abs() < 1e-9);
    let mut found: Vec<f64> = Vec::new();
    for t in candidates {
        if found
            .iter()
            .any(|f| (f - t).abs() < 1e-6 || (PI - (f - t).abs()) < 1e-6)
        {
            continue;
        }
        let m = Similarity::reflect(c, DVec2::new(t.cos(), t.sin()));
        if s.transform(&m).same_as(s) {
            found.push(t);
        }
    }
    found
}

/// `symmetry(shape, center?)`: `[order, mirrors]` — the order of rotational symmetry and the
/// number of mirror lines about the centre (default: the middle of the shape's bounds).
fn symmetry(_: &mut Interp, a: &Args) -> R {
    let s = a.shape(0)?;
    let c = center_of(a, &s, 1)?;
    let order = rotation_order(&s, c);
    let mirrors = mirror_angles(&s, c).len();
    Ok(Value::list(vec![
        Value::Num(Number::scalar(order as f64)),
        Value::Num(Number::scalar(mirrors as f64)),
    ]))
}

fn mirrors(_: &mut Interp, a: &Args) -> R {
    let s = a.shape(0)?;
    let c = center_of(a, &s, 1)?;
    Ok(Value::list(
        mirror_angles(&s, c)
            .into_iter()
            .map(|t| Value::Num(Number::angle(t)))
            .collect(),
    ))
}

pub static BUILTINS: &[Builtin] = &[
    Builtin { name: "offset", params: &[req("shape", Ty::Shape), req("distance", Ty::Length), opt("side", Ty::Str)], variadic: false, ret: Ty::Shape, doc: "every segment moved parallel to itself by the distance: \"both\" sides (default), \"left\" or \"right\"", run: offset },
    Builtin { name: "shrink", params: &[req("shape", Ty::Shape), req("distance", Ty::Length)], variadic: false, ret: Ty::Shape, doc: "every circle and arc moved towards its centre by the distance (negative: away)", run: shrink },
    Builtin { name: "extend", params: &[req("shape", Ty::Shape), opt("by", Ty::Length), opt("until", Ty::Shape), opt("ends", Ty::Str)], variadic: false, ret: Ty::Shape, doc: "segments lengthened at \"both\" ends (or \"start\", \"end\") by a length, or until they meet `until`", run: extend },
    Builtin { name: "clip", params: &[req("shape", Ty::Shape), req("boundary", Ty::Shape), opt("keep", Ty::Str)], variadic: false, ret: Ty::Shape, doc: "the parts of a shape \"inside\" (default) or \"outside\" a closed boundary", run: clip },
    Builtin { name: "arc_through", params: &[req("a", Ty::Point), req("b", Ty::Point), req("c", Ty::Point)], variadic: false, ret: Ty::Shape, doc: "the arc from a through b to c", run: arc_through },
    Builtin { name: "curve", params: &[req("points", Ty::List), opt("closed", Ty::Bool), opt("tangent", Ty::Bool), opt("bulge", Ty::Number)], variadic: false, ret: Ty::Shape, doc: "circular arcs through the points, closed back to the first unless `closed: false`: tangent-continuous biarcs (default) or one arc per pair bulging by `bulge` × chord", run: curve },
    Builtin { name: "symmetry", params: &[req("shape", Ty::Shape), opt("center", Ty::Point)], variadic: false, ret: Ty::List, doc: "[order of rotation, number of mirror lines] about a centre (default the shape's centroid)", run: symmetry },
    Builtin { name: "mirrors", params: &[req("shape", Ty::Shape), opt("center", Ty::Point)], variadic: false, ret: Ty::List, doc: "the angles of the mirror lines through a centre, in [0°, 180°)", run: mirrors },
];
