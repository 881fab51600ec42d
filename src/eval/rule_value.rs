//! Rules and derivations as values of the language.

use std::sync::Arc;

use super::design::Design;
use crate::diag::{Diagnostic, SourceFile, Span};
use crate::geom::Similarity;
use crate::rules::{check_determinate, find_matches, Group, GroupKind};
use crate::shape::{Algebra, Label, Shape};

/// A shape rule `lhs => rhs` with the group it is applied under.
#[derive(Debug, Clone)]
pub struct Rule {
    pub name: String,
    pub lhs: Arc<Shape>,
    pub rhs: Arc<Shape>,
    pub group: Group,
    pub span: Span,
    pub file: Arc<SourceFile>,
    /// `all(rule)`: as a step of `derive`, every distinct match at once.
    pub parallel: bool,
    /// A rule between plane shapes (U22): its sides as regions with their marks (`lhs` and
    /// `rhs` then hold the marks alone, what a U12 reader of the rule can show).
    pub planes: Option<Arc<PlaneSides>>,
}

/// The sides of a plane rule.
#[derive(Debug, Clone)]
pub struct PlaneSides {
    pub lhs: crate::shape::region::Region,
    pub rhs: crate::shape::region::Region,
}

/// One step of a derivation: which rule, which match, under which transformation.
#[derive(Debug, Clone)]
pub struct Step {
    pub rule: std::rc::Rc<Rule>,
    /// Index of the match among the rule's matches on `before`, in canonical order.
    pub index: usize,
    pub transform: Similarity,
    pub before: Design,
    pub after: Design,
}

impl Step {
    /// A step that applied `rule` at every one of `transforms` at once (`before` ⇒ `after`),
    /// recorded as one application of the rule's parallel form `RULE_all`: the sum of the left
    /// sides at those matches ⇒ the sum of the right sides, applied where it stands (the
    /// identity). So a replay by match index reproduces it exactly. The error says why the
    /// parallel form cannot be found again where it was applied.
    pub fn parallel(
        rule: &Rule,
        transforms: &[Similarity],
        before: Arc<Shape>,
        after: Arc<Shape>,
    ) -> Result<Step, String> {
        let mut removed = Vec::new();
        let mut added = Vec::new();
        for tr in transforms {
            removed.extend(rule.lhs.transform(tr).elements());
            added.extend(rule.rhs.transform(tr).elements());
        }
        let lhs = Arc::new(Shape::from_elements(removed));
        let rhs = Arc::new(Shape::from_elements(added));
        let group = Group {
            kind: GroupKind::Isometry,
            reflections: false,
            scale: None,
        };
        check_determinate(&lhs, &group).map_err(|w| w.message().to_string())?;
        let m = find_matches(&lhs, &before, &group).map_err(|w| w.message().to_string())?;
        let tol = before.tol();
        let (lo, hi) = (lhs.bounds().lo, lhs.bounds().hi);
        let corners = [
            lo,
            hi,
            glam::DVec2::new(lo.x, hi.y),
            glam::DVec2::new(hi.x, lo.y),
        ];
        let moved = |s: &Similarity| {
            corners
                .iter()
                .map(|p| (s.apply(*p) - *p).length())
                .fold(0.0, f64::max)
        };
        let best = m
            .transforms
            .iter()
            .enumerate()
            .map(|(k, s)| (moved(s), k, *s))
            .min_by(|a, b| a.0.total_cmp(&b.0));
        match best {
            Some((d, k, s)) if d <= 16.0 * tol.eps => Ok(Step {
                rule: std::rc::Rc::new(Rule {
                    name: format!("{}_all", rule.name),
                    lhs,
                    rhs,
                    group,
                    span: rule.span,
                    file: rule.file.clone(),
                    parallel: false,
                    planes: None,
                }),
                index: k,
                transform: s,
                before: Design::Lines(before),
                after: Design::Lines(after),
            }),
            _ => Err("its parallel form does not match where it was applied".into()),
        }
    }

    /// A step that applied a plane rule at every distinct match at once, recorded as the
    /// rule's parallel form (`all(rule)`), which a replay applies again: the plane matcher
    /// finds the same matches on the same region, so the same ones are applied.
    pub fn plane_parallel(rule: &Rule, before: Design, after: Design) -> Step {
        Step {
            rule: std::rc::Rc::new(Rule {
                parallel: true,
                ..rule.clone()
            }),
            index: 0,
            transform: Similarity::IDENTITY,
            before,
            after,
        }
    }
}

/// A derivation: an initial shape and the steps taken from it.
#[derive(Debug, Clone)]
pub struct Derivation {
    pub initial: Design,
    pub steps: Vec<Step>,
}

impl Derivation {
    pub fn last(&self) -> Design {
        self.steps
            .last()
            .map_or_else(|| self.initial.clone(), |s| s.after.clone())
    }

    pub fn shapes(&self) -> Vec<Design> {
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

/// What is wrong with a rule's two sides before any matching: a left side of bare points
/// (they fix no place, direction or size: `point(0, 0) => circle(...)`), or sides in two
/// algebras. Said about the rule, not about a `+` the program never wrote.
pub fn check_sides(
    lhs: &Shape,
    rhs: &Shape,
    lhs_span: Span,
    rhs_span: Span,
) -> Result<(), Diagnostic> {
    let (l, r) = (lhs.algebra(), rhs.algebra());
    if l == Some(Algebra::U02) && crate::rules::check_determinate(lhs, &Group::default()).is_err() {
        let n = lhs.points().len();
        return Err(Diagnostic::error(
            "mgr::rule::indeterminate",
            format!(
                "the left side is {}: unlabelled points fix no place, direction or size, so the rule cannot say where its right side goes",
                if n == 1 { "a single point".to_string() } else { format!("{n} points") }
            ),
        )
        .with_label(lhs_span, "only points")
        .with_help("mark the places with labelled points and lines: e.g. `label(point(0, 0), \"o\") + segment((0, 0), (10, 0)) => ...`, or match a shape that holds the point (a circle about it, a line through it)"));
    }
    match (l, r) {
        (Some(x), Some(y)) if x != y => Err(Diagnostic::error(
            "mgr::eval::algebra-mismatch",
            format!(
                "a rule's sides must be in one algebra: the left side is {} ({}), the right side {} ({})",
                x.name(),
                what(x),
                y.name(),
                what(y)
            ),
        )
        .with_label(lhs_span, x.name())
        .with_label(rhs_span, y.name())
        .with_help("a point that marks a place in a drawing of lines is a label: `label(p, \"x\")` combines with lines and arcs")),
        _ => Ok(()),
    }
}

fn what(a: Algebra) -> &'static str {
    match a {
        Algebra::U02 => "points",
        Algebra::U12 => "lines and arcs",
    }
}
