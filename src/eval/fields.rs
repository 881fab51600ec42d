//! Field access `value.name`: coordinates of points and vectors, and the parts of one-element
//! shapes (the centre and radius of a circle, the ends of a segment).

use super::interp::CODE_TYPE;
use super::value::{Number, Value};
use crate::diag::{Diagnostic, Span};
use crate::shape::Geometry;
use crate::syntax::ast::Ident;

fn unknown(v: &Value, name: &Ident, known: &str) -> Diagnostic {
    Diagnostic::error(
        "mgr::eval::unknown-field",
        format!("{} has no field `{}`", v.type_name(), name.name),
    )
    .with_label(name.span, "unknown field")
    .with_help(format!("the fields are {known}"))
}

pub fn field(v: &Value, name: &Ident, target: Span) -> Result<Value, Diagnostic> {
    let n = name.name.as_str();
    match v {
        Value::Point(p) => match n {
            "x" => Ok(Value::Num(Number::length(p.x))),
            "y" => Ok(Value::Num(Number::length(p.y))),
            _ => Err(unknown(v, name, "`x` and `y`")),
        },
        Value::Vector(p) => match n {
            "x" => Ok(Value::Num(Number::length(p.x))),
            "y" => Ok(Value::Num(Number::length(p.y))),
            "length" => Ok(Value::Num(Number::length(p.length()))),
            "angle" => Ok(Value::Num(Number::angle(p.y.atan2(p.x)))),
            _ => Err(unknown(v, name, "`x`, `y`, `length` and `angle`")),
        },
        Value::List(items) => match n {
            "len" => Ok(Value::Num(Number::scalar(items.len() as f64))),
            _ => Err(unknown(v, name, "`len`")),
        },
        Value::Shape(s) => {
            if n == "count" {
                return Ok(Value::Num(Number::scalar(s.element_count() as f64)));
            }
            let els = s.elements();
            let known = "`count`, and for a shape of one element `kind` (\"point\", \"segment\", \"arc\" or \"circle\"), for one circle or arc `center` and `radius`, for one segment `start`, `end` and `length`";
            if !matches!(n, "kind" | "center" | "radius" | "start" | "end" | "length") {
                return Err(unknown(v, name, known));
            }
            let one = match &els[..] {
                [e] => &e.geometry,
                _ => {
                    return Err(Diagnostic::error(
                        CODE_TYPE,
                        format!(
                            "`.{n}` needs a shape of one element, this one has {}",
                            els.len()
                        ),
                    )
                    .with_label(target, s.summary())
                    .with_help("take one element first, e.g. `elements(s)[0]`"))
                }
            };
            match (n, one) {
                ("kind", g) => Ok(Value::Str(
                    match g {
                        Geometry::Point(_) => "point",
                        Geometry::Segment { .. } => "segment",
                        Geometry::Arc { .. } => "arc",
                        Geometry::Circle { .. } => "circle",
                    }
                    .into(),
                )),
                ("center", Geometry::Circle { center, .. } | Geometry::Arc { center, .. }) => {
                    Ok(Value::Point(*center))
                }
                ("radius", Geometry::Circle { radius, .. } | Geometry::Arc { radius, .. }) => {
                    Ok(Value::Num(Number::length(*radius)))
                }
                ("start", Geometry::Segment { a, .. }) => Ok(Value::Point(*a)),
                ("end", Geometry::Segment { b, .. }) => Ok(Value::Point(*b)),
                ("length", Geometry::Segment { a, b }) => {
                    Ok(Value::Num(Number::length((*b - *a).length())))
                }
                (
                    "start",
                    Geometry::Arc {
                        center,
                        radius,
                        start,
                        ..
                    },
                ) => Ok(Value::Point(
                    *center + *radius * glam::DVec2::new(start.cos(), start.sin()),
                )),
                (
                    "end",
                    Geometry::Arc {
                        center,
                        radius,
                        end,
                        ..
                    },
                ) => Ok(Value::Point(
                    *center + *radius * glam::DVec2::new(end.cos(), end.sin()),
                )),
                _ => Err(unknown(v, name, known)),
            }
        }
        Value::Derivation(d) => match n {
            "shape" => Ok(d.last().value()),
            "initial" => Ok(d.initial.value()),
            "shapes" => Ok(Value::list(d.shapes().iter().map(|s| s.value()).collect())),
            "steps" => Ok(Value::Num(Number::scalar(d.steps.len() as f64))),
            _ => Err(unknown(v, name, "`shape`, `initial`, `shapes` and `steps`")),
        },
        Value::Rule(r) => match n {
            "lhs" => Ok(Value::Shape(r.lhs.clone())),
            "rhs" => Ok(Value::Shape(r.rhs.clone())),
            "name" => Ok(Value::Str(r.name.as_str().into())),
            _ => Err(unknown(v, name, "`lhs`, `rhs` and `name`")),
        },
        Value::Making(m) => match m.as_ref() {
            crate::making::Making::Surface(s) => surface_field(v, s, name),
            crate::making::Making::Placed(p) => match n {
                "layout" => Ok(Value::shape(p.layout.clone())),
                "surface" => Ok(Value::Making(std::rc::Rc::new(
                    crate::making::Making::Surface(p.placement.surface.clone()),
                ))),
                "tool" => Ok(Value::Str(p.placement.tool.name().into())),
                "count" => Ok(Value::Num(Number::scalar(
                    (p.placement.curves.len() + p.placement.points.len()) as f64,
                ))),
                _ => Err(unknown(v, name, "`layout`, `surface`, `tool` and `count`")),
            },
            _ => Err(unknown(
                v,
                name,
                "none: of the making values only stone surfaces and placed layouts have fields",
            )),
        },
        _ => Err(unknown(
            v,
            name,
            "none: only points, vectors, lists, shapes, rules, derivations, stone surfaces and placed layouts have fields",
        )),
    }
}

