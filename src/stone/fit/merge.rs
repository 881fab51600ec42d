//! Pass 4 of the module notes: runs whose carriers agree, across all loops of one reading,
//! given one common carrier.

use super::*;

/// Union–find over carrier indices.
pub(super) fn find(parent: &mut [usize], mut i: usize) -> usize {
    while parent[i] != i {
        parent[i] = parent[parent[i]];
        i = parent[i];
    }
    i
}

pub(super) fn union(parent: &mut [usize], a: usize, b: usize) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        // The smaller index stays the root, so roots do not depend on the order of unions.
        let (lo, hi) = (ra.min(rb), ra.max(rb));
        parent[hi] = lo;
    }
}

/// One run of one loop, as the merging sees it.
struct Item {
    lp: usize,
    run: usize,
    curve: Curve,
    /// Ends of the fitted run (on its own carrier).
    a: DVec2,
    b: DVec2,
    moments: Moments,
    weight: f64,
}

/// Give runs on one carrier (within `tol`) one common carrier (pass 4); returns the carriers.
pub(super) fn merge_carriers(loops: &mut [Loop], ft: &FitTol) -> Vec<Curve> {
    let items = items_of(loops);
    let mut parent: Vec<usize> = (0..items.len()).collect();
    union_lines(&items, &mut parent, ft);
    union_circles(&items, &mut parent, ft);
    let (carriers, carrier_of_root) = common_carriers(&items, &mut parent);
    for (i, it) in items.iter().enumerate() {
        let r = find(&mut parent, i);
        let k = carrier_of_root[r];
        let run = &mut loops[it.lp].runs[it.run];
        run.carrier = k;
        run.curve = carriers[k];
    }
    for lp in loops.iter_mut() {
        fuse_neighbours(lp);
    }
    carriers
}

/// Every run of every loop with its ends, moments and weight.
fn items_of(loops: &[Loop]) -> Vec<Item> {
    let mut items: Vec<Item> = Vec::new();
    for (li, lp) in loops.iter().enumerate() {
        for (ri, run) in lp.runs.iter().enumerate() {
            let (a, b) = (
                project(&run.curve, lp.pt(run.lo)),
                project(&run.curve, lp.pt(run.hi)),
            );
            let moments = lp.line_moments(run.lo, run.hi, true);
            let weight = match run.curve {
                Curve::Line { .. } => moments.w,
                Curve::Circle { .. } => lp
                    .circle_samples(run.lo, run.hi, true)
                    .iter()
                    .map(|s| s.1)
                    .sum(),
            };
            items.push(Item {
                lp: li,
                run: ri,
                curve: run.curve,
                a,
                b,
                moments,
                weight,
            });
        }
    }
    items
}

/// A cluster of lines while they are joined: its common carrier, the sum of its members'
/// moments, their ends and its first member.
struct LineCluster {
    carrier: Curve,
    moments: Moments,
    ends: Vec<DVec2>,
    first: usize,
}

/// How far the farthest of `ends` lies from a curve.
fn farthest(curve: &Curve, ends: impl IntoIterator<Item = DVec2>) -> f64 {
    ends.into_iter()
        .map(|q| distance(curve, q))
        .fold(0.0, f64::max)
}

/// Direction angle of a line in [0, π), and its bin of [`MERGE_ANGLE`].
fn direction_bin(d: DVec2, bins: usize) -> usize {
    let t = d.y.atan2(d.x).rem_euclid(PI);
    ((t / MERGE_ANGLE) as usize).min(bins - 1)
}

