//! The unit of a LinuxCNC tool table's diameters. LinuxCNC reads a table in the machine's
//! units, which the table does not say, so a table is read in a unit only when it says so
//! itself or the user does: mgr's own tables say it (each tool line's `[mgr …]` part carries
//! the exact diameter in mm beside `D` in inches), any other needs the unit given. Diameters a
//! stone router cannot hold are warned about: the sign of a table read in the wrong unit.

use super::table;
use crate::diag::{Diagnostic, Span};

/// The unit a table's `D` words are in.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TableUnit {
    Mm,
    Inch,
}

impl TableUnit {
    /// As the flag takes it.
    fn name(self) -> &'static str {
        match self {
            TableUnit::Mm => "mm",
            TableUnit::Inch => "inch",
        }
    }

    /// As a sentence says it.
    fn plural(self) -> &'static str {
        match self {
            TableUnit::Mm => "mm",
            TableUnit::Inch => "inches",
        }
    }
}

/// The largest and smallest diameters of a stone router's tools, in mm: a surfacing bit is
/// under 100 mm, an engraving tip over 0.05 mm.
pub const PLAUSIBLE_MM: (f64, f64) = (0.05, 100.0);

/// Whether mgr wrote the table: it has tools, and each tool line's `[mgr …]` part gives its
/// diameter in mm.
pub fn written_by_mgr(text: &str) -> bool {
    match table::parse(text, true) {
        Ok(entries) => {
            !entries.is_empty()
                && entries
                    .iter()
                    .all(|e| e.fields.iter().any(|(k, _, _)| k == "diameter"))
        }
        Err(_) => false,
    }
}

/// The unit to read `text` in, and a warning when `given` is overruled. mgr's own tables are
/// in inches whatever `given` says (their exact millimetres come along); another table in
/// `given`, or without it the error `mgr::tools::table-units`, whose help names `flag`.
/// Diagnostics point into `text` (the caller names its file).
pub fn unit_of(
    text: &str,
    given: Option<TableUnit>,
    flag: &str,
) -> Result<(TableUnit, Option<Diagnostic>), Diagnostic> {
    if written_by_mgr(text) {
        let note = (given == Some(TableUnit::Mm)).then(|| {
            Diagnostic::warning(
                "mgr::tools::table-units",
                format!("`{flag} mm` is not taken: mgr wrote this table, in inches"),
            )
            .with_label(
                first_line(text),
                "each tool's `[mgr …]` gives its diameter in mm",
            )
            .with_help(format!("leave out `{flag}` for mgr's own tables"))
        });
        return Ok((TableUnit::Inch, note));
    }
    match given {
        Some(u) => Ok((u, None)),
        None => Err(Diagnostic::error(
            "mgr::tools::table-units",
            "the tool table does not say whether its diameters are in mm or inches",
        )
        .with_label(first_line(text), "a LinuxCNC table is in the machine's units")
        .with_help(format!(
            "give `{flag} mm` or `{flag} inch`: the units of the machine it is from (its INI's `[TRAJ]LINEAR_UNITS`)"
        ))),
    }
}

/// A warning for each tool whose diameter, read in `unit`, is out of [`PLAUSIBLE_MM`]; the
/// help names `flag` with the other unit when that one would make it plausible.
pub fn implausible(text: &str, unit: TableUnit, flag: &str) -> Vec<Diagnostic> {
    let Ok(entries) = table::parse(text, unit == TableUnit::Inch) else {
        return Vec::new();
    };
    let (low, high) = PLAUSIBLE_MM;
    let other = match unit {
        TableUnit::Mm => (TableUnit::Inch, 25.4),
        TableUnit::Inch => (TableUnit::Mm, 1.0 / 25.4),
    };
    let fits = |d: f64| (low..=high).contains(&d);
    entries
        .iter()
        .filter(|e| !fits(e.diameter))
        .map(|e| {
            let d = mm(e.diameter);
            let (what, bound) = if e.diameter > high {
                ("larger than a stone router's tools", high)
            } else {
                ("smaller than a stone router's tools", low)
            };
            let w = Diagnostic::warning(
                "mgr::tools::implausible-diameter",
                format!(
                    "tool {}'s diameter reads as {d} mm in {}: {what} ({} mm)",
                    e.number,
                    unit.plural(),
                    mm(bound)
                ),
            )
            .with_label(e.span, "this tool");
            let in_other = e.diameter * other.1;
            if fits(in_other) && !written_by_mgr(text) {
                w.with_help(format!(
                    "in {} it would be {} mm: is the table in {}? (`{flag} {}`)",
                    other.0.plural(),
                    mm(in_other),
                    other.0.plural(),
                    other.0.name()
                ))
            } else {
                w.with_help("check the tool's `D` word")
            }
        })
        .collect()
}

/// A length in mm as the diagnostics print it: at most four decimals, no trailing zeros.
fn mm(x: f64) -> String {
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "0" {
        format!("{x:.1e}")
    } else {
        s.to_string()
    }
}

/// The first line of the text, where a diagnostic about the whole table points.
fn first_line(text: &str) -> Span {
    Span::new(0, text.lines().next().unwrap_or("").len())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mgrs_own_table_says_inches_and_another_needs_the_unit() {
        let mgr = "T1 P1 D0.23622047 Z+0.000000 ;flat [mgr diameter=6 kind=flat flute=18]\n";
        assert!(written_by_mgr(mgr));
        assert_eq!(unit_of(mgr, None, "--u").unwrap().0, TableUnit::Inch);
        assert!(unit_of(mgr, Some(TableUnit::Mm), "--u")
            .unwrap()
            .1
            .is_some());
        let other = "T1 P1 D6 ;flat\n";
        assert!(!written_by_mgr(other));
        assert!(unit_of(other, None, "--u").is_err());
        assert_eq!(
            unit_of(other, Some(TableUnit::Mm), "--u").unwrap().0,
            TableUnit::Mm
        );
    }

    #[test]
    fn diameters_out_of_a_routers_range_are_warned_about() {
        let t = "T1 P1 D6 ;a\nT2 P2 D0.04 ;b\nT3 P3 D101 ;c\nT4 P4 D0.05 ;d\nT5 P5 D100 ;e\n";
        let ws = implausible(t, TableUnit::Mm, "--u");
        let numbers: Vec<bool> = ws.iter().map(|w| w.message.contains("tool 2")).collect();
        assert_eq!(numbers, [true, false]);
        assert!(ws[1].message.contains("tool 3"));
        // In inches 6, 101 and 100 are too large; 0.04 inch is 1.016 mm and 0.05 inch
        // 1.27 mm, plausible.
        let ws = implausible(t, TableUnit::Inch, "--u");
        let numbers: Vec<u32> = ws
            .iter()
            .filter_map(|w| {
                w.message
                    .split(' ')
                    .nth(1)?
                    .split('\'')
                    .next()?
                    .parse()
                    .ok()
            })
            .collect();
        assert_eq!(numbers, [1, 3, 5], "{ws:?}");
        assert!(ws[0]
            .help
            .as_deref()
            .unwrap_or("")
            .contains("in mm it would be 6 mm"));
    }
}
