//! Passivity repair of the diagonals of a compact realisation ([`crate::reduce`],
//! [`crate::columns`]).
//!
//! Truncation keeps `K(0) = 0` but not the sign of each diagonal's damping near it:
//! `Re K_kk(jω) = ω² [C A⁻³ B]_kk + O(ω⁴)`, and a truncated or refitted row of `C` can leave
//! that coefficient slightly negative (−1e-8 to −3e-3 of the damping peak on the shared files,
//! mostly below 0.03 rad/s), which a simulation integrates as energy gained. [`diagonals`]
//! changes row `k` of `C` as little as it can so that diagonal `k` is passive again; `A`, `B`
//! and the other rows stay.
//!
//! The change `ΔC_k = N y` keeps `K_k·(0) = 0` (`N` spans the complement of `range(A⁻¹B)`).
//! Its cost is the change of every entry of row `k` over the frequencies of the data, each
//! entry relative to its own size: `Σ_j Σ_f |ΔK_kj(jω_f)|² / max(S_j, 1e-6 maxⱼ S_j)` with
//! `S_j = Σ_f |K_kj(jω_f)|²`, a quadratic `‖R y‖²`. The floor ([`SIZE_FLOOR`]) prices an entry
//! a thousandth of the row's largest (in magnitude) or smaller as if it were that large.
//! Priced against its own size, a nearly-zero entry made the directions that move it so dear
//! that the least-distance problem of the first cuts failed, and diagonals with a plain
//! negative band were refused (9-9 of a two-body truncation, band up to 0.18 rad/s); the R²
//! rule checked after the repair still guards every identified coupling.
//!
//! Each round tests the diagonal exactly ([`mimo::test_system`]) and adds, at the worst
//! frequency `z` of every negative band and two more inside it, the cut
//! `Re K_kk(jz) + Re(ΔC_k g(z)) ≥ MARGIN·|K_kk(jz)|`, `g(z) = (jzI − A)⁻¹ B_k`: linear in `y`,
//! so every cut stays valid in later rounds (a cutting-plane method). The least-distance
//! problem `min ‖u‖, u = R y`, subject to the cuts is solved by NNLS ([`crate::nnls`]).
//! The caller checks the couplings' R² again: the repair knows nothing of the data.

use faer::Mat;
use num_complex::Complex64;

use crate::mimo;
use crate::nnls;
use crate::reduce;
use crate::statespace::{self, StateSpace};

/// Cutting-plane rounds per diagonal.
const ROUNDS: usize = 12;

/// The cuts ask for `Re K_kk(jz) ≥ MARGIN·|K_kk(jz)|` (above the test's own −1e-9 of the
/// damping peak, so that a cut met is a band gone).
const MARGIN: f64 = 1e-6;

/// Systems larger than this (the states a diagonal's test sees are fewer) are not repaired:
/// the exact test is not run above it either ([`mimo::MAX_EXACT_STATES`]).
const MAX_STATES: usize = mimo::MAX_EXACT_STATES;

/// An entry of the row smaller than this fraction of the largest (in squared size over the
/// grid) is priced as if it were that large.
const SIZE_FLOOR: f64 = 1e-6;

/// Ridge of the cost, relative to the mean of its diagonal (`‖M‖²_F / q`): the directions of
/// the row that the data's frequencies do not see are still priced.
const RIDGE: f64 = 1e-10;

/// `sys` with the rows of `C` of the diagonals `dofs` (zero-based, inputs = outputs) that are
/// not passive changed so that they are (see the module docs), and the diagonals changed;
/// `scale` are the DOF scales of the tests ([`mimo::test_system`]) and `grid` the frequencies
/// (rad/s) over which the change is measured. `Err(k)` names the diagonal `k` that could not
/// be made passive: in [`ROUNDS`] rounds, or at all (its test fails, `A` is singular or the
/// system has more than [`MAX_STATES`] states).
pub(crate) fn diagonals(
    sys: &StateSpace,
    dofs: &[usize],
    scale: &[f64],
    grid: &[f64],
) -> Result<(StateSpace, Vec<usize>), usize> {
    let mut out = sys.clone();
    let mut changed = Vec::new();
    let mut shared: Option<Shared> = None;
    for &k in dofs {
        let Some(first) = test(&out, k, scale).ok_or(k)?.filter(|t| !t.passive) else { continue };
        if sys.n_states > MAX_STATES {
            return Err(k);
        }
        if shared.is_none() {
            shared = Shared::new(sys, grid);
        }
        let s = shared.as_ref().ok_or(k)?;
        repair_row(&mut out, k, scale, s, first).ok_or(k)?;
        changed.push(k);
    }
    Ok((out, changed))
}

/// The exact test of diagonal `k` of `sys` (`Some(None)` when it means nothing); `None` when
/// the test fails.
fn test(sys: &StateSpace, k: usize, scale: &[f64]) -> Option<Option<mimo::MimoTest>> {
    mimo::test_system(sys, &[k], scale).ok()
}

