//! Exports of the carved stone: the STL read back and checked for closure, orientation and
//! volume; the `.npy` header byte for byte; the JSON sidecar; the hillshade decoded.

use std::collections::HashMap;

use glam::DVec2;
use mgr::stone::export::{self, ShadeOptions, StlOptions};
use mgr::stone::Stone;
use mgr::toolpath::ir::Stock;

fn block(w: f64, d: f64, t: f64) -> Stock {
    Stock::Block {
        width: w,
        depth: d,
        thickness: t,
        material: "oak".into(),
    }
}

fn stone(w: f64, d: f64, t: f64, res: f64) -> Stone {
    Stone::new(&block(w, d, t), res, 1 << 30).unwrap()
}

/// Lower every column whose centre is within `width / 2` of the segment to `-depth`.
fn groove(s: &mut Stone, a: (f64, f64), b: (f64, f64), width: f64, depth: f64) {
    let (a, b) = (DVec2::from(a), DVec2::from(b));
    for iy in 0..s.grid.ny {
        for ix in 0..s.grid.nx {
            let p = s.grid.center(ix, iy);
            let ab = b - a;
            let t = ((p - a).dot(ab) / ab.length_squared()).clamp(0.0, 1.0);
            if (a + ab * t - p).length() <= width / 2.0 {
                let i = s.grid.index(ix, iy);
                s.cut_from_above(i, -depth as f32);
            }
        }
    }
}

/// A stone with grooves at two depths, a ball-like dish and a slot cut through.
fn carved() -> Stone {
    let mut s = stone(60.0, 40.0, 10.0, 0.5);
    groove(&mut s, (5.0, 5.0), (55.0, 35.0), 4.0, 2.0);
    groove(&mut s, (5.0, 35.0), (55.0, 5.0), 2.0, 1.0);
    // A spherical dish: every column's own height.
    for iy in 0..s.grid.ny {
        for ix in 0..s.grid.nx {
            let p = s.grid.center(ix, iy) - DVec2::new(15.0, 20.0);
            let r2 = 36.0 - p.length_squared();
            if r2 > 0.0 {
                let i = s.grid.index(ix, iy);
                s.cut_from_above(i, -(r2.sqrt() as f32) * 0.5);
            }
        }
    }
    // A slot through the stone.
    groove(&mut s, (40.0, 10.0), (50.0, 30.0), 3.0, 20.0);
    s
}

struct Stl {
    count: u32,
    tris: Vec<([f32; 3], [[f32; 3]; 3])>,
}

fn read_stl(bytes: &[u8]) -> Stl {
    assert!(bytes.len() >= 84, "no header");
    assert!(
        !bytes.starts_with(b"solid"),
        "binary STL must not start with 'solid'"
    );
    let f = |o: usize| f32::from_le_bytes(bytes[o..o + 4].try_into().unwrap());
    let count = u32::from_le_bytes(bytes[80..84].try_into().unwrap());
    assert_eq!(
        bytes.len(),
        84 + 50 * count as usize,
        "size matches the count"
    );
    let mut tris = Vec::new();
    for k in 0..count as usize {
        let o = 84 + 50 * k;
        let n = [f(o), f(o + 4), f(o + 8)];
        let mut v = [[0.0; 3]; 3];
        for (j, vj) in v.iter_mut().enumerate() {
            for (c, x) in vj.iter_mut().enumerate() {
                *x = f(o + 12 + 12 * j + 4 * c);
            }
        }
        assert_eq!(&bytes[o + 48..o + 50], &[0, 0]);
        tris.push((n, v));
    }
    Stl { count, tris }
}

type Key = [u32; 3];

fn key(v: [f32; 3]) -> Key {
    v.map(f32::to_bits)
}

/// Every directed edge once, its reverse once: closed, manifold, consistently oriented.
fn assert_closed(stl: &Stl) {
    let mut directed: HashMap<(Key, Key), u32> = HashMap::new();
    for (_, v) in &stl.tris {
        let k = v.map(key);
        assert!(
            k[0] != k[1] && k[1] != k[2] && k[0] != k[2],
            "degenerate {v:?}"
        );
        for (a, b) in [(k[0], k[1]), (k[1], k[2]), (k[2], k[0])] {
            *directed.entry((a, b)).or_default() += 1;
        }
    }
    for (&(a, b), &n) in &directed {
        assert_eq!(n, 1, "directed edge {a:?} -> {b:?} used {n} times");
        assert_eq!(
            directed.get(&(b, a)),
            Some(&1),
            "edge {a:?} -> {b:?} has no opposite: the mesh is open"
        );
    }
}

