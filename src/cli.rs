//! The commands behind the `mgr` binary, as library functions (so tests can drive them).

use std::path::Path;
use std::process::ExitCode;
use std::sync::Arc;

use crate::diag::{Diagnostic, SourceFile};
use crate::eval::{self, Loader};
use crate::output;

/// Print diagnostics to stderr; returns whether any was an error.
pub fn report(diags: &[Diagnostic], color: bool) -> bool {
    for d in diags {
        eprint!("{}", d.render(color));
    }
    diags.iter().any(Diagnostic::is_error)
}

fn load(path: &Path) -> Result<Arc<SourceFile>, Diagnostic> {
    let unreadable = |e: std::io::Error| {
        Diagnostic::error(
            "mgr::io::unreadable",
            format!("cannot read `{}`: {e}", path.display()),
        )
    };
    let text = if crate::io::drawing_format(path) == Some("dxf") {
        // Older DXF files are in the drawing's code page, not UTF-8: keep what is readable.
        let bytes = std::fs::read(path).map_err(unreadable)?;
        String::from_utf8(bytes)
            .unwrap_or_else(|e| String::from_utf8_lossy(e.as_bytes()).into_owned())
    } else {
        std::fs::read_to_string(path).map_err(unreadable)?
    };
    Ok(SourceFile::new(path.display().to_string(), text))
}

fn exit(failed: bool) -> ExitCode {
    if failed {
        ExitCode::FAILURE
    } else {
        ExitCode::SUCCESS
    }
}

pub fn check(path: &Path, color: bool) -> ExitCode {
    let file = match load(path) {
        Ok(f) => f,
        Err(d) => return exit(report(&[d], color)),
    };
    let diags = eval::check_source(&file, &Loader::default());
    let failed = report(&diags, color);
    if !failed {
        eprintln!("{}: no problems found", path.display());
    }
    exit(failed)
}

/// `mgr run FILE [--set NAME=VALUE]...`; with `record`, a JSON record of the run is written
/// there whatever happens (`explore::record`).
pub fn run(
    path: &Path,
    out: &Path,
    sets: &[String],
    record: Option<&Path>,
    formats: &output::Formats,
    color: bool,
) -> ExitCode {
    if record.is_none() {
        crate::stone::sim::set_progress_reporter(&show_progress);
    }
    let started = std::time::Instant::now();
    let file = match load(path) {
        Ok(f) => f,
        Err(d) => {
            let code = exit(report(std::slice::from_ref(&d), color));
            crate::explore::record::write_failure(record, &[d], started);
            return code;
        }
    };
    let stream: Option<Box<dyn std::io::Write>> = match record {
        Some(_) => None,
        None => Some(Box::new(std::io::stdout())),
    };
    let run = crate::explore::run_one_as(&file, sets, out, stream, formats);
    let failed = report(&run.diagnostics, color);
    if !failed {
        for (name, v) in &run.metrics {
            eprintln!("metric {name} = {v}");
        }
        for w in &run.files {
            eprintln!("wrote {}", w.display());
        }
    }
    crate::explore::record::write(record, &run, started);
    exit(failed)
}

pub fn render(
    path: &Path,
    to: &Path,
    name: Option<&str>,
    size: u32,
    read: &crate::io::ReadOptions,
    color: bool,
) -> ExitCode {
    match output::render_file(path, to, name, size, read) {
        Ok(()) => {
            eprintln!("wrote {}", to.display());
            ExitCode::SUCCESS
        }
        Err(diags) => exit(report(&diags, color)),
    }
}

/// A shape from an `.svg` or `.dxf` drawing, or the last shape a `.mgr` program emits.
fn load_shape(
    path: &Path,
    read: &crate::io::ReadOptions,
) -> Result<crate::shape::Shape, Vec<Diagnostic>> {
    let file = load(path).map_err(|d| vec![d])?;
    if let Some(elements) = crate::io::read_drawing(path, &file, read) {
        return Ok(crate::shape::Shape::from_elements(
            elements.map_err(|d| vec![d])?,
        ));
    }
    let outcome = eval::run_source(&file, Loader::default());
    if outcome.has_errors() {
        return Err(outcome.diagnostics);
    }
    let shape = outcome
        .emits
        .iter()
        .rev()
        .find_map(|e| eval::builtins::to_shape(&e.value));
    shape.map(|s| (*s).clone()).ok_or_else(|| {
        vec![Diagnostic::error(
            "mgr::match::no-shape",
            format!("`{}` emits no shape", path.display()),
        )
        .with_help("end the program with `emit SHAPE`")]
    })
}

