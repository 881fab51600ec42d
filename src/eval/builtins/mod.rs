//! The builtin functions: a table of signatures (read by the checker and by `:help`) and their
//! implementations, grouped by theme.

mod constructions;
mod core;
mod definition;
mod drawing;
mod job;
pub mod library;
pub mod making;
mod place;
mod plane_rules;
pub mod regions;
mod restore;
mod rotary;
pub mod rules;
pub mod schemas;
mod shapes;
mod stone;

use std::collections::HashMap;
use std::sync::{Arc, OnceLock};

use glam::DVec2;

use super::interp::Interp;
use super::value::{Dim, Number, Value};
use crate::diag::{Diagnostic, Span};
use crate::shape::{Element, Shape};

/// The static type of a parameter or result, as far as the checker can tell.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ty {
    Any,
    /// A number: lengths and angles accept a plain number in the default unit (mm, deg).
    Number,
    Length,
    Angle,
    Bool,
    Str,
    Point,
    Vector,
    /// A shape; a point is accepted as a one-point shape.
    Shape,
    List,
    Func,
    None,
    /// What transformations move: a shape, a point, a vector or a list of them.
    Movable,
}

impl Ty {
    pub fn name(self) -> &'static str {
        match self {
            Ty::Any => "a value",
            Ty::Number => "a number",
            Ty::Length => "a length",
            Ty::Angle => "an angle",
            Ty::Bool => "a boolean",
            Ty::Str => "a string",
            Ty::Point => "a point",
            Ty::Vector => "a vector",
            Ty::Shape => "a shape",
            Ty::List => "a list",
            Ty::Func => "a function",
            Ty::None => "`none`",
            Ty::Movable => "a shape, a point or a list of them",
        }
    }

    /// Whether a value of static type `actual` can be passed where `self` is expected.
    pub fn accepts(self, actual: Ty) -> bool {
        use Ty::*;
        match (self, actual) {
            (Any, _) | (_, Any) => true,
            (Number | Length | Angle, Number | Length | Angle) => {
                // A length where an angle is wanted (or the reverse) is a mistake.
                !matches!((self, actual), (Length, Angle) | (Angle, Length))
            }
            (Shape, Shape | Point) => true,
            (Movable, Shape | Point | Vector | List) => true,
            (a, b) => a == b,
        }
    }
}

#[derive(Debug)]
pub struct Param {
    pub name: &'static str,
    pub ty: Ty,
    pub required: bool,
}

const fn req(name: &'static str, ty: Ty) -> Param {
    Param {
        name,
        ty,
        required: true,
    }
}

const fn opt(name: &'static str, ty: Ty) -> Param {
    Param {
        name,
        ty,
        required: false,
    }
}

pub type Run = fn(&mut Interp, &Args) -> Result<Value, Diagnostic>;

pub struct Builtin {
    pub name: &'static str,
    pub params: &'static [Param],
    /// Extra positional arguments beyond `params` are allowed (e.g. `print`, `min`).
    pub variadic: bool,
    pub ret: Ty,
    pub doc: &'static str,
    pub run: Run,
}

impl std::fmt::Debug for Builtin {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "builtin {}", self.name)
    }
}

impl Builtin {
    /// `circle(center, radius, through?)`
    pub fn signature(&self) -> String {
        let ps: Vec<String> = self
            .params
            .iter()
            .map(|p| {
                if p.required {
                    p.name.to_string()
                } else {
                    format!("{}?", p.name)
                }
            })
            .collect();
        let dots = match (self.variadic, ps.is_empty()) {
            (false, _) => "",
            (true, true) => "...",
            (true, false) => ", ...",
        };
        format!("{}({}{})", self.name, ps.join(", "), dots)
    }
}

fn all() -> Vec<&'static Builtin> {
    let mut v: Vec<&'static Builtin> = Vec::new();
    v.extend(core::BUILTINS.iter());
    v.extend(constructions::BUILTINS.iter());
    v.extend(shapes::BUILTINS.iter());
    v.extend(rules::BUILTINS.iter());
    v.extend(schemas::BUILTINS.iter());
    v.extend(making::BUILTINS.iter());
    v.extend(library::BUILTINS.iter());
    v.extend(drawing::BUILTINS.iter());
    v.extend(definition::BUILTINS.iter());
    v.extend(stone::BUILTINS.iter());
    v.extend(restore::BUILTINS.iter());
    v.extend(rotary::BUILTINS.iter());
    v.extend(place::BUILTINS.iter());
    v.extend(regions::BUILTINS.iter());
    v
}

fn table() -> &'static HashMap<&'static str, &'static Builtin> {
    static TABLE: OnceLock<HashMap<&'static str, &'static Builtin>> = OnceLock::new();
    TABLE.get_or_init(|| all().into_iter().map(|b| (b.name, b)).collect())
}

