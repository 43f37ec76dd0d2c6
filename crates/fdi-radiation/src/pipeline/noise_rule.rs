//! Temporary home of the solver-noise rule (moving to `survey`).

use crate::MatrixData;

/// Fraction of the largest |value| below which a coupling is noise.
pub const NEGLIGIBLE_GLOBAL: f64 = 1e-10;
/// Fraction of sqrt(max |X_ii| · max |X_kk|) below which an off-diagonal coupling is noise.
pub const NEGLIGIBLE_PAIR: f64 = 1e-3;

fn negligible<'a>(n: usize, c: &dyn Fn(usize, usize) -> &'a [f64], has: &dyn Fn(usize, usize) -> bool) -> Vec<bool> {
    let peak: Vec<f64> = (0..n * n).map(|ik| c(ik / n, ik % n).iter().fold(0.0, |m: f64, v| m.max(v.abs()))).collect();
    let global = (0..n * n).filter(|&ik| has(ik / n, ik % n)).fold(0.0_f64, |m, ik| m.max(peak[ik]));
    (0..n * n)
        .map(|ik| {
            let (i, k) = (ik / n, ik % n);
            if !has(i, k) {
                return false;
            }
            let tiny_globally = peak[ik] <= NEGLIGIBLE_GLOBAL * global;
            let tiny_for_pair = i != k
                && has(i, i)
                && has(k, k)
                && peak[ik] <= NEGLIGIBLE_PAIR * (peak[i * n + i] * peak[k * n + k]).sqrt();
            tiny_globally || tiny_for_pair
        })
        .collect()
}

/// Couplings whose added mass and damping are both negligible.
pub(crate) fn solver_noise(data: &MatrixData, has: &dyn Fn(usize, usize) -> bool) -> Vec<bool> {
    let n = data.n_dofs();
    let a = negligible(n, &|i, k| data.added_mass(i, k), has);
    let b = negligible(n, &|i, k| data.damping(i, k), has);
    a.iter().zip(&b).map(|(x, y)| *x && *y).collect()
}
