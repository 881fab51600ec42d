//! What a job tells the workshop besides its G-code: the time it takes on a machine, phase by
//! phase, in the listing, the G-code header and a JSON record (the setup sheet draws on the
//! same figures).

use std::fmt::Write;

use super::materials;
use crate::render::svg::escape as esc;
use crate::stone::export::json_string;
use crate::toolpath::ir::{Stock, Toolpath};
use crate::toolpath::time::{duration, estimate, Estimate, Machine};

/// A phase of a job as the workshop reads it: its number, name, tool (from 1), the rules of its
/// blocks, their moves, and its seconds.
pub struct PhaseTime {
    pub number: u32,
    pub name: String,
    pub tool: usize,
    pub rules: Vec<String>,
    pub moves: usize,
    pub seconds: f64,
}

/// The job's phases in cut order with their times.
pub fn phases(tp: &Toolpath, est: &Estimate) -> Vec<PhaseTime> {
    let mut out: Vec<PhaseTime> = Vec::new();
    for (b, t) in tp.blocks.iter().zip(&est.blocks) {
        match out.last_mut() {
            Some(p) if p.number == b.phase => {
                p.rules.push(b.rule.clone());
                p.moves += b.moves.len();
                p.seconds += t;
            }
            _ => out.push(PhaseTime {
                number: b.phase,
                name: b.phase_name.clone(),
                tool: tp.tool_number(b.tool) as usize,
                rules: vec![b.rule.clone()],
                moves: b.moves.len(),
                seconds: *t,
            }),
        }
    }
    out
}

/// Where the feeds came from, for the header and the sheet.
pub fn material_note(tp: &Toolpath) -> String {
    let Stock::Block { material, .. } = &tp.stock;
    match materials::find(material) {
        Some(m) => format!(
            "material {}: feeds, speeds, passes and entries the program leaves out are from mgr's table, docs/materials.md",
            m.name
        ),
        None => "the material is a name for the record: it changes no feed, speed or depth".into(),
    }
}

/// The header lines of the G-code: the material's note and the time.
pub fn gcode_notes(tp: &Toolpath, m: &Machine) -> Vec<String> {
    let est = estimate(tp, m);
    let mut out = vec![
        material_note(tp),
        format!(
            "time on {}: {} - cutting {}, rapids {}, tool changes and spin-up {}",
            m.name,
            duration(est.total()),
            duration(est.cutting),
            duration(est.rapid),
            duration(est.changes)
        ),
    ];
    for p in phases(tp, &est) {
        out.push(format!("phase {} time: {}", p.number, duration(p.seconds)));
    }
    out
}

/// The listing's lines on the job's tools' feeds and its time.
pub fn time_listing(tp: &Toolpath, m: &Machine) -> String {
    let est = estimate(tp, m);
    let mut out = String::new();
    for (i, t) in tp.tools.iter().enumerate() {
        let _ = writeln!(
            out,
            "tool {}: feed {:.0} mm/min, plunge {:.0} mm/min, {:.0} rpm",
            tp.tool_number(i),
            t.feed,
            t.plunge,
            t.spindle
        );
    }
    let _ = writeln!(out, "{}", material_note(tp));
    let _ = writeln!(
        out,
        "time on {}: {} ({:.1} s: cutting {:.1} s, rapids {:.1} s, tool changes and spin-up {:.1} s)",
        m.name,
        duration(est.total()),
        est.total(),
        est.cutting,
        est.rapid,
        est.changes
    );
    for p in phases(tp, &est) {
        let _ = writeln!(
            out,
            "phase {} ({}): {} ({:.1} s)",
            p.number,
            p.name,
            duration(p.seconds),
            p.seconds
        );
    }
    out
}

/// Three decimals, never `-0.000`.
fn num(x: f64) -> String {
    let s = format!("{x:.3}");
    match s.strip_prefix('-') {
        Some(r) if r.chars().all(|c| c == '0' || c == '.') => r.to_string(),
        _ => s,
    }
}

