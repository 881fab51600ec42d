//! A float TIFF DEM of a carved flat stone (what scanners and GDAL write) as a height map.
//!
//! The raster's first row is its top edge (the largest y), the map's first row its lowest y,
//! so rows are turned over. The column width is the GeoTIFF pixel scale where the file has one
//! (`ModelPixelScaleTag`, taken as millimetres), else the resolution asked for. Heights are
//! absolute in a scan: the uncut top is found (the middle of the highest cluster of heights)
//! and made z = 0. GDAL's no-data value and NaN are missing columns.

use std::io::Cursor;

use tiff::decoder::{Decoder, DecodingResult};
use tiff::tags::Tag;

use crate::diag::Diagnostic;

fn bad(what: String) -> Diagnostic {
    Diagnostic::error("mgr::restore::input", what).with_help(
        "a DEM must be a one-band float TIFF (32 or 64 bit), uncompressed, LZW or Deflate",
    )
}

/// A DEM's columns, the top at z = 0, row by row from its lowest y; NaN where missing.
pub struct Dem {
    pub nx: usize,
    pub ny: usize,
    /// Column width (mm).
    pub res: f64,
    /// A block deep enough for what is carved (the scan does not show the block).
    pub thickness: f64,
    pub z: Vec<f32>,
}

/// The DEM in a TIFF's bytes; `res` is the column width when the file gives none.
pub fn from_tiff(bytes: &[u8], res: f64) -> Result<Dem, Diagnostic> {
    let fail = |e: tiff::TiffError| bad(format!("not a readable TIFF: {e}"));
    let mut dec = Decoder::new(Cursor::new(bytes)).map_err(fail)?;
    let (w, h) = dec.dimensions().map_err(fail)?;
    let (nx, ny) = (w as usize, h as usize);
    if nx == 0 || ny == 0 {
        return Err(bad("the TIFF has no columns".into()));
    }
    let scale = dec
        .get_tag_f64_vec(Tag::ModelPixelScaleTag)
        .ok()
        .and_then(|v| v.first().copied())
        .filter(|s| s.is_finite() && *s > 0.0);
    let res = scale.unwrap_or(res);
    let no_data: Option<f64> = dec
        .find_tag(Tag::GdalNodata)
        .ok()
        .flatten()
        .and_then(|v| v.into_string().ok())
        .and_then(|s| s.trim_matches(char::from(0)).trim().parse().ok());
    let raw: Vec<f64> = match dec.read_image().map_err(fail)? {
        DecodingResult::F32(v) => v.into_iter().map(f64::from).collect(),
        DecodingResult::F64(v) => v,
        _ => {
            return Err(bad(
                "the TIFF's samples are not floats: a DEM's heights are 32 or 64 bit floats".into(),
            ))
        }
    };
    if raw.len() != nx * ny {
        return Err(bad(format!(
            "the TIFF has {} samples for {nx} x {ny} columns: one band is read",
            raw.len()
        )));
    }
    let known = |v: f64| v.is_finite() && no_data.is_none_or(|n| v != n);
    let mut heights: Vec<f64> = raw.iter().copied().filter(|v| known(*v)).collect();
    if heights.is_empty() {
        return Err(bad("the TIFF has no known height".into()));
    }
    let (top, lowest) = top_of(&mut heights);
    let mut z = vec![f32::NAN; nx * ny];
    for iy in 0..ny {
        // Row 0 of the raster is the top edge: row ny − 1 of the map.
        let src = &raw[(ny - 1 - iy) * nx..(ny - iy) * nx];
        for (ix, &v) in src.iter().enumerate() {
            if known(v) {
                z[iy * nx + ix] = (v - top).min(0.0) as f32;
            }
        }
    }
    Ok(Dem {
        nx,
        ny,
        res,
        // The block is not in the scan: deep enough for what is carved, and 10 mm at least.
        thickness: (2.0 * (top - lowest)).max(10.0).ceil(),
        z,
    })
}

/// The uncut top and the lowest height: the top is the middle of the heights within 0.5 mm of
/// the 90th percentile (a carved flat stone is mostly its top; the noise round it, and a few
/// spikes above, do not move the middle).
fn top_of(heights: &mut [f64]) -> (f64, f64) {
    heights.sort_by(f64::total_cmp);
    let p90 = heights[(0.9 * (heights.len() - 1) as f64) as usize];
    let near: Vec<f64> = heights
        .iter()
        .copied()
        .filter(|v| (v - p90).abs() <= 0.5)
        .collect();
    (near[near.len() / 2], heights[0])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_top_is_the_middle_of_the_highest_cluster() {
        let mut v: Vec<f64> = (0..100).map(|k| 100.0 + 0.01 * (k % 7) as f64).collect();
        v.extend([95.0; 20]);
        v.push(140.0);
        let (top, lowest) = top_of(&mut v);
        assert!((top - 100.03).abs() < 0.011, "{top}");
        assert_eq!(lowest, 95.0);
    }
}
