//! Which transformations give the same subshape, and the canonical order of matches.
//!
//! `t₁` and `t₂` give the same subshape exactly when `t₁(A)` and `t₂(A)` are one shape, that
//! is when `t₁⁻¹∘t₂` is a symmetry of `A` — with its labels, weights, arcs and free ends,
//! since the symmetries are found by matching `A` in itself. Each verified transformation
//! roots a class; its expansions by the symmetries join it. Roots whose images use the same
//! registration points of the design are then compared geometrically: they are one class when
//! `t₂` agrees with `t₁∘s` for a symmetry `s` on every probe point of `A` (within the
//! tolerance) and in orientation. The registration key only buckets; the decision is the
//! geometry's.
//!
//! Order: classes by the sorted indices of the design's registration points their image uses,
//! then by the smallest frame of their members; members by frame. Registration points are
//! numbered from the positions up to the tolerance, so the order depends on the maximal shape
//! alone, never on how it was built.

use glam::DVec2;

use crate::geom::Similarity;

/// A symmetry `s` of `A` (`s(A) = A`, other than the identity), with the permutation it makes
/// of `A`'s registration points when the lookup finds every image.
#[derive(Debug, Clone)]
pub struct Symmetry {
    pub s: Similarity,
    pub perm: Option<Vec<usize>>,
}

/// An image is a match only when its registration points are this many tolerances apart:
/// nearer, the tolerance cannot tell its parts apart (the lookups and containment checks
/// use 4 `eps` of slack each way).
pub(super) const MIN_IMAGE: f64 = 8.0;

/// The matches of a left side in a design, in canonical order: subshape by subshape, and
/// within each by the design's registration points the frame lands on.
#[derive(Debug, Clone)]
pub struct Matches {
    pub transforms: Vec<Similarity>,
    /// For each transformation, the index of the distinct subshape (image) it gives.
    pub subshape_of: Vec<usize>,
    pub subshapes: usize,
}

impl Matches {
    /// One transformation per distinct subshape: the first of each, in canonical order.
    pub fn first_of_each(&self) -> Vec<Similarity> {
        let mut out = Vec::with_capacity(self.subshapes);
        for (i, t) in self.transforms.iter().enumerate() {
            if i == 0 || self.subshape_of[i] != self.subshape_of[i - 1] {
                out.push(*t);
            }
        }
        out
    }
}

/// What the subshape classes are decided with: the symmetries of `A`, points of `A` whose
/// images fix a transformation, and the design's tolerance.
pub(super) struct ClassRule<'s> {
    pub syms: &'s [Symmetry],
    pub probes: Vec<DVec2>,
    pub eps: f64,
    /// The size of a subshape's class when every member was found by expanding one verified
    /// transformation by the symmetries; such a class is complete and never merged.
    pub full: Option<usize>,
    /// Registration points per root key.
    pub k: usize,
}

/// One transformation found, by the frame it came from (the design's registration points it
/// maps the frame onto, and the orientation or candidate number) and its class's root. The
/// transformation itself is rebuilt from the frame when the matches are listed (see
/// [`Found::transform`]), which keeps an item small.
#[derive(Clone, Copy)]
pub(super) struct Item {
    pub tie: [u32; 3],
    pub root: u32,
}

/// Transformations found so far; per root, the design's registration point each of `A`'s
/// lands on (`u32::MAX` when none), `k` to a root.
#[derive(Default)]
pub(super) struct Found {
    pub items: Vec<Item>,
    ids: Vec<u32>,
    roots: Vec<Similarity>,
}

impl Found {
    pub fn push_root(&mut self, t: Similarity, ids: Vec<u32>) -> u32 {
        self.roots.push(t);
        self.ids.extend(ids);
        (self.roots.len() - 1) as u32
    }

    pub fn root_ids(&self, root: u32) -> &[u32] {
        let k = self.ids.len() / self.roots.len().max(1);
        &self.ids[root as usize * k..(root as usize + 1) * k]
    }

    pub fn root(&self, root: u32) -> &Similarity {
        &self.roots[root as usize]
    }

    /// The parts found in parallel, as one.
    pub fn concat(parts: Vec<Found>, k: usize) -> Found {
        if parts.len() == 1 {
            return parts.into_iter().next().unwrap_or_default();
        }
        let mut out = Found::default();
        for part in parts {
            let offset = out.roots.len() as u32;
            debug_assert_eq!(part.ids.len(), part.roots.len() * k);
            out.roots.extend(part.roots);
            out.ids.extend(part.ids);
            out.items.extend(part.items.into_iter().map(|mut i| {
                i.root += offset;
                i
            }));
        }
        out
    }
}

fn tie_key(tie: [u32; 3]) -> u128 {
    ((tie[0] as u128) << 64) | ((tie[1] as u128) << 32) | tie[2] as u128
}

