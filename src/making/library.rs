//! The workshop's tool library: numbered tools with their cutting data per material, as a
//! program binds them (`tool(3, "v", 6mm, angle: 60deg, feeds: [feeds("marble", …)])`) and as
//! a LinuxCNC tool table holds them (`crate::toolpath::table`: number and diameter in the
//! table's words, the rest in the comment's `[mgr …]` fields).

use super::{materials, Given, MaterialFeeds};
use crate::diag::Diagnostic;
use crate::toolpath::ir::Tool;
use crate::toolpath::table::{self, Entry};

/// A tool of a library: the tool (its `number` set), the cutting data given on it, and its
/// cutting data per material.
#[derive(Debug, Clone, PartialEq)]
pub struct LibraryTool {
    pub tool: Tool,
    pub given: Given,
    pub feeds: Vec<MaterialFeeds>,
}

use table::{degrees, num};

/// The `key=value` fields of one cutting data, each key after `prefix`.
fn given_fields(prefix: &str, g: &Given, out: &mut Vec<(String, String)>) {
    let mut put = |k: &str, v: Option<String>| {
        if let Some(v) = v {
            out.push((format!("{prefix}{k}"), v));
        }
    };
    put("feed", g.feed.map(num));
    put("plunge", g.plunge.map(num));
    put("spindle", g.spindle.map(num));
    put("stepdown", g.stepdown.map(num));
    put("stepover", g.stepover.map(num));
    put("ramp", g.ramp.map(degrees));
}

/// The library as a LinuxCNC tool table, diameters in inches (the unit `rs274` reads), sorted
/// by number.
pub fn to_table(tools: &[LibraryTool]) -> String {
    let mut sorted: Vec<&LibraryTool> = tools.iter().collect();
    sorted.sort_by_key(|t| t.tool.number);
    let mut out = String::new();
    for t in sorted {
        let tool = &t.tool;
        let mut f = table::shape_fields(tool);
        if let Some(n) = t.given.flutes {
            f.push(("flutes".into(), n.to_string()));
        }
        given_fields("", &t.given, &mut f);
        for m in &t.feeds {
            given_fields(&format!("{}.", m.material), &m.given, &mut f);
        }
        let n = tool.number.unwrap_or(0);
        out.push_str(&table::line(
            n,
            tool.diameter,
            true,
            &table::comment_of(tool),
            &f,
        ));
    }
    out
}

fn bad_field(e: &Entry, key: &str, why: String) -> Diagnostic {
    let span = e
        .fields
        .iter()
        .find(|(k, _, _)| k == key)
        .map_or(e.span, |(_, _, s)| *s);
    Diagnostic::error("mgr::tools::table", why)
        .with_label(span, "this field")
        .with_help("mgr's fields are kind, angle, tip, corner, point, diameter, flute, flutes, and feed, plunge, spindle, stepdown, stepover, ramp, each alone or after a material and a dot (`marble.feed=400`)")
}

/// Cutting data field `key` (`feed`, …, `ramp`) of an entry into `g`; `false` when `key` is
/// not one of them.
fn read_given(
    e: &Entry,
    field: &str,
    key: &str,
    v: &str,
    g: &mut Given,
) -> Result<bool, Diagnostic> {
    let value = match v.parse::<f64>() {
        Ok(x) if x.is_finite() && x > 0.0 => x,
        _ => {
            return Err(bad_field(
                e,
                field,
                format!("tool {}: `{field}={v}` is not a number above 0", e.number),
            ))
        }
    };
    match key {
        "feed" => g.feed = Some(value),
        "plunge" => g.plunge = Some(value),
        "spindle" => g.spindle = Some(value),
        "stepdown" => g.stepdown = Some(value),
        "stepover" => g.stepover = Some(value),
        "ramp" if value <= 90.0 => g.ramp = Some(value.to_radians()),
        "ramp" => {
            return Err(bad_field(
                e,
                field,
                format!("tool {}: the ramp `{v}` is more than 90°", e.number),
            ))
        }
        _ => return Ok(false),
    }
    Ok(true)
}

/// The tools of a LinuxCNC tool table (diameters in inches when `inch`); see [`to_table`] for
/// what mgr's fields hold. Errors point into `text`.
pub fn from_table(text: &str, inch: bool) -> Result<Vec<LibraryTool>, Diagnostic> {
    let mut out = Vec::new();
    for e in table::parse(text, inch)? {
        let mut tool = table::tool_of(&e).map_err(|why| {
            Diagnostic::error("mgr::tools::table", why)
                .with_label(e.span, "this tool")
                .with_help("a tool's kind is flat, ball, v, bull or drill")
        })?;
        let mut given = Given::default();
        let mut feeds: Vec<MaterialFeeds> = Vec::new();
        for (k, v, _) in &e.fields {
            match k.split_once('.') {
                None => match k.as_str() {
                    "kind" | "angle" | "tip" | "corner" | "point" | "diameter" | "flute" => {}
                    "flutes" => match v.parse::<u32>() {
                        Ok(n) if (1..=16).contains(&n) => given.flutes = Some(n),
                        _ => {
                            return Err(bad_field(
                                &e,
                                k,
                                format!(
                                    "tool {}: `flutes={v}` is not a whole number from 1 to 16",
                                    e.number
                                ),
                            ))
                        }
                    },
                    key => {
                        if !read_given(&e, k, key, v, &mut given)? {
                            return Err(bad_field(
                                &e,
                                k,
                                format!("tool {}: `{k}` is not one of mgr's fields", e.number),
                            ));
                        }
                    }
                },
                Some((material, key)) => {
                    let Some(m) = materials::find(material) else {
                        return Err(bad_field(
                            &e,
                            k,
                            format!(
                                "tool {}: there is no material \"{material}\" in mgr's table",
                                e.number
                            ),
                        )
                        .with_help(format!("the table has {}", materials::names())));
                    };
                    let at = match feeds.iter().position(|f| f.material == m.name) {
                        Some(i) => i,
                        None => {
                            feeds.push(MaterialFeeds {
                                material: m.name,
                                given: Given::default(),
                            });
                            feeds.len() - 1
                        }
                    };
                    if !read_given(&e, k, key, v, &mut feeds[at].given)? {
                        return Err(bad_field(&e, k, format!("tool {}: `{key}` is not one of the cutting data (feed, plunge, spindle, stepdown, stepover, ramp)", e.number)));
                    }
                }
            }
        }
        tool.feed = given.feed.unwrap_or(Given::DEFAULT_FEED);
        tool.plunge = given.plunge.unwrap_or(Given::DEFAULT_PLUNGE);
        tool.spindle = given.spindle.unwrap_or(Given::DEFAULT_SPINDLE);
        out.push(LibraryTool { tool, given, feeds });
    }
    Ok(out)
}

/// The first two tools of `tools` that have one number, when two do.
pub fn duplicate(tools: &[LibraryTool]) -> Option<(&LibraryTool, &LibraryTool)> {
    tools.iter().enumerate().find_map(|(i, a)| {
        tools[i + 1..]
            .iter()
            .find(|b| b.tool.number == a.tool.number)
            .map(|b| (a, b))
    })
}
