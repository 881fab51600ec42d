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
    let text = std::fs::read_to_string(path).map_err(|e| {
        Diagnostic::error(
            "mgr::io::unreadable",
            format!("cannot read `{}`: {e}", path.display()),
        )
    })?;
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

pub fn run(path: &Path, out: &Path, color: bool) -> ExitCode {
    let file = match load(path) {
        Ok(f) => f,
        Err(d) => return exit(report(&[d], color)),
    };
    let outcome = eval::run_source(&file, Loader::default());
    for line in &outcome.printed {
        println!("{line}");
    }
    if report(&outcome.diagnostics, color) {
        return ExitCode::FAILURE;
    }
    match output::write_emits(&outcome.emits, out) {
        Ok(written) => {
            for w in written {
                eprintln!("wrote {}", w.display());
            }
            ExitCode::SUCCESS
        }
        Err(d) => exit(report(&[d], color)),
    }
}

pub fn render(path: &Path, to: &Path, name: Option<&str>, size: u32, color: bool) -> ExitCode {
    match output::render_file(path, to, name, size) {
        Ok(()) => {
            eprintln!("wrote {}", to.display());
            ExitCode::SUCCESS
        }
        Err(diags) => exit(report(&diags, color)),
    }
}

/// A shape from an `.svg` drawing, or the last shape a `.mgr` program emits.
fn load_shape(path: &Path) -> Result<crate::shape::Shape, Vec<Diagnostic>> {
    let file = load(path).map_err(|d| vec![d])?;
    let is_svg = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("svg"));
    if is_svg {
        let elements = crate::io::read_svg(&file).map_err(|d| vec![d])?;
        return Ok(crate::shape::Shape::from_elements(elements));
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
    color: bool,
) -> ExitCode {
    let (a, c) = match (load_shape(lhs), load_shape(design)) {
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
    let m = match crate::rules::find_matches(&a, &c, &group) {
        Ok(m) => m,
        Err(why) => {
            let d = Diagnostic::error(
                "mgr::rule::indeterminate",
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
            for (k, (t, s)) in m.transforms.iter().zip(&m.subshape_of).enumerate() {
                let r = t.to_rows();
                let f = crate::shape::listing_num;
                println!(
                    "{k:>5}  subshape {s:>4}  [[{}, {}, {}], [{}, {}, {}]]",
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

/// `mgr repl`: a session on the terminal, or over a script piped to standard input.
pub fn repl(file: Option<&Path>, out: &Path) -> ExitCode {
    crate::repl::run(file, out)
}

/// What `mgr sim` is asked to do.
pub struct SimRequest<'a> {
    pub gcode: &'a Path,
    /// `WxDxT` in millimetres.
    pub stock: &'a str,
    /// `N=KIND:DIAMETER[:EXTRA]`, one per tool.
    pub tools: &'a [String],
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

fn spec_error(what: &str, spec: &str, why: String) -> Diagnostic {
    Diagnostic::error("mgr::sim::spec", format!("bad {what} `{spec}`: {why}"))
}

/// `mgr sim`: simulate G-code (ours or another CAM program's) on a block and write what the
/// tools left.
pub fn sim(req: &SimRequest, color: bool) -> ExitCode {
    match sim_inner(req) {
        Ok(()) => ExitCode::SUCCESS,
        Err(d) => exit(report(&[d], color)),
    }
}

fn sim_inner(req: &SimRequest) -> Result<(), Diagnostic> {
    use crate::stone::{export, read, sim, Stone};
    use crate::toolpath::read as gread;
    let stock =
        gread::parse_stock_spec(req.stock).map_err(|why| spec_error("stock", req.stock, why))?;
    let mut tools = Vec::new();
    for t in req.tools {
        tools.push(gread::parse_tool_spec(t).map_err(|why| spec_error("tool", t, why))?);
    }
    let file = load(req.gcode)?;
    let path = gread::read_gcode_named(&file.name, &file.text, &tools, stock.clone())?;
    let mut stone = Stone::new(
        &stock,
        req.resolution,
        req.memory_limit_mib.saturating_mul(1 << 20),
    )
    .map_err(|d| d.with_help("pass a coarser `--resolution` or a larger `--memory-limit` (MiB)"))?;
    let report = sim::simulate(&mut stone, &path, &sim::SimOptions { progress: true })?;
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
        write(p, &export::npy_height_map(&stone))?;
        write(
            &p.with_extension("json"),
            export::height_map_json(&stone).as_bytes(),
        )?;
    }
    if let Some(p) = req.png {
        write(
            p,
            &export::hillshade_png(
                &stone,
                &export::ShadeOptions {
                    contour_interval: req.contours,
                    ..Default::default()
                },
            )?,
        )?;
    }
    if let Some(p) = req.stl {
        write(p, &export::stl(&stone))?;
    }
    if !report.rapid_cuts.is_empty() {
        eprintln!(
            "warning: {} rapid move{} cut the stone",
            report.rapid_cuts.len(),
            if report.rapid_cuts.len() == 1 {
                ""
            } else {
                "s"
            }
        );
    }
    if req.json {
        println!("{}", output::stone_json(&stone));
    } else {
        let levels = read::levels(&stone);
        println!(
            "{} moves on {} ({} x {} columns of {} mm): removed {:.1} mm^3, {} level{}",
            report.moves,
            stock.describe(),
            stone.grid.nx,
            stone.grid.ny,
            stone.grid.res,
            stone.removed_volume(),
            levels.len(),
            if levels.len() == 1 { "" } else { "s" }
        );
        for l in levels {
            println!("  z = {:.3} mm: {:.1} mm^2", l.z, l.area);
        }
    }
    Ok(())
}
