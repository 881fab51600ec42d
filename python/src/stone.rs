//! `mgr.sim` and `mgr.Stone`: G-code simulated on a block, and what the tools left.

use std::path::PathBuf;

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

use crate::error::{diagnostics, raise, raise_one, Diagnostic};
use crate::shape::Shape;

/// The carved stone: a grid of columns `resolution` mm wide, z = 0 at the stock's top.
#[pyclass(module = "mgr", frozen)]
pub struct Stone {
    inner: mgr::stone::Stone,
    warnings: Vec<Diagnostic>,
}

impl Stone {
    pub fn of(inner: mgr::stone::Stone, warnings: Vec<Diagnostic>) -> Stone {
        Stone { inner, warnings }
    }
}

#[pymethods]
impl Stone {
    /// The top of every column as a float32 array of shape `(ny, nx)`: row `iy` at
    /// y = (iy + 0.5) × resolution, from x = 0 up; 0 uncut, negative where carved, −thickness
    /// where cut through — the values of `mgr sim --heightmap`'s `.npy`. The array owns the
    /// buffer mgr computed (no copy).
    #[getter]
    fn heights<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let g = self.inner.grid;
        let buffer = Heights {
            values: mgr::stone::export::height_values(&self.inner),
            shape: (g.ny, g.nx),
        };
        py.import("numpy")?
            .call_method1("asarray", (Bound::new(py, buffer)?,))
    }

    /// Column width (mm).
    #[getter]
    fn resolution(&self) -> f64 {
        self.inner.grid.res
    }

    /// `(width, depth, thickness)` of the block (mm).
    #[getter]
    fn size(&self) -> (f64, f64, f64) {
        let g = self.inner.grid;
        (
            g.nx as f64 * g.res,
            g.ny as f64 * g.res,
            self.inner.stock.thickness(),
        )
    }

    /// Volume removed (mm³).
    #[getter]
    fn removed(&self) -> f64 {
        self.inner.removed_volume()
    }

    /// Warnings of the simulation (cuts beyond the block, an empty file).
    #[getter]
    fn diagnostics(&self) -> Vec<Diagnostic> {
        self.warnings.clone()
    }

    /// The plateaus, from the top down: `[(z, area), ...]` (mm, mm²).
    fn levels(&self) -> Vec<(f64, f64)> {
        mgr::stone::read::levels(&self.inner)
            .iter()
            .map(|l| (l.z, l.area))
            .collect()
    }

    /// The section of the stone at height `z` as a shape (fitted lines and arcs).
    fn section(&self, z: f64) -> Shape {
        Shape::of(mgr::stone::read::section(&self.inner, z))
    }

    /// The islands standing at height `z` (default: the top, 0) as shapely Polygons, their
    /// outlines fitted to lines and arcs and sampled within `tolerance` mm.
    #[pyo3(signature = (z=0.0, tolerance=0.01))]
    fn islands<'py>(&self, py: Python<'py>, z: f64, tolerance: f64) -> PyResult<Bound<'py, PyAny>> {
        let outlines = mgr::stone::read::islands(&self.inner, z)
            .into_iter()
            .map(|i| Shape::of(i.boundary))
            .collect::<Vec<_>>();
        py.import("mgr._shapely")?
            .call_method1("polygons", (outlines, tolerance))
    }

    /// Write the carved surface as binary STL.
    fn to_stl(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        std::fs::write(&path, mgr::stone::export::stl(&self.inner)).map_err(|e| {
            raise_one(
                py,
                mgr::diag::Diagnostic::error(
                    "mgr::io::write",
                    format!("cannot write `{}`: {e}", path.display()),
                ),
            )
        })
    }

    fn __repr__(&self) -> String {
        let g = self.inner.grid;
        format!(
            "<mgr.Stone {} x {} columns of {} mm, removed {:.1} mm^3>",
            g.nx,
            g.ny,
            g.res,
            self.inner.removed_volume()
        )
    }
}

/// The height values, lent to NumPy through the array interface: the array NumPy makes views
/// this buffer (read-only) and keeps it alive as its base, so nothing is copied.
#[pyclass(module = "mgr", frozen)]
struct Heights {
    values: Vec<f32>,
    shape: (usize, usize),
}

#[pymethods]
impl Heights {
    #[getter]
    fn __array_interface__<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("version", 3)?;
        d.set_item("shape", self.shape)?;
        d.set_item("typestr", "<f4")?;
        // The buffer never changes or moves while this object lives (frozen, never resized).
        d.set_item("data", (self.values.as_ptr() as usize, true))?;
        Ok(d)
    }
}

