//! Path data: each command's pieces in mgr space, then arcs of one circle joined.

use glam::{DAffine2, DVec2};
use roxmltree::Node;
use svgtypes::{PathParser, PathSegment};

use super::elements::{circle_image, not_circular_why};
use super::{describe, span_of, tag_span, to_mgr, Reader};
use crate::diag::Diagnostic;
use crate::geom::curve::{self, Cubic};
use crate::io::arcs::{
    arc_from_endpoints, ccw_sweep, join_arcs, ArcPiece, Piece, ARC_JOIN_ABS, ARC_JOIN_REL,
};

impl Reader<'_> {
    /// Use the centre the SVG writer records with an arc (`data-mgr-center`, mgr space) when it
    /// agrees with the path data: it is exact where the centre recovered from the rounded end
    /// points is not. A file edited since keeps its path data's own arc.
    pub(super) fn recorded_center(
        &self,
        node: Node,
        t: DAffine2,
        arc: &mut ArcPiece,
    ) -> Result<(), Diagnostic> {
        let Some(text) = node.attribute("data-mgr-center") else {
            return Ok(());
        };
        let nums: Vec<f64> = text
            .split(|c: char| c == ',' || c.is_whitespace())
            .filter(|s| !s.is_empty())
            .map(|s| s.parse::<f64>().ok().filter(|v| v.is_finite()))
            .collect::<Option<_>>()
            .unwrap_or_default();
        let [x, y] = nums[..] else {
            return Err(self.attr_error(
                node,
                "data-mgr-center",
                format!(
                    "`data-mgr-center` of {} is `{}`, not two numbers",
                    describe(node),
                    text.trim()
                ),
                "remove the attribute: the path data alone describes the arc",
            ));
        };
        let c = to_mgr(t, DVec2::new(x, -y));
        let r = arc.radius;
        let tol = ARC_JOIN_REL * r + ARC_JOIN_ABS;
        let on_circle = |p: DVec2| ((p - c).length() - r).abs() <= tol;
        if on_circle(arc.from) && on_circle(arc.to) && (c - arc.center).length() <= 0.1 * r {
            let sweep = ccw_sweep(c, arc.from, arc.to);
            if (sweep - arc.sweep).abs() <= 0.1 {
                arc.center = c;
                arc.sweep = sweep;
            }
        }
        Ok(())
    }

    pub(super) fn path(&mut self, node: Node, t: DAffine2) -> Result<(), Diagnostic> {
        let Some(d) = node.attribute("d") else {
            return Err(self.attr_error(
                node,
                "d",
                format!("{} has no `d` attribute", describe(node)),
                "give the path data as `d`",
            ));
        };
        let d_span = node
            .attribute_node("d")
            .map_or_else(|| tag_span(node), |a| span_of(a.range()));
        let d_error = |code: &'static str, message: String, label: &str, help: &str| {
            Diagnostic::error(code, message)
                .with_label(d_span, label)
                .with_help(help)
                .in_file(self.file)
        };
        let who = describe(node);
        let mut pen = Pen {
            pieces: Vec::new(),
            cur: DVec2::ZERO,
            start: DVec2::ZERO,
            control: Control::None,
            t,
        };
        for seg in PathParser::from(d) {
            let seg = seg.map_err(|e| {
                d_error(
                    "mgr::svg::attribute",
                    format!("the path data of {who} is malformed: {e}"),
                    "in this path data",
                    "path data is commands (`M`, `L`, `A`, ...) each followed by its numbers",
                )
            })?;
            pen.control = match self.command(&mut pen, seg, &who, &d_error)? {
                Some(handle) => handle,
                None => Control::None,
            };
        }
        let mut pieces = pen.pieces;
        if let [Piece::Arc(arc)] = pieces.as_mut_slice() {
            self.recorded_center(node, t, arc)?;
        }
        let pieces = join_arcs(pieces);
        if pieces.is_empty() {
            return Err(self.degenerate(
                node,
                "draws nothing",
                "a path needs at least one line or arc of positive length",
            ));
        }
        for g in pieces {
            self.emit(node, g)?;
        }
        Ok(())
    }

    /// Trace one path command with the pen; a curve command gives back its last handle (which
    /// a following `S` or `T` mirrors), any other command none.
    fn command(
        &self,
        pen: &mut Pen,
        seg: PathSegment,
        who: &str,
        d_error: &DError,
    ) -> Result<Option<Control>, Diagnostic> {
        let cur = pen.cur;
        let rel = |abs: bool, x: f64, y: f64| {
            if abs {
                DVec2::new(x, y)
            } else {
                cur + DVec2::new(x, y)
            }
        };
        match seg {
            PathSegment::MoveTo { abs, x, y } => {
                pen.cur = rel(abs, x, y);
                pen.start = pen.cur;
            }
            PathSegment::LineTo { abs, x, y } => pen.line_to(rel(abs, x, y)),
            PathSegment::HorizontalLineTo { abs, x } => {
                pen.line_to(DVec2::new(if abs { x } else { cur.x + x }, cur.y));
            }
            PathSegment::VerticalLineTo { abs, y } => {
                pen.line_to(DVec2::new(cur.x, if abs { y } else { cur.y + y }));
            }
            PathSegment::ClosePath { .. } => {
                // Relative commands summed in floating point may miss the start by a rounding:
                // that gap is no side of the figure.
                let scale = cur.abs().max(pen.start.abs()).max_element();
                if (cur - pen.start).length() > 1e-12 * scale {
                    pen.line_to(pen.start);
                }
                pen.cur = pen.start;
            }
            PathSegment::EllipticalArc {
                abs,
                rx,
                ry,
                x_axis_rotation,
                large_arc,
                sweep,
                x,
                y,
            } => {
                let to = rel(abs, x, y);
                let flags = (large_arc, sweep);
                self.arc_command(pen, to, (rx, ry, x_axis_rotation), flags, who, d_error)?;
            }
            PathSegment::CurveTo {
                abs,
                x1,
                y1,
                x2,
                y2,
                x,
                y,
            } => {
                let (c1, c2) = (rel(abs, x1, y1), rel(abs, x2, y2));
                let cubic = [cur, c1, c2, rel(abs, x, y)];
                self.curve(pen, cubic, if abs { "C" } else { "c" }, who, d_error)?;
                return Ok(Some(Control::Cubic(c2)));
            }
            PathSegment::SmoothCurveTo { abs, x2, y2, x, y } => {
                // The first handle mirrors the last one of a cubic just before.
                let c1 = match pen.control {
                    Control::Cubic(c) => cur * 2.0 - c,
                    _ => cur,
                };
                let c2 = rel(abs, x2, y2);
                let cubic = [cur, c1, c2, rel(abs, x, y)];
                self.curve(pen, cubic, if abs { "S" } else { "s" }, who, d_error)?;
                return Ok(Some(Control::Cubic(c2)));
            }
            PathSegment::Quadratic { abs, x1, y1, x, y } => {
                let c = rel(abs, x1, y1);
                let cubic = Cubic::from_quadratic(cur, c, rel(abs, x, y)).0;
                self.curve(pen, cubic, if abs { "Q" } else { "q" }, who, d_error)?;
                return Ok(Some(Control::Quadratic(c)));
            }
            PathSegment::SmoothQuadratic { abs, x, y } => {
                let c = match pen.control {
                    Control::Quadratic(c) => cur * 2.0 - c,
                    _ => cur,
                };
                let cubic = Cubic::from_quadratic(cur, c, rel(abs, x, y)).0;
                self.curve(pen, cubic, if abs { "T" } else { "t" }, who, d_error)?;
                return Ok(Some(Control::Quadratic(c)));
            }
        }
        Ok(None)
    }

    /// An `A` command to `to`: a circular arc in mgr space (the transform must keep the
    /// ellipse a circle), a line when a radius is zero, nothing when it ends where it starts.
    fn arc_command(
        &self,
        pen: &mut Pen,
        to: DVec2,
        (rx, ry, rotation): (f64, f64, f64),
        (large_arc, sweep): (bool, bool),
        who: &str,
        d_error: &DError,
    ) -> Result<(), Diagnostic> {
        let (rx, ry) = (rx.abs(), ry.abs());
        if to == pen.cur {
            // The SVG rules: an arc to its own start draws nothing ...
            return Ok(());
        }
        if rx == 0.0 || ry == 0.0 {
            // ... and an arc with a zero radius is a straight line.
            pen.line_to(to);
            return Ok(());
        }
        let t = pen.t;
        let Some(radius) = circle_image(t.matrix2, rx, ry, rotation.to_radians()) else {
            let (ellipse, why) = not_circular_why(t.matrix2, rx, ry);
            let what = if ellipse {
                "has an elliptical arc"
            } else {
                "has an arc that cannot be read as circular"
            };
            return Err(d_error(
                "mgr::svg::not-circular",
                format!("{who} {what}: {why}"),
                "in this path data",
                "mgr shapes are made of lines and circular arcs: give `A` equal radii and use \
                 only translations, rotations, reflections and uniform scales",
            ));
        };
        let (a, b) = (to_mgr(t, pen.cur), to_mgr(t, to));
        // In mgr space (y up) sweep flag 1 is counter-clockwise exactly when the file's
        // transform reverses orientation (the y flip reverses it once).
        let ccw = sweep != (t.matrix2.determinant() > 0.0);
        if let Some(arc) = arc_from_endpoints(a, b, radius, large_arc, ccw) {
            pen.pieces.push(Piece::Arc(arc));
        }
        pen.cur = to;
        Ok(())
    }
}

