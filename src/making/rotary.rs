//! Rotary jobs planned from a layout: the lines and arcs of a column's development cut round
//! it (thesis §4.1, the six-fold grid wrapped round the engaged column of the Tomb of Mama
//! Hatun). The machine, its coordinates, the sense of A and the inverse-time feeds are
//! `crate::toolpath::rotary`'s, which holds the job and writes it; here a layout becomes one.
//!
//! The layouts of `crate::place` on a [`Cylinder`] have their axes the other way round from a
//! development (x round, y up); [`from_column_layout`] turns one into a development without
//! mirroring it.
//!
//! # Lines and arcs
//!
//! A straight line of the development is a helix on the column, and that is exactly what the
//! machine cuts for a straight move in X and A: linear in (x, y) is linear in (x, θ). So lines
//! are single `G1 X.. A..` moves. An arc of the development is not an arc in any machine plane
//! (it is a curve on the cylinder), so it is split into straight (X, A) pieces, as few as keep
//! the chord error within [`CHORD_TOLERANCE`] (0.005 mm). That error is measured on the
//! surface: the development is an isometry, so the distance along the surface between a piece
//! and the arc it stands for is at most their distance in the development, the chord's sagitta
//! `ρ·(1 − cos(φ/2))` for an arc of radius ρ and a piece of angle φ (a straight line in space
//! is closer still). At the tool's tip, nearer the axis, distances round the column shrink by
//! (R − d)/R and the bound holds there too.
//!
//! # Moves
//!
//! Paths are ordered nearest-first in the development, as [`crate::making::carve`] orders them
//! (open paths may run backwards), with step-down passes shallow first. Rapids run only at the
//! safe radius Z = R + safe (a helix outside the stock) or radially up to it; plunges go
//! radially down at the tool's plunge rate. Points of a layout are not cut (drilling is another
//! rule). Moves that go nowhere are dropped.
//!
//!
//! # Diagnostics
//!
//! The `mgr::rotary::*` codes of a plan (`does-not-fit`, `too-deep`, `bad-parameter`) are
//! listed with the writer's in `crate::toolpath::rotary`.

use std::f64::consts::{PI, TAU};
use std::fmt::Write;

use glam::{DVec2, DVec3};

use super::carve::{self, Cut};
use super::paths::{self, Path};
use crate::diag::Diagnostic;
use crate::place::surface::Cylinder;
use crate::shape::Shape;
use crate::toolpath::ir::{Move, Tool};
use crate::toolpath::rotary::{
    num, tip_length, ASense, Axes, Column, RotaryBlock, RotaryMove, RotaryToolpath,
    CHORD_TOLERANCE, DEFAULT_SAFE,
};

/// What to cut round a column: see [`wrap`].
#[derive(Debug, Clone, PartialEq)]
pub struct Wrap {
    /// The column's radius R (mm): the layout is drawn on its surface.
    pub radius: f64,
    /// Its length along X from X = 0, if known: the layout must then lie within it.
    pub length: Option<f64>,
    /// The fraction of the circumference standing proud of the wall, in (0, 1].
    pub proud: f64,
    pub tool: Tool,
    /// Depth of the cut below the surface, along the normal (mm).
    pub depth: f64,
    /// The most a pass may take (mm); `None`: one pass.
    pub stepdown: Option<f64>,
    /// Clearance of the rapids above the surface (mm).
    pub safe: f64,
    /// What the block's comment calls the rule; empty: "engrave on the lines, depth .. mm".
    pub rule: String,
    /// Which way positive A turns the stock on the machine: the sign of A = ±y / R.
    pub a_sense: ASense,
}

impl Wrap {
    /// Engraving on the lines of a layout `depth` deep round a free-standing column of
    /// `radius`, in one pass, rapids 5 mm above the surface, for a machine whose positive A
    /// turns the stock counter-clockwise.
    pub fn new(radius: f64, tool: Tool, depth: f64) -> Wrap {
        Wrap {
            radius,
            length: None,
            proud: 1.0,
            tool,
            depth,
            stepdown: None,
            safe: DEFAULT_SAFE,
            rule: String::new(),
            a_sense: ASense::StockCcw,
        }
    }

    /// The same round the column of [`crate::place`]: its radius, its height as the length
    /// along X, and the part standing proud.
    pub fn on(column: &Cylinder, tool: Tool, depth: f64) -> Wrap {
        Wrap {
            length: Some(column.height),
            proud: column.proud,
            ..Wrap::new(column.radius, tool, depth)
        }
    }

