//! The one sparse linear solve both LSCM and ARAP need: a symmetric positive
//! definite matrix, assembled once on a pattern known from the mesh
//! ([`Assembly`]), factored once with faer's sparse Cholesky (`L Lᵀ`,
//! AMD-ordered), then reused for every right-hand side (ARAP solves against
//! the same factor in every iteration).
//!
//! The pattern is built straight from the vertex adjacency instead of from
//! triplets: on a 1M-triangle disk, faer's triplet assembly (a sort of 24M
//! triplets) took 0.85 s of the LSCM's 4 s and 0.27 s of ARAP's factor.
//!
//! Each triangular solve runs sequentially: measured on the 2-core machine,
//! faer's parallel supernodal solve was an order of magnitude slower than
//! the sequential one for these Laplacians (small supernodes, thread
//! hand-offs dominate). Instead, the columns of a large right-hand side
//! (ARAP's u and v) are solved side by side on rayon threads, one
//! sequential solve each. The factorisation uses faer's parallelism only
//! from 100k unknowns on; below, the parallelism is a level up (LSCM and
//! ARAP's factor side by side, segments side by side). Measured: SLIM on
//! mannequin-devil whole (with its 2n × 2n proxy of the time, a 52k-unknown
//! factorisation per iteration) took 5.0 s with faer's parallel
//! factorisation against 2.3 s sequential (the threads spent their time
//! handing off small supernodes), while the 100k-triangle disk (LSCM: 100k
//! unknowns) took 402 ms with it and 509 ms without.
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::cholesky::llt::factor::LltRegularization;
use faer::sparse::linalg::cholesky::{SymbolicCholesky, factorize_symbolic_cholesky};
use faer::sparse::{SparseColMatRef, SymbolicSparseColMatRef};
use faer::{Conj, Mat, Par, Side};
use rayon::prelude::*;
use std::sync::{Arc, OnceLock};

use super::FlattenError;
use crate::topology::Csr;

/// Unknowns below which the columns are solved one after the other (the
/// thread hand-off costs more than the solve).
const PAR_MIN_UNKNOWNS: usize = 20_000;

/// Unknowns below which the factorisation runs on one thread.
const PAR_MIN_FACTOR: usize = 100_000;

/// Scratch memory for [`Factored::solve_in_place`]: one buffer per column
/// when the columns are solved in parallel, else one for all.
pub struct Scratch(Vec<MemBuffer>);

/// A symmetric matrix being assembled on a fixed sparsity pattern: its lower
/// triangle by columns, each column's rows sorted with the diagonal first.
pub struct Assembly {
    col_ptr: Vec<usize>,
    rows: Vec<usize>,
    values: Vec<f64>,
}

impl Assembly {
    /// The `n × n` pattern whose column `c` holds the rows `column(c, rows)`
    /// appends: strictly increasing, the first one `c`.
    pub fn new(n: usize, mut column: impl FnMut(usize, &mut Vec<usize>)) -> Self {
        let mut col_ptr = Vec::with_capacity(n + 1);
        let mut rows = Vec::new();
        col_ptr.push(0);
        for c in 0..n {
            let start = rows.len();
            column(c, &mut rows);
            debug_assert_eq!(
                rows.get(start),
                Some(&c),
                "column {c} starts at its diagonal"
            );
            debug_assert!(rows[start..].windows(2).all(|w| w[0] < w[1]));
            col_ptr.push(rows.len());
        }
        let values = vec![0.0; rows.len()];
        Self {
            col_ptr,
            rows,
            values,
        }
    }

    /// The pattern of a matrix over the mesh's vertices (a Laplacian): column
    /// `a` holds `a` and `a`'s higher neighbours in `neighbours` (the vertex
    /// adjacency, sorted rows).
    pub fn on_mesh(neighbours: &Csr) -> Self {
        Self::new(neighbours.rows(), |a, rows| {
            push_lower_column(neighbours, a, 0, rows)
        })
    }

    /// Adds `value` to entries `(i, j)` and `(j, i)` (once on the diagonal).
    /// The entry must be in the pattern: the pattern and the terms come
    /// from the same triangles.
    #[inline]
    pub fn add(&mut self, i: usize, j: usize, value: f64) {
        let (r, c) = (i.max(j), i.min(j));
        let (start, end) = (self.col_ptr[c], self.col_ptr[c + 1]);
        let k = self.rows[start..end]
            .binary_search(&r)
            .unwrap_or_else(|_| unreachable!("entry ({r}, {c}) is not in the pattern"));
        self.values[start + k] += value;
    }

