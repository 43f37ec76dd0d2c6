//! Rational frequency-response fitting: find `H(s) = P(s)/Q(s)` whose frequency response matches
//! measured or computed samples `H(jωₗ)`.
//!
//! Builds on fdi-poly; knows nothing about ships. It is what MATLAB's `invfreqs` and the MSS
//! toolbox's `fit_siso_fresp` do, with the numerics done carefully:
//!
//! - three methods ([`Method`]): Levy's linearised least squares, the Sanathanan–Koerner
//!   iteration (default) and a Levenberg–Marquardt refinement of the true output error started
//!   from Sanathanan–Koerner;
//! - every least-squares problem is solved by Householder QR (faer) on the stacked real and
//!   imaginary parts, never by normal equations, in a scaled frequency `ω/ω₀` (`ω₀` the geometric
//!   mid-band frequency) with unit-norm columns, falling back to a truncated SVD when that system
//!   is numerically rank deficient;
//! - optional stability enforcement ([`Stability::Enforce`]): unstable poles are reflected into the
//!   left half-plane and the numerator re-estimated for the fixed denominator;
//! - a numerator with a prescribed zero of multiplicity `zeros_at_origin` at `s = 0`.
//!
//! The denominator is monic. Polynomials store coefficients in ascending powers (see
//! [`Polynomial`]); the model is returned in the original (unscaled) frequency variable.
//!
//! ```
//! use fdi_fit::{fit, FitOptions, FrequencyResponse, Polynomial, RationalFunction};
//!
//! // Samples of H(s) = (s + 2) / (s² + 0.4 s + 4).
//! let truth = RationalFunction::new(Polynomial::new(vec![2.0, 1.0]), Polynomial::new(vec![4.0, 0.4, 1.0]));
//! let omega: Vec<f64> = (1..=50).map(|k| 0.1 * k as f64).collect();
//! let data = FrequencyResponse::new(omega.clone(), truth.freq_response(&omega))?;
//! let result = fit(&data, &FitOptions::new(1, 2))?;
//! assert!(result.report.rms_rel_error < 1e-10);
//! assert!((result.model.den.coeff(1) - 0.4).abs() < 1e-9);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # References
//!
//! - E. C. Levy, "Complex-curve fitting", IRE Trans. Automatic Control 4 (1959).
//! - C. K. Sanathanan and J. Koerner, "Transfer function synthesis as a ratio of two complex
//!   polynomials", IEEE Trans. Automatic Control 8 (1963).
//! - T. Perez and T. I. Fossen, "A Matlab toolbox for parametric identification of radiation-force
//!   models of ships and offshore structures", Modeling, Identification and Control 30(1), 2009.

mod data;
mod engine;
mod grid;
pub mod lstsq;
mod names;

pub use data::{DataError, FrequencyResponse, check_frequencies};
pub use engine::{fit, fit_numerator, rel_rms_error, spread_poles};
pub use fdi_poly::{Complex64, PolyError, Polynomial, RationalFunction};
pub use grid::log_grid;
pub use names::{UnknownName, from_name};

/// Estimation method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Method {
    /// Levy (1959): one linear least-squares problem minimising `Σ wₗ |Q(jωₗ) H(jωₗ) - P(jωₗ)|²`.
    /// Biased towards high frequencies, where `|Q|` is large.
    Levy,
    /// Sanathanan–Koerner (1963): Levy's problem repeated with weights `1/|Q₋₁(jωₗ)|²` from the
    /// previous iterate, until the denominator stops changing or `max_iterations` is reached.
    SanathananKoerner,
    /// Gauss–Newton with Levenberg–Marquardt damping on the true output error
    /// `Σ wₗ |H(jωₗ) - P(jωₗ)/Q(jωₗ)|²`, started from Sanathanan–Koerner.
    GaussNewton,
}

impl Method {
    /// Every method, in the order of the command line's help.
    ///
    /// ```
    /// use fdi_fit::Method;
    ///
    /// let names: Vec<&str> = Method::ALL.iter().map(|m| m.name()).collect();
    /// assert_eq!(names, ["levy", "sk", "gn"]);
    /// ```
    pub const ALL: [Method; 3] = [Method::Levy, Method::SanathananKoerner, Method::GaussNewton];

