//! Passivity of a fluid-memory kernel: the exact test over all ω ≥ 0 and its enforcement.
//!
//! **Test.** `Re K(jω) = Re[P(jω) Q(−jω)] / |Q(jω)|²`, and the numerator is a real even
//! polynomial `E(ω)`; the bands where `Re K < 0` are bounded by the positive roots of odd
//! multiplicity of `F(x) = E(√x)` (fdi-poly's [`negative_bands`](fdi_poly::passivity::negative_bands)).
//! The kernel is evaluated in the variable `s/ω_c` (`ω_c` the geometric mean of the pole
//! magnitudes) so that `F` has coefficients of comparable size; edges are mapped back to rad/s.
//!
//! **Enforcement.** For the fixed denominator `Q`, the numerator parameters enter both the
//! fitting cost `(1 − R²_A) + (1 − R²_B)` and `Re K(jω)` linearly, so the most accurate passive
//! model with that denominator is a small quadratic program:
//!
//! ```text
//! min ‖M x − d‖²   subject to   Re K(jωᵢ; x) ≥ μ · k_max · ρ(ωᵢ/ω₀),   ρ(x) = 4x²/(1 + x²)²,
//! ```
//!
//! on a dense logarithmic grid three decades beyond the data on each side, plus the two
//! asymptotes (the coefficients of `x` and of the highest power of `F`, which give the sign of
//! `Re K` as ω → 0 and ω → ∞). The margin shape `ρ` decays like `Re K` itself at both ends
//! (`ω²` and `ω⁻²`), and `k_max = max |K(jωₗ)|` on the data. With `M = QR`, the program becomes a
//! least-distance program solved through its NNLS dual (Lawson & Hanson 1974). The exact test
//! then checks the result over all ω; if it still finds a negative band (between grid points),
//! the band's worst point is added to the grid, the margin `μ` multiplied by 4, and the program
//! solved again.

use faer::Mat;
use fdi_fit::{PolyError, Polynomial, RationalFunction, log_grid};

use crate::model::{MinRealPart, PassivityReport};
use crate::nnls;
use crate::structured::{Problem, ScaledModel};

/// Exact passivity test of `kernel` over all ω ≥ 0.
///
/// `omega` (rad/s, may be empty) only sets the scale of [`MinRealPart::relative`]: the largest
/// `|K(jωₗ)|` on it (on a wide grid around the poles when empty).
///
/// # Errors
///
/// As [`Polynomial::roots`].
///
/// # Examples
///
/// ```
/// use fdi_poly::{Polynomial, RationalFunction};
/// use fdi_radiation::passivity::check_passivity;
///
/// // K(s) = s / (s² + 0.2 s + 1) is positive real.
/// let k = RationalFunction::new(Polynomial::new(vec![0.0, 1.0]), Polynomial::new(vec![1.0, 0.2, 1.0]));
/// assert!(check_passivity(&k, &[])?.passive);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn check_passivity(
    kernel: &RationalFunction,
    omega: &[f64],
) -> Result<PassivityReport, PolyError> {
    let wc = characteristic_frequency(kernel)?;
    let num = kernel.num.scale_variable(wc);
    let den = kernel.den.scale_variable(wc);
    let lead = den.leading();
    let (num, den) =
        if lead != 0.0 { (num.scale(1.0 / lead), den.scale(1.0 / lead)) } else { (num, den) };
    let bands: Vec<(f64, f64)> = fdi_poly::passivity::negative_bands(&num, &den)?
        .into_iter()
        .map(|(lo, hi)| (lo * wc, hi * wc))
        .collect();
    if bands.is_empty() {
        return Ok(PassivityReport { passive: true, negative_bands: bands, min_re_k: None });
    }
    let kmax = if omega.is_empty() {
        log_grid(wc * 1e-3, wc * 1e3, 400)
            .iter()
            .map(|&w| kernel.eval_jw(w).norm())
            .fold(0.0, f64::max)
    } else {
        omega.iter().map(|&w| kernel.eval_jw(w).norm()).fold(0.0, f64::max)
    };
    let mut worst: Option<(f64, f64)> = None;
    for &(lo, hi) in &bands {
        let (w, v) = band_minimum(kernel, lo, hi, wc);
        if worst.is_none_or(|(_, wv)| v < wv) {
            worst = Some((w, v));
        }
    }
    let min_re_k = worst.map(|(omega, value)| MinRealPart {
        omega,
        value,
        relative: if kmax > 0.0 { value / kmax } else { value },
    });
    Ok(PassivityReport { passive: false, negative_bands: bands, min_re_k })
}

