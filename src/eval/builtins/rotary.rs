//! Carving on the engaged column with a rotary axis (thesis §4.1, §5): a layout placed on a
//! column by paper is carved by turning the stone — X along the column, A round it, Z the
//! radius — and written as 4-axis LinuxCNC G-code.

use std::rc::Rc;

use super::{opt, req, Args, Builtin, Ty, TYPE};
use crate::diag::Diagnostic;
use crate::eval::interp::Interp;
use crate::eval::value::Value;
use crate::making::Making;
use crate::toolpath::rotary::{self, Wrap};

type R = Result<Value, Diagnostic>;

/// `carve_column(column, layout, tool, depth, stepdown, safe)`: the layout, drawn in the
/// column's development as `place` takes it (x round the column, y up), engraved on its lines
/// with the tool along the column's normal, `depth` deep along it.
fn carve_column(_: &mut Interp, a: &Args) -> R {
    let column = match a.value(0) {
        Some(Value::Making(m)) => match m.as_ref() {
            Making::Surface(crate::place::Surface::Cylinder(c)) => c.clone(),
            other => {
                return Err(a
                    .error(
                        0,
                        TYPE,
                        format!("`column` must be a column, found {}", other.type_name()),
                    )
                    .with_help("make one with `column(radius, height, proud)`"))
            }
        },
        Some(v) => {
            return Err(a
                .error(
                    0,
                    TYPE,
                    format!("`column` must be a column, found {}", v.type_name()),
                )
                .with_help("make one with `column(radius, height, proud)`"))
        }
        None => return Err(a.error(0, TYPE, "a column is needed")),
    };
    let layout = a.shape(1)?;
    let tool = super::making::tool_arg(a, 2)?;
    let depth = super::making::depth_arg(a, 3, &tool)?;
    let mut spec = Wrap::on(&column, tool, depth);
    if a.has(4) {
        spec.stepdown = Some(a.positive_length(4)?);
    }
    if a.has(5) {
        spec.safe = a.positive_length(5)?;
    }
    let job = rotary::wrap(&rotary::from_column_layout(&layout), &spec)
        .map_err(|d| d.with_label(a.span(1), "this layout"))?;
    Ok(Value::Making(Rc::new(Making::RotaryJob(Box::new(job)))))
}

#[rustfmt::skip]
pub static BUILTINS: &[Builtin] = &[
    Builtin { name: "carve_column", params: &[req("column", Ty::Any), req("layout", Ty::Shape), req("tool", Ty::Any), req("depth", Ty::Length), opt("stepdown", Ty::Length), opt("safe", Ty::Length)], variadic: false, ret: Ty::Any, doc: "engrave a layout drawn in a column's development (x round, y up) on the column with a rotary A axis: a 4-axis job that `emit` writes as LinuxCNC G-code", run: carve_column },
];
