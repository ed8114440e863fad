//! Outlines simplified for the search, never smaller than the piece: a
//! Douglas–Peucker polyline at tolerance `tol` stays within `tol` of the
//! outline, so the outline lies inside the simplified polygon grown by
//! `tol`, and the search grows every shape by `tol` on top of its half
//! spacing. A few thousand outline vertices become a few dozen, which is
//! what makes jagua-rs's own offset and simplification fast (measured: 1 s
//! for mannequin-devil's 8 pieces of 230..490 vertices without it).
//!
//! The search's shapes come grown by half the spacing already ([`grown`]:
//! i_overlay's offset, then simplified again), not by jagua-rs: its
//! offset puts an arc of 0.1 rad steps on every convex corner and then
//! simplifies the result step by step, each step recomputing the diameter
//! (quadratic in the hull), which grows with the cube of the vertices
//! (measured: 1.1 s for one 128-vertex star, 88 s for the 871k-triangle
//! dragon read as mm, 8 pieces under 0.2 mm whose unsimplified hulls
//! became thousands of arc vertices). Where an outline cannot be made a
//! simple polygon of few vertices so, [`enclosing`] gives one around its
//! convex hull: always a polygon, never fewer than 3 points, even for a
//! point or a sliver.
use std::f64::consts::TAU;

use i_overlay::mesh::float::outline::offset::OutlineOffset;
use i_overlay::mesh::float::style::{LineJoin, OutlineStyle};

use super::polygon_area;

/// Most sides of the polygon [`enclosing`] puts around a hull: it lies
/// within R·(1/cos(π/64) − 1) ≈ 0.0012 R of the grown hull (R: its radius).
const HULL_SIDES: usize = 64;
/// Fewest sides of that polygon.
const MIN_SIDES: usize = 8;
/// Longest arc step of [`grown`]'s round joins (radians).
const ROUND_STEP: f64 = 0.1;

/// Tolerances [`grown_outlines`] tries: `tol`/2, `tol`, 2 `tol`, 4 `tol`.
const TRIES: u32 = 4;
/// Douglas–Peucker's budget: point-to-line distances per outline vertex.
const DP_WORK: usize = 64;

/// How many more vertices than wanted a simplified outline may have
/// before it is grown: growing smooths a ragged outline, so the second
/// simplification keeps 0.15..0.9 of them (measured on the 871k dragon's
/// pieces), and the offset of a long ring is slow (53 ms for 3131 vertices).
const BEFORE_GROWING: usize = 4;

/// The outline grown by `grow`, simplified, as the search nests it, with
/// at most `max` vertices, best first: for t = `tol`/2, `tol`, 2 `tol`,
/// 4 `tol` (fewer vertices each), the outline simplified within t, grown
/// by `grow` + 2t, and simplified within t again, so it contains every
/// point within `grow` of the outline. Tolerances where a step gives
/// nothing or too many vertices are skipped; a piece small against them,
/// or too ragged for them, gives nothing at all ([`enclosing`] then).
pub(super) fn grown_outlines(
    outline: &[[f64; 2]],
    grow: f64,
    tol: f64,
    max: usize,
) -> impl Iterator<Item = Vec<[f64; 2]>> + '_ {
    (0..TRIES).filter_map(move |k| {
        let t = 0.5 * tol * f64::from(1u32 << k);
        let inner = douglas_peucker(outline, t, DP_WORK * outline.len())
            .filter(|s| s.len() <= BEFORE_GROWING * max)?;
        let outer = grown(&inner, grow + 2.0 * t)?;
        douglas_peucker(&outer, t, DP_WORK * outer.len()).filter(|s| s.len() <= max)
    })
}

