//! The whole job on one matrix of data: which couplings to fit, which samples each one uses
//! and why, the identification, the notes a user must see, and the numbers a report plots.
//!
//! A [`Plan`] says what was asked, already typed (couplings zero-based, frequencies in rad/s);
//! [`run`] resolves it against a [`MatrixData`]:
//!
//! 1. **selection**: `all` and `diag` take the couplings the data declare and that carry a
//!    nonzero value, leaving out solver noise ([`survey::solver_noise`]); a list is taken as
//!    given, each coupling checked to have data;
//! 2. **A∞**: given when the data have it, else estimated jointly with K(s) (NA);
//! 3. **samples**: per coupling one [`SampleSet`], the frequency range and every removed
//!    sample with its [`Removal`] reason (a drop asked for, or a wild point found by
//!    [`clean::detect_wild_points`] when the plan asks for cleaning);
//! 4. **identification** of every selected coupling by [`identify_matrix`](crate::identify_matrix) with exactly those
//!    samples;
//! 5. **notes**: what the user must be told although nothing failed ([`Note`]).
//!
//! The [`Identification`] it returns is the one record of what was fitted to what: the model
//! file, the summary table and the report read its [`SampleSet`]s and never re-derive them.
//! [`diagnostics`] computes the numbers the report plots (reconstruction over an extended
//! range, K(t) from the data against the model's impulse response, the whole-matrix passivity
//! margin on a grid).

use std::fmt;

use crate::clean::{self, CleanOptions, WildReason};
use crate::mimo::CouplingSamples;
use crate::survey;
use crate::{
    CouplingFailure, CouplingOverride, MatrixData, MatrixModel, MatrixOptions, PassivityMode,
    RadiationError, RadiationModel, RadiationOptions, identify_matrix_with_progress,
};

mod compact;
mod diagnostics;
#[cfg(test)]
mod tests;
pub mod verdict;
pub use compact::{CompactModel, CompactRejection};
mod whole;

pub use diagnostics::{CouplingDiagnostics, Diagnostics, RemovedSample, diagnostics};
pub use verdict::{Assessment, Concern, Verdict};

/// Which couplings a [`Plan`] fits.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum Selection {
    /// Every coupling with data, solver noise left out.
    #[default]
    All,
    /// The diagonal couplings with data, solver noise left out.
    Diagonal,
    /// These couplings `(i, k)`, zero-based, in this order; each must have data.
    List(Vec<(usize, usize)>),
}

/// Where the infinite-frequency added mass comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum AInf {
    /// From the data when they have it, else estimated.
    #[default]
    Auto,
    /// From the data; an error when they have none ("WA").
    Given,
    /// Estimated jointly with K(s) even when the data have it ("NA").
    Estimate,
}

impl AInf {
    /// The choices a user can name, in the order they are documented.
    pub const USER: [AInf; 2] = [AInf::Given, AInf::Estimate];

    /// Lowercase name (`given`, `estimate`; `auto` for the default).
    pub fn name(self) -> &'static str {
        match self {
            AInf::Auto => "auto",
            AInf::Given => "given",
            AInf::Estimate => "estimate",
        }
    }

    /// One line of help.
    pub fn description(self) -> &'static str {
        match self {
            AInf::Auto => "Use the file's A∞ when it has one, else estimate it",
            AInf::Given => "Use the file's infinite-frequency added mass (WA)",
            AInf::Estimate => "Estimate A∞ from the data (NA), as for strip-theory codes",
        }
    }
}

impl std::str::FromStr for AInf {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        [AInf::Auto, AInf::Given, AInf::Estimate]
            .into_iter()
            .find(|a| a.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| format!("unknown A∞ source `{s}`; expected `given` or `estimate`"))
    }
}

/// A fixed order for one coupling.
#[derive(Debug, Clone, PartialEq)]
pub struct OrderRequest {
    /// The coupling `(i, k)`, zero-based.
    pub coupling: (usize, usize),
    /// The order (>= 2).
    pub order: usize,
    /// How the user spelled the request, for messages (e.g. `--order 3-3=4`).
    pub label: String,
}

/// Settings of one coupling.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct CouplingRequest {
    /// The coupling `(i, k)`, zero-based.
    pub coupling: (usize, usize),
    /// Lowest frequency used, rad/s (overrides [`Plan::wmin`]).
    pub wmin: Option<f64>,
    /// Highest frequency used, rad/s (overrides [`Plan::wmax`]).
    pub wmax: Option<f64>,
    /// Fixed order.
    pub order: Option<usize>,
    /// Frequencies to remove, rad/s (each must be within 0.5 % of a sample).
    pub drops: Vec<f64>,
    /// How the user spelled the settings' name, for messages (e.g. `[coupling."3-3"]`).
    pub label: String,
}

/// A sample to remove.
#[derive(Debug, Clone, PartialEq)]
pub struct DropRequest {
    /// The coupling, or `None` for every fitted coupling.
    pub coupling: Option<(usize, usize)>,
    /// Frequency, rad/s: the sample within 0.5 % of it is removed.
    pub omega: f64,
    /// How the user spelled the request, for messages (e.g. `--drop 3-3@2.51`).
    pub label: String,
    /// The reason an earlier run gave for this removal, when the request replays that run's
    /// cleaning ([`Removal::Recorded`]); `None` for a drop the user asked for.
    pub reason: Option<String>,
}

