//! The workshop's tool library: a `.mgr` of numbered tools, exported as a LinuxCNC tool table
//! and read back; LinuxCNC's own sample table; a job whose T words, tool table and feeds come
//! from the library, read by LinuxCNC's interpreter; the library's diagnostics.

use crate::common;

use std::path::Path;

use mgr::diag::SourceFile;
use mgr::eval::{run_source, Loader};
use mgr::making::library::{from_table, to_table};
use mgr::toolpath::gcode::{self, Dialect};
use mgr::toolpath::ir::ToolKind;

fn library() -> Vec<mgr::making::library::LibraryTool> {
    let path = Path::new("tests/data/workshop.mgr");
    let text = std::fs::read_to_string(path).unwrap();
    let file = SourceFile::new(path.display().to_string(), text);
    mgr::host::library::load(&file, true).unwrap()
}

#[test]
fn a_library_goes_to_a_linuxcnc_table_and_back_unchanged() {
    let lib = library();
    assert_eq!(
        lib.iter()
            .map(|t| t.tool.number.unwrap())
            .collect::<Vec<_>>(),
        [1, 3, 5, 7, 9]
    );
    let table = to_table(&lib);
    // LinuxCNC's words: number, pocket, diameter in inches, a zero length offset.
    assert!(table.starts_with("T1 P1 D0.23622047 Z+0.000000 ;flat end mill 6.000 mm [mgr "));
    let back = from_table(&table, true).unwrap();
    assert_eq!(back, lib, "{table}");
    assert_eq!(to_table(&back), table);
    // The V-bit's angle, the marble feeds and the bull nose's spindle came through.
    assert!(matches!(back[1].tool.kind, ToolKind::V { angle, .. } if angle == 60f64.to_radians()));
    assert_eq!(back[0].feeds[0].material, "marble");
    assert_eq!(back[0].feeds[0].given.feed, Some(420.0));
    assert_eq!(back[4].tool.spindle, 15000.0);
}

#[test]
fn linuxcncs_sample_mill_table_reads_as_end_mills_and_drills() {
    let text = std::fs::read_to_string("tests/data/linuxcnc-mill_mm.tbl").unwrap();
    let tools = from_table(&text, false).unwrap();
    assert_eq!(tools.len(), 20);
    let by = |n: u32| tools.iter().find(|t| t.tool.number == Some(n)).unwrap();
    assert_eq!(by(3).tool.kind, ToolKind::Flat);
    assert_eq!(by(3).tool.diameter, 6.0);
    assert!(matches!(by(43).tool.kind, ToolKind::Drill { .. }));
    assert_eq!(by(43).tool.diameter, 10.5);
    assert!(matches!(by(20).tool.kind, ToolKind::Drill { .. }));
    let flats = tools
        .iter()
        .filter(|t| t.tool.kind == ToolKind::Flat)
        .count();
    assert_eq!(flats, 8);
}

const JOB: &str = r#"
use "workshop.mgr"
let square = polygon([(10, 10), (40, 10), (40, 40), (10, 40)])
let job = carve(block(50mm, 50mm, 20mm, "marble"), [
    phase(1, "pocket", [pocket(square, numbered(workshop, 1), 2.5mm)]),
    phase(2, "engrave", [engrave(square, t3, 1mm)]),
    phase(3, "drill", [drill_at([(25, 25)], flat(2mm), 3mm)]),
])
emit job as "job"
"#;

fn job() -> mgr::toolpath::ir::Toolpath {
    let loader = Loader {
        base_dir: Some("tests/data".into()),
    };
    let out = run_source(&SourceFile::new("job.mgr", JOB), loader);
    let errors: String = out.diagnostics.iter().map(|d| d.render_plain()).collect();
    assert!(!out.has_errors(), "{errors}");
    match out.env.unwrap().own("job") {
        Some(mgr::eval::Value::Making(m)) => match m.as_ref() {
            mgr::making::Making::Job(tp, _) => tp.clone(),
            other => panic!("not a job: {}", other.type_name()),
        },
        _ => panic!("no job"),
    }
}