/// `mgr match`: where does the left shape occur in the design?
pub fn match_files(
    lhs: &Path,
    design: &Path,
    group: crate::rules::Group,
    json: bool,
    list: bool,
    read: &crate::io::ReadOptions,
    color: bool,
) -> ExitCode {
    let (a, c) = match (load_shape(lhs, read), load_shape(design, read)) {
        (Ok(a), Ok(c)) => (a, c),
        (a, c) => {
            let mut diags = a.err().unwrap_or_default();
            diags.extend(c.err().unwrap_or_default());
            return exit(report(&diags, color));
        }
    };
    if c.is_empty() {
        let d = Diagnostic::error(
            "mgr::rule::empty-design",
            format!("`{}` is empty: there is nothing to match", design.display()),
        );
        return exit(report(&[d], color));
    }
    if let Err(why) = crate::rules::budget::check(&a, &c) {
        let d = Diagnostic::error(crate::eval::builtins::rules::TOO_LARGE, why)
            .with_help("match in a smaller part of the design, or with a smaller left side");
        return exit(report(&[d], color));
    }
    let m = match crate::rules::find_matches(&a, &c, &group) {
        Ok(m) => m,
        Err(why) => {
            let d = Diagnostic::error(
                why.code(),
                format!("`{}`: {}", lhs.display(), why.message()),
            )
            .with_help(why.help());
            return exit(report(&[d], color));
        }
    };
    if json {
        let mut out = format!(
            "{{\"subshapes\": {}, \"transformations\": {}, \"group\": \"{}\"",
            m.subshapes,
            m.transforms.len(),
            group.describe()
        );
        if list {
            let items: Vec<String> = m
                .transforms
                .iter()
                .zip(&m.subshape_of)
                .map(|(t, s)| {
                    format!(
                        "{{\"subshape\": {s}, \"matrix\": {}}}",
                        eval::replay::json_matrix(t)
                    )
                })
                .collect();
            out.push_str(&format!(", \"matches\": [{}]", items.join(", ")));
        }
        out.push('}');
        println!("{out}");
    } else {
        println!(
            "{} distinct subshape{}, {} transformation{} ({})",
            m.subshapes,
            if m.subshapes == 1 { "" } else { "s" },
            m.transforms.len(),
            if m.transforms.len() == 1 { "" } else { "s" },
            group.describe()
        );
        if list {
            let f = crate::shape::listing_num;
            for (k, (t, s)) in m.transforms.iter().zip(&m.subshape_of).enumerate() {
                if k == 0 || m.subshape_of[k - 1] != *s {
                    let n = m.subshape_of.iter().filter(|&&x| x == *s).count();
                    println!(
                        "subshape {s}: {n} transformation{}",
                        if n == 1 { "" } else { "s" }
                    );
                }
                let r = t.to_rows();
                println!(
                    "{k:>7}  [[{}, {}, {}], [{}, {}, {}]]",
                    f(r[0][0]),
                    f(r[0][1]),
                    f(r[0][2]),
                    f(r[1][0]),
                    f(r[1][1]),
                    f(r[1][2])
                );
            }
        }
    }
    ExitCode::SUCCESS
}

/// The builtins with signatures and one-line docs, as text or a Markdown table.
pub fn builtins_listing(markdown: bool) -> String {
    let mut out = String::new();
    if markdown {
        out.push_str("| function | what it gives |\n| --- | --- |\n");
    }
    for b in eval::builtins::list() {
        if markdown {
            out.push_str(&format!("| `{}` | {} |\n", b.signature(), b.doc));
        } else {
            out.push_str(&format!("{:<44} {}\n", b.signature(), b.doc));
        }
    }
    if markdown {
        out.push_str("\nConstants: ");
        let names: Vec<String> = eval::builtins::CONSTANTS
            .iter()
            .map(|(n, _)| format!("`{n}`"))
            .collect();
        out.push_str(&names.join(", "));
        out.push_str(".\n");
    }
    out
}

