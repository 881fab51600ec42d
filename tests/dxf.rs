//! DXF in and out: files written the way AutoCAD (R12), LibreCAD/QCAD (R2000, handles) and Rhino
//! (splines, ellipses) write them, read as shapes; shapes and toolpaths written and read back;
//! and the written files checked by ezdxf's audit. That check runs the Python in `MGR_PYTHON`
//! (CI makes a venv with ezdxf and sets it); without it the check is skipped and says so,
//! unless `MGR_REQUIRE_EZDXF` is set, when it fails.

use std::f64::consts::{FRAC_PI_2, PI, TAU};
use std::path::{Path, PathBuf};
use std::process::Command;

use glam::DVec2;
use mgr::diag::SourceFile;
use mgr::eval::{run_source, Loader, Value};
use mgr::io::dxf::write::shape_to_dxf;
use mgr::io::{read_dxf, ReadOptions};
use mgr::making::Making;
use mgr::shape::{Element, Geometry, Shape};
use mgr::toolpath::dxf::toolpath_to_dxf;

fn fixture(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/dxf")
        .join(name)
}

fn read_text(name: &str, text: String, fit: Option<f64>) -> Result<Shape, String> {
    let file = SourceFile::new(name, text);
    read_dxf(
        &file,
        &ReadOptions {
            fit_curves: fit,
            ..ReadOptions::default()
        },
    )
    .map(Shape::from_elements)
    .map_err(|d| d.render_plain())
}

fn read(name: &str, fit: Option<f64>) -> Result<Shape, String> {
    let text = std::fs::read_to_string(fixture(name)).unwrap_or_default();
    read_text(name, text, fit)
}

fn shape(name: &str, fit: Option<f64>) -> Shape {
    read(name, fit).unwrap_or_else(|e| panic!("{e}"))
}

fn arcs(s: &Shape) -> Vec<(DVec2, f64, f64, f64, Option<String>)> {
    s.elements()
        .into_iter()
        .filter_map(|e| match e.geometry {
            Geometry::Arc {
                center,
                radius,
                start,
                end,
            } => Some((center, radius, start, end, e.label.map(|l| l.to_string()))),
            _ => None,
        })
        .collect()
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() < 1e-6
}

#[test]
fn entities_only_r12() {
    let s = shape("r12-entities-only.dxf", None);
    insta::assert_snapshot!(s.listing());
    let e = s.elements();
    assert_eq!(
        e.iter()
            .filter(|e| matches!(e.geometry, Geometry::Segment { .. }))
            .count(),
        3
    );
    assert_eq!(
        e.iter()
            .filter(|e| matches!(e.geometry, Geometry::Circle { .. }))
            .count(),
        1
    );
    assert!(e.iter().all(|e| e.label.is_none()), "layer 0 is no label");
}

#[test]
fn closed_r12_polylines_keep_their_closing_side() {
    // Flag 70 bit 1: a rectangle of four vertices and a circle of two bulged vertices (its
    // second half is the closing side).
    let s = shape("r12-closed-polylines.dxf", None);
    let e = s.elements();
    let segments: Vec<_> = e
        .iter()
        .filter(|e| matches!(e.geometry, Geometry::Segment { .. }))
        .collect();
    assert_eq!(segments.len(), 4, "{}", s.listing());
    let from_origin_up = segments.iter().any(|e| {
        matches!(e.geometry, Geometry::Segment { a, b }
            if (a == DVec2::new(0.0, 0.0) && b == DVec2::new(0.0, 30.0))
                || (b == DVec2::new(0.0, 0.0) && a == DVec2::new(0.0, 30.0)))
    });
    assert!(
        from_origin_up,
        "the closing side (0, 30)-(0, 0): {}",
        s.listing()
    );
    let circles: Vec<_> = e
        .iter()
        .filter_map(|e| match e.geometry {
            Geometry::Circle { center, radius } => Some((center, radius)),
            _ => None,
        })
        .collect();
    assert_eq!(circles.len(), 1, "{}", s.listing());
    assert!(circles[0].0.distance(DVec2::new(20.0, 15.0)) < 1e-9 && close(circles[0].1, 5.0));
    assert!(arcs(&s).is_empty(), "{}", s.listing());
}

