//! Least squares for the radiation problems: fdi-fit's small dense solver (column-equilibrated
//! Householder QR, faer's truncated SVD when rank deficient; never normal equations), with a
//! conversion from faer matrices.

use faer::Mat;

pub(crate) use fdi_fit::lstsq::{Dense as ColMajor, Factored, Workspace};

/// Minimiser of `‖A x − b‖₂` for `rows ≥ cols`, or `None` if non-finite values appear.
pub(crate) fn solve(a: Mat<f64>, b: &[f64]) -> Option<Vec<f64>> {
    let (rows, cols) = (a.nrows(), a.ncols());
    if cols == 0 {
        return Some(Vec::new());
    }
    let mut m = ColMajor::zeros(rows, cols);
    for j in 0..cols {
        for i in 0..rows {
            m.set(i, j, a[(i, j)]);
        }
    }
    solve_cm(m, b)
}

/// As [`solve`], for a column-major matrix.
pub(crate) fn solve_cm(a: ColMajor, b: &[f64]) -> Option<Vec<f64>> {
    fdi_fit::lstsq::solve(a, b).map(|s| s.x)
}
