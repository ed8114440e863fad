//! Outlines simplified for the search, never smaller than the piece: a
//! Douglas–Peucker polyline at tolerance `tol` stays within `tol` of the
//! outline, so the outline lies inside the simplified polygon grown by
//! `tol`, and the search grows every shape by `tol` on top of its half
//! spacing. A few thousand outline vertices become a few dozen, which is
//! what makes jagua-rs's own offset and simplification fast (measured: 1 s
//! for mannequin-devil's 8 pieces of 230..490 vertices without it).

/// The closed outline simplified to within `tol`.
pub(super) fn douglas_peucker(outline: &[[f64; 2]], tol: f64) -> Vec<[f64; 2]> {
    let n = outline.len();
    if n <= 4 {
        return outline.to_vec();
    }
    // split the loop at vertex 0 and the vertex farthest from it
    let d0 = |p: &[f64; 2]| (p[0] - outline[0][0]).hypot(p[1] - outline[0][1]);
    let far = (1..n)
        .max_by(|&a, &b| d0(&outline[a]).total_cmp(&d0(&outline[b])))
        .unwrap_or(n / 2);
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[far] = true;
    let closed: Vec<[f64; 2]> = outline
        .iter()
        .chain(std::iter::once(&outline[0]))
        .copied()
        .collect();
    mark(&closed, 0, far, tol, &mut keep);
    mark(&closed, far, n, tol, &mut keep);
    outline
        .iter()
        .zip(&keep)
        .filter(|(_, k)| **k)
        .map(|(p, _)| *p)
        .collect()
}

/// Marks the vertices of `pts[a..=b]` to keep so that every vertex is
/// within `tol` of the kept polyline (iterative, no recursion depth).
fn mark(pts: &[[f64; 2]], a: usize, b: usize, tol: f64, keep: &mut [bool]) {
    let n = keep.len();
    let mut stack = vec![(a, b)];
    while let Some((a, b)) = stack.pop() {
        let (p, q) = (pts[a], pts[b]);
        let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
        let len = dx.hypot(dy);
        let dist = |r: [f64; 2]| {
            if len > 0.0 {
                ((r[0] - p[0]) * dy - (r[1] - p[1]) * dx).abs() / len
            } else {
                (r[0] - p[0]).hypot(r[1] - p[1])
            }
        };
        if let Some((k, d)) = (a + 1..b)
            .map(|k| (k, dist(pts[k])))
            .max_by(|x, y| x.1.total_cmp(&y.1))
            && d > tol
        {
            keep[k % n] = true;
            stack.push((a, k));
            stack.push((k, b));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nest::check::outline_distance;

    #[test]
    fn simplified_circle_stays_within_the_tolerance() {
        let circle: Vec<[f64; 2]> = (0..2000)
            .map(|k| {
                let t = k as f64 / 2000.0 * std::f64::consts::TAU;
                [100.0 * t.cos(), 100.0 * t.sin()]
            })
            .collect();
        let s = douglas_peucker(&circle, 0.1);
        assert!(s.len() < 200 && s.len() > 10, "{}", s.len());
        // every original vertex within tol of the simplified boundary
        for p in &circle {
            let d = outline_distance(&[*p, *p, *p], &s, 1.0);
            assert!(d <= 0.1 + 1e-9 || d == 0.0, "{d}");
        }
    }
}
