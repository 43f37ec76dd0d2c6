//! The structured least-squares problem of one coupling, in scaled variables.
//!
//! Both drivers end up fitting the added-mass coefficient in the form
//!
//! ```text
//! M(s) = a + P'(s)/Q(s),   deg P' ≤ n − 2,  Q monic of degree n,
//! ```
//!
//! to `H(jωₗ) = A(ωₗ) − A_ref − j B(ωₗ)/ωₗ`, where `A_ref = A∞` and `a = 0` is fixed when A∞ is
//! given (WA), and `A_ref = 0` with `a = Â∞` free when it is not (NA). The fluid-memory kernel is
//! `K(s) = s P'(s)/Q(s)`: the zero at s = 0 (17) and relative degree 1 (18) hold by construction,
//! because `K(jω) = jω [A(jω) − A∞]` by (10) and (26).
//!
//! The residual rows are weighted so that the cost is exactly what the order search judges:
//! the real part of `H − M` is the added-mass error, the imaginary part times `ω` the damping error,
//! and with weights `1/√S_A` and `ω/√S_B` (`S` the total sums of squares of the data) the cost is
//! `(1 − R²_A) + (1 − R²_B)` (eq. 23).
//!
//! All work uses `s̃ = s/ω₀` (`ω₀ = √(ω_min ω_max)`) and `H̃ = H/h₀` (`h₀ = max |H|`), so that the
//! monomial columns have comparable magnitudes; a scaled model `(ã, P̃, Q̃)` maps back by
//! `Q(s) = ω₀ⁿ Q̃(s/ω₀)`, `P'(s) = h₀ ω₀ⁿ P̃(s/ω₀)` and `a = h₀ ã`.

use faer::Mat;
use fdi_fit::{Polynomial, Termination};
use num_complex::Complex64;

use crate::lstsq;

/// Relative cost decrease below which the refinement stops.
const REL_DECREASE: f64 = 1e-4;

/// Cost below which the fit is exact to rounding.
const ABS_COST: f64 = 1e-24;

/// A model in scaled variables: `ã + P̃(s̃)/Q̃(s̃)`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct ScaledModel {
    pub(crate) a: f64,
    pub(crate) p: Polynomial,
    pub(crate) q: Polynomial,
}

/// Outcome of the Levenberg–Marquardt refinement.
#[derive(Debug, Clone)]
pub(crate) struct Refined {
    pub(crate) model: ScaledModel,
    pub(crate) steps: usize,
    pub(crate) termination: Termination,
    pub(crate) cost_before: f64,
    pub(crate) cost_after: f64,
}

/// Scaled samples, row weights and powers of `s̃`.
#[derive(Debug, Clone)]
pub(crate) struct Problem {
    pub(crate) w0: f64,
    pub(crate) h0: f64,
    /// `s̃ₗ = jωₗ/ω₀`.
    pub(crate) s: Vec<Complex64>,
    /// `H̃ₗ`.
    h: Vec<Complex64>,
    /// Weight of the real-part (added-mass) row.
    wr: Vec<f64>,
    /// Weight of the imaginary-part (damping) row.
    wi: Vec<f64>,
    /// Whether the constant `a` is a parameter (NA).
    with_constant: bool,
    /// `powers[l][k] = s̃ₗᵏ`, `k = 0..=max_degree + 1`.
    powers: Vec<Vec<Complex64>>,
}

/// Total sum of squares about the mean, guarded against constant data.
pub(crate) fn total_sum_of_squares(x: &[f64]) -> f64 {
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    x.iter().map(|v| (v - mean) * (v - mean)).sum()
}

