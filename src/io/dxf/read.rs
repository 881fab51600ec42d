//! Reading a DXF drawing's model space as elements.
//!
//! LINE, ARC, CIRCLE, LWPOLYLINE (bulges as arcs), POLYLINE (2-D and 3-D, their curve-fit
//! vertices, not their frames), POINT, TEXT and MTEXT (a point labelled with the text, as the
//! SVG reader reads `<text>`), INSERT of a block (its base point, scale, rotation, rows and
//! columns; nested to [`MAX_NESTING`]), ELLIPSE and SPLINE (lines or arcs when they are one, else
//! fitted by arcs within the user's tolerance, see [`crate::geom::curve`]). Coordinates are
//! millimetres; z is dropped. An entity's layer is its label, except layer `0` (no label); an
//! entity of a block on layer `0` takes the layer of the INSERT that places it, as CAD programs
//! draw it. Paper space, the non-plotting layer `Defpoints` and annotation (DIMENSION, LEADER,
//! TOLERANCE, ATTDEF, ATTRIB; what the parser does not know, such as HATCH, it
//! skips) are left out; any other entity is refused, by name.
//!
//! Codes: `mgr::dxf::parse` (not a DXF file the reader understands), `mgr::dxf::unsupported`
//! (an entity mgr cannot represent, or a curve that is no arc with no fitting tolerance),
//! `mgr::dxf::not-circular` (an arc or circle made elliptical by its block's scale),
//! `mgr::dxf::not-planar` (drawn in another plane than the drawing's), `mgr::dxf::block`
//! (an INSERT of a missing block, or blocks nested too deep or too many times),
//! `mgr::dxf::degenerate` (numbers too large to compute with, a drawing of nothing).

use std::collections::HashMap;
use std::sync::Arc;

use dxf::entities::{Entity, EntityType};
use dxf::{Block, Drawing, Point, Vector};
use glam::{DAffine2, DVec2};

use super::curves::{ellipse_cubics, spline_spans, SplineError};
use crate::diag::{Diagnostic, SourceFile};
use crate::geom::curve::{self, Cubic};
use crate::io::arcs::{
    arc_from_endpoints, ccw_sweep, join_arcs, push_fitted, ArcPiece, Piece, ARC_JOIN_ABS,
    ARC_JOIN_REL,
};
use crate::io::ReadOptions;
use crate::shape::element::DEFAULT_WEIGHT;
use crate::shape::{Element, Geometry, Label};

/// How deep blocks may be nested in one another.
pub const MAX_NESTING: usize = 16;
/// The most entities placing blocks may produce: a small file of nested arrays of blocks
/// would otherwise draw without end.
pub const MAX_PLACED: usize = 1_000_000;

/// Relative tolerance for "this block's scale is uniform".
const SHAPE_EPS: f64 = 1e-9;

/// The elements of a DXF drawing's model space, in the order of its entities.
pub fn read_dxf(file: &Arc<SourceFile>, options: &ReadOptions) -> Result<Vec<Element>, Diagnostic> {
    let drawing = Drawing::load_with_encoding(&mut file.text.as_bytes(), encoding_rs::UTF_8)
        .map_err(|e| {
            Diagnostic::error(
                "mgr::dxf::parse",
                format!("the file is not a DXF drawing mgr can read: {e}"),
            )
            .with_help("save it from the CAD program as an ASCII DXF (any version from R12 on)")
            .in_file(file)
        })?;
    let mut r = Reader {
        file,
        blocks: drawing.blocks().map(|b| (b.name.as_str(), b)).collect(),
        fit: options.fit_curves,
        out: Vec::new(),
        placed: 0,
    };
    for e in drawing.entities() {
        if !e.common.is_in_paper_space {
            r.entity(e, DAffine2::IDENTITY, None, 0)?;
        }
    }
    if r.out.is_empty() {
        return Err(Diagnostic::error(
            "mgr::dxf::degenerate",
            "the drawing's model space draws nothing mgr reads",
        )
        .with_help(
            "mgr reads lines, arcs, circles, polylines, splines, ellipses, points, text and blocks",
        )
        .in_file(file));
    }
    Ok(r.out)
}

