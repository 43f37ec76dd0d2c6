//! Column realisations: one common set of poles per motion DOF.
//!
//! Column `k` of the radiation matrix, `K_ik(s)` for every force DOF `i`, is the response of the
//! hull to velocity `k`; its entries share the hull's resonances. Fitting them jointly with one
//! common denominator `Q_k(s)` of order `n_k` gives a single-input multi-output block of `n_k`
//! states, where the block sum of per-coupling realisations pays for every coupling's poles.
//!
//! 1. **Joint fit** ([`fit_column`]): relaxed vector fitting (Gustavsen and Semlyen 1999;
//!    Gustavsen 2006), a Sanathanan–Koerner iteration on the pole-residue form. Every output is
//!    `K_i(s) = Σⱼ rᵢⱼ/(s − pⱼ)` on the common poles `pⱼ`, strictly proper (relative degree 1:
//!    `deg Pᵢ = n − 1`). Each iteration solves, in the frequency `s/ω₀` scaled by the highest
//!    sample, `Σⱼ cᵢⱼ φⱼ(s) ≈ σ(s) Kᵢ(s)` with the common weight `σ(s) = d̃ + Σⱼ c̃ⱼ φⱼ(s)`
//!    (real basis functions per real pole and per complex pair) and the relaxation
//!    `Re Σₗ σ(jωₗ) = N`; the numerator unknowns of each output are eliminated by a QR of that
//!    output's rows (the "fast" variant: only the trailing `(n + 1) × (n + 1)` block of each
//!    output's `R` enters the system for `σ`, whose size does not grow with the outputs). The
//!    zeros of `σ`, the eigenvalues of `Λ − b c̃ᵀ/d̃`, are the new poles: reflected into the left
//!    half-plane and projected onto the admissible set of [`admissible`](crate::admissible) over
//!    the column's samples, as the per-coupling drivers do. With the poles fixed, each output's
//!    residues are a linear least-squares problem with the constraint `Kᵢ(0) = Σⱼ cᵢⱼ φⱼ(0) = 0`
//!    (no memory force at constant velocity), solved by eliminating the residue with the largest
//!    constraint coefficient. The iterate with the smallest weighted residual is kept, then
//!    refined by Levenberg–Marquardt on the true weighted residual with the residues eliminated
//!    (variable projection; poles as `ln(−p)`, or `ln(−σ)` and `ln ω` for a pair, so every step is
//!    stable), made admissible again; the order rule judges both fits. Every least squares is
//!    fdi's QR (never normal equations).
//! 2. **Weights.** Output `i`'s rows are weighted so that its squared residual is
//!    `(1 − R²_A) + (1 − R²_B)` of that coupling: the real part (the damping) by `1/√SS_B`, the
//!    imaginary part over `ω` (the added mass) by `1/√SS_A`, with `SS` the total sums of squares
//!    `r_squared` uses. Each output has its own samples (those its coupling was fitted to, after
//!    cleaning); samples another coupling of the column kept and this one dropped have weight 0.
//! 3. **Order** ([`smallest_order`]): the smallest `n` at which every coupling of the column
//!    meets the requirement [`reduce::compact`] uses (within the tolerance of its own model's
//!    `min(R²_A, R²_B)`, and at the floor where its own model is), up to the sum of the column's
//!    per-coupling orders; a column that finds none keeps its couplings' own realisations.
//!    The weights make the fit minimise the sum of the couplings' misfits, while the requirement
//!    is on each: when at an order only couplings within [`REWEIGHT_NEAR`] times their allowed
//!    misfit fail, their weights are multiplied by 1.2 times the square root of that ratio and
//!    the column refitted, up to [`REWEIGHT_ROUNDS`] times (a coupling with slack gives some of
//!    it to one without).
//! 4. **Realisation** ([`ColumnFit::to_state_space`]): the real modal form, `pⱼ` for a real pole
//!    (`B = 1`, `Cᵢ = rᵢⱼ`), `[[σ, ω], [−ω, σ]]` for a pair `σ ± jω` (`B = [2, 0]ᵀ`,
//!    `Cᵢ = [Re rᵢⱼ, Im rᵢⱼ]`). [`columns`] assembles the columns into the whole-matrix system,
//!    block diagonal over the columns, `B` selecting input `k` for column `k`'s block, `D = 0`,
//!    with `Σₖ nₖ` states.
//!
//! Sans-IO and deterministic (the columns are fitted in parallel, each deterministically).
//!
//! # References
//!
//! - B. Gustavsen and A. Semlyen, "Rational approximation of frequency domain responses by
//!   vector fitting", IEEE Trans. Power Delivery 14(3), 1999.
//! - B. Gustavsen, "Improving the pole relocating properties of vector fitting", IEEE Trans.
//!   Power Delivery 21(3), 2006.
//! - D. Deschrijver, M. Mrozowski, T. Dhaene and D. De Zutter, "Macromodeling of multiport systems
//!   using a fast implementation of the vector fitting method", IEEE Microwave and Wireless
//!   Components Letters 18(6), 2008.

use faer::Mat;
use fdi_fit::Complex64;
use rayon::prelude::*;

use crate::admissible::Band;
use crate::matrix::MatrixData;
use crate::model::r_squared;
use crate::reduce::{self, CompactMethod, CompactOptions, Fitted, Target, Targets};
use crate::statespace::{Realization, StateSpace};
use crate::{Polynomial, RadiationError};

/// The most vector-fitting iterations of one fit.
pub const MAX_ITERATIONS: usize = 30;

