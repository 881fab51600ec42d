//! What both simulations share — the flat one (`sim`) and the one on a curved stone's normals
//! (`posed`): the options a run takes, the report it gives, its progress (reported to the
//! front end's callback: the library draws nothing), and the tools' lower
//! surfaces as profiles. Here so that `sim` (which hands a curved stone to `posed`) and `posed`
//! need not import each other.

use crate::diag::Diagnostic;
use crate::toolpath::ir::{Block, Tool, ToolKind};

/// How far a simulation has got, for whoever shows it (the command line draws a bar).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum SimProgress {
    /// A run of `total` moves begins.
    Start {
        total: usize,
    },
    /// `moves` more are done.
    Advance {
        moves: usize,
    },
    Finish,
}

/// Where progress goes: a function that lives as long as the program (the front end's).
pub type ProgressReporter = &'static (dyn Fn(SimProgress) + Sync);

static REPORTER: std::sync::OnceLock<ProgressReporter> = std::sync::OnceLock::new();

/// The front end says where progress goes, once; simulations that report use it.
pub fn set_progress_reporter(f: ProgressReporter) {
    let _ = REPORTER.set(f);
}

/// How to run a simulation.
#[derive(Clone, Copy)]
pub struct SimOptions {
    /// Where progress is reported (nowhere when `None`).
    pub progress: Option<ProgressReporter>,
}

impl SimOptions {
    /// Progress to the reporter the front end set, if any.
    pub fn reporting() -> SimOptions {
        SimOptions {
            progress: REPORTER.get().copied(),
        }
    }

    /// No progress reported.
    pub fn quiet() -> SimOptions {
        SimOptions { progress: None }
    }
}

impl Default for SimOptions {
    fn default() -> SimOptions {
        SimOptions::reporting()
    }
}

/// What a simulation did.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SimReport {
    /// Moves read (including skipped ones with non-finite coordinates).
    pub moves: usize,
    /// Moves of any kind that removed stone.
    pub cutting_moves: usize,
    /// Rapids that cut stone: (block index, move index), in job order.
    pub rapid_cuts: Vec<(usize, usize)>,
    /// Volume removed by this run (mm³).
    pub removed_volume: f64,
    /// Wall-clock time (s).
    pub seconds: f64,
}

/// The lower surface of a tool: height above the tip at distance r from the axis.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Profile {
    Flat {
        r: f64,
    },
    Ball {
        r: f64,
    },
    /// `k · max(0, ρ − a)`: V-bits (a = tip / 2) and drills (a = 0).
    Cone {
        r: f64,
        a: f64,
        k: f64,
    },
    /// Flat up to `flat`, then a quarter circle of radius `c`.
    Bull {
        r: f64,
        flat: f64,
        c: f64,
    },
}

impl Profile {
    /// The profile of a tool, or why it has none (a non-positive diameter, an angle outside
    /// (0°, 180°)).
    pub fn of(tool: &Tool) -> Result<Profile, String> {
        let d = tool.diameter;
        if !(d.is_finite() && d > 0.0) {
            return Err(format!("its diameter is {d} mm"));
        }
        let r = d / 2.0;
        let angle_ok = |a: f64| a.is_finite() && a > 0.0 && a < std::f64::consts::PI;
        Ok(match tool.kind {
            ToolKind::Flat => Profile::Flat { r },
            ToolKind::Ball => Profile::Ball { r },
            ToolKind::V { angle, tip } => {
                if !angle_ok(angle) {
                    return Err(format!("its angle is {}°", angle.to_degrees()));
                }
                if !(tip.is_finite() && tip >= 0.0) {
                    return Err(format!("its tip is {tip} mm"));
                }
                Profile::Cone {
                    r,
                    a: (tip / 2.0).min(r),
                    k: 1.0 / (angle / 2.0).tan(),
                }
            }
            ToolKind::Drill { point } => {
                if !angle_ok(point) {
                    return Err(format!("its point angle is {}°", point.to_degrees()));
                }
                Profile::Cone {
                    r,
                    a: 0.0,
                    k: 1.0 / (point / 2.0).tan(),
                }
            }
            ToolKind::Bull { corner } => {
                if !(corner.is_finite() && corner >= 0.0) {
                    return Err(format!("its corner radius is {corner} mm"));
                }
                let c = corner.min(r);
                Profile::Bull { r, flat: r - c, c }
            }
        })
    }