fn signed_volume(stl: &Stl) -> f64 {
    let mut v = 0.0;
    for (_, t) in &stl.tris {
        let p = t.map(|q| glam::DVec3::new(q[0] as f64, q[1] as f64, q[2] as f64));
        v += p[0].dot(p[1].cross(p[2])) / 6.0;
    }
    v
}

fn assert_normals_match_winding(stl: &Stl) {
    for (n, t) in &stl.tris {
        let p = t.map(|q| glam::DVec3::new(q[0] as f64, q[1] as f64, q[2] as f64));
        let w = (p[1] - p[0]).cross(p[2] - p[0]).normalize();
        let n = glam::DVec3::new(n[0] as f64, n[1] as f64, n[2] as f64);
        assert!((n.length() - 1.0).abs() < 1e-5, "unit normal {n}");
        assert!(n.dot(w) > 0.999, "normal {n} against winding {w}");
    }
}

/// Outward, part by part: the top faces up, the bottom down, and a point just outside an
/// axis-aligned wall is in a column cut through or off the stone.
fn assert_outward(s: &Stone) {
    let m = export::mesh(s, &StlOptions::default());
    let bottom = -(s.stock.thickness() as f32);
    for (k, t) in m.triangles.iter().enumerate() {
        let n = export::normal(t);
        let c = [0, 1, 2].map(|i| (t[0][i] + t[1][i] + t[2][i]) as f64 / 3.0);
        if k < m.top {
            assert!(n[2] > 0.0, "top face {t:?} looks down");
        } else if k < m.top + m.walls {
            assert!(n[2].abs() < 1e-6, "wall {t:?} is not vertical");
            if n[0].abs() > 0.999 || n[1].abs() > 0.999 {
                let out = DVec2::new(c[0], c[1])
                    + DVec2::new(n[0] as f64, n[1] as f64) * 0.1 * s.grid.res;
                let (x, y) = ((out - s.grid.origin) / s.grid.res).floor().into();
                let off = x < 0.0 || y < 0.0 || x >= s.grid.nx as f64 || y >= s.grid.ny as f64;
                assert!(
                    off || s.top_z(x as usize, y as usize).is_none(),
                    "wall {t:?} faces solid"
                );
            }
        } else {
            assert!(n[2] < -0.999, "bottom face {t:?} does not look down");
            assert!(t.iter().all(|v| v[2] == bottom));
        }
    }
}

fn check_stl(s: &Stone) -> Stl {
    let bytes = export::stl(s);
    let stl = read_stl(&bytes);
    assert_eq!(stl.count as usize, stl.tris.len());
    assert_closed(&stl);
    assert_normals_match_winding(&stl);
    assert_outward(s);
    stl
}

#[test]
fn a_flat_stone_is_a_box_of_a_dozen_triangles() {
    let s = stone(300.0, 200.0, 18.0, 0.5);
    let stl = check_stl(&s);
    assert!(stl.tris.len() <= 20, "{} triangles", stl.tris.len());
    assert_eq!(stl.tris.len(), 12);
    let v = signed_volume(&stl);
    assert!((v - 300.0 * 200.0 * 18.0).abs() < 1.0, "volume {v}");
}

#[test]
fn a_carved_stone_is_closed_oriented_and_holds_its_volume() {
    let s = carved();
    let stl = check_stl(&s);
    let v = signed_volume(&stl);
    let solid = s.solid_volume();
    assert!(
        (v - solid).abs() / solid < 0.01,
        "mesh {v} vs columns {solid}"
    );
    // The removed volume is the sharper test: within a few per cent.
    let removed_mesh = s.stock_volume() - v;
    let removed = s.removed_volume();
    println!("solid: mesh {v} vs {solid}; removed: mesh {removed_mesh} vs {removed}");
    assert!(
        (removed_mesh - removed).abs() / removed < 0.05,
        "removed: mesh {removed_mesh} vs columns {removed}"
    );
    // Smaller than two triangles per column where most of the stone is flat.
    let columns = s.grid.len();
    assert!(
        stl.tris.len() < columns / 2,
        "{} triangles for {columns} columns",
        stl.tris.len()
    );
}