/// The fields of a stone surface: `kind` and `outline` (its unfolded boundary) for every stone,
/// and its dimensions.
fn surface_field(v: &Value, s: &crate::place::Surface, name: &Ident) -> Result<Value, Diagnostic> {
    use crate::place::Surface;
    let len = |x: f64| Ok(Value::Num(Number::length(x)));
    match (name.name.as_str(), s) {
        ("kind", _) => Ok(Value::Str(s.name().into())),
        ("outline", _) => Ok(Value::shape(crate::shape::Shape::from_elements(
            s.outline(),
        ))),
        ("radius", Surface::Cylinder(c)) => len(c.radius),
        ("height", Surface::Cylinder(c)) => len(c.height),
        ("proud", Surface::Cylinder(c)) => Ok(Value::Num(Number::scalar(c.proud))),
        ("circumference", Surface::Cylinder(c)) => len(std::f64::consts::TAU * c.radius),
        ("width", Surface::Squinch(q)) => len(q.width),
        ("flat", Surface::Squinch(q)) => len(q.flat),
        ("curve", Surface::Squinch(q)) => len(q.curve),
        ("profile", Surface::Squinch(q)) => len(q.profile_length()),
        ("radius", Surface::Hemisphere(h)) => len(h.radius),
        ("rim", Surface::Hemisphere(h)) => len(std::f64::consts::FRAC_PI_2 * h.radius),
        _ => {
            let own = match s {
                Surface::Cylinder(_) => ", `radius`, `height`, `proud` and `circumference`",
                Surface::Squinch(_) => {
                    ", `width`, `flat`, `curve` and `profile` (the profile's length)"
                }
                Surface::Hemisphere(_) => {
                    ", `radius` and `rim` (the distance from the top to the rim along the surface)"
                }
                Surface::Archstone(_) => "",
            };
            Err(unknown(v, name, &format!("`kind`, `outline`{own}")))
        }
    }
}
