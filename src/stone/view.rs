//! A shaded picture of the carved stone in 3-D: an orthographic view along any direction, for a
//! flat stone or a curved one mapped from its development into space.
//!
//! The stone becomes a closed mesh of the column tops sampled on a grid about a pixel apart (two
//! triangles per cell whose four corners are solid), the same grid at the stock's bottom, and
//! walls between them along every boundary of the sampled top (the outline, holes cut through,
//! a curved stone's rim). A small z-buffer rasteriser draws it; each triangle is shaded flat,
//! Lambertian from its own normal in space, so the carving's edges stay crisp.
//!
//! The light is fixed to the view, over the viewer's left shoulder (from the upper left, in
//! front), so that whatever the direction the faces towards the viewer read the same way: those
//! turned to the upper left bright, those turned away from it dark. A face is lit on whichever
//! side the viewer sees.

use glam::{DVec2, DVec3};
use tiny_skia::Pixmap;

use super::Stone;
use crate::diag::Diagnostic;
use crate::render::png::MAX_SIDE;

/// The stone's colour fully lit: a warm grey.
const STONE: [f32; 3] = [200.0, 192.0, 180.0];

/// Light that reaches every face, as a fraction of full light.
const AMBIENT: f64 = 0.25;

/// The light's direction in the view's frame (right, up, towards the viewer), before
/// normalising: from the upper left, mostly from in front (so a face turned to the viewer is
/// well lit whichever way the view looks at the stone).
const LIGHT: DVec3 = DVec3::new(-1.0, 1.0, 3.0);

/// Blank space round the stone, as a fraction of the longer side.
const MARGIN: f64 = 0.03;

/// The stone seen along `toward` (the direction from the stone towards the viewer), as PNG
/// bytes: an orthographic projection fitted to `size` pixels on the longer side, the stone in a
/// warm grey shaded by a light from the viewer's upper left, on white. Screen right is
/// `Z × toward` (X when looking straight up or down), screen up is `toward × right`, so z is up
/// whenever the view is not from straight above or below, and from above +y is up.
///
/// A stone cut away entirely gives a blank picture. The result depends only on the stone and
/// the arguments: the same stone gives the same bytes.
pub fn shaded_png(stone: &Stone, toward: DVec3, size: u32) -> Result<Vec<u8>, Diagnostic> {
    let view = View::new(stone, toward, size)?;
    let mut raster = Raster::new(view.width, view.height);
    if view.scale > 0.0 {
        draw(stone, &view, &mut raster);
    }
    raster.encode()
}

/// The size and direction checks, the sampling and the fit of the picture.
struct View {
    /// Screen right, up and towards the viewer, in space.
    right: DVec3,
    up: DVec3,
    toward: DVec3,
    /// The sampled column indices across and along the grid.
    xs: Vec<usize>,
    ys: Vec<usize>,
    /// The stock's bottom, as a column z.
    bottom: f64,
    /// Pixels per millimetre (0 when there is nothing to draw).
    scale: f64,
    /// Screen coordinates (mm) of the picture's upper left corner, margin included.
    left: f64,
    top: f64,
    width: usize,
    height: usize,
}

/// How deep the view draws the stone below its top: a curved stone's development models only a
/// shell, but the stone behind it is solid down to where its normals meet (a column's axis, a
/// dome's centre), so it is drawn that deep — a column engaged in a wall is a solid column cut
/// by the wall, not a slit tube. A flat stone is its stock.
fn drawn_depth(stone: &Stone) -> f64 {
    match &stone.development {
        Some(d) if d.max_thickness().is_finite() => d.max_thickness(),
        _ => stone.stock.thickness(),
    }
}

