//! `drawing(file, fit)`: an SVG or DXF drawing beside the program read as a shape, its curves
//! that are not circular arcs fitted by arcs within `fit` as `--fit-curves` fits them.

use super::making::R;
use super::{opt, req, Args, Builtin, Ty, RANGE};
use crate::eval::interp::Interp;
use crate::eval::value::Value;
use crate::shape::Shape;

fn drawing(i: &mut Interp, a: &Args) -> R {
    let at = a.slot("file");
    let name = a.string(at)?;
    let path = std::path::Path::new(&*name);
    if crate::io::drawing_format(path).is_none() {
        return Err(a.error(
            at,
            RANGE,
            format!("`{name}` is not an .svg or .dxf drawing"),
        ));
    }
    let at_fit = a.slot("fit");
    let fit = if a.has(at_fit) {
        let f = a.length(at_fit)?;
        if !(f.is_finite() && f > 0.0) {
            return Err(a.error(at_fit, RANGE, "`fit` is a tolerance above 0, e.g. 0.01mm"));
        }
        Some(f)
    } else {
        None
    };
    let file = i
        .loader
        .read_beside(&name, &i.file())
        .map_err(|d| d.with_label(a.span(at), "this file"))?;
    let options = crate::io::ReadOptions {
        fit_curves: fit,
        ..Default::default()
    };
    let Some(read) = crate::io::read_drawing(path, &file, &options) else {
        return Err(a.error(
            at,
            RANGE,
            format!("`{name}` is not an .svg or .dxf drawing"),
        ));
    };
    let elements = read.map_err(|d| d.in_file(&file))?;
    Ok(Value::shape(Shape::from_elements(elements)))
}

pub static BUILTINS: &[Builtin] = &[
    Builtin { name: "drawing", params: &[req("file", Ty::Str), opt("fit", Ty::Length)], variadic: false, ret: Ty::Shape, doc: "an .svg or .dxf drawing beside the program as a shape; `fit: 0.01mm` fits its curves that are not circular arcs (Béziers, splines, ellipses) by arcs within that distance, as `--fit-curves` does", run: drawing },
];
