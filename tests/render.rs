//! Pictures and SVG reading: snapshots of the SVG text, round trips through the reader, PNG
//! output, and the reader's diagnostics.

use std::f64::consts::{PI, TAU};
use std::sync::Arc;

use glam::DVec2;
use mgr::diag::{Diagnostic, SourceFile};
use mgr::io::read_svg;
use mgr::render::{
    picture_to_png, picture_to_svg, shape_picture, strip_to_png, strip_to_svg, Picture, PngOptions,
    Strip, Style, SvgOptions,
};
use mgr::shape::{Element, Geometry};
use proptest::prelude::*;

fn p(x: f64, y: f64) -> DVec2 {
    DVec2::new(x, y)
}

fn labelled_point(at: DVec2, label: &str) -> Element {
    Element::labelled(Geometry::Point(at), label)
}

/// Centre of the k-th circle around the first in the six-fold grid of radius `r`.
fn around(k: usize, r: f64) -> DVec2 {
    let t = (60.0 * k as f64).to_radians();
    r * p(t.cos(), t.sin())
}

/// The last step of the thesis's Figure 3.3: six circles of the grid drawn (grey), the seventh
/// added (black), its centre marked `x` (the compass's steady arm), the centres it was drawn
/// through marked `o`, and the first circle's centre marked `+`.
fn grid_picture() -> Picture {
    let mut reference = vec![Element::circle(DVec2::ZERO, 10.0)];
    reference.extend((0..5).map(|k| Element::circle(around(k, 10.0), 10.0)));
    reference.push(labelled_point(DVec2::ZERO, "+"));
    let new = vec![
        Element::circle(around(5, 10.0), 10.0),
        labelled_point(around(5, 10.0), "x"),
        labelled_point(around(0, 10.0), "o"),
        labelled_point(around(4, 10.0), "o"),
    ];
    shape_picture(new, reference).with_title("seven circles")
}

/// Arcs crossing angle 0, arcs over half a turn, labelled and weighted ones, and a named point.
fn arc_picture() -> Picture {
    let new = vec![
        // Crossing angle 0: from -30° to 30°.
        Element::arc(DVec2::ZERO, 10.0, -PI / 6.0, PI / 6.0),
        // Over half a turn.
        Element::arc(p(25.0, 0.0), 8.0, 0.25 * PI, 1.75 * PI),
        // Over half a turn and across angle 0, labelled.
        Element::labelled(
            Geometry::Arc {
                center: p(25.0, 0.0),
                radius: 5.0,
                start: 1.5 * PI,
                end: 1.5 * PI + 1.6 * PI,
            },
            "A",
        ),
        // A short arc, weight 2.
        Element {
            weight: 2.0,
            ..Element::arc(p(0.0, -20.0), 12.0, 0.5 * PI - 0.1, 0.5 * PI + 0.1)
        },
        // Just under a full turn.
        Element::arc(p(0.0, -20.0), 4.0, 0.1, 0.1 + TAU - 0.05),
        Element::labelled(
            Geometry::Segment {
                a: p(-10.0, -30.0),
                b: p(35.0, -30.0),
            },
            "B",
        ),
        labelled_point(p(25.0, 0.0), "Apex"),
        labelled_point(p(0.0, -20.0), "."),
        Element::point(p(10.0, 0.0)),
    ];
    shape_picture(new, vec![Element::circle(p(25.0, 0.0), 8.0)])
}

fn step(n: usize) -> Picture {
    let mut reference = vec![Element::circle(DVec2::ZERO, 10.0)];
    reference.extend((0..n.saturating_sub(1)).map(|k| Element::circle(around(k, 10.0), 10.0)));
    let mut pic = if n == 0 {
        shape_picture(
            vec![
                Element::circle(DVec2::ZERO, 10.0),
                labelled_point(DVec2::ZERO, "+"),
            ],
            vec![],
        )
    } else {
        let c = around(n - 1, 10.0);
        let mut new = vec![Element::circle(c, 10.0), labelled_point(c, "x")];
        new.push(labelled_point(DVec2::ZERO, "o"));
        shape_picture(new, reference)
    };
    pic.title = Some(format!("step {n}"));
    pic
}

fn three_panel_strip() -> Strip {
    Strip::new(
        vec![step(0), step(1), step(2)],
        vec!["⇒ r1".into(), "⇒ r1".into()],
    )
}

fn svg_of(pic: &Picture) -> String {
    picture_to_svg(pic, &SvgOptions::default())
}

