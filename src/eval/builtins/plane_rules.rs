//! Plane rules (U22) applied to regions: the same builtins as for U12 rules (`matches`,
//! `subshapes`, `apply`, `apply_all`, `repeat`, `apply_random`), their design a region.

use std::sync::Arc;

use super::{Args, RANGE, TYPE};
use crate::diag::Diagnostic;
use crate::eval::interp::Interp;
use crate::eval::rule_value::{PlaneSides, Rule};
use crate::eval::value::Value;
use crate::rules::{apply_plane_once, apply_plane_parallel, find_plane_matches, Matches};
use crate::shape::region::Region;

type R = Result<Value, Diagnostic>;

/// What a builtin does with a plane rule's matches.
#[derive(Clone, Copy)]
pub enum Use {
    Matches,
    Subshapes,
    Apply,
    ApplyAll,
    Repeat,
    ApplyRandom,
}

fn region_value(r: Region) -> Value {
    Value::Region(Arc::new(r))
}

/// The design a plane rule is applied to: a region (labelled points alone are the marks of
/// an empty one).
fn design(a: &Args, i: usize) -> Result<Region, Diagnostic> {
    match a.value(i) {
        Some(Value::Region(r)) => Ok(r.as_ref().clone()),
        Some(Value::Shape(s)) => Region::empty().with_marks(s).ok_or_else(|| {
            a.error(
                i,
                crate::eval::interp::CODE_ALGEBRA,
                format!(
                    "rule `{}` is a plane rule (U22): it applies to a region, found a shape with lines or arcs (U12)",
                    a.builtin.name
                ),
            )
            .with_help("fill the shape with `region(s)`, or write the rule between boundaries (`boundary(r)`)")
        }),
        other => Err(a.error(
            i,
            TYPE,
            format!(
                "`{}` needs a region for a plane rule, found {}",
                a.builtin.name,
                other.map(|v| v.type_name()).unwrap_or_else(|| "nothing".into())
            ),
        )),
    }
}

/// The matches, their work charged first: every pair of the design's registration points may
/// be a candidate.
pub(super) fn matches_of(
    interp: &mut Interp,
    a: &Args,
    rule: &Rule,
    sides: &PlaneSides,
    c: &Region,
) -> Result<Matches, Diagnostic> {
    // Every pair of registration points may be a candidate, and each is first tested with a
    // few points against every boundary element.
    let edges: usize = c.layers().iter().map(|l| l.boundary.element_count()).sum();
    let n = (c.marks().points().len() + 2 * edges) as u64;
    let work = n.saturating_mul(n).saturating_mul(1 + edges as u64 / 64);
    interp.charge(1000u64.saturating_add(work), a.call)?;
    if c.is_empty() {
        return Err(a.error(
            1,
            super::rules::EMPTY_DESIGN,
            "the design is empty: there is nothing to match",
        ));
    }
    // The rule was checked when it was made, so this cannot be indeterminate.
    find_plane_matches(&sides.lhs, c, &rule.group)
        .map_err(|why| a.error(1, super::rules::EMPTY_DESIGN, why.message()))
}

fn no_match(a: &Args, rule: &Rule) -> Diagnostic {
    a.error(
        1,
        super::rules::NO_MATCH,
        format!(
            "rule `{}` does not match: no {} copy of its left side is part of the region",
            rule.name,
            rule.group.describe()
        ),
    )
    .with_help("a plane rule's frame lands on the design's labelled points, corners and arc centres: look at them with `print`, or try a larger group")
}

/// One of the rule builtins with a plane rule.
pub fn run(i: &mut Interp, a: &Args, rule: &Rule, sides: &PlaneSides, what: Use) -> R {
    let mut c = design(a, 1)?;
    let (lhs, rhs) = (&sides.lhs, &sides.rhs);
    match what {
        Use::Matches | Use::Subshapes => {
            let m = matches_of(i, a, rule, sides, &c)?;
            let ts = match what {
                Use::Matches => m.transforms.clone(),
                _ => m.first_of_each(),
            };
            Ok(Value::list(
                ts.iter().map(|t| region_value(lhs.transform(t))).collect(),
            ))
        }
        Use::Apply if rule.parallel => {
            let m = matches_of(i, a, rule, sides, &c)?;
            if m.transforms.is_empty() {
                return Err(no_match(a, rule));
            }
            Ok(region_value(apply_plane_parallel(
                &c,
                lhs,
                rhs,
                &m.first_of_each(),
            )))
        }
        Use::Apply | Use::ApplyRandom => {
            let m = matches_of(i, a, rule, sides, &c)?;
            if m.transforms.is_empty() {
                return Err(no_match(a, rule));
            }
            let k = match what {
                Use::ApplyRandom => {
                    let mut seed = a.int_in(2, 0, i64::MAX)? as u64;
                    (super::rules::splitmix(&mut seed) % m.transforms.len() as u64) as usize
                }
                _ if a.has(2) => a.int_in(2, 0, i64::MAX / 2)? as usize,
                _ => 0,
            };
            let Some(t) = m.transforms.get(k) else {
                return Err(super::rules::no_such_match(
                    a,
                    &rule.name,
                    m.transforms.len(),
                ));
            };
            Ok(region_value(apply_plane_once(&c, lhs, rhs, t)))
        }
        Use::ApplyAll => {
            let every = match a.has(2) {
                true => match a.string(2)?.as_ref() {
                    "subshape" => false,
                    "transformation" => true,
                    other => {
                        return Err(a.error(
                            2,
                            RANGE,
                            format!(
                                "`each` is \"subshape\" or \"transformation\", found \"{other}\""
                            ),
                        ))
                    }
                },
                false => false,
            };
            let m = matches_of(i, a, rule, sides, &c)?;
            if m.transforms.is_empty() {
                return Err(no_match(a, rule));
            }
            let ts = if every {
                m.transforms.clone()
            } else {
                m.first_of_each()
            };
            Ok(region_value(apply_plane_parallel(&c, lhs, rhs, &ts)))
        }
        Use::Repeat => {
            let limit = if a.has(2) {
                a.int_in(2, 1, 1_000_000)? as usize
            } else {
                100
            };
            for _ in 0..limit {
                let m = matches_of(i, a, rule, sides, &c)?;
                let Some(t) = m.transforms.first() else {
                    return Ok(region_value(c));
                };
                c = apply_plane_once(&c, lhs, rhs, t);
            }
            Err(a.error(
                2,
                super::rules::STEP_LIMIT,
                format!("rule `{}` still matches after {limit} steps", rule.name),
            ))
        }
    }
}