/// Geometric mean of the pole magnitudes (1 when there are none or they are all zero).
fn characteristic_frequency(kernel: &RationalFunction) -> Result<f64, PolyError> {
    if kernel.den.degree().unwrap_or(0) == 0 {
        return Ok(1.0);
    }
    let poles = kernel.den.roots()?;
    let logs: Vec<f64> = poles.iter().map(|p| p.norm()).filter(|&m| m > 0.0).map(f64::ln).collect();
    if logs.is_empty() {
        return Ok(1.0);
    }
    Ok((logs.iter().sum::<f64>() / logs.len() as f64).exp())
}

/// Location and value of the minimum of `Re K(jω)` in `[lo, hi]` (a dense scan, then golden section).
fn band_minimum(kernel: &RationalFunction, lo: f64, hi: f64, wc: f64) -> (f64, f64) {
    let lo_eff = if lo > 0.0 { lo } else { (hi.min(wc) * 1e-6).max(f64::MIN_POSITIVE) };
    let hi_eff = if hi.is_finite() { hi } else { lo_eff.max(wc) * 1e6 };
    let re = |w: f64| kernel.eval_jw(w).re;
    let pts = log_grid(lo_eff, hi_eff, 257);
    let (mut k_best, mut v_best) = (0, f64::INFINITY);
    for (k, &w) in pts.iter().enumerate() {
        let v = re(w);
        if v < v_best {
            k_best = k;
            v_best = v;
        }
    }
    // Golden-section search in log ω between the neighbours of the best sample.
    let mut a = pts[k_best.saturating_sub(1)].ln();
    let mut b = pts[(k_best + 1).min(pts.len() - 1)].ln();
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let mut c = b - g * (b - a);
    let mut d = a + g * (b - a);
    for _ in 0..60 {
        if re(c.exp()) < re(d.exp()) {
            b = d;
        } else {
            a = c;
        }
        c = b - g * (b - a);
        d = a + g * (b - a);
    }
    let w = (0.5 * (a + b)).exp();
    let v = re(w);
    if v < v_best { (w, v) } else { (pts[k_best], v_best) }
}

/// Margin shape `ρ(x) = 4x²/(1 + x²)²`: 1 at x = 1, `4x²` as x → 0 and `4/x²` as x → ∞.
fn margin_shape(x: f64) -> f64 {
    let x2 = x * x;
    4.0 * x2 / ((1.0 + x2) * (1.0 + x2))
}

/// Result of [`enforce`], in scaled variables.
#[derive(Debug, Clone)]
pub(crate) struct Enforced {
    pub(crate) kernel: RationalFunction,
    pub(crate) a: f64,
    pub(crate) rounds: usize,
    pub(crate) n_constraints: usize,
    pub(crate) margin: f64,
    pub(crate) success: bool,
}

/// The kernel `K(s) = s P'(s)/Q(s)` and `a` of a scaled model, in the original variable.
pub(crate) fn kernel_of(problem: &Problem, m: &ScaledModel) -> (f64, RationalFunction) {
    let (a, p, q) = problem.unscale(m);
    (a, RationalFunction::new(p.shift_up(1), q))
}

