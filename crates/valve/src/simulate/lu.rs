//! A dense LU for small systems whose size is known when compiling (the valve's 7 states),
//! as a diffsol linear solver: the factors live in a fixed-size array on the stack of the
//! solver, so a solve is a fully unrolled forward and back substitution with no heap, no
//! dynamic dimension checks and no per-call bookkeeping.
//!
//! The elimination is that of diffsol's default `NalgebraLU` (nalgebra's partial-pivoting
//! LU), operation for operation: the same pivots and the same factors. The solve is its
//! column-oriented forward and back substitution, except that the back substitution
//! multiplies by reciprocal pivots stored with the factors instead of dividing by the
//! pivots: the divisions sat one after another on the Newton iteration's critical path
//! and took a fifth of the stepper's time (issue 18). Solutions therefore agree with
//! nalgebra's to rounding, not bit for bit. [`DenseLu::inverse`] makes the matrix's inverse
//! from the factors, for the fixed-size stepper's solves by one matrix–vector product
//! ([`Inverse`]).
//!
//! The kernels index their fixed-size arrays by position; a pivot is zero exactly.
#![allow(clippy::float_cmp, clippy::needless_range_loop)]

use diffsol::{
    Context, LaError, LaLinearOp, Matrix, MatrixCommon, NalgebraContext, NalgebraMat, NalgebraVec,
    Vector,
};
use diffsol_la::LinearSolver;
use diffsol_la::error::LinearSolverError;

/// LU factors `P A = L U` of an `N × N` matrix, `L` unit lower triangular, stored column
/// by column (`lu[j][i]` is row `i` of column `j`), with the row swaps in elimination order.
#[derive(Debug, Clone, Copy)]
pub(crate) struct DenseLu<const N: usize> {
    lu: [[f64; N]; N],
    /// `1 / U_ii`: the back substitution multiplies instead of dividing.
    inv_diag: [f64; N],
    /// `swaps[i]` is the row exchanged with row `i` at step `i` (`i` itself for none).
    swaps: [usize; N],
    /// The row swaps composed: row `i` of `P b` is `b[perm[i]]`.
    perm: [usize; N],
    /// A zero pivot: every solve fails.
    singular: bool,
}

impl<const N: usize> Default for DenseLu<N> {
    fn default() -> Self {
        Self {
            lu: [[0.0; N]; N],
            inv_diag: [0.0; N],
            swaps: std::array::from_fn(|i| i),
            perm: std::array::from_fn(|i| i),
            singular: true,
        }
    }
}

impl<const N: usize> DenseLu<N> {
    /// Factor the matrix whose columns are `cols` (nalgebra's `LU::new`: the first largest
    /// magnitude in the column is the pivot; a zero column is skipped, and a solve then
    /// fails on its zero diagonal).
    pub(crate) fn factor(&mut self, cols: &[[f64; N]; N]) {
        let lu = &mut self.lu;
        *lu = *cols;
        for i in 0..N {
            let mut p = i;
            let mut best = lu[i][i].abs();
            for r in i + 1..N {
                if lu[i][r].abs() > best {
                    best = lu[i][r].abs();
                    p = r;
                }
            }
            self.swaps[i] = i;
            let diag = lu[i][p];
            if diag == 0.0 {
                continue;
            }
            if p != i {
                self.swaps[i] = p;
                for col in lu.iter_mut() {
                    col.swap(i, p);
                }
            }
            let inv_diag = 1.0 / diag;
            for r in i + 1..N {
                lu[i][r] *= inv_diag;
            }
            let (left, right) = lu.split_at_mut(i + 1);
            let coeffs = &left[i];
            for col in right.iter_mut() {
                let pivot = col[i];
                for r in i + 1..N {
                    col[r] += -pivot * coeffs[r];
                }
            }
        }
        let mut perm: [usize; N] = std::array::from_fn(|i| i);
        for (i, &p) in self.swaps.iter().enumerate() {
            perm.swap(i, p);
        }
        self.perm = perm;
        self.singular = (0..N).any(|i| lu[i][i] == 0.0);
        self.inv_diag = std::array::from_fn(|i| 1.0 / lu[i][i]);
    }

