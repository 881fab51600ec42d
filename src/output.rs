//! Turning what a program emits into files: a picture (SVG and PNG) and a canonical listing of
//! the maximal elements per `emit`; a list of shapes becomes a derivation strip.

pub mod thumbnail;

use std::path::{Path, PathBuf};
use std::sync::Arc;

use crate::diag::{Diagnostic, SourceFile};
use crate::eval::{self, Emit, Loader, Value};
use crate::render::{
    picture_to_png, picture_to_svg, strip_to_png, strip_to_svg, Picture, PngOptions, Strip, Style,
    SvgOptions,
};
use crate::shape::Shape;
use crate::toolpath::ir::tool_number;

/// What one `emit` draws.
pub enum Drawing {
    Picture(Picture),
    Strip(Strip),
}

fn shape_of(v: &Value) -> Option<Arc<Shape>> {
    eval::builtins::to_shape(v)
}

/// A picture of `shape` in black over `reference` in grey.
fn picture_over(shape: &Shape, reference: Option<&Shape>) -> Picture {
    let mut p = Picture::new();
    match reference {
        Some(r) => {
            p.push(Style::Reference, r.elements());
            p.push(Style::New, shape.difference(r).elements());
        }
        None => p.push(Style::New, shape.elements()),
    }
    p
}

/// A region drawn filled with its labels, its boundary on top, over `reference` in grey.
fn region_picture(r: &crate::shape::region::Region, reference: Option<&Shape>) -> Picture {
    let mut p = Picture::new();
    if let Some(s) = reference {
        p.push(Style::Reference, s.elements());
    }
    p.push_region(Style::New, r);
    p
}

/// A list that holds regions: one picture of them all, regions filled and shapes drawn on top,
/// and a listing of each item in turn.
fn regions_of_list(items: &[Value]) -> (Drawing, String) {
    let mut p = Picture::new();
    let mut listing = String::new();
    for (k, v) in items.iter().enumerate() {
        match v {
            Value::Region(r) => {
                p.push_region(Style::New, r);
                listing.push_str(&format!("-- item {k}: region\n{}", r.listing()));
            }
            other => {
                if let Some(s) = shape_of(other) {
                    p.push(Style::New, s.elements());
                    listing.push_str(&format!("-- item {k}: shape\n{}", s.listing()));
                }
            }
        }
    }
    (Drawing::Picture(p), listing)
}

/// Panels of a derivation: each step draws what it shares with the step before in grey and
/// what is new in it in black, as the thesis's figures do; a step that adds nothing draws what
/// remains in black, over what it erased.
pub fn steps_strip(shapes: &[Arc<Shape>], separators: Vec<String>) -> Strip {
    let mut panels = Vec::with_capacity(shapes.len());
    for (k, s) in shapes.iter().enumerate() {
        let mut p = Picture::new();
        if k == 0 {
            p.push(Style::New, s.elements());
        } else {
            let prev = &shapes[k - 1];
            // What the step erased, dashed and light, beneath what it kept and added.
            let erased = prev.difference(s);
            if !erased.is_empty() {
                p.push(Style::Erased, erased.elements());
            }
            // A step that only took away (subtraction) draws what remains in black, so the
            // result reads; otherwise what it kept is grey and what it added black.
            let added = s.difference(prev);
            let kept = if added.is_empty() {
                Style::New
            } else {
                Style::Reference
            };
            p.push(kept, s.product(prev).elements());
            p.push(Style::New, added.elements());
        }
        panels.push(p);
    }
    Strip::new(panels, separators)
}

/// Panels of a derivation of lines ([`steps_strip`]) or of regions: each region filled, with
/// the boundary a step erased dashed beneath it.
pub fn designs_strip(designs: &[eval::design::Design], separators: Vec<String>) -> Strip {
    use eval::design::Design;
    let lines: Option<Vec<Arc<Shape>>> = designs.iter().map(|d| d.lines().cloned()).collect();
    if let Some(shapes) = lines {
        return steps_strip(&shapes, separators);
    }
    let mut panels = Vec::with_capacity(designs.len());
    for (k, d) in designs.iter().enumerate() {
        let mut p = Picture::new();
        if let Some(prev) = k.checked_sub(1).map(|j| designs[j].outline()) {
            let erased = prev.difference(&d.outline());
            if !erased.is_empty() {
                p.push(Style::Erased, erased.elements());
            }
        }
        match d {
            Design::Plane(r) => p.push_region(Style::New, r),
            Design::Lines(s) => p.push(Style::New, s.elements()),
        }
        panels.push(p);
    }
    Strip::new(panels, separators)
}

