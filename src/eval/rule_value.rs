//! Rules and derivations as values of the language.

use std::sync::Arc;

use crate::diag::{Diagnostic, SourceFile, Span};
use crate::geom::Similarity;
use crate::rules::{Group, GroupKind};
use crate::shape::{Label, Shape};

/// A shape rule `lhs => rhs` with the group it is applied under.
#[derive(Debug, Clone)]
pub struct Rule {
    pub name: String,
    pub lhs: Arc<Shape>,
    pub rhs: Arc<Shape>,
    pub group: Group,
    pub span: Span,
    pub file: Arc<SourceFile>,
}

/// One step of a derivation: which rule, which match, under which transformation.
#[derive(Debug, Clone)]
pub struct Step {
    pub rule: std::rc::Rc<Rule>,
    /// Index of the match among the rule's matches on `before`, in canonical order.
    pub index: usize,
    pub transform: Similarity,
    pub before: Arc<Shape>,
    pub after: Arc<Shape>,
}

/// A derivation: an initial shape and the steps taken from it.
#[derive(Debug, Clone)]
pub struct Derivation {
    pub initial: Arc<Shape>,
    pub steps: Vec<Step>,
}

impl Derivation {
    pub fn last(&self) -> Arc<Shape> {
        self.steps
            .last()
            .map_or_else(|| self.initial.clone(), |s| s.after.clone())
    }

    pub fn shapes(&self) -> Vec<Arc<Shape>> {
        let mut v = vec![self.initial.clone()];
        v.extend(self.steps.iter().map(|s| s.after.clone()));
        v
    }
}

/// Labels of a shape, sorted and distinct.
pub fn labels_of(s: &Shape) -> Vec<Label> {
    let mut v: Vec<Label> = s.elements().into_iter().filter_map(|e| e.label).collect();
    v.sort();
    v.dedup();
    v
}

pub fn group_from(kind: &str, span: Span) -> Result<GroupKind, Diagnostic> {
    match kind {
        "isometry" => Ok(GroupKind::Isometry),
        "similarity" => Ok(GroupKind::Similarity),
        "affine" => Ok(GroupKind::Affine),
        "linear" => Ok(GroupKind::Linear),
        other => Err(Diagnostic::error(
            "mgr::rule::unknown-group",
            format!("there is no transformation group `{other}`"),
        )
        .with_label(span, "unknown group")
        .with_help("use \"isometry\" (sizes kept), \"similarity\" (any size), \"affine\" or \"linear\" (lines only)")),
    }
}

/// `mgr::rule::asymmetric`: the right side is not invariant under the left side's
/// symmetries, so the transformations of one subshape give different results.
pub fn asymmetry_warning(
    name: &str,
    lhs: &Shape,
    rhs: &Shape,
    group: &crate::rules::Group,
    span: Span,
) -> Option<Diagnostic> {
    let n = crate::rules::results_per_subshape(lhs, rhs, group);
    (n > 1).then(|| {
        Diagnostic::warning(
            "mgr::rule::asymmetric",
            format!(
                "rule `{name}`: its left side has symmetries its right side lacks, so one subshape gives {n} different results depending on which of its transformations is applied"
            ),
        )
        .with_label(span, "this rule")
        .with_help("add a labelled point or an element to the left side that fixes its orientation, or make the right side as symmetric as the left")
    })
}