    /// Solve `A x = b` in place; `false` on a zero pivot.
    #[inline(always)]
    pub(crate) fn solve(&self, b: &mut [f64; N]) -> bool {
        if self.singular {
            return false;
        }
        let lu = &self.lu;
        let mut x: [f64; N] = std::array::from_fn(|i| b[self.perm[i]]);
        for i in 0..N.saturating_sub(1) {
            let coeff = x[i];
            for r in i + 1..N {
                x[r] += -coeff * lu[i][r];
            }
        }
        for i in (0..N).rev() {
            let coeff = x[i] * self.inv_diag[i];
            x[i] = coeff;
            for r in 0..i {
                x[r] += -coeff * lu[i][r];
            }
        }
        *b = x;
        true
    }

    /// The inverse of the factored matrix (`None` on a zero pivot): `A^-1 = U^-1 L^-1 P`.
    /// The N solves of the unit vectors are done side by side, so that their substitution
    /// chains overlap; column `k` of `L^-1` is zero above row `k`, so its forward
    /// substitution starts there (a third less work than full solves), and column `k`
    /// of `U^-1 L^-1` is column `perm[k]` of the inverse.
    pub(crate) fn inverse(&self) -> Option<Inverse<N>> {
        if self.singular {
            return None;
        }
        let lu = &self.lu;
        let mut x: [[f64; N]; N] =
            std::array::from_fn(|k| std::array::from_fn(|i| f64::from(i == k)));
        for i in 0..N.saturating_sub(1) {
            for col in x.iter_mut().take(i + 1) {
                let coeff = col[i];
                for r in i + 1..N {
                    col[r] += -coeff * lu[i][r];
                }
            }
        }
        for i in (0..N).rev() {
            for col in x.iter_mut() {
                let coeff = col[i] * self.inv_diag[i];
                col[i] = coeff;
                for r in 0..i {
                    col[r] += -coeff * lu[i][r];
                }
            }
        }
        let mut cols = [[0.0; N]; N];
        for (k, col) in x.into_iter().enumerate() {
            cols[self.perm[k]] = col;
        }
        Some(Inverse { cols })
    }

    /// Solve `A^T x = b` in place: `U^T z = b`, `L^T w = z`, then undo the swaps.
    pub(crate) fn solve_transpose(&self, b: &mut [f64; N]) -> bool {
        let lu = &self.lu;
        for i in 0..N {
            let diag = lu[i][i];
            if diag == 0.0 {
                return false;
            }
            let s: f64 = (0..i).map(|r| lu[i][r] * b[r]).sum();
            b[i] = (b[i] - s) / diag;
        }
        for i in (0..N.saturating_sub(1)).rev() {
            let s: f64 = (i + 1..N).map(|r| lu[i][r] * b[r]).sum();
            b[i] -= s;
        }
        for (i, &p) in self.swaps.iter().enumerate().rev() {
            b.swap(i, p);
        }
        true
    }
}

/// The inverse of an `N × N` matrix, column by column (`cols[c][r]`), from [`DenseLu`].
///
/// A solve is one matrix–vector product, N independent sums, where the substitutions of
/// [`DenseLu::solve`] form one dependency chain of 2N − 1 multiply-adds: the chain a
/// Newton iteration waits on (issue 18). The two agree to a few units of rounding times
/// the matrix's condition number; an explicit inverse is not backward stable, which a
/// Newton correction (itself made with an outdated Jacobian) does not need.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Inverse<const N: usize> {
    cols: [[f64; N]; N],
}

impl<const N: usize> Inverse<N> {
    /// `A^-1 b`.
    #[inline(always)]
    pub(crate) fn apply(&self, b: &[f64; N]) -> [f64; N] {
        let mut x = [0.0; N];
        for (col, &bc) in self.cols.iter().zip(b) {
            for r in 0..N {
                x[r] += col[r] * bc;
            }
        }
        x
    }
}

/// [`DenseLu`] as a diffsol linear solver over nalgebra-backed matrices and vectors.
#[derive(Debug, Clone, Default)]
pub struct SmallLu<const N: usize> {
    /// The matrix diffsol writes the Newton matrix into (allocated once).
    scratch: Option<NalgebraMat<f64>>,
    lu: DenseLu<N>,
    factored: bool,
}

impl<const N: usize> SmallLu<N> {
    fn apply(
        &self,
        x: &mut NalgebraVec<f64>,
        solve: impl Fn(&DenseLu<N>, &mut [f64; N]) -> bool,
    ) -> Result<(), LaError> {
        if !self.factored {
            return Err(LinearSolverError::LuNotInitialized.into());
        }
        // One batch of N entries (the storage holds every batch).
        let data = x.inner_mut().as_mut_slice();
        if data.len() != N {
            return Err(LinearSolverError::LinearSolverMatrixVectorNotCompatible.into());
        }
        let mut b = [0.0; N];
        b.copy_from_slice(data);
        if !solve(&self.lu, &mut b) {
            return Err(LinearSolverError::LuSolveFailed.into());
        }
        data.copy_from_slice(&b);
        Ok(())
    }
}

