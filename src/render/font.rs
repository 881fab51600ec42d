//! A small built-in stroke font, so that PNG pictures can carry label text without a font file.
//!
//! Glyphs are drawn as polylines with a round pen, in the manner of the Hershey simplex fonts:
//! cap height 10 units, x-height 7, descenders to -3, baseline at 0, y up. Each glyph is written
//! in a tiny path language — `Mx,y` moves the pen, `Lx,y` draws a line, and
//! `Acx,cy,r,a0,a1` draws a circular arc about `(cx, cy)` from angle `a0` to `a1` (degrees;
//! counter-clockwise when `a1 > a0`), joined to the pen's current point by a line. Characters
//! without a glyph are drawn as an open box.

use glam::DVec2;

/// Cap height in font units: a text of height `h` is the glyph outlines scaled by `h / CAP_HEIGHT`.
pub const CAP_HEIGHT: f64 = 10.0;

/// Depth of descenders below the baseline, in font units.
pub const DESCENT: f64 = 3.0;

/// Space between glyphs, in font units.
const SPACING: f64 = 2.5;

/// Advance of a space, in font units.
const SPACE: f64 = 5.0;

/// Drawn for characters the font lacks.
const MISSING: &str = "M0,0 L5,0 L5,10 L0,10 L0,0";

/// Arcs are flattened into pieces of at most this many degrees.
const ARC_STEP_DEG: f64 = 12.0;

