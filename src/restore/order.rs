//! The cut order, from what the surface shows of it. Removing stone is the same in any order:
//! the final surface alone cannot tell which of two crossing cuts came first. What it does show
//! is which groups' grooves meet (where their centre lines cross within the grooves, and how
//! often), whose floor runs through a crossing (the other's floor ends at its walls), and which
//! grooves lie inside another's. From that evidence a partial order is read by the making's
//! convention, and a total order chosen that respects it:
//! - at a crossing, the cut whose floor runs through is taken as first and the one whose floor
//!   ends at its walls as later: the thesis starts with "the engraving of lines in order to
//!   generate the boundaries to be defined as parts at the next phases" (§5.1, Pattern II;
//!   likewise Pattern I's first phase whose "resulting shape defined the boundaries of the next
//!   carving applications"), and in the first workshop (§5.2) "the second operation carved
//!   through the triangular island tops" the first one left;
//! - a group whose grooves all lie inside another's groove is taken as cut after it: "the
//!   roughing ... with a wider tool", then "the finishing ... with the smallest tool possible"
//!   (§5.1); a tool cannot reach into parts narrower than itself (§4.3.4);
//! - groups that never meet are unordered: the order between them is free;
//! - the total order: every edge respected; among the phases free to go next, the one with the
//!   previous phase's tool (fewest tool changes), then the convention (deepest, then widest,
//!   first: the carving parameters of §4.3 taken from the largest cut to the finest), then the
//!   phase's index: deterministic.

use std::fmt::Write;

use glam::DVec2;

use super::grooves::Carrier;
use super::input::HeightMap;
use super::tools::{Piece, ToolFit};
use super::Group;

/// How one pair of groups is ordered, and on what evidence.
#[derive(Debug, Clone, PartialEq)]
pub enum Reading {
    /// Their grooves cross: `first`'s floor runs through at `first_through` crossings, `then`'s
    /// at `then_through`, of `at.len()` (`at`: where the centre lines meet).
    Crossings {
        first: usize,
        then: usize,
        at: Vec<DVec2>,
        first_through: usize,
        then_through: usize,
    },
    /// `inner`'s grooves lie inside `outer`'s.
    Nested { outer: usize, inner: usize },
    /// They meet (`at`), but no floor runs through more often than the other's, or an edge
    /// from them would close a cycle: no order read.
    Undecided { at: Vec<DVec2>, cycle: bool },
    /// They never meet.
    Free,
}

/// The evidence between each pair of groups `(a, b)`, `a < b` by index.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Evidence {
    pub pairs: Vec<(usize, usize, Reading)>,
}

impl Evidence {
    /// The edges (earlier, later) it reads.
    pub fn edges(&self) -> Vec<(usize, usize)> {
        self.pairs
            .iter()
            .filter_map(|(_, _, r)| match *r {
                Reading::Crossings { first, then, .. } => Some((first, then)),
                Reading::Nested { outer, inner } => Some((outer, inner)),
                _ => None,
            })
            .collect()
    }

    /// The same evidence with group indices mapped through `to` (index → new index); pairs
    /// kept with the lower new index first.
    pub fn renumbered(&self, to: &[usize]) -> Evidence {
        let m = |i: usize| to.get(i).copied().unwrap_or(i);
        let mut pairs: Vec<(usize, usize, Reading)> = self
            .pairs
            .iter()
            .map(|(a, b, r)| {
                let r = match r.clone() {
                    Reading::Crossings {
                        first,
                        then,
                        at,
                        first_through,
                        then_through,
                    } => Reading::Crossings {
                        first: m(first),
                        then: m(then),
                        at,
                        first_through,
                        then_through,
                    },
                    Reading::Nested { outer, inner } => Reading::Nested {
                        outer: m(outer),
                        inner: m(inner),
                    },
                    other => other,
                };
                let (a, b) = (m(*a), m(*b));
                (a.min(b), a.max(b), r)
            })
            .collect();
        pairs.sort_by_key(|x| (x.0, x.1));
        Evidence { pairs }
    }
}

/// The grooves a group cut, as centre pieces: its lines, its passes at the distance m on both
/// sides of its paired lines, and its grid's circles.
pub fn grooves_of(g: &Group) -> Vec<Piece> {
    let mut out = g.pieces.clone();
    for p in &g.paired {
        for side in [1.0, -1.0] {
            let carrier = match p.carrier {
                Carrier::Line { p: q, d } => Carrier::Line {
                    p: q + DVec2::new(-d.y, d.x) * (side * g.distance),
                    d,
                },
                Carrier::Circle { c, r } => Carrier::Circle {
                    c,
                    r: r + side * g.distance,
                },
            };
            if let Carrier::Circle { r, .. } = carrier {
                if r <= 0.0 {
                    continue;
                }
            }
            out.push(Piece { carrier, ..*p });
        }
    }
    if let Some(gr) = g.grid {
        out.extend(super::grid_pieces(&gr));
    }
    out
}