impl<const N: usize> LinearSolver<NalgebraMat<f64>> for SmallLu<N> {
    fn set_linearisation<
        C: LaLinearOp<T = f64, V = NalgebraVec<f64>, M = NalgebraMat<f64>, C = NalgebraContext>,
    >(
        &mut self,
        op: &C,
    ) {
        let mut a = self
            .scratch
            .take()
            .unwrap_or_else(|| NalgebraMat::zeros(N, N, *op.context()));
        op.matrix_inplace(&mut a);
        // A matrix of another shape than N × N (which `set_sparsity` refuses to set up)
        // leaves the solver unfactored, and every solve then fails.
        self.factored = a.nrows() == N && a.ncols() == N && a.context().nbatch() == 1;
        if self.factored {
            let data = a.inner().as_slice();
            let cols: [[f64; N]; N] =
                std::array::from_fn(|j| std::array::from_fn(|i| data[j * N + i]));
            self.lu.factor(&cols);
        }
        self.scratch = Some(a);
    }

    fn set_sparsity<
        C: LaLinearOp<T = f64, V = NalgebraVec<f64>, M = NalgebraMat<f64>, C = NalgebraContext>,
    >(
        &mut self,
        op: &C,
    ) {
        self.factored = false;
        self.scratch =
            (op.nrows() == N && op.ncols() == N).then(|| NalgebraMat::zeros(N, N, *op.context()));
    }

    fn solve_in_place(&self, x: &mut NalgebraVec<f64>) -> Result<(), LaError> {
        self.apply(x, DenseLu::solve)
    }

    fn solve_transpose_in_place(&self, x: &mut NalgebraVec<f64>) -> Result<(), LaError> {
        self.apply(x, DenseLu::solve_transpose)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use diffsol::{DenseMatrix, NalgebraLU};

    /// `A` as a diffsol linear operator.
    struct Dense(NalgebraMat<f64>);
    impl LaLinearOp for Dense {
        type T = f64;
        type V = NalgebraVec<f64>;
        type M = NalgebraMat<f64>;
        type C = NalgebraContext;
        fn nrows(&self) -> usize {
            self.0.nrows()
        }
        fn ncols(&self) -> usize {
            self.0.ncols()
        }
        fn context(&self) -> &NalgebraContext {
            self.0.context()
        }
        fn matrix_inplace(&self, y: &mut NalgebraMat<f64>) {
            y.copy_from(&self.0);
        }
    }

    fn matrix(seed: u64, zero_first: bool) -> Dense {
        // Entries spanning many decades, like a Newton matrix of the valve.
        let mut s = seed;
        let mut next = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 10f64.powi(((s >> 3) % 9) as i32 - 4)
        };
        let mut v: Vec<f64> = (0..49).map(|_| next()).collect();
        if zero_first {
            v[0] = 0.0;
        }
        Dense(NalgebraMat::from_vec(7, 7, v, NalgebraContext::default()))
    }

    /// The solutions of diffsol's default LU to rounding (pivoting included: a zero first
    /// entry forces a swap), and a backward error at rounding level.
    #[test]
    fn matches_nalgebra_lu() {
        for seed in 0..200 {
            let op = matrix(seed, seed % 3 == 0);
            let mut small = SmallLu::<7>::default();
            let mut big = NalgebraLU::<f64>::default();
            small.set_sparsity(&op);
            big.set_sparsity(&op);
            small.set_linearisation(&op);
            big.set_linearisation(&op);
            let b: Vec<f64> = (0..7)
                .map(|i| (i as f64 - 2.5) * 1e3f64.powi(i % 3))
                .collect();
            let mut x = NalgebraVec::from_vec(b.clone(), NalgebraContext::default());
            let mut y = x.clone();
            small.solve_in_place(&mut x).unwrap();
            big.solve_in_place(&mut y).unwrap();
            // Only the back substitution's reciprocal pivots differ from nalgebra's: a
            // rounding of each pivot's reciprocal (half an ulp), carried through seven rows.
            let (xs, ys) = (x.clone_as_vec(), y.clone_as_vec());
            let ymax = ys.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (a, b) in xs.iter().zip(&ys) {
                assert!((a - b).abs() <= 1e-12 * ymax, "seed {seed}: {a} vs {b}");
            }
            // A x = b to rounding: a normwise backward error within 7 eps (up to a growth
            // factor of 64 = 2^(n-1), the bound of partial pivoting).
            let xs = x.clone_as_vec();
            let xmax = xs.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let anorm = (0..7)
                .map(|i| (0..7).map(|j| op.0.get_index(i, j).abs()).sum::<f64>())
                .fold(0.0f64, f64::max);
            for (i, bi) in b.iter().enumerate() {
                let ax: f64 = (0..7).map(|j| op.0.get_index(i, j) * xs[j]).sum();
                let tol = 64.0 * 7.0 * f64::EPSILON * anorm * xmax;
                assert!((ax - bi).abs() <= tol, "{ax} vs {bi}");
            }
            let mut xt = NalgebraVec::from_vec(b.clone(), NalgebraContext::default());
            let mut yt = xt.clone();
            small.solve_transpose_in_place(&mut xt).unwrap();
            big.solve_transpose_in_place(&mut yt).unwrap();
            for (a, b) in xt.clone_as_vec().iter().zip(yt.clone_as_vec()) {
                assert!((a - b).abs() <= 1e-9 * b.abs().max(1e-9), "{a} vs {b}");
            }
        }
    }

