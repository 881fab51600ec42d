//! Derivation strips and rule diagrams: pictures side by side at one scale, with arrows between.
//!
//! Every panel is drawn with the same [`Metrics`] (from the largest panel) in a cell of the same
//! size (the largest framed panel), centred. A separator is an arrow with its caption above it:
//! a leading `⇒` (or `=>`) gives a double arrow — a derivation step — and a leading `→` (or
//! `->`), or none, a single one, as between the sides of a rule. A panel's title is its caption,
//! centred under it.

use glam::DVec2;

use crate::diag::Diagnostic;
use crate::render::font;
use crate::render::png::{drawing_to_png, PngOptions};
use crate::render::scene::{Anchor, Curve, Drawing, Item, Metrics, Picture, BLACK};
use crate::render::svg::{drawing_to_svg, SvgOptions};

/// Panels side by side; `separators[i]` stands between `panels[i]` and `panels[i + 1]` (missing
/// ones are plain arrows, extra ones are ignored).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Strip {
    pub panels: Vec<Picture>,
    pub separators: Vec<String>,
}

impl Strip {
    pub fn new(panels: Vec<Picture>, separators: Vec<String>) -> Strip {
        Strip { panels, separators }
    }

    /// A rule diagram: `lhs → rhs`, with an optional caption (the rule's name) over the arrow.
    pub fn rule(lhs: Picture, rhs: Picture, name: Option<&str>) -> Strip {
        let sep = match name {
            Some(n) => format!("→ {n}"),
            None => "→".to_string(),
        };
        Strip::new(vec![lhs, rhs], vec![sep])
    }

    /// The sizes all panels share: those of the largest panel.
    pub fn metrics(&self) -> Metrics {
        let extent = self.panels.iter().map(Picture::extent).fold(0.0, f64::max);
        Metrics::for_extent(extent)
    }
}

/// The kind of arrow a separator asks for, and its caption.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(crate) struct Separator {
    pub double: bool,
    pub caption: String,
}

pub(crate) fn parse_separator(s: &str) -> Separator {
    let s = s.trim();
    for (prefix, double) in [("⇒", true), ("=>", true), ("→", false), ("->", false)] {
        if let Some(rest) = s.strip_prefix(prefix) {
            return Separator {
                double,
                caption: rest.trim().to_string(),
            };
        }
    }
    Separator {
        double: false,
        caption: s.to_string(),
    }
}

/// The strip as SVG text.
pub fn strip_to_svg(s: &Strip, opts: &SvgOptions) -> String {
    drawing_to_svg(&layout(s).0, opts)
}

/// The strip as PNG bytes; `opts.size` is the longer side of one panel cell in pixels.
pub fn strip_to_png(s: &Strip, opts: &PngOptions) -> Result<Vec<u8>, Diagnostic> {
    let (d, cell) = layout(s);
    let scale = opts.size as f64 / cell.x.max(cell.y);
    drawing_to_png(&d, scale)
}

/// The strip's display list and the size of one panel cell.
pub(crate) fn layout(s: &Strip) -> (Drawing, DVec2) {
    let m = s.metrics();
    let panels: Vec<Drawing> = s.panels.iter().map(|p| p.to_drawing(&m)).collect();
    let cell = panels
        .iter()
        .map(Drawing::size)
        .fold(DVec2::splat(m.extent * 0.5), DVec2::max);
    let th = m.text_height;
    let has_captions = s.panels.iter().any(|p| p.title.is_some());
    let caption_row = if has_captions { th * 2.5 } else { 0.0 };

    let mut items = Vec::new();
    let mut x = 0.0;
    for (i, (panel, d)) in s.panels.iter().zip(&panels).enumerate() {
        if i > 0 {
            let sep = parse_separator(s.separators.get(i - 1).map_or("→", String::as_str));
            let arrow = cell.x.max(cell.y) * 0.22;
            let width = arrow.max(font::text_width(&sep.caption, th) + 2.0 * th) + 2.0 * m.margin;
            items.push(separator_items(&sep, x, width, cell.y * 0.5, arrow, &m));
            x += width;
        }
        let cell_center = DVec2::new(x + cell.x * 0.5, cell.y * 0.5);
        let by = cell_center - (d.min + d.max) * 0.5;
        let mut group = vec![];
        group.extend(d.items.iter().map(|it| it.translated(by)));
        if let Some(t) = &panel.title {
            group.push(Item::Text {
                at: DVec2::new(cell_center.x, -th * 1.6),
                height: th,
                text: t.clone(),
                color: BLACK,
                anchor: Anchor::Middle,
            });
        }
        items.push(Item::Group {
            attrs: vec![("data-mgr-panel".into(), i.to_string())],
            stroke: None,
            items: group,
        });
        x += cell.x;
    }
    let drawing = Drawing {
        min: DVec2::new(0.0, -caption_row),
        max: DVec2::new(x.max(cell.x), cell.y),
        items,
        title: None,
    };
    (drawing, cell)
}

