//! Pictures and exports of placed curves: a fixed axonometric view as PNG (tiny-skia, as
//! `render::png` draws) and OBJ polylines.
//!
//! The view is an orthographic projection along a fixed direction per kind of stone (from the
//! front and above; a squinch is looked up into from below, a hemisphere down on from nearly
//! over its top). The stone is drawn as a light mesh
//! of its parameter lines. A sample is on the far side when the surface's normal there faces
//! away from the viewer; far-side curves and mesh lines are drawn dimmed. Same input, same
//! bytes: no randomness, no dates, a fixed drawing order.

use std::fmt::Write;

use glam::{DVec2, DVec3};
use tiny_skia::{LineCap, LineJoin, Paint, PathBuilder, Pixmap, Stroke, Transform};

use super::surface::Surface;
use super::tools::Placement;
use crate::diag::Diagnostic;
use crate::render::png::MAX_SIDE;

/// A view: the direction towards the viewer and the image's longer side in pixels.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct View {
    pub toward: DVec3,
    pub size: u32,
}

impl View {
    /// The fixed view of a kind of stone.
    pub fn for_surface(s: &Surface, size: u32) -> View {
        let toward = match s {
            // Looked up into: the curved part overhangs.
            Surface::Squinch(_) => DVec3::new(-0.45, -1.0, -0.35),
            // Looked down on, nearly along its axis, as the boss stands out of a portal: a
            // pattern drawn about the top is seen whole.
            Surface::Hemisphere(_) => DVec3::new(-0.3, -0.55, 1.0),
            _ => DVec3::new(-0.45, -1.0, 0.6),
        }
        .normalize();
        View { toward, size }
    }

    /// Screen axes: right is horizontal, up is the world's up as seen.
    fn axes(&self) -> (DVec3, DVec3) {
        let t = self.toward.normalize_or_zero();
        let right = DVec3::Z.cross(t).normalize_or(DVec3::X);
        (right, t.cross(right))
    }
}

const MESH: [u8; 3] = [0xc4, 0xcc, 0xd4];
const MESH_FAR: [u8; 3] = [0xec, 0xee, 0xf0];
const CURVE: [u8; 3] = [0x10, 0x10, 0x10];
const CURVE_FAR: [u8; 3] = [0xb4, 0xb4, 0xb4];

fn color(c: [u8; 3]) -> tiny_skia::Color {
    tiny_skia::Color::from_rgba8(c[0], c[1], c[2], 255)
}

/// A polyline split into runs on the near and the far side, in screen coordinates.
fn runs(points: &[(DVec2, bool)]) -> Vec<(bool, Vec<DVec2>)> {
    let mut out: Vec<(bool, Vec<DVec2>)> = Vec::new();
    for w in points.windows(2) {
        // A piece is near when both its ends are.
        let near = w[0].1 && w[1].1;
        match out.last_mut() {
            Some((n, run)) if *n == near => run.push(w[1].0),
            _ => out.push((near, vec![w[0].0, w[1].0])),
        }
    }
    out
}

