//! The restored making as a `.mgr` program: the stone, one tool and one engraving phase per
//! group, the layout as segments, arcs, circles and circular grids.

use std::fmt::Write;

use super::grid::GridFit;
use super::layout::element_of;
use super::tools::{Piece, ToolFit};
use super::Group;
use crate::shape::Geometry;

fn num(x: f64) -> String {
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.').to_string();
    if s == "-0" {
        "0".into()
    } else {
        s
    }
}

fn pt(p: glam::DVec2) -> String {
    format!("point({}, {})", num(p.x), num(p.y))
}

fn piece_text(pc: &Piece) -> Option<String> {
    let e = element_of(pc)?;
    Some(match e.geometry {
        Geometry::Segment { a, b } => format!("segment({}, {})", pt(a), pt(b)),
        Geometry::Circle { center, radius } => format!("circle({}, {}mm)", pt(center), num(radius)),
        Geometry::Arc {
            center,
            radius,
            start,
            end,
        } => format!(
            "arc({}, {}mm, {}deg, {}deg)",
            pt(center),
            num(radius),
            num(start.to_degrees()),
            num(end.to_degrees())
        ),
        Geometry::Point(_) => return None,
    })
}

fn grid_text(g: &GridFit) -> String {
    format!(
        "grid({}, {}mm, {}, angle: {}deg)",
        pt(g.centre),
        num(g.radius),
        g.n,
        num(g.angle.to_degrees())
    )
}

fn tool_text(t: &ToolFit, depth: f64) -> String {
    let flute = format!("flute: {}mm", num((depth + 3.0).ceil()));
    match *t {
        ToolFit::Flat { diameter } => format!("flat({}mm, {flute})", num(diameter)),
        ToolFit::Ball { radius } => format!("ball({}mm, {flute})", num(2.0 * radius)),
        ToolFit::V { angle } => format!(
            "vbit({}deg, {}mm, {flute})",
            num(angle.to_degrees()),
            num((t.width(depth) + 0.1).ceil())
        ),
    }
}

/// A shape expression for some pieces and an optional grid; `None` when empty.
fn layout_text(grid: Option<&GridFit>, pieces: &[Piece]) -> Option<String> {
    let mut parts: Vec<String> = grid.map(grid_text).into_iter().collect();
    parts.extend(pieces.iter().filter_map(piece_text));
    match parts.len() {
        0 => None,
        1 => Some(parts.remove(0)),
        _ => Some(format!("sum([\n    {},\n])", parts.join(",\n    "))),
    }
}

/// The program; `source` says what it was restored from.
pub fn write(source: &str, stock: (f64, f64, f64, &str), groups: &[Group], res: f64) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "// Restored by `mgr restore` from {source}.");
    s.push_str("// Each phase is one level of the stone and one tool; its layout is the grooves' centre lines,\n// and the lines between two passes at a distance m (carving rule 9).\n\n");
    let size = format!("{}mm, {}mm, {}mm", num(stock.0), num(stock.1), num(stock.2));
    match crate::making::materials::find(stock.3) {
        Some(_) => {
            let name = stock.3.replace(['"', '\\'], "");
            let _ = writeln!(s, "let stone = block({size}, \"{name}\")");
        }
        None => {
            // A surface from another program may name no material mgr knows (`mgr sim` writes
            // "unnamed material"): the block is left without one, so the job takes mgr's
            // default feeds, and the program says so.
            let _ = writeln!(
                s,
                "// The surface names no material of mgr's table ({:?}): name one to take its feeds.",
                stock.3.replace(['\n', '\r'], " ")
            );
            let _ = writeln!(s, "let stone = block({size})");
        }
    }
    let mut phases = Vec::new();
    let mut layouts = Vec::new();
    for g in groups {
        let k = g.number;
        let _ = writeln!(s, "let tool_{k} = {}", tool_text(&g.tool, g.depth));
        let mut ops = Vec::new();
        if let Some(t) = layout_text(g.grid.as_ref(), &g.pieces) {
            let _ = writeln!(s, "let layout_{k} = {t}");
            ops.push(format!("engrave(layout_{k}, tool_{k}, {}mm)", num(g.depth)));
            layouts.push(format!("layout_{k}"));
        }
        if let Some(t) = layout_text(None, &g.paired) {
            let _ = writeln!(s, "let lines_{k} = {t}");
            ops.push(format!(
                "engrave(lines_{k}, tool_{k}, {}mm, distance: {}mm)",
                num(g.depth),
                num(g.distance)
            ));
            layouts.push(format!("lines_{k}"));
        }
        if !ops.is_empty() {
            phases.push(format!("    // {}", g.note));
            phases.push(format!(
                "    phase({k}, \"engrave {} deep with the {}\", [{}]),",
                format_args!("{} mm", num(g.depth)),
                g.tool.describe(),
                ops.join(", ")
            ));
        }
    }
    let _ = writeln!(
        s,
        "\nlet job = carve(stone, [\n{}\n], resolution: {}mm)",
        phases.join("\n"),
        num(res)
    );
    if !layouts.is_empty() {
        let _ = writeln!(s, "emit {} as \"restored-layout\"", layouts.join(" + "));
    }
    s.push_str("emit job as \"restored\"\n");
    s
}