/// The job as a JSON record: stock, machine, tools with their feeds, phases with their rules,
/// moves and seconds, and the times in all.
pub fn json(tp: &Toolpath, m: &Machine) -> String {
    let est = estimate(tp, m);
    let Stock::Block {
        width,
        depth,
        thickness,
        material,
    } = &tp.stock;
    let mut s = String::from("{\n");
    let _ = writeln!(
        s,
        "  \"stock\": {{\"width\": {}, \"depth\": {}, \"thickness\": {}, \"material\": {}, \"zero\": \"top face, lower left corner\"}},",
        num(*width),
        num(*depth),
        num(*thickness),
        json_string(material)
    );
    let _ = writeln!(s, "  \"safe_z\": {},", num(tp.safe_z));
    let _ = writeln!(s, "  \"machine\": {},", json_string(&m.name));
    s.push_str("  \"tools\": [\n");
    for (i, t) in tp.tools.iter().enumerate() {
        let _ = write!(
            s,
            "    {{\"number\": {}, \"tool\": {}, \"diameter\": {}, \"flute_length\": {}, \"feed\": {}, \"plunge\": {}, \"spindle\": {}}}",
            tp.tool_number(i),
            json_string(&t.describe()),
            num(t.diameter),
            num(t.flute_length),
            num(t.feed),
            num(t.plunge),
            num(t.spindle)
        );
        s.push_str(if i + 1 < tp.tools.len() { ",\n" } else { "\n" });
    }
    s.push_str("  ],\n  \"phases\": [\n");
    let ps = phases(tp, &est);
    for (i, p) in ps.iter().enumerate() {
        let rules: Vec<String> = p.rules.iter().map(|r| json_string(r)).collect();
        let _ = write!(
            s,
            "    {{\"number\": {}, \"name\": {}, \"tool\": {}, \"rules\": [{}], \"moves\": {}, \"seconds\": {}}}",
            p.number,
            json_string(&p.name),
            p.tool,
            rules.join(", "),
            p.moves,
            num(p.seconds)
        );
        s.push_str(if i + 1 < ps.len() { ",\n" } else { "\n" });
    }
    let _ = write!(
        s,
        "  ],\n  \"seconds\": {{\"total\": {}, \"cutting\": {}, \"rapid\": {}, \"changes\": {}}}\n}}\n",
        num(est.total()),
        num(est.cutting),
        num(est.rapid),
        num(est.changes)
    );
    s
}

/// The deepest point each phase reaches, mm below the top.
fn deepest(tp: &Toolpath, phase: u32) -> f64 {
    tp.blocks
        .iter()
        .filter(|b| b.phase == phase)
        .flat_map(|b| &b.moves)
        .map(|m| -m.end().z)
        .fold(0.0, f64::max)
}

/// Tool `i`'s flutes, when the program or its library gave them, and where its cutting data
/// came from.
fn sheet_of(tp: &Toolpath, i: usize) -> (Option<u32>, String) {
    match tp.sheet(i) {
        Some(t) => (t.flutes, t.cutting_data.clone()),
        None => (None, "the G-code".to_string()),
    }
}

