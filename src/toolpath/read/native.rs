//! The native reader: each line's words sorted (`sort`), then applied in LinuxCNC's order of
//! execution — feed, speed, tool, change, spindle, dwell, plane, units, offsets, distance
//! mode, retract mode, the non-modal codes (home, machine coordinates, offsets), motion, stop.

use glam::{DVec2, DVec3};

use super::build::{Builder, Motion, Pending, Read, Tools};
use super::sort::{sort, Mode, NonModal, Plane, Sorted};
use super::source::{lines, Line, Problem};
use super::words::{split, Word};
use crate::diag::Diagnostic;
use crate::toolpath::ir::Stock;

/// Read `text` (file `name`) natively.
pub fn read(name: &str, text: &str, tools: &Tools, stock: Stock) -> Result<Read, Diagnostic> {
    let mut r = Native::new(Builder::new(tools)?);
    let mut words = Vec::with_capacity(16);
    for line in lines(text) {
        match r.line(&line, &mut words) {
            Ok(true) => {}
            Ok(false) => break,
            Err(p) => return Err(p.at(name, &line)),
        }
    }
    Ok(r.b.finish(stock))
}

/// Whether a problem means the file needs LinuxCNC's interpreter (`--reader auto`).
pub fn needs_linuxcnc(d: &Diagnostic) -> bool {
    d.code == "mgr::gcode::unsupported"
}

/// A point whose z may be relative to the safe height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Point {
    pub p: DVec3,
    pub z_from_start: bool,
}

/// The state of a drilling cycle across lines.
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct CycleState {
    /// The initial level (z when the cycles began), for G98.
    pub initial: Option<Point>,
    /// Sticky values in mm as written: R, Z, Q, P.
    pub r: Option<f64>,
    pub z: Option<f64>,
    pub q: Option<f64>,
    /// The next hole is the first since the mode became this cycle.
    pub fresh: bool,
}

pub(super) struct Native {
    pub b: Builder,
    /// The tool point, in the IR's frame (the program's with no work offset).
    pub pos: Point,
    /// Millimetres per unit.
    pub unit: f64,
    pub incremental: bool,
    pub arc_incremental: bool,
    pub plane: Plane,
    pub mode: Option<Mode>,
    /// G54 … G59.3.
    pub systems: [DVec3; 9],
    pub system: usize,
    pub g92: DVec3,
    pub g92_on: bool,
    /// G28 and G30 positions.
    pub homes: [Point; 2],
    pub retract_initial: bool,
    pub cycle: CycleState,
    pub line: u32,
}

impl Native {
    fn new(b: Builder) -> Native {
        let home = Point {
            p: DVec3::ZERO,
            z_from_start: true,
        };
        Native {
            b,
            pos: home,
            unit: 1.0,
            incremental: false,
            arc_incremental: true,
            plane: Plane::Xy,
            mode: None,
            systems: [DVec3::ZERO; 9],
            system: 0,
            g92: DVec3::ZERO,
            g92_on: false,
            homes: [home; 2],
            // LinuxCNC's standalone interpreter starts in G99.
            retract_initial: false,
            cycle: CycleState::default(),
            line: 0,
        }
    }

    /// The work offset in force.
    pub fn offset(&self) -> DVec3 {
        self.systems[self.system] + if self.g92_on { self.g92 } else { DVec3::ZERO }
    }

    /// The target of a move: the axis words in the distance mode, through the work offset.
    pub fn target(&self, s: &Sorted, machine: bool) -> Point {
        let off = if machine { DVec3::ZERO } else { self.offset() };
        let mut to = self.pos;
        for k in 0..3 {
            if let Some(w) = s.values[k] {
                let v = w.value * self.unit;
                if self.incremental && !machine {
                    to.p[k] += v;
                } else {
                    to.p[k] = v + off[k];
                    if k == 2 {
                        to.z_from_start = false;
                    }
                }
            }
        }
        to
    }

    /// Move to `to`.
    pub fn go(&mut self, kind: Motion, to: Point, span: (usize, usize)) -> Result<(), Problem> {
        let pending = Pending {
            kind,
            to: to.p,
            z_from_start: to.z_from_start,
            center: DVec2::ZERO,
            line: self.line,
        };
        self.b.push(self.pos.p, pending, span)?;
        self.pos = to;
        Ok(())
    }

