//! LinuxCNC tool tables, a tool a line: `T1 P1 D6.000 Z+0.000 ;comment` — the tool number
//! `T`, its pocket `P`, offsets `X Y Z A B C U V W`, diameter `D`, lathe fields `I J Q`, and
//! after `;` a comment. A line that is blank or only a comment is skipped.
//!
//! mgr writes the rest of what it knows of a tool at the end of the comment, between `[mgr`
//! and `]` as `key=value` words (`[mgr kind=v angle=60 flute=12]`), so a table it wrote reads
//! back as the same tools; LinuxCNC keeps the comment as it is.

use std::fmt::Write;

use crate::diag::{Diagnostic, Span};

/// One tool of a table.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    pub number: u32,
    pub pocket: Option<u32>,
    /// Millimetres.
    pub diameter: f64,
    /// The tool length offset, in the table's unit.
    pub z: Option<f64>,
    /// The comment before any `[mgr …]` part, trimmed.
    pub comment: String,
    /// The `[mgr …]` part's `key=value` words, each with its span.
    pub fields: Vec<(String, String, Span)>,
    /// The line's span in the file.
    pub span: Span,
}

/// The highest tool number LinuxCNC takes.
pub const MAX_NUMBER: u32 = 99_999;

const LETTERS: &str = "TPXYZABCUVWDIJQ";

fn malformed(span: Span, message: String, label: &str) -> Diagnostic {
    Diagnostic::error("mgr::tools::table", message)
        .with_label(span, label)
        .with_help("a line of a LinuxCNC tool table is `T1 P1 D6.000 Z+0.000 ;comment`")
}

/// The tools of a table, diameters in mm (`inch`: the table's are inches). A malformed line
/// is `mgr::tools::table`, a number listed twice `mgr::tools::duplicate-number`; both point
/// into `text` (the caller names its file).
pub fn parse(text: &str, inch: bool) -> Result<Vec<Entry>, Diagnostic> {
    let mut out: Vec<Entry> = Vec::new();
    let mut start = 0;
    for raw in text.split_inclusive('\n') {
        let line_start = start;
        start += raw.len();
        let line = raw.trim_end_matches(['\n', '\r']);
        let span = Span::new(line_start, line_start + line.len());
        let (body, comment) = match line.find(';') {
            Some(k) => (&line[..k], Some((line_start + k + 1, &line[k + 1..]))),
            None => (line, None),
        };
        if body.trim().is_empty() {
            continue;
        }
        let entry = parse_line(body, line_start, comment, span, inch)?;
        if let Some(first) = out.iter().find(|e| e.number == entry.number) {
            return Err(Diagnostic::error(
                "mgr::tools::duplicate-number",
                format!("tool {} is listed twice", entry.number),
            )
            .with_label(entry.span, "again here")
            .with_label(first.span, "first here")
            .with_help("give each tool its own number"));
        }
        out.push(entry);
    }
    Ok(out)
}

