//! The versioned model file `fdi fit` writes: JSON or MessagePack, one schema.
//!
//! [`ModelFile`] is a file-format struct of fdi-io's own (library types are not `Serialize`); the
//! CLI converts fdi-radiation's results into it. The schema is documented field by field in
//! `docs/model-file.md`. Both encodings carry the same named fields: MessagePack is written as
//! maps (`rmp_serde::to_vec_named`), so a MessagePack file decodes to the same JSON document.
//!
//! Conventions of the file (they differ from the Rust code on purpose, for readers of the
//! literature and other tools): DOF indices `i` (force) and `k` (motion) are **1-based**;
//! polynomial coefficients are in **descending** powers (highest first), the denominator monic.
//!
//! Version policy: `schema_version` is 1. Fields may be added within version 1 (readers ignore
//! unknown fields; added fields have defaults); removing or changing the meaning of a field
//! bumps the version, and [`read_model`] refuses versions it does not know.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{ReadError, ReadErrorKind, WriteError, WriteErrorKind};
use crate::output::write_atomic;

#[cfg(test)]
pub(crate) mod tests;

/// Value of [`ModelFile::schema`].
pub const SCHEMA: &str = "fdi-model";
/// The schema version this code writes and reads.
pub const SCHEMA_VERSION: u32 = 1;

/// A fitted radiation model of some or all couplings, with everything needed to reproduce it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ModelFile {
    /// Always [`SCHEMA`] (`"fdi-model"`).
    pub schema: String,
    /// [`SCHEMA_VERSION`].
    pub schema_version: u32,
    /// Version of fdi that wrote the file.
    pub fdi_version: String,
    /// The hydrodynamic input the model was fitted to.
    pub source: SourceInfo,
    /// The options used (command line and configuration merged), for reproducibility.
    pub options: serde_json::Value,
    /// DOF labels of the input, in order; `i` and `k` index this list from 1.
    pub dofs: Vec<String>,
    /// One entry per fitted coupling.
    pub couplings: Vec<CouplingModel>,
    /// The worst verdict of the couplings (`pass`, `warn`, `fail`); `None` in older files.
    #[serde(default)]
    pub verdict: Option<String>,
    /// What the user was told about the run (couplings left out and why, A∞ estimated, ...).
    #[serde(default)]
    pub notes: Vec<String>,
    /// Couplings with data that were not fitted, and why.
    #[serde(default)]
    pub left_out: Vec<LeftOutEntry>,
    /// The assembled state-space model of all couplings, when assembled.
    pub state_space: Option<StateSpaceFile>,
    /// The exact whole-matrix passivity test of [`state_space`](Self::state_space) (and of the
    /// data), when the couplings make a matrix to test; `None` in older files.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub whole_matrix: Option<WholeMatrixFile>,
    /// The axes of the data fitted, and so of every coupling, A∞ and state space of the file
    /// ([`Axes::name`](crate::convention::Axes::name): `z-up`, `z-down` or `veres`): the input's,
    /// or those `--axes` converted it to ([`SourceInfo::conversions`]); `None` when they cannot
    /// be told (fdi's CSV layout) and in older files.
    #[serde(default)]
    pub axes: Option<String>,
}

/// The whole-matrix passivity of a model: where the Hermitian part of `K(jω)` has a negative
/// eigenvalue, relative to the DOFs' diagonal damping peaks (`fdi_radiation::mimo`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WholeMatrixFile {
    /// Which state space was tested: `blocks` (the block sum of the couplings) or `compact`.
    pub of: String,
    /// Whether the Hermitian part is positive semi-definite at every frequency.
    pub passive: bool,
    /// Whether the test was exact (Hamiltonian eigenvalues) rather than on a grid.
    pub exact: bool,
    /// The DOFs tested, 1-based.
    pub dofs: Vec<usize>,
    /// The negative bands, in increasing frequency.
    pub bands: Vec<BandFile>,
    /// The smallest relative eigenvalue of the data over their samples, and its frequency
    /// (rad/s), when computed.
    pub data_level: Option<[f64; 2]>,
    /// The level enforcement aimed at: 0, or the data's own when they are not passive.
    pub target: f64,
    /// Whether whole-matrix enforcement changed the models.
    pub enforced: bool,
}