/// A diagnostic on the path data: code, message, label, help.
type DError<'a> = dyn Fn(&'static str, String, &str, &str) -> Diagnostic + 'a;

/// Where a path's tracing stands: the pieces so far (in mgr space), the current point and the
/// subpath's start (in the file's user space), the handle `S`/`T` mirror, and the transform.
struct Pen {
    pieces: Vec<Piece>,
    cur: DVec2,
    start: DVec2,
    control: Control,
    t: DAffine2,
}

impl Pen {
    fn line_to(&mut self, p: DVec2) {
        push_segment(&mut self.pieces, self.t, self.cur, p);
        self.cur = p;
    }
}

pub(super) fn push_segment(pieces: &mut Vec<Piece>, t: DAffine2, a: DVec2, b: DVec2) {
    if a != b {
        pieces.push(Piece::Segment(to_mgr(t, a), to_mgr(t, b)));
    }
}

/// The last control point of the command before, for `S` (after `C`/`S`) and `T` (after
/// `Q`/`T`); any other command resets it, as SVG prescribes.
#[derive(Clone, Copy)]
enum Control {
    None,
    Cubic(DVec2),
    Quadratic(DVec2),
}

impl Reader<'_> {
    /// A cubic (in the file's user space) as lines and arcs in mgr space: one line or arc when
    /// it is one within the precision arcs are joined at, else biarcs within the user's fitting
    /// tolerance, else refused.
    fn curve(
        &self,
        pen: &mut Pen,
        points: [DVec2; 4],
        cmd: &str,
        who: &str,
        d_error: &DError,
    ) -> Result<(), Diagnostic> {
        let t = pen.t;
        let c = Cubic(points.map(|p| to_mgr(t, p)));
        let (lo, hi) =
            c.0.iter()
                .fold((c.0[0], c.0[0]), |(lo, hi), &p| (lo.min(p), hi.max(p)));
        let circular = ARC_JOIN_REL * (hi - lo).length() + ARC_JOIN_ABS;
        let fitted = curve::fit_cubic(&c, circular, self.fit).map_err(|e| match e {
            curve::FitError::NotCircular => d_error(
                "mgr::svg::unsupported",
                format!(
                    "{} has a Bézier curve (`{cmd}`) that is not a line or a circular arc",
                    who
                ),
                "in this path data",
                "mgr shapes are made of lines and circular arcs: give a tolerance to fit curves \
                 with arcs (`--fit-curves 0.01mm`), or draw them as circular arcs (`A`)",
            ),
            curve::FitError::TooManyPieces => d_error(
                "mgr::svg::unsupported",
                format!(
                    "{} has a Bézier curve (`{cmd}`) that needs more than {} arcs at the fitting \
                     tolerance",
                    who,
                    curve::MAX_PIECES
                ),
                "in this path data",
                "give a larger fitting tolerance",
            ),
        })?;
        crate::io::arcs::push_fitted(&mut pen.pieces, c.0[0], c.0[3], &fitted);
        pen.cur = points[3];
        Ok(())
    }
}