    fn validate(&self) -> Result<(), Diagnostic> {
        let bad = |what: &str, v: f64| {
            Err(Diagnostic::error(
                "mgr::rotary::bad-parameter",
                format!("{what} must be a positive number of millimetres, not {v}"),
            ))
        };
        let positive = |v: f64| v.is_finite() && v > 0.0;
        if !positive(self.radius) {
            return bad("a column's radius", self.radius);
        }
        if let Some(l) = self.length {
            if !positive(l) {
                return bad("a column's length", l);
            }
        }
        if !(self.proud > 0.0 && self.proud <= 1.0) {
            return Err(Diagnostic::error(
                "mgr::rotary::bad-parameter",
                format!(
                    "the part of a column standing proud of the wall is a fraction of its circumference in (0, 1], not {}",
                    self.proud
                ),
            ));
        }
        if !positive(self.depth) {
            return bad("a rotary cut's depth", self.depth);
        }
        if let Some(s) = self.stepdown {
            if !positive(s) {
                return bad("a step down", s);
            }
        }
        if !positive(self.safe) {
            return bad("the clearance of the rapids above the column", self.safe);
        }
        if !positive(self.tool.feed) {
            return Err(Diagnostic::error(
                "mgr::rotary::bad-parameter",
                format!(
                    "a tool's feed must be a positive number of mm/min, not {}",
                    self.tool.feed
                ),
            ));
        }
        if !positive(self.tool.plunge) {
            return Err(Diagnostic::error(
                "mgr::rotary::bad-parameter",
                format!(
                    "a tool's plunge rate must be a positive number of mm/min, not {}",
                    self.tool.plunge
                ),
            ));
        }
        if self.depth > self.tool.flute_length {
            return Err(Diagnostic::error(
                "mgr::rotary::too-deep",
                format!(
                    "a cut {} mm deep is past the flutes of the {} ({} mm long)",
                    num(self.depth),
                    self.tool.describe(),
                    num(self.tool.flute_length)
                ),
            )
            .with_help("use a tool with longer flutes or a shallower cut"));
        }
        if self.depth >= self.radius {
            return Err(Diagnostic::error(
                "mgr::rotary::too-deep",
                format!(
                    "a cut {} mm deep reaches the axis of a column of radius {} mm",
                    num(self.depth),
                    num(self.radius)
                ),
            ));
        }
        Ok(())
    }
}

/// The layout of a [`crate::place`] column (x: arc length round from the front meridian, y:
/// height) as a development for [`wrap`] (x along the axis, y round): the height becomes x and
/// the arc length −y, a quarter turn, so nothing is mirrored and the front meridian stays at
/// A = 0.
pub fn from_column_layout(layout: &Shape) -> Shape {
    let quarter = crate::geom::transform::Similarity {
        m: glam::DMat2::from_cols(DVec2::new(0.0, -1.0), DVec2::new(1.0, 0.0)),
        t: DVec2::ZERO,
    };
    layout.transform(&quarter)
}

/// The lines and arcs of a layout drawn in the development (x along the axis, y round the
/// column), cut round it: see the module docs. The rule's chains are the shape's maximal
/// elements joined end to end ([`paths::chains`]).
pub fn wrap(layout: &Shape, spec: &Wrap) -> Result<RotaryToolpath, Diagnostic> {
    wrap_paths(&paths::chains(layout), spec)
}