/// A frequency band where the whole matrix is not passive.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BandFile {
    /// Lower end, rad/s.
    pub lo: f64,
    /// Upper end, rad/s; `None` when the band reaches ω → ∞.
    pub hi: Option<f64>,
    /// The smallest relative eigenvalue in the band.
    pub worst: f64,
    /// Where it is, rad/s.
    pub omega_worst: f64,
}

/// What a compact realisation replaced, and how well each coupling is kept.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CompactFile {
    /// States of the block sum of the couplings' own realisations.
    pub block_states: usize,
    /// The balanced-truncation bound `2Σσ` on the error of the DOF-scaled matrix.
    pub error_bound: f64,
    /// Whether the output matrix was re-estimated against the data on the truncated poles.
    pub refitted: bool,
    /// How it was found: `balanced` (balanced truncation of the block sum), `columns` (one
    /// common set of poles per motion DOF) or `columns+balanced` (balanced truncation of that);
    /// `balanced` in files written before the column realisation.
    #[serde(default = "balanced")]
    pub method: String,
    /// The diagonals (1-based DOFs) whose rows of the output matrix were changed to make them
    /// passive; empty (and absent in files written before the repair) when none was.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub repaired_diagonals: Vec<usize>,
    /// Every coupling: R² of the compact model's entry against the coupling's samples.
    pub couplings: Vec<CompactCoupling>,
}

fn balanced() -> String {
    "balanced".to_owned()
}

/// One coupling of a compact realisation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CompactCoupling {
    /// Force DOF, 1-based.
    pub i: usize,
    /// Motion DOF, 1-based.
    pub k: usize,
    /// R² of A(ω) of the compact model's entry.
    pub r2_a: f64,
    /// R² of B(ω) of the compact model's entry.
    pub r2_b: f64,
}

/// The input file of a fit.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct SourceInfo {
    /// Path as given by the user.
    pub file: String,
    /// Reader used (`wamit`, `capytaine`, ...).
    pub format: String,
    /// SHA-256 of the file's bytes, lowercase hex (64 characters).
    pub sha256: String,
    /// The conversions applied to the data before the fit, in order (`z_up_to_z_down`,
    /// `veres_to_fossen`, ...: [`crate::convention`]); empty, and not written, when none was.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub conversions: Vec<String>,
}

impl SourceInfo {
    /// Source information of a database [`read`](crate::read): its input's name, the format
    /// of the data (the code they came from), the SHA-256 of exactly the bytes parsed, so
    /// that the input is never read a second time (a pipe could not be), and the conversions
    /// its metadata record (those applied since it was read included).
    pub fn from_read(read: &crate::Read) -> Self {
        SourceInfo {
            file: read.name.clone(),
            format: read.database.source.format.name().to_string(),
            sha256: read.sha256.clone(),
            conversions: crate::convention::conversions(&read.database),
        }
    }
}

/// SHA-256 of `bytes` as lowercase hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    crate::text::sha256_hex(bytes)
}

