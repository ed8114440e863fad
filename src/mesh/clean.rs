//! From parsed triangles to the mesh every stage may rely on: welded, with
//! no degenerate or duplicate triangle and no vertex that no triangle uses.
use super::weld::{weld_exact, weld_within};
use super::{Mesh, Parsed};
use crate::error::InputProblem;

/// How many elements cleaning removed, by reason.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(super) struct CleanCounts {
    /// Vertices merged into an equal (or, with a tolerance, nearby) one.
    pub welded: usize,
    /// Triangles with a repeated vertex or exactly zero area.
    pub degenerate: usize,
    /// Triangles with the same vertex set as an earlier one (any order).
    pub duplicate: usize,
    /// Vertices no remaining triangle uses.
    pub unreferenced: usize,
}

/// Coordinates larger than this are refused: the geometry squares edge
/// vectors' cross products (areas, normals, cotangents), whose entries are
/// products of two coordinate differences, so |x| ≤ 1e75 keeps every such
/// fourth power finite (2e75⁴ ≈ 1.6e301 < f64::MAX). No scanner measures
/// anything near it in any unit.
pub const MAX_COORDINATE: f64 = 1e75;

/// A mesh smaller than this across is refused: the squared cross products
/// of its edges (extent⁴, 1e-240 here) would underflow for triangles much
/// smaller than it, so areas, normals and the solves' weights would be 0
/// (a grid 1e-100 across got as far as the flattening, which failed on a
/// singular system). 1e-60 keeps every triangle down to 1e-17 of the
/// extent nonzero. No scan is near it in any unit.
pub const MIN_EXTENT: f64 = 1e-60;

