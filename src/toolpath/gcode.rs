//! The G-code writer, and the dialects it writes as rows of a table ([`Dialect::table`]):
//!
//! - `linuxcnc`: one file, tool changes with `T.. M6`, `M2` at the end.
//! - `grbl` (GRBL 1.1): no `M6`, no `G41/G42`, no `G43 H`, no canned cycles, no O-words — so
//!   one file per tool, each starting its own spindle.
//! - `mach3` (Mach3 and Mach4): arc centres said to be relative (`G91.1`: Mach's setting may
//!   make them absolute), cutter and length compensation and canned cycles cancelled first,
//!   `T.. M6` then `G43 H..` (the tool's length offset), `M30` at the end.
//!
//! All: the dialect's preamble first, arcs as `G2`/`G3` with `I J` relative to the arc's start,
//! numbers with four decimals (millimetres), the spindle on before the first cut, `M5` and the
//! end word at the end, and a header comment naming the stock, the tools and the phases.

use std::fmt::Write;

use super::ir::{Block, Move, Toolpath};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dialect {
    LinuxCnc,
    Grbl,
    Mach3,
}

/// What differs between dialects: the writer reads only this.
#[derive(Debug)]
pub struct Table {
    pub name: &'static str,
    /// The file name's ending.
    pub extension: &'static str,
    /// The first line of motion modes.
    pub preamble: &'static str,
    /// Tool changes: `T{n} M6` (and `G43 H{n}` when `length_offset`); without them, one
    /// file per tool.
    pub tool_change: bool,
    pub length_offset: bool,
    /// The word that ends the program.
    pub end: &'static str,
}

static TABLES: [Table; 3] = [
    Table {
        name: "linuxcnc",
        extension: "ngc",
        preamble: "G21 G90 G17 G94",
        tool_change: true,
        length_offset: false,
        end: "M2",
    },
    Table {
        name: "grbl",
        extension: "grbl.nc",
        preamble: "G21 G90 G17 G94",
        tool_change: false,
        length_offset: false,
        end: "M2",
    },
    Table {
        name: "mach3",
        extension: "mach3.tap",
        preamble: "G21 G90 G91.1 G17 G94 G40 G49 G80",
        tool_change: true,
        length_offset: true,
        end: "M30",
    },
];

impl Dialect {
    pub const ALL: [Dialect; 3] = [Dialect::LinuxCnc, Dialect::Grbl, Dialect::Mach3];

    pub fn parse(s: &str) -> Option<Dialect> {
        Dialect::ALL.into_iter().find(|d| d.name() == s)
    }

    pub fn table(self) -> &'static Table {
        &TABLES[self as usize]
    }

    pub fn name(self) -> &'static str {
        self.table().name
    }
}

/// Four decimals without going through float formatting: the writer's hot path.
pub fn push_num(out: &mut String, x: f64) {
    let scaled = (x * 10_000.0).round();
    let mut v = scaled as i64;
    if v == 0 {
        out.push_str("0.0000");
        return;
    }
    if v < 0 {
        out.push('-');
        v = -v;
    }
    let (int, frac) = (v / 10_000, v % 10_000);
    let _ = write!(out, "{int}.{frac:04}");
}

/// Comments may not contain parentheses; keep them plain.
pub(crate) fn comment(out: &mut String, text: &str) {
    let clean: String = text
        .chars()
        .flat_map(|c| match c {
            '°' => "deg".chars().collect::<Vec<_>>(),
            '—' | '–' => vec!['-'],
            c => vec![c],
        })
        .map(|c| match c {
            '(' | ')' => '-',
            c if c.is_ascii_graphic() || c == ' ' => c,
            _ => '?',
        })
        .collect();
    let _ = writeln!(out, "({clean})");
}

fn header(out: &mut String, tp: &Toolpath, dialect: Dialect, tools: &[usize], notes: &[String]) {
    comment(out, &format!("mgr toolpath, dialect {}", dialect.name()));
    comment(out, &format!("stock: {}", tp.stock.describe()));
    for n in notes {
        comment(out, n);
    }
    for &t in tools {
        let tool = &tp.tools[t];
        comment(
            out,
            &format!(
                "tool {}: {}, feed {:.0} mm/min, plunge {:.0} mm/min, {:.0} rpm",
                tp.tool_number(t),
                tool.describe(),
                tool.feed,
                tool.plunge,
                tool.spindle
            ),
        );
    }
    if dialect == Dialect::LinuxCnc {
        comment(
            out,
            "moves in mm, G21; the .tbl tool table gives diameters in inches, the unit rs274 reads tool tables in",
        );
    }
    let mut last = None;
    for b in &tp.blocks {
        if !tools.contains(&b.tool) {
            continue;
        }
        if last != Some(b.phase) {
            comment(
                out,
                &format!(
                    "phase {}: {} - tool {}",
                    b.phase,
                    b.phase_name,
                    tp.tool_number(b.tool)
                ),
            );
            last = Some(b.phase);
        }
    }
    out.push_str(dialect.table().preamble);
    out.push('\n');
}

/// Modal state while writing, so that unchanged words are not repeated.
struct Writer {
    out: String,
    feed: Option<f64>,
}

impl Writer {
    fn xyz(&mut self, p: glam::DVec3) {
        self.out.push_str(" X");
        push_num(&mut self.out, p.x);
        self.out.push_str(" Y");
        push_num(&mut self.out, p.y);
        self.out.push_str(" Z");
        push_num(&mut self.out, p.z);
    }