/// The parametric model of one coupling `i-k`: the radiation kernel
/// K̂(s) = num(s) / den(s), with F_rad,i = −A∞,ik ν̇_k − μ_ik and μ_ik(s) = K̂(s) ν_k(s).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CouplingModel {
    /// Force DOF, 1-based.
    pub i: usize,
    /// Motion DOF, 1-based.
    pub k: usize,
    /// Order of the model (degree of `den`).
    pub order: usize,
    /// Fitting method (`levy`, `sk`, `gn`, ...).
    pub method: String,
    /// Infinite-frequency added mass A∞ used (given or estimated), SI.
    pub ainf: f64,
    /// Whether `ainf` was estimated by the fit rather than read from the input.
    pub ainf_estimated: bool,
    /// Numerator coefficients, highest power first.
    pub num: Vec<f64>,
    /// Denominator coefficients, highest power first, monic (`den[0] = 1`).
    pub den: Vec<f64>,
    /// Poles as `[re, im]` pairs, rad/s.
    pub poles: Vec<[f64; 2]>,
    /// Coefficient of determination of the reconstructed added mass A(ω) on the points kept.
    pub r2_a: f64,
    /// Coefficient of determination of the reconstructed damping B(ω) on the points kept.
    pub r2_b: f64,
    /// All poles in the open left half-plane.
    pub stable: bool,
    /// Re K̂(jω) ≥ 0 for all ω; `None` when not checked.
    pub passive: Option<bool>,
    /// Frequencies (rad/s) removed from the data before fitting (range limits and wild points).
    pub dropped: Vec<f64>,
    /// The orders tried by the order search, in the order tried.
    pub order_scan: Vec<OrderScanEntry>,
    /// Frequency bands `[ω_lo, ω_hi]` (rad/s) where Re K̂(jω) < 0 (empty when passive or not
    /// checked).
    #[serde(default)]
    pub negative_bands: Vec<(f64, Option<f64>)>,
    /// RMS relative error of K̂(jω) against the data on the points kept, when computed.
    #[serde(default)]
    pub rms_rel_error: Option<f64>,
    /// Number of frequency points the fit used.
    #[serde(default)]
    pub n_points: Option<usize>,
    /// Every sample removed before fitting, with the reason (the frequencies of `dropped`).
    #[serde(default)]
    pub removed: Vec<RemovedSample>,
    /// `pass`, `warn` or `fail` (see `fdi_radiation::pipeline::verdict`); `None` in files
    /// written before verdicts existed.
    #[serde(default)]
    pub verdict: Option<String>,
    /// The reasons for a verdict other than `pass`.
    #[serde(default)]
    pub concerns: Vec<ConcernEntry>,
    /// `‖K̂(t) − K(t)‖₂/‖K(t)‖₂`, the model's impulse response against the retardation function
    /// of the damping data.
    #[serde(default)]
    pub impulse_error: Option<f64>,
    /// Smallest damping ratio of the poles.
    #[serde(default)]
    pub min_damping_ratio: Option<f64>,
}

/// A coupling with data that was not fitted.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LeftOutEntry {
    /// Force DOF, 1-based.
    pub i: usize,
    /// Motion DOF, 1-based.
    pub k: usize,
    /// `solver_noise`, `no_memory` (K = 0, zero states) or `non_physical` (refused).
    pub class: String,
    /// For `no_memory`: the constant added mass of the coupling.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub added_mass: Option<f64>,
    /// In words.
    pub message: String,
}

/// A sample removed from a coupling's fit.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RemovedSample {
    /// Its frequency, rad/s.
    pub omega: f64,
    /// Why, in words.
    pub reason: String,
}

/// One reason for a verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ConcernEntry {
    /// Machine-readable name (`low_r2`, `impulse_response`, `not_passive`, ...).
    pub code: String,
    /// `warn` or `fail`.
    pub severity: String,
    /// In words.
    pub message: String,
}

/// One order tried by the order search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct OrderScanEntry {
    /// Model order.
    pub order: usize,
    /// R² of A(ω).
    pub r2_a: f64,
    /// R² of B(ω).
    pub r2_b: f64,
    /// All poles stable.
    pub stable: bool,
    /// Passivity verdict, `None` when not checked.
    pub passive: Option<bool>,
}