impl View {
    fn new(stone: &Stone, toward: DVec3, size: u32) -> Result<View, Diagnostic> {
        if size == 0 || size > MAX_SIDE {
            return Err(Diagnostic::error(
                "mgr::render::size",
                format!("cannot make a picture of {size} pixels a side"),
            )
            .with_help(format!(
                "choose a size between 1 and {MAX_SIDE} pixels for the longer side"
            )));
        }
        let toward = toward.normalize_or_zero();
        if toward == DVec3::ZERO || !toward.is_finite() {
            return Err(Diagnostic::error(
                "mgr::render::direction",
                "the view needs a direction to look from, not a zero or infinite vector",
            )
            .with_help("give the direction from the stone towards the viewer, e.g. (0, -1, 1)"));
        }
        let right = DVec3::Z.cross(toward).try_normalize().unwrap_or(DVec3::X);
        let up = toward.cross(right);
        let g = stone.grid;
        let n = g.nx.max(g.ny);
        // Samples about a pixel apart or more: a finer mesh only costs time.
        let step = n.div_ceil(size as usize).max(1);
        let mut view = View {
            right,
            up,
            toward,
            xs: samples(g.nx, step),
            ys: samples(g.ny, step),
            bottom: -drawn_depth(stone),
            scale: 0.0,
            left: 0.0,
            top: 0.0,
            width: size as usize,
            height: size as usize,
        };
        // The screen bounds of every point the mesh can use.
        let mut lo = DVec2::INFINITY;
        let mut hi = DVec2::NEG_INFINITY;
        for &iy in &view.ys {
            for &ix in &view.xs {
                if let Some((top, bottom)) = view.column(stone, ix, iy) {
                    for p in [top, bottom] {
                        let s = DVec2::new(p.x, p.y);
                        lo = lo.min(s);
                        hi = hi.max(s);
                    }
                }
            }
        }
        let extent = hi - lo;
        let longest = extent.x.max(extent.y);
        if !(longest.is_finite() && longest > 0.0) {
            return Ok(view);
        }
        let side = size as f64;
        let margin = (side * MARGIN).round();
        let inner = if side - 2.0 * margin >= 1.0 {
            side - 2.0 * margin
        } else {
            side
        };
        let margin = 0.5 * (side - inner);
        view.scale = inner / longest;
        let pixels =
            |e: f64| ((e * view.scale + 2.0 * margin).round() as usize).clamp(1, size as usize);
        view.width = pixels(extent.x);
        view.height = pixels(extent.y);
        // Centre the stone in the picture.
        view.left = 0.5 * (lo.x + hi.x) - 0.5 * view.width as f64 / view.scale;
        view.top = 0.5 * (lo.y + hi.y) + 0.5 * view.height as f64 / view.scale;
        Ok(view)
    }

    /// Column (ix, iy)'s top and the stock's bottom below it, in the view's frame (right, up,
    /// towards the viewer, in mm); `None` when it is cut through or either is not finite.
    fn column(&self, stone: &Stone, ix: usize, iy: usize) -> Option<(DVec3, DVec3)> {
        let z = stone.top_z(ix, iy)? as f64;
        let c = stone.grid.center(ix, iy);
        let top = self.frame(stone.to_space(c.extend(z)));
        let bottom = self.frame(stone.to_space(c.extend(self.bottom)));
        (top.is_finite() && bottom.is_finite()).then_some((top, bottom))
    }

    fn frame(&self, p: DVec3) -> DVec3 {
        DVec3::new(p.dot(self.right), p.dot(self.up), p.dot(self.toward))
    }

    /// A point of the view's frame in pixels: x right, y down from the top row, depth kept.
    fn pixel(&self, p: DVec3) -> DVec3 {
        DVec3::new(
            (p.x - self.left) * self.scale,
            (self.top - p.y) * self.scale,
            p.z,
        )
    }
}

/// Every `step`-th index of `0..n`, and the last.
fn samples(n: usize, step: usize) -> Vec<usize> {
    let mut v: Vec<usize> = (0..n).step_by(step).collect();
    if n > 0 && v.last() != Some(&(n - 1)) {
        v.push(n - 1);
    }
    v
}