impl Problem {
    /// Sets up the problem for data `h` (unscaled `A − A_ref − jB/ω`) at `omega`, with the
    /// added-mass and damping data sums of squares `s_a`, `s_b`, for orders up to `max_order`.
    pub(crate) fn new(
        omega: &[f64],
        h: &[Complex64],
        s_a: f64,
        s_b: f64,
        with_constant: bool,
        max_order: usize,
    ) -> Problem {
        let w0 = (omega[0] * omega[omega.len() - 1]).sqrt();
        let h0 = h.iter().map(|v| v.norm()).fold(0.0, f64::max);
        let h0 = if h0 > 0.0 { h0 } else { 1.0 };
        // A constant added mass or zero damping has no variance: fall back to a scale that makes
        // the row weights finite without letting that part dominate.
        let floor = 1e-30 * h0 * h0 * omega.len() as f64;
        let s_a = if s_a > floor { s_a } else { h0 * h0 * omega.len() as f64 };
        let bmax = h.iter().zip(omega).map(|(v, w)| (v.im * w).abs()).fold(0.0, f64::max);
        let s_b = if s_b > 1e-30 * bmax * bmax {
            s_b
        } else {
            (bmax.max(h0 * omega[omega.len() - 1])).powi(2)
        };
        let wr = vec![h0 / s_a.sqrt(); omega.len()];
        let wi = omega.iter().map(|w| w * h0 / s_b.sqrt()).collect();
        let s: Vec<Complex64> = omega.iter().map(|&w| Complex64::new(0.0, w / w0)).collect();
        let powers = s
            .iter()
            .map(|&sl| {
                let mut v = Vec::with_capacity(max_order + 2);
                let mut acc = Complex64::new(1.0, 0.0);
                for _ in 0..=max_order + 1 {
                    v.push(acc);
                    acc *= sl;
                }
                v
            })
            .collect();
        Problem { w0, h0, s, h: h.iter().map(|v| v / h0).collect(), wr, wi, with_constant, powers }
    }

    fn len(&self) -> usize {
        self.s.len()
    }

    /// `Q̃(s̃) = Q(ω₀ s̃)/ω₀ⁿ` for a monic `Q` of degree `n`.
    pub(crate) fn scale_den(&self, q: &Polynomial) -> Polynomial {
        let n = q.degree().unwrap_or(0) as i32;
        q.scale_variable(self.w0).scale(self.w0.powi(-n))
    }

    /// Maps a scaled model back: `(a, P', Q)` in the original variable.
    pub(crate) fn unscale(&self, m: &ScaledModel) -> (f64, Polynomial, Polynomial) {
        let n = m.q.degree().unwrap_or(0) as i32;
        let wn = self.w0.powi(n);
        let q = m.q.scale_variable(1.0 / self.w0).scale(wn);
        let p = m.p.scale_variable(1.0 / self.w0).scale(self.h0 * wn);
        // Q is monic by construction; remove the rounding of the leading coefficient.
        let mut qc = q.coeffs().to_vec();
        if let Some(last) = qc.last_mut() {
            *last = 1.0;
        }
        (self.h0 * m.a, p, Polynomial::new(qc))
    }

    /// `(1 − R²_A) + (1 − R²_B)` of a scaled model (infinite if it is not finite on the samples).
    pub(crate) fn cost(&self, m: &ScaledModel) -> f64 {
        let mut acc = 0.0;
        for l in 0..self.len() {
            let e = self.h[l] - m.a - m.p.eval_jw(self.s[l].im) / m.q.eval_jw(self.s[l].im);
            acc += (self.wr[l] * e.re).powi(2) + (self.wi[l] * e.im).powi(2);
        }
        if acc.is_finite() { acc } else { f64::INFINITY }
    }

    /// Number of free parameters of the numerator side: `a` (NA only) and `p̃₀ … p̃ₙ₋₂`.
    pub(crate) fn n_num_params(&self, n: usize) -> usize {
        (n - 1) + usize::from(self.with_constant)
    }

