//! The binary operators on values: arithmetic with units, points and vectors, the shape
//! operations (sum, difference, product, part relation, equality), list concatenation.

use super::builtins::to_shape;
use super::interp::{CODE_ALGEBRA, CODE_TYPE};
use super::value::{Dim, Number, Value};
use crate::diag::{Diagnostic, Span};
use crate::shape::Shape;
use crate::syntax::ast::BinOp;

type R<T> = Result<T, Diagnostic>;

/// Relative tolerance of number and point equality (`==`): computed lengths compare equal when
/// they agree to nine digits.
pub const NUM_REL: f64 = 1e-9;

fn mismatch(op: BinOp, a: &Value, b: &Value, span: Span) -> Diagnostic {
    let help = match (op, a, b) {
        (BinOp::Add, Value::Point(_), Value::Point(_)) => {
            Some("points cannot be added; add a vector to a point, or take `midpoint(p, q)`")
        }
        (BinOp::Add | BinOp::Sub, Value::Shape(_), Value::Num(_))
        | (BinOp::Add | BinOp::Sub, Value::Num(_), Value::Shape(_)) => {
            Some("to move a shape use `translate(s, vec(dx, dy))`; to grow it use `scale(s, k)`")
        }
        (BinOp::Mul, Value::Shape(_), Value::Num(_))
        | (BinOp::Mul, Value::Num(_), Value::Shape(_)) => {
            Some("`*` of two shapes is their product; to scale a shape use `scale(s, k)`")
        }
        _ => None,
    };
    let d = Diagnostic::error(
        CODE_TYPE,
        format!(
            "`{}` cannot combine {} and {}",
            op.symbol(),
            a.type_name(),
            b.type_name()
        ),
    )
    .with_label(span, "here");
    match help {
        Some(h) => d.with_help(h),
        None => d,
    }
}

fn same_dims(op: BinOp, a: Number, b: Number, span: Span) -> R<(Number, Number)> {
    // A plain number next to a length or an angle is taken in the default unit (mm, deg).
    let adopt = |plain: Number, other: Number| {
        if other.dim == Dim::ANGLE {
            Number::angle(plain.v.to_radians())
        } else {
            Number {
                v: plain.v,
                dim: other.dim,
            }
        }
    };
    match (a.dim.is_scalar(), b.dim.is_scalar()) {
        _ if a.dim == b.dim => Ok((a, b)),
        (true, false) => Ok((adopt(a, b), b)),
        (false, true) => Ok((a, adopt(b, a))),
        _ => Err(Diagnostic::error(
            CODE_TYPE,
            format!(
                "`{}` cannot combine {} and {}",
                op.symbol(),
                a.dim.name(),
                b.dim.name()
            ),
        )
        .with_label(span, "units do not agree")),
    }
}

/// Absolute floor of `==` on numbers and points: a computed zero (1e-15) equals 0.
pub const NUM_ABS: f64 = 1e-9;

pub fn numbers_equal(a: f64, b: f64) -> bool {
    a == b || (a - b).abs() <= (NUM_REL * a.abs().max(b.abs())).max(NUM_ABS)
}

fn arith(op: BinOp, a: Number, b: Number, span: Span) -> R<Value> {
    let num = |v: f64, dim: Dim| Ok(Value::Num(Number { v, dim }));
    match op {
        BinOp::Add
        | BinOp::Sub
        | BinOp::Lt
        | BinOp::Le
        | BinOp::Gt
        | BinOp::Ge
        | BinOp::Eq
        | BinOp::Ne => {
            let (a, b) = same_dims(op, a, b, span)?;
            match op {
                BinOp::Add => num(a.v + b.v, a.dim),
                BinOp::Sub => num(a.v - b.v, a.dim),
                BinOp::Lt => Ok(Value::Bool(a.v < b.v)),
                BinOp::Le => Ok(Value::Bool(a.v <= b.v || numbers_equal(a.v, b.v))),
                BinOp::Gt => Ok(Value::Bool(a.v > b.v)),
                BinOp::Ge => Ok(Value::Bool(a.v >= b.v || numbers_equal(a.v, b.v))),
                BinOp::Eq => Ok(Value::Bool(numbers_equal(a.v, b.v))),
                _ => Ok(Value::Bool(!numbers_equal(a.v, b.v))),
            }
        }
        BinOp::Mul => num(
            a.v * b.v,
            Dim {
                len: a.dim.len + b.dim.len,
                ang: a.dim.ang + b.dim.ang,
            },
        ),
        BinOp::Div | BinOp::Rem => {
            if b.v == 0.0 {
                return Err(
                    Diagnostic::error("mgr::eval::division-by-zero", "division by zero")
                        .with_label(span, "the divisor is zero"),
                );
            }
            if op == BinOp::Rem {
                let (a, b) = same_dims(op, a, b, span)?;
                return num(a.v.rem_euclid(b.v), a.dim);
            }
            num(
                a.v / b.v,
                Dim {
                    len: a.dim.len - b.dim.len,
                    ang: a.dim.ang - b.dim.ang,
                },
            )
        }
        BinOp::Pow => {
            if !b.dim.is_scalar() {
                return Err(
                    Diagnostic::error(CODE_TYPE, "an exponent must be a plain number")
                        .with_label(span, "here"),
                );
            }
            let k = b.v;
            if !a.dim.is_scalar() && k.fract() != 0.0 {
                return Err(Diagnostic::error(
                    CODE_TYPE,
                    format!("{} can only be raised to a whole power", a.dim.name()),
                )
                .with_label(span, "here")
                .with_help("for a square root use `sqrt(x)`"));
            }
            num(
                a.v.powf(k),
                Dim {
                    len: a.dim.len.saturating_mul(k as i8),
                    ang: a.dim.ang.saturating_mul(k as i8),
                },
            )
        }
        BinOp::And | BinOp::Or => unreachable_bool(op, span),
    }
}

