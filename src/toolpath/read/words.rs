//! A line of G-code split into words: a letter and its number, where they are in the line.
//! Comments, `%` lines and blanks give no words. Words this reader cannot take at all (`#`
//! parameters, `[ … ]` expressions, O-words, polar `@ ^`) are kept as refused words so that
//! the line's first problem is the one reported.

use super::source::{Line, Problem};

/// Largest magnitude of a number in a file: far beyond any machine, small enough that every
/// computation on it stays finite.
pub const MAX_NUMBER: f64 = 1e9;

/// One word of a line: its letter (upper case), its number and where it is in the line.
#[derive(Debug, Clone, Copy)]
pub struct Word {
    pub letter: u8,
    /// NaN for a refused word.
    pub value: f64,
    /// Byte range in the line.
    pub start: usize,
    pub end: usize,
}

impl Word {
    pub fn span(&self) -> (usize, usize) {
        (self.start, self.end)
    }

    pub fn refused(&self) -> bool {
        self.value.is_nan()
    }
}

/// Why a word is refused outright (the native reader has no place for it).
pub fn refusal(letter: u8) -> &'static str {
    match letter {
        b'#' => "parameters (`#`) need LinuxCNC's interpreter",
        b'[' => "expressions (`[ … ]`) need LinuxCNC's interpreter",
        b'O' => "O-words (subroutines, loops, conditions) need LinuxCNC's interpreter: `{word}`",
        b'@' | b'^' => "polar coordinates (`@`, `^`) need LinuxCNC's interpreter",
        b'A' | b'B' | b'C' | b'U' | b'V' | b'W' => {
            "only the X, Y and Z axes are simulated: `{word}`"
        }
        _ => "`{word}` is not G-code mgr can read",
    }
}

/// The letters a word may have here.
const LETTERS: &[u8] = b"DFGHIJKLMNPQRSTXYZ";

/// Split a line into `words` (cleared first). A malformed word ends the line with its problem;
/// the words before it are kept, so a refused word earlier on the line is reported first.
pub fn split(line: &Line, words: &mut Vec<Word>) -> Result<(), Problem> {
    words.clear();
    let t = line.text;
    let b = t.as_bytes();
    let mut i = 0;
    while i < b.len() && (b[i] == b' ' || b[i] == b'\t') {
        i += 1;
    }
    if i < b.len() && b[i] == b'%' {
        return Ok(());
    }
    // Block delete: read as LinuxCNC reads it with its switch off (its default): the line runs.
    if i < b.len() && b[i] == b'/' {
        i += 1;
    }
    while i < b.len() {
        let c = b[i];
        match c {
            b' ' | b'\t' => i += 1,
            b';' => break,
            b'(' => {
                let close = t[i + 1..].find([')', '(']).map(|k| k + i + 1);
                match close {
                    Some(k) if b[k] == b')' => i = k + 1,
                    Some(k) => {
                        return Err(Problem::syntax(
                            (k, k + 1),
                            "a comment inside a comment: LinuxCNC refuses nested comments".into(),
                            "a second `(` before the first `)`",
                        ))
                    }
                    None => {
                        return Err(Problem::syntax(
                            (i, t.len()),
                            "a comment is not closed".into(),
                            "no `)` after this `(`",
                        ))
                    }
                }
            }
            c if c.is_ascii_alphabetic() => {
                let start = i;
                let letter = c.to_ascii_uppercase();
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
                if !LETTERS.contains(&letter) {
                    // The word: the letter and its number, or the letter and the name after it
                    // (`O<sub>`, `Osub`).
                    let mut end = i;
                    if digits == 0 {
                        end = start + 1;
                        while end < b.len()
                            && (b[end].is_ascii_alphanumeric() || matches!(b[end], b'<' | b'>'))
                        {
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
                    if i < b.len() && matches!(b[i], b'#' | b'[') {
                        // `X#1`, `X[2*3]`: the value is computed.
                        words.push(Word {
                            letter: b[i],
                            value: f64::NAN,
                            start: i,
                            end: i + 1,
                        });
                        return Ok(());
                    }
                    return Err(Problem::syntax(
                        (start, i.max(start + 1)),
                        format!("`{}` needs a number", letter as char),
                        "a number should follow",
                    ));
                }
                let value = match fast_number(&b[num_start..i]) {
                    Some(v) if v.abs() <= MAX_NUMBER => v,
                    _ => {
                        return Err(Problem::syntax(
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
            b'#' | b'[' | b'@' | b'^' => {
                words.push(Word {
                    letter: c,
                    value: f64::NAN,
                    start: i,
                    end: i + 1,
                });
                return Ok(());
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
                return Err(Problem::unsupported(
                    (i, end.max(i + 1).min(t.len())),
                    "`{word}` is not G-code mgr can read".into(),
                ));
            }
        }
    }
    Ok(())
}

/// A decimal number: optional sign, digits, at most one point. Plain decimals are read without
/// going through `str::parse` (the reader's hot path); anything else is parsed by it.
fn fast_number(s: &[u8]) -> Option<f64> {
    let (neg, digits) = match s.first() {
        Some(b'-') => (true, &s[1..]),
        Some(b'+') => (false, &s[1..]),
        _ => (false, s),
    };
    let mut mantissa: u64 = 0;
    let mut scale: i32 = 0;
    let mut point = false;
    let mut count = 0;
    for &c in digits {
        if c == b'.' {
            if point {
                return None;
            }
            point = true;
        } else {
            count += 1;
            if count > 15 {
                // Too many digits to be exact this way.
                return std::str::from_utf8(s).ok()?.parse().ok();
            }
            mantissa = mantissa * 10 + u64::from(c - b'0');
            if point {
                scale += 1;
            }
        }
    }
    // Exact: mantissa < 10^15 and 10^scale ≤ 10^15 are both exact doubles, and one division
    // rounds once, as parsing does.
    let v = mantissa as f64 / 10f64.powi(scale);
    Some(if neg { -v } else { v })
}

#[cfg(test)]
mod tests {
    use super::fast_number;

    #[test]
    fn numbers_read_as_parse_reads_them() {
        for s in [
            "0",
            "1",
            "-1",
            "+2.5",
            ".5",
            "-.125",
            "12.",
            "0.1",
            "123.456789",
            "-0.0001",
            "99999999.9999999",
            "1234567890123456.5",
        ] {
            let want: f64 = s.parse().unwrap();
            assert_eq!(fast_number(s.as_bytes()), Some(want), "{s}");
        }
        assert_eq!(fast_number(b"1.2.3"), None);
    }
}
