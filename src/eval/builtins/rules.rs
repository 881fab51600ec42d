//! Applying shape rules: matches, one application, all at once, repetition, random choice,
//! and derivations that record every step.

use std::rc::Rc;
use std::sync::Arc;

use super::plane_rules;
use super::{opt, req, Args, Builtin, Ty, RANGE, TYPE};
use crate::diag::Diagnostic;
use crate::eval::design::{self, Design};
use crate::eval::interp::Interp;
use crate::eval::rule_value::{Derivation, Rule, Step};
use crate::eval::value::Value;
use crate::rules::{apply_once, apply_parallel, find_matches, Matches};
use crate::shape::Shape;

type R = Result<Value, Diagnostic>;

pub const NO_MATCH: &str = "mgr::rule::no-match";
pub const EMPTY_DESIGN: &str = "mgr::rule::empty-design";
pub const STEP_LIMIT: &str = "mgr::rule::step-limit";
pub const TOO_LARGE: &str = "mgr::rule::too-large";
pub const NO_CHANGE: &str = "mgr::rule::no-change";

fn rule_arg(a: &Args, i: usize) -> Result<Rc<Rule>, Diagnostic> {
    match a.value(i) {
        Some(Value::Rule(r)) => Ok(r.clone()),
        Some(v) => Err(a.error(
            i,
            TYPE,
            format!("`{}` needs a rule, found {}", a.builtin.name, v.type_name()),
        )),
        None => Err(a.error(i, TYPE, format!("`{}` needs a rule", a.builtin.name))),
    }
}

/// The matches of a rule on a design; an empty design is a mistake worth saying.
pub fn rule_matches(rule: &Rule, design: &Shape) -> Result<Matches, String> {
    if design.is_empty() {
        return Err("the design is empty: there is nothing to match".into());
    }
    crate::rules::budget::check(&rule.lhs, design)?;
    // The rule was checked when it was made, so this cannot be indeterminate.
    find_matches(&rule.lhs, design, &rule.group).map_err(|why| why.message().to_string())
}

/// The matches, their work counted first: refused beyond the matcher's limit, otherwise
/// charged as steps (a base for the matcher's set-up, and a share of the candidates).
fn matches_of(
    interp: &mut Interp,
    a: &Args,
    rule: &Rule,
    design: &Shape,
    i: usize,
) -> Result<Matches, Diagnostic> {
    let work = crate::rules::budget::check(&rule.lhs, design).map_err(|m| {
        a.error(i, TOO_LARGE, m).with_help(
            "match in a smaller part of the design (`clip` it), or with a smaller left side",
        )
    })?;
    interp.charge(1000 + work / 64, a.call)?;
    rule_matches(rule, design).map_err(|m| a.error(i, EMPTY_DESIGN, m))
}

/// `matches(rule, shape)`: the image of the left side under every matching transformation.
fn matches(i: &mut Interp, a: &Args) -> R {
    let rule = rule_arg(a, 0)?;
    if let Some(sides) = &rule.planes {
        return plane_rules::run(i, a, &rule, sides, plane_rules::Use::Matches);
    }
    let design = a.shape(1)?;
    let m = matches_of(i, a, &rule, &design, 1)?;
    Ok(Value::list(
        m.transforms
            .iter()
            .map(|t| Value::shape(rule.lhs.transform(t)))
            .collect(),
    ))
}

/// `subshapes(rule, shape)`: the distinct parts the left side matches (symmetric
/// transformations giving the same part count once).
fn subshapes(i: &mut Interp, a: &Args) -> R {
    let rule = rule_arg(a, 0)?;
    if let Some(sides) = &rule.planes {
        return plane_rules::run(i, a, &rule, sides, plane_rules::Use::Subshapes);
    }
    let design = a.shape(1)?;
    let m = matches_of(i, a, &rule, &design, 1)?;
    Ok(Value::list(
        first_of_each(&m)
            .into_iter()
            .map(|t| Value::shape(rule.lhs.transform(&t)))
            .collect(),
    ))
}

/// One transformation per distinct subshape: the first of each, in canonical order.
pub fn first_of_each(m: &Matches) -> Vec<crate::geom::Similarity> {
    m.first_of_each()
}

/// The match number (argument 2) asked for is past the `count` matches there are (at least one).
pub(super) fn no_such_match(a: &Args, rule: &str, count: usize) -> Diagnostic {
    a.error(
        2,
        RANGE,
        format!(
            "rule `{rule}` has {count} matches here, numbered 0 to {}",
            count - 1
        ),
    )
}