/// The drawing and listing of one emitted value.
pub fn drawing_of(e: &Emit) -> Result<(Drawing, String), Diagnostic> {
    let over = e.over.as_ref().and_then(shape_of);
    match &e.value {
        Value::Region(r) => Ok((
            Drawing::Picture(region_picture(r, over.as_deref())),
            r.listing(),
        )),
        Value::Rule(r) if r.planes.is_some() => {
            let sides =
                r.planes
                    .as_deref()
                    .cloned()
                    .unwrap_or(crate::eval::rule_value::PlaneSides {
                        lhs: Default::default(),
                        rhs: Default::default(),
                    });
            let listing = format!(
                "rule {} ({}, U22)\n-- lhs\n{}-- rhs\n{}",
                r.name,
                r.group.describe(),
                sides.lhs.listing(),
                sides.rhs.listing()
            );
            Ok((
                Drawing::Strip(Strip::rule(
                    region_picture(&sides.lhs, None),
                    region_picture(&sides.rhs, None),
                    Some(&r.name),
                )),
                listing,
            ))
        }
        Value::Rule(r) => {
            let lhs = picture_over(&r.lhs, None);
            let rhs = picture_over(&r.rhs, None);
            let listing = format!(
                "rule {} ({})
-- lhs
{}-- rhs
{}",
                r.name,
                r.group.describe(),
                r.lhs.listing(),
                r.rhs.listing()
            );
            Ok((
                Drawing::Strip(Strip::rule(lhs, rhs, Some(&r.name))),
                listing,
            ))
        }
        Value::Making(m) => match m.as_ref() {
            crate::making::Making::Job(tp, machine) => Ok((
                Drawing::Picture(toolpath_picture(tp)),
                format!(
                    "{}{}",
                    job_listing(tp),
                    crate::making::sheet::time_listing(tp, machine)
                ),
            )),
            crate::making::Making::SurfaceJob(j) => Ok((
                Drawing::Picture(toolpath_picture_over(&j.toolpath, j.surface.outline())),
                format!(
                    "on {}, in its unfolded state; depths along its normal\n{}",
                    j.surface.describe(),
                    job_listing(&j.toolpath)
                ),
            )),
            crate::making::Making::Diagram(d) => {
                let panel = |p: &crate::making::diagram::Panel| {
                    let mut pic = Picture::new();
                    pic.push(Style::Erased, p.section_line.elements());
                    pic.push(Style::New, p.plan.elements());
                    pic.push(Style::New, p.vertical.elements());
                    pic
                };
                let listing = format!(
                    "carving rule {}: {}\n-- before: horizontal section\n{}-- before: vertical section\n{}-- after: horizontal section\n{}-- after: vertical section\n{}",
                    d.name,
                    d.rule,
                    d.before.plan.listing(),
                    d.before.vertical.listing(),
                    d.after.plan.listing(),
                    d.after.vertical.listing()
                );
                Ok((
                    Drawing::Strip(Strip::rule(
                        panel(&d.before),
                        panel(&d.after),
                        Some(&d.name),
                    )),
                    listing,
                ))
            }
            crate::making::Making::Carved(stone) => {
                Ok((Drawing::Picture(stone_picture(stone)), stone_listing(stone)))
            }
            crate::making::Making::Placed(p) => Ok((
                Drawing::Picture(placed_picture(p, over.as_deref())),
                placed_listing(p),
            )),
            crate::making::Making::RotaryJob(tp) => {
                Ok((Drawing::Picture(rotary_picture(tp)), rotary_listing(tp)))
            }
            other => Err(Diagnostic::error(
                "mgr::eval::type-mismatch",
                format!(
                    "`emit` draws shapes and carving jobs, found {}",
                    other.type_name()
                ),
            )
            .with_label(e.span, "emitted here")
            .in_file(&e.file)),
        },
        Value::Derivation(d) => {
            let designs = d.shapes();
            let seps: Vec<String> = d
                .steps
                .iter()
                .map(|s| format!("⇒ {}", s.rule.name))
                .collect();
            let mut listing = format!("-- initial\n{}", d.initial.listing());
            for (k, s) in d.steps.iter().enumerate() {
                listing.push_str(&format!(
                    "-- step {}: rule {}, match {}\n{}",
                    k + 1,
                    s.rule.name,
                    s.index,
                    s.after.listing()
                ));
            }
            Ok((Drawing::Strip(designs_strip(&designs, seps)), listing))
        }
        Value::List(items)
            if items.iter().any(|v| matches!(v, Value::Region(_)))
                && !items.iter().any(|v| matches!(v, Value::Rule(_))) =>
        {
            Ok(regions_of_list(items))
        }
        Value::List(items) => {
            // A rule between two designs names the arrow between them: `[s0, cross, s1]`.
            let mut designs: Vec<eval::design::Design> = Vec::new();
            let mut seps = Vec::new();
            let mut named: Option<String> = None;
            for item in items.iter() {
                if let Value::Rule(r) = item {
                    named = Some(r.name.clone());
                } else if let Some(s) = eval::design::Design::of_value(item) {
                    if !designs.is_empty() {
                        seps.push(named.take().map_or("⇒".to_string(), |n| format!("⇒ {n}")));
                    }
                    named = None;
                    designs.push(s);
                }
            }
            let mut listing = String::new();
            for (k, s) in designs.iter().enumerate() {
                let by = match k.checked_sub(1).and_then(|i| seps[i].strip_prefix("⇒ ")) {
                    Some(rule) => format!(", rule {rule}"),
                    None => String::new(),
                };
                listing.push_str(&format!("-- step {k}{by}\n{}", s.listing()));
            }
            Ok((Drawing::Strip(designs_strip(&designs, seps)), listing))
        }
        v => {
            let s = shape_of(v).ok_or_else(|| {
                Diagnostic::error(
                    "mgr::eval::type-mismatch",
                    format!("`emit` draws shapes, found {}", v.type_name()),
                )
                .with_label(e.span, "emitted here")
                .in_file(&e.file)
            })?;
            Ok((
                Drawing::Picture(picture_over(&s, over.as_deref())),
                s.listing(),
            ))
        }
    }
}

