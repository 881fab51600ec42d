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
        other => Err(Diagnostic::error(
            "mgr::rule::unknown-group",
            format!("there is no transformation group `{other}`"),
        )
        .with_label(span, "unknown group")
        .with_help("use \"isometry\" (sizes kept) or \"similarity\" (any size)")),
    }
}