/// Draw the stone's mesh a row of cells at a time, keeping two rows of samples.
fn draw(stone: &Stone, view: &View, raster: &mut Raster) {
    let row = |iy: usize| -> Vec<Option<(DVec3, DVec3)>> {
        view.xs
            .iter()
            .map(|&ix| view.column(stone, ix, iy))
            .collect()
    };
    let cells = view.xs.len().saturating_sub(1);
    // Which cells of the row below were drawn (none below the first).
    let mut below = vec![false; cells];
    let Some(&first) = view.ys.first() else {
        return;
    };
    let mut lower = row(first);
    for &iy in view.ys.iter().skip(1) {
        let upper = row(iy);
        let corners = |i: usize| Some([lower[i]?, lower[i + 1]?, upper[i + 1]?, upper[i]?]);
        let mut drawn = vec![false; cells];
        for (i, d) in drawn.iter_mut().enumerate() {
            let Some(c) = corners(i) else {
                continue;
            };
            *d = true;
            let [a, b, p, q] = c.map(|c| c.0);
            raster.triangle(view, a, b, p, None);
            raster.triangle(view, a, p, q, None);
            // The bottom faces away from the top: seen only from behind the stone.
            let out: DVec3 = c.iter().map(|(t, b)| *b - *t).sum();
            let [a, b, p, q] = c.map(|c| c.1);
            raster.triangle(view, a, b, p, Some(out));
            raster.triangle(view, a, p, q, Some(out));
        }
        // Walls along the row of samples below these cells, where drawn meets undrawn.
        for i in 0..cells {
            if drawn[i] != below[i] {
                raster.wall(view, lower[i], lower[i + 1]);
            }
        }
        // Walls between the cells of this row.
        for i in 0..=cells {
            let left = i > 0 && drawn[i - 1];
            let here = i < cells && drawn[i];
            if left != here {
                raster.wall(view, lower[i], upper[i]);
            }
        }
        below = drawn;
        lower = upper;
    }
    for i in 0..cells {
        if below[i] {
            raster.wall(view, lower[i], lower[i + 1]);
        }
    }
}

/// A picture being drawn: the nearest depth and the light of each pixel.
struct Raster {
    width: usize,
    height: usize,
    /// The light's direction in the view's frame.
    sun: DVec3,
    /// Towards the viewer: larger is nearer. `-∞` where nothing is drawn.
    depth: Vec<f32>,
    /// The light (0 to 1) of what is drawn; negative for the background.
    light: Vec<f32>,
}

impl Raster {
    fn new(width: usize, height: usize) -> Raster {
        Raster {
            width,
            height,
            sun: LIGHT.normalize(),
            depth: vec![f32::NEG_INFINITY; width * height],
            light: vec![-1.0; width * height],
        }
    }

    /// The wall from the tops of two neighbouring samples down to the bottom below them.
    fn wall(&mut self, view: &View, p: Option<(DVec3, DVec3)>, q: Option<(DVec3, DVec3)>) {
        if let (Some((pt, pb)), Some((qt, qb))) = (p, q) {
            self.triangle(view, pt, qt, qb, None);
            self.triangle(view, pt, qb, pb, None);
        }
    }

    /// Draw a triangle given in the view's frame, lit on the side the viewer sees. With
    /// `outward`, the direction out of the stone there, a triangle facing away from the viewer
    /// is left out.
    fn triangle(&mut self, view: &View, a: DVec3, b: DVec3, c: DVec3, outward: Option<DVec3>) {
        let n = (b - a).cross(c - a);
        if outward.is_some_and(|out| n.dot(out) * n.z <= 0.0) {
            return;
        }
        let n = if n.z < 0.0 { -n } else { n }.normalize_or_zero();
        let lit = AMBIENT + (1.0 - AMBIENT) * n.dot(self.sun).max(0.0);
        self.fill(view.pixel(a), view.pixel(b), view.pixel(c), lit as f32);
    }

    fn fill(&mut self, a: DVec3, b: DVec3, c: DVec3, lit: f32) {
        if !(a.is_finite() && b.is_finite() && c.is_finite()) {
            return;
        }
        let edges = [Edge::new(b, c), Edge::new(c, a), Edge::new(a, b)];
        let area = edges[0].at(a.x, a.y);
        if !area.is_finite() || area.abs() <= 1e-12 {
            return;
        }
        // Inside where every edge function is ≥ 0 after orienting the triangle: a pixel
        // centre on an edge two triangles share is in both, so they leave no crack.
        let sign = area.signum();
        let (w, h) = (self.width as f64, self.height as f64);
        let x0 = (a.x.min(b.x).min(c.x) - 0.5).ceil().max(0.0);
        let x1 = (a.x.max(b.x).max(c.x) - 0.5).floor().min(w - 1.0);
        let y0 = (a.y.min(b.y).min(c.y) - 0.5).ceil().max(0.0);
        let y1 = (a.y.max(b.y).max(c.y) - 0.5).floor().min(h - 1.0);
        if x0 > x1 || y0 > y1 {
            return;
        }
        let (x0, x1, y0, y1) = (x0 as usize, x1 as usize, y0 as usize, y1 as usize);
        let inv = 1.0 / area.abs();
        for py in y0..=y1 {
            let y = py as f64 + 0.5;
            let row = py * self.width;
            for px in x0..=x1 {
                let x = px as f64 + 0.5;
                let e = edges.map(|e| sign * e.at(x, y));
                if e[0] < 0.0 || e[1] < 0.0 || e[2] < 0.0 {
                    continue;
                }
                let d = ((e[0] * a.z + e[1] * b.z + e[2] * c.z) * inv) as f32;
                let k = row + px;
                if d > self.depth[k] {
                    self.depth[k] = d;
                    self.light[k] = lit;
                }
            }
        }
    }