/// Write a file unless it already holds exactly these bytes (so a re-run touches only what
/// changed, and `mgr watch` can tell which pictures to reload).
fn write(path: &Path, bytes: &[u8]) -> Result<(), Diagnostic> {
    if std::fs::read(path).is_ok_and(|old| old == bytes) {
        return Ok(());
    }
    std::fs::write(path, bytes).map_err(|e| {
        Diagnostic::error(
            "mgr::io::write",
            format!("cannot write `{}`: {e}", path.display()),
        )
    })
}

fn svg_of(d: &Drawing) -> String {
    match d {
        Drawing::Picture(p) => picture_to_svg(p, &SvgOptions::default()),
        Drawing::Strip(s) => strip_to_svg(s, &SvgOptions::default()),
    }
}

/// An emit's picture as `mgr run` writes it: strips hold many panels, so a smaller panel
/// keeps the file a sensible size.
fn drawing_png(d: &Drawing) -> Result<Vec<u8>, Diagnostic> {
    let size = if matches!(d, Drawing::Strip(_)) {
        360
    } else {
        800
    };
    png_of(d, size)
}

fn png_of(d: &Drawing, size: u32) -> Result<Vec<u8>, Diagnostic> {
    let opts = PngOptions { size };
    match d {
        Drawing::Picture(p) => picture_to_png(p, &opts),
        Drawing::Strip(s) => strip_to_png(s, &opts),
    }
}

/// Write `NAME.svg`, `NAME.png` and `NAME.txt` for every emit into `dir`.
pub fn write_emits(emits: &[Emit], dir: &Path) -> Result<Vec<PathBuf>, Diagnostic> {
    write_emits_as(emits, dir, &Formats::default())
}

/// What `mgr run` writes besides each emit's pictures and listing, or instead of them.
#[derive(Debug, Clone, Default)]
pub struct Formats {
    /// `NAME.dxf` for every shape, region and job.
    pub dxf: bool,
    /// Which emits' files are written at all (a sweep's runs write less).
    pub select: thumbnail::Select,
}

/// Write every emit into `dir`, with the extra formats asked for.
pub fn write_emits_as(
    emits: &[Emit],
    dir: &Path,
    formats: &Formats,
) -> Result<Vec<PathBuf>, Diagnostic> {
    std::fs::create_dir_all(dir).map_err(|e| {
        Diagnostic::error(
            "mgr::io::write",
            format!("cannot create `{}`: {e}", dir.display()),
        )
    })?;
    match &formats.select {
        thumbnail::Select::All => {}
        thumbnail::Select::Nothing => return Ok(Vec::new()),
        thumbnail::Select::Thumbnail(name) => {
            return thumbnail::write(emits, name.as_deref(), dir).map(|p| vec![p])
        }
    }
    let mut written = Vec::new();
    for e in emits {
        if let Value::Making(m) = &e.value {
            if let crate::making::Making::Carved(stone) = m.as_ref() {
                written.extend(write_stone(stone, &e.name, dir)?);
                continue;
            }
            if let crate::making::Making::Placed(p) = m.as_ref() {
                let over = e.over.as_ref().and_then(shape_of);
                let placed = write_placed(p, over.as_deref(), &e.name, dir)
                    .map_err(|d| d.with_label(e.span, "emitted here").in_file(&e.file))?;
                written.extend(placed);
                continue;
            }
        }
        let (drawing, listing) = drawing_of(e)?;
        let svg = dir.join(format!("{}.svg", e.name));
        write(&svg, svg_of(&drawing).as_bytes())?;
        let png = dir.join(format!("{}.png", e.name));
        write(&png, &drawing_png(&drawing)?)?;
        let txt = dir.join(format!("{}.txt", e.name));
        write(&txt, listing.as_bytes())?;
        written.extend([svg, png, txt]);
        if formats.dxf {
            if let Some(bytes) = dxf_of(&e.value) {
                let path = dir.join(format!("{}.dxf", e.name));
                write(&path, &bytes?)?;
                written.push(path);
            }
        }
        if let Value::Making(m) = &e.value {
            if let crate::making::Making::Job(tp, machine) = m.as_ref() {
                written.extend(write_gcode(tp, machine, &e.name, dir)?);
            }
            if let crate::making::Making::RotaryJob(tp) = m.as_ref() {
                written.extend(write_rotary(tp, &e.name, dir)?);
            }
            if let crate::making::Making::SurfaceJob(j) = m.as_ref() {
                written.extend(write_surface_job(j, &e.name, dir)?);
            }
        }
        if let Value::Derivation(d) = &e.value {
            // A derivation is also saved to be replayed: as a program and as a record.
            let mgr = dir.join(format!("{}.replay.mgr", e.name));
            write(&mgr, eval::replay::to_program(d, &e.name).as_bytes())?;
            let json = dir.join(format!("{}.json", e.name));
            write(&json, eval::replay::to_json(d).as_bytes())?;
            written.extend([mgr, json]);
        }
    }
    Ok(written)
}

fn unsupported_output(to: &Path) -> Diagnostic {
    Diagnostic::error(
        "mgr::render::format",
        format!("cannot tell the picture format of `{}`", to.display()),
    )
    .with_help("name the output `.svg` or `.png`")
}