fn unreachable_bool(op: BinOp, span: Span) -> R<Value> {
    // `and`/`or` are evaluated by the interpreter (they short-circuit); reaching here means a
    // number was given to them.
    Err(
        Diagnostic::error(CODE_TYPE, format!("`{}` needs booleans", op.symbol()))
            .with_label(span, "here"),
    )
}

/// Check that two shapes live in algebras that may be combined.
pub fn check_algebras(a: &Shape, b: &Shape, op: BinOp, span: Span) -> R<()> {
    match (a.algebra(), b.algebra()) {
        (Some(x), Some(y)) if x != y => Err(Diagnostic::error(
            CODE_ALGEBRA,
            format!(
                "`{}` cannot combine a {} shape with a {} shape",
                op.symbol(),
                x.name(),
                y.name()
            ),
        )
        .with_label(span, "shapes of different algebras")
        .with_help(
            "points (U02) and lines (U12) are different algebras; to mark a point in a drawing give it a label: `label(p, \"x\")`",
        )),
        _ => Ok(()),
    }
}

fn shape_op(op: BinOp, a: &Shape, b: &Shape, span: Span) -> R<Value> {
    check_algebras(a, b, op, span)?;
    Ok(match op {
        BinOp::Add => Value::shape(a.sum(b)),
        BinOp::Sub => Value::shape(a.difference(b)),
        BinOp::Mul => Value::shape(a.product(b)),
        BinOp::Le => Value::Bool(a.is_part_of(b)),
        BinOp::Ge => Value::Bool(b.is_part_of(a)),
        BinOp::Lt => Value::Bool(a.is_part_of(b) && !b.is_part_of(a)),
        BinOp::Gt => Value::Bool(b.is_part_of(a) && !a.is_part_of(b)),
        BinOp::Eq => Value::Bool(a.same_as(b)),
        BinOp::Ne => Value::Bool(!a.same_as(b)),
        _ => {
            return Err(Diagnostic::error(
                CODE_TYPE,
                format!("`{}` is not an operation on shapes", op.symbol()),
            )
            .with_label(span, "here")
            .with_help(
                "shapes have `+` (sum), `-` (difference), `*` (product), `<=` (part) and `==`",
            ))
        }
    })
}

fn points_equal(p: glam::DVec2, q: glam::DVec2) -> bool {
    (p - q).length() <= (NUM_REL * p.length().max(q.length())).max(NUM_ABS) || p == q
}

/// Structural equality for `==` on values of the same kind.
pub fn values_equal(a: &Value, b: &Value) -> Option<bool> {
    Some(match (a, b) {
        (Value::None, Value::None) => true,
        // Anything is unequal to `none` (so `x == none` tests for a missing value).
        (Value::None, _) | (_, Value::None) => false,
        (Value::Bool(x), Value::Bool(y)) => x == y,
        (Value::Str(x), Value::Str(y)) => x == y,
        (Value::Num(x), Value::Num(y)) => x.dim == y.dim && numbers_equal(x.v, y.v),
        (Value::Point(p), Value::Point(q)) | (Value::Vector(p), Value::Vector(q)) => {
            points_equal(*p, *q)
        }
        (Value::Shape(x), Value::Shape(y)) => x.same_as(y),
        (Value::List(x), Value::List(y)) => {
            x.len() == y.len()
                && x.iter()
                    .zip(y.iter())
                    .all(|(p, q)| values_equal(p, q).unwrap_or(false))
        }
        _ => return None,
    })
}