/// The assembled state-space model of the radiation convolution of all couplings:
/// ẋ = A x + B ν, μ = C x, F_rad = −A∞ ν̇ − μ (ν the velocities of all DOFs, SI).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateSpaceFile {
    /// `n_states × n_states`, rows.
    pub a: Vec<Vec<f64>>,
    /// `n_states × n_dofs`, rows.
    pub b: Vec<Vec<f64>>,
    /// `n_dofs × n_states`, rows.
    pub c: Vec<Vec<f64>>,
    /// Total number of states.
    pub n_states: usize,
    /// Which states belong to which coupling (contiguous blocks); empty for a compact
    /// realisation, whose states every coupling shares.
    pub states_per_coupling: Vec<CouplingStates>,
    /// For a compact realisation (`fdi fit --compact`): what it replaced; `None` for the block
    /// sum of the couplings' own realisations.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub compact: Option<CompactFile>,
    /// The largest stable time steps of explicit integrators on this system, from the
    /// eigenvalues of `a`; `None` in older files and when there is no limit to give (no
    /// states).
    #[serde(default)]
    pub step_limits: Option<StepLimitsFile>,
}

/// The largest time steps (s) with which three explicit integrators integrate the state-space
/// model stably: `h λ` in each method's absolute-stability region for every eigenvalue λ of
/// `A` (`fdi_radiation::stepping`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StepLimitsFile {
    /// Forward Euler, s.
    pub forward_euler: f64,
    /// Classical fourth-order Runge–Kutta, s.
    pub rk4: f64,
    /// Adams–Bashforth–Moulton 4 in PECE mode, the integrator of OpenFAST HydroDyn's
    /// radiation states, s.
    pub abm4: f64,
    /// The eigenvalue that sets `abm4`, `[re, im]` (1/s, rad/s), `im ≥ 0`.
    pub limiting_pole: [f64; 2],
}

/// A contiguous block of states realising one coupling.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct CouplingStates {
    /// Force DOF, 1-based.
    pub i: usize,
    /// Motion DOF, 1-based.
    pub k: usize,
    /// Index of the first state, 0-based (a position in `x`).
    pub start: usize,
    /// Number of states.
    pub n_states: usize,
}

impl ModelFile {
    /// A model file of the current schema with no couplings yet.
    pub fn new(
        fdi_version: &str,
        source: SourceInfo,
        options: serde_json::Value,
        dofs: Vec<String>,
    ) -> Self {
        ModelFile {
            schema: SCHEMA.to_string(),
            schema_version: SCHEMA_VERSION,
            fdi_version: fdi_version.to_string(),
            source,
            options,
            dofs,
            couplings: Vec::new(),
            verdict: None,
            notes: Vec::new(),
            left_out: Vec::new(),
            state_space: None,
            whole_matrix: None,
            axes: None,
        }
    }

