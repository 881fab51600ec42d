//! Definition rules (thesis §4.2): the planar parts of a layout to carve — the faces of its
//! arrangement, chosen by number of sides, by area, or by a point inside.

use cavalier_contours::polyline::PlineSource;
use glam::DVec2;

use super::{opt, req, Args, Builtin, Ty, DEGENERATE, RANGE};
use crate::diag::Diagnostic;
use crate::eval::interp::Interp;
use crate::eval::value::{Number, Value};
use crate::making::{paths, planes};
use crate::shape::arrangement::{faces, Face};
use crate::shape::region::Region;
use crate::shape::Shape;
use std::cell::RefCell;
use std::rc::Rc;
use std::sync::Arc;

type R = Result<Value, Diagnostic>;

/// A shape with the faces of its arrangement.
type FacesOf = (Arc<Shape>, Rc<Vec<Face>>);

thread_local! {
    /// The faces of the shape last asked about. A program that looks up the face at many points
    /// of one shape (`for p in centres { face_at(band, p) }`) builds its arrangement once, not
    /// once a point. Keyed by the shape's allocation, which the entry keeps alive, so a key is
    /// never a freed shape's address reused.
    static LAST_FACES: RefCell<Option<FacesOf>> = const { RefCell::new(None) };
}

fn face_list(a: &Args) -> Result<Rc<Vec<Face>>, Diagnostic> {
    let s = a.shape(0)?;
    if s.lines().is_empty() && s.circles().is_empty() {
        return Err(a.error(0, DEGENERATE, "a shape without lines or arcs has no faces"));
    }
    let cached = LAST_FACES.with(|c| {
        c.borrow()
            .as_ref()
            .filter(|(shape, _)| Arc::ptr_eq(shape, &s))
            .map(|(_, f)| f.clone())
    });
    if let Some(f) = cached {
        return Ok(f);
    }
    let f = Rc::new(faces(&s));
    LAST_FACES.with(|c| *c.borrow_mut() = Some((s, f.clone())));
    Ok(f)
}

/// The faces of a U12 shape's arrangement, largest first, with a number of sides (corners) or
/// an area in a range when asked.
fn chosen_faces(a: &Args) -> Result<Vec<Face>, Diagnostic> {
    let all = face_list(a)?;
    let sides = if a.has(1) {
        Some(a.int_in(1, 1, 100_000)? as usize)
    } else {
        None
    };
    let min = if a.has(2) {
        a.number_as(2, crate::eval::Dim { len: 2, ang: 0 })
            .or_else(|_| a.scalar(2))?
    } else {
        0.0
    };
    let max = if a.has(3) {
        a.number_as(3, crate::eval::Dim { len: 2, ang: 0 })
            .or_else(|_| a.scalar(3))?
    } else {
        f64::INFINITY
    };
    if min > max {
        return Err(a.error(2, RANGE, "`min_area` is larger than `max_area`"));
    }
    Ok(all
        .iter()
        .filter(|f| sides.is_none_or(|n| f.sides == n) && f.area >= min && f.area <= max)
        .cloned()
        .collect())
}

/// A face as a region: the fill of its loop less the faces nested inside it (the arrangement's
/// faces are loops, so a square round a smaller one is a face of its own and the ring's hole
/// is the smaller face).
fn face_region(f: &Face, all: &[Face]) -> Value {
    let fill = |g: &Face| Region::even_odd(&g.boundary, None, crate::shape::DEFAULT_WEIGHT);
    let outer = fill(f);
    let nested = all
        .iter()
        .filter(|g| {
            let (gb, fb) = (g.boundary.bounds(), f.boundary.bounds());
            g.area < f.area && gb.lo.cmpge(fb.lo).all() && gb.hi.cmple(fb.hi).all()
        })
        .map(fill)
        .filter(|g| g.label_point().is_some_and(|p| outer.contains(p)))
        .fold(Region::empty(), |acc, g| acc.sum(&g));
    Value::Region(Arc::new(outer.difference(&nested)))
}

/// `faces(shape, sides, min_area, max_area)`: the bounded regions the shape's lines and arcs
/// divide the plane into, as closed boundaries, largest first; optionally only those with a
/// number of sides (corners) or an area in a range.
fn faces_fn(_: &mut Interp, a: &Args) -> R {
    if let Some(Value::Region(r)) = a.value(0) {
        return region_parts(a, r);
    }
    Ok(Value::list(
        chosen_faces(a)?
            .into_iter()
            .map(|f| Value::shape(f.boundary))
            .collect(),
    ))
}

