//! How well the restored making reproduces the stone: RMS and maximum deviation over every
//! column the surface has, and per phase (the columns each phase was the last to lower), and
//! the residual as a picture.

use std::fmt::Write;

use super::input::HeightMap;
use crate::diag::Diagnostic;

/// Deviation over some columns.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Deviation {
    pub rms: f64,
    pub max: f64,
    pub columns: usize,
}

impl Deviation {
    pub fn of(pairs: impl Iterator<Item = f64>) -> Deviation {
        let (mut s, mut m, mut n) = (0.0, 0.0f64, 0usize);
        for d in pairs {
            s += d * d;
            m = m.max(d.abs());
            n += 1;
        }
        Deviation {
            rms: if n > 0 { (s / n as f64).sqrt() } else { 0.0 },
            max: m,
            columns: n,
        }
    }

    pub fn line(&self) -> String {
        format!(
            "RMS {:.4} mm, max {:.4} mm over {} columns",
            self.rms, self.max, self.columns
        )
    }
}

/// The deviation of `remade` from `seen` where `seen` has the surface; per phase by `phase_of`
/// (0: no phase lowered the column).
pub fn deviations(
    seen: &HeightMap,
    remade: &[f32],
    phase_of: &[u32],
    phases: &[u32],
) -> (Deviation, Vec<(u32, Deviation)>) {
    let diff = |i: usize| (seen.z[i] - remade[i]) as f64;
    let known = |i: &usize| seen.z[*i].is_finite();
    let all = Deviation::of((0..seen.z.len()).filter(known).map(diff));
    let per = std::iter::once(0)
        .chain(phases.iter().copied())
        .map(|p| {
            (
                p,
                Deviation::of(
                    (0..seen.z.len())
                        .filter(known)
                        .filter(|&i| phase_of[i] == p)
                        .map(diff),
                ),
            )
        })
        .collect();
    (all, per)
}

/// The residual (seen − remade) as a PNG, at most 800 pixels a side: red where the stone is
/// higher than the remade one, blue where it is lower, full colour at `scale` mm; grey where
/// the surface is missing.
pub fn residual_png(seen: &HeightMap, remade: &[f32], scale: f64) -> Result<Vec<u8>, Diagnostic> {
    let k = seen.nx.max(seen.ny).div_ceil(800).max(1);
    let (w, h) = (seen.nx.div_ceil(k), seen.ny.div_ceil(k));
    let mut pm = tiny_skia::Pixmap::new(w as u32, h as u32)
        .ok_or_else(|| Diagnostic::error("mgr::restore::png", "the residual picture is empty"))?;
    let data = pm.data_mut();
    for py in 0..h {
        for px in 0..w {
            // The largest deviation in the block, so that thin misses show.
            let (mut worst, mut missing, mut any) = (0.0f64, false, false);
            for iy in py * k..((py + 1) * k).min(seen.ny) {
                for ix in px * k..((px + 1) * k).min(seen.nx) {
                    let i = seen.index(ix, iy);
                    let z = seen.z[i];
                    if !z.is_finite() {
                        missing = true;
                        continue;
                    }
                    any = true;
                    let d = (z - remade[i]) as f64;
                    if d.abs() > worst.abs() {
                        worst = d;
                    }
                }
            }
            let rgb = if missing && !any {
                [150, 150, 150]
            } else {
                let t = (worst / scale).clamp(-1.0, 1.0);
                let fade = (255.0 * (1.0 - t.abs())) as u8;
                if t >= 0.0 {
                    [255, fade, fade]
                } else {
                    [fade, fade, 255]
                }
            };
            let o = ((h - 1 - py) * w + px) * 4;
            data[o..o + 4].copy_from_slice(&[rgb[0], rgb[1], rgb[2], 255]);
        }
    }
    pm.encode_png().map_err(|e| {
        Diagnostic::error(
            "mgr::restore::png",
            format!("cannot encode the residual picture: {e}"),
        )
    })
}

/// The report as text.
pub fn text(r: &super::Restoration) -> String {
    let hm = &r.seen;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "surface: {} x {} mm at {} mm ({} x {} columns), noise sigma {:.3} mm, missing {:.1} %",
        hm.width(),
        hm.depth(),
        hm.res,
        hm.nx,
        hm.ny,
        r.noise,
        100.0 * hm.missing_fraction()
    );
    let levels: Vec<String> = r.levels.iter().map(|d| format!("{d:.3}")).collect();
    let _ = writeln!(s, "groove levels (mm deep): {}", levels.join(", "));
    for g in &r.groups {
        let _ = writeln!(
            s,
            "phase {}: {}, depth {:.3} mm, {} line(s) and arc(s){}{}",
            g.number,
            g.tool.describe(),
            g.depth,
            g.pieces.len() + g.grid.map_or(0, |gr| gr.n + 1),
            if g.paired.is_empty() {
                String::new()
            } else {
                format!(
                    ", {} engraved at distance m = {:.3} mm both sides",
                    g.paired.len(),
                    g.distance
                )
            },
            match g.grid {
                Some(gr) => format!(
                    ", on a {}-fold circular grid of radius {:.3} mm about ({:.3}, {:.3})",
                    gr.n, gr.radius, gr.centre.x, gr.centre.y
                ),
                None => String::new(),
            }
        );
    }
    match r.symmetry {
        Some(sy) => {
            let _ = writeln!(
                s,
                "symmetry: {}-fold about ({:.3}, {:.3}), {:.1} % of {} tested points agree{}",
                sy.n,
                sy.centre.x,
                sy.centre.y,
                100.0 * sy.support,
                sy.tested,
                if hm.missing_fraction() > 0.0 {
                    "; the layout completed by it"
                } else {
                    ""
                }
            );
        }
        None => s.push_str("symmetry: none found\n"),
    }
    s.push_str(&super::order::report(&r.groups, &r.order, hm.res));
    let _ = writeln!(
        s,
        "refinement: {} simulation(s), RMS {:.4} mm before the fit{}",
        r.simulations,
        r.first_rms,
        if r.changes.is_empty() {
            "; nothing changed"
        } else {
            ""
        }
    );
    for c in &r.changes {
        let _ = writeln!(s, "  {}", c.describe());
    }
    let _ = writeln!(s, "deviation: {}", r.deviation.line());
    for (p, d) in &r.per_phase {
        if *p == 0 {
            let _ = writeln!(s, "  uncut: {}", d.line());
        } else {
            let _ = writeln!(s, "  phase {p}: {}", d.line());
        }
    }
    s
}
