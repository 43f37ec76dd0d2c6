//! Which couplings of a database are solver noise: one rule for `fdi inspect` (which marks
//! them and skips them in its checks) and `fdi fit` (whose `all` and `diag` leave them out).

use fdi_io::{Coefficients, HydroDatabase};

/// A coupling whose largest |value| is below this fraction of the largest |value| of the
/// database is noise, diagonal couplings included (e.g. the yaw of a sphere, 1e-29 of its
/// heave in Capytaine's output).
pub(crate) const NEGLIGIBLE_GLOBAL: f64 = 1e-10;

/// An off-diagonal coupling whose largest |X_ik| is below this fraction of
/// sqrt(max |X_ii| · max |X_kk|) is noise: the couplings that vanish by symmetry come out of BEM
/// codes at 1e-17 to 1e-5 of that scale (mesh noise), real ones at 1e-2 and above.
pub(crate) const NEGLIGIBLE_PAIR: f64 = 1e-3;

fn max_abs(c: &Coefficients, i: usize, k: usize) -> f64 {
    c.coupling(i, k).iter().fold(0.0, |m, v| m.max(v.abs()))
}

/// Which couplings with data are negligible in `c` (by [`NEGLIGIBLE_GLOBAL`] or
/// [`NEGLIGIBLE_PAIR`]), as a flag per coupling `[i * n + k]`.
pub(crate) fn negligible(c: &Coefficients, has_data: &dyn Fn(usize, usize) -> bool) -> Vec<bool> {
    let n = c.n_dofs;
    let peak: Vec<f64> = (0..n * n).map(|ik| max_abs(c, ik / n, ik % n)).collect();
    let global =
        (0..n * n).filter(|&ik| has_data(ik / n, ik % n)).fold(0.0_f64, |m, ik| m.max(peak[ik]));
    (0..n * n)
        .map(|ik| {
            let (i, k) = (ik / n, ik % n);
            if !has_data(i, k) {
                return false;
            }
            let tiny_globally = peak[ik] <= NEGLIGIBLE_GLOBAL * global;
            let tiny_for_pair = i != k
                && has_data(i, i)
                && has_data(k, k)
                && peak[ik] <= NEGLIGIBLE_PAIR * (peak[i * n + i] * peak[k * n + k]).sqrt();
            tiny_globally || tiny_for_pair
        })
        .collect()
}

/// Couplings whose added mass and damping are both negligible, as a flag per `[i * n + k]`.
pub(crate) fn noise(db: &HydroDatabase) -> Vec<bool> {
    let has = |i: usize, k: usize| db.coupling_has_data(i, k);
    let a = negligible(&db.added_mass, &has);
    let b = negligible(&db.damping, &has);
    a.iter().zip(&b).map(|(x, y)| *x && *y).collect()
}