/// An SVG drawing with its filled shapes read as regions (`mgr render --regions`): the regions
/// filled, the rest of the drawing in maximal form on top.
fn svg_regions_picture(
    file: &Arc<SourceFile>,
    read: &crate::io::ReadOptions,
) -> Result<(Picture, crate::shape::region::Region), Diagnostic> {
    let (lines, fills) = crate::io::read_svg_regions(file, read)?;
    let region = fills.iter().fold(
        crate::shape::region::Region::empty(),
        |acc, (label, boundary)| {
            let one = crate::shape::region::Region::even_odd(
                &Shape::from_elements(boundary.iter().cloned()),
                label.clone(),
                crate::shape::DEFAULT_WEIGHT,
            );
            acc.sum(&one)
        },
    );
    let mut p = Picture::new();
    p.push_region(Style::New, &region);
    p.push(Style::New, Shape::from_elements(lines).elements());
    Ok((p, region))
}

/// `mgr render`: draw an SVG drawing in maximal form, or the chosen emit of a program.
pub fn render_file(
    path: &Path,
    to: &Path,
    name: Option<&str>,
    size: u32,
    read: &crate::io::ReadOptions,
) -> Result<(), Vec<Diagnostic>> {
    let ext = |p: &Path| {
        p.extension()
            .map(|e| e.to_string_lossy().to_lowercase())
            .unwrap_or_default()
    };
    let out_ext = ext(to);
    if out_ext != "svg" && out_ext != "png" && out_ext != "dxf" {
        return Err(vec![unsupported_output(to)]);
    }
    let text = if crate::io::drawing_format(path) == Some("dxf") {
        std::fs::read(path).map(|b| String::from_utf8_lossy(&b).into_owned())
    } else {
        std::fs::read_to_string(path)
    }
    .map_err(|e| {
        vec![Diagnostic::error(
            "mgr::io::unreadable",
            format!("cannot read `{}`: {e}", path.display()),
        )]
    })?;
    let file = SourceFile::new(path.display().to_string(), text);
    let (drawing, dxf) = if ext(path) == "svg" && read.regions {
        let (picture, region) = svg_regions_picture(&file, read).map_err(|d| vec![d])?;
        let dxf = (out_ext == "dxf")
            .then(|| crate::io::dxf::write::shape_to_dxf(&region.boundary().elements()));
        (Drawing::Picture(picture), dxf)
    } else if let Some(elements) = crate::io::read_drawing(path, &file, read) {
        let shape = Shape::from_elements(elements.map_err(|d| vec![d])?);
        let dxf =
            (out_ext == "dxf").then(|| crate::io::dxf::write::shape_to_dxf(&shape.elements()));
        (Drawing::Picture(picture_over(&shape, None)), dxf)
    } else {
        let outcome = eval::run_source(&file, Loader::default());
        if outcome.has_errors() {
            return Err(outcome.diagnostics);
        }
        let chosen = match name {
            Some(n) => outcome.emits.iter().find(|e| e.name == n),
            None => outcome.emits.last(),
        };
        let Some(e) = chosen else {
            let names: Vec<String> = outcome
                .emits
                .iter()
                .map(|e| format!("`{}`", e.name))
                .collect();
            let d = match name {
                Some(n) => Diagnostic::error(
                    "mgr::render::no-such-output",
                    format!("the program emits no `{n}`"),
                )
                .with_help(if names.is_empty() {
                    "it emits nothing".to_string()
                } else {
                    format!("it emits {}", names.join(", "))
                }),
                None => Diagnostic::error("mgr::render::nothing", "the program emits nothing")
                    .with_help("add `emit SHAPE` to the program"),
            };
            return Err(vec![d]);
        };
        if out_ext == "dxf" {
            let bytes = dxf_of(&e.value).unwrap_or_else(|| {
                Err(Diagnostic::error(
                    "mgr::render::format",
                    format!("a {} cannot be written as DXF", e.value.type_name()),
                )
                .with_help(
                    "DXF holds shapes, regions (their boundaries) and jobs (their toolpaths)",
                ))
            });
            return write(to, &bytes.map_err(|d| vec![d])?).map_err(|d| vec![d]);
        }
        (drawing_of(e).map_err(|d| vec![d])?.0, None)
    };
    let bytes = match dxf {
        Some(bytes) => bytes.map_err(|d| vec![d])?,
        None if out_ext == "svg" => svg_of(&drawing).into_bytes(),
        None => png_of(&drawing, size).map_err(|d| vec![d])?,
    };
    write(to, &bytes).map_err(|d| vec![d])
}

/// An emitted value as DXF: a shape's elements, a region's boundary, a job's toolpath; `None`
/// for values DXF cannot hold.
pub fn dxf_of(v: &Value) -> Option<Result<Vec<u8>, Diagnostic>> {
    use crate::io::dxf::write::shape_to_dxf;
    use crate::toolpath::dxf::toolpath_to_dxf;
    match v {
        Value::Region(r) => Some(shape_to_dxf(&r.boundary().elements())),
        Value::Making(m) => match m.as_ref() {
            crate::making::Making::Job(tp, _) => Some(toolpath_to_dxf(tp)),
            _ => None,
        },
        _ => shape_of(v).map(|s| shape_to_dxf(&s.elements())),
    }
}

