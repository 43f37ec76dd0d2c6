//! Roots of real polynomials from companion-matrix eigenvalues, and reflection of unstable roots.

use faer::Mat;
use num_complex::Complex64;

use crate::{PolyError, Polynomial};

/// How [`Polynomial::roots_with`] computes roots.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootOptions {
    /// Refine each eigenvalue by Newton steps on the original polynomial, keeping a step only
    /// when it lowers the residual `|p(r)|` (default: true).
    pub polish: bool,
}

impl Default for RootOptions {
    fn default() -> Self {
        RootOptions { polish: true }
    }
}

impl Polynomial {
    /// All complex roots (with multiplicity), with Newton polishing; see [`Polynomial::roots_with`].
    ///
    /// # Errors
    ///
    /// As [`Polynomial::roots_with`].
    pub fn roots(&self) -> Result<Vec<Complex64>, PolyError> {
        self.roots_with(RootOptions::default())
    }

    /// All complex roots with multiplicity, sorted by real part then imaginary part.
    ///
    /// Exact zero roots (leading zero coefficients) are split off first. The remaining polynomial
    /// is rescaled, `s = c t` with `c = |a₀/aₙ|^{1/n}`, so that the companion matrix has entries of
    /// order one whatever the magnitude of the roots; its eigenvalues (faer's real Schur
    /// decomposition) times `c` are the roots. Complex roots come in exact conjugate pairs.
    ///
    /// # Errors
    ///
    /// [`PolyError::Zero`] for the zero polynomial, [`PolyError::NonFinite`] for NaN coefficients,
    /// [`PolyError::NoConvergence`] if the eigenvalue iteration fails.
    pub fn roots_with(&self, options: RootOptions) -> Result<Vec<Complex64>, PolyError> {
        if self.is_zero() {
            return Err(PolyError::Zero);
        }
        self.check_finite()?;
        let k0 = self.zeros_at_origin();
        let core = Polynomial::new(self.coeffs()[k0..].to_vec());
        let n = core.degree().unwrap_or(0);
        let mut roots = vec![Complex64::new(0.0, 0.0); k0];
        if n == 0 {
            return Ok(roots);
        }
        let c = (core.coeff(0) / core.leading()).abs().powf(1.0 / n as f64);
        let c = if c.is_finite() && c > 0.0 { c } else { 1.0 };
        let scaled = core.scale_variable(c).monic()?;
        let mut found = if n == 1 {
            vec![Complex64::new(-scaled.coeff(0), 0.0)]
        } else if n == 2 {
            quadratic(scaled.coeff(1), scaled.coeff(0))
        } else {
            // Companion matrix in upper Hessenberg form: first row -a_{n-1} ... -a_0, ones below.
            let comp = Mat::<f64>::from_fn(n, n, |i, j| {
                if i == 0 {
                    -scaled.coeff(n - 1 - j)
                } else if i == j + 1 {
                    1.0
                } else {
                    0.0
                }
            });
            comp.eigenvalues().map_err(|_| PolyError::NoConvergence { degree: n })?
        };
        let dcore = core.derivative();
        for r in &mut found {
            *r *= c;
            if options.polish {
                *r = polish(&core, &dcore, *r);
            }
        }
        pair_conjugates(&mut found);
        roots.extend(found);
        roots.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
        Ok(roots)
    }

    /// Real roots (roots whose imaginary part is zero after pairing), sorted ascending.
    ///
    /// # Errors
    ///
    /// As [`Polynomial::roots`].
    pub fn real_roots(&self) -> Result<Vec<f64>, PolyError> {
        let mut v: Vec<f64> =
            self.roots()?.into_iter().filter(|r| r.im == 0.0).map(|r| r.re).collect();
        v.sort_by(f64::total_cmp);
        Ok(v)
    }