/// Iterations stop when no pole moves by more than this, relative to its modulus.
const CONVERGED: f64 = 1e-11;

/// Refits with raised weights at one order ([`smallest_order`]).
pub const REWEIGHT_ROUNDS: usize = 3;

/// Only couplings whose misfit `1 − min(R²_A, R²_B)` is at most this many times the one they
/// are allowed are reweighted; further off, the next order is tried instead.
pub const REWEIGHT_NEAR: f64 = 2.0;

/// The largest order [`smallest_order`] tries for a column.
pub const MAX_COLUMN_ORDER: usize = 40;

/// The samples of one output of a column: coupling `(i, k)`'s kernel on the frequencies it was
/// fitted to, with its weights.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct ColumnOutput {
    /// Force DOF, zero-based.
    pub i: usize,
    /// Frequencies, rad/s, ascending and positive.
    pub omega: Vec<f64>,
    /// `K(jω) = B(ω) + jω(A(ω) − A∞)` at `omega`.
    pub kernel: Vec<Complex64>,
    /// The weight of the added-mass residual `Im K/ω` (`1/√SS_A`).
    pub weight_a: f64,
    /// The weight of the damping residual `Re K` (`1/√SS_B`).
    pub weight_b: f64,
}

impl ColumnOutput {
    /// Output `i` from its added mass and damping at `omega` and its `A∞`, weighted so that its
    /// squared residual is `(1 − R²_A) + (1 − R²_B)` (module docs).
    pub fn new(
        i: usize,
        omega: &[f64],
        added_mass: &[f64],
        damping: &[f64],
        a_inf: f64,
    ) -> ColumnOutput {
        let kernel = omega
            .iter()
            .zip(added_mass)
            .zip(damping)
            .map(|((&w, &a), &b)| Complex64::new(b, w * (a - a_inf)))
            .collect();
        ColumnOutput {
            i,
            omega: omega.to_vec(),
            kernel,
            weight_a: 1.0 / reduce::r2_scale(added_mass).sqrt(),
            weight_b: 1.0 / reduce::r2_scale(damping).sqrt(),
        }
    }

    /// The row weights of sample `l`: (real part, imaginary part).
    fn weights(&self, l: usize) -> (f64, f64) {
        (self.weight_b, self.weight_a / self.omega[l])
    }
}

/// A joint fit of the outputs of one column on common poles (module docs).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct ColumnFit {
    /// The poles, rad/s: real poles, and complex pairs with the positive imaginary part first
    /// and its conjugate next.
    pub poles: Vec<Complex64>,
    /// Per output (in the order given), the residue of every pole, conjugate for a conjugate
    /// pole.
    pub residues: Vec<Vec<Complex64>>,
    /// Vector-fitting iterations done.
    pub iterations: usize,
}

impl ColumnFit {
    /// The number of poles, the states of the column.
    pub fn order(&self) -> usize {
        self.poles.len()
    }

    /// `K_i(jω)` of output `output` (its position in the outputs fitted).
    pub fn eval(&self, output: usize, omega: f64) -> Complex64 {
        let s = Complex64::new(0.0, omega);
        self.poles.iter().zip(&self.residues[output]).map(|(&p, &r)| r / (s - p)).sum()
    }

    /// The common denominator `Q(s) = Π (s − pⱼ)`, monic, ascending coefficients.
    pub fn denominator(&self) -> Polynomial {
        modes(&self.poles).iter().fold(Polynomial::constant(1.0), |q, m| &q * &m.factor())
    }

    /// The numerator `P_i(s)` of output `output` (`K_i = P_i/Q`): degree at most `n − 1`, with
    /// `P_i(0) = 0` up to rounding.
    pub fn numerator(&self, output: usize) -> Polynomial {
        let modes = modes(&self.poles);
        let res = &self.residues[output];
        let mut p = Polynomial::zero();
        for (j, m) in modes.iter().enumerate() {
            let r = res[m.index];
            // r/(s − λ) (+ conj) over the mode's factor.
            let own = if m.pole.im == 0.0 {
                Polynomial::constant(r.re)
            } else {
                // 2 Re(r (s − λ̄)) = 2 Re r s − 2 (Re r σ + Im r ω).
                let (sigma, w) = (m.pole.re, m.pole.im);
                Polynomial::new(vec![-2.0 * (r.re * sigma + r.im * w), 2.0 * r.re])
            };
            let rest = modes
                .iter()
                .enumerate()
                .filter(|&(l, _)| l != j)
                .fold(own, |acc, (_, o)| &acc * &o.factor());
            p = &p + &rest;
        }
        p
    }

    /// The single-input, multi-output real modal realisation (module docs): `n` states, one
    /// input, one output per output fitted, `D = 0`.
    pub fn to_state_space(&self) -> StateSpace {
        let n = self.order();
        let p = self.residues.len();
        let mut a = vec![0.0; n * n];
        let mut b = vec![0.0; n];
        let mut c = vec![0.0; p * n];
        for m in modes(&self.poles) {
            let j = m.index;
            if m.pole.im == 0.0 {
                a[j * n + j] = m.pole.re;
                b[j] = 1.0;
                for (o, res) in self.residues.iter().enumerate() {
                    c[o * n + j] = res[j].re;
                }
            } else {
                let (sigma, w) = (m.pole.re, m.pole.im);
                a[j * n + j] = sigma;
                a[j * n + j + 1] = w;
                a[(j + 1) * n + j] = -w;
                a[(j + 1) * n + j + 1] = sigma;
                b[j] = 2.0;
                for (o, res) in self.residues.iter().enumerate() {
                    c[o * n + j] = res[j].re;
                    c[o * n + j + 1] = res[j].im;
                }
            }
        }
        StateSpace {
            n_states: n,
            n_inputs: 1,
            n_outputs: p,
            a,
            b,
            c,
            d: vec![0.0; p],
            realization: Realization::Modal,
        }
    }
}

