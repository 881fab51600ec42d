//! The toolpath both readers build: moves grouped into blocks by tool change, heights that
//! are only known relative to the safe height resolved at the end, the source line of every
//! move kept beside it. Arcs outside the XY plane become chords here.

use glam::{DVec2, DVec3};

use super::source::Problem;
use crate::toolpath::ir::{Block, Move, Stock, Tool, Toolpath};

/// Height of the rapids when the file gives none (mm).
pub const DEFAULT_SAFE_Z: f64 = 5.0;

/// Largest distance of a chord from the arc it replaces (mm), for arcs in G18 and G19.
pub const CHORD_SAGITTA: f64 = 1e-3;

/// The tools a file may use: by number, and one for every number not listed (`*=...`).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Tools {
    pub listed: Vec<(u32, Tool)>,
    pub others: Option<Tool>,
}

impl Tools {
    pub fn of(listed: &[(u32, Tool)]) -> Tools {
        Tools {
            listed: listed.to_vec(),
            others: None,
        }
    }

    /// The tool numbered `n`, if there is one.
    pub fn get(&self, n: u32) -> Option<&Tool> {
        self.listed
            .iter()
            .find(|(m, _)| *m == n)
            .map(|(_, t)| t)
            .or(self.others.as_ref())
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Motion {
    Rapid,
    Linear,
    Cw,
    Ccw,
}

/// A move whose z may still be relative to the safe height (not known until the end).
#[derive(Debug, Clone, Copy)]
pub struct Pending {
    pub kind: Motion,
    pub to: DVec3,
    pub z_from_start: bool,
    pub center: DVec2,
    /// The source line (or canonical call) it came from.
    pub line: u32,
}

struct OpenBlock {
    /// Index into `Builder::used`.
    tool: usize,
    line: usize,
    moves: Vec<Pending>,
}

/// What a reader gives: the toolpath and the line each move came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Read {
    pub toolpath: Toolpath,
    /// Per block, per move: the source line (for the `linuxcnc` reader: the canonical call).
    pub lines: Vec<Vec<u32>>,
}

/// Collects moves into blocks.
pub struct Builder {
    tools: Tools,
    /// Tools used so far, by number, in order of first use (defined ones first).
    used: Vec<(u32, Tool)>,
    seen_feed: Vec<Option<f64>>,
    seen_plunge: Vec<Option<f64>>,
    seen_spindle: Vec<Option<f64>>,
    current: Option<OpenBlock>,
    done: Vec<OpenBlock>,
    /// Rapids before any tool.
    leading: Vec<Pending>,
    /// The tool selected by `T` (0: none).
    pub selected: Option<u32>,
    pub feed: Option<f64>,
    pub spindle: Option<f64>,
}

impl Builder {
    pub fn new(tools: &Tools) -> Result<Builder, crate::diag::Diagnostic> {
        let listed = &tools.listed;
        for (k, (n, _)) in listed.iter().enumerate() {
            if listed[..k].iter().any(|(m, _)| m == n) {
                return Err(crate::diag::Diagnostic::error(
                    "mgr::gcode::duplicate-tool",
                    format!("tool {n} is defined twice"),
                )
                .with_help("give each tool its own number"));
            }
        }
        let n = listed.len();
        Ok(Builder {
            tools: tools.clone(),
            used: listed.clone(),
            seen_feed: vec![None; n],
            seen_plunge: vec![None; n],
            seen_spindle: vec![None; n],
            current: None,
            done: Vec::new(),
            leading: Vec::new(),
            selected: None,
            feed: None,
            spindle: None,
        })
    }

    /// Index of tool `n` among the used ones, adding it from `*=` when it is not listed.
    fn index_of(&mut self, n: u32) -> Option<usize> {
        if let Some(k) = self.used.iter().position(|(m, _)| *m == n) {
            return Some(k);
        }
        let t = self.tools.get(n)?.clone();
        self.used.push((n, t));
        self.seen_feed.push(None);
        self.seen_plunge.push(None);
        self.seen_spindle.push(None);
        Some(self.used.len() - 1)
    }

    /// Whether tool `n` can be used.
    pub fn has_tool(&self, n: u32) -> bool {
        self.tools.get(n).is_some()
    }

    /// The tools the specs list, as `T<n>`, for messages about a tool that is not there.
    fn defined_tools(&self) -> Vec<String> {
        self.tools
            .listed
            .iter()
            .map(|(m, _)| format!("T{m}"))
            .collect()
    }