    /// The tool's radius R.
    pub fn radius(&self) -> f64 {
        match *self {
            Profile::Flat { r } | Profile::Ball { r } => r,
            Profile::Cone { r, .. } | Profile::Bull { r, .. } => r,
        }
    }

    /// The radius of the tool's section at height `h` above its tip: the largest ρ with
    /// h(ρ) ≤ h (R from where the profile ends).
    pub fn radius_at(&self, h: f64) -> f64 {
        let h = h.max(0.0);
        match *self {
            Profile::Flat { r } => r,
            Profile::Ball { r } => {
                if h >= r {
                    r
                } else {
                    (r * r - (r - h) * (r - h)).max(0.0).sqrt()
                }
            }
            Profile::Cone { r, a, k } => (a + h / k).min(r),
            Profile::Bull { r, flat, c } => {
                if h >= c {
                    r
                } else {
                    (flat + (c * c - (c - h) * (c - h)).max(0.0).sqrt()).min(r)
                }
            }
        }
    }

    /// h(ρ) for 0 ≤ ρ ≤ R (ρ is clamped into that range).
    pub fn h(&self, rho: f64) -> f64 {
        let rho = rho.max(0.0);
        self.h2(rho * rho)
    }

    /// h at squared distance `d2` (clamped to [0, R²]): the ball needs no square root of it.
    #[inline(always)]
    pub(super) fn h2(&self, d2: f64) -> f64 {
        match *self {
            Profile::Flat { .. } => 0.0,
            Profile::Ball { r } => {
                let r2 = r * r;
                r - (r2 - d2.min(r2)).max(0.0).sqrt()
            }
            Profile::Cone { r, a, k } => k * (d2.max(0.0).sqrt().min(r) - a).max(0.0),
            Profile::Bull { r, flat, c } => {
                let e = d2.max(0.0).sqrt().min(r) - flat;
                if e <= 0.0 {
                    0.0
                } else {
                    c - (c * c - e * e).max(0.0).sqrt()
                }
            }
        }
    }
}

/// Progress of one run, reported a chunk of moves at a time.
pub(crate) struct Progress {
    to: Option<ProgressReporter>,
}

impl Progress {
    pub(crate) fn new(to: Option<ProgressReporter>, total: usize) -> Progress {
        if let Some(f) = to {
            f(SimProgress::Start { total });
        }
        Progress { to }
    }

    pub(crate) fn inc(&mut self, n: usize) {
        if let Some(f) = self.to {
            f(SimProgress::Advance { moves: n });
        }
    }

    pub(crate) fn finish(&self) {
        if let Some(f) = self.to {
            f(SimProgress::Finish);
        }
    }
}

/// Every block's tool as a profile, checked before anything is cut.
pub(crate) fn profiles(
    tools: &[Tool],
    blocks: &[Block],
) -> Result<Vec<Option<Profile>>, Diagnostic> {
    let mut profiles: Vec<Option<Profile>> = vec![None; tools.len()];
    for (bi, b) in blocks.iter().enumerate() {
        let Some(tool) = tools.get(b.tool) else {
            return Err(Diagnostic::error(
                "mgr::stone::unknown-tool",
                format!(
                    "block {} (phase {}, {}) uses tool {}, but the job has {} tool{}",
                    bi + 1,
                    b.phase,
                    b.rule,
                    b.tool + 1,
                    tools.len(),
                    if tools.len() == 1 { "" } else { "s" }
                ),
            ));
        };
        if profiles[b.tool].is_none() {
            let p = Profile::of(tool).map_err(|why| {
                Diagnostic::error(
                    "mgr::stone::bad-tool",
                    format!(
                        "tool {} ({}) of block {} cannot cut the stone: {why}",
                        b.tool + 1,
                        tool.kind.name(),
                        bi + 1
                    ),
                )
            })?;
            profiles[b.tool] = Some(p);
        }
    }
    Ok(profiles)
}
