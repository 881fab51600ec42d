//! Rules in the language: application modes, derivations and their replay, rule checks.

use mgr::diag::SourceFile;
use mgr::eval::{run_source, Loader, Outcome, Value};

fn run(src: &str) -> Outcome {
    run_source(&SourceFile::new("test.mgr", src), Loader::default())
}

fn ok(src: &str) -> Outcome {
    let out = run(src);
    let shown: String = out.diagnostics.iter().map(|d| d.render_plain()).collect();
    assert!(!out.has_errors(), "{shown}");
    out
}

fn error_code(src: &str) -> &'static str {
    let out = run(src);
    out.diagnostics
        .iter()
        .find(|d| d.is_error())
        .map(|d| d.code)
        .unwrap_or("no error")
}

const SQUARES: &str = r#"
let sq = polygon([(0, 0), (10, 0), (10, 10), (0, 10)])
let diamond = polygon([(5, 0), (10, 5), (5, 10), (0, 5)])
rule inset: sq => sq + diamond with group: "isometry"
"#;

#[test]
fn parallel_application_equals_sequential_when_matches_do_not_overlap() {
    // The label is used up by each application, so the first match moves on each time.
    let out = ok(&format!(
        "{SQUARES}
let marked = sq + label((5, 5), \"x\")
rule fill: marked => sq + diamond with group: \"isometry\"
let three = marked + translate(marked, vec(20, 0)) + translate(marked, vec(40, 0))
let all = apply_all(fill, three)
let one_by_one = apply(fill, apply(fill, apply(fill, three, 0), 0), 0)
assert(len(subshapes(fill, three)) == 3)
all == one_by_one"
    ));
    assert!(
        matches!(out.value, Some(Value::Bool(true))),
        "{:?}",
        out.value
    );
}

#[test]
fn a_derivation_replays_exactly() {
    let out = ok(&format!(
        "{SQUARES}
let two = sq + translate(sq, vec(5, 5))
let d = derive(two, [inset, inset])
emit d as \"d\"
d.steps"
    ));
    assert!(matches!(out.value, Some(Value::Num(n)) if n.v == 2.0));
    let dir = std::env::temp_dir().join(format!("mgr-replay-{}", std::process::id()));
    mgr::output::write_emits(&out.emits, &dir).unwrap();
    let replay = std::fs::read_to_string(dir.join("d.replay.mgr")).unwrap();
    // The replay asserts every step's result itself.
    let again = run_source(
        &SourceFile::new("d.replay.mgr", replay.clone()),
        Loader::default(),
    );
    let shown: String = again.diagnostics.iter().map(|d| d.render_plain()).collect();
    assert!(!again.has_errors(), "{shown}");
    let json = std::fs::read_to_string(dir.join("d.json")).unwrap();
    assert_eq!(json.matches("\"rule\": \"inset\"").count(), 2);
    // The strip names the rule on every arrow, and so does the replay's own strip.
    assert!(
        replay.contains("emit [s0, inset, s1, inset, s2] as \"d\""),
        "{replay}"
    );
    let strip = std::fs::read_to_string(dir.join("d.svg")).unwrap();
    assert_eq!(strip.matches(">inset</text>").count(), 2, "{strip}");
}

#[test]
fn a_derivation_skips_matches_that_change_nothing() {
    // One square has two diagonals: the second step takes the other one (match 0 would draw
    // the first again), and a third has nothing left to change.
    let cross = "let sq = polygon([(0, 0), (10, 0), (10, 10), (0, 10)])
rule cross: sq => sq + segment((0, 0), (10, 10))
";
    let out = ok(&format!(
        "{cross}let d = derive(sq, [cross, cross])
d"
    ));
    let Some(Value::Derivation(d)) = out.value else {
        panic!("a derivation");
    };
    assert_eq!(d.steps[0].index, 0);
    assert_ne!(d.steps[1].index, 0, "match 0 changes nothing at step 2");
    assert_eq!(
        d.last().outline().element_count(),
        6,
        "four sides and two diagonals"
    );
    for s in &d.steps {
        assert!(!s.after.same_as(&s.before));
    }
    assert_eq!(
        error_code(&format!("{cross}derive(sq, [cross, cross, cross])")),
        "mgr::rule::no-change"
    );
    // Random choice skips the same way: every seed gives two changing steps.
    for seed in 0..8 {
        let out = ok(&format!(
            "{cross}derive(sq, [cross, cross], mode: \"random\", seed: {seed})"
        ));
        let Some(Value::Derivation(d)) = out.value else {
            panic!("a derivation");
        };
        assert_eq!(d.last().outline().element_count(), 6, "seed {seed}");
    }
}

#[test]
fn a_parallel_step_applies_every_distinct_match_and_replays() {
    let out = ok(&format!(
        "{SQUARES}
let two = sq + translate(sq, vec(5, 5))
let d = derive(two, [all(inset)])
emit d as \"p\"
d"
    ));
    let Some(Value::Derivation(d)) = &out.value else {
        panic!("a derivation");
    };
    assert_eq!(d.steps.len(), 1);
    assert_eq!(d.steps[0].rule.name, "inset_all");
    // Both squares got their diamond in one step, as `apply_all` gives.
    let both = ok(&format!(
        "{SQUARES}
let two = sq + translate(sq, vec(5, 5))
apply_all(inset, two)"
    ));
    let Some(Value::Shape(sequential)) = both.value else {
        panic!("a shape");
    };
    assert!(d.last().outline().same_as(&sequential));
    // `apply` takes the parallel form the same way, never as the plain rule.
    let applied = ok(&format!(
        "{SQUARES}
let two = sq + translate(sq, vec(5, 5))
apply(all(inset), two)"
    ));
    let Some(Value::Shape(applied)) = applied.value else {
        panic!("a shape");
    };
    assert!(applied.same_as(&sequential));
    let dir = std::env::temp_dir().join(format!("mgr-parallel-{}", std::process::id()));
    mgr::output::write_emits(&out.emits, &dir).unwrap();
    let replay = std::fs::read_to_string(dir.join("p.replay.mgr")).unwrap();
    let again = run_source(&SourceFile::new("p.replay.mgr", replay), Loader::default());
    let shown: String = again.diagnostics.iter().map(|d| d.render_plain()).collect();
    assert!(!again.has_errors(), "{shown}");
}

#[test]
fn repeat_stops_at_the_step_limit_with_a_diagnostic() {
    // The right side contains the left side: the rule never stops matching.
    assert_eq!(
        error_code(&format!("{SQUARES}\nlet s = repeat(inset, sq, 5)")),
        "mgr::rule::step-limit"
    );
}

#[test]
fn repeat_runs_until_no_match() {
    let out = ok(r#"
let sq = polygon([(0, 0), (10, 0), (10, 10), (0, 10)])
let mark = label((5, 5), "x")
rule unmark: sq + mark => sq with group: "isometry"
let marked = sq + mark + translate(sq + mark, vec(20, 0))
let clean = repeat(unmark, marked)
len(labels(clean))
"#);
    assert!(matches!(out.value, Some(Value::Num(n)) if n.v == 0.0));
}

#[test]
fn rule_mistakes_are_diagnostics() {
    assert_eq!(
        error_code(&format!(
            "{SQUARES}\nlet s = apply(inset, circle((0, 0), 5))"
        )),
        "mgr::rule::no-match"
    );
    assert_eq!(
        error_code(&format!("{SQUARES}\nlet s = apply(inset, empty)")),
        "mgr::rule::empty-design"
    );
    assert_eq!(
        error_code(&format!("{SQUARES}\nlet s = apply(inset, sq, 99)")),
        "mgr::eval::out-of-range"
    );
    assert_eq!(
        error_code("rule r: polygon([(0,0),(1,0),(0,1)]) => empty with group: \"shear\""),
        "mgr::rule::unknown-group"
    );
    assert_eq!(
        error_code(
            "rule r: polygon([(0,0),(1,0),(0,1)]) => empty with group: \"isometry\", scale: 1..2"
        ),
        "mgr::rule::option"
    );
    assert_eq!(
        error_code("rule r: circle((0, 0), 1) => empty"),
        "mgr::rule::indeterminate"
    );
}

#[test]
fn declared_labels_may_be_introduced() {
    ok(r#"
let sq = polygon([(0, 0), (10, 0), (10, 10), (0, 10)])
rule mark: sq => sq + label((5, 5), "y") with labels: ["y"]
let s = apply(mark, sq)
assert(len(labels(s)) == 1)
"#);
}

#[test]
fn random_application_is_reproducible() {
    let out = ok(&format!(
        "{SQUARES}
let grid = sum(for i in 0..3 {{ translate(sq, vec(i * 10, 0)) }})
apply_random(inset, grid, 7) == apply_random(inset, grid, 7)"
    ));
    assert!(matches!(out.value, Some(Value::Bool(true))));
}

#[test]
fn vector_and_list_helpers() {
    let out = ok("[dot(vec(1, 2), vec(3, 4)) == 11, unit(vec(3, 4), 10mm) == vec(6, 8), flatten([[1, [2, 3]], [4]]) == [1, 2, 3, 4]]");
    match out.value {
        Some(Value::List(items)) => assert!(items.iter().all(|v| matches!(v, Value::Bool(true)))),
        _ => panic!("a list"),
    }
}

use crate::common;

/// A unit square (10 wide) with `x` at one corner, and a square with `x` at every corner.
const LABELLED: &str = r#"
let sq = polygon([(0, 0), (10, 0), (10, 10), (0, 10)])
let x = label((0, 0), "x")
let all_x = sq + label((0, 0), "x") + label((10, 0), "x") + label((10, 10), "x") + label((0, 10), "x")
"#;

#[test]
fn a_labelled_corner_is_four_subshapes_and_apply_all_rewrites_each() {
    // The half-diagonal at `x` is symmetric like the left side (the diagonal through `x`).
    let n = common::program::numbers(&format!(
        "{LABELLED}
rule r: sq + x => sq + x + line((0, 0), (5, 5))
[len(subshapes(r, all_x)), len(matches(r, all_x)), len(apply_all(r, all_x)), len(apply_all(r, all_x, each: \"transformation\"))]"
    ));
    // 4 sides + 4 labelled points + 2 diagonals (two half-diagonals on each).
    assert_eq!(n, vec![4.0, 8.0, 10.0, 10.0]);
}

#[test]
fn a_right_side_without_the_left_sides_symmetry_is_warned_about() {
    // The square's eight symmetries take the half-diagonal to four places.
    let out = ok("let sq = polygon([(0, 0), (10, 0), (10, 10), (0, 10)])
rule r: sq => sq + line((0, 0), (5, 5))");
    let w: Vec<_> = out
        .diagnostics
        .iter()
        .filter(|d| d.code == "mgr::rule::asymmetric")
        .collect();
    assert_eq!(
        w.len(),
        1,
        "{:?}",
        out.diagnostics.iter().map(|d| d.code).collect::<Vec<_>>()
    );
    assert!(
        w[0].message.contains("4 different results"),
        "{}",
        w[0].message
    );
    // With `x` fixing the corner the rule is symmetric: no warning.
    let out = ok(&format!(
        "{LABELLED}\nrule r: sq + x => sq + x + line((0, 0), (5, 5))"
    ));
    assert!(out
        .diagnostics
        .iter()
        .all(|d| d.code != "mgr::rule::asymmetric"));
    // Every transformation at once: the half-diagonals at all four corners, the full two
    // diagonals.
    let n = common::program::numbers(
        "let sq = polygon([(0, 0), (10, 0), (10, 10), (0, 10)])
rule r: sq => sq + line((0, 0), (5, 5))
[len(apply_all(r, sq)), len(apply_all(r, sq, each: \"transformation\"))]",
    );
    assert_eq!(n, vec![5.0, 6.0]);
    assert_eq!(
        error_code("let sq = polygon([(0, 0), (10, 0), (10, 10), (0, 10)])\nrule r: sq => sq\nlet s = apply_all(r, sq, each: \"part\")"),
        "mgr::eval::out-of-range"
    );
}

#[test]
fn affine_groups_take_lines_only() {
    assert_eq!(
        error_code("rule r: circle((0, 0), 5) + line((0, 0), (5, 0)) + line((0, 0), (0, 5)) => empty with group: \"affine\""),
        "mgr::rule::group-needs-lines"
    );
    assert_eq!(
        error_code(
            "rule r: polygon([(0, 0), (1, 0), (0, 1)]) => circle((0, 0), 1) with group: \"linear\""
        ),
        "mgr::rule::group-needs-lines"
    );
    assert_eq!(
        error_code(
            "rule r: line((0, 0), (1, 0)) + line((0, 1), (1, 1)) => empty with group: \"affine\""
        ),
        "mgr::rule::indeterminate"
    );
    // A square under affine maps: every rectangle of a 2×1 grid (two cells and the whole).
    let n = common::program::numbers(
        "rule r: polygon([(0, 0), (1, 0), (1, 1), (0, 1)]) => empty with group: \"affine\"
let g = polygon([(0, 0), (20, 0), (20, 10), (0, 10)]) + line((10, 0), (10, 10))
[len(subshapes(r, g)), len(matches(r, g))]",
    );
    assert_eq!(n, vec![3.0, 24.0]);
}

#[test]
fn the_order_of_matches_depends_on_the_shape_alone() {
    // `a` and `b` are one shape built through different transformations of one subshape.
    let out = ok("let sq = polygon([(0, 0), (10, 0), (10, 10), (0, 10)])
let s0 = rotate(sq + translate(sq, vec(10, 0)) + translate(sq, vec(0, 10)), 0.3rad)
rule r: sq => sq + polygon([(2, 2), (8, 2), (8, 8), (2, 8)])
rule q: sq => sq
let a = apply(r, s0)
let b = apply(r, s0, 7)
[a == b, matches(q, a)[0] == matches(q, b)[0], matches(q, a)[5] == matches(q, b)[5]]");
    let Some(Value::List(items)) = out.value else {
        panic!("no list")
    };
    for (i, it) in items.iter().enumerate() {
        assert!(matches!(it, Value::Bool(true)), "item {i}: {it:?}");
    }
}
