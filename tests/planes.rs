//! Making with planes (U22): carving rules and definition rules that take regions, checked on
//! the simulated stone, and the stone read back as regions.

use mgr::diag::SourceFile;
use mgr::eval::{run_source, Loader};

/// Run a program; its printed lines, or the rendered diagnostics on failure.
fn run(src: &str) -> Result<Vec<String>, String> {
    let file = SourceFile::new("test.mgr", src);
    let out = run_source(&file, Loader::default());
    if out.has_errors() {
        return Err(out.diagnostics.iter().map(|d| d.render_plain()).collect());
    }
    Ok(out.printed)
}

/// Sixteen eight-pointed stars 10 mm apart, touching at their points, each a region; the
/// crosses between them are the faces their outlines enclose.
const STARS: &str = r#"
fn star(cx, cy) {
    polygon(for k in 0..16 {
        let r = if k % 2 == 0 { 5 } else { 2.75 }
        (cx + r * cos(k * 22.5), cy + r * sin(k * 22.5))
    })
}
let outlines = for i in 0..4 { for j in 0..4 { star(5 + 10 * i, 5 + 10 * j) } }
let stars = sum(for row in outlines { for s in row { region(s) } })
let tool = flat(0.8mm, flute: 10mm)
let stone = block(40mm, 40mm, 5mm)
"#;

fn depths(out: &[String]) -> Vec<f64> {
    out.last()
        .unwrap()
        .split(" mm")
        .filter_map(|w| w.trim().parse().ok())
        .collect()
}

#[test]
fn a_pocket_of_sixteen_touching_stars_pockets_the_stars_not_the_crosses() {
    // Star centres at (5 + 10i, 5 + 10j); the crosses between four stars are centred on
    // (10i, 10j). As lines filled face by face, the crosses are pocketed too: the contrast
    // shows the measurement can tell the two apart.
    let src = format!(
        "{STARS}{}",
        r#"
print(len(faces(stars)))
let planes = simulate(carve(stone, [phase(1, "pocket", [pocket(stars, tool, 1mm)])]), resolution: 0.2mm)
let faced = simulate(carve(stone, [phase(1, "pocket", [pocket(region(sum(outlines)), tool, 1mm)])]), resolution: 0.2mm)
print(depth_at(planes, (15, 15)), depth_at(planes, (25, 5)), depth_at(planes, (10, 10)), depth_at(planes, (20, 30)), depth_at(faced, (10, 10)), depth_at(faced, (20, 30)))
"#
    );
    let out = run(&src).unwrap();
    assert_eq!(
        out[0], "16",
        "sixteen parts: the stars touch only at points"
    );
    let d = depths(&out);
    assert_eq!(d.len(), 6, "{out:?}");
    assert_eq!(&d[..2], &[1.0, 1.0], "the stars' centres are cut: {out:?}");
    assert_eq!(
        &d[2..4],
        &[0.0, 0.0],
        "the crosses' centres are not: {out:?}"
    );
    assert_eq!(
        &d[4..],
        &[1.0, 1.0],
        "filling every face pockets the crosses"
    );
}

#[test]
fn a_vcarving_of_the_stars_leaves_the_crosses() {
    let src = format!(
        "{STARS}{}",
        r#"
let v = simulate(carve(stone, [phase(1, "v", [vcarve(stars, vbit(90deg, 6mm, flute: 10mm))])]), resolution: 0.2mm)
print(depth_at(v, (15, 15)), depth_at(v, (10, 10)))
"#
    );
    let out = run(&src).unwrap();
    let d = depths(&out);
    // The inscribed radius of a star is its inner radius's apothem, 2.75·cos(11.25°) ≈ 2.70:
    // the 90° V reaches that deep on the centre (within the sampling of rings and columns).
    assert!((d[0] - 2.70).abs() < 0.25, "{out:?}");
    assert_eq!(d[1], 0.0, "{out:?}");
}

