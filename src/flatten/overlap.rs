//! Boundary self-intersections of a pattern: pairs of non-adjacent boundary
//! edges that cross (a pattern that overlaps itself cannot be cut from one
//! sheet). Edges are bucketed in a uniform grid sized to the boundary, and
//! only edges sharing a cell are tested, so the cost is near-linear in the
//! number of boundary edges instead of quadratic.
use super::frames::{cross2, sub2};

/// Number of pairs of edges of the closed boundary loop `boundary` that
/// share no vertex and cross properly: each has its ends strictly on
/// opposite sides of the other's line, farther than [`CONTACT`] of the
/// boundary's extent (or 1e-9 of its mean edge, if that is more). Contacts
/// within the tolerance are not overlaps: the two sides of a seam that
/// closes up exactly (a flat annulus cut open) touch along the seam and meet
/// at its ends, and such a pattern is cut with one knife stroke along the
/// seam. A boundary that really runs over itself crosses properly
/// somewhere, so nothing real is missed but a crossing exactly through a
/// vertex, which floating point does not make, or one shallower than the
/// tolerance, which no cutter resolves.
pub fn crossing_pairs(uv: &[[f64; 2]], boundary: &[u32]) -> usize {
    let mut count = 0;
    for_each_crossing(uv, boundary, |_, _| count += 1);
    count
}

/// How deep, as a share of the boundary's extent (its bounding box's
/// diagonal), two boundary edges may cross and still count as touching.
///
/// The two sides of a seam are laid out apart, each from its own triangles:
/// where a piece's seams wind between many holes (the disk seams of a
/// perforated plate), the few-1e-9 errors of its edges add up along them,
/// and sides that should coincide cross by up to ~1e-5 of the piece
/// (a 130 mm plate with 4096 holes, exact to edge_max 3.7e-9: 8085 such
/// "overlaps" at 1e-9 of the mean edge, 124 at 1e-6, none at 1e-4 mm,
/// 0.8e-6 of its extent), which made an exact pattern defective. 1e-5 of a
/// piece is 1 µm on a 100 mm bolus and 20 µm on a 2 m panel: below any
/// knife's or laser's resolution, so nothing a cutter could show is hidden.
pub const CONTACT: f64 = 1e-5;

/// The crossing pairs [`crossing_pairs`] counts, each as the two edges'
/// vertices.
pub fn crossing_edges(uv: &[[f64; 2]], boundary: &[u32]) -> Vec<[[u32; 2]; 2]> {
    let mut pairs = Vec::new();
    for_each_crossing(uv, boundary, |a, b| pairs.push([a, b]));
    pairs
}

/// Calls `found` with the two edges of every crossing pair, once each.
fn for_each_crossing(uv: &[[f64; 2]], boundary: &[u32], mut found: impl FnMut([u32; 2], [u32; 2])) {
    let edges: Vec<[u32; 2]> = (0..boundary.len())
        .map(|k| [boundary[k], boundary[(k + 1) % boundary.len()]])
        .collect();
    let edges = &edges[..];
    let m = edges.len();
    if m < 2 {
        return;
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
        return;
    }
    let diagonal = (hi[0] - lo[0]).hypot(hi[1] - lo[1]);
    let tolerance = (1e-9 * total_len / m as f64).max(CONTACT * diagonal);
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
                    if segments_cross(seg(ei), seg(ej), tolerance) {
                        found(ei, ej);
                    }
                }
            }
        }
    }
}

/// Whether segments `(a, b)` and `(c, d)` cross properly: each has its ends
/// on opposite sides of the other's line, both farther than `tolerance`.
pub fn segments_cross(
    (a, b): ([f64; 2], [f64; 2]),
    (c, d): ([f64; 2], [f64; 2]),
    tolerance: f64,
) -> bool {
    // +1 / −1: left / right of p → q; 0: within the tolerance of the line
    let side = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        let pq = sub2(q, p);
        let x = cross2(pq, sub2(r, p));
        let tol = tolerance * pq[0].hypot(pq[1]);
        if x > tol {
            1
        } else if x < -tol {
            -1
        } else {
            0
        }
    };
    side(c, d, a) * side(c, d, b) < 0 && side(a, b, c) * side(a, b, d) < 0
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
                brute += usize::from(segments_cross(s(a), s(b), 1e-12));
            }
        }
        assert_eq!(brute, 14); // {7/3}: each edge crosses 4 others → 7·4/2
        assert_eq!(crossing_pairs(&pts, &ring(n)), brute);
    }

    #[test]
    fn a_closed_slit_touches_without_overlapping() {
        // a square with a slit from the middle of its bottom edge to its
        // centre, both sides of the slit on the same points (up to 1e-15)
        let pts = [
            [0.0, 0.0],
            [0.5, 0.0],
            [0.5, 0.5],
            [0.5 + 1e-15, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
        ];
        assert_eq!(crossing_pairs(&pts, &ring(7)), 0);
        // a slit whose sides really cross over each other
        let crossed = [
            [0.0, 0.0],
            [0.6, 0.1],
            [0.5, 0.5],
            [0.4, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [0.0, 1.0],
        ];
        assert_eq!(crossing_pairs(&crossed, &ring(7)), 1);
    }

    #[test]
    fn sides_crossing_by_less_than_the_contact_share_touch() {
        // the slit's sides crossed over each other by `depth` of the unit
        // square's extent (its diagonal, √2): the side up to the slit's
        // end passes `d` beyond the side down from it
        let slit = |depth: f64| {
            let d = depth * 2f64.sqrt();
            [
                [0.0, 0.0],
                [0.5 + d, d],
                [0.5, 0.5],
                [0.5 - d, 0.0],
                [1.0, 0.0],
                [1.0, 1.0],
                [0.0, 1.0],
            ]
        };
        assert_eq!(crossing_pairs(&slit(0.5 * CONTACT), &ring(7)), 0);
        assert_eq!(crossing_pairs(&slit(4.0 * CONTACT), &ring(7)), 1);
    }
}