fn parse_line(
    body: &str,
    at: usize,
    comment: Option<(usize, &str)>,
    span: Span,
    inch: bool,
) -> Result<Entry, Diagnostic> {
    let (mut number, mut pocket, mut diameter, mut z) = (None, None, None, None);
    let mut offset = 0;
    for word in body.split_inclusive(char::is_whitespace) {
        let w_at = at + offset;
        offset += word.len();
        let w = word.trim_end();
        if w.is_empty() {
            continue;
        }
        let wspan = Span::new(w_at, w_at + w.len());
        let letter = w
            .chars()
            .next()
            .map(|c| c.to_ascii_uppercase())
            .unwrap_or(' ');
        if !LETTERS.contains(letter) {
            return Err(malformed(
                wspan,
                format!("`{w}` is not a tool table word"),
                "not one of T P X Y Z A B C U V W D I J Q",
            ));
        }
        let value = match w[letter.len_utf8()..].parse::<f64>() {
            Ok(v) if v.is_finite() => v,
            _ => {
                return Err(malformed(
                    wspan,
                    format!("`{w}`: `{letter}` needs a number"),
                    "here",
                ))
            }
        };
        let whole = |what: &str| {
            if value >= 0.0 && value.fract() == 0.0 && value <= f64::from(MAX_NUMBER) {
                Ok(value as u32)
            } else {
                Err(malformed(
                    wspan,
                    format!("the {what} `{w}` is not a whole number from 0 to {MAX_NUMBER}"),
                    "here",
                ))
            }
        };
        match letter {
            'T' => number = Some(whole("tool number")?),
            'P' => pocket = Some(whole("pocket")?),
            'D' => {
                if value <= 0.0 {
                    return Err(malformed(
                        wspan,
                        format!("the diameter `{w}` is not above 0"),
                        "here",
                    ));
                }
                diameter = Some(if inch { value * 25.4 } else { value });
            }
            'Z' => z = Some(value),
            _ => {}
        }
    }
    let Some(number) = number else {
        return Err(malformed(
            span,
            "a tool line without its number `T`".into(),
            "this line",
        ));
    };
    let Some(mut diameter) = diameter else {
        return Err(malformed(
            span,
            format!("tool {number} has no diameter `D`"),
            "this line",
        )
        .with_help("give it as `D6.000` (in the table's unit)"));
    };
    let (mut text, mut fields) = (String::new(), Vec::new());
    if let Some((c_at, c)) = comment {
        let (before, tail) = match c.find("[mgr") {
            Some(k) => (&c[..k], Some((c_at + k + 4, &c[k + 4..]))),
            None => (c, None),
        };
        text = before.trim().to_string();
        if let Some((t_at, tail)) = tail {
            let inner = tail.split(']').next().unwrap_or("");
            let mut off = 0;
            for word in inner.split_inclusive(char::is_whitespace) {
                let w_at = t_at + off;
                off += word.len();
                let w = word.trim_end();
                if w.is_empty() {
                    continue;
                }
                let wspan = Span::new(w_at, w_at + w.len());
                let Some((k, v)) = w.split_once('=') else {
                    return Err(malformed(
                        wspan,
                        format!("`{w}` in `[mgr …]` is not `key=value`"),
                        "here",
                    ));
                };
                fields.push((k.to_string(), v.to_string(), wspan));
            }
        }
    }
    // The exact millimetres mgr wrote beside `D`, unless `D` was edited since.
    if let Some(mm) = fields
        .iter()
        .find(|(k, _, _)| k == "diameter")
        .and_then(|(_, v, _)| v.parse::<f64>().ok())
    {
        if (mm - diameter).abs() <= 1e-5 {
            diameter = mm;
        }
    }
    Ok(Entry {
        number,
        pocket,
        diameter,
        z,
        comment: text,
        fields,
        span,
    })
}

/// A table line: `T3 P3 D0.23622047 Z+0.000000 ;comment [mgr …]`, the diameter in inches
/// when `inch` (8 decimals: 0.25 µm) else mm, the fields after the comment.
pub fn line(
    number: u32,
    diameter: f64,
    inch: bool,
    comment: &str,
    fields: &[(String, String)],
) -> String {
    let mut s = String::new();
    let d = if inch { diameter / 25.4 } else { diameter };
    let _ = write!(s, "T{number} P{number} D{d:.8} Z+0.000000 ;{comment}");
    if !fields.is_empty() {
        s.push_str(" [mgr");
        for (k, v) in fields {
            let _ = write!(s, " {k}={v}");
        }
        s.push(']');
    }
    s.push('\n');
    s
}

/// A number as the table writes it: the shortest text that reads back as the same number.
pub fn num(x: f64) -> String {
    format!("{x}")
}

/// An angle in degrees, rid of the last bit of the radians' rounding.
pub fn degrees(radians: f64) -> String {
    num((radians.to_degrees() * 1e9).round() / 1e9)
}

/// The `[mgr …]` fields of a tool's shape: its exact diameter in mm (which marks the table as
/// mgr's, in inches: `table_units`), kind, the kind's angle, tip, corner or point, and flute
/// length. [`tool_of`] reads them back.
pub fn shape_fields(tool: &super::ir::Tool) -> Vec<(String, String)> {
    use super::ir::ToolKind;
    let mut f = vec![("diameter".to_string(), num(tool.diameter))];
    let (kind, extra): (&str, Vec<(&str, String)>) = match tool.kind {
        ToolKind::Flat => ("flat", vec![]),
        ToolKind::Ball => ("ball", vec![]),
        ToolKind::V { angle, tip } => ("v", vec![("angle", degrees(angle)), ("tip", num(tip))]),
        ToolKind::Bull { corner } => ("bull", vec![("corner", num(corner))]),
        ToolKind::Drill { point } => ("drill", vec![("point", degrees(point))]),
    };
    f.push(("kind".into(), kind.into()));
    f.extend(extra.into_iter().map(|(k, v)| (k.to_string(), v)));
    f.push(("flute".into(), num(tool.flute_length)));
    f
}

