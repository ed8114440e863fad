//! The sides of a cut along a whole level set (the refinement's splits):
//! which parts each strand's edges separate, and what leaving a strand
//! uncut joins.
//!
//! A level set parts the two sides of a function by construction, but on a
//! scan it is rarely one clean line: small loops round the noise (islands of
//! a few triangles), loops that run along a stretch of another strand. Cut
//! as they are, they leave slivers no refinement wants. Leaving a strand
//! uncut joins the parts across those of its edges no other cut strand runs
//! along; [`Sides::absorb_small`] does that for the smallest group first,
//! choosing the strand that joins it to the fewest large groups.
use std::collections::HashMap;

use super::Piece;
use crate::topology::{find, union};

/// One edge of the cut (a pair of point ids).
struct Edge {
    /// The parts holding both its ends: its two sides.
    sides: Vec<u32>,
    /// The strands that run along it.
    strands: Vec<usize>,
}

/// The parts of a piece cut along strands, grouped as strands are left
/// uncut.
pub struct Sides {
    edges: Vec<Edge>,
    /// Per strand, its edges (indices into `edges`).
    strand_edges: Vec<Vec<usize>>,
    /// Union-find over the parts.
    group: Vec<u32>,
    /// Share of the whole area per part, per group at its root.
    share: Vec<f64>,
    /// Strands still cut.
    kept: Vec<bool>,
}

impl Sides {
    /// `strand_points[k]` are the point ids of strand `k` in order
    /// (`closed[k]`: its last point joins its first), `share[i]` the share of
    /// the whole area of `parts[i]`.
    pub fn new(
        parts: &[Piece],
        strand_points: &[Vec<u32>],
        closed: &[bool],
        share: Vec<f64>,
    ) -> Self {
        let mut part_of: HashMap<u32, Vec<u32>> = strand_points
            .iter()
            .flatten()
            .map(|&q| (q, Vec::new()))
            .collect();
        for (i, q) in parts.iter().enumerate() {
            for pt in &q.point {
                if let Some(at) = part_of.get_mut(pt)
                    && at.last() != Some(&(i as u32))
                {
                    at.push(i as u32);
                }
            }
        }
        let mut index: HashMap<(u32, u32), usize> = HashMap::new();
        let mut edges: Vec<Edge> = Vec::new();
        let mut strand_edges = Vec::with_capacity(strand_points.len());
        for (k, (pts, &closed)) in strand_points.iter().zip(closed).enumerate() {
            let closing = (closed && pts.len() > 2).then(|| [pts[pts.len() - 1], pts[0]]);
            let mut mine = Vec::new();
            for [a, c] in pts.windows(2).map(|w| [w[0], w[1]]).chain(closing) {
                if a == c {
                    continue;
                }
                let e = *index.entry((a.min(c), a.max(c))).or_insert_with(|| {
                    let on_c = &part_of[&c];
                    let sides = part_of[&a]
                        .iter()
                        .filter(|i| on_c.contains(i))
                        .copied()
                        .collect();
                    edges.push(Edge {
                        sides,
                        strands: Vec::new(),
                    });
                    edges.len() - 1
                });
                if !edges[e].strands.contains(&k) {
                    edges[e].strands.push(k);
                }
                mine.push(e);
            }
            strand_edges.push(mine);
        }
        Self {
            edges,
            strand_edges,
            group: (0..parts.len() as u32).collect(),
            share,
            kept: vec![true; strand_points.len()],
        }
    }

    fn root(&mut self, part: u32) -> u32 {
        find(&mut self.group, part)
    }

    /// The groups that leaving strand `k` uncut would join: the sides of
    /// those of its edges no other cut strand runs along.
    fn joins(&mut self, k: usize) -> Vec<u32> {
        let mut roots = Vec::new();
        for i in 0..self.strand_edges[k].len() {
            let e = self.strand_edges[k][i];
            if self.edges[e]
                .strands
                .iter()
                .any(|&o| o != k && self.kept[o])
            {
                continue;
            }
            for j in 0..self.edges[e].sides.len() {
                let r = self.root(self.edges[e].sides[j]);
                roots.push(r);
            }
        }
        roots.sort_unstable();
        roots.dedup();
        roots
    }

    fn leave_uncut(&mut self, k: usize) {
        let roots = self.joins(k);
        self.kept[k] = false;
        for &r in roots.iter().skip(1) {
            let (a, b) = (self.root(roots[0]), self.root(r));
            if a != b {
                let total = self.share[a as usize] + self.share[b as usize];
                union(&mut self.group, a, b);
                let joined = self.root(a);
                self.share[joined as usize] = total;
            }
        }
    }

    /// Leaves strands uncut until every group holds at least `min_share`
    /// of the area: the smallest group first, by the cut strand that joins
    /// it to the fewest groups of at least `min_share`, then to the largest.
    /// `Err(share)` of a group that no strand joins to another.
    pub fn absorb_small(&mut self, min_share: f64) -> Result<(), f64> {
        loop {
            let roots: Vec<u32> = (0..self.group.len() as u32)
                .filter(|&i| self.root(i) == i)
                .collect();
            let Some(small) = roots
                .iter()
                .copied()
                .filter(|&r| self.share[r as usize] < min_share)
                .min_by(|&a, &b| self.share[a as usize].total_cmp(&self.share[b as usize]))
            else {
                return Ok(());
            };
            let mut best: Option<(usize, usize, f64)> = None;
            for k in 0..self.kept.len() {
                if !self.kept[k] {
                    continue;
                }
                let joined = self.joins(k);
                if joined.len() < 2 || !joined.contains(&small) {
                    continue;
                }
                let others = joined
                    .iter()
                    .filter(|&&r| r != small)
                    .map(|&r| self.share[r as usize]);
                let large = others.clone().filter(|&a| a >= min_share).count();
                let widest = others.fold(f64::NEG_INFINITY, f64::max);
                if best.is_none_or(|(_, l, w)| large < l || (large == l && widest > w)) {
                    best = Some((k, large, widest));
                }
            }
            match best {
                Some((k, ..)) => self.leave_uncut(k),
                None => return Err(self.share[small as usize]),
            }
        }
    }

    /// Which strands to cut: those still kept that part two groups (a strand
    /// with one group on every side parts nothing, and is left uncut too).
    pub fn cut(mut self) -> Vec<bool> {
        for k in 0..self.kept.len() {
            if self.kept[k] {
                self.kept[k] = self.joins(k).len() > 1;
            }
        }
        self.kept
    }
}
