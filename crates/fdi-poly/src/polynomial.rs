//! The [`Polynomial`] type: storage in ascending powers, evaluation and arithmetic.

use std::ops::{Add, Mul, Neg, Sub};

use num_complex::Complex64;

use crate::PolyError;

/// A polynomial with real coefficients, stored in **ascending** powers (`coeffs[k]` multiplies `sᵏ`).
///
/// Trailing zero coefficients are removed on construction, so the stored length is
/// `degree + 1` (and `0` for the zero polynomial).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Polynomial {
    coeffs: Vec<f64>,
}

impl Polynomial {
    /// Builds a polynomial from coefficients in ascending powers (`[c0, c1, ...]` is `c0 + c1 s + ...`).
    pub fn new(ascending: Vec<f64>) -> Self {
        let mut p = Polynomial { coeffs: ascending };
        p.trim();
        p
    }

    /// Replaces the coefficients (ascending powers, trimmed as by [`Polynomial::new`]) reusing
    /// the storage: an iteration that forms a trial polynomial every step allocates nothing.
    ///
    /// ```
    /// let mut p = fdi_poly::Polynomial::new(vec![1.0, 2.0, 3.0]);
    /// p.set_coeffs(&[4.0, 5.0, 0.0]);
    /// assert_eq!(p.coeffs(), &[4.0, 5.0]);
    /// ```
    pub fn set_coeffs(&mut self, ascending: &[f64]) {
        self.coeffs.clear();
        self.coeffs.extend_from_slice(ascending);
        self.trim();
    }

    /// Builds a polynomial from coefficients in descending powers, as numpy's `polyval` takes them.
    pub fn from_descending(descending: &[f64]) -> Self {
        Polynomial::new(descending.iter().rev().copied().collect())
    }

    /// The zero polynomial.
    pub fn zero() -> Self {
        Polynomial { coeffs: Vec::new() }
    }

    /// The constant polynomial `c`.
    pub fn constant(c: f64) -> Self {
        Polynomial::new(vec![c])
    }

    /// The monomial `c sᵏ`.
    pub fn monomial(k: usize, c: f64) -> Self {
        let mut v = vec![0.0; k + 1];
        v[k] = c;
        Polynomial::new(v)
    }

    /// Coefficients in ascending powers; empty for the zero polynomial.
    #[inline]
    pub fn coeffs(&self) -> &[f64] {
        &self.coeffs
    }

    /// Coefficients in descending powers (highest first, the order of numpy and MATLAB).
    pub fn to_descending(&self) -> Vec<f64> {
        self.coeffs.iter().rev().copied().collect()
    }

    /// Coefficients in ascending powers padded with zeros to length `len`.
    ///
    /// # Panics
    ///
    /// Panics if the polynomial has more than `len` coefficients.
    pub fn padded(&self, len: usize) -> Vec<f64> {
        assert!(
            self.coeffs.len() <= len,
            "polynomial of degree {:?} does not fit in {len}",
            self.degree()
        );
        let mut v = self.coeffs.clone();
        v.resize(len, 0.0);
        v
    }

    /// Degree, or `None` for the zero polynomial.
    #[inline]
    pub fn degree(&self) -> Option<usize> {
        self.coeffs.len().checked_sub(1)
    }

    /// Whether all coefficients are zero.
    #[inline]
    pub fn is_zero(&self) -> bool {
        self.coeffs.is_empty()
    }

    /// Coefficient of the highest power (0 for the zero polynomial).
    #[inline]
    pub fn leading(&self) -> f64 {
        self.coeffs.last().copied().unwrap_or(0.0)
    }

    /// Coefficient of `sᵏ` (0 beyond the degree).
    #[inline]
    pub fn coeff(&self, k: usize) -> f64 {
        self.coeffs.get(k).copied().unwrap_or(0.0)
    }