    fn encode(&self) -> Result<Vec<u8>, Diagnostic> {
        let err = |msg: String| Diagnostic::error("mgr::render::size", msg);
        let mut pixmap = Pixmap::new(self.width as u32, self.height as u32).ok_or_else(|| {
            err(format!(
                "cannot make a picture of {} × {} pixels",
                self.width, self.height
            ))
        })?;
        for (px, &l) in pixmap.data_mut().chunks_exact_mut(4).zip(&self.light) {
            let rgb = if l < 0.0 {
                [255, 255, 255]
            } else {
                STONE.map(|c| (c * l).round().clamp(0.0, 255.0) as u8)
            };
            px.copy_from_slice(&[rgb[0], rgb[1], rgb[2], 255]);
        }
        pixmap.encode_png().map_err(|e| {
            Diagnostic::error(
                "mgr::render::png",
                format!("the PNG could not be encoded: {e}"),
            )
        })
    }
}

/// An edge's function, the same on both triangles that share the edge up to its sign: it is
/// evaluated from the edge's lesser end whichever way round the triangle goes.
#[derive(Clone, Copy)]
struct Edge {
    ox: f64,
    oy: f64,
    dx: f64,
    dy: f64,
    sign: f64,
}

impl Edge {
    fn new(p: DVec3, q: DVec3) -> Edge {
        let (o, e, sign) = if (p.x, p.y) <= (q.x, q.y) {
            (p, q, 1.0)
        } else {
            (q, p, -1.0)
        };
        Edge {
            ox: o.x,
            oy: o.y,
            dx: e.x - o.x,
            dy: e.y - o.y,
            sign,
        }
    }

    /// Twice the signed area of the edge and the point (x, y).
    fn at(&self, x: f64, y: f64) -> f64 {
        self.sign * (self.dx * (y - self.oy) - self.dy * (x - self.ox))
    }
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::place::{Hemisphere, Surface};
    use crate::stone::Run;
    use crate::toolpath::ir::Stock;

    fn block(w: f64, d: f64, t: f64, res: f64) -> Stone {
        let stock = Stock::Block {
            width: w,
            depth: d,
            thickness: t,
            material: "limestone".into(),
        };
        Stone::new(&stock, res, 1 << 30).unwrap()
    }

    /// Lower every column whose centre is within `half` of the line y = `y` to `-depth`.
    fn groove_along_x(s: &mut Stone, y: f64, half: f64, depth: f32) {
        for iy in 0..s.grid.ny {
            for ix in 0..s.grid.nx {
                if (s.grid.center(ix, iy).y - y).abs() <= half {
                    let i = s.grid.index(ix, iy);
                    s.cut_from_above(i, -depth);
                }
            }
        }
    }

    fn decode(png: &[u8]) -> Pixmap {
        Pixmap::decode_png(png).unwrap()
    }

    fn rgb(img: &Pixmap, x: u32, y: u32) -> [u8; 3] {
        let p = img.pixel(x, y).unwrap();
        [p.red(), p.green(), p.blue()]
    }

    /// The pixel a point of the stone (in space) lands on.
    fn pixel_of(s: &Stone, toward: DVec3, size: u32, p: DVec3) -> (u32, u32) {
        let v = View::new(s, toward, size).unwrap();
        let q = v.pixel(v.frame(p));
        (q.x as u32, q.y as u32)
    }

    const WHITE: [u8; 3] = [255, 255, 255];

    /// A shade of the stone's colour: not the background, and red ≥ green ≥ blue as in the
    /// warm grey.
    fn is_stone(c: [u8; 3]) -> bool {
        c != WHITE && c[0] >= c[1] && c[1] >= c[2] && c[0] > 40
    }

