//! Parameters, metrics and sweeps: `param`/`metric` in programs, `mgr run --set`, and
//! `mgr explore` (its database, resume, exports, contact sheet and page).

use crate::common;

use std::path::{Path, PathBuf};
use std::process::Command;

use mgr::diag::SourceFile;
use mgr::eval::{run_with, Loader, Outcome};

fn run(src: &str, sets: &[&str]) -> Outcome {
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    run_with(
        &SourceFile::new("test.mgr", src),
        Loader::default(),
        None,
        &sets,
    )
}

fn codes(o: &Outcome) -> Vec<&'static str> {
    o.diagnostics.iter().map(|d| d.code).collect()
}

const DEPTH: &str = "param depth = 1.5mm in 0.5mm..=3mm step 0.5mm\n\
                     param n = 6 in [6, 8, 10, 12]\n\
                     param tool = flat(2mm) in [flat(2mm), flat(6mm), vbit(60deg, 6mm)]\n\
                     metric twice = 2 * depth\n\
                     metric name = \"n\" + str(n)\n";

fn metric(o: &Outcome, name: &str) -> String {
    o.metrics
        .iter()
        .find(|(k, _)| k == name)
        .map(|(_, v)| v.to_string())
        .unwrap_or_default()
}

#[test]
fn defaults_and_overrides_give_the_values_and_metrics() {
    let o = run(DEPTH, &[]);
    assert!(!o.has_errors(), "{:?}", codes(&o));
    assert_eq!(metric(&o, "twice"), "3 mm");
    assert_eq!(metric(&o, "name"), "n6");
    let o = run(DEPTH, &["depth=2mm", "n=8", "tool=vbit(60deg, 6mm)"]);
    assert!(!o.has_errors(), "{:?}", codes(&o));
    assert_eq!(metric(&o, "twice"), "4 mm");
    assert_eq!(metric(&o, "name"), "n8");
    let shown: Vec<String> = o.params.iter().map(|(k, v)| format!("{k}={v}")).collect();
    assert_eq!(shown[..2], ["depth=2 mm", "n=8"]);
    assert!(shown[2].starts_with("tool=tool: "), "{shown:?}");
    // The end of an inclusive range belongs to it; steps are counted from the start.
    assert!(!run(DEPTH, &["depth=3mm"]).has_errors());
    assert!(!run(DEPTH, &["depth=0.3cm"]).has_errors());
}

#[test]
fn bad_overrides_are_diagnostics() {
    let cases: &[(&[&str], &str)] = &[
        (&["dept=2mm"], "mgr::param::unknown"),
        (&["depth=2"], "mgr::param::wrong-kind"),
        (&["depth=\"deep\""], "mgr::param::wrong-kind"),
        (&["depth=3.5mm"], "mgr::param::outside-domain"),
        (&["depth=1.25mm"], "mgr::param::outside-domain"),
        (&["depth=0mm"], "mgr::param::outside-domain"),
        (&["n=7"], "mgr::param::outside-domain"),
        (&["tool=flat(3mm)"], "mgr::param::outside-domain"),
        (&["depth"], "mgr::param::bad-set"),
        (&["depth=2mm 3mm"], "mgr::param::bad-set"),
        (&["depth=2mm", "depth=1mm"], "mgr::param::duplicate"),
        (&["depth=nowhere"], "mgr::check::undefined-name"),
    ];
    for (sets, code) in cases {
        let o = run(DEPTH, sets);
        assert!(codes(&o).contains(code), "{sets:?}: {:?}", codes(&o));
        assert!(o.has_errors());
    }
    let o = run(DEPTH, &["dept=2mm"]);
    let text = o.diagnostics[0].render_plain();
    insta::assert_snapshot!(text);
    let o = run(DEPTH, &["depth=3.5mm"]);
    insta::assert_snapshot!(o.diagnostics[0].render_plain());
}

