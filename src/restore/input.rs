//! The surface to restore: a height map (`.npy` with the `.json` sidecar `mgr sim` writes, or a
//! float TIFF DEM: `tiff`) or the binary STL of a carved flat stone, rasterised onto columns.
//! Missing parts are NaN.

use std::path::Path;

use glam::DVec2;

use crate::diag::Diagnostic;
use crate::stone::Stone;
use crate::toolpath::ir::Stock;

/// A carved flat stone's top surface on a grid of columns, as the stone reader sees it.
#[derive(Debug, Clone, PartialEq)]
pub struct HeightMap {
    pub nx: usize,
    pub ny: usize,
    /// Column width (mm).
    pub res: f64,
    /// The stock's thickness (mm): the block the stone is remade from.
    pub thickness: f64,
    /// What the stock is, for the program.
    pub material: String,
    /// z of the top per column (0 uncut, negative carved), row by row from y = 0; NaN where
    /// the surface is missing.
    pub z: Vec<f32>,
}

fn bad(what: String) -> Diagnostic {
    Diagnostic::error("mgr::restore::input", what).with_help(
        "give a height map (.npy with its .json, as `mgr sim --heightmap` writes), a float TIFF DEM or a binary STL",
    )
}

impl HeightMap {
    /// The height map of a simulated stone (missing nothing).
    pub fn of_stone(stone: &Stone, material: &str) -> HeightMap {
        let g = stone.grid;
        HeightMap {
            nx: g.nx,
            ny: g.ny,
            res: g.res,
            thickness: stone.stock.thickness(),
            material: material.into(),
            z: crate::stone::read::height_field(stone),
        }
    }

    pub fn index(&self, ix: usize, iy: usize) -> usize {
        iy * self.nx + ix
    }

    pub fn center(&self, ix: usize, iy: usize) -> DVec2 {
        DVec2::new((ix as f64 + 0.5) * self.res, (iy as f64 + 0.5) * self.res)
    }

    pub fn width(&self) -> f64 {
        self.nx as f64 * self.res
    }

    pub fn depth(&self) -> f64 {
        self.ny as f64 * self.res
    }

    /// The column under `p`, if on the map.
    pub fn column_at(&self, p: DVec2) -> Option<(usize, usize)> {
        let (fx, fy) = (p.x / self.res, p.y / self.res);
        if !(fx >= 0.0 && fy >= 0.0) {
            return None;
        }
        let (ix, iy) = (fx as usize, fy as usize);
        (ix < self.nx && iy < self.ny).then_some((ix, iy))
    }

    /// Whether the surface is missing at any column within one of `p`'s.
    pub fn missing_near(&self, p: DVec2) -> bool {
        let Some((ix, iy)) = self.column_at(p) else {
            return true;
        };
        for jy in iy.saturating_sub(1)..(iy + 2).min(self.ny) {
            for jx in ix.saturating_sub(1)..(ix + 2).min(self.nx) {
                if self.z[self.index(jx, jy)].is_nan() {
                    return true;
                }
            }
        }
        false
    }

    /// The fraction of columns missing.
    pub fn missing_fraction(&self) -> f64 {
        let n = self.z.iter().filter(|z| z.is_nan()).count();
        n as f64 / self.z.len().max(1) as f64
    }

    /// z at `p`, bilinear between column centres; NaN off the map or where missing.
    pub fn z_at(&self, p: DVec2) -> f64 {
        let (fx, fy) = (p.x / self.res - 0.5, p.y / self.res - 0.5);
        if !(fx > -0.5 && fy > -0.5) {
            return f64::NAN;
        }
        let (x0, y0) = (fx.floor().max(0.0), fy.floor().max(0.0));
        let (ix, iy) = (x0 as usize, y0 as usize);
        if ix >= self.nx || iy >= self.ny {
            return f64::NAN;
        }
        let (ix1, iy1) = ((ix + 1).min(self.nx - 1), (iy + 1).min(self.ny - 1));
        let (tx, ty) = ((fx - x0).clamp(0.0, 1.0), (fy - y0).clamp(0.0, 1.0));
        let at = |x: usize, y: usize| self.z[self.index(x, y)] as f64;
        let a = at(ix, iy) * (1.0 - tx) + at(ix1, iy) * tx;
        let b = at(ix, iy1) * (1.0 - tx) + at(ix1, iy1) * tx;
        a * (1.0 - ty) + b * ty
    }

    /// The stock it was cut from, its corner at the origin.
    pub fn stock(&self) -> Stock {
        Stock::Block {
            width: self.width(),
            depth: self.depth(),
            thickness: self.thickness,
            material: self.material.clone(),
        }
    }

    /// A voxel stone with this surface, missing columns left uncut, for the stone reader.
    pub fn to_stone(&self, limit: u64) -> Result<Stone, Diagnostic> {
        self.stone_with(limit, f32::NAN)
    }