#[test]
fn a_job_takes_the_librarys_numbers_and_feeds() {
    let tp = job();
    let text = &gcode::write(&tp, Dialect::LinuxCnc)[0].1;
    // The library's numbers; the tool not in it takes the lowest number left.
    let changes: Vec<&str> = text.lines().filter(|l| l.ends_with(" M6")).collect();
    assert_eq!(changes, ["T1 M6", "T3 M6", "T2 M6"]);
    // The library's marble feed and speed win over the table's; its stepdown makes the passes.
    assert!(text.contains("S12000.0000 M3\n"), "{text}");
    assert!(text.contains(" F420.0000"), "{text}");
    // The library's stepover for marble (1.5 mm), not the table's 30 % (1.8 mm).
    assert!(
        tp.blocks[0].rule.contains("stepover 1.5 mm"),
        "{}",
        tp.blocks[0].rule
    );
    // Passes no deeper than the library's 0.8 mm (the table's would be 0.9 mm: three).
    let mut floors: Vec<i64> = Vec::new();
    for m in &tp.blocks[0].moves {
        let z = (m.end().z * 1e6).round() as i64;
        let here = tp.blocks[0]
            .moves
            .iter()
            .filter(|n| (n.end().z * 1e6).round() as i64 == z)
            .count();
        if z < 0 && here >= 4 && !floors.contains(&z) {
            floors.push(z);
        }
    }
    floors.sort_unstable();
    assert_eq!(floors, [-2_500_000, -1_875_000, -1_250_000, -625_000]);
    let table = gcode::tool_table(&tp);
    let numbers: Vec<&str> = table
        .lines()
        .map(|l| l.split(' ').next().unwrap())
        .collect();
    assert_eq!(numbers, ["T1", "T3", "T2"]);
    // The setup sheet's tools by the same numbers.
    let listing = mgr::making::sheet::time_listing(&tp, &mgr::toolpath::time::Machine::default());
    assert!(listing.starts_with("tool 1: feed 420 mm/min"), "{listing}");
    assert!(listing.contains("tool 3: feed 300 mm/min"), "{listing}");
}