#[test]
fn autocad_r12_blocks_layers_and_bulges() {
    let s = shape("autocad-r12.dxf", None);
    insta::assert_snapshot!(s.listing());
    // The block's lens (two quarter-turn bulges on a chord of 10) at scale 1 and 2, on the
    // INSERT's layer; its line keeps its own layer.
    let r1 = 10.0 / (2.0 * (PI / 4.0).sin());
    let lens: Vec<_> = arcs(&s)
        .into_iter()
        .filter(|a| a.4.as_deref() == Some("STAR"))
        .collect();
    assert_eq!(lens.len(), 4, "{lens:?}");
    assert_eq!(lens.iter().filter(|a| close(a.1, r1)).count(), 2);
    assert_eq!(lens.iter().filter(|a| close(a.1, 2.0 * r1)).count(), 2);
    // The second insert is turned a quarter round: its lens lies along y, from 0 to 20 (base
    // point (5, 0) at the origin, then scaled by 2).
    let up = lens
        .iter()
        .filter(|a| close(a.1, 2.0 * r1))
        .all(|a| close(a.0.x, 0.0) || close(a.0.y, 10.0));
    assert!(up, "{lens:?}");
    let axis = s
        .elements()
        .into_iter()
        .filter(|e| e.label.as_deref() == Some("AXIS"))
        .count();
    assert_eq!(axis, 2);
    // TEXT is a labelled point.
    assert!(s
        .elements()
        .iter()
        .any(|e| matches!(e.geometry, Geometry::Point(_)) && e.label.as_deref() == Some("centre")));
}

#[test]
fn librecad_r2000_polyline_and_mirrored_arc() {
    let s = shape("librecad-r2000.dxf", None);
    insta::assert_snapshot!(s.listing());
    let outline: Vec<Element> = s
        .elements()
        .into_iter()
        .filter(|e| e.label.as_deref() == Some("OUTLINE"))
        .collect();
    assert_eq!(outline.len(), 8, "four sides and four rounded corners");
    let corners = arcs(&s)
        .into_iter()
        .filter(|a| a.4.is_some() && close(a.1, 5.0) && close(a.3 - a.2, FRAC_PI_2))
        .count();
    assert_eq!(corners, 4);
    // Normal (0, 0, −1): OCS centre (−20, 10) is (20, 10), and 0°..90° runs 90°..180°.
    let mirrored = arcs(&s).into_iter().find(|a| close(a.1, 6.0));
    let Some((c, _, start, end, _)) = mirrored else {
        panic!("no arc of radius 6")
    };
    assert!((c - DVec2::new(20.0, 10.0)).length() < 1e-9);
    assert!(close(start, FRAC_PI_2) && close(end, PI), "{start} {end}");
}

#[test]
fn rhino_curves_need_a_tolerance_unless_circular() {
    let e = read("rhino-curves.dxf", None).err().unwrap_or_default();
    assert!(e.contains("mgr::dxf::unsupported"), "{e}");
    assert!(e.contains("--fit-curves"), "{e}");
    let fit = 0.01;
    let s = shape("rhino-curves.dxf", Some(fit));
    let all = arcs(&s);
    // The spline that is a quarter circle is one arc; the round ellipse a half circle.
    assert!(all
        .iter()
        .any(
            |a| (a.0 - DVec2::new(50.0, 0.0)).length() < 1e-2 && close(a.1 - 20.0, 0.0)
                || (a.1 - 20.0).abs() < 1e-2
        ));
    let half = all
        .iter()
        .find(|a| (a.0 - DVec2::new(50.0, 40.0)).length() < 1e-9 && close(a.1, 8.0));
    let Some(&(_, _, start, end, _)) = half else {
        panic!("no half circle: {all:?}")
    };
    assert!(close(start, FRAC_PI_2) && close(end, 3.0 * FRAC_PI_2));
    // The true ellipse (15 by 7.5 about (0, 40)) is fitted: every arc within the tolerance.
    let on_ellipse: Vec<_> = all
        .iter()
        .filter(|a| {
            a.4.as_deref() == Some("CURVES") && (a.0 - DVec2::new(0.0, 40.0)).length() < 15.0
        })
        .collect();
    assert!(on_ellipse.len() >= 4, "{on_ellipse:?}");
    for &&(c, r, start, end, _) in &on_ellipse {
        for k in 0..=40 {
            let t = start + (end - start) * k as f64 / 40.0;
            let p = c + r * DVec2::from_angle(t) - DVec2::new(0.0, 40.0);
            // Distance to the ellipse, from a dense sampling of it.
            let d = (0..20_000)
                .map(|j| {
                    let s = TAU * j as f64 / 20_000.0;
                    (DVec2::new(15.0 * s.cos(), 7.5 * s.sin()) - p).length()
                })
                .fold(f64::INFINITY, f64::min);
            assert!(d <= fit + 1e-3, "{d} from the ellipse");
        }
    }
}