/// A real pole or a complex pair (the one with positive imaginary part) at position `index`.
struct Mode {
    index: usize,
    pole: Complex64,
}

impl Mode {
    /// `s − p`, or `(s − σ)² + ω²` for a pair.
    fn factor(&self) -> Polynomial {
        let p = self.pole;
        if p.im == 0.0 {
            Polynomial::new(vec![-p.re, 1.0])
        } else {
            Polynomial::new(vec![p.norm_sqr(), -2.0 * p.re, 1.0])
        }
    }
}

fn modes(poles: &[Complex64]) -> Vec<Mode> {
    let mut out = Vec::new();
    let mut j = 0;
    while j < poles.len() {
        out.push(Mode { index: j, pole: poles[j] });
        j += if poles[j].im == 0.0 { 1 } else { 2 };
    }
    out
}

/// The real basis at `s` for `poles` (scaled): `1/(s − p)` for a real pole;
/// `1/(s − p) + 1/(s − p̄)` and `j/(s − p) − j/(s − p̄)` for a pair.
fn basis(poles: &[Complex64], s: Complex64, out: &mut [Complex64]) {
    let mut j = 0;
    while j < poles.len() {
        let p = poles[j];
        if p.im == 0.0 {
            out[j] = 1.0 / (s - p);
            j += 1;
        } else {
            let (u, v) = (1.0 / (s - p), 1.0 / (s - p.conj()));
            out[j] = u + v;
            out[j + 1] = Complex64::new(0.0, 1.0) * (u - v);
            j += 2;
        }
    }
}

/// Real residue coordinates `x` (per basis function) to complex residues per pole.
fn residues_of(poles: &[Complex64], x: &[f64]) -> Vec<Complex64> {
    let mut out = vec![Complex64::new(0.0, 0.0); poles.len()];
    let mut j = 0;
    while j < poles.len() {
        if poles[j].im == 0.0 {
            out[j] = Complex64::new(x[j], 0.0);
            j += 1;
        } else {
            out[j] = Complex64::new(x[j], x[j + 1]);
            out[j + 1] = out[j].conj();
            j += 2;
        }
    }
    out
}

/// Poles with exact conjugate pairs (positive imaginary part first), from eigenvalues; `None`
/// when they do not pair up.
fn paired(eig: &[Complex64]) -> Option<Vec<Complex64>> {
    let tol = |z: Complex64| 1e-9 * z.norm().max(f64::MIN_POSITIVE);
    let mut real: Vec<f64> = eig.iter().filter(|z| z.im.abs() <= tol(**z)).map(|z| z.re).collect();
    let mut upper: Vec<Complex64> = eig.iter().copied().filter(|z| z.im > tol(*z)).collect();
    let lower = eig.iter().filter(|z| z.im < -tol(**z)).count();
    if lower != upper.len() || real.len() + 2 * upper.len() != eig.len() {
        return None;
    }
    real.sort_by(|a, b| a.abs().total_cmp(&b.abs()));
    upper.sort_by(|a, b| a.norm().total_cmp(&b.norm()));
    let mut out: Vec<Complex64> = real.into_iter().map(|r| Complex64::new(r, 0.0)).collect();
    for p in upper {
        out.push(p);
        out.push(p.conj());
    }
    Some(out)
}

/// Stable (reflected) and admissible (projected, in physical units over `band`) poles.
fn constrain(poles: &[Complex64], omega0: f64, band: &Band) -> Vec<Complex64> {
    let stable: Vec<Complex64> = poles
        .iter()
        .map(|&p| {
            let re = -p.re.abs();
            let re = if re < 0.0 { re } else { -1e-6 * p.norm().max(1e-6) };
            Complex64::new(re * omega0, p.im * omega0)
        })
        .collect();
    let physical = band.project(&stable).unwrap_or(stable);
    physical.iter().map(|p| p / omega0).collect()
}

/// Starting poles on the scaled band `[lo, hi]`: pairs at log-spaced frequencies with damping
/// ratio 0.1, and a real pole at the geometric mean for an odd order.
fn start(order: usize, lo: f64, hi: f64) -> Vec<Complex64> {
    let pairs = order / 2;
    let mut out = Vec::with_capacity(order);
    if order % 2 == 1 {
        out.push(Complex64::new(-(lo * hi).sqrt(), 0.0));
    }
    for l in 0..pairs {
        let t = if pairs > 1 { l as f64 / (pairs - 1) as f64 } else { 0.5 };
        let w = lo * (hi / lo).powf(t);
        let p = Complex64::new(-0.1 * w, w * (1.0f64 - 0.01).sqrt());
        out.push(p);
        out.push(p.conj());
    }
    out
}

/// The weighted rows of output `o` for the basis at the scaled frequencies: per sample, the
/// real and the imaginary part, as `(weights, basis values)`.
struct Rows {
    /// Per output, per sample: the basis at `jω/ω₀`.
    phi: Vec<Vec<Vec<Complex64>>>,
}

impl Rows {
    fn new(outputs: &[ColumnOutput], poles: &[Complex64], omega0: f64) -> Rows {
        let n = poles.len();
        let phi = outputs
            .iter()
            .map(|o| {
                o.omega
                    .iter()
                    .map(|&w| {
                        let mut row = vec![Complex64::new(0.0, 0.0); n];
                        basis(poles, Complex64::new(0.0, w / omega0), &mut row);
                        row
                    })
                    .collect()
            })
            .collect();
        Rows { phi }
    }
}

