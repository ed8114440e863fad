//! Least squares conformal maps (Lévy et al. 2002) with a free boundary: the
//! start of the flattening.
//!
//! The conformal energy of a piecewise-linear map `(u, v)` is
//! `E_C = E_D(u) + E_D(v) − A(u, v)` (Desbrun et al. 2002 / Mullen et al. 2008):
//! the Dirichlet energies (cotangent Laplacian) minus the signed 2D area, and
//! the area is a sum over the boundary edges only, `½ Σ_{i→j} (u_i v_j − u_j v_i)`,
//! because every interior edge is walked once in each direction. `E_C ≥ 0`
//! with a kernel made of the similarity transforms (translations, rotations,
//! scalings), so pinning two vertices makes the system positive definite and
//! one sparse Cholesky solves it. The two pins are the farthest pair of
//! boundary vertices (approximately: two sweeps), placed at their 3D distance;
//! the result is then rescaled so its area equals the 3D area.
use faer::Mat;

use super::FlattenError;
use super::frames::{Frame, cross2};
use super::solve::{Assembly, Factored, push_lower_column};
use crate::geometry::dist3;
use crate::topology::Csr;

/// The two pins: an approximately farthest pair of boundary vertices
/// (farthest from an arbitrary boundary vertex, then farthest from that).
pub fn farthest_boundary_pair(positions: &[[f64; 3]], boundary: &[u32]) -> Option<(u32, u32)> {
    let first = *boundary.first()?;
    let farthest = |from: u32| {
        let p = positions[from as usize];
        boundary
            .iter()
            .copied()
            .max_by(|&a, &b| {
                dist3(positions[a as usize], p).total_cmp(&dist3(positions[b as usize], p))
            })
            .unwrap_or(from)
    };
    let i = farthest(first);
    let j = farthest(i);
    (i != j).then_some((i, j))
}

/// LSCM of a disk: one UV per vertex, at the 3D area. `frames[t]` is
/// triangle `t` laid flat; `min_area` floors the areas in the cotangents;
/// `boundary` is the boundary loop in the direction of its half-edges (the
/// interior on the left, as [`crate::topology::Topology`] gives it);
/// `neighbours` is the vertex adjacency (sorted rows, as the topology gives
/// it), the pattern of the system.
pub fn lscm(
    positions: &[[f64; 3]],
    triangles: &[[u32; 3]],
    frames: &[Frame],
    min_area: f64,
    boundary: &[u32],
    neighbours: &Csr,
) -> Result<Vec<[f64; 2]>, FlattenError> {
    let n = positions.len();
    let (p0, p1) = farthest_boundary_pair(positions, boundary).ok_or(FlattenError::NoBoundary)?;
    let d = dist3(positions[p0 as usize], positions[p1 as usize]);

    // Unknowns: u of vertex a is a, v of vertex a is n + a. The area term
    // couples u of a boundary vertex with v of its two boundary neighbours.
    let mut along = vec![[u32::MAX; 2]; n];
    for (k, &i) in boundary.iter().enumerate() {
        let j = boundary[(k + 1) % boundary.len()];
        along[i as usize][0] = j;
        along[j as usize][1] = i;
    }
    let mut system = Assembly::new(2 * n, |c, rows| {
        let (a, off) = if c < n { (c, 0) } else { (c - n, n) };
        push_lower_column(neighbours, a, off, rows);
        if off == 0 && along[a][0] != u32::MAX {
            let [next, prev] = along[a].map(|b| n + b as usize);
            rows.push(next.min(prev));
            if next != prev {
                rows.push(next.max(prev));
            }
        }
    });
    // Dirichlet energies: E_D(u) = ½ uᵀ L u with L_ij = −½ Σ cot of the
    // angles opposite edge ij, the same L for u and v.
    for (t, f) in triangles.iter().zip(frames) {
        let cot = f.cotangents(min_area);
        for (k, c) in cot.iter().enumerate() {
            let (i, j) = (f_at(t, k + 1), f_at(t, k + 2));
            let w = 0.5 * c;
            for off in [0, n] {
                system.add(off + i, off + i, w);
                system.add(off + j, off + j, w);
                system.add(off + i, off + j, -w);
            }
        }
    }
    // Minus the signed area ½ xᵀ M x: for i → j on the boundary,
    // M[u_i][v_j] = +½ and M[u_j][v_i] = −½ (symmetrised).
    for (k, &i) in boundary.iter().enumerate() {
        let j = boundary[(k + 1) % boundary.len()] as usize;
        let i = i as usize;
        system.add(i, n + j, -0.5);
        system.add(j, n + i, 0.5);
    }
    // The pins: p0 at the origin, p1 at (d, 0).
    let (p0, p1) = (p0 as usize, p1 as usize);
    let mut x = Mat::<f64>::zeros(2 * n, 1);
    x[(p1, 0)] = d;
    let mut pinned = vec![false; 2 * n];
    for dof in [p0, n + p0, p1, n + p1] {
        pinned[dof] = true;
    }
    for (row, fixed, c) in system.pin(&pinned) {
        let value = x[(fixed, 0)];
        x[(row, 0)] -= c * value;
    }
    let system = Factored::new(&system)?;
    system.solve_in_place(&mut x, &mut system.scratch(1));

    let mut uv: Vec<[f64; 2]> = (0..n).map(|v| [x[(v, 0)], x[(n + v, 0)]]).collect();
    // Rescale to the 3D area (the pins fixed a chord length, not a scale).
    let (mut a2, mut a3) = (0.0, 0.0);
    for (t, f) in triangles.iter().zip(frames) {
        let [a, b, c] = [uv[t[0] as usize], uv[t[1] as usize], uv[t[2] as usize]];
        a2 += 0.5 * cross2([b[0] - a[0], b[1] - a[1]], [c[0] - a[0], c[1] - a[1]]);
        a3 += f.area;
    }
    if !(a2 > 0.0 && a3 > 0.0 && a2.is_finite()) {
        return Err(FlattenError::Solver(format!(
            "LSCM gave a 2D area of {a2:e} for a 3D area of {a3:e}"
        )));
    }
    let s = (a3 / a2).sqrt();
    for p in &mut uv {
        p[0] *= s;
        p[1] *= s;
    }
    Ok(uv)
}

#[inline]
fn f_at(t: &[u32; 3], k: usize) -> usize {
    t[k % 3] as usize
}
