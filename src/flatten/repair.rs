//! An injective start made from a pattern that folds in a few places: the
//! pattern itself, with the neighbourhood of its flipped triangles (and of
//! the boundary edges that cross) laid out again by Tutte's rule (every
//! vertex there at the average of its neighbours, the ring around it held
//! where it is), then untangled vertex by vertex where that still flips.
//!
//! The injective fallback ([`super::slim`]) needs a start with no flipped
//! triangle and a boundary that does not cross itself. Tutte's embedding of
//! the whole piece is one, but it squashes the piece into a disk far from
//! its shape, and SLIM may settle far from the folded pattern: on pig,
//! with SLIM's energy as it is now, the worst piece came out at edge_max
//! 1.48 from Tutte's start alone and at 1.33 with this start beside it.
//! Most of a folded pattern is good: only the triangles around a flip
//! need to move.
//!
//! Floater (1997): with positive weights, a vertex set laid out at the
//! average of its neighbours with its surrounding ring held on a convex
//! polygon is embedded without flips. The ring around a flip is near-round
//! where the pattern is near-isometric, but it need not be convex, so
//! [`untangle`] follows, and the result is checked: every triangle
//! positively oriented, the boundary not crossing itself. When the check
//! fails the neighbourhood is grown and laid out again; past half the
//! piece the whole-piece Tutte start is no worse, and `None` leaves it to
//! that. On mannequin-devil's 17 folding parts this start was made for 12
//! (6 without the untangling).
use faer::Mat;

use super::frames::{cross2, sub2};
use super::overlap::{crossing_edges, crossing_pairs};
use super::solve::{Assembly, Factored};
use crate::topology::{Csr, Topology};

/// Rings of neighbours around the flipped triangles' vertices laid out
/// again, tried in turn (each ring held where it is around the ones
/// inside).
const RINGS: [u32; 5] = [1, 2, 4, 8, 16];

/// `uv` (a pattern of `triangles`, whose disk is `topo`) with the
/// neighbourhood of its flipped triangles and crossing boundary edges laid
/// out again so that no triangle is flipped and the boundary does not
/// cross itself; `None` when `uv` has neither (nothing to repair) or no
/// neighbourhood of up to half the vertices gives that.
pub fn unflip(triangles: &[[u32; 3]], topo: &Topology, uv: &[[f64; 2]]) -> Option<Vec<[f64; 2]>> {
    let (neighbours, boundary) = (&topo.vertex_neighbors, &topo.boundary_loops[0]);
    let n = uv.len();
    let mut seeds = flipped_vertices(triangles, uv);
    seeds.extend(crossing_edges(uv, boundary).into_iter().flatten().flatten());
    if seeds.is_empty() {
        return None;
    }
    seeds.sort_unstable();
    seeds.dedup();
    let hops = hops_from(&seeds, neighbours, RINGS[RINGS.len() - 1]);
    for rings in RINGS {
        let free: Vec<u32> = (0..n as u32)
            .filter(|&v| hops[v as usize] < rings)
            .collect();
        if 2 * free.len() > n {
            return None;
        }
        let Some(mut laid) = lay_out(&free, neighbours, uv) else {
            continue;
        };
        untangle(triangles, &topo.vertex_faces, &mut laid);
        if triangles.iter().all(|t| positive(t, &laid)) && crossing_pairs(&laid, boundary) == 0 {
            return Some(laid);
        }
    }
    None
}

/// Passes of [`untangle`] over the vertices of flipped triangles.
const UNTANGLE_PASSES: usize = 30;