    /// Read one line; `false` when the program has ended.
    fn line(&mut self, line: &Line, words: &mut Vec<Word>) -> Result<bool, Problem> {
        let lex = split(line, words);
        if words.is_empty() {
            return lex.map(|()| true);
        }
        let s = sort(words, line.text)?;
        lex?;
        self.line = line.number as u32;
        self.apply(&s, line)?;
        Ok(!s.end)
    }

    fn apply(&mut self, s: &Sorted, line: &Line) -> Result<(), Problem> {
        // Units first, so that F and the coordinates of this line are in its units.
        if let Some(u) = s.units {
            self.unit = u;
        }
        if let Some(w) = s.value(b'F') {
            if w.value < 0.0 {
                return Err(Problem::syntax(
                    w.span(),
                    "a feed rate cannot be negative: `{word}`".into(),
                    "negative feed",
                ));
            }
            self.b.feed = Some(w.value * self.unit);
        }
        if let Some(w) = s.value(b'S') {
            if w.value < 0.0 {
                return Err(Problem::syntax(
                    w.span(),
                    "a spindle speed cannot be negative: `{word}`".into(),
                    "negative speed",
                ));
            }
            self.b.spindle = Some(w.value);
        }
        if let Some(w) = s.value(b'T') {
            if w.value < 0.0 || w.value.fract() != 0.0 || w.value > u32::MAX as f64 {
                return Err(Problem::syntax(
                    w.span(),
                    "a tool number is a whole number: `{word}`".into(),
                    "not a tool number",
                ));
            }
            self.b.select(w.value as u32, w.span())?;
        }
        if let Some(w) = s.change {
            self.b.change(line.number, w.span())?;
        }
        if let Some(p) = s.plane {
            self.plane = p;
        }
        if let Some(k) = s.coordinate_system {
            self.system = k;
        }
        if let Some(inc) = s.distance {
            self.incremental = inc;
        }
        if let Some(inc) = s.arc_incremental {
            self.arc_incremental = inc;
        }
        if let Some(g98) = s.retract_initial {
            self.retract_initial = g98;
        }
        if s.cancel_motion.is_some() {
            self.mode = None;
            self.cycle.initial = None;
        }
        if let Some((m, _)) = s.motion {
            if !matches!(m, Mode::Cycle(_)) {
                self.cycle.initial = None;
            }
            if self.mode != Some(m) && matches!(m, Mode::Cycle(_)) {
                self.cycle_started(m);
            }
            self.mode = Some(m);
        }
        let axes_used_by_non_modal = match s.non_modal {
            Some((nm, w)) => self.non_modal(nm, w, s)?,
            None => false,
        };
        let has_arc_words = [b'I', b'J', b'K', b'R']
            .iter()
            .any(|&l| s.value(l).is_some())
            && !matches!(self.mode, Some(Mode::Cycle(_)));
        if (s.has_axes() || has_arc_words) && !axes_used_by_non_modal {
            let Some(m) = self.mode else {
                let w = s.values[..7].iter().flatten().next();
                let span = w.map_or((0, line.text.len()), Word::span);
                return Err(Problem::syntax(
                    span,
                    "coordinates with no motion mode in force: `{word}`".into(),
                    "move how?",
                )
                .with_help("start the move with G0, G1, G2 or G3"));
            };
            match m {
                Mode::Move(m) => self.motion(line, m, s)?,
                Mode::Cycle(code) => self.drill(code, s, line)?,
            }
        }
        Ok(())
    }