/// The placement seen from `view`, as PNG bytes.
pub fn png(p: &Placement, view: &View) -> Result<Vec<u8>, Diagnostic> {
    let size_error = || {
        Diagnostic::error(
            "mgr::render::size",
            format!("cannot make a picture {} pixels wide", view.size),
        )
        .with_help(format!(
            "choose a size between 16 and {MAX_SIDE} pixels for the longer side"
        ))
    };
    if view.size < 16 || view.size > MAX_SIDE || !view.toward.is_finite() {
        return Err(size_error());
    }
    let (right, up) = view.axes();
    let toward = view.toward.normalize_or_zero();
    let s = &p.surface;
    let project = |l: DVec2| {
        let x = s.point(l);
        (
            DVec2::new(x.dot(right), x.dot(up)),
            s.normal(l).dot(toward) >= 0.0,
        )
    };
    let mesh: Vec<Vec<(DVec2, bool)>> = s
        .mesh(8)
        .iter()
        .map(|line| line.iter().map(|l| project(*l)).collect())
        .collect();
    let curves: Vec<Vec<(DVec2, bool)>> = p
        .curves
        .iter()
        .map(|c| c.layout.iter().map(|l| project(*l)).collect())
        .collect();
    let dots: Vec<(DVec2, bool)> = p.points.iter().map(|q| project(q.layout)).collect();
    let (mut lo, mut hi) = (DVec2::INFINITY, DVec2::NEG_INFINITY);
    for (q, _) in mesh
        .iter()
        .chain(curves.iter())
        .flatten()
        .chain(dots.iter())
    {
        if q.is_finite() {
            lo = lo.min(*q);
            hi = hi.max(*q);
        }
    }
    let extent = (hi - lo).max_element();
    if !(extent.is_finite() && extent > 0.0) {
        return Err(Diagnostic::error(
            "mgr::render::nothing",
            "the placement has nothing to draw",
        ));
    }
    let margin = (view.size as f64 * 0.04).round();
    let scale = (view.size as f64 - 2.0 * margin) / extent;
    let w = ((hi.x - lo.x) * scale).round() + 2.0 * margin;
    let h = ((hi.y - lo.y) * scale).round() + 2.0 * margin;
    let mut pixmap = Pixmap::new(w.max(1.0) as u32, h.max(1.0) as u32).ok_or_else(size_error)?;
    pixmap.fill(tiny_skia::Color::WHITE);
    let px = |q: DVec2| {
        (
            ((q.x - lo.x) * scale + margin) as f32,
            ((hi.y - q.y) * scale + margin) as f32,
        )
    };
    let width = (view.size as f32 / 800.0).max(0.5);
    let mut stroke = |lines: &[Vec<(DVec2, bool)>], near: bool, rgb: [u8; 3], w: f32| {
        let mut pb = PathBuilder::new();
        for line in lines {
            for (n, run) in runs(line) {
                if n != near {
                    continue;
                }
                for (i, q) in run.iter().enumerate() {
                    let (x, y) = px(*q);
                    if i == 0 {
                        pb.move_to(x, y);
                    } else {
                        pb.line_to(x, y);
                    }
                }
            }
        }
        let Some(path) = pb.finish() else { return };
        let mut paint = Paint::default();
        paint.set_color(color(rgb));
        paint.anti_alias = true;
        let st = Stroke {
            width: w,
            line_cap: LineCap::Round,
            line_join: LineJoin::Round,
            ..Stroke::default()
        };
        pixmap.stroke_path(&path, &paint, &st, Transform::identity(), None);
    };
    // Far side first, so the near side is drawn over it.
    stroke(&mesh, false, MESH_FAR, 0.8 * width);
    stroke(&curves, false, CURVE_FAR, 1.0 * width);
    stroke(&mesh, true, MESH, 0.8 * width);
    stroke(&curves, true, CURVE, 1.6 * width);
    for (q, near) in &dots {
        let (x, y) = px(*q);
        if let Some(path) = PathBuilder::from_circle(x, y, 2.5 * width) {
            let mut paint = Paint::default();
            paint.set_color(color(if *near { CURVE } else { CURVE_FAR }));
            paint.anti_alias = true;
            pixmap.fill_path(
                &path,
                &paint,
                tiny_skia::FillRule::Winding,
                Transform::identity(),
                None,
            );
        }
    }
    pixmap.encode_png().map_err(|e| {
        Diagnostic::error(
            "mgr::render::png",
            format!("cannot encode the picture: {e}"),
        )
    })
}

/// A number with six decimals, never `-0.000000`.
fn num(x: f64) -> String {
    let s = format!("{x:.6}");
    if s.starts_with('-') && s[1..].bytes().all(|b| b == b'0' || b == b'.') {
        s[1..].to_string()
    } else {
        s
    }
}

/// Polylines as Wavefront OBJ text: `v x y z` lines (mm, six decimals), then one `l` line per
/// polyline with 1-based vertex indices.
fn obj_polylines(lines: &[Vec<DVec3>], comment: &str) -> String {
    let mut out = String::new();
    let vertices: usize = lines.iter().map(Vec::len).sum();
    let _ = writeln!(
        out,
        "# mgr placed curves: {} polylines, {vertices} vertices",
        lines.len()
    );
    for c in comment.lines() {
        let _ = writeln!(out, "# {c}");
    }
    for x in lines.iter().flatten() {
        let _ = writeln!(out, "v {} {} {}", num(x.x), num(x.y), num(x.z));
    }
    let mut next = 1usize;
    for l in lines {
        if l.len() >= 2 {
            let idx: Vec<String> = (next..next + l.len()).map(|i| i.to_string()).collect();
            let _ = writeln!(out, "l {}", idx.join(" "));
        }
        next += l.len();
    }
    out
}

/// A placement's curves as OBJ polylines, its placed points as `p` elements.
pub fn obj(p: &Placement) -> String {
    let mut lines = p.polylines();
    let curves = lines.len();
    let comment = format!("{} by {}", p.surface.name(), p.tool.name());
    lines.extend(p.points.iter().map(|q| vec![q.point]));
    let mut out = obj_polylines(&lines, &comment);
    let first: usize = lines[..curves].iter().map(Vec::len).sum::<usize>() + 1;
    for i in 0..p.points.len() {
        let _ = writeln!(out, "p {}", first + i);
    }
    out
}