/// [`wrap`] for paths already made (e.g. offset along the lines by
/// [`carve::engrave_paths`]: offsets in the development are offsets on the surface).
fn wrap_paths(paths: &[Path], spec: &Wrap) -> Result<RotaryToolpath, Diagnostic> {
    spec.validate()?;
    let r = spec.radius;
    let safe_z = r + spec.safe;
    let depths = carve::passes(r, spec.depth, spec.stepdown).map_err(|t| {
        Diagnostic::error("mgr::making::too-many-moves", t.message())
            .with_help("use a larger `stepdown`")
    })?;
    let rule = if spec.rule.is_empty() {
        let mut s = format!("engrave on the lines, depth {} mm", num(spec.depth));
        if depths.len() > 1 {
            let _ = write!(s, " in {} passes", depths.len());
        }
        s
    } else {
        spec.rule.clone()
    };
    // The development's moves, with z the radius: carve's ordering and passes as they are.
    let cut = Cut {
        paths: paths.to_vec(),
        points: Vec::new(),
        depths,
        rule: rule.clone(),
        one_way: false,
        floors: Vec::new(),
        surface: None,
        entry: carve::Entry::Plunge,
    };
    let planar = carve::moves(&cut, safe_z, DVec2::ZERO);
    let mut fit = Extent::default();
    let sense = spec.a_sense;
    let to_axes = |p: DVec3| Axes::new(p.x, sense.a_of(p.y, r), p.z);
    let mut moves: Vec<RotaryMove> = Vec::with_capacity(planar.len());
    let mut at: Option<DVec3> = None;
    let push = |moves: &mut Vec<RotaryMove>, m: RotaryMove| {
        let end = m.end();
        let last = moves.last().map(|l| l.end());
        // A move that goes nowhere (a rapid to where the tool is, a feed shorter than a
        // nanometre) is dropped: it would have no inverse-time feed.
        if last.is_some_and(|l| tip_length(l, end) < 1e-9) {
            return;
        }
        moves.push(m);
    };
    for m in planar {
        let end = m.end();
        if !end.is_finite() {
            return Err(Diagnostic::error(
                "mgr::rotary::bad-parameter",
                "the layout has coordinates that are not finite numbers",
            ));
        }
        let from = at.unwrap_or(end);
        at = Some(end);
        match m {
            Move::Rapid(p) => push(&mut moves, RotaryMove::Rapid(to_axes(p))),
            Move::Linear(p) => {
                fit.add(p.truncate());
                push(&mut moves, RotaryMove::Feed(to_axes(p)));
            }
            Move::Arc { to, center, ccw } => {
                for p in arc_pieces(from, to, center, ccw, CHORD_TOLERANCE) {
                    fit.add(p.truncate());
                    push(&mut moves, RotaryMove::Feed(to_axes(p)));
                }
            }
        }
    }
    if let Some(d) = fit.error(spec) {
        return Err(d);
    }
    Ok(RotaryToolpath {
        column: Column {
            radius: r,
            length: spec.length,
            proud: spec.proud,
        },
        tools: vec![spec.tool.clone()],
        safe_z,
        a_sense: sense,
        blocks: vec![RotaryBlock {
            rule,
            tool: 0,
            moves,
        }],
    })
}

/// The number of equal chords of an arc of `radius` and `sweep` (radians) that keeps each
/// chord's sagitta within `tol`.
fn chord_count(radius: f64, sweep: f64, tol: f64) -> usize {
    let radius = radius.abs();
    if !(radius > 0.0 && radius.is_finite() && sweep.is_finite()) || sweep == 0.0 {
        return 1;
    }
    // The largest half-angle h with radius·(1 − cos h) ≤ tol.
    let h = if tol >= 2.0 * radius {
        PI
    } else {
        (1.0 - tol / radius).acos()
    };
    let n = (sweep.abs() / (2.0 * h) * (1.0 - 1e-12)).ceil();
    (n as usize).clamp(1, 1_000_000)
}

/// The ends of the chords of the arc from `from` to `to` about `center` (z going linearly
/// from one to the other), the last exactly `to`.
fn arc_pieces(from: DVec3, to: DVec3, center: DVec2, ccw: bool, tol: f64) -> Vec<DVec3> {
    let rho = (from.truncate() - center).length();
    let a0 = (from.truncate() - center).to_angle();
    let mut sweep = (to.truncate() - center).to_angle() - a0;
    if ccw && sweep <= 0.0 {
        sweep += TAU;
    } else if !ccw && sweep >= 0.0 {
        sweep -= TAU;
    }
    let n = chord_count(rho, sweep, tol);
    (1..=n)
        .map(|k| {
            if k == n {
                return to;
            }
            let t = k as f64 / n as f64;
            let p = center + DVec2::from_angle(a0 + sweep * t) * rho;
            DVec3::new(p.x, p.y, from.z + (to.z - from.z) * t)
        })
        .collect()
}

/// The extent of the cut in the development.
#[derive(Debug, Clone, Copy)]
struct Extent {
    lo: DVec2,
    hi: DVec2,
}

impl Default for Extent {
    fn default() -> Extent {
        Extent {
            lo: DVec2::INFINITY,
            hi: DVec2::NEG_INFINITY,
        }
    }
}

