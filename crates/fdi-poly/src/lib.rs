//! Real-coefficient polynomials and rational functions, the bottom layer of fdi.
//!
//! This crate knows nothing about ships or fitting: it evaluates, multiplies and factors
//! polynomials, and answers the questions the layers above ask of them (where are the roots,
//! is the denominator stable, where is the real part of `P(jω)/Q(jω)` negative).
//!
//! # Coefficient order
//!
//! **Everywhere in fdi's Rust code a polynomial's coefficients are stored in ascending powers:**
//! `coeffs[k]` multiplies `sᵏ`, so `[q0, q1, 1.0]` is `s² + q1 s + q0`.
//! Files and JSON written by fdi use the numpy/MATLAB order (highest power first); the only
//! conversions are [`Polynomial::from_descending`] and [`Polynomial::to_descending`].
//!
//! # Entry points
//!
//! - [`Polynomial`]: evaluation ([`Polynomial::eval_complex`], Horner), arithmetic (`+ - *`),
//!   [`Polynomial::derivative`], [`Polynomial::monic`], [`Polynomial::from_roots`],
//!   [`Polynomial::roots`] (companion-matrix eigenvalues with faer, scaled, Newton-polished),
//!   [`Polynomial::reflect_unstable_roots`].
//! - [`RationalFunction`]: `P(s)/Q(s)` with poles, stability and frequency response.
//! - [`passivity`]: the even polynomial `E(ω) = Re[P(jω) Q(-jω)]` whose sign is the sign of
//!   `Re[P(jω)/Q(jω)]`, and an exact search for the bands where it is negative.
//!
//! ```
//! use fdi_poly::{Polynomial, RationalFunction};
//! use num_complex::Complex64;
//!
//! // (s + 1)(s + 2) = s² + 3s + 2, ascending coefficients.
//! let q = Polynomial::from_roots(&[Complex64::new(-1.0, 0.0), Complex64::new(-2.0, 0.0)])?;
//! assert_eq!(q.coeffs(), &[2.0, 3.0, 1.0]);
//! let h = RationalFunction::new(Polynomial::new(vec![0.0, 1.0]), q);
//! assert!(h.is_stable()?);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # References
//!
//! - A. Edelman and H. Murakami, "Polynomial roots from companion matrix eigenvalues",
//!   Mathematics of Computation 64 (1995).
//! - T. Perez and T. I. Fossen, "A Matlab toolbox for parametric identification of radiation-force
//!   models of ships and offshore structures", Modeling, Identification and Control 30(1), 2009.

pub mod passivity;
mod polynomial;
mod rational;
mod roots;

pub use num_complex::Complex64;
pub use polynomial::Polynomial;
pub use rational::RationalFunction;

/// Errors of polynomial operations.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PolyError {
    /// The operation needs a nonzero polynomial (monic normalisation, roots of zero).
    #[error("the polynomial is identically zero")]
    Zero,
    /// A coefficient or root is NaN or infinite.
    #[error("non-finite value {value} at index {index}")]
    NonFinite {
        /// Position of the offending coefficient or root.
        index: usize,
        /// The value found.
        value: f64,
    },
    /// A complex root was given without its conjugate, so the coefficients would not be real.
    #[error("complex root {re}{im:+}j has no conjugate partner")]
    UnpairedRoot {
        /// Real part of the root.
        re: f64,
        /// Imaginary part of the root.
        im: f64,
    },
    /// The eigenvalue solver failed to converge on the companion matrix.
    #[error("eigenvalue iteration did not converge for a polynomial of degree {degree}")]
    NoConvergence {
        /// Degree of the polynomial.
        degree: usize,
    },
}