    /// Multiplicity of the root at `s = 0` (number of leading zero coefficients); 0 for the zero polynomial.
    pub fn zeros_at_origin(&self) -> usize {
        self.coeffs
            .iter()
            .take_while(|&&c| c == 0.0)
            .count()
            .min(self.coeffs.len().saturating_sub(1))
    }

    /// Checks that every coefficient is finite.
    ///
    /// # Errors
    ///
    /// [`PolyError::NonFinite`] naming the first offending coefficient.
    pub fn check_finite(&self) -> Result<(), PolyError> {
        match self.coeffs.iter().position(|c| !c.is_finite()) {
            Some(index) => Err(PolyError::NonFinite { index, value: self.coeffs[index] }),
            None => Ok(()),
        }
    }

    /// Value at a real point (Horner).
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        self.coeffs.iter().rev().fold(0.0, |acc, &c| acc * x + c)
    }

    /// Value at a complex point (Horner).
    #[inline]
    pub fn eval_complex(&self, s: Complex64) -> Complex64 {
        self.coeffs.iter().rev().fold(Complex64::new(0.0, 0.0), |acc, &c| acc * s + c)
    }

    /// Value on the imaginary axis, `p(jω)`, by Horner in `x = −ω²` over the even and the odd
    /// coefficients: `p(jω) = E(x) + jω O(x)` with `E(x) = Σ c₂ₘ xᵐ`, `O(x) = Σ c₂ₘ₊₁ xᵐ`. A
    /// quarter of the arithmetic of a complex Horner scheme at `jω`, with comparable rounding.
    #[inline]
    pub fn eval_jw(&self, omega: f64) -> Complex64 {
        let x = -omega * omega;
        let (mut even, mut odd) = (0.0, 0.0);
        for pair in self.coeffs.chunks(2).rev() {
            even = even * x + pair[0];
            odd = odd * x + pair.get(1).copied().unwrap_or(0.0);
        }
        Complex64::new(even, omega * odd)
    }

    /// Sum of the coefficient magnitudes weighted like the terms at `|x|`: `Σ |cₖ| |x|ᵏ`.
    ///
    /// This is the natural scale of rounding errors in [`Polynomial::eval`].
    pub fn eval_abs(&self, x: f64) -> f64 {
        let ax = x.abs();
        self.coeffs.iter().rev().fold(0.0, |acc, &c| acc * ax + c.abs())
    }

    /// The derivative `dp/ds`.
    pub fn derivative(&self) -> Self {
        Polynomial::new(
            self.coeffs.iter().enumerate().skip(1).map(|(k, &c)| k as f64 * c).collect(),
        )
    }

    /// The polynomial divided by its leading coefficient.
    ///
    /// # Errors
    ///
    /// [`PolyError::Zero`] for the zero polynomial.
    pub fn monic(&self) -> Result<Self, PolyError> {
        let lead = self.leading();
        if lead == 0.0 {
            return Err(PolyError::Zero);
        }
        Ok(self.scale(1.0 / lead))
    }

    /// Every coefficient multiplied by `c`.
    pub fn scale(&self, c: f64) -> Self {
        Polynomial::new(self.coeffs.iter().map(|&x| x * c).collect())
    }

    /// The polynomial in a scaled variable: `q(s) = p(c s)`, so the roots of `q` are those of `p` divided by `c`.
    pub fn scale_variable(&self, c: f64) -> Self {
        let mut ck = 1.0;
        let mut v = Vec::with_capacity(self.coeffs.len());
        for &x in &self.coeffs {
            v.push(x * ck);
            ck *= c;
        }
        Polynomial::new(v)
    }

    /// The product `p(s) · sᵏ`.
    pub fn shift_up(&self, k: usize) -> Self {
        if self.is_zero() {
            return Self::zero();
        }
        let mut v = vec![0.0; k];
        v.extend_from_slice(&self.coeffs);
        Polynomial { coeffs: v }
    }

    /// Builds the real polynomial `Π (s - rᵢ)` (monic) from its roots.
    ///
    /// Complex roots must come with their conjugates (within a relative 1e-9); the pair is
    /// multiplied as the real quadratic `s² - 2 Re(r) s + |r|²`, so the result is exactly real.
    ///
    /// # Errors
    ///
    /// [`PolyError::UnpairedRoot`] when a complex root has no conjugate partner,
    /// [`PolyError::NonFinite`] for a NaN or infinite root.
    pub fn from_roots(roots: &[Complex64]) -> Result<Self, PolyError> {
        for (index, r) in roots.iter().enumerate() {
            if !r.re.is_finite() || !r.im.is_finite() {
                return Err(PolyError::NonFinite {
                    index,
                    value: if r.re.is_finite() { r.im } else { r.re },
                });
            }
        }
        let mut used = vec![false; roots.len()];
        let mut p = Polynomial::constant(1.0);
        for i in 0..roots.len() {
            if used[i] {
                continue;
            }
            used[i] = true;
            let r = roots[i];
            let scale = r.norm();
            if r.im.abs() <= 1e-14 * scale {
                p = &p * &Polynomial::new(vec![-r.re, 1.0]);
                continue;
            }
            let tol = 1e-9 * scale;
            // Find the closest unused conjugate partner.
            let partner = (0..roots.len())
                .filter(|&j| !used[j])
                .map(|j| (j, (roots[j] - r.conj()).norm()))
                .filter(|&(_, d)| d <= tol)
                .min_by(|a, b| a.1.total_cmp(&b.1));
            match partner {
                Some((j, _)) => {
                    used[j] = true;
                    let re = 0.5 * (r.re + roots[j].re);
                    let im = 0.5 * (r.im.abs() + roots[j].im.abs());
                    p = &p * &Polynomial::new(vec![re * re + im * im, -2.0 * re, 1.0]);
                }
                None => return Err(PolyError::UnpairedRoot { re: r.re, im: r.im }),
            }
        }
        Ok(p)
    }

    fn trim(&mut self) {
        while self.coeffs.last() == Some(&0.0) {
            self.coeffs.pop();
        }
    }
}

