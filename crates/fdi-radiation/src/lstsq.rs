//! Small dense least-squares solver: column-equilibrated Householder QR, with a truncated SVD
//! (faer) when the scaled matrix is numerically rank deficient. Never normal equations.
//!
//! The problems here are tall and narrow (≈ 120 × 2–40, solved thousands of times per vessel),
//! where a plain column-major Householder loop is several times faster than a general blocked
//! factorisation; wider systems go to faer's QR.

use faer::Mat;
use faer::linalg::solvers::SolveLstsq;

/// Above this `max|Rᵢᵢ|/min|Rᵢᵢ|` the QR solution is replaced by the truncated-SVD one.
const QR_CONDITION_LIMIT: f64 = 1e12;

/// Widest system solved by the built-in Householder loop.
const SMALL_COLS: usize = 48;

/// Relative singular-value cut-off of the SVD fallback.
const SVD_CUTOFF: f64 = 1e-13;

/// A dense matrix stored column by column: entry `(i, j)` is `data[j * rows + i]`.
#[derive(Debug, Clone)]
pub(crate) struct ColMajor {
    pub(crate) rows: usize,
    pub(crate) cols: usize,
    pub(crate) data: Vec<f64>,
}

impl ColMajor {
    /// The `rows × cols` zero matrix.
    pub(crate) fn zeros(rows: usize, cols: usize) -> Self {
        ColMajor { rows, cols, data: vec![0.0; rows * cols] }
    }

    /// Sets entry `(i, j)`.
    #[inline]
    pub(crate) fn set(&mut self, i: usize, j: usize, v: f64) {
        self.data[j * self.rows + i] = v;
    }

    fn to_mat(&self) -> Mat<f64> {
        Mat::<f64>::from_fn(self.rows, self.cols, |i, j| self.data[j * self.rows + i])
    }
}

/// Minimiser of `‖A x − b‖₂` for `rows ≥ cols`, or `None` if non-finite values appear.
pub(crate) fn solve(a: Mat<f64>, b: &[f64]) -> Option<Vec<f64>> {
    let (rows, cols) = (a.nrows(), a.ncols());
    let mut m = ColMajor::zeros(rows, cols);
    for j in 0..cols {
        for i in 0..rows {
            m.data[j * rows + i] = a[(i, j)];
        }
    }
    solve_cm(m, b)
}

/// As [`solve`], for a column-major matrix.
pub(crate) fn solve_cm(mut a: ColMajor, b: &[f64]) -> Option<Vec<f64>> {
    let (rows, cols) = (a.rows, a.cols);
    debug_assert!(rows >= cols && b.len() == rows);
    if cols == 0 {
        return Some(Vec::new());
    }
    // Unit-norm columns remove the spread of magnitudes between the powers of ω.
    let mut scale = vec![1.0; cols];
    for (j, s) in scale.iter_mut().enumerate() {
        let col = &mut a.data[j * rows..(j + 1) * rows];
        let norm = col.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm > 0.0 && norm.is_finite() {
            *s = 1.0 / norm;
            col.iter_mut().for_each(|x| *x *= *s);
        }
    }
    if cols <= SMALL_COLS {
        if let Some(x) = householder(a.data.clone(), rows, cols, b, &scale) {
            return Some(x);
        }
    } else {
        let m = a.to_mat();
        let qr = m.qr();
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
    }
    let svd = a.to_mat().thin_svd().ok()?;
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

/// Householder QR least squares of the (already column-scaled) `a`; `None` when `R` is too
/// ill-conditioned (`max|Rᵢᵢ|/min|Rᵢᵢ| > QR_CONDITION_LIMIT`) or the result is not finite.
fn householder(
    mut w: Vec<f64>,
    rows: usize,
    cols: usize,
    b: &[f64],
    scale: &[f64],
) -> Option<Vec<f64>> {
    // Column j is w[j * rows..(j + 1) * rows].
    let mut y = b.to_vec();
    let mut diag = vec![0.0; cols];
    for k in 0..cols {
        let (head, tail) = w.split_at_mut((k + 1) * rows);
        let v = &mut head[k * rows + k..(k + 1) * rows];
        let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt();
        if norm == 0.0 {
            return None;
        }
        // v ← x + sign(x₀)‖x‖e₁; H = I − 2vvᵀ/vᵀv maps x to −sign(x₀)‖x‖e₁.
        let alpha = if v[0] >= 0.0 { -norm } else { norm };
        v[0] -= alpha;
        let vtv: f64 = v.iter().map(|x| x * x).sum();
        diag[k] = alpha;
        for j in k + 1..cols {
            let col = &mut tail[(j - k - 1) * rows + k..(j - k) * rows];
            let f = 2.0 * v.iter().zip(col.iter()).map(|(p, q)| p * q).sum::<f64>() / vtv;
            for (c, p) in col.iter_mut().zip(v.iter()) {
                *c -= f * p;
            }
        }
        let yk = &mut y[k..];
        let f = 2.0 * v.iter().zip(yk.iter()).map(|(p, q)| p * q).sum::<f64>() / vtv;
        for (c, p) in yk.iter_mut().zip(v.iter()) {
            *c -= f * p;
        }
    }
    let dmax = diag.iter().map(|d| d.abs()).fold(0.0, f64::max);
    let dmin = diag.iter().map(|d| d.abs()).fold(f64::INFINITY, f64::min);
    if dmin.is_nan() || dmin <= 0.0 || dmax / dmin > QR_CONDITION_LIMIT {
        return None;
    }
    // Back substitution R z = (Qᵀb)₀..ₙ; R's strict upper part is in w above the diagonal.
    let mut z = vec![0.0; cols];
    for i in (0..cols).rev() {
        let mut acc = y[i];
        for j in i + 1..cols {
            acc -= w[j * rows + i] * z[j];
        }
        z[i] = acc / diag[i];
    }
    let x: Vec<f64> = z.iter().zip(scale).map(|(zi, s)| zi * s).collect();
    x.iter().all(|v| v.is_finite()).then_some(x)
}