struct Reader<'d> {
    file: &'d Arc<SourceFile>,
    blocks: HashMap<&'d str, &'d Block>,
    fit: Option<f64>,
    out: Vec<Element>,
    placed: usize,
}

/// `ARC (handle 2F) on layer WALLS`: how messages name an entity.
fn describe(e: &Entity) -> String {
    let kind = kind(&e.specific);
    let handle = e.common.handle.0;
    let handle = if handle == 0 {
        String::new()
    } else {
        format!(" (handle {handle:X})")
    };
    format!("the {kind}{handle} on layer `{}`", e.common.layer)
}

fn kind(t: &EntityType) -> String {
    let name = format!("{t:?}");
    let name = name
        .split(|c: char| !c.is_alphanumeric())
        .next()
        .unwrap_or("entity")
        .to_uppercase();
    if name == "MODELPOINT" {
        "POINT".into()
    } else {
        name
    }
}

fn xy(p: &Point) -> DVec2 {
    DVec2::new(p.x, p.y)
}

/// The map from an entity's object coordinate system to the plane: the identity for a normal
/// along +z, a mirror in x for one along −z (DXF's arbitrary-axis rule); `None` for any other.
fn ocs(n: &Vector) -> Option<DAffine2> {
    let len = (n.x * n.x + n.y * n.y + n.z * n.z).sqrt();
    if len == 0.0 {
        // An unset normal is the default, +z.
        return Some(DAffine2::IDENTITY);
    }
    let (x, y, z) = (n.x / len, n.y / len, n.z / len);
    if x.abs() > 1e-9 || y.abs() > 1e-9 {
        return None;
    }
    Some(if z > 0.0 {
        DAffine2::IDENTITY
    } else {
        DAffine2::from_scale(DVec2::new(-1.0, 1.0))
    })
}

/// The uniform scale of a map's linear part, when it is a similarity.
fn similarity_scale(t: DAffine2) -> Option<f64> {
    let (u, v) = (t.matrix2.x_axis, t.matrix2.y_axis);
    let (lu, lv) = (u.length(), v.length());
    let s = lu.max(lv);
    let ok = s.is_finite()
        && s > 0.0
        && (lu - lv).abs() <= SHAPE_EPS * s
        && u.dot(v).abs() <= SHAPE_EPS * s * s;
    ok.then_some((lu + lv) * 0.5)
}