/// `face_regions(shape, sides, min_area, max_area)`: the faces `faces` chooses, as regions
/// (U22); of a region, its connected parts, as `faces` gives them.
fn face_regions(_: &mut Interp, a: &Args) -> R {
    if let Some(Value::Region(r)) = a.value(0) {
        return region_parts(a, r);
    }
    let all = face_list(a)?;
    Ok(Value::list(
        chosen_faces(a)?
            .iter()
            .map(|f| face_region(f, &all))
            .collect(),
    ))
}

/// `regions_at(shape, points)`: for each point, the smallest face of the arrangement holding
/// it, as a region.
fn regions_at(_: &mut Interp, a: &Args) -> R {
    let all = face_list(a)?;
    let points: Vec<DVec2> = match a.value(1) {
        Some(Value::List(_)) => a.points(1)?,
        _ => a.shape(1)?.points().iter().map(|p| p.pos).collect(),
    };
    let mut out = Vec::with_capacity(points.len());
    for p in points {
        let face = all
            .iter()
            .filter(|f| inside(p, f))
            .min_by(|x, y| x.area.total_cmp(&y.area))
            .ok_or_else(|| {
                a.error(
                    1,
                    DEGENERATE,
                    format!("no face of the shape holds the point ({}, {})", p.x, p.y),
                )
            })?;
        out.push(face_region(face, &all));
    }
    Ok(Value::list(out))
}

/// `faces(region, ...)`: a region's connected parts (each with its holes), largest first,
/// filtered as faces are: `sides` counts boundary elements.
fn region_parts(a: &Args, r: &Region) -> R {
    let sides = if a.has(1) {
        Some(a.int_in(1, 1, 100_000)? as usize)
    } else {
        None
    };
    let area_arg = |i: usize, or: f64| {
        if a.has(i) {
            a.number_as(i, crate::eval::Dim { len: 2, ang: 0 })
                .or_else(|_| a.scalar(i))
        } else {
            Ok(or)
        }
    };
    let (min, max) = (area_arg(2, 0.0)?, area_arg(3, f64::INFINITY)?);
    Ok(Value::list(
        r.parts()
            .into_iter()
            .filter(|p| {
                let area = p.area();
                sides.is_none_or(|n| p.boundary().element_count() == n)
                    && area >= min
                    && area <= max
            })
            .map(|p| Value::Region(Arc::new(p)))
            .collect(),
    ))
}

fn inside(p: DVec2, f: &Face) -> bool {
    holds(&f.boundary, p)
}

/// `face_at(shape, point)`: the smallest face of the arrangement that holds the point.
fn face_at(_: &mut Interp, a: &Args) -> R {
    if let Some(Value::Region(r)) = a.value(0) {
        let p = a.point(1)?;
        return r
            .parts()
            .into_iter()
            .find(|part| part.contains(p))
            .map(|part| Value::Region(Arc::new(part)))
            .ok_or_else(|| {
                a.error(
                    1,
                    DEGENERATE,
                    format!("no part of the region holds the point ({}, {})", p.x, p.y),
                )
            });
    }
    let all = face_list(a)?;
    let p = a.point(1)?;
    all.iter()
        .filter(|f| inside(p, f))
        .min_by(|x, y| x.area.total_cmp(&y.area))
        .map(|f| Value::shape(f.boundary.clone()))
        .ok_or_else(|| {
            a.error(
                1,
                DEGENERATE,
                format!("no face of the shape holds the point ({}, {})", p.x, p.y),
            )
        })
}

/// `inset(shape, distance)`: the closed loops of a shape moved inward by the distance (negative:
/// outward) — the boundary that an engraving at that distance leaves round a part. Loops that
/// vanish are dropped.
fn inset(_: &mut Interp, a: &Args) -> R {
    let d = a.length(1)?;
    if !d.is_finite() {
        return Err(a.error(1, RANGE, "`distance` must be a finite length"));
    }
    if let Some(Value::Region(r)) = a.value(0) {
        // Each part inset with its holes; parts that grow into each other fuse.
        let grown = planes::parts(r)
            .iter()
            .map(|p| planes::region_of(&p.offset(d)))
            .fold(Region::empty(), |acc, p| acc.sum(&p));
        return Ok(Value::Region(Arc::new(grown)));
    }
    let s = a.shape(0)?;
    let mut elements = Vec::new();
    let mut loops = 0;
    for c in paths::chains(&s).into_iter().filter(|c| c.is_closed()) {
        loops += 1;
        for r in paths::offset(&paths::counter_clockwise(&c), d) {
            elements.extend(paths::elements(&r));
        }
    }
    if loops == 0 {
        return Err(a.error(
            0,
            DEGENERATE,
            "`inset` needs closed loops: there is none in this shape",
        ));
    }
    Ok(Value::shape(crate::shape::Shape::from_elements(elements)))
}

