//! `restore(surface)` in the language: a carved surface (a height map file, or a stone a
//! program simulated) back to its making — the layout, the tools and the job that remakes it.

use std::path::Path;
use std::rc::Rc;

use super::{opt, req, Args, Builtin, Ty, RANGE, TYPE};
use crate::diag::Diagnostic;
use crate::eval::interp::Interp;
use crate::eval::value::{Number, Value};
use crate::making::{Given, Making};
use crate::restore::input::{self, HeightMap};
use crate::toolpath::ir::Stock;

type R = Result<Value, Diagnostic>;

/// The surface argument: a path (relative to the program's folder) or a carved stone.
fn surface(it: &Interp, a: &Args, res: f64) -> Result<(HeightMap, String), Diagnostic> {
    match a.value(0) {
        Some(Value::Str(p)) => {
            let file = it.file();
            let named = Path::new(&file.name);
            let path = match named.parent() {
                Some(dir) if named.is_file() && Path::new(&**p).is_relative() => dir.join(&**p),
                _ => Path::new(&**p).to_path_buf(),
            };
            let hm =
                input::read(&path, res).map_err(|d| d.with_label(a.span(0), "this surface"))?;
            Ok((hm, format!("`{p}`")))
        }
        Some(Value::Making(m)) => match m.as_ref() {
            Making::Carved(stone) => {
                let Stock::Block { material, .. } = &stone.stock;
                Ok((
                    HeightMap::of_stone(stone, material),
                    "a simulated stone".into(),
                ))
            }
            other => Err(a.error(
                0,
                TYPE,
                format!(
                    "`surface` must be a height map's path or a carved stone, found {}",
                    other.type_name()
                ),
            )),
        },
        Some(v) => Err(a
            .error(
                0,
                TYPE,
                format!(
                    "`surface` must be a height map's path or a carved stone, found {}",
                    v.type_name()
                ),
            )
            .with_help(
                "give a `.npy` height map (with its `.json`), a float `.tif` DEM, an `.stl`, or `simulate(job)`",
            )),
        None => Err(a.error(0, TYPE, "a surface is needed")),
    }
}

/// `restore(surface, missing, resolution)`: `[layout, tools, job, depths, distances, deviation,
/// found, completion]` — the layout as one shape, the tools and the depths and distances m one
/// per phase, the job that remakes the stone, the remade stone's `[RMS, max]` deviation from
/// the surface, the stone as it was found (its missing parts cut away, to be drawn), and the
/// job that completes it (`none` when nothing is missing); `missing` (a region) marks a broken
/// part as unknown before restoring.
fn restore(it: &mut Interp, a: &Args) -> R {
    let res_slot = a.slot("resolution");
    let res = if a.has(res_slot) {
        let r = a.length(res_slot)?;
        if !(r.is_finite() && r > 0.0) {
            return Err(a.error(res_slot, RANGE, "`resolution` must be greater than 0"));
        }
        r
    } else {
        0.2
    };
    let (mut seen, source) = surface(it, a, res)?;
    let gone = a.slot("missing");
    match a.value(gone) {
        None => {}
        Some(Value::Region(r)) => {
            for iy in 0..seen.ny {
                for ix in 0..seen.nx {
                    if r.contains(seen.center(ix, iy)) {
                        let i = seen.index(ix, iy);
                        seen.z[i] = f32::NAN;
                    }
                }
            }
        }
        Some(v) => {
            return Err(a
                .error(
                    gone,
                    TYPE,
                    format!("`missing` must be a region, found {}", v.type_name()),
                )
                .with_help("make one with `region(shape)`"))
        }
    }
    let memory = crate::memory::limit() as u64;
    let found = seen
        .as_found(memory)
        .map_err(|d| d.with_label(a.call, "restoring this surface"))?;
    let r = crate::eval::restored::restore(seen, &source, memory)
        .map_err(|d| d.with_label(a.call, "restoring this surface"))?;
    let tools: Vec<Value> = r
        .job
        .tools
        .iter()
        .map(|t| {
            Value::Making(Rc::new(Making::Tool(
                t.clone(),
                Given::default(),
                Vec::new(),
            )))
        })
        .collect();
    let length = |v: f64| Value::Num(Number::length(v));
    let depths = r.groups.iter().map(|g| length(g.depth)).collect();
    let distances = r.groups.iter().map(|g| length(g.distance)).collect();
    let deviation = vec![length(r.deviation.rms), length(r.deviation.max)];
    // What is left to cut on the stone as found, its broken part made good: `none` when
    // nothing is missing (as `mgr restore` writes completion.ngc).
    let completion = match crate::restore::complete::completion(
        &r.job,
        &r.seen,
        crate::restore::complete::MARGIN,
    ) {
        Some(tp) => Value::Making(Rc::new(Making::Job(tp, Box::default()))),
        None => Value::None,
    };
    let machine = Box::default();
    Ok(Value::list(vec![
        Value::shape(r.layout()),
        Value::list(tools),
        Value::Making(Rc::new(Making::Job(r.job, machine))),
        Value::list(depths),
        Value::list(distances),
        Value::list(deviation),
        Value::Making(Rc::new(Making::Carved(found))),
        completion,
    ]))
}

#[rustfmt::skip]
pub static BUILTINS: &[Builtin] = &[
    Builtin { name: "restore", params: &[req("surface", Ty::Any), opt("missing", Ty::Any), opt("resolution", Ty::Length)], variadic: false, ret: Ty::List, doc: "a carved surface back to its making: `[layout, tools, job, depths, distances, deviation, found, completion]` — the layout (lines engraved on and at a distance), the tools, depths and distances m one per phase, the job that remakes the stone, the remade stone's `[RMS, max]` deviation from the surface, the stone as found (missing parts cut away), and the job that completes it where parts are missing (`none` when none is); `surface` a height map (`.npy` with its `.json`, a float TIFF DEM, or an `.stl` read at `resolution`) or a carved stone, `missing` a region of it that is broken off", run: restore },
];