/// Lines joined into clusters, the heaviest first: a line joins the cluster whose direction is
/// within [`MERGE_ANGLE`] of its own and whose common carrier, refitted with it, keeps its ends
/// and the ends of every member within `tol` (of those, the one that keeps them nearest; ties
/// to the earlier cluster); else it founds one. The test is against the cluster as a whole,
/// not pair by pair: two runs far apart along a long groove, each a little tilted, can have
/// carriers that each pass within `tol` of the other's ends although one is on the groove's
/// near wall and one on its far wall, and pairs like that would chain the two walls into one.
fn union_lines(items: &[Item], parent: &mut [usize], ft: &FitTol) {
    let mut order: Vec<usize> = items
        .iter()
        .enumerate()
        .filter(|(_, it)| matches!(it.curve, Curve::Line { .. }))
        .map(|(i, _)| i)
        .collect();
    order.sort_by(|&x, &y| items[y].weight.total_cmp(&items[x].weight).then(x.cmp(&y)));
    let bins = (PI / MERGE_ANGLE).ceil() as usize;
    let mut by_bin: Vec<Vec<usize>> = vec![Vec::new(); bins];
    let mut clusters: Vec<LineCluster> = Vec::new();
    for i in order {
        let it = &items[i];
        let Curve::Line { d, .. } = it.curve else {
            continue;
        };
        let bin = direction_bin(d, bins);
        let mut best: Option<(f64, usize)> = None;
        for b in [bin + bins - 1, bin, bin + 1] {
            for &k in &by_bin[b % bins] {
                let c = &clusters[k];
                let Curve::Line { d: dc, .. } = c.carrier else {
                    continue;
                };
                if dc.perp_dot(d).abs() > MERGE_ANGLE.sin()
                    || farthest(&c.carrier, [it.a, it.b]) > ft.tol
                {
                    continue;
                }
                let mut m = c.moments;
                m.add(&it.moments);
                let Some(joined) = m.line() else {
                    continue;
                };
                let off = farthest(&joined, c.ends.iter().copied().chain([it.a, it.b]));
                if off <= ft.tol && best.is_none_or(|(o, kb)| off < o || (off == o && k < kb)) {
                    best = Some((off, k));
                }
            }
        }
        match best {
            Some((_, k)) => {
                let c = &mut clusters[k];
                c.moments.add(&it.moments);
                if let Some(line) = c.moments.line() {
                    c.carrier = line;
                }
                c.ends.extend([it.a, it.b]);
                union(parent, c.first, i);
            }
            None => {
                by_bin[bin].push(clusters.len());
                clusters.push(LineCluster {
                    carrier: it.curve,
                    moments: it.moments,
                    ends: vec![it.a, it.b],
                    first: i,
                });
            }
        }
    }
}

/// Circles with centres and radii within `tol` joined, found by centre x.
fn union_circles(items: &[Item], parent: &mut [usize], ft: &FitTol) {
    let mut circles: Vec<(f64, usize)> = items
        .iter()
        .enumerate()
        .filter_map(|(i, it)| match it.curve {
            Curve::Circle { c, .. } => Some((c.x, i)),
            _ => None,
        })
        .collect();
    circles.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    for s in 0..circles.len() {
        let (xs, i) = circles[s];
        for &(xt, j) in &circles[s + 1..] {
            if xt - xs > ft.tol {
                break;
            }
            if let (Curve::Circle { c: ci, r: ri }, Curve::Circle { c: cj, r: rj }) =
                (items[i].curve, items[j].curve)
            {
                if (ci - cj).length() <= ft.tol && (ri - rj).abs() <= ft.tol {
                    union(parent, i, j);
                }
            }
        }
    }
}

/// One carrier per root, fitted to all its members (lines from their summed moments, circles
/// as weighted means); with the carrier of each root.
fn common_carriers(items: &[Item], parent: &mut [usize]) -> (Vec<Curve>, Vec<usize>) {
    let mut carrier_of_root = vec![usize::MAX; items.len()];
    let mut carriers: Vec<Curve> = Vec::new();
    let mut members: Vec<Vec<usize>> = Vec::new();
    for (i, item) in items.iter().enumerate() {
        let r = find(parent, i);
        if carrier_of_root[r] == usize::MAX {
            carrier_of_root[r] = carriers.len();
            carriers.push(item.curve);
            members.push(Vec::new());
        }
        members[carrier_of_root[r]].push(i);
    }
    for (k, ms) in members.iter().enumerate() {
        if ms.len() < 2 {
            continue;
        }
        match carriers[k] {
            Curve::Line { .. } => {
                let mut m = Moments::default();
                for &i in ms {
                    m.add(&items[i].moments);
                }
                if let Some(line) = m.line() {
                    carriers[k] = line;
                }
            }
            Curve::Circle { .. } => {
                let (mut w, mut c, mut r) = (0.0, DVec2::ZERO, 0.0);
                for &i in ms {
                    if let Curve::Circle { c: ci, r: ri } = items[i].curve {
                        w += items[i].weight;
                        c += items[i].weight * ci;
                        r += items[i].weight * ri;
                    }
                }
                if w > 0.0 {
                    carriers[k] = Curve::Circle { c: c / w, r: r / w };
                }
            }
        }
    }
    (carriers, carrier_of_root)
}

/// Neighbouring runs of a loop on one carrier made one run (across the start too).
fn fuse_neighbours(lp: &mut Loop) {
    let mut runs: Vec<RunFit> = Vec::with_capacity(lp.runs.len());
    for run in lp.runs.drain(..) {
        match runs.last_mut() {
            Some(last) if last.carrier == run.carrier => last.hi += run.hi - run.lo,
            _ => runs.push(run),
        }
    }
    if runs.len() >= 2 && runs[0].carrier == runs[runs.len() - 1].carrier {
        let first = runs.remove(0);
        let l = runs.len() - 1;
        runs[l].hi += first.hi - first.lo;
    }
    lp.runs = runs;
}