const GLYPHS: &[(char, &str)] = &[
    ('0', "A3,7,3,0,180 L0,3 A3,3,3,180,360 L6,7"),
    ('1', "M1,8 L3.5,10 L3.5,0"),
    ('2', "A3,7,3,160,-35 L0,0 L6,0"),
    ('3', "A3,7.75,2.25,160,-90 A3,2.75,2.75,90,-160"),
    ('4', "M4.5,0 L4.5,10 L0,3 L6.5,3"),
    ('5', "M5.5,10 L1,10 A3,3.2,3.2,130,-150"),
    ('6', "A3,7,3,45,180 L0,3 A3,3,3,180,540"),
    ('7', "M0,10 L6,10 L2,0"),
    ('8', "A3,7.75,2.25,-90,270 A3,2.75,2.75,90,450"),
    ('9', "A3,7,3,0,360 L6,3 A3,3,3,0,-135"),
    ('A', "M0,0 L3.5,10 L7,0 M1.3,3.7 L5.7,3.7"),
    (
        'B',
        "M0,0 L0,10 L3.8,10 A3.8,7.5,2.5,90,-90 L0,5 M3.8,5 A4,2.5,2.5,90,-90 L0,0",
    ),
    ('C', "A4,6.5,3.5,40,180 L0.5,3.5 A4,3.5,3.5,180,320"),
    (
        'D',
        "M0,0 L0,10 L3,10 A3,6.5,3.5,90,0 L6.5,3.5 A3,3.5,3.5,0,-90 L0,0",
    ),
    ('E', "M6,10 L0,10 L0,0 L6,0 M0,5 L4.5,5"),
    ('F', "M6,10 L0,10 L0,0 M0,5 L4.5,5"),
    (
        'G',
        "A4,6.5,3.5,40,180 L0.5,3.5 A4,3.5,3.5,180,360 L7.5,4.5 L4.5,4.5",
    ),
    ('H', "M0,0 L0,10 M7,0 L7,10 M0,5 L7,5"),
    ('I', "M0,10 L3,10 M1.5,10 L1.5,0 M0,0 L3,0"),
    ('J', "M5,10 L5,2.5 A2.5,2.5,2.5,0,-180"),
    ('K', "M0,0 L0,10 M6.5,10 L0,3.5 M2.2,5.7 L6.5,0"),
    ('L', "M0,10 L0,0 L5.5,0"),
    ('M', "M0,0 L0,10 L4,0 L8,10 L8,0"),
    ('N', "M0,0 L0,10 L7,0 L7,10"),
    ('O', "A4,6.5,3.5,0,180 L0.5,3.5 A4,3.5,3.5,180,360 L7.5,6.5"),
    ('P', "M0,0 L0,10 L4,10 A4,7.5,2.5,90,-90 L0,5"),
    (
        'Q',
        "A4,6.5,3.5,0,180 L0.5,3.5 A4,3.5,3.5,180,360 L7.5,6.5 M4.8,2.2 L7.8,-0.8",
    ),
    ('R', "M0,0 L0,10 L4,10 A4,7.5,2.5,90,-90 L0,5 M3.5,5 L6.5,0"),
    ('S', "A3.5,7.5,2.5,20,270 A3.5,2.5,2.5,90,-160"),
    ('T', "M0,10 L7,10 M3.5,10 L3.5,0"),
    ('U', "M0,10 L0,3.5 A3.5,3.5,3.5,180,360 L7,10"),
    ('V', "M0,10 L3.5,0 L7,10"),
    ('W', "M0,10 L2.5,0 L5,7 L7.5,0 L10,10"),
    ('X', "M0,10 L7,0 M0,0 L7,10"),
    ('Y', "M0,10 L3.5,5 L7,10 M3.5,5 L3.5,0"),
    ('Z', "M0,10 L7,10 L0,0 L7,0"),
    ('a', "M6,7 L6,0 M6,3.5 A3,3.5,3,0,360"),
    ('b', "M0,10 L0,0 M0,3.5 A3,3.5,3,180,540"),
    ('c', "A3.3,3.5,3.3,40,320"),
    ('d', "M6,10 L6,0 M6,3.5 A3,3.5,3,0,360"),
    ('e', "M0.2,3.5 L6.2,3.5 A3.2,3.5,3,0,315"),
    ('f', "A3.2,8.5,1.5,40,180 L1.7,0 M0,7 L4.5,7"),
    (
        'g',
        "M6,7 L6,-0.5 A3.5,-0.5,2.5,0,-160 M6,3.5 A3,3.5,3,0,360",
    ),
    ('h', "M0,10 L0,0 M0,4 A3,4,3,180,0 L6,0"),
    ('i', "M1,7 L1,0 M1,9.5 L1,9.6"),
    ('j', "M3,7 L3,-1 A1.2,-1,1.8,0,-160 M3,9.5 L3,9.6"),
    ('k', "M0,10 L0,0 M5.5,7 L0,2.5 M2,4 L6,0"),
    ('l', "M1,10 L1,0"),
    (
        'm',
        "M0,7 L0,0 M0,4.5 A2.25,4.5,2.25,180,0 L4.5,0 M4.5,4.5 A6.75,4.5,2.25,180,0 L9,0",
    ),
    ('n', "M0,7 L0,0 M0,4 A3,4,3,180,0 L6,0"),
    ('o', "A3.2,3.5,3.2,0,360"),
    ('p', "M0,7 L0,-3 M0,3.5 A3,3.5,3,180,540"),
    ('q', "M6,7 L6,-3 M6,3.5 A3,3.5,3,0,360"),
    ('r', "M0,7 L0,0 M0,3.5 A3.5,3.5,3.5,180,75"),
    ('s', "A3,5.25,1.75,20,270 A3,1.75,1.75,90,-160"),
    ('t', "M1.5,10 L1.5,1.5 A3,1.5,1.5,180,300 M0,7 L4,7"),
    ('u', "M0,7 L0,3 A3,3,3,180,360 M6,7 L6,0"),
    ('v', "M0,7 L3,0 L6,7"),
    ('w', "M0,7 L2,0 L4,5.5 L6,0 L8,7"),
    ('x', "M0,7 L6,0 M0,0 L6,7"),
    ('y', "M0,7 L3,0 M6,7 L2,-3"),
    ('z', "M0,7 L6,7 L0,0 L6,0"),
    ('+', "M3.5,1.5 L3.5,8.5 M0,5 L7,5"),
    ('-', "M0,4 L5,4"),
    ('*', "M3,8 L3,2 M0.4,6.5 L5.6,3.5 M0.4,3.5 L5.6,6.5"),
    ('.', "M0.5,0.5 L0.5,0.6"),
    (',', "M1,0.8 L1,0 L0,-2"),
    ('(', "A6.5,4,6.5,120,240"),
    (')', "A-3,4,6.5,60,-60"),
    ('\'', "M1,10 L1,7"),
    ('"', "M0.5,10 L0.5,7 M2.5,10 L2.5,7"),
    (':', "M0.5,6.5 L0.5,6.6 M0.5,0.5 L0.5,0.6"),
    (';', "M1,6.5 L1,6.6 M1,0.8 L1,0 L0,-2"),
    ('/', "M0,-1 L5,11"),
    ('=', "M0,3 L6,3 M0,6 L6,6"),
    ('_', "M0,-1.5 L7,-1.5"),
    ('!', "M1,10 L1,3 M1,0.5 L1,0.6"),
    ('?', "A3,7.5,2.5,160,-60 L3,4.2 L3,3 M3,0.5 L3,0.6"),
    ('[', "M3,11 L0,11 L0,-1 L3,-1"),
    (']', "M0,11 L3,11 L3,-1 L0,-1"),
    ('<', "M6,8 L0,4 L6,0"),
    ('>', "M0,8 L6,4 L0,0"),
    ('|', "M1,11 L1,-1"),
    ('#', "M2,0 L3,10 M5,0 L6,10 M0,3.5 L7.5,3.5 M0.5,6.5 L8,6.5"),
    ('→', "M0,4 L8,4 M5.5,6.5 L8,4 L5.5,1.5"),
    ('⇒', "M0,5.5 L7,5.5 M0,2.5 L7,2.5 M5,8 L9,4 L5,0"),
];