    /// Fixes the unknowns `pinned` (a flag per unknown): their rows and
    /// columns become the identity, and the entries taken out are returned
    /// as `(free row, pinned unknown, coefficient)`, which a right-hand side
    /// must move over: `b[row] −= coefficient · x[pinned]`, `b[pinned] = x[pinned]`.
    /// The pattern is kept (explicit zeros), so the ordering sees the mesh.
    pub fn pin(&mut self, pinned: &[bool]) -> Vec<(usize, usize, f64)> {
        let mut taken = Vec::new();
        for c in 0..self.col_ptr.len() - 1 {
            for k in self.col_ptr[c]..self.col_ptr[c + 1] {
                let r = self.rows[k];
                if r == c {
                    if pinned[c] {
                        self.values[k] = 1.0;
                    }
                } else if pinned[r] != pinned[c] {
                    let (free, fixed) = if pinned[c] { (r, c) } else { (c, r) };
                    taken.push((free, fixed, self.values[k]));
                    self.values[k] = 0.0;
                } else if pinned[r] {
                    self.values[k] = 0.0;
                }
            }
        }
        taken
    }

    /// All entries back to zero, the pattern kept (to assemble again).
    pub fn clear(&mut self) {
        self.values.fill(0.0);
    }

    fn n(&self) -> usize {
        self.col_ptr.len() - 1
    }

    fn matrix(&self) -> SparseColMatRef<'_, usize, f64> {
        let n = self.n();
        SparseColMatRef::new(
            SymbolicSparseColMatRef::new_checked(n, n, &self.col_ptr, None, &self.rows),
            &self.values,
        )
    }
}

fn solver_error(n: usize, what: &str, e: &dyn std::fmt::Debug) -> FlattenError {
    FlattenError::Solver(format!("{what} of the {n}×{n} matrix failed: {e:?}"))
}

/// Appends the rows of a mesh-pattern column for the unknowns `offset + v`:
/// `offset + a`, then `offset + b` for the neighbours `b > a`.
pub fn push_lower_column(neighbours: &Csr, a: usize, offset: usize, rows: &mut Vec<usize>) {
    rows.push(offset + a);
    let row = neighbours.row(a);
    let higher = row.partition_point(|&b| (b as usize) <= a);
    rows.extend(row[higher..].iter().map(|&b| offset + b as usize));
}

/// Solves the pinned 2-column system `assembly` (pinned by
/// [`Assembly::pin`], which took out the couplings `taken`) for a map
/// into the plane: `x` holds the pinned unknowns' positions (its other
/// rows are not read); the result is every unknown's position.
pub fn solve_pinned(
    analysis: &Analysis,
    assembly: &Assembly,
    taken: &[(usize, usize, f64)],
    mut x: Mat<f64>,
) -> Result<Vec<[f64; 2]>, FlattenError> {
    for &(row, fixed, c) in taken {
        for d in 0..2 {
            let value = x[(fixed, d)];
            x[(row, d)] -= c * value;
        }
    }
    let system = Factored::analysed(analysis, assembly)?;
    system.solve_in_place(&mut x, &mut system.scratch(2));
    Ok((0..x.nrows()).map(|v| [x[(v, 0)], x[(v, 1)]]).collect())
}

/// The symbolic analysis of one sparsity pattern (its AMD ordering, the
/// elimination tree, the factor's pattern), made by the first
/// factorisation on it and shared by every later one. A piece's ARAP,
/// Tutte and SLIM systems and every seam hold's all have the pattern of
/// [`Assembly::on_mesh`] on its vertex adjacency. Measured on
/// mannequin-devil (`perf`, release): symbolic analyses were 8.3 % of the
/// job's samples with one per solver, 4.4 % shared (what is left is
/// LSCM's 2n × 2n system and each piece's first); the job's CPU time moved
/// less than its run-to-run noise. AMD is deterministic, so the factors
/// are the same bit for bit.
#[derive(Default)]
pub struct Analysis(OnceLock<Arc<SymbolicCholesky<usize>>>);