#[test]
fn bad_declarations_are_diagnostics() {
    let cases: &[(&str, &str)] = &[
        ("param d = 4mm in 0mm..3mm", "mgr::param::outside-domain"),
        ("param d = 3mm in 0mm..3mm", "mgr::param::outside-domain"),
        ("param d = 1mm in 3mm..0mm", "mgr::param::bad-domain"),
        (
            "param d = 1mm in 0mm..3mm step 0mm",
            "mgr::param::bad-domain",
        ),
        (
            "param d = 1mm in 0mm..3mm step 1deg",
            "mgr::param::bad-domain",
        ),
        ("param d = 1mm in 0mm..3mm by 1mm", "mgr::param::bad-domain"),
        (
            "param d = 1mm in [1mm, 2mm] step 1mm",
            "mgr::param::bad-domain",
        ),
        ("param d = 1mm in 5mm", "mgr::param::bad-domain"),
        (
            "let k = 2\nparam d = k in [2, 3]",
            "mgr::check::undefined-name",
        ),
        ("fn f() { param d = 1 in [1] }", "mgr::param::not-top-level"),
        (
            "param d = 1 in [1]\nparam d = 1 in [1]",
            "mgr::param::duplicate",
        ),
        ("metric m = 1\nmetric m = 2", "mgr::param::duplicate"),
        ("metric m = circle((0, 0), 1)", "mgr::metric::not-a-value"),
        (
            "for i in 0..2 { metric m = i }",
            "mgr::param::not-top-level",
        ),
    ];
    for (src, code) in cases {
        let o = run(src, &[]);
        assert!(codes(&o).contains(code), "{src}: {:?}", codes(&o));
    }
    // `step` stays an ordinary name elsewhere.
    assert!(!run("let step = 2\nprint(step)", &[]).has_errors());
}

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

fn fresh(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(name);
    let _ = std::fs::remove_dir_all(&dir);
    dir
}

const POLYGON: &str = "tests/fixtures/explore/polygon.mgr";

