//! The thesis's chapter-3 patterns I–VIII as example programs: the facts the thesis states
//! (or that follow from its constructions) checked on what the programs compute — the two
//! processes of Patterns I and II ending in one shape, the symmetries, and the emergent parts
//! the matcher counts.

use mgr::diag::SourceFile;
use mgr::eval::{run_source, Loader, Outcome, Value};
use mgr::shape::Shape;

fn run_example(name: &str) -> Outcome {
    let path = format!("examples/{name}.mgr");
    let text = std::fs::read_to_string(&path).unwrap();
    let out = run_source(&SourceFile::new(path.clone(), text), Loader::default());
    let shown: String = out.diagnostics.iter().map(|d| d.render_plain()).collect();
    assert!(!out.has_errors(), "{path}:\n{shown}");
    out
}

/// The shape a program ends with (its last expression statement).
fn final_shape(out: &Outcome) -> std::sync::Arc<Shape> {
    match &out.value {
        Some(Value::Shape(s)) => s.clone(),
        other => panic!("the program should end with a shape, found {other:?}"),
    }
}

/// The numbers a program printed after `key` on one line (`print("key", n, "other", m)`).
fn printed_numbers(out: &Outcome, key: &str) -> Vec<f64> {
    let line = out
        .printed
        .iter()
        .find(|l| l.starts_with(key))
        .unwrap_or_else(|| panic!("nothing printed starting with {key:?}: {:?}", out.printed));
    line[key.len()..]
        .split_whitespace()
        .filter_map(|w| w.parse::<f64>().ok())
        .collect()
}

#[test]
fn both_processes_of_patterns_one_and_two_give_the_same_initial_shape_at_the_agreeing_radius() {
    let a = run_example("pattern-1-2-process-a");
    let b = run_example("pattern-1-2-process-b");
    let fa = final_shape(&a);
    let [by_text, agreeing] = final_shapes(&b);
    assert!(!fa.is_empty());
    assert!(
        fa.same_as(&agreeing),
        "process A:\n{}\nprocess B at 7r/9:\n{}",
        fa.listing(),
        agreeing.listing()
    );
    assert_eq!(fa.listing(), agreeing.listing());
    // The text's radius, r(√3 − 1), gives wider bands: a different shape.
    assert!(
        !fa.same_as(&by_text),
        "the text's radius should not reach process A's shape"
    );
    assert_eq!(
        by_text.elements().len(),
        fa.elements().len(),
        "the same layout of lines"
    );
}

/// The two shapes a program ends with (`[a, b]`).
fn final_shapes(out: &Outcome) -> [std::sync::Arc<Shape>; 2] {
    match &out.value {
        Some(Value::List(items)) => match items.as_slice() {
            [Value::Shape(a), Value::Shape(b)] => [a.clone(), b.clone()],
            other => panic!("the program should end with two shapes, found {other:?}"),
        },
        other => panic!("the program should end with two shapes, found {other:?}"),
    }
}

#[test]
fn hexagons_tessellated_on_the_six_fold_grid_make_triangles_and_rhombuses() {
    let a = run_example("pattern-1-2-process-a");
    // 12 whole unit triangles and 18 unit rhombuses (reasoned in the program's comments).
    assert_eq!(
        printed_numbers(&a, "step 2 emergent:"),
        vec![12.0, 18.0],
        "{:?}",
        a.printed
    );
    // The tessellated field: 7 whole six-pointed stars and 7 whole 7r/9 hexagons.
    assert_eq!(printed_numbers(&a, "step 7 emergent:"), vec![7.0, 7.0]);
}

#[test]
fn pattern_three_and_its_variations() {
    let out = run_example("pattern-3");
    // The two squares' eight star points, the octagon inside them, the eight kites where
    // neighbouring hexagons overlap.
    assert_eq!(
        printed_numbers(&out, "pattern 3 emergent:"),
        vec![8.0, 1.0, 8.0]
    );
    // Variation 2: one kite inside every hexagon between the sixteen new lines.
    assert_eq!(
        printed_numbers(&out, "pattern 3 variation 2 emergent:"),
        vec![8.0]
    );
    let emitted: Vec<&str> = out.emits.iter().map(|e| e.name.as_str()).collect();
    for name in [
        "pattern-3",
        "pattern-3-variation-2",
        "pattern-3-variation-3",
        "pattern-3-variation-4",
    ] {
        assert!(emitted.contains(&name), "{name} in {emitted:?}");
    }
}