/// The cutting moves of a job seen from above, one palette colour per phase, over the stone's
/// outline in grey.
pub fn toolpath_picture(tp: &crate::toolpath::ir::Toolpath) -> Picture {
    let crate::toolpath::ir::Stock::Block { width, depth, .. } = &tp.stock;
    toolpath_picture_over(
        tp,
        crate::shape::element::rectangle(glam::DVec2::ZERO, glam::DVec2::new(*width, *depth)),
    )
}

/// The cutting moves of a job over `outline` in grey: a curved stone's job is drawn in its
/// unfolded state, over the stone's unfolded outline (its stock block is only a size, placed
/// nowhere in those coordinates).
pub fn toolpath_picture_over(
    tp: &crate::toolpath::ir::Toolpath,
    outline: Vec<crate::shape::Element>,
) -> Picture {
    use crate::shape::Element;
    let mut p = Picture::new();
    p.push(Style::Reference, outline);
    let cuts = eval::builtins::making::cut_geometry(tp);
    let mut phases: Vec<u32> = cuts.iter().map(|(ph, _)| *ph).collect();
    phases.sort_unstable();
    phases.dedup();
    for (k, ph) in phases.iter().enumerate() {
        let els: Vec<Element> = cuts
            .iter()
            .filter(|(q, _)| q == ph)
            .map(|(_, g)| Element::new(g.clone()))
            .collect();
        p.push(Style::Highlight(k as u8), els);
    }
    p
}

/// The depths between a stone's levels, from the top down: where its sections show the
/// boundaries the tools made.
fn between_levels(stone: &crate::stone::Stone, levels: &[crate::stone::read::Level]) -> Vec<f64> {
    let mut out: Vec<f64> = levels.windows(2).map(|w| (w[0].z + w[1].z) / 2.0).collect();
    // A stone carved only by sloping cuts (a V-bit) has one level: its boundaries are those of
    // the top face, just below it.
    if out.is_empty() && stone.removed_volume() > 0.0 {
        out.push(levels.first().map_or(0.0, |l| l.z) - 0.01);
    }
    out
}

/// A carved stone seen from above: its outline in grey and its sections between levels, one
/// palette colour per level, from the top down.
fn stone_picture(stone: &crate::stone::Stone) -> Picture {
    let mut p = Picture::new();
    let g = stone.grid;
    let (lo, hi) = (
        g.origin,
        g.origin + glam::DVec2::new(g.nx as f64 * g.res, g.ny as f64 * g.res),
    );
    p.push(Style::Reference, crate::shape::element::rectangle(lo, hi));
    let levels = crate::stone::read::levels(stone);
    for (k, z) in between_levels(stone, &levels).into_iter().enumerate() {
        let section = crate::stone::read::section(stone, z);
        p.push(Style::Highlight(k as u8), section.elements());
    }
    p
}

/// What a carved stone holds: its resolution, removed volume, levels, and the islands of each
/// level with their congruence classes.
fn stone_listing(stone: &crate::stone::Stone) -> String {
    use crate::stone::read;
    let g = stone.grid;
    let stock = match &stone.development {
        // A curved stone: its columns are its normals; what is read is unfolded.
        Some(d) => format!(
            "{}, {} mm thick along its normals; read in its unfolded state ({:.1} x {:.1} mm), areas and lengths measured there",
            d.describe(),
            stone.stock.thickness(),
            g.nx as f64 * g.res,
            g.ny as f64 * g.res
        ),
        None => stone.stock.describe(),
    };
    let mut out = format!(
        "stock: {stock}\nresolution: {} mm ({} x {} columns)\nremoved volume: {:.1} mm^3\n",
        g.res,
        g.nx,
        g.ny,
        stone.removed_volume()
    );
    let levels = read::levels(stone);
    out.push_str("levels:\n");
    for l in &levels {
        out.push_str(&format!(
            "  depth {:.3} mm: {:.1} mm^2\n",
            (-l.z).max(0.0),
            l.area
        ));
    }
    for z in between_levels(stone, &levels) {
        let islands = read::islands(stone, z);
        let closed = islands.iter().filter(|i| !i.touches_border).count();
        // Classes in order of first appearance: (class, count, at the edge, first island).
        let mut classes: Vec<(usize, usize, usize, &read::Island)> = Vec::new();
        for i in &islands {
            match classes.iter_mut().find(|c| c.0 == i.class) {
                Some(c) => {
                    c.1 += 1;
                    c.2 += usize::from(i.touches_border);
                }
                None => classes.push((i.class, 1, usize::from(i.touches_border), i)),
            }
        }
        out.push_str(&format!(
            "standing above depth {:.3} mm: {} islands ({} closed) in {} classes\n",
            -z,
            islands.len(),
            closed,
            classes.len()
        ));
        for (k, (_, count, edge, first)) in classes.iter().enumerate() {
            out.push_str(&format!(
                "  class {}: {} x area {:.1} mm^2, perimeter {:.1} mm, first at ({:.2}, {:.2}){}\n",
                k + 1,
                count,
                first.area,
                first.perimeter,
                first.centroid.x,
                first.centroid.y,
                if *edge > 0 {
                    format!(", {edge} at the edge")
                } else {
                    String::new()
                }
            ));
        }
    }
    out
}

