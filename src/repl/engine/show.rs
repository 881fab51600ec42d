//! How values are shown in replies: names, counts, transformations, listings.

use super::*;

pub(super) fn ticked<S: AsRef<str>>(names: &[S]) -> String {
    let v: Vec<String> = names.iter().map(|n| format!("`{}`", n.as_ref())).collect();
    match v.len() {
        0 => String::new(),
        1 => v[0].clone(),
        k => format!("{} and {}", v[..k - 1].join(", "), v[k - 1]),
    }
}

/// The candidate nearest to `name` by edit distance, if it is near enough to be a typo.
pub(super) fn closest<'a>(
    name: &str,
    candidates: impl Iterator<Item = &'a str>,
) -> Option<&'a str> {
    let limit = name.chars().count().div_ceil(3);
    candidates
        .map(|c| (crate::eval::check::distance(name, c), c))
        .filter(|(d, _)| *d <= limit)
        .min()
        .map(|(_, c)| c)
}

pub(super) fn elements(n: usize) -> String {
    format!("{n} element{}", if n == 1 { "" } else { "s" })
}

/// `[[a, b, tx], [c, d, ty]]`, four decimals.
pub(super) fn matrix(t: &Similarity) -> String {
    let r = t.to_rows();
    let row = |r: [f64; 3]| {
        format!(
            "[{:>7}, {:>7}, {:>7}]",
            listing_num(r[0]),
            listing_num(r[1]),
            listing_num(r[2])
        )
    };
    format!("[{}, {}]", row(r[0]), row(r[1]))
}

/// A number with at most four decimals, trailing zeros dropped.
pub(super) fn short(x: f64) -> String {
    let s = listing_num(x);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// What a transformation does, in words, in the order it does it: `reflected, turn 90°,
/// scale 2, move (1, 0)` (the reflection is in the x axis).
pub(super) fn describe_transform(t: &Similarity) -> String {
    let mut parts = Vec::new();
    if t.is_reflection() {
        parts.push("reflected".to_string());
    }
    let angle = short(t.rotation_angle().to_degrees());
    if angle != "0" && angle != "-0" {
        parts.push(format!("turn {angle}°"));
    }
    let k = short(t.scale_factor());
    if k != "1" {
        parts.push(format!("scale {k}"));
    }
    let r = t.to_rows();
    if short(r[0][2]) != "0" || short(r[1][2]) != "0" {
        parts.push(format!("move ({}, {})", short(r[0][2]), short(r[1][2])));
    }
    if parts.is_empty() {
        "identity".into()
    } else {
        parts.join(", ")
    }
}

/// The shape an emitted value draws last: a shape or a point, the last of a list of shapes,
/// the last shape of a derivation. Rules draw no shape.
pub(super) fn design_of_emit(v: &Value) -> Option<Design> {
    match v {
        Value::List(items) => items.iter().rev().find_map(Design::of_value),
        other => design_of_value(other),
    }
}

pub(super) fn design_of_value(v: &Value) -> Option<Design> {
    match v {
        Value::Derivation(d) => Some(d.last()),
        other => Design::of_value(other),
    }
}

/// A design in a picture: lines as they are, a region filled.
pub(super) fn push_design(p: &mut Picture, d: &Design) {
    match d {
        Design::Lines(s) => p.push(Style::New, s.elements()),
        Design::Plane(r) => p.push_region(Style::New, r),
    }
}

pub(super) fn listing_of(v: &Value) -> String {
    match v {
        Value::Shape(_) | Value::Point(_) => {
            eval::builtins::to_shape(v).map_or_else(String::new, |s| s.listing())
        }
        Value::Region(r) => r.listing(),
        Value::Rule(r) if r.planes.is_some() => {
            let p = r.planes.as_deref();
            format!(
                "rule {} ({}, U22)\n-- lhs\n{}-- rhs\n{}",
                r.name,
                r.group.describe(),
                p.map_or_else(String::new, |p| p.lhs.listing()),
                p.map_or_else(String::new, |p| p.rhs.listing())
            )
        }
        Value::Rule(r) => format!(
            "rule {} ({})\n-- lhs\n{}-- rhs\n{}",
            r.name,
            r.group.describe(),
            r.lhs.listing(),
            r.rhs.listing()
        ),
        Value::Derivation(d) => {
            let mut s = format!("-- initial\n{}", d.initial.listing());
            for (k, st) in d.steps.iter().enumerate() {
                s.push_str(&format!(
                    "-- step {}: rule {}, match {}\n{}",
                    k + 1,
                    st.rule.name,
                    st.index,
                    st.after.listing()
                ));
            }
            s
        }
        Value::List(items) => {
            let mut s = String::new();
            for (k, it) in items.iter().enumerate() {
                s.push_str(&format!("-- [{k}]\n"));
                let l = listing_of(it);
                s.push_str(&l);
                if !l.ends_with('\n') {
                    s.push('\n');
                }
            }
            s
        }
        other => format!("{other}\n"),
    }
}