pub fn lookup(name: &str) -> Option<&'static Builtin> {
    table().get(name).copied()
}

/// Every builtin, sorted by name.
pub fn list() -> Vec<&'static Builtin> {
    let mut v = all();
    v.sort_by_key(|b| b.name);
    v
}

/// Named constants available everywhere.
pub fn constant(name: &str) -> Option<Value> {
    Some(match name {
        "pi" => Value::Num(Number::scalar(std::f64::consts::PI)),
        "tau" => Value::Num(Number::scalar(std::f64::consts::TAU)),
        "origin" => Value::Point(DVec2::ZERO),
        "empty" => Value::shape(Shape::empty()),
        _ => return None,
    })
}

pub const CONSTANTS: &[(&str, Ty)] = &[
    ("pi", Ty::Number),
    ("tau", Ty::Number),
    ("origin", Ty::Point),
    ("empty", Ty::Shape),
];

/// One argument as evaluated, with the span of its expression.
#[derive(Debug, Clone)]
pub struct ArgVal {
    pub value: Value,
    pub span: Span,
}

/// The arguments of one builtin call, matched to its parameters.
pub struct Args {
    pub call: Span,
    pub builtin: &'static Builtin,
    pub slots: Vec<Option<ArgVal>>,
    pub rest: Vec<ArgVal>,
}

pub const TYPE: &str = "mgr::eval::type-mismatch";
pub const RANGE: &str = "mgr::eval::out-of-range";
pub const DEGENERATE: &str = "mgr::eval::degenerate-geometry";

impl Args {
    /// Steps a call costs at least: one, and one per carrier, point or list item (and per
    /// 4 KiB of string) of its arguments — the work of reading them.
    pub fn work(&self) -> u64 {
        let size = |v: &Value| -> u64 {
            match v {
                Value::Shape(s) => (s.lines().len() + s.circles().len() + s.points().len()) as u64,
                Value::List(l) => l.len() as u64,
                Value::Str(s) => s.len() as u64 / 4096,
                _ => 0,
            }
        };
        1 + self
            .slots
            .iter()
            .flatten()
            .chain(&self.rest)
            .map(|a| size(&a.value))
            .sum::<u64>()
    }

    pub fn has(&self, i: usize) -> bool {
        self.slots.get(i).is_some_and(Option::is_some)
    }

    pub fn span(&self, i: usize) -> Span {
        self.slots
            .get(i)
            .and_then(|s| s.as_ref())
            .map_or(self.call, |a| a.span)
    }

    pub fn value(&self, i: usize) -> Option<&Value> {
        self.slots.get(i).and_then(|s| s.as_ref()).map(|a| &a.value)
    }

    /// The position of the parameter `name` in this builtin's table, so that a builtin reads
    /// its arguments by name (`a.length(a.slot("tip"))`) and never depends on where a parameter
    /// sits. A name the table lacks (a bug, not an input) reads as an argument never given.
    pub fn slot(&self, name: &str) -> usize {
        let i = self.builtin.params.iter().position(|p| p.name == name);
        debug_assert!(
            i.is_some(),
            "`{}` has no parameter `{name}`",
            self.builtin.name
        );
        i.unwrap_or(usize::MAX)
    }