/// Moves each vertex of a flipped or degenerate triangle into the kernel
/// of its fan (the points from which every triangle around it is
/// positively oriented: an intersection of half-planes, one per
/// triangle), at the kernel's centroid, pass after pass until nothing is
/// flipped or a pass moves nothing. The classic local untangling step
/// (e.g. Freitag & Plassmann 2000), for what the held ring's layout left.
fn untangle(triangles: &[[u32; 3]], vertex_faces: &Csr, uv: &mut [[f64; 2]]) {
    let mut clip = Vec::new();
    let mut next = Vec::new();
    for _ in 0..UNTANGLE_PASSES {
        let bad = flipped_vertices(triangles, uv);
        if bad.is_empty() {
            return;
        }
        let mut moved = false;
        for &v in &bad {
            let fan = vertex_faces.row(v as usize);
            // the opposite edge (a, b) of each triangle, counter-clockwise
            // after v
            let opposite = |f: &u32| {
                let t = triangles[*f as usize];
                let k = t.iter().position(|&w| w == v).expect("a face of v");
                (uv[t[(k + 1) % 3] as usize], uv[t[(k + 2) % 3] as usize])
            };
            let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
            for f in fan {
                let (a, b) = opposite(f);
                for p in [a, b] {
                    lo = [lo[0].min(p[0]), lo[1].min(p[1])];
                    hi = [hi[0].max(p[0]), hi[1].max(p[1])];
                }
            }
            clip.clear();
            clip.extend([lo, [hi[0], lo[1]], hi, [lo[0], hi[1]]]);
            for f in fan {
                let (a, b) = opposite(f);
                let e = sub2(b, a);
                // keep p with cross(b − a, p − a) > margin: a margin of a
                // thousandth of the edge's length squared keeps the
                // triangle clear of degenerate
                let margin = 1e-3 * (e[0] * e[0] + e[1] * e[1]);
                let side = |p: [f64; 2]| cross2(e, sub2(p, a)) - margin;
                next.clear();
                for k in 0..clip.len() {
                    let (p, q) = (clip[k], clip[(k + 1) % clip.len()]);
                    let (sp, sq) = (side(p), side(q));
                    if sp > 0.0 {
                        next.push(p);
                    }
                    if (sp > 0.0) != (sq > 0.0) {
                        let t = sp / (sp - sq);
                        next.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
                    }
                }
                std::mem::swap(&mut clip, &mut next);
                if clip.is_empty() {
                    break;
                }
            }
            if clip.len() >= 3 {
                let k = clip.len() as f64;
                let c = clip
                    .iter()
                    .fold([0.0, 0.0], |c, p| [c[0] + p[0] / k, c[1] + p[1] / k]);
                uv[v as usize] = c;
                moved = true;
            }
        }
        if !moved {
            return;
        }
    }
}

/// The vertices of the triangles not positively oriented in `uv`, sorted,
/// each once.
fn flipped_vertices(triangles: &[[u32; 3]], uv: &[[f64; 2]]) -> Vec<u32> {
    let mut vertices: Vec<u32> = triangles
        .iter()
        .filter(|t| !positive(t, uv))
        .flatten()
        .copied()
        .collect();
    vertices.sort_unstable();
    vertices.dedup();
    vertices
}

/// Whether triangle `t` has a positive signed area in `uv`.
fn positive(t: &[u32; 3], uv: &[[f64; 2]]) -> bool {
    let [a, b, c] = t.map(|v| uv[v as usize]);
    cross2(sub2(b, a), sub2(c, a)) > 0.0
}

/// Per vertex, its distance in edges from the nearest of `seeds` (sorted),
/// counted up to `limit` (farther ones get `limit`).
fn hops_from(seeds: &[u32], neighbours: &Csr, limit: u32) -> Vec<u32> {
    let mut hops = vec![limit; neighbours.rows()];
    let mut front = seeds.to_vec();
    for &v in seeds {
        hops[v as usize] = 0;
    }
    for d in 1..limit {
        let mut next = Vec::new();
        for &v in &front {
            for &w in neighbours.row(v as usize) {
                if hops[w as usize] == limit {
                    hops[w as usize] = d;
                    next.push(w);
                }
            }
        }
        front = next;
    }
    hops
}

