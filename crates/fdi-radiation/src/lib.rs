//! Identification of radiation-force (fluid-memory) models of ships and offshore structures
//! from frequency-domain hydrodynamic data, after Perez & Fossen (2009).
//!
//! From the added mass `A(ω)`, the potential damping `B(ω)` and, when the hydrodynamic code
//! provides it, the infinite-frequency added mass `A∞` of a coupling `(i, k)`, this crate finds a
//! rational kernel `K(s) = P(s)/Q(s)` of the convolution term of Cummins' equation that a simulator
//! can trust: an exact zero at s = 0, relative degree 1, stable, and (for the diagonal couplings)
//! passive; then realises it as a state-space system and assembles the whole 6N × 6N matrix.
//!
//! # Layering
//!
//! Builds on fdi-fit (rational frequency-response fitting) and fdi-poly (polynomials, roots,
//! the exact passivity polynomial). Knows nothing about file formats: readers and writers live
//! in fdi-io, which converts its databases into [`MatrixData`] (`HydroDatabase::to_matrix_data`). Sans-IO and
//! deterministic; the only parallelism is across couplings in [`identify_matrix`].
//!
//! # Entry points
//!
//! - [`identify`] (A∞ given, the toolbox's "WA") and [`identify_estimating_a_inf`] (A∞ unknown,
//!   "NA") for one coupling, configured by [`RadiationOptions`]; they return a [`RadiationModel`]
//!   with the order scan, R² of the reconstructed added mass and damping (eq. 23), the exact
//!   [`PassivityReport`], and [`RadiationModel::to_state_space`].
//! - [`passivity`]: the exact test over all ω ≥ 0 and the constrained re-estimation used by
//!   [`PassivityMode::Enforce`].
//! - [`identify_matrix`] over a [`MatrixData`], returning a [`MatrixModel`] with the assembled
//!   [`MimoStateSpace`] and [`MatrixModel::mimo_passivity`].
//! - [`time`]: `K(t)` from the damping by (9) and the comparison with the model's impulse response.
//! - [`pipeline`]: the whole job on a [`MatrixData`] as a front end runs it: a typed
//!   [`pipeline::Plan`] (couplings, A∞ source, ranges, drops, cleaning) in, an
//!   [`pipeline::Identification`] out, with the one record of the samples each coupling was
//!   fitted to, the notes, and [`pipeline::diagnostics`] for a report.
//! - [`stepping`]: the largest stable time step of forward Euler, RK4 and HydroDyn's ABM4 on a
//!   state-space model ([`MimoStateSpace::step_limits`]), from the eigenvalues of its state
//!   matrix.
//! - [`reduce`]: compact realisations of the assembled system by balanced truncation
//!   ([`pipeline::Identification::compaction`], [`reduce::compact`]), with the Hankel singular values,
//!   the error bound and the R² of every coupling before and after.
//! - [`columns`]: the column realisation, one common set of poles per motion DOF (each column
//!   of the matrix fitted jointly by vector fitting and realised as one single-input block),
//!   the second kind of compact realisation the pipeline's compact step tries.
//! - [`survey`]: the data checks of `fdi inspect` (symmetry, negative damping, wild points) and
//!   the solver-noise rule the pipeline's selection uses.
//!
//! Conventions: `K(jω) = B(ω) + jω[A(ω) − A∞]` (eq. 10 with the sign of the original code, not
//! the report's appendix), frequencies in rad/s, polynomial coefficients in ascending powers
//! (see [`fdi_fit::Polynomial`]), SI units throughout.
//!
//! ```
//! use fdi_radiation::{identify, PassivityMode, RadiationData, RadiationOptions};
//! use fdi_poly::{Polynomial, RationalFunction};
//!
//! // Heave-like kernel K(s) = 4e6 s (s + 0.3) / ((s + 0.5)(s² + 0.6 s + 0.8)), A∞ = 1.7e8 kg.
//! let num = Polynomial::new(vec![0.0, 1.2e6, 4e6]);
//! let den = &Polynomial::new(vec![0.5, 1.0]) * &Polynomial::new(vec![0.8, 0.6, 1.0]);
//! let k = RationalFunction::new(num, den);
//! let omega: Vec<f64> = (0..60).map(|l| 0.04 * 1.07f64.powi(l)).collect();
//! let added_mass = omega.iter().map(|&w| 1.7e8 + k.eval_jw(w).im / w).collect();
//! let damping = omega.iter().map(|&w| k.eval_jw(w).re).collect();
//! let data = RadiationData::new(omega, added_mass, damping)?;
//!
//! let mut options = RadiationOptions::default();
//! options.passivity = PassivityMode::Check;
//! let model = identify(&data, 1.7e8, &options)?;
//! assert_eq!(model.order, 3);
//! assert!(model.r2_a.min(model.r2_b) > 0.9999);
//! assert!(model.stable);
//! let ss = model.to_state_space();
//! assert_eq!(ss.n_states, 3);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # References
//!
//! - T. Perez and T. I. Fossen, "A Matlab toolbox for parametric identification of
//!   radiation-force models of ships and offshore structures", Modeling, Identification and
//!   Control 30(1), 2009.
//! - T. Perez and T. I. Fossen, "Joint identification of infinite-frequency added mass and
//!   fluid-memory models of marine structures", Modeling, Identification and Control 29(3), 2008.
//! - E. C. Levy, "Complex-curve fitting", IRE Trans. Automatic Control 4 (1959).
//! - C. K. Sanathanan and J. Koerner, "Transfer function synthesis as a ratio of two complex
//!   polynomials", IEEE Trans. Automatic Control 8 (1963).
//! - C. L. Lawson and R. J. Hanson, *Solving Least Squares Problems*, Prentice-Hall 1974
//!   (NNLS and least-distance programming, used for passivity enforcement).
//! - W. E. Cummins, "The impulse response function and ship motions", Schiffstechnik 9 (1962);
//!   T. F. Ogilvie, "Recent progress toward the understanding and prediction of ship motions",
//!   5th Symposium on Naval Hydrodynamics (1964).

pub mod admissible;
pub mod clean;
pub mod columns;
mod data;
mod error;
mod identify;
mod lstsq;
mod matrix;
pub mod mimo;
mod model;
mod nnls;
mod options;
pub mod passivity;
pub mod pipeline;
pub mod reduce;
mod repair;
mod statespace;
pub mod stepping;
mod structured;
pub mod survey;
pub mod time;

pub use data::RadiationData;
pub use error::RadiationError;
pub use fdi_fit::{
    Complex64, DataError, FitReport, Method, Polynomial, RationalFunction, Termination,
    UnknownName, from_name,
};
pub use identify::{identify, identify_estimating_a_inf};
pub use matrix::{
    CouplingFailure, CouplingModel, CouplingOverride, MatrixData, MatrixModel, MatrixOptions,
    MimoPassivity, MimoStateSpace, SHARE_TOLERANCE, StateBlock, identify_matrix,
    identify_matrix_with_progress,
};
pub use model::{
    Admissibility, EnforcementReport, MinRealPart, OrderScanEntry, OrderSelection, PassivityReport,
    RadiationModel, Reconstruction, RefinementReport, r_squared, reconstruct_kernel,
};
pub use options::{MAX_ORDER, NaStructure, OrderRule, PassivityMode, RadiationOptions, Weighting};
pub use statespace::{Realization, StateSpace};

#[cfg(test)]
mod tests;
