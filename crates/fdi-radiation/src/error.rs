//! Errors of the radiation-identification layer. Invalid input data are fdi-fit's
//! [`DataError`] (one type for both layers, re-exported as `fdi_radiation::DataError`).

use fdi_fit::{DataError, FitError, PolyError};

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
