//! Feature vertices grouped into clusters, one cutting line each
//! (NOTES.md decision 14: the paper never says how its feature vertices
//! become several lines).
//!
//! Two feature vertices belong to the same cluster when a path of at most
//! `hops` mesh edges joins them, so a feature line broken by a vertex or two
//! that missed a threshold stays one line. Clusters under a minimum size are
//! noise and dropped. The order is the order of cutting: largest first, ties
//! by the smallest vertex index, so it is deterministic.
use std::collections::VecDeque;

use crate::topology::{NONE, Topology, find, union};

/// Clusters of the vertices with `feature[v]`, each sorted ascending,
/// largest cluster first; clusters with fewer than `min_size` vertices are
/// dropped.
pub fn clusters(topo: &Topology, feature: &[bool], hops: usize, min_size: usize) -> Vec<Vec<u32>> {
    let nv = topo.vertex_neighbors.rows().min(feature.len());
    let mut parent: Vec<u32> = (0..nv as u32).collect();
    // Breadth-first ball of radius `hops` around each feature vertex; the
    // stamp array avoids clearing a visited set per search.
    let mut stamp = vec![NONE; nv];
    let mut depth = vec![0usize; nv];
    let mut queue = VecDeque::new();
    for s in (0..nv).filter(|&v| feature[v]) {
        stamp[s] = s as u32;
        depth[s] = 0;
        queue.clear();
        queue.push_back(s as u32);
        while let Some(v) = queue.pop_front() {
            let d = depth[v as usize];
            if feature[v as usize] && v as usize != s {
                union(&mut parent, s as u32, v);
            }
            if d == hops {
                continue;
            }
            for &w in topo.vertex_neighbors.row(v as usize) {
                if stamp[w as usize] != s as u32 {
                    stamp[w as usize] = s as u32;
                    depth[w as usize] = d + 1;
                    queue.push_back(w);
                }
            }
        }
    }
    let mut by_root: Vec<Vec<u32>> = vec![Vec::new(); nv];
    for v in (0..nv).filter(|&v| feature[v]) {
        let r = find(&mut parent, v as u32);
        by_root[r as usize].push(v as u32);
    }
    let mut out: Vec<Vec<u32>> = by_root
        .into_iter()
        .filter(|c| !c.is_empty() && c.len() >= min_size)
        .collect();
    out.sort_by(|a, b| b.len().cmp(&a.len()).then(a[0].cmp(&b[0])));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topology::tests::grid;

    #[test]
    fn gaps_up_to_the_hop_radius_join_and_small_clusters_drop() {
        // A 20 × 4 grid: row j = 2 holds two feature lines with a gap of two
        // missing vertices between them; an isolated pair sits elsewhere.
        let m = grid(20, 4);
        let t = Topology::build(&m);
        let id = |i: usize, j: usize| j * 21 + i;
        let mut feature = vec![false; m.positions.len()];
        for i in (0..=6).chain(9..=15) {
            feature[id(i, 2)] = true;
        }
        feature[id(19, 0)] = true;
        feature[id(20, 0)] = true;
        // Gap 6 → 9 is three edges: joined with hops = 3, not with 2.
        let c3 = clusters(&t, &feature, 3, 3);
        assert_eq!(c3.len(), 1);
        assert_eq!(c3[0].len(), 14);
        let c2 = clusters(&t, &feature, 2, 3);
        assert_eq!(c2.len(), 2);
        assert_eq!((c2[0].len(), c2[1].len()), (7, 7));
        assert!(c2[0][0] < c2[1][0], "ties ordered by the smallest vertex");
        // With min size 2 the pair survives, after the lines.
        let c = clusters(&t, &feature, 2, 2);
        assert_eq!(c.len(), 3);
        assert_eq!(c[2], vec![id(19, 0) as u32, id(20, 0) as u32]);
    }
}