    /// Whether every root lies in the open left half-plane (Routh–Hurwitz test, no root finding).
    ///
    /// Builds the first column of the Routh array; the polynomial is Hurwitz exactly when it has
    /// no zero and no sign change. A zero pivot (a root on the imaginary axis, or a singular
    /// array) counts as not Hurwitz. Cost `O(n²)`, against `O(n³)` for the roots.
    pub fn is_hurwitz(&self) -> bool {
        let Some(n) = self.degree() else { return false };
        if self.check_finite().is_err() {
            return false;
        }
        let sign = self.leading().signum();
        if n == 0 {
            return true;
        }
        // Rows of the Routh array: even- and odd-indexed descending coefficients, on the stack
        // (each new row overwrites the older of the two), on the heap only past degree 63.
        const STACK: usize = 32;
        let (mut even, mut odd) = ([0.0f64; STACK], [0.0f64; STACK]);
        let small = n < 2 * STACK;
        let row = if small { 0 } else { n / 2 + 1 };
        let mut heap = (vec![0.0; row], vec![0.0; row]);
        let (r0, r1): (&mut [f64], &mut [f64]) =
            if small { (&mut even, &mut odd) } else { (&mut heap.0, &mut heap.1) };
        // Descending coefficient i is `coeffs[n − i]`.
        let (mut l0, mut l1) = (0, 0);
        for i in (0..=n).step_by(2) {
            r0[l0] = self.coeffs()[n - i] * sign;
            l0 += 1;
        }
        for i in (1..=n).step_by(2) {
            r1[l1] = self.coeffs()[n - i] * sign;
            l1 += 1;
        }
        let (mut r0, mut r1) = (r0, r1);
        for _ in 0..n {
            let pivot = if l1 > 0 { r1[0] } else { 0.0 };
            if pivot.is_nan() || pivot <= 0.0 || r0[0].is_nan() || r0[0] <= 0.0 {
                return false;
            }
            let ratio = r0[0] / pivot;
            // The next row, r0[k + 1] − ratio r1[k + 1], written over r0.
            let next = l0.saturating_sub(1);
            for k in 0..next {
                let below = if k + 1 < l1 { r1[k + 1] } else { 0.0 };
                r0[k] = r0[k + 1] - ratio * below;
            }
            l0 = next;
            std::mem::swap(&mut r0, &mut r1);
            std::mem::swap(&mut l0, &mut l1);
            if l1 == 0 {
                return l0 > 0 && r0[0] > 0.0;
            }
        }
        true
    }

    /// Reflects roots in the open right half-plane about the imaginary axis (`Re r → -Re r`) and
    /// rebuilds the polynomial with the same leading coefficient.
    ///
    /// Returns the new polynomial and the number of roots reflected. A polynomial with no
    /// right-half-plane root comes back unchanged (bit for bit).
    ///
    /// # Errors
    ///
    /// As [`Polynomial::roots`].
    pub fn reflect_unstable_roots(&self) -> Result<(Polynomial, usize), PolyError> {
        if self.is_hurwitz() {
            return Ok((self.clone(), 0));
        }
        let roots = self.roots()?;
        let n_unstable = roots.iter().filter(|r| r.re > 0.0).count();
        if n_unstable == 0 {
            return Ok((self.clone(), 0));
        }
        let reflected: Vec<Complex64> = roots
            .iter()
            .map(|r| if r.re > 0.0 { Complex64::new(-r.re, r.im) } else { *r })
            .collect();
        Ok((Polynomial::from_roots(&reflected)?.scale(self.leading()), n_unstable))
    }
}

/// Roots of the monic quadratic `t² + b t + c`, computed without cancellation.
fn quadratic(b: f64, c: f64) -> Vec<Complex64> {
    let disc = b * b - 4.0 * c;
    if disc >= 0.0 {
        let sq = disc.sqrt();
        let q = -0.5 * (b + b.signum() * sq);
        if q == 0.0 {
            return vec![Complex64::new(0.0, 0.0), Complex64::new(0.0, 0.0)];
        }
        vec![Complex64::new(q, 0.0), Complex64::new(c / q, 0.0)]
    } else {
        let im = 0.5 * (-disc).sqrt();
        vec![Complex64::new(-0.5 * b, im), Complex64::new(-0.5 * b, -im)]
    }
}

/// Newton iterations `r ← r - p(r)/p'(r)` on the unscaled polynomial, keeping only improvements.
fn polish(p: &Polynomial, dp: &Polynomial, mut r: Complex64) -> Complex64 {
    let mut res = p.eval_complex(r).norm();
    for _ in 0..8 {
        let d = dp.eval_complex(r);
        if d.norm() == 0.0 {
            break;
        }
        let next = r - p.eval_complex(r) / d;
        let next_res = p.eval_complex(next).norm();
        if next_res.is_nan() || next_res >= res {
            break;
        }
        r = next;
        res = next_res;
    }
    r
}

/// Makes the root set closed under conjugation: roots with a tiny imaginary part become real,
/// and each complex root is paired with the nearest conjugate partner and the pair symmetrised.
fn pair_conjugates(roots: &mut [Complex64]) {
    let n = roots.len();
    let mut done = vec![false; n];
    for i in 0..n {
        if done[i] {
            continue;
        }
        done[i] = true;
        let r = roots[i];
        if r.im.abs() <= 4.0 * f64::EPSILON * r.norm() {
            roots[i].im = 0.0;
            continue;
        }
        let partner = (0..n)
            .filter(|&j| !done[j] && roots[j].im * r.im < 0.0)
            .min_by(|&a, &b| (roots[a] - r.conj()).norm().total_cmp(&(roots[b] - r.conj()).norm()));
        if let Some(j) = partner {
            done[j] = true;
            let re = 0.5 * (r.re + roots[j].re);
            let im = 0.5 * (r.im.abs() + roots[j].im.abs());
            roots[i] = Complex64::new(re, im * r.im.signum());
            roots[j] = Complex64::new(re, -im * r.im.signum());
        }
    }
}