/// What to do, typed and validated for its own values (a [`run`] checks it against the data).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Plan {
    /// Which couplings (default [`Selection::All`]).
    pub selection: Selection,
    /// Where A∞ comes from (default [`AInf::Auto`]).
    pub a_inf: AInf,
    /// Options of every coupling's identification; the passivity mode of the diagonal couplings
    /// is [`Plan::passivity`], the off-diagonal ones are never tested (an off-diagonal kernel
    /// need not be positive real).
    pub options: RadiationOptions,
    /// Passivity handling (default [`PassivityMode::Diagonal`]: diagonals enforced, the whole
    /// matrix tested; [`PassivityMode::Enforce`] makes the whole matrix passive too).
    pub passivity: PassivityMode,
    /// Lowest frequency used by every coupling, rad/s.
    pub wmin: Option<f64>,
    /// Highest frequency used by every coupling, rad/s.
    pub wmax: Option<f64>,
    /// Fixed orders, applied in this order.
    pub orders: Vec<OrderRequest>,
    /// Per-coupling settings.
    pub couplings: Vec<CouplingRequest>,
    /// Samples to remove.
    pub drops: Vec<DropRequest>,
    /// Detect and remove wild points ([`clean::detect_wild_points`]).
    pub auto_clean: bool,
    /// Identify couplings in parallel (the result is the same).
    pub parallel: bool,
    /// Offer a compact realisation of the whole matrix ([`crate::reduce`]): kept when it has
    /// fewer states, every coupling within [`reduce::DEFAULT_TOLERANCE`](crate::reduce::DEFAULT_TOLERANCE)
    /// of its own model (and at the R² threshold where its own model is) and the matrix no less
    /// passive ([`Identification::compact`]).
    pub compact: bool,
}

impl Default for Plan {
    fn default() -> Self {
        Plan {
            selection: Selection::All,
            a_inf: AInf::Auto,
            options: RadiationOptions::default(),
            passivity: PassivityMode::Diagonal,
            wmin: None,
            wmax: None,
            orders: Vec::new(),
            couplings: Vec::new(),
            drops: Vec::new(),
            auto_clean: false,
            parallel: true,
            compact: false,
        }
    }
}

/// The largest ratio of the highest to the lowest frequency a coupling is fitted over.
///
/// The fitter scales frequency by the geometric mid-band ω₀, so a span of 10⁶ puts the scaled
/// samples within 10⁻³ .. 10³ and the 40th power of the largest ([`crate::MAX_ORDER`]) near
/// 10¹²⁰, well inside double precision. Real grids span two to five decades (0.01 .. 10 rad/s is
/// three); a wider span means a corrupt sample (a period of 10³⁰⁰ s read as ω ≈ 6·10⁻³⁰⁰), which
/// would otherwise break every fit numerically.
pub const MAX_SPAN: f64 = 1e6;

/// The most frequencies a coupling is fitted to; denser data are thinned to every s-th
/// frequency ([`MatrixData::thinned`], [`Note::Thinned`]).
///
/// The highest order, [`crate::MAX_ORDER`], has 81 parameters; 2000 samples are 25 per
/// parameter, and the dense BEM grids seen (Capytaine's 260, WAMIT's 100-odd) stay untouched.
/// Every cost of a fit (least squares, the order scan, the verdict's impulse response) grows
/// with the samples, and a million-frequency file would otherwise take minutes for nothing.
pub const MAX_FIT_FREQUENCIES: usize = 2000;

/// Why a sample was removed from a coupling's fit.
#[derive(Debug, Clone, PartialEq)]
pub enum Removal {
    /// A drop asked for in the plan's global list ([`Plan::drops`]).
    User,
    /// A drop asked for in a coupling's settings ([`CouplingRequest::drops`]).
    Configuration,
    /// A wild point found by the detector.
    WildPoint(WildReason),
    /// A removal replayed from an earlier run (its cleaning, recorded in a model file's
    /// options), with the reason that run gave, so that the replay reproduces the model file.
    Recorded(String),
}

impl fmt::Display for Removal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Removal::User => f.write_str("dropped by the user"),
            Removal::Configuration => f.write_str("dropped by the configuration"),
            Removal::WildPoint(reason) => write!(f, "auto-clean: {reason}"),
            Removal::Recorded(reason) => f.write_str(reason),
        }
    }
}

/// The samples one coupling is fitted to: the frequency range and the removed samples, and
/// from them the kept ones. Indices are into [`MatrixData::omega`].
#[derive(Debug, Clone, PartialEq)]
pub struct SampleSet {
    /// The frequency range asked for, rad/s (`None`: all).
    pub range: Option<(f64, f64)>,
    /// Removed samples, by increasing index, each once with the first reason found.
    pub removed: Vec<(usize, Removal)>,
    /// The samples the fit uses: in the range and not removed, increasing.
    pub kept: Vec<usize>,
}

impl SampleSet {
    fn new(omega: &[f64], range: Option<(f64, f64)>, mut removed: Vec<(usize, Removal)>) -> Self {
        removed.sort_by_key(|r| r.0);
        removed.dedup_by_key(|r| r.0);
        let in_range = |f: usize| range.is_none_or(|(lo, hi)| omega[f] >= lo && omega[f] <= hi);
        let kept = (0..omega.len())
            .filter(|&f| in_range(f) && removed.binary_search_by_key(&f, |r| r.0).is_err())
            .collect();
        SampleSet { range, removed, kept }
    }