/// One group as the order reads it: its level, tool and grooves.
struct Cut {
    depth: f64,
    half: f64,
    grooves: Vec<Piece>,
    tol: f64,
}

/// The evidence between every pair of groups, read on the surface `hm` with noise `noise`.
pub fn evidence(hm: &HeightMap, groups: &[Group], noise: f64) -> Evidence {
    let cuts: Vec<Cut> = groups
        .iter()
        .map(|g| Cut {
            depth: g.depth,
            half: 0.5 * g.tool.width(g.depth),
            grooves: grooves_of(g),
            tol: (0.25f64).max(5.0 * noise).max(0.1 * g.depth),
        })
        .collect();
    let mut pairs = Vec::new();
    for a in 0..cuts.len() {
        for b in a + 1..cuts.len() {
            pairs.push((a, b, read_pair(hm, &cuts, a, b)));
        }
    }
    // Edges kept strongest first; one that would close a cycle becomes undecided.
    let strength = |r: &Reading| match r {
        Reading::Crossings {
            first_through,
            then_through,
            ..
        } => *first_through as f64 - *then_through as f64,
        Reading::Nested { .. } => 0.5,
        _ => -1.0,
    };
    let mut by_strength: Vec<usize> = (0..pairs.len()).collect();
    by_strength.sort_by(|&x, &y| strength(&pairs[y].2).total_cmp(&strength(&pairs[x].2)));
    let mut kept: Vec<(usize, usize)> = Vec::new();
    for k in by_strength {
        let edge = match pairs[k].2 {
            Reading::Crossings { first, then, .. } => (first, then),
            Reading::Nested { outer, inner } => (outer, inner),
            _ => continue,
        };
        if reaches(&kept, edge.1, edge.0) {
            let at = match &pairs[k].2 {
                Reading::Crossings { at, .. } => at.clone(),
                _ => Vec::new(),
            };
            pairs[k].2 = Reading::Undecided { at, cycle: true };
        } else {
            kept.push(edge);
        }
    }
    Evidence { pairs }
}

/// Whether `to` can be reached from `from` along the edges.
fn reaches(edges: &[(usize, usize)], from: usize, to: usize) -> bool {
    let mut seen = vec![from];
    let mut stack = vec![from];
    while let Some(n) = stack.pop() {
        if n == to {
            return true;
        }
        for &(a, b) in edges {
            if a == n && !seen.contains(&b) {
                seen.push(b);
                stack.push(b);
            }
        }
    }
    false
}

fn read_pair(hm: &HeightMap, cuts: &[Cut], a: usize, b: usize) -> Reading {
    let (ca, cb) = (&cuts[a], &cuts[b]);
    let mut at: Vec<DVec2> = Vec::new();
    let (mut a_through, mut b_through) = (0usize, 0usize);
    for pa in &ca.grooves {
        for pb in &cb.grooves {
            let margin = |own: &Cut| own.tol + 2.0 * hm.res;
            for x in meet((pa, cb.half, margin(ca)), (pb, ca.half, margin(cb))) {
                if at.iter().any(|q| (*q - x).length() < hm.res) {
                    continue;
                }
                at.push(x);
                let ta = runs_through(hm, pa, x, cb.half, ca);
                let tb = runs_through(hm, pb, x, ca.half, cb);
                match (ta, tb) {
                    (Some(true), Some(false)) => a_through += 1,
                    (Some(false), Some(true)) => b_through += 1,
                    _ => {}
                }
            }
        }
    }
    at.sort_by(|p, q| p.x.total_cmp(&q.x).then(p.y.total_cmp(&q.y)));
    if !at.is_empty() {
        return if a_through > b_through {
            Reading::Crossings {
                first: a,
                then: b,
                at,
                first_through: a_through,
                then_through: b_through,
            }
        } else if b_through > a_through {
            Reading::Crossings {
                first: b,
                then: a,
                at,
                first_through: b_through,
                then_through: a_through,
            }
        } else {
            Reading::Undecided { at, cycle: false }
        };
    }
    if inside(hm, cb, ca) {
        Reading::Nested { outer: a, inner: b }
    } else if inside(hm, ca, cb) {
        Reading::Nested { outer: b, inner: a }
    } else {
        Reading::Free
    }
}