#[test]
fn the_mesh_passes_through_every_columns_top_within_the_tolerance() {
    let s = carved();
    let m = export::mesh(&s, &StlOptions::default());
    let mut seen = vec![false; s.grid.len()];
    for t in &m.triangles[..m.top] {
        let p = t.map(|q| DVec2::new(q[0] as f64, q[1] as f64));
        let area = (p[1] - p[0]).perp_dot(p[2] - p[0]);
        assert!(area > 0.0, "top triangles face up");
        for iy in 0..s.grid.ny {
            for ix in 0..s.grid.nx {
                let c = s.grid.center(ix, iy);
                let w = [
                    (p[2] - p[1]).perp_dot(c - p[1]) / area,
                    (p[0] - p[2]).perp_dot(c - p[2]) / area,
                    (p[1] - p[0]).perp_dot(c - p[0]) / area,
                ];
                if w.iter().any(|&x| x < -1e-9) {
                    continue;
                }
                let z: f64 = (0..3).map(|k| w[k] * t[k][2] as f64).sum();
                let want = s.top_z(ix, iy).expect("solid under the top") as f64;
                assert!(
                    (z - want).abs() <= 1e-3 + 1e-5,
                    "({ix}, {iy}): {z} vs {want}"
                );
                seen[s.grid.index(ix, iy)] = true;
            }
        }
    }
    for iy in 0..s.grid.ny {
        for ix in 0..s.grid.nx {
            assert_eq!(
                seen[s.grid.index(ix, iy)],
                s.top_z(ix, iy).is_some(),
                "column ({ix}, {iy}) covered exactly when solid"
            );
        }
    }
}

#[test]
fn cuts_through_are_holes_with_walls_and_diagonal_touches_stay_manifold() {
    let mut s = stone(4.0, 4.0, 2.0, 1.0);
    // Two through-holes touching only at a corner, and one at the edge.
    s.cut_from_above(s.grid.index(1, 1), -5.0);
    s.cut_from_above(s.grid.index(2, 2), -5.0);
    s.cut_from_above(s.grid.index(3, 0), -5.0);
    let stl = check_stl(&s);
    let v = signed_volume(&stl);
    // The diagonal pinch cuts a quarter column off each of the two solid columns there.
    let want = s.solid_volume() - 2.0 * 0.25 * 2.0;
    assert!((v - want).abs() < 1e-3, "volume {v}, want {want}");
    // A column cut through at the edge: the outline follows it.
    let mut s = stone(3.0, 3.0, 1.0, 1.0);
    s.cut_from_above(s.grid.index(1, 0), -1.0);
    let stl = check_stl(&s);
    assert!((signed_volume(&stl) - 8.0).abs() < 1e-4);
    // Nothing left: an empty mesh.
    let mut s = stone(2.0, 2.0, 1.0, 1.0);
    for i in 0..4 {
        s.cut_from_above(i, -3.0);
    }
    assert_eq!(read_stl(&export::stl(&s)).count, 0);
}

/// A small generator for random stones, the same on every run.
struct Lcg(u64);

impl Lcg {
    fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 33
    }
}

#[test]
fn random_stones_give_closed_meshes_of_the_right_volume() {
    let mut r = Lcg(7);
    for case in 0..60 {
        let nx = 1 + (r.next() % 9) as usize;
        let ny = 1 + (r.next() % 9) as usize;
        let mut s = stone(nx as f64, ny as f64, 3.0, 1.0);
        let levels = 1 + r.next() % 4;
        for i in 0..s.grid.len() {
            match r.next() % 6 {
                0 => s.cut_from_above(i, -4.0),
                1 | 2 => s.cut_from_above(i, -((r.next() % levels) as f32) * 0.5),
                _ => {}
            }
        }
        let stl = read_stl(&export::stl(&s));
        assert_closed(&stl);
        assert_normals_match_winding(&stl);
        let v = signed_volume(&stl);
        assert!(v >= -1e-6, "case {case}: negative volume {v}");
        // Pinches (a quarter column off two columns each) and the slopes between levels move
        // the volume a little; tiny stones full of pinches are the worst case.
        assert!(
            (v - s.solid_volume()).abs() <= 0.1 * s.stock_volume() + 1e-6,
            "case {case}: {v} vs {}",
            s.solid_volume()
        );
    }
}

