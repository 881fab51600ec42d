//! Compass-and-straightedge constructions: points, segments, circles and arcs, intersections of
//! carriers, inscribed regular polygons, circular grids, and reading vertices and edges back.

use std::f64::consts::TAU;

use glam::DVec2;

use super::{opt, req, Args, Builtin, Ty, DEGENERATE, RANGE, TYPE};
use crate::diag::Diagnostic;
use crate::eval::interp::Interp;
use crate::eval::value::{Number, Value};
use crate::geom::intersect;
use crate::geom::tol::Bounds;
use crate::geom::Tol;
use crate::shape::{Element, Geometry, Shape};

type R = Result<Value, Diagnostic>;

fn shape(es: Vec<Element>) -> R {
    Ok(Value::shape(Shape::from_elements(es)))
}

/// The tolerance for a construction on these points.
fn tol_of(points: &[DVec2]) -> Tol {
    let mut b = Bounds::default();
    for p in points {
        b.add(*p, *p);
    }
    b.tol()
}

fn point(_: &mut Interp, a: &Args) -> R {
    Ok(Value::Point(DVec2::new(a.length(0)?, a.length(1)?)))
}

fn vector(_: &mut Interp, a: &Args) -> R {
    Ok(Value::Vector(DVec2::new(a.length(0)?, a.length(1)?)))
}

fn polar(_: &mut Interp, a: &Args) -> R {
    let c = a.point(0)?;
    let r = a.length(1)?;
    let t = a.angle(2)?;
    Ok(Value::Point(c + r * DVec2::new(t.cos(), t.sin())))
}

fn midpoint(_: &mut Interp, a: &Args) -> R {
    if a.has(1) {
        return Ok(Value::Point(0.5 * (a.point(0)? + a.point(1)?)));
    }
    let s = a.shape(0)?;
    match &s.elements()[..] {
        [Element {
            geometry: Geometry::Segment { a: p, b: q },
            ..
        }] => Ok(Value::Point(0.5 * (*p + *q))),
        _ => Err(a.error(
            0,
            TYPE,
            "`midpoint` takes two points, or a shape of one segment",
        )),
    }
}

fn distance(_: &mut Interp, a: &Args) -> R {
    Ok(Value::Num(Number::length(
        (a.point(1)? - a.point(0)?).length(),
    )))
}