/// What every row's repair shares: the free coordinates of a row and the state responses.
struct Shared {
    /// Column-major `n × q` basis of the complement of `range(A⁻¹B)`.
    basis: Vec<f64>,
    q: usize,
    /// `(jωI − A)⁻¹ B` at each frequency of the grid, row-major `n × m`.
    responses: Vec<Vec<Complex64>>,
    /// Whether `A` is in the real modal form (its 1 × 1 and 2 × 2 blocks solved one by one).
    modal: bool,
}

impl Shared {
    fn new(sys: &StateSpace, grid: &[f64]) -> Option<Shared> {
        let n = sys.n_states;
        let (basis, q) = reduce::free_basis(sys)?;
        let modal = statespace::diagonal_blocks(n, &sys.a).is_some();
        let responses = grid.iter().map(|&w| reduce::state_response(sys, modal, w)).collect();
        Some(Shared { basis, q, responses, modal })
    }

    /// `Nᵀ x` for the state response `x` (row-major `n × m`) of input `j`.
    fn project(&self, x: &[Complex64], m: usize, j: usize) -> Vec<Complex64> {
        let n = self.basis.len() / self.q;
        (0..self.q)
            .map(|c| {
                let col = &self.basis[c * n..(c + 1) * n];
                (0..n).map(|t| x[t * m + j] * col[t]).sum::<Complex64>()
            })
            .collect()
    }
}

/// Makes diagonal `k` of `sys` passive by changing row `k` of `C` (module docs), from its
/// test `first`.
fn repair_row(
    sys: &mut StateSpace,
    k: usize,
    scale: &[f64],
    s: &Shared,
    first: mimo::MimoTest,
) -> Option<()> {
    let (n, m, q) = (sys.n_states, sys.n_inputs, s.q);
    let c0: Vec<f64> = sys.c[k * n..(k + 1) * n].to_vec();
    let entry = |x: &[Complex64], j: usize| -> Complex64 {
        (0..n).map(|t| x[t * m + j] * c0[t]).sum::<Complex64>()
    };
    // The cost: every entry of row k over the grid, relative to its size there.
    let mut rows: Vec<Vec<f64>> = Vec::new();
    let sizes: Vec<f64> =
        (0..m).map(|j| s.responses.iter().map(|x| entry(x, j).norm_sqr()).sum()).collect();
    let largest = sizes.iter().copied().filter(|v| v.is_finite()).fold(0.0, f64::max);
    for (j, &size) in sizes.iter().enumerate() {
        if !(size > 0.0 && size.is_finite()) {
            continue;
        }
        let w = 1.0 / size.max(SIZE_FLOOR * largest).sqrt();
        for x in &s.responses {
            let g = s.project(x, m, j);
            rows.push(g.iter().map(|z| w * z.re).collect());
            rows.push(g.iter().map(|z| w * z.im).collect());
        }
    }
    let r = cost_factor(&rows, q)?;
    let mut cuts: Vec<Vec<f64>> = Vec::new();
    let mut rhs: Vec<f64> = Vec::new();
    let mut t = first;
    for _ in 0..ROUNDS {
        if t.passive {
            return Some(());
        }
        for z in mimo::cut_points(&t.bands).into_iter().filter(|w| w.is_finite() && *w > 0.0) {
            let x = reduce::state_response(sys, s.modal, z);
            let g = s.project(&x, m, k);
            let now: Complex64 = (0..n).map(|t| x[t * m + k] * sys.c[k * n + t]).sum();
            cuts.push(g.iter().map(|v| v.re).collect());
            rhs.push(MARGIN * now.norm() - entry(&x, k).re);
        }
        // u = R y: the cuts E y ≥ f are E R⁻¹ u ≥ f.
        let whitened: Vec<Vec<f64>> = cuts.iter().map(|c| solve_transposed(&r, c, q)).collect();
        let e = Mat::<f64>::from_fn(cuts.len(), q, |i, c| whitened[i][c]);
        let u = nnls::ldp(&e, &rhs)?;
        let y = solve_upper(&r, &u, q);
        for (t, (row, &start)) in sys.c[k * n..(k + 1) * n].iter_mut().zip(&c0).enumerate() {
            *row = start + (0..q).map(|c| s.basis[c * n + t] * y[c]).sum::<f64>();
        }
        if sys.c.iter().any(|v| !v.is_finite()) {
            return None;
        }
        match test(sys, k, scale)? {
            Some(next) => t = next,
            None => return Some(()),
        }
    }
    t.passive.then_some(())
}