impl Reader<'_> {
    fn error(&self, code: &'static str, message: String, help: &str) -> Diagnostic {
        Diagnostic::error(code, message)
            .with_help(help)
            .in_file(self.file)
    }

    fn label(layer: &str) -> Option<Label> {
        (layer != "0" && !layer.is_empty()).then(|| Label::from(layer))
    }

    fn push(&mut self, e: &Entity, g: Geometry, layer: &str) -> Result<(), Diagnostic> {
        if !g.is_finite() {
            return Err(self.error(
                "mgr::dxf::degenerate",
                format!("{} has coordinates too large to compute with", describe(e)),
                "scale the drawing down",
            ));
        }
        self.out.push(Element {
            geometry: g,
            label: Self::label(layer),
            weight: DEFAULT_WEIGHT,
        });
        Ok(())
    }

    fn push_pieces(
        &mut self,
        e: &Entity,
        pieces: Vec<Piece>,
        layer: &str,
    ) -> Result<(), Diagnostic> {
        for g in join_arcs(pieces) {
            self.push(e, g, layer)?;
        }
        Ok(())
    }

    /// One entity, placed by `t`; `inherited` is the layer of the INSERT that placed its block.
    fn entity(
        &mut self,
        e: &Entity,
        t: DAffine2,
        inherited: Option<&str>,
        depth: usize,
    ) -> Result<(), Diagnostic> {
        let own = e.common.layer.as_str();
        if own.eq_ignore_ascii_case("defpoints") {
            return Ok(());
        }
        let layer = match inherited {
            Some(l) if own == "0" => l.to_string(),
            _ => own.to_string(),
        };
        self.placed += 1;
        if self.placed > MAX_PLACED {
            return Err(self.error(
                "mgr::dxf::block",
                format!("placing the drawing's blocks makes more than {MAX_PLACED} entities"),
                "explode the arrays of blocks in the CAD program, or draw fewer copies",
            ));
        }
        let in_plane =
            |n: &Vector| {
                ocs(n).map(|o| t * o).ok_or_else(|| {
                    self.error(
                    "mgr::dxf::not-planar",
                    format!("{} is drawn in another plane than the drawing's", describe(e)),
                    "mgr reads drawings in the XY plane; flatten the drawing in the CAD program",
                )
                })
            };
        match &e.specific {
            EntityType::Line(l) => {
                let (a, b) = (t.transform_point2(xy(&l.p1)), t.transform_point2(xy(&l.p2)));
                if a != b {
                    self.push(e, Geometry::Segment { a, b }, &layer)?;
                }
            }
            EntityType::Circle(c) => {
                let m = in_plane(&c.normal)?;
                let radius = self.radius(e, m, c.radius)?;
                let center = m.transform_point2(xy(&c.center));
                self.push(e, Geometry::Circle { center, radius }, &layer)?;
            }
            EntityType::Arc(a) => {
                let m = in_plane(&a.normal)?;
                let radius = self.radius(e, m, a.radius)?;
                let (s, end) = (a.start_angle.to_radians(), a.end_angle.to_radians());
                let sweep = (end - s).rem_euclid(std::f64::consts::TAU);
                let c = xy(&a.center);
                let at = |angle: f64| m.transform_point2(c + a.radius * DVec2::from_angle(angle));
                let center = m.transform_point2(c);
                if sweep == 0.0 {
                    // DXF: an arc whose angles agree goes all the way round.
                    self.push(e, Geometry::Circle { center, radius }, &layer)?;
                } else {
                    let (from, to) = if m.matrix2.determinant() > 0.0 {
                        (at(s), at(end))
                    } else {
                        (at(end), at(s))
                    };
                    let sweep = ccw_sweep(center, from, to);
                    let arc = ArcPiece {
                        center,
                        radius,
                        from,
                        to,
                        sweep,
                    };
                    self.push_pieces(e, vec![Piece::Arc(arc)], &layer)?;
                }
            }
            EntityType::LwPolyline(p) => {
                let m = in_plane(&p.extrusion_direction)?;
                let v: Vec<(DVec2, f64)> = p.vertices.iter().map(|v| (DVec2::new(v.x, v.y), v.bulge)).collect();
                let pieces = self.bulged(e, m, &v, p.is_closed())?;
                self.push_pieces(e, pieces, &layer)?;
            }
            EntityType::Polyline(p) => {
                if p.is_3d_polygon_mesh() || p.is_polyface_mesh() {
                    return Err(self.unsupported(e, "it is a mesh, not a drawing of lines"));
                }
                let m = if p.is_3d_polyline() {
                    t
                } else {
                    in_plane(&p.normal)?
                };
                let v: Vec<(DVec2, f64)> = p
                    .vertices()
                    .filter(|v| !v.is_spline_frame_control_point())
                    .map(|v| (xy(&v.location), if p.is_3d_polyline() { 0.0 } else { v.bulge }))
                    .collect();
                let pieces = self.bulged(e, m, &v, p.is_closed())?;
                self.push_pieces(e, pieces, &layer)?;
            }
            EntityType::ModelPoint(p) => {
                let g = Geometry::Point(t.transform_point2(xy(&p.location)));
                self.push(e, g, &layer)?;
            }
            EntityType::Text(text) => {
                let m = in_plane(&text.normal)?;
                let p = m.transform_point2(xy(&text.location));
                self.text(e, p, &text.value)?;
            }
            EntityType::MText(text) => {
                let raw: String = text.extended_text.concat() + &text.text;
                let p = t.transform_point2(xy(&text.insertion_point));
                self.text(e, p, &plain_mtext(&raw))?;
            }
            EntityType::Insert(ins) => self.insert(e, ins, t, &layer, depth)?,
            EntityType::Ellipse(el) => {
                let Some(o) = ocs(&el.normal) else {
                    return Err(in_plane(&el.normal).err().unwrap_or_else(|| self.unsupported(e, "")));
                };
                // The minor axis is the major turned a quarter round the normal.
                let u = DVec2::new(el.major_axis.x, el.major_axis.y);
                let turn = if o.matrix2.determinant() > 0.0 { 1.0 } else { -1.0 };
                let v = u.perp() * (el.minor_axis_ratio * turn);
                let c = xy(&el.center);
                let (t0, mut t1) = (el.start_parameter, el.end_parameter);
                while t1 <= t0 {
                    t1 += std::f64::consts::TAU;
                }
                let t1 = t0 + (t1 - t0).min(std::f64::consts::TAU);
                self.ellipse(e, t, c, u, v, t0, t1, &layer)?;
            }
            EntityType::Spline(s) => {
                if ocs(&s.normal).is_none() {
                    in_plane(&s.normal)?;
                }
                let pts: Vec<DVec2> = s.control_points.iter().map(xy).collect();
                let spans = spline_spans(s.degree_of_curve, &s.knot_values, &pts, &s.weight_values)
                    .map_err(|why| {
                        let why = match why {
                            SplineError::Rational => "it is rational (its weights differ)".to_string(),
                            SplineError::Degree(p) => format!("its degree is {p}; mgr reads degrees 1 to 3"),
                            SplineError::Malformed(m) => m,
                        };
                        self.unsupported(e, &why)
                    })?;
                let cubics: Vec<Cubic> = spans.iter().map(|c| Cubic(c.0.map(|p| t.transform_point2(p)))).collect();
                self.cubics(e, &cubics, 0.0, &layer)?;
            }
            EntityType::RotatedDimension(_)
            | EntityType::RadialDimension(_)
            | EntityType::DiameterDimension(_)
            | EntityType::AngularThreePointDimension(_)
            | EntityType::OrdinateDimension(_)
            | EntityType::Leader(_)
            | EntityType::Tolerance(_)
            | EntityType::AttributeDefinition(_)
            | EntityType::Attribute(_)
            | EntityType::Seqend(_) => {}
            _ => {
                return Err(self.unsupported(
                    e,
                    "mgr reads lines, arcs, circles, polylines, splines, ellipses, points, text and blocks",
                ))
            }
        }
        Ok(())
    }

    fn unsupported(&self, e: &Entity, why: &str) -> Diagnostic {
        let message = if why.is_empty() {
            format!("{} is not supported", describe(e))
        } else {
            format!("{} is not supported: {why}", describe(e))
        };
        self.error(
            "mgr::dxf::unsupported",
            message,
            "explode or convert it to lines, arcs and polylines in the CAD program",
        )
    }

    /// A radius under `m`, which must keep circles circles.
    fn radius(&self, e: &Entity, m: DAffine2, r: f64) -> Result<f64, Diagnostic> {
        if !(r > 0.0 && r.is_finite()) {
            return Err(self.error(
                "mgr::dxf::degenerate",
                format!("{} has a radius of {r}", describe(e)),
                "a circle needs a positive radius",
            ));
        }
        similarity_scale(m).map(|s| s * r).ok_or_else(|| {
            self.error(
                "mgr::dxf::not-circular",
                format!(
                    "{} is placed by a block scaled unequally in x and y: it is an ellipse",
                    describe(e)
                ),
                "give the INSERT equal x and y scales, or explode it in the CAD program",
            )
        })
    }

    /// A polyline's vertices with their bulges (the tangent of a quarter of each segment's
    /// included angle, positive counter-clockwise in its own coordinates) as pieces.
    fn bulged(
        &self,
        e: &Entity,
        m: DAffine2,
        vertices: &[(DVec2, f64)],
        closed: bool,
    ) -> Result<Vec<Piece>, Diagnostic> {
        let n = vertices.len();
        let count = if closed && n >= 2 {
            n
        } else {
            n.saturating_sub(1)
        };
        let mirrored = m.matrix2.determinant() < 0.0;
        let mut pieces = Vec::new();
        for k in 0..count {
            let (a, bulge) = vertices[k];
            let (b, _) = vertices[(k + 1) % n];
            let (a, b) = (m.transform_point2(a), m.transform_point2(b));
            if a == b {
                continue;
            }
            if bulge == 0.0 || !bulge.is_finite() {
                pieces.push(Piece::Segment(a, b));
                continue;
            }
            similarity_scale(m).ok_or_else(|| {
                self.error(
                    "mgr::dxf::not-circular",
                    format!(
                        "{} has arcs and is placed by a block scaled unequally in x and y",
                        describe(e)
                    ),
                    "give the INSERT equal x and y scales, or explode it in the CAD program",
                )
            })?;
            let angle = 4.0 * bulge.abs().atan();
            let r = (b - a).length() / (2.0 * (angle * 0.5).sin());
            let ccw = (bulge > 0.0) != mirrored;
            if let Some(arc) = arc_from_endpoints(a, b, r, angle > std::f64::consts::PI, ccw) {
                pieces.push(Piece::Arc(arc));
            }
        }
        Ok(pieces)
    }

    fn text(&mut self, e: &Entity, p: DVec2, value: &str) -> Result<(), Diagnostic> {
        let label = value.split_whitespace().collect::<Vec<_>>().join(" ");
        if label.is_empty() {
            return Ok(());
        }
        if !p.is_finite() {
            return Err(self.error(
                "mgr::dxf::degenerate",
                format!("{} is too far out to compute with", describe(e)),
                "move it",
            ));
        }
        self.out.push(Element {
            geometry: Geometry::Point(p),
            label: Some(Label::from(label.as_str())),
            weight: DEFAULT_WEIGHT,
        });
        Ok(())
    }

    fn insert(
        &mut self,
        e: &Entity,
        ins: &dxf::entities::Insert,
        t: DAffine2,
        layer: &str,
        depth: usize,
    ) -> Result<(), Diagnostic> {
        let Some(block) = self.blocks.get(ins.name.as_str()).copied() else {
            return Err(self.error(
                "mgr::dxf::block",
                format!(
                    "{} places the block `{}`, which the drawing does not define",
                    describe(e),
                    ins.name
                ),
                "save the drawing with its blocks",
            ));
        };
        if depth >= MAX_NESTING {
            return Err(self.error(
                "mgr::dxf::block",
                format!(
                    "blocks are nested more than {MAX_NESTING} deep (at the block `{}`)",
                    ins.name
                ),
                "a block that places itself never ends; explode the nesting in the CAD program",
            ));
        }
        let o = ocs(&ins.extrusion_direction).ok_or_else(|| {
            self.error(
                "mgr::dxf::not-planar",
                format!(
                    "{} is drawn in another plane than the drawing's",
                    describe(e)
                ),
                "mgr reads drawings in the XY plane; flatten the drawing in the CAD program",
            )
        })?;
        let scale = |s: f64| if s == 0.0 { 1.0 } else { s };
        let (sx, sy) = (scale(ins.x_scale_factor), scale(ins.y_scale_factor));
        let (cols, rows) = (ins.column_count.max(1), ins.row_count.max(1));
        let place = DAffine2::from_translation(xy(&ins.location))
            * DAffine2::from_angle(ins.rotation.to_radians());
        let local = DAffine2::from_scale(DVec2::new(sx, sy))
            * DAffine2::from_translation(-xy(&block.base_point));
        for row in 0..rows {
            for col in 0..cols {
                let shift = DVec2::new(
                    f64::from(col) * ins.column_spacing,
                    f64::from(row) * ins.row_spacing,
                );
                let m = t * o * place * DAffine2::from_translation(shift) * local;
                for child in &block.entities {
                    self.entity(child, m, Some(layer), depth + 1)?;
                }
            }
        }
        Ok(())
    }

    /// An ellipse's arc `c + u cos t + v sin t`, `t` from `t0` to `t1`, placed by `m`.
    #[allow(clippy::too_many_arguments)]
    fn ellipse(
        &mut self,
        e: &Entity,
        m: DAffine2,
        c: DVec2,
        u: DVec2,
        v: DVec2,
        t0: f64,
        t1: f64,
        layer: &str,
    ) -> Result<(), Diagnostic> {
        let (mu, mv) = (m.transform_vector2(u), m.transform_vector2(v));
        let (lu, lv) = (mu.length(), mv.length());
        let axis = lu.max(lv);
        if !(axis > 0.0 && axis.is_finite()) {
            return Err(self.error(
                "mgr::dxf::degenerate",
                format!("{} has no size", describe(e)),
                "an ellipse needs a major axis and a ratio above 0",
            ));
        }
        // Circular after placing: an arc of a circle, exactly.
        if (lu - lv).abs() <= SHAPE_EPS * axis && mu.dot(mv).abs() <= SHAPE_EPS * axis * axis {
            let center = m.transform_point2(c);
            let radius = (lu + lv) * 0.5;
            if t1 - t0 >= std::f64::consts::TAU - 1e-12 {
                return self.push(e, Geometry::Circle { center, radius }, layer);
            }
            let at = |t: f64| center + mu * t.cos() + mv * t.sin();
            let ccw = mu.perp_dot(mv) > 0.0;
            let (from, to) = if ccw {
                (at(t0), at(t1))
            } else {
                (at(t1), at(t0))
            };
            let arc = ArcPiece {
                center,
                radius,
                from,
                to,
                sweep: ccw_sweep(center, from, to),
            };
            return self.push_pieces(e, vec![Piece::Arc(arc)], layer);
        }
        let Some(fit) = self.fit else {
            return Err(self.error(
                "mgr::dxf::unsupported",
                format!("{} is an ellipse, not a circle", describe(e)),
                "mgr shapes are made of lines and circular arcs: give a tolerance to fit curves \
                 with arcs (`--fit-curves 0.01mm`)",
            ));
        };
        // A tenth of the tolerance for the cubics, the rest for the arcs fitted to them.
        let cubics = ellipse_cubics(m.transform_point2(c), mu, mv, t0, t1, fit * 0.1);
        self.cubics(e, &cubics, fit * 0.1, layer)
    }

    /// Cubics (in the plane) as lines and arcs, end to end; `spent` of the fitting tolerance is
    /// already used by how the cubics were made.
    fn cubics(
        &mut self,
        e: &Entity,
        cubics: &[Cubic],
        spent: f64,
        layer: &str,
    ) -> Result<(), Diagnostic> {
        let fit = self.fit.map(|f| f - spent);
        let mut pieces = Vec::new();
        for c in cubics {
            let (lo, hi) =
                c.0.iter()
                    .fold((c.0[0], c.0[0]), |(lo, hi), &p| (lo.min(p), hi.max(p)));
            let circular = ARC_JOIN_REL * (hi - lo).length() + ARC_JOIN_ABS;
            let fitted = curve::fit_cubic(c, circular, fit).map_err(|why| match why {
                curve::FitError::NotCircular => self.error(
                    "mgr::dxf::unsupported",
                    format!(
                        "{} is a curve that is not a line or a circular arc",
                        describe(e)
                    ),
                    "mgr shapes are made of lines and circular arcs: give a tolerance to fit \
                     curves with arcs (`--fit-curves 0.01mm`)",
                ),
                curve::FitError::TooManyPieces => self.error(
                    "mgr::dxf::unsupported",
                    format!(
                        "{} needs more than {} arcs at the fitting tolerance",
                        describe(e),
                        curve::MAX_PIECES
                    ),
                    "give a larger fitting tolerance",
                ),
            })?;
            push_fitted(&mut pieces, c.0[0], c.0[3], &fitted);
        }
        self.push_pieces(e, pieces, layer)
    }
}

/// MTEXT's text without its formatting codes: `\P` is a new line, `{\fArial;…}` groups and
/// `\H2.5;`-style codes are dropped.
fn plain_mtext(raw: &str) -> String {
    let mut out = String::new();
    let mut chars = raw.chars().peekable();
    while let Some(c) = chars.next() {
        match c {
            '{' | '}' => {}
            '\\' => match chars.next() {
                Some('P') | Some('p') | Some('~') => out.push(' '),
                Some('\\') => out.push('\\'),
                Some('{') => out.push('{'),
                Some('}') => out.push('}'),
                // A code with an argument runs to its semicolon; a bare one is one letter.
                Some(code) if "fFHhWwQqTtAaCcpS".contains(code) => {
                    for d in chars.by_ref() {
                        if d == ';' {
                            break;
                        }
                    }
                }
                _ => {}
            },
            _ => out.push(c),
        }
    }
    out
}
