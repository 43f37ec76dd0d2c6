//! Validated frequency-response data, and [`DataError`], the one error type for invalid input
//! data of this crate and of fdi-radiation (which re-exports it).

use num_complex::Complex64;

/// Problems with input data: of a fit here, of one coupling in fdi-radiation (which
/// re-exports this type as `fdi_radiation::DataError`).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum DataError {
    /// No samples at all.
    #[error("no frequency samples")]
    Empty,
    /// The arrays have different lengths.
    #[error("{what} has {got} entries but there are {expected} frequencies")]
    LengthMismatch {
        /// Which array (`response`, `weights`, `added_mass`, `damping`).
        what: &'static str,
        /// Its length.
        got: usize,
        /// The number of frequencies.
        expected: usize,
    },
    /// A frequency, response or weight is NaN or infinite.
    #[error("non-finite {what} at index {index}: {value}")]
    NonFinite {
        /// Which quantity (`frequency`, `response`, `weight`, `added mass`, `damping`).
        what: &'static str,
        /// Sample index (0-based).
        index: usize,
        /// The offending value (for a complex response, its first non-finite part).
        value: f64,
    },
    /// A frequency is zero or negative (drop ω = 0 first: a radiation kernel's `K(jω)/(jω)` is
    /// undefined there, and the fit's frequency scaling needs positive frequencies).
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
        /// Sample index (0-based) of the first offending frequency.
        index: usize,
        /// Its value.
        value: f64,
        /// The frequency before it.
        previous: f64,
    },
    /// A weight is negative, or all weights are zero.
    #[error("invalid weight at index {index}: {value} (weights must be >= 0 and not all zero)")]
    BadWeight {
        /// Sample index (0-based).
        index: usize,
        /// The weight found.
        value: f64,
    },
    /// An index of a sample to drop is out of range.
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

/// Checks a frequency grid (rad/s): every value finite and positive, strictly increasing.
///
/// # Errors
///
/// [`DataError::Empty`], [`DataError::NonFinite`], [`DataError::NotPositive`] or
/// [`DataError::NotIncreasing`] naming the first offending index.
pub fn check_frequencies(omega: &[f64]) -> Result<(), DataError> {
    if omega.is_empty() {
        return Err(DataError::Empty);
    }
    for (index, &w) in omega.iter().enumerate() {
        if !w.is_finite() {
            return Err(DataError::NonFinite { what: "frequency", index, value: w });
        }
        if w <= 0.0 {
            return Err(DataError::NotPositive { index, value: w });
        }
        if index > 0 && w <= omega[index - 1] {
            return Err(DataError::NotIncreasing { index, value: w, previous: omega[index - 1] });
        }
    }
    Ok(())
}

/// Samples `H(jωₗ)` of a frequency response at strictly increasing positive frequencies (rad/s),
/// with non-negative weights (all 1 unless set).
#[derive(Debug, Clone, PartialEq)]
pub struct FrequencyResponse {
    omega: Vec<f64>,
    response: Vec<Complex64>,
    weights: Vec<f64>,
}

impl FrequencyResponse {
    /// Validates and stores the samples.
    ///
    /// # Errors
    ///
    /// [`DataError`] for empty input, mismatched lengths, non-finite values, non-positive or
    /// non-increasing frequencies.
    pub fn new(omega: Vec<f64>, response: Vec<Complex64>) -> Result<Self, DataError> {
        if omega.is_empty() {
            return Err(DataError::Empty);
        }
        if response.len() != omega.len() {
            return Err(DataError::LengthMismatch {
                what: "response",
                got: response.len(),
                expected: omega.len(),
            });
        }
        check_frequencies(&omega)?;
        for (index, h) in response.iter().enumerate() {
            if !h.re.is_finite() || !h.im.is_finite() {
                let value = if h.re.is_finite() { h.im } else { h.re };
                return Err(DataError::NonFinite { what: "response", index, value });
            }
        }
        let n = omega.len();
        Ok(FrequencyResponse { omega, response, weights: vec![1.0; n] })
    }

    /// The same samples with per-sample weights (the fit minimises `Σ wₗ |error|²`).
    ///
    /// # Errors
    ///
    /// [`DataError::LengthMismatch`], [`DataError::NonFinite`] or [`DataError::BadWeight`].
    pub fn with_weights(mut self, weights: Vec<f64>) -> Result<Self, DataError> {
        if weights.len() != self.omega.len() {
            return Err(DataError::LengthMismatch {
                what: "weights",
                got: weights.len(),
                expected: self.omega.len(),
            });
        }
        for (index, &w) in weights.iter().enumerate() {
            if !w.is_finite() {
                return Err(DataError::NonFinite { what: "weight", index, value: w });
            }
            if w < 0.0 {
                return Err(DataError::BadWeight { index, value: w });
            }
        }
        if weights.iter().all(|&w| w == 0.0) {
            return Err(DataError::BadWeight { index: 0, value: 0.0 });
        }
        self.weights = weights;
        Ok(self)
    }

    /// Frequencies, rad/s.
    pub fn omega(&self) -> &[f64] {
        &self.omega
    }

    /// Complex response samples.
    pub fn response(&self) -> &[Complex64] {
        &self.response
    }

    /// Weights.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.omega.len()
    }

    /// Always false: construction rejects empty data.
    pub fn is_empty(&self) -> bool {
        self.omega.is_empty()
    }
}