/// Whether the region the shape's closed chains bound holds the point: an odd number of them
/// go round it, so a point in a hole of a part (an island round a pocket) is not in the part.
fn holds(s: &crate::shape::Shape, p: DVec2) -> bool {
    let q = cavalier_contours::core::math::Vector2::new(p.x, p.y);
    paths::chains(s)
        .iter()
        .filter(|c| c.is_closed() && c.winding_number(q) != 0)
        .count()
        % 2
        == 1
}

/// `enclosing(parts, points)`: the parts (closed boundaries) that hold at least one of the
/// points, in their order — a definition rule by a point inside, for parts read from a layout
/// or from a carved stone.
fn enclosing(_: &mut Interp, a: &Args) -> R {
    let parts = a.list(0)?;
    let points: Vec<DVec2> = match a.value(1) {
        Some(Value::List(_)) => a.points(1)?,
        _ => a.shape(1)?.points().iter().map(|p| p.pos).collect(),
    };
    let mut out = Vec::new();
    for (k, v) in parts.iter().enumerate() {
        if let Value::Region(r) = v {
            if points.iter().any(|&p| r.contains(p)) {
                out.push(v.clone());
            }
            continue;
        }
        let Some(s) = super::to_shape(v) else {
            return Err(a.error(
                0,
                super::TYPE,
                format!("`parts` holds shapes, found {} at {}", v.type_name(), k),
            ));
        };
        if points.iter().any(|&p| holds(&s, p)) {
            out.push(v.clone());
        }
    }
    Ok(Value::list(out))
}

/// `area(shape)`: the area enclosed by the closed chains of a shape.
fn area(_: &mut Interp, a: &Args) -> R {
    if let Some(Value::Region(r)) = a.value(0) {
        return Ok(super::regions::area_value(r.area()));
    }
    let s = a.shape(0)?;
    let total: f64 = paths::chains(&s)
        .iter()
        .filter(|c| c.is_closed())
        .map(|c| c.area().abs())
        .sum();
    Ok(Value::Num(Number {
        v: total,
        dim: crate::eval::Dim { len: 2, ang: 0 },
    }))
}

pub static BUILTINS: &[Builtin] = &[
    Builtin { name: "faces", params: &[req("shape", Ty::Shape), opt("sides", Ty::Number), opt("min_area", Ty::Number), opt("max_area", Ty::Number)], variadic: false, ret: Ty::List, doc: "definition rule: the bounded regions of the shape's arrangement as closed boundaries, largest first; filter by sides or area (mm²); of a region (U22), its connected parts as regions", run: faces_fn },
    Builtin { name: "face_regions", params: &[req("shape", Ty::Shape), opt("sides", Ty::Number), opt("min_area", Ty::Number), opt("max_area", Ty::Number)], variadic: false, ret: Ty::List, doc: "definition rule: the faces `faces` chooses, as regions (U22), holes kept; `boundary` gives each one's closed boundary back", run: face_regions },
    Builtin { name: "regions_at", params: &[req("shape", Ty::Shape), req("points", Ty::Any)], variadic: false, ret: Ty::List, doc: "definition rule: for each point (a list, or a shape's points), the smallest face of the arrangement holding it, as a region (U22)", run: regions_at },
    Builtin { name: "face_at", params: &[req("shape", Ty::Shape), req("point", Ty::Point)], variadic: false, ret: Ty::Shape, doc: "definition rule: the smallest face of the arrangement holding the point; of a region, its part holding it", run: face_at },
    Builtin { name: "inset", params: &[req("shape", Ty::Shape), req("distance", Ty::Length)], variadic: false, ret: Ty::Shape, doc: "definition rule: the closed loops moved inward by a distance (negative: outward); vanished loops are dropped; a region is inset as a region, holes and all", run: inset },
    Builtin { name: "enclosing", params: &[req("parts", Ty::List), req("points", Ty::Any)], variadic: false, ret: Ty::List, doc: "definition rule: the parts (closed boundaries or regions) holding at least one of the points (a list, or a shape's points)", run: enclosing },
    Builtin { name: "area", params: &[req("shape", Ty::Any)], variadic: false, ret: Ty::Number, doc: "the area of a region (U22), or the area enclosed by a shape's closed chains (mm²)", run: area },
];
