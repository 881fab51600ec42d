//! Rotary (4th-axis) toolpaths: a layout carved round a column turned on an A axis (thesis §4.1,
//! the six-fold grid wrapped round the engaged column of the Tomb of Mama Hatun, and §5's CNC
//! milling).
//!
//! # The machine and its coordinates
//!
//! The column lies along the machine's X axis, held by a rotary A axis that turns about X. The
//! work coordinates have their origin on the rotary axis (Y = 0, Z = 0) at the column's end
//! face; the tool points down −Z at the axis, so it always stands on the surface normal.
//!
//! A layout is drawn in the column's *development* (the paper of §4.1 unrolled, an isometry):
//! `x` along the column's axis, `y` round its circumference as arc length on the surface of
//! radius R, so `y = R·θ`. A point at depth `d` below the surface is cut at
//!
//! - X = x,
//! - A = ±θ in degrees = ±y / R · 180/π (the sign is the machine's: below),
//! - Z = R − d (radially: depths are measured along the normal, towards the axis).
//!
//! Which way A turns decides whether the carving reads the right way round, and machines differ,
//! so the job is written for one of two senses ([`ASense`]):
//!
//! - [`ASense::StockCcw`] (the default): positive A turns the *stock* counter-clockwise seen
//!   from the +X end (right-handedly about +X, carrying +Y towards +Z): A = +y / R.
//! - [`ASense::StockCw`]: positive A turns the stock clockwise seen from +X: A = −y / R.
//!   RS274NGC words its convention for the tool: positive A is counter-clockwise seen from +X
//!   for the tool relative to the work, so a machine that keeps to it by turning the stock
//!   turns the stock clockwise, and is of this sense.
//!
//! Which one a machine is, jogging A a little in the positive direction shows (`carve_column`'s
//! `a_axis:` names them "stock-ccw" and "stock-cw").
//!
//! Either way the same point of the stone comes under the tool for a point of the layout, so
//! the layout reads the right way round seen from outside the column on the machine it was
//! written for, and mirrored on a machine of the other sense. Only the sign of A differs
//! between the two jobs: X, Z, the inverse-time feeds (which depend on |ΔA|), the fit to the
//! column (the proud part is centred on A = 0) and the [`development`] (the layout again) are
//! the same; the `does-not-fit` message names the side of the wall by the sign of A the job
//! uses. The G-code's header says which sense it assumes.
//!
//! This module is the job and its writer; the job is planned from a layout by
//! `crate::making::rotary` (lines, arcs, passes and the fit to the column).
//!
//! # Feed
//!
//! In units-per-minute mode (`G94`) LinuxCNC applies F to the XYZ length of a move and lets A
//! follow, so a move round the column (A alone) would be fed in degrees per minute and a mixed
//! move too fast or too slow. Cutting moves are therefore written in inverse time (`G93`): each
//! `G1` carries `F` = 1 / minutes, the minutes being the length of the tool tip's path relative
//! to the stone (a helix at the radius it cuts at, [`tip_length`]) over the tool's feed (its
//! plunge rate for a plunge): [`inverse_time`]. Rapids ignore F; `G94` is set back at the end.
//! GRBL's standard build has no A axis: the `grbl` dialect is refused
//! (`mgr::rotary::no-a-axis`).
//!
//! # Diagnostics
//!
//! - `mgr::rotary::does-not-fit`: the layout is wider round the column than its circumference
//!   (than the part standing proud of the wall for an engaged column, centred on A = 0), or
//!   reaches past its ends; the message says by how much, in mm and degrees.
//! - `mgr::rotary::too-deep`: past the tool's flutes or the column's axis.
//! - `mgr::rotary::bad-parameter`: a radius, length, depth, step, clearance, proud fraction or
//!   feed that is not a positive number, or a layout whose coordinates are not finite.
//! - `mgr::rotary::other-column`: joining jobs made for different columns.
//! - `mgr::rotary::other-a-axis`: joining jobs made for machines whose A axes turn opposite
//!   ways.
//! - `mgr::rotary::no-a-axis`: the `grbl` dialect.

