//! G-code in, toolpath IR out: the reader behind `mgr sim`, and the tool and stock specs it
//! takes.
//!
//! # What is read
//!
//! - motion `G0 G1 G2 G3`, modal (a line of coordinates alone continues the last one); arcs in
//!   the XY plane with `I J` relative to the arc's start (`G91.1`, the default) or with `R`
//!   (positive: the short way round, negative: the long way), helical when `Z` changes;
//! - `G17` (`G18`, `G19` are refused), `G20`/`G21` (inches become millimetres, feeds too),
//!   `G90`/`G91` (absolute/incremental X Y Z), `G94`, `G54`, and the modal resets `G40 G49 G80`
//!   (`G80` ends the motion mode, as in LinuxCNC);
//! - `F S T`, `M3 M4 M5`, `M6`, `M7 M8 M9` (coolant: nothing to simulate), `M2 M30` (the
//!   program ends; later lines are not read), `N` line numbers, `%` lines, comments `( … )` and
//!   `; …`, blank lines; letters in either case, spaces between a letter and its number.
//!
//! Anything else — cutter compensation, canned cycles, O-words, parameters, other axes —
//! is an error that names the line and points at the word (`mgr::gcode::unsupported`); a
//! malformed number is `mgr::gcode::syntax`; an arc whose ends are not on one circle is
//! `mgr::gcode::arc`.
//!
//! # What comes out
//!
//! - The machine starts at (0, 0, `safe_z`), where the simulator starts; until the first X, Y
//!   or absolute Z word those coordinates keep their start values. `safe_z` is the highest z
//!   of any rapid move (5 mm when no rapid has a known height).
//! - Moves that go nowhere (a `G0`/`G1` to where the tool already is) are dropped: the writer's
//!   opening and closing rises are no-ops from that start, so a file mgr wrote reads back as
//!   exactly the IR's moves.
//! - The toolpath's tools are the ones defined, in the order given; each tool change (`M6`, or
//!   the first cut with a tool only selected by `T` or the only one defined) starts a new block,
//!   numbered as a phase in tool-change order, whose rule says on which line it began. Rapids
//!   before the first tool join the first block.
//! - A tool's feed, plunge rate and spindle speed are taken from the first `F` / `S` in force
//!   when it cuts (plunge: a `G1` straight down), else kept from its definition.

use std::sync::Arc;

use glam::{DVec2, DVec3};

use super::ir::{Block, Move, Stock, Tool, ToolKind, Toolpath};
use crate::diag::{Diagnostic, SourceFile, Span};

/// Height of the rapids when the file gives none (mm).
pub const DEFAULT_SAFE_Z: f64 = 5.0;

/// Largest magnitude of a number in a file: far beyond any machine, small enough that every
/// computation on it stays finite.
const MAX_NUMBER: f64 = 1e9;

/// The words this reader takes, for help texts.
const SUPPORTED: &str = "mgr reads G0 G1 G2 G3 G17 G20 G21 G40 G49 G54 G80 G90 G91 G91.1 G94, \
                         M2 M3 M4 M5 M6 M7 M8 M9 M30, and the words F I J N R S T X Y Z";

/// Read G-code (named "G-code" in diagnostics); see the module docs.
pub fn read_gcode(text: &str, tools: &[(u32, Tool)], stock: Stock) -> Result<Toolpath, Diagnostic> {
    read_gcode_named("G-code", text, tools, stock)
}

/// Read G-code; `name` is the file name diagnostics show.
pub fn read_gcode_named(
    name: &str,
    text: &str,
    tools: &[(u32, Tool)],
    stock: Stock,
) -> Result<Toolpath, Diagnostic> {
    let mut r = Reader::new(name, text, tools)?;
    // A byte-order mark is not part of the program.
    let mut offset = if text.starts_with('\u{feff}') { 3 } else { 0 };
    for (k, raw) in text[offset..].split('\n').enumerate() {
        let line = Line {
            number: k + 1,
            start: offset,
            text: raw.strip_suffix('\r').unwrap_or(raw),
        };
        offset += raw.len() + 1;
        if !r.line(&line)? {
            break;
        }
    }
    Ok(r.finish(stock))
}

