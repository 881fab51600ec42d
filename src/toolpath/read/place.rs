//! Placing a program on the block: where its zero is (`--origin`), its z at the block's top
//! (`--top`), and a block chosen round its cuts (`--stock auto`).

use glam::{DVec2, DVec3};

use crate::toolpath::ir::{Move, Stock, Toolpath};

/// Where the program's zero is on the block, measured from its front-left corner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Origin {
    Corner,
    Centre,
    At(DVec2),
}

/// `corner`, `centre` (or `center`), or `X,Y` in mm.
pub fn parse_origin(s: &str) -> Result<Origin, String> {
    let t = s.trim().to_ascii_lowercase();
    match t.as_str() {
        "corner" => return Ok(Origin::Corner),
        "centre" | "center" => return Ok(Origin::Centre),
        _ => {}
    }
    let parts: Vec<&str> = t.split(',').map(str::trim).collect();
    let nums: Vec<f64> = parts.iter().filter_map(|p| p.parse().ok()).collect();
    match nums[..] {
        [x, y] if parts.len() == 2 && x.is_finite() && y.is_finite() => {
            Ok(Origin::At(DVec2::new(x, y)))
        }
        _ => Err(format!(
            "expected `corner`, `centre` or X,Y in mm (e.g. 50,25), not '{}'",
            s.trim()
        )),
    }
}

impl Origin {
    /// The program's zero from the block's corner.
    pub fn offset(self, stock: &Stock) -> DVec2 {
        match (self, stock) {
            (Origin::Corner, _) => DVec2::ZERO,
            (Origin::Centre, Stock::Block { width, depth, .. }) => {
                DVec2::new(width / 2.0, depth / 2.0)
            }
            (Origin::At(p), _) => p,
        }
    }
}

/// The job moved by `by` (the program's zero goes to `by` in the block's frame).
pub fn translated(tp: &Toolpath, by: DVec3) -> Toolpath {
    let mut out = tp.clone();
    out.safe_z += by.z;
    for b in &mut out.blocks {
        for m in &mut b.moves {
            *m = match *m {
                Move::Rapid(p) => Move::Rapid(p + by),
                Move::Linear(p) => Move::Linear(p + by),
                Move::Arc { to, center, ccw } => Move::Arc {
                    to: to + by,
                    center: center + by.truncate(),
                    ccw,
                },
            };
        }
    }
    out
}

/// Where the cutting moves reach, the tools' radii included: (low corner, high corner), or
/// `None` when nothing cuts below `top`.
pub fn cutting_extent(tp: &Toolpath, top: f64) -> Option<(DVec3, DVec3)> {
    let mut lo = DVec3::splat(f64::INFINITY);
    let mut hi = DVec3::splat(f64::NEG_INFINITY);
    let mut at = DVec3::new(0.0, 0.0, tp.safe_z);
    for b in &tp.blocks {
        let r = tp.tools.get(b.tool).map_or(0.0, |t| t.diameter / 2.0);
        for m in &b.moves {
            if !matches!(m, Move::Rapid(_)) && m.is_finite() {
                let (l, h) = move_box(at, m);
                if l.z < top {
                    lo = lo.min(l - DVec3::new(r, r, 0.0));
                    hi = hi.max(h + DVec3::new(r, r, 0.0));
                }
            }
            if m.is_finite() {
                at = m.end();
            }
        }
    }
    lo.is_finite().then_some((lo, hi))
}

/// The box round a move's tool point from `from` (an arc's full extent, quadrant by quadrant).
pub fn move_box(from: DVec3, m: &Move) -> (DVec3, DVec3) {
    let to = m.end();
    let mut lo = from.min(to);
    let mut hi = from.max(to);
    if let Move::Arc { center, ccw, .. } = *m {
        let r = (from.truncate() - center).length();
        let a0 = (from.y - center.y).atan2(from.x - center.x);
        let a1 = (to.y - center.y).atan2(to.x - center.x);
        let tau = std::f64::consts::TAU;
        let mut sweep = if ccw { a1 - a0 } else { a0 - a1 }.rem_euclid(tau);
        if sweep < 1e-12 {
            sweep = tau;
        }
        for q in 0..4 {
            let ang = q as f64 * std::f64::consts::FRAC_PI_2;
            let d = if ccw { ang - a0 } else { a0 - ang }.rem_euclid(tau);
            if d <= sweep {
                let p = center + r * DVec2::new(ang.cos(), ang.sin());
                lo = lo.min(p.extend(lo.z));
                hi = hi.max(p.extend(hi.z));
            }
        }
    }
    (lo, hi)
}

/// Margin round the cuts of an automatic block (mm).
pub const AUTO_MARGIN: f64 = 5.0;

/// A block round the cuts, `AUTO_MARGIN` wider on every side and below, with its top at the
/// program's `top`; and where the program's zero is on it. `None` when nothing cuts.
pub fn auto_stock(tp: &Toolpath, top: f64) -> Option<(Stock, DVec2)> {
    let (lo, hi) = cutting_extent(tp, top)?;
    let m = AUTO_MARGIN;
    // Whole tenths of a millimetre, so the block reads plainly.
    let up = |v: f64| (v * 10.0).ceil() / 10.0;
    let width = up(hi.x - lo.x + 2.0 * m);
    let depth = up(hi.y - lo.y + 2.0 * m);
    let thickness = up(top - lo.z + m);
    let zero = DVec2::new(up(m - lo.x), up(m - lo.y));
    Some((
        Stock::Block {
            width,
            depth,
            thickness,
            material: "unnamed material".into(),
        },
        zero,
    ))
}