impl Extent {
    fn add(&mut self, p: DVec2) {
        self.lo = self.lo.min(p);
        self.hi = self.hi.max(p);
    }

    /// The `does-not-fit` diagnostic when the cut is not on the column.
    fn error(&self, spec: &Wrap) -> Option<Diagnostic> {
        if self.lo.x > self.hi.x {
            return None;
        }
        let r = spec.radius;
        let slack = 1e-6 * r.max(1.0);
        let deg = |mm: f64| (mm / r).to_degrees();
        let turn = TAU * r;
        let arc = turn * spec.proud;
        let width = self.hi.y - self.lo.y;
        let mut parts = Vec::new();
        let mut help = "make the layout smaller or use a thicker column".to_string();
        if width > arc + slack {
            let ex = width - arc;
            if spec.proud >= 1.0 {
                parts.push(format!(
                    "the layout is {:.3} mm round ({:.3} deg) but the column's circumference is {:.3} mm: it wraps past itself by {:.3} mm ({:.3} deg)",
                    width,
                    deg(width),
                    turn,
                    ex,
                    deg(ex)
                ));
            } else {
                parts.push(format!(
                    "the layout is {:.3} mm round ({:.3} deg) but the column stands proud of the wall for only {:.3} mm ({:.3} deg) of its circumference: it wraps past that by {:.3} mm ({:.3} deg)",
                    width,
                    deg(width),
                    arc,
                    deg(arc),
                    ex,
                    deg(ex)
                ));
                help = format!(
                    "cut the layout to the part standing proud ({arc:.3} mm round, {:.3} deg)",
                    deg(arc)
                );
            }
        } else if spec.proud < 1.0 {
            let half = 0.5 * arc;
            // Which side of the wall is which sign of A depends on the sense of A.
            for (over, side) in [
                (-half - self.lo.y, spec.a_sense.side(true)),
                (self.hi.y - half, spec.a_sense.side(false)),
            ] {
                if over > slack {
                    parts.push(format!(
                        "it reaches {over:.3} mm ({:.3} deg) into the wall on the side of {side} A (the proud part is A = {:.3} to {:.3} deg)",
                        deg(over),
                        -deg(half),
                        deg(half)
                    ));
                }
            }
            help = "move the layout round so that it lies on the part standing proud".to_string();
        }
        if let Some(l) = spec.length {
            if -self.lo.x > slack {
                parts.push(format!(
                    "it reaches {:.3} mm past the column's end at X = 0",
                    -self.lo.x
                ));
            }
            if self.hi.x - l > slack {
                parts.push(format!(
                    "it reaches {:.3} mm past the column's other end at X = {}",
                    self.hi.x - l,
                    num(l)
                ));
            }
        }
        if parts.is_empty() {
            return None;
        }
        Some(
            Diagnostic::error(
                "mgr::rotary::does-not-fit",
                format!(
                    "the layout does not fit round the column of radius {} mm: {}",
                    num(r),
                    parts.join("; ")
                ),
            )
            .with_help(help),
        )
    }
}

#[cfg(test)]
#[cfg(test)]
mod tests {
    use super::*;
    use crate::shape::Element;
    use crate::toolpath::gcode::Dialect;
    use crate::toolpath::ir::ToolKind;
    use crate::toolpath::rotary::{development, inverse_time, is_plunge, write};

    fn vbit() -> Tool {
        Tool {
            number: None,
            kind: ToolKind::V {
                angle: 60f64.to_radians(),
                tip: 0.2,
            },
            diameter: 6.0,
            flute_length: 10.0,
            feed: 600.0,
            plunge: 200.0,
            spindle: 18000.0,
        }
    }

    fn feeds(tp: &RotaryToolpath) -> Vec<Axes> {
        tp.blocks[0]
            .moves
            .iter()
            .filter_map(|m| match m {
                RotaryMove::Feed(p) => Some(*p),
                _ => None,
            })
            .collect()
    }

    #[test]
    fn a_line_along_the_axis_keeps_a_constant() {
        let r = 40.0;
        let y = 25.0;
        let s = Shape::from_elements([Element::segment(DVec2::new(5.0, y), DVec2::new(95.0, y))]);
        let tp = wrap(&s, &Wrap::new(r, vbit(), 1.0)).unwrap();
        let f = feeds(&tp);
        assert_eq!(f.len(), 2, "a plunge and one cut: {f:?}");
        let a = (y / r).to_degrees();
        for p in &f {
            assert!((p.a - a).abs() < 1e-12, "{p:?}");
            assert!((p.z - 39.0).abs() < 1e-12);
        }
        let xs: Vec<f64> = f.iter().map(|p| p.x).collect();
        assert!(xs.contains(&5.0) && xs.contains(&95.0), "{xs:?}");
    }