/// One glyph: its strokes (polylines in font units, origin at the pen position on the baseline)
/// and how far the pen moves after it.
#[derive(Debug, Clone, PartialEq)]
pub struct Glyph {
    pub strokes: Vec<Vec<DVec2>>,
    pub advance: f64,
}

/// The glyph for `c`; a box for characters the font does not have.
fn glyph(c: char) -> Glyph {
    if c == ' ' {
        return Glyph {
            strokes: Vec::new(),
            advance: SPACE,
        };
    }
    let spec = GLYPHS
        .iter()
        .find(|(g, _)| *g == c)
        .map_or(MISSING, |(_, s)| *s);
    let strokes = parse_glyph(spec).unwrap_or_default();
    let (lo, hi) = strokes
        .iter()
        .flatten()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p.x), hi.max(p.x))
        });
    if !lo.is_finite() {
        return Glyph {
            strokes,
            advance: SPACE,
        };
    }
    // Glyphs start at x = 0; any that reach left of it are shifted right.
    let shift = (-lo).max(0.0);
    let strokes = strokes
        .into_iter()
        .map(|s| s.into_iter().map(|p| p + DVec2::new(shift, 0.0)).collect())
        .collect();
    Glyph {
        strokes,
        advance: hi + shift + SPACING,
    }
}

#[cfg(test)]
/// Whether the font has a glyph of its own for `c` (others are drawn as a box).
fn has_glyph(c: char) -> bool {
    c == ' ' || GLYPHS.iter().any(|(g, _)| *g == c)
}

/// The width of `text` set at cap height `height` (without the spacing after the last glyph).
pub fn text_width(text: &str, height: f64) -> f64 {
    let units: f64 = text.chars().map(|c| glyph(c).advance).sum();
    let units = if text.is_empty() {
        0.0
    } else {
        units - SPACING
    };
    units * height / CAP_HEIGHT
}

