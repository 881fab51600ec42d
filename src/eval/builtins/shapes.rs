//! Transformations, labels and weights of shapes, points and lists of them.

use std::sync::Arc;

use glam::DVec2;

use super::{opt, req, Args, Builtin, Ty, RANGE, TYPE};
use crate::diag::Diagnostic;
use crate::eval::interp::Interp;
use crate::eval::value::Value;
use crate::geom::Similarity;
use crate::shape::{Element, Geometry, Label, Shape};

type R = Result<Value, Diagnostic>;

/// Apply a similarity to a shape, a point, a vector (its linear part) or every item of a list.
fn apply(v: &Value, t: &Similarity, a: &Args) -> R {
    Ok(match v {
        Value::Shape(s) => Value::shape(s.transform(t)),
        Value::Point(p) => Value::Point(t.apply(*p)),
        Value::Vector(d) => Value::Vector(t.apply_vector(*d)),
        Value::List(items) => {
            let mut out = Vec::with_capacity(items.len());
            for it in items.iter() {
                out.push(apply(it, t, a)?);
            }
            Value::list(out)
        }
        other => {
            return Err(a.error(
                0,
                TYPE,
                format!(
                    "`{}` moves shapes, points and lists of them, found {}",
                    a.builtin.name,
                    other.type_name()
                ),
            ))
        }
    })
}

fn about(a: &Args, i: usize) -> Result<DVec2, Diagnostic> {
    if a.has(i) {
        a.point(i)
    } else {
        Ok(DVec2::ZERO)
    }
}

fn translate(_: &mut Interp, a: &Args) -> R {
    // `translate(sq, 10mm)`: a distance alone has no direction; say how to write the move.
    if let Some(Value::Num(n)) = a.value(1) {
        return Err(a
            .error(
                1,
                super::TYPE,
                format!("`translate` moves by a vector, found {}", n.dim.name()),
            )
            .with_help(
                format!(
                    "a move has a direction: `vec({n}, 0)` moves along x, `vec(0, {n})` along y"
                )
                .replace(" mm", "mm"),
            ));
    }
    let v = a.vector(1)?;
    apply(
        a.value(0).unwrap_or(&Value::None),
        &Similarity::translate(v),
        a,
    )
}

fn rotate(_: &mut Interp, a: &Args) -> R {
    let t = Similarity::rotate(a.angle(1)?, about(a, 2)?);
    apply(a.value(0).unwrap_or(&Value::None), &t, a)
}

fn scale(_: &mut Interp, a: &Args) -> R {
    let k = a.scalar(1)?;
    if !(k.is_finite() && k > 0.0) {
        return Err(a
            .error(
                1,
                RANGE,
                format!("`scale` needs a factor greater than 0, found {k}"),
            )
            .with_help("to mirror a shape use `reflect(s, a, b)`"));
    }
    let t = Similarity::scale(k, about(a, 2)?);
    apply(a.value(0).unwrap_or(&Value::None), &t, a)
}

fn reflect(_: &mut Interp, a: &Args) -> R {
    let (p, q) = (a.point(1)?, a.point(2)?);
    if p == q || (q - p).length() <= 1e-12 * p.length().max(q.length()) {
        return Err(a.error(
            2,
            super::DEGENERATE,
            "the mirror line needs two different points",
        ));
    }
    apply(
        a.value(0).unwrap_or(&Value::None),
        &Similarity::reflect(p, q - p),
        a,
    )
}

/// Elements of a shape, a point or a list of them.
fn elements_of(v: &Value, a: &Args) -> Result<Vec<Element>, Diagnostic> {
    match v {
        Value::Point(p) => Ok(vec![Element::point(*p)]),
        Value::Shape(s) => Ok(s.elements()),
        Value::List(items) => {
            let mut out = Vec::new();
            for it in items.iter() {
                out.extend(elements_of(it, a)?);
            }
            Ok(out)
        }
        other => Err(a.error(
            0,
            TYPE,
            format!(
                "`{}` needs a shape, a point or a list of them, found {}",
                a.builtin.name,
                other.type_name()
            ),
        )),
    }
}

fn label_name(a: &Args, i: usize) -> Result<Label, Diagnostic> {
    let s = a.string(i)?;
    if s.is_empty() || s.chars().any(char::is_control) {
        return Err(a.error(
            i,
            RANGE,
            "a label is a short visible text such as \"x\" or \"+\"",
        ));
    }
    Ok(Label::from(s.as_ref()))
}

/// `label(x, "x")`: the same elements, all carrying the label.
fn label(_: &mut Interp, a: &Args) -> R {
    let name = label_name(a, 1)?;
    let els = elements_of(a.value(0).unwrap_or(&Value::None), a)?;
    Ok(Value::shape(Shape::from_elements(els.into_iter().map(
        |mut e| {
            e.label = Some(name.clone());
            e
        },
    ))))
}