    /// The inverse solves as the substitutions do, to rounding times the condition number
    /// (the forward-error bound of both), on the same matrices spanning nine decades with
    /// and without a forced swap (condition numbers 48 to 3e8, so the bound stays below
    /// 3e-5: a wrong inverse fails it); `A A^-1 = I` to the same order; no inverse of a
    /// singular matrix.
    #[test]
    fn inverse_solves_as_the_substitutions_do() {
        let inf_norm = |rows: &dyn Fn(usize, usize) -> f64| {
            (0..7)
                .map(|i| (0..7).map(|j| rows(i, j).abs()).sum::<f64>())
                .fold(0.0f64, f64::max)
        };
        for seed in 0..200 {
            let op = matrix(seed, seed % 3 == 0);
            let a = |i: usize, j: usize| op.0.get_index(i, j);
            let cols: [[f64; 7]; 7] = std::array::from_fn(|j| std::array::from_fn(|i| a(i, j)));
            let mut lu = DenseLu::<7>::default();
            lu.factor(&cols);
            let inv = lu.inverse().unwrap();
            let ainv = |i: usize, j: usize| inv.cols[j][i];
            let cond = inf_norm(&a) * inf_norm(&ainv);
            let tol = 64.0 * 7.0 * f64::EPSILON * cond;
            let b: [f64; 7] = std::array::from_fn(|i| (i as f64 - 2.5) * 1e3f64.powi(i as i32 % 3));
            let mut x = b;
            assert!(lu.solve(&mut x));
            let y = inv.apply(&b);
            let xmax = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            for (p, q) in x.iter().zip(&y) {
                assert!(
                    (p - q).abs() <= tol * xmax,
                    "seed {seed}: {p} vs {q}, cond {cond:e}"
                );
            }
            for i in 0..7 {
                for j in 0..7 {
                    let e: f64 = (0..7).map(|k| a(i, k) * ainv(k, j)).sum();
                    let want = if i == j { 1.0 } else { 0.0 };
                    assert!(
                        (e - want).abs() <= tol,
                        "seed {seed}: (A A^-1)[{i}][{j}] = {e}"
                    );
                }
            }
        }
        let mut lu = DenseLu::<7>::default();
        assert!(lu.inverse().is_none(), "unfactored");
        lu.factor(&[[0.0; 7]; 7]);
        assert!(lu.inverse().is_none(), "singular");
    }

    /// A singular matrix and a solve before any factorisation fail instead of returning
    /// garbage; a vector of the wrong size is refused.
    #[test]
    fn singular_unfactored_and_mismatched_fail() {
        let mut lu = SmallLu::<7>::default();
        let mut b = NalgebraVec::from_element(7, 1.0, NalgebraContext::default());
        assert!(lu.solve_in_place(&mut b).is_err());
        let zero = Dense(NalgebraMat::zeros(7, 7, NalgebraContext::default()));
        lu.set_sparsity(&zero);
        lu.set_linearisation(&zero);
        assert!(lu.solve_in_place(&mut b).is_err());
        let op = matrix(1, false);
        lu.set_linearisation(&op);
        let mut short = NalgebraVec::from_element(6, 1.0, NalgebraContext::default());
        assert!(lu.solve_in_place(&mut short).is_err());
        assert!(lu.solve_in_place(&mut b).is_ok());
    }
}
