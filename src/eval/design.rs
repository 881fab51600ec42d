//! What a derivation derives: a design of lines and arcs (U12, with its points) or a plane
//! design of regions (U22, with their labelled points), and the rule steps on either — so
//! `derive`, the REPL and `mgr explore --derive` step line and plane rules alike.
//!
//! A derivation keeps to one algebra: a plane rule steps a region, a line rule a shape, and a
//! rule of the other algebra is refused with `mgr::rule::mixed-design` (labelled points alone
//! go with either, as the marks of an empty region).

use std::sync::Arc;

use super::rule_value::Rule;
use super::value::Value;
use crate::geom::Similarity;
use crate::rules::{
    apply_once, apply_parallel, apply_plane_once, apply_plane_parallel, find_matches,
    find_plane_matches, Matches,
};
use crate::shape::region::Region;
use crate::shape::Shape;

pub const CODE_MIXED: &str = "mgr::rule::mixed-design";

/// A design of one algebra.
#[derive(Debug, Clone)]
pub enum Design {
    /// Lines, arcs and points (U12, U02).
    Lines(Arc<Shape>),
    /// Regions with their labelled points (U22).
    Plane(Arc<Region>),
}

impl Design {
    /// The design a value is, if it is one: a region, or a shape (a point is a one-point shape).
    pub fn of_value(v: &Value) -> Option<Design> {
        match v {
            Value::Region(r) => Some(Design::Plane(r.clone())),
            other => super::builtins::to_shape(other).map(Design::Lines),
        }
    }

    /// The design as a value of the language.
    pub fn value(&self) -> Value {
        match self {
            Design::Lines(s) => Value::Shape(s.clone()),
            Design::Plane(r) => Value::Region(r.clone()),
        }
    }

    pub fn lines(&self) -> Option<&Arc<Shape>> {
        match self {
            Design::Lines(s) => Some(s),
            Design::Plane(_) => None,
        }
    }

    pub fn plane(&self) -> Option<&Arc<Region>> {
        match self {
            Design::Plane(r) => Some(r),
            Design::Lines(_) => None,
        }
    }

    pub fn is_empty(&self) -> bool {
        match self {
            Design::Lines(s) => s.is_empty(),
            Design::Plane(r) => r.is_empty(),
        }
    }

    /// Equal in maximal form (a shape never equals a region).
    pub fn same_as(&self, other: &Design) -> bool {
        match (self, other) {
            (Design::Lines(a), Design::Lines(b)) => a.same_as(b),
            (Design::Plane(a), Design::Plane(b)) => a.same_as(b),
            _ => false,
        }
    }

    pub fn summary(&self) -> String {
        match self {
            Design::Lines(s) => s.summary(),
            Design::Plane(r) => r.summary(),
        }
    }

    pub fn listing(&self) -> String {
        match self {
            Design::Lines(s) => s.listing(),
            Design::Plane(r) => r.listing(),
        }
    }

    /// The lines a picture draws of the design: itself, or a region's boundary and marks.
    pub fn outline(&self) -> Shape {
        match self {
            Design::Lines(s) => s.as_ref().clone(),
            Design::Plane(r) => r.boundary(),
        }
    }

    /// How many elements of `self` are not in `other`: lines and arcs, or the boundary
    /// elements (and marks) of the plane `self` has and `other` lacks.
    pub fn elements_not_in(&self, other: &Design) -> usize {
        match (self, other) {
            (Design::Lines(a), Design::Lines(b)) => a.difference(b).element_count(),
            (Design::Plane(a), Design::Plane(b)) => a.difference(b).boundary().element_count(),
            _ => self.outline().element_count(),
        }
    }

    /// Which algebra, in words, for diagnostics.
    pub fn algebra(&self) -> &'static str {
        match self {
            Design::Lines(_) => "lines (U12)",
            Design::Plane(_) => "a region (U22)",
        }
    }

    /// The design as `rule` steps it: a region for a plane rule (labelled points alone become
    /// the marks of an empty region), a shape for a line rule. The error says why they mix.
    pub fn for_rule(&self, rule: &Rule) -> Result<Design, String> {
        match (self, rule.planes.is_some()) {
            (Design::Lines(s), true) => match Region::empty().with_marks(s) {
                Some(r) => Ok(Design::Plane(Arc::new(r))),
                None => Err(mixed(rule, self)),
            },
            (Design::Plane(r), false) if r.layers().is_empty() => {
                Ok(Design::Lines(Arc::new(r.marks().clone())))
            }
            (Design::Plane(_), false) => Err(mixed(rule, self)),
            _ => Ok(self.clone()),
        }
    }
}

/// Why `rule` cannot step `design`: a plane rule on lines, or a line rule on a region.
pub fn mixed(rule: &Rule, design: &Design) -> String {
    let kind = if rule.planes.is_some() {
        "a plane rule (U22)"
    } else {
        "a rule between lines (U12)"
    };
    format!(
        "rule `{}` is {kind}, and the design is {}: a derivation keeps to one algebra",
        rule.name,
        design.algebra()
    )
}

/// The help of [`CODE_MIXED`].
pub const MIXED_HELP: &str = "derive a region with plane rules (fill lines with `region(s)`), or lines with line rules (take a region's `boundary(r)`)";

/// The matches of `rule` on `design`, in canonical order; an empty design or one of the
/// other algebra is a mistake worth saying.
pub fn rule_matches(rule: &Rule, design: &Design) -> Result<Matches, String> {
    if design.is_empty() {
        return Err("the design is empty: there is nothing to match".into());
    }
    match (&rule.planes, design.for_rule(rule)?) {
        (Some(sides), Design::Plane(c)) => {
            find_plane_matches(&sides.lhs, &c, &rule.group).map_err(|w| w.message().to_string())
        }
        (_, Design::Lines(c)) => {
            crate::rules::budget::check(&rule.lhs, &c)?;
            // The rule was checked when it was made, so this cannot be indeterminate.
            find_matches(&rule.lhs, &c, &rule.group).map_err(|w| w.message().to_string())
        }
        (None, d) => Err(mixed(rule, &d)),
    }
}

/// `(C − t(A)) + t(B)`: one application of `rule` under `t`.
pub fn apply_at(rule: &Rule, design: &Design, t: &Similarity) -> Result<Design, String> {
    apply_each(rule, design, std::slice::from_ref(t), false)
}

/// Every one of `ts` at once, on the same design: `C − Σ t(A) + Σ t(B)`.
pub fn apply_all_at(rule: &Rule, design: &Design, ts: &[Similarity]) -> Result<Design, String> {
    apply_each(rule, design, ts, true)
}

fn apply_each(
    rule: &Rule,
    design: &Design,
    ts: &[Similarity],
    parallel: bool,
) -> Result<Design, String> {
    match (&rule.planes, design.for_rule(rule)?) {
        (Some(sides), Design::Plane(c)) => Ok(Design::Plane(Arc::new(match (parallel, ts) {
            (false, [t]) => apply_plane_once(&c, &sides.lhs, &sides.rhs, t),
            _ => apply_plane_parallel(&c, &sides.lhs, &sides.rhs, ts),
        }))),
        (None, Design::Lines(c)) => Ok(Design::Lines(Arc::new(match (parallel, ts) {
            (false, [t]) => apply_once(&c, &rule.lhs, &rule.rhs, t),
            _ => apply_parallel(&c, &rule.lhs, &rule.rhs, ts),
        }))),
        (_, d) => Err(mixed(rule, &d)),
    }
}
