//! The `mgr` command line.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use mgr::cli;

#[derive(Parser)]
#[command(
    name = "mgr",
    version,
    about = "A making-grammar language: compass-and-straightedge layouts, shape rules over maximal lines and arcs, carving"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Check a program without running it: syntax, names, arity, types. Exit 1 on errors.
    Check {
        /// The `.mgr` program.
        file: PathBuf,
    },
    /// Run a program and write what it emits (SVG, PNG and an element listing per `emit`).
    Run {
        /// The `.mgr` program.
        file: PathBuf,
        /// The folder to write into (created if missing).
        #[arg(long, short, default_value = "out")]
        out: PathBuf,
        /// Memory evaluation may hold, in MiB (default: three quarters of the machine's).
        #[arg(long, allow_hyphen_values = true, value_parser = clap::value_parser!(u64).range(16..=1 << 40))]
        memory_limit: Option<u64>,
    },
    /// Draw a program's emitted shape, or an SVG drawing in maximal form, as SVG or PNG.
    Render {
        /// A `.mgr` program or an `.svg` drawing.
        file: PathBuf,
        /// The picture to write: `.svg` or `.png`.
        #[arg(long, short)]
        output: PathBuf,
        /// Which `emit` of the program to draw (default: the last one).
        #[arg(long)]
        name: Option<String>,
        /// Width of the longer side of a PNG, in pixels.
        #[arg(long, default_value_t = 800, allow_hyphen_values = true, value_parser = clap::value_parser!(u32).range(1..=16384))]
        size: u32,
    },
    /// List the builtin functions with their parameters.
    Builtins {
        /// As a Markdown table (the language reference's format).
        #[arg(long)]
        markdown: bool,
    },
    /// Find where a shape occurs in a drawing, emergent parts included.
    Match {
        /// The shape to look for: an `.svg` drawing or a `.mgr` program (its last emit).
        lhs: PathBuf,
        /// The drawing to look in: `.svg` or `.mgr`.
        design: PathBuf,
        /// The transformations allowed.
        #[arg(long, value_enum, default_value_t = GroupArg::Similarity)]
        group: GroupArg,
        /// Leave out reflections.
        #[arg(long)]
        no_reflections: bool,
        /// Print one JSON object: `subshapes` and `transformations` (counts).
        #[arg(long)]
        json: bool,
        /// Also list every transformation as a 2×3 matrix.
        #[arg(long)]
        list: bool,
    },
    /// Simulate G-code on a block and read the carved stone: removed volume, levels, islands;
    /// optionally a height map (.npy + .json), a shaded PNG and an STL mesh.
    Sim {
        /// The G-code file (LinuxCNC or GRBL; G0 G1 G2 G3, G17, G20/G21, G90/G91, F S T M3 M5 M6).
        gcode: PathBuf,
        /// The block, `WxDxT` in mm; its corner at x = y = 0, its top at z = 0.
        #[arg(long, allow_hyphen_values = true)]
        stock: String,
        /// A tool, `N=KIND:DIAMETER[:EXTRA]`: KIND flat, ball, v (EXTRA: included angle in
        /// degrees), bull (EXTRA: corner radius), drill (EXTRA: point angle). Repeat per tool.
        #[arg(long = "tool", required = true)]
        tools: Vec<String>,
        /// Column width in mm.
        #[arg(long, default_value_t = 0.1, allow_hyphen_values = true, value_parser = positive_mm)]
        resolution: f64,
        /// Memory the simulation may take, in MiB (default: three quarters of the machine's).
        #[arg(long, allow_hyphen_values = true, value_parser = clap::value_parser!(u64).range(16..=1 << 40))]
        memory_limit: Option<u64>,
        /// Write the height map here (.npy, float32, rows along y) with a .json beside it.
        #[arg(long)]
        heightmap: Option<PathBuf>,
        /// Write a shaded render here.
        #[arg(long)]
        png: Option<PathBuf>,
        /// Draw contour lines on the render every so many mm of depth.
        #[arg(long, allow_hyphen_values = true, value_parser = positive_mm)]
        contours: Option<f64>,
        /// Write a binary STL mesh of the carved stone here.
        #[arg(long)]
        stl: Option<PathBuf>,
        /// Print one JSON object: removed volume, levels, island counts.
        #[arg(long)]
        json: bool,
    },
    /// Explore derivations: define shapes and rules, list and picture matches, apply, undo, save.
    Repl {
        /// A `.mgr` program to load first; the last shape it emits starts the derivation.
        file: Option<PathBuf>,
        /// The folder for pictures and saved derivations (created if missing).
        #[arg(long, short, default_value = "repl-out")]
        out: PathBuf,
    },
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum GroupArg {
    Isometry,
    Similarity,
}