    /// Short name, as on the command line (`levy`, `sk`, `gn`).
    pub fn name(self) -> &'static str {
        match self {
            Method::Levy => "levy",
            Method::SanathananKoerner => "sk",
            Method::GaussNewton => "gn",
        }
    }

    /// One-line help, as the command line's `--help` shows it.
    ///
    /// ```
    /// assert_eq!(fdi_fit::Method::Levy.description(), "Levy's linearised least squares (one solve)");
    /// ```
    pub fn description(self) -> &'static str {
        match self {
            Method::Levy => "Levy's linearised least squares (one solve)",
            Method::SanathananKoerner => "Sanathanan–Koerner iteration (default)",
            Method::GaussNewton => {
                "Gauss–Newton / Levenberg–Marquardt on the output error, started from SK"
            }
        }
    }
}

impl std::str::FromStr for Method {
    type Err = UnknownName;

    /// Parses a [`Method::name`], ignoring ASCII case.
    ///
    /// ```
    /// use fdi_fit::Method;
    ///
    /// assert_eq!("GN".parse::<Method>(), Ok(Method::GaussNewton));
    /// assert!("newton".parse::<Method>().is_err());
    /// ```
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        from_name("method", s, &Method::ALL, Method::name)
    }
}

/// What to do with poles in the right half-plane.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Stability {
    /// Reflect unstable poles (`Re p → -Re p`) and re-estimate the numerator for the fixed denominator.
    Enforce,
    /// Return the least-squares estimate as it is.
    Ignore,
}

/// Why the iteration stopped. Not converging is not an error: the best model is still returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Termination {
    /// The relative change fell below the tolerance (always the case for Levy's single solve).
    Converged,
    /// The iteration limit was reached first.
    MaxIterations,
    /// Levenberg–Marquardt could not find a step that lowers the error.
    Stalled,
}

/// Specification of a fit. Build with [`FitOptions::new`] and adjust the public fields.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// Degree `m` of the numerator `P`, including the factor `s^zeros_at_origin`.
    pub num_degree: usize,
    /// Degree `n` of the monic denominator `Q`.
    pub den_degree: usize,
    /// Multiplicity of a prescribed zero at `s = 0`: `P(s) = s^z P'(s)` (default 0).
    pub zeros_at_origin: usize,
    /// Estimation method (default [`Method::SanathananKoerner`]).
    pub method: Method,
    /// Stability enforcement (default [`Stability::Enforce`]).
    pub stability: Stability,
    /// Iteration limit of Sanathanan–Koerner (default 20, as the MSS toolbox).
    pub max_iterations: usize,
    /// Iteration limit of the Levenberg–Marquardt refinement (default 50).
    pub refine_iterations: usize,
    /// Relative tolerance on the change of the denominator (SK) or of the cost (LM) (default 1e-10).
    pub rel_tolerance: f64,
    /// Require `num_degree < den_degree` (default false).
    pub strictly_proper: bool,
    /// Also run SK from poles spread log-uniformly over the band and keep the better of the two
    /// runs (default true). Doubles the cost; callers that refine the result anyway or scan
    /// orders can turn it off.
    pub second_start: bool,
    /// Run the second start only when the first run's relative RMS error is above this value
    /// (default `None`: always). A caller fitting nested models of increasing order passes the
    /// error reached at the previous order: an order-`n` model contains every order-`n − 1`
    /// model, so a first run that does not beat it sits in a poor basin, and one that does has
    /// found the improvement the extra pole pair offers.
    pub second_start_above: Option<f64>,
    /// Poles (in rad/s) to start Sanathanan–Koerner from, in place of Levy's unweighted first
    /// step (default `None`). The first iteration is then weighted by `1/|Q₀(jω)|` with
    /// `Q₀(s) = ∏ (s − pᵢ)`. A fit of order `n` started from the poles of a good fit of order
    /// `n − 1` plus one more typically converges in a few iterations. Ignored by
    /// [`Method::Levy`].
    pub initial_poles: Option<Vec<Complex64>>,
}

impl FitOptions {
    /// Options for numerator degree `num_degree` and denominator degree `den_degree`, with the
    /// defaults: Sanathanan–Koerner, 20 iterations, relative tolerance 1e-10, stability enforced,
    /// no prescribed zero at the origin, properness not required, a second SK start.
    pub fn new(num_degree: usize, den_degree: usize) -> Self {
        FitOptions {
            num_degree,
            den_degree,
            zeros_at_origin: 0,
            method: Method::SanathananKoerner,
            stability: Stability::Enforce,
            max_iterations: 20,
            refine_iterations: 50,
            rel_tolerance: 1e-10,
            strictly_proper: false,
            second_start: true,
            second_start_above: None,
            initial_poles: None,
        }
    }