/// Union–find over the roots.
fn find(parent: &mut [u32], mut i: u32) -> u32 {
    while parent[i as usize] != i {
        let p = parent[parent[i as usize] as usize];
        parent[i as usize] = p;
        i = p;
    }
    i
}

/// Whether `u` is `t∘s` for a symmetry `s` of `A` (or the identity), judged on the probes.
fn same_subshape(t: &Similarity, u: &Similarity, rule: &ClassRule) -> bool {
    let slack = 2.0 * MIN_IMAGE * rule.eps;
    let agrees = |s: Option<&Similarity>| {
        let orient = s.is_some_and(|s| s.is_reflection());
        (t.is_reflection() != orient) == u.is_reflection()
            && rule.probes.iter().all(|&p| {
                let q: DVec2 = s.map_or(p, |s| s.apply(p));
                (t.apply(q) - u.apply(p)).length() <= slack
            })
    };
    agrees(None) || rule.syms.iter().any(|s| agrees(Some(&s.s)))
}

/// The classes and canonical order; `transform` rebuilds an item's transformation.
pub(super) fn order(
    found: Found,
    rule: &ClassRule,
    transform: impl Fn(&Item, &[Similarity]) -> Similarity,
) -> Matches {
    let Found { items, ids, roots } = found;
    let n_roots = roots.len();
    let k = rule.k.max(1);
    // Sorted registration keys and the smallest frame of each root.
    let mut keys = ids;
    if keys.len() != n_roots * k {
        keys = vec![0; n_roots * k];
    }
    for chunk in keys.chunks_mut(k) {
        chunk.sort_unstable();
    }
    let key = |r: usize| &keys[r * k..(r + 1) * k];
    let mut members = vec![0u32; n_roots];
    let mut min_tie = vec![u128::MAX; n_roots];
    for it in &items {
        members[it.root as usize] += 1;
        let m = &mut min_tie[it.root as usize];
        *m = (*m).min(tie_key(it.tie));
    }
    let mut by_key: Vec<u32> = (0..n_roots as u32).collect();
    by_key.sort_unstable_by(|&i, &j| {
        let (i, j) = (i as usize, j as usize);
        key(i).cmp(key(j)).then(min_tie[i].cmp(&min_tie[j]))
    });
    // Roots with one key: merge those that give one subshape.
    let mut parent: Vec<u32> = (0..n_roots as u32).collect();
    let full = |r: usize| rule.full.is_some_and(|f| members[r] as usize >= f);
    let mut s = 0;
    while s < by_key.len() {
        let mut e = s + 1;
        while e < by_key.len() && key(by_key[e] as usize) == key(by_key[s] as usize) {
            e += 1;
        }
        for x in s..e {
            let i = by_key[x];
            for &j in &by_key[s..x] {
                // Two complete classes are two subshapes: a class holds the whole orbit.
                if full(i as usize) && full(j as usize) {
                    continue;
                }
                let (ri, rj) = (find(&mut parent, i), find(&mut parent, j));
                if ri != rj && same_subshape(&roots[rj as usize], &roots[i as usize], rule) {
                    parent[ri as usize] = rj;
                }
            }
        }
        s = e;
    }
    // Classes numbered in the order of their first root (by key, then smallest frame): a
    // merged class's first root has the smallest frame of its key run among its roots.
    let mut class_of_root = vec![u32::MAX; n_roots];
    let mut classes = 0u32;
    for &r in &by_key {
        let top = find(&mut parent, r) as usize;
        if class_of_root[top] == u32::MAX {
            class_of_root[top] = classes;
            classes += 1;
        }
        class_of_root[r as usize] = class_of_root[top];
    }
    // Members grouped by class (a counting sort), each class by frame, repeats dropped.
    let mut start = vec![0usize; classes as usize + 1];
    for it in &items {
        start[class_of_root[it.root as usize] as usize + 1] += 1;
    }
    for c in 0..classes as usize {
        start[c + 1] += start[c];
    }
    let mut grouped: Vec<Item> = vec![
        Item {
            tie: [0; 3],
            root: 0
        };
        items.len()
    ];
    let mut fill = start.clone();
    for it in items {
        let c = class_of_root[it.root as usize] as usize;
        grouped[fill[c]] = it;
        fill[c] += 1;
    }
    let mut transforms = Vec::with_capacity(grouped.len());
    let mut subshape_of = Vec::with_capacity(grouped.len());
    let mut subshapes = 0usize;
    for c in 0..classes as usize {
        let class = &mut grouped[start[c]..start[c + 1]];
        class.sort_unstable_by_key(|it| tie_key(it.tie));
        let before = transforms.len();
        let mut last = None;
        for it in class.iter() {
            if last == Some(it.tie) {
                continue;
            }
            last = Some(it.tie);
            transforms.push(transform(it, &roots));
            subshape_of.push(subshapes);
        }
        if transforms.len() > before {
            subshapes += 1;
        }
    }
    Matches {
        transforms,
        subshape_of,
        subshapes,
    }
}