#[test]
fn the_stl_is_the_same_on_every_run_and_coarser_tolerances_shrink_it() {
    let s = carved();
    assert_eq!(export::stl(&s), export::stl(&s));
    let fine = export::mesh(&s, &StlOptions::default());
    let coarse = export::mesh(
        &s,
        &StlOptions {
            tolerance: 0.05,
            ..StlOptions::default()
        },
    );
    assert!(coarse.triangles.len() < fine.triangles.len());
    println!(
        "carved {}x{}: {} triangles ({} top, {} walls, {} bottom); at 0.05 mm: {}",
        s.grid.nx,
        s.grid.ny,
        fine.triangles.len(),
        fine.top,
        fine.walls,
        fine.bottom,
        coarse.triangles.len()
    );
}

#[test]
fn the_npy_header_is_numpys_and_the_values_are_the_tops() {
    let mut s = stone(3.0, 2.0, 5.0, 1.0);
    s.cut_from_above(s.grid.index(1, 0), -1.5);
    s.cut_from_above(s.grid.index(2, 1), -9.0);
    let npy = export::npy_height_map(&s);
    let mut want =
        b"\x93NUMPY\x01\x00\x76\x00{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }"
            .to_vec();
    want.resize(127, b' ');
    want.push(b'\n');
    assert_eq!(&npy[..128], &want[..]);
    assert_eq!(npy.len(), 128 + 6 * 4);
    let at = |row: usize, col: usize| {
        let o = 128 + 4 * (row * 3 + col);
        f32::from_le_bytes(npy[o..o + 4].try_into().unwrap())
    };
    assert_eq!(at(0, 0), 0.0);
    assert_eq!(at(0, 1), -1.5);
    assert_eq!(at(1, 2), -5.0, "cut through: the bottom");
}

#[test]
fn the_sidecar_says_what_the_numbers_mean() {
    let mut s = stone(3.0, 2.0, 5.0, 0.5);
    s.cut_from_above(0, -1.25);
    insta::assert_snapshot!(export::height_map_json(&s));
}

#[test]
fn the_hillshade_decodes_at_the_grids_size_and_shows_the_carving() {
    let mut s = stone(40.0, 30.0, 10.0, 0.5);
    groove(&mut s, (5.0, 15.0), (35.0, 15.0), 4.0, 3.0);
    let png = export::hillshade_png(&s, &ShadeOptions::default()).unwrap();
    assert_eq!(
        png,
        export::hillshade_png(&s, &ShadeOptions::default()).unwrap()
    );
    let img = tiny_skia::Pixmap::decode_png(&png).unwrap();
    assert_eq!((img.width(), img.height()), (80, 60));
    let px = |x: u32, y: u32| {
        let p = img.pixel(x, y).unwrap();
        (p.red(), p.green(), p.blue())
    };
    // The groove's walls (y = 13 and 17 mm, rows from the top of the image) differ from the
    // untouched corner; the stone is grey.
    let corner = px(2, 2);
    assert!(corner.0 > 100 && corner.0.abs_diff(corner.2) < 40);
    let wall = px(40, 60 - 1 - 26);
    let other_wall = px(40, 60 - 1 - 33);
    assert_ne!(wall, corner);
    assert_ne!(other_wall, corner);
    // Light from the north-west: the groove's south wall faces north and is lit, its north
    // wall faces south and is darker.
    assert!(wall.0 > other_wall.0, "{wall:?} vs {other_wall:?}");

    // Scaled down by averaging, with contours.
    let opts = ShadeOptions {
        max_pixels: 32,
        contour_interval: Some(1.0),
    };
    let small = tiny_skia::Pixmap::decode_png(&export::hillshade_png(&s, &opts).unwrap()).unwrap();
    assert_eq!((small.width(), small.height()), (27, 20));
    assert!(export::hillshade_png(
        &s,
        &ShadeOptions {
            max_pixels: 0,
            contour_interval: None
        }
    )
    .is_err());
    let bad = export::hillshade_png(
        &s,
        &ShadeOptions {
            max_pixels: 10,
            contour_interval: Some(f64::NAN),
        },
    )
    .unwrap_err();
    assert_eq!(bad.code, "mgr::stone::png");
}