/// A coordinate for a message: huge ones in exponent form (`1e300`, not 301 digits).
fn short(x: f64) -> String {
    if x.abs() >= 1e15 {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

fn distinct(a: &Args, i: usize, j: usize, what: &str) -> Result<(DVec2, DVec2), Diagnostic> {
    let (p, q) = (a.point(i)?, a.point(j)?);
    // Beyond about 1e150 the distance between the points overflows, and with it every
    // tolerance: say so, rather than that they coincide.
    if !(q - p).length().is_finite() {
        return Err(a
            .error(
                j,
                RANGE,
                format!(
                    "{what} from ({}, {}) to ({}, {}) is too long to measure",
                    short(p.x),
                    short(p.y),
                    short(q.x),
                    short(q.y)
                ),
            )
            .with_help("coordinates must stay below about 1e150 mm"));
    }
    if tol_of(&[p, q]).same_point(p, q) || p == q {
        return Err(a.error(
            j,
            DEGENERATE,
            format!(
                "{what} needs two different points, but both are ({}, {})",
                p.x, p.y
            ),
        ));
    }
    Ok((p, q))
}

fn segment(_: &mut Interp, a: &Args) -> R {
    let (p, q) = distinct(a, 0, 1, "a segment")?;
    shape(vec![Element::segment(p, q)])
}

/// `line(p, q, extend)`: the straightedge through two points, drawn from p to q and, when asked,
/// beyond them by `extend` on both sides.
fn line(_: &mut Interp, a: &Args) -> R {
    let (p, q) = distinct(a, 0, 1, "a line")?;
    let ext = if a.has(2) { a.length(2)? } else { 0.0 };
    if ext < 0.0 {
        return Err(a.error(2, RANGE, "`extend` must not be negative"));
    }
    let d = (q - p).normalize();
    shape(vec![Element::segment(p - ext * d, q + ext * d)])
}

fn chain(a: &Args, closed: bool) -> R {
    let pts = a.points(0)?;
    let need = if closed { 3 } else { 2 };
    if pts.len() < need {
        return Err(a.error(
            0,
            DEGENERATE,
            format!(
                "a {} needs at least {need} points, found {}",
                if closed { "polygon" } else { "polyline" },
                pts.len()
            ),
        ));
    }
    let tol = tol_of(&pts);
    let mut es = Vec::new();
    let n = pts.len();
    let edges = if closed { n } else { n - 1 };
    for i in 0..edges {
        let (p, q) = (pts[i], pts[(i + 1) % n]);
        if tol.same_point(p, q) {
            return Err(a.error(
                0,
                DEGENERATE,
                format!("points {i} and {} are the same point", (i + 1) % n),
            ));
        }
        es.push(Element::segment(p, q));
    }
    shape(es)
}

fn polyline(_: &mut Interp, a: &Args) -> R {
    chain(a, false)
}

fn polygon(_: &mut Interp, a: &Args) -> R {
    chain(a, true)
}

/// `circle(center, radius)` or `circle(center, through: p)`.
fn circle(_: &mut Interp, a: &Args) -> R {
    let c = a.point(0)?;
    let r = match (a.has(1), a.has(2)) {
        (true, false) => a.positive_length(1)?,
        (false, true) => {
            let p = a.point(2)?;
            let r = (p - c).length();
            if tol_of(&[p, c]).same_point(p, c) || r == 0.0 {
                return Err(a.error(
                    2,
                    DEGENERATE,
                    "the circle would have radius 0: `through` is its centre",
                ));
            }
            r
        }
        (true, true) => {
            return Err(a.error(2, TYPE, "give `radius` or `through`, not both"));
        }
        (false, false) => {
            return Err(Diagnostic::error(
                "mgr::eval::missing-argument",
                "`circle` needs a radius or a point to pass through",
            )
            .with_label(a.call, "in this call")
            .with_help("e.g. `circle(o, 20mm)` or `circle(o, through: p)`"));
        }
    };
    shape(vec![Element::circle(c, r)])
}

fn arc(_: &mut Interp, a: &Args) -> R {
    let c = a.point(0)?;
    let r = a.positive_length(1)?;
    let (s, e) = (a.angle(2)?, a.angle(3)?);
    // The end is brought above the start by whole turns: one turn at most by addition (as
    // before), any number at once by `rem_euclid` (a loop would never end for 1e30 deg).
    let d = e - s;
    let e = if d > 0.0 {
        e
    } else if d > -TAU {
        e + TAU
    } else {
        s + d.rem_euclid(TAU)
    };
    if !(e - s > 0.0 && e - s < TAU) {
        return shape(vec![Element::circle(c, r)]);
    }
    shape(vec![Element::arc(c, r, s, e)])
}

/// A carrier a construction can intersect.
#[derive(Clone, Copy)]
enum Carrier {
    Line(DVec2, DVec2),
    Circle(DVec2, f64),
}

fn carriers(s: &Shape) -> Vec<Carrier> {
    let mut out: Vec<Carrier> = s
        .lines()
        .iter()
        .map(|l| Carrier::Line(l.base, l.dir))
        .collect();
    out.extend(
        s.circles()
            .iter()
            .map(|c| Carrier::Circle(c.center, c.radius)),
    );
    out
}

fn meet(x: Carrier, y: Carrier, tol: &Tol) -> Result<Vec<DVec2>, &'static str> {
    Ok(match (x, y) {
        (Carrier::Line(p, d), Carrier::Line(q, e)) => match intersect::line_line(p, d, q, e, tol) {
            Some(pt) => vec![pt],
            None => return Err("the lines are parallel: they do not meet"),
        },
        (Carrier::Line(p, d), Carrier::Circle(c, r))
        | (Carrier::Circle(c, r), Carrier::Line(p, d)) => intersect::line_circle(p, d, c, r, tol),
        (Carrier::Circle(c, r), Carrier::Circle(k, s)) => {
            if tol.same_point(c, k) && (r - s).abs() <= tol.eps {
                return Err("these are the same circle: they meet everywhere");
            }
            intersect::circle_circle(c, r, k, s, tol)
        }
    })
}

fn sort_dedup(mut pts: Vec<DVec2>, tol: &Tol) -> Vec<DVec2> {
    pts.sort_by(|p, q| p.x.total_cmp(&q.x).then(p.y.total_cmp(&q.y)));
    let mut out: Vec<DVec2> = Vec::new();
    for p in pts {
        // `out` is sorted by x: only the points within eps of p's x can be p. (Scanning them
        // all made a million crossings take minutes.)
        let near = out
            .iter()
            .rev()
            .take_while(|q| q.x >= p.x - tol.eps)
            .any(|q| tol.same_point(p, *q));
        if !near {
            out.push(p);
        }
    }
    out
}

/// `intersect(a, b)`: where the carriers of `a` meet those of `b` — the lines extended, the
/// circles completed, as compass and straightedge do.
fn intersect_fn(i: &mut Interp, a: &Args) -> R {
    let (x, y) = (a.shape(0)?, a.shape(1)?);
    let tol = x.bounds().union(y.bounds()).tol();
    let (cx, cy) = (carriers(&x), carriers(&y));
    i.charge((cx.len() as u64).saturating_mul(cy.len() as u64), a.call)?;
    if cx.is_empty() || cy.is_empty() {
        let i = if cx.is_empty() { 0 } else { 1 };
        return Err(a.error(i, TYPE, "`intersect` needs shapes with lines or circles"));
    }
    let single = cx.len() == 1 && cy.len() == 1;
    let mut pts = Vec::new();
    for &p in &cx {
        for &q in &cy {
            match meet(p, q, &tol) {
                Ok(v) => pts.extend(v),
                Err(why) if single => return Err(a.error(1, DEGENERATE, why)),
                Err(_) => {}
            }
        }
    }
    // One carrier each: keep the documented order (along the line; left of the centres first).
    let pts = if single { pts } else { sort_dedup(pts, &tol) };
    Ok(Value::list(pts.into_iter().map(Value::Point).collect()))
}

/// `crossings(a, b)`: where the drawn elements of `a` and `b` actually meet.
fn crossings(i: &mut Interp, a: &Args) -> R {
    let (x, y) = (a.shape(0)?, a.shape(1)?);
    let tol = x.bounds().union(y.bounds()).tol();
    let (ex, ey) = (x.elements(), y.elements());
    // Every pair of elements is tried: charge them before trying.
    i.charge((ex.len() as u64).saturating_mul(ey.len() as u64), a.call)?;
    let mut pts = Vec::new();
    for e in &ex {
        for f in &ey {
            let (Some(p), Some(q)) = (carrier_of(&e.geometry), carrier_of(&f.geometry)) else {
                continue;
            };
            if let Ok(v) = meet(p, q, &tol) {
                pts.extend(
                    v.into_iter().filter(|pt| {
                        e.geometry.spans(*pt, tol.eps) && f.geometry.spans(*pt, tol.eps)
                    }),
                );
            }
        }
    }
    Ok(Value::list(
        sort_dedup(pts, &tol)
            .into_iter()
            .map(Value::Point)
            .collect(),
    ))
}

fn carrier_of(g: &Geometry) -> Option<Carrier> {
    match g {
        Geometry::Segment { a, b } => Some(Carrier::Line(*a, *b - *a)),
        Geometry::Circle { center, radius } | Geometry::Arc { center, radius, .. } => {
            Some(Carrier::Circle(*center, *radius))
        }
        Geometry::Point(_) => None,
    }
}

/// The one circle of a shape (a full circle or an arc's carrier).
fn one_circle(a: &Args, i: usize) -> Result<(DVec2, f64), Diagnostic> {
    let s = a.shape(i)?;
    match (s.circles(), s.lines().is_empty()) {
        ([c], true) => Ok((c.center, c.radius)),
        _ => Err(a.error(
            i,
            TYPE,
            format!(
                "`{}` needs a shape of one circle, found {}",
                a.builtin.name,
                s.summary()
            ),
        )),
    }
}

/// The start angle for dividing a circle: from a point on (or towards) it, or an angle.
fn start_angle(a: &Args, c: DVec2, from: usize, angle: usize) -> Result<f64, Diagnostic> {
    match (a.has(from), a.has(angle)) {
        (true, true) => Err(a.error(angle, TYPE, "give `from` or `angle`, not both")),
        (true, false) => {
            let p = a.point(from)?;
            if tol_of(&[p, c]).same_point(p, c) {
                return Err(a.error(
                    from,
                    DEGENERATE,
                    "`from` is the circle's centre: it gives no direction",
                ));
            }
            Ok((p - c).y.atan2((p - c).x))
        }
        (false, true) => a.angle(angle),
        (false, false) => Ok(0.0),
    }
}

fn divide_points(c: DVec2, r: f64, n: usize, start: f64) -> Vec<DVec2> {
    (0..n)
        .map(|k| {
            let t = start + TAU * k as f64 / n as f64;
            c + r * DVec2::new(t.cos(), t.sin())
        })
        .collect()
}

/// `divide(circle, n, from?, angle?)`: n points dividing a circle equally, counter-clockwise.
fn divide(_: &mut Interp, a: &Args) -> R {
    let (c, r) = one_circle(a, 0)?;
    let n = a.int_in(1, 1, 100_000)? as usize;
    let start = start_angle(a, c, 2, 3)?;
    Ok(Value::list(
        divide_points(c, r, n, start)
            .into_iter()
            .map(Value::Point)
            .collect(),
    ))
}

/// `inscribed(circle, n, from?, angle?)`: the regular n-gon inscribed in a circle.
fn inscribed(_: &mut Interp, a: &Args) -> R {
    let (c, r) = one_circle(a, 0)?;
    let n = a.int_in(1, 3, 100_000)? as usize;
    let start = start_angle(a, c, 2, 3)?;
    let pts = divide_points(c, r, n, start);
    shape(
        (0..n)
            .map(|k| Element::segment(pts[k], pts[(k + 1) % n]))
            .collect(),
    )
}

/// `grid(center, radius, n, rings)`: the n-fold circular grid — a circle and n equal circles
/// centred on it that pass through its centre; each further ring centres n circles at the
/// outer intersections of neighbouring circles of the ring before.
fn grid(_: &mut Interp, a: &Args) -> R {
    let c = a.point(0)?;
    let r = a.positive_length(1)?;
    let n = a.int_in(2, 2, 1000)? as usize;
    let rings = if a.has(3) {
        a.int_in(3, 0, 50)? as usize
    } else {
        1
    };
    let start = if a.has(4) { a.angle(4)? } else { 0.0 };
    let tol = tol_of(&[c - DVec2::splat(r), c + DVec2::splat(r)]);
    let mut es = vec![Element::circle(c, r)];
    let mut ring: Vec<DVec2> = divide_points(c, r, n, start);
    for k in 1..=rings {
        es.extend(ring.iter().map(|&p| Element::circle(p, r)));
        if k == rings {
            break;
        }
        let mut next = Vec::with_capacity(n);
        for i in 0..n {
            let (p, q) = (ring[i], ring[(i + 1) % n]);
            let pts = intersect::circle_circle(p, r, q, r, &tol);
            let Some(outer) = pts
                .into_iter()
                .max_by(|u, v| (*u - c).length().total_cmp(&(*v - c).length()))
            else {
                return Err(a.error(
                    3,
                    RANGE,
                    format!(
                        "ring {} of the {n}-fold grid has neighbours that no longer meet, so ring {} cannot be centred",
                        k,
                        k + 1
                    ),
                ));
            };
            next.push(outer);
        }
        ring = next;
    }
    shape(es)
}

/// The ends of segments and arcs, and the points, of a shape. A closed chain of segments (a
/// polygon) gives its corners in order around it, counter-clockwise, starting from the corner
/// at the smallest angle about the centroid; anything else in canonical (x, y) order.
pub fn vertex_list(s: &Shape) -> Vec<DVec2> {
    let tol = s.tol();
    let els = s.elements();
    let mut pts = Vec::new();
    let mut ends: Vec<(DVec2, DVec2)> = Vec::new();
    for e in &els {
        match e.geometry {
            Geometry::Point(p) => pts.push(p),
            Geometry::Segment { a, b } => {
                pts.push(a);
                pts.push(b);
                ends.push((a, b));
            }
            Geometry::Arc { .. } => {
                if let (Some(p), Some(q)) =
                    (arc_end(&e.geometry, false), arc_end(&e.geometry, true))
                {
                    pts.push(p);
                    pts.push(q);
                }
            }
            Geometry::Circle { .. } => {}
        }
    }
    let uniq = sort_dedup(pts, &tol);
    if ends.len() == els.len() && ends.len() >= 3 && uniq.len() == ends.len() {
        if let Some(cycle) = polygon_cycle(&uniq, &ends, &tol) {
            return cycle;
        }
    }
    uniq
}

fn arc_end(g: &Geometry, end: bool) -> Option<DVec2> {
    match g {
        Geometry::Arc {
            center,
            radius,
            start,
            end: e,
        } => {
            let t = if end { *e } else { *start };
            Some(*center + *radius * DVec2::new(t.cos(), t.sin()))
        }
        _ => None,
    }
}

fn polygon_cycle(pts: &[DVec2], ends: &[(DVec2, DVec2)], tol: &Tol) -> Option<Vec<DVec2>> {
    let idx = |p: DVec2| pts.iter().position(|q| tol.same_point(p, *q));
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); pts.len()];
    for &(a, b) in ends {
        let (i, j) = (idx(a)?, idx(b)?);
        adj[i].push(j);
        adj[j].push(i);
    }
    if adj.iter().any(|v| v.len() != 2) {
        return None;
    }
    let centroid = pts.iter().copied().sum::<DVec2>() / pts.len() as f64;
    // Angles within a hair of a full turn count as 0, so that rounding in the centroid does
    // not move the start from the corner at 0° to the last one.
    let angle = |p: DVec2| {
        let a = (p - centroid).y.atan2(p.x - centroid.x).rem_euclid(TAU);
        if a > TAU - 1e-9 {
            0.0
        } else {
            a
        }
    };
    let first = (0..pts.len()).min_by(|&i, &j| angle(pts[i]).total_cmp(&angle(pts[j])))?;
    // Walk counter-clockwise: the neighbour with the smaller angle step.
    let step = |from: usize, to: usize| (angle(pts[to]) - angle(pts[from])).rem_euclid(TAU);
    let mut next = if step(first, adj[first][0]) <= step(first, adj[first][1]) {
        adj[first][0]
    } else {
        adj[first][1]
    };
    let mut order = vec![first];
    let mut prev = first;
    while next != first {
        if order.len() > pts.len() {
            return None;
        }
        order.push(next);
        let after = if adj[next][0] == prev {
            adj[next][1]
        } else {
            adj[next][0]
        };
        prev = next;
        next = after;
    }
    (order.len() == pts.len()).then(|| order.into_iter().map(|i| pts[i]).collect())
}

