//! The one sparse linear solve both LSCM and ARAP need: a symmetric positive
//! definite matrix, assembled once from triplets, factored once with faer's
//! sparse Cholesky (`L Lᵀ`, AMD-ordered), then reused for every right-hand
//! side (ARAP solves against the same factor in every iteration).
use faer::linalg::solvers::Solve;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, Side};

use super::FlattenError;

/// A factored sparse SPD matrix.
pub struct Factored {
    llt: faer::sparse::linalg::solvers::Llt<usize, f64>,
    n: usize,
}

impl Factored {
    /// Factor the `n × n` matrix given by `lower` (row ≥ col; duplicates are
    /// summed). Fails when the matrix is not numerically positive definite
    /// (a disconnected mesh, or a kernel the pins did not remove).
    pub fn new(n: usize, lower: &[Triplet<usize, usize, f64>]) -> Result<Self, FlattenError> {
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, lower)
            .map_err(|e| FlattenError::Solver(format!("assembling the {n}×{n} matrix: {e:?}")))?;
        let llt = a.sp_cholesky(Side::Lower).map_err(|e| {
            FlattenError::Solver(format!(
                "Cholesky of the {n}×{n} matrix failed ({e:?}): the segment is probably not connected"
            ))
        })?;
        Ok(Self { llt, n })
    }

    /// Solve `A x = b` for the columns of `rhs` (length `n` each), in place.
    pub fn solve_in_place(&self, rhs: &mut Mat<f64>) {
        debug_assert_eq!(rhs.nrows(), self.n);
        self.llt.solve_in_place(rhs.as_mut());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_small_spd_system_and_rejects_a_singular_one() {
        // [[4,1],[1,3]] x = [1,2]  ->  x = [1/11, 7/11]
        let t = [
            Triplet::new(0, 0, 4.0),
            Triplet::new(1, 0, 1.0),
            Triplet::new(1, 1, 2.0),
            Triplet::new(1, 1, 1.0), // duplicates are summed
        ];
        let f = Factored::new(2, &t).unwrap();
        let mut b = Mat::from_fn(2, 1, |i, _| [1.0, 2.0][i]);
        f.solve_in_place(&mut b);
        assert!((b[(0, 0)] - 1.0 / 11.0).abs() < 1e-14);
        assert!((b[(1, 0)] - 7.0 / 11.0).abs() < 1e-14);
        // a graph Laplacian without a pin is singular
        let t = [
            Triplet::new(0, 0, 1.0),
            Triplet::new(1, 0, -1.0),
            Triplet::new(1, 1, 1.0),
        ];
        assert!(Factored::new(2, &t).is_err());
    }
}
