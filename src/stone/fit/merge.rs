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

/// Lines whose ends lie within `tol` of each other's carrier joined, found by direction angle
/// in [0, π) (directions near π meet those near 0).
fn union_lines(items: &[Item], parent: &mut [usize], ft: &FitTol) {
    let mut lines: Vec<(f64, usize)> = items
        .iter()
        .enumerate()
        .filter_map(|(i, it)| match it.curve {
            Curve::Line { d, .. } => Some((d.y.atan2(d.x).rem_euclid(PI), i)),
            _ => None,
        })
        .collect();
    lines.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
    let same_line = |x: &Item, y: &Item| match (x.curve, y.curve) {
        (Curve::Line { d: dx, .. }, Curve::Line { d: dy, .. }) => {
            dx.perp_dot(dy).abs() <= MERGE_ANGLE.sin()
                && distance(&x.curve, y.a) <= ft.tol
                && distance(&x.curve, y.b) <= ft.tol
                && distance(&y.curve, x.a) <= ft.tol
                && distance(&y.curve, x.b) <= ft.tol
        }
        _ => false,
    };
    for s in 0..lines.len() {
        let (ts, i) = lines[s];
        for &(tt, j) in &lines[s + 1..] {
            if tt - ts > MERGE_ANGLE {
                break;
            }
            if same_line(&items[i], &items[j]) {
                union(parent, i, j);
            }
        }
        if ts > PI - MERGE_ANGLE {
            for &(tt, j) in &lines[..s] {
                if tt + PI - ts > MERGE_ANGLE {
                    break;
                }
                if same_line(&items[i], &items[j]) {
                    union(parent, i, j);
                }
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
