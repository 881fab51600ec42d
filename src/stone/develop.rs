//! Stones that are curved (thesis §4.1: the column, the squinch, the dome, the archstones) as
//! voxel stones in their *development*: a grid over the surface's layout coordinates — the
//! unfolded state the pattern is drawn in — whose columns are the surface's normals.
//!
//! Column (ix, iy) is the segment of the inward normal at the layout point `q` at the column's
//! centre, `P(q) + z·N(q)` for `−thickness ≤ z ≤ 0`: z is the offset along the normal, 0 on the
//! surface, negative inside the stone. Its runs are the solid along that segment, exactly as a
//! flat stone's columns are the solid along a vertical line. So a carving's depth *is* z, the
//! readers of [`super::read`] (sections at a depth, islands, levels) read a curved stone as they
//! read a flat one — a section at 1 mm is the curve on the stone 1 mm below its surface,
//! unfolded — and the mesh of the development mapped through `P + z·N` is the carved stone in
//! space. Columns whose centre lies off the stone start empty.
//!
//! The stone module does not know the surfaces (they live in `crate::place`); a [`Development`]
//! (`crate::geom::develop`, below both the stone and the toolpath writers) is what it needs of
//! one.

use std::collections::BTreeMap;
use std::sync::Arc;

use glam::DVec3;

use super::{Grid, Run, Stone};
use crate::diag::Diagnostic;
pub use crate::geom::develop::Development;
use crate::toolpath::ir::Stock;

/// The block a curved stone's development fills: its unfolded bounding box, `thickness` deep;
/// refused when the thickness is not a positive length or the normals would meet inside it.
pub fn stock_of(dev: &dyn Development, thickness: f64) -> Result<Stock, Diagnostic> {
    if !(thickness.is_finite() && thickness > 0.0) {
        return Err(Diagnostic::error(
            "mgr::stone::thickness",
            format!("a stone's thickness must be a positive length, not {thickness} mm"),
        ));
    }
    let most = dev.max_thickness();
    if thickness >= most {
        return Err(Diagnostic::error(
            "mgr::stone::thickness",
            format!(
                "{} cannot be {thickness} mm thick: its normals meet {most} mm behind the surface",
                dev.describe()
            ),
        )
        .with_help(format!("make it thinner than {most} mm")));
    }
    let (lo, hi) = dev.bounds();
    let size = hi - lo;
    Ok(Stock::Block {
        width: size.x,
        depth: size.y,
        thickness,
        // Brackets, not parentheses: the material is named in G-code comments.
        material: dev.describe().replace('(', "[").replace(')', "]"),
    })
}

impl Stone {
    /// The voxel stone of a curved stone `thickness` deep behind its surface, at `res` (mm).
    pub fn developed(
        dev: Arc<dyn Development>,
        thickness: f64,
        res: f64,
        limit: u64,
    ) -> Result<Stone, Diagnostic> {
        let stock = stock_of(dev.as_ref(), thickness)?;
        let lo = dev.bounds().0;
        // The same checks, messages and grid size as a flat stock of the bounding box.
        let mut stone = Stone::new(&stock, res, limit)?;
        stone.grid.origin = lo;
        let full = Run {
            lo: -thickness as f32,
            hi: 0.0,
        };
        let g = stone.grid;
        for iy in 0..g.ny {
            for ix in 0..g.nx {
                let i = g.index(ix, iy);
                stone.top[i] = if dev.on_stone(g.center(ix, iy)) {
                    full
                } else {
                    Run::EMPTY
                };
            }
        }
        let mut stone = Stone {
            development: Some(dev),
            stock_volume_cache: None,
            ..stone
        };
        stone.stock_volume_cache = Some(stone.solid_volume());
        Ok(stone)
    }

    /// Whether this stone's grid is a curved stone's development.
    pub fn is_developed(&self) -> bool {
        self.development.is_some()
    }

    /// The point in space of development point `(x, y, z)` (the point itself on a flat stone).
    pub fn to_space(&self, p: DVec3) -> DVec3 {
        match &self.development {
            Some(d) => {
                let q = p.truncate();
                d.point(q) + p.z * d.normal(q)
            }
            None => p,
        }
    }
}

/// Volume of a developed stone's runs (mm³): each run's volume element integrated exactly along
/// its normal.
pub(super) fn developed_volume(
    dev: &dyn Development,
    grid: &Grid,
    top: &[Run],
    lower: &BTreeMap<usize, Vec<Run>>,
) -> f64 {
    let run_volume = |[c0, c1, c2]: [f64; 3], r: Run| -> f64 {
        if r.is_empty() {
            return 0.0;
        }
        let (a, b) = (r.lo as f64, r.hi as f64);
        c0 * (b - a) + c1 * (b * b - a * a) / 2.0 + c2 * (b * b * b - a * a * a) / 3.0
    };
    let mut v = 0.0;
    for iy in 0..grid.ny {
        for ix in 0..grid.nx {
            let i = grid.index(ix, iy);
            let rest = lower.get(&i);
            if top[i].is_empty() && rest.is_none() {
                continue;
            }
            let c = dev.volume_element(grid.center(ix, iy));
            v += run_volume(c, top[i]);
            v += rest
                .into_iter()
                .flatten()
                .map(|r| run_volume(c, *r))
                .sum::<f64>();
        }
    }
    v * grid.cell_area()
}