    /// The stone as it was found: its surface, and its missing columns cut through (the broken
    /// parts gone), to be drawn.
    pub fn as_found(&self, limit: u64) -> Result<Stone, Diagnostic> {
        self.stone_with(limit, -self.thickness as f32)
    }

    /// A voxel stone with this surface and `missing` for the missing columns' z (NaN: uncut).
    fn stone_with(&self, limit: u64, missing: f32) -> Result<Stone, Diagnostic> {
        let mut stone = Stone::new(&self.stock(), self.res, limit)?;
        for (i, &z) in self.z.iter().enumerate() {
            let z = if z.is_nan() { missing } else { z };
            if z < 0.0 {
                stone.cut_from_above(i, z);
            }
        }
        Ok(stone)
    }
}

/// Read a surface: `.npy` (with its `.json` beside it), `.tif` (its pixel scale, else `res`) or
/// `.stl` (rasterised at `res`).
pub fn read(path: &Path, res: f64) -> Result<HeightMap, Diagnostic> {
    let bytes =
        std::fs::read(path).map_err(|e| bad(format!("cannot read `{}`: {e}", path.display())))?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "npy" => {
            let side = path.with_extension("json");
            let json = std::fs::read_to_string(&side).map_err(|e| {
                bad(format!(
                    "cannot read the sidecar `{}` of the height map: {e}",
                    side.display()
                ))
            })?;
            from_npy(&bytes, &json)
        }
        "stl" => from_stl(&bytes, res),
        "tif" | "tiff" => {
            let d = super::tiff::from_tiff(&bytes, res)?;
            Ok(HeightMap {
                nx: d.nx,
                ny: d.ny,
                res: d.res,
                thickness: d.thickness,
                material: "stone".into(),
                z: d.z,
            })
        }
        _ => Err(bad(format!(
            "`{}` is neither a .npy height map, a float TIFF DEM nor an .stl mesh",
            path.display()
        ))),
    }
}

/// A number after `"key":` in the sidecar (the only JSON this reads: `mgr sim`'s own).
fn json_number(json: &str, key: &str) -> Option<f64> {
    let at = json.find(&format!("\"{key}\""))?;
    let rest = json[at + key.len() + 2..].trim_start().strip_prefix(':')?;
    let rest = rest.trim_start().trim_start_matches('[');
    let end = rest
        .find(|c: char| !(c.is_ascii_digit() || c == '-' || c == '.' || c == 'e' || c == '+'))
        .unwrap_or(rest.len());
    rest[..end].parse().ok().filter(|x: &f64| x.is_finite())
}

fn json_text(json: &str, key: &str) -> Option<String> {
    let at = json.find(&format!("\"{key}\""))?;
    let rest = json[at + key.len() + 2..].trim_start().strip_prefix(':')?;
    let rest = rest.trim_start().strip_prefix('"')?;
    Some(rest[..rest.find('"')?].to_string())
}

/// A height map from NPY bytes (f4 or f8, C order, shape `(ny, nx)`) and its sidecar.
pub fn from_npy(bytes: &[u8], json: &str) -> Result<HeightMap, Diagnostic> {
    if bytes.len() < 10 || &bytes[..6] != b"\x93NUMPY" {
        return Err(bad("not an NPY file".into()));
    }
    let (hlen, start) = match bytes[6] {
        1 => (u16::from_le_bytes([bytes[8], bytes[9]]) as usize, 10),
        2 | 3 if bytes.len() >= 12 => (
            u32::from_le_bytes([bytes[8], bytes[9], bytes[10], bytes[11]]) as usize,
            12,
        ),
        v => return Err(bad(format!("NPY version {v} is not read"))),
    };
    let header = bytes
        .get(start..start + hlen)
        .map(String::from_utf8_lossy)
        .ok_or_else(|| bad("the NPY header is cut short".into()))?;
    let wide = if header.contains("'<f4'") {
        false
    } else if header.contains("'<f8'") {
        true
    } else {
        return Err(bad("the height map must be little-endian f4 or f8".into()));
    };
    if header.contains("'fortran_order': True") {
        return Err(bad("the height map must be in C order".into()));
    }
    let shape = header
        .find("'shape': (")
        .map(|i| &header[i + 10..])
        .and_then(|s| s.split(')').next())
        .ok_or_else(|| bad("the NPY header has no shape".into()))?;
    let dims: Vec<usize> = shape
        .split(',')
        .filter_map(|d| d.trim().parse().ok())
        .collect();
    let [ny, nx] = dims[..] else {
        return Err(bad("the height map must be two-dimensional".into()));
    };
    let size = if wide { 8 } else { 4 };
    let data = &bytes[start + hlen..];
    let n = nx
        .checked_mul(ny)
        .filter(|n| n.checked_mul(size).is_some_and(|b| b <= data.len()))
        .ok_or_else(|| {
            bad(format!(
                "the height map holds less than its {ny} × {nx} values"
            ))
        })?;
    let z: Vec<f32> = (0..n)
        .map(|i| {
            let b = &data[i * size..(i + 1) * size];
            if wide {
                f64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]) as f32
            } else {
                f32::from_le_bytes([b[0], b[1], b[2], b[3]])
            }
        })
        .collect();
    let res = json_number(json, "resolution")
        .filter(|r| *r > 0.0)
        .ok_or_else(|| bad("the sidecar gives no positive `resolution`".into()))?;
    let thickness = json_number(json, "z_bottom")
        .map(|b| -b)
        .filter(|t| *t > 0.0)
        .unwrap_or_else(|| {
            let lo = z
                .iter()
                .filter(|z| z.is_finite())
                .fold(0.0f32, |a, &b| a.min(b));
            (-lo as f64 + 1.0).max(1.0)
        });
    let material = json_text(json, "stock")
        .and_then(|s| s.rsplit(" of ").next().map(str::to_string))
        .unwrap_or_else(|| "stone".into());
    check_size(nx, ny)?;
    Ok(HeightMap {
        nx,
        ny,
        res,
        thickness,
        material,
        z,
    })
}