/// The closed outline simplified to within `tol`; `None` where that would
/// take more than `work` point-to-line distances (Douglas–Peucker is
/// quadratic on some outlines, e.g. a spiral).
fn douglas_peucker(outline: &[[f64; 2]], tol: f64, work: usize) -> Option<Vec<[f64; 2]>> {
    let n = outline.len();
    if n <= 4 {
        return Some(outline.to_vec());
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
    let mut left = work;
    mark(&closed, (0, far), tol, &mut keep, &mut left)?;
    mark(&closed, (far, n), tol, &mut keep, &mut left)?;
    Some(
        outline
            .iter()
            .zip(&keep)
            .filter(|(_, k)| **k)
            .map(|(p, _)| *p)
            .collect(),
    )
}

/// Marks the vertices of `pts[a..=b]` to keep so that every vertex is
/// within `tol` of the kept polyline (iterative, no recursion depth);
/// `None` once more than `left` distances would be needed.
fn mark(
    pts: &[[f64; 2]],
    (a, b): (usize, usize),
    tol: f64,
    keep: &mut [bool],
    left: &mut usize,
) -> Option<()> {
    let n = keep.len();
    let mut stack = vec![(a, b)];
    while let Some((a, b)) = stack.pop() {
        *left = left.checked_sub(b - a)?;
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
    Some(())
}

/// The convex hull of `points`, counter-clockwise, without collinear
/// points (Andrew's monotone chain); one or two points for input without
/// area.
pub(super) fn convex_hull(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut pts = points.to_vec();
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(2 * pts.len());
    for pass in [&pts[..], &pts.iter().rev().copied().collect::<Vec<_>>()[..]] {
        let floor = hull.len();
        for &p in pass {
            while hull.len() >= floor + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop(); // the next pass starts with it
    }
    hull
}

/// The closed `ring` grown by `r` (i_overlay's offset, unioned, so never
/// crossing itself; holes filled): every point within `r` of the ring's
/// polygon is inside it. The round joins' radius is `r / cos(step / 2)`,
/// so their chords, not just their vertices, are `r` away. `None` where
/// the offset gives nothing (a ring without area).
pub(super) fn grown(ring: &[[f64; 2]], r: f64) -> Option<Vec<[f64; 2]>> {
    let mut ring = ring.to_vec();
    if polygon_area(&ring) < 0.0 {
        ring.reverse();
    }
    let style =
        OutlineStyle::new(r / (0.5 * ROUND_STEP).cos()).line_join(LineJoin::Round(ROUND_STEP));
    ring.as_slice()
        .outline(&style)
        .into_iter()
        .filter_map(|shape| shape.into_iter().next())
        .max_by(|a, b| polygon_area(a).total_cmp(&polygon_area(b)))
        .filter(|outer| outer.len() >= 3)
}

/// A convex polygon that contains every point within `r` (> 0) of the
/// convex `hull` (one point or more): bounded by the support lines of
/// that grown hull in evenly spread directions, as few as keep it within
/// about `tol` of the grown hull ([`MIN_SIDES`]..=[`HULL_SIDES`]). A point
/// or a sliver gets a polygon of radius at least `r`: never fewer than 3
/// points.
pub(super) fn enclosing(hull: &[[f64; 2]], r: f64, tol: f64) -> Vec<[f64; 2]> {
    let b = super::bounds(hull);
    let radius = 0.5 * (b[2] - b[0]).hypot(b[3] - b[1]) + r;
    // a side's corner lies radius·(1/cos(π/k) − 1) beyond the grown hull
    let sides = (std::f64::consts::PI / (radius / (radius + tol)).acos())
        .ceil()
        .clamp(MIN_SIDES as f64, HULL_SIDES as f64) as usize;
    // support lines u·p = h in directions u, relative to the first vertex
    let o = hull[0];
    let lines: Vec<([f64; 2], f64)> = (0..sides)
        .map(|i| {
            let (s, c) = (TAU * i as f64 / sides as f64).sin_cos();
            let h = hull
                .iter()
                .map(|p| c * (p[0] - o[0]) + s * (p[1] - o[1]))
                .fold(f64::NEG_INFINITY, f64::max);
            ([c, s], h + r)
        })
        .collect();
    let det = (TAU / sides as f64).sin();
    (0..sides)
        .map(|i| {
            let ((u, h), (v, g)) = (lines[i], lines[(i + 1) % sides]);
            [
                o[0] + (h * v[1] - g * u[1]) / det,
                o[1] + (u[0] * g - v[0] * h) / det,
            ]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nest::check::outline_distance;

    fn circle(n: usize, r: f64) -> Vec<[f64; 2]> {
        (0..n)
            .map(|k| {
                let t = k as f64 / n as f64 * TAU;
                [r * t.cos(), r * t.sin()]
            })
            .collect()
    }

    /// Whether `shape` contains every point within `r` of `pts` (sampled
    /// in 32 directions, a hair inside `r`), by the even-odd test.
    fn contains_grown(shape: &[[f64; 2]], pts: &[[f64; 2]], r: f64) -> bool {
        pts.iter().all(|p| {
            (0..32).all(|k| {
                let (s, c) = (k as f64 / 32.0 * TAU).sin_cos();
                let q = [p[0] + r * (1.0 - 1e-9) * c, p[1] + r * (1.0 - 1e-9) * s];
                outline_distance(&[q], shape, 1.0) == 0.0
            })
        })
    }

    #[test]
    fn simplified_circle_stays_within_the_tolerance() {
        let circle = circle(2000, 100.0);
        let s = douglas_peucker(&circle, 0.1, usize::MAX).unwrap();
        assert!(s.len() < 200 && s.len() > 10, "{}", s.len());
        // every original vertex within tol of the simplified boundary
        for p in &circle {
            let d = outline_distance(&[*p, *p, *p], &s, 1.0);
            assert!(d <= 0.1 + 1e-9 || d == 0.0, "{d}");
        }
        // a budget of half a pass over the outline gives up
        assert_eq!(douglas_peucker(&circle, 0.1, 1000), None);
    }

    #[test]
    fn hulls_drop_inner_and_collinear_points() {
        let pts = [
            [0.0, 0.0],
            [2.0, 0.0],
            [1.0, 0.0],
            [1.0, 1.0],
            [2.0, 2.0],
            [0.0, 2.0],
        ];
        assert_eq!(
            convex_hull(&pts),
            vec![[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]
        );
        assert_eq!(convex_hull(&[[1.0, 1.0], [1.0, 1.0]]), vec![[1.0, 1.0]]);
        assert_eq!(convex_hull(&[[0.0, 0.0], [3.0, 0.0], [1.0, 0.0]]).len(), 2);
    }

    #[test]
    fn grown_outlines_contain_the_grown_piece_with_few_vertices() {
        let star: Vec<[f64; 2]> = (0..400)
            .map(|k| {
                let t = k as f64 / 400.0 * TAU;
                let r = if k % 20 < 10 { 100.0 } else { 60.0 };
                [r * t.cos(), r * t.sin()]
            })
            .collect();
        let (grow, tol) = (1.5, 0.2);
        let tries: Vec<Vec<[f64; 2]>> = grown_outlines(&star, grow, tol, 1000).collect();
        let counts: Vec<usize> = tries.iter().map(Vec::len).collect();
        assert_eq!(counts.len(), TRIES as usize);
        assert!(counts.windows(2).all(|w| w[1] < w[0]), "{counts:?}");
        assert!(tries.iter().all(|shape| contains_grown(shape, &star, grow)));
        // at most `max` vertices: the first tolerances are skipped
        let few: Vec<usize> = grown_outlines(&star, grow, tol, counts[2])
            .map(|s| s.len())
            .collect();
        assert_eq!(few, counts[2..]);
        // pieces small against the tolerance, or without area: whatever is
        // tried contains them grown
        for speck in [
            vec![[0.0, 0.0], [0.01, 0.0], [0.0, 0.01]],
            vec![[0.0, 0.0], [0.2, 0.0]],
            vec![[3.0, 4.0]],
        ] {
            for shape in grown_outlines(&speck, grow, 5.0, 100) {
                assert!(shape.len() >= 3, "{shape:?}");
                assert!(contains_grown(&shape, &speck, grow), "{speck:?}: {shape:?}");
            }
        }
    }

    #[test]
    fn enclosing_polygons_contain_the_grown_piece_with_few_vertices() {
        let (r, tol) = (1.5, 0.05);
        // a 100k-vertex circle: 64 sides, within 0.0012 (R + r) of it grown
        let c = circle(100_000, 100.0);
        let e = enclosing(&convex_hull(&c), r, tol);
        assert_eq!(e.len(), HULL_SIDES);
        assert!(contains_grown(&e, &c[..1000], r));
        let r_max = e.iter().map(|p| p[0].hypot(p[1])).fold(0.0, f64::max);
        assert!(r_max < 101.5 * 1.0013, "{r_max}");
        // a triangle, a point, a sliver, a tiny square: a polygon of 8 or
        // more sides around each, grown
        for piece in [
            vec![[0.0, 0.0], [10.0, 0.0], [0.0, 3.0]],
            vec![[5.0, 5.0]],
            vec![[5.0, 5.0], [5.2, 5.0]],
            vec![[0.0, 0.0], [0.01, 0.0], [0.01, 0.01], [0.0, 0.01]],
        ] {
            let e = enclosing(&convex_hull(&piece), r, tol);
            assert!((MIN_SIDES..=HULL_SIDES).contains(&e.len()), "{}", e.len());
            assert!(polygon_area(&e) > 0.0);
            assert!(contains_grown(&e, &piece, r), "{piece:?} {e:?}");
        }
    }
}