/// The first error of a failed load (the rest follow from it or repeat it).
fn first_error(mut ds: Vec<Diagnostic>) -> Diagnostic {
    let at = ds.iter().position(Diagnostic::is_error).unwrap_or(0);
    if ds.is_empty() {
        return Diagnostic::error("mgr::tools::table", "the library could not be read");
    }
    ds.swap_remove(at)
}

/// `mgr tools FILE`: a tool library listed, or written as a LinuxCNC tool table.
pub fn tools(
    path: &Path,
    linuxcnc: bool,
    inch: bool,
    output: Option<&Path>,
    color: bool,
) -> ExitCode {
    let run = || -> Result<(), Vec<Diagnostic>> {
        let file = load(path).map_err(|d| vec![d])?;
        let lib = crate::host::library::load(&file, inch)?;
        let text = if linuxcnc {
            crate::making::library::to_table(&lib)
        } else {
            crate::host::library::listing(&lib)
        };
        match output {
            Some(p) => std::fs::write(p, text).map_err(|e| {
                vec![Diagnostic::error(
                    "mgr::io::write",
                    format!("cannot write `{}`: {e}", p.display()),
                )]
            }),
            None => {
                print!("{text}");
                Ok(())
            }
        }
    };
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(ds) => exit(report(&ds, color)),
    }
}

/// `mgr repl`: a session on the terminal, or over a script piped to standard input.
pub fn repl(file: Option<&Path>, out: &Path) -> ExitCode {
    crate::repl::run(file, out)
}

/// What `mgr sim` is asked to do.
pub struct SimRequest<'a> {
    pub gcode: &'a Path,
    /// `WxDxT` in millimetres, or `auto`.
    pub stock: &'a str,
    /// `N=KIND:DIAMETER[:EXTRA]` per tool, `*=...` for every tool not listed.
    pub tools: &'a [String],
    /// A LinuxCNC tool table, and whether its diameters are in inches.
    pub tool_table: Option<&'a Path>,
    pub tool_table_inch: bool,
    /// A tool library (`mgr tools`' files).
    pub library: Option<&'a Path>,
    /// The unit of a library that is a `.tbl` not written by mgr (`--tools-units`).
    pub library_units: Option<crate::toolpath::table_units::TableUnit>,
    pub reader: crate::toolpath::read::Reader,
    /// `corner`, `centre` or `X,Y`: where the program's zero is on the block.
    pub origin: &'a str,
    /// The program's z at the block's top.
    pub top: f64,
    /// Cuts beyond the block are errors.
    pub strict: bool,
    pub resolution: f64,
    /// Memory the stone may take, in MiB.
    pub memory_limit_mib: u64,
    pub heightmap: Option<&'a Path>,
    pub png: Option<&'a Path>,
    /// Contour lines on the render every so many mm.
    pub contours: Option<f64>,
    pub stl: Option<&'a Path>,
    pub json: bool,
}

/// `mgr sim`: simulate G-code (ours or another CAM program's) on a block and write what the
/// tools left.
pub fn sim(req: &SimRequest, color: bool) -> ExitCode {
    crate::stone::sim::set_progress_reporter(&show_progress);
    match sim_inner(req) {
        Ok(warnings) => exit(report(&warnings, color)),
        Err(d) => exit(report(&[d], color)),
    }
}