#[test]
fn a_pocket_of_a_region_with_a_hole_leaves_the_hole_standing() {
    let out = run(r#"
let ring = region(circle((20, 20), 15)) - region(circle((20, 20), 5))
let s = simulate(carve(block(40mm, 40mm, 5mm), [phase(1, "pocket", [pocket(ring, flat(2mm, flute: 10mm), 1mm)])]), resolution: 0.2mm)
print(depth_at(s, (20, 20)), depth_at(s, (30, 20)), depth_at(s, (20, 7)), depth_at(s, (2, 2)))
"#)
    .unwrap();
    assert_eq!(depths(&out), [0.0, 1.0, 1.0, 0.0], "{out:?}");
}

/// Every straight move's nearest approach, and every arc's ends and middle, stay `clearance`
/// from `centre`: the tool never crosses the hole.
fn clear_of(paths: &[mgr::making::paths::Path], centre: glam::DVec2, clearance: f64) -> bool {
    use cavalier_contours::polyline::PlineSource;
    paths.iter().all(|p| {
        let vs: Vec<(glam::DVec2, f64)> = (0..p.vertex_count())
            .map(|i| p.at(i))
            .map(|v| (glam::DVec2::new(v.x, v.y), v.bulge))
            .collect();
        let n = if p.is_closed() {
            vs.len()
        } else {
            vs.len().saturating_sub(1)
        };
        (0..n).all(|i| {
            let ((a, bulge), (b, _)) = (vs[i], vs[(i + 1) % vs.len()]);
            let d = b - a;
            if bulge != 0.0 {
                // A counter-clockwise arc (positive bulge) bows to the right of a → b.
                let mid = a.lerp(b, 0.5) + 0.5 * bulge * glam::DVec2::new(d.y, -d.x);
                return [a, b, mid]
                    .iter()
                    .all(|q| (*q - centre).length() >= clearance);
            }
            let t = ((centre - a).dot(d) / d.length_squared().max(1e-300)).clamp(0.0, 1.0);
            (a + t * d - centre).length() >= clearance
        })
    })
}

#[test]
fn line_and_spiral_patterns_go_round_a_hole() {
    use mgr::making::planes;
    use mgr::shape::element::rectangle;
    use mgr::shape::region::Region;
    use mgr::shape::{Element, Shape};
    // A 40 mm square with a round hole of radius 6 at its centre; a 4 mm tool keeps its
    // centre 2 mm off the hole (the arcs of the offset are within 1e-6 of it).
    let c = glam::DVec2::new(20.0, 20.0);
    let square = Region::fill(&Shape::from_elements(rectangle(
        glam::DVec2::ZERO,
        glam::DVec2::splat(40.0),
    )));
    let hole = Region::fill(&Shape::from_elements([Element::circle(c, 6.0)]));
    let parts = planes::parts(&square.difference(&hole));
    assert_eq!((parts.len(), parts[0].holes.len()), (1, 1));
    let mut notes = Vec::new();
    let zigzag = parts[0].pocket_lines(2.0, 3.0, 0.3, &mut notes).unwrap();
    let spiral = parts[0].pocket_spiral(2.0, 3.0, &mut notes).unwrap();
    for (name, paths) in [("lines", &zigzag), ("spiral", &spiral)] {
        assert!(clear_of(paths, c, 8.0 - 1e-6), "{name} crosses the hole");
        // And it is a pocket, not nothing: it reaches near the hole and near the corners.
        assert!(!clear_of(paths, c, 8.5), "{name} never comes near the hole");
        assert!(paths.len() > 3, "{name}: {} paths", paths.len());
    }
    // The passes on either side of the hole are separate pieces: some pass is cut in two.
    use cavalier_contours::polyline::PlineSource;
    let open = zigzag.iter().filter(|p| !p.is_closed()).count();
    assert!(open > 14, "{open} open passes for 12 rows");
    // On the stone: the hole stands, the pocket round it is cut, for each pattern.
    for pattern in ["zigzag", "linear", "spiral"] {
        let out = run(&format!(r#"
let part = region(polygon([(0, 0), (40, 0), (40, 40), (0, 40)])) - region(circle((20, 20), 6))
let s = simulate(carve(block(40mm, 40mm, 5mm), [phase(1, "pocket", [pocket(part, flat(4mm, flute: 10mm), 1mm, pattern: "{pattern}", stepover: 3mm)])]), resolution: 0.5mm)
print(depth_at(s, (20, 20)), depth_at(s, (24.5, 20)), depth_at(s, (20, 28)), depth_at(s, (5, 5)), depth_at(s, (35, 30)))
"#))
        .unwrap();
        assert_eq!(
            depths(&out),
            [0.0, 0.0, 1.0, 1.0, 1.0],
            "{pattern}: {out:?}"
        );
    }
}

#[test]
fn definition_rules_take_regions() {
    let out = run(r#"
let a = region(polygon([(0, 0), (10, 0), (10, 10), (0, 10)]))
let b = region(circle((30, 5), 5)) - region(circle((30, 5), 2))
let both = a + b
let parts = faces(both)
print(len(parts), area(parts[0]), area(parts[1]))
print(area(face_at(both, (32, 8))))
print(len(enclosing(parts, [(30, 5), (5, 5)])), len(enclosing(parts, [(30, 5)])))
print(area(inset(a, 1mm)), area(inset(b, 1mm)))
print(len(faces(both, min_area: 70)))
"#)
    .unwrap();
    let pi = std::f64::consts::PI;
    let nums = |l: &str| -> Vec<f64> {
        l.split_whitespace()
            .filter_map(|w| w.parse::<f64>().ok())
            .collect()
    };
    let first = nums(&out[0]);
    assert_eq!(first[0], 2.0);
    assert!((first[1] - 100.0).abs() < 1e-3, "{out:?}");
    assert!((first[2] - 21.0 * pi).abs() < 1e-3, "{out:?}");
    assert!((nums(&out[1])[0] - 21.0 * pi).abs() < 1e-3, "{out:?}");
    assert_eq!(nums(&out[2]), [1.0, 0.0], "the hole's centre is in no part");
    // The square inset by 1 mm: 8 × 8; the ring inset by 1 mm from both sides: 4² − 3² discs.
    let inset = nums(&out[3]);
    assert!((inset[0] - 64.0).abs() < 1e-3, "{out:?}");
    assert!((inset[1] - 7.0 * pi).abs() < 1e-3, "{out:?}");
    assert_eq!(out[4], "1");
}

#[test]
fn the_stone_reads_back_as_regions() {
    // A ring groove round a square island: the island as a region has the square's area less
    // what the tool's round corners took, its boundary is what `islands` gives.
    let out = run(r#"
let tool = flat(2mm, flute: 10mm)
let square = polygon([(10, 10), (30, 10), (30, 30), (10, 30)])
let s = simulate(carve(block(40mm, 40mm, 10mm), [phase(1, "outline", [engrave(square, tool, 1mm)])]), resolution: 0.1mm)
let isl = island_regions(s, 0.5mm, closed: true)
print(len(isl), area(isl[0]), boundary(isl[0]) == islands(s, 0.5mm, closed: true)[0])
let solid = section_region(s, 0.5mm)
print(area(solid))
"#)
    .unwrap();
    let first: Vec<&str> = out[0].split_whitespace().collect();
    assert_eq!(first[0], "1");
    let a: f64 = first[1].parse().unwrap();
    // The island is the square inset by the tool's radius: 18 × 18 mm.
    assert!((a - 324.0).abs() < 4.0, "{out:?}");
    assert_eq!(first.last(), Some(&"true"), "{out:?}");
    // The solid at 0.5 mm: the block less the groove (the 20 mm square's outline swept by a
    // 2 mm tool: 22² − 18² = 160 mm², less the corners' rounding).
    let solid: f64 = out[1].split_whitespace().next().unwrap().parse().unwrap();
    assert!((solid - (1600.0 - 160.0)).abs() < 6.0, "{out:?}");
}

#[test]
fn a_plane_left_side_is_indeterminate_with_the_fix() {
    // A disc has one registration point, its centre: it turns about it.
    let err = run(r#"
let disc = region(circle((0, 0), 1))
rule slide: disc => disc
"#)
    .unwrap_err();
    assert!(err.contains("mgr::rule::indeterminate"), "{err}");
    assert!(
        err.contains("boundary(r)") && err.contains("labelled points"),
        "{err}"
    );
    let err = run(r#"
let sq = region(polygon([(0, 0), (1, 0), (1, 1), (0, 1)]))
rule bend: sq => sq with group: "affine"
"#)
    .unwrap_err();
    assert!(err.contains("isometry or similarity"), "{err}");
}

/// Three unit squares, each with a labelled point at its centre.
const CELLS: &str = r#"
fn cell(x, y) { region(polygon([(x, y), (x + 1, y), (x + 1, y + 1), (x, y + 1)])) + label(point(x + 0.5, y + 0.5), "o") }
let field = sum([cell(0, 0), cell(2, 0), cell(0, 2)])
let small = region(polygon([(0.25, 0.25), (0.75, 0.25), (0.75, 0.75), (0.25, 0.75)])) + label(point(0.5, 0.5), "o")
rule shrink: cell(0, 0) => small with group: "isometry"
"#;

#[test]
fn a_plane_rule_applies_in_the_language() {
    let out = run(&format!(
        "{CELLS}
print(len(subshapes(shrink, field)), len(matches(shrink, field)))
print(area(apply(shrink, field)), area(apply_all(shrink, field)))
let once = apply(shrink, field)
print(len(subshapes(shrink, once)), len(faces(once)))
print(area(repeat(shrink, field)))
"
    ))
    .unwrap();
    // Three squares, eight symmetries each; one shrunk leaves 3 − 1 + 1/4; all three, 3/4.
    assert_eq!(
        out,
        ["3 24", "2.25 mm^2 0.75 mm^2", "2 3", "0.75 mm^2"],
        "{out:?}"
    );
    // A plane rule on a U12 shape, or in a derivation, is a diagnostic that says so.
    let err = run(&format!(
        "{CELLS}\napply(shrink, polygon([(0, 0), (1, 0), (1, 1)]))"
    ))
    .unwrap_err();
    assert!(err.contains("mgr::eval::algebra-mismatch"), "{err}");
    let err = run(&format!("{CELLS}\nderive(boundary(field), [shrink])")).unwrap_err();
    assert!(err.contains("plane rule"), "{err}");
}

fn bin(args: &[&str]) -> (bool, String) {
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_mgr"))
        .args(args)
        .output()
        .unwrap();
    let text = format!(
        "{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    (out.status.success(), text)
}

#[test]
fn regions_are_drawn_filled_with_their_labels_and_read_back_on_request() {
    let dir = std::env::temp_dir().join(format!("mgr-planes-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let prog = dir.join("filled.mgr");
    std::fs::write(
        &prog,
        concat!(
            "let a = region(polygon([(0, 0), (10, 0), (10, 10), (0, 10)]), \"a\")\n",
            "let b = region(circle((20, 5), 5)) - region(circle((20, 5), 2))\n",
            "emit a + b as \"filled\"\n",
            "emit [a, b, segment((0, -2), (25, -2))] as \"listed\"\n",
        ),
    )
    .unwrap();
    let (ok, out) = bin(&[
        "run",
        prog.to_str().unwrap(),
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(ok, "{out}");
    let svg = std::fs::read_to_string(dir.join("filled.svg")).unwrap();
    // Two parts, each one even–odd path beneath the lines; the label written inside its part.
    assert_eq!(svg.matches("data-mgr-fill").count(), 2, "{svg}");
    assert!(svg.contains("fill-rule=\"evenodd\""), "{svg}");
    assert!(svg.contains(">a</text>"), "{svg}");
    // The ring's path has its hole: two loops, each closed.
    let ring = svg
        .lines()
        .find(|l| l.contains("data-mgr-fill") && !l.contains("data-mgr-label"))
        .unwrap();
    assert_eq!(ring.matches(" Z").count(), 2, "{ring}");
    let listed = std::fs::read_to_string(dir.join("listed.txt")).unwrap();
    assert!(
        listed.starts_with("-- item 0: region\nregion label=a weight=1.0000 area=100.0000"),
        "{listed}"
    );
    assert!(
        listed.contains("-- item 2: shape\nU12: 1 segment"),
        "{listed}"
    );
    // The filled picture's pixels: the centre of the square is tinted, the ring's hole is not.
    let png = std::fs::read(dir.join("filled.png")).unwrap();
    let pm = tiny_skia::Pixmap::decode_png(&png).unwrap();
    assert!(
        pm.pixels().iter().any(|p| p.red() != p.blue()),
        "a tinted fill is drawn"
    );
    // Read back: as lines by default (the fills are skipped, so nothing is doubled), as
    // regions with --regions.
    let svg_in = dir.join("filled.svg");
    let (lines_out, regions_out) = (dir.join("lines.svg"), dir.join("regions.svg"));
    let (ok, out) = bin(&[
        "render",
        svg_in.to_str().unwrap(),
        "-o",
        lines_out.to_str().unwrap(),
    ]);
    assert!(ok, "{out}");
    let lines = std::fs::read_to_string(&lines_out).unwrap();
    assert!(!lines.contains("data-mgr-fill"), "{lines}");
    let (ok, out) = bin(&[
        "render",
        svg_in.to_str().unwrap(),
        "-o",
        regions_out.to_str().unwrap(),
        "--regions",
    ]);
    assert!(ok, "{out}");
    let regions = std::fs::read_to_string(&regions_out).unwrap();
    assert_eq!(regions.matches("data-mgr-fill").count(), 2, "{regions}");
    assert!(regions.contains(">a</text>"), "{regions}");
}

#[test]
fn filled_shapes_of_another_drawing_are_regions_with_regions() {
    let dir = std::env::temp_dir().join(format!("mgr-planes-svg-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let svg = dir.join("drawn.svg");
    // A filled square with a filled disc over its corner (one region), an unfilled circle
    // (a line), and a group whose fill is none.
    std::fs::write(
        &svg,
        r#"<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 40 40">
  <rect x="0" y="0" width="10" height="10" style="fill: #f00"/>
  <circle cx="10" cy="10" r="5"/>
  <circle cx="30" cy="30" r="4" fill="none" stroke="black"/>
  <g fill="none"><polygon points="20,0 30,0 30,5"/></g>
</svg>"#,
    )
    .unwrap();
    let out_svg = dir.join("out.svg");
    let (ok, out) = bin(&[
        "render",
        svg.to_str().unwrap(),
        "-o",
        out_svg.to_str().unwrap(),
        "--regions",
    ]);
    assert!(ok, "{out}");
    let text = std::fs::read_to_string(&out_svg).unwrap();
    assert_eq!(
        text.matches("data-mgr-fill").count(),
        1,
        "square and disc fuse: {text}"
    );
    assert_eq!(
        text.matches("<circle").count(),
        1,
        "the unfilled circle stays a line: {text}"
    );
}

#[test]
fn frames_touching_within_the_tolerance_stay_apart() {
    // Turned squares whose corners overlap by 5e-6 mm (7.07107·√2 > 10), well within the
    // tolerance (1e-6 of the drawing, 6e-5 mm): they touch at a point, and the tiny crossing
    // there adds no part.
    let out = run(r#"
fn frame(c) {
    let h = 7.07107
    let outer = rotate(polygon([(c.x - h, c.y - h), (c.x + h, c.y - h), (c.x + h, c.y + h), (c.x - h, c.y + h)]), 45deg, c)
    region(outer) - region(polygon([(c.x - 3.5, c.y - 3.5), (c.x + 3.5, c.y - 3.5), (c.x + 3.5, c.y + 3.5), (c.x - 3.5, c.y + 3.5)]))
}
let column = sum(for j in 0..3 { frame((30, 10 + 20 * j)) })
print(len(faces(column)), len(faces(sum([column, frame((10, 10)), frame((50, 50))]))))
"#)
    .unwrap();
    assert_eq!(out, ["3 5"]);
}