/// The residues of every output on `poles` (scaled) with `K_i(0) = 0`, and the total weighted
/// squared residual; `None` when a solve fails.
fn fit_residues(
    outputs: &[ColumnOutput],
    poles: &[Complex64],
    rows: &Rows,
) -> Option<(Vec<Vec<f64>>, f64)> {
    fit_residues_into(outputs, poles, rows, None)
}

/// [`fit_residues`], also writing the weighted residuals (per output, per sample, real then
/// imaginary part) to `residual` when given.
fn fit_residues_into(
    outputs: &[ColumnOutput],
    poles: &[Complex64],
    rows: &Rows,
    mut residual: Option<&mut Vec<f64>>,
) -> Option<(Vec<Vec<f64>>, f64)> {
    if let Some(r) = residual.as_deref_mut() {
        r.clear();
    }
    let n = poles.len();
    // φⱼ(0), real.
    let mut g = vec![Complex64::new(0.0, 0.0); n];
    basis(poles, Complex64::new(0.0, 0.0), &mut g);
    let g: Vec<f64> = g.iter().map(|z| z.re).collect();
    let pivot = (0..n).max_by(|&a, &b| g[a].abs().total_cmp(&g[b].abs()))?;
    let free: Vec<usize> = (0..n).filter(|&j| j != pivot).collect();
    let mut cost = 0.0;
    let mut all = Vec::with_capacity(outputs.len());
    for (o, out) in outputs.iter().enumerate() {
        let m = out.omega.len();
        let cols = free.len();
        let mut a = crate::lstsq::ColMajor::zeros(2 * m, cols.max(1));
        let mut rhs = vec![0.0; 2 * m];
        for (l, phi) in rows.phi[o].iter().enumerate() {
            let (wr, wi) = out.weights(l);
            for (c, &j) in free.iter().enumerate() {
                let v = phi[j] - phi[pivot] * (g[j] / g[pivot]);
                a.set(2 * l, c, wr * v.re);
                a.set(2 * l + 1, c, wi * v.im);
            }
            rhs[2 * l] = wr * out.kernel[l].re;
            rhs[2 * l + 1] = wi * out.kernel[l].im;
        }
        let y = if cols == 0 { Vec::new() } else { crate::lstsq::solve_cm(a, &rhs)? };
        let mut x = vec![0.0; n];
        for (c, &j) in free.iter().enumerate() {
            x[j] = y[c];
        }
        x[pivot] = -free.iter().zip(&y).map(|(&j, v)| g[j] * v).sum::<f64>() / g[pivot];
        for (l, phi) in rows.phi[o].iter().enumerate() {
            let (wr, wi) = out.weights(l);
            let k: Complex64 = phi.iter().zip(&x).map(|(p, v)| p * v).sum();
            let e = k - out.kernel[l];
            cost += (wr * e.re).powi(2) + (wi * e.im).powi(2);
            if let Some(r) = residual.as_deref_mut() {
                r.extend([wr * e.re, wi * e.im]);
            }
        }
        if !x.iter().all(|v| v.is_finite()) {
            return None;
        }
        all.push(x);
    }
    Some((all, cost))
}

/// One relaxed pole relocation (module docs); `None` when a solve fails.
fn relocate(outputs: &[ColumnOutput], poles: &[Complex64], rows: &Rows) -> Option<Vec<Complex64>> {
    let n = poles.len();
    let width = 2 * n + 1;
    let mut stacked: Vec<Vec<f64>> = Vec::new();
    let mut norm2 = 0.0;
    let mut sum_phi = vec![0.0; n];
    let mut samples = 0usize;
    for (o, out) in outputs.iter().enumerate() {
        let m = out.omega.len();
        if 2 * m < width {
            continue;
        }
        let mat = Mat::<f64>::from_fn(2 * m, width, |r, c| {
            let l = r / 2;
            let (wr, wi) = out.weights(l);
            let phi = &rows.phi[o][l];
            let f = out.kernel[l];
            let v = if c < n {
                phi[c]
            } else if c < 2 * n {
                -f * phi[c - n]
            } else {
                -f
            };
            if r % 2 == 0 { wr * v.re } else { wi * v.im }
        });
        let r = mat.qr().thin_R().to_owned();
        for row in n..width {
            stacked.push((n..width).map(|c| r[(row, c)]).collect());
        }
        for (l, phi) in rows.phi[o].iter().enumerate() {
            let (wr, wi) = out.weights(l);
            norm2 += (wr * out.kernel[l].re).powi(2) + (wi * out.kernel[l].im).powi(2);
            for j in 0..n {
                sum_phi[j] += phi[j].re;
            }
        }
        samples += m;
    }
    if stacked.is_empty() || samples == 0 {
        return None;
    }
    // The relaxation Re Σ σ(jωₗ) = N over every output's samples, weighted as the data.
    let scale = norm2.sqrt() / samples as f64;
    let mut last: Vec<f64> = sum_phi.iter().map(|v| scale * v).collect();
    last.push(scale * samples as f64);
    stacked.push(last);
    let mut rhs = vec![0.0; stacked.len()];
    rhs[stacked.len() - 1] = scale * samples as f64;
    let a = Mat::<f64>::from_fn(stacked.len(), n + 1, |r, c| stacked[r][c]);
    let x = crate::lstsq::solve(a, &rhs)?;
    let (ct, mut d) = (&x[..n], x[n]);
    if d.abs() < 1e-8 {
        d = if d < 0.0 { -1e-8 } else { 1e-8 };
    }
    // Zeros of σ: eigenvalues of Λ − b c̃ᵀ / d̃.
    let mut h = Mat::<f64>::zeros(n, n);
    let mut b = vec![0.0; n];
    let mut j = 0;
    while j < n {
        let p = poles[j];
        if p.im == 0.0 {
            h[(j, j)] = p.re;
            b[j] = 1.0;
            j += 1;
        } else {
            h[(j, j)] = p.re;
            h[(j, j + 1)] = p.im;
            h[(j + 1, j)] = -p.im;
            h[(j + 1, j + 1)] = p.re;
            b[j] = 2.0;
            j += 2;
        }
    }
    for r in 0..n {
        for c in 0..n {
            h[(r, c)] -= b[r] * ct[c] / d;
        }
    }
    let eig = h.eigenvalues().ok()?;
    if !eig.iter().all(|z| z.re.is_finite() && z.im.is_finite()) {
        return None;
    }
    paired(&eig)
}

