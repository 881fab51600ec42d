//! G-code in, toolpath IR out: the readers behind `mgr sim`, and the tool, tool-table and stock
//! specs it takes.
//!
//! Two readers give the same IR. The **native** one (`native`, fast, exact) reads what CAM
//! post-processors write; the **linuxcnc** one (`canon`) runs LinuxCNC's own interpreter
//! `rs274` and reads its canonical calls, so all of LinuxCNC's language is read as LinuxCNC
//! reads it. `Reader::Auto` takes the native one, and LinuxCNC's when the file uses what
//! only LinuxCNC reads (an `mgr::gcode::unsupported` word) and `rs274` is installed.
//!
//! # What the native reader reads
//!
//! - motion `G0 G1 G2 G3`, modal (a line of coordinates alone continues the last one); arcs
//!   with their centre relative to the start (`G91.1`, the default) or absolute (`G90.1`), or
//!   with `R` (positive: the short way round, negative: the long way), helical when the third
//!   axis changes, `P` whole turns; in `G17` (I J) an exact arc of the IR, in `G18` (I K) and
//!   `G19` (J K) chords within 1 µm of it;
//! - `G20`/`G21` (inches become millimetres, feeds too), `G90`/`G91` (absolute/incremental
//!   X Y Z), `G94`, `G40`, `G61 G61.1 G64` (path control: nothing to simulate), `G43 G43.1 G49`
//!   with `H` (tool lengths: the tip is where the program says, as if every tool were touched
//!   off), `G4 P` (a dwell takes no time here);
//! - work offsets: `G54`–`G59.3`, set by `G10 L2` (offset) and `G10 L20` (so the current point
//!   has the given coordinates); `G92` `G92.1` `G92.2` `G92.3`; `G53` moves in machine
//!   coordinates, which are the program's own with no work offset;
//! - `G28`/`G30` through the point named, then home on the axes named (all when none): the
//!   homes are X0 Y0 in machine coordinates at the safe height, until `G28.1`/`G30.1` store
//!   the current point;
//! - drilling cycles `G73 G81 G82 G83 G85 G89` with `G98`/`G99` (as LinuxCNC's standalone
//!   interpreter, G99 until told), `R Q P L` (see `cycles`);
//! - `F S T`, `M3 M4 M5`, `M6` (`T0 M6` empties the spindle), `M7 M8 M9`, `M0 M1 M60` (pauses:
//!   a simulation does not stop), `M2 M30` (the program ends; later lines are not read), `N`
//!   line numbers, `%` lines, block delete `/` (read as LinuxCNC does with its switch off: the
//!   line runs), comments `( … )` (a nested one is an error, as in LinuxCNC) and `; …`, blank
//!   lines; letters in either case, spaces between a letter and its number.
//!
//! Anything else — O-words, parameters, expressions, cutter compensation, other cycles, other
//! axes — is `mgr::gcode::unsupported`, naming the line and pointing at the word; a malformed
//! number or a nested comment is `mgr::gcode::syntax`; an arc whose ends are not on one circle
//! is `mgr::gcode::arc`.
//!
//! # What comes out
//!
//! - The machine starts at (0, 0, `safe_z`), where the simulator starts; until the first X, Y
//!   or absolute Z word those coordinates keep their start values. `safe_z` is the highest z
//!   of any rapid move (5 mm when no rapid has a known height).
//! - Moves that go nowhere (a `G0`/`G1` to where the tool already is) are dropped: the writer's
//!   opening and closing rises are no-ops from that start, so a file mgr wrote reads back as
//!   exactly the IR's moves.
//! - The toolpath's tools are the ones defined, in the order given, then the ones `*=` gave,
//!   in order of use; each tool change (`M6`, or the first cut with a tool only selected by `T`
//!   or the only one defined) starts a new block, numbered as a phase in tool-change order,
//!   whose rule says on which line it began. Rapids before the first tool join the first block.
//! - A tool's feed, plunge rate and spindle speed are taken from the first `F` / `S` in force
//!   when it cuts (plunge: a `G1` straight down), else kept from its definition.
//! - Beside the toolpath, the line each move came from (for the linuxcnc reader: the number of
//!   the canonical call), for reports.

mod arcs;
mod build;
pub mod canon;
mod cycles;
mod native;
pub mod place;
mod sort;
mod source;
mod specs;
mod words;

pub use build::{Read, Tools, CHORD_SAGITTA, DEFAULT_SAFE_Z};
pub use canon::find_rs274;
pub use specs::{parse_stock_spec, parse_tool_spec, parse_tool_table, parse_tools};

use crate::diag::Diagnostic;
use crate::toolpath::ir::{Stock, Tool, Toolpath};

/// Which reader reads the file.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Reader {
    /// The native reader, and LinuxCNC's when the file needs it and `rs274` is installed.
    #[default]
    Auto,
    Native,
    Linuxcnc,
}

/// Which reader read it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ReadBy {
    Native,
    /// LinuxCNC's interpreter.
    Linuxcnc,
}

/// Read G-code (named "G-code" in diagnostics) natively; see the module docs.
pub fn read_gcode(text: &str, tools: &[(u32, Tool)], stock: Stock) -> Result<Toolpath, Diagnostic> {
    read_gcode_named("G-code", text, tools, stock)
}

/// Read G-code natively; `name` is the file name diagnostics show.
pub fn read_gcode_named(
    name: &str,
    text: &str,
    tools: &[(u32, Tool)],
    stock: Stock,
) -> Result<Toolpath, Diagnostic> {
    native::read(name, text, &Tools::of(tools), stock).map(|r| r.toolpath)
}

/// Read G-code with the reader asked for; which one read it comes back too, and for `auto`
/// on LinuxCNC's, the native reader's reason.
pub fn read_with(
    reader: Reader,
    name: &str,
    text: &str,
    tools: &Tools,
    stock: Stock,
) -> Result<(Read, ReadBy, Option<Diagnostic>), Diagnostic> {
    let linuxcnc = |why: Option<Diagnostic>| {
        let Some(rs274) = find_rs274() else {
            return Err(match why {
                Some(d) => d.with_help(
                    "only LinuxCNC's interpreter reads this: install Debian's `linuxcnc-uspace` \
                     (its `rs274`) and `--reader auto` or `--reader linuxcnc` reads it",
                ),
                None => Diagnostic::error(
                    "mgr::gcode::no-linuxcnc",
                    "`--reader linuxcnc` needs LinuxCNC's interpreter `rs274`, which is not installed",
                )
                .with_help("install Debian's `linuxcnc-uspace`, or read with `--reader native`"),
            });
        };
        canon::read(&rs274, name, text, tools, stock.clone()).map(|r| (r, ReadBy::Linuxcnc, why))
    };
    match reader {
        Reader::Native => {
            native::read(name, text, tools, stock.clone()).map(|r| (r, ReadBy::Native, None))
        }
        Reader::Linuxcnc => linuxcnc(None),
        Reader::Auto => match native::read(name, text, tools, stock.clone()) {
            Ok(r) => Ok((r, ReadBy::Native, None)),
            Err(d) if native::needs_linuxcnc(&d) => linuxcnc(Some(d)),
            Err(d) => Err(d),
        },
    }
}