    /// `T n`: select a tool (0 unloads on the next change). A problem when it is not defined.
    pub fn select(&mut self, n: u32, span: (usize, usize)) -> Result<(), Problem> {
        if n != 0 && !self.has_tool(n) {
            let defined = self.defined_tools();
            let how = format!("define this one as `{n}=KIND:DIAMETER` (e.g. `{n}=flat:2`), or every tool not listed as `*=KIND:DIAMETER`");
            let help = if defined.is_empty() {
                format!("no tools are defined: {how}")
            } else {
                format!("the tools defined are {}; {how}", defined.join(", "))
            };
            return Err(Problem::new(
                "mgr::gcode::unknown-tool",
                span,
                format!("tool {n} is not defined"),
                "unknown tool",
            )
            .with_help(help));
        }
        self.selected = Some(n);
        Ok(())
    }

    /// The tool a change or a cut takes: the selected one, or the only one defined.
    fn chosen(&mut self) -> Option<Option<usize>> {
        match self.selected {
            Some(0) => Some(None),
            Some(n) => self.index_of(n).map(Some),
            None if self.tools.listed.len() == 1 => Some(Some(0)),
            // No T word, and only `*=`: that tool, as T0.
            None if self.tools.listed.is_empty() && self.tools.others.is_some() => {
                self.index_of(0).map(Some)
            }
            None => None,
        }
    }

    /// `M6`: the selected tool goes in (`T0`: the spindle is emptied).
    pub fn change(&mut self, line: usize, span: (usize, usize)) -> Result<(), Problem> {
        match self.chosen() {
            Some(Some(t)) => {
                self.start_block(t, line);
                Ok(())
            }
            Some(None) => {
                if let Some(b) = self.current.take() {
                    self.done.push(b);
                }
                Ok(())
            }
            None => Err(Problem::new(
                "mgr::gcode::no-tool",
                span,
                "a tool change with no tool selected".into(),
                "which tool?",
            )
            .with_help("select the tool with a T word first, e.g. `T1 M6`")),
        }
    }

    fn start_block(&mut self, tool: usize, line: usize) {
        if let Some(b) = self.current.take() {
            self.done.push(b);
        }
        let mut moves = std::mem::take(&mut self.leading);
        moves.reserve(64);
        self.current = Some(OpenBlock { tool, line, moves });
    }

    /// The block a cutting move goes in: the current one, or one for the selected tool or the
    /// only tool there is.
    fn cutting_block(&mut self, line: usize, span: (usize, usize)) -> Result<usize, Problem> {
        if let Some(b) = &self.current {
            return Ok(b.tool);
        }
        if let Some(Some(t)) = self.chosen() {
            self.start_block(t, line);
            return Ok(t);
        }
        let defined = self.defined_tools();
        let (msg, help) = if self.selected == Some(0) {
            (
                "a cutting move with no tool in the spindle (after `T0 M6`)".to_string(),
                "load a tool first, e.g. `T1 M6`".to_string(),
            )
        } else if defined.is_empty() {
            (
                "a cutting move, and no tool is defined".to_string(),
                "define the tool as `N=KIND:DIAMETER`, e.g. `1=flat:2`".to_string(),
            )
        } else {
            (
                format!(
                    "a cutting move before any tool is chosen, with {} tools defined",
                    defined.len()
                ),
                format!(
                    "choose one with a T word (the tools defined are {}), or define only the tool this file uses",
                    defined.join(", ")
                ),
            )
        };
        Err(Problem::new("mgr::gcode::no-tool", span, msg, "with which tool?").with_help(help))
    }

    /// Add a move from `from`; `span` is the word a cutting move without a tool points at.
    pub fn push(
        &mut self,
        from: DVec3,
        pending: Pending,
        span: (usize, usize),
    ) -> Result<(), Problem> {
        let m = pending.kind;
        if m == Motion::Rapid && self.current.is_none() {
            self.leading.push(pending);
            return Ok(());
        }
        if m != Motion::Rapid {
            let t = self.cutting_block(pending.line as usize, span)?;
            let plunge = m == Motion::Linear && crate::toolpath::ir::is_plunge(from, pending.to);
            let slot = if plunge {
                &mut self.seen_plunge[t]
            } else {
                &mut self.seen_feed[t]
            };
            if slot.is_none() {
                *slot = self.feed;
            }
            if self.seen_spindle[t].is_none() {
                self.seen_spindle[t] = self.spindle;
            }
        }
        if let Some(b) = &mut self.current {
            b.moves.push(pending);
        }
        Ok(())
    }

