//! Every example runs without a diagnostic; what it emits is snapshotted (listing and SVG), and
//! the pictures checked in under `examples/out/` are what the program makes now.

use std::path::{Path, PathBuf};

use mgr::diag::SourceFile;
use mgr::eval::{run_source, Loader};
use mgr::output;

fn examples() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir("examples")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "mgr"))
        .collect();
    v.sort();
    v
}

fn is_carved_stone(v: &mgr::eval::Value) -> bool {
    matches!(v, mgr::eval::Value::Making(m) if matches!(m.as_ref(), mgr::making::Making::Carved(_)))
}

/// Files too large to keep in the repository: STL meshes and `.npy` height maps.
fn is_bulky(p: &Path) -> bool {
    p.extension().is_some_and(|e| e == "stl" || e == "npy")
}

#[test]
fn every_example_runs_cleanly_and_its_outputs_are_current() {
    let fresh = std::env::temp_dir().join(format!("mgr-examples-{}", std::process::id()));
    let mut stale = Vec::new();
    for path in examples() {
        let text = std::fs::read_to_string(&path).unwrap();
        let file = SourceFile::new(path.display().to_string(), text);
        let out = run_source(&file, Loader::default());
        let rendered: String = out.diagnostics.iter().map(|d| d.render_plain()).collect();
        assert!(!out.has_errors(), "{}:\n{rendered}", path.display());
        assert!(!out.emits.is_empty(), "{} emits nothing", path.display());
        let stem = path.file_stem().unwrap().to_string_lossy().to_string();
        for e in &out.emits {
            let (drawing, listing) = output::drawing_of(e).unwrap();
            insta::assert_snapshot!(format!("{stem}__{}__listing", e.name), listing);
            let svg = match &drawing {
                output::Drawing::Picture(p) => {
                    mgr::render::picture_to_svg(p, &mgr::render::SvgOptions::default())
                }
                output::Drawing::Strip(s) => {
                    mgr::render::strip_to_svg(s, &mgr::render::SvgOptions::default())
                }
            };
            // A carved stone's SVG draws every section of it: examples/out holds it, compared
            // byte for byte below, which is enough.
            if !is_carved_stone(&e.value) {
                insta::assert_snapshot!(format!("{stem}__{}__svg", e.name), svg);
            }
        }
        let written = output::write_emits(&out.emits, &fresh).unwrap();
        for w in written {
            if is_bulky(&w) {
                // Meshes and height maps are made, not checked in (they run to megabytes):
                // they must exist and be whole; the determinism test compares their bytes.
                let len = std::fs::metadata(&w).map(|m| m.len()).unwrap_or(0);
                assert!(len > 0, "{} is empty", w.display());
                continue;
            }
            let checked_in = Path::new("examples/out").join(w.file_name().unwrap());
            let same = std::fs::read(&checked_in).ok() == std::fs::read(&w).ok();
            if !same {
                stale.push(checked_in.display().to_string());
            }
        }
    }
    // The fresh copies are only for the comparison: they run to hundreds of megabytes.
    let _ = std::fs::remove_dir_all(&fresh);
    assert!(
        stale.is_empty(),
        "examples/out is out of date: {stale:?}\nregenerate with: for f in examples/*.mgr; do cargo run --release -- run \"$f\" --out examples/out; done"
    );
}

#[test]
fn running_twice_gives_byte_identical_files() {
    let dir =
        |k: u32| std::env::temp_dir().join(format!("mgr-determinism-{}-{k}", std::process::id()));
    for path in examples() {
        let text = std::fs::read_to_string(&path).unwrap();
        let file = SourceFile::new(path.display().to_string(), text);
        let a = output::write_emits(&run_source(&file, Loader::default()).emits, &dir(1)).unwrap();
        let b = output::write_emits(&run_source(&file, Loader::default()).emits, &dir(2)).unwrap();
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(
                std::fs::read(x).unwrap(),
                std::fs::read(y).unwrap(),
                "{}",
                x.display()
            );
        }
    }
}

/// A pixel dark enough to be drawn in black or shaded in shadow: grey reference lines (#999999)
/// and white paper are not.
fn is_dark(p: tiny_skia::PremultipliedColorU8) -> bool {
    let luma = 299 * p.red() as u32 + 587 * p.green() as u32 + 114 * p.blue() as u32;
    p.alpha() > 0 && luma < 1000 * 0x60
}

/// How many pixels of a PNG are dark.
fn dark_pixels(png: &[u8]) -> usize {
    match tiny_skia::Pixmap::decode_png(png) {
        Ok(pixmap) => pixmap.pixels().iter().filter(|p| is_dark(**p)).count(),
        Err(_) => 0,
    }
}

#[test]
fn every_picture_draws_something() {
    let mut blank = Vec::new();
    let mut pngs: Vec<PathBuf> = std::fs::read_dir("examples/out")
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "png"))
        .collect();
    pngs.sort();
    assert!(!pngs.is_empty(), "examples/out holds no pictures");
    for png in pngs {
        let dark = dark_pixels(&std::fs::read(&png).unwrap());
        if dark == 0 {
            blank.push(png.display().to_string());
        }
    }
    assert!(
        blank.is_empty(),
        "pictures with nothing drawn in them: {blank:?}"
    );
}

#[test]
fn a_picture_in_grey_alone_counts_as_blank() {
    let mut grey = tiny_skia::Pixmap::new(8, 8).unwrap();
    grey.fill(tiny_skia::Color::from_rgba8(0x99, 0x99, 0x99, 0xff));
    assert_eq!(dark_pixels(&grey.encode_png().unwrap()), 0);
    let mut black = grey.clone();
    black.fill_rect(
        tiny_skia::Rect::from_xywh(0.0, 0.0, 1.0, 1.0).unwrap(),
        &tiny_skia::Paint::default(),
        tiny_skia::Transform::identity(),
        None,
    );
    assert_eq!(dark_pixels(&black.encode_png().unwrap()), 1);
}
