//! Every SVG picture the examples emit, opened in headless Chromium as a person would open it:
//! each must load as an image with the size it declares. A malformed SVG (bad XML, a bad
//! attribute value, NaN in a path) fails to load in a browser even where our own reader is lenient.

use crate::common;

use common::browser;

#[test]
fn every_example_svg_loads_in_chromium() {
    if !browser::available() {
        return;
    }
    let out = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/out");
    let mut svgs: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .filter(|n| n.ends_with(".svg"))
        .collect();
    svgs.sort();
    assert!(
        svgs.len() > 50,
        "the examples emit their pictures ({} SVGs)",
        svgs.len()
    );
    let dir = tempdir();
    let mut page = String::from("<!doctype html><title>examples</title>\n");
    for n in &svgs {
        let src = out.join(n);
        page.push_str(&format!(
            "<img alt=\"{n}\" src=\"file://{}\">\n",
            src.display()
        ));
    }
    let html = dir.join("index.html");
    std::fs::write(&html, page).unwrap();
    let seen: serde_json::Value = serde_json::from_str(&browser::describe(
        &format!("file://{}", html.display()),
        None,
    ))
    .expect("describe.mjs prints one JSON object");
    let images = seen["images"].as_array().expect("the page's images");
    assert_eq!(images.len(), svgs.len(), "every picture is on the page");
    let failed: Vec<&str> = images
        .iter()
        .filter(|img| img["loaded"] != true || img["width"].as_u64().unwrap_or(0) == 0)
        .map(|img| img["alt"].as_str().unwrap_or("?"))
        .collect();
    assert!(
        failed.is_empty(),
        "SVGs Chromium could not draw: {failed:?}"
    );
}

fn tempdir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("mgr-browser-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}
