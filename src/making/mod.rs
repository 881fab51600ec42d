//! Making rules (thesis chapter 4, chapter 5): tools, stones, the definition of parts and the
//! carving rules that turn them into a toolpath, in cut order.
//!
//! The values a program builds — a tool, a stock, a cut, a phase, a job — are [`Making`]s; a
//! job holds the [`crate::toolpath::ir::Toolpath`] that the G-code writers print.

pub mod carve;
pub mod diagram;
pub mod library;
pub mod materials;
pub mod paths;
pub mod planes;
pub mod pocket;
pub mod rotary;
pub mod sheet;

use crate::stone::Stone;
use crate::toolpath::ir::{Stock, Tool, Toolpath};

/// A carving rule applied to a defined part, with the tool it needs.
#[derive(Debug, Clone)]
pub struct Operation {
    pub cut: carve::Cut,
    pub tool: Tool,
    /// The deepest point it cuts to (positive, below the top).
    pub depth: f64,
    /// The call that made it, for diagnostics found when it is carved.
    pub at: Option<crate::diag::Span>,
    /// What the program said of its cutting data (on the tool, then on the operation); the
    /// rest comes from the stone's material when it is carved.
    pub given: Given,
    /// What the tool's library entry gives per material: below `given`, above the table.
    pub feeds: Vec<MaterialFeeds>,
    /// A pocket whose stepover the program left out, to be planned again at the stepover of
    /// the stone's material (or the tool's library) when it is carved.
    pub pocket: Option<std::rc::Rc<pocket::PocketPlan>>,
}

/// The cutting data a tool library gives one of its tools in one material.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MaterialFeeds {
    /// A name from the material table (`materials::MATERIALS`).
    pub material: &'static str,
    pub given: Given,
}

/// The library's cutting data for `material` among `feeds`, or nothing.
pub fn feeds_for(feeds: &[MaterialFeeds], material: &str) -> Given {
    feeds
        .iter()
        .find(|f| f.material == material)
        .map_or(Given::default(), |f| f.given)
}

/// Cutting data a program gave: every figure it leaves out comes from the material of the
/// stone it is carved on (`materials`), or, on a stone of no known material, from mgr's
/// defaults (see [`Given::DEFAULT_FEED`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Given {
    pub feed: Option<f64>,
    pub plunge: Option<f64>,
    pub spindle: Option<f64>,
    pub flutes: Option<u32>,
    pub stepdown: Option<f64>,
    pub entry: Option<carve::Entry>,
    /// The steepest ramp of an entry, radians.
    pub ramp: Option<f64>,
    /// A pocket's stepover, mm.
    pub stepover: Option<f64>,
}

impl Given {
    pub const DEFAULT_FEED: f64 = 600.0;
    pub const DEFAULT_PLUNGE: f64 = 200.0;
    pub const DEFAULT_SPINDLE: f64 = 18000.0;
    pub const DEFAULT_FLUTES: u32 = 2;

    /// These, and what they leave out from `base`.
    pub fn or(self, base: Given) -> Given {
        Given {
            feed: self.feed.or(base.feed),
            plunge: self.plunge.or(base.plunge),
            spindle: self.spindle.or(base.spindle),
            flutes: self.flutes.or(base.flutes),
            stepdown: self.stepdown.or(base.stepdown),
            entry: self.entry.or(base.entry),
            ramp: self.ramp.or(base.ramp),
            stepover: self.stepover.or(base.stepover),
        }
    }
}

#[derive(Debug, Clone)]
pub enum Making {
    /// A tool, with the cutting data the program gave for it and its library's per material.
    Tool(Tool, Given, Vec<MaterialFeeds>),
    /// A tool library's cutting data for one material (`feeds("marble", feed: 400)`).
    Feeds(MaterialFeeds),
    Stock(Stock),
    Operation(Operation),
    Phase {
        number: u32,
        name: String,
        tool: Tool,
        ops: Vec<Operation>,
    },
    /// A phase whose operations are made from the stone as the earlier phases left it (thesis
    /// §5.1: "inside of the newly generated boundaries"). The evaluator keeps the function that
    /// makes them; this module does not know the evaluator, hence the opaque [`Later`].
    LaterPhase {
        number: u32,
        name: String,
        body: Later,
    },
    /// A job, and the machine its time is estimated on.
    Job(Toolpath, Box<crate::toolpath::time::Machine>),
    /// A machine: its axes' speeds and accelerations, spindle, travel.
    Machine(Box<crate::toolpath::time::Machine>),
    /// A stone as the simulation left it.
    Carved(Stone),
    /// A carving rule drawn before and after (thesis Figure 4.1).
    Diagram(Box<diagram::CarvingDiagram>),
    /// A stone's surface a layout is placed on (thesis §4.1): a column, a squinch, a
    /// hemisphere or an archstone.
    Surface(crate::place::Surface),
    /// A layout placed on a stone with paper, rope or compass (thesis §4.1).
    Placed(Box<crate::place::Placed>),
    /// A layout carved round a column on a rotary A axis.
    RotaryJob(Box<crate::toolpath::rotary::RotaryToolpath>),
    /// A job on a curved stone (or a flat archstone), the tool along its normal.
    SurfaceJob(Box<SurfaceJob>),
}

/// A carving job on a stone surface of §4.1: the toolpath is written in the surface's
/// development (x, y its layout coordinates, z the tool tip's height above the surface along
/// the normal), which `crate::stone::posed` simulates and `crate::toolpath::cldata` writes as
/// 5-axis cutter locations.
#[derive(Debug, Clone)]
pub struct SurfaceJob {
    pub surface: crate::place::Surface,
    pub toolpath: Toolpath,
}

impl SurfaceJob {
    /// The 3-axis job of a flat archstone carved lying face up, its outline's lower left
    /// corner at the origin (the stock's corner, as G-code has it); `None` for a curved stone.
    pub fn flat_job(&self) -> Option<Toolpath> {
        use crate::stone::develop::Development;
        match &self.surface {
            crate::place::Surface::Archstone(_) => {
                let (lo, _) = self.surface.bounds();
                Some(self.toolpath.shifted(-lo))
            }
            _ => None,
        }
    }
}

/// Something the evaluator keeps for later (a function value), opaque to the making module.
#[derive(Clone)]
pub struct Later(pub std::rc::Rc<dyn std::any::Any>);

impl std::fmt::Debug for Later {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("<deferred>")
    }
}

impl Making {
    pub fn type_name(&self) -> &'static str {
        match self {
            Making::Tool(..) => "a tool",
            Making::Feeds(_) => "a material's feeds",
            Making::Stock(_) => "a stone",
            Making::Operation(_) => "a carving operation",
            Making::Phase { .. } | Making::LaterPhase { .. } => "a phase",
            Making::Job(..) => "a carving job",
            Making::Machine(_) => "a machine",
            Making::Carved(_) => "a carved stone",
            Making::Diagram(_) => "a carving rule",
            Making::Surface(_) => "a stone surface",
            Making::Placed(_) => "a placed layout",
            Making::RotaryJob(_) => "a rotary carving job",
            Making::SurfaceJob(_) => "a carving job on a stone surface",
        }
    }
}