impl Analysis {
    /// The analysis of `assembly`'s pattern: made now if this has none,
    /// else the one made before, which must be of the same pattern.
    fn of(&self, assembly: &Assembly) -> Result<Arc<SymbolicCholesky<usize>>, FlattenError> {
        if let Some(symbolic) = self.0.get() {
            debug_assert_eq!(symbolic.nrows(), assembly.n());
            return Ok(Arc::clone(symbolic));
        }
        let n = assembly.n();
        let symbolic = factorize_symbolic_cholesky(
            assembly.matrix().symbolic(),
            Side::Lower,
            Default::default(),
            Default::default(),
        )
        .map_err(|e| solver_error(n, "symbolic Cholesky", &e))?;
        // Two threads may both have analysed it: the same result, one kept.
        Ok(Arc::clone(self.0.get_or_init(|| Arc::new(symbolic))))
    }
}

/// A factored sparse SPD matrix.
pub struct Factored {
    symbolic: Arc<SymbolicCholesky<usize>>,
    values: Vec<f64>,
    n: usize,
}

impl Factored {
    /// Factor the assembled matrix. Fails when it is not numerically
    /// positive definite (a disconnected mesh, or a kernel the pins did not
    /// remove).
    pub fn new(assembly: &Assembly) -> Result<Self, FlattenError> {
        Self::analysed(&Analysis::default(), assembly)
    }

    /// [`Self::new`] on the symbolic `analysis` of the assembly's pattern
    /// (made on the first call, reused after).
    pub fn analysed(analysis: &Analysis, assembly: &Assembly) -> Result<Self, FlattenError> {
        let n = assembly.n();
        let symbolic = analysis.of(assembly)?;
        let mut values = Vec::new();
        values
            .try_reserve_exact(symbolic.len_val())
            .map_err(|e| solver_error(n, "allocating the factor", &e))?;
        values.resize(symbolic.len_val(), 0.0);
        let mut factored = Self {
            symbolic,
            values,
            n,
        };
        factored.refactor(assembly)?;
        Ok(factored)
    }

    /// Factors `assembly` again, numerically only: it must have the pattern
    /// of the matrix this was made from, whose ordering and symbolic
    /// analysis are reused (SLIM's weights change every iteration, its
    /// pattern never).
    pub fn refactor(&mut self, assembly: &Assembly) -> Result<(), FlattenError> {
        let n = self.n;
        debug_assert_eq!(assembly.n(), n);
        let par = if n >= PAR_MIN_FACTOR {
            faer::get_global_parallelism()
        } else {
            Par::Seq
        };
        let mut mem = MemBuffer::try_new(
            self.symbolic
                .factorize_numeric_llt_scratch::<f64>(par, Default::default()),
        )
        .map_err(|e| solver_error(n, "allocating scratch", &e))?;
        self.symbolic
            .factorize_numeric_llt::<f64>(
                &mut self.values,
                assembly.matrix(),
                Side::Lower,
                LltRegularization::default(),
                par,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|e| {
                FlattenError::Solver(format!(
                    "Cholesky of the {n}×{n} matrix failed ({e:?}): the segment is not connected, or its triangles are too thin for the solve (slivers whose angles are within rounding of 0° or 180°)"
                ))
            })?;
        Ok(())
    }

    /// Scratch memory for solving with `ncols` right-hand sides; allocate
    /// once, reuse for every solve.
    pub fn scratch(&self, ncols: usize) -> Scratch {
        let ncols = ncols.max(1);
        Scratch(if self.parallel(ncols) {
            (0..ncols)
                .map(|_| MemBuffer::new(self.symbolic.solve_in_place_scratch::<f64>(1, Par::Seq)))
                .collect()
        } else {
            vec![MemBuffer::new(
                self.symbolic.solve_in_place_scratch::<f64>(ncols, Par::Seq),
            )]
        })
    }

    /// Whether `ncols` columns are solved one per thread: for large systems
    /// (below, one pass over the factor for all columns is faster).
    fn parallel(&self, ncols: usize) -> bool {
        self.n >= PAR_MIN_UNKNOWNS && ncols > 1
    }