fn no_match(a: &Args, rule: &Rule) -> Diagnostic {
    a.error(
        1,
        NO_MATCH,
        format!(
            "rule `{}` does not match: no {} copy of its left side is part of the shape",
            rule.name,
            rule.group.describe()
        ),
    )
    .with_help("look at the shape with `print`, or try a larger group (`similarity`, reflections)")
}

/// `apply(rule, shape, k)`: apply the k-th match (default the first). A parallel rule
/// (`all(rule)`) applies every distinct match at once, as it does as a step of `derive`.
fn apply(i: &mut Interp, a: &Args) -> R {
    let rule = rule_arg(a, 0)?;
    if let Some(sides) = &rule.planes {
        return plane_rules::run(i, a, &rule, sides, plane_rules::Use::Apply);
    }
    let design = a.shape(1)?;
    if rule.parallel {
        if a.has(2) {
            return Err(a
                .error(
                    2,
                    RANGE,
                    format!(
                        "`{}` applies every distinct match at once: it takes no match number",
                        rule.name
                    ),
                )
                .with_help("to apply one match, give the rule itself: `apply(r, s, k)`"));
        }
        let m = matches_of(i, a, &rule, &design, 1)?;
        if m.transforms.is_empty() {
            return Err(no_match(a, &rule));
        }
        return Ok(Value::shape(apply_parallel(
            &design,
            &rule.lhs,
            &rule.rhs,
            &m.first_of_each(),
        )));
    }
    let k = if a.has(2) {
        a.int_in(2, 0, i64::MAX / 2)? as usize
    } else {
        0
    };
    let m = matches_of(i, a, &rule, &design, 1)?;
    if m.transforms.is_empty() {
        return Err(no_match(a, &rule));
    }
    let Some(t) = m.transforms.get(k) else {
        return Err(no_such_match(a, &rule.name, m.transforms.len()));
    };
    Ok(Value::shape(apply_once(&design, &rule.lhs, &rule.rhs, t)))
}

/// `apply_all(rule, shape, each)`: matches at once, on the same shape. `each: "subshape"`
/// (the default) applies one transformation per distinct subshape, the first in canonical
/// order; `each: "transformation"` applies under every transformation.
fn apply_all(i: &mut Interp, a: &Args) -> R {
    let rule = rule_arg(a, 0)?;
    if let Some(sides) = &rule.planes {
        return plane_rules::run(i, a, &rule, sides, plane_rules::Use::ApplyAll);
    }
    let design = a.shape(1)?;
    let every = if a.has(2) {
        match a.string(2)?.as_ref() {
            "subshape" => false,
            "transformation" => true,
            other => {
                return Err(a.error(
                    2,
                    RANGE,
                    format!("`each` is \"subshape\" or \"transformation\", found \"{other}\""),
                )
                .with_help("\"subshape\" applies once per distinct part, \"transformation\" under every matching transformation"))
            }
        }
    } else {
        false
    };
    let m = matches_of(i, a, &rule, &design, 1)?;
    if m.transforms.is_empty() {
        return Err(no_match(a, &rule));
    }
    let ts = if every {
        m.transforms.clone()
    } else {
        m.first_of_each()
    };
    Ok(Value::shape(apply_parallel(
        &design, &rule.lhs, &rule.rhs, &ts,
    )))
}

/// `repeat(rule, shape, limit)`: apply the first match until none is left.
fn repeat(i: &mut Interp, a: &Args) -> R {
    let rule = rule_arg(a, 0)?;
    if let Some(sides) = &rule.planes {
        return plane_rules::run(i, a, &rule, sides, plane_rules::Use::Repeat);
    }
    let mut design = a.shape(1)?;
    let limit = if a.has(2) {
        a.int_in(2, 1, 1_000_000)? as usize
    } else {
        100
    };
    for _ in 0..limit {
        let m = matches_of(i, a, &rule, &design, 1)?;
        let Some(t) = m.transforms.first() else {
            return Ok(Value::Shape(design));
        };
        design = Arc::new(apply_once(&design, &rule.lhs, &rule.rhs, t));
    }
    Err(a.error(
        2,
        STEP_LIMIT,
        format!("rule `{}` still matches after {limit} steps", rule.name),
    )
    .with_help("the rule may never stop matching (its right side contains its left side); raise `limit` if it should stop later"))
}

