//! The toolpath IR: what a program asks the machine to do, independent of any G-code dialect.
//!
//! The G-code writers print it and the stone simulation (later) executes it, so both agree by
//! construction. Every block remembers the phase and the carving rule it came from. Coordinates
//! are millimetres; the stock's top face is z = 0 and cutting goes to negative z.

use glam::{DVec2, DVec3};

/// The shape of a cutting tool.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ToolKind {
    /// Flat end mill.
    Flat,
    /// Ball end mill (radius = diameter / 2).
    Ball,
    /// V-bit with the included angle (radians) and a flat tip of the given diameter.
    V { angle: f64, tip: f64 },
    /// Bull nose: flat with rounded corners of the given radius.
    Bull { corner: f64 },
    /// Drill with a point angle (radians).
    Drill { point: f64 },
}

impl ToolKind {
    pub fn name(&self) -> &'static str {
        match self {
            ToolKind::Flat => "flat end mill",
            ToolKind::Ball => "ball end mill",
            ToolKind::V { .. } => "V-bit",
            ToolKind::Bull { .. } => "bull nose",
            ToolKind::Drill { .. } => "drill",
        }
    }
}

/// A cutting tool with its feeds.
#[derive(Debug, Clone, PartialEq)]
pub struct Tool {
    pub kind: ToolKind,
    /// Cutting diameter (for a V-bit: the diameter at the top of its flutes).
    pub diameter: f64,
    /// Length of the cutting part: no cut may go deeper.
    pub flute_length: f64,
    /// Feed rate in mm/min.
    pub feed: f64,
    /// Plunge rate in mm/min.
    pub plunge: f64,
    /// Spindle speed in rpm.
    pub spindle: f64,
    /// Its number in the workshop's tool library (the G-code's `T` word), when it has one.
    pub number: Option<u32>,
}

impl Tool {
    /// The width a tool cuts at a depth below its tip (the V-bit's grows with depth).
    pub fn width_at(&self, depth: f64) -> f64 {
        match self.kind {
            ToolKind::V { angle, tip } => {
                (tip + 2.0 * depth * (angle / 2.0).tan()).min(self.diameter)
            }
            ToolKind::Ball => {
                let r = self.diameter / 2.0;
                let d = depth.min(r);
                2.0 * (r * r - (r - d) * (r - d)).max(0.0).sqrt()
            }
            _ => self.diameter,
        }
    }

    pub fn describe(&self) -> String {
        let extra = match self.kind {
            ToolKind::V { angle, tip } => {
                format!(", {:.0}° with tip {:.3} mm", angle.to_degrees(), tip)
            }
            ToolKind::Bull { corner } => format!(", corner radius {corner:.3} mm"),
            ToolKind::Drill { point } => format!(", point {:.0}°", point.to_degrees()),
            _ => String::new(),
        };
        format!("{} {:.3} mm{extra}", self.kind.name(), self.diameter)
    }
}

/// The block of material being carved.
#[derive(Debug, Clone, PartialEq)]
pub enum Stock {
    /// A block `width × depth × thickness` with its corner at x = y = 0 and its top at z = 0.
    Block {
        width: f64,
        depth: f64,
        thickness: f64,
        material: String,
    },
}

impl Stock {
    pub fn thickness(&self) -> f64 {
        match self {
            Stock::Block { thickness, .. } => *thickness,
        }
    }

    pub fn describe(&self) -> String {
        match self {
            Stock::Block {
                width,
                depth,
                thickness,
                material,
            } => format!("block {width} x {depth} x {thickness} mm of {material}"),
        }
    }
}

/// One motion of the tool.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Move {
    /// At rapid speed, only at the safe height or straight up/down to it.
    Rapid(DVec3),
    /// A straight cutting move at the block's feed (or its plunge rate when only z goes down).
    Linear(DVec3),
    /// An arc in the XY plane (G17) to `to`, about `center`, counter-clockwise when `ccw`.
    Arc { to: DVec3, center: DVec2, ccw: bool },
}

impl Move {
    pub fn end(&self) -> DVec3 {
        match *self {
            Move::Rapid(p) | Move::Linear(p) => p,
            Move::Arc { to, .. } => to,
        }
    }

    /// Whether every coordinate of the move (an arc's centre too) is finite.
    pub fn is_finite(&self) -> bool {
        self.end().is_finite()
            && match self {
                Move::Arc { center, .. } => center.is_finite(),
                _ => true,
            }
    }