#[test]
fn run_with_set_writes_the_run_json() {
    let dir = fresh("explore-run-set");
    let d = dir.to_str().unwrap();
    let (code, _, err) = mgr(&[
        "run", POLYGON, "--out", d, "--set", "n=4", "--set", "r=20mm",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("metric lines = 4"), "{err}");
    let json = std::fs::read_to_string(dir.join("polygon.run.json")).unwrap();
    insta::assert_snapshot!(json);
    let (code, _, err) = mgr(&["run", POLYGON, "--out", d, "--set", "n=5"]);
    assert_eq!(code, 1);
    assert!(err.contains("mgr::eval::assertion"), "{err}");
    let (code, _, err) = mgr(&["run", POLYGON, "--out", d, "--set", "m=5"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("mgr::param::unknown") && err.contains("did you mean `n`"),
        "{err}"
    );
}

fn query(dir: &Path, sql: &str) -> Vec<String> {
    let conn = rusqlite::Connection::open(dir.join("explore.sqlite")).unwrap();
    let mut st = conn.prepare(sql).unwrap();
    let n = st.column_count();
    st.query_map([], |r| {
        let mut cells = Vec::new();
        for i in 0..n {
            let v: rusqlite::types::Value = r.get(i)?;
            cells.push(match v {
                rusqlite::types::Value::Null => "NULL".to_string(),
                rusqlite::types::Value::Integer(i) => i.to_string(),
                rusqlite::types::Value::Real(x) => format!("{x}"),
                rusqlite::types::Value::Text(t) => t,
                rusqlite::types::Value::Blob(_) => "<blob>".into(),
            });
        }
        Ok(cells.join("|"))
    })
    .unwrap()
    .map(Result::unwrap)
    .collect()
}

/// The grid of the polygon program: 4 values of n × 2 of r, the two with n = 5 failing.
#[test]
fn grid_sweep_records_every_run_resumes_and_exports() {
    let dir = fresh("explore-grid");
    let d = dir.to_str().unwrap();
    let (code, _, err) = mgr(&["explore", POLYGON, "--out", d, "--grid", "--jobs", "2"]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("8 runs planned: 8 made (6 ok, 2 failed), 0 already done"),
        "{err}"
    );
    let runs = query(&dir, "SELECT id, key, status FROM runs ORDER BY id");
    insta::assert_snapshot!(runs.join("\n"));
    // Every ok run's metric is the polygon's number of sides; its side is 2 r sin(π/n).
    for row in query(
        &dir,
        "SELECT p.number, q.number, m.number, s.number FROM runs
         JOIN parameters p ON p.run_id = runs.id AND p.name = 'n'
         JOIN parameters q ON q.run_id = runs.id AND q.name = 'r'
         JOIN metrics m ON m.run_id = runs.id AND m.name = 'lines'
         JOIN metrics s ON s.run_id = runs.id AND s.name = 'side'",
    ) {
        let v: Vec<f64> = row.split('|').map(|x| x.parse().unwrap()).collect();
        assert_eq!(v[0], v[2], "{row}");
        let side = 2.0 * v[1] * (std::f64::consts::PI / v[0]).sin();
        assert!((v[3] - side).abs() < 1e-9, "{row}");
    }
    assert_eq!(query(&dir, "SELECT count(*) FROM metrics")[0], "12");
    let failed = query(
        &dir,
        "SELECT runs.id, code, severity FROM diagnostics JOIN runs ON runs.id = run_id
         WHERE status = 'failed' ORDER BY runs.id",
    );
    assert_eq!(
        failed,
        [
            "5|mgr::eval::assertion|error",
            "6|mgr::eval::assertion|error"
        ]
    );
    let files = query(
        &dir,
        "SELECT path FROM emitted_files WHERE run_id = 1 ORDER BY path",
    );
    assert_eq!(
        files,
        [
            "runs/0001/polygon.png",
            "runs/0001/polygon.run.json",
            "runs/0001/polygon.svg",
            "runs/0001/polygon.txt"
        ]
    );
    assert!(dir.join("runs/0001/polygon.png").is_file());
    assert_eq!(
        query(&dir, "SELECT count(*) FROM timings WHERE phase = 'process'")[0],
        "8"
    );
    // The sheet: 3 columns of tiles (⌈√8⌉), 3 rows.
    let sheet = std::fs::read(dir.join("sheet.png")).unwrap();
    let img = tiny_skia::Pixmap::decode_png(&sheet).unwrap();
    assert_eq!(img.width(), 3 * (mgr::explore::sheet::THUMB + 16));
    assert!(dir.join("index.html").is_file());

    // Resume: drop three runs, and only those are made again.
    let conn = rusqlite::Connection::open(dir.join("explore.sqlite")).unwrap();
    for t in [
        "timings",
        "diagnostics",
        "emitted_files",
        "metrics",
        "parameters",
    ] {
        conn.execute(&format!("DELETE FROM {t} WHERE run_id IN (2, 5, 8)"), [])
            .unwrap();
    }
    conn.execute("DELETE FROM runs WHERE id IN (2, 5, 8)", [])
        .unwrap();
    drop(conn);
    let (code, _, err) = mgr(&[
        "explore", POLYGON, "--out", d, "--resume", "--export", "csv",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("8 runs planned: 3 made (2 ok, 1 failed), 5 already done"),
        "{err}"
    );
    assert_eq!(query(&dir, "SELECT count(*) FROM runs")[0], "8");
    let csv = std::fs::read_to_string(dir.join("sweep.csv")).unwrap();
    let without_seconds: Vec<String> = csv
        .lines()
        .map(|l| {
            let mut f: Vec<&str> = l.split(',').collect();
            f.remove(f.len() - 2);
            f.join(",")
        })
        .collect();
    insta::assert_snapshot!(without_seconds.join("\n"));
    let (code, _, _) = mgr(&[
        "explore", POLYGON, "--out", d, "--resume", "--export", "json",
    ]);
    assert_eq!(code, 0);
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(json.as_array().unwrap().len(), 8);
    assert_eq!(json[0]["metrics"]["side"]["unit"], "mm");
}

/// `--emit thumb` has each run write only the picture the sheet shows (the very PNG a full
/// run writes), `--emit metrics` none; the parameters and metrics are kept either way.
#[test]
fn sweeps_write_only_the_thumbnail_or_the_metrics_when_asked() {
    let files_of = |dir: &Path, id: i64| {
        query(
            dir,
            &format!("SELECT path FROM emitted_files WHERE run_id = {id} ORDER BY path"),
        )
    };
    for (emit, files) in [
        (
            "thumb",
            &["runs/0001/polygon.png", "runs/0001/polygon.run.json"][..],
        ),
        (
            "thumb,metrics",
            &["runs/0001/polygon.png", "runs/0001/polygon.run.json"],
        ),
        ("metrics", &["runs/0001/polygon.run.json"]),
    ] {
        let dir = fresh(&format!("explore-emit-{emit}"));
        let d = dir.to_str().unwrap();
        let (code, _, err) = mgr(&["explore", POLYGON, "--out", d, "--emit", emit]);
        assert_eq!(code, 0, "{err}");
        assert!(err.contains("(6 ok, 2 failed)"), "{err}");
        assert_eq!(files_of(&dir, 1), files, "--emit {emit}");
        let on_disk: Vec<String> = std::fs::read_dir(dir.join("runs/0001"))
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n != "record.json")
            .collect();
        assert_eq!(on_disk.len(), files.len(), "--emit {emit}: {on_disk:?}");
        assert_eq!(query(&dir, "SELECT count(*) FROM metrics")[0], "12");
        assert!(dir.join("sheet.png").is_file());
        if emit == "thumb" {
            let full = fresh("explore-emit-full");
            let (code, _, err) = mgr(&[
                "run",
                POLYGON,
                "--out",
                full.to_str().unwrap(),
                "--set",
                "n=3",
                "--set",
                "r=10mm",
            ]);
            assert_eq!(code, 0, "{err}");
            assert_eq!(
                std::fs::read(full.join("polygon.png")).unwrap(),
                std::fs::read(dir.join("runs/0001/polygon.png")).unwrap()
            );
        }
    }
    let dir = fresh("explore-emit-none");
    let (code, _, err) = mgr(&[
        "run",
        POLYGON,
        "--out",
        dir.to_str().unwrap(),
        "--thumbnail=square",
    ]);
    assert_eq!(code, 1);
    assert!(
        err.contains("mgr::run::no-such-emit") && err.contains("its emits are polygon"),
        "{err}"
    );
}

/// A run's record names each file's emit, also when the emit's name has dots in it.
#[test]
fn records_name_the_emit_of_files_whose_emit_has_dots() {
    let dir = fresh("explore-dotted");
    std::fs::create_dir_all(&dir).unwrap();
    let program = dir.join("p.mgr");
    std::fs::write(
        &program,
        "param n = 3 in [3, 4]\nlet p = inscribed(circle((0, 0), 10mm), n)\n\
         emit p as \"tile-1.5mm\"\nemit p as \"tile\"\n",
    )
    .unwrap();
    let record = dir.join("record.json");
    let (code, _, err) = mgr(&[
        "run",
        program.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
        "--record",
        record.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&record).unwrap()).unwrap();
    let pairs: Vec<String> = json["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| format!("{} {}", p[0].as_str().unwrap(), p[1].as_str().unwrap()))
        .collect();
    assert!(
        pairs.contains(&"tile-1.5mm tile-1.5mm.png".to_string()),
        "{pairs:?}"
    );
    assert!(pairs.contains(&"tile tile.png".to_string()), "{pairs:?}");
    assert!(pairs.contains(&"run p.run.json".to_string()), "{pairs:?}");
}

#[test]
fn random_sweeps_are_seeded_and_continuous_grids_refused() {
    let src = "param a = 1mm in 0mm..10mm\nparam k = 1 in [1, 2, 3]\nmetric s = a * k\n";
    let dir = fresh("explore-random");
    std::fs::create_dir_all(&dir).unwrap();
    let program = dir.join("p.mgr");
    std::fs::write(&program, src).unwrap();
    let p = program.to_str().unwrap();
    let keys = |out: &str| {
        let (code, _, err) = mgr(&["explore", p, "--out", out, "--random", "6", "--seed", "7"]);
        assert_eq!(code, 0, "{err}");
        query(Path::new(out), "SELECT key FROM runs ORDER BY id")
    };
    let a = keys(dir.join("a").to_str().unwrap());
    let b = keys(dir.join("b").to_str().unwrap());
    assert_eq!(a, b);
    assert_eq!(a.len(), 6);
    let (code, _, err) = mgr(&[
        "explore",
        p,
        "--out",
        dir.join("c").to_str().unwrap(),
        "--grid",
    ]);
    assert_eq!(code, 1);
    assert!(err.contains("mgr::explore::continuous"), "{err}");
}

/// `--emit` chooses a sweep's files; an enumeration writes its own, so the two together are a
/// usage error rather than an option silently ignored.
#[test]
fn derive_refuses_emit() {
    let (code, _, err) = mgr(&[
        "explore",
        "examples/explore-hexagon-grammar.mgr",
        "--out",
        fresh("explore-derive-emit").to_str().unwrap(),
        "--derive",
        "--from",
        "g",
        "--rules",
        "add_hexagon",
        "--emit",
        "thumb",
    ]);
    assert_ne!(code, 0);
    assert!(err.contains("--emit"), "{err}");
}

/// The page in headless Chromium: sorting by a metric both ways, a numeric filter, the
/// thumbnails loaded.
#[test]
fn sweep_page_sorts_and_filters_in_a_browser() {
    if !common::browser::available() {
        return;
    }
    let dir = fresh("explore-page");
    let d = dir.to_str().unwrap();
    let (code, _, err) = mgr(&["explore", POLYGON, "--out", d, "--jobs", "2"]);
    assert_eq!(code, 0, "{err}");
    let url = format!("file://{}", dir.join("index.html").display());
    let out = common::browser::run("sweep.mjs", &[&url, "lines", ">3"]);
    let v: serde_json::Value = serde_json::from_str(&out).unwrap();
    let strs = |k: &str| -> Vec<String> {
        v[k].as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_str().unwrap().to_string())
            .collect()
    };
    assert_eq!(strs("ascending"), ["3", "3", "4", "4", "6", "6", "", ""]);
    assert_eq!(strs("descending"), ["6", "6", "4", "4", "3", "3", "", ""]);
    assert_eq!(strs("filtered"), ["6", "6", "4", "4"]);
    assert_eq!(v["count"], "4 of 8 runs");
    let images = v["images"].as_array().unwrap();
    assert_eq!(images.len(), 6);
    assert!(images.iter().all(|b| b == true));
    assert!(v["errors"].as_array().unwrap().is_empty(), "{out}");
}

/// The two exploration examples: their contact sheets in examples/out are what they make now
/// (regenerate with the commands in each example's header, copying the sheets there).
#[test]
fn exploration_examples_and_their_contact_sheets_are_current() {
    let dir = fresh("explore-examples");
    let sweep = dir.join("sweep");
    let (code, _, err) = mgr(&[
        "explore",
        "examples/explore-tool-diameter.mgr",
        "--out",
        sweep.to_str().unwrap(),
        "--grid",
        "--sheet",
        "explore-tool-diameter-islands",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("9 runs planned: 9 made (9 ok, 0 failed)"),
        "{err}"
    );
    let separated = query(
        &sweep,
        "SELECT p.text, q.text, m.text FROM runs
         JOIN parameters p ON p.run_id = runs.id AND p.name = 'diameter'
         JOIN parameters q ON q.run_id = runs.id AND q.name = 'short'
         JOIN metrics m ON m.run_id = runs.id AND m.name = 'shapes' ORDER BY runs.id",
    );
    insta::assert_snapshot!(separated.join("\n"));
    let same = |made: &Path, kept: &str| {
        assert!(
            std::fs::read(made).unwrap()
                == std::fs::read(Path::new("examples/out").join(kept)).unwrap_or_default(),
            "examples/out/{kept} is out of date: copy {} there",
            made.display()
        );
    };
    same(&sweep.join("sheet.png"), "explore-tool-diameter-sheet.png");

    let language = dir.join("language");
    let (code, out, err) = mgr(&[
        "explore",
        "examples/explore-hexagon-grammar.mgr",
        "--out",
        language.to_str().unwrap(),
        "--derive",
        "--from",
        "g",
        "--rules",
        "add_hexagon,tessellate_hexagon",
        "--depth",
        "2",
    ]);
    assert_eq!(code, 0, "{err}");
    insta::assert_snapshot!(out);
    same(
        &language.join("depth-2.png"),
        "explore-hexagon-grammar-depth-2.png",
    );
    // A design with two parents: reached by two derivations.
    let two = query(
        &language,
        "SELECT child FROM derivations GROUP BY child HAVING count(DISTINCT parent) >= 2",
    );
    assert!(!two.is_empty());
    let dot = std::fs::read_to_string(language.join("language.dot")).unwrap();
    assert!(dot.starts_with("digraph language {"));
}

/// `--sheet` naming no emit is refused once, before any run, with the emits listed; an emit
/// named only when the program runs (`output-1`) is found by running the first point.
#[test]
fn a_sheet_that_is_no_emit_is_refused_before_the_sweep() {
    let dir = fresh("explore-sheet-no-such-emit");
    let d = dir.to_str().unwrap();
    let (code, out, err) = mgr(&[
        "explore", POLYGON, "--out", d, "--emit", "thumb", "--sheet", "polygn",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(out.is_empty(), "{out}");
    assert_eq!(err.matches("mgr::run::no-such-emit").count(), 1, "{err}");
    insta::assert_snapshot!("sheet-no-such-emit", err);
    assert!(!dir.join("runs").exists());
    assert!(!dir.join("explore.sqlite").exists());
    let unnamed = fresh("explore-sheet-unnamed-program");
    std::fs::create_dir_all(&unnamed).unwrap();
    let program = unnamed.join("unnamed.mgr");
    std::fs::write(
        &program,
        "param n = 3 in 3..=4 step 1\nemit inscribed(circle((0, 0), 10mm), n)\n",
    )
    .unwrap();
    let p = program.to_str().unwrap();
    let out_dir = unnamed.join("sweep");
    let o = out_dir.to_str().unwrap();
    let (code, _, err) = mgr(&[
        "explore", p, "--out", o, "--emit", "thumb", "--sheet", "tile",
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("its emits are output-1"), "{err}");
    assert!(!out_dir.join("runs").exists());
    let (code, _, err) = mgr(&[
        "explore", p, "--out", o, "--emit", "thumb", "--sheet", "output-1",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("(2 ok, 0 failed)"), "{err}");
}
