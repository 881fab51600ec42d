//! A simulation from G-code text to the carved stone, as values: what `mgr sim` and the
//! Python bindings share. Reading files and writing what was asked for stay with the caller.

use crate::diag::Diagnostic;
use crate::stone::job::SimReport;
use crate::stone::sim::{self, Beyond};
use crate::stone::{Reads, Stone};
use crate::toolpath::read::{self as gread, place, ReadBy, Reader};

/// What to simulate, and on what.
pub struct SimSpec<'a> {
    /// The G-code's name (for diagnostics) and text.
    pub name: &'a str,
    pub gcode: &'a str,
    /// `WxDxT` in millimetres, or `auto`.
    pub stock: &'a str,
    /// `N=KIND:DIAMETER[:EXTRA]` per tool, `*=...` for every tool not listed.
    pub tools: &'a [String],
    /// A LinuxCNC tool table (its name and text), and whether its diameters are in inches.
    pub tool_table: Option<(&'a str, &'a str)>,
    pub tool_table_inch: bool,
    /// The tools of a library by number: below `tools`, above the table.
    pub library: &'a [(u32, crate::toolpath::ir::Tool)],
    pub reader: Reader,
    /// `corner`, `centre` or `X,Y`: where the program's zero is on the block.
    pub origin: &'a str,
    /// The program's z at the block's top.
    pub top: f64,
    /// Cuts beyond the block are errors.
    pub strict: bool,
    pub resolution: f64,
    /// Memory the stone may take, in MiB.
    pub memory_limit_mib: u64,
    /// What the caller will read back from the stone (for the memory check).
    pub reads: Reads,
}

/// A kind of move beyond the block: its code, the moves `(block, move)`, the volume lost.
pub type BeyondKind<'a> = (&'static str, &'a [(usize, usize)], Option<f64>);

/// The carved stone and what the run found.
pub struct Simulated {
    pub stone: Stone,
    /// The block, as given or as `auto` chose it.
    pub stock: crate::toolpath::ir::Stock,
    pub report: SimReport,
    pub beyond: Beyond,
    /// Which reader read the file.
    pub by: ReadBy,
    /// The source line (native) or canonical call (linuxcnc) of every move, per block.
    pub lines: Vec<Vec<u32>>,
    /// Notes for the user: why the file went to LinuxCNC's interpreter, the stock chosen.
    pub notes: Vec<String>,
    /// Warnings (errors under `strict`) about cuts beyond the block and empty files.
    pub warnings: Vec<Diagnostic>,
}

impl Simulated {
    /// Where move `(block, move)` came from: `line N` or `canonical call N`.
    pub fn source_of(&self, &(bi, mi): &(usize, usize)) -> String {
        let n = self
            .lines
            .get(bi)
            .and_then(|l| l.get(mi))
            .copied()
            .unwrap_or(0);
        match self.by {
            ReadBy::Native => format!("line {n}"),
            ReadBy::Linuxcnc => format!("canonical call {n}"),
        }
    }

    /// The three kinds of move beyond the block: code, moves, and volume lost (when counted).
    pub fn beyond_kinds(&self) -> [BeyondKind<'_>; 3] {
        [
            (
                "mgr::sim::outside-block",
                &self.beyond.leaving,
                Some(self.beyond.outside_volume),
            ),
            (
                "mgr::sim::through-bottom",
                &self.beyond.below,
                Some(self.beyond.below_volume),
            ),
            ("mgr::sim::rapid-cut", &self.report.rapid_cuts, None),
        ]
    }
}

fn spec_error(what: &str, spec: &str, why: String) -> Diagnostic {
    Diagnostic::error("mgr::sim::spec", format!("bad {what} `{spec}`: {why}"))
}