/// What `mgr sim --json` prints: the removed volume, the levels, and the islands standing
/// between each pair of levels — counted, with how many are closed and how many kinds.
pub fn stone_json(stone: &crate::stone::Stone) -> String {
    use crate::shape::listing_num as num;
    use crate::stone::read;
    let found = read::levels(stone);
    let levels: Vec<String> = found
        .iter()
        .map(|l| {
            format!(
                "{{\"depth\": {}, \"area\": {}}}",
                num((-l.z).max(0.0)),
                num(l.area)
            )
        })
        .collect();
    let islands: Vec<String> = between_levels(stone, &found)
        .into_iter()
        .map(|z| {
            let all = read::islands(stone, z);
            let mut classes: Vec<usize> = all.iter().map(|i| i.class).collect();
            classes.sort_unstable();
            classes.dedup();
            format!(
                "{{\"above_depth\": {}, \"count\": {}, \"closed\": {}, \"classes\": {}}}",
                num(-z),
                all.len(),
                all.iter().filter(|i| !i.touches_border).count(),
                classes.len()
            )
        })
        .collect();
    format!(
        "{{\"removed_volume\": {}, \"resolution\": {}, \"columns\": [{}, {}], \"levels\": [{}], \"islands\": [{}]}}",
        num(stone.removed_volume()),
        num(stone.grid.res),
        stone.grid.nx,
        stone.grid.ny,
        levels.join(", "),
        islands.join(", ")
    )
}

/// `NAME.png` (a hillshade render), `NAME.svg` (the sections between levels), `NAME.txt`, the
/// mesh `NAME.stl`, and the height map `NAME.heightmap.npy` with its `NAME.heightmap.json`.
/// A carved stone's picture: its height map, hill-shaded.
fn stone_png(stone: &crate::stone::Stone) -> Result<Vec<u8>, Diagnostic> {
    crate::stone::export::hillshade_png(stone, &crate::stone::export::ShadeOptions::default())
}

fn write_stone(
    stone: &crate::stone::Stone,
    name: &str,
    dir: &Path,
) -> Result<Vec<PathBuf>, Diagnostic> {
    use crate::stone::export;
    let picture = stone_picture(stone);
    let mut files: Vec<(String, Vec<u8>)> = vec![
        (format!("{name}.png"), stone_png(stone)?),
        (
            format!("{name}.svg"),
            picture_to_svg(&picture, &SvgOptions::default()).into_bytes(),
        ),
        (format!("{name}.txt"), stone_listing(stone).into_bytes()),
        (format!("{name}.stl"), stone_stl(stone)),
        (
            format!("{name}.heightmap.npy"),
            export::npy_height_map(stone),
        ),
        (
            format!("{name}.heightmap.json"),
            export::height_map_json(stone).into_bytes(),
        ),
    ];
    if let Some(dev) = &stone.development {
        // A curved stone is also seen in space, shaded, as its placed layout is.
        files.push((
            format!("{name}.view.png"),
            crate::stone::view::shaded_png(stone, dev.view_direction(), 800)?,
        ));
    }
    let mut out = Vec::new();
    for (file, bytes) in files {
        let p = dir.join(file);
        write(&p, &bytes)?;
        out.push(p);
    }
    Ok(out)
}

/// The carved stone as STL: a curved stone's development mapped into space, its triangles
/// refined where their edges would chord more than 0.01 mm from the curved surface.
fn stone_stl(stone: &crate::stone::Stone) -> Vec<u8> {
    use crate::stone::export;
    let Some(dev) = &stone.development else {
        return export::stl(stone);
    };
    // Vertices at least as close as a chord that strays 0.01 mm on the tightest curve, so
    // that no triangle of a flat field is long where the stone bends; the carved surface
    // followed as closely (the simulation itself is good to res/20).
    let chord = 0.01;
    let bend = dev.max_thickness().min(dev.concave_radius());
    let opts = export::StlOptions {
        tolerance: chord,
        // A lattice cell as wide as the longest chord within `chord` of the curve (a finer one
        // makes more triangles than the refinement it saves).
        lattice: bend.is_finite().then(|| (8.0 * bend * chord).sqrt()),
    };
    export::stl_mapped_within(stone, &opts, chord, &|p| stone.to_space(p))
}

/// A rotary job unrolled: the column's development (x round it, y along it, as `place`
/// draws it) with its proud part's outline in grey and the cutting moves in colour.
fn rotary_picture(tp: &crate::toolpath::rotary::RotaryToolpath) -> Picture {
    use crate::toolpath::rotary::RotaryMove;
    let r = tp.column.radius;
    // The layout's arc length round the column, whichever way the machine's A turns.
    let round = |a: f64| tp.a_sense.y_of(a, r);
    let mut p = Picture::new();
    let half = std::f64::consts::PI * r * tp.column.proud;
    let length = tp.column.length.unwrap_or_else(|| {
        tp.blocks
            .iter()
            .flat_map(|b| b.moves.iter().map(|m| m.end().x))
            .fold(0.0f64, f64::max)
    });
    p.push(
        Style::Reference,
        crate::shape::element::rectangle(
            glam::DVec2::new(-half, 0.0),
            glam::DVec2::new(half, length.max(1e-3)),
        ),
    );
    for (k, b) in tp.blocks.iter().enumerate() {
        let mut els = Vec::new();
        let mut at: Option<crate::toolpath::rotary::Axes> = None;
        for m in &b.moves {
            let end = m.end();
            if let (RotaryMove::Feed(_), Some(from)) = (m, at) {
                // Only what cuts: the tool below the column's surface at both ends.
                if from.z < r && end.z < r {
                    let a = glam::DVec2::new(round(from.a), from.x);
                    let q = glam::DVec2::new(round(end.a), end.x);
                    if (q - a).length() > 1e-9 {
                        els.push(crate::shape::Element::segment(a, q));
                    }
                }
            }
            at = Some(end);
        }
        p.push(Style::Highlight(k as u8), els);
    }
    p
}