    fn pname(&self, i: usize) -> &'static str {
        self.builtin.params.get(i).map_or("argument", |p| p.name)
    }

    /// An error pointing at argument `i` (or the call when it was not given).
    pub fn error(&self, i: usize, code: &'static str, msg: impl Into<String>) -> Diagnostic {
        Diagnostic::error(code, msg).with_label(self.span(i), format!("`{}`", self.pname(i)))
    }

    fn mismatch(&self, i: usize, want: &str, got: &Value) -> Diagnostic {
        Diagnostic::error(
            TYPE,
            format!(
                "`{}` of `{}` must be {want}, found {}",
                self.pname(i),
                self.builtin.name,
                got.type_name()
            ),
        )
        .with_label(self.span(i), format!("this is {}", got.type_name()))
        .with_help(format!("the signature is `{}`", self.builtin.signature()))
    }

    fn missing(&self, i: usize) -> Diagnostic {
        Diagnostic::error(
            "mgr::eval::missing-argument",
            format!("`{}` needs `{}`", self.builtin.name, self.pname(i)),
        )
        .with_label(self.call, "in this call")
        .with_help(format!("the signature is `{}`", self.builtin.signature()))
    }

    fn need(&self, i: usize) -> Result<&Value, Diagnostic> {
        self.value(i).ok_or_else(|| self.missing(i))
    }

    /// A number of dimension `dim`; a plain number is taken in the default unit.
    pub fn number_as(&self, i: usize, dim: Dim) -> Result<f64, Diagnostic> {
        let v = self.need(i)?;
        coerce_number(v, dim).ok_or_else(|| self.mismatch(i, &dim.name(), v))
    }

    pub fn length(&self, i: usize) -> Result<f64, Diagnostic> {
        self.number_as(i, Dim::LENGTH)
    }

    pub fn angle(&self, i: usize) -> Result<f64, Diagnostic> {
        self.number_as(i, Dim::ANGLE)
    }

    pub fn scalar(&self, i: usize) -> Result<f64, Diagnostic> {
        self.number_as(i, Dim::SCALAR)
    }

    pub fn number(&self, i: usize) -> Result<Number, Diagnostic> {
        match self.need(i)? {
            Value::Num(n) => Ok(*n),
            v => Err(self.mismatch(i, "a number", v)),
        }
    }

    /// A whole number in `lo..=hi`.
    pub fn int_in(&self, i: usize, lo: i64, hi: i64) -> Result<i64, Diagnostic> {
        let x = self.scalar(i)?;
        if x.fract() != 0.0 || x < lo as f64 || x > hi as f64 {
            return Err(self.error(
                i,
                RANGE,
                format!(
                    "`{}` of `{}` must be a whole number from {lo} to {hi}, found {}",
                    self.pname(i),
                    self.builtin.name,
                    Number::scalar(x)
                ),
            ));
        }
        Ok(x as i64)
    }

    pub fn positive_length(&self, i: usize) -> Result<f64, Diagnostic> {
        let r = self.length(i)?;
        if !(r.is_finite() && r > 0.0) {
            return Err(self.error(
                i,
                DEGENERATE,
                format!(
                    "`{}` of `{}` must be a positive length, found {}",
                    self.pname(i),
                    self.builtin.name,
                    Number::length(r)
                ),
            ));
        }
        Ok(r)
    }

    pub fn bool(&self, i: usize) -> Result<bool, Diagnostic> {
        match self.need(i)? {
            Value::Bool(b) => Ok(*b),
            v => Err(self.mismatch(i, "a boolean", v)),
        }
    }

    pub fn string(&self, i: usize) -> Result<Arc<str>, Diagnostic> {
        match self.need(i)? {
            Value::Str(s) => Ok(s.clone()),
            v => Err(self.mismatch(i, "a string", v)),
        }
    }

    pub fn point(&self, i: usize) -> Result<DVec2, Diagnostic> {
        match self.need(i)? {
            Value::Point(p) => Ok(*p),
            v => Err(self.mismatch(i, "a point", v)),
        }
    }

    pub fn vector(&self, i: usize) -> Result<DVec2, Diagnostic> {
        match self.need(i)? {
            Value::Vector(p) => Ok(*p),
            v => Err(self.mismatch(i, "a vector", v)),
        }
    }

    pub fn shape(&self, i: usize) -> Result<Arc<Shape>, Diagnostic> {
        let v = self.need(i)?;
        to_shape(v).ok_or_else(|| self.mismatch(i, "a shape", v))
    }

    pub fn list(&self, i: usize) -> Result<std::rc::Rc<Vec<Value>>, Diagnostic> {
        match self.need(i)? {
            Value::List(l) => Ok(l.clone()),
            v => Err(self.mismatch(i, "a list", v)),
        }
    }

    /// A list of points (a list whose items are all points).
    pub fn points(&self, i: usize) -> Result<Vec<DVec2>, Diagnostic> {
        let l = self.list(i)?;
        l.iter()
            .map(|v| match v {
                Value::Point(p) => Ok(*p),
                other => Err(self.error(
                    i,
                    TYPE,
                    format!(
                        "`{}` of `{}` must be a list of points, but it holds {}",
                        self.pname(i),
                        self.builtin.name,
                        other.type_name()
                    ),
                )),
            })
            .collect()
    }
}

/// A number in dimension `dim`, taking a plain number in the default unit.
pub fn coerce_number(v: &Value, dim: Dim) -> Option<f64> {
    match v {
        Value::Num(n) if n.dim == dim => Some(n.v),
        Value::Num(n) if n.dim.is_scalar() && dim == Dim::ANGLE => Some(n.v.to_radians()),
        Value::Num(n) if n.dim.is_scalar() => Some(n.v),
        _ => None,
    }
}

/// Shapes, and points as one-point (U02) shapes.
pub fn to_shape(v: &Value) -> Option<Arc<Shape>> {
    match v {
        Value::Shape(s) => Some(s.clone()),
        Value::Point(p) => Some(Arc::new(Shape::from_elements([Element::point(*p)]))),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::lookup;

    #[test]
    fn signatures_name_every_parameter_and_the_variadic_tail() {
        let sig = |name| lookup(name).map(|b| b.signature());
        assert_eq!(sig("print").as_deref(), Some("print(...)"));
        let circle = sig("circle").unwrap_or_default();
        assert!(
            circle.starts_with("circle(") && !circle.contains("(,"),
            "{circle}"
        );
    }
}