struct Line<'a> {
    /// 1-based.
    number: usize,
    /// Byte offset of the line in the text.
    start: usize,
    text: &'a str,
}

/// One word of a line: its letter (upper case), its number and where it is in the line.
#[derive(Debug, Clone, Copy)]
struct Word {
    letter: char,
    value: f64,
    /// Byte range in the line.
    start: usize,
    end: usize,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Motion {
    Rapid,
    Linear,
    Cw,
    Ccw,
}

/// A move whose z may still be relative to the start height (not known until the end).
#[derive(Debug, Clone, Copy)]
struct Pending {
    kind: Motion,
    to: DVec3,
    z_from_start: bool,
    center: DVec2,
}

struct OpenBlock {
    tool: usize,
    line: usize,
    moves: Vec<Pending>,
}

struct Reader<'a> {
    name: &'a str,
    text: &'a str,
    tools: Vec<(u32, Tool)>,
    /// Feed, plunge and spindle seen per tool (first use).
    seen_feed: Vec<Option<f64>>,
    seen_plunge: Vec<Option<f64>>,
    seen_spindle: Vec<Option<f64>>,
    pos: DVec3,
    /// Whether `pos.z` is still an offset from the start height.
    z_from_start: bool,
    /// Millimetres per unit of the file.
    unit: f64,
    incremental: bool,
    motion: Option<Motion>,
    feed: Option<f64>,
    spindle: Option<f64>,
    selected: Option<u32>,
    current: Option<OpenBlock>,
    done: Vec<OpenBlock>,
    /// Rapids before any tool.
    leading: Vec<Pending>,
}

