//! Boundary self-intersections of a pattern: pairs of non-adjacent boundary
//! edges that cross (a pattern that overlaps itself cannot be cut from one
//! sheet). Edges are bucketed in a uniform grid sized to the boundary, and
//! only edges sharing a cell are tested, so the cost is near-linear in the
//! number of boundary edges instead of quadratic.
use super::frames::{cross2, sub2};

/// Number of pairs of edges of the closed boundary loop `boundary` that
/// share no vertex and intersect (touching counts: a vertex lying on
/// another edge is already a defect).
pub fn crossing_pairs(uv: &[[f64; 2]], boundary: &[u32]) -> usize {
    let edges: Vec<[u32; 2]> = (0..boundary.len())
        .map(|k| [boundary[k], boundary[(k + 1) % boundary.len()]])
        .collect();
    let edges = &edges[..];
    let m = edges.len();
    if m < 2 {
        return 0;
    }
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    let mut total_len = 0.0;
    for &[a, b] in edges {
        for p in [uv[a as usize], uv[b as usize]] {
            for k in 0..2 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
        }
        let d = sub2(uv[b as usize], uv[a as usize]);
        total_len += (d[0] * d[0] + d[1] * d[1]).sqrt();
    }
    if !(lo[0].is_finite() && lo[1].is_finite() && hi[0].is_finite() && hi[1].is_finite()) {
        return 0;
    }
    // Cells about the mean edge length, at most ~4 cells per edge.
    let extent = [(hi[0] - lo[0]).max(1e-300), (hi[1] - lo[1]).max(1e-300)];
    let mut cell = (total_len / m as f64).max(1e-300);
    while (extent[0] / cell).ceil() * (extent[1] / cell).ceil() > 4.0 * m as f64 {
        cell *= 2.0;
    }
    let nx = ((extent[0] / cell).ceil() as usize).max(1);
    let ny = ((extent[1] / cell).ceil() as usize).max(1);
    let cell_of = |x: f64, k: usize| {
        let n = if k == 0 { nx } else { ny };
        (((x - lo[k]) / cell) as usize).min(n - 1)
    };
    let range = |e: &[u32; 2]| {
        let (p, q) = (uv[e[0] as usize], uv[e[1] as usize]);
        [
            cell_of(p[0].min(q[0]), 0),
            cell_of(p[0].max(q[0]), 0),
            cell_of(p[1].min(q[1]), 1),
            cell_of(p[1].max(q[1]), 1),
        ]
    };
    // Bucket the edges (CSR: count, prefix sum, fill).
    let mut start = vec![0usize; nx * ny + 1];
    for e in edges {
        let [x0, x1, y0, y1] = range(e);
        for y in y0..=y1 {
            for x in x0..=x1 {
                start[y * nx + x + 1] += 1;
            }
        }
    }
    for c in 0..nx * ny {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut bucket = vec![0u32; start[nx * ny]];
    for (i, e) in edges.iter().enumerate() {
        let [x0, x1, y0, y1] = range(e);
        for y in y0..=y1 {
            for x in x0..=x1 {
                bucket[fill[y * nx + x]] = i as u32;
                fill[y * nx + x] += 1;
            }
        }
    }
    let mut count = 0;
    for y in 0..ny {
        for x in 0..nx {
            let c = y * nx + x;
            let cell_edges = &bucket[start[c]..start[c + 1]];
            for (k, &i) in cell_edges.iter().enumerate() {
                let (ei, ri) = (edges[i as usize], range(&edges[i as usize]));
                for &j in &cell_edges[k + 1..] {
                    let (ej, rj) = (edges[j as usize], range(&edges[j as usize]));
                    // test each pair once: in the first cell both ranges share
                    if ri[0].max(rj[0]) != x || ri[2].max(rj[2]) != y {
                        continue;
                    }
                    if ei[0] == ej[0] || ei[0] == ej[1] || ei[1] == ej[0] || ei[1] == ej[1] {
                        continue;
                    }
                    let seg = |e: [u32; 2]| (uv[e[0] as usize], uv[e[1] as usize]);
                    if segments_intersect(seg(ei), seg(ej)) {
                        count += 1;
                    }
                }
            }
        }
    }
    count
}

/// Whether closed segments `(a, b)` and `(c, d)` share a point.
pub fn segments_intersect((a, b): ([f64; 2], [f64; 2]), (c, d): ([f64; 2], [f64; 2])) -> bool {
    let orient = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| cross2(sub2(q, p), sub2(r, p));
    let on = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        r[0] >= p[0].min(q[0])
            && r[0] <= p[0].max(q[0])
            && r[1] >= p[1].min(q[1])
            && r[1] <= p[1].max(q[1])
    };
    let (d1, d2) = (orient(c, d, a), orient(c, d, b));
    let (d3, d4) = (orient(a, b, c), orient(a, b, d));
    if ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0))
        && ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0))
    {
        return true;
    }
    (d1 == 0.0 && on(c, d, a))
        || (d2 == 0.0 && on(c, d, b))
        || (d3 == 0.0 && on(a, b, c))
        || (d4 == 0.0 && on(a, b, d))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A closed polygon over points 0..n, and its edges.
    fn ring(n: u32) -> Vec<u32> {
        (0..n).collect()
    }

    #[test]
    fn a_square_has_none_a_bow_tie_has_one() {
        let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert_eq!(crossing_pairs(&square, &ring(4)), 0);
        let bow_tie = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
        assert_eq!(crossing_pairs(&bow_tie, &ring(4)), 1);
    }

    #[test]
    fn grid_count_matches_all_pairs_on_a_wiggly_self_crossing_polygon() {
        // a star polygon {7/3} crosses itself many times; compare to brute force
        let n = 7u32;
        let pts: Vec<[f64; 2]> = (0..n)
            .map(|i| {
                let a = std::f64::consts::TAU * f64::from(i * 3 % n) / f64::from(n);
                [a.cos(), a.sin()]
            })
            .collect();
        let edges: Vec<[u32; 2]> = (0..n).map(|i| [i, (i + 1) % n]).collect();
        let mut brute = 0;
        for i in 0..edges.len() {
            for j in i + 1..edges.len() {
                let (a, b) = (edges[i], edges[j]);
                if a[0] == b[0] || a[0] == b[1] || a[1] == b[0] || a[1] == b[1] {
                    continue;
                }
                let s = |e: [u32; 2]| (pts[e[0] as usize], pts[e[1] as usize]);
                brute += usize::from(segments_intersect(s(a), s(b)));
            }
        }
        assert_eq!(brute, 14); // {7/3}: each edge crosses 4 others → 7·4/2
        assert_eq!(crossing_pairs(&pts, &ring(n)), brute);
    }
}
