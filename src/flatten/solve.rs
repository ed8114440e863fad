//! The one sparse linear solve both LSCM and ARAP need: a symmetric positive
//! definite matrix, assembled once from triplets, factored once with faer's
//! sparse Cholesky (`L Lᵀ`, AMD-ordered), then reused for every right-hand
//! side (ARAP solves against the same factor in every iteration).
//!
//! Each triangular solve runs sequentially: measured on the 2-core machine,
//! faer's parallel supernodal solve was an order of magnitude slower than
//! the sequential one for these Laplacians (small supernodes, thread
//! hand-offs dominate). Instead, the columns of a large right-hand side
//! (ARAP's u and v) are solved side by side on rayon threads, one
//! sequential solve each. The factorisation uses faer's global
//! parallelism.
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{SymbolicCholesky, factorize_symbolic_cholesky};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, Mat, Par, Side};
use rayon::prelude::*;

use super::FlattenError;

/// Unknowns below which the columns are solved one after the other (the
/// thread hand-off costs more than the solve).
const PAR_MIN_UNKNOWNS: usize = 20_000;

/// Scratch memory for [`Factored::solve_in_place`], one buffer per column.
pub struct Scratch(Vec<MemBuffer>);

/// A factored sparse SPD matrix.
pub struct Factored {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
    n: usize,
}

impl Factored {
    /// Factor the `n × n` matrix given by `lower` (row ≥ col; duplicates are
    /// summed). Fails when the matrix is not numerically positive definite
    /// (a disconnected mesh, or a kernel the pins did not remove).
    pub fn new(n: usize, lower: &[Triplet<usize, usize, f64>]) -> Result<Self, FlattenError> {
        let solver = |what: &str, e: &dyn std::fmt::Debug| {
            FlattenError::Solver(format!("{what} of the {n}×{n} matrix failed: {e:?}"))
        };
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, lower)
            .map_err(|e| solver("assembly", &e))?;
        let symbolic = factorize_symbolic_cholesky(
            a.symbolic(),
            Side::Lower,
            Default::default(),
            Default::default(),
        )
        .map_err(|e| solver("symbolic Cholesky", &e))?;
        let mut values = Vec::new();
        values
            .try_reserve_exact(symbolic.len_val())
            .map_err(|e| solver("allocating the factor", &e))?;
        values.resize(symbolic.len_val(), 0.0);
        let par = faer::get_global_parallelism();
        let mut mem = MemBuffer::try_new(
            symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()),
        )
        .map_err(|e| solver("allocating scratch", &e))?;
        symbolic
            .factorize_numeric_llt::<f64>(
                &mut values,
                a.as_ref(),
                Side::Lower,
                LltRegularization::default(),
                par,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|e| {
                FlattenError::Solver(format!(
                    "Cholesky of the {n}×{n} matrix failed ({e:?}): the segment is probably not connected"
                ))
            })?;
        Ok(Self {
            symbolic,
            values,
            n,
        })
    }

    /// Scratch memory for solving with `ncols` right-hand sides (one
    /// buffer per column); allocate once, reuse for every solve.
    pub fn scratch(&self, ncols: usize) -> Scratch {
        Scratch(
            (0..ncols.max(1))
                .map(|_| MemBuffer::new(self.symbolic.solve_in_place_scratch::<f64>(1, Par::Seq)))
                .collect(),
        )
    }

    /// Solve `A x = b` for the columns of `rhs` (length `n` each), in place;
    /// the columns in parallel when the system is large.
    pub fn solve_in_place(&self, rhs: &mut Mat<f64>, scratch: &mut Scratch) {
        debug_assert_eq!(rhs.nrows(), self.n);
        debug_assert!(scratch.0.len() >= rhs.ncols());
        let llt = faer::sparse::linalg::cholesky::LltRef::new(&self.symbolic, &self.values);
        let solve = |col: faer::MatMut<'_, f64>, buf: &mut MemBuffer| {
            llt.solve_in_place_with_conj(Conj::No, col, Par::Seq, MemStack::new(buf));
        };
        let mut columns: Vec<faer::MatMut<'_, f64>> = Vec::with_capacity(rhs.ncols());
        let mut rest = rhs.as_mut();
        while rest.ncols() > 0 {
            let (col, tail) = rest.split_at_col_mut(1);
            columns.push(col);
            rest = tail;
        }
        if self.n >= PAR_MIN_UNKNOWNS && columns.len() > 1 {
            columns
                .into_par_iter()
                .zip(scratch.0.par_iter_mut())
                .for_each(|(col, buf)| solve(col, buf));
        } else {
            for (col, buf) in columns.into_iter().zip(scratch.0.iter_mut()) {
                solve(col, buf);
            }
        }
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
        let mut scratch = f.scratch(1);
        f.solve_in_place(&mut b, &mut scratch);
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