    /// A non-modal code; `true` when it used the line's axis words.
    fn non_modal(&mut self, nm: NonModal, w: Word, s: &Sorted) -> Result<bool, Problem> {
        let span = w.span();
        match nm {
            NonModal::Dwell => {
                if s.value(b'P').is_none() {
                    return Err(Problem::syntax(
                        span,
                        "a dwell `{word}` needs its time as P".into(),
                        "no P",
                    ));
                }
                Ok(false)
            }
            NonModal::SetOffset => {
                let l = s.value(b'L').map(|w| w.value);
                let p = s.value(b'P').map_or(0.0, |w| w.value);
                let system = if p == 0.0 {
                    Some(self.system)
                } else if p.fract() == 0.0 && (1.0..=9.0).contains(&p) {
                    Some(p as usize - 1)
                } else {
                    None
                };
                let (Some(k), Some(l @ (2.0 | 20.0))) = (system, l) else {
                    return Err(Problem::unsupported(
                        span,
                        "`{word}` is read with L2 or L20 and P0 to P9 (work offsets) only".into(),
                    )
                    .with_help(super::sort::SUPPORTED));
                };
                for a in 0..3 {
                    if let Some(v) = s.values[a] {
                        let v = v.value * self.unit;
                        if l == 2.0 {
                            self.systems[k][a] = v;
                        } else {
                            self.known(a, span)?;
                            let g92 = if self.g92_on { self.g92[a] } else { 0.0 };
                            self.systems[k][a] = self.pos.p[a] - v - g92;
                        }
                    }
                }
                Ok(true)
            }
            NonModal::Home(k) => {
                // Through the point the axes name, then home on those axes (all when none).
                let via = self.target(s, false);
                self.go(Motion::Rapid, via, span)?;
                let home = self.homes[k];
                let mut to = self.pos;
                let all = !s.has_axes();
                for a in 0..3 {
                    if all || s.values[a].is_some() {
                        to.p[a] = home.p[a];
                        if a == 2 {
                            to.z_from_start = home.z_from_start;
                        }
                    }
                }
                self.go(Motion::Rapid, to, span)?;
                Ok(true)
            }
            NonModal::SetHome(k) => {
                self.homes[k] = self.pos;
                Ok(true)
            }
            NonModal::Machine => {
                let Some(Mode::Move(m @ (Motion::Rapid | Motion::Linear))) =
                    s.motion.map(|(m, _)| m).or(self.mode)
                else {
                    return Err(Problem::syntax(
                        span,
                        "`{word}` moves in machine coordinates with G0 or G1 only".into(),
                        "with G0 or G1",
                    ));
                };
                let to = self.target(s, true);
                self.go(m, to, span)?;
                Ok(true)
            }
            NonModal::Offset(code) => {
                match code {
                    920 => {
                        let base = self.systems[self.system];
                        for a in 0..3 {
                            if let Some(v) = s.values[a] {
                                self.known(a, span)?;
                                self.g92[a] = self.pos.p[a] - base[a] - v.value * self.unit;
                            }
                        }
                        self.g92_on = true;
                    }
                    921 => {
                        self.g92 = DVec3::ZERO;
                        self.g92_on = false;
                    }
                    922 => self.g92_on = false,
                    _ => self.g92_on = true,
                }
                Ok(true)
            }
        }
    }

    /// A problem when axis `a` of the position is still relative to the unknown safe height.
    fn known(&self, a: usize, span: (usize, usize)) -> Result<(), Problem> {
        if a == 2 && self.pos.z_from_start {
            return Err(Problem::unsupported(
                span,
                "`{word}` sets an offset from the current Z before any Z was given".into(),
            )
            .with_help("give an absolute Z first (e.g. `G0 Z5`)"));
        }
        Ok(())
    }

    /// A move in the motion mode.
    fn motion(&mut self, line: &Line, m: Motion, s: &Sorted) -> Result<(), Problem> {
        let arc = matches!(m, Motion::Cw | Motion::Ccw);
        let arc_words = [b'I', b'J', b'K', b'R'];
        if !arc {
            if let Some(w) = arc_words.iter().filter_map(|&l| s.value(l)).next() {
                return Err(Problem::syntax(
                    w.span(),
                    "`{word}` belongs to an arc, but the motion is G0 or G1".into(),
                    "no arc here",
                ));
            }
        }
        let to = self.target(s, false);
        let first = s.values[..7]
            .iter()
            .flatten()
            .next()
            .map_or((0, line.text.len()), Word::span);
        if !arc {
            return self.go(m, to, first);
        }
        super::arcs::arc(self, line, m == Motion::Ccw, to, s, first)
    }
}
