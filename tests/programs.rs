//! Programs with mistakes, one per kind: each must fail with a diagnostic (never a panic), and
//! what the user sees is snapshotted. Also the `mgr` binary's exit status on them.

use std::path::Path;

use mgr::diag::SourceFile;
use mgr::eval::{run_source, Loader};

fn diagnostics_of(path: &Path) -> String {
    let text = std::fs::read_to_string(path).expect("fixture is readable");
    let name = format!(
        "tests/fixtures/check/{}",
        path.file_name().unwrap().to_string_lossy()
    );
    let file = SourceFile::new(name, text);
    let out = run_source(&file, Loader::default());
    assert!(
        out.has_errors(),
        "{} should fail but ran cleanly",
        path.display()
    );
    out.diagnostics
        .iter()
        .map(|d| format!("[{}]\n{}", d.code, d.render_plain()))
        .collect()
}

/// One test per broken program, named after its fixture, so a failure names the input.
macro_rules! broken_programs {
    ($($test:ident => $name:literal,)*) => {
        $(
            #[test]
            fn $test() {
                let path = Path::new("tests/fixtures/check").join(concat!($name, ".mgr"));
                insta::assert_snapshot!(concat!("check__", $name), diagnostics_of(&path));
            }
        )*

        /// Every fixture in the folder has its test above (a new one must be listed).
        #[test]
        fn every_fixture_has_its_test() {
            let listed = [$($name),*];
            let mut missing: Vec<String> = std::fs::read_dir("tests/fixtures/check")
                .unwrap()
                .map(|e| e.unwrap().path())
                .filter(|p| p.extension().is_some_and(|e| e == "mgr"))
                .map(|p| p.file_stem().unwrap().to_string_lossy().to_string())
                .filter(|n| !listed.contains(&n.as_str()))
                .collect();
            missing.sort();
            let lines: Vec<String> = missing
                .iter()
                .map(|n| format!("    {} => \"{n}\",", n.replace('-', "_")))
                .collect();
            assert!(
                missing.is_empty(),
                "fixtures without a test; add to `broken_programs!` in tests/programs.rs:\n{}",
                lines.join("\n")
            );
        }
    };
}

broken_programs! {
    condition_not_boolean => "condition-not-boolean",
    duplicate_output => "duplicate-output",
    emit_a_number => "emit-a-number",
    endless_recursion => "endless-recursion",
    failed_assertion => "failed-assertion",
    grid_fold_zero => "grid-fold-zero",
    indeterminate_rule => "indeterminate-rule",
    index_out_of_range => "index-out-of-range",
    labels_not_strings => "labels-not-strings",
    mixed_algebras => "mixed-algebras",
    negative_scale => "negative-scale",
    negative_section_depth => "negative-section-depth",
    number_for_shape => "number-for-shape",
    overflowing_product => "overflowing-product",
    parallel_lines => "parallel-lines",
    phase_function_returns_a_shape => "phase-function-returns-a-shape",
    power_without_a_result => "power-without-a-result",
    section_of_a_job => "section-of-a-job",
    segment_too_long => "segment-too-long",
    stepdown_too_fine => "stepdown-too-fine",
    stepover_too_fine => "stepover-too-fine",
    stone_too_fine => "stone-too-fine",
    two_gon => "two-gon",
    undeclared_label => "undeclared-label",
    undefined_name => "undefined-name",
    units_disagree => "units-disagree",
    unknown_argument => "unknown-argument",
    unknown_module => "unknown-module",
    use_a_device => "use-a-device",
    wrong_arity => "wrong-arity",
    zero_radius => "zero-radius",
}

#[test]
fn the_binary_exits_1_on_a_broken_program() {
    let exe = env!("CARGO_BIN_EXE_mgr");
    let out_dir = std::env::temp_dir().join(format!("mgr-exit-{}", std::process::id()));
    let out_dir = out_dir.to_string_lossy().to_string();
    for args in [
        vec!["check", "tests/fixtures/check/undefined-name.mgr"],
        vec![
            "run",
            "tests/fixtures/check/zero-radius.mgr",
            "--out",
            &out_dir,
        ],
        vec![
            "run",
            "tests/fixtures/parse/err/unterminated_string.mgr",
            "--out",
            &out_dir,
        ],
        vec![
            "run",
            "tests/fixtures/check/no-such-file.mgr",
            "--out",
            &out_dir,
        ],
    ] {
        let out = std::process::Command::new(exe)
            .args(&args)
            .output()
            .expect("mgr runs");
        assert_eq!(out.status.code(), Some(1), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(
            stderr.contains("mgr::"),
            "a diagnostic code is shown: {stderr}"
        );
        assert!(!stderr.contains("panicked"), "{stderr}");
    }
}

#[test]
fn every_stdlib_module_checks_cleanly() {
    for (name, text) in mgr::eval::modules::STDLIB {
        let file = SourceFile::new(format!("stdlib/{name}.mgr"), *text);
        let diags = mgr::eval::check_source(&file, &Loader::default());
        let shown: String = diags.iter().map(|d| d.render_plain()).collect();
        assert!(diags.is_empty(), "{shown}");
        let out = run_source(&file, Loader::default());
        assert!(!out.has_errors(), "stdlib/{name}.mgr does not run");
    }
}

#[test]
fn a_schema_blames_its_caller_for_a_bad_parameter() {
    for (src, needle) in [
        (
            "use tessellation\nlet t = radial(circle((5, 0), 1), 0)",
            "`n` (the fold)",
        ),
        (
            "use addition\nlet t = polygons_in(grid((0, 0), 10, 6), 2)",
            "`sides`",
        ),
        (
            "use translation\nlet t = both_sides(segment((0, 0), (1, 0)), -1)",
            "`distance`",
        ),
    ] {
        let out = run_source(&SourceFile::new("user.mgr", src), Loader::default());
        let d = out
            .diagnostics
            .iter()
            .find(|d| d.is_error())
            .expect("an error");
        assert_eq!(d.code, "mgr::eval::parameter");
        assert!(d.message.contains(needle), "{}", d.message);
        assert_eq!(
            d.source.as_ref().unwrap().name,
            "user.mgr",
            "points at the caller"
        );
    }
}
