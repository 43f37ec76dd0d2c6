//! Non-negative least squares (Lawson & Hanson 1974, ch. 23) and least-distance programming,
//! the small quadratic programs behind passivity enforcement.

use faer::Mat;

use crate::lstsq;

/// `min ‖A u − b‖₂` subject to `u ≥ 0` (Lawson–Hanson active set). Returns `None` on a
/// numerical breakdown of an inner least-squares solve.
pub(crate) fn nnls(a: &Mat<f64>, b: &[f64]) -> Option<Vec<f64>> {
    let (rows, cols) = (a.nrows(), a.ncols());
    let mut u = vec![0.0; cols];
    let mut passive = vec![false; cols];
    let anorm = (0..cols).map(|j| a.col(j).norm_l2()).fold(0.0, f64::max);
    let bnorm = b.iter().map(|x| x * x).sum::<f64>().sqrt();
    let tol = 10.0 * f64::EPSILON * anorm * bnorm.max(1.0) * (rows.max(cols) as f64);
    let residual = |u: &[f64]| -> Vec<f64> {
        let mut r = b.to_vec();
        for (j, &uj) in u.iter().enumerate() {
            if uj != 0.0 {
                for (i, ri) in r.iter_mut().enumerate() {
                    *ri -= a[(i, j)] * uj;
                }
            }
        }
        r
    };
    for _outer in 0..3 * cols + 10 {
        let r = residual(&u);
        // Gradient of −½‖r‖² with respect to the inactive variables.
        let mut best: Option<(usize, f64)> = None;
        for j in (0..cols).filter(|&j| !passive[j]) {
            let wj: f64 = (0..rows).map(|i| a[(i, j)] * r[i]).sum();
            if wj > tol && best.is_none_or(|(_, w)| wj > w) {
                best = Some((j, wj));
            }
        }
        let Some((t, _)) = best else { break };
        if passive.iter().filter(|&&p| p).count() >= rows {
            break;
        }
        passive[t] = true;
        loop {
            let idx: Vec<usize> = (0..cols).filter(|&j| passive[j]).collect();
            let sub = Mat::<f64>::from_fn(rows, idx.len(), |i, k| a[(i, idx[k])]);
            let z = lstsq::solve(sub, b)?;
            if z.iter().all(|&v| v > 0.0) {
                for &j in &idx {
                    u[j] = 0.0;
                }
                for (k, &j) in idx.iter().enumerate() {
                    u[j] = z[k];
                }
                break;
            }
            // Step from u towards z as far as feasibility allows, then drop the variables that hit zero.
            let mut alpha = f64::INFINITY;
            for (k, &j) in idx.iter().enumerate() {
                if z[k] <= 0.0 {
                    let d = u[j] - z[k];
                    if d > 0.0 {
                        alpha = alpha.min(u[j] / d);
                    } else {
                        alpha = 0.0;
                    }
                }
            }
            let alpha = if alpha.is_finite() { alpha } else { 0.0 };
            for (k, &j) in idx.iter().enumerate() {
                u[j] += alpha * (z[k] - u[j]);
                if u[j] <= tol.max(1e-300) {
                    u[j] = 0.0;
                    passive[j] = false;
                }
            }
            if !passive.iter().any(|&p| p) {
                break;
            }
        }
    }
    Some(u)
}

/// Least-distance programming: `min ‖y‖₂` subject to `E y ≥ f`, by the NNLS dual
/// (Lawson & Hanson, ch. 23, §3). Returns `None` when the constraints are infeasible.
pub(crate) fn ldp(e: &Mat<f64>, f: &[f64]) -> Option<Vec<f64>> {
    let (m, k) = (e.nrows(), e.ncols());
    if f.iter().all(|&fi| fi <= 0.0) {
        return Some(vec![0.0; k]);
    }
    // Scale each constraint to unit norm: the problem is unchanged and NNLS better conditioned.
    let norms: Vec<f64> = (0..m)
        .map(|i| {
            let s: f64 = (0..k).map(|j| e[(i, j)] * e[(i, j)]).sum::<f64>().sqrt();
            if s > 0.0 { s } else { 1.0 }
        })
        .collect();
    let a =
        Mat::<f64>::from_fn(
            k + 1,
            m,
            |r, i| if r < k { e[(i, r)] / norms[i] } else { f[i] / norms[i] },
        );
    let mut b = vec![0.0; k + 1];
    b[k] = 1.0;
    let u = nnls(&a, &b)?;
    let mut r = b.clone();
    for (i, &ui) in u.iter().enumerate() {
        if ui != 0.0 {
            for (row, rr) in r.iter_mut().enumerate() {
                *rr -= a[(row, i)] * ui;
            }
        }
    }
    let rn = r.iter().map(|x| x * x).sum::<f64>().sqrt();
    // NaN counts as infeasible too.
    if rn.is_nan() || rn <= 1e-12 || r[k].abs() < 1e-14 {
        return None;
    }
    Some((0..k).map(|j| -r[j] / r[k]).collect())
}