/// The joint fit of `outputs` (one column, at least one output with samples) at `order ≥ 1`
/// (module docs).
///
/// # Errors
///
/// [`RadiationError::Reduction`] when there are no samples, a frequency is not positive and
/// finite, or no iteration gives a finite fit.
pub fn fit_column(outputs: &[ColumnOutput], order: usize) -> Result<ColumnFit, RadiationError> {
    let (fit, refined) = fit_column_both(outputs, order)?;
    Ok(refined.unwrap_or(fit))
}

/// [`fit_column`]'s vector fit, and its refinement ([`refine`]) when that lowered the weighted
/// cost. The lower sum of the outputs' misfits can leave one output further from its
/// requirement, so [`fit_meeting`] judges both.
fn fit_column_both(
    outputs: &[ColumnOutput],
    order: usize,
) -> Result<(ColumnFit, Option<ColumnFit>), RadiationError> {
    let mut union: Vec<f64> = outputs.iter().flat_map(|o| o.omega.iter().copied()).collect();
    union.sort_by(f64::total_cmp);
    union.dedup();
    if order == 0 || union.len() < 2 || !union.iter().all(|w| w.is_finite() && *w > 0.0) {
        return Err(RadiationError::Reduction {
            reason: "a column fit needs an order, two samples and positive frequencies",
        });
    }
    let omega0 = union[union.len() - 1];
    let band = Band::new(&union);
    let mut poles = constrain(&start(order, union[0] / omega0, 1.0), omega0, &band);
    // The best iterate: weighted cost, poles (scaled), residue coordinates per output.
    type Iterate = (f64, Vec<Complex64>, Vec<Vec<f64>>);
    let mut best: Option<Iterate> = None;
    let mut iterations = 0;
    for it in 0..=MAX_ITERATIONS {
        let rows = Rows::new(outputs, &poles, omega0);
        if let Some((x, cost)) = fit_residues(outputs, &poles, &rows)
            && best.as_ref().is_none_or(|b| cost < b.0)
        {
            best = Some((cost, poles.clone(), x));
        }
        if it == MAX_ITERATIONS {
            break;
        }
        let Some(next) = relocate(outputs, &poles, &rows) else { break };
        let next = constrain(&next, omega0, &band);
        iterations = it + 1;
        let moved = next.len() != poles.len()
            || next.iter().zip(&poles).any(|(a, b)| (a - b).norm() > CONVERGED * a.norm());
        poles = next;
        if !moved {
            break;
        }
    }
    let (cost, poles, x) =
        best.ok_or(RadiationError::Reduction { reason: "the column fit did not give a model" })?;
    let make = |poles: &[Complex64], x: &[Vec<f64>]| {
        let residues = x.iter().map(|x| residues_of(poles, x)).collect();
        ColumnFit {
            poles: poles.iter().map(|p| p * omega0).collect(),
            residues: residues_scaled(residues, omega0),
            iterations,
        }
    };
    let refined = match refine(outputs, &poles, omega0, &band) {
        Some((p, x, c)) if c < cost => Some(make(&p, &x)),
        _ => None,
    };
    Ok((make(&poles, &x), refined))
}

/// Levenberg–Marquardt iterations of [`refine`].
const REFINE_ITERATIONS: usize = 40;

/// The pole parameters of [`refine`] (scaled): `ln(−p)` for a real pole, `ln(−σ)` and `ln ω`
/// for a pair `σ ± jω`, so that every step keeps the poles stable and the pairs paired.
fn pole_parameters(poles: &[Complex64]) -> Option<Vec<f64>> {
    let mut theta = Vec::with_capacity(poles.len());
    for m in modes(poles) {
        if m.pole.re >= 0.0 || m.pole.re.is_nan() {
            return None;
        }
        theta.push((-m.pole.re).ln());
        if m.pole.im != 0.0 {
            theta.push(m.pole.im.abs().ln());
        }
    }
    Some(theta)
}

/// The poles (scaled) of the parameters `theta` of `shape` (the poles the parameters came from:
/// which are real, which are pairs).
fn poles_of(theta: &[f64], shape: &[Complex64]) -> Vec<Complex64> {
    let mut out = Vec::with_capacity(shape.len());
    let mut t = 0;
    for m in modes(shape) {
        if m.pole.im == 0.0 {
            out.push(Complex64::new(-theta[t].exp(), 0.0));
            t += 1;
        } else {
            let p = Complex64::new(-theta[t].exp(), theta[t + 1].exp());
            out.extend([p, p.conj()]);
            t += 2;
        }
    }
    out
}