/// The progress bar of long simulations: on a terminal only, shown once a run has taken a
/// second.
fn show_progress(p: crate::stone::sim::SimProgress) {
    use crate::stone::sim::SimProgress;
    use std::io::IsTerminal;
    use std::sync::Mutex;
    use std::time::{Duration, Instant};
    static BAR: Mutex<Option<(indicatif::ProgressBar, Instant, bool)>> = Mutex::new(None);
    let Ok(mut bar) = BAR.lock() else { return };
    match p {
        SimProgress::Start { total } => {
            if !std::io::stderr().is_terminal() {
                return;
            }
            let b = indicatif::ProgressBar::with_draw_target(
                Some(total as u64),
                indicatif::ProgressDrawTarget::hidden(),
            );
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "cutting the stone {bar:30} {pos}/{len} moves, about {eta} left",
            ) {
                b.set_style(style.progress_chars("=> "));
            }
            *bar = Some((b, Instant::now(), false));
        }
        SimProgress::Advance { moves } => {
            if let Some((b, start, shown)) = bar.as_mut() {
                b.inc(moves as u64);
                if !*shown && start.elapsed() > Duration::from_secs(1) {
                    b.set_draw_target(indicatif::ProgressDrawTarget::stderr());
                    *shown = true;
                }
            }
        }
        SimProgress::Finish => {
            if let Some((b, _, _)) = bar.take() {
                b.finish_and_clear();
            }
        }
    }
}

/// Standard output that ends quietly when the reader has gone (`mgr sim … | head -1`).
struct Out {
    closed: bool,
}

impl Out {
    fn line(&mut self, s: &str) {
        use std::io::Write;
        if self.closed {
            return;
        }
        let mut o = std::io::stdout().lock();
        if writeln!(o, "{s}").and_then(|()| o.flush()).is_err() {
            self.closed = true;
        }
    }
}

fn sim_inner(req: &SimRequest) -> Result<Vec<Diagnostic>, Diagnostic> {
    use crate::stone::{export, read};
    use crate::toolpath::read::ReadBy;
    let table = req.tool_table.map(load).transpose()?;
    let mut table_notes = Vec::new();
    let library: Vec<(u32, crate::toolpath::ir::Tool)> = match req.library {
        Some(p) => {
            let file = load(p)?;
            let inch = library_unit(&file, req.library_units, &mut table_notes)?;
            crate::host::library::load(&file, inch)
                .map_err(first_error)?
                .into_iter()
                .map(|t| (t.tool.number.unwrap_or(0), t.tool))
                .collect()
        }
        None => Vec::new(),
    };
    let file = load(req.gcode)?;
    let reads = crate::stone::Reads {
        json: req.json,
        height_map: req.heightmap.is_some(),
        png: req.png.is_some(),
        stl: req.stl.is_some(),
    };
    let done = crate::host::sim::simulate(&crate::host::sim::SimSpec {
        name: &file.name,
        gcode: &file.text,
        stock: req.stock,
        tools: req.tools,
        tool_table: table.as_ref().map(|t| (t.name.as_str(), t.text.as_str())),
        tool_table_inch: req.tool_table_inch,
        library: &library,
        reader: req.reader,
        origin: req.origin,
        top: req.top,
        strict: req.strict,
        resolution: req.resolution,
        memory_limit_mib: req.memory_limit_mib,
        reads,
    })?;
    for note in &done.notes {
        eprintln!("{note}");
    }
    let stone = &done.stone;
    let write = |p: &Path, bytes: &[u8]| {
        std::fs::write(p, bytes).map_err(|e| {
            Diagnostic::error(
                "mgr::io::write",
                format!("cannot write `{}`: {e}", p.display()),
            )
        })?;
        eprintln!("wrote {}", p.display());
        Ok::<(), Diagnostic>(())
    };
    if let Some(p) = req.heightmap {
        write(p, &export::npy_height_map(stone))?;
        write(
            &p.with_extension("json"),
            export::height_map_json(stone).as_bytes(),
        )?;
    }
    if let Some(p) = req.png {
        write(
            p,
            &export::hillshade_png(
                stone,
                &export::ShadeOptions {
                    contour_interval: req.contours,
                    ..Default::default()
                },
            )?,
        )?;
    }
    if let Some(p) = req.stl {
        write(p, &export::stl(stone))?;
    }
    let mut out = Out { closed: false };
    let reader = match done.by {
        ReadBy::Native => "native",
        ReadBy::Linuxcnc => "linuxcnc",
    };
    if req.json {
        let json_beyond: Vec<String> = done
            .beyond_kinds()
            .iter()
            .map(|(code, moves, volume)| {
                let key = code.trim_start_matches("mgr::sim::").replace('-', "_");
                format!(
                    "\"{key}\": {{\"count\": {}, \"first\": {}{}}}",
                    moves.len(),
                    moves
                        .first()
                        .map_or("null".to_string(), |m| format!("\"{}\"", done.source_of(m))),
                    volume.map_or(String::new(), |v| format!(
                        ", \"volume\": {}",
                        crate::shape::listing_num(v)
                    ))
                )
            })
            .collect();
        let stone_json = output::stone_json(stone);
        let body = stone_json
            .trim_end()
            .strip_suffix('}')
            .unwrap_or(&stone_json);
        out.line(&format!(
            "{body}, \"reader\": \"{reader}\", \"moves\": {}, \"beyond_block\": {{{}}}}}",
            done.report.moves,
            json_beyond.join(", ")
        ));
    } else {
        let levels = read::levels(stone);
        out.line(&format!(
            "{} moves on {} ({} x {} columns of {} mm): removed {:.1} mm^3, {} level{}",
            done.report.moves,
            done.stock.describe(),
            stone.grid.nx,
            stone.grid.ny,
            stone.grid.res,
            stone.removed_volume(),
            levels.len(),
            if levels.len() == 1 { "" } else { "s" }
        ));
        for l in levels {
            out.line(&format!("  z = {:.3} mm: {:.1} mm^2", l.z, l.area));
        }
    }
    table_notes.extend(done.warnings);
    Ok(table_notes)
}