/// A tool's description as a table's comment: plain ASCII, as G-code comments have it.
pub fn comment_of(tool: &super::ir::Tool) -> String {
    tool.describe().replace('°', "deg")
}

/// The field `key` of an entry as a number, when it is there.
pub fn field(e: &Entry, key: &str) -> Result<Option<f64>, String> {
    match e.fields.iter().find(|(k, _, _)| k == key) {
        None => Ok(None),
        Some((_, v, _)) => match v.parse::<f64>() {
            Ok(x) if x.is_finite() => Ok(Some(x)),
            _ => Err(format!("tool {}: `{key}={v}` is not a number", e.number)),
        },
    }
}

/// The tool an entry describes: the kind from the `kind` field (`flat`, `ball`, `v`, `bull`,
/// `drill`, with `angle` and `tip`, `corner`, `point`), else from the comment; the flute
/// length from `flute`, else 3 D but at least 10 mm; mgr's default feeds and speed.
pub fn tool_of(e: &Entry) -> Result<super::ir::Tool, String> {
    use super::ir::ToolKind;
    let d = e.diameter;
    let n = e.number;
    let c = e.comment.to_ascii_lowercase();
    let kind_name = match e.fields.iter().find(|(k, _, _)| k == "kind") {
        Some((_, v, _)) => v.to_ascii_lowercase(),
        None if c.contains("ball") => "ball".into(),
        None if c.contains("bull") => "bull".into(),
        None if c.contains("drill") => "drill".into(),
        None if ["v-bit", "vbit", "engrav"].iter().any(|w| c.contains(w)) => "v".into(),
        None => "flat".into(),
    };
    let degrees = |key: &str, default: f64| -> Result<f64, String> {
        let a = field(e, key)?
            .or_else(|| comment_angle(&c))
            .unwrap_or(default);
        if a > 0.0 && a < 180.0 {
            Ok(a.to_radians())
        } else {
            Err(format!(
                "tool {n}: the {key} must be between 0 and 180 degrees, not {a}"
            ))
        }
    };
    let kind = match kind_name.as_str() {
        "flat" => ToolKind::Flat,
        "ball" => ToolKind::Ball,
        "v" => {
            let tip = field(e, "tip")?.unwrap_or(0.0);
            if !(0.0..d).contains(&tip) {
                return Err(format!(
                    "tool {n}: the tip diameter must be from 0 to less than the diameter {d}, not {tip}"
                ));
            }
            ToolKind::V {
                angle: degrees("angle", 90.0)?,
                tip,
            }
        }
        "bull" => {
            let corner = field(e, "corner")?.unwrap_or(d / 4.0);
            if !(corner > 0.0 && corner <= d / 2.0) {
                return Err(format!(
                    "tool {n}: the corner radius must be more than 0 and at most half the diameter ({}), not {corner}",
                    d / 2.0
                ));
            }
            ToolKind::Bull { corner }
        }
        "drill" => ToolKind::Drill {
            point: degrees("point", 118.0)?,
        },
        other => {
            return Err(format!(
                "tool {n}: unknown tool kind `{other}`: expected flat, ball, v, bull or drill"
            ))
        }
    };
    let flute = match field(e, "flute")? {
        Some(f) if f > 0.0 => f,
        Some(f) => {
            return Err(format!(
                "tool {n}: the flute length must be above 0, not {f}"
            ))
        }
        None => (d * 3.0).max(10.0),
    };
    Ok(super::ir::Tool {
        kind,
        diameter: d,
        flute_length: flute,
        feed: 600.0,
        plunge: 200.0,
        spindle: 18000.0,
        number: Some(n),
    })
}

/// An angle in a comment: the number just before `°` or `deg`.
fn comment_angle(c: &str) -> Option<f64> {
    ["°", "deg"].iter().find_map(|unit| {
        let before = c[..c.find(unit)?].trim_end();
        let start = before
            .char_indices()
            .rev()
            .find(|(_, ch)| !(ch.is_ascii_digit() || *ch == '.'))
            .map_or(0, |(i, ch)| i + ch.len_utf8());
        before[start..].parse::<f64>().ok()
    })
}