/// The weighted cost of the common poles refined by Levenberg–Marquardt on the true weighted
/// residual, the residues eliminated (variable projection, the Jacobian by forward
/// differences): relaxed vector fitting minimises a linearised residual, whose optimum is not
/// the output error's. The result is made admissible again over `band` and returned with its
/// residue coordinates and cost; `None` if a solve fails.
fn refine(
    outputs: &[ColumnOutput],
    poles: &[Complex64],
    omega0: f64,
    band: &Band,
) -> Option<(Vec<Complex64>, Vec<Vec<f64>>, f64)> {
    let shape = poles.to_vec();
    let mut theta = pole_parameters(poles)?;
    let eval = |theta: &[f64], r: &mut Vec<f64>| -> Option<f64> {
        let poles = poles_of(theta, &shape);
        let rows = Rows::new(outputs, &poles, omega0);
        fit_residues_into(outputs, &poles, &rows, Some(r)).map(|(_, c)| c)
    };
    let mut r = Vec::new();
    let mut cost = eval(&theta, &mut r)?;
    let np = theta.len();
    let mut lambda: f64 = 1e-3;
    let mut shifted = Vec::new();
    // A failed evaluation or solve ends the iteration with the best point so far.
    'iterations: for _ in 0..REFINE_ITERATIONS {
        let rows = r.len();
        let mut jac = Mat::<f64>::zeros(rows + np, np);
        for j in 0..np {
            let h = 1e-7 * theta[j].abs().max(1.0);
            let mut t = theta.clone();
            t[j] += h;
            if eval(&t, &mut shifted).is_none() {
                break 'iterations;
            }
            for (l, (a, b)) in shifted.iter().zip(&r).enumerate() {
                jac[(l, j)] = (a - b) / h;
            }
        }
        let mut rhs: Vec<f64> = r.iter().map(|v| -v).collect();
        rhs.resize(rows + np, 0.0);
        let mut improved = false;
        while lambda < 1e8 {
            // Damping scaled by the column norms (Marquardt).
            for j in 0..np {
                let norm: f64 = (0..rows).map(|l| jac[(l, j)].powi(2)).sum::<f64>().sqrt();
                jac[(rows + j, j)] = lambda.sqrt() * norm.max(1e-12);
            }
            let Some(step) = crate::lstsq::solve(jac.clone(), &rhs) else { break 'iterations };
            let t: Vec<f64> = theta.iter().zip(&step).map(|(a, d)| a + d).collect();
            let mut trial = Vec::new();
            match eval(&t, &mut trial) {
                Some(c) if c < cost => {
                    let gain = (cost - c) / cost.max(f64::MIN_POSITIVE);
                    (theta, r, cost) = (t, trial, c);
                    lambda = (lambda / 3.0).max(1e-9);
                    improved = gain > 1e-9;
                    break;
                }
                _ => lambda *= 4.0,
            }
        }
        if !improved {
            break;
        }
    }
    let poles = constrain(&poles_of(&theta, &shape), omega0, band);
    let rows = Rows::new(outputs, &poles, omega0);
    let (x, cost) = fit_residues(outputs, &poles, &rows)?;
    Some((poles, x, cost))
}

/// Residues in the scaled frequency to physical ones: `r/(s/ω₀ − p) = ω₀ r/(s − ω₀ p)`.
fn residues_scaled(residues: Vec<Vec<Complex64>>, omega0: f64) -> Vec<Vec<Complex64>> {
    residues.into_iter().map(|r| r.into_iter().map(|v| v * omega0).collect()).collect()
}

/// `(R²_A, R²_B)` of output `o` of `fit` against the added mass `a_inf + Im K/ω` and damping.
fn r2_pair(fit: &ColumnFit, o: usize, out: &ColumnOutput) -> (f64, f64) {
    let k: Vec<Complex64> = out.omega.iter().map(|&w| fit.eval(o, w)).collect();
    let a_data: Vec<f64> = out.kernel.iter().zip(&out.omega).map(|(z, w)| z.im / w).collect();
    let a_model: Vec<f64> = k.iter().zip(&out.omega).map(|(z, w)| z.im / w).collect();
    let b_data: Vec<f64> = out.kernel.iter().map(|z| z.re).collect();
    let b_model: Vec<f64> = k.iter().map(|z| z.re).collect();
    (r_squared(&a_data, &a_model), r_squared(&b_data, &b_model))
}

/// The smallest order in `2..=max_order` at which the joint fit of `outputs` keeps every output
/// within `options` of the R² pair `before[o]` of its own model (the rule of
/// [`reduce::compact`]), with the fit and every output's `(R²_A, R²_B)`; `None` when no order
/// does. R² is computed on `A − A∞` (R² does not depend on the constant).
pub fn smallest_order(
    outputs: &[ColumnOutput],
    before: &[(f64, f64)],
    options: &CompactOptions,
    max_order: usize,
) -> Option<(ColumnFit, Vec<(f64, f64)>)> {
    (2..=max_order.min(MAX_COLUMN_ORDER)).find_map(|n| fit_meeting(outputs, n, before, options))
}