#[test]
fn hexagons_that_do_not_touch_make_nothing_new() {
    let out = run_example("pattern-4");
    assert_eq!(
        printed_numbers(&out, "pattern 4 emergent:"),
        vec![19.0, 0.0, 0.0]
    );
    assert_eq!(final_shape(&out).element_count(), 114);
}

#[test]
fn octagons_on_the_eight_fold_grid() {
    let out = run_example("pattern-5");
    // 8 squares, 16 rhombuses (8 of them the star at the centre), only the 9 drawn octagons.
    assert_eq!(
        printed_numbers(&out, "pattern 5 emergent:"),
        vec![8.0, 16.0, 9.0]
    );
}

#[test]
fn hexagons_with_twelve_fold_symmetry() {
    let out = run_example("pattern-6");
    // 12 kites (the twelve-pointed star), 24 rhombuses, 12 drawn + 2 emergent hexagons, no
    // square and no triangle.
    assert_eq!(
        printed_numbers(&out, "pattern 6 emergent:"),
        vec![12.0, 24.0, 14.0, 0.0, 0.0]
    );
}

#[test]
fn pentagons_and_hexagons_make_half_bow_ties() {
    let out = run_example("pattern-7");
    assert_eq!(
        printed_numbers(&out, "pattern 7 emergent:"),
        vec![10.0, 1.0]
    );
}

#[test]
fn pattern_eight_has_three_symmetries() {
    let out = run_example("pattern-8");
    assert_eq!(
        printed_numbers(&out, "pattern 8 emergent:"),
        vec![8.0, 25.0, 24.0]
    );
}

/// The second process written as six shape rules (`pattern-1-2-process-b-rules.mgr`), each
/// ordered by a state label: `mgr explore --derive` reaches one design per depth, and the last
/// has the canonical key of the first process's initial shape; the text's compass radius gives
/// another design, with another key.
#[test]
fn process_b_as_rules_derives_the_first_processes_shape_by_its_canonical_key() {
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("process-b-rules");
    let _ = std::fs::remove_dir_all(&out);
    let rules: Vec<String> = (1..=6).map(|k| format!("step{k}")).collect();
    let (lang, _) = mgr::explore::derive(&mgr::explore::DeriveRequest {
        program: std::path::Path::new("examples/pattern-1-2-process-b-rules.mgr"),
        out: &out,
        from: "b0",
        rules: &rules,
        depth: 6,
        max: 100,
    })
    .unwrap_or_else(|d| {
        panic!(
            "{:?}",
            d.iter().map(|d| d.render_plain()).collect::<Vec<_>>()
        )
    });
    assert_eq!(lang.counts, [1; 7], "one design per step");
    let keys: Vec<&str> = lang.designs.iter().map(|d| d.key.as_str()).collect();
    let isometry = mgr::rules::Group {
        kind: mgr::rules::GroupKind::Isometry,
        reflections: true,
        scale: None,
    };
    let key = |s: &Shape| mgr::explore::canon::key(s, &isometry).unwrap();
    let a = key(&final_shape(&run_example("pattern-1-2-process-a")));
    assert_eq!(keys[6], a, "the rules reach the first process's shape");
    assert!(!keys[..6].contains(&a.as_str()), "and no step before does");
    let [by_text, agreeing] = final_shapes(&run_example("pattern-1-2-process-b"));
    assert_eq!(key(&agreeing), a);
    assert_ne!(key(&by_text), a, "another design, another key");
    assert!(
        std::fs::read(out.join("depth-6.png")).unwrap()
            == std::fs::read("examples/out/pattern-1-2-process-b-rules-depth-6.png")
                .unwrap_or_default(),
        "examples/out/pattern-1-2-process-b-rules-depth-6.png is out of date: copy {} there",
        out.join("depth-6.png").display()
    );
}