/// The strokes of `text` with its baseline starting at `origin`, at cap height `height`, y up.
pub fn text_strokes(text: &str, origin: DVec2, height: f64) -> Vec<Vec<DVec2>> {
    let scale = height / CAP_HEIGHT;
    let mut pen = 0.0;
    let mut out = Vec::new();
    for c in text.chars() {
        let g = glyph(c);
        for s in g.strokes {
            out.push(
                s.into_iter()
                    .map(|p| origin + (p + DVec2::new(pen, 0.0)) * scale)
                    .collect(),
            );
        }
        pen += g.advance;
    }
    out
}

/// Parse one glyph description; `None` if it is malformed (a bug in the table, caught by tests).
fn parse_glyph(spec: &str) -> Option<Vec<Vec<DVec2>>> {
    let mut strokes: Vec<Vec<DVec2>> = Vec::new();
    let mut current: Vec<DVec2> = Vec::new();
    for op in spec.split_whitespace() {
        let mut chars = op.chars();
        let cmd = chars.next()?;
        let nums: Vec<f64> = chars
            .as_str()
            .split(',')
            .map(|n| n.parse::<f64>().ok())
            .collect::<Option<_>>()?;
        match (cmd, nums.as_slice()) {
            ('M', [x, y]) => {
                if current.len() > 1 {
                    strokes.push(std::mem::take(&mut current));
                }
                current.clear();
                current.push(DVec2::new(*x, *y));
            }
            ('L', [x, y]) => {
                if current.is_empty() {
                    return None;
                }
                current.push(DVec2::new(*x, *y));
            }
            ('A', [cx, cy, r, a0, a1]) => {
                let steps = ((a1 - a0).abs() / ARC_STEP_DEG).ceil().max(1.0) as usize;
                for i in 0..=steps {
                    let t = (a0 + (a1 - a0) * i as f64 / steps as f64).to_radians();
                    current.push(DVec2::new(cx + r * t.cos(), cy + r * t.sin()));
                }
            }
            _ => return None,
        }
    }
    if current.len() > 1 {
        strokes.push(current);
    }
    Some(strokes)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_glyph_parses_and_stays_in_the_body() {
        for (c, spec) in GLYPHS {
            let strokes = parse_glyph(spec).unwrap_or_else(|| panic!("glyph {c:?} is malformed"));
            assert!(!strokes.is_empty(), "glyph {c:?} draws nothing");
            for p in strokes.iter().flatten() {
                assert!(
                    p.y >= -DESCENT - 1.0 && p.y <= CAP_HEIGHT + 1.0,
                    "glyph {c:?} leaves the body at {p}"
                );
            }
            let g = glyph(*c);
            assert!(g.advance > SPACING, "glyph {c:?} has no width");
            assert!(g.strokes.iter().flatten().all(|p| p.x >= -1e-9));
        }
    }

    #[test]
    fn the_required_characters_are_present() {
        let required = "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz+-x*.,()'";
        for c in required.chars() {
            assert!(has_glyph(c), "missing glyph {c:?}");
        }
    }

    #[test]
    fn unknown_characters_draw_a_box() {
        assert!(!has_glyph('§'));
        assert_eq!(glyph('§').strokes.len(), 1);
        assert_eq!(text_strokes("§", DVec2::ZERO, 10.0).len(), 1);
    }

    #[test]
    fn width_scales_with_height() {
        let w1 = text_width("r1", 1.0);
        let w2 = text_width("r1", 2.0);
        assert!((w2 - 2.0 * w1).abs() < 1e-12);
        assert_eq!(text_width("", 3.0), 0.0);
        // Text is laid out left to right from the origin.
        let strokes = text_strokes("AB", DVec2::new(5.0, 1.0), 2.0);
        let min_x = strokes
            .iter()
            .flatten()
            .map(|p| p.x)
            .fold(f64::MAX, f64::min);
        assert!((min_x - 5.0).abs() < 1e-9);
    }
}
