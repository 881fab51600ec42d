//! Saving a derivation so that it can be replayed exactly: as a `.mgr` program (shapes as
//! literals with every digit, rules by their sides and group, steps by match index) and as a
//! JSON record.
//!
//! Matching is deterministic, so match `k` of a rule on a shape is the same transformation
//! on every run: the program reproduces the derivation step for step, and checks it.

use std::fmt::Write;

use super::design::Design;
use super::rule_value::{Derivation, Rule};
use crate::geom::Similarity;
use crate::shape::region::Region;
use crate::shape::{Element, Geometry, Shape};
use crate::stone::export::json_string;

/// A number with every digit needed to read back the same `f64`.
fn n(x: f64) -> String {
    let x = if x == 0.0 { 0.0 } else { x };
    format!("{x:?}")
}

fn pt(p: glam::DVec2) -> String {
    format!("({}, {})", n(p.x), n(p.y))
}

fn element_literal(e: &Element) -> String {
    let base = match &e.geometry {
        Geometry::Point(p) => format!("point{}", pt(*p)),
        Geometry::Segment { a, b } => format!("segment({}, {})", pt(*a), pt(*b)),
        Geometry::Circle { center, radius } => format!("circle({}, {})", pt(*center), n(*radius)),
        Geometry::Arc {
            center,
            radius,
            start,
            end,
        } => format!(
            "arc({}, {}, {}rad, {}rad)",
            pt(*center),
            n(*radius),
            n(*start),
            n(*end)
        ),
    };
    let labelled = match &e.label {
        Some(l) => format!("label({base}, {l:?})"),
        None => base,
    };
    if e.weight != crate::shape::DEFAULT_WEIGHT {
        format!("weight({labelled}, {})", n(e.weight))
    } else {
        labelled
    }
}

/// A region as an expression that evaluates to the same maximal form: each layer the fill
/// of its boundary, with its label, and its labelled points added.
fn region_literal(r: &Region) -> String {
    let mut parts: Vec<String> = r
        .layers()
        .iter()
        .map(|l| {
            let label = l
                .label
                .as_ref()
                .map_or(String::new(), |l| format!(", {l:?}"));
            format!("region({}{label})", shape_literal(&l.boundary))
        })
        .collect();
    if parts.is_empty() {
        parts.push("region(empty)".into());
    }
    if !r.marks().is_empty() {
        parts.push(shape_literal(r.marks()));
    }
    parts.join(" + ")
}

/// A design as an expression: a shape, or a region.
fn design_literal(d: &Design) -> String {
    match d {
        Design::Lines(s) => shape_literal(s),
        Design::Plane(r) => region_literal(r),
    }
}

/// A shape as an expression that evaluates to the same maximal form.
fn shape_literal(s: &Shape) -> String {
    let items: Vec<String> = s.elements().iter().map(element_literal).collect();
    if items.is_empty() {
        return "empty".into();
    }
    format!("shape([\n    {},\n])", items.join(",\n    "))
}

fn ident(name: &str, k: usize) -> String {
    let clean: String = name
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect();
    if clean.is_empty() || clean.starts_with(|c: char| c.is_ascii_digit()) {
        format!("rule_{k}")
    } else {
        clean
    }
}

fn rule_literal(r: &Rule) -> String {
    let group = r.group.kind.name();
    let mut opts = format!("group: \"{group}\", reflections: {}", r.group.reflections);
    if let Some((lo, hi)) = r.group.scale {
        let _ = write!(opts, ", scale: {}..{}", n(lo), n(hi));
    }
    let (lhs, rhs, labels) = match &r.planes {
        Some(p) => (
            region_literal(&p.lhs),
            region_literal(&p.rhs),
            super::plane_rule::labels_of(&p.rhs),
        ),
        None => (
            shape_literal(&r.lhs),
            shape_literal(&r.rhs),
            super::rule_value::labels_of(&r.rhs),
        ),
    };
    if !labels.is_empty() {
        let l: Vec<String> = labels.iter().map(|l| format!("{l:?}")).collect();
        let _ = write!(opts, ", labels: [{}]", l.join(", "));
    }
    format!("{lhs} => {rhs} with {opts}")
}

/// What tells the rules of a derivation apart: a plane rule by its sides, which its parallel
/// form (`all(rule)`) shares, so both are one rule of the program; a line rule by itself.
fn identity(r: &std::rc::Rc<Rule>) -> *const () {
    match &r.planes {
        Some(p) => std::sync::Arc::as_ptr(p).cast(),
        None => std::rc::Rc::as_ptr(r).cast(),
    }
}