    /// Checks what the schema promises: schema name and version, finite numbers, DOF indices
    /// within `dofs`, monic denominators of degree `order`, state-space shapes.
    ///
    /// # Errors
    /// [`WriteErrorKind::UnknownSchema`] for another schema, [`WriteErrorKind::Unsupported`] for
    /// another version, [`WriteErrorKind::NonFinite`] or [`WriteErrorKind::Invalid`] naming the
    /// field (e.g. `couplings[2].den`). The readers turn them into the [`ReadError`] of the same
    /// message.
    pub fn validate(&self) -> Result<(), WriteError> {
        if self.schema != SCHEMA {
            return Err(WriteError::new(WriteErrorKind::UnknownSchema(format!(
                "schema `{}` is not an fdi model (expected `{SCHEMA}`)",
                self.schema
            ))));
        }
        if self.schema_version != SCHEMA_VERSION {
            return Err(WriteError::new(WriteErrorKind::Unsupported(format!(
                "model schema version {} (this fdi reads version {SCHEMA_VERSION})",
                self.schema_version
            ))));
        }
        let n = self.dofs.len();
        for (c_idx, c) in self.couplings.iter().enumerate() {
            let at = |field: &str| format!("couplings[{c_idx}].{field}");
            for (field, idx) in [("i", c.i), ("k", c.k)] {
                if idx == 0 || idx > n {
                    return Err(WriteError::invalid(
                        at(field),
                        format!("DOF index {idx} outside 1..={n}"),
                    ));
                }
            }
            finite(&at("ainf"), [c.ainf])?;
            finite(&at("num"), c.num.iter().copied())?;
            finite(&at("den"), c.den.iter().copied())?;
            finite(&at("poles"), c.poles.iter().flatten().copied())?;
            finite(&at("r2_a"), [c.r2_a])?;
            finite(&at("r2_b"), [c.r2_b])?;
            finite(&at("dropped"), c.dropped.iter().copied())?;
            finite(
                &at("negative_bands"),
                c.negative_bands.iter().flat_map(|(lo, hi)| std::iter::once(*lo).chain(*hi)),
            )?;
            finite(&at("rms_rel_error"), c.rms_rel_error)?;
            for (s_idx, s) in c.order_scan.iter().enumerate() {
                finite(&at(&format!("order_scan[{s_idx}]")), [s.r2_a, s.r2_b])?;
            }
            if c.den.len() != c.order + 1 {
                return Err(WriteError::invalid(
                    at("den"),
                    format!(
                        "{} coefficients for order {} (expected {})",
                        c.den.len(),
                        c.order,
                        c.order + 1
                    ),
                ));
            }
            if (c.den[0] - 1.0).abs() > 1e-12 {
                return Err(WriteError::invalid(
                    at("den"),
                    format!("not monic: leading coefficient {}", c.den[0]),
                ));
            }
            if c.poles.len() != c.order {
                return Err(WriteError::invalid(
                    at("poles"),
                    format!("{} poles for order {}", c.poles.len(), c.order),
                ));
            }
        }
        if let Some(ss) = &self.state_space {
            let m = ss.n_states;
            shape("state_space.a", &ss.a, m, m)?;
            shape("state_space.b", &ss.b, m, n)?;
            shape("state_space.c", &ss.c, n, m)?;
            for (field, rows) in
                [("state_space.a", &ss.a), ("state_space.b", &ss.b), ("state_space.c", &ss.c)]
            {
                finite(field, rows.iter().flatten().copied())?;
            }
            if let Some(l) = &ss.step_limits {
                let steps = [l.forward_euler, l.rk4, l.abm4];
                finite("state_space.step_limits", steps.into_iter().chain(l.limiting_pole))?;
                if steps.iter().any(|&h| h < 0.0) {
                    return Err(WriteError::invalid(
                        "state_space.step_limits",
                        format!("negative step in {steps:?}"),
                    ));
                }
            }
            let mut covered = vec![false; m];
            for (b_idx, block) in ss.states_per_coupling.iter().enumerate() {
                let what = format!("state_space.states_per_coupling[{b_idx}]");
                if block.i == 0 || block.i > n || block.k == 0 || block.k > n {
                    return Err(WriteError::invalid(
                        what,
                        format!("DOF indices {}-{} outside 1..={n}", block.i, block.k),
                    ));
                }
                let end = block.start.checked_add(block.n_states).filter(|&e| e <= m).ok_or_else(
                    || {
                        WriteError::invalid(
                            &what,
                            format!(
                                "states {}+{} beyond n_states = {m}",
                                block.start, block.n_states
                            ),
                        )
                    },
                )?;
                for slot in &mut covered[block.start..end] {
                    if *slot {
                        return Err(WriteError::invalid(what, "overlaps another block"));
                    }
                    *slot = true;
                }
            }
            if !ss.states_per_coupling.is_empty() && covered.iter().any(|c| !c) {
                return Err(WriteError::invalid(
                    "state_space.states_per_coupling",
                    format!("blocks do not cover all {m} states"),
                ));
            }
        }
        Ok(())
    }
}