impl Add for &Polynomial {
    type Output = Polynomial;
    fn add(self, rhs: &Polynomial) -> Polynomial {
        let n = self.coeffs.len().max(rhs.coeffs.len());
        Polynomial::new((0..n).map(|k| self.coeff(k) + rhs.coeff(k)).collect())
    }
}

impl Sub for &Polynomial {
    type Output = Polynomial;
    fn sub(self, rhs: &Polynomial) -> Polynomial {
        let n = self.coeffs.len().max(rhs.coeffs.len());
        Polynomial::new((0..n).map(|k| self.coeff(k) - rhs.coeff(k)).collect())
    }
}

impl Mul for &Polynomial {
    type Output = Polynomial;
    fn mul(self, rhs: &Polynomial) -> Polynomial {
        if self.is_zero() || rhs.is_zero() {
            return Polynomial::zero();
        }
        let mut v = vec![0.0; self.coeffs.len() + rhs.coeffs.len() - 1];
        for (i, &a) in self.coeffs.iter().enumerate() {
            for (j, &b) in rhs.coeffs.iter().enumerate() {
                v[i + j] += a * b;
            }
        }
        Polynomial::new(v)
    }
}

impl Neg for &Polynomial {
    type Output = Polynomial;
    fn neg(self) -> Polynomial {
        self.scale(-1.0)
    }
}

macro_rules! forward_owned {
    ($tr:ident, $m:ident) => {
        impl $tr for Polynomial {
            type Output = Polynomial;
            fn $m(self, rhs: Polynomial) -> Polynomial {
                (&self).$m(&rhs)
            }
        }
    };
}
forward_owned!(Add, add);
forward_owned!(Sub, sub);
forward_owned!(Mul, mul);

#[cfg(test)]
mod tests;