    /// Whether sample `f` was removed.
    pub fn is_removed(&self, f: usize) -> bool {
        self.removed.binary_search_by_key(&f, |r| r.0).is_ok()
    }
}

/// One coupling of an [`Identification`]: what it was fitted to and, unless it failed, its model.
#[derive(Debug, Clone, PartialEq)]
pub struct CouplingJob {
    /// Force DOF, zero-based.
    pub i: usize,
    /// Motion DOF, zero-based.
    pub k: usize,
    /// The samples used.
    pub samples: SampleSet,
    /// A fixed order, when one was asked for.
    pub fixed_order: Option<usize>,
    /// The verdict on its model ([`verdict`]), once identified.
    pub assessment: Option<Assessment>,
}

/// Why `all` or `diag` did not fit a coupling that has data.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum CouplingClass {
    /// Solver noise ([`survey::solver_noise`]).
    SolverNoise,
    /// No fluid memory ([`survey::no_memory`]): `K = 0`, zero states, a constant added mass.
    NoMemory {
        /// The constant added mass: A∞ when the data have it, else the mean of A(ω).
        added_mass: f64,
    },
    /// A diagonal whose damping is negative over a band ([`survey::non_physical_band`]): not
    /// fitted unless named in the selection, and the run's verdict is `fail`.
    NonPhysical(survey::NegativeBand),
}

impl CouplingClass {
    /// A stable machine-readable name: `solver_noise`, `no_memory`, `non_physical`.
    pub fn code(&self) -> &'static str {
        match self {
            CouplingClass::SolverNoise => "solver_noise",
            CouplingClass::NoMemory { .. } => "no_memory",
            CouplingClass::NonPhysical(_) => "non_physical",
        }
    }
}

/// A coupling with data that was not fitted.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeftOut {
    /// Force DOF, zero-based.
    pub i: usize,
    /// Motion DOF, zero-based.
    pub k: usize,
    /// Why.
    pub class: CouplingClass,
}

/// Something the user must be told about a run that succeeded.
#[derive(Debug, Clone, PartialEq)]
pub enum Note {
    /// `all` or `diag` left these couplings out as solver noise (below
    /// [`survey::NEGLIGIBLE_PAIR`] of their diagonals or [`survey::NEGLIGIBLE_GLOBAL`] of the
    /// largest coefficient).
    SolverNoise {
        /// The couplings, zero-based, sorted.
        couplings: Vec<(usize, usize)>,
    },
    /// The data have no A∞: it was estimated for every coupling.
    AInfEstimated,
    /// A selected coupling is zero at every frequency and was skipped.
    ZeroCoupling {
        /// Force DOF, zero-based.
        i: usize,
        /// Motion DOF, zero-based.
        k: usize,
    },
    /// `all` or `diag` left these couplings out as having no fluid memory: their kernel is zero.
    NoMemory {
        /// The couplings, zero-based.
        couplings: Vec<(usize, usize)>,
    },
    /// `all` or `diag` refused to fit a diagonal whose damping is negative over a band.
    NonPhysical {
        /// DOF, zero-based.
        i: usize,
        /// DOF, zero-based (= `i`).
        k: usize,
        /// The band.
        band: survey::NegativeBand,
    },
    /// The data had more than [`MAX_FIT_FREQUENCIES`] frequencies and were thinned.
    Thinned {
        /// Frequencies of the data.
        from: usize,
        /// Frequencies kept (every `stride`-th and the highest).
        to: usize,
        /// Keep every `stride`-th frequency.
        stride: usize,
    },
    /// Diagonal models that are not passive, when passivity was only checked.
    NotPassive {
        /// The diagonal couplings, zero-based, sorted.
        couplings: Vec<(usize, usize)>,
    },
    /// The whole matrix is not passive: the Hermitian part of `K(jω)` has a negative eigenvalue
    /// ([`mimo`](crate::mimo)); after enforcement when it ran.
    MatrixNotPassive {
        /// The negative bands (rad/s, relative eigenvalues).
        bands: Vec<crate::mimo::MimoBand>,
        /// Whether enforcement ran (and could not reach its target).
        enforced: bool,
        /// Whether the data are not passive either and enforcement stopped at their level.
        data_limited: bool,
        /// Enforcement that was not applied ([`mimo::MAX_LOSS`](crate::mimo::MAX_LOSS)): the
        /// coupling it cost most, its `min(R²_A, R²_B)` before and after.
        rejected: Option<((usize, usize), f64, f64)>,
        /// Enforcement was not tried: the model has this many states, more than
        /// [`mimo::MAX_ENFORCE_STATES`](crate::mimo::MAX_ENFORCE_STATES).
        too_large: Option<usize>,
    },
    /// Enforcement made the whole matrix passive (or as passive as the data).
    MatrixEnforced {
        /// The smallest relative eigenvalue before.
        worst_before: f64,
        /// The level enforced: 0, or the data's own (negative) level.
        target: f64,
        /// The coupling whose `min(R²_A, R²_B)` dropped most, with its values before and after.
        largest_loss: Option<((usize, usize), f64, f64)>,
    },
    /// A compact realisation replaces the block sum of the couplings ([`Plan::compact`]).
    Compacted {
        /// How it was found.
        method: crate::reduce::CompactMethod,
        /// The states of each candidate ([`CompactModel::candidates`]).
        candidates: [Option<usize>; 3],
        /// States of the compact realisation.
        states: usize,
        /// States of the block sum.
        block_states: usize,
        /// The balanced-truncation bound `2Σσ` on the scaled error ([`crate::reduce`]); 0 for
        /// the column realisation, which has none.
        bound: f64,
        /// The coupling whose `min(R²_A, R²_B)` dropped most, before and after.
        largest_loss: Option<((usize, usize), f64, f64)>,
        /// The diagonals (zero-based) whose rows of `C` were changed to make them passive
        /// ([`crate::reduce::Compact::repaired`]).
        repaired: Vec<usize>,
    },
    /// A compact realisation was asked for and not used: the block sum is written.
    CompactRejected {
        /// States of the block sum.
        block_states: usize,
        /// Why.
        reason: CompactRejection,
    },
    /// The data themselves are not passive as a matrix beyond solver rounding
    /// ([`mimo::DATA_TOLERANCE`](crate::mimo::DATA_TOLERANCE)).
    DataNotPassive {
        /// The data's smallest relative eigenvalue and its frequency.
        level: crate::mimo::DataLevel,
    },
}

