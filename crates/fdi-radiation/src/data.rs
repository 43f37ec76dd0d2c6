//! Validated frequency-domain data of one coupling: ω, A(ω), B(ω).

use num_complex::Complex64;

use crate::DataError;

/// Added mass and damping of one coupling `(i, k)` at strictly increasing positive frequencies.
///
/// Units: `omega` in rad/s; added mass in kg, kg·m or kg·m² and damping in kg/s, kg·m/s or
/// kg·m²/s, depending on the coupling (translation–translation, mixed, rotation–rotation).
/// The identification is linear in the data, so any consistent units work; the results
/// (`A∞`, the kernel `K(s)`) come back in the same units.
#[derive(Debug, Clone, PartialEq)]
pub struct RadiationData {
    omega: Vec<f64>,
    added_mass: Vec<f64>,
    damping: Vec<f64>,
}

impl RadiationData {
    /// Validates and stores the samples.
    ///
    /// # Errors
    ///
    /// [`DataError::Empty`], [`DataError::LengthMismatch`], [`DataError::NonFinite`],
    /// [`DataError::NotPositive`] (ω = 0 must be dropped first) or [`DataError::NotIncreasing`].
    ///
    /// # Examples
    ///
    /// ```
    /// use fdi_radiation::{DataError, RadiationData};
    ///
    /// let err = RadiationData::new(vec![0.0, 1.0], vec![1.0, 1.0], vec![0.0, 1.0]).unwrap_err();
    /// assert_eq!(err, DataError::NotPositive { index: 0, value: 0.0 });
    /// ```
    pub fn new(
        omega: Vec<f64>,
        added_mass: Vec<f64>,
        damping: Vec<f64>,
    ) -> Result<Self, DataError> {
        if omega.is_empty() {
            return Err(DataError::Empty);
        }
        let n = omega.len();
        if added_mass.len() != n {
            return Err(DataError::LengthMismatch {
                what: "added_mass",
                got: added_mass.len(),
                expected: n,
            });
        }
        if damping.len() != n {
            return Err(DataError::LengthMismatch {
                what: "damping",
                got: damping.len(),
                expected: n,
            });
        }
        // The grid rules are fdi-fit's (finite, positive, strictly increasing).
        fdi_fit::check_frequencies(&omega)?;
        for (what, v) in [("added mass", &added_mass), ("damping", &damping)] {
            if let Some(index) = v.iter().position(|x| !x.is_finite()) {
                return Err(DataError::NonFinite { what, index, value: v[index] });
            }
        }
        Ok(RadiationData { omega, added_mass, damping })
    }

    /// Frequencies, rad/s.
    pub fn omega(&self) -> &[f64] {
        &self.omega
    }

    /// Added mass `A(ωₗ)`.
    pub fn added_mass(&self) -> &[f64] {
        &self.added_mass
    }

    /// Potential damping `B(ωₗ)`.
    pub fn damping(&self) -> &[f64] {
        &self.damping
    }

    /// Number of frequencies.
    pub fn n_freqs(&self) -> usize {
        self.omega.len()
    }

    /// Whether added mass and damping are both identically zero.
    pub fn is_zero(&self) -> bool {
        self.added_mass.iter().chain(&self.damping).all(|&x| x == 0.0)
    }

    /// The same data without the samples at `indices` ("wild points"; duplicates are allowed).
    ///
    /// # Errors
    ///
    /// [`DataError::IndexOutOfRange`] for an index past the end, [`DataError::Empty`] if nothing is left.
    pub fn without_indices(&self, indices: &[usize]) -> Result<Self, DataError> {
        let n = self.n_freqs();
        let mut keep = vec![true; n];
        for &index in indices {
            if index >= n {
                return Err(DataError::IndexOutOfRange { index, n_freqs: n });
            }
            keep[index] = false;
        }
        self.select(|l| keep[l])
    }

    /// The samples with `lo <= ω <= hi` (rad/s).
    ///
    /// # Errors
    ///
    /// [`DataError::BadRange`] unless `lo <= hi` (both finite or `hi` infinite),
    /// [`DataError::Empty`] if no frequency falls in the range.
    pub fn in_range(&self, lo: f64, hi: f64) -> Result<Self, DataError> {
        if lo.is_nan() || hi.is_nan() || lo > hi || lo.is_infinite() {
            return Err(DataError::BadRange { lo, hi });
        }
        self.select(|l| self.omega[l] >= lo && self.omega[l] <= hi)
    }

    fn select(&self, keep: impl Fn(usize) -> bool) -> Result<Self, DataError> {
        let idx: Vec<usize> = (0..self.n_freqs()).filter(|&l| keep(l)).collect();
        if idx.is_empty() {
            return Err(DataError::Empty);
        }
        Ok(RadiationData {
            omega: idx.iter().map(|&l| self.omega[l]).collect(),
            added_mass: idx.iter().map(|&l| self.added_mass[l]).collect(),
            damping: idx.iter().map(|&l| self.damping[l]).collect(),
        })
    }

    /// The fluid-memory frequency response `K(jω) = B(ω) + jω [A(ω) − A∞]` (eq. 10 of Perez & Fossen).
    pub fn kernel_response(&self, a_inf: f64) -> Vec<Complex64> {
        self.omega
            .iter()
            .zip(&self.added_mass)
            .zip(&self.damping)
            .map(|((&w, &a), &b)| Complex64::new(b, w * (a - a_inf)))
            .collect()
    }

    /// The complex added-mass coefficient `A(jω) = B(ω)/(jω) + A(ω)` (eq. 26), which tends to A∞.
    pub fn complex_added_mass(&self) -> Vec<Complex64> {
        self.omega
            .iter()
            .zip(&self.added_mass)
            .zip(&self.damping)
            .map(|((&w, &a), &b)| Complex64::new(a, -b / w))
            .collect()
    }
}