use std::fmt::Write;

use super::gcode::{comment, push_num, Dialect};
use super::ir::Tool;
use crate::diag::Diagnostic;

/// The largest distance along the surface between an arc of the layout and the straight (X, A)
/// pieces cut for it, in mm.
pub const CHORD_TOLERANCE: f64 = 0.005;

/// Clearance of the rapids above the surface when none is given, in mm.
pub const DEFAULT_SAFE: f64 = 5.0;

/// Which way positive A turns the stock, seen from the +X end of the column: see the module
/// docs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ASense {
    /// Counter-clockwise (right-handedly about +X, carrying +Y towards +Z): A = y / R.
    #[default]
    StockCcw,
    /// Clockwise (RS274NGC's positive A for the tool relative to a turning stock): A = −y / R.
    StockCw,
}

impl ASense {
    /// Both senses, the default first.
    pub const ALL: [ASense; 2] = [ASense::StockCcw, ASense::StockCw];

    /// The name a program gives it: "stock-ccw" or "stock-cw".
    pub fn name(self) -> &'static str {
        match self {
            ASense::StockCcw => "stock-ccw",
            ASense::StockCw => "stock-cw",
        }
    }

    /// The sense of a name, if it is one of [`ASense::name`]'s.
    pub fn parse(name: &str) -> Option<ASense> {
        ASense::ALL.into_iter().find(|s| s.name() == name)
    }

    /// Which way the stock turns for positive A, seen from +X.
    pub fn turn(self) -> &'static str {
        match self {
            ASense::StockCcw => "counter-clockwise",
            ASense::StockCw => "clockwise",
        }
    }

    /// 1 or −1: A = sign · y / R.
    pub fn sign(self) -> f64 {
        match self {
            ASense::StockCcw => 1.0,
            ASense::StockCw => -1.0,
        }
    }

    /// A in degrees for the arc length `y` round a column of radius `r`.
    pub fn a_of(self, y: f64, r: f64) -> f64 {
        self.sign() * (y / r).to_degrees()
    }

    /// The arc length round a column of radius `r` at A = `a` degrees: the inverse of
    /// [`ASense::a_of`] (exactly: only a sign differs between the senses).
    pub fn y_of(self, a: f64, r: f64) -> f64 {
        self.sign() * (a.to_radians() * r)
    }

    /// The sign of A on the side of the layout's negative y (`lo`) or positive y.
    pub(crate) fn side(self, lo: bool) -> &'static str {
        match (self, lo) {
            (ASense::StockCcw, true) | (ASense::StockCw, false) => "negative",
            _ => "positive",
        }
    }
}

/// Machine coordinates of a rotary move's end: `x` and `z` in mm, `a` in degrees.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Axes {
    pub x: f64,
    pub a: f64,
    pub z: f64,
}

impl Axes {
    pub fn new(x: f64, a: f64, z: f64) -> Axes {
        Axes { x, a, z }
    }
}

/// One motion of a rotary job.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RotaryMove {
    /// At rapid speed: only at the safe radius, or radially up to it.
    Rapid(Axes),
    /// A straight move in (X, A, Z) at the tool's feed — its plunge rate when only Z goes down.
    Feed(Axes),
}

impl RotaryMove {
    pub fn end(&self) -> Axes {
        match *self {
            RotaryMove::Rapid(p) | RotaryMove::Feed(p) => p,
        }
    }
}

/// The column being carved: a cylinder of `radius` about the machine's X axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Column {
    pub radius: f64,
    /// Length along X from the end face at X = 0, when known; else the stock is taken to be
    /// wherever the layout is.
    pub length: Option<f64>,
    /// The fraction of the circumference standing proud of the wall (1: free-standing), centred
    /// on A = 0.
    pub proud: f64,
}