/// Why a [`Plan`] could not be carried out on the data.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlanError {
    /// A coupling named in the selection has no data.
    #[error("coupling {}-{} has no data", i + 1, k + 1)]
    NoData {
        /// Force DOF, zero-based.
        i: usize,
        /// Motion DOF, zero-based.
        k: usize,
    },
    /// A∞ was to be taken from the data, which have none.
    #[error("the data have no infinite-frequency added mass (A∞)")]
    NoAInf,
    /// A request names a coupling that is not fitted.
    #[error("{label} names coupling {}-{}, which is not among the couplings fitted", i + 1, k + 1)]
    NotFitted {
        /// Force DOF, zero-based.
        i: usize,
        /// Motion DOF, zero-based.
        k: usize,
        /// The request, as the user spelled it.
        label: String,
    },
    /// A frequency range is empty.
    #[error("empty frequency range {lo} .. {hi} rad/s for coupling {}-{}", i + 1, k + 1)]
    EmptyRange {
        /// Force DOF, zero-based.
        i: usize,
        /// Motion DOF, zero-based.
        k: usize,
        /// Lower end, rad/s.
        lo: f64,
        /// Upper end, rad/s.
        hi: f64,
    },
    /// A drop names a frequency that is not a sample.
    #[error("{label}: no frequency within 0.5 % of {omega} rad/s (nearest {nearest} rad/s)")]
    NoSampleNear {
        /// The request, as the user spelled it.
        label: String,
        /// The frequency asked, rad/s.
        omega: f64,
        /// The nearest sample, rad/s.
        nearest: f64,
    },
    /// No coupling has data to fit: every one is absent, zero or solver noise.
    #[error("no coupling has radiation data to fit: {}", nothing_to_fit(*n_couplings, *declared, *noise))]
    NothingToFit {
        /// Couplings of the matrix, `n²`.
        n_couplings: usize,
        /// Couplings the data declare.
        declared: usize,
        /// Of those, the ones left out as zero or solver noise.
        noise: usize,
    },
    /// The samples of a coupling span more decades than a fit can scale.
    #[error(
        "coupling {}-{}: the frequencies span {lo:.3e} .. {hi:.3e} rad/s, a ratio above {MAX_SPAN:e} that no scaling of the fit resolves; the extreme samples look corrupt (choose the band with a frequency range)",
        i + 1,
        k + 1
    )]
    FrequencySpan {
        /// Force DOF, zero-based.
        i: usize,
        /// Motion DOF, zero-based.
        k: usize,
        /// Lowest kept frequency, rad/s.
        lo: f64,
        /// Highest kept frequency, rad/s.
        hi: f64,
    },
    /// Some couplings could not be identified (the others were).
    #[error("identification failed for {} coupling(s): {}", .0.len(), failure_list(.0))]
    Identification(Vec<CouplingFailure>),
    /// The identification could not start.
    #[error(transparent)]
    Radiation(#[from] RadiationError),
}

fn nothing_to_fit(n_couplings: usize, declared: usize, noise: usize) -> String {
    match (declared, noise) {
        (0, _) => format!("the data hold none of the {n_couplings} couplings"),
        (d, z) if d == z => format!(
            "all {d} couplings the data hold are zero or solver noise (below {:e} of their diagonals or {:e} of the largest coefficient)",
            survey::NEGLIGIBLE_PAIR,
            survey::NEGLIGIBLE_GLOBAL
        ),
        (d, z) => format!(
            "of the {d} couplings the data hold, {z} are zero or solver noise and the others have no samples"
        ),
    }
}