/// The derivation as a program that replays it and checks each step's result.
pub fn to_program(d: &Derivation, name: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "// A derivation recorded by mgr. Replay it with `mgr run`."
    );
    let _ = writeln!(
        out,
        "// Each step applies match k of a rule; matching is deterministic.\n"
    );
    let _ = writeln!(out, "let s0 = {}\n", design_literal(&d.initial));
    let mut names: Vec<(String, *const ())> = Vec::new();
    for (k, s) in d.steps.iter().enumerate() {
        let ptr = identity(&s.rule);
        if !names.iter().any(|(_, p)| *p == ptr) {
            let mut id = ident(&s.rule.name, k);
            while names.iter().any(|(n, _)| *n == id) {
                id.push('_');
            }
            let _ = writeln!(out, "rule {id}: {}\n", rule_literal(&s.rule));
            names.push((id, ptr));
        }
    }
    for (k, s) in d.steps.iter().enumerate() {
        let ptr = identity(&s.rule);
        let id = &names
            .iter()
            .find(|(_, p)| *p == ptr)
            .map(|(n, _)| n.clone())
            .unwrap_or_default();
        // A plane rule's parallel step is replayed as its parallel form; a line rule's was
        // recorded as a rule of its own (`Step::parallel`).
        if s.rule.parallel {
            let _ = writeln!(out, "let s{} = apply(all({id}), s{k})", k + 1);
        } else {
            let _ = writeln!(out, "let s{} = apply({id}, s{k}, {})", k + 1, s.index);
        }
        let _ = writeln!(
            out,
            "assert(s{} == {}, \"step {} replays\")",
            k + 1,
            design_literal(&s.after).replace('\n', "\n    "),
            k + 1
        );
    }
    // The strip names each step's rule on its arrow: `[s0, rule, s1, ...]`.
    let mut strip = vec!["s0".to_string()];
    for (k, s) in d.steps.iter().enumerate() {
        let ptr = identity(&s.rule);
        if let Some((id, _)) = names.iter().find(|(_, p)| *p == ptr) {
            strip.push(id.clone());
        }
        strip.push(format!("s{}", k + 1));
    }
    let _ = writeln!(out, "\nemit [{}] as \"{name}\"", strip.join(", "));
    out
}

fn json_num(x: f64) -> String {
    if x.is_finite() {
        n(x)
    } else {
        "null".into()
    }
}

pub fn json_matrix(t: &Similarity) -> String {
    let r = t.to_rows();
    format!(
        "[[{}, {}, {}], [{}, {}, {}]]",
        json_num(r[0][0]),
        json_num(r[0][1]),
        json_num(r[0][2]),
        json_num(r[1][0]),
        json_num(r[1][1]),
        json_num(r[1][2])
    )
}

fn json_elements(s: &Shape) -> String {
    let items: Vec<String> = s
        .elements()
        .iter()
        .map(|e| {
            let label = e.label.as_ref().map_or("null".into(), |l| json_string(l));
            let g = match &e.geometry {
                Geometry::Point(p) => {
                    format!("\"point\", \"at\": [{}, {}]", json_num(p.x), json_num(p.y))
                }
                Geometry::Segment { a, b } => format!(
                    "\"segment\", \"from\": [{}, {}], \"to\": [{}, {}]",
                    json_num(a.x),
                    json_num(a.y),
                    json_num(b.x),
                    json_num(b.y)
                ),
                Geometry::Circle { center, radius } => format!(
                    "\"circle\", \"center\": [{}, {}], \"radius\": {}",
                    json_num(center.x),
                    json_num(center.y),
                    json_num(*radius)
                ),
                Geometry::Arc {
                    center,
                    radius,
                    start,
                    end,
                } => format!(
                    "\"arc\", \"center\": [{}, {}], \"radius\": {}, \"start\": {}, \"end\": {}",
                    json_num(center.x),
                    json_num(center.y),
                    json_num(*radius),
                    json_num(*start),
                    json_num(*end)
                ),
            };
            format!(
                "{{\"kind\": {g}, \"label\": {label}, \"weight\": {}}}",
                json_num(e.weight)
            )
        })
        .collect();
    format!("[{}]", items.join(", "))
}

/// A design as JSON: a shape's elements, or a region's layers (label, weight and boundary
/// elements) and labelled points.
fn json_design(d: &Design) -> String {
    match d {
        Design::Lines(s) => json_elements(s),
        Design::Plane(r) => json_region(r),
    }
}

fn json_region(r: &Region) -> String {
    let layers: Vec<String> = r
        .layers()
        .iter()
        .map(|l| {
            let label = l.label.as_ref().map_or("null".into(), |l| json_string(l));
            format!(
                "{{\"label\": {label}, \"weight\": {}, \"boundary\": {}}}",
                json_num(l.weight),
                json_elements(&l.boundary)
            )
        })
        .collect();
    format!(
        "{{\"regions\": [{}], \"marks\": {}}}",
        layers.join(", "),
        json_elements(r.marks())
    )
}

/// The derivation as a JSON record: the initial shape, and per step the rule, the match index,
/// the transformation (a 2×3 matrix, rows `[a, b, tx]`, `[c, d, ty]`) and the shape after it.
pub fn to_json(d: &Derivation) -> String {
    let mut out = String::from("{\n");
    let _ = writeln!(out, "  \"initial\": {},", json_design(&d.initial));
    out.push_str("  \"steps\": [");
    for (k, s) in d.steps.iter().enumerate() {
        if k > 0 {
            out.push(',');
        }
        let (lhs, rhs) = match &s.rule.planes {
            Some(p) => (json_region(&p.lhs), json_region(&p.rhs)),
            None => (json_elements(&s.rule.lhs), json_elements(&s.rule.rhs)),
        };
        let _ = write!(
            out,
            "\n    {{\"rule\": {}, \"group\": {}, \"match\": {}, \"transformation\": {}, \"lhs\": {}, \"rhs\": {}, \"after\": {}}}",
            json_string(&s.rule.name),
            json_string(&s.rule.group.describe()),
            s.index,
            json_matrix(&s.transform),
            lhs,
            rhs,
            json_design(&s.after)
        );
    }
    out.push_str("\n  ]\n}\n");
    out
}
