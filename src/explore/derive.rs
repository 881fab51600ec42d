//! The language of a grammar, breadth first: every design reachable from an initial shape in
//! at most K rule applications, each rule applied under every transformation it matches with
//! (so every distinct subshape, and every distinct result of one subshape when the right side
//! lacks a symmetry of the left), designs told apart up to the rules' group by their canonical
//! form (`canon`). A design is listed at the depth it is first reached; the derivation graph
//! keeps every application that changed a design, to a new design or one met before.

use std::collections::HashMap;

use super::canon;
use crate::diag::Diagnostic;
use crate::eval::design::{self, Design as Made};
use crate::eval::rule_value::Rule;

pub const CODE_GROUP: &str = "mgr::explore::derive-group";
pub const CODE_TOO_LARGE: &str = "mgr::rule::too-large";

#[derive(Clone, Debug)]
pub struct Design {
    pub id: usize,
    pub depth: usize,
    /// Lines (U12) or regions (U22), as the rules derive.
    pub shape: Made,
    pub key: String,
}

#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Edge {
    pub parent: usize,
    pub child: usize,
    pub rule: String,
    /// The transformation's index among the rule's matches on the parent, canonical order.
    pub match_index: usize,
}

#[derive(Clone, Debug, Default)]
pub struct Language {
    pub designs: Vec<Design>,
    pub edges: Vec<Edge>,
    /// New designs at each depth, from 0 (the initial shape).
    pub counts: Vec<usize>,
    /// Whether `max` stopped the enumeration before depth K was done.
    pub truncated: bool,
}

/// The group designs are compared under: the rules' own, when they agree (else similarity
/// with reflections if any rule has them).
fn common_group(rules: &[Rule]) -> crate::rules::Group {
    let mut g = rules[0].group;
    for r in &rules[1..] {
        if r.group.kind != g.kind {
            g.kind = crate::rules::GroupKind::Similarity;
        }
        g.reflections |= r.group.reflections;
    }
    g.scale = None;
    g
}

/// Enumerate to `depth` applications, stopping at `max` designs. The rules and the initial
/// design are of one algebra: lines, or regions under plane rules.
pub fn enumerate(
    initial: &Made,
    rules: &[Rule],
    depth: usize,
    max: usize,
) -> Result<Language, Diagnostic> {
    if rules.is_empty() {
        return Err(Diagnostic::error(
            "mgr::explore::no-rules",
            "no rule to derive with",
        ));
    }
    if let Some(r) = rules
        .iter()
        .find(|r| initial.for_rule(r).is_err() || r.planes.is_some() != rules[0].planes.is_some())
    {
        return Err(
            Diagnostic::error(design::CODE_MIXED, design::mixed(r, initial))
                .with_help(design::MIXED_HELP),
        );
    }
    let initial = initial
        .for_rule(&rules[0])
        .unwrap_or_else(|_| initial.clone());
    let group = common_group(rules);
    let key_of = |s: &Made| {
        canon::design_key(s, &group).ok_or_else(|| {
            Diagnostic::error(
                CODE_GROUP,
                format!("designs cannot be told apart under {}", group.describe()),
            )
            .with_help("enumerate with rules of the isometry or similarity group")
        })
    };
    let mut lang = Language::default();
    let mut index: HashMap<String, usize> = HashMap::new();
    let first = key_of(&initial)?;
    index.insert(first.clone(), 0);
    lang.designs.push(Design {
        id: 0,
        depth: 0,
        shape: initial.clone(),
        key: first,
    });
    lang.counts.push(1);
    let mut frontier = vec![0usize];
    for d in 1..=depth {
        let mut next = Vec::new();
        for &parent in &frontier {
            let shape = lang.designs[parent].shape.clone();
            for rule in rules {
                if let Made::Lines(lines) = &shape {
                    crate::rules::budget::check(&rule.lhs, lines)
                        .map_err(|why| Diagnostic::error(CODE_TOO_LARGE, why))?;
                }
                let m = design::rule_matches(rule, &shape)
                    .map_err(|w| Diagnostic::error("mgr::rule::indeterminate", w))?;
                for (i, t) in m.transforms.iter().enumerate() {
                    let child = design::apply_at(rule, &shape, t)
                        .map_err(|w| Diagnostic::error(design::CODE_MIXED, w))?;
                    if child.same_as(&shape) {
                        continue;
                    }
                    let key = key_of(&child)?;
                    let id = match index.get(&key) {
                        Some(&id) => id,
                        None => {
                            if lang.designs.len() >= max {
                                lang.truncated = true;
                                continue;
                            }
                            let id = lang.designs.len();
                            index.insert(key.clone(), id);
                            lang.designs.push(Design {
                                id,
                                depth: d,
                                shape: child,
                                key,
                            });
                            next.push(id);
                            id
                        }
                    };
                    let edge = Edge {
                        parent,
                        child: id,
                        rule: rule.name.clone(),
                        match_index: i,
                    };
                    if !lang.edges.contains(&edge) {
                        lang.edges.push(edge);
                    }
                }
            }
        }
        lang.counts.push(next.len());
        frontier = next;
    }
    Ok(lang)
}

