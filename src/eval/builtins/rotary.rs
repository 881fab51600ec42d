//! Carving on the engaged column with a rotary axis (thesis §4.1, §5): a layout placed on a
//! column by paper is carved by turning the stone — X along the column, A round it, Z the
//! radius — and written as 4-axis LinuxCNC G-code.

use std::rc::Rc;

use super::{opt, req, Args, Builtin, Ty, RANGE, TYPE};
use crate::diag::Diagnostic;
use crate::eval::interp::Interp;
use crate::eval::value::Value;
use crate::making::rotary::{self, Wrap};
use crate::making::Making;
use crate::toolpath::rotary::ASense;

type R = Result<Value, Diagnostic>;

/// `carve_column(column, layout, tool, depth, stepdown, safe, a_axis)`: the layout, drawn in
/// the column's development as `place` takes it (x round the column, y up), engraved on its
/// lines with the tool along the column's normal, `depth` deep along it, for a machine whose
/// positive A turns the stock counter-clockwise ("stock-ccw", the default) or clockwise
/// ("stock-cw") seen from the column's +X end.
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
    let layout = a.shape(a.slot("layout"))?;
    let tool = super::making::tool_arg(a, a.slot("tool"))?;
    let depth = super::making::depth_arg(a, a.slot("depth"), &tool)?;
    let (stepdown, safe, a_axis) = (a.slot("stepdown"), a.slot("safe"), a.slot("a_axis"));
    let mut spec = Wrap::on(&column, tool, depth);
    if a.has(stepdown) {
        spec.stepdown = Some(a.positive_length(stepdown)?);
    }
    if a.has(safe) {
        spec.safe = a.positive_length(safe)?;
    }
    if a.has(a_axis) {
        let name = a.string(a_axis)?;
        spec.a_sense = ASense::parse(&name).ok_or_else(|| {
            a.error(
                a_axis,
                RANGE,
                format!("`a_axis` is \"stock-ccw\" or \"stock-cw\", found \"{name}\""),
            )
            .with_help("\"stock-ccw\" (the default) when positive A turns the stock counter-clockwise seen from the column's +X end, \"stock-cw\" when it turns it clockwise")
        })?;
    }
    let job = rotary::wrap(&rotary::from_column_layout(&layout), &spec)
        .map_err(|d| d.with_label(a.span(a.slot("layout")), "this layout"))?;
    Ok(Value::Making(Rc::new(Making::RotaryJob(Box::new(job)))))
}

#[rustfmt::skip]
pub static BUILTINS: &[Builtin] = &[
    Builtin { name: "carve_column", params: &[req("column", Ty::Any), req("layout", Ty::Shape), req("tool", Ty::Any), req("depth", Ty::Length), opt("stepdown", Ty::Length), opt("safe", Ty::Length), opt("a_axis", Ty::Str)], variadic: false, ret: Ty::Any, doc: "engrave a layout drawn in a column's development (x round, y up) on the column with a rotary A axis: a 4-axis job that `emit` writes as LinuxCNC G-code; `a_axis` is which way positive A turns the stock seen from the column's +X end, \"stock-ccw\" (default) or \"stock-cw\"", run: carve_column },
];
