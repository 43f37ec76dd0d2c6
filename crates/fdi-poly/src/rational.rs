//! The [`RationalFunction`] type `P(s)/Q(s)`.

use num_complex::Complex64;

use crate::{PolyError, Polynomial};

/// A rational function `P(s)/Q(s)` with real coefficients (both stored in ascending powers).
#[derive(Debug, Clone, PartialEq)]
pub struct RationalFunction {
    /// Numerator `P(s)`.
    pub num: Polynomial,
    /// Denominator `Q(s)`; monic when produced by the fitter.
    pub den: Polynomial,
}

impl RationalFunction {
    /// Builds `num/den`.
    pub fn new(num: Polynomial, den: Polynomial) -> Self {
        RationalFunction { num, den }
    }

    /// Value at a complex point.
    pub fn eval(&self, s: Complex64) -> Complex64 {
        self.num.eval_complex(s) / self.den.eval_complex(s)
    }

    /// Frequency response `P(jω)/Q(jω)`.
    pub fn eval_jw(&self, omega: f64) -> Complex64 {
        self.eval(Complex64::new(0.0, omega))
    }

    /// Frequency response on a grid of frequencies (rad/s).
    pub fn freq_response(&self, omega: &[f64]) -> Vec<Complex64> {
        omega.iter().map(|&w| self.eval_jw(w)).collect()
    }

    /// Roots of the denominator.
    ///
    /// # Errors
    ///
    /// As [`Polynomial::roots`].
    pub fn poles(&self) -> Result<Vec<Complex64>, PolyError> {
        self.den.roots()
    }

    /// Roots of the numerator.
    ///
    /// # Errors
    ///
    /// As [`Polynomial::roots`].
    pub fn zeros(&self) -> Result<Vec<Complex64>, PolyError> {
        self.num.roots()
    }

    /// Whether every pole lies in the open left half-plane.
    ///
    /// # Errors
    ///
    /// As [`Polynomial::roots`].
    pub fn is_stable(&self) -> Result<bool, PolyError> {
        Ok(self.poles()?.iter().all(|p| p.re < 0.0))
    }

    /// `deg Q - deg P` (the zero numerator counts as degree −∞, giving `None`).
    pub fn relative_degree(&self) -> Option<isize> {
        Some(self.den.degree()? as isize - self.num.degree()? as isize)
    }

    /// The same function with numerator and denominator divided by the denominator's leading coefficient.
    ///
    /// # Errors
    ///
    /// [`PolyError::Zero`] for a zero denominator.
    pub fn normalized(&self) -> Result<Self, PolyError> {
        let lead = self.den.leading();
        if lead == 0.0 {
            return Err(PolyError::Zero);
        }
        Ok(RationalFunction { num: self.num.scale(1.0 / lead), den: self.den.scale(1.0 / lead) })
    }
}