/// The derivation graph as JSON: designs (id, depth, picture) and applications.
pub fn graph_json(lang: &Language, picture: &dyn Fn(&Design) -> String) -> String {
    use crate::eval::params::json_string;
    let designs: Vec<String> = lang
        .designs
        .iter()
        .map(|d| {
            format!(
                "    {{\"id\": {}, \"depth\": {}, \"elements\": {}, \"picture\": {}}}",
                d.id,
                d.depth,
                d.shape.outline().element_count(),
                json_string(&picture(d))
            )
        })
        .collect();
    let edges: Vec<String> = lang
        .edges
        .iter()
        .map(|e| {
            format!(
                "    {{\"from\": {}, \"to\": {}, \"rule\": {}, \"match\": {}}}",
                e.parent,
                e.child,
                json_string(&e.rule),
                e.match_index
            )
        })
        .collect();
    let counts: Vec<String> = lang.counts.iter().map(|c| c.to_string()).collect();
    format!(
        "{{\n  \"counts\": [{}],\n  \"truncated\": {},\n  \"designs\": [\n{}\n  ],\n  \"derivations\": [\n{}\n  ]\n}}\n",
        counts.join(", "),
        lang.truncated,
        designs.join(",\n"),
        edges.join(",\n")
    )
}

/// The derivation graph in Graphviz DOT: one node per design (ranked by depth), one edge per
/// rule from a design to another, labelled with the rule and how many matches give it.
pub fn graph_dot(lang: &Language) -> String {
    let mut out = String::from("digraph language {\n  rankdir=LR;\n  node [shape=box];\n");
    for (depth, _) in lang.counts.iter().enumerate() {
        let ids: Vec<String> = lang
            .designs
            .iter()
            .filter(|d| d.depth == depth)
            .map(|d| format!("d{}", d.id))
            .collect();
        if !ids.is_empty() {
            out.push_str(&format!("  {{ rank=same; {}; }}\n", ids.join("; ")));
        }
    }
    for d in &lang.designs {
        out.push_str(&format!(
            "  d{0} [label=\"{0}\\ndepth {1}\"];\n",
            d.id, d.depth
        ));
    }
    let mut grouped: Vec<((usize, usize, String), usize)> = Vec::new();
    for e in &lang.edges {
        let k = (e.parent, e.child, e.rule.clone());
        match grouped.iter_mut().find(|(g, _)| *g == k) {
            Some((_, n)) => *n += 1,
            None => grouped.push((k, 1)),
        }
    }
    for ((a, b, rule), n) in grouped {
        let label = if n == 1 {
            rule.replace('"', "\\\"")
        } else {
            format!("{} ×{n}", rule.replace('"', "\\\""))
        };
        out.push_str(&format!("  d{a} -> d{b} [label=\"{label}\"];\n"));
    }
    out.push_str("}\n");
    out
}
