//! Run-time values of the language.

use std::fmt;
use std::rc::Rc;
use std::sync::Arc;

use glam::DVec2;

use super::interp::Closure;
use crate::shape::Shape;

/// The physical dimension of a number: powers of length and of angle. Lengths are held in
/// millimetres, angles in radians.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Dim {
    pub len: i8,
    pub ang: i8,
}

impl Dim {
    pub const SCALAR: Dim = Dim { len: 0, ang: 0 };
    pub const LENGTH: Dim = Dim { len: 1, ang: 0 };
    pub const ANGLE: Dim = Dim { len: 0, ang: 1 };

    pub fn is_scalar(self) -> bool {
        self == Dim::SCALAR
    }

    pub fn name(self) -> String {
        match (self.len, self.ang) {
            (0, 0) => "a plain number".into(),
            (1, 0) => "a length".into(),
            (0, 1) => "an angle".into(),
            (2, 0) => "an area".into(),
            (l, a) => format!("a number of unit mm^{l}·rad^{a}"),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Number {
    pub v: f64,
    pub dim: Dim,
}

impl Number {
    pub fn scalar(v: f64) -> Number {
        Number {
            v,
            dim: Dim::SCALAR,
        }
    }

    pub fn length(v: f64) -> Number {
        Number {
            v,
            dim: Dim::LENGTH,
        }
    }

    pub fn angle(v: f64) -> Number {
        Number { v, dim: Dim::ANGLE }
    }
}

impl fmt::Display for Number {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match (self.dim.len, self.dim.ang) {
            (0, 0) => write!(f, "{}", trim(self.v)),
            (1, 0) => write!(f, "{} mm", trim(self.v)),
            (0, 1) => write!(f, "{}°", trim(self.v.to_degrees())),
            (l, 0) => write!(f, "{} mm^{l}", trim(self.v)),
            (l, a) => write!(f, "{} mm^{l}·rad^{a}", trim(self.v)),
        }
    }
}

/// The one rule for printed numbers (numbers with their units, points, vectors): at most four
/// decimals, trailing zeros dropped (`21.7963 mm`, `point(1.5, 0)`); a number too small to
/// show that way keeps four significant digits (`1e-9`, `2.5e-7`).
pub fn trim(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == x.round() && x.abs() < 1e15 {
        return format!("{}", x as i64);
    }
    let s = format!("{x:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "0" || s == "-0" {
        let e = format!("{x:.3e}");
        return match e.split_once('e') {
            Some((m, exp)) => {
                format!("{}e{exp}", m.trim_end_matches('0').trim_end_matches('.'))
            }
            None => e,
        };
    }
    s.to_string()
}

#[derive(Clone)]
pub enum Value {
    None,
    Bool(bool),
    Num(Number),
    Str(Arc<str>),
    Point(DVec2),
    Vector(DVec2),
    Shape(Arc<Shape>),
    /// A plane shape (U22).
    Region(Arc<crate::shape::region::Region>),
    List(Rc<Vec<Value>>),
    Func(Rc<Closure>),
    Builtin(&'static super::builtins::Builtin),
    Rule(Rc<super::rule_value::Rule>),
    Derivation(Rc<super::rule_value::Derivation>),
    Making(Rc<crate::making::Making>),
}

impl Value {
    pub fn shape(s: Shape) -> Value {
        Value::Shape(Arc::new(s))
    }

    pub fn list(items: Vec<Value>) -> Value {
        Value::List(Rc::new(items))
    }

    /// The type name used in diagnostics: "a shape", "a point", ...
    pub fn type_name(&self) -> String {
        match self {
            Value::None => "`none`".into(),
            Value::Bool(_) => "a boolean".into(),
            Value::Num(n) => n.dim.name(),
            Value::Str(_) => "a string".into(),
            Value::Point(_) => "a point".into(),
            Value::Vector(_) => "a vector".into(),
            Value::Shape(_) => "a shape".into(),
            Value::Region(_) => "a region (U22)".into(),
            Value::List(_) => "a list".into(),
            Value::Func(_) | Value::Builtin(_) => "a function".into(),
            Value::Rule(_) => "a rule".into(),
            Value::Derivation(_) => "a derivation".into(),
            Value::Making(m) => m.type_name().into(),
        }
    }
}

impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::None => f.write_str("none"),
            Value::Bool(b) => write!(f, "{b}"),
            Value::Num(n) => write!(f, "{n}"),
            Value::Str(s) => f.write_str(s),
            Value::Point(p) => write!(f, "point({}, {})", trim(p.x), trim(p.y)),
            Value::Vector(v) => write!(f, "vec({}, {})", trim(v.x), trim(v.y)),
            Value::Shape(s) => f.write_str(&s.summary()),
            Value::Region(r) => f.write_str(&r.summary()),
            Value::List(items) => {
                f.write_str("[")?;
                for (i, v) in items.iter().enumerate() {
                    if i > 0 {
                        f.write_str(", ")?;
                    }
                    write!(f, "{v}")?;
                }
                f.write_str("]")
            }
            Value::Func(c) => write!(f, "fn {}", c.name),
            Value::Builtin(b) => write!(f, "fn {}", b.name),
            Value::Rule(r) => write!(f, "rule {} ({})", r.name, r.group.describe()),
            Value::Derivation(d) => write!(f, "derivation of {} steps", d.steps.len()),
            Value::Making(m) => match m.as_ref() {
                crate::making::Making::Tool(t, ..) => match t.number {
                    Some(n) => write!(f, "tool T{n}: {}", t.describe()),
                    None => write!(f, "tool: {}", t.describe()),
                },
                crate::making::Making::Feeds(x) => write!(f, "feeds in {}", x.material),
                crate::making::Making::Stock(s) => write!(f, "stone: {}", s.describe()),
                crate::making::Making::Operation(o) => write!(f, "operation: {}", o.cut.rule),
                crate::making::Making::Phase { number, name, .. }
                | crate::making::Making::LaterPhase { number, name, .. } => {
                    write!(f, "phase {number}: {name}")
                }
                crate::making::Making::Diagram(d) => {
                    write!(f, "carving rule {}: {}", d.name, d.rule)
                }
                crate::making::Making::Carved(s) => write!(
                    f,
                    "carved stone: {}, {} × {} columns of {} mm",
                    s.stock.describe(),
                    s.grid.nx,
                    s.grid.ny,
                    s.grid.res
                ),
                crate::making::Making::Surface(s) => write!(f, "surface: {}", s.describe()),
                crate::making::Making::Machine(m) => write!(f, "machine: {}", m.name),
                crate::making::Making::Placed(p) => write!(
                    f,
                    "placed layout: {} and {} on a {} by {}",
                    counted(p.placement.curves.len(), "curve"),
                    counted(p.placement.points.len(), "point"),
                    p.placement.surface.name(),
                    p.placement.tool.name()
                ),
                crate::making::Making::RotaryJob(j) => write!(
                    f,
                    "rotary carving job on a column of radius {} mm: {} blocks, {} moves",
                    j.column.radius,
                    j.blocks.len(),
                    j.move_count()
                ),
                crate::making::Making::SurfaceJob(j) => write!(
                    f,
                    "carving job on {}: {} blocks, {} moves",
                    j.surface.describe(),
                    j.toolpath.blocks.len(),
                    j.toolpath.move_count()
                ),
                crate::making::Making::Job(j, _) => write!(
                    f,
                    "carving job: {} blocks, {} moves",
                    j.blocks.len(),
                    j.move_count()
                ),
            },
        }
    }
}

impl fmt::Debug for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        fmt::Display::fmt(self, f)
    }
}

/// "1 curve", "2 curves".
pub fn counted(n: usize, what: &str) -> String {
    if n == 1 {
        format!("1 {what}")
    } else {
        format!("{n} {what}s")
    }
}