fn vertices(_: &mut Interp, a: &Args) -> R {
    let s = a.shape(0)?;
    Ok(Value::list(
        vertex_list(&s).into_iter().map(Value::Point).collect(),
    ))
}

/// `edges(polygon)`: its segments, in order around it when it is a closed chain.
fn edges(_: &mut Interp, a: &Args) -> R {
    let s = a.shape(0)?;
    let segs: Vec<(DVec2, DVec2)> = s
        .elements()
        .into_iter()
        .filter_map(|e| match e.geometry {
            Geometry::Segment { a, b } => Some((a, b)),
            _ => None,
        })
        .collect();
    let vs = vertex_list(&s);
    let ordered = vs.len() == segs.len() && segs.len() >= 3;
    let list: Vec<Value> = if ordered {
        (0..vs.len())
            .map(|k| {
                Value::shape(Shape::from_elements([Element::segment(
                    vs[k],
                    vs[(k + 1) % vs.len()],
                )]))
            })
            .collect()
    } else {
        segs.into_iter()
            .map(|(p, q)| Value::shape(Shape::from_elements([Element::segment(p, q)])))
            .collect()
    };
    Ok(Value::list(list))
}

/// `elements(s)`: one shape per maximal element, in canonical order.
fn elements(_: &mut Interp, a: &Args) -> R {
    let s = a.shape(0)?;
    Ok(Value::list(
        s.elements()
            .into_iter()
            .map(|e| Value::shape(Shape::from_elements([e])))
            .collect(),
    ))
}