    /// Solve `A x = b` for the columns of `rhs` (length `n` each), in place;
    /// the columns in parallel when the system is large. `scratch` must come
    /// from [`Self::scratch`] for as many columns.
    pub fn solve_in_place(&self, rhs: &mut Mat<f64>, scratch: &mut Scratch) {
        debug_assert_eq!(rhs.nrows(), self.n);
        let llt = faer::sparse::linalg::cholesky::LltRef::new(&self.symbolic, &self.values);
        let solve = |cols: faer::MatMut<'_, f64>, buf: &mut MemBuffer| {
            llt.solve_in_place_with_conj(Conj::No, cols, Par::Seq, MemStack::new(buf));
        };
        if !self.parallel(rhs.ncols()) {
            solve(rhs.as_mut(), &mut scratch.0[0]);
            return;
        }
        debug_assert!(scratch.0.len() >= rhs.ncols());
        let mut columns: Vec<faer::MatMut<'_, f64>> = Vec::with_capacity(rhs.ncols());
        let mut rest = rhs.as_mut();
        while rest.ncols() > 0 {
            let (col, tail) = rest.split_at_col_mut(1);
            columns.push(col);
            rest = tail;
        }
        columns
            .into_par_iter()
            .zip(scratch.0.par_iter_mut())
            .for_each(|(col, buf)| solve(col, buf));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_small_spd_system_and_rejects_a_singular_one() {
        // [[4,1],[1,3]] x = [1,2]  ->  x = [1/11, 7/11]
        let mut a = Assembly::new(2, |c, rows| rows.extend(c..2));
        a.add(0, 0, 4.0);
        a.add(0, 1, 1.0);
        a.add(1, 1, 2.0);
        a.add(1, 1, 1.0); // terms are summed
        let f = Factored::new(&a).unwrap();
        let mut b = Mat::from_fn(2, 1, |i, _| [1.0, 2.0][i]);
        let mut scratch = f.scratch(1);
        f.solve_in_place(&mut b, &mut scratch);
        assert!((b[(0, 0)] - 1.0 / 11.0).abs() < 1e-14);
        assert!((b[(1, 0)] - 7.0 / 11.0).abs() < 1e-14);
        // a graph Laplacian without a pin is singular
        let mut a = Assembly::new(2, |c, rows| rows.extend(c..2));
        a.add(0, 0, 1.0);
        a.add(0, 1, -1.0);
        a.add(1, 1, 1.0);
        let mut pinned = Assembly::new(2, |c, rows| rows.extend(c..2));
        pinned.add(0, 0, 1.0);
        pinned.add(0, 1, -1.0);
        pinned.add(1, 1, 1.0);
        assert!(Factored::new(&a).is_err());
        // pinning x0 = 3 makes it regular: x1 − x0 = 0 gives x1 = 3
        let taken = pinned.pin(&[true, false]);
        assert_eq!(taken, vec![(1, 0, -1.0)]);
        let f = Factored::new(&pinned).unwrap();
        let mut b = Mat::from_fn(2, 1, |i, _| [3.0, 0.0][i]);
        for &(row, fixed, c) in &taken {
            let x = b[(fixed, 0)];
            b[(row, 0)] -= c * x;
        }
        f.solve_in_place(&mut b, &mut f.scratch(1));
        assert_eq!(b[(0, 0)], 3.0);
        assert!((b[(1, 0)] - 3.0).abs() < 1e-14);
    }

    #[test]
    fn matrices_of_one_pattern_factored_on_one_analysis_solve_exactly() {
        // [[4,1],[1,3]] x = [1,2] -> [1/11, 7/11]; [[2,-1],[-1,2]] x = [1,1]
        // -> [1, 1]: the second is factored on the first one's analysis
        let analysis = Analysis::default();
        let matrix = |d0: f64, off: f64, d1: f64| {
            let mut a = Assembly::new(2, |c, rows| rows.extend(c..2));
            a.add(0, 0, d0);
            a.add(0, 1, off);
            a.add(1, 1, d1);
            a
        };
        let solve = |a: &Assembly, b: [f64; 2]| {
            let f = Factored::analysed(&analysis, a).unwrap();
            let mut b = Mat::from_fn(2, 1, |i, _| b[i]);
            f.solve_in_place(&mut b, &mut f.scratch(1));
            [b[(0, 0)], b[(1, 0)]]
        };
        let x = solve(&matrix(4.0, 1.0, 3.0), [1.0, 2.0]);
        assert!(
            analysis.0.get().is_some(),
            "the first factorisation analyses"
        );
        assert!((x[0] - 1.0 / 11.0).abs() < 1e-14 && (x[1] - 7.0 / 11.0).abs() < 1e-14);
        let y = solve(&matrix(2.0, -1.0, 2.0), [1.0, 1.0]);
        assert!(
            (y[0] - 1.0).abs() < 1e-14 && (y[1] - 1.0).abs() < 1e-14,
            "{y:?}"
        );
    }
}
