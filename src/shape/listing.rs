//! The canonical text form of a shape: one maximal element per line, in canonical order, with
//! four decimals (millimetres, degrees). Snapshot tests and the REPL show shapes this way.

use std::fmt::Write;

use super::{Element, Geometry, Shape};

/// A number with four decimals and no negative zero.
pub fn num(x: f64) -> String {
    let s = format!("{x:.4}");
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        s.trim_start_matches('-').to_string()
    } else {
        s
    }
}

fn pt(p: glam::DVec2) -> String {
    format!("({}, {})", num(p.x), num(p.y))
}

fn extras(e: &Element) -> String {
    let mut s = String::new();
    if let Some(l) = &e.label {
        let _ = write!(s, " label {l:?}");
    }
    if e.weight != super::DEFAULT_WEIGHT {
        let _ = write!(s, " weight {}", num(e.weight));
    }
    s
}

pub fn element_line(e: &Element) -> String {
    let body = match &e.geometry {
        Geometry::Point(p) => format!("point {}", pt(*p)),
        Geometry::Segment { a, b } => format!("segment {} {}", pt(*a), pt(*b)),
        Geometry::Circle { center, radius } => {
            format!("circle {} r {}", pt(*center), num(*radius))
        }
        Geometry::Arc {
            center,
            radius,
            start,
            end,
        } => format!(
            "arc {} r {} from {}° to {}°",
            pt(*center),
            num(*radius),
            num(start.to_degrees()),
            num(end.to_degrees())
        ),
    };
    body + &extras(e)
}

pub fn summary(s: &Shape) -> String {
    let els = s.elements();
    let count = |f: &dyn Fn(&Geometry) -> bool| els.iter().filter(|e| f(&e.geometry)).count();
    let points = count(&|g| matches!(g, Geometry::Point(_)));
    let segments = count(&|g| matches!(g, Geometry::Segment { .. }));
    let arcs = count(&|g| matches!(g, Geometry::Arc { .. }));
    let circles = count(&|g| matches!(g, Geometry::Circle { .. }));
    let algebra = match s.algebra() {
        Some(a) => a.name(),
        None if s.is_empty() => "empty",
        None => "labels",
    };
    let mut parts = Vec::new();
    for (n, one, many) in [
        (segments, "segment", "segments"),
        (arcs, "arc", "arcs"),
        (circles, "circle", "circles"),
        (points, "point", "points"),
    ] {
        if n > 0 {
            parts.push(format!("{n} {}", if n == 1 { one } else { many }));
        }
    }
    if parts.is_empty() {
        format!("{algebra}: no elements")
    } else {
        format!("{algebra}: {}", parts.join(", "))
    }
}

pub fn listing(s: &Shape) -> String {
    let mut out = summary(s);
    out.push('\n');
    for e in s.elements() {
        out.push_str(&element_line(&e));
        out.push('\n');
    }
    out
}
