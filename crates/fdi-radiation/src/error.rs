//! Errors of the radiation-identification layer.

use fdi_fit::{FitError, PolyError};

/// Problems with the frequency data of one coupling.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DataError {
    /// No frequencies at all.
    #[error("no frequency samples")]
    Empty,
    /// An array does not have one entry per frequency.
    #[error("{what} has {got} entries but there are {expected} frequencies")]
    LengthMismatch {
        /// Which array (`added_mass`, `damping`).
        what: &'static str,
        /// Its length.
        got: usize,
        /// The number of frequencies.
        expected: usize,
    },
    /// A value is NaN or infinite.
    #[error("non-finite {what} at index {index}: {value}")]
    NonFinite {
        /// Which quantity (`frequency`, `added mass`, `damping`).
        what: &'static str,
        /// Sample index (0-based).
        index: usize,
        /// The value found.
        value: f64,
    },
    /// A frequency is zero or negative (drop ω = 0 before identification: K(jω)/(jω) is undefined there).
    #[error(
        "frequency at index {index} is {value} rad/s; frequencies must be positive (drop w = 0)"
    )]
    NotPositive {
        /// Sample index (0-based).
        index: usize,
        /// The frequency found.
        value: f64,
    },
    /// Frequencies are not strictly increasing.
    #[error(
        "frequencies must be strictly increasing: index {index} has {value} rad/s after {previous} rad/s"
    )]
    NotIncreasing {
        /// Sample index (0-based) of the offending frequency.
        index: usize,
        /// Its value, rad/s.
        value: f64,
        /// The frequency before it, rad/s.
        previous: f64,
    },
    /// An index to drop is out of range.
    #[error("frequency index {index} is out of range for {n_freqs} frequencies")]
    IndexOutOfRange {
        /// The index asked.
        index: usize,
        /// Number of frequencies.
        n_freqs: usize,
    },
    /// A frequency range is empty or inverted.
    #[error("invalid frequency range [{lo}, {hi}] rad/s")]
    BadRange {
        /// Lower end, rad/s.
        lo: f64,
        /// Upper end, rad/s.
        hi: f64,
    },
    /// The added mass and damping are identically zero: there is nothing to identify.
    #[error("added mass and damping are identically zero")]
    AllZero,
}

/// Why an identification could not be carried out.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RadiationError {
    /// The input data are invalid.
    #[error(transparent)]
    Data(#[from] DataError),
    /// The rational fit failed.
    #[error(transparent)]
    Fit(#[from] FitError),
    /// Root finding failed.
    #[error(transparent)]
    Poly(#[from] PolyError),
    /// The infinite-frequency added mass is NaN or infinite.
    #[error("non-finite infinite-frequency added mass: {value}")]
    NonFiniteAInf {
        /// The value given.
        value: f64,
    },
    /// The order options are inconsistent.
    #[error(
        "invalid orders: min_order = {min_order}, max_order = {max_order}, fixed_order = {fixed_order:?} (orders must be >= 2 and min <= max)"
    )]
    InvalidOrders {
        /// Minimum order asked.
        min_order: usize,
        /// Maximum order asked.
        max_order: usize,
        /// Fixed order asked.
        fixed_order: Option<usize>,
    },
    /// The R² threshold is not a number in (-∞, 1].
    #[error("invalid R^2 threshold {value}; expected a number <= 1")]
    InvalidThreshold {
        /// The value given.
        value: f64,
    },
    /// Too few frequencies for the order asked.
    #[error(
        "order {order} needs {needed} real equations but {n_freqs} frequencies give {equations}"
    )]
    TooFewFrequencies {
        /// The order.
        order: usize,
        /// Number of parameters.
        needed: usize,
        /// Number of frequencies.
        n_freqs: usize,
        /// Real equations available (two per frequency).
        equations: usize,
    },
    /// A least-squares problem produced non-finite values.
    #[error("numerical breakdown in {stage} at order {order}")]
    Breakdown {
        /// Which stage (`numerator`, `refinement`, `passivity enforcement`).
        stage: &'static str,
        /// The order.
        order: usize,
    },
    /// The whole-matrix input is inconsistent.
    #[error("matrix data: {what}")]
    Matrix {
        /// What is wrong.
        what: String,
    },
    /// The time grid for the impulse response is invalid.
    #[error("invalid time grid: {what}")]
    TimeGrid {
        /// What is wrong.
        what: String,
    },
}