/// A summary of a rotary job: the column, the tools, the blocks.
fn rotary_listing(tp: &crate::toolpath::rotary::RotaryToolpath) -> String {
    let mut out = format!(
        "column: {}\nA axis: turns about X; A = {}y/R in degrees\nsafe radius: {} mm\n",
        tp.column.describe(),
        if tp.a_sense == crate::toolpath::rotary::ASense::StockCw {
            "-"
        } else {
            ""
        },
        tp.safe_z
    );
    for (i, t) in tp.tools.iter().enumerate() {
        out.push_str(&format!(
            "tool {}: {}\n",
            tool_number(&tp.tools, i),
            t.describe()
        ));
    }
    for b in &tp.blocks {
        out.push_str(&format!(
            "tool {}: {} — {} moves\n",
            tool_number(&tp.tools, b.tool),
            b.rule,
            b.moves.len()
        ));
    }
    out.push_str("GRBL: not written (GRBL 1.1 has no A axis)\n");
    out
}

/// `NAME.ngc` (LinuxCNC, four axes) and `NAME.tbl` for a rotary job.
fn write_rotary(
    tp: &crate::toolpath::rotary::RotaryToolpath,
    name: &str,
    dir: &Path,
) -> Result<Vec<PathBuf>, Diagnostic> {
    use crate::toolpath::{gcode::Dialect, rotary};
    let mut out = Vec::new();
    for (suffix, text) in rotary::write(tp, Dialect::LinuxCnc)? {
        let p = dir.join(format!("{name}{suffix}.ngc"));
        write(&p, text.as_bytes())?;
        out.push(p);
    }
    let tbl = dir.join(format!("{name}.tbl"));
    write(&tbl, rotary::tool_table(tp).as_bytes())?;
    out.push(tbl);
    Ok(out)
}

/// A summary of a job: stock, tools, phases with their rules and move counts.
fn job_listing(tp: &crate::toolpath::ir::Toolpath) -> String {
    let mut out = format!(
        "stock: {}\nsafe height: {} mm\n",
        tp.stock.describe(),
        tp.safe_z
    );
    for (i, t) in tp.tools.iter().enumerate() {
        out.push_str(&format!(
            "tool {}: {}\n",
            tool_number(&tp.tools, i),
            t.describe()
        ));
    }
    for b in &tp.blocks {
        out.push_str(&format!(
            "phase {} ({}), tool {}: {} — {} moves\n",
            b.phase,
            b.phase_name,
            tool_number(&tp.tools, b.tool),
            b.rule,
            b.moves.len()
        ));
    }
    out
}

/// A job on a stone surface: on a flat archstone, G-code for the tile lying face up with its
/// outline's lower left corner at the origin; on a curved stone, 5-axis cutter locations
/// (`NAME.cl`) for a post-processor.
fn write_surface_job(
    j: &crate::making::SurfaceJob,
    name: &str,
    dir: &Path,
) -> Result<Vec<PathBuf>, Diagnostic> {
    if let Some(flat) = j.flat_job() {
        return write_gcode(&flat, &crate::toolpath::time::Machine::default(), name, dir);
    }
    let p = dir.join(format!("{name}.cl"));
    write(
        &p,
        crate::toolpath::cldata::write(&j.toolpath, &j.surface, name).as_bytes(),
    )?;
    Ok(vec![p])
}

/// `NAME.ngc` (LinuxCNC), `NAME.grbl.nc` (or one per tool), and `NAME.tbl` (a LinuxCNC tool
/// table, diameters in inches).
/// A job's G-code in every dialect, its tool table, its record as JSON and its setup sheet
/// (HTML and PNG), with the time it takes on `machine`.
fn write_gcode(
    tp: &crate::toolpath::ir::Toolpath,
    machine: &crate::toolpath::time::Machine,
    name: &str,
    dir: &Path,
) -> Result<Vec<PathBuf>, Diagnostic> {
    use crate::toolpath::gcode::{self, Dialect};
    let mut out = Vec::new();
    let notes = crate::making::sheet::gcode_notes(tp, machine);
    for d in Dialect::ALL {
        for (suffix, text) in gcode::write_with(tp, d, &notes) {
            let p = dir.join(format!("{name}{suffix}.{}", d.table().extension));
            write(&p, text.as_bytes())?;
            out.push(p);
        }
    }
    let tbl = dir.join(format!("{name}.tbl"));
    write(&tbl, gcode::tool_table(tp).as_bytes())?;
    out.push(tbl);
    let json = dir.join(format!("{name}.job.json"));
    write(&json, crate::making::sheet::json(tp, machine).as_bytes())?;
    out.push(json);
    let sheet = dir.join(format!("{name}.setup.html"));
    write(
        &sheet,
        crate::making::sheet::html(tp, machine, name).as_bytes(),
    )?;
    out.push(sheet);
    let png = dir.join(format!("{name}.setup.png"));
    write(&png, &sheet_png(tp, machine, name)?)?;
    out.push(png);
    Ok(out)
}

