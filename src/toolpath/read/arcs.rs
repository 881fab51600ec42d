//! Arcs, G2 and G3: the centre from I J K (relative to the start, or absolute in G90.1) or from
//! R, checked as LinuxCNC checks it; in G17 an exact arc of the IR (helical when Z changes), in
//! G18 and G19 (and with P turns) chords within `build::CHORD_SAGITTA` of it.

use glam::DVec2;

use super::build::{Motion, Pending};
use super::native::{Native, Point};
use super::sort::{Plane, Sorted};
use super::source::{Line, Problem};

/// The axes of a plane: first, second (counter-clockwise from first to second seen from the
/// third's positive side), third; and the letters of the centre's offsets.
fn axes(plane: Plane) -> ([usize; 3], [u8; 2]) {
    match plane {
        Plane::Xy => ([0, 1, 2], [b'I', b'J']),
        Plane::Xz => ([2, 0, 1], [b'K', b'I']),
        Plane::Yz => ([1, 2, 0], [b'J', b'K']),
    }
}

pub(super) fn arc(
    r: &mut Native,
    line: &Line,
    ccw: bool,
    to: Point,
    s: &Sorted,
    span: (usize, usize),
) -> Result<(), Problem> {
    let ([a, b, n], offs) = axes(r.plane);
    if let Some(w) = [b'I', b'J', b'K']
        .into_iter()
        .filter(|l| !offs.contains(l))
        .find_map(|l| s.value(l))
    {
        return Err(Problem::syntax(
            w.span(),
            "`{word}` has no place in an arc in this plane".into(),
            "wrong plane",
        )
        .with_help("G17 arcs take I J, G18 arcs I K, G19 arcs J K"));
    }
    let from = r.pos.p;
    let p0 = DVec2::new(from[a], from[b]);
    let p1 = DVec2::new(to.p[a], to.p[b]);
    let arc_err = |msg: String, label: &str| Problem::new("mgr::gcode::arc", span, msg, label);
    let ij = [s.value(offs[0]), s.value(offs[1])];
    let has_ij = ij.iter().any(Option::is_some);
    let center = match (has_ij, s.value(b'R')) {
        (true, Some(_)) => {
            return Err(arc_err(
                "an arc with both a centre and R".into(),
                "give the centre or the radius (R), not both",
            ))
        }
        (false, None) => {
            return Err(arc_err(
                "an arc with neither a centre nor R".into(),
                "where is the centre?",
            )
            .with_help("give the centre relative to the start (I J in G17, I K in G18, J K in G19), or the radius with R"))
        }
        (true, None) => {
            let off = r.offset();
            let value = |k: usize, axis: usize| {
                ij[k].map_or(if r.arc_incremental { 0.0 } else { f64::NAN }, |w| {
                    w.value * r.unit + if r.arc_incremental { 0.0 } else { off[axis] }
                })
            };
            let (u, v) = (value(0, a), value(1, b));
            let c = if r.arc_incremental {
                p0 + DVec2::new(u, v)
            } else {
                DVec2::new(
                    if u.is_nan() { p0.x } else { u },
                    if v.is_nan() { p0.y } else { v },
                )
            };
            let (r0, r1) = ((p0 - c).length(), (p1 - c).length());
            if r0 < 1e-9 {
                return Err(arc_err(
                    "an arc of zero radius".into(),
                    "the centre is at the start",
                ));
            }
            // LinuxCNC's tolerance, a little wider than GRBL's 0.005 mm.
            if (r0 - r1).abs() > 0.0127 + 0.001 * r0 {
                return Err(arc_err(
                    format!(
                        "the arc's ends are not on one circle: radius {r0:.4} mm at the start, {r1:.4} mm at the end"
                    ),
                    "the end is off the circle",
                ));
            }
            c
        }
        (false, Some(rw)) => {
            let rad = rw.value * r.unit;
            let chord = p1 - p0;
            let d = chord.length();
            if d < 1e-9 {
                return Err(arc_err(
                    "an R-form arc cannot be a full circle (its start and end are the same)"
                        .into(),
                    "use I and J for a full circle",
                ));
            }
            if rad.abs() < d / 2.0 - 1e-6 - 1e-9 * d {
                return Err(arc_err(
                    format!(
                        "the radius {:.4} mm is too small for ends {d:.4} mm apart",
                        rad.abs()
                    ),
                    "radius too small",
                ));
            }
            let h = (rad * rad - d * d / 4.0).max(0.0).sqrt();
            let left = DVec2::new(-chord.y, chord.x) / d;
            let side = if ccw == (rad > 0.0) { 1.0 } else { -1.0 };
            p0 + chord / 2.0 + left * (h * side)
        }
    };
    let turns = match s.value(b'P') {
        None => 0,
        Some(w) if w.value >= 1.0 && w.value.fract() == 0.0 && w.value <= 1e4 => w.value as u32 - 1,
        Some(w) => {
            return Err(Problem::syntax(
                w.span(),
                "`{word}`: the turns of an arc are a whole number from 1".into(),
                "not a number of turns",
            ))
        }
    };
    let kind = if ccw { Motion::Ccw } else { Motion::Cw };
    let pending = Pending {
        kind,
        to: to.p,
        z_from_start: to.z_from_start,
        center,
        line: line.number as u32,
    };
    if r.plane == Plane::Xy && turns == 0 {
        r.b.push(from, pending, span)?;
    } else {
        if r.pos.z_from_start != to.z_from_start {
            return Err(Problem::unsupported(
                span,
                "an arc out of the XY plane from a height not yet known".into(),
            )
            .with_help("give an absolute Z first (e.g. `G0 Z5`)"));
        }
        r.b.push_arc_chords(from, to.p, center, [a, b, n], ccw, turns, pending, span)?;
    }
    r.pos = to;
    Ok(())
}