/// Where two centre pieces meet: their carriers' crossings within each piece's range. Each is
/// given with the other groove's half width and a margin: a groove whose floor ends at the
/// other's wall stops short of the other's centre line by that half width over the sine of the
/// angle they cross at (capped), so its range is stretched by that and the margin.
fn meet(
    (pa, half_b, margin_a): (&Piece, f64, f64),
    (pb, half_a, margin_b): (&Piece, f64, f64),
) -> Vec<DVec2> {
    pa.carrier
        .crossings(&pb.carrier)
        .into_iter()
        .filter(|&x| {
            let sine = pa
                .carrier
                .tangent(x)
                .perp_dot(pb.carrier.tangent(x))
                .abs()
                .max(0.3);
            pa.holds(x, half_b / sine + margin_a) && pb.holds(x, half_a / sine + margin_b)
        })
        .collect()
}

/// Whether the floor of `cut` runs through the crossing at `x` along its piece: the depth along
/// the centre line, over the other groove's width and a column more each side, stays at the
/// cut's level. `None` where the surface there is mostly missing.
fn runs_through(hm: &HeightMap, pc: &Piece, x: DVec2, other_half: f64, cut: &Cut) -> Option<bool> {
    let t0 = pc.carrier.param(x);
    let reach = other_half + hm.res;
    let step = 0.5 * hm.res;
    let n = (reach / step).ceil() as i64;
    let (mut on, mut known) = (0usize, 0usize);
    for k in -n..=n {
        let t = t0 + (k as f64 * step) / pc.carrier.speed();
        let z = hm.z_at(pc.carrier.at(t));
        if !z.is_finite() {
            continue;
        }
        known += 1;
        if (-z - cut.depth).abs() <= cut.tol {
            on += 1;
        }
    }
    if known * 2 < (2 * n + 1) as usize {
        return None;
    }
    Some(on as f64 >= 0.9 * known as f64)
}

/// Whether every groove of `inner` lies inside a groove of `outer`: its centre lines, every
/// millimetre, within `outer`'s half width of one of `outer`'s, where the surface is known.
fn inside(hm: &HeightMap, inner: &Cut, outer: &Cut) -> bool {
    let (mut tested, mut within) = (0usize, 0usize);
    for pc in &inner.grooves {
        let len = (pc.hi - pc.lo) * pc.carrier.speed();
        let count = (len.ceil() as usize).clamp(2, 100_000);
        for j in 0..=count {
            let q = pc
                .carrier
                .at(pc.lo + (pc.hi - pc.lo) * j as f64 / count as f64);
            if !hm.z_at(q).is_finite() {
                continue;
            }
            tested += 1;
            if outer
                .grooves
                .iter()
                .any(|o| o.carrier.distance(q) <= outer.half && o.holds(q, 0.0))
            {
                within += 1;
            }
        }
    }
    tested > 0 && within == tested
}

/// The total order of the groups (their indices, first cut first): the evidence's edges kept,
/// then the fewest tool changes, then the convention (deepest, then widest), then the index.
pub fn order(groups: &[Group], ev: &Evidence, res: f64) -> Vec<usize> {
    let edges = ev.edges();
    let mut rank: Vec<usize> = (0..groups.len()).collect();
    rank.sort_by(|&a, &b| {
        let (ga, gb) = (&groups[a], &groups[b]);
        gb.depth
            .total_cmp(&ga.depth)
            .then(gb.tool.width(gb.depth).total_cmp(&ga.tool.width(ga.depth)))
            .then(a.cmp(&b))
    });
    let mut placed: Vec<usize> = Vec::new();
    while placed.len() < groups.len() {
        let ready: Vec<usize> = rank
            .iter()
            .copied()
            .filter(|i| !placed.contains(i))
            .filter(|&i| edges.iter().all(|&(a, b)| b != i || placed.contains(&a)))
            .collect();
        // The edges are acyclic (`evidence` keeps them so): something is always ready; the
        // fallback keeps the loop total.
        let pool = if ready.is_empty() {
            rank.iter()
                .copied()
                .filter(|i| !placed.contains(i))
                .collect()
        } else {
            ready
        };
        let last = placed.last().map(|&i| groups[i].tool);
        let next = pool
            .iter()
            .copied()
            .find(|&i| last.is_some_and(|t| same_tool(&t, &groups[i].tool, res)))
            .unwrap_or(pool[0]);
        placed.push(next);
    }
    placed
}

