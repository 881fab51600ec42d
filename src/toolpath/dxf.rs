//! A toolpath as DXF (AutoCAD 2000), for CAM and CAD programs that take toolpaths as drawings:
//! its moves in 3-D, rapids on layer `RAPID`, cuts on a layer per tool and phase
//! (`T1-PHASE-2`); arcs at one height are ARC entities at that elevation (a full turn a
//! CIRCLE), arcs that descend are 3-D lines, chords within 1 µm. The drawing's setup (fixed
//! header, layers) is `io::dxf::write`'s.

use dxf::entities::{Arc, Circle, EntityType, Line};
use dxf::Point;
use glam::DVec3;

use super::ir::{Move, Piece, Toolpath};
use crate::diag::Diagnostic;
use crate::io::dxf::write::{drawing, finish, on_layer, point};

/// A toolpath's moves as a DXF drawing, in 3-D.
pub fn toolpath_to_dxf(tp: &Toolpath) -> Result<Vec<u8>, Diagnostic> {
    let mut entities = Vec::new();
    let mut at: Option<DVec3> = None;
    for block in &tp.blocks {
        let layer = format!("T{}-PHASE-{}", tp.tool_number(block.tool), block.phase);
        for m in &block.moves {
            let to = m.end();
            let Some(from) = at.replace(to) else {
                continue;
            };
            if from == to {
                continue;
            }
            let line = |layer: &str| {
                on_layer(
                    EntityType::Line(Line::new(
                        Point::new(from.x, from.y, from.z),
                        Point::new(to.x, to.y, to.z),
                    )),
                    layer,
                )
            };
            match *m {
                Move::Rapid(_) => entities.push(line("RAPID")),
                Move::Linear(_) => entities.push(line(&layer)),
                Move::Arc { center, ccw, .. } if from.z == to.z => {
                    let angle = |p: DVec3| {
                        let v = p.truncate() - center;
                        v.y.atan2(v.x).to_degrees().rem_euclid(360.0)
                    };
                    let (s, e) = if ccw {
                        (angle(from), angle(to))
                    } else {
                        (angle(to), angle(from))
                    };
                    let r = (from.truncate() - center).length();
                    let full = (from.truncate() - to.truncate()).length() <= 1e-12 * r;
                    let specific = if full {
                        EntityType::Circle(Circle::new(point(center, from.z), r))
                    } else {
                        EntityType::Arc(Arc::new(point(center, from.z), r, s, e))
                    };
                    entities.push(on_layer(specific, &layer));
                }
                Move::Arc { .. } => {
                    // Chords within 1 µm of the helix.
                    let pts = m.points_from(from, chord_count);
                    for w in pts.windows(2) {
                        let (a, b) = (w[0], w[1]);
                        let l = Line::new(Point::new(a.x, a.y, a.z), Point::new(b.x, b.y, b.z));
                        entities.push(on_layer(EntityType::Line(l), &layer));
                    }
                }
            }
        }
    }
    finish(drawing(), entities)
}

/// How many chords keep a piece of a move within 1 µm of its arc.
fn chord_count(piece: Piece) -> usize {
    match piece {
        Piece::Line { .. } => 1,
        Piece::Arc { radius, sweep, .. } => {
            let half = (1.0 - (1e-3 / radius).min(1.0)).acos();
            let n = (sweep.abs() / (2.0 * half.max(1e-6))).ceil();
            n.clamp(1.0, 1e6) as usize
        }
    }
}
