//! Drilling cycles G73 G81 G82 G83 G85 G89 in the XY plane, expanded into rapids and feeds as
//! LinuxCNC's interpreter expands them: the initial level kept from where the cycles began
//! (G98 returns to it, G99 to R), R Z Q sticky across the lines of one cycle, X Y R incremental in G91 (Z then
//! from R), L repeats. Pecks retract by 0.010 in (G73) or to R and back to 0.010 in above the
//! last depth (G83). Dwells take no time in a simulation.

use super::build::Motion;
use super::native::{Native, Point};
use super::sort::{Mode, Plane, Sorted};
use super::source::{Line, Problem};

/// The clearance after a peck, 0.010 in.
const PECK_CLEARANCE: f64 = 0.254;

impl Native {
    /// A cycle motion mode begins (from another mode): R, Z and Q are sticky only within one
    /// cycle, as in LinuxCNC.
    pub(super) fn cycle_started(&mut self, _m: Mode) {
        if self.cycle.initial.is_none() {
            self.cycle.initial = Some(self.pos);
        }
        self.cycle.fresh = true;
        self.cycle.r = None;
        self.cycle.z = None;
        self.cycle.q = None;
    }

    /// One cycle line: a hole (or L of them) at the line's X Y.
    pub(super) fn drill(&mut self, code: u16, s: &Sorted, line: &Line) -> Result<(), Problem> {
        let span = s
            .motion
            .map(|(_, w)| w.span())
            .or_else(|| s.values[..3].iter().flatten().next().map(|w| w.span()))
            .unwrap_or((0, line.text.len()));
        if self.plane != Plane::Xy {
            return Err(Problem::unsupported(
                span,
                "drilling cycles are read in the XY plane (G17) only".into(),
            )
            .with_help(super::sort::SUPPORTED));
        }
        let value = |l: u8| s.value(l).map(|w| w.value * self.unit);
        if let Some(v) = value(b'R') {
            self.cycle.r = Some(v);
        }
        if let Some(v) = value(b'Z') {
            self.cycle.z = Some(v);
        }
        if let Some(v) = value(b'Q') {
            self.cycle.q = Some(v);
        }
        let (Some(rv), Some(zv)) = (self.cycle.r, self.cycle.z) else {
            return Err(Problem::syntax(
                span,
                "a drilling cycle needs R and Z (given on this line or an earlier one)".into(),
                "where is R or Z?",
            ));
        };
        let peck = matches!(code, 730 | 830);
        let q = self.cycle.q.unwrap_or(0.0);
        if peck && q <= 0.0 {
            return Err(Problem::syntax(
                span,
                "a peck cycle needs a positive Q".into(),
                "peck by how much?",
            ));
        }
        let repeats = match s.value(b'L') {
            None => 1,
            Some(w) if w.value >= 0.0 && w.value.fract() == 0.0 && w.value <= 1e5 => {
                w.value as usize
            }
            Some(w) => {
                return Err(Problem::syntax(
                    w.span(),
                    "`{word}`: the repeats of a cycle are a whole number".into(),
                    "not a count",
                ))
            }
        };
        let off = self.offset();
        let here = self.pos;
        if here.z_from_start {
            return Err(Problem::unsupported(
                span,
                "a drilling cycle from a height not yet known".into(),
            )
            .with_help("give an absolute Z first (e.g. `G0 Z5`)"));
        }
        let (r, z) = if self.incremental {
            (here.p.z + rv, here.p.z + rv + zv)
        } else {
            (rv + off.z, zv + off.z)
        };
        let initial = self.cycle.initial.map_or(here.p.z, |p| p.p.z);
        let clear = if self.retract_initial {
            initial.max(r)
        } else {
            r
        };
        let mut level = here.p.z;
        if std::mem::take(&mut self.cycle.fresh) {
            level = initial;
            if level < r {
                self.rapid_z(r, span)?;
                level = r;
            }
        }
        for _ in 0..repeats {
            let mut at = self.pos;
            for a in 0..2 {
                if let Some(w) = s.values[a] {
                    let v = w.value * self.unit;
                    at.p[a] = if self.incremental {
                        at.p[a] + v
                    } else {
                        v + off[a]
                    };
                }
            }
            at.p.z = level;
            self.go(Motion::Rapid, at, span)?;
            self.rapid_z(r, span)?;
            if peck {
                let mut depth = r;
                loop {
                    let next = depth - q;
                    if next <= z {
                        break;
                    }
                    self.feed_z(next, span)?;
                    if code == 830 {
                        self.rapid_z(r, span)?;
                    }
                    self.rapid_z(next + PECK_CLEARANCE, span)?;
                    depth = next;
                }
            }
            self.feed_z(z, span)?;
            if matches!(code, 850 | 890) {
                self.feed_z(r, span)?;
            }
            self.rapid_z(clear, span)?;
            level = clear;
        }
        Ok(())
    }

    fn rapid_z(&mut self, z: f64, span: (usize, usize)) -> Result<(), Problem> {
        self.go_z(Motion::Rapid, z, span)
    }

    fn feed_z(&mut self, z: f64, span: (usize, usize)) -> Result<(), Problem> {
        self.go_z(Motion::Linear, z, span)
    }

    fn go_z(&mut self, m: Motion, z: f64, span: (usize, usize)) -> Result<(), Problem> {
        let mut to: Point = self.pos;
        to.p.z = z;
        to.z_from_start = false;
        self.go(m, to, span)
    }
}
