//! G-code writers for two dialects.
//!
//! - `linuxcnc`: one file, tool changes with `T.. M6`.
//! - `grbl` (GRBL 1.1): no `M6`, no `G41/G42`, no `G43 H`, no canned cycles, no O-words — so
//!   one file per tool, each starting its own spindle.
//!
//! Both: `G21 G90 G17 G94` first, arcs as `G2`/`G3` with `I J` relative to the arc's start,
//! numbers with four decimals (millimetres), the spindle on before the first cut, `M5` and `M2`
//! at the end, and a header comment naming the stock, the tools and the phases.

use std::fmt::Write;

use super::ir::{Block, Move, Toolpath};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Dialect {
    LinuxCnc,
    Grbl,
}

impl Dialect {
    pub fn parse(s: &str) -> Option<Dialect> {
        match s {
            "linuxcnc" => Some(Dialect::LinuxCnc),
            "grbl" => Some(Dialect::Grbl),
            _ => None,
        }
    }

    pub fn name(self) -> &'static str {
        match self {
            Dialect::LinuxCnc => "linuxcnc",
            Dialect::Grbl => "grbl",
        }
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

fn header(out: &mut String, tp: &Toolpath, dialect: Dialect, tools: &[usize]) {
    comment(out, &format!("mgr toolpath, dialect {}", dialect.name()));
    comment(out, &format!("stock: {}", tp.stock.describe()));
    comment(
        out,
        "the material is a name for the record: it changes no feed, speed or depth",
    );
    for &t in tools {
        comment(out, &format!("tool {}: {}", t + 1, tp.tools[t].describe()));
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
                &format!("phase {}: {} - tool {}", b.phase, b.phase_name, b.tool + 1),
            );
            last = Some(b.phase);
        }
    }
    out.push_str("G21 G90 G17 G94\n");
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

fn program(tp: &Toolpath, dialect: Dialect, tools: &[usize]) -> String {
    let mut w = Writer {
        out: String::with_capacity(64 + tp.move_count() * 40),
        feed: None,
    };
    header(&mut w.out, tp, dialect, tools);
    let mut current: Option<usize> = None;
    let mut at = glam::DVec3::new(0.0, 0.0, tp.safe_z);
    w.out.push_str("G0 Z");
    push_num(&mut w.out, tp.safe_z);
    w.out.push('\n');
    for b in tp.blocks.iter().filter(|b| tools.contains(&b.tool)) {
        if current != Some(b.tool) {
            let t = &tp.tools[b.tool];
            if current.is_some() {
                w.out.push_str("M5\n");
            }
            if dialect == Dialect::LinuxCnc {
                let _ = writeln!(w.out, "T{} M6", b.tool + 1);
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
    w.out.push_str("\nM5\nM2\n");
    w.out
}

/// The G-code files of a toolpath: `(suffix, text)` — one file for LinuxCNC (suffix ""), one
/// per tool for GRBL (suffix "-t1", "-t2", ... when there is more than one tool).
pub fn write(tp: &Toolpath, dialect: Dialect) -> Vec<(String, String)> {
    let mut used: Vec<usize> = Vec::new();
    for b in &tp.blocks {
        if !used.contains(&b.tool) {
            used.push(b.tool);
        }
    }
    match dialect {
        Dialect::LinuxCnc => vec![(String::new(), program(tp, dialect, &used))],
        Dialect::Grbl if used.len() <= 1 => vec![(String::new(), program(tp, dialect, &used))],
        Dialect::Grbl => used
            .iter()
            .map(|&t| (format!("-t{}", t + 1), program(tp, dialect, &[t])))
            .collect(),
    }
}

/// A LinuxCNC tool table for the toolpath (diameters in inches, as `rs274` reads them).
pub fn tool_table(tp: &Toolpath) -> String {
    tool_table_of(&tp.tools)
}

/// A LinuxCNC tool table of tools numbered from 1 in order.
pub fn tool_table_of(tools: &[super::ir::Tool]) -> String {
    let mut out = String::new();
    for (i, t) in tools.iter().enumerate() {
        let _ = writeln!(
            out,
            "T{n} P{n} D{:.6} ;{}",
            t.diameter / 25.4,
            t.describe(),
            n = i + 1
        );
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