    #[test]
    fn a_line_round_the_circumference_keeps_x_constant() {
        let r = 30.0;
        let l = 50.0;
        let s =
            Shape::from_elements([Element::segment(DVec2::new(12.0, 0.0), DVec2::new(12.0, l))]);
        let tp = wrap(&s, &Wrap::new(r, vbit(), 0.5)).unwrap();
        let f = feeds(&tp);
        assert!(f.iter().all(|p| p.x == 12.0));
        let mut a: Vec<f64> = f.iter().map(|p| p.a).collect();
        a.sort_by(f64::total_cmp);
        let want = 360.0 * l / (TAU * r);
        assert!(
            a[0].abs() < 1e-12 && (a[a.len() - 1] - want).abs() < 1e-9,
            "{a:?}"
        );
        // Every rapid is at the safe radius or radially up to it.
        let moves = &tp.blocks[0].moves;
        for (i, m) in moves.iter().enumerate() {
            if let RotaryMove::Rapid(p) = m {
                assert_eq!(p.z, r + DEFAULT_SAFE);
                if i > 0 {
                    let q = moves[i - 1].end();
                    assert!(q.z == p.z || (q.x == p.x && q.a == p.a), "{q:?} -> {p:?}");
                }
            }
        }
    }

    /// The distance in space from `q` to the helix at radius `r` from `a` to `b` (as 200
    /// straight pieces, each within 1e-12 mm of it).
    fn to_helix(q: DVec3, a: Axes, b: Axes, r: f64) -> f64 {
        let pt = |t: f64| {
            let th = (a.a + (b.a - a.a) * t).to_radians();
            DVec3::new(a.x + (b.x - a.x) * t, r * th.sin(), r * th.cos())
        };
        (0..200)
            .map(|k| {
                let (p, e) = (pt(k as f64 / 200.0), pt((k + 1) as f64 / 200.0));
                let u = ((q - p).dot(e - p) / (e - p).length_squared().max(1e-300)).clamp(0.0, 1.0);
                (p + u * (e - p) - q).length()
            })
            .fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn arcs_are_split_within_the_chord_tolerance_on_the_surface() {
        let r = 20.0;
        for (rho, start, end) in [(8.0, 0.3, 2.9), (31.4, -1.0, 1.2), (0.5, 0.0, 3.0)] {
            let c = DVec2::new(30.0, 4.0);
            let s = Shape::from_elements([Element::arc(c, rho, start, end)]);
            // Depth as small as allowed, so the cut is on (nearly) the surface itself.
            let mut spec = Wrap::new(r, vbit(), 1e-9);
            spec.safe = 1.0;
            let tp = wrap(&s, &spec).unwrap();
            let f: Vec<Axes> = feeds(&tp).into_iter().map(|p| Axes { z: r, ..p }).collect();
            let on = |p: DVec2| {
                let th = p.y / r;
                DVec3::new(p.x, r * th.sin(), r * th.cos())
            };
            let mut worst = 0.0f64;
            for k in 0..=400 {
                let t = start + (end - start) * k as f64 / 400.0;
                let q = on(c + rho * DVec2::from_angle(t));
                let d = f
                    .windows(2)
                    .map(|w| to_helix(q, w[0], w[1], r))
                    .fold(f64::INFINITY, f64::min);
                worst = worst.max(d);
            }
            assert!(worst <= CHORD_TOLERANCE + 1e-9, "rho {rho}: {worst}");
            let n = f.len() - 1;
            assert_eq!(n, chord_count(rho, end - start, CHORD_TOLERANCE));
            if n > 1 {
                // As few pieces as the bound allows.
                let h = (end - start) / (2.0 * (n - 1) as f64);
                assert!(rho * (1.0 - h.cos()) > CHORD_TOLERANCE);
            }
        }
    }

    #[test]
    fn a_layout_wider_than_the_circumference_does_not_fit() {
        let r = 10.0;
        let turn = TAU * r;
        let s = Shape::from_elements([Element::segment(
            DVec2::new(5.0, 0.0),
            DVec2::new(5.0, turn + 3.0),
        )]);
        let e = wrap(&s, &Wrap::new(r, vbit(), 1.0)).unwrap_err();
        assert_eq!(e.code, "mgr::rotary::does-not-fit");
        let deg = (3.0 / r).to_degrees();
        assert!(
            e.message.contains("3.000 mm") && e.message.contains(&format!("{deg:.3} deg")),
            "{}",
            e.message
        );
        // Exactly one turn fits; on an engaged column only its proud part does.
        let one = Shape::from_elements([Element::segment(
            DVec2::new(5.0, -0.5 * turn),
            DVec2::new(5.0, 0.5 * turn),
        )]);
        assert!(wrap(&one, &Wrap::new(r, vbit(), 1.0)).is_ok());
        let mut engaged = Wrap::new(r, vbit(), 1.0);
        engaged.proud = 0.75;
        let e = wrap(&one, &engaged).unwrap_err();
        assert_eq!(e.code, "mgr::rotary::does-not-fit");
        assert!(e.message.contains("90.000 deg"), "{}", e.message);
        // Within the proud part's width but turned into the wall.
        let off = Shape::from_elements([Element::segment(
            DVec2::new(5.0, 0.0),
            DVec2::new(5.0, 0.5 * turn),
        )]);
        let e = wrap(&off, &engaged).unwrap_err();
        assert!(e.message.contains("into the wall"), "{}", e.message);
        // Past the column's end.
        let mut short = Wrap::new(r, vbit(), 1.0);
        short.length = Some(4.0);
        let e = wrap(&off, &short).unwrap_err();
        assert!(e.message.contains("1.000 mm past"), "{}", e.message);
    }

    #[test]
    fn inverse_time_feeds_are_the_tip_path_over_the_feed() {
        // Round a quarter turn at radius 10 while moving 3 mm along: a helix of length
        // √(3² + (10·π/2)²).
        let (a, b) = (Axes::new(0.0, 0.0, 10.0), Axes::new(3.0, 90.0, 10.0));
        let len = (9.0 + (5.0 * PI).powi(2)).sqrt();
        assert!((tip_length(a, b) - len).abs() < 1e-12);
        assert!((inverse_time(a, b, 600.0) - 600.0 / len).abs() < 1e-9);
        // A plunge: its length is its depth.
        let c = Axes::new(3.0, 90.0, 8.5);
        assert!((inverse_time(b, c, 200.0) - 200.0 / 1.5).abs() < 1e-12);
        assert!(is_plunge(b, c) && !is_plunge(a, b));
        // A spiral in: Simpson agrees with a fine sum.
        let d = Axes::new(5.0, 200.0, 6.0);
        let fine: f64 = (0..100_000)
            .map(|k| {
                let p = |t: f64| {
                    let th = (c.a + (d.a - c.a) * t).to_radians();
                    let z = c.z + (d.z - c.z) * t;
                    DVec3::new(c.x + (d.x - c.x) * t, z * th.sin(), z * th.cos())
                };
                (p((k + 1) as f64 / 1e5) - p(k as f64 / 1e5)).length()
            })
            .sum();
        assert!((tip_length(c, d) - fine).abs() < 1e-6);
    }

    #[test]
    fn the_written_feed_matches_the_known_move() {
        let r = 10.0;
        let y = r * PI / 2.0;
        let s = Shape::from_elements([Element::segment(DVec2::new(0.0, 0.0), DVec2::new(3.0, y))]);
        let tp = wrap(&s, &Wrap::new(r, vbit(), 1.0)).unwrap();
        let text = &write(&tp, Dialect::LinuxCnc).unwrap()[0].1;
        // At radius 9 the tip's helix is √(3² + (9·π/2)²) long.
        let len = (9.0 + (4.5 * PI).powi(2)).sqrt();
        let want = format!("F{:.4}", 600.0 / len);
        assert!(text.contains(&want), "{want} in\n{text}");
        // The plunge from the safe radius 15 to 9 at 200 mm/min.
        assert!(text.contains(&format!("F{:.4}", 200.0 / 6.0)), "{text}");
    }

    #[test]
    fn grbl_is_refused_and_bad_parameters_are_diagnostics() {
        let s =
            Shape::from_elements([Element::segment(DVec2::new(0.0, 0.0), DVec2::new(3.0, 1.0))]);
        let tp = wrap(&s, &Wrap::new(10.0, vbit(), 1.0)).unwrap();
        assert_eq!(
            write(&tp, Dialect::Grbl).unwrap_err().code,
            "mgr::rotary::no-a-axis"
        );
        let code = |w: Wrap| wrap(&s, &w).map(|_| ()).unwrap_err().code;
        assert_eq!(code(Wrap::new(10.0, vbit(), 11.0)), "mgr::rotary::too-deep");
        assert_eq!(code(Wrap::new(5.0, vbit(), 5.0)), "mgr::rotary::too-deep");
        assert_eq!(
            code(Wrap::new(-1.0, vbit(), 1.0)),
            "mgr::rotary::bad-parameter"
        );
        assert_eq!(
            code(Wrap::new(10.0, vbit(), 0.0)),
            "mgr::rotary::bad-parameter"
        );
        assert_eq!(
            code(Wrap::new(f64::NAN, vbit(), 1.0)),
            "mgr::rotary::bad-parameter"
        );
        let mut w = Wrap::new(10.0, vbit(), 1.0);
        w.proud = 0.0;
        assert_eq!(code(w), "mgr::rotary::bad-parameter");
        let mut w = Wrap::new(10.0, vbit(), 1.0);
        w.stepdown = Some(-0.5);
        assert_eq!(code(w), "mgr::rotary::bad-parameter");
    }

    #[test]
    fn jobs_on_one_column_join_with_their_tools() {
        let s =
            Shape::from_elements([Element::segment(DVec2::new(0.0, 0.0), DVec2::new(3.0, 1.0))]);
        let mut tp = wrap(&s, &Wrap::new(10.0, vbit(), 1.0)).unwrap();
        let flat = Tool {
            kind: ToolKind::Flat,
            diameter: 2.0,
            ..vbit()
        };
        let mut w = Wrap::new(10.0, flat, 0.5);
        w.safe = 8.0;
        tp.append(wrap(&s, &w).unwrap()).unwrap();
        assert_eq!((tp.tools.len(), tp.blocks.len(), tp.safe_z), (2, 2, 18.0));
        for b in &tp.blocks {
            for m in &b.moves {
                if let RotaryMove::Rapid(p) = m {
                    assert_eq!(p.z, 18.0, "every rapid at the common safe radius");
                }
            }
        }
        let text = &write(&tp, Dialect::LinuxCnc).unwrap()[0].1;
        let (t1, t2) = (text.find("T1 M6").unwrap(), text.find("T2 M6").unwrap());
        assert!(t1 < t2 && text[t1..t2].contains("M5\n"), "{text}");
        let other = wrap(&s, &Wrap::new(12.0, vbit(), 1.0)).unwrap();
        assert_eq!(
            tp.append(other).unwrap_err().code,
            "mgr::rotary::other-column"
        );
    }

    #[test]
    fn step_down_passes_go_shallow_first() {
        let s =
            Shape::from_elements([Element::segment(DVec2::new(0.0, 0.0), DVec2::new(3.0, 1.0))]);
        let mut w = Wrap::new(10.0, vbit(), 1.5);
        w.stepdown = Some(0.5);
        let tp = wrap(&s, &w).unwrap();
        let mut zs: Vec<f64> = feeds(&tp).iter().map(|p| p.z).collect();
        zs.dedup();
        let want = [9.5, 9.0, 8.5];
        assert_eq!(zs.len(), 3);
        for (z, w) in zs.iter().zip(want) {
            assert!((z - w).abs() < 1e-12, "{zs:?}");
        }
    }

    #[test]
    fn the_sense_of_a_negates_a_and_nothing_else() {
        let s = Shape::from_elements([
            Element::segment(DVec2::new(2.0, -3.0), DVec2::new(12.0, 7.0)),
            Element::arc(DVec2::new(6.0, 5.0), 2.0, 0.3, 2.5),
            Element::circle(DVec2::new(20.0, -8.0), 3.0),
        ]);
        let mut w = Wrap::new(10.0, vbit(), 1.0);
        w.stepdown = Some(0.5);
        let ccw = wrap(&s, &w).unwrap();
        w.a_sense = ASense::StockCw;
        let cw = wrap(&s, &w).unwrap();
        assert_eq!(
            (ccw.a_sense, cw.a_sense),
            (ASense::StockCcw, ASense::StockCw)
        );
        assert_eq!(ccw.move_count(), cw.move_count());
        let (mut from_ccw, mut from_cw) = (
            Axes::new(0.0, 0.0, ccw.safe_z),
            Axes::new(0.0, 0.0, cw.safe_z),
        );
        for (m, n) in ccw.blocks[0].moves.iter().zip(&cw.blocks[0].moves) {
            let (p, q) = (m.end(), n.end());
            assert_eq!(std::mem::discriminant(m), std::mem::discriminant(n));
            assert_eq!((p.x, p.z), (q.x, q.z));
            assert_eq!(p.a, -q.a, "{p:?} {q:?}");
            // Inverse time: the same minutes for the same move.
            assert_eq!(tip_length(from_ccw, p), tip_length(from_cw, q));
            assert_eq!(is_plunge(from_ccw, p), is_plunge(from_cw, q));
            (from_ccw, from_cw) = (p, q);
        }
        // The development is the layout again, whichever the sense.
        let (d, e) = (development(&ccw), development(&cw));
        assert_eq!(d.stock, e.stock);
        for (m, n) in d.blocks[0].moves.iter().zip(&e.blocks[0].moves) {
            assert!((m.end() - n.end()).length() < 1e-9, "{m:?} {n:?}");
        }
        for name in ["stock-ccw", "stock-cw"] {
            assert_eq!(ASense::parse(name).unwrap().name(), name);
        }
        assert_eq!(ASense::parse("cw"), None);
        assert_eq!(ASense::default(), ASense::StockCcw);
    }

    #[test]
    fn the_side_of_the_wall_is_named_by_the_sign_of_a() {
        let r = 10.0;
        let turn = TAU * r;
        // On the layout's positive y, past the proud part's edge at 0.375 of a turn.
        let s = Shape::from_elements([Element::segment(
            DVec2::new(5.0, 0.0),
            DVec2::new(5.0, 0.45 * turn),
        )]);
        let mut w = Wrap::new(r, vbit(), 1.0);
        w.proud = 0.75;
        let side = |w: &Wrap, s: &Shape| {
            let e = wrap(s, w).unwrap_err();
            assert_eq!(e.code, "mgr::rotary::does-not-fit");
            assert!(
                e.message
                    .contains("(the proud part is A = -135.000 to 135.000 deg)"),
                "{}",
                e.message
            );
            if e.message.contains("side of positive A") {
                "positive"
            } else {
                assert!(e.message.contains("side of negative A"), "{}", e.message);
                "negative"
            }
        };
        let mirrored = s.transform(&crate::geom::transform::Similarity {
            m: glam::DMat2::from_cols(DVec2::new(1.0, 0.0), DVec2::new(0.0, -1.0)),
            t: DVec2::ZERO,
        });
        assert_eq!(side(&w, &s), "positive");
        assert_eq!(side(&w, &mirrored), "negative");
        w.a_sense = ASense::StockCw;
        assert_eq!(side(&w, &s), "negative");
        assert_eq!(side(&w, &mirrored), "positive");
    }

    #[test]
    fn jobs_for_opposite_senses_of_a_do_not_join() {
        let s =
            Shape::from_elements([Element::segment(DVec2::new(0.0, 0.0), DVec2::new(3.0, 1.0))]);
        let mut tp = wrap(&s, &Wrap::new(10.0, vbit(), 1.0)).unwrap();
        let mut w = Wrap::new(10.0, vbit(), 1.0);
        w.a_sense = ASense::StockCw;
        let e = tp.append(wrap(&s, &w).unwrap()).unwrap_err();
        assert_eq!(e.code, "mgr::rotary::other-a-axis");
        assert!(
            e.message.contains("counter-clockwise (stock-ccw)")
                && e.message.contains("clockwise (stock-cw)"),
            "{}",
            e.message
        );
        assert_eq!(tp.blocks.len(), 1, "nothing joined");
    }

    #[test]
    fn a_column_layout_becomes_a_development_without_mirroring() {
        // Right (x) and up (y) on the column's face: up is along the axis, right is −A.
        let s = Shape::from_elements([
            Element::segment(DVec2::ZERO, DVec2::new(1.0, 0.0)),
            Element::segment(DVec2::ZERO, DVec2::new(0.0, 2.0)),
        ]);
        let d = from_column_layout(&s);
        let b = d.bounds();
        assert!(
            (b.lo.y + 1.0).abs() < 1e-12 && (b.hi.x - 2.0).abs() < 1e-12,
            "{b:?}"
        );
    }
}
