//! Dense real least squares by Householder QR (faer), with column equilibration and a truncated
//! SVD fallback when the scaled problem is numerically rank deficient.

use faer::Mat;
use faer::linalg::solvers::SolveLstsq;

/// Condition estimate beyond which the QR solution is replaced by the minimum-norm truncated-SVD
/// solution: past it, a QR solve amplifies rounding by more than 1e4 relative to the data.
const QR_CONDITION_LIMIT: f64 = 1e12;

/// Relative singular-value cut-off of the SVD fallback.
const SVD_CUTOFF: f64 = 1e-13;

/// Result of one least-squares solve.
#[derive(Debug, Clone)]
pub(crate) struct Solution {
    /// Minimiser of `‖A x - b‖`.
    pub(crate) x: Vec<f64>,
    /// Condition-number estimate of the column-equilibrated matrix.
    pub(crate) condition: f64,
    /// Numerical rank (`cols` unless the SVD fallback truncated).
    pub(crate) rank: usize,
}

/// Solves `min ‖A x - b‖₂` for a tall matrix `a` (rows ≥ cols).
///
/// Columns are scaled to unit 2-norm before factorisation (and the solution unscaled), which
/// removes the spread of magnitudes between powers of `ω` in monomial bases. The condition estimate
/// is `max|Rᵢᵢ| / min|Rᵢᵢ|` of the QR factor; above [`QR_CONDITION_LIMIT`] the exact condition
/// is taken from an SVD and the solution is the minimum-norm one over the singular values above
/// [`SVD_CUTOFF`] times the largest.
pub(crate) fn solve(mut a: Mat<f64>, b: &[f64]) -> Option<Solution> {
    let (rows, cols) = (a.nrows(), a.ncols());
    debug_assert!(rows >= cols && b.len() == rows);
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
    let rhs = Mat::<f64>::from_fn(rows, 1, |i, _| b[i]);
    let qr = a.qr();
    let r = qr.thin_R();
    let (mut dmax, mut dmin) = (0.0f64, f64::INFINITY);
    for j in 0..cols {
        let d = r[(j, j)].abs();
        dmax = dmax.max(d);
        dmin = dmin.min(d);
    }
    let estimate = if dmin > 0.0 { dmax / dmin } else { f64::INFINITY };
    if estimate.is_finite() && estimate <= QR_CONDITION_LIMIT {
        let x = qr.solve_lstsq(&rhs);
        let x: Vec<f64> = (0..cols).map(|j| x[(j, 0)] * scale[j]).collect();
        if x.iter().all(|v| v.is_finite()) {
            return Some(Solution { x, condition: estimate, rank: cols });
        }
    }
    let svd = a.thin_svd().ok()?;
    let (u, s, v) = (svd.U(), svd.S().column_vector(), svd.V());
    let smax = s[0];
    if smax.is_nan() || smax <= 0.0 || smax.is_infinite() {
        return None;
    }
    let mut x = vec![0.0; cols];
    let mut rank = 0;
    let mut smin = smax;
    for k in 0..cols {
        let sk = s[k];
        if sk <= SVD_CUTOFF * smax {
            break;
        }
        rank += 1;
        smin = sk;
        let mut utb = 0.0;
        for i in 0..rows {
            utb += u[(i, k)] * b[i];
        }
        let coef = utb / sk;
        for (j, xj) in x.iter_mut().enumerate() {
            *xj += coef * v[(j, k)];
        }
    }
    for (xj, s) in x.iter_mut().zip(&scale) {
        *xj *= s;
    }
    let condition =
        if rank == cols { smax / smin } else { smax / s[cols - 1].max(f64::MIN_POSITIVE) };
    x.iter().all(|v| v.is_finite()).then_some(Solution { x, condition, rank })
}