fn read(text: &str) -> Vec<Element> {
    let f = SourceFile::new("test.svg", text);
    read_svg(&f).unwrap_or_else(|d| panic!("{}", d.render_plain()))
}

#[test]
fn grid_svg_snapshot() {
    insta::assert_snapshot!(svg_of(&grid_picture()));
}

#[test]
fn arcs_svg_snapshot() {
    insta::assert_snapshot!(svg_of(&arc_picture()));
}

#[test]
fn strip_svg_snapshot() {
    insta::assert_snapshot!(strip_to_svg(&three_panel_strip(), &SvgOptions::default()));
}

#[test]
fn rule_diagram_svg_has_a_single_arrow() {
    let s = Strip::rule(step(0), step(1), Some("r1"));
    let svg = strip_to_svg(&s, &SvgOptions::default());
    assert!(svg.contains("data-mgr-separator=\"single\""));
    assert!(svg.contains(">r1</text>"));
}

// ---------------------------------------------------------------------------------------------
// Round trips: elements → SVG → elements.

/// Whether two element lists agree: same kinds, labels and weights in the same order; every
/// number the file holds (coordinates, centres, radii, weights) within `tol`, and the end points
/// of arcs — which a reader derives from the others — within `2 tol`.
fn assert_same(expected: &[Element], got: &[Element], tol: f64) {
    assert_eq!(
        expected.len(),
        got.len(),
        "element counts differ:\n{expected:#?}\n{got:#?}"
    );
    for (i, (e, g)) in expected.iter().zip(got).enumerate() {
        assert_eq!(e.label, g.label, "label of element {i}");
        assert!((e.weight - g.weight).abs() <= tol, "weight of element {i}");
        let near = |a: DVec2, b: DVec2| (a - b).abs().max_element() <= tol;
        let near2 = |a: DVec2, b: DVec2| (a - b).length() <= 2.0 * tol;
        let ok = match (&e.geometry, &g.geometry) {
            (Geometry::Point(a), Geometry::Point(b)) => near(*a, *b),
            (Geometry::Segment { a, b }, Geometry::Segment { a: c, b: d }) => {
                near(*a, *c) && near(*b, *d)
            }
            (
                Geometry::Circle { center, radius },
                Geometry::Circle {
                    center: c2,
                    radius: r2,
                },
            ) => near(*center, *c2) && (radius - r2).abs() <= tol,
            (
                Geometry::Arc {
                    center,
                    radius,
                    start,
                    end,
                },
                Geometry::Arc {
                    center: c2,
                    radius: r2,
                    start: s2,
                    end: e2,
                },
            ) => {
                let at = |c: DVec2, r: f64, t: f64| c + r * DVec2::new(t.cos(), t.sin());
                let mid1 = at(*center, *radius, (start + end) / 2.0);
                let mid2 = at(*c2, *r2, (s2 + e2) / 2.0);
                (0.0..TAU).contains(s2)
                    && s2 < e2
                    && *e2 < s2 + TAU
                    && near(*center, *c2)
                    && (radius - r2).abs() <= tol
                    && near2(at(*center, *radius, *start), at(*c2, *r2, *s2))
                    && near2(at(*center, *radius, *end), at(*c2, *r2, *e2))
                    && near2(mid1, mid2)
            }
            _ => false,
        };
        assert!(ok, "element {i} differs:\n{e:?}\n{g:?}");
    }
}

fn round_trip(pic: &Picture) {
    let svg = svg_of(pic);
    let expected: Vec<Element> = pic.drawn_elements().into_iter().cloned().collect();
    assert_same(&expected, &read(&svg), 1e-4);
}

#[test]
fn grid_round_trips() {
    round_trip(&grid_picture());
}

#[test]
fn arcs_round_trip() {
    round_trip(&arc_picture());
}

#[test]
fn highlight_layers_round_trip() {
    let pic = Picture::new()
        .with_layer(
            Style::Highlight(3),
            vec![Element::segment(p(1.0, 2.0), p(-3.0, 4.5))],
        )
        .with_layer(Style::New, vec![labelled_point(p(0.5, 0.5), "<&\"'>")]);
    round_trip(&pic);
}

fn arb_point() -> impl Strategy<Value = DVec2> {
    (-100.0..100.0f64, -100.0..100.0f64).prop_map(|(x, y)| p(x, y))
}

