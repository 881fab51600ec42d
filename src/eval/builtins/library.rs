//! The tool library in the language: `tool` (a numbered tool with its feeds per material),
//! `feeds` (one material's), `tools` (a LinuxCNC tool table read) and `numbered` (a tool of a
//! library by its number).

use std::rc::Rc;

use super::making::{making, tool_numbered, R};
use super::{opt, req, Args, Builtin, Ty, RANGE, TYPE};
use crate::diag::Diagnostic;
use crate::eval::interp::Interp;
use crate::eval::value::Value;
use crate::making::library::LibraryTool;
use crate::making::{materials, Making, MaterialFeeds};
use crate::toolpath::ir::ToolKind;
use crate::toolpath::table::MAX_NUMBER;

/// `tool(number, kind, diameter, …)`: a tool of the workshop's library.
fn tool(_: &mut Interp, a: &Args) -> R {
    let number = a.int_in(a.slot("number"), 0, i64::from(MAX_NUMBER))? as u32;
    let at_kind = a.slot("kind");
    let d_at = a.slot("diameter");
    let d = a.length(d_at)?;
    if !(d.is_finite() && d > 0.0) {
        return Err(a.error(d_at, RANGE, "`diameter` must be greater than 0"));
    }
    let angle = |name: &str, default: f64| -> Result<f64, Diagnostic> {
        let i = a.slot(name);
        let x = if a.has(i) {
            a.angle(i)?
        } else {
            default.to_radians()
        };
        if x > 0.0 && x < std::f64::consts::PI {
            Ok(x)
        } else {
            Err(a.error(i, RANGE, format!("`{name}` must be between 0° and 180°")))
        }
    };
    let length = |name: &str| -> Result<Option<f64>, Diagnostic> {
        let i = a.slot(name);
        if a.has(i) {
            a.length(i).map(Some)
        } else {
            Ok(None)
        }
    };
    let kind = match &*a.string(at_kind)? {
        "flat" => ToolKind::Flat,
        "ball" => ToolKind::Ball,
        "v" => {
            let tip = length("tip")?.unwrap_or(0.0);
            if !(0.0..d).contains(&tip) {
                return Err(a.error(
                    a.slot("tip"),
                    RANGE,
                    "`tip` must be from 0 to less than the diameter",
                ));
            }
            ToolKind::V {
                angle: angle("angle", 90.0)?,
                tip,
            }
        }
        "bull" => {
            let corner = length("corner")?.unwrap_or(d / 4.0);
            if !(corner > 0.0 && corner <= d / 2.0) {
                return Err(a.error(
                    a.slot("corner"),
                    RANGE,
                    "`corner` must be above 0 and at most half the diameter",
                ));
            }
            ToolKind::Bull { corner }
        }
        "drill" => ToolKind::Drill {
            point: angle("point", 118.0)?,
        },
        other => {
            return Err(a.error(
                at_kind,
                RANGE,
                format!(
                    "`kind` is \"flat\", \"ball\", \"v\", \"bull\" or \"drill\", found \"{other}\""
                ),
            ))
        }
    };
    let mut feeds: Vec<MaterialFeeds> = Vec::new();
    let at_feeds = a.slot("feeds");
    if a.has(at_feeds) {
        for v in a.list(at_feeds)?.iter() {
            let feed = match v {
                Value::Making(m) => match m.as_ref() {
                    Making::Feeds(f) => Some(*f),
                    _ => None,
                },
                _ => None,
            };
            let Some(f) = feed else {
                return Err(a.error(
                    at_feeds,
                    TYPE,
                    format!(
                        "`feeds` holds `feeds(\"marble\", …)` values, found {}",
                        v.type_name()
                    ),
                ));
            };
            if feeds.iter().any(|g| g.material == f.material) {
                return Err(a.error(
                    at_feeds,
                    RANGE,
                    format!("the feeds in {} are given twice", f.material),
                ));
            }
            feeds.push(f);
        }
    }
    tool_numbered(a, kind, d, Some(number), feeds)
}

/// `feeds(material, feed, plunge, spindle, stepdown, stepover, ramp)`: a library tool's
/// cutting data in one material.
fn feeds(_: &mut Interp, a: &Args) -> R {
    let at = a.slot("material");
    let name = a.string(at)?;
    let Some(m) = materials::find(&name) else {
        return Err(a
            .error(
                at,
                "mgr::making::unknown-material",
                format!("there is no material \"{name}\" in mgr's table"),
            )
            .with_help(format!("the table has {}", materials::names())));
    };
    let mut given = super::making::given(a)?;
    let i = a.slot("stepover");
    if a.has(i) {
        let s = a.length(i)?;
        if !(s.is_finite() && s > 0.0) {
            return Err(a.error(i, RANGE, "`stepover` must be greater than 0"));
        }
        given.stepover = Some(s);
    }
    making(Making::Feeds(MaterialFeeds {
        material: m.name,
        given,
    }))
}