    /// An arc about `center` (absolute, in the plane of axes `a`, `b`, with `n` the third) as
    /// chords no further than [`CHORD_SAGITTA`] from it; `turns` whole extra turns.
    #[allow(clippy::too_many_arguments)]
    pub fn push_arc_chords(
        &mut self,
        from: DVec3,
        to: DVec3,
        center: DVec2,
        axes: [usize; 3],
        ccw: bool,
        turns: u32,
        template: Pending,
        span: (usize, usize),
    ) -> Result<(), Problem> {
        let [a, b, n] = axes;
        let p0 = DVec2::new(from[a], from[b]) - center;
        let p1 = DVec2::new(to[a], to[b]) - center;
        let r = p0.length();
        let tau = std::f64::consts::TAU;
        let (t0, t1) = (p0.y.atan2(p0.x), p1.y.atan2(p1.x));
        let mut sweep = if ccw { t1 - t0 } else { t0 - t1 }.rem_euclid(tau);
        if sweep < 1e-12 {
            sweep = tau;
        }
        sweep += tau * f64::from(turns);
        let step = if r > CHORD_SAGITTA {
            2.0 * (1.0 - CHORD_SAGITTA / r).acos()
        } else {
            sweep
        };
        let pieces = ((sweep / step).ceil() as usize).clamp(1, 1_000_000);
        let dir = if ccw { 1.0 } else { -1.0 };
        let mut at = from;
        for k in 1..=pieces {
            let f = k as f64 / pieces as f64;
            let p = if k == pieces {
                to
            } else {
                let th = t0 + dir * sweep * f;
                let mut p = DVec3::ZERO;
                p[a] = center.x + r * th.cos();
                p[b] = center.y + r * th.sin();
                p[n] = from[n] + (to[n] - from[n]) * f;
                p
            };
            self.push(
                at,
                Pending {
                    kind: Motion::Linear,
                    to: p,
                    ..template
                },
                span,
            )?;
            at = p;
        }
        Ok(())
    }

    /// The toolpath: heights resolved against the safe height (the highest rapid of known
    /// height), moves that go nowhere dropped.
    pub fn finish(mut self, stock: Stock) -> Read {
        if let Some(b) = self.current.take() {
            self.done.push(b);
        }
        if self.done.is_empty() && !self.leading.is_empty() && self.used.len() == 1 {
            self.done.push(OpenBlock {
                tool: 0,
                line: 1,
                moves: std::mem::take(&mut self.leading),
            });
        }
        let mut safe_z = f64::NEG_INFINITY;
        for b in &self.done {
            for m in &b.moves {
                if m.kind == Motion::Rapid && !m.z_from_start {
                    safe_z = safe_z.max(m.to.z);
                }
            }
        }
        if !safe_z.is_finite() {
            safe_z = DEFAULT_SAFE_Z;
        }
        let mut tools: Vec<Tool> = self.used.iter().map(|(_, t)| t.clone()).collect();
        for (k, t) in tools.iter_mut().enumerate() {
            if let Some(f) = self.seen_feed[k].filter(|&f| f > 0.0) {
                t.feed = f;
            }
            if let Some(f) = self.seen_plunge[k].filter(|&f| f > 0.0) {
                t.plunge = f;
            }
            if let Some(s) = self.seen_spindle[k].filter(|&s| s > 0.0) {
                t.spindle = s;
            }
        }
        // Resolve heights relative to the start, and drop straight moves that go nowhere.
        let mut at = DVec3::new(0.0, 0.0, safe_z);
        let mut blocks = Vec::new();
        let mut lines = Vec::new();
        for b in self.done {
            let mut moves = Vec::with_capacity(b.moves.len());
            let mut from = Vec::with_capacity(b.moves.len());
            for m in &b.moves {
                let mut to = m.to;
                if m.z_from_start {
                    to.z += safe_z;
                }
                let mv = match m.kind {
                    Motion::Rapid | Motion::Linear if to == at => continue,
                    Motion::Rapid => Move::Rapid(to),
                    Motion::Linear => Move::Linear(to),
                    Motion::Cw | Motion::Ccw => Move::Arc {
                        to,
                        center: m.center,
                        ccw: m.kind == Motion::Ccw,
                    },
                };
                moves.push(mv);
                from.push(m.line);
                at = to;
            }
            if moves.is_empty() {
                continue;
            }
            let number = self.used[b.tool].0;
            blocks.push(Block {
                phase: blocks.len() as u32 + 1,
                phase_name: format!("T{number}: {}", tools[b.tool].describe()),
                rule: format!("G-code from line {}", b.line),
                tool: b.tool,
                moves,
            });
            lines.push(from);
        }
        Read {
            toolpath: Toolpath {
                stock,
                tools,
                safe_z,
                blocks,
                sheets: Vec::new(),
            },
            lines,
        }
    }
}