fn check_size(nx: usize, ny: usize) -> Result<(), Diagnostic> {
    if nx < 8 || ny < 8 || nx.saturating_mul(ny) > 400_000_000 {
        return Err(bad(format!(
            "a height map of {nx} × {ny} columns is out of range (8 to 20 000 a side)"
        )));
    }
    Ok(())
}

/// A binary STL of a flat stone, its top face up: the highest triangle over each column's
/// centre, the top at z = 0, the block's corner at the origin. Columns no triangle covers
/// from above are missing.
pub fn from_stl(bytes: &[u8], res: f64) -> Result<HeightMap, Diagnostic> {
    if bytes.len() < 84 {
        return Err(bad("not a binary STL".into()));
    }
    let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
    if bytes.len() < 84 + count.saturating_mul(50) {
        return Err(bad("the STL holds fewer triangles than it says".into()));
    }
    let f =
        |o: usize| f32::from_le_bytes([bytes[o], bytes[o + 1], bytes[o + 2], bytes[o + 3]]) as f64;
    let mut tris = Vec::with_capacity(count);
    let (mut lo, mut hi) = (
        glam::DVec3::splat(f64::INFINITY),
        glam::DVec3::splat(f64::NEG_INFINITY),
    );
    for t in 0..count {
        let o = 84 + t * 50 + 12;
        let v: [glam::DVec3; 3] = [0, 1, 2]
            .map(|k| glam::DVec3::new(f(o + 12 * k), f(o + 12 * k + 4), f(o + 12 * k + 8)));
        if v.iter().any(|p| !p.is_finite()) {
            continue;
        }
        for p in &v {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        tris.push(v);
    }
    if tris.is_empty() {
        return Err(bad("the STL has no triangles".into()));
    }
    let (nx, ny) = (
        ((hi.x - lo.x) / res).round() as usize,
        ((hi.y - lo.y) / res).round() as usize,
    );
    check_size(nx, ny)?;
    let mut z = vec![f32::NAN; nx * ny];
    for v in &tris {
        let (a, b, c) = (v[0] - lo, v[1] - lo, v[2] - lo);
        let n = (b - a).cross(c - a);
        if n.z <= 1e-12 {
            continue; // a wall or the bottom
        }
        let (x0, x1) = (a.x.min(b.x).min(c.x), a.x.max(b.x).max(c.x));
        let (y0, y1) = (a.y.min(b.y).min(c.y), a.y.max(b.y).max(c.y));
        let cols = |u0: f64, u1: f64, n: usize| {
            let s = ((u0 / res - 0.5).ceil().max(0.0)) as usize;
            let e = ((u1 / res - 0.5).floor() + 1.0).clamp(0.0, n as f64) as usize;
            s..e
        };
        for iy in cols(y0, y1, ny) {
            for ix in cols(x0, x1, nx) {
                let p = glam::DVec2::new((ix as f64 + 0.5) * res, (iy as f64 + 0.5) * res);
                // Barycentric coordinates of p in the triangle's plan.
                let d = (b.x - a.x) * (c.y - a.y) - (c.x - a.x) * (b.y - a.y);
                let l1 = ((p.x - a.x) * (c.y - a.y) - (c.x - a.x) * (p.y - a.y)) / d;
                let l2 = ((b.x - a.x) * (p.y - a.y) - (p.x - a.x) * (b.y - a.y)) / d;
                let eps = -1e-9;
                if l1 < eps || l2 < eps || l1 + l2 > 1.0 - eps {
                    continue;
                }
                let h = (a.z + l1 * (b.z - a.z) + l2 * (c.z - a.z) - (hi.z - lo.z)) as f32;
                let cell = &mut z[iy * nx + ix];
                if cell.is_nan() || h > *cell {
                    *cell = h;
                }
            }
        }
    }
    Ok(HeightMap {
        nx,
        ny,
        res,
        thickness: hi.z - lo.z,
        material: "stone".into(),
        z,
    })
}