/// The library tools of a value: a tool, or a list of them.
pub fn library_tools(v: &Value) -> Option<Vec<LibraryTool>> {
    match v {
        Value::Making(m) => match m.as_ref() {
            Making::Tool(t, g, f) => Some(vec![LibraryTool {
                tool: t.clone(),
                given: *g,
                feeds: f.clone(),
            }]),
            _ => None,
        },
        Value::List(items) => {
            let mut out = Vec::new();
            for v in items.iter() {
                out.extend(library_tools(v)?);
            }
            Some(out)
        }
        _ => None,
    }
}

fn tool_value(t: LibraryTool) -> Value {
    Value::Making(Rc::new(Making::Tool(t.tool, t.given, t.feeds)))
}

/// `tools(file, units)`: the tools of a LinuxCNC tool table beside the program.
fn tools(i: &mut Interp, a: &Args) -> R {
    let at = a.slot("file");
    let name = a.string(at)?;
    let at_units = a.slot("units");
    let inch = if a.has(at_units) {
        match &*a.string(at_units)? {
            "in" | "inch" => true,
            "mm" => false,
            other => {
                return Err(a.error(
                    at_units,
                    RANGE,
                    format!("`units` is \"in\" or \"mm\", found \"{other}\""),
                ))
            }
        }
    } else {
        true
    };
    let file = i
        .loader
        .read_beside(&name, &i.file())
        .map_err(|d| d.with_label(a.span(at), "this file"))?;
    let list =
        crate::making::library::from_table(&file.text, inch).map_err(|d| d.in_file(&file))?;
    Ok(Value::List(Rc::new(
        list.into_iter().map(tool_value).collect(),
    )))
}

/// `numbered(library, number)`: the tool of that number.
fn numbered(_: &mut Interp, a: &Args) -> R {
    let at = a.slot("library");
    let Some(lib) = a.value(at).and_then(library_tools) else {
        return Err(a.error(at, TYPE, "`library` must be a list of tools"));
    };
    if let Some((_, b)) = crate::making::library::duplicate(&lib) {
        return Err(a
            .error(
                at,
                "mgr::tools::duplicate-number",
                format!(
                    "the library has two tools numbered {}",
                    b.tool.number.unwrap_or(0)
                ),
            )
            .with_help("give each tool its own number"));
    }
    let at_n = a.slot("number");
    let n = a.int_in(at_n, 0, i64::from(MAX_NUMBER))? as u32;
    match lib.into_iter().find(|t| t.tool.number == Some(n)) {
        Some(t) => Ok(tool_value(t)),
        None => {
            let v = a.value(at).and_then(library_tools).unwrap_or_default();
            let mut sorted: Vec<u32> = v.iter().filter_map(|t| t.tool.number).collect();
            sorted.sort_unstable();
            let numbers: Vec<String> = sorted.iter().map(|n| format!("T{n}")).collect();
            Err(a
                .error(
                    at_n,
                    "mgr::tools::unknown-number",
                    format!("the library has no tool numbered {n}"),
                )
                .with_help(if numbers.is_empty() {
                    "the library has no numbered tools".to_string()
                } else {
                    format!("it has {}", numbers.join(", "))
                }))
        }
    }
}

pub static BUILTINS: &[Builtin] = &[
    Builtin { name: "tool", params: &[req("number", Ty::Number), req("kind", Ty::Str), req("diameter", Ty::Length), opt("angle", Ty::Angle), opt("tip", Ty::Length), opt("corner", Ty::Length), opt("point", Ty::Angle), opt("flute", Ty::Length), opt("flutes", Ty::Number), opt("feed", Ty::Number), opt("plunge", Ty::Number), opt("spindle", Ty::Number), opt("feeds", Ty::List)], variadic: false, ret: Ty::Any, doc: "a tool of the workshop's library: its number (the G-code's T word), kind (\"flat\", \"ball\", \"v\", \"bull\", \"drill\"), diameter, angle, tip, corner, point, flute length, flutes, and `feeds: [feeds(\"marble\", ...)]` per material, which win over the material table", run: tool },
    Builtin { name: "feeds", params: &[req("material", Ty::Str), opt("feed", Ty::Number), opt("plunge", Ty::Number), opt("spindle", Ty::Number), opt("stepdown", Ty::Length), opt("stepover", Ty::Length), opt("ramp", Ty::Angle)], variadic: false, ret: Ty::Any, doc: "a library tool's cutting data in a material of the table", run: feeds },
    Builtin { name: "tools", params: &[req("file", Ty::Str), opt("units", Ty::Str)], variadic: false, ret: Ty::List, doc: "the tools of a LinuxCNC tool table beside the program (diameters in inches unless `units: \"mm\"`)", run: tools },
    Builtin { name: "numbered", params: &[req("library", Ty::Any), req("number", Ty::Number)], variadic: false, ret: Ty::Any, doc: "the tool of a library (a list of tools) with this number", run: numbered },
];
