//! Plane shapes (U22) in the language: `region`, `boundary` and the operators on regions.

use std::sync::Arc;

use super::{opt, req, Args, Builtin, Ty, TYPE};
use crate::diag::{Diagnostic, Span};
use crate::eval::interp::{Interp, CODE_ALGEBRA, CODE_TYPE};
use crate::eval::value::{Dim, Number, Value};
use crate::shape::region::Region;
use crate::syntax::ast::BinOp;

type R = Result<Value, Diagnostic>;

pub fn area_value(v: f64) -> Value {
    Value::Num(Number {
        v,
        dim: Dim { len: 2, ang: 0 },
    })
}

fn region_value(r: Region) -> Value {
    Value::Region(Arc::new(r))
}

/// `region(s)`: the bounded faces of a U12 shape's arrangement, filled (a region is returned
/// unchanged).
fn region_fn(_: &mut Interp, a: &Args) -> R {
    let r = match a.value(0) {
        Some(Value::Region(r)) => r.as_ref().clone(),
        _ => Region::fill(&*a.shape(0)?),
    };
    Ok(region_value(match a.value(1) {
        Some(Value::Str(l)) => r.with_label(Some(l.clone())),
        _ => r,
    }))
}

fn boundary_fn(_: &mut Interp, a: &Args) -> R {
    match a.value(0) {
        Some(Value::Region(r)) => Ok(Value::shape(r.boundary())),
        other => Err(a.error(
            0,
            TYPE,
            format!(
                "`boundary` takes a region (U22), found {}",
                other
                    .map(|v| v.type_name())
                    .unwrap_or_else(|| "nothing".into())
            ),
        )),
    }
}

/// `sum(list)` of regions: their union. `None` when the (nested) list holds no region; a list
/// that mixes regions with other shapes is the algebra mismatch `+` reports.
pub fn sum_list(a: &Args, items: &[Value]) -> Option<R> {
    fn flatten<'a>(items: &'a [Value], out: &mut Vec<&'a Value>) {
        for v in items {
            match v {
                Value::List(inner) => flatten(inner, out),
                other => out.push(other),
            }
        }
    }
    let mut all = Vec::new();
    flatten(items, &mut all);
    if !all.iter().any(|v| matches!(v, Value::Region(_))) {
        return None;
    }
    let mut total = Region::empty();
    for v in all {
        match v {
            Value::Region(r) => total = total.sum(r),
            other => {
                return Some(Err(a
                    .error(
                        0,
                        CODE_ALGEBRA,
                        format!("`sum` cannot add {} to regions (U22)", other.type_name()),
                    )
                    .with_help(MIX_HELP)))
            }
        }
    }
    Some(Ok(region_value(total)))
}

const MIX_HELP: &str = "regions (U22) and lines (U12) are different algebras: fill the lines with `region(s)`, or take the region's `boundary(r)`";

/// `+ - * <= >= == !=` with a region on either side.
pub fn binop(op: BinOp, a: &Value, b: &Value, span: Span) -> R {
    // Labelled points accompany a region as they accompany a shape of any algebra.
    let marks = |s: &crate::shape::Shape| Region::empty().with_marks(s).map(Arc::new);
    let (x, y) = match (a, b) {
        (Value::Region(x), Value::Region(y)) => (x.clone(), y.clone()),
        (Value::Region(x), Value::Shape(s)) if marks(s).is_some() => {
            (x.clone(), marks(s).unwrap_or_default())
        }
        (Value::Shape(s), Value::Region(y)) if marks(s).is_some() => {
            (marks(s).unwrap_or_default(), y.clone())
        }
        (Value::Region(_), Value::Shape(_) | Value::Point(_))
        | (Value::Shape(_) | Value::Point(_), Value::Region(_)) => {
            return Err(Diagnostic::error(
                CODE_ALGEBRA,
                format!(
                    "`{}` cannot combine a U22 region with a U12 shape",
                    op.symbol()
                ),
            )
            .with_label(span, "shapes of different algebras")
            .with_help(MIX_HELP))
        }
        _ => {
            return Err(Diagnostic::error(
                CODE_TYPE,
                format!(
                    "`{}` cannot combine {} and {}",
                    op.symbol(),
                    a.type_name(),
                    b.type_name()
                ),
            )
            .with_label(span, "here"))
        }
    };
    let (x, y) = (x.as_ref(), y.as_ref());
    Ok(match op {
        BinOp::Add => region_value(x.sum(y)),
        BinOp::Sub => region_value(x.difference(y)),
        BinOp::Mul => region_value(x.product(y)),
        BinOp::Le => Value::Bool(x.is_part_of(y)),
        BinOp::Ge => Value::Bool(y.is_part_of(x)),
        BinOp::Eq => Value::Bool(x.same_as(y)),
        BinOp::Ne => Value::Bool(!x.same_as(y)),
        _ => return Err(Diagnostic::error(
            CODE_TYPE,
            format!("`{}` is not an operation on regions", op.symbol()),
        )
        .with_label(span, "here")
        .with_help(
            "regions have `+` (union), `-` (difference), `*` (intersection), `<=` (part) and `==`",
        )),
    })
}

#[rustfmt::skip]
pub static BUILTINS: &[Builtin] = &[
    Builtin { name: "region", params: &[req("shape", Ty::Any), opt("label", Ty::Str)], variadic: false, ret: Ty::Any, doc: "U12 → U22: the bounded faces of the shape's arrangement as one filled region (nested loops: subtract the inner one), optionally labelled", run: region_fn },
    Builtin { name: "boundary", params: &[req("region", Ty::Any)], variadic: false, ret: Ty::Shape, doc: "U22 → U12: the lines and arcs bounding a region, with its labels and weights", run: boundary_fn },
];