/// `centers(s)`: the centres of a shape's circles and arcs, in canonical order.
fn centers(_: &mut Interp, a: &Args) -> R {
    let s = a.shape(0)?;
    let tol = s.tol();
    let pts: Vec<DVec2> = s.circles().iter().map(|c| c.center).collect();
    Ok(Value::list(
        sort_dedup(pts, &tol)
            .into_iter()
            .map(Value::Point)
            .collect(),
    ))
}

fn centroid(_: &mut Interp, a: &Args) -> R {
    let pts = match a.value(0) {
        Some(Value::List(_)) => a.points(0)?,
        _ => vertex_list(&*a.shape(0)?),
    };
    if pts.is_empty() {
        return Err(a.error(0, DEGENERATE, "the centroid of nothing"));
    }
    Ok(Value::Point(
        pts.iter().copied().sum::<DVec2>() / pts.len() as f64,
    ))
}

/// `dot(u, v)`: the dot product of two vectors (an area, mm²).
fn dot(_: &mut Interp, a: &Args) -> R {
    let (u, v) = (a.vector(0)?, a.vector(1)?);
    Ok(Value::Num(Number {
        v: u.dot(v),
        dim: crate::eval::Dim { len: 2, ang: 0 },
    }))
}

/// `unit(v, length)`: the vector in the same direction with the given length (default 1 mm).
fn unit(_: &mut Interp, a: &Args) -> R {
    let v = a.vector(0)?;
    let len = if a.has(1) { a.length(1)? } else { 1.0 };
    if v.length() == 0.0 || !v.is_finite() {
        return Err(a.error(0, DEGENERATE, "the zero vector has no direction"));
    }
    Ok(Value::Vector(v.normalize() * len))
}