impl<'a> Reader<'a> {
    fn new(name: &'a str, text: &'a str, tools: &[(u32, Tool)]) -> Result<Reader<'a>, Diagnostic> {
        for (k, (n, _)) in tools.iter().enumerate() {
            if tools[..k].iter().any(|(m, _)| m == n) {
                return Err(Diagnostic::error(
                    "mgr::gcode::duplicate-tool",
                    format!("tool {n} is defined twice"),
                )
                .with_help("give each tool its own number"));
            }
        }
        Ok(Reader {
            name,
            text,
            tools: tools.to_vec(),
            seen_feed: vec![None; tools.len()],
            seen_plunge: vec![None; tools.len()],
            seen_spindle: vec![None; tools.len()],
            pos: DVec3::ZERO,
            z_from_start: true,
            unit: 1.0,
            incremental: false,
            motion: None,
            feed: None,
            spindle: None,
            selected: None,
            current: None,
            done: Vec::new(),
            leading: Vec::new(),
        })
    }

    fn file(&self) -> Arc<SourceFile> {
        SourceFile::new(self.name, self.text)
    }

    /// An error pointing at a word of a line.
    fn error(
        &self,
        code: &'static str,
        line: &Line,
        (start, end): (usize, usize),
        message: String,
        label: &str,
    ) -> Diagnostic {
        let word = line.text.get(start..end).unwrap_or("").trim();
        Diagnostic::error(
            code,
            format!("line {}: {}", line.number, message.replace("{word}", word)),
        )
        .with_label(
            Span::new(line.start + start, line.start + end),
            label.to_string(),
        )
        .in_file(&self.file())
    }

    /// Split a line into words; comments, `%` lines and blanks give none. A malformed word ends
    /// the line with its error, which is reported unless a word before it is refused first.
    fn words(&self, line: &Line) -> (Vec<Word>, Option<Diagnostic>) {
        let mut words = Vec::new();
        let error = self.split(line, &mut words).err();
        (words, error)
    }

    fn split(&self, line: &Line, words: &mut Vec<Word>) -> Result<(), Diagnostic> {
        let t = line.text;
        if t.trim_start().starts_with('%') {
            return Ok(());
        }
        let b = t.as_bytes();
        let mut i = 0;
        while i < b.len() {
            let c = b[i];
            match c {
                b' ' | b'\t' => i += 1,
                b';' => break,
                b'(' => match t[i..].find(')') {
                    Some(k) => i += k + 1,
                    None => {
                        return Err(self.error(
                            "mgr::gcode::syntax",
                            line,
                            (i, t.len()),
                            "a comment is not closed".into(),
                            "no `)` after this `(`",
                        ))
                    }
                },
                c if c.is_ascii_alphabetic() => {
                    let start = i;
                    let letter = (c as char).to_ascii_uppercase();
                    i += 1;
                    while i < b.len() && (b[i] == b' ' || b[i] == b'\t') {
                        i += 1;
                    }
                    let num_start = i;
                    if i < b.len() && (b[i] == b'+' || b[i] == b'-') {
                        i += 1;
                    }
                    let mut digits = 0;
                    while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                        digits += usize::from(b[i].is_ascii_digit());
                        i += 1;
                    }
                    let number = &t[num_start..i];
                    if !"GMXYZIJRFSTN".contains(letter) {
                        // Refused when the line's words are checked in order. The word: the
                        // letter and its number, or the letter and the name after it (`Osub`).
                        let mut end = i;
                        if digits == 0 {
                            end = start + 1;
                            while end < b.len() && b[end].is_ascii_alphanumeric() {
                                end += 1;
                            }
                            i = end;
                        }
                        words.push(Word {
                            letter,
                            value: f64::NAN,
                            start,
                            end,
                        });
                        continue;
                    }
                    if digits == 0 {
                        return Err(self.error(
                            "mgr::gcode::syntax",
                            line,
                            (start, i.max(start + 1)),
                            format!("`{letter}` needs a number"),
                            "a number should follow",
                        ));
                    }
                    let value = match number.parse::<f64>() {
                        Ok(v) if v.is_finite() && v.abs() <= MAX_NUMBER => v,
                        _ => {
                            return Err(self.error(
                                "mgr::gcode::syntax",
                                line,
                                (start, i),
                                "`{word}` is not a number mgr can use".into(),
                                "malformed or out of range",
                            )
                            .with_help(format!(
                                "numbers are decimals like 12.5 or -0.25, at most {MAX_NUMBER:e} in size"
                            )))
                        }
                    };
                    words.push(Word {
                        letter,
                        value,
                        start,
                        end: i,
                    });
                }
                _ => {
                    let mut end = i + t[i..].chars().next().map_or(1, char::len_utf8);
                    while end < b.len() && !matches!(b[end], b' ' | b'\t' | b'(' | b';') {
                        end += 1;
                    }
                    let end = (i..=end)
                        .rev()
                        .find(|&e| t.is_char_boundary(e))
                        .unwrap_or(i);
                    let what = match c {
                        b'#' => "parameters (`#`) are not supported",
                        b'[' => "expressions (`[ … ]`) are not supported",
                        b'/' => "block delete (`/`) is not supported",
                        _ => "`{word}` is not G-code mgr can read",
                    };
                    return Err(self
                        .error(
                            "mgr::gcode::unsupported",
                            line,
                            (i, end.max(i + 1).min(t.len())),
                            what.into(),
                            "not supported",
                        )
                        .with_help(SUPPORTED));
                }
            }
        }
        Ok(())
    }

    fn unsupported(&self, line: &Line, span: (usize, usize), letter: char) -> Diagnostic {
        let what = match letter {
            'O' => "O-words (subroutines and loops) are not supported: `{word}`",
            'A' | 'B' | 'C' | 'U' | 'V' | 'W' => "only the X, Y and Z axes are supported: `{word}`",
            'K' => "`{word}`: arcs are in the XY plane, where K has no place",
            'P' | 'Q' | 'L' | 'H' | 'D' | 'E' => "`{word}` is not supported",
            _ => "`{word}` is not a G-code word mgr knows",
        };
        self.error(
            "mgr::gcode::unsupported",
            line,
            span,
            what.into(),
            "not supported",
        )
        .with_help(SUPPORTED)
    }

    /// Two words of one modal group on one line: `w` contradicts `prev`.
    fn contradiction(&self, line: &Line, w: &Word, prev: Word, label: &str) -> Diagnostic {
        self.error(
            "mgr::gcode::syntax",
            line,
            (w.start, w.end),
            format!(
                "`{{word}}` and `{}` on one line contradict each other",
                line.text.get(prev.start..prev.end).unwrap_or("").trim()
            ),
            label,
        )
    }

    fn unsupported_code(&self, line: &Line, w: &Word, why: &str) -> Diagnostic {
        let msg = if why.is_empty() {
            "`{word}` is not supported".to_string()
        } else {
            format!("`{{word}}` ({why}) is not supported")
        };
        self.error(
            "mgr::gcode::unsupported",
            line,
            (w.start, w.end),
            msg,
            "not supported",
        )
        .with_help(SUPPORTED)
    }

    /// Read one line; `false` when the program has ended.
    fn line(&mut self, line: &Line) -> Result<bool, Diagnostic> {
        let (words, lex_error) = self.words(line);
        if words.is_empty() {
            return lex_error.map_or(Ok(true), Err);
        }
        let mut motion: Option<(Motion, Word)> = None;
        let mut units: Option<(f64, Word)> = None;
        let mut distance: Option<(bool, Word)> = None;
        let mut reset_motion = false;
        let mut spindle_word: Option<Word> = None;
        let mut change = false;
        let mut stop = false;
        let mut axes: [Option<Word>; 3] = [None; 3];
        let mut ij: [Option<Word>; 2] = [None; 2];
        let mut radius: Option<Word> = None;
        let mut feed: Option<Word> = None;
        let mut speed: Option<Word> = None;
        let mut tool: Option<Word> = None;
        let mut seen_numbered: Vec<char> = Vec::new();
        for w in &words {
            match w.letter {
                'G' => {
                    let tenths = w.value * 10.0;
                    let code = tenths.round();
                    if (tenths - code).abs() > 1e-6 {
                        return Err(self.unsupported_code(line, w, ""));
                    }
                    let conflict = |this: &Reader, prev: Word| {
                        Err(this.contradiction(line, w, prev, "second word of the same group"))
                    };
                    match code as i64 {
                        0 | 10 | 20 | 30 => {
                            if let Some((_, prev)) = motion {
                                return conflict(self, prev);
                            }
                            let m = match code as i64 {
                                0 => Motion::Rapid,
                                10 => Motion::Linear,
                                20 => Motion::Cw,
                                _ => Motion::Ccw,
                            };
                            motion = Some((m, *w));
                        }
                        170 | 911 | 940 | 540 | 400 | 490 => {}
                        800 => reset_motion = true,
                        200 | 210 => {
                            if let Some((_, prev)) = units {
                                return conflict(self, prev);
                            }
                            units = Some((if code == 200.0 { 25.4 } else { 1.0 }, *w));
                        }
                        900 | 910 => {
                            if let Some((_, prev)) = distance {
                                return conflict(self, prev);
                            }
                            distance = Some((code == 910.0, *w));
                        }
                        180 | 190 => {
                            return Err(self.unsupported_code(
                                line,
                                w,
                                "arcs are read in the XY plane only, G17",
                            ))
                        }
                        c => {
                            let why = match c {
                                40..=49 => "dwell",
                                280..=309 => "return to a home position",
                                380..=389 => "probing",
                                410..=429 => "cutter radius compensation",
                                430..=439 => "tool length offset",
                                550..=599 => "another work coordinate system",
                                610..=649 => "path control mode",
                                730..=739 | 810..=899 => "canned cycle",
                                901 => "absolute arc centres",
                                920..=929 => "coordinate system offset",
                                930 => "inverse time feed",
                                950 => "feed per revolution",
                                _ => "",
                            };
                            return Err(self.unsupported_code(line, w, why));
                        }
                    }
                }
                'M' => {
                    if w.value.fract() != 0.0 {
                        return Err(self.unsupported_code(line, w, ""));
                    }
                    match w.value as i64 {
                        2 | 30 => stop = true,
                        3..=5 => {
                            if let Some(prev) = spindle_word {
                                return Err(self.contradiction(
                                    line,
                                    w,
                                    prev,
                                    "second spindle word",
                                ));
                            }
                            spindle_word = Some(*w);
                        }
                        6 => change = true,
                        7..=9 => {}
                        c => {
                            let why = match c {
                                0 | 1 => "program pause",
                                48..=53 => "override control",
                                60 => "pallet change",
                                61 => "set current tool",
                                62..=68 => "digital and analog outputs",
                                98 | 99 => "subprogram call",
                                100..=199 => "user-defined M code",
                                _ => "",
                            };
                            return Err(self.unsupported_code(line, w, why));
                        }
                    }
                }
                'N' => {}
                letter if !"XYZIJRFST".contains(letter) => {
                    return Err(self.unsupported(line, (w.start, w.end), letter));
                }
                letter => {
                    if seen_numbered.contains(&letter) {
                        return Err(self.error(
                            "mgr::gcode::syntax",
                            line,
                            (w.start, w.end),
                            format!("`{letter}` appears twice on one line"),
                            "second one",
                        ));
                    }
                    seen_numbered.push(letter);
                    match letter {
                        'X' => axes[0] = Some(*w),
                        'Y' => axes[1] = Some(*w),
                        'Z' => axes[2] = Some(*w),
                        'I' => ij[0] = Some(*w),
                        'J' => ij[1] = Some(*w),
                        'R' => radius = Some(*w),
                        'F' => feed = Some(*w),
                        'S' => speed = Some(*w),
                        _ => tool = Some(*w),
                    }
                }
            }
        }

        if let Some(e) = lex_error {
            return Err(e);
        }

        // Modes first, so that F and the coordinates of this line are in its units.
        if let Some((u, _)) = units {
            self.unit = u;
        }
        if let Some((inc, _)) = distance {
            self.incremental = inc;
        }
        if let Some(w) = feed {
            if w.value < 0.0 {
                return Err(self.error(
                    "mgr::gcode::syntax",
                    line,
                    (w.start, w.end),
                    "a feed rate cannot be negative: `{word}`".into(),
                    "negative feed",
                ));
            }
            self.feed = Some(w.value * self.unit);
        }
        if let Some(w) = speed {
            if w.value < 0.0 {
                return Err(self.error(
                    "mgr::gcode::syntax",
                    line,
                    (w.start, w.end),
                    "a spindle speed cannot be negative: `{word}`".into(),
                    "negative speed",
                ));
            }
            self.spindle = Some(w.value);
        }
        if let Some(w) = tool {
            if w.value < 0.0 || w.value.fract() != 0.0 || w.value > u32::MAX as f64 {
                return Err(self.error(
                    "mgr::gcode::syntax",
                    line,
                    (w.start, w.end),
                    "a tool number is a whole number: `{word}`".into(),
                    "not a tool number",
                ));
            }
            let n = w.value as u32;
            if !self.tools.iter().any(|(m, _)| *m == n) {
                let defined: Vec<String> =
                    self.tools.iter().map(|(m, _)| format!("T{m}")).collect();
                let help = if defined.is_empty() {
                    format!("no tools are defined: define this one as `{n}=KIND:DIAMETER`, e.g. `{n}=flat:2`")
                } else {
                    format!(
                        "the tools defined are {}; define this one as `{n}=KIND:DIAMETER`, e.g. `{n}=flat:2`",
                        defined.join(", ")
                    )
                };
                return Err(self
                    .error(
                        "mgr::gcode::unknown-tool",
                        line,
                        (w.start, w.end),
                        format!("tool {n} is not defined"),
                        "unknown tool",
                    )
                    .with_help(help));
            }
            self.selected = Some(n);
        }
        if change {
            let tool = match self.selected {
                Some(n) => self.tools.iter().position(|(m, _)| *m == n),
                None if self.tools.len() == 1 => Some(0),
                None => None,
            };
            let Some(t) = tool else {
                let w = words
                    .iter()
                    .find(|w| w.letter == 'M' && w.value == 6.0)
                    .copied()
                    .unwrap_or(words[0]);
                return Err(self
                    .error(
                        "mgr::gcode::no-tool",
                        line,
                        (w.start, w.end),
                        "a tool change with no tool selected".into(),
                        "which tool?",
                    )
                    .with_help("select the tool with a T word first, e.g. `T1 M6`"));
            };
            self.start_block(t, line.number);
        }
        if reset_motion {
            self.motion = None;
        }
        if let Some((m, _)) = motion {
            self.motion = Some(m);
        }
        let has_axes = axes.iter().any(Option::is_some);
        let has_arc_words = ij.iter().any(Option::is_some) || radius.is_some();
        if has_axes || has_arc_words {
            let Some(m) = self.motion else {
                let w = axes.iter().chain(&ij).chain([&radius]).flatten().next();
                let span = w.map_or((0, line.text.len()), |w| (w.start, w.end));
                return Err(self
                    .error(
                        "mgr::gcode::syntax",
                        line,
                        span,
                        "coordinates with no motion mode in force: `{word}`".into(),
                        "move how?",
                    )
                    .with_help("start the move with G0, G1, G2 or G3"));
            };
            self.motion_line(line, m, axes, ij, radius)?;
        }
        Ok(!stop)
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
    fn cutting_block(&mut self, line: &Line, w: Option<Word>) -> Result<usize, Diagnostic> {
        if let Some(b) = &self.current {
            return Ok(b.tool);
        }
        let tool = match self.selected {
            Some(n) => self.tools.iter().position(|(m, _)| *m == n),
            None if self.tools.len() == 1 => Some(0),
            None => None,
        };
        let Some(t) = tool else {
            let span = w.map_or((0, line.text.len()), |w| (w.start, w.end));
            let defined: Vec<String> = self.tools.iter().map(|(m, _)| format!("T{m}")).collect();
            let (msg, help) = if defined.is_empty() {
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
            return Err(self
                .error("mgr::gcode::no-tool", line, span, msg, "with which tool?")
                .with_help(help));
        };
        self.start_block(t, line.number);
        Ok(t)
    }

    fn motion_line(
        &mut self,
        line: &Line,
        m: Motion,
        axes: [Option<Word>; 3],
        ij: [Option<Word>; 2],
        radius: Option<Word>,
    ) -> Result<(), Diagnostic> {
        let arc = matches!(m, Motion::Cw | Motion::Ccw);
        if !arc {
            if let Some(w) = ij.iter().chain([&radius]).flatten().next() {
                return Err(self.error(
                    "mgr::gcode::syntax",
                    line,
                    (w.start, w.end),
                    "`{word}` belongs to an arc, but the motion is G0 or G1".into(),
                    "no arc here",
                ));
            }
        }
        let from = self.pos;
        let mut to = from;
        let mut z_from_start = self.z_from_start;
        for (k, w) in axes.iter().enumerate() {
            if let Some(w) = w {
                let v = w.value * self.unit;
                if self.incremental {
                    to[k] += v;
                } else {
                    to[k] = v;
                    if k == 2 {
                        z_from_start = false;
                    }
                }
            }
        }
        let first_word = axes
            .iter()
            .chain(&ij)
            .chain([&radius])
            .flatten()
            .next()
            .copied();
        let mut center = DVec2::ZERO;
        if arc {
            let span = first_word.map_or((0, line.text.len()), |w| (w.start, w.end));
            center = self.arc_center(line, span, m == Motion::Ccw, from, to, ij, radius)?;
        }
        let pending = Pending {
            kind: m,
            to,
            z_from_start,
            center,
        };
        if m == Motion::Rapid && self.current.is_none() {
            self.leading.push(pending);
        } else {
            let t = if m == Motion::Rapid {
                self.current.as_ref().map_or(0, |b| b.tool)
            } else {
                self.cutting_block(line, first_word)?
            };
            if m != Motion::Rapid {
                let plunge = m == Motion::Linear && super::ir::is_plunge(from, to);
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
        }
        self.pos = to;
        self.z_from_start = z_from_start;
        Ok(())
    }

    #[allow(clippy::too_many_arguments)]
    fn arc_center(
        &self,
        line: &Line,
        span: (usize, usize),
        ccw: bool,
        from: DVec3,
        to: DVec3,
        ij: [Option<Word>; 2],
        radius: Option<Word>,
    ) -> Result<DVec2, Diagnostic> {
        let arc_err =
            |msg: String, label: &str| self.error("mgr::gcode::arc", line, span, msg, label);
        let (a, b) = (from.truncate(), to.truncate());
        let has_ij = ij.iter().any(Option::is_some);
        match (has_ij, radius) {
            (true, Some(_)) => Err(arc_err(
                "an arc with both I/J and R".into(),
                "give the centre (I J) or the radius (R), not both",
            )),
            (false, None) => Err(arc_err(
                "an arc with neither I/J nor R".into(),
                "where is the centre?",
            )
            .with_help("give the centre relative to the start with I and J, or the radius with R")),
            (true, None) => {
                let off = DVec2::new(
                    ij[0].map_or(0.0, |w| w.value * self.unit),
                    ij[1].map_or(0.0, |w| w.value * self.unit),
                );
                let c = a + off;
                let (r0, r1) = ((a - c).length(), (b - c).length());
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
                Ok(c)
            }
            (false, Some(rw)) => {
                let r = rw.value * self.unit;
                let chord = b - a;
                let d = chord.length();
                if d < 1e-9 {
                    return Err(arc_err(
                        "an R-form arc cannot be a full circle (its start and end are the same)"
                            .into(),
                        "use I and J for a full circle",
                    ));
                }
                if r.abs() < d / 2.0 - 1e-6 - 1e-9 * d {
                    return Err(arc_err(
                        format!(
                            "the radius {:.4} mm is too small for ends {d:.4} mm apart",
                            r.abs()
                        ),
                        "radius too small",
                    ));
                }
                let h = (r * r - d * d / 4.0).max(0.0).sqrt();
                let left = DVec2::new(-chord.y, chord.x) / d;
                let side = if ccw == (r > 0.0) { 1.0 } else { -1.0 };
                Ok(a + chord / 2.0 + left * (h * side))
            }
        }
    }

    fn finish(mut self, stock: Stock) -> Toolpath {
        if let Some(b) = self.current.take() {
            self.done.push(b);
        }
        if self.done.is_empty() && !self.leading.is_empty() && self.tools.len() == 1 {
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
        let mut tools: Vec<Tool> = self.tools.iter().map(|(_, t)| t.clone()).collect();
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
        for b in self.done {
            let mut moves = Vec::with_capacity(b.moves.len());
            for m in &b.moves {
                let mut to = m.to;
                if m.z_from_start {
                    to.z += safe_z;
                }
                let mv = match m.kind {
                    Motion::Rapid if to == at => continue,
                    Motion::Linear if to == at => continue,
                    Motion::Rapid => Move::Rapid(to),
                    Motion::Linear => Move::Linear(to),
                    Motion::Cw | Motion::Ccw => Move::Arc {
                        to,
                        center: m.center,
                        ccw: m.kind == Motion::Ccw,
                    },
                };
                moves.push(mv);
                at = to;
            }
            if moves.is_empty() {
                continue;
            }
            let number = self.tools[b.tool].0;
            blocks.push(Block {
                phase: blocks.len() as u32 + 1,
                phase_name: format!("T{number}: {}", tools[b.tool].describe()),
                rule: format!("G-code from line {}", b.line),
                tool: b.tool,
                moves,
            });
        }
        Toolpath {
            stock,
            tools,
            safe_z,
            blocks,
        }
    }
}

/// A tool from the `mgr sim` spec `N=KIND:DIAMETER[:EXTRA[:TIP]]` (millimetres and degrees):
/// `flat`, `ball`, `v` (EXTRA: included angle, default 90°; TIP: flat tip diameter, default 0),
/// `bull` (EXTRA: corner radius, default D/4), `drill` (EXTRA: point angle, default 118°).
/// Flute length, feeds and speed take the language's defaults (flute 3 D but at least 10 mm,
/// feed 600 and plunge 200 mm/min, 18000 rpm). E.g. `1=flat:2`, `2=v:6:60`.
pub fn parse_tool_spec(s: &str) -> Result<(u32, Tool), String> {
    let s = s.trim();
    let Some((num, rest)) = s.split_once('=') else {
        return Err(format!(
            "expected a tool as N=KIND:DIAMETER, e.g. 1=flat:2, not '{s}'"
        ));
    };
    let number: u32 = num
        .trim()
        .strip_prefix(['T', 't'])
        .unwrap_or(num.trim())
        .parse()
        .map_err(|_| {
            format!(
                "the tool number must be a whole number, not '{}'",
                num.trim()
            )
        })?;
    let parts: Vec<&str> = rest.split(':').map(str::trim).collect();
    let kind_name = parts[0].to_ascii_lowercase();
    let allowed = match kind_name.as_str() {
        "flat" | "ball" => 2,
        "bull" | "drill" => 3,
        "v" => 4,
        other => {
            return Err(format!(
                "unknown tool kind '{other}': expected flat, ball, v, bull or drill"
            ))
        }
    };
    if parts.len() < 2 || parts[1].is_empty() {
        return Err(format!(
            "tool {number}: the diameter is missing (N=KIND:DIAMETER, e.g. {number}={kind_name}:3)"
        ));
    }
    if parts.len() > allowed {
        return Err(format!(
            "tool {number}: too many fields for {} ('{}'); {}",
            match kind_name.as_str() {
                "flat" => "a flat end mill",
                "ball" => "a ball end mill",
                "bull" => "a bull nose",
                "drill" => "a drill",
                _ => "a V-bit",
            },
            parts[allowed..].join(":"),
            match kind_name.as_str() {
                "flat" | "ball" => "it takes only a diameter".to_string(),
                "bull" => "it takes a diameter and a corner radius".to_string(),
                "drill" => "it takes a diameter and a point angle".to_string(),
                _ => "it takes a diameter, an angle and a tip diameter".to_string(),
            }
        ));
    }
    let num_at = |k: usize, what: &str| -> Result<Option<f64>, String> {
        match parts.get(k) {
            None => Ok(None),
            Some(p) => match p.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(Some(v)),
                _ => Err(format!(
                    "tool {number}: the {what} must be a number, not '{p}'"
                )),
            },
        }
    };
    let d = num_at(1, "diameter")?.unwrap_or(0.0);
    if !(d > 0.0 && d <= 1e4) {
        return Err(format!(
            "tool {number}: the diameter must be a positive number of mm, not '{}'",
            parts[1]
        ));
    }
    let angle = |k: usize, what: &str, default: f64| -> Result<f64, String> {
        let a = num_at(k, what)?.unwrap_or(default);
        if a > 0.0 && a < 180.0 {
            Ok(a.to_radians())
        } else {
            Err(format!(
                "tool {number}: the {what} must be between 0 and 180 degrees, not {a}"
            ))
        }
    };
    let kind = match kind_name.as_str() {
        "flat" => ToolKind::Flat,
        "ball" => ToolKind::Ball,
        "v" => {
            let angle = angle(2, "included angle", 90.0)?;
            let tip = num_at(3, "tip diameter")?.unwrap_or(0.0);
            if !(0.0..d).contains(&tip) {
                return Err(format!(
                    "tool {number}: the tip diameter must be from 0 to less than the diameter {d}, not {tip}"
                ));
            }
            ToolKind::V { angle, tip }
        }
        "bull" => {
            let corner = num_at(2, "corner radius")?.unwrap_or(d / 4.0);
            if !(corner > 0.0 && corner <= d / 2.0) {
                return Err(format!(
                    "tool {number}: the corner radius must be more than 0 and at most half the diameter ({}), not {corner}",
                    d / 2.0
                ));
            }
            ToolKind::Bull { corner }
        }
        _ => ToolKind::Drill {
            point: angle(2, "point angle", 118.0)?,
        },
    };
    Ok((
        number,
        Tool {
            kind,
            diameter: d,
            flute_length: (d * 3.0).max(10.0),
            feed: 600.0,
            plunge: 200.0,
            spindle: 18000.0,
        },
    ))
}

/// A block of stock from `WxDxT` in millimetres, e.g. `300x300x18`.
pub fn parse_stock_spec(s: &str) -> Result<Stock, String> {
    let t = s.trim();
    let parts: Vec<&str> = t.split(['x', 'X']).map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "expected the stock as WIDTHxDEPTHxTHICKNESS in mm, e.g. 300x300x18, not '{t}'"
        ));
    }
    let mut v = [0.0; 3];
    for (k, (p, name)) in parts
        .iter()
        .zip(["width", "depth", "thickness"])
        .enumerate()
    {
        let p = p.strip_suffix("mm").unwrap_or(p).trim();
        v[k] = match p.parse::<f64>() {
            Ok(x) if x.is_finite() && x > 0.0 && x <= 1e5 => x,
            _ => {
                return Err(format!(
                    "the stock's {name} must be a positive number of mm, not '{p}'"
                ))
            }
        };
    }
    Ok(Stock::Block {
        width: v[0],
        depth: v[1],
        thickness: v[2],
        material: "unnamed material".into(),
    })
}