/// `uv` with every vertex of `free` (sorted) moved to the average of its
/// neighbours, the others held: Tutte's uniform weights on the free
/// vertices alone (`L_ii` = degree, `L_ij = −1` between free neighbours,
/// the held neighbours on the right-hand side). `None` when the solve
/// fails.
fn lay_out(free: &[u32], neighbours: &Csr, uv: &[[f64; 2]]) -> Option<Vec<[f64; 2]>> {
    let m = free.len();
    let local = |v: u32| free.binary_search(&v).ok();
    let mut system = Assembly::new(m, |c, rows| {
        rows.push(c);
        let start = rows.len();
        let row = neighbours.row(free[c] as usize);
        rows.extend(row.iter().filter_map(|&w| local(w)).filter(|&k| k > c));
        rows[start..].sort_unstable();
    });
    let mut rhs = Mat::<f64>::zeros(m, 2);
    for (c, &v) in free.iter().enumerate() {
        let row = neighbours.row(v as usize);
        system.add(c, c, row.len() as f64);
        for &w in row {
            match local(w) {
                Some(k) if k > c => system.add(c, k, -1.0),
                Some(_) => {}
                None => {
                    rhs[(c, 0)] += uv[w as usize][0];
                    rhs[(c, 1)] += uv[w as usize][1];
                }
            }
        }
    }
    let factor = Factored::new(&system).ok()?;
    factor.solve_in_place(&mut rhs, &mut factor.scratch(2));
    let mut laid = uv.to_vec();
    for (c, &v) in free.iter().enumerate() {
        laid[v as usize] = [rhs[(c, 0)], rhs[(c, 1)]];
    }
    Some(laid)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::topology::Topology;
    use crate::topology::tests::grid;

    #[test]
    fn a_vertex_pulled_across_its_ring_goes_back_to_the_middle() {
        // a plane grid laid out as it is, one interior vertex dragged past
        // its neighbours (its fan flips): laid out again at the average of
        // its ring, which on a regular grid is where it was
        let mesh = grid(5, 5);
        let topo = Topology::build(&mesh);
        let mut uv: Vec<[f64; 2]> = mesh.positions.iter().map(|p| [p[0], p[1]]).collect();
        let v = (0..uv.len())
            .find(|&v| !topo.boundary_vertex[v] && uv[v] == [2.0, 2.0])
            .expect("the grid has a vertex at (2, 2)");
        uv[v] = [3.6, 2.5];
        assert!(mesh.triangles.iter().any(|t| !positive(t, &uv)));
        let fixed = unflip(&mesh.triangles, &topo, &uv).expect("a one-vertex fold is repaired");
        assert!(mesh.triangles.iter().all(|t| positive(t, &fixed)));
        // only the flipped triangles' vertices moved, the ring around held;
        // the grid's coordinates are harmonic for Tutte's uniform weights
        // (six neighbours, opposite in pairs), so the vertices laid out
        // again land where the plane has them
        let moved = (0..uv.len()).filter(|&w| fixed[w] != uv[w]).count();
        assert!(fixed[v] != uv[v] && moved <= 7, "{moved} moved");
        for (w, p) in fixed.iter().enumerate() {
            let d = sub2(*p, [mesh.positions[w][0], mesh.positions[w][1]]);
            assert!(d[0].hypot(d[1]) < 1e-12, "{w}: {p:?}");
        }
    }

    #[test]
    fn a_vertex_outside_its_fans_kernel_is_moved_into_it() {
        // a fan around vertex 4 whose ring is an arrowhead (concave at
        // vertex 1): vertex 4 below the notch flips the two triangles at
        // it; the kernel (above the notch) is not empty, and untangling
        // leaves every triangle positively oriented
        let triangles = [[4, 0, 1], [4, 1, 2], [4, 2, 3], [4, 3, 0]];
        let mut uv = [
            [-2.0, -1.0],
            [0.0, -0.2],
            [2.0, -1.0],
            [0.0, 2.0],
            [0.0, -0.6],
        ];
        let flipped = |uv: &[[f64; 2]]| triangles.iter().filter(|t| !positive(t, uv)).count();
        assert_eq!(flipped(&uv), 2);
        let mesh = crate::mesh::Mesh::new(
            uv.iter().map(|p| [p[0], p[1], 0.0]).collect(),
            triangles.to_vec(),
        );
        let topo = Topology::build(&mesh);
        untangle(&triangles, &topo.vertex_faces, &mut uv);
        assert_eq!(flipped(&uv), 0, "{uv:?}");
    }

    #[test]
    fn a_pattern_with_nothing_flipped_or_everything_flipped_is_left_alone() {
        let mesh = grid(4, 4);
        let topo = Topology::build(&mesh);
        let uv: Vec<[f64; 2]> = mesh.positions.iter().map(|p| [p[0], p[1]]).collect();
        assert_eq!(unflip(&mesh.triangles, &topo, &uv), None);
        // mirrored: every triangle flipped, a repair of the whole piece
        // (more than half of it), which is left to Tutte's start
        let mirrored: Vec<[f64; 2]> = uv.iter().map(|p| [-p[0], p[1]]).collect();
        assert_eq!(unflip(&mesh.triangles, &topo, &mirrored), None);
    }
}