/// An arrow centred in `[x, x + width]` at height `y`, with its caption above.
fn separator_items(sep: &Separator, x: f64, width: f64, y: f64, len: f64, m: &Metrics) -> Item {
    let th = m.text_height;
    let mid = x + width * 0.5;
    let (a, b) = (
        DVec2::new(mid - len * 0.5, y),
        DVec2::new(mid + len * 0.5, y),
    );
    let head = th * 0.9;
    let lines = if sep.double {
        let gap = th * 0.3;
        // The shafts stop where they meet the head, so the tip stays sharp.
        let stop = b.x - gap * 1.7;
        vec![
            vec![DVec2::new(a.x, y + gap), DVec2::new(stop, y + gap)],
            vec![DVec2::new(a.x, y - gap), DVec2::new(stop, y - gap)],
            vec![
                b + DVec2::new(-head, head * 0.8),
                b,
                b + DVec2::new(-head, -head * 0.8),
            ],
        ]
    } else {
        vec![
            vec![a, b],
            vec![
                b + DVec2::new(-head, head * 0.55),
                b,
                b + DVec2::new(-head, -head * 0.55),
            ],
        ]
    };
    let mut items = vec![Item::Stroke {
        curve: Curve::Polylines(lines),
        width: m.line_width,
        color: BLACK,
        source: None,
        dash: None,
    }];
    if !sep.caption.is_empty() {
        items.push(Item::Text {
            at: DVec2::new(mid, y + th * 1.0),
            height: th,
            text: sep.caption.clone(),
            color: BLACK,
            anchor: Anchor::Middle,
        });
    }
    Item::Group {
        attrs: vec![(
            "data-mgr-separator".into(),
            if sep.double { "double" } else { "single" }.into(),
        )],
        stroke: None,
        items,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::scene::Style;
    use crate::shape::Element;

    #[test]
    fn separators_are_parsed() {
        assert_eq!(
            parse_separator("⇒ r1"),
            Separator {
                double: true,
                caption: "r1".into()
            }
        );
        assert_eq!(
            parse_separator("→"),
            Separator {
                double: false,
                caption: String::new()
            }
        );
        assert_eq!(
            parse_separator("=>"),
            Separator {
                double: true,
                caption: String::new()
            }
        );
        assert_eq!(
            parse_separator("step"),
            Separator {
                double: false,
                caption: "step".into()
            }
        );
    }

    #[test]
    fn all_panels_share_one_cell_and_scale() {
        let small = Picture::new().with_layer(Style::New, vec![Element::circle(DVec2::ZERO, 1.0)]);
        let big = Picture::new().with_layer(Style::New, vec![Element::circle(DVec2::ZERO, 10.0)]);
        let s = Strip::new(vec![small.clone(), big.clone()], vec!["⇒".into()]);
        let (d, cell) = layout(&s);
        // The cell is the big panel's framed size.
        let framed = big.to_drawing(&s.metrics()).size();
        assert!((cell - framed).length() < 1e-9);
        // The small circle keeps its size: radius 1 in a 20-wide panel.
        assert!(d.size().x > 2.0 * cell.x);
        let Item::Group { items, .. } = &d.items[0] else {
            panic!("panel group expected")
        };
        let Item::Group { items: layer, .. } = &items[0] else {
            panic!("layer group expected")
        };
        let Item::Stroke {
            curve: Curve::Circle { radius, center },
            width,
            ..
        } = &layer[0]
        else {
            panic!("circle expected")
        };
        assert_eq!(*radius, 1.0);
        assert!((center.x - cell.x * 0.5).abs() < 1e-9);
        assert_eq!(*width, s.metrics().line_width);
    }

    #[test]
    fn empty_and_short_strips_do_not_fail() {
        let _ = strip_to_svg(&Strip::default(), &SvgOptions::default());
        let p = Picture::new().with_layer(Style::New, vec![Element::circle(DVec2::ZERO, 1.0)]);
        // Fewer separators than gaps: plain arrows.
        let s = Strip::new(vec![p.clone(), p.clone(), p], vec![]);
        let svg = strip_to_svg(&s, &SvgOptions::default());
        assert_eq!(svg.matches("data-mgr-separator=\"single\"").count(), 2);
        assert!(strip_to_png(&s, &PngOptions { size: 100 }).is_ok());
    }
}
