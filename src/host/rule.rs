//! Rules made and applied outside a program: the checks the language makes when it reads
//! `lhs => rhs with ...`, and `matches`, `apply` and `apply_all` on a design.

use std::sync::Arc;

use crate::diag::{Diagnostic, SourceFile, Span};
use crate::eval::builtins::rules::{rule_matches, EMPTY_DESIGN, NO_MATCH, TOO_LARGE};
use crate::eval::rule_value::{self, Rule};
use crate::rules::{apply_once, apply_parallel, check_determinate, Group, GroupKind, Matches};
use crate::shape::Shape;

/// What a rule is made of: its sides and the options `with group:, reflections:, scale:,
/// labels:` of the language.
pub struct RuleSpec {
    pub name: String,
    pub lhs: Arc<Shape>,
    pub rhs: Arc<Shape>,
    pub group: String,
    pub reflections: bool,
    pub scale: Option<(f64, f64)>,
    /// Labels the right side may introduce.
    pub labels: Vec<String>,
}

/// The rule, checked as the language checks one, and its warnings (`mgr::rule::asymmetric`).
pub fn make(spec: RuleSpec) -> Result<(Rule, Vec<Diagnostic>), Diagnostic> {
    let none = Span::default();
    rule_value::check_sides(&spec.lhs, &spec.rhs, none, none)?;
    let kind = rule_value::group_from(&spec.group, none)?;
    if let (GroupKind::Isometry, Some(_)) = (kind, spec.scale) {
        return Err(Diagnostic::error(
            "mgr::rule::option",
            "an isometry keeps sizes: it has no scale range",
        )
        .with_help("use `group: \"similarity\"` to let the rule scale"));
    }
    let group = Group {
        kind,
        reflections: spec.reflections,
        scale: spec.scale,
    };
    for side in [&spec.lhs, &spec.rhs] {
        if let Some(why) = group.needs_lines(side) {
            return Err(
                Diagnostic::error(crate::rules::Indeterminate::NeedsLines.code(), why)
                    .with_help(crate::rules::group::NEEDS_LINES_HELP),
            );
        }
    }
    check_determinate(&spec.lhs, &group)
        .map_err(|why| Diagnostic::error(why.code(), why.message()).with_help(why.help()))?;
    let lhs_labels = rule_value::labels_of(&spec.lhs);
    for l in rule_value::labels_of(&spec.rhs) {
        if !lhs_labels.contains(&l) && !spec.labels.iter().any(|d| **d == *l) {
            return Err(Diagnostic::error(
                "mgr::rule::undeclared-label",
                format!("the right side uses the label `{l}`, which the rule never declares"),
            )
            .with_help(format!(
                "labels come from the left side; to introduce a new one declare it: `labels=[\"{l}\"]`"
            )));
        }
    }
    let warnings = rule_value::asymmetry_warning(&spec.name, &spec.lhs, &spec.rhs, &group, none)
        .into_iter()
        .collect();
    let rule = Rule {
        name: spec.name,
        lhs: spec.lhs,
        rhs: spec.rhs,
        group,
        span: none,
        file: SourceFile::new("<rule>", ""),
        parallel: false,
        planes: None,
    };
    Ok((rule, warnings))
}

/// Every matching transformation of the rule's left side into the design, in canonical order.
pub fn matches(rule: &Rule, design: &Shape) -> Result<Matches, Diagnostic> {
    crate::rules::budget::check(&rule.lhs, design).map_err(|m| {
        Diagnostic::error(TOO_LARGE, m).with_help(
            "match in a smaller part of the design (`clip` it), or with a smaller left side",
        )
    })?;
    rule_matches(rule, design).map_err(|m| Diagnostic::error(EMPTY_DESIGN, m))
}

fn matches_some(rule: &Rule, design: &Shape) -> Result<Matches, Diagnostic> {
    let m = matches(rule, design)?;
    if m.transforms.is_empty() {
        return Err(Diagnostic::error(
            NO_MATCH,
            format!(
                "rule `{}` does not match: no {} copy of its left side is part of the shape",
                rule.name,
                rule.group.describe()
            ),
        ));
    }
    Ok(m)
}

/// The design after applying match `k` (in canonical order).
pub fn apply(rule: &Rule, design: &Shape, k: usize) -> Result<Shape, Diagnostic> {
    let m = matches_some(rule, design)?;
    let Some(t) = m.transforms.get(k) else {
        return Err(Diagnostic::error(
            crate::eval::builtins::RANGE,
            format!(
                "rule `{}` has {} matches here, numbered 0 to {}",
                rule.name,
                m.transforms.len(),
                m.transforms.len() - 1
            ),
        ));
    };
    Ok(apply_once(design, &rule.lhs, &rule.rhs, t))
}

/// The design after applying matches at once: one transformation per distinct subshape, or
/// every transformation.
pub fn apply_all(rule: &Rule, design: &Shape, every: bool) -> Result<Shape, Diagnostic> {
    let m = matches_some(rule, design)?;
    let ts = if every {
        m.transforms.clone()
    } else {
        m.first_of_each()
    };
    Ok(apply_parallel(design, &rule.lhs, &rule.rhs, &ts))
}