pub static BUILTINS: &[Builtin] = &[
    Builtin { name: "dot", params: &[req("u", Ty::Vector), req("v", Ty::Vector)], variadic: false, ret: Ty::Number, doc: "the dot product of two vectors (mm²)", run: dot },
    Builtin { name: "unit", params: &[req("v", Ty::Vector), opt("length", Ty::Length)], variadic: false, ret: Ty::Vector, doc: "the vector in the same direction with the given length (default 1 mm)", run: unit },
    Builtin { name: "point", params: &[req("x", Ty::Length), req("y", Ty::Length)], variadic: false, ret: Ty::Point, doc: "the point (x, y); `(x, y)` is the same", run: point },
    Builtin { name: "vec", params: &[req("x", Ty::Length), req("y", Ty::Length)], variadic: false, ret: Ty::Vector, doc: "the vector (x, y); a point minus a point is a vector", run: vector },
    Builtin { name: "polar", params: &[req("center", Ty::Point), req("radius", Ty::Length), req("angle", Ty::Angle)], variadic: false, ret: Ty::Point, doc: "the point at a distance and angle from a centre", run: polar },
    Builtin { name: "midpoint", params: &[req("a", Ty::Any), opt("b", Ty::Point)], variadic: false, ret: Ty::Point, doc: "the midpoint of two points, or of a segment", run: midpoint },
    Builtin { name: "distance", params: &[req("a", Ty::Point), req("b", Ty::Point)], variadic: false, ret: Ty::Length, doc: "the distance between two points", run: distance },
    Builtin { name: "segment", params: &[req("a", Ty::Point), req("b", Ty::Point)], variadic: false, ret: Ty::Shape, doc: "the segment from a to b", run: segment },
    Builtin { name: "line", params: &[req("a", Ty::Point), req("b", Ty::Point), opt("extend", Ty::Length)], variadic: false, ret: Ty::Shape, doc: "the straightedge through a and b, drawn from a to b and `extend` beyond each", run: line },
    Builtin { name: "polyline", params: &[req("points", Ty::List)], variadic: false, ret: Ty::Shape, doc: "segments joining the points in order", run: polyline },
    Builtin { name: "polygon", params: &[req("points", Ty::List)], variadic: false, ret: Ty::Shape, doc: "the closed polygon through the points (at least 3)", run: polygon },
    Builtin { name: "circle", params: &[req("center", Ty::Point), opt("radius", Ty::Length), opt("through", Ty::Point)], variadic: false, ret: Ty::Shape, doc: "the circle about a centre, by its radius or through a point (the compass's two arms)", run: circle },
    Builtin { name: "arc", params: &[req("center", Ty::Point), req("radius", Ty::Length), req("start", Ty::Angle), req("end", Ty::Angle)], variadic: false, ret: Ty::Shape, doc: "the counter-clockwise arc from angle `start` to angle `end`", run: arc },
    Builtin { name: "intersect", params: &[req("a", Ty::Shape), req("b", Ty::Shape)], variadic: false, ret: Ty::List, doc: "where the carriers (lines extended, circles completed) of a and b meet; for one line and one circle in order along the line, for two circles the one left of the way between their centres first", run: intersect_fn },
    Builtin { name: "crossings", params: &[req("a", Ty::Shape), req("b", Ty::Shape)], variadic: false, ret: Ty::List, doc: "where the drawn elements of a and b meet, in (x, y) order", run: crossings },
    Builtin { name: "divide", params: &[req("circle", Ty::Shape), req("n", Ty::Number), opt("from", Ty::Point), opt("angle", Ty::Angle)], variadic: false, ret: Ty::List, doc: "n points dividing a circle equally, counter-clockwise from a point's direction or an angle (default 0°)", run: divide },
    Builtin { name: "inscribed", params: &[req("circle", Ty::Shape), req("n", Ty::Number), opt("from", Ty::Point), opt("angle", Ty::Angle)], variadic: false, ret: Ty::Shape, doc: "the regular n-gon inscribed in a circle, its first corner towards `from` or at `angle` (default 0°)", run: inscribed },
    Builtin { name: "grid", params: &[req("center", Ty::Point), req("radius", Ty::Length), req("n", Ty::Number), opt("rings", Ty::Number), opt("angle", Ty::Angle)], variadic: false, ret: Ty::Shape, doc: "the n-fold circular grid: a circle and n equal circles centred on it through its centre; each further ring centred at the outer meeting points of the ring before", run: grid },
    Builtin { name: "vertices", params: &[req("shape", Ty::Shape)], variadic: false, ret: Ty::List, doc: "corner points: of a polygon in order around it (counter-clockwise), otherwise all ends in (x, y) order", run: vertices },
    Builtin { name: "edges", params: &[req("shape", Ty::Shape)], variadic: false, ret: Ty::List, doc: "the segments of a shape, one shape each; of a polygon in order around it", run: edges },
    Builtin { name: "elements", params: &[req("shape", Ty::Shape)], variadic: false, ret: Ty::List, doc: "one shape per maximal element, in canonical order", run: elements },
    Builtin { name: "centers", params: &[req("shape", Ty::Shape)], variadic: false, ret: Ty::List, doc: "the centres of the circles and arcs of a shape", run: centers },
    Builtin { name: "centroid", params: &[req("of", Ty::Any)], variadic: false, ret: Ty::Point, doc: "the mean of a list of points, or of a shape's vertices", run: centroid },
];