    /// Number of free real parameters: `n` denominator coefficients (monic) plus
    /// `m - zeros_at_origin + 1` numerator coefficients.
    pub fn n_params(&self) -> usize {
        self.den_degree + self.num_degree + 1 - self.zeros_at_origin.min(self.num_degree + 1)
    }
}

/// A fitted model and how it was obtained.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Fit {
    /// `P(s)/Q(s)` in the original frequency variable, `Q` monic.
    pub model: RationalFunction,
    /// Diagnostics.
    pub report: FitReport,
    /// `Q` in the scaled variable `s/ω₀`, and `ω₀`: the roots are found there ([`Fit::poles`]).
    scaled_den: (Polynomial, f64),
}

impl Fit {
    pub(crate) fn new(
        model: RationalFunction,
        report: FitReport,
        scaled_den: Polynomial,
        w0: f64,
    ) -> Self {
        Fit { model, report, scaled_den: (scaled_den, w0) }
    }

    /// The roots of `Q`, rad/s, computed in the scaled variable, which is better conditioned.
    /// A fit does not compute them itself: a caller that refits the numerator or moves the
    /// poles (fdi-radiation) has no use for them.
    ///
    /// # Errors
    ///
    /// As [`Polynomial::roots`].
    pub fn poles(&self) -> Result<Vec<Complex64>, PolyError> {
        let (q, w0) = &self.scaled_den;
        Ok(q.roots()?.iter().map(|p| p * w0).collect())
    }
}

/// Diagnostics of a fit.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct FitReport {
    /// Method used.
    pub method: Method,
    /// Why the iteration stopped.
    pub termination: Termination,
    /// Iterations performed (SK solves plus accepted LM steps).
    pub iterations: usize,
    /// Relative RMS output error after each iteration.
    pub cost_history: Vec<f64>,
    /// `sqrt(Σ wₗ |H - Ĥ|² / Σ wₗ |H|²)` of the returned model.
    pub rms_rel_error: f64,
    /// `maxₗ |H - Ĥ| / maxₗ |H|` of the returned model.
    pub max_rel_error: f64,
    /// Condition estimate of the last linear least-squares problem (column-equilibrated).
    pub condition: f64,
    /// Whether that problem was numerically rank deficient (solved by truncated SVD).
    pub rank_deficient: bool,
    /// Number of poles reflected from the right half-plane.
    pub n_reflected_poles: usize,
    /// Whether every pole of the returned model has a negative real part.
    pub stable: bool,
}

/// Why a fit could not be computed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FitError {
    /// The input data are invalid.
    #[error(transparent)]
    Data(#[from] DataError),
    /// Fewer real equations (two per frequency) than parameters.
    #[error(
        "too few frequencies: {got} samples give {equations} real equations, {needed} parameters need at least as many"
    )]
    TooFewSamples {
        /// Number of parameters.
        needed: usize,
        /// Number of frequencies.
        got: usize,
        /// Real equations available (`2 × got`).
        equations: usize,
    },
    /// A strictly proper fit was asked with `num_degree >= den_degree`.
    #[error("a strictly proper fit needs num_degree < den_degree, got {num} >= {den}")]
    NotStrictlyProper {
        /// Numerator degree asked.
        num: usize,
        /// Denominator degree asked.
        den: usize,
    },
    /// More zeros at the origin than the numerator degree allows.
    #[error("zeros_at_origin = {zeros} exceeds num_degree = {num}")]
    TooManyZerosAtOrigin {
        /// Zeros at the origin asked.
        zeros: usize,
        /// Numerator degree asked.
        num: usize,
    },
    /// A given denominator is zero or has non-finite coefficients.
    #[error("invalid denominator: {0}")]
    Denominator(String),
    /// The least-squares problem could not be solved (non-finite values appeared).
    #[error("numerical breakdown in the least-squares solve at iteration {iteration}")]
    Breakdown {
        /// Iteration at which it happened (1-based).
        iteration: usize,
    },
    /// Root finding failed.
    #[error(transparent)]
    Poly(#[from] PolyError),
}

#[cfg(test)]
mod tests;