#[test]
fn linuxcnc_reads_the_jobs_tool_numbers() {
    let tp = job();
    let Some(rs) = common::rs274::find() else {
        return;
    };
    let dir = std::env::temp_dir().join(format!("mgr-tool-library-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let tbl = dir.join("job.tbl");
    std::fs::write(&tbl, gcode::tool_table(&tp)).unwrap();
    let ngc = dir.join("job.ngc");
    std::fs::write(&ngc, &gcode::write(&tp, Dialect::LinuxCnc)[0].1).unwrap();
    let canon = common::rs274::run(&rs, &dir, &tbl, None, &ngc);
    let selected: Vec<&str> = canon
        .lines()
        .filter_map(|l| l.split("SELECT_TOOL(").nth(1))
        .collect();
    assert_eq!(selected, ["1)", "3)", "2)"], "{canon}");
    let _ = std::fs::remove_dir_all(&dir);
}

fn error_of(src: &str) -> String {
    let loader = Loader {
        base_dir: Some("tests/data".into()),
    };
    let out = run_source(&SourceFile::new("test.mgr", src), loader);
    assert!(out.has_errors(), "{src}");
    out.diagnostics.iter().map(|d| d.render_plain()).collect()
}

#[test]
fn the_librarys_mistakes_are_diagnostics() {
    insta::assert_snapshot!(
        "unknown-number",
        error_of("use \"workshop.mgr\"\nlet t = numbered(workshop, 4)\n")
    );
    insta::assert_snapshot!(
        "duplicate-number-in-a-table",
        from_table("T1 P1 D3 ;a\nT2 P2 D4 ;b\nT1 P3 D5 ;c\n", false)
            .map(|_| ())
            .unwrap_err()
            .in_file(&SourceFile::new(
                "tools.tbl",
                "T1 P1 D3 ;a\nT2 P2 D4 ;b\nT1 P3 D5 ;c\n"
            ))
            .render_plain()
    );
    let bad = "T1 P1 D3 ;a\nT2 P2 Dx4 ;b\n";
    insta::assert_snapshot!(
        "malformed-line",
        from_table(bad, false)
            .map(|_| ())
            .unwrap_err()
            .in_file(&SourceFile::new("tools.tbl", bad))
            .render_plain()
    );
    insta::assert_snapshot!(
        "two-tools-one-number",
        error_of(
            "let a = tool(2, \"flat\", 3mm)\nlet b = tool(2, \"ball\", 3mm)\nlet job = carve(block(50mm, 50mm, 20mm), [\n    phase(1, \"a\", [engrave(segment((5, 5), (40, 5)), a, 1mm)]),\n    phase(2, \"b\", [engrave(segment((5, 9), (40, 9)), b, 1mm)]),\n])\n"
        )
    );
}

fn mgr(args: &[&str]) -> (i32, String, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mgr"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn mgr_tools_exports_and_mgr_sim_takes_the_tools_shapes_from_a_library() {
    let (code, table, err) = mgr(&["tools", "tests/data/workshop.mgr", "--linuxcnc"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(table, to_table(&library()));
    let tp = job();
    let dir = std::env::temp_dir().join(format!("mgr-tool-library-sim-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ngc = dir.join("job.ngc");
    std::fs::write(&ngc, &gcode::write(&tp, Dialect::LinuxCnc)[0].1).unwrap();
    let tbl = dir.join("workshop.tbl");
    std::fs::write(&tbl, &table).unwrap();
    let sim = |extra: &[&str]| {
        let mut args = vec![
            "sim",
            ngc.to_str().unwrap(),
            "--stock",
            "50x50x20",
            "--resolution",
            "0.5",
            "--json",
        ];
        args.extend(extra);
        let (code, out, err) = mgr(&args);
        assert_eq!(code, 0, "{err}");
        out
    };
    let by_hand = sim(&[
        "--tool", "1=flat:6", "--tool", "3=v:6:60", "--tool", "2=flat:2",
    ]);
    let from_mgr = sim(&["--tools", "tests/data/workshop.mgr", "--tool", "2=flat:2"]);
    let from_tbl = sim(&["--tools", tbl.to_str().unwrap(), "--tool", "2=flat:2"]);
    assert_eq!(from_mgr, by_hand);
    assert_eq!(from_tbl, by_hand);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn mgr_sim_asks_the_unit_of_a_table_mgr_did_not_write() {
    let dir = std::env::temp_dir().join(format!("mgr-tool-units-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let ngc = dir.join("slot.ngc");
    std::fs::write(
        &ngc,
        "G21 G90\nT3 M6\nS10000 M3\nG0 Z5\nG0 X5 Y10\nG1 Z-1 F100\nG1 X45 F300\nG0 Z5\nM2\n",
    )
    .unwrap();
    let mill = "tests/data/linuxcnc-mill_mm.tbl";
    // The slot simulated with its tool taken from `tools` (a table, or `--tool N=...`).
    let sim_with = |tools: &[&str], extra: &[&str]| {
        let mut args = vec![
            "sim",
            ngc.to_str().unwrap(),
            "--stock",
            "50x20x10",
            "--resolution",
            "0.5",
            "--json",
        ];
        args.extend(tools);
        args.extend(extra);
        mgr(&args)
    };
    let sim = |extra: &[&str]| sim_with(&["--tools", mill], extra);
    // LinuxCNC's metric sample table says nothing of its unit: refused, the flag named.
    let (code, _, err) = sim(&[]);
    assert_eq!(code, 1, "{err}");
    insta::assert_snapshot!("table-without-its-unit", err);
    // In mm, tool 3 is the 6 mm end mill: the same stone as the tool given by hand.
    let (code, in_mm, err) = sim(&["--tools-units", "mm"]);
    assert_eq!(code, 0, "{err}");
    assert!(err.is_empty(), "{err}");
    let (_, by_hand, _) = sim_with(&["--tool", "3=flat:6"], &[]);
    assert_eq!(in_mm, by_hand);
    // Read in inches, its tools are 50.8 to 635 mm across: the large ones are warned about.
    let (code, in_inch, err) = sim(&["--tools-units", "inch"]);
    assert_eq!(code, 0, "{err}");
    assert_ne!(in_inch, by_hand);
    let text = std::fs::read_to_string(mill).unwrap();
    let too_large = from_table(&text, false)
        .unwrap()
        .iter()
        .filter(|t| t.tool.diameter * 25.4 > 100.0)
        .count();
    assert!(too_large > 0);
    assert_eq!(
        err.matches("mgr::tools::implausible-diameter").count(),
        too_large,
        "{err}"
    );
    assert_eq!(
        err.matches("larger than a stone router's").count(),
        too_large
    );
    let code = "mgr::tools::implausible-diameter";
    let second = err[code.len()..]
        .find(code)
        .map_or(err.len(), |k| k + code.len());
    let first = &err[..second];
    insta::assert_snapshot!("table-read-in-the-wrong-unit", first);
    // A table mgr wrote says its unit: no flag needed, and `mm` is overruled with a warning.
    let (_, table, _) = mgr(&["tools", "tests/data/workshop.mgr", "--linuxcnc"]);
    let tbl = dir.join("workshop.tbl");
    std::fs::write(&tbl, &table).unwrap();
    let own = |extra: &[&str]| sim_with(&["--tools", tbl.to_str().unwrap()], extra);
    let (code, plain, err) = own(&[]);
    assert_eq!(code, 0, "{err}");
    assert!(err.is_empty(), "{err}");
    let (code, overruled, err) = own(&["--tools-units", "mm"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(overruled, plain);
    assert!(err.contains("mgr::tools::table-units"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_jobs_tool_table_reads_back_as_its_tools() {
    let tp = job();
    let table = gcode::tool_table(&tp);
    assert!(
        mgr::toolpath::table_units::written_by_mgr(&table),
        "{table}"
    );
    let back = from_table(&table, true).unwrap();
    let shapes: Vec<(Option<u32>, ToolKind, f64)> = back
        .iter()
        .map(|t| (t.tool.number, t.tool.kind, t.tool.diameter))
        .collect();
    let job_shapes: Vec<(Option<u32>, ToolKind, f64)> = tp
        .tools
        .iter()
        .map(|t| (t.number, t.kind, t.diameter))
        .collect();
    assert_eq!(shapes, job_shapes);
}