/// The tools as `mgr sim --tool` takes them: a list of `"N=KIND:DIAMETER[:EXTRA]"` strings,
/// or a dict `{N: "KIND:DIAMETER"}` (`"*"` for every tool not listed).
fn tool_specs(tools: &Bound<'_, PyAny>) -> PyResult<Vec<String>> {
    if let Ok(d) = tools.cast::<PyDict>() {
        return d
            .iter()
            .map(|(k, v)| Ok(format!("{}={}", k.str()?, v.extract::<String>()?)))
            .collect();
    }
    if let Ok(s) = tools.cast::<PyString>() {
        return Ok(vec![s.to_cow()?.to_string()]);
    }
    tools.try_iter()?.map(|t| t?.extract()).collect()
}

/// Simulate G-code on a block, as `mgr sim` does. `gcode` is a path (`os.PathLike`, or a
/// one-line string naming an existing file) or the program's text; `stock` `"WxDxT"` (mm) or
/// `"auto"`; `reader` "auto", "native" or "linuxcnc". Raises `MgrError` on a bad spec or file.
#[pyfunction]
#[pyo3(signature = (gcode, stock="auto", tools=None, resolution=0.5, origin="corner", top=0.0, reader="auto", strict=false, tool_table=None, tool_table_inch=false, memory_limit_mib=None))]
#[allow(clippy::too_many_arguments)] // the keyword arguments of `mgr.sim`
pub fn sim(
    py: Python<'_>,
    gcode: &Bound<'_, PyAny>,
    stock: &str,
    tools: Option<&Bound<'_, PyAny>>,
    resolution: f64,
    origin: &str,
    top: f64,
    reader: &str,
    strict: bool,
    tool_table: Option<PathBuf>,
    tool_table_inch: bool,
    memory_limit_mib: Option<u64>,
) -> PyResult<Stone> {
    let (name, text) = gcode_source(py, gcode)?;
    let tools = match tools {
        Some(t) => tool_specs(t)?,
        None => Vec::new(),
    };
    let reader = match reader {
        "auto" => mgr::toolpath::read::Reader::Auto,
        "native" => mgr::toolpath::read::Reader::Native,
        "linuxcnc" => mgr::toolpath::read::Reader::Linuxcnc,
        other => {
            return Err(PyValueError::new_err(format!(
                "`reader` is \"auto\", \"native\" or \"linuxcnc\", found \"{other}\""
            )))
        }
    };
    let table = match &tool_table {
        Some(p) => Some((p.display().to_string(), read(py, p)?)),
        None => None,
    };
    let spec = mgr::host::sim::SimSpec {
        name: &name,
        gcode: &text,
        stock,
        tools: &tools,
        tool_table: table.as_ref().map(|(n, t)| (n.as_str(), t.as_str())),
        tool_table_inch,
        library: &[],
        reader,
        origin,
        top,
        strict,
        resolution,
        memory_limit_mib: memory_limit_mib.unwrap_or((mgr::memory::limit() >> 20) as u64),
        reads: mgr::stone::Reads {
            json: false,
            height_map: true,
            png: false,
            stl: false,
        },
    };
    let done = py
        .detach(|| mgr::host::sim::simulate(&spec))
        .map_err(|d| raise_one(py, d))?;
    if done.warnings.iter().any(mgr::diag::Diagnostic::is_error) {
        return Err(raise(py, &done.warnings));
    }
    crate::error::warn(py, &done.warnings)?;
    Ok(Stone::of(done.stone, diagnostics(&done.warnings)))
}

fn read(py: Python<'_>, p: &std::path::Path) -> PyResult<String> {
    std::fs::read_to_string(p).map_err(|e| {
        raise_one(
            py,
            mgr::diag::Diagnostic::error(
                "mgr::io::unreadable",
                format!("cannot read `{}`: {e}", p.display()),
            ),
        )
    })
}

/// A G-code file's name and text: a path-like or a one-line string naming a file is read.
fn gcode_source(py: Python<'_>, gcode: &Bound<'_, PyAny>) -> PyResult<(String, String)> {
    let path = match gcode.cast::<PyString>() {
        Ok(s) => {
            let s = s.to_cow()?;
            let p = PathBuf::from(s.trim());
            (!s.contains('\n') && p.is_file()).then_some(p)
        }
        Err(_) => Some(gcode.extract::<PathBuf>()?),
    };
    match path {
        Some(p) => Ok((p.display().to_string(), read(py, &p)?)),
        None => Ok(("<gcode>".into(), gcode.extract()?)),
    }
}