/// Whether two fitted tools are one: the same kind, sizes within a column, angles within 2°.
pub fn same_tool(a: &ToolFit, b: &ToolFit, res: f64) -> bool {
    match (*a, *b) {
        (ToolFit::Flat { diameter: x }, ToolFit::Flat { diameter: y }) => (x - y).abs() <= res,
        (ToolFit::Ball { radius: x }, ToolFit::Ball { radius: y }) => (x - y).abs() <= 0.5 * res,
        (ToolFit::V { angle: x }, ToolFit::V { angle: y }) => (x - y).abs().to_degrees() <= 2.0,
        _ => false,
    }
}

fn points(at: &[DVec2]) -> String {
    let shown: Vec<String> = at
        .iter()
        .take(3)
        .map(|p| format!("({:.1}, {:.1})", p.x, p.y))
        .collect();
    let more = if at.len() > 3 { ", …" } else { "" };
    format!("{}{more}", shown.join(", "))
}

/// What one pair's reading says, with phases numbered by `number` (group index → phase).
pub fn describe(r: &Reading, number: impl Fn(usize) -> u32) -> String {
    match r {
        Reading::Crossings {
            first,
            then,
            at,
            first_through,
            then_through,
        } => format!(
            "read from crossings: phase {} before phase {}; they cross at {} place(s), {}; phase {}'s floor runs through {} of them, phase {}'s {}",
            number(*first),
            number(*then),
            at.len(),
            points(at),
            number(*first),
            first_through,
            number(*then),
            then_through
        ),
        Reading::Nested { outer, inner } => format!(
            "read from nesting: phase {} before phase {}; phase {}'s grooves lie inside phase {}'s",
            number(*outer),
            number(*inner),
            number(*inner),
            number(*outer)
        ),
        Reading::Undecided { at, cycle } => format!(
            "free: they cross at {} place(s), {}, but {}",
            at.len(),
            points(at),
            if *cycle {
                "the order read there would close a cycle with stronger evidence"
            } else {
                "neither floor runs through more often than the other"
            }
        ),
        Reading::Free => "free: their grooves never meet".to_string(),
    }
}

/// The report's section on the cut order; `groups` are in their final order (group `i` is
/// phase `groups[i].number`) and `ev` indexes them so.
pub fn report(groups: &[Group], ev: &Evidence, res: f64) -> String {
    let mut s = String::new();
    s.push_str(
        "cut order: removing stone is the same in any order, so the surface cannot tell which of \
         two crossing cuts came first; an order read from crossings takes the cut whose floor \
         runs through as first and the one whose floor ends at its walls as later (the boundaries \
         first, then the detail across what they leave), and grooves inside another's as later; \
         phases that never meet are free, placed by fewest tool changes, then deepest and widest first\n",
    );
    let number = |i: usize| groups.get(i).map_or(0, |g| g.number);
    for (a, b, r) in &ev.pairs {
        let _ = writeln!(
            s,
            "  phases {} and {}: {}",
            number(*a),
            number(*b),
            describe(r, number)
        );
    }
    let changes = groups
        .windows(2)
        .filter(|w| !same_tool(&w[0].tool, &w[1].tool, res))
        .count();
    let _ = writeln!(
        s,
        "  order: {} ({} tool change(s))",
        groups
            .iter()
            .map(|g| g.number.to_string())
            .collect::<Vec<_>>()
            .join(", "),
        changes
    );
    s
}

/// The comment of a phase in the written program: what its place in the order rests on.
pub fn phase_note(groups: &[Group], ev: &Evidence, i: usize) -> String {
    if groups.len() == 1 {
        return "the only phase: no order to read".to_string();
    }
    let number = |k: usize| groups.get(k).map_or(0, |g| g.number);
    let mut after = Vec::new();
    let mut before = Vec::new();
    for (a, b, r) in &ev.pairs {
        if *a != i && *b != i {
            continue;
        }
        let other = if *a == i { *b } else { *a };
        let why = match r {
            Reading::Crossings { first, .. } if *first == i => {
                before.push(format!("phase {} (crosses its walls)", number(other)));
                continue;
            }
            Reading::Crossings { .. } => "its cut crosses the walls of",
            Reading::Nested { outer, .. } if *outer == i => {
                before.push(format!("phase {} (inside its grooves)", number(other)));
                continue;
            }
            Reading::Nested { .. } => "its grooves lie inside",
            _ => continue,
        };
        after.push(format!("{why} phase {}", number(other)));
    }
    if after.is_empty() && before.is_empty() {
        return "order free: it meets no other phase in an order the surface shows".to_string();
    }
    let mut parts = Vec::new();
    if !after.is_empty() {
        parts.push(format!("after: {}", after.join(", ")));
    }
    if !before.is_empty() {
        parts.push(format!("before {}", before.join(", ")));
    }
    format!("order read from crossings: {}", parts.join("; "))
}