/// The failures grouped by message, each group's couplings listed (the first eight, then a
/// count), so that a file whose 144 couplings fail alike gives one line, not 144.
fn failure_list(failures: &[CouplingFailure]) -> String {
    let mut groups: Vec<(String, Vec<String>)> = Vec::new();
    for f in failures {
        let message = f.error.to_string();
        let name = format!("{}-{}", f.i + 1, f.k + 1);
        match groups.iter_mut().find(|g| g.0 == message) {
            Some(g) => g.1.push(name),
            None => groups.push((message, vec![name])),
        }
    }
    let list: Vec<String> = groups
        .iter()
        .map(|(message, names)| {
            let shown = names.iter().take(8).cloned().collect::<Vec<_>>().join(", ");
            match names.len() {
                n if n > 8 => format!("{shown} and {} more: {message}", n - 8),
                _ => format!("{shown}: {message}"),
            }
        })
        .collect();
    list.join("; ")
}

/// The outcome of [`run`]: the models, what each was fitted to, and the notes.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Identification {
    /// The identified couplings and their assembly.
    pub matrix: MatrixModel,
    /// Every selected coupling with its samples, sorted by `(i, k)`.
    pub jobs: Vec<CouplingJob>,
    /// Whether A∞ was estimated (for every coupling) rather than taken from the data.
    pub a_inf_estimated: bool,
    /// What the user must be told, in the order found.
    pub notes: Vec<Note>,
    /// The couplings with data that `all` or `diag` did not fit, and why, by `(i, k)`.
    pub left_out: Vec<LeftOut>,
    /// The frequencies of the data, rad/s (what the [`SampleSet`] indices refer to).
    pub omega: Vec<f64>,
    /// Whole-matrix passivity ([`crate::mimo`]), `None` when the models make no matrix to test
    /// (diagonals only, a lone off-diagonal) or passivity is ignored.
    pub whole_matrix: Option<crate::mimo::WholeMatrix>,
    /// The compact realisation of the whole matrix, when [`Plan::compact`] asked for one and it
    /// was kept; the state space simulators get is then this one.
    pub compact: Option<CompactModel>,
    /// The block sum of [`Identification::matrix`] ([`MatrixModel::to_state_space`]) and its
    /// step limits (`None` where they cannot be computed), assembled beside the verdicts: what
    /// the model file records when there is no compact realisation.
    pub state_space: (crate::MimoStateSpace, Option<crate::stepping::StepLimits>),
}

impl Identification {
    /// The job of coupling `(i, k)`, if it was selected.
    pub fn job(&self, i: usize, k: usize) -> Option<&CouplingJob> {
        self.jobs.binary_search_by_key(&(i, k), |j| (j.i, j.k)).ok().map(|p| &self.jobs[p])
    }

    /// The model of coupling `(i, k)` with its samples, if it was identified.
    pub fn coupling(&self, i: usize, k: usize) -> Option<(&RadiationModel, &SampleSet)> {
        Some((self.matrix.model(i, k)?, &self.job(i, k)?.samples))
    }

    /// The worst verdict over the identified couplings (`Pass` when there are none), `Fail`
    /// when a coupling was refused as non-physical.
    pub fn verdict(&self) -> Verdict {
        let refused =
            self.left_out.iter().any(|l| matches!(l.class, CouplingClass::NonPhysical(_)));
        self.jobs
            .iter()
            .filter_map(|j| j.assessment.as_ref().map(|a| a.verdict))
            .chain(refused.then_some(Verdict::Fail))
            .chain(self.whole_matrix.as_ref().filter(|w| !w.test().passive).map(|_| Verdict::Warn))
            .max()
            .unwrap_or(Verdict::Pass)
    }

    /// The wild points removed by cleaning, as `(i, k, ω)`, in job order.
    pub fn wild_points(&self) -> impl Iterator<Item = (usize, usize, f64)> + '_ {
        self.jobs.iter().flat_map(move |j| {
            j.samples
                .removed
                .iter()
                .filter(|r| matches!(r.1, Removal::WildPoint(_)))
                .map(move |r| (j.i, j.k, self.omega[r.0]))
        })
    }
}

/// Carries out `plan` on `data`; `present` says which couplings the data declare
/// (`[i * n + k]`; what a file lists, even where its values are zero), `None` for all.
///
/// # Errors
///
/// [`PlanError`] when the plan does not fit the data (a coupling without data, a request for a
/// coupling not fitted, a drop that is not a sample, A∞ asked but absent), or when a coupling's
/// identification failed ([`PlanError::Identification`], naming every failure).
pub fn run(
    data: &MatrixData,
    present: Option<&[bool]>,
    plan: &Plan,
) -> Result<Identification, PlanError> {
    run_with_progress(data, present, plan, &|_, _| ())
}