impl ModelFile {
    /// The infinite-frequency added mass the model stands for, row-major `n × n` (n the number
    /// of DOFs): a fitted coupling's `ainf` (given or estimated), the constant added mass of a
    /// `no_memory` coupling, else `input`'s entry (the database's A∞, when it has one); `None`
    /// where none of them is known (a coupling left out with A∞ estimated). SI.
    ///
    /// ```
    /// use fdi_io::model::{ModelFile, SourceInfo};
    ///
    /// let source = SourceInfo {
    ///     file: "x.nc".into(),
    ///     format: "capytaine".into(),
    ///     sha256: String::new(),
    ///     conversions: Vec::new(),
    /// };
    /// let model = ModelFile::new("0.1.0", source, serde_json::Value::Null, vec!["Heave".into()]);
    /// let input = fdi_io::Matrix { n: 1, values: vec![2.5e6] };
    /// assert_eq!(model.a_inf_matrix(Some(&input)), [Some(2.5e6)]);
    /// assert_eq!(model.a_inf_matrix(None), [None]);
    /// ```
    pub fn a_inf_matrix(&self, input: Option<&crate::Matrix>) -> Vec<Option<f64>> {
        let n = self.dofs.len();
        let mut m: Vec<Option<f64>> =
            (0..n * n).map(|idx| input.filter(|a| a.n == n).map(|a| a.values[idx])).collect();
        let within = |i: usize, k: usize| (1..=n).contains(&i) && (1..=n).contains(&k);
        for l in self.left_out.iter().filter(|l| within(l.i, l.k)) {
            if let Some(a) = l.added_mass {
                m[(l.i - 1) * n + l.k - 1] = Some(a);
            }
        }
        for c in self.couplings.iter().filter(|c| within(c.i, c.k)) {
            m[(c.i - 1) * n + c.k - 1] = Some(c.ainf);
        }
        m
    }
}

fn finite(what: &str, values: impl IntoIterator<Item = f64>) -> Result<(), WriteError> {
    match values.into_iter().find(|v| !v.is_finite()) {
        Some(v) => Err(WriteError::non_finite(what, v)),
        None => Ok(()),
    }
}

fn shape(what: &str, rows: &[Vec<f64>], n_rows: usize, n_cols: usize) -> Result<(), WriteError> {
    if rows.len() != n_rows {
        return Err(WriteError::invalid(what, format!("{} rows, expected {n_rows}", rows.len())));
    }
    match rows.iter().position(|r| r.len() != n_cols) {
        Some(r) => Err(WriteError::invalid(
            what,
            format!("row {} has {} columns, expected {n_cols}", r + 1, rows[r].len()),
        )),
        None => Ok(()),
    }
}

/// The model as pretty-printed JSON (what `--json` prints and [`write_json`] writes).
///
/// # Errors
/// As [`ModelFile::validate`], or [`WriteErrorKind::Serialize`].
pub fn to_json_string(model: &ModelFile) -> Result<String, WriteError> {
    model.validate()?;
    let mut s =
        serde_json::to_string_pretty(model).map_err(|e| WriteError::serialize("model", e))?;
    s.push('\n');
    Ok(s)
}

/// Writes the model as JSON, atomically.
///
/// # Errors
/// As [`ModelFile::validate`] (nothing is written then), or [`WriteErrorKind::Io`].
pub fn write_json(path: &Path, model: &ModelFile) -> Result<(), WriteError> {
    let s = to_json_string(model).map_err(|e| e.with_path(path))?;
    write_atomic(path, s.as_bytes())
}

/// Writes the model as MessagePack (named fields, the same schema as JSON), atomically.
///
/// # Errors
/// As [`ModelFile::validate`] (nothing is written then), [`WriteErrorKind::Serialize`] or
/// [`WriteErrorKind::Io`].
pub fn write_msgpack(path: &Path, model: &ModelFile) -> Result<(), WriteError> {
    model.validate().map_err(|e| e.with_path(path))?;
    let bytes = rmp_serde::to_vec_named(model)
        .map_err(|e| WriteError::serialize("model", e).with_path(path))?;
    write_atomic(path, &bytes)
}

