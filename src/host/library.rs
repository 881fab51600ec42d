//! A tool library loaded from a file: a `.mgr` program whose top-level bindings are `tool(…)`s
//! (or lists of them), or a LinuxCNC tool table. What `mgr tools` lists and exports and
//! `mgr sim --tools` takes its tools' shapes from.

use std::sync::Arc;

use crate::diag::{Diagnostic, SourceFile};
use crate::eval::builtins::library::library_tools;
use crate::making::library::{from_table, LibraryTool};

/// The library in `file`: a `.tbl` (diameters in inches when `inch`) or a `.mgr` program. A
/// program's numbered tools are gathered from its top-level bindings, in the order of their
/// numbers; the same tool bound twice counts once, two tools of one number are
/// `mgr::tools::duplicate-number` pointing at both bindings.
pub fn load(file: &Arc<SourceFile>, inch: bool) -> Result<Vec<LibraryTool>, Vec<Diagnostic>> {
    if file.name.to_ascii_lowercase().ends_with(".tbl") {
        return from_table(&file.text, inch).map_err(|d| vec![d.in_file(file)]);
    }
    let outcome = crate::eval::run_source(file, crate::eval::Loader::default());
    if outcome.has_errors() {
        return Err(outcome.diagnostics);
    }
    let Some(env) = outcome.env else {
        return Ok(Vec::new());
    };
    let (program, _) = crate::syntax::parse(file);
    let span_of = |name: &str| {
        program.stmts.iter().find_map(|s| match &s.kind {
            crate::syntax::ast::StmtKind::Let { name: n, .. } if n.name == name => Some(s.span),
            _ => None,
        })
    };
    let mut found: Vec<(String, LibraryTool)> = Vec::new();
    for name in env.own_names() {
        let Some(tools) = env.own(&name).as_ref().and_then(library_tools) else {
            continue;
        };
        for t in tools.into_iter().filter(|t| t.tool.number.is_some()) {
            match found.iter().find(|(_, f)| f.tool.number == t.tool.number) {
                Some((_, f)) if *f == t => {}
                Some((other, _)) => {
                    let n = t.tool.number.unwrap_or(0);
                    let mut d = Diagnostic::error(
                        "mgr::tools::duplicate-number",
                        format!("`{other}` and `{name}` hold two tools numbered {n}"),
                    )
                    .with_help("give each tool of the library its own number");
                    for (who, label) in [
                        (other.as_str(), "one here"),
                        (name.as_str(), "another here"),
                    ] {
                        if let Some(s) = span_of(who) {
                            d = d.with_label(s, label);
                        }
                    }
                    return Err(vec![d.in_file(file)]);
                }
                None => found.push((name.clone(), t)),
            }
        }
    }
    let mut tools: Vec<LibraryTool> = found.into_iter().map(|(_, t)| t).collect();
    tools.sort_by_key(|t| t.tool.number);
    Ok(tools)
}

/// The library as `mgr tools` lists it: a line per tool, then its feeds per material.
pub fn listing(tools: &[LibraryTool]) -> String {
    let mut out = String::new();
    for t in tools {
        let flutes = t
            .given
            .flutes
            .map_or(String::new(), |n| format!(", {n} flutes"));
        out.push_str(&format!(
            "T{}: {}, flute length {} mm{flutes}\n",
            t.tool.number.unwrap_or(0),
            t.tool.describe(),
            crate::eval::value::trim(t.tool.flute_length)
        ));
        for f in &t.feeds {
            let g = &f.given;
            let parts: Vec<String> = [
                g.feed
                    .map(|x| format!("feed {} mm/min", crate::eval::value::trim(x))),
                g.plunge
                    .map(|x| format!("plunge {} mm/min", crate::eval::value::trim(x))),
                g.spindle
                    .map(|x| format!("{} rpm", crate::eval::value::trim(x))),
                g.stepdown
                    .map(|x| format!("{} mm a pass", crate::eval::value::trim(x))),
                g.stepover
                    .map(|x| format!("stepover {} mm", crate::eval::value::trim(x))),
                g.ramp
                    .map(|x| format!("ramp {}°", crate::eval::value::trim(x.to_degrees()))),
            ]
            .into_iter()
            .flatten()
            .collect();
            out.push_str(&format!("  in {}: {}\n", f.material, parts.join(", ")));
        }
    }
    out
}