/// The joint fit of `outputs` at `order` if every output meets the requirement (with its
/// `(R²_A, R²_B)`), after at most [`REWEIGHT_ROUNDS`] refits with the weights of the outputs
/// just short of it raised (module docs); `None` if none does.
fn fit_meeting(
    outputs: &[ColumnOutput],
    order: usize,
    before: &[(f64, f64)],
    options: &CompactOptions,
) -> Option<(ColumnFit, Vec<(f64, f64)>)> {
    let floor = options.floor.unwrap_or(f64::NEG_INFINITY);
    let need: Vec<f64> =
        before.iter().map(|&b| reduce::need(b, options.tolerance, floor)).collect();
    let mut weighted: Option<Vec<ColumnOutput>> = None;
    for round in 0..=REWEIGHT_ROUNDS {
        let outs = weighted.as_deref().unwrap_or(outputs);
        let (fit, refined) = fit_column_both(outs, order).ok()?;
        // Per output, its misfit over the misfit it is allowed (0: it meets the requirement).
        let judge = |fit: &ColumnFit| -> (Vec<(f64, f64)>, Vec<f64>) {
            let r2: Vec<(f64, f64)> =
                outs.iter().enumerate().map(|(o, out)| r2_pair(fit, o, out)).collect();
            let ratio = r2
                .iter()
                .zip(&need)
                .map(|(&(a, b), &need)| {
                    let (now, allowed) = (1.0 - a.min(b), 1.0 - need);
                    if now.is_nan() {
                        f64::INFINITY
                    } else if now <= allowed {
                        0.0
                    } else if allowed > 0.0 {
                        now / allowed
                    } else {
                        f64::INFINITY
                    }
                })
                .collect();
            (r2, ratio)
        };
        let (r2, ratio) = judge(&fit);
        let (fit, r2, ratio) = match refined {
            Some(refined) => {
                let (r2_refined, ratio_refined) = judge(&refined);
                let worst = |r: &[f64]| r.iter().fold(0.0f64, |m, &v| m.max(v));
                if worst(&ratio) <= 0.0 && worst(&ratio_refined) > 0.0 {
                    (fit, r2, ratio)
                } else {
                    (refined, r2_refined, ratio_refined)
                }
            }
            None => (fit, r2, ratio),
        };
        if ratio.iter().all(|&r| r <= 0.0) {
            return Some((fit, r2));
        }
        if round == REWEIGHT_ROUNDS || ratio.iter().any(|&r| r > REWEIGHT_NEAR) {
            return None;
        }
        let mut next = outs.to_vec();
        for (out, &r) in next.iter_mut().zip(&ratio) {
            if r > 0.0 {
                // An output's squared residual scales with the square of its weights.
                let boost = 1.2 * r.sqrt();
                out.weight_a *= boost;
                out.weight_b *= boost;
            }
        }
        weighted = Some(next);
    }
    None
}

/// One column of a [`Columns`] realisation.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Column {
    /// Motion DOF, zero-based.
    pub k: usize,
    /// The force DOFs of its identified couplings, zero-based, ascending.
    pub outputs: Vec<usize>,
    /// Its states: the order of the joint fit, or the sum of its couplings' own orders.
    pub states: usize,
    /// Whether the joint fit met the requirements; otherwise the couplings' own realisations
    /// are kept for this column.
    pub joint: bool,
    /// The sum of its couplings' own orders.
    pub own_states: usize,
}

/// The column realisation of a fit ([`columns`]).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Columns {
    /// The system, with every coupling's R² before and after, as [`reduce::compact`] reports
    /// it ([`reduce::Compact::method`] [`CompactMethod::Columns`]; no a-priori bound, `bound`
    /// 0, no Hankel values).
    pub compact: reduce::Compact,
    /// Every motion DOF with an identified coupling, ascending.
    pub columns: Vec<Column>,
}

/// Column `k`'s part of the block sum: its couplings' own realisations side by side, one input.
fn own_blocks(
    full: &crate::MimoStateSpace,
    k: usize,
    n_dofs: usize,
) -> (Vec<f64>, Vec<f64>, Vec<f64>, usize) {
    let sys = &full.system;
    let nn = sys.n_states;
    let blocks: Vec<_> = full.blocks.iter().filter(|b| b.k == k).collect();
    let states: usize = blocks.iter().map(|b| b.n_states).sum();
    let mut a = vec![0.0; states * states];
    let mut b = vec![0.0; states];
    let mut c = vec![0.0; n_dofs * states];
    let mut at = 0;
    for blk in blocks {
        for r in 0..blk.n_states {
            for s in 0..blk.n_states {
                a[(at + r) * states + at + s] = sys.a[(blk.offset + r) * nn + blk.offset + s];
            }
            b[at + r] = sys.b[(blk.offset + r) * sys.n_inputs + k];
            c[blk.i * states + at + r] = sys.c[blk.i * nn + blk.offset + r];
        }
        at += blk.n_states;
    }
    (a, b, c, states)
}

