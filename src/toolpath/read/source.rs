//! The file being read, its lines, and problems found on a line turned into diagnostics. A
//! diagnostic shows only the line it is about (cut to a window round the word when the line is
//! long), so a file of any size or line length renders quickly and safely.

use crate::diag::{Diagnostic, SourceFile, Span};

/// One line of the file.
pub struct Line<'a> {
    /// 1-based.
    pub number: usize,
    pub text: &'a str,
}

/// The lines of a text, a byte-order mark and `\r` line ends left out.
pub fn lines(text: &str) -> impl Iterator<Item = Line<'_>> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    text.split('\n').enumerate().map(|(k, raw)| Line {
        number: k + 1,
        text: raw.strip_suffix('\r').unwrap_or(raw),
    })
}

/// A problem on a line, before it knows its file.
#[derive(Debug, Clone)]
pub struct Problem {
    pub code: &'static str,
    /// Byte range in the line.
    pub span: (usize, usize),
    /// `{word}` is replaced by the text of the span.
    pub message: String,
    pub label: String,
    pub help: Option<String>,
}

impl Problem {
    pub fn new(code: &'static str, span: (usize, usize), message: String, label: &str) -> Problem {
        Problem {
            code,
            span,
            message,
            label: label.to_string(),
            help: None,
        }
    }

    pub fn syntax(span: (usize, usize), message: String, label: &str) -> Problem {
        Problem::new("mgr::gcode::syntax", span, message, label)
    }

    /// A word the native reader does not take; `auto` hands such files to LinuxCNC.
    pub fn unsupported(span: (usize, usize), message: String) -> Problem {
        Problem::new("mgr::gcode::unsupported", span, message, "not supported")
    }

    pub fn with_help(mut self, help: impl Into<String>) -> Problem {
        self.help = Some(help.into());
        self
    }

    /// The diagnostic, in file `name`, for `line`.
    pub fn at(self, name: &str, line: &Line) -> Diagnostic {
        let (start, end) = clamp_span(line.text, self.span);
        let word = line.text[start..end].trim();
        let word = cut_chars(word, 40);
        let message = format!(
            "line {}: {}",
            line.number,
            self.message.replace("{word}", &word)
        );
        let (shown, s, e) = window(line.text, start, end);
        // The lines before stay as empty lines, so the renderer shows the right line number.
        let mut text = "\n".repeat(line.number.saturating_sub(1));
        let offset = text.len();
        text.push_str(&shown);
        let mut d = Diagnostic::error(self.code, message)
            .with_label(Span::new(offset + s, offset + e), self.label)
            .in_file(&SourceFile::new(name, text));
        if let Some(h) = self.help {
            d = d.with_help(h);
        }
        d
    }
}

fn clamp_span(text: &str, (start, end): (usize, usize)) -> (usize, usize) {
    let fit = |mut k: usize| {
        k = k.min(text.len());
        while !text.is_char_boundary(k) {
            k -= 1;
        }
        k
    };
    let (s, e) = (fit(start), fit(end));
    (s, e.max(s))
}

/// At most `n` characters of `s`, with `…` when cut.
fn cut_chars(s: &str, n: usize) -> String {
    match s.char_indices().nth(n) {
        Some((k, _)) => format!("{}…", &s[..k]),
        None => s.to_string(),
    }
}

/// Longest line shown whole, in bytes.
const SHOWN: usize = 160;

/// The part of a line shown round `start..end`: the whole line when short, else a window with
/// `…` where it was cut; the span's place in it.
fn window(text: &str, start: usize, end: usize) -> (String, usize, usize) {
    if text.len() <= SHOWN {
        return (text.to_string(), start, end);
    }
    let fit = |k: usize| clamp_span(text, (k, k)).0;
    let end = fit(end.min(start + SHOWN / 2));
    let from = fit(start.saturating_sub(SHOWN / 4));
    let to = fit((end + SHOWN / 4).min(text.len()));
    let mut shown = String::new();
    if from > 0 {
        shown.push('…');
    }
    let s = shown.len() + start - from;
    let e = shown.len() + end - from;
    shown.push_str(&text[from..to]);
    if to < text.len() {
        shown.push('…');
    }
    (shown, s, e)
}
