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
        /// Set a parameter of the program: `--set depth=2mm` (the value is an mgr expression).
        #[arg(long = "set", value_name = "NAME=VALUE")]
        set: Vec<String>,
        /// Write a record of the run (parameters, metrics, files, diagnostics, timings) as JSON
        /// to this file, also when the run fails: how `mgr explore` reads its runs.
        #[arg(long, hide = true)]
        record: Option<PathBuf>,
        /// Also write each shape, region and job as `NAME.dxf` (AutoCAD 2000 DXF).
        #[arg(long)]
        dxf: bool,
        /// Write one picture only: the PNG of EMIT (default: the first emit), with the
        /// parameters and metrics; what `mgr explore --emit thumb` has each run write.
        #[arg(long, value_name = "EMIT", num_args = 0..=1, default_missing_value = "", conflicts_with_all = ["dxf", "metrics_only"])]
        thumbnail: Option<String>,
        /// Write no emit's files, only the parameters and metrics (`FILE.run.json`).
        #[arg(long, conflicts_with = "dxf")]
        metrics_only: bool,
    },
    /// Sweep a program's parameters: every combination (`--grid`) or a random sample, each run
    /// a child process, results in DIR/explore.sqlite, a contact sheet and a page.
    Explore {
        /// The `.mgr` program; its `param`s are swept.
        file: PathBuf,
        /// The sweep's folder: its database, runs/, sheet.png and index.html.
        #[arg(long, short)]
        out: PathBuf,
        /// Every combination of the parameters' values (the default).
        #[arg(long, conflicts_with = "random")]
        grid: bool,
        /// N points drawn at random from the domains.
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..=100_000))]
        random: Option<u64>,
        /// The seed of `--random`.
        #[arg(long, default_value_t = 0, requires = "random")]
        seed: u64,
        /// Runs at once (default: the machine's cores).
        #[arg(long, value_parser = clap::value_parser!(u64).range(1..=1024))]
        jobs: Option<u64>,
        /// Keep the runs already in the database and make only the others.
        #[arg(long)]
        resume: bool,
        /// Also write the runs as one table: DIR/sweep.csv or DIR/sweep.json.
        #[arg(long, value_enum)]
        export: Option<ExportArg>,
        /// The emit whose picture the contact sheet and page show (default: each run's first).
        #[arg(long, value_name = "EMIT")]
        sheet: Option<String>,
        /// What each run writes: `all` (every file `mgr run` writes), `thumb` (only the PNG the
        /// contact sheet shows: `--sheet`'s emit, or the first) or `metrics` (no pictures; the
        /// sheet shows the labels). The parameters and metrics are always kept, so
        /// `thumb,metrics` is `thumb`. A long sweep is faster with `thumb`: meshes, height maps
        /// and G-code can cost more than a run's evaluation.
        #[arg(long, value_enum, value_delimiter = ',', default_value = "all")]
        emit: Vec<EmitArg>,
        /// Enumerate the designs the program's rules generate instead of sweeping parameters.
        #[arg(long, requires_all = ["from", "rules"], conflicts_with_all = ["grid", "random", "resume", "export", "emit"])]
        derive: bool,
        /// `--derive`: the program's name for the initial shape.
        #[arg(long, value_name = "NAME", requires = "derive")]
        from: Option<String>,
        /// `--derive`: the rules to apply, by name, separated by commas.
        #[arg(long, value_name = "R1,R2", value_delimiter = ',', requires = "derive")]
        rules: Vec<String>,
        /// `--derive`: the most rule applications from the initial shape.
        #[arg(long, default_value_t = 3, value_parser = clap::value_parser!(u64).range(0..=64))]
        depth: u64,
        /// `--derive`: stop at this many designs.
        #[arg(long, default_value_t = 10_000, value_parser = clap::value_parser!(u64).range(1..=1_000_000))]
        max: u64,
    },
    /// Draw a program's emitted shape, or an SVG or DXF drawing in maximal form, as SVG or PNG;
    /// or write it as DXF.
    Render {
        /// A `.mgr` program, or an `.svg` or `.dxf` drawing.
        file: PathBuf,
        /// Fit curves that are not circular arcs (Béziers, splines, ellipses) with arcs within
        /// this distance, e.g. `0.01mm` (default: refuse them).
        #[arg(long, allow_hyphen_values = true, value_parser = fit_length)]
        fit_curves: Option<f64>,
        /// The file to write: `.svg` or `.png` (a picture), or `.dxf` (a shape, or a job's
        /// toolpath).
        #[arg(long, short)]
        output: PathBuf,
        /// Which `emit` of the program to draw (default: the last one).
        #[arg(long)]
        name: Option<String>,
        /// Width of the longer side of a PNG, in pixels.
        #[arg(long, default_value_t = 800, allow_hyphen_values = true, value_parser = clap::value_parser!(u32).range(1..=16384))]
        size: u32,
        /// Read an SVG drawing's filled shapes (`fill` not `none`) as regions (U22) and draw
        /// them filled; the rest stays lines.
        #[arg(long)]
        regions: bool,
    },
    /// List the builtin functions with their parameters.
    Builtins {
        /// As a Markdown table (the language reference's format).
        #[arg(long)]
        markdown: bool,
    },
    /// Find where a shape occurs in a drawing, emergent parts included.
    Match {
        /// The shape to look for: an `.svg` or `.dxf` drawing or a `.mgr` program (its last emit).
        lhs: PathBuf,
        /// The drawing to look in: `.svg`, `.dxf` or `.mgr`.
        design: PathBuf,
        /// Fit curves that are not circular arcs with arcs within this distance, e.g. `0.01mm`.
        #[arg(long, allow_hyphen_values = true, value_parser = fit_length)]
        fit_curves: Option<f64>,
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
    /// List a tool library — a `.mgr` program's numbered `tool(…)` bindings, or a LinuxCNC
    /// tool table — or export it as a LinuxCNC tool table.
    Tools {
        /// A `.mgr` library or a `.tbl` tool table.
        file: PathBuf,
        /// Write a LinuxCNC tool table (diameters in inches, as `rs274` reads them; the rest
        /// of each tool in its comment's `[mgr …]` fields) instead of the listing.
        #[arg(long)]
        linuxcnc: bool,
        /// A `.tbl` read gives its diameters in mm (else inches).
        #[arg(long)]
        mm: bool,
        /// Write here instead of to standard output.
        #[arg(long, short)]
        output: Option<PathBuf>,
    },
    /// Simulate G-code on a block and read the carved stone: removed volume, levels, islands;
    /// optionally a height map (.npy + .json), a shaded PNG and an STL mesh. Cuts beyond the
    /// block are reported (warnings, or errors with --strict).
    Sim {
        /// The G-code file: LinuxCNC's or GRBL's, as CAM post-processors write it (see --reader).
        gcode: PathBuf,
        /// The block, `WxDxT` in mm (its front-left corner at x = y = 0, its top at z = 0 after
        /// --origin and --top), or `auto`: round the cutting moves with 5 mm to spare.
        #[arg(long, allow_hyphen_values = true)]
        stock: String,
        /// A tool, `N=KIND:DIAMETER[:EXTRA]` in mm: KIND flat, ball, v (EXTRA: included angle,
        /// default 90°; then a tip diameter, default 0), bull (EXTRA: corner radius, default
        /// D/4), drill (EXTRA: point angle, default 118°). `*=KIND:D[:EXTRA]` for every tool
        /// not listed. Repeat per tool.
        #[arg(long = "tool")]
        tools: Vec<String>,
        /// A LinuxCNC tool table (`T1 P1 D3 ;comment` a line; the kind from the comment: ball,
        /// bull, drill, v-bit with `60°`; else flat). A --tool of the same number wins.
        #[arg(long)]
        tool_table: Option<PathBuf>,
        /// The tool table's diameters are in inches (else mm).
        #[arg(long)]
        tool_table_inch: bool,
        /// A tool library (a `.mgr` of numbered `tool(…)`s, or a `.tbl`: one mgr wrote, or
        /// another with --tools-units): the shapes of the tools the G-code's T words name.
        /// --tool wins over it, it over --tool-table.
        #[arg(long = "tools", value_name = "FILE")]
        library: Option<PathBuf>,
        /// The unit of a `.tbl` given to --tools, which LinuxCNC tables do not say (they are in
        /// the machine's units). Tables mgr wrote say it themselves; any other needs it.
        #[arg(long, value_enum, value_name = "UNIT")]
        tools_units: Option<UnitsArg>,
        /// Which reader: `native` (fast; the words post-processors write), `linuxcnc`
        /// (LinuxCNC's interpreter `rs274`, Debian package linuxcnc-uspace: O-words,
        /// parameters, expressions, cutter compensation, all of it), `auto` (native, and
        /// LinuxCNC's when the file needs it and rs274 is installed). G28/G30 go home to X0 Y0
        /// at the safe height (the highest rapid) unless G28.1/G30.1 set another; G53 is the
        /// program's frame with no work offset; tool lengths are taken as touched off.
        #[arg(long, value_enum, default_value_t = ReaderArg::Auto)]
        reader: ReaderArg,
        /// Where the program's zero is on the block: `corner` (its front-left corner),
        /// `centre`, or `X,Y` in mm from that corner.
        #[arg(long, default_value = "corner")]
        origin: String,
        /// The program's z at the block's top.
        #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
        top: f64,
        /// Cuts beyond the block (sides, bottom) and rapids that cut are errors: exit 1.
        #[arg(long)]
        strict: bool,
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
        /// Print one JSON object: removed volume, levels, island counts, the reader, cuts
        /// beyond the block.
        #[arg(long)]
        json: bool,
    },
    /// Format programs in the one canonical layout (in place). Exit 1 on syntax errors.
    Fmt {
        /// The `.mgr` files.
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Change nothing: name the files that would change, and exit 1 if any would.
        #[arg(long)]
        check: bool,
    },
    /// Run a program again on every save of it or of a file it uses, print the diagnostics and
    /// rewrite the outputs that changed; with --serve, a local page shows the pictures live.
    Watch {
        /// The `.mgr` program.
        file: PathBuf,
        /// The folder to write into (created if missing).
        #[arg(long, short, default_value = "out")]
        out: PathBuf,
        /// Serve a preview page on this loopback address, e.g. `127.0.0.1:8000` (port 0: any).
        #[arg(long)]
        serve: Option<String>,
    },
    /// Restore a carved stone's making from its surface: levels, grooves and their tools,
    /// depths, the layout (on a circular grid when one fits, completed by its symmetry where
    /// parts are missing), the cut order; writes `restored.mgr`, a report, a residual picture
    /// and the G-code that remakes it, and where parts are missing `completion.ngc`: the moves
    /// that carve them on the stone as found.
    Restore {
        /// The surface: a height map `.npy` (with its `.json` beside it, as `mgr sim
        /// --heightmap` writes; NaN where missing), a float TIFF DEM `.tif` (a scan's
        /// absolute heights; its GeoTIFF pixel scale in mm, GDAL no-data missing) or a binary
        /// `.stl` of a flat stone.
        surface: PathBuf,
        /// The folder to write into (created if missing).
        #[arg(long, short, default_value = "restored")]
        out: PathBuf,
        /// Column width for an STL, or a TIFF without a pixel scale, in mm.
        #[arg(long, default_value_t = 0.2, allow_hyphen_values = true, value_parser = positive_mm)]
        resolution: f64,
    },
    /// Explore derivations: define shapes and rules, list and picture matches, apply, undo, save.
    Repl {
        /// A `.mgr` program to load first; the last shape it emits starts the derivation.
        file: Option<PathBuf>,
        /// The folder for pictures and saved derivations (created if missing).
        #[arg(long, short, default_value = "repl-out")]
        out: PathBuf,
    },
    /// A language server on standard input and output, for editors (LSP).
    Lsp,
}

