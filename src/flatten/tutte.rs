//! Tutte's embedding (Tutte 1963; Floater 1997 for any positive weights):
//! the boundary loop on a circle, spaced by arc length, and every interior
//! vertex at the average of its neighbours. For a disk this is bijective
//! onto the convex polygon: no triangle flips and the boundary cannot cross
//! itself. It is the start of the injective fallback ([`super::arap`]'s
//! guarded run), used when ARAP from the LSCM start folds a pattern.
use faer::Mat;

use super::FlattenError;
use super::solve::{Analysis, Assembly, solve_pinned};
use crate::geometry::dist3;
use crate::topology::Csr;

/// Tutte's embedding with uniform weights, the circle's area equal to
/// `area` (the scale ARAP then starts from). `boundary` runs with the
/// interior on its left, so the circle is walked counter-clockwise.
/// `analysis`: the symbolic analysis of the mesh's pattern, shared with
/// the piece's other solvers.
pub fn tutte(
    positions: &[[f64; 3]],
    boundary: &[u32],
    neighbours: &Csr,
    area: f64,
    analysis: &Analysis,
) -> Result<Vec<[f64; 2]>, FlattenError> {
    let n = positions.len();
    if boundary.len() < 3 {
        return Err(FlattenError::NoBoundary);
    }
    let radius = (area / std::f64::consts::PI).sqrt();
    let lengths: Vec<f64> = (0..boundary.len())
        .map(|k| {
            let (a, b) = (boundary[k], boundary[(k + 1) % boundary.len()]);
            dist3(positions[a as usize], positions[b as usize])
        })
        .collect();
    let perimeter: f64 = lengths.iter().sum();
    let mut x = Mat::<f64>::zeros(n, 2);
    let mut pinned = vec![false; n];
    let mut walked = 0.0;
    for (&v, &l) in boundary.iter().zip(&lengths) {
        let angle = std::f64::consts::TAU * walked / perimeter;
        x[(v as usize, 0)] = radius * angle.cos();
        x[(v as usize, 1)] = radius * angle.sin();
        pinned[v as usize] = true;
        walked += l;
    }
    // L_ii = degree, L_ij = −1: the graph Laplacian, boundary rows fixed.
    let mut system = Assembly::on_mesh(neighbours);
    for a in 0..n {
        for &b in neighbours.row(a) {
            if (b as usize) > a {
                system.add(a, a, 1.0);
                system.add(b as usize, b as usize, 1.0);
                system.add(a, b as usize, -1.0);
            }
        }
    }
    let taken = system.pin(&pinned);
    solve_pinned(analysis, &system, &taken, x)
}