    /// Points along the move from `from`, both ends included, in `pieces(shape)` equal steps
    /// (at least one). An arc is read as G-code reads it: the radius is the start's, and the
    /// same start and end make a full circle; z changes evenly along it.
    pub fn points_from(&self, from: DVec3, pieces: impl Fn(Piece) -> usize) -> Vec<DVec3> {
        match *self {
            Move::Rapid(to) | Move::Linear(to) => {
                let n = pieces(Piece::Line {
                    length: (to.truncate() - from.truncate()).length(),
                    rise: to.z - from.z,
                })
                .max(1);
                (0..=n)
                    .map(|k| from.lerp(to, k as f64 / n as f64))
                    .collect()
            }
            Move::Arc { to, center, ccw } => {
                let (v0, v1) = (from.truncate() - center, to.truncate() - center);
                let radius = v0.length();
                let (th0, th1) = (v0.y.atan2(v0.x), v1.y.atan2(v1.x));
                let tau = std::f64::consts::TAU;
                let mut sweep = if ccw { th1 - th0 } else { th0 - th1 }.rem_euclid(tau);
                if sweep < 1e-12 {
                    sweep = tau;
                }
                let n = pieces(Piece::Arc {
                    radius,
                    sweep,
                    rise: to.z - from.z,
                })
                .max(1);
                let dir = if ccw { 1.0 } else { -1.0 };
                (0..=n)
                    .map(|k| {
                        if k == n {
                            return to;
                        }
                        let f = k as f64 / n as f64;
                        let th = th0 + dir * sweep * f;
                        let xy = center + radius * DVec2::new(th.cos(), th.sin());
                        DVec3::new(xy.x, xy.y, from.z + (to.z - from.z) * f)
                    })
                    .collect()
            }
        }
    }
}

/// Whether a straight cutting move from `from` to `to` is a plunge — straight down, no motion in
/// the plane — which runs at the tool's plunge rate instead of its feed (the writers, the
/// reader and the cutter locations agree on it).
pub fn is_plunge(from: DVec3, to: DVec3) -> bool {
    to.z < from.z && to.x == from.x && to.y == from.y
}

/// What a move is, for choosing how finely to sample it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Piece {
    /// A straight move: its length in the plane and its change in z.
    Line { length: f64, rise: f64 },
    /// An arc: its radius, its sweep (radians, in (0, 2π]) and its change in z.
    Arc { radius: f64, sweep: f64, rise: f64 },
}

impl Piece {
    /// Length in the plane.
    pub fn length(&self) -> f64 {
        match *self {
            Piece::Line { length, .. } => length,
            Piece::Arc { radius, sweep, .. } => radius * sweep,
        }
    }

    pub fn rise(&self) -> f64 {
        match *self {
            Piece::Line { rise, .. } | Piece::Arc { rise, .. } => rise,
        }
    }
}

/// Moves made with one tool for one carving rule of one phase.
#[derive(Debug, Clone, PartialEq)]
pub struct Block {
    /// The phase number, as the thesis numbers them (1, 2, 3, ...).
    pub phase: u32,
    pub phase_name: String,
    /// What made the moves, e.g. "engrave along at 0.5 mm, both sides, depth 1 mm".
    pub rule: String,
    /// Index into `Toolpath::tools`.
    pub tool: usize,
    pub moves: Vec<Move>,
}

/// A whole job: the stock, the tools, and the blocks in cut order.
#[derive(Debug, Clone, PartialEq)]
pub struct Toolpath {
    pub stock: Stock,
    pub tools: Vec<Tool>,
    /// Height of every rapid move across the work.
    pub safe_z: f64,
    pub blocks: Vec<Block>,
    /// What the setup sheet tells of each tool besides its shape and feeds, parallel to
    /// `tools`: empty for a toolpath that was not planned from a program (G-code read back).
    pub sheets: Vec<ToolSheet>,
}

/// What a job's setup sheet says of one of its tools: its flutes, when the program or its
/// library gave them, and where each of its feeds and its speed came from.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ToolSheet {
    pub flutes: Option<u32>,
    /// E.g. "the library's marble feeds", or "the program for the feed, mgr's marble table
    /// for the plunge and spindle".
    pub cutting_data: String,
}

impl Toolpath {
    /// The same job moved by `by` in x and y.
    pub fn shifted(&self, by: DVec2) -> Toolpath {
        let d = by.extend(0.0);
        let mut out = self.clone();
        for b in &mut out.blocks {
            for m in &mut b.moves {
                *m = match *m {
                    Move::Rapid(p) => Move::Rapid(p + d),
                    Move::Linear(p) => Move::Linear(p + d),
                    Move::Arc { to, center, ccw } => Move::Arc {
                        to: to + d,
                        center: center + by,
                        ccw,
                    },
                };
            }
        }
        out
    }

    /// The stock's extent along y.
    pub fn stock_depth(&self) -> f64 {
        match &self.stock {
            Stock::Block { depth, .. } => *depth,
        }
    }

    /// What the setup sheet says of tool `index`, when the job was planned from a program.
    pub fn sheet(&self, index: usize) -> Option<&ToolSheet> {
        self.sheets.get(index)
    }

    /// The number tool `index` has in the G-code (`T`), the tool table and the setup sheet.
    pub fn tool_number(&self, index: usize) -> u32 {
        tool_number(&self.tools, index)
    }

    /// Number of moves in all blocks.
    pub fn move_count(&self) -> usize {
        self.blocks.iter().map(|b| b.moves.len()).sum()
    }
}

/// The number of tool `index` of `tools`: its library number, else its place from 1.
pub fn tool_number(tools: &[Tool], index: usize) -> u32 {
    tools
        .get(index)
        .and_then(|t| t.number)
        .unwrap_or(index as u32 + 1)
}