/// The upper-triangular `R` (row-major `q × q`) of the cost `‖M y‖²` (rows of `M` given), the
/// ridge added: `MᵀM + δI = RᵀR`, by QR of the stacked matrix (no normal equations).
fn cost_factor(rows: &[Vec<f64>], q: usize) -> Option<Vec<f64>> {
    let norm2 = rows.iter().flatten().map(|v| v * v).sum::<f64>();
    let ridge = (RIDGE * norm2.max(f64::MIN_POSITIVE) / q as f64).sqrt();
    let stacked = Mat::<f64>::from_fn(rows.len() + q, q, |i, c| {
        if i < rows.len() {
            rows[i][c]
        } else if i - rows.len() == c {
            ridge
        } else {
            0.0
        }
    });
    let qr = stacked.qr();
    let rf = qr.thin_R();
    let mut r = vec![0.0; q * q];
    for i in 0..q {
        for c in i..q {
            r[i * q + c] = rf[(i, c)];
        }
    }
    (0..q).all(|i| r[i * q + i].abs() > 0.0 && r[i * q + i].is_finite()).then_some(r)
}

/// `x` with `Rᵀ x = b` (`R` upper triangular, row-major): `bᵀ R⁻¹`.
fn solve_transposed(r: &[f64], b: &[f64], q: usize) -> Vec<f64> {
    let mut x = vec![0.0; q];
    for i in 0..q {
        let s: f64 = (0..i).map(|j| r[j * q + i] * x[j]).sum();
        x[i] = (b[i] - s) / r[i * q + i];
    }
    x
}

/// `y` with `R y = u` (`R` upper triangular, row-major).
fn solve_upper(r: &[f64], u: &[f64], q: usize) -> Vec<f64> {
    let mut y = vec![0.0; q];
    for i in (0..q).rev() {
        let s: f64 = (i + 1..q).map(|j| r[i * q + j] * y[j]).sum();
        y[i] = (u[i] - s) / r[i * q + i];
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::statespace::Realization;

    /// `K(s) = s/(s² + 0.8 s + 1) − ε s/(s + a)²`: passive but for a dip of its damping below
    /// ω ≈ 0.07 rad/s (`Re K ≈ (0.8 − 2ε/a³) ω²` as ω → 0), `K(0) = 0`.
    fn dipping(eps: f64, a: f64) -> StateSpace {
        StateSpace {
            n_states: 4,
            n_inputs: 1,
            n_outputs: 1,
            a: vec![
                0.0,
                1.0,
                0.0,
                0.0, //
                -1.0,
                -0.8,
                0.0,
                0.0, //
                0.0,
                0.0,
                0.0,
                1.0, //
                0.0,
                0.0,
                -a * a,
                -2.0 * a,
            ],
            b: vec![0.0, 1.0, 0.0, 1.0],
            c: vec![0.0, 1.0, 0.0, -eps],
            d: vec![0.0],
            realization: Realization::Assembled,
        }
    }

    #[test]
    fn a_dipping_diagonal_is_made_passive_by_a_small_change_of_its_row() {
        let sys = dipping(2e-4, 0.05);
        let scale = [1.25];
        let before = mimo::test_system(&sys, &[0], &scale).unwrap().unwrap();
        assert!(!before.passive, "the example must dip: {before:?}");
        // The dip is at the low end: from where `Re K ≈ ω² [C A⁻³ B]` falls below the test's
        // −1e-9 of the peak.
        assert!(before.bands[0].lo < 1e-3, "{before:?}");
        let grid = fdi_fit::log_grid(0.01, 10.0, 60);
        let (fixed, changed) = diagonals(&sys, &[0], &scale, &grid).expect("repaired");
        assert_eq!(changed, vec![0]);
        assert_eq!((fixed.a.clone(), fixed.b.clone()), (sys.a.clone(), sys.b.clone()));
        let after = mimo::test_system(&fixed, &[0], &scale).unwrap().unwrap();
        assert!(after.passive, "{after:?}");
        // K(0) = 0 still, and the response over the grid barely moved.
        assert!(fixed.eval_jw(0.0)[0].norm() < 1e-12);
        let (mut change, mut size) = (0.0, 0.0);
        for &w in &grid {
            let (k0, k1) = (sys.eval_jw(w)[0], fixed.eval_jw(w)[0]);
            change += (k1 - k0).norm_sqr();
            size += k0.norm_sqr();
        }
        let relative = (change / size).sqrt();
        assert!(relative < 1e-2, "relative change {relative:.3e}");
        // Dense check between and beyond the grid.
        for w in fdi_fit::log_grid(1e-4, 1e3, 4000) {
            let re = fixed.eval_jw(w)[0].re;
            assert!(re >= -1e-9 * scale[0], "Re K(j{w:.5}) = {re:.3e}");
        }
    }

    #[test]
    fn a_passive_diagonal_is_left_as_it_is() {
        let sys = dipping(0.0, 0.05);
        let (same, changed) = diagonals(&sys, &[0], &[1.25], &[0.1, 1.0]).expect("tested");
        assert!(changed.is_empty());
        assert_eq!(same, sys);
    }
}