    /// The weighted linear system `M x ≈ d` of the numerator parameters for a fixed `Q̃`
    /// (`x = [ã, p̃₀, …, p̃ₙ₋₂]`, `ã` only with the constant).
    pub(crate) fn numerator_system(&self, q: &Polynomial) -> (Mat<f64>, Vec<f64>) {
        let n = q.degree().unwrap_or(0);
        let off = usize::from(self.with_constant);
        let cols = self.n_num_params(n);
        let rows = 2 * self.len();
        let mut a = Mat::<f64>::zeros(rows, cols);
        let mut b = vec![0.0; rows];
        for l in 0..self.len() {
            let (wr, wi) = (self.wr[l], self.wi[l]);
            if self.with_constant {
                a[(2 * l, 0)] = wr;
            }
            let inv_q = 1.0 / q.eval_jw(self.s[l].im);
            for k in 0..n - 1 {
                let v = self.powers[l][k] * inv_q;
                a[(2 * l, off + k)] = wr * v.re;
                a[(2 * l + 1, off + k)] = wi * v.im;
            }
            b[2 * l] = wr * self.h[l].re;
            b[2 * l + 1] = wi * self.h[l].im;
        }
        (a, b)
    }

    /// Splits a numerator parameter vector into `(ã, P̃)`.
    pub(crate) fn split_numerator(&self, x: &[f64]) -> (f64, Polynomial) {
        if self.with_constant {
            (x[0], Polynomial::new(x[1..].to_vec()))
        } else {
            (0.0, Polynomial::new(x.to_vec()))
        }
    }

    /// Least-squares `(ã, P̃)` for a fixed `Q̃` (linear in them).
    pub(crate) fn numerator(&self, q: &Polynomial) -> Option<ScaledModel> {
        let (a, b) = self.numerator_system(q);
        let x = lstsq::solve(a, &b)?;
        let (a, p) = self.split_numerator(&x);
        Some(ScaledModel { a, p, q: q.clone() })
    }