    #[test]
    fn a_groove_seen_from_above_has_a_dark_wall_away_from_the_light() {
        let mut s = block(40.0, 30.0, 10.0, 0.5);
        groove_along_x(&mut s, 15.0, 2.0, 3.0);
        let png = shaded_png(&s, DVec3::Z, 200).unwrap();
        let img = decode(&png);
        // 39.5 × 29.5 mm between the outer columns' centres, in 188 pixels and a margin.
        assert_eq!(img.width(), 200);
        assert_eq!(img.height(), 152);
        let at = |x: f64, y: f64, z: f64| {
            let (px, py) = pixel_of(&s, DVec3::Z, 200, DVec3::new(x, y, z));
            rgb(&img, px, py)
        };
        let flat = at(20.0, 25.0, 0.0);
        let floor = at(20.0, 15.0, -3.0);
        // The walls span half a millimetre between the last column at the top and the first
        // in the groove: the north one faces south, away from the light from the north-west.
        let north_wall = at(20.0, 17.0, -1.5);
        let south_wall = at(20.0, 13.0, -1.5);
        assert!(is_stone(flat), "{flat:?}");
        assert_eq!(flat, floor);
        assert!(is_stone(north_wall) && is_stone(south_wall));
        assert!(north_wall[0] + 40 < flat[0], "{north_wall:?} vs {flat:?}");
        assert!(
            north_wall[0] + 40 < south_wall[0],
            "{north_wall:?} vs {south_wall:?}"
        );
        // Off the stone: white.
        assert_eq!(rgb(&img, 1, 1), WHITE);
        assert_eq!(rgb(&img, 199, 151), WHITE);
        // The flat top is the stone's colour at one light, exactly.
        let lit = AMBIENT + (1.0 - AMBIENT) * LIGHT.normalize().z;
        assert_eq!(flat, STONE.map(|c| (c * lit as f32).round() as u8));
    }

    #[test]
    fn seen_from_the_front_the_top_is_above_the_front_face_and_there_are_no_cracks() {
        let mut s = block(40.0, 30.0, 10.0, 0.5);
        groove_along_x(&mut s, 15.0, 2.0, 3.0);
        let toward = DVec3::new(0.0, -1.0, 1.0);
        let img = decode(&shaded_png(&s, toward, 300).unwrap());
        let at = |p: DVec3| {
            let (x, y) = pixel_of(&s, toward, 300, p);
            rgb(&img, x, y)
        };
        let top = at(DVec3::new(10.0, 25.0, 0.0));
        let front = at(DVec3::new(10.0, 0.0, -5.0));
        assert!(is_stone(top) && is_stone(front));
        // The front wall is lower in the picture and turned further from the light.
        let (_, y_top) = pixel_of(&s, toward, 300, DVec3::new(10.0, 25.0, 0.0));
        let (_, y_front) = pixel_of(&s, toward, 300, DVec3::new(10.0, 0.0, -5.0));
        assert!(y_front > y_top);
        assert!(front[0] < top[0], "{front:?} vs {top:?}");
        // Inside the stone's outline, no background shows through between triangles.
        let (x0, y0) = pixel_of(&s, toward, 300, DVec3::new(1.0, 29.0, 0.0));
        let (x1, y1) = pixel_of(&s, toward, 300, DVec3::new(39.0, 1.0, -9.0));
        for y in y0..=y1 {
            for x in x0..=x1 {
                assert_ne!(rgb(&img, x, y), WHITE, "a crack at ({x}, {y})");
            }
        }
    }

    #[test]
    fn pixel_centres_on_shared_edges_are_drawn_once_at_least() {
        // Ten columns 1 mm apart from above at 8 pixels a millimetre, the column centres
        // exactly on pixel corners: every cell's diagonal runs through pixel centres.
        let s = block(10.0, 10.0, 2.0, 1.0);
        let v = View::new(&s, DVec3::Z, 76).unwrap();
        assert_eq!(v.scale, 8.0);
        let corner = v.pixel(v.frame(DVec3::new(0.5, 9.5, 0.0)));
        assert_eq!((corner.x, corner.y), (2.0, 2.0));
        let img = decode(&shaded_png(&s, DVec3::Z, 76).unwrap());
        for y in 2..74 {
            for x in 2..74 {
                assert_ne!(rgb(&img, x, y), WHITE, "a crack at ({x}, {y})");
            }
        }
        assert_eq!(rgb(&img, 1, 40), WHITE);
        assert_eq!(rgb(&img, 74, 40), WHITE);
    }