/// The column realisation of `fitted` against `data` (module docs): every column with an
/// identified coupling fitted jointly at its smallest order that keeps each of its couplings
/// within `options` of its own model ([`smallest_order`], up to the column's per-coupling
/// orders), the column's own blocks where none does; then assembled. When `accept` refuses
/// the system, the columns' next orders that meet the R² rule are tried (twice at most).
/// `None` when no system is accepted or none is smaller than the block sum.
///
/// # Errors
///
/// As [`reduce::compact`] for the checks of `data` and `options`.
pub fn columns(
    fitted: &Fitted<'_>,
    data: &MatrixData,
    options: &CompactOptions,
    accept: &dyn Fn(&StateSpace) -> reduce::Admission,
) -> Result<Option<Columns>, RadiationError> {
    let Targets { grid, targets, scaling } = Targets::new(fitted, data, options)?;
    let n = fitted.matrix.n_dofs;
    let full = fitted.matrix.to_state_space();
    let block_states = full.system.n_states;
    let mut ks: Vec<usize> = targets.iter().map(|t| t.k).collect();
    ks.sort_unstable();
    ks.dedup();
    let own_order = |t: &Target| {
        fitted
            .matrix
            .couplings
            .iter()
            .find(|c| c.i == t.i && c.k == t.k)
            .map_or(0, |c| c.model.order)
    };
    /// What one column's fits need, built once: its outputs' samples, the R² pairs of their own
    /// models, their force DOFs and the sum of their own orders.
    struct ColumnData {
        outs: Vec<ColumnOutput>,
        before: Vec<(f64, f64)>,
        outputs: Vec<usize>,
        own: usize,
    }
    let per_column: Vec<ColumnData> = ks
        .iter()
        .map(|&k| {
            let ts: Vec<&Target> = targets.iter().filter(|t| t.k == k).collect();
            let outs = ts
                .iter()
                .map(|t| {
                    let w: Vec<f64> = t.at.iter().map(|&f| grid[f]).collect();
                    ColumnOutput::new(t.i, &w, &t.added_mass, &t.damping, t.a_inf)
                })
                .collect();
            ColumnData {
                outs,
                before: ts.iter().map(|t| t.before).collect(),
                outputs: ts.iter().map(|t| t.i).collect(),
                own: ts.iter().map(|t| own_order(t)).sum(),
            }
        })
        .collect();
    // Per column: the orders to try in turn, found lazily from `from` upward.
    let fit_from = |col: &ColumnData, from: usize| -> Option<ColumnFit> {
        (from.max(2)..col.own.min(MAX_COLUMN_ORDER + 1))
            .find_map(|m| fit_meeting(&col.outs, m, &col.before, options).map(|(fit, _)| fit))
    };
    let mut current: Vec<Option<ColumnFit>> =
        per_column.par_iter().map(|col| fit_from(col, 2)).collect();
    for round in 0..3 {
        // Assemble.
        // Per column: k, then its block's A (m × m), B (m), C (n × m) and m.
        type Part = (usize, Vec<f64>, Vec<f64>, Vec<f64>, usize);
        let mut parts: Vec<Part> = Vec::new();
        let mut cols = Vec::new();
        for ((&k, col), fit) in ks.iter().zip(&per_column).zip(&current) {
            let (own, outputs) = (col.own, col.outputs.clone());
            match fit {
                Some(f) => {
                    let ss = f.to_state_space();
                    let m = ss.n_states;
                    let mut c = vec![0.0; n * m];
                    for (o, &i) in outputs.iter().enumerate() {
                        c[i * m..(i + 1) * m].copy_from_slice(&ss.c[o * m..(o + 1) * m]);
                    }
                    parts.push((k, ss.a, ss.b, c, m));
                    cols.push(Column { k, outputs, states: m, joint: true, own_states: own });
                }
                None => {
                    let (a, b, c, m) = own_blocks(&full, k, n);
                    parts.push((k, a, b, c, m));
                    cols.push(Column { k, outputs, states: m, joint: false, own_states: own });
                }
            }
        }
        let states: usize = parts.iter().map(|p| p.4).sum();
        if states >= block_states {
            return Ok(None);
        }
        let mut sys = StateSpace {
            n_states: states,
            n_inputs: n,
            n_outputs: n,
            a: vec![0.0; states * states],
            b: vec![0.0; states * n],
            c: vec![0.0; n * states],
            d: vec![0.0; n * n],
            realization: Realization::Modal,
        };
        let mut at = 0;
        for (k, a, b, c, m) in &parts {
            for r in 0..*m {
                for s in 0..*m {
                    sys.a[(at + r) * states + at + s] = a[r * m + s];
                }
                sys.b[(at + r) * n + k] = b[r];
                for i in 0..n {
                    sys.c[i * states + at + r] = c[i * m + r];
                }
            }
            at += m;
        }
        if cols.iter().any(|c| !c.joint) {
            sys.realization = Realization::Assembled;
        }
        let admitted = match accept(&sys) {
            reduce::Admission::Refused => None,
            reduce::Admission::Accepted => Some((sys, Vec::new())),
            reduce::Admission::Repaired { system, diagonals } => Some((system, diagonals)),
        };
        let judged = admitted.and_then(|(sys, repaired)| {
            let response = reduce::responses(&sys, false, &grid);
            let after: Vec<(f64, f64)> =
                targets.iter().map(|t| reduce::r2_of(t, &grid, &response, n)).collect();
            // A repaired system meets the R² rule again, or is refused.
            let meets = repaired.is_empty()
                || targets.iter().zip(&after).all(|(t, &a)| {
                    reduce::meets(
                        t.before,
                        a,
                        options.tolerance,
                        options.floor.unwrap_or(f64::NEG_INFINITY),
                    )
                });
            meets.then_some((sys, repaired, after))
        });
        if let Some((sys, repaired, after)) = judged {
            let compact = reduce::Compact {
                system: sys,
                full_states: block_states,
                reduced: true,
                refitted: false,
                method: CompactMethod::Columns,
                hankel: Vec::new(),
                scaling: scaling.clone(),
                bound: 0.0,
                static_correction: 0.0,
                couplings: reduce::changes(&targets, &after),
                repaired,
            };
            return Ok(Some(Columns { compact, columns: cols }));
        }
        if round == 2 {
            break;
        }
        current = per_column
            .par_iter()
            .zip(&current)
            .map(|(col, fit)| fit.as_ref().and_then(|f| fit_from(col, f.order() + 1)))
            .collect();
    }
    Ok(None)
}