/// A length in mm that is a positive, finite number.
fn positive_mm(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        Ok(v) => Err(format!("{v} is not a positive length in mm")),
        Err(_) => Err(format!("`{s}` is not a number")),
    }
}

/// Parse the command line; a bad value is a coded diagnostic and exit 1 (help, version and a
/// malformed command keep clap's own output).
fn parse_args() -> Result<Cli, ExitCode> {
    use clap::error::ErrorKind;
    match Cli::try_parse() {
        Ok(c) => Ok(c),
        Err(e)
            if matches!(
                e.kind(),
                ErrorKind::InvalidValue | ErrorKind::ValueValidation
            ) =>
        {
            let message = e.render().to_string();
            let first = message.lines().next().unwrap_or("a bad value");
            let first = first.strip_prefix("error: ").unwrap_or(first);
            let d = mgr::diag::Diagnostic::error("mgr::cli::bad-value", first.to_string())
                .with_help("see `mgr help` for each option's values");
            cli::report(&[d], std::io::stderr().is_terminal());
            Err(ExitCode::FAILURE)
        }
        Err(e) => e.exit(),
    }
}

fn main() -> ExitCode {
    let args = match parse_args() {
        Ok(a) => a,
        Err(code) => return code,
    };
    let color = std::io::stderr().is_terminal();
    // Evaluation recurses on the program's nesting: give it a generous stack of its own.
    let worker = std::thread::Builder::new()
        .stack_size(256 * 1024 * 1024)
        .spawn(move || match args.command {
            Command::Check { file } => cli::check(&file, color),
            Command::Run {
                file,
                out,
                memory_limit,
            } => {
                if let Some(mib) = memory_limit {
                    mgr::memory::set_limit((mib as usize).saturating_mul(1 << 20));
                }
                cli::run(&file, &out, color)
            }
            Command::Render {
                file,
                output,
                name,
                size,
            } => cli::render(&file, &output, name.as_deref(), size, color),
            Command::Builtins { markdown } => {
                print!("{}", cli::builtins_listing(markdown));
                ExitCode::SUCCESS
            }
            Command::Match {
                lhs,
                design,
                group,
                no_reflections,
                json,
                list,
            } => {
                let kind = match group {
                    GroupArg::Isometry => mgr::rules::GroupKind::Isometry,
                    GroupArg::Similarity => mgr::rules::GroupKind::Similarity,
                };
                let group = mgr::rules::Group {
                    kind,
                    reflections: !no_reflections,
                    scale: None,
                };
                cli::match_files(&lhs, &design, group, json, list, color)
            }
            Command::Repl { file, out } => cli::repl(file.as_deref(), &out),
            Command::Sim {
                gcode,
                stock,
                tools,
                resolution,
                memory_limit,
                heightmap,
                png,
                contours,
                stl,
                json,
            } => cli::sim(
                &cli::SimRequest {
                    gcode: &gcode,
                    stock: &stock,
                    tools: &tools,
                    resolution,
                    memory_limit_mib: memory_limit.unwrap_or((mgr::memory::limit() >> 20) as u64),
                    heightmap: heightmap.as_deref(),
                    png: png.as_deref(),
                    contours,
                    stl: stl.as_deref(),
                    json,
                },
                color,
            ),
        });
    match worker.map(|h| h.join()) {
        Ok(Ok(code)) => code,
        _ => {
            eprintln!("mgr: internal error: the evaluator stopped unexpectedly");
            ExitCode::from(2)
        }
    }
}
