//! The `mgr` binary as users call it: what it prints, what it writes, its exit status.

use std::process::Command;

fn mgr(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_mgr"))
        .args(args)
        .output()
        .expect("mgr runs");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn match_counts_squares_in_a_grid_program() {
    let (code, out, _) = mgr(&[
        "match",
        "tests/fixtures/match/square.svg",
        "tests/fixtures/match/grid-4.mgr",
        "--json",
    ]);
    assert_eq!(code, 0);
    // 4·5·9/6 squares of all sizes, 8 transformations each.
    insta::assert_snapshot!(out, @r#"{"subshapes": 30, "transformations": 240, "group": "similarity with reflections"}
"#);
}

#[test]
fn match_finds_the_emergent_square_and_lists_it() {
    let (code, out, _) = mgr(&[
        "match",
        "tests/fixtures/match/square.svg",
        "tests/fixtures/match/overlap.svg",
        "--group",
        "isometry",
        "--list",
    ]);
    assert_eq!(code, 0);
    insta::assert_snapshot!(out);
}

#[test]
fn match_reports_an_indeterminate_left_side() {
    let (code, _, err) = mgr(&[
        "match",
        "tests/fixtures/svg/one-line.svg",
        "tests/fixtures/match/overlap.svg",
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("mgr::rule::indeterminate"), "{err}");
}

#[test]
fn check_accepts_every_example() {
    for e in std::fs::read_dir("examples").unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "mgr") {
            let (code, _, err) = mgr(&["check", p.to_str().unwrap()]);
            assert_eq!(code, 0, "{}: {err}", p.display());
        }
    }
}

#[test]
fn render_draws_an_svg_drawing_and_a_program() {
    let dir = std::env::temp_dir().join(format!("mgr-cli-render-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let png = dir.join("overlap.png");
    let (code, _, err) = mgr(&[
        "render",
        "tests/fixtures/match/overlap.svg",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let bytes = std::fs::read(&png).unwrap();
    assert_eq!(&bytes[1..4], b"PNG");
    let svg = dir.join("grid.svg");
    let (code, _, err) = mgr(&[
        "render",
        "examples/six-fold-grid.mgr",
        "-o",
        svg.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let text = std::fs::read_to_string(&svg).unwrap();
    assert_eq!(
        text.matches("<circle").count(),
        7,
        "seven circles of the grid"
    );
    let (code, _, err) = mgr(&["render", "examples/six-fold-grid.mgr", "-o", "x.gif"]);
    assert_eq!(code, 1);
    assert!(err.contains("mgr::render::format"));
}

#[test]
fn every_command_has_help() {
    for cmd in ["check", "run", "render", "match", "sim", "repl", "builtins"] {
        let (code, out, _) = mgr(&[cmd, "--help"]);
        assert_eq!(code, 0);
        assert!(out.contains("Usage"), "{cmd}: {out}");
    }
}

#[test]
fn the_language_reference_lists_every_builtin() {
    let (code, table, _) = mgr(&["builtins", "--markdown"]);
    assert_eq!(code, 0);
    let reference = std::fs::read_to_string("grammar/README.md").unwrap();
    assert!(
        reference.contains(&table),
        "grammar/README.md is out of date: paste the output of `mgr builtins --markdown` into its Builtins section"
    );
}

#[test]
fn the_readme_tour_runs() {
    let readme = std::fs::read_to_string("README.md").unwrap();
    let blocks: Vec<&str> = readme
        .split("```mgr")
        .skip(1)
        .filter_map(|b| b.split("```").next())
        .collect();
    // What each block prints.
    let expected = [
        "3",                                   // two drawn squares and the emergent one
        "4 kinds of closed shapes at the top", // the V-carved grid's islands
    ];
    assert_eq!(blocks.len(), expected.len());
    let dir = std::env::temp_dir().join(format!("mgr-tour-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for (k, (block, want)) in blocks.iter().zip(expected).enumerate() {
        let file = dir.join(format!("tour-{k}.mgr"));
        std::fs::write(&file, block).unwrap();
        let (code, out, err) = mgr(&[
            "run",
            file.to_str().unwrap(),
            "--out",
            dir.join("out").to_str().unwrap(),
        ]);
        assert_eq!(code, 0, "block {k}: {err}");
        assert_eq!(out.trim(), want, "block {k}");
    }
}

#[test]
fn sim_reads_other_cam_programs_g_code_and_measures_the_stone() {
    let dir = std::env::temp_dir().join(format!("mgr-sim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let npy = dir.join("groove.npy");
    let png = dir.join("groove.png");
    let stl = dir.join("groove.stl");
    let (code, out, err) = mgr(&[
        "sim",
        "tests/fixtures/gcode/groove.ngc",
        "--stock",
        "40x40x10",
        "--tool",
        "1=flat:2",
        "--resolution",
        "0.1",
        "--heightmap",
        npy.to_str().unwrap(),
        "--png",
        png.to_str().unwrap(),
        "--stl",
        stl.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    // A flat groove: w·d·L + π(w/2)²·d = 60 + 3.14 mm³, two levels, the stone in one piece.
    let removed: f64 = out
        .split("\"removed_volume\": ")
        .nth(1)
        .and_then(|r| r.split(',').next())
        .and_then(|v| v.parse().ok())
        .unwrap();
    assert!(
        (removed - (60.0 + std::f64::consts::PI)).abs() < 1.0,
        "{out}"
    );
    assert!(out.contains("{\"depth\": 1.0000"), "{out}");
    assert!(out.contains("\"count\": 1, \"closed\": 0"), "{out}");
    let header = std::fs::read(&npy).unwrap();
    assert_eq!(&header[..6], b"\x93NUMPY");
    assert!(dir.join("groove.json").exists());
    assert!(std::fs::metadata(&png).unwrap().len() > 100);
    assert!(std::fs::metadata(&stl).unwrap().len() > 84);
}

#[test]
fn sim_names_the_line_and_word_it_cannot_read() {
    let (code, _, err) = mgr(&[
        "sim",
        "tests/fixtures/gcode/cutter-comp.ngc",
        "--stock",
        "40x40x10",
        "--tool",
        "1=flat:2",
        "--reader",
        "native",
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("mgr::gcode::unsupported"), "{err}");
    assert!(err.contains("cutter-comp.ngc:5"), "{err}");
    assert!(err.contains("G41"), "{err}");
}

#[test]
fn sim_refuses_a_resolution_beyond_the_memory_limit_and_says_what_it_needs() {
    let (code, _, err) = mgr(&[
        "sim",
        "tests/fixtures/gcode/groove.ngc",
        "--stock",
        "300x300x50",
        "--tool",
        "1=flat:2",
        "--resolution",
        "0.005",
        "--memory-limit",
        "1024",
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("mgr::stone::memory"), "{err}");
    // The peak: 8 bytes a column of 3.6 billion, and 3 % (see BENCHMARKS.md).
    assert!(err.contains("27.6 GiB"), "{err}");
    assert!(err.contains("1.0 GiB"), "{err}");
}

#[test]
fn sim_wants_every_tool_the_program_uses_and_good_specs() {
    let (code, _, err) = mgr(&[
        "sim",
        "tests/fixtures/gcode/groove.ngc",
        "--stock",
        "40x40x10",
        "--tool",
        "2=flat:2",
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("mgr::gcode::unknown-tool"), "{err}");
    let (code, _, err) = mgr(&[
        "sim",
        "tests/fixtures/gcode/groove.ngc",
        "--stock",
        "40x40",
        "--tool",
        "1=cone:2",
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("mgr::sim::spec"), "{err}");
}

fn sim_json_number(out: &str, key: &str) -> f64 {
    out.split(&format!("\"{key}\": "))
        .nth(1)
        .and_then(|r| r.split([',', '}']).next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no {key} in {out}"))
}

/// A groove 2 mm wide from x = -5: 5 mm of it and its round end, 11.57 mm³ at 1 mm deep,
/// lie beyond the block's side.
#[test]
fn sim_reports_cuts_beyond_the_block_and_strict_makes_them_errors() {
    let args = [
        "sim",
        "tests/fixtures/gcode/straddle.ngc",
        "--stock",
        "40x40x10",
        "--tool",
        "1=flat:2",
    ];
    let (code, out, err) = mgr(&args);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("mgr::sim::outside-block"), "{err}");
    assert!(
        err.contains("2 cutting moves leave the block's sides (the first at line 6)"),
        "{err}"
    );
    assert!(out.contains("moves on block 40 x 40 x 10"), "{out}");
    let (code, out, _) = mgr(&[&args[..], &["--json"]].concat());
    assert_eq!(code, 0);
    let outside = out.split("\"outside_block\": ").nth(1).unwrap();
    assert!(
        outside.starts_with("{\"count\": 2, \"first\": \"line 6\""),
        "{out}"
    );
    let v = sim_json_number(outside, "volume");
    let want = 5.0 * 2.0 + std::f64::consts::PI / 2.0;
    assert!((v - want).abs() < 0.3, "{v} against {want}");
    // In the block, the groove's 20 mm and its round end.
    let removed = sim_json_number(&out, "removed_volume");
    assert!(
        (removed - (40.0 + std::f64::consts::PI / 2.0)).abs() < 0.5,
        "{removed}"
    );
    let (code, _, err) = mgr(&[&args[..], &["--strict"]].concat());
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("mgr::sim::outside-block"), "{err}");
    // Placed with its zero 10 mm in, it fits.
    let (code, _, err) = mgr(&[&args[..], &["--origin", "10,0", "--strict"]].concat());
    assert_eq!(code, 0, "{err}");
    assert!(!err.contains("outside"), "{err}");
    // Its top 9.5 mm lower than the program's zero: the groove goes through the bottom.
    let (code, _, err) = mgr(&[&args[..], &["--origin", "10,0", "--top", "9.5"]].concat());
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("mgr::sim::through-bottom"), "{err}");
}

#[test]
fn sim_chooses_a_block_round_the_cuts_and_a_tool_for_every_number() {
    let (code, out, err) = mgr(&[
        "sim",
        "tests/fixtures/gcode/straddle.ngc",
        "--stock",
        "auto",
        "--tool",
        "*=flat:2",
        "--strict",
    ]);
    assert_eq!(code, 0, "{err}");
    // 25 + 2 mm of groove and 5 mm to spare each side; 1 + 5 mm deep.
    assert!(err.contains("stock auto: block 37 x 12 x 6 mm"), "{err}");
    assert!(out.contains("moves on block 37 x 12 x 6"), "{out}");
}

#[test]
fn sim_of_an_empty_file_warns() {
    let (code, out, err) = mgr(&[
        "sim",
        "tests/fixtures/gcode/empty.ngc",
        "--stock",
        "10x10x5",
        "--tool",
        "1=flat:2",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("mgr::sim::empty"), "{err}");
    assert!(out.starts_with("0 moves"), "{out}");
}

#[test]
fn sim_ends_quietly_when_its_output_is_closed() {
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_mgr"))
        .args([
            "sim",
            "tests/fixtures/gcode/groove.ngc",
            "--stock",
            "40x40x10",
            "--tool",
            "1=flat:2",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // As `| head -0`: the reader goes before anything is written.
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(!err.contains("panicked"), "{err}");
}

/// At 20 mm a 50 mm block has three columns (60 mm): the levels still add up to the block.
#[test]
fn sim_level_areas_stay_within_the_block_at_coarse_resolutions() {
    let (code, out, err) = mgr(&[
        "sim",
        "tests/fixtures/gcode/groove.ngc",
        "--stock",
        "50x50x10",
        "--tool",
        "1=flat:2",
        "--resolution",
        "20",
    ]);
    assert_eq!(code, 0, "{err}");
    let total: f64 = out
        .lines()
        .filter_map(|l| {
            l.split(": ")
                .nth(1)?
                .strip_suffix(" mm^2")?
                .parse::<f64>()
                .ok()
        })
        .sum();
    assert!(total > 0.0 && total <= 2500.0 + 1e-9, "{out}");
}

#[test]
fn sim_hands_what_only_linuxcnc_reads_to_linuxcnc() {
    let args = [
        "sim",
        "tests/fixtures/gcode/cutter-comp.ngc",
        "--stock",
        "40x40x10",
        "--tool",
        "1=flat:2",
    ];
    let (code, out, err) = mgr(&args);
    if mgr::toolpath::read::find_rs274().is_none() {
        assert_eq!(code, 1);
        assert!(err.contains("linuxcnc-uspace"), "{err}");
        return;
    }
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("read by LinuxCNC's interpreter"), "{err}");
    assert!(out.contains("moves on block"), "{out}");
    let (code, out, _) = mgr(&[&args[..], &["--json", "--reader", "linuxcnc"]].concat());
    assert_eq!(code, 0);
    assert!(out.contains("\"reader\": \"linuxcnc\""), "{out}");
}

#[test]
fn sim_reads_a_linuxcnc_tool_table() {
    let run = |tool: &[&str]| {
        let args = [
            &[
                "sim",
                "tests/fixtures/gcode/groove.ngc",
                "--stock",
                "40x40x10",
                "--json",
            ][..],
            tool,
        ]
        .concat();
        let (code, out, err) = mgr(&args);
        assert_eq!(code, 0, "{err}");
        sim_json_number(&out, "removed_volume")
    };
    let by_table = run(&["--tool-table", "tests/fixtures/gcode/tools.tbl"]);
    let by_spec = run(&["--tool", "1=flat:2"]);
    assert_eq!(by_table, by_spec);
}
