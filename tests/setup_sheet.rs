//! The setup sheet of a job, opened in headless Chromium as the operator opens it: its title,
//! the stock and its zero, the tools by number with feeds, the phases in cut order with their
//! times, and the toolpath picture loaded beside it.

use crate::common;

use common::browser;

#[test]
fn a_setup_sheet_shows_stock_tools_phases_times_and_the_toolpath() {
    let out = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/out");
    let sheet = out.join("cnc-pattern-2.setup.html");
    let html = std::fs::read_to_string(&sheet).expect("the example writes its setup sheet");
    // The same figures as the G-code header: the time in all.
    let ngc = std::fs::read_to_string(out.join("cnc-pattern-2.ngc")).unwrap();
    let total = ngc
        .lines()
        .find_map(|l| l.strip_prefix("(time on a generic router: "))
        .and_then(|l| l.split(" - ").next())
        .expect("the G-code header gives the time")
        .to_string();
    assert!(
        html.contains(&format!("<td id=\"total\">{total}</td>")),
        "{total}"
    );
    if !browser::available() {
        return;
    }
    let seen = browser::describe(&format!("file://{}", sheet.display()), None);
    for want in [
        "\"title\":\"Setup sheet: cnc-pattern-2\"",
        "lower left corner",
        "T1",
        "T2",
        "V-engrave both sides of the lines",
        "curve the stars",
        "mm/min",
        &total,
    ] {
        assert!(seen.contains(want), "the sheet shows {want}: {seen}");
    }
    assert!(
        seen.contains("\"loaded\":true") && !seen.contains("\"loaded\":false"),
        "the toolpath picture loads: {seen}"
    );
    assert!(
        seen.contains("\"errors\":[]"),
        "no errors on the page: {seen}"
    );
}

/// A job with the workshop's library tools: the sheet's tool table gives each tool's flutes
/// and flute length and where its feeds came from (the library's marble feeds, the marble
/// table), in the page and in its picture.
#[test]
fn a_setup_sheet_shows_the_library_tools_flutes_and_where_their_feeds_came_from() {
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("setup-sheet-library");
    let _ = std::fs::remove_dir_all(&out);
    let run = std::process::Command::new(env!("CARGO_BIN_EXE_mgr"))
        .args(["run", "tests/data/workshop-job.mgr", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let sheet = out.join("workshop-job.setup.html");
    let html = std::fs::read_to_string(&sheet).unwrap();
    // T1: the library's 2 flutes, 20 mm flutes and marble feeds; T3 (no flutes given): its
    // marble feed from the library, plunge and speed from the table; T2 from outside it.
    let rows = [
        "<tr><td>T1</td><td>flat end mill 6.000 mm</td><td>2</td><td>20.0 mm</td><td>420 mm/min</td><td>120 mm/min</td><td>12000 rpm</td><td>the library&apos;s marble feeds</td></tr>",
        "<td>T3</td><td>V-bit 6.000 mm, 60° with tip 0.000 mm</td><td>—</td><td>12.0 mm</td><td>300 mm/min</td>",
        "<td>the library&apos;s marble feeds for the feed, mgr&apos;s marble table for the plunge and spindle</td>",
        "<tr><td>T2</td><td>flat end mill 2.000 mm</td><td>3</td>",
        "<td>mgr&apos;s marble table</td></tr>",
    ];
    for row in rows {
        assert!(html.contains(row), "{row}\n{html}");
    }
    if !browser::available() {
        return;
    }
    let seen = browser::describe(&format!("file://{}", sheet.display()), None);
    for want in [
        "flutes\\tflute length\\tfeed\\tplunge\\tspindle\\tcutting data from",
        "T1\\tflat end mill 6.000 mm\\t2\\t20.0 mm\\t420 mm/min\\t120 mm/min\\t12000 rpm\\tthe library's marble feeds",
        "the library's marble feeds for the feed, mgr's marble table for the plunge and spindle",
        "T2\\tflat end mill 2.000 mm\\t3\\t",
    ] {
        assert!(seen.contains(want), "the sheet shows {want}: {seen}");
    }
    assert!(
        seen.contains("\"errors\":[]"),
        "no errors on the page: {seen}"
    );
}