/// Read the G-code, place it on the block and cut the stone.
pub fn simulate(req: &SimSpec) -> Result<Simulated, Diagnostic> {
    let auto_stock = req.stock.trim().eq_ignore_ascii_case("auto");
    let given_stock = if auto_stock {
        None
    } else {
        Some(
            gread::parse_stock_spec(req.stock)
                .map_err(|why| spec_error("stock", req.stock, why))?,
        )
    };
    let origin =
        place::parse_origin(req.origin).map_err(|why| spec_error("origin", req.origin, why))?;
    if !req.top.is_finite() {
        return Err(spec_error(
            "top",
            &req.top.to_string(),
            "it must be a number of mm".into(),
        ));
    }
    let mut tools =
        gread::parse_tools(req.tools).map_err(|(s, why)| spec_error("tool", &s, why))?;
    for (n, t) in req.library {
        if !tools.listed.iter().any(|(m, _)| m == n) {
            tools.listed.push((*n, t.clone()));
        }
    }
    if let Some((name, text)) = req.tool_table {
        let table = gread::parse_tool_table(text, req.tool_table_inch)
            .map_err(|why| spec_error("tool table", name, why))?;
        for (n, t) in table {
            // A `--tool` for the same number wins over the table.
            if !tools.listed.iter().any(|(m, _)| *m == n) {
                tools.listed.push((n, t));
            }
        }
    }
    if tools.listed.is_empty() && tools.others.is_none() {
        return Err(Diagnostic::error(
            "mgr::sim::spec",
            "no tools: give each tool the file uses with `--tool N=KIND:DIAMETER`",
        )
        .with_help("`--tool '*=flat:3'` gives every tool not listed; `--tool-table FILE` reads a LinuxCNC tool table"));
    }
    let placeholder = given_stock
        .clone()
        .unwrap_or(crate::toolpath::ir::Stock::Block {
            width: 1.0,
            depth: 1.0,
            thickness: 1.0,
            material: "unnamed material".into(),
        });
    let (read, by, why) = gread::read_with(req.reader, req.name, req.gcode, &tools, placeholder)?;
    let mut notes = Vec::new();
    let mut warnings = Vec::new();
    if let Some(d) = why {
        notes.push(format!(
            "read by LinuxCNC's interpreter: the native reader stops at {}",
            d.message
        ));
    }
    let path = read.toolpath;
    if path.move_count() == 0 {
        warnings.push(
            Diagnostic::warning(
                "mgr::sim::empty",
                format!("`{}` has no moves: there is nothing to simulate", req.name),
            )
            .with_help("an empty file, or comments only"),
        );
    }
    let (stock, zero) = match given_stock {
        Some(s) => {
            let zero = origin.offset(&s);
            (s, zero)
        }
        None => match place::auto_stock(&path, req.top) {
            Some((s, zero)) => {
                notes.push(format!(
                    "stock auto: {}, the program's zero {} mm from its front-left corner, its top at the program's z = {}",
                    s.describe(),
                    format_args!("{}, {}", zero.x, zero.y),
                    req.top
                ));
                (s, zero)
            }
            None => {
                return Err(Diagnostic::error(
                    "mgr::sim::spec",
                    format!(
                        "`--stock auto`: no move of `{}` cuts below the top (z = {})",
                        req.name, req.top
                    ),
                )
                .with_help("give the block as `--stock WxDxT`, or the program's z at the block's top with `--top`"))
            }
        },
    };
    let mut path = place::translated(&path, zero.extend(-req.top));
    path.stock = stock.clone();
    let limit = req.memory_limit_mib.saturating_mul(1 << 20);
    let raise = "pass a coarser `--resolution` or a larger `--memory-limit` (MiB)";
    Stone::check_peak(
        &stock,
        req.resolution,
        req.reads,
        crate::memory::live() as u64,
        limit,
    )
    .map_err(|d| d.with_help(raise))?;
    let (stone, report, beyond) = sim::simulate_on_block(
        &stock,
        req.resolution,
        limit,
        &path,
        &sim::SimOptions::reporting(),
    )
    .map_err(|d| {
        if d.code == "mgr::stone::memory" {
            d.with_help(raise)
        } else {
            d
        }
    })?;
    let mut done = Simulated {
        stone,
        stock,
        report,
        beyond,
        by,
        lines: read.lines,
        notes,
        warnings: Vec::new(),
    };
    warnings.extend(beyond_warnings(&done, req.strict));
    done.warnings = warnings;
    Ok(done)
}

/// Cuts beyond the block: never silent.
fn beyond_warnings(done: &Simulated, strict: bool) -> Vec<Diagnostic> {
    let mut out = Vec::new();
    for (code, moves, volume) in done.beyond_kinds() {
        let Some(first) = moves.first().map(|m| done.source_of(m)) else {
            continue;
        };
        let (what, does, where_) = match code {
            "mgr::sim::outside-block" => (
                "cutting move",
                "leaves the block's sides",
                "beyond the sides",
            ),
            "mgr::sim::through-bottom" => (
                "cutting move",
                "cuts through the block's bottom",
                "below the bottom",
            ),
            _ => ("rapid move", "cuts the stone", ""),
        };
        let msg = format!(
            "{} {} (the first at {first}){}",
            plural(moves.len(), what, &format!("{what}s")),
            if moves.len() == 1 {
                does.to_string()
            } else {
                does.replace("leaves", "leave").replace("cuts", "cut")
            },
            volume.map_or(String::new(), |v| format!(
                ": {v:.1} mm^3 swept {where_}, lost to the simulation"
            ))
        );
        let help =
            "place the program with `--origin` and `--top`, give a larger block, or `--stock auto`";
        out.push(if strict {
            Diagnostic::error(code, msg).with_help(help)
        } else {
            Diagnostic::warning(code, msg)
                .with_help(format!("{help}; `--strict` makes this an error"))
        });
    }
    out
}

pub fn plural(n: usize, one: &str, many: &str) -> String {
    format!("{n} {}", if n == 1 { one } else { many })
}