fn sample_shape() -> Shape {
    let el = |geometry, label: Option<&str>| Element {
        geometry,
        label: label.map(Into::into),
        weight: 1.0,
    };
    Shape::from_elements(vec![
        el(
            Geometry::Segment {
                a: DVec2::new(0.0, 0.0),
                b: DVec2::new(30.0, 10.0),
            },
            None,
        ),
        el(
            Geometry::Arc {
                center: DVec2::new(5.0, 5.0),
                radius: 12.5,
                start: 0.25,
                end: 4.0,
            },
            None,
        ),
        el(
            Geometry::Circle {
                center: DVec2::new(-3.0, 2.0),
                radius: 1.0 / 3.0,
            },
            Some("holes"),
        ),
        el(
            Geometry::Segment {
                a: DVec2::new(0.0, 20.0),
                b: DVec2::new(10.0, 20.0),
            },
            Some("x"),
        ),
        el(Geometry::Point(DVec2::new(1.5, -2.0)), Some("o")),
    ])
}

#[test]
fn a_shape_round_trips_and_is_the_same_bytes_each_time() {
    let s = sample_shape();
    let bytes = shape_to_dxf(&s.elements()).unwrap_or_default();
    assert_eq!(bytes, shape_to_dxf(&s.elements()).unwrap_or_default());
    let back = read_text(
        "back.dxf",
        String::from_utf8(bytes).unwrap_or_default(),
        None,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(back.listing(), s.listing());
}

const JOB: &str = r#"
let stone = block(60mm, 40mm, 20mm)
let t = flat(2mm)
let c = circle((30, 20), 10mm)
carve(stone, [phase(1, "ring", [engrave(c, t, 1mm)]), phase(2, "line", [engrave(segment((5, 5), (55, 5)), t, 0.5mm)])])
"#;

fn job() -> mgr::toolpath::ir::Toolpath {
    let out = run_source(&SourceFile::new("job.mgr", JOB), Loader::default());
    let shown: String = out.diagnostics.iter().map(|d| d.render_plain()).collect();
    assert!(!out.has_errors(), "{shown}");
    match out.value {
        Some(Value::Making(m)) => match m.as_ref() {
            Making::Job(tp, _) => tp.clone(),
            _ => panic!("not a job"),
        },
        _ => panic!("not a job"),
    }
}

#[test]
fn a_toolpath_is_its_moves_in_layers() {
    let tp = job();
    let bytes = toolpath_to_dxf(&tp).unwrap_or_default();
    let text = String::from_utf8(bytes).unwrap_or_default();
    for layer in ["RAPID", "T1-PHASE-1", "T1-PHASE-2"] {
        assert!(
            text.lines().any(|l| l.trim_end() == layer),
            "no layer {layer}"
        );
    }
    // Read back (z dropped): the ring's arcs are a circle of radius 10 on phase 1's layer.
    let back = read_text("tp.dxf", text, None).unwrap_or_else(|e| panic!("{e}"));
    let ring = back.elements().into_iter().any(|e| {
        e.label.as_deref() == Some("T1-PHASE-1")
            && matches!(e.geometry, Geometry::Circle { center, radius }
                if (center - DVec2::new(30.0, 20.0)).length() < 1e-9 && close(radius, 10.0))
    });
    assert!(ring, "{}", back.listing());
}

/// ezdxf's audit of a file: its errors and fixes, or `None` when ezdxf is not available.
fn audit(path: &Path) -> Option<String> {
    let python = std::env::var("MGR_PYTHON").ok().filter(|p| !p.is_empty());
    let required = std::env::var_os("MGR_REQUIRE_EZDXF").is_some();
    let script = "import sys, ezdxf\n\
        doc = ezdxf.readfile(sys.argv[1])\n\
        a = doc.audit()\n\
        print(len(a.errors), len(a.fixes))\n\
        for e in a.errors: print('error', e.message)\n\
        for f in a.fixes: print('fix', f.message)\n";
    let run = python.as_ref().and_then(|py| {
        Command::new(py)
            .args(["-c", script])
            .arg(path)
            .output()
            .ok()
    });
    match run {
        Some(out) if out.status.success() => {
            Some(String::from_utf8_lossy(&out.stdout).into_owned())
        }
        Some(out) if required => panic!(
            "ezdxf failed on {}: {}",
            path.display(),
            String::from_utf8_lossy(&out.stderr)
        ),
        None if required => {
            panic!("MGR_REQUIRE_EZDXF is set but MGR_PYTHON ({python:?}) does not run")
        }
        _ => {
            eprintln!("skipped: no Python with ezdxf (set MGR_PYTHON to one)");
            None
        }
    }
}

#[test]
fn written_files_pass_ezdxf_audit() {
    let dir = std::env::temp_dir().join(format!("mgr-dxf-audit-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let files = [
        ("shape.dxf", shape_to_dxf(&sample_shape().elements())),
        ("job.dxf", toolpath_to_dxf(&job())),
    ];
    for (name, bytes) in files {
        let path = dir.join(name);
        let bytes = bytes.unwrap_or_else(|d| panic!("{}", d.render_plain()));
        std::fs::write(&path, bytes).unwrap_or_else(|e| panic!("{e}"));
        let Some(report) = audit(&path) else {
            return;
        };
        // No errors; the one fix ezdxf makes is to the tables' head handles, which the `dxf`
        // crate writes as 0, and ezdxf repairs when it reads the file.
        assert!(report.starts_with("0 "), "{name}: {report}");
        let fixes: Vec<&str> = report.lines().filter(|l| l.starts_with("fix")).collect();
        assert!(
            fixes
                .iter()
                .all(|f| f.contains("invalid table head handle")),
            "{name}: {report}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

fn mgr(args: &[&str]) -> (i32, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_mgr"))
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("{e}"));
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

#[test]
fn the_command_line_reads_and_writes_dxf() {
    let dir = std::env::temp_dir().join(format!("mgr-dxf-cli-{}", std::process::id()));
    let _ = std::fs::create_dir_all(&dir);
    let rhino = fixture("rhino-curves.dxf");
    let svg = dir.join("rhino.svg");
    let (code, err) = mgr(&[
        "render",
        &rhino.to_string_lossy(),
        "-o",
        &svg.to_string_lossy(),
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("mgr::dxf::unsupported"), "{err}");
    let (code, err) = mgr(&[
        "render",
        &rhino.to_string_lossy(),
        "--fit-curves",
        "0.01mm",
        "-o",
        &svg.to_string_lossy(),
    ]);
    assert_eq!(code, 0, "{err}");
    // A program's job as DXF, and `run --dxf` beside the pictures.
    let prog = dir.join("job.mgr");
    std::fs::write(
        &prog,
        format!("{JOB}\nemit it as \"job\"\n").replace("\ncarve(", "\nlet it = carve("),
    )
    .unwrap_or_default();
    let out = dir.join("out");
    let (code, err) = mgr(&[
        "run",
        &prog.to_string_lossy(),
        "--dxf",
        "-o",
        &out.to_string_lossy(),
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(out.join("job.dxf").is_file());
    let lhs = fixture("r12-entities-only.dxf");
    let (code, err) = mgr(&["match", &lhs.to_string_lossy(), &lhs.to_string_lossy()]);
    assert_eq!(code, 0, "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn broken_files_are_diagnostics() {
    let cases = [
        ("not-dxf", "hello\nworld\n".to_string(), "mgr::dxf::parse"),
        (
            "missing-block",
            "  0\nSECTION\n  2\nENTITIES\n  0\nINSERT\n  8\n0\n  2\nNOPE\n 10\n0\n 20\n0\n 30\n0\n  0\nENDSEC\n  0\nEOF\n".to_string(),
            "mgr::dxf::block",
        ),
        (
            "tilted",
            "  0\nSECTION\n  2\nENTITIES\n  0\nCIRCLE\n  8\n0\n 10\n0\n 20\n0\n 30\n0\n 40\n1\n210\n1\n220\n0\n230\n0\n  0\nENDSEC\n  0\nEOF\n".to_string(),
            "mgr::dxf::not-planar",
        ),
        (
            "empty",
            "  0\nSECTION\n  2\nENTITIES\n  0\nENDSEC\n  0\nEOF\n".to_string(),
            "mgr::dxf::degenerate",
        ),
    ];
    for (name, text, code) in cases {
        let e = read_text(name, text, None).err().unwrap_or_default();
        assert!(e.contains(code), "{name}: {e}");
    }
}

#[test]
fn a_block_that_places_itself_ends() {
    let text = "  0\nSECTION\n  2\nBLOCKS\n  0\nBLOCK\n  8\n0\n  2\nLOOP\n 70\n0\n 10\n0\n 20\n0\n 30\n0\n  0\nINSERT\n  8\n0\n  2\nLOOP\n 10\n1\n 20\n0\n 30\n0\n  0\nENDBLK\n  8\n0\n  0\nENDSEC\n  0\nSECTION\n  2\nENTITIES\n  0\nINSERT\n  8\n0\n  2\nLOOP\n 10\n0\n 20\n0\n 30\n0\n  0\nENDSEC\n  0\nEOF\n";
    let e = read_text("loop.dxf", text.to_string(), None)
        .err()
        .unwrap_or_default();
    assert!(e.contains("mgr::dxf::block"), "{e}");
}