/// Re-estimates the numerator for the fixed scaled denominator `q` under `Re K(jω) ≥ 0`.
///
/// Returns `None` on a numerical breakdown; `success = false` when the program is infeasible
/// or the exact test still fails after the last round.
pub(crate) fn enforce(problem: &Problem, q: &Polynomial, omega: &[f64]) -> Option<Enforced> {
    let n = q.degree()?;
    let (m_mat, d) = problem.numerator_system(q);
    let cols = m_mat.ncols();
    // QR of [M D | d] with unit-norm columns D: R and c = Qᵀd in one factorisation.
    let rows = m_mat.nrows();
    let scale: Vec<f64> = (0..cols)
        .map(|j| {
            let s = m_mat.col(j).norm_l2();
            if s > 0.0 { 1.0 / s } else { 1.0 }
        })
        .collect();
    let aug =
        Mat::<f64>::from_fn(
            rows,
            cols + 1,
            |i, j| if j < cols { m_mat[(i, j)] * scale[j] } else { d[i] },
        );
    let r_aug = aug.qr().thin_R().to_owned();
    let r = Mat::<f64>::from_fn(cols, cols, |i, j| r_aug[(i, j)]);
    let c: Vec<f64> = (0..cols).map(|i| r_aug[(i, cols)]).collect();
    if (0..cols).any(|i| r[(i, i)] == 0.0 || !r[(i, i)].is_finite()) {
        return None;
    }

    // Base constraint grid (scaled frequencies): three decades beyond the data each side,
    // the data frequencies and the pole magnitudes.
    let x_lo = omega[0] / problem.w0;
    let x_hi = omega[omega.len() - 1] / problem.w0;
    let mut grid = log_grid(x_lo * 1e-3, x_hi * 1e3, 400);
    grid.extend(omega.iter().map(|w| w / problem.w0));
    if let Ok(roots) = q.roots() {
        grid.extend(roots.iter().map(|p| p.norm()).filter(|&m| m > 0.0));
    }

    // Scale of K̃ on the data: max |s̃ (H̃-model)| is not available, use the unconstrained fit.
    let free = problem.numerator(q)?;
    let kmax = problem
        .s
        .iter()
        .map(|&s| (s * free.p.eval_complex(s) / q.eval_complex(s)).norm())
        .fold(0.0, f64::max)
        .max(f64::MIN_POSITIVE);

    // Asymptotic rows: coefficients of x and x^(n-1) of F(x) = E(√x), as functions of the numerator.
    let off = cols - (n - 1);
    let mut low = vec![0.0; cols];
    let mut high = vec![0.0; cols];
    for k in 0..n - 1 {
        let f = fdi_poly::passivity::even_in_squared(&fdi_poly::passivity::real_part_numerator(
            &Polynomial::monomial(k + 1, 1.0),
            q,
        ));
        low[off + k] = f.coeff(1);
        high[off + k] = f.coeff(n - 1);
    }
    let q0 = q.coeff(0);

    let mut mu = 1e-6;
    let mut last: Option<Enforced> = None;
    for round in 1..=10 {
        let g = problem.re_kernel_rows(q, &grid);
        let m = grid.len() + 2;
        let mut gs = Mat::<f64>::zeros(m, cols);
        let mut h = vec![0.0; m];
        for i in 0..grid.len() {
            for j in 0..cols {
                gs[(i, j)] = g[(i, j)] * scale[j];
            }
            h[i] = mu * kmax * margin_shape(grid[i]);
        }
        for j in 0..cols {
            gs[(grid.len(), j)] = low[j] * scale[j];
            gs[(grid.len() + 1, j)] = high[j] * scale[j];
        }
        h[grid.len()] = 4.0 * mu * kmax * q0 * q0;
        h[grid.len() + 1] = 4.0 * mu * kmax;
        // z = D⁻¹x; y = R z − c; constraints Gs z ≥ h become E y ≥ f with E = Gs R⁻¹, f = h − E c.
        let mut e = Mat::<f64>::zeros(m, cols);
        for i in 0..m {
            // Row i of E solves Rᵀ eᵢ = gᵢ (forward substitution).
            for j in 0..cols {
                let mut acc = gs[(i, j)];
                for t in 0..j {
                    acc -= r[(t, j)] * e[(i, t)];
                }
                e[(i, j)] = acc / r[(j, j)];
            }
        }
        let f: Vec<f64> =
            (0..m).map(|i| h[i] - (0..cols).map(|j| e[(i, j)] * c[j]).sum::<f64>()).collect();
        let Some(y) = nnls::ldp(&e, &f) else {
            return Some(last.unwrap_or(Enforced {
                kernel: kernel_of(problem, &free).1,
                a: kernel_of(problem, &free).0,
                rounds: round,
                n_constraints: m,
                margin: mu,
                success: false,
            }));
        };
        // z = R⁻¹ (y + c) by back substitution, x = D z.
        let mut z = vec![0.0; cols];
        for i in (0..cols).rev() {
            let mut acc = y[i] + c[i];
            for t in i + 1..cols {
                acc -= r[(i, t)] * z[t];
            }
            z[i] = acc / r[(i, i)];
        }
        let x: Vec<f64> = z.iter().zip(&scale).map(|(zi, s)| zi * s).collect();
        if x.iter().any(|v| !v.is_finite()) {
            return None;
        }
        let (a_s, p_s) = problem.split_numerator(&x);
        let model = ScaledModel { a: a_s, p: p_s, q: q.clone() };
        let (a, kernel) = kernel_of(problem, &model);
        let report = check_passivity(&kernel, omega).ok()?;
        let success = report.passive;
        let out = Enforced { kernel, a, rounds: round, n_constraints: m, margin: mu, success };
        if success {
            return Some(out);
        }
        for &(lo, hi) in &report.negative_bands {
            let lo_s = lo / problem.w0;
            let hi_s = if hi.is_finite() { hi / problem.w0 } else { lo_s.max(x_hi) * 1e4 };
            let lo_s = if lo_s > 0.0 { lo_s } else { hi_s * 1e-4 };
            grid.extend([lo_s, (lo_s * hi_s).sqrt(), hi_s, 0.5 * (lo_s + hi_s)]);
        }
        if let Some(mr) = report.min_re_k {
            grid.push(mr.omega / problem.w0);
        }
        mu *= 4.0;
        last = Some(out);
    }
    last
}