/// Whether a library file's diameters are inches: a `.tbl`'s unit as it says or `given` says
/// (`table_units`), its implausible diameters warned about in `notes`; a `.mgr`'s are
/// lengths with their units, and this is not asked.
fn library_unit(
    file: &std::sync::Arc<crate::diag::SourceFile>,
    given: Option<crate::toolpath::table_units::TableUnit>,
    notes: &mut Vec<Diagnostic>,
) -> Result<bool, Diagnostic> {
    use crate::toolpath::table_units::{implausible, unit_of, TableUnit};
    if !file.name.to_ascii_lowercase().ends_with(".tbl") {
        return Ok(true);
    }
    const FLAG: &str = "--tools-units";
    let (unit, note) = unit_of(&file.text, given, FLAG).map_err(|d| d.in_file(file))?;
    let found = note.into_iter().chain(implausible(&file.text, unit, FLAG));
    notes.extend(found.map(|d| d.in_file(file)));
    Ok(unit == TableUnit::Inch)
}

/// `mgr fmt`: format files in place, or with `check` only name those that would change (exit
/// 1 then). A file with syntax errors is reported and left alone (exit 1).
pub fn fmt(files: &[std::path::PathBuf], check: bool, color: bool) -> ExitCode {
    let mut failed = false;
    for path in files {
        let file = match load(path) {
            Ok(f) => f,
            Err(d) => {
                failed |= report(&[d], color);
                continue;
            }
        };
        let text = match crate::fmt::format(&file) {
            Ok(t) => t,
            Err(diags) => {
                report(&diags, color);
                failed = true;
                continue;
            }
        };
        if text == file.text {
            continue;
        }
        if check {
            println!("would reformat {}", path.display());
            failed = true;
        } else if let Err(e) = std::fs::write(path, text) {
            let d = Diagnostic::error(
                "mgr::io::write",
                format!("cannot write `{}`: {e}", path.display()),
            );
            failed |= report(&[d], color);
        } else {
            eprintln!("formatted {}", path.display());
        }
    }
    exit(failed)
}