    /// Levenberg–Marquardt on the cost over `(Q̃, ã, P̃)` with the structure built in, accepting
    /// only steps that lower the cost and keep every pole in the open left half-plane (Routh–Hurwitz
    /// test of the scaled denominator).
    pub(crate) fn refine(&self, start: ScaledModel, iterations: usize) -> Refined {
        let n = start.q.degree().unwrap_or(0);
        let off = usize::from(self.with_constant);
        let np = n - 1;
        let cols = n + off + np;
        let rows = 2 * self.len();
        let cost_before = self.cost(&start);
        let mut cur = start;
        let mut cur_cost = cost_before;
        let mut lambda: f64 = 1e-3;
        let mut steps = 0;
        let mut termination = Termination::MaxIterations;
        let mut jac = lstsq::ColMajor::zeros(rows, cols);
        let mut res = vec![0.0; rows];
        let (mut inv_q, mut dq) = (Vec::with_capacity(self.len()), Vec::with_capacity(self.len()));
        // The factorisation, the damped solves and the trial model reuse their storage.
        let mut factored = lstsq::Factored::default();
        let mut damped = lstsq::Workspace::new();
        let mut trial = cur.clone();
        let (mut q, mut p) = (vec![0.0; n + 1], vec![0.0; np]);
        for _ in 0..iterations {
            // Model m = ã + P̃/Q̃: ∂m/∂q̃ₖ = −P̃ s̃ᵏ/Q̃², ∂m/∂ã = 1, ∂m/∂p̃ₖ = s̃ᵏ/Q̃.
            // The residuals and the per-sample factors first, then the Jacobian column by column.
            inv_q.clear();
            dq.clear();
            for l in 0..self.len() {
                let (wr, wi) = (self.wr[l], self.wi[l]);
                let qv = cur.q.eval_jw(self.s[l].im);
                let pv = cur.p.eval_jw(self.s[l].im);
                let iq = 1.0 / qv;
                let e = self.h[l] - cur.a - pv * iq;
                res[2 * l] = wr * e.re;
                res[2 * l + 1] = wi * e.im;
                inv_q.push(iq);
                dq.push(-pv * iq * iq);
            }
            let weights = self.wr.iter().zip(&self.wi);
            let column = |col: &mut [f64], k: usize, factor: &[Complex64]| {
                for ((pair, (&wr, &wi)), (pw, f)) in
                    col.chunks_exact_mut(2).zip(weights.clone()).zip(self.powers.iter().zip(factor))
                {
                    let v = *f * pw[k];
                    (pair[0], pair[1]) = (wr * v.re, wi * v.im);
                }
            };
            for k in 0..n {
                column(jac.col_mut(k), k, &dq);
            }
            if self.with_constant {
                for (pair, &wr) in jac.col_mut(n).chunks_exact_mut(2).zip(&self.wr) {
                    (pair[0], pair[1]) = (wr, 0.0);
                }
            }
            for k in 0..np {
                column(jac.col_mut(n + off + k), k, &inv_q);
            }
            // One factorisation of the Jacobian serves every trial λ of this iteration: the
            // damped step with Marquardt's scaling (the Jacobian's column norms) is a small
            // triangular least-squares problem (`Factored::solve_damped`).
            // The next iteration rewrites every entry, so the Jacobian is factorised in place.
            factored.refactor(&mut jac, &res);
            let mut improved = false;
            // At most 8 rejected trials per iteration (λ grows by 4⁸ ≈ 6.6e4): beyond that the
            // point is a minimum for practical purposes.
            for _ in 0..8 {
                let Some(dx) = factored.solve_damped_in(lambda, &mut damped) else { break };
                for k in 0..n {
                    q[k] = cur.q.coeff(k) + dx[k];
                }
                q[n] = 1.0;
                trial.a = if self.with_constant { cur.a + dx[n] } else { 0.0 };
                for k in 0..np {
                    p[k] = cur.p.coeff(k) + dx[n + off + k];
                }
                trial.p.set_coeffs(&p);
                trial.q.set_coeffs(&q);
                let cost = self.cost(&trial);
                if cost < cur_cost && trial.q.is_hurwitz() {
                    let decrease = cur_cost - cost;
                    std::mem::swap(&mut cur, &mut trial);
                    lambda = (lambda / 3.0).max(1e-12);
                    steps += 1;
                    improved = true;
                    // The cost is (1 − R²_A) + (1 − R²_B): a relative decrease below 1e-4 changes
                    // the R² in the fifth decimal at most, and below 1e-24 the fit is exact.
                    if decrease <= REL_DECREASE * cur_cost || cost <= ABS_COST {
                        termination = Termination::Converged;
                    }
                    cur_cost = cost;
                    break;
                }
                lambda *= 4.0;
            }
            if !improved {
                termination =
                    if steps == 0 { Termination::Stalled } else { Termination::Converged };
                break;
            }
            if termination == Termination::Converged {
                break;
            }
        }
        Refined { model: cur, steps, termination, cost_before, cost_after: cur_cost }
    }

    /// Constraint rows `Re K̃(s̃ᵢ)` as linear functions of the numerator parameters, where
    /// `K̃(s̃) = s̃ P̃(s̃)/Q̃(s̃)` (so `K(s) = h₀ ω₀ K̃(s/ω₀)`), at scaled frequencies `x`.
    pub(crate) fn re_kernel_rows(&self, q: &Polynomial, x: &[f64]) -> Mat<f64> {
        let n = q.degree().unwrap_or(0);
        let off = usize::from(self.with_constant);
        let cols = self.n_num_params(n);
        let mut g = Mat::<f64>::zeros(x.len(), cols);
        for (i, &xi) in x.iter().enumerate() {
            let s = Complex64::new(0.0, xi);
            let inv_q = 1.0 / q.eval_complex(s);
            let mut sk = s;
            for k in 0..n - 1 {
                g[(i, off + k)] = (sk * inv_q).re;
                sk *= s;
            }
        }
        g
    }
}
