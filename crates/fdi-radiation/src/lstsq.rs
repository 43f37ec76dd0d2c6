//! Small dense least-squares solver: column-equilibrated Householder QR (faer), with a truncated
//! SVD when the scaled matrix is numerically rank deficient. Never normal equations.

use faer::Mat;
use faer::linalg::solvers::SolveLstsq;

/// Above this `max|Rᵢᵢ|/min|Rᵢᵢ|` the QR solution is replaced by the truncated-SVD one.
const QR_CONDITION_LIMIT: f64 = 1e12;

/// Relative singular-value cut-off of the SVD fallback.
const SVD_CUTOFF: f64 = 1e-13;

/// Minimiser of `‖A x − b‖₂` for `rows ≥ cols`, or `None` if non-finite values appear.
pub(crate) fn solve(mut a: Mat<f64>, b: &[f64]) -> Option<Vec<f64>> {
    let (rows, cols) = (a.nrows(), a.ncols());
    debug_assert!(rows >= cols && b.len() == rows);
    if cols == 0 {
        return Some(Vec::new());
    }
    // Unit-norm columns remove the spread of magnitudes between the powers of ω.
    let mut scale = vec![1.0; cols];
    for (j, s) in scale.iter_mut().enumerate() {
        let norm = a.col(j).norm_l2();
        if norm > 0.0 && norm.is_finite() {
            *s = 1.0 / norm;
            for i in 0..rows {
                a[(i, j)] *= *s;
            }
        }
    }
    let qr = a.qr();
    let r = qr.thin_R();
    let (mut dmax, mut dmin) = (0.0f64, f64::INFINITY);
    for j in 0..cols {
        let d = r[(j, j)].abs();
        dmax = dmax.max(d);
        dmin = dmin.min(d);
    }
    if dmin > 0.0 && dmax / dmin <= QR_CONDITION_LIMIT {
        let rhs = Mat::<f64>::from_fn(rows, 1, |i, _| b[i]);
        let x = qr.solve_lstsq(&rhs);
        let x: Vec<f64> = (0..cols).map(|j| x[(j, 0)] * scale[j]).collect();
        if x.iter().all(|v| v.is_finite()) {
            return Some(x);
        }
    }
    let svd = a.thin_svd().ok()?;
    let (u, s, v) = (svd.U(), svd.S().column_vector(), svd.V());
    let smax = s[0];
    if !(smax > 0.0 && smax.is_finite()) {
        return None;
    }
    let mut x = vec![0.0; cols];
    for k in 0..cols {
        if s[k] <= SVD_CUTOFF * smax {
            break;
        }
        let utb: f64 = (0..rows).map(|i| u[(i, k)] * b[i]).sum();
        let coef = utb / s[k];
        for (j, xj) in x.iter_mut().enumerate() {
            *xj += coef * v[(j, k)];
        }
    }
    for (xj, s) in x.iter_mut().zip(&scale) {
        *xj *= s;
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}