/// Parses a JSON model file.
///
/// # Errors
/// [`ReadErrorKind::Syntax`] with the line for malformed JSON or a missing or mistyped field,
/// then as [`ModelFile::validate`].
pub fn parse_json(text: &str) -> Result<ModelFile, ReadError> {
    if text.trim().is_empty() {
        return Err(ReadError::new(ReadErrorKind::Empty));
    }
    let model: ModelFile = serde_json::from_str(text).map_err(|e| {
        ReadError::at(
            e.line(),
            ReadErrorKind::Syntax {
                expected: "an fdi model file (JSON)".into(),
                found: e.to_string(),
            },
        )
    })?;
    model.validate()?;
    Ok(model)
}

/// Parses a MessagePack model file.
///
/// # Errors
/// [`ReadErrorKind::Syntax`] for malformed MessagePack or a missing or mistyped field, then as
/// [`ModelFile::validate`].
pub fn parse_msgpack(bytes: &[u8]) -> Result<ModelFile, ReadError> {
    if bytes.is_empty() {
        return Err(ReadError::new(ReadErrorKind::Empty));
    }
    let model: ModelFile = rmp_serde::from_slice(bytes).map_err(|e| {
        ReadError::new(ReadErrorKind::Syntax {
            expected: "an fdi model file (MessagePack)".into(),
            found: e.to_string(),
        })
    })?;
    model.validate()?;
    Ok(model)
}

/// Reads a JSON model file.
///
/// # Errors
/// As [`parse_json`], with the path, or [`ReadErrorKind::Io`].
pub fn read_json(path: &Path) -> Result<ModelFile, ReadError> {
    let text = crate::text::read_text(path)?;
    parse_json(&text).map_err(|e| e.with_path(path))
}

/// Reads a MessagePack model file.
///
/// # Errors
/// As [`parse_msgpack`], with the path, or [`ReadErrorKind::Io`].
pub fn read_msgpack(path: &Path) -> Result<ModelFile, ReadError> {
    parse_msgpack(&crate::text::read_bytes(path)?).map_err(|e| e.with_path(path))
}

/// Whether `path` names a MessagePack model (extension `.msgpack` or `.mpk`, any case).
pub fn is_msgpack_path(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("msgpack") || e.eq_ignore_ascii_case("mpk"))
}

/// Reads a model file, MessagePack for `.msgpack` / `.mpk`, JSON otherwise.
///
/// # Errors
/// As [`read_json`] or [`read_msgpack`].
pub fn read_model(path: &Path) -> Result<ModelFile, ReadError> {
    if is_msgpack_path(path) { read_msgpack(path) } else { read_json(path) }
}

/// Writes a model file, MessagePack for `.msgpack` / `.mpk`, JSON otherwise.
///
/// # Errors
/// As [`write_json`] or [`write_msgpack`].
pub fn write_model(path: &Path, model: &ModelFile) -> Result<(), WriteError> {
    if is_msgpack_path(path) { write_msgpack(path, model) } else { write_json(path, model) }
}

/// The bytes [`write_model`] writes to `path`: MessagePack for a `.msgpack` (or `.mpk`) name,
/// else JSON; for staging into an [`OutputSet`](crate::output::OutputSet).
///
/// # Errors
/// As [`to_json_string`], or [`WriteErrorKind::Serialize`] from MessagePack; the error names
/// `path`.
pub fn to_bytes_for(path: &Path, model: &ModelFile) -> Result<Vec<u8>, WriteError> {
    let bytes = if is_msgpack_path(path) {
        model.validate().and_then(|()| {
            rmp_serde::to_vec_named(model).map_err(|e| WriteError::serialize("model", e))
        })
    } else {
        to_json_string(model).map(String::into_bytes)
    };
    bytes.map_err(|e| e.with_path(path))
}