/// As [`run`], calling `progress(done, total)` each time a coupling is identified (from the
/// worker thread that finished it), e.g. to drive a progress bar.
///
/// # Errors
///
/// As [`run`].
pub fn run_with_progress(
    data: &MatrixData,
    present: Option<&[bool]>,
    plan: &Plan,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Identification, PlanError> {
    let thinned = data.thinned(MAX_FIT_FREQUENCIES);
    let mut notes = Vec::new();
    if let (Some(t), Some(stride)) = (&thinned, data.thinning_stride(MAX_FIT_FREQUENCIES)) {
        notes.push(Note::Thinned { from: data.n_freqs(), to: t.n_freqs(), stride });
    }
    let data = thinned.as_ref().unwrap_or(data);
    let n = data.n_dofs();
    let all = vec![true; n * n];
    let present = present.unwrap_or(&all);
    let declared = |i: usize, k: usize| present[i * n + k];
    let noise = survey::solver_noise(data, present);
    let has = |i: usize, k: usize| declared(i, k) && data.has_data(i, k);
    let kept = |i: usize, k: usize| has(i, k) && !noise[i * n + k];
    let pairs = (0..n).flat_map(|i| (0..n).map(move |k| (i, k)));
    let mut left_out = Vec::new();
    let selected: Vec<(usize, usize)> = match &plan.selection {
        Selection::All | Selection::Diagonal => {
            let diag_only = plan.selection == Selection::Diagonal;
            let candidates: Vec<(usize, usize)> =
                pairs.filter(|&(i, k)| !diag_only || i == k).collect();
            let noisy: Vec<(usize, usize)> =
                candidates.iter().copied().filter(|&(i, k)| noise[i * n + k]).collect();
            if !noisy.is_empty() {
                notes.push(Note::SolverNoise { couplings: noisy.clone() });
            }
            left_out.extend(noisy.iter().map(|&(i, k)| LeftOut {
                i,
                k,
                class: CouplingClass::SolverNoise,
            }));
            let mut selected = Vec::new();
            let mut memoryless = Vec::new();
            for (i, k) in candidates.into_iter().filter(|&(i, k)| kept(i, k)) {
                let (w, a, b) = (data.omega(), data.added_mass(i, k), data.damping(i, k));
                if survey::no_memory(w, a, b) {
                    let added_mass =
                        data.a_inf(i, k).unwrap_or_else(|| a.iter().sum::<f64>() / a.len() as f64);
                    memoryless.push((i, k));
                    left_out.push(LeftOut { i, k, class: CouplingClass::NoMemory { added_mass } });
                } else if let Some(band) = (i == k)
                    .then(|| {
                        // Within the plan's frequency range: a band left out is no objection.
                        let lo = w.partition_point(|&x| plan.wmin.is_some_and(|m| x < m));
                        let hi = w.partition_point(|&x| plan.wmax.is_none_or(|m| x <= m));
                        survey::non_physical_band(&w[lo..hi.max(lo)], &b[lo..hi.max(lo)])
                    })
                    .flatten()
                    .filter(|band| !(plan.auto_clean && irregular(w, a, b, band)))
                {
                    notes.push(Note::NonPhysical { i, k, band });
                    left_out.push(LeftOut { i, k, class: CouplingClass::NonPhysical(band) });
                } else {
                    selected.push((i, k));
                }
            }
            let refused = left_out.iter().any(|l| matches!(l.class, CouplingClass::NonPhysical(_)));
            if selected.is_empty() && memoryless.is_empty() && !refused {
                return Err(PlanError::NothingToFit {
                    n_couplings: n * n,
                    declared: present.iter().filter(|&&p| p).count(),
                    noise: noisy.len(),
                });
            }
            if !memoryless.is_empty() {
                notes.push(Note::NoMemory { couplings: memoryless });
            }
            selected
        }
        Selection::List(list) => {
            for &(i, k) in list {
                if !has(i, k) {
                    return Err(PlanError::NoData { i, k });
                }
            }
            let mut unique = Vec::with_capacity(list.len());
            for &c in list {
                if !unique.contains(&c) {
                    unique.push(c);
                }
            }
            unique
        }
    };
    let estimate = match plan.a_inf {
        AInf::Estimate => true,
        AInf::Given if data.a_inf(0, 0).is_none() => return Err(PlanError::NoAInf),
        AInf::Given => false,
        AInf::Auto => data.a_inf(0, 0).is_none(),
    };
    let mut jobs = resolve_jobs(data, plan, &selected)?;
    for job in &jobs {
        if let (Some(&first), Some(&last)) = (job.samples.kept.first(), job.samples.kept.last()) {
            let (lo, hi) = (data.omega()[first], data.omega()[last]);
            if hi > MAX_SPAN * lo {
                return Err(PlanError::FrequencySpan { i: job.i, k: job.k, lo, hi });
            }
        }
    }
    if estimate && plan.a_inf == AInf::Auto {
        notes.push(Note::AInfEstimated);
    }
    if plan.auto_clean {
        // Each coupling is cleaned on its own: in parallel when the plan allows it.
        if plan.parallel {
            use rayon::prelude::*;
            jobs.par_iter_mut().for_each(|job| clean_job(data, job));
        } else {
            jobs.iter_mut().for_each(|job| clean_job(data, job));
        }
    }

    let mut table: Vec<Option<usize>> = vec![None; n * n];
    for (p, j) in jobs.iter().enumerate() {
        table[j.i * n + j.k] = Some(p);
    }
    let mut overrides = Vec::with_capacity(n * n);
    for (i, k) in (0..n).flat_map(|i| (0..n).map(move |k| (i, k))) {
        let mut o = CouplingOverride::new(i, k);
        match table[i * n + k] {
            None => o.skip = true,
            Some(p) => {
                let j = &jobs[p];
                o.fixed_order = j.fixed_order;
                o.drop_indices = j.samples.removed.iter().map(|r| r.0).collect();
                o.omega_range = j.samples.range;
            }
        }
        overrides.push(o);
    }
    let mut options = MatrixOptions::default();
    options.diagonal = plan.options.clone();
    options.diagonal.passivity = plan.passivity;
    options.off_diagonal = plan.options.clone();
    options.off_diagonal.passivity = PassivityMode::Ignore;
    options.estimate_a_inf = estimate;
    options.overrides = overrides;
    options.parallel = plan.parallel;
    let matrix = identify_matrix_with_progress(data, &options, progress)?;
    if !matrix.failures.is_empty() {
        return Err(PlanError::Identification(matrix.failures));
    }
    for &(i, k) in &matrix.zero_couplings {
        if selected.contains(&(i, k)) {
            notes.push(Note::ZeroCoupling { i, k });
        }
    }
    let not_passive: Vec<(usize, usize)> = matrix
        .couplings
        .iter()
        .filter(|c| c.i == c.k && c.model.passivity.as_ref().is_some_and(|p| !p.passive))
        .map(|c| (c.i, c.k))
        .collect();
    if !not_passive.is_empty() && plan.passivity == PassivityMode::Check {
        notes.push(Note::NotPassive { couplings: not_passive });
    }
    jobs.sort_by_key(|j| (j.i, j.k));
    let disagreements = if estimate {
        Vec::new()
    } else {
        given_a_inf_disagreements(data, &matrix, &options, plan)
    };
    let judge = |job: &mut CouplingJob, matrix: &MatrixModel| {
        if let Some(model) = matrix.model(job.i, job.k) {
            let max_order = job.fixed_order.unwrap_or(plan.options.max_order);
            let mut assessment = verdict::assess(
                data,
                job.i,
                job.k,
                model,
                &job.samples,
                plan.options.r2_threshold,
                max_order,
            );
            if let Some((_, concern)) =
                disagreements.iter().find(|((i, k), _)| (*i, *k) == (job.i, job.k))
            {
                assessment.add(concern.clone());
            }
            job.assessment = Some(assessment);
        }
    };
    let judge_all = |jobs: &mut [CouplingJob], matrix: &MatrixModel| {
        if plan.parallel {
            use rayon::prelude::*;
            jobs.par_iter_mut().for_each(|j| judge(j, matrix));
        } else {
            jobs.iter_mut().for_each(|j| judge(j, matrix));
        }
    };
    let kept: Vec<(usize, usize, Vec<usize>)> =
        jobs.iter().map(|j| (j.i, j.k, j.samples.kept.clone())).collect();
    let samples: Vec<CouplingSamples<'_>> =
        kept.iter().map(|(i, k, kept)| CouplingSamples { i: *i, k: *k, kept }).collect();
    let whole_step = whole::Step {
        data,
        matrix: &matrix,
        samples: &samples,
        mode: plan.passivity,
        threshold: plan.options.r2_threshold,
        parallel: plan.parallel,
    };
    let assemble = |m: &MatrixModel| {
        let ss = m.to_state_space();
        let limits = ss.system.step_limits().ok();
        (ss, limits)
    };
    let (outcome, state_space) = if plan.parallel && plan.passivity != PassivityMode::Enforce {
        // Only enforcement changes models: otherwise the verdicts are judged and the state
        // space assembled during the whole-matrix test, behind its eigenproblems.
        let beside = || rayon::join(|| judge_all(&mut jobs, &matrix), || assemble(&matrix)).1;
        let (outcome, state_space) = whole_step.run(&mut notes, beside);
        (outcome?, state_space)
    } else {
        let outcome = whole_step.run(&mut notes, || ()).0?;
        let last = outcome.enforced.as_ref().unwrap_or(&matrix);
        judge_all(&mut jobs, last);
        let state_space = assemble(last);
        (outcome, state_space)
    };
    let whole_matrix = outcome.whole;
    let matrix = outcome.enforced.unwrap_or(matrix);
    let mut identification = Identification {
        matrix,
        jobs,
        a_inf_estimated: estimate,
        notes,
        left_out,
        omega: data.omega().to_vec(),
        whole_matrix,
        compact: None,
        state_space,
    };
    if plan.compact && !identification.matrix.couplings.is_empty() {
        let mut notes = std::mem::take(&mut identification.notes);
        identification.compact = compact::run(
            &identification,
            data,
            plan.passivity,
            plan.options.r2_threshold,
            &mut notes,
        );
        identification.notes = notes;
    }
    Ok(identification)
}

/// The couplings whose order search could not meet the R² rule with the file's A∞ and meets
/// it when A∞ is estimated from the same samples ([`verdict::Concern::AInfGivenDisagrees`]):
/// one more search for each coupling that ended at its best available order, none for the
/// others (a fixed order is the user's). The models are not changed.
fn given_a_inf_disagreements(
    data: &MatrixData,
    matrix: &MatrixModel,
    options: &MatrixOptions,
    plan: &Plan,
) -> Vec<((usize, usize), verdict::Concern)> {
    let min_r2 = |m: &RadiationModel| m.r2_a.min(m.r2_b);
    let unmet = |m: &RadiationModel| m.selection == crate::OrderSelection::BestAvailable;
    let missing: Vec<&crate::matrix::CouplingModel> =
        matrix.couplings.iter().filter(|c| unmet(&c.model)).collect();
    if missing.is_empty() {
        return Vec::new();
    }
    let estimating = MatrixOptions { estimate_a_inf: true, ..options.clone() };
    let check = |c: &&crate::matrix::CouplingModel| {
        let ov = estimating.overrides.iter().find(|o| (o.i, o.k) == (c.i, c.k));
        let given = data.a_inf(c.i, c.k)?;
        let m = crate::matrix::identify_coupling(data, &estimating, c.i, c.k, ov).ok()?;
        (!unmet(&m)).then(|| {
            let concern =
                verdict::Concern::AInfGivenDisagrees { given, estimated: m.a_inf, r2: min_r2(&m) };
            ((c.i, c.k), concern)
        })
    };
    if plan.parallel {
        use rayon::prelude::*;
        missing.par_iter().filter_map(check).collect()
    } else {
        missing.iter().filter_map(check).collect()
    }
}

/// Whether the negative damping of `band` lies in an irregular-frequency band that cleaning
/// removes ([`clean::bands`]): then the coupling is not refused, its band is cleaned.
fn irregular(w: &[f64], a: &[f64], b: &[f64], band: &survey::NegativeBand) -> bool {
    clean::bands(w, a, b, &vec![false; w.len()])
        .iter()
        .any(|r| w[r.first] <= band.lo && band.hi <= w[r.last])
}

/// Resolves orders, ranges and drops of the selected couplings, in the order the plan lists
/// them (so the first problem is the one reported).
fn resolve_jobs(
    data: &MatrixData,
    plan: &Plan,
    selected: &[(usize, usize)],
) -> Result<Vec<CouplingJob>, PlanError> {
    struct Draft {
        i: usize,
        k: usize,
        range: Option<(f64, f64)>,
        order: Option<usize>,
        removed: Vec<(usize, Removal)>,
    }
    let omega = data.omega();
    let mut drafts: Vec<Draft> = selected
        .iter()
        .map(|&(i, k)| Draft { i, k, range: None, order: None, removed: Vec::new() })
        .collect();
    let find = |drafts: &[Draft], (i, k): (usize, usize), label: &str| {
        drafts.iter().position(|d| d.i == i && d.k == k).ok_or_else(|| PlanError::NotFitted {
            i,
            k,
            label: label.to_string(),
        })
    };
    for o in &plan.orders {
        let p = find(&drafts, o.coupling, &o.label)?;
        drafts[p].order = Some(o.order);
    }
    for d in &mut drafts {
        let per = plan.couplings.iter().rev().find(|c| c.coupling == (d.i, d.k));
        let lo = per.and_then(|c| c.wmin).or(plan.wmin);
        let hi = per.and_then(|c| c.wmax).or(plan.wmax);
        if lo.is_some() || hi.is_some() {
            let (lo, hi) = (lo.unwrap_or(0.0), hi.unwrap_or(f64::INFINITY));
            if lo >= hi {
                return Err(PlanError::EmptyRange { i: d.i, k: d.k, lo, hi });
            }
            d.range = Some((lo, hi));
        }
    }
    for c in &plan.couplings {
        let p = find(&drafts, c.coupling, &c.label)?;
        if let Some(o) = c.order {
            drafts[p].order = Some(o);
        }
        for &w in &c.drops {
            let label = format!("coupling {}-{} drop {w}", c.coupling.0 + 1, c.coupling.1 + 1);
            let f = nearest(omega, w, &label)?;
            drafts[p].removed.push((f, Removal::Configuration));
        }
    }
    for d in &plan.drops {
        let f = nearest(omega, d.omega, &d.label)?;
        let targets: Vec<usize> = match d.coupling {
            None => (0..drafts.len()).collect(),
            Some(c) => vec![find(&drafts, c, &d.label)?],
        };
        for t in targets {
            if !drafts[t].removed.iter().any(|r| r.0 == f) {
                let why = d.reason.clone().map_or(Removal::User, Removal::Recorded);
                drafts[t].removed.push((f, why));
            }
        }
    }
    Ok(drafts
        .into_iter()
        .map(|d| CouplingJob {
            i: d.i,
            k: d.k,
            samples: SampleSet::new(omega, d.range, d.removed),
            fixed_order: d.order,
            assessment: None,
        })
        .collect())
}

/// The sample within 0.5 % of `w`.
fn nearest(omega: &[f64], w: f64, label: &str) -> Result<usize, PlanError> {
    let (idx, dist) = omega
        .iter()
        .enumerate()
        .map(|(f, &x)| (f, (x - w).abs()))
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .expect("MatrixData has at least one frequency");
    if !(w.is_finite() && dist <= 5e-3 * w.abs()) {
        return Err(PlanError::NoSampleNear {
            label: label.to_string(),
            omega: w,
            nearest: omega[idx],
        });
    }
    Ok(idx)
}

/// Runs the wild-point detector on the samples `job` keeps and removes what it finds.
fn clean_job(data: &MatrixData, job: &mut CouplingJob) {
    let idx = &job.samples.kept;
    let pick = |v: &[f64]| idx.iter().map(|&f| v[f]).collect::<Vec<f64>>();
    let Ok(cd) = crate::RadiationData::new(
        pick(data.omega()),
        pick(data.added_mass(job.i, job.k)),
        pick(data.damping(job.i, job.k)),
    ) else {
        return;
    };
    let found = clean::detect_wild_points(&cd, &CleanOptions::new(job.i == job.k));
    if found.is_empty() {
        return;
    }
    let mut removed = job.samples.removed.clone();
    removed.extend(found.iter().map(|p| (idx[p.index], Removal::WildPoint(p.reason))));
    job.samples = SampleSet::new(data.omega(), job.samples.range, removed);
}
