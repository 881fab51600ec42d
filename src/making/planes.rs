//! Plane shapes (U22) as what carving rules clear: a region's connected parts, each an outer
//! loop with its holes, as tool-path polylines, and the rings inset from them.
//!
//! A part without holes is one loop, carved as any closed loop is (`carve`). A part with holes
//! is offset as a whole — the outer loop and its holes together, through cavalier_contours'
//! multi-polyline offset — so the tool clears between them and leaves the holes standing.

use cavalier_contours::polyline::{PlineSource, PlineSourceMut, Polyline};
use cavalier_contours::shape_algorithms::{Shape as Plines, ShapeOffsetOptions};

use super::carve::{self, MAX_RINGS};
use super::paths::{self, Path};
use crate::shape::region::{LoopPiece, Region};
use crate::shape::Geometry;

/// One connected part of a region: its outer loop (counter-clockwise) and its holes
/// (clockwise).
#[derive(Debug, Clone)]
pub struct Part {
    pub outer: Path,
    pub holes: Vec<Path>,
}

/// A loop of a region as a closed polyline (arcs as bulges, split at half turns).
fn loop_path(lp: &[LoopPiece]) -> Path {
    let mut pl = Polyline::new_closed();
    for p in lp {
        let Some((a, _)) = p.ends() else { continue };
        match p.element.geometry {
            Geometry::Arc {
                center,
                radius,
                start,
                end,
            } => {
                let mut pieces = paths::arc_bulges(start, end);
                if p.reversed {
                    // Walked clockwise: from each piece's end, with the bulge negated.
                    pieces = pieces
                        .into_iter()
                        .rev()
                        .map(|(a, b, k)| (b, a, -k))
                        .collect();
                }
                for (t, _, bulge) in pieces {
                    let q = center + radius * glam::DVec2::new(t.cos(), t.sin());
                    pl.add(q.x, q.y, bulge);
                }
            }
            _ => pl.add(a.x, a.y, 0.0),
        }
    }
    pl
}

/// The region's connected parts, largest first.
pub fn parts(r: &Region) -> Vec<Part> {
    r.parts()
        .iter()
        .filter_map(|part| {
            let mut outer = None;
            let mut holes = Vec::new();
            for lp in part.loops() {
                let p = loop_path(&lp);
                if p.vertex_count() < 2 {
                    continue;
                }
                if p.area() > 0.0 && outer.is_none() {
                    outer = Some(p);
                } else {
                    holes.push(p);
                }
            }
            Some(Part {
                outer: outer?,
                holes,
            })
        })
        .collect()
}

impl Part {
    /// A closed loop of a U12 shape as a part without holes.
    pub fn of_loop(l: Path) -> Part {
        Part {
            outer: paths::counter_clockwise(&l),
            holes: Vec::new(),
        }
    }

    /// The part's loops moved inward by `d` (negative: outward), holes and all.
    pub fn offset(&self, d: f64) -> Vec<Path> {
        if self.holes.is_empty() {
            return paths::offset(&self.outer, d);
        }
        let whole = Plines::from_plines(
            std::iter::once(self.outer.clone()).chain(self.holes.iter().cloned()),
        );
        let off = whole.parallel_offset(d, &ShapeOffsetOptions::new());
        off.ccw_plines
            .into_iter()
            .chain(off.cw_plines)
            .map(|p| p.polyline)
            .filter(|p| p.area().abs() > 1e-9 * (1.0 + d * d))
            .collect()
    }

    /// Rings inset from the part every `step`, starting at `first`, with the inset of each,
    /// innermost first (as `carve::inset_rings`).
    pub fn inset_rings(&self, first: f64, step: f64, notes: &mut Vec<String>) -> Vec<(Path, f64)> {
        if self.holes.is_empty() {
            return carve::inset_rings(&self.outer, first, step, notes);
        }
        let mut out = Vec::new();
        let mut d = first;
        loop {
            let rings = self.offset(d);
            if rings.is_empty() {
                break;
            }
            if out.len() > MAX_RINGS {
                notes.push(format!(
                    "the rings stopped at {MAX_RINGS}: the middle of the region is left uncut"
                ));
                break;
            }
            out.extend(rings.into_iter().map(|r| (r, d)));
            d += step;
        }
        out.reverse();
        out
    }

    /// The rings of an offset pocket: the first at the tool's radius, then every `stepover`,
    /// innermost first. `None` when the tool does not fit.
    pub fn pocket_rings(
        &self,
        radius: f64,
        stepover: f64,
        notes: &mut Vec<String>,
    ) -> Option<Vec<Path>> {
        if self.holes.is_empty() {
            return carve::pocket_paths(&self.outer, radius, stepover, notes);
        }
        let rings = self.inset_rings(radius, stepover, notes);
        (!rings.is_empty()).then(|| rings.into_iter().map(|(p, _)| p).collect())
    }
}

impl Part {
    /// Parallel passes (zigzag or linear) at `angle`, clipped to where the tool's centre may
    /// go — inside the outer loop and outside every hole, each offset by the radius — then
    /// those loops once round. `None` when the tool does not fit.
    pub fn pocket_lines(
        &self,
        radius: f64,
        stepover: f64,
        angle: f64,
        notes: &mut Vec<String>,
    ) -> Option<Vec<Path>> {
        if self.holes.is_empty() {
            return carve::pocket_lines(&self.outer, radius, stepover, angle, notes);
        }
        carve::lines_within(self.offset(radius), stepover, angle, notes)
    }

    /// The pocket's rings joined into spirals, a link made only where the tool's centre stays
    /// where it may go (never across a hole). `None` when the tool does not fit.
    pub fn pocket_spiral(
        &self,
        radius: f64,
        stepover: f64,
        notes: &mut Vec<String>,
    ) -> Option<Vec<Path>> {
        if self.holes.is_empty() {
            return carve::pocket_spiral(&self.outer, radius, stepover, notes);
        }
        let reach = region_of(&self.offset(radius));
        let rings = self.pocket_rings(radius, stepover, notes)?;
        // The link's inner points inside the reach (its ends are on rings, on its boundary
        // for the outermost): close enough together that no hole's reach fits between two.
        let clear = |a: glam::DVec2, b: glam::DVec2| {
            (1..16).all(|k| reach.contains(a.lerp(b, k as f64 / 16.0)))
        };
        Some(carve::spiral_of(rings, stepover, &clear))
    }
}

/// The region a set of closed polylines bounds (even–odd: holes stay holes).
pub fn region_of(loops: &[Path]) -> Region {
    let edges = loops.iter().flat_map(paths::elements);
    Region::even_odd(&crate::shape::Shape::from_elements(edges), None, 1.0)
}