impl Column {
    pub fn describe(&self) -> String {
        let mut s = format!("column of radius {} mm", num(self.radius));
        match self.length {
            Some(l) => {
                let _ = write!(s, ", {} mm long along X from X = 0", num(l));
            }
            None => s.push_str(", its length along X not given"),
        }
        if self.proud < 1.0 {
            let _ = write!(
                s,
                ", engaged: {} of its circumference ({} deg) stands proud of the wall, centred on A = 0",
                num(self.proud),
                num(360.0 * self.proud)
            );
        }
        s
    }
}

/// Short decimal for comments: up to four decimals, no trailing zeros.
pub(crate) fn num(x: f64) -> String {
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// Moves made with one tool for one carving rule.
#[derive(Debug, Clone, PartialEq)]
pub struct RotaryBlock {
    /// What made the moves, e.g. "engrave on the lines, depth 1 mm".
    pub rule: String,
    /// Index into `RotaryToolpath::tools`.
    pub tool: usize,
    pub moves: Vec<RotaryMove>,
}

/// A whole rotary job: the column, the tools, and the blocks in cut order.
#[derive(Debug, Clone, PartialEq)]
pub struct RotaryToolpath {
    pub column: Column,
    pub tools: Vec<Tool>,
    /// The radius of every rapid move across the work (R + clearance).
    pub safe_z: f64,
    /// Which way positive A turns the stock on the machine the job is for.
    pub a_sense: ASense,
    pub blocks: Vec<RotaryBlock>,
}

impl RotaryToolpath {
    /// Number of moves in all blocks.
    pub fn move_count(&self) -> usize {
        self.blocks.iter().map(|b| b.moves.len()).sum()
    }

    /// The blocks of `other` after these, on the same column (its tools joined to these). The
    /// safe radius is the larger of the two.
    pub fn append(&mut self, other: RotaryToolpath) -> Result<(), Diagnostic> {
        let (a, b) = (&self.column, &other.column);
        if a.radius != b.radius || a.proud != b.proud {
            return Err(Diagnostic::error(
                "mgr::rotary::other-column",
                format!(
                    "these jobs are for different columns: a {} and a {}",
                    a.describe(),
                    b.describe()
                ),
            ));
        }
        if self.a_sense != other.a_sense {
            return Err(Diagnostic::error(
                "mgr::rotary::other-a-axis",
                format!(
                    "these jobs are for machines whose A axes turn opposite ways: positive A turns the stock {} ({}) for one and {} ({}) for the other",
                    self.a_sense.turn(),
                    self.a_sense.name(),
                    other.a_sense.turn(),
                    other.a_sense.name()
                ),
            )
            .with_help("make both jobs for the same sense of the A axis"));
        }
        self.column.length = match (a.length, b.length) {
            (Some(x), Some(y)) => Some(x.max(y)),
            (x, y) => x.or(y),
        };
        let safe_z = self.safe_z.max(other.safe_z);
        raise(&mut self.blocks, self.safe_z, safe_z);
        self.safe_z = safe_z;
        let mut blocks = other.blocks;
        raise(&mut blocks, other.safe_z, safe_z);
        for mut block in blocks {
            let tool = &other.tools[block.tool];
            block.tool = match self.tools.iter().position(|t| t == tool) {
                Some(i) => i,
                None => {
                    self.tools.push(tool.clone());
                    self.tools.len() - 1
                }
            };
            self.blocks.push(block);
        }
        Ok(())
    }
}

/// Rapids at the safe radius `from` moved out to `to`.
fn raise(blocks: &mut [RotaryBlock], from: f64, to: f64) {
    for b in blocks {
        for m in &mut b.moves {
            if let RotaryMove::Rapid(p) = m {
                if p.z == from {
                    p.z = to;
                }
            }
        }
    }
}

/// The length of the tool tip's path relative to the stone for a straight move in (X, A, Z)
/// from `a` to `b`: a helix when Z stays, a radial line when only Z changes, and in general the
/// integral of √(dx² + dz² + (z·dθ)²) over the move (Simpson's rule; exact for the first two).
pub fn tip_length(a: Axes, b: Axes) -> f64 {
    let (dx, dz, dt) = (b.x - a.x, b.z - a.z, (b.a - a.a).to_radians());
    let speed = |t: f64| {
        let z = a.z + dz * t;
        (dx * dx + dz * dz + z * z * dt * dt).sqrt()
    };
    if dz == 0.0 || dt == 0.0 {
        return speed(0.0);
    }
    let n = 32;
    let h = 1.0 / n as f64;
    let mut s = speed(0.0) + speed(1.0);
    for k in 1..n {
        s += speed(k as f64 * h) * if k % 2 == 1 { 4.0 } else { 2.0 };
    }
    s * h / 3.0
}

/// The F word of a `G1` in inverse time (`G93`): 1 / minutes, the minutes being the tip's path
/// ([`tip_length`]) at `rate` mm/min.
pub fn inverse_time(a: Axes, b: Axes, rate: f64) -> f64 {
    rate / tip_length(a, b)
}

/// Whether a feed from `a` to `b` is a plunge (straight down, towards the axis).
pub fn is_plunge(a: Axes, b: Axes) -> bool {
    b.z < a.z && b.x == a.x && b.a == a.a
}

/// An inverse-time F: at least four decimals and six significant digits (a long move at a slow
/// feed takes minutes, so F is small).
fn push_inverse(out: &mut String, f: f64) {
    let digits = (5 - f.abs().log10().floor() as i64).clamp(4, 12) as usize;
    let _ = write!(out, "{f:.digits$}");
}

fn push_axes(out: &mut String, p: Axes) {
    out.push_str(" X");
    push_num(out, p.x);
    out.push_str(" A");
    push_num(out, p.a);
    out.push_str(" Z");
    push_num(out, p.z);
}

fn header(out: &mut String, tp: &RotaryToolpath) {
    comment(out, "mgr rotary toolpath, dialect linuxcnc");
    comment(out, &format!("stock: {}", tp.column.describe()));
    comment(
        out,
        &format!(
            "A turns about X; A = {}y/R in degrees, y the layout's arc length round the column and R = {} mm",
            if tp.a_sense == ASense::StockCw { "-" } else { "" },
            num(tp.column.radius)
        ),
    );
    comment(
        out,
        "origin on the rotary axis at the column's end: X = x along the axis, Y = 0, Z = R - depth radially",
    );
    comment(
        out,
        &format!(
            "the layout reads unmirrored when positive A turns the stock {} seen from +X",
            tp.a_sense.turn()
        ),
    );
    for (i, t) in tp.tools.iter().enumerate() {
        comment(
            out,
            &format!(
                "tool {}: {}",
                super::ir::tool_number(&tp.tools, i),
                t.describe()
            ),
        );
    }
    comment(
        out,
        "cutting moves in inverse time G93: F = 1/minutes = feed / length of the tool tip's path",
    );
    out.push_str("G21 G90 G17 G94\n");
}

/// The G-code of a rotary job: one LinuxCNC file, `(suffix "", text)` as
/// [`super::gcode::write`] gives them. GRBL is refused (`mgr::rotary::no-a-axis`).
pub fn write(tp: &RotaryToolpath, dialect: Dialect) -> Result<Vec<(String, String)>, Diagnostic> {
    if dialect == Dialect::Grbl {
        return Err(Diagnostic::error(
            "mgr::rotary::no-a-axis",
            "GRBL has no A axis in its standard build: a rotary job cannot be written for the grbl dialect",
        )
        .with_help("write it for linuxcnc (a machine with a rotary A axis about X)"));
    }
    Ok(vec![(String::new(), linuxcnc(tp))])
}

fn linuxcnc(tp: &RotaryToolpath) -> String {
    let mut out = String::with_capacity(512 + tp.move_count() * 48);
    header(&mut out, tp);
    out.push_str("G0 Z");
    push_num(&mut out, tp.safe_z);
    out.push_str("\nG0 Y0.0000\n");
    let mut current: Option<usize> = None;
    let mut at = Axes::new(0.0, 0.0, tp.safe_z);
    let mut inverse = false;
    for b in &tp.blocks {
        let tool = &tp.tools[b.tool];
        if current != Some(b.tool) {
            if current.is_some() {
                out.push_str("M5\n");
            }
            let _ = writeln!(out, "T{} M6", super::ir::tool_number(&tp.tools, b.tool));
            out.push('S');
            push_num(&mut out, tool.spindle);
            out.push_str(" M3\n");
            current = Some(b.tool);
        }
        if !inverse {
            out.push_str("G93\n");
            inverse = true;
        }
        comment(&mut out, &b.rule);
        for m in &b.moves {
            match *m {
                RotaryMove::Rapid(p) => {
                    out.push_str("G0");
                    push_axes(&mut out, p);
                }
                RotaryMove::Feed(p) => {
                    out.push_str("G1");
                    push_axes(&mut out, p);
                    let rate = if is_plunge(at, p) {
                        tool.plunge
                    } else {
                        tool.feed
                    };
                    out.push_str(" F");
                    push_inverse(&mut out, inverse_time(at, p, rate));
                }
            }
            out.push('\n');
            at = m.end();
        }
    }
    out.push_str("G0 Z");
    push_num(&mut out, tp.safe_z);
    out.push_str("\nG94\nM5\nM2\n");
    out
}

/// A LinuxCNC tool table for the job (diameters in inches, as `rs274` reads them).
pub fn tool_table(tp: &RotaryToolpath) -> String {
    super::gcode::tool_table_of(&tp.tools)
}

/// Depth of the shell of the column the development models (mm): deep enough for any cut a
/// tool's flutes allow, shallow enough that the curvature across it stays small.
fn development_shell(column: &Column) -> f64 {
    (column.radius / 2.0).min(50.0)
}

/// The job as 3-axis moves on the column's development, for the voxel stone: x round the column
/// (the layout's arc length y at the surface, R·A or −R·A as the job's [`ASense`] has it, 0 at
/// A = 0: the same development for either sense), y along it (X), z the height above the
/// surface (Z − R). A straight move in (X, A) is straight in the development, so the moves map
/// one to one. The tool is taken as cutting a plane: exact along the column, and across it off by the
/// surface's sagitta over the tool's half width, R − √(R² − (D/2)²) — 0.0075 mm for a 3 mm
/// tool on a 150 mm column, below any resolution worth simulating.
pub fn development(tp: &RotaryToolpath) -> super::ir::Toolpath {
    use super::ir::{Block, Move, Stock, Toolpath};
    use glam::DVec3;
    let r = tp.column.radius;
    let at = |a: &Axes| DVec3::new(tp.a_sense.y_of(a.a, r), a.x, a.z - r);
    let length = tp.column.length.unwrap_or_else(|| {
        tp.blocks
            .iter()
            .flat_map(|b| b.moves.iter().map(|m| m.end().x))
            .fold(0.0f64, f64::max)
    });
    Toolpath {
        stock: Stock::Block {
            width: std::f64::consts::TAU * r * tp.column.proud,
            depth: length.max(1e-3),
            thickness: development_shell(&tp.column),
            material: format!("the development of a {}", tp.column.describe()),
        },
        tools: tp.tools.clone(),
        sheets: Vec::new(),
        safe_z: tp.safe_z - r,
        blocks: tp
            .blocks
            .iter()
            .enumerate()
            .map(|(k, b)| Block {
                phase: k as u32 + 1,
                phase_name: b.rule.clone(),
                rule: b.rule.clone(),
                tool: b.tool,
                moves: b
                    .moves
                    .iter()
                    .map(|m| match m {
                        RotaryMove::Rapid(a) => Move::Rapid(at(a)),
                        RotaryMove::Feed(a) => Move::Linear(at(a)),
                    })
                    .collect(),
            })
            .collect(),
    }
}