/// Refuses a mesh whose triangles span less than [`MIN_EXTENT`] but more
/// than nothing (in the largest of the three axes; vertices no triangle
/// uses do not count).
fn check_extent(positions: &[[f64; 3]], triangles: &[[u32; 3]]) -> Result<(), InputProblem> {
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in triangles.iter().flatten().map(|&v| positions[v as usize]) {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let extent = (0..3).map(|k| hi[k] - lo[k]).fold(0.0, f64::max);
    // (all corners at one point: degenerate, refused as no triangles)
    if triangles.is_empty() || extent == 0.0 || extent >= MIN_EXTENT {
        return Ok(());
    }
    Err(InputProblem::TooSmall {
        extent,
        limit: MIN_EXTENT,
    })
}

/// Refuses a vertex with a coordinate beyond [`MAX_COORDINATE`] (the
/// parsers have already refused NaN and infinities).
fn check_range(positions: &[[f64; 3]]) -> Result<(), InputProblem> {
    match positions
        .iter()
        .enumerate()
        .find_map(|(v, p)| p.iter().find(|c| c.abs() > MAX_COORDINATE).map(|&c| (v, c)))
    {
        Some((vertex, value)) => Err(InputProblem::OutOfRange {
            vertex: vertex as u64,
            value,
            limit: MAX_COORDINATE,
        }),
        None => Ok(()),
    }
}

/// Refuses coordinates out of range ([`check_range`]) and a mesh too
/// small to compute with ([`check_extent`]), welds (exactly, or
/// within `weld_tolerance` when it is positive), then removes degenerate
/// triangles, duplicate triangles and unreferenced vertices, in that order.
/// Fails when no triangle is left.
pub(super) fn clean(
    parsed: Parsed,
    weld_tolerance: f64,
) -> Result<(Mesh, CleanCounts), InputProblem> {
    let Parsed {
        mut positions,
        mut triangles,
        raw_vertices,
        exactly_welded,
        ..
    } = parsed;
    check_range(&positions)?;
    check_extent(&positions, &triangles)?;
    if weld_tolerance > 0.0 || !exactly_welded {
        let (welded, remap) = if weld_tolerance > 0.0 {
            weld_within(&positions, weld_tolerance)?
        } else {
            weld_exact(&positions)?
        };
        positions = welded;
        for t in &mut triangles {
            *t = t.map(|v| remap[v as usize]);
        }
    }
    let welded = raw_vertices - positions.len();

    let before = triangles.len();
    triangles.retain(|&t| !is_degenerate(&positions, t));
    let degenerate = before - triangles.len();

    let duplicate = drop_duplicates(positions.len(), &mut triangles);

    if triangles.is_empty() {
        return Err(InputProblem::NoTriangles);
    }
    let unreferenced = drop_unreferenced(&mut positions, &mut triangles);
    let counts = CleanCounts {
        welded,
        degenerate,
        duplicate,
        unreferenced,
    };
    Ok((Mesh::new(positions, triangles), counts))
}

/// How thin a triangle may be, as its height over its longest edge, and
/// still be a triangle: below it the corners are collinear within rounding.
/// Its normal is then noise and its shape cannot be laid out in f64: a
/// sliver 1e-15 as high as long was published with stretch_max 1e6, one
/// 1e-30 high with ∞ (null), both in `target` reports. The thinnest
/// triangle of the shared meshes is 2e-4 (man); 1e-12 of a 100 mm edge is
/// 0.1 pm.
pub const MIN_THINNESS: f64 = 1e-12;

/// Two corners are the same vertex, or the triangle is thinner than
/// [`MIN_THINNESS`]: |u × v| = height · longest edge, so the test is
/// |u × v|² ≤ MIN_THINNESS² · longest⁴, squared lengths only (an area that
/// underflows to 0 is below it too).
fn is_degenerate(positions: &[[f64; 3]], [a, b, c]: [u32; 3]) -> bool {
    if a == b || b == c || a == c {
        return true;
    }
    let [p, q, r] = [a, b, c].map(|i| positions[i as usize]);
    let u = [q[0] - p[0], q[1] - p[1], q[2] - p[2]];
    let v = [r[0] - p[0], r[1] - p[1], r[2] - p[2]];
    let w = [r[0] - q[0], r[1] - q[1], r[2] - q[2]];
    let n = [
        u[1] * v[2] - u[2] * v[1],
        u[2] * v[0] - u[0] * v[2],
        u[0] * v[1] - u[1] * v[0],
    ];
    let norm2 = |x: [f64; 3]| x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    let longest2 = norm2(u).max(norm2(v)).max(norm2(w));
    norm2(n) <= MIN_THINNESS * MIN_THINNESS * longest2 * longest2
}

/// Removes every triangle whose vertex set (in any order) an earlier one
/// has; returns how many went. Triangles are bucketed by their smallest
/// vertex (a counting sort over flat arrays) as `(middle, largest, index)`,
/// and each bucket is sorted: equal sets end up side by side, the earliest
/// first.
fn drop_duplicates(vertex_count: usize, triangles: &mut Vec<[u32; 3]>) -> usize {
    let sorted = |t: [u32; 3]| {
        let mut k = t;
        k.sort_unstable();
        k
    };
    let mut start = vec![0u32; vertex_count + 1];
    for &t in triangles.iter() {
        start[sorted(t)[0] as usize + 1] += 1;
    }
    for v in 0..vertex_count {
        start[v + 1] += start[v];
    }
    let mut fill = start.clone();
    let mut bucketed = vec![(0u32, 0u32, 0u32); triangles.len()];
    for (f, &t) in triangles.iter().enumerate() {
        let [a, b, c] = sorted(t);
        let slot = &mut fill[a as usize];
        bucketed[*slot as usize] = (b, c, f as u32);
        *slot += 1;
    }
    drop(fill);
    let mut duplicate = vec![false; triangles.len()];
    let mut removed = 0;
    for v in 0..vertex_count {
        let bucket = &mut bucketed[start[v] as usize..start[v + 1] as usize];
        if bucket.len() < 2 {
            continue;
        }
        bucket.sort_unstable();
        for w in bucket.windows(2) {
            if (w[0].0, w[0].1) == (w[1].0, w[1].1) {
                duplicate[w[1].2 as usize] = true;
                removed += 1;
            }
        }
    }
    if removed > 0 {
        let mut f = 0;
        triangles.retain(|_| {
            f += 1;
            !duplicate[f - 1]
        });
    }
    removed
}

/// Removes vertices no triangle uses, keeping the order of the others;
/// returns how many went.
pub(super) fn drop_unreferenced(
    positions: &mut Vec<[f64; 3]>,
    triangles: &mut [[u32; 3]],
) -> usize {
    const UNUSED: u32 = u32::MAX;
    let mut remap = vec![UNUSED; positions.len()];
    for t in triangles.iter() {
        for &v in t {
            remap[v as usize] = 0;
        }
    }
    let mut kept = 0u32;
    for r in remap.iter_mut() {
        if *r != UNUSED {
            *r = kept;
            kept += 1;
        }
    }
    let removed = positions.len() - kept as usize;
    if removed > 0 {
        let mut i = 0;
        positions.retain(|_| {
            i += 1;
            remap[i - 1] != UNUSED
        });
        for t in triangles.iter_mut() {
            *t = t.map(|v| remap[v as usize]);
        }
    }
    removed
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parsed(positions: Vec<[f64; 3]>, triangles: Vec<[u32; 3]>) -> Parsed {
        Parsed {
            raw_vertices: positions.len(),
            positions,
            triangles,
            exactly_welded: false,
            polygons: Vec::new(),
        }
    }

    #[test]
    fn removes_and_counts_each_kind() {
        // Two triangles of a square with its 4 corners stored twice (unwelded),
        // a duplicate of the first triangle in another order, a triangle with a
        // repeated corner, a collinear one, and an unused vertex.
        let mut p = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ];
        p.extend(p.clone());
        p.push([2.0, 0.0, 0.0]); // 8: collinear with 0 and 1
        p.push([9.0, 9.0, 9.0]); // 9: unused
        let t = vec![[0, 1, 2], [4, 6, 7], [6, 4, 5], [0, 0, 3], [0, 1, 8]];
        let (mesh, counts) = clean(parsed(p, t), 0.0).unwrap();
        assert_eq!(
            counts,
            CleanCounts {
                welded: 4,
                degenerate: 2,
                duplicate: 1,
                unreferenced: 2,
            }
        );
        assert_eq!(mesh.vertex_count(), 4);
        assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn a_sliver_thinner_than_rounding_is_degenerate() {
        // 10 long, its apex `height` off the base: removed below
        // MIN_THINNESS (1e-12 of 10 is 1e-11), kept above
        for (height, removed) in [(1e-200, 1), (1e-30, 1), (1e-13, 1), (1e-10, 0)] {
            let p = vec![
                [90.0, 0.0, 0.0],
                [100.0, 0.0, 0.0],
                [95.0, -height, 0.0],
                [95.0, 10.0, 0.0],
            ];
            // (at 1e-200 the cross product, (0, 0, -1e-199), is not zero,
            // but its squared length is)
            let (mesh, counts) = clean(parsed(p, vec![[0, 2, 1], [0, 1, 3]]), 0.0).unwrap();
            assert_eq!(counts.degenerate, removed, "height {height}");
            assert_eq!(mesh.triangles.len(), 2 - removed, "height {height}");
        }
    }

    #[test]
    fn nothing_left_is_an_error() {
        let p = vec![[0.0; 3], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
        let r = clean(parsed(p, vec![[0, 1, 2]]), 0.0);
        assert!(matches!(r, Err(InputProblem::NoTriangles)));
    }

    #[test]
    fn tolerance_welds_near_points() {
        let p = vec![[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [1e-7, 0.0, 0.0]];
        let t = vec![[0, 1, 2], [3, 1, 2]];
        let (mesh, counts) = clean(parsed(p, t), 1e-6).unwrap();
        assert_eq!((counts.welded, counts.duplicate), (1, 1));
        assert_eq!(mesh.triangle_count(), 1);
    }
}