/// A small deterministic generator: the same seed picks the same matches.
pub(super) fn splitmix(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// `apply_random(rule, shape, seed)`: apply a match chosen by the seed.
fn apply_random(i: &mut Interp, a: &Args) -> R {
    let rule = rule_arg(a, 0)?;
    if let Some(sides) = &rule.planes {
        return plane_rules::run(i, a, &rule, sides, plane_rules::Use::ApplyRandom);
    }
    let design = a.shape(1)?;
    let mut seed = a.int_in(2, 0, i64::MAX)? as u64;
    let m = matches_of(i, a, &rule, &design, 1)?;
    if m.transforms.is_empty() {
        return Err(no_match(a, &rule));
    }
    let k = (splitmix(&mut seed) % m.transforms.len() as u64) as usize;
    Ok(Value::shape(apply_once(
        &design,
        &rule.lhs,
        &rule.rhs,
        &m.transforms[k],
    )))
}

/// `derive(shape, rules, mode, seed)`: apply a sequence of rules, one step each, recording
/// every step. A step never leaves the shape as it was: it takes the first match in canonical
/// order ("first", the default) — or, with "random", the match the seed picks, then the next
/// ones round — whose application changes the shape, and a rule whose every match changes
/// nothing stops the derivation (`mgr::rule::no-change`). An item `all(rule)` is a parallel
/// step: every distinct match at once.
fn derive(i: &mut Interp, a: &Args) -> R {
    let initial = match a.value(0).and_then(Design::of_value) {
        Some(d) => d,
        None => Design::Lines(a.shape(0)?),
    };
    let list = a.list(1)?;
    let mode = if a.has(2) {
        a.string(2)?.to_string()
    } else {
        "first".into()
    };
    if mode != "first" && mode != "random" {
        return Err(a.error(
            2,
            RANGE,
            format!("`mode` is \"first\" or \"random\", found \"{mode}\""),
        ));
    }
    let mut seed = if a.has(3) {
        a.int_in(3, 0, i64::MAX)? as u64
    } else {
        0
    };
    let mut rules = Vec::with_capacity(list.len());
    for v in list.iter() {
        match v {
            Value::Rule(r) => rules.push(r.clone()),
            other => {
                return Err(a.error(
                    1,
                    TYPE,
                    format!(
                        "`derive` takes a list of rules, but it holds {}",
                        other.type_name()
                    ),
                ))
            }
        }
    }
    // A derivation keeps to one algebra: the initial design's, or (labelled points alone) the
    // first rule's.
    let initial = match rules.first() {
        Some(r) if initial.lines().is_some_and(|s| s.algebra().is_none()) => {
            initial.for_rule(r).unwrap_or(initial)
        }
        _ => initial,
    };
    if let Some(r) = rules
        .iter()
        .find(|r| r.planes.is_some() != initial.plane().is_some())
    {
        return Err(a
            .error(1, design::CODE_MIXED, design::mixed(r, &initial))
            .with_help(design::MIXED_HELP));
    }
    let mut d = Derivation {
        initial,
        steps: Vec::new(),
    };
    for rule in &rules {
        let current = d.last();
        let n = d.steps.len() + 1;
        let m = design_matches(i, a, rule, &current)?;
        if m.transforms.is_empty() {
            return Err(a.error(
                1,
                NO_MATCH,
                format!(
                    "step {n} of the derivation: rule `{}` does not match",
                    rule.name
                ),
            ));
        }
        let unchanged = || {
            let what = if rule.parallel {
                "applied at every match at once, it"
            } else if m.transforms.len() == 1 {
                "its one match"
            } else {
                "every one of its matches"
            };
            a.error(
                1,
                NO_CHANGE,
                format!(
                    "step {n} of the derivation: rule `{}` matches, but {what} leaves the shape as it was",
                    rule.name
                ),
            )
            .with_help("a step must change the shape: the rule's right side may already be there, or contain its left side unchanged")
        };
        let applied = |ts: &[crate::geom::Similarity]| {
            design::apply_all_at(rule, &current, ts).map_err(|m| a.error(1, design::CODE_MIXED, m))
        };
        let s = if rule.parallel {
            let ts = first_of_each(&m);
            let after = applied(&ts)?;
            if after.same_as(&current) {
                return Err(unchanged());
            }
            match (&current, &after) {
                (Design::Lines(before), Design::Lines(lines)) => {
                    Step::parallel(rule, &ts, before.clone(), lines.clone())
                        .map_err(|why| a.error(1, NO_MATCH, format!("step {n}: {why}")))?
                }
                _ => Step::plane_parallel(rule, current.clone(), after),
            }
        } else {
            let count = m.transforms.len();
            let start = if mode == "random" {
                (splitmix(&mut seed) % count as u64) as usize
            } else {
                0
            };
            let mut changing = None;
            for k in (0..count).map(|i| (start + i) % count) {
                let t = m.transforms[k];
                let after = design::apply_at(rule, &current, &t)
                    .map_err(|m| a.error(1, design::CODE_MIXED, m))?;
                if !after.same_as(&current) {
                    changing = Some((k, t, after));
                    break;
                }
            }
            let Some((k, transform, after)) = changing else {
                return Err(unchanged());
            };
            Step {
                rule: rule.clone(),
                index: k,
                transform,
                before: current.clone(),
                after,
            }
        };
        d.steps.push(s);
    }
    Ok(Value::Derivation(Rc::new(d)))
}

/// The matches of a step of `derive`, their work charged as the rule builtins charge it.
fn design_matches(
    interp: &mut Interp,
    a: &Args,
    rule: &Rule,
    current: &Design,
) -> Result<Matches, Diagnostic> {
    match current {
        Design::Lines(s) => matches_of(interp, a, rule, s, 0),
        Design::Plane(r) => match &rule.planes {
            Some(sides) => plane_rules::matches_of(interp, a, rule, sides, r),
            None => Err(a
                .error(1, design::CODE_MIXED, design::mixed(rule, current))
                .with_help(design::MIXED_HELP)),
        },
    }
}

/// `all(rule)`: the rule as a parallel step (every distinct match at once), in `derive` and
/// `apply`.
fn all(_: &mut Interp, a: &Args) -> R {
    let rule = rule_arg(a, 0)?;
    Ok(Value::Rule(Rc::new(Rule {
        parallel: true,
        ..(*rule).clone()
    })))
}

fn lhs(_: &mut Interp, a: &Args) -> R {
    Ok(Value::Shape(rule_arg(a, 0)?.lhs.clone()))
}

fn rhs(_: &mut Interp, a: &Args) -> R {
    Ok(Value::Shape(rule_arg(a, 0)?.rhs.clone()))
}

pub static BUILTINS: &[Builtin] = &[
    Builtin { name: "matches", params: &[req("rule", Ty::Any), req("shape", Ty::Shape)], variadic: false, ret: Ty::List, doc: "the matched part for every transformation that embeds the rule's left side, in canonical order", run: matches },
    Builtin { name: "subshapes", params: &[req("rule", Ty::Any), req("shape", Ty::Shape)], variadic: false, ret: Ty::List, doc: "the distinct parts the rule's left side matches", run: subshapes },
    Builtin { name: "apply", params: &[req("rule", Ty::Any), req("shape", Ty::Shape), opt("k", Ty::Number)], variadic: false, ret: Ty::Shape, doc: "apply match k (default 0): (C − t(lhs)) + t(rhs)", run: apply },
    Builtin { name: "apply_all", params: &[req("rule", Ty::Any), req("shape", Ty::Shape), opt("each", Ty::Str)], variadic: false, ret: Ty::Shape, doc: "apply matches at once, on the same shape: `each` \"subshape\" (default: the first transformation of each distinct subshape) or \"transformation\" (every one)", run: apply_all },
    Builtin { name: "repeat", params: &[req("rule", Ty::Any), req("shape", Ty::Shape), opt("limit", Ty::Number)], variadic: false, ret: Ty::Shape, doc: "apply the first match until there is none (at most `limit` steps, default 100)", run: repeat },
    Builtin { name: "apply_random", params: &[req("rule", Ty::Any), req("shape", Ty::Shape), req("seed", Ty::Number)], variadic: false, ret: Ty::Shape, doc: "apply a match chosen by the seed (the same seed, the same match)", run: apply_random },
    Builtin { name: "derive", params: &[req("shape", Ty::Shape), req("rules", Ty::List), opt("mode", Ty::Str), opt("seed", Ty::Number)], variadic: false, ret: Ty::Any, doc: "apply the rules in order, one step each, recording the derivation: the first match (`mode` \"first\") or a seeded one (\"random\") whose application changes the shape; `all(rule)` applies every distinct match at once; a region is derived with plane rules", run: derive },
    Builtin { name: "all", params: &[req("rule", Ty::Any)], variadic: false, ret: Ty::Any, doc: "a rule as a parallel step of `derive` or `apply`: every distinct match at once", run: all },
    Builtin { name: "lhs", params: &[req("rule", Ty::Any)], variadic: false, ret: Ty::Shape, doc: "a rule's left side", run: lhs },
    Builtin { name: "rhs", params: &[req("rule", Ty::Any)], variadic: false, ret: Ty::Shape, doc: "a rule's right side", run: rhs },
];
