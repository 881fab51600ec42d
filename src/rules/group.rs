//! The transformation groups a rule applies its left side under, and why a left side can have
//! infinitely many matches under one.

use crate::geom::tol::REL;
use crate::shape::Shape;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GroupKind {
    /// Rotations, translations (and reflections): sizes are kept.
    Isometry,
    /// Isometries and uniform scalings.
    Similarity,
    /// Any invertible map `p ↦ M p + t`: parallels stay parallel, ratios along a line are kept.
    /// Lines and labelled points only (a circle's image is an ellipse).
    Affine,
    /// Affine maps that fix the origin, `p ↦ M p`.
    Linear,
}

/// The transformations a rule may apply its left side under.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Group {
    pub kind: GroupKind,
    pub reflections: bool,
    /// Allowed scale factors, inclusive (similarity only).
    pub scale: Option<(f64, f64)>,
}

impl Default for Group {
    /// Similarity with reflections: the thesis's default for shape rules.
    fn default() -> Self {
        Group {
            kind: GroupKind::Similarity,
            reflections: true,
            scale: None,
        }
    }
}

impl GroupKind {
    pub fn name(self) -> &'static str {
        match self {
            GroupKind::Isometry => "isometry",
            GroupKind::Similarity => "similarity",
            GroupKind::Affine => "affine",
            GroupKind::Linear => "linear",
        }
    }

    /// Whether three points (not two) fix a map of the group.
    pub fn is_affine(self) -> bool {
        matches!(self, GroupKind::Affine | GroupKind::Linear)
    }
}

impl Group {
    pub fn describe(&self) -> String {
        let base = self.kind.name();
        let refl = if self.reflections {
            "with reflections"
        } else {
            "without reflections"
        };
        match self.scale {
            Some((lo, hi)) => format!("{base} {refl}, scale {lo}..{hi}"),
            None => format!("{base} {refl}"),
        }
    }

    /// Whether a similarity with scale factor `k` belongs to the group.
    pub(crate) fn allows_scale(&self, k: f64) -> bool {
        match self.kind {
            GroupKind::Isometry => (k - 1.0).abs() <= REL,
            _ => self
                .scale
                .is_none_or(|(lo, hi)| k >= lo * (1.0 - REL) && k <= hi * (1.0 + REL)),
        }
    }

    /// A left side with arcs under an affine group: the image of a circle is an ellipse,
    /// which no shape holds. `Some(message)` when that is so.
    pub fn needs_lines(&self, side: &Shape) -> Option<String> {
        (self.kind.is_affine() && !side.circles().is_empty()).then(|| {
            format!(
                "under the {} group a circle's image is an ellipse, so a rule with arcs cannot use it",
                self.kind.name()
            )
        })
    }
}

/// Help for [`Group::needs_lines`].
pub const NEEDS_LINES_HELP: &str =
    "draw the arcs as lines, or use `group: \"similarity\"` (or \"isometry\")";

/// Why a left side has infinitely many matches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Indeterminate {
    Empty,
    OneLine,
    ParallelLines,
    ThroughOnePoint,
    LoneCircle,
    OnePoint,
    /// Affine: fewer than three registration points off one line (linear: counting the origin).
    Collinear,
    /// Affine with arcs: see [`Group::needs_lines`].
    NeedsLines,
    /// A region (U22) with fewer than two registration points (labelled points, corners,
    /// arc centres) to fix where it goes.
    Plane,
    /// A region under an affine or linear group.
    PlaneGroup,
}

impl Indeterminate {
    /// The diagnostic code.
    pub fn code(self) -> &'static str {
        match self {
            Indeterminate::NeedsLines => "mgr::rule::group-needs-lines",
            _ => "mgr::rule::indeterminate",
        }
    }

    pub fn message(self) -> &'static str {
        match self {
            Indeterminate::Empty => "the left side is empty: it is part of every shape",
            Indeterminate::OneLine => {
                "the left side is one line: it can slide along any line it fits, so it matches in infinitely many ways"
            }
            Indeterminate::ParallelLines => {
                "the left side has only parallel lines: they can slide along their direction, so they match in infinitely many ways"
            }
            Indeterminate::ThroughOnePoint => {
                "the left side's lines all pass through one point: under similarity it can be scaled about that point, so it matches in infinitely many ways"
            }
            Indeterminate::LoneCircle => {
                "the left side is a lone circle (or circles about one centre): it can turn about its centre, so it matches in infinitely many ways"
            }
            Indeterminate::OnePoint => {
                "the left side is a single point: it can turn and scale about it, so it matches in infinitely many ways"
            }
            Indeterminate::Collinear => {
                "the left side's registration points (crossings and labelled points) do not fix an affine map: there are fewer than three of them off one line (for a linear group, counting the origin), so it can be stretched or sheared in infinitely many ways"
            }
            Indeterminate::NeedsLines => {
                "under an affine or linear group a circle's image is an ellipse, so a left side with arcs cannot be matched"
            }
            Indeterminate::Plane => {
                "a region (U22) as the left side of a rule is indeterminate: a plane is part of a larger plane wherever it fits, so a small disc slides and turns inside a large one in infinitely many ways, and this one has fewer than two registration points (labelled points, corners, arc centres) to fix where it goes"
            }
            Indeterminate::PlaneGroup => {
                "a region (U22) is matched under isometry or similarity: an affine map bends its arcs into ellipses and its containment into infinitely many stretched fits"
            }
        }
    }

    pub fn help(self) -> &'static str {
        match self {
            Indeterminate::Empty => "give the rule a left side with lines, arcs or labelled points",
            Indeterminate::OneLine | Indeterminate::ParallelLines => {
                "add a labelled point to fix where it is, or a second line that crosses it"
            }
            Indeterminate::ThroughOnePoint => {
                "use `group: \"isometry\"`, or add a labelled point or a line that misses that point"
            }
            Indeterminate::LoneCircle => "add a labelled point on the circle, or a line",
            Indeterminate::OnePoint => "add a line through it, or a second labelled point",
            Indeterminate::Collinear => {
                "add a line that crosses the others off that line, or a labelled point"
            }
            Indeterminate::NeedsLines => NEEDS_LINES_HELP,
            Indeterminate::Plane => {
                "add labelled points to the region (`r + label(p, \"x\")`, two of them fix it), or match its boundary in U12 instead (`boundary(r)`)"
            }
            Indeterminate::PlaneGroup => {
                "use `group: \"isometry\"` or `group: \"similarity\"`, or match the region's boundary in U12 (`boundary(r)`)"
            }
        }
    }
}