    fn feed(&mut self, f: f64) {
        if self.feed != Some(f) {
            self.out.push_str(" F");
            push_num(&mut self.out, f);
            self.feed = Some(f);
        }
    }

    fn block(&mut self, tp: &Toolpath, b: &Block, from: &mut glam::DVec3) {
        let tool = &tp.tools[b.tool];
        comment(&mut self.out, &format!("phase {}: {}", b.phase, b.rule));
        for m in &b.moves {
            match *m {
                Move::Rapid(p) => {
                    self.out.push_str("G0");
                    self.xyz(p);
                }
                Move::Linear(p) => {
                    self.out.push_str("G1");
                    self.xyz(p);
                    let plunging = super::ir::is_plunge(*from, p);
                    self.feed(if plunging { tool.plunge } else { tool.feed });
                }
                Move::Arc { to, center, ccw } => {
                    self.out.push_str(if ccw { "G3" } else { "G2" });
                    self.xyz(to);
                    self.out.push_str(" I");
                    push_num(&mut self.out, center.x - from.x);
                    self.out.push_str(" J");
                    push_num(&mut self.out, center.y - from.y);
                    self.feed(tool.feed);
                }
            }
            self.out.push('\n');
            *from = m.end();
        }
    }
}

fn program(tp: &Toolpath, dialect: Dialect, tools: &[usize], notes: &[String]) -> String {
    let table = dialect.table();
    let mut w = Writer {
        out: String::with_capacity(64 + tp.move_count() * 40),
        feed: None,
    };
    header(&mut w.out, tp, dialect, tools, notes);
    let mut current: Option<usize> = None;
    let mut at = glam::DVec3::new(0.0, 0.0, tp.safe_z);
    w.out.push_str("G0 Z");
    push_num(&mut w.out, tp.safe_z);
    w.out.push('\n');
    for b in tp.blocks.iter().filter(|b| tools.contains(&b.tool)) {
        if current != Some(b.tool) {
            let t = &tp.tools[b.tool];
            // The same tool at other feeds: no change, only its speed.
            let same = current.map(|c| tp.tool_number(c)) == Some(tp.tool_number(b.tool));
            if current.is_some() && !same {
                w.out.push_str("M5\n");
            }
            if table.tool_change && !same {
                let _ = writeln!(w.out, "T{} M6", tp.tool_number(b.tool));
            }
            if table.length_offset && !same {
                let _ = writeln!(w.out, "G43 H{}", tp.tool_number(b.tool));
            }
            w.out.push('S');
            push_num(&mut w.out, t.spindle);
            w.out.push_str(" M3\n");
            w.feed = None;
            current = Some(b.tool);
        }
        w.block(tp, b, &mut at);
    }
    w.out.push_str("G0 Z");
    push_num(&mut w.out, tp.safe_z);
    let _ = write!(w.out, "\nM5\n{}\n", table.end);
    w.out
}

/// The G-code files of a toolpath: `(suffix, text)` — one file for a dialect with tool changes
/// (suffix ""), one per tool otherwise (suffix "-t1", "-t2", ... when there is more than one).
pub fn write(tp: &Toolpath, dialect: Dialect) -> Vec<(String, String)> {
    write_with(tp, dialect, &[])
}

/// [`write`], with lines of notes in the header (the material's data, the time it takes).
pub fn write_with(tp: &Toolpath, dialect: Dialect, notes: &[String]) -> Vec<(String, String)> {
    let mut used: Vec<usize> = Vec::new();
    for b in &tp.blocks {
        if !used.contains(&b.tool) {
            used.push(b.tool);
        }
    }
    // One file per tool number: a library's tool at two feeds is one tool in the spindle.
    let mut numbers: Vec<u32> = Vec::new();
    for &t in &used {
        if !numbers.contains(&tp.tool_number(t)) {
            numbers.push(tp.tool_number(t));
        }
    }
    if dialect.table().tool_change || numbers.len() <= 1 {
        return vec![(String::new(), program(tp, dialect, &used, notes))];
    }
    numbers
        .iter()
        .map(|&n| {
            let of: Vec<usize> = used
                .iter()
                .copied()
                .filter(|&t| tp.tool_number(t) == n)
                .collect();
            (format!("-t{n}"), program(tp, dialect, &of, notes))
        })
        .collect()
}

/// A LinuxCNC tool table for the toolpath (diameters in inches, as `rs274` reads them).
pub fn tool_table(tp: &Toolpath) -> String {
    tool_table_of(&tp.tools)
}

/// A LinuxCNC tool table of the tools, by their numbers (a library's, else from 1 in order);
/// a number listed twice (one tool at two feeds) is written once. Each line carries the
/// tool's shape in `[mgr …]` fields, so `mgr sim --tools` reads the table back as these tools.
pub fn tool_table_of(tools: &[super::ir::Tool]) -> String {
    let mut out = String::new();
    let mut seen = Vec::new();
    for (i, t) in tools.iter().enumerate() {
        let n = super::ir::tool_number(tools, i);
        if seen.contains(&n) {
            continue;
        }
        seen.push(n);
        out.push_str(&super::table::line(
            n,
            t.diameter,
            true,
            &super::table::comment_of(t),
            &super::table::shape_fields(t),
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_have_four_decimals_and_no_negative_zero() {
        let mut s = String::new();
        for x in [0.0, -0.00001, 1.5, -2.25, 123.45678, -0.0004] {
            push_num(&mut s, x);
            s.push(' ');
        }
        assert_eq!(s, "0.0000 0.0000 1.5000 -2.2500 123.4568 -0.0004 ");
    }
}