/// The setup sheet as a picture drawn by mgr's own renderer: its lines of text in the stroke
/// font above the toolpath picture.
fn sheet_png(
    tp: &crate::toolpath::ir::Toolpath,
    machine: &crate::toolpath::time::Machine,
    name: &str,
) -> Result<Vec<u8>, Diagnostic> {
    use crate::shape::Element;
    let job = toolpath_picture(tp);
    let (lo, hi) = job.bounds();
    let width = (hi - lo).x.max(1.0);
    let text = crate::making::sheet::lines(tp, machine, name);
    // Lines of text a sixtieth of the picture's width high, stacked above it.
    let h = width / 60.0;
    let mut strokes = Vec::new();
    for (k, line) in text.iter().enumerate() {
        let at = glam::DVec2::new(lo.x, hi.y + h * 1.8 * (text.len() - k) as f64);
        for poly in crate::render::font::text_strokes(line, at, h) {
            for w in poly.windows(2) {
                strokes.push(Element::segment(w[0], w[1]));
            }
        }
    }
    let mut p = job;
    p.push(Style::New, strokes);
    png_of(&Drawing::Picture(p), 1400)
}

/// A placed layout's unfolded state: the layout in black over the stone's unfolded outline
/// (and the squinch's fold) in grey, or over the `over` shape when one is given.
fn placed_picture(p: &crate::place::Placed, over: Option<&Shape>) -> Picture {
    let s = &p.placement.surface;
    let mut p2 = Picture::new();
    let reference = match over {
        Some(o) => o.elements(),
        None => s.outline().into_iter().chain(s.folds()).collect(),
    };
    p2.push(Style::Reference, reference);
    p2.push(Style::New, p.layout.elements());
    p2
}

/// Six decimals, never `-0.000000`.
fn fixed6(x: f64) -> String {
    let s = format!("{x:.6}");
    match s.strip_prefix('-') {
        Some(rest) if rest.bytes().all(|b| b == b'0' || b == b'.') => rest.to_string(),
        _ => s,
    }
}

/// What a placed layout holds: the stone, the tool, what was placed, the paper's distortion or
/// the rope's (or compass's) deviation from paper, and the layout's listing.
fn placed_listing(p: &crate::place::Placed) -> String {
    let pl = &p.placement;
    let samples: usize = pl.curves.iter().map(|c| c.points.len()).sum();
    let mut out = format!(
        "surface: {}\ntool: {}\nlayout: {}\nplaced: {}, {}, {} (chord error at most {} of the layout's size)\n",
        pl.surface.describe(),
        pl.tool.name(),
        p.layout.summary(),
        eval::value::counted(pl.curves.len(), "curve"),
        eval::value::counted(pl.points.len(), "point"),
        eval::value::counted(samples, "sample"),
        p.sampling.rel
    );
    if let Some(d) = pl.distortion {
        out.push_str(&format!(
            "distortion: length error at most {} ({} mm), mean {}; angle error at most {} deg, mean {} deg\n",
            fixed6(d.max_length),
            fixed6(d.max_length_mm),
            fixed6(d.mean_length),
            fixed6(d.max_angle.to_degrees()),
            fixed6(d.mean_angle.to_degrees())
        ));
    }
    if let Some(d) = pl.deviation {
        out.push_str(&format!(
            "deviation from paper's circles: at most {} mm, mean {} mm",
            fixed6(d.max_mm),
            fixed6(d.mean_mm)
        ));
        if d.max_mm > 1e-6 {
            out.push_str(&format!(
                ", largest on element {} at ({}, {}, {})",
                d.worst_element,
                fixed6(d.worst_point.x),
                fixed6(d.worst_point.y),
                fixed6(d.worst_point.z)
            ));
        }
        out.push('\n');
    }
    out.push_str("-- layout\n");
    out.push_str(&p.layout.listing());
    out
}

/// `NAME.png` (the placed curves on the stone, seen from the front and above), `NAME.svg` (the
/// unfolded layout), `NAME.obj` (the placed curves as polylines in space, mm) and `NAME.txt`.
/// A placed layout's picture: the stone's surface seen in space with the layout on it.
fn placed_png(p: &crate::place::Placed) -> Result<Vec<u8>, Diagnostic> {
    let v = crate::place::view::View::for_surface(&p.placement.surface, 800);
    crate::place::view::png(&p.placement, &v)
}

fn write_placed(
    p: &crate::place::Placed,
    over: Option<&Shape>,
    name: &str,
    dir: &Path,
) -> Result<Vec<PathBuf>, Diagnostic> {
    use crate::place::view;
    let files: Vec<(String, Vec<u8>)> = vec![
        (format!("{name}.png"), placed_png(p)?),
        (
            format!("{name}.svg"),
            picture_to_svg(&placed_picture(p, over), &SvgOptions::default()).into_bytes(),
        ),
        (format!("{name}.obj"), view::obj(&p.placement).into_bytes()),
        (format!("{name}.txt"), placed_listing(p).into_bytes()),
    ];
    let mut out = Vec::new();
    for (file, bytes) in files {
        let path = dir.join(file);
        write(&path, &bytes)?;
        out.push(path);
    }
    Ok(out)
}