fn arb_element() -> impl Strategy<Value = Element> {
    let label = prop_oneof![
        Just(None),
        Just(Some("A")),
        Just(Some("x")),
        Just(Some("o")),
        Just(Some("+")),
        Just(Some("lbl"))
    ];
    let geometry = prop_oneof![
        arb_point().prop_map(Geometry::Point),
        (arb_point(), arb_point())
            .prop_filter("long enough", |(a, b)| (*a - *b).length() > 1e-2)
            .prop_map(|(a, b)| Geometry::Segment { a, b }),
        (arb_point(), 0.5..50.0f64)
            .prop_map(|(center, radius)| Geometry::Circle { center, radius }),
        (arb_point(), 0.5..50.0f64, 0.0..TAU, 0.002..(TAU - 0.002)).prop_map(
            |(center, radius, start, sweep)| Geometry::Arc {
                center,
                radius,
                start,
                end: start + sweep,
            }
        ),
    ];
    (
        geometry,
        label,
        prop_oneof![Just(1.0), Just(2.0), Just(0.5)],
    )
        .prop_map(|(g, l, w)| Element {
            geometry: g,
            label: l.map(Into::into),
            weight: w,
        })
}

proptest! {
    // Failures are reported, not stored: the cases are cheap to find again.
    #![proptest_config(ProptestConfig {
        cases: 200,
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn any_picture_round_trips(
        reference in prop::collection::vec(arb_element(), 0..4),
        new in prop::collection::vec(arb_element(), 1..6),
    ) {
        round_trip(&shape_picture(new, reference));
    }

    /// Whatever the bytes, the reader answers with elements or a diagnostic.
    #[test]
    fn reader_never_panics_on_mutated_files(
        cut in 0usize..2000,
        insert in "[<>/=\" a-zA-Z0-9.#-]{0,8}",
    ) {
        let svg = svg_of(&arc_picture());
        let mut cut = cut.min(svg.len());
        while !svg.is_char_boundary(cut) {
            cut -= 1;
        }
        let text = format!("{}{}{}", &svg[..cut], insert, &svg[cut..]);
        let _ = read_svg(&SourceFile::new("fuzz.svg", text));
    }

    #[test]
    fn reader_never_panics_on_path_data(d in "[MmLlHhVvZzAaCcQqSsTt0-9 .,eE+-]{0,40}") {
        let text = format!(r#"<svg xmlns="http://www.w3.org/2000/svg"><path d="{d}"/></svg>"#);
        let _ = read_svg(&SourceFile::new("fuzz.svg", text));
    }

    #[test]
    fn reader_never_panics_on_attributes(
        v in "[-+0-9.eE a-z(),%]{0,16}",
        name in prop::sample::select(vec!["r", "cx", "x1", "width", "points", "transform", "data-x", "data-mgr-weight", "data-mgr-center"]),
        tag in prop::sample::select(vec!["circle", "line", "rect", "polyline", "g", "text", "ellipse", "path"]),
    ) {
        let text = format!(
            r#"<svg xmlns="http://www.w3.org/2000/svg"><{tag} data-mgr-label="x" d="M 0 0 A 1 1 0 0 0 1 1" {name}="{v}" r="1" width="1" height="1" x2="1" points="0 0 1 1">t</{tag}></svg>"#
        );
        let _ = read_svg(&SourceFile::new("fuzz.svg", text));
    }
}

// ---------------------------------------------------------------------------------------------
// Reading files made elsewhere.

fn fixture(name: &str) -> Arc<SourceFile> {
    let path = format!("{}/tests/fixtures/svg/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    SourceFile::new(name, text)
}

/// One line per element, rounded, for snapshots.
fn listing(es: &[Element]) -> String {
    es.iter()
        .map(|e| mgr::shape::element_line(e) + "\n")
        .collect()
}

#[test]
fn editor_file_reads() {
    let es = read_svg(&fixture("editor.svg")).unwrap_or_else(|d| panic!("{}", d.render_plain()));
    insta::assert_snapshot!(listing(&es));
}

#[test]
fn relative_commands_read_like_absolute_ones() {
    let abs = read(
        r#"<svg xmlns="http://www.w3.org/2000/svg"><path d="M 10 10 L 20 10 H 30 V 20 A 5 5 0 0 1 20 30 A 10 10 0 1 0 10 20 Z"/></svg>"#,
    );
    let rel = read(
        r#"<svg xmlns="http://www.w3.org/2000/svg"><path d="m 10 10 l 10 0 h 10 v 10 a 5 5 0 0 1 -10 10 a 10 10 0 1 0 -10 -10 z"/></svg>"#,
    );
    assert_eq!(abs.len(), 6);
    assert_same(&abs, &rel, 1e-12);
}

// ---------------------------------------------------------------------------------------------
// Diagnostics: one per kind, with the span on the offending element.

fn error_of(name: &str, text: &str) -> (Diagnostic, Arc<SourceFile>) {
    let f = SourceFile::new(name, text);
    match read_svg(&f) {
        Ok(es) => panic!("{name}: expected an error, read {es:?}"),
        Err(d) => (d, f),
    }
}

/// The diagnostic's one label lies inside the element that starts at `element`, and covers it
/// when `whole` is set.
fn assert_span_on(d: &Diagnostic, text: &str, element: &str, whole: bool) {
    let start = text
        .find(element)
        .unwrap_or_else(|| panic!("no {element:?}"));
    let end = start + text[start..].find("/>").map_or(0, |i| i + 2);
    assert_eq!(d.labels.len(), 1);
    let s = d.labels[0].span;
    let (s0, s1) = (s.start as usize, s.end as usize);
    if whole {
        assert_eq!((s0, s1), (start, end), "span {s:?} is not the element");
    } else {
        assert!(
            s0 >= start && s1 <= end && s1 > s0,
            "span {s:?} is not inside {start}..{end}"
        );
    }
}

const HEAD: &str =
    "<svg xmlns=\"http://www.w3.org/2000/svg\">\n  <line x1=\"0\" y1=\"0\" x2=\"10\" y2=\"0\"/>\n";

#[test]
fn error_xml() {
    let text = format!("{HEAD}  <circle r=\"1\">\n</svg>\n");
    let (d, _) = error_of("broken.svg", &text);
    assert_eq!(d.code, "mgr::svg::xml");
    insta::assert_snapshot!(d.render_plain());
}

#[test]
fn error_attribute() {
    let text = format!("{HEAD}  <circle id=\"c1\" cx=\"5\" cy=\"five\" r=\"1\"/>\n</svg>\n");
    let (d, _) = error_of("attribute.svg", &text);
    assert_eq!(d.code, "mgr::svg::attribute");
    assert_span_on(&d, &text, "<circle", false);
    insta::assert_snapshot!(d.render_plain());
}

#[test]
fn error_missing_attribute() {
    let text = format!("{HEAD}  <rect x=\"1\" y=\"1\" height=\"4\"/>\n</svg>\n");
    let (d, _) = error_of("missing.svg", &text);
    assert_eq!(d.code, "mgr::svg::attribute");
    assert_span_on(&d, &text, "<rect", true);
    insta::assert_snapshot!(d.render_plain());
}

#[test]
fn error_path_data() {
    let text = format!("{HEAD}  <path d=\"M 0 0 L 5\"/>\n</svg>\n");
    let (d, _) = error_of("path.svg", &text);
    assert_eq!(d.code, "mgr::svg::attribute");
    assert_span_on(&d, &text, "<path", false);
    insta::assert_snapshot!(d.render_plain());
}

#[test]
fn error_curve() {
    let text = format!("{HEAD}  <path d=\"M 0 0 C 1 2 3 4 5 6\"/>\n</svg>\n");
    let (d, _) = error_of("curve.svg", &text);
    assert_eq!(d.code, "mgr::svg::unsupported");
    assert_span_on(&d, &text, "<path", false);
    insta::assert_snapshot!(d.render_plain());
}

#[test]
fn error_use() {
    let text = format!("{HEAD}  <use href=\"#a\" x=\"3\"/>\n</svg>\n");
    let (d, _) = error_of("use.svg", &text);
    assert_eq!(d.code, "mgr::svg::unsupported");
    assert_span_on(&d, &text, "<use", true);
    insta::assert_snapshot!(d.render_plain());
}

#[test]
fn error_elliptical_arc() {
    let text = format!("{HEAD}  <path id=\"petal\" d=\"M 0 0 A 10 5 0 0 1 10 0\"/>\n</svg>\n");
    let (d, _) = error_of("ellipse.svg", &text);
    assert_eq!(d.code, "mgr::svg::not-circular");
    assert_span_on(&d, &text, "<path", false);
    insta::assert_snapshot!(d.render_plain());
}

#[test]
fn error_stretched_circle() {
    let text =
        format!("{HEAD}  <g transform=\"scale(2 1)\">\n    <circle r=\"3\"/>\n  </g>\n</svg>\n");
    let (d, _) = error_of("stretched.svg", &text);
    assert_eq!(d.code, "mgr::svg::not-circular");
    assert_span_on(&d, &text, "<circle", true);
    insta::assert_snapshot!(d.render_plain());
}

#[test]
fn error_degenerate() {
    let text = format!("{HEAD}  <circle cx=\"4\" cy=\"4\" r=\"0\"/>\n</svg>\n");
    let (d, _) = error_of("zero.svg", &text);
    assert_eq!(d.code, "mgr::svg::degenerate");
    assert_span_on(&d, &text, "<circle", true);
    insta::assert_snapshot!(d.render_plain());
}

// ---------------------------------------------------------------------------------------------
// PNG.

fn png_size(png: &[u8]) -> (u32, u32) {
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
    assert_eq!(&png[12..16], b"IHDR");
    let be = |b: &[u8]| u32::from_be_bytes([b[0], b[1], b[2], b[3]]);
    (be(&png[16..20]), be(&png[20..24]))
}

#[test]
fn grid_png_has_the_requested_size_and_is_deterministic() {
    let pic = grid_picture();
    let a = picture_to_png(&pic, &PngOptions::default()).unwrap();
    let b = picture_to_png(&pic, &PngOptions::default()).unwrap();
    assert_eq!(a, b, "same picture, different bytes");
    let (w, h) = png_size(&a);
    assert_eq!(w.max(h), 800);
    // The grid is as wide as it is high, give or take the marks.
    assert!(w.abs_diff(h) < 80, "{w} × {h}");
    let small = picture_to_png(&pic, &PngOptions { size: 120 }).unwrap();
    assert_eq!(png_size(&small).0.max(png_size(&small).1), 120);
}

#[test]
fn strip_png_puts_panels_side_by_side() {
    let s = three_panel_strip();
    let a = strip_to_png(&s, &PngOptions { size: 300 }).unwrap();
    let b = strip_to_png(&s, &PngOptions { size: 300 }).unwrap();
    assert_eq!(a, b);
    let (w, h) = png_size(&a);
    assert!(w > 3 * 300 && h <= 400, "{w} × {h}");
}

/// The test pictures, written as files: to `MGR_PICTURES` when it names a folder (to look at
/// them), else to a temporary folder. Each must be a PNG of the size asked for, or SVG text that
/// parses, and read back the same from disk.
#[test]
fn test_pictures_are_written_and_read_back() {
    let dir = match std::env::var("MGR_PICTURES") {
        Ok(d) => std::path::PathBuf::from(d),
        Err(_) => std::env::temp_dir().join(format!("mgr-pictures-{}", std::process::id())),
    };
    std::fs::create_dir_all(&dir).unwrap();
    let dir = dir.as_path();
    let write = |name: &str, bytes: &[u8]| {
        let path = dir.join(name);
        std::fs::write(&path, bytes).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), bytes, "{name}");
        if name.ends_with(".png") {
            let (w, h) = png_size(bytes);
            assert!(w > 0 && h > 0, "{name}: {w} × {h}");
        } else {
            let text = std::str::from_utf8(bytes).unwrap();
            assert!(
                roxmltree::Document::parse(text).is_ok(),
                "{name} is not XML"
            );
        }
    };
    let opts = PngOptions::default();
    write("grid.png", &picture_to_png(&grid_picture(), &opts).unwrap());
    write("grid.svg", svg_of(&grid_picture()).as_bytes());
    write("arcs.png", &picture_to_png(&arc_picture(), &opts).unwrap());
    write("arcs.svg", svg_of(&arc_picture()).as_bytes());
    let strip = three_panel_strip();
    write(
        "strip.png",
        &strip_to_png(&strip, &PngOptions { size: 400 }).unwrap(),
    );
    write(
        "strip.svg",
        strip_to_svg(&strip, &SvgOptions::default()).as_bytes(),
    );
    let rule = Strip::rule(step(1), step(2), Some("r1"));
    write(
        "rule.png",
        &strip_to_png(&rule, &PngOptions { size: 400 }).unwrap(),
    );
    let mut text = Picture::new().with_layer(
        Style::New,
        vec![
            labelled_point(DVec2::ZERO, "0123456789 ABCDEFGHIJKLM"),
            labelled_point(p(0.0, -3.0), "NOPQRSTUVWXYZ +-x*.,()'"),
            labelled_point(p(0.0, -6.0), "abcdefghijklm"),
            labelled_point(p(0.0, -9.0), "nopqrstuvwxyz :;/=_!?[]<>|#"),
            Element::segment(p(0.0, 1.0), p(30.0, 1.0)),
        ],
    );
    text.title = None;
    write(
        "font.png",
        &picture_to_png(&text, &PngOptions { size: 1200 }).unwrap(),
    );
}
