//! Disjoint sets (union-find) over `u32` ids, for every grouping the crate
//! makes: boundary curves, feature clusters, the fans and parts of a cut.

/// The representative of `v`'s set (with path halving).
pub fn find(parent: &mut [u32], mut v: u32) -> u32 {
    while parent[v as usize] != v {
        let p = parent[v as usize];
        parent[v as usize] = parent[p as usize];
        v = p;
    }
    v
}

/// Joins the sets of `a` and `b`; the smaller root wins, for determinism.
pub fn union(parent: &mut [u32], a: u32, b: u32) {
    let (ra, rb) = (find(parent, a), find(parent, b));
    if ra != rb {
        let (lo, hi) = (ra.min(rb), ra.max(rb));
        parent[hi as usize] = lo;
    }
}