/// Code of an arithmetic result that is not a finite number.
pub const CODE_NOT_FINITE: &str = "mgr::eval::not-finite";

/// The one check where numbers leave arithmetic: an infinite or undefined result stops here,
/// naming the operation, instead of flowing on into shapes and G-code.
pub fn finite(op: BinOp, r: Value, span: Span) -> R<Value> {
    let (ok, nan) = match &r {
        Value::Num(n) => (n.v.is_finite(), n.v.is_nan()),
        Value::Point(p) | Value::Vector(p) => (p.is_finite(), p.is_nan()),
        _ => (true, false),
    };
    if ok {
        return Ok(r);
    }
    let (msg, help) = if nan {
        (
            format!("`{}` has no numeric result here", op.symbol()),
            "e.g. a negative number to a fractional power, or infinity minus infinity",
        )
    } else {
        (
            format!("`{}` gives a number too large to represent", op.symbol()),
            "numbers must stay within about ±1.8e308; make the operands smaller",
        )
    };
    Err(Diagnostic::error(CODE_NOT_FINITE, msg)
        .with_label(span, "not a finite number")
        .with_help(help))
}

pub fn binary(op: BinOp, a: Value, b: Value, span: Span) -> R<Value> {
    let r = binary_unchecked(op, a, b, span)?;
    finite(op, r, span)
}

fn binary_unchecked(op: BinOp, a: Value, b: Value, span: Span) -> R<Value> {
    use Value as V;
    match (&a, &b) {
        (V::Num(x), V::Num(y)) => arith(op, *x, *y, span),
        (V::Point(p), V::Vector(v)) if op == BinOp::Add => Ok(V::Point(*p + *v)),
        (V::Vector(v), V::Point(p)) if op == BinOp::Add => Ok(V::Point(*p + *v)),
        (V::Point(p), V::Vector(v)) if op == BinOp::Sub => Ok(V::Point(*p - *v)),
        (V::Point(p), V::Point(q)) if op == BinOp::Sub => Ok(V::Vector(*p - *q)),
        (V::Vector(u), V::Vector(v)) if op == BinOp::Add => Ok(V::Vector(*u + *v)),
        (V::Vector(u), V::Vector(v)) if op == BinOp::Sub => Ok(V::Vector(*u - *v)),
        (V::Vector(v), V::Num(k)) | (V::Num(k), V::Vector(v))
            if op == BinOp::Mul && k.dim.is_scalar() =>
        {
            Ok(V::Vector(*v * k.v))
        }
        (V::Vector(v), V::Num(k)) if op == BinOp::Div && k.dim.is_scalar() => {
            if k.v == 0.0 {
                return Err(
                    Diagnostic::error("mgr::eval::division-by-zero", "division by zero")
                        .with_label(span, "the divisor is zero"),
                );
            }
            Ok(V::Vector(*v / k.v))
        }
        (V::Str(x), V::Str(y)) if op == BinOp::Add => {
            crate::memory::reserve("joining these strings", x.len() + y.len())
                .map_err(|d| d.with_label(span, "here"))?;
            Ok(V::Str(format!("{x}{y}").into()))
        }
        (V::List(x), V::List(y)) if op == BinOp::Add => {
            let wanted = (x.len() + y.len()).saturating_mul(std::mem::size_of::<Value>());
            crate::memory::reserve("joining these lists", wanted)
                .map_err(|d| d.with_label(span, "here"))?;
            let mut v: Vec<Value> = x.as_ref().clone();
            v.extend(y.iter().cloned());
            Ok(V::List(std::rc::Rc::new(v)))
        }
        (V::Shape(_) | V::Point(_), V::Shape(_) | V::Point(_))
            if !(matches!(a, V::Point(_)) && matches!(b, V::Point(_))) =>
        {
            let (Some(x), Some(y)) = (to_shape(&a), to_shape(&b)) else {
                return Err(mismatch(op, &a, &b, span));
            };
            shape_op(op, &x, &y, span)
        }
        (V::Region(_), _) | (_, V::Region(_)) => super::builtins::regions::binop(op, &a, &b, span),
        _ if matches!(op, BinOp::Eq | BinOp::Ne) => match values_equal(&a, &b) {
            Some(eq) => Ok(V::Bool(eq == (op == BinOp::Eq))),
            None => Err(mismatch(op, &a, &b, span)),
        },
        _ => Err(mismatch(op, &a, &b, span)),
    }
}