fn unlabel(_: &mut Interp, a: &Args) -> R {
    let els = elements_of(a.value(0).unwrap_or(&Value::None), a)?;
    // Labelled points are labels: without their label they are plain points of U02, so drop
    // them from a shape that has lines.
    let has_lines = els
        .iter()
        .any(|e| !matches!(e.geometry, Geometry::Point(_)));
    Ok(Value::shape(Shape::from_elements(
        els.into_iter()
            .filter(|e| !(has_lines && matches!(e.geometry, Geometry::Point(_))))
            .map(|mut e| {
                e.label = None;
                e
            }),
    )))
}

/// `labelled(s, "x")`: the part of a shape that carries the label (`none` for unlabelled).
fn labelled(_: &mut Interp, a: &Args) -> R {
    let s = a.shape(0)?;
    let want: Option<Arc<str>> = match a.value(1) {
        Some(Value::None) => None,
        _ => Some(label_name(a, 1)?),
    };
    Ok(Value::shape(Shape::from_elements(
        s.elements().into_iter().filter(|e| e.label == want),
    )))
}

/// `labels(s)`: the distinct labels of a shape, sorted.
fn labels(_: &mut Interp, a: &Args) -> R {
    let s = a.shape(0)?;
    let mut names: Vec<Arc<str>> = s.elements().into_iter().filter_map(|e| e.label).collect();
    names.sort();
    names.dedup();
    Ok(Value::list(names.into_iter().map(Value::Str).collect()))
}

fn weight(_: &mut Interp, a: &Args) -> R {
    let w = a.scalar(1)?;
    if !(w.is_finite() && w > 0.0) {
        return Err(a.error(
            1,
            RANGE,
            format!("a weight must be greater than 0, found {w}"),
        ));
    }
    let s = a.shape(0)?;
    Ok(Value::shape(s.with_weight(w)))
}

fn points_of(_: &mut Interp, a: &Args) -> R {
    let s = a.shape(0)?;
    Ok(Value::list(
        s.points().iter().map(|p| Value::Point(p.pos)).collect(),
    ))
}

fn shape_fn(_: &mut Interp, a: &Args) -> R {
    let els = elements_of(a.value(0).unwrap_or(&Value::None), a)?;
    Ok(Value::shape(Shape::from_elements(els)))
}

fn algebra(_: &mut Interp, a: &Args) -> R {
    let s = a.shape(0)?;
    Ok(Value::Str(
        s.algebra().map_or("labels", |x| x.name()).into(),
    ))
}

pub static BUILTINS: &[Builtin] = &[
    Builtin { name: "translate", params: &[req("x", Ty::Movable), req("by", Ty::Vector)], variadic: false, ret: Ty::Any, doc: "move a shape, point or list by a vector", run: translate },
    Builtin { name: "rotate", params: &[req("x", Ty::Movable), req("angle", Ty::Angle), opt("about", Ty::Point)], variadic: false, ret: Ty::Any, doc: "rotate counter-clockwise about a point (default the origin)", run: rotate },
    Builtin { name: "scale", params: &[req("x", Ty::Movable), req("factor", Ty::Number), opt("about", Ty::Point)], variadic: false, ret: Ty::Any, doc: "scale about a point (default the origin)", run: scale },
    Builtin { name: "reflect", params: &[req("x", Ty::Movable), req("a", Ty::Point), req("b", Ty::Point)], variadic: false, ret: Ty::Any, doc: "mirror in the line through a and b", run: reflect },
    Builtin { name: "label", params: &[req("x", Ty::Any), req("name", Ty::Str)], variadic: false, ret: Ty::Shape, doc: "give every element the label; a labelled point marks a drawing (\"+\", \"x\", \"o\" are drawn as marks)", run: label },
    Builtin { name: "unlabel", params: &[req("x", Ty::Any)], variadic: false, ret: Ty::Shape, doc: "drop the labels (and the label points of a drawing)", run: unlabel },
    Builtin { name: "labelled", params: &[req("shape", Ty::Shape), req("name", Ty::Any)], variadic: false, ret: Ty::Shape, doc: "the part of a shape with the label (`none`: the unlabelled part)", run: labelled },
    Builtin { name: "labels", params: &[req("shape", Ty::Shape)], variadic: false, ret: Ty::List, doc: "the labels a shape uses, sorted", run: labels },
    Builtin { name: "weight", params: &[req("shape", Ty::Shape), req("w", Ty::Number)], variadic: false, ret: Ty::Shape, doc: "give every element a weight (sum keeps the larger, product the smaller)", run: weight },
    Builtin { name: "points", params: &[req("shape", Ty::Shape)], variadic: false, ret: Ty::List, doc: "the point elements (and labels) of a shape as points", run: points_of },
    Builtin { name: "shape", params: &[req("x", Ty::Any)], variadic: false, ret: Ty::Shape, doc: "a shape of points, shapes or lists of them, in maximal form", run: shape_fn },
    Builtin { name: "algebra", params: &[req("shape", Ty::Shape)], variadic: false, ret: Ty::Str, doc: "the algebra of a shape: \"U02\", \"U12\", or \"labels\"", run: algebra },
];