/// The setup sheet: what a workshop prints for the operator — the stock and where its zero is,
/// the machine and the time, the tools by number with their flutes and feeds and where the
/// feeds came from, the phases in cut order
/// with tool, depth, rules and time, and the toolpath picture (`NAME.svg`, written beside it).
pub fn html(tp: &Toolpath, m: &Machine, name: &str) -> String {
    let est = estimate(tp, m);
    let Stock::Block {
        width,
        depth,
        thickness,
        material,
    } = &tp.stock;
    let mut s = String::new();
    let _ = write!(
        s,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>Setup sheet: {n}</title>\n<style>\nbody {{ font-family: sans-serif; margin: 2em; color: #111; }}\ntable {{ border-collapse: collapse; margin: 0.5em 0 1.5em; }}\nth, td {{ border: 1px solid #999; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }}\nth {{ background: #eee; }}\nimg {{ max-width: 100%; border: 1px solid #ccc; }}\n@media print {{ body {{ margin: 0.5cm; }} }}\n</style>\n</head>\n<body>\n<h1>Setup sheet: {n}</h1>\n",
        n = esc(name)
    );
    s.push_str("<section id=\"stock\">\n<h2>Stock</h2>\n<table>\n");
    let rows = [
        (
            "block",
            format!("{width} × {depth} × {thickness} mm of {}", esc(material)),
        ),
        (
            "zero",
            "x = 0, y = 0 at the block's lower left corner; z = 0 on its top face, cuts below it"
                .to_string(),
        ),
        ("safe height", format!("{} mm above the top", tp.safe_z)),
        ("cutting data", esc(&material_note(tp))),
    ];
    for (k, v) in rows {
        let _ = writeln!(s, "<tr><th>{k}</th><td>{v}</td></tr>");
    }
    s.push_str(
        "</table>\n</section>\n<section id=\"machine\">\n<h2>Machine and time</h2>\n<table>\n",
    );
    let _ = writeln!(
        s,
        "<tr><th>machine</th><td>{}</td></tr>\n<tr><th>total</th><td id=\"total\">{}</td></tr>\n<tr><th>cutting</th><td>{}</td></tr>\n<tr><th>rapids</th><td>{}</td></tr>\n<tr><th>tool changes and spin-up</th><td>{}</td></tr>",
        esc(&m.name),
        duration(est.total()),
        duration(est.cutting),
        duration(est.rapid),
        duration(est.changes)
    );
    s.push_str("</table>\n</section>\n<section id=\"tools\">\n<h2>Tools</h2>\n<table>\n<tr><th>T</th><th>tool</th><th>flutes</th><th>flute length</th><th>feed</th><th>plunge</th><th>spindle</th><th>cutting data from</th></tr>\n");
    for (i, t) in tp.tools.iter().enumerate() {
        let (flutes, from) = sheet_of(tp, i);
        let flutes = flutes.map_or("—".to_string(), |n| n.to_string());
        let _ = writeln!(
            s,
            "<tr><td>T{}</td><td>{}</td><td>{flutes}</td><td>{:.1} mm</td><td>{:.0} mm/min</td><td>{:.0} mm/min</td><td>{:.0} rpm</td><td>{}</td></tr>",
            tp.tool_number(i),
            esc(&t.describe()),
            t.flute_length,
            t.feed,
            t.plunge,
            t.spindle,
            esc(&from)
        );
    }
    s.push_str("</table>\n</section>\n<section id=\"phases\">\n<h2>Phases in cut order</h2>\n<table>\n<tr><th>phase</th><th>name</th><th>tool</th><th>deepest</th><th>what it cuts</th><th>moves</th><th>time</th></tr>\n");
    for p in phases(tp, &est) {
        let rules: Vec<String> = p.rules.iter().map(|r| esc(r)).collect();
        let _ = writeln!(
            s,
            "<tr><td>{}</td><td>{}</td><td>T{}</td><td>{:.2} mm</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            p.number,
            esc(&p.name),
            p.tool,
            deepest(tp, p.number),
            rules.join("<br>"),
            p.moves,
            duration(p.seconds)
        );
    }
    let _ = write!(
        s,
        "</table>\n</section>\n<section id=\"toolpath\">\n<h2>Toolpath</h2>\n<img src=\"{n}.svg\" alt=\"the toolpath of {n}, phase by phase\">\n</section>\n</body>\n</html>\n",
        n = esc(name)
    );
    s
}

/// The setup sheet's content as lines of text, for its picture (`NAME.setup.png`): the same
/// stock, zero, machine, times, tools and phases as the page.
pub fn lines(tp: &Toolpath, m: &Machine, name: &str) -> Vec<String> {
    let est = estimate(tp, m);
    let Stock::Block {
        width,
        depth,
        thickness,
        material,
    } = &tp.stock;
    let mut out = vec![
        format!("Setup sheet: {name}"),
        String::new(),
        format!("Stock: block {width} x {depth} x {thickness} mm of {material}"),
        "Zero: x = 0, y = 0 at the lower left corner; z = 0 on the top face".to_string(),
        format!("Safe height: {} mm above the top", tp.safe_z),
        format!(
            "Machine: {}; time {} (cutting {}, rapids {}, changes {})",
            m.name,
            duration(est.total()),
            duration(est.cutting),
            duration(est.rapid),
            duration(est.changes)
        ),
        String::new(),
        "Tools".to_string(),
    ];
    for (i, t) in tp.tools.iter().enumerate() {
        let (flutes, from) = sheet_of(tp, i);
        let flutes = flutes.map_or("flutes not given".to_string(), |n| format!("{n} flutes"));
        out.push(format!(
            "T{}  {}, {flutes}, flute length {:.1} mm",
            tp.tool_number(i),
            t.describe(),
            t.flute_length,
        ));
        out.push(format!(
            "    feed {:.0} mm/min, plunge {:.0} mm/min, {:.0} rpm; from {from}",
            t.feed, t.plunge, t.spindle
        ));
    }
    out.push(String::new());
    out.push("Phases in cut order".to_string());
    for p in phases(tp, &est) {
        out.push(format!(
            "{}  {}  T{}  deepest {:.2} mm  {} moves  {}",
            p.number,
            p.name,
            p.tool,
            deepest(tp, p.number),
            p.moves,
            duration(p.seconds)
        ));
    }
    out
}
