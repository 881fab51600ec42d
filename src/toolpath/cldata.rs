//! 5-axis cutter locations (APT CL data) for jobs on curved stones: what a CAM system hands a
//! post-processor for a particular machine's kinematics.
//!
//! A job on a stone surface is written in the surface's development (see
//! `crate::making::SurfaceJob`); here every move is sampled and each sample becomes a
//! `GOTO/x, y, z, i, j, k`: the tool tip in the stone's coordinates (mm) and the unit tool axis
//! from the tip towards the spindle (the surface normal). Samples are at most [`STEP`] apart in
//! the layout, and arcs are split so that their chords stay within [`SAGITTA`] of the arc: on a
//! stone of radius 100 mm a step of 1 mm strays 0.0013 mm from the surface between samples.
//!
//! Which 5-axis machine carves it, and how its rotary axes turn, is the post-processor's
//! business: that is why the neutral format is written rather than G-code.

use std::fmt::Write;

use glam::DVec3;

use super::ir::{Move, Piece, Toolpath};
use crate::geom::develop::Development;

/// Largest layout distance between two cutter locations (mm).
pub const STEP: f64 = 1.0;
/// Largest distance of a chord from the layout arc it stands for (mm).
pub const SAGITTA: f64 = 0.002;

/// The job as APT CL data.
pub fn write(tp: &Toolpath, dev: &dyn Development, name: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "$$ mgr cutter locations: {name}");
    let _ = writeln!(out, "$$ stone: {}", dev.describe());
    let _ = writeln!(
        out,
        "$$ GOTO/x, y, z, i, j, k: the tool tip (mm) and the unit tool axis from the tip to the spindle"
    );
    let _ = writeln!(out, "PARTNO/{}", name.to_uppercase());
    out.push_str("UNITS/MM\nMULTAX/ON\n");
    let mut at = DVec3::new(0.0, 0.0, tp.safe_z);
    let mut tool_loaded: Option<usize> = None;
    for b in &tp.blocks {
        let _ = writeln!(out, "$$ phase {} ({}): {}", b.phase, b.phase_name, b.rule);
        if tool_loaded != Some(b.tool) {
            if let Some(t) = tp.tools.get(b.tool) {
                let corner = match t.kind {
                    super::ir::ToolKind::Ball => 0.5 * t.diameter,
                    super::ir::ToolKind::Bull { corner } => corner,
                    _ => 0.0,
                };
                let _ = writeln!(out, "$$ tool {}: {}", tp.tool_number(b.tool), t.describe());
                let _ = writeln!(out, "LOADTL/{}", tp.tool_number(b.tool));
                let _ = writeln!(out, "CUTTER/{:.4},{:.4}", t.diameter, corner);
                let _ = writeln!(out, "SPINDL/RPM,{:.0},CLW", t.spindle);
            }
            tool_loaded = Some(b.tool);
        }
        let tool = tp.tools.get(b.tool);
        let mut rate: Option<f64> = None;
        for m in &b.moves {
            let end = m.end();
            if !end.is_finite() {
                continue;
            }
            match m {
                Move::Rapid(_) => {
                    out.push_str("RAPID\n");
                    rate = None;
                }
                _ => {
                    let plunge = matches!(m, Move::Linear(_)) && super::ir::is_plunge(at, end);
                    let f = tool.map(|t| if plunge { t.plunge } else { t.feed });
                    if let Some(f) = f {
                        if rate != Some(f) {
                            let _ = writeln!(out, "FEDRAT/MMPM,{f:.1}");
                            rate = Some(f);
                        }
                    }
                }
            }
            for p in points(at, m).into_iter().skip(1) {
                goto(&mut out, dev, p);
            }
            at = end;
        }
    }
    out.push_str("END\nFINI\n");
    out
}

fn goto(out: &mut String, dev: &dyn Development, p: DVec3) {
    let q = p.truncate();
    let n = dev.normal(q);
    let x = dev.point(q) + p.z * n;
    let _ = writeln!(
        out,
        "GOTO/{:.4},{:.4},{:.4},{:.6},{:.6},{:.6}",
        x.x, x.y, x.z, n.x, n.y, n.z
    );
}

/// Development points along a move from `from`, both ends included.
fn points(from: DVec3, m: &Move) -> Vec<DVec3> {
    m.points_from(from, |piece| match piece {
        Piece::Line { length, .. } => steps(length / STEP),
        Piece::Arc { radius, sweep, .. } => {
            // The angle whose chord strays SAGITTA from the arc, and the one of length STEP.
            let by_sag = if radius > SAGITTA {
                2.0 * (1.0 - SAGITTA / radius).acos()
            } else {
                std::f64::consts::TAU
            };
            let by_len = STEP / radius.max(1e-9);
            steps(sweep / by_sag.min(by_len))
        }
    })
}

/// Pieces for a length measured in steps: at least one, at most a million.
fn steps(x: f64) -> usize {
    if x.is_finite() {
        (x.ceil() as usize).clamp(1, 1_000_000)
    } else {
        1
    }
}