#[derive(Clone, Copy, PartialEq, clap::ValueEnum)]
enum EmitArg {
    All,
    Thumb,
    Metrics,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ExportArg {
    Csv,
    Json,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum UnitsArg {
    Mm,
    Inch,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum ReaderArg {
    Auto,
    Native,
    Linuxcnc,
}

#[derive(Clone, Copy, clap::ValueEnum)]
enum GroupArg {
    Isometry,
    Similarity,
    /// Lines and labelled points only.
    Affine,
    /// Affine maps fixing the origin; lines and labelled points only.
    Linear,
}

/// A length in mm that is a positive, finite number.
fn positive_mm(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        Ok(v) => Err(format!("{v} is not a positive length in mm")),
        Err(_) => Err(format!("`{s}` is not a number")),
    }
}

/// A fitting tolerance: a positive length, `0.01mm`, `10um` or a plain number of mm.
fn fit_length(s: &str) -> Result<f64, String> {
    let t = s.trim();
    let (number, scale) = if let Some(n) = t.strip_suffix("mm") {
        (n, 1.0)
    } else if let Some(n) = t.strip_suffix("um").or_else(|| t.strip_suffix("µm")) {
        (n, 1e-3)
    } else {
        (t, 1.0)
    };
    match number.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v * scale),
        Ok(v) => Err(format!("{v} is not a positive length")),
        Err(_) => Err(format!("`{s}` is not a length such as `0.01mm`")),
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
                set,
                record,
                dxf,
                thumbnail,
                metrics_only,
            } => {
                if let Some(mib) = memory_limit {
                    mgr::memory::set_limit((mib as usize).saturating_mul(1 << 20));
                }
                use mgr::output::thumbnail::Select;
                let select = match thumbnail {
                    Some(name) if name.is_empty() => Select::Thumbnail(None),
                    Some(name) => Select::Thumbnail(Some(name)),
                    None if metrics_only => Select::Nothing,
                    None => Select::All,
                };
                cli::run(
                    &file,
                    &out,
                    &set,
                    record.as_deref(),
                    &mgr::output::Formats { dxf, select },
                    color,
                )
            }
            Command::Explore {
                file,
                out,
                grid: _,
                random,
                seed,
                jobs,
                resume,
                export,
                sheet,
                emit,
                derive,
                from,
                rules,
                depth,
                max,
            } => {
                if derive {
                    let req = mgr::explore::DeriveRequest {
                        program: &file,
                        out: &out,
                        from: from.as_deref().unwrap_or_default(),
                        rules: &rules,
                        depth: depth as usize,
                        max: max as usize,
                    };
                    return cli::explore_derive(&req, color);
                }
                let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
                let exe = std::env::current_exe().unwrap_or_else(|_| PathBuf::from("mgr"));
                let mode = match random {
                    Some(n) => mgr::explore::plan::Mode::Random {
                        n: n as usize,
                        seed,
                    },
                    None => mgr::explore::plan::Mode::Grid,
                };
                let req = mgr::explore::SweepRequest {
                    program: &file,
                    out: &out,
                    mode,
                    jobs: jobs.map_or(cores, |j| j as usize),
                    resume,
                    exe: &exe,
                    sheet: sheet.as_deref(),
                    select: if emit.contains(&EmitArg::All) {
                        mgr::output::thumbnail::Select::All
                    } else if emit.contains(&EmitArg::Thumb) {
                        mgr::output::thumbnail::Select::Thumbnail(sheet.clone())
                    } else {
                        mgr::output::thumbnail::Select::Nothing
                    },
                };
                let export = export.map(|e| match e {
                    ExportArg::Csv => mgr::explore::export::Format::Csv,
                    ExportArg::Json => mgr::explore::export::Format::Json,
                });
                cli::explore(&req, export, color)
            }
            Command::Render {
                file,
                fit_curves,
                output,
                name,
                size,
                regions,
            } => {
                let read = mgr::io::ReadOptions {
                    fit_curves,
                    regions,
                };
                cli::render(&file, &output, name.as_deref(), size, &read, color)
            }
            Command::Builtins { markdown } => {
                print!("{}", cli::builtins_listing(markdown));
                ExitCode::SUCCESS
            }
            Command::Match {
                lhs,
                design,
                fit_curves,
                group,
                no_reflections,
                json,
                list,
            } => {
                let read = mgr::io::ReadOptions {
                    fit_curves,
                    regions: false,
                };
                let kind = match group {
                    GroupArg::Isometry => mgr::rules::GroupKind::Isometry,
                    GroupArg::Similarity => mgr::rules::GroupKind::Similarity,
                    GroupArg::Affine => mgr::rules::GroupKind::Affine,
                    GroupArg::Linear => mgr::rules::GroupKind::Linear,
                };
                let group = mgr::rules::Group {
                    kind,
                    reflections: !no_reflections,
                    scale: None,
                };
                cli::match_files(&lhs, &design, group, json, list, &read, color)
            }
            Command::Repl { file, out } => cli::repl(file.as_deref(), &out),
            Command::Fmt { files, check } => cli::fmt(&files, check, color),
            Command::Watch { file, out, serve } => mgr::watch::watch(&mgr::watch::Options {
                file: &file,
                out: &out,
                serve: serve.as_deref(),
                color,
            }),
            Command::Lsp => mgr::lsp::serve(),
            Command::Restore {
                surface,
                out,
                resolution,
            } => cli::restore(&surface, &out, resolution, color),
            Command::Tools {
                file,
                linuxcnc,
                mm,
                output,
            } => cli::tools(&file, linuxcnc, !mm, output.as_deref(), color),
            Command::Sim {
                gcode,
                stock,
                tools,
                tool_table,
                tool_table_inch,
                library,
                tools_units,
                reader,
                origin,
                top,
                strict,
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
                    tool_table: tool_table.as_deref(),
                    tool_table_inch,
                    library: library.as_deref(),
                    library_units: tools_units.map(|u| match u {
                        UnitsArg::Mm => mgr::toolpath::table_units::TableUnit::Mm,
                        UnitsArg::Inch => mgr::toolpath::table_units::TableUnit::Inch,
                    }),
                    reader: match reader {
                        ReaderArg::Auto => mgr::toolpath::read::Reader::Auto,
                        ReaderArg::Native => mgr::toolpath::read::Reader::Native,
                        ReaderArg::Linuxcnc => mgr::toolpath::read::Reader::Linuxcnc,
                    },
                    origin: &origin,
                    top,
                    strict,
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
            // Never a usage error's 2: an internal failure has its own status.
            eprintln!("mgr: internal error: the evaluator stopped unexpectedly");
            ExitCode::from(70)
        }
    }
}