/// `mgr explore`: a sweep of a program's parameters, with a progress bar on terminals.
pub fn explore(
    req: &crate::explore::SweepRequest,
    export: Option<crate::explore::export::Format>,
    color: bool,
) -> ExitCode {
    use std::io::IsTerminal;
    let bar = indicatif::ProgressBar::hidden();
    if std::io::stderr().is_terminal() {
        bar.set_draw_target(indicatif::ProgressDrawTarget::stderr());
    }
    if let Ok(style) =
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} ({eta} left)")
    {
        bar.set_style(style);
    }
    let mut progress = |done: usize, todo: usize| {
        bar.set_length(todo as u64);
        bar.set_position(done as u64);
    };
    let summary = match crate::explore::sweep(req, &mut progress) {
        Ok(s) => s,
        Err(diags) => {
            bar.finish_and_clear();
            return exit(report(&diags, color));
        }
    };
    bar.finish_and_clear();
    let mut written = summary.written.clone();
    if let Some(format) = export {
        let rows = crate::explore::db::open(req.out).and_then(|c| crate::explore::db::runs(&c));
        match rows.and_then(|rows| crate::explore::export::write(&rows, req.out, format)) {
            Ok(p) => written.push(p),
            Err(d) => return exit(report(&[d], color)),
        }
    }
    eprintln!(
        "{} runs planned: {} made ({} ok, {} failed), {} already done",
        summary.planned,
        summary.ok + summary.failed,
        summary.ok,
        summary.failed,
        summary.skipped
    );
    for w in written {
        eprintln!("wrote {}", w.display());
    }
    ExitCode::SUCCESS
}

/// `mgr explore --derive`: the designs a grammar generates, counted per depth.
pub fn explore_derive(req: &crate::explore::DeriveRequest, color: bool) -> ExitCode {
    match crate::explore::derive(req) {
        Ok((lang, written)) => {
            let counts: Vec<String> = lang.counts.iter().map(|c| c.to_string()).collect();
            println!(
                "designs per depth: {} ({} in all{})",
                counts.join(", "),
                lang.designs.len(),
                if lang.truncated {
                    ", stopped at --max"
                } else {
                    ""
                }
            );
            for w in written {
                eprintln!("wrote {}", w.display());
            }
            ExitCode::SUCCESS
        }
        Err(diags) => exit(report(&diags, color)),
    }
}

/// `mgr restore`: a carved surface back to its making; the program, the report, the residual
/// picture and the G-code written into `out`.
pub fn restore(surface: &Path, out: &Path, res: f64, color: bool) -> ExitCode {
    match restore_inner(surface, out, res) {
        Ok(()) => ExitCode::SUCCESS,
        Err(d) => exit(report(&[d], color)),
    }
}

fn restore_inner(surface: &Path, out: &Path, res: f64) -> Result<(), Diagnostic> {
    use crate::restore;
    let seen = restore::input::read(surface, res)?;
    let name = surface
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "a surface".into());
    let r = eval::restored::restore(seen, &format!("`{name}`"), crate::memory::limit() as u64)?;
    let write = |file: &str, bytes: &[u8]| -> Result<(), Diagnostic> {
        let path = out.join(file);
        std::fs::write(&path, bytes).map_err(|e| {
            Diagnostic::error(
                "mgr::restore::write",
                format!("cannot write `{}`: {e}", path.display()),
            )
        })?;
        eprintln!("wrote {}", path.display());
        Ok(())
    };
    std::fs::create_dir_all(out).map_err(|e| {
        Diagnostic::error(
            "mgr::restore::write",
            format!("cannot create `{}`: {e}", out.display()),
        )
    })?;
    write("restored.mgr", r.program.as_bytes())?;
    let text = restore::report::text(&r);
    print!("{text}");
    write("restore-report.txt", text.as_bytes())?;
    let scale = (3.0 * r.seen.res).max(0.3);
    write(
        "restore-residual.png",
        &restore::report::residual_png(&r.seen, &r.remade, scale)?,
    )?;
    // Where parts are missing: the G-code that completes the stone as found.
    if let Some(tp) = restore::complete::completion(&r.job, &r.seen, restore::complete::MARGIN) {
        use crate::toolpath::gcode::{self, Dialect};
        for (suffix, text) in gcode::write(&tp, Dialect::LinuxCnc) {
            write(&format!("completion{suffix}.ngc"), text.as_bytes())?;
        }
    }
    // The program's own emits: the layout's pictures and the job's G-code.
    let file = SourceFile::new("restored.mgr", r.program.clone());
    let outcome = eval::run_source(&file, Loader::default());
    for w in output::write_emits(&outcome.emits, out)? {
        eprintln!("wrote {}", w.display());
    }
    Ok(())
}