/// Triangles through the STL writer and back, for the checks above.
fn stl_of(tris: &[export::Triangle]) -> Stl {
    read_stl(&export::stl_bytes(tris, "test"))
}

fn longest_edge(tris: &[export::Triangle]) -> f64 {
    let d = |a: [f32; 3], b: [f32; 3]| -> f64 {
        (0..3)
            .map(|i| (b[i] as f64 - a[i] as f64).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    tris.iter()
        .flat_map(|t| [d(t[0], t[1]), d(t[1], t[2]), d(t[2], t[0])])
        .fold(0.0, f64::max)
}

#[test]
fn refining_keeps_the_mesh_closed_and_its_volume_and_shortens_every_edge() {
    let s = carved();
    let coarse = export::mesh(&s, &StlOptions::default()).triangles;
    let v0 = signed_volume(&stl_of(&coarse));
    for max_edge in [5.0, 2.0, 0.7] {
        let fine = export::refine(&coarse, max_edge);
        let stl = stl_of(&fine);
        assert_closed(&stl);
        let v = signed_volume(&stl);
        let longest = longest_edge(&fine);
        println!(
            "max edge {max_edge} mm: {} -> {} triangles, longest edge {longest:.4} mm, volume {v0:.4} mm³ moved by {:.1e}",
            coarse.len(),
            fine.len(),
            v - v0
        );
        assert!(longest <= max_edge, "edge {longest} over {max_edge}");
        // Midpoints are rounded to f32 once: the volume moves by rounding only.
        assert!((v - v0).abs() <= 1e-6 * v0, "volume {v0} -> {v}");
    }
}

#[test]
fn refining_random_stones_keeps_them_closed() {
    let mut r = Lcg(11);
    for case in 0..40 {
        let nx = 1 + (r.next() % 7) as usize;
        let ny = 1 + (r.next() % 7) as usize;
        let mut s = stone(nx as f64, ny as f64, 2.0, 1.0);
        for i in 0..s.grid.len() {
            match r.next() % 5 {
                0 => s.cut_from_above(i, -4.0),
                1 => s.cut_from_above(i, -((r.next() % 3) as f32) * 0.5),
                _ => {}
            }
        }
        let coarse = export::mesh(&s, &StlOptions::default()).triangles;
        let max_edge = [0.3, 0.5, 1.1][case % 3];
        let fine = export::refine(&coarse, max_edge);
        let stl = stl_of(&fine);
        assert_closed(&stl);
        assert!(longest_edge(&fine) <= max_edge, "case {case}");
        let (v0, v) = (signed_volume(&stl_of(&coarse)), signed_volume(&stl));
        assert!(
            (v - v0).abs() <= 1e-5 * v0.max(1.0),
            "case {case}: {v0} -> {v}"
        );
    }
}

#[test]
fn refining_stops_at_the_cap_and_skips_what_it_cannot_use() {
    let s = carved();
    let coarse = export::mesh(&s, &StlOptions::default()).triangles;
    // The cap stops between rounds: fewer triangles, still closed.
    let capped = export::refine_capped(&coarse, 0.1, 4 * coarse.len());
    assert!(capped.len() <= 4 * coarse.len() && capped.len() > coarse.len());
    assert_closed(&stl_of(&capped));
    // Limits that are not lengths leave the mesh alone.
    for bad in [f64::NAN, 0.0, -1.0] {
        assert_eq!(export::refine(&coarse, bad), coarse);
    }
    assert_eq!(export::refine(&coarse, f64::INFINITY), coarse);
    // Non-finite and collapsed triangles are dropped, never a panic.
    let a = [0.0, 0.0, 0.0];
    let b = [10.0, 0.0, 0.0];
    let c = [0.0, 10.0, 0.0];
    let bad = vec![[a, b, [f32::NAN, 0.0, 0.0]], [a, a, b], [a, b, c]];
    let out = export::refine(&bad, 1.0);
    assert!(out.iter().flatten().flatten().all(|x| x.is_finite()));
    let area: f64 = out
        .iter()
        .map(|t| {
            let (u, v) = (
                DVec2::new((t[1][0] - t[0][0]) as f64, (t[1][1] - t[0][1]) as f64),
                DVec2::new((t[2][0] - t[0][0]) as f64, (t[2][1] - t[0][1]) as f64),
            );
            u.perp_dot(v) / 2.0
        })
        .sum();
    assert!((area - 50.0).abs() < 1e-9, "area {area}");
    assert!(longest_edge(&out) <= 1.0);
}

/// The development of a column of radius `r`: x round it, y along it, z outward from the surface.
fn cylinder(r: f64) -> impl Fn(glam::DVec3) -> glam::DVec3 {
    move |p| {
        let (s, c) = (p.x / r).sin_cos();
        glam::DVec3::new((r + p.z) * s, -(r + p.z) * c, p.y)
    }
}

fn radius(v: [f32; 3]) -> f64 {
    (v[0] as f64).hypot(v[1] as f64)
}

#[test]
fn a_flat_stone_on_a_column_approaches_the_shell_sectors_volume() {
    let (w, d, t, r) = (60.0, 40.0, 10.0, 50.0);
    let s = stone(w, d, t, 1.0);
    // ∫ over the strip of (R + z) dz, the angle being x / R.
    let exact = w / r * d * (r * t - t * t / 2.0);
    let map = cylinder(r);
    let mut last = f64::INFINITY;
    for max_edge in [8.0, 4.0, 2.0, 1.0, 0.5] {
        let m = export::mapped_mesh(&s, &StlOptions::default(), max_edge, &map);
        let stl = stl_of(&m.triangles);
        assert_closed(&stl);
        let v = signed_volume(&stl);
        let err = (v - exact) / exact;
        println!(
            "max edge {max_edge} mm: {} triangles, volume {v:.3} vs {exact:.3} mm³ ({err:+.2e})",
            m.triangles.len()
        );
        // Inscribed in the outer surface (volume lost) and in the inner one (volume gained, less):
        // a little under, by O(e²): measured 0.073 e² / R² at every step.
        assert!(err < 0.0 && err.abs() < 0.1 * max_edge * max_edge / (r * r));
        assert!(err.abs() < last / 3.0);
        last = err.abs();
    }
}

#[test]
fn a_flat_stone_on_a_column_keeps_its_top_within_the_chord_error() {
    let (r, max_edge) = (50.0, 2.0);
    let s = stone(60.0, 40.0, 10.0, 1.0);
    let m = export::mapped_mesh(&s, &StlOptions::default(), max_edge, &cylinder(r));
    let sagitta = r - (r * r - (max_edge / 2.0).powi(2)).sqrt();
    let (mut worst_vertex, mut worst_inside) = (0.0f64, 0.0f64);
    for t in &m.triangles[..m.top] {
        for v in t {
            worst_vertex = worst_vertex.max((radius(*v) - r).abs());
        }
        // Edge midpoints and the centroid: where a flat triangle is furthest inside.
        let mid = |a: [f32; 3], b: [f32; 3]| [0, 1, 2].map(|i| (a[i] + b[i]) / 2.0);
        let centroid = [0, 1, 2].map(|i| (t[0][i] + t[1][i] + t[2][i]) / 3.0);
        for p in [mid(t[0], t[1]), mid(t[1], t[2]), mid(t[2], t[0]), centroid] {
            let dr = radius(p) - r;
            assert!(dr <= 1e-4, "{p:?} outside the column by {dr}");
            worst_inside = worst_inside.max(-dr);
        }
    }
    println!(
        "top at {max_edge} mm edges: vertices off the column by {worst_vertex:.1e} mm, faces inside by up to {worst_inside:.5} mm (chord error {sagitta:.5} mm)"
    );
    assert!(
        worst_vertex < 1e-4,
        "vertex off the column by {worst_vertex}"
    );
    assert!(
        worst_inside <= sagitta + 1e-4,
        "{worst_inside} vs {sagitta}"
    );
    // The bottom sits on the column's inner radius.
    for t in &m.triangles[m.top + m.walls..] {
        assert!(t.iter().all(|v| (radius(*v) - (r - 10.0)).abs() < 1e-4));
    }
}

#[test]
fn a_map_that_mirrors_is_turned_back_to_face_outward() {
    let s = carved();
    let r = 30.0;
    let straight = cylinder(r);
    let mirrored = move |p: glam::DVec3| straight(p) * glam::DVec3::new(1.0, 1.0, -1.0);
    let m = export::mapped_mesh(&s, &StlOptions::default(), 2.0, &cylinder(r));
    let n = export::mapped_mesh(&s, &StlOptions::default(), 2.0, &mirrored);
    let (a, b) = (stl_of(&m.triangles), stl_of(&n.triangles));
    assert_closed(&a);
    assert_closed(&b);
    let (va, vb) = (signed_volume(&a), signed_volume(&b));
    assert!(va > 0.0 && (va - vb).abs() < 1e-6 * va, "{va} vs {vb}");
    // A carved stone: every column's solid weighed by (R + z) / R, against the mesh.
    let mut want = 0.0;
    for iy in 0..s.grid.ny {
        for ix in 0..s.grid.nx {
            for run in s.runs(ix, iy) {
                let (lo, hi) = (run.lo as f64, run.hi as f64);
                want += s.grid.cell_area() * ((hi - lo) + (hi * hi - lo * lo) / (2.0 * r));
            }
        }
    }
    println!("carved on a column of {r} mm: mesh {va:.2} vs columns {want:.2} mm³");
    assert!((va - want).abs() / want < 0.01, "{va} vs {want}");
}

#[test]
fn the_mapped_stl_is_the_same_on_every_run_and_says_it_is_mapped() {
    let s = carved();
    let map = cylinder(40.0);
    let opts = StlOptions::default();
    let bytes = export::stl_mapped_within(&s, &opts, 0.01, &map);
    assert_eq!(bytes, export::stl_mapped_within(&s, &opts, 0.01, &map));
    assert!(String::from_utf8_lossy(&bytes[..80]).contains("mapped"));
    let stl = read_stl(&bytes);
    assert_closed(&stl);
    assert_normals_match_winding(&stl);
    // Unrefined through the identity it is the flat mesh, triangle for triangle.
    let flat = export::mesh(&s, &opts);
    let same = export::mapped_mesh(&s, &opts, f64::INFINITY, &|p| p);
    assert_eq!(same.triangles, flat.triangles);
    assert_eq!(
        (same.top, same.walls, same.bottom),
        (flat.top, flat.walls, flat.bottom)
    );
}

#[test]
fn refined_where_the_map_bends_the_mesh_stays_within_the_chord_and_flat_parts_stay_coarse() {
    // A carved stone on a column, refined only where an edge would chord more than 0.01 mm
    // from the column, on a lattice a chord wide: closed, every face within 0.01 mm of the
    // column (inside it), and far fewer triangles than refining every edge to that chord.
    let (r, chord): (f64, f64) = (50.0, 0.01);
    let s = carved();
    let lattice = (8.0 * r * chord).sqrt();
    let opts = StlOptions {
        lattice: Some(lattice),
        ..StlOptions::default()
    };
    let map = cylinder(r);
    let m = export::mapped_mesh_within(&s, &opts, chord, &map);
    let stl = stl_of(&m.triangles);
    assert_closed(&stl);
    let mut worst = 0.0f64;
    for t in m.triangles[..m.top].iter() {
        let z = |v: [f32; 3]| radius(v) - r;
        let centroid = [0, 1, 2].map(|i| (t[0][i] + t[1][i] + t[2][i]) / 3.0);
        // How far the face is inside the surface its corners are on.
        let corners = (z(t[0]) + z(t[1]) + z(t[2])) / 3.0;
        worst = worst.max(corners - z(centroid));
    }
    assert!(
        worst <= chord + 1e-4,
        "a face {worst} mm inside its corners"
    );
    let uniform = export::mapped_mesh(&s, &StlOptions::default(), lattice / 4.0, &map);
    println!(
        "refined where it bends: {} triangles (faces within {worst:.4} mm); every edge to {:.2} mm: {}",
        m.triangles.len(),
        lattice / 4.0,
        uniform.triangles.len()
    );
    assert!(m.triangles.len() * 2 < uniform.triangles.len());
}