    #[test]
    fn the_same_stone_gives_the_same_bytes() {
        let mut s = block(30.0, 20.0, 5.0, 0.25);
        groove_along_x(&mut s, 8.0, 1.5, 2.0);
        let toward = DVec3::new(-0.3, -1.0, 0.8);
        assert_eq!(
            shaded_png(&s, toward, 240).unwrap(),
            shaded_png(&s, toward, 240).unwrap()
        );
    }

    #[test]
    fn sizes_and_directions_out_of_range_are_diagnostics() {
        let s = block(10.0, 10.0, 2.0, 1.0);
        for size in [0, MAX_SIDE + 1, u32::MAX] {
            let e = shaded_png(&s, DVec3::Z, size).unwrap_err();
            assert_eq!(e.code, "mgr::render::size");
        }
        assert!(shaded_png(&s, DVec3::Z, MAX_SIDE.min(64)).is_ok());
        for toward in [DVec3::ZERO, DVec3::new(f64::NAN, 0.0, 1.0), DVec3::INFINITY] {
            let e = shaded_png(&s, toward, 50).unwrap_err();
            assert_eq!(e.code, "mgr::render::direction");
        }
    }

    #[test]
    fn a_stone_cut_away_is_a_blank_picture_and_bad_points_are_left_out() {
        let mut s = block(10.0, 10.0, 2.0, 1.0);
        for i in 0..s.grid.len() {
            s.cut_from_above(i, 5.0);
            s.cut_from_above(i, -5.0);
        }
        let img = decode(&shaded_png(&s, DVec3::new(1.0, -1.0, 1.0), 64).unwrap());
        assert_eq!((img.width(), img.height()), (64, 64));
        assert!(img
            .pixels()
            .iter()
            .all(|p| p.red() == 255 && p.blue() == 255));

        // A column whose top is infinite is skipped with the cells round it.
        let mut s = block(10.0, 10.0, 2.0, 1.0);
        s.top[s.grid.index(5, 5)] = Run {
            lo: -2.0,
            hi: f32::INFINITY,
        };
        s.top[s.grid.index(2, 2)] = Run {
            lo: f32::NEG_INFINITY,
            hi: -1.0,
        };
        let img = decode(&shaded_png(&s, DVec3::Z, 64).unwrap());
        assert!(is_stone(rgb(&img, 5, 5)));
        // One-column stones and single rows give pictures too.
        let thin = block(1.0, 10.0, 2.0, 1.0);
        for toward in [DVec3::Z, DVec3::X, DVec3::NEG_Z, DVec3::Y] {
            assert!(shaded_png(&thin, toward, 32).is_ok());
        }
    }

    fn dome() -> Stone {
        let surface = Surface::Hemisphere(Hemisphere { radius: 50.0 });
        Stone::developed(Arc::new(surface), 10.0, 0.5, 1 << 30).unwrap()
    }

    #[test]
    fn a_curved_stone_is_drawn_solid_to_where_its_normals_meet() {
        // The dome's shell is 10 mm thick; behind it the stone is solid to the centre.
        assert_eq!(drawn_depth(&dome()), 50.0);
        assert_eq!(drawn_depth(&block(20.0, 10.0, 4.0, 0.5)), 4.0);
    }

    #[test]
    fn a_dome_from_above_is_round() {
        let s = dome();
        let img = decode(&shaded_png(&s, DVec3::Z, 200).unwrap());
        let (w, h) = (img.width(), img.height());
        assert!(w.abs_diff(h) <= 2, "{w} × {h}");
        assert!(is_stone(rgb(&img, w / 2, h / 2)));
        for (x, y) in [(0, 0), (w - 1, 0), (0, h - 1), (w - 1, h - 1)] {
            assert_eq!(rgb(&img, x, y), WHITE);
        }
        // Just inside the rim along the axes and on the diagonals, round rather than square.
        let d = (w as f64 / 2.0 * (1.0 - 2.0 * MARGIN - 0.05)) as u32;
        for (x, y) in [(w / 2 - d, h / 2), (w / 2 + d, h / 2), (w / 2, h / 2 - d)] {
            assert!(is_stone(rgb(&img, x, y)), "({x}, {y})");
        }
        let diag = (d as f64 * 0.8) as u32;
        assert_eq!(rgb(&img, w / 2 - diag, h / 2 - diag), WHITE);
        assert_eq!(rgb(&img, w / 2 + diag, h / 2 + diag), WHITE);
    }
}
