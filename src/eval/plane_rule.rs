//! Rules between plane shapes (U22): a region with its labelled points on either side.

use std::rc::Rc;
use std::sync::Arc;

use super::interp::{CODE_ALGEBRA, CODE_TYPE};
use super::rule_value::{PlaneSides, Rule};
use super::value::Value;
use crate::diag::{Diagnostic, SourceFile, Span};
use crate::rules::{check_plane_determinate, Group, GroupKind};
use crate::shape::region::Region;
use crate::shape::Label;
use crate::syntax::ast;

type R<T> = Result<T, Diagnostic>;

/// A side of a plane rule: a region, or labelled points alone (the marks of an empty region).
fn side(v: &Value, span: Span, which: &str) -> R<Region> {
    match v {
        Value::Region(r) => Ok(r.as_ref().clone()),
        Value::Shape(s) => Region::empty().with_marks(s).ok_or_else(|| {
            Diagnostic::error(
                CODE_ALGEBRA,
                format!("the {which} side of a plane rule must be a region (U22), found a shape with lines or arcs (U12)"),
            )
            .with_label(span, "a U12 shape")
            .with_help("both sides of a rule are of one algebra: fill the lines with `region(s)`, or write the rule between boundaries (`boundary(r)`)")
        }),
        other => Err(Diagnostic::error(
            CODE_TYPE,
            format!(
                "the {which} side of a rule must be a shape or a region, found {}",
                other.type_name()
            ),
        )
        .with_label(span, "not a shape")),
    }
}

/// The labels a plane shape uses: its layers' and its marks'.
pub(super) fn labels_of(r: &Region) -> Vec<Label> {
    let mut v: Vec<Label> = r
        .layers()
        .iter()
        .filter_map(|l| l.label.clone())
        .chain(r.marks().points().iter().filter_map(|p| p.label.clone()))
        .collect();
    v.sort();
    v.dedup();
    v
}

/// The rule `lhs => rhs` between plane shapes, checked as a U12 rule is: finitely many matches
/// (two registration points fix a match), labels the grammar declares.
pub(super) fn make(
    name: &str,
    (lv, rv): (&Value, &Value),
    r: &ast::RuleExpr,
    group: Group,
    declared: &[Label],
    file: Arc<SourceFile>,
) -> R<Value> {
    let lhs = side(lv, r.lhs.span, "left")?;
    let rhs = side(rv, r.rhs.span, "right")?;
    if group.kind == GroupKind::Isometry && group.scale.is_some() {
        return Err(Diagnostic::error(
            "mgr::rule::option",
            "an isometry keeps sizes: it has no scale range",
        )
        .with_label(r.span, "this rule")
        .with_help("use `group: \"similarity\"` to let the rule scale"));
    }
    if let Err(why) = check_plane_determinate(&lhs, &group) {
        return Err(Diagnostic::error(why.code(), why.message())
            .with_label(r.lhs.span, "this left side")
            .with_help(why.help()));
    }
    let known = labels_of(&lhs);
    if let Some(l) = labels_of(&rhs)
        .into_iter()
        .find(|l| !known.contains(l) && !declared.contains(l))
    {
        return Err(Diagnostic::error(
            "mgr::rule::undeclared-label",
            format!("the right side uses the label `{l}`, which the rule's grammar never declares"),
        )
        .with_label(r.rhs.span, "a label of the right side")
        .with_help(format!(
            "labels come from the left side; to introduce a new one declare it: `with labels: [\"{l}\"]`"
        )));
    }
    Ok(Value::Rule(Rc::new(Rule {
        name: name.to_string(),
        lhs: Arc::new(lhs.marks().clone()),
        rhs: Arc::new(rhs.marks().clone()),
        group,
        span: r.span,
        file,
        parallel: false,
        planes: Some(Arc::new(PlaneSides { lhs, rhs })),
    })))
}
