//! The `mgr sim` specs: tools (`N=KIND:D[:EXTRA]`, `*=` for the rest), LinuxCNC tool tables,
//! the block.

use super::super::ir::{Stock, Tool, ToolKind};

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
            number: None,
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

/// The `--tool` specs: `N=...` for tool N, `*=...` for every tool not listed.
pub fn parse_tools(specs: &[String]) -> Result<super::Tools, (String, String)> {
    let mut tools = super::Tools::default();
    for s in specs {
        let fail = |why: String| (s.clone(), why);
        match s.trim().split_once('=') {
            Some((n, rest)) if n.trim() == "*" => {
                if tools.others.is_some() {
                    return Err(fail("`*=` is given twice".into()));
                }
                let (_, t) = parse_tool_spec(&format!("0={rest}"))
                    .map_err(|w| fail(w.replace("tool 0:", "the tool for `*`:")))?;
                tools.others = Some(t);
            }
            _ => tools.listed.push(parse_tool_spec(s).map_err(fail)?),
        }
    }
    Ok(tools)
}

/// The tools of a LinuxCNC tool table (`T1 P1 D0.125 Z0 ;comment` a line, read by
/// [`crate::toolpath::table::parse`]): number and diameter (`D`, in millimetres, or inches
/// when `inch`); the kind from mgr's `[mgr kind=…]` fields, else from the comment when it
/// names one (`ball`, `bull`, `drill`, `v-bit` or `vbit` or `engrav…`, with an angle as `60°`
/// or `60deg`), else a flat end mill.
pub fn parse_tool_table(text: &str, inch: bool) -> Result<Vec<(u32, Tool)>, String> {
    let entries = super::super::table::parse(text, inch).map_err(|d| {
        let at = d.labels.first().map_or(0, |l| l.span.start as usize);
        let line = text[..at.min(text.len())].matches('\n').count() + 1;
        format!("line {line}: {}", d.message)
    })?;
    entries
        .iter()
        .map(|e| {
            let tool = super::super::table::tool_of(e).map_err(|why| {
                let line = text[..(e.span.start as usize).min(text.len())]
                    .matches('\n')
                    .count()
                    + 1;
                format!("line {line}: {why}")
            })?;
            Ok((e.number, tool))
        })
        .collect()
}
