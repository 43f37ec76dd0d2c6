//! The whole 6N × 6N radiation matrix: every coupling identified (in parallel), the assembled
//! MIMO state-space system, and its passivity.

use faer::{Mat, Side};
use rayon::prelude::*;

use crate::statespace::{Realization, StateSpace};
use crate::stepping::{StepLimits, StepLimitsError};
use crate::time::{ImpulseComparison, Tail, compare_impulse};
use crate::{
    Complex64, DataError, PassivityMode, RadiationData, RadiationError, RadiationModel,
    RadiationOptions, identify, identify_estimating_a_inf,
};

/// Added mass and damping of all couplings of `n_dofs` degrees of freedom (6 per body).
///
/// Storage is flat: the value of coupling `(i, k)` at frequency `l` is at
/// `(i * n_dofs + k) * n_freqs + l`; `a_inf` is `n_dofs × n_dofs` row-major. Indices are zero-based
/// (`(2, 4)` is heave–pitch, "3-5"). Units as in [`RadiationData`].
#[derive(Debug, Clone, PartialEq)]
pub struct MatrixData {
    n_dofs: usize,
    omega: Vec<f64>,
    added_mass: Vec<f64>,
    damping: Vec<f64>,
    a_inf: Option<Vec<f64>>,
}

impl MatrixData {
    /// Validates and stores the data (layout in the type docs).
    ///
    /// # Errors
    ///
    /// [`RadiationError::NoDofs`], [`RadiationError::MatrixLength`],
    /// [`RadiationError::AInfLength`] for inconsistent lengths,
    /// [`RadiationError::NonFiniteAInfEntry`] for non-finite A∞,
    /// [`RadiationError::Data`] for invalid frequencies or non-finite values.
    pub fn new(
        n_dofs: usize,
        omega: Vec<f64>,
        added_mass: Vec<f64>,
        damping: Vec<f64>,
        a_inf: Option<Vec<f64>>,
    ) -> Result<Self, RadiationError> {
        let nf = omega.len();
        let expected = n_dofs * n_dofs * nf;
        if n_dofs == 0 {
            return Err(RadiationError::NoDofs);
        }
        for (what, v) in [("added_mass", &added_mass), ("damping", &damping)] {
            if v.len() != expected {
                return Err(RadiationError::MatrixLength {
                    what,
                    got: v.len(),
                    n_dofs,
                    n_freqs: nf,
                });
            }
        }
        if let Some(a) = &a_inf {
            if a.len() != n_dofs * n_dofs {
                return Err(RadiationError::AInfLength { got: a.len(), expected: n_dofs * n_dofs });
            }
            if let Some(idx) = a.iter().position(|v| !v.is_finite()) {
                return Err(RadiationError::NonFiniteAInfEntry { index: idx, value: a[idx] });
            }
        }
        // Frequencies and values are validated like a single coupling.
        RadiationData::new(omega.clone(), vec![0.0; nf], vec![0.0; nf])?;
        for (what, v) in [("added mass", &added_mass), ("damping", &damping)] {
            if let Some(index) = v.iter().position(|x| !x.is_finite()) {
                return Err(DataError::NonFinite { what, index, value: v[index] }.into());
            }
        }
        Ok(MatrixData { n_dofs, omega, added_mass, damping, a_inf })
    }

    /// The data at every `s`-th frequency, with the highest kept too, when there are more than
    /// `max_freqs` (at least 2): at most `max_freqs` frequencies, `None` when there are not more.
    pub fn thinned(&self, max_freqs: usize) -> Option<MatrixData> {
        let nf = self.omega.len();
        let stride = self.thinning_stride(max_freqs)?;
        let mut picks: Vec<usize> = (0..nf).step_by(stride).collect();
        if picks.last() != Some(&(nf - 1)) {
            picks.push(nf - 1);
        }
        let pick = |v: &[f64]| -> Vec<f64> {
            v.chunks_exact(nf).flat_map(|c| picks.iter().map(move |&f| c[f])).collect()
        };
        Some(MatrixData {
            n_dofs: self.n_dofs,
            omega: picks.iter().map(|&f| self.omega[f]).collect(),
            added_mass: pick(&self.added_mass),
            damping: pick(&self.damping),
            a_inf: self.a_inf.clone(),
        })
    }

    /// The `s` of [`thinned`](Self::thinned): every `s`-th frequency is kept; `None` when
    /// there are not more than `max_freqs` (at least 2).
    pub fn thinning_stride(&self, max_freqs: usize) -> Option<usize> {
        let (nf, max) = (self.omega.len(), max_freqs.max(2));
        (nf > max).then(|| (nf - 1).div_ceil(max - 1))
    }

    /// Number of degrees of freedom (6 per body).
    pub fn n_dofs(&self) -> usize {
        self.n_dofs
    }

    /// Frequencies, rad/s.
    pub fn omega(&self) -> &[f64] {
        &self.omega
    }

    /// Number of frequencies.
    pub fn n_freqs(&self) -> usize {
        self.omega.len()
    }

    fn range(&self, i: usize, k: usize) -> std::ops::Range<usize> {
        assert!(
            i < self.n_dofs && k < self.n_dofs,
            "coupling ({i}, {k}) out of range for {} DOFs",
            self.n_dofs
        );
        let nf = self.omega.len();
        let start = (i * self.n_dofs + k) * nf;
        start..start + nf
    }

    /// Added mass of coupling `(i, k)`.
    ///
    /// # Panics
    ///
    /// Panics if `i` or `k` is not below [`n_dofs`](Self::n_dofs).
    pub fn added_mass(&self, i: usize, k: usize) -> &[f64] {
        &self.added_mass[self.range(i, k)]
    }

    /// Damping of coupling `(i, k)`.
    ///
    /// # Panics
    ///
    /// As [`added_mass`](Self::added_mass).
    pub fn damping(&self, i: usize, k: usize) -> &[f64] {
        &self.damping[self.range(i, k)]
    }

    /// A∞ of coupling `(i, k)`, if known.
    ///
    /// # Panics
    ///
    /// As [`added_mass`](Self::added_mass).
    pub fn a_inf(&self, i: usize, k: usize) -> Option<f64> {
        let _ = self.range(i, k);
        self.a_inf.as_ref().map(|a| a[i * self.n_dofs + k])
    }

    /// Whether coupling `(i, k)` has any nonzero added mass or damping.
    ///
    /// # Panics
    ///
    /// As [`added_mass`](Self::added_mass).
    pub fn has_data(&self, i: usize, k: usize) -> bool {
        self.added_mass(i, k).iter().chain(self.damping(i, k)).any(|&x| x != 0.0)
    }

    /// The data of coupling `(i, k)`.
    ///
    /// # Panics
    ///
    /// As [`added_mass`](Self::added_mass).
    pub fn coupling(&self, i: usize, k: usize) -> RadiationData {
        RadiationData::new(
            self.omega.clone(),
            self.added_mass(i, k).to_vec(),
            self.damping(i, k).to_vec(),
        )
        .expect("validated on construction")
    }
}

/// Per-coupling settings that override [`MatrixOptions`].
#[derive(Debug, Clone, PartialEq, Default)]
#[non_exhaustive]
pub struct CouplingOverride {
    /// Row (force) DOF, zero-based.
    pub i: usize,
    /// Column (motion) DOF, zero-based.
    pub k: usize,
    /// Fixed order instead of the search.
    pub fixed_order: Option<usize>,
    /// Indices (into [`MatrixData::omega`]) of wild points to drop.
    pub drop_indices: Vec<usize>,
    /// Frequency range to keep, rad/s.
    pub omega_range: Option<(f64, f64)>,
    /// Do not identify this coupling.
    pub skip: bool,
}

impl CouplingOverride {
    /// An override of coupling `(i, k)` that changes nothing yet.
    pub fn new(i: usize, k: usize) -> Self {
        CouplingOverride { i, k, ..Default::default() }
    }
}

/// Options of [`identify_matrix`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct MatrixOptions {
    /// Options of the diagonal couplings (default: [`RadiationOptions::default`], passivity checked).
    pub diagonal: RadiationOptions,
    /// Options of the off-diagonal couplings (default: as the diagonal, passivity ignored,
    /// because an off-diagonal kernel need not be positive real).
    pub off_diagonal: RadiationOptions,
    /// Estimate A∞ (NA) even when the data carry it (default false; without A∞ in the data the
    /// NA driver is always used).
    pub estimate_a_inf: bool,
    /// Per-coupling overrides.
    pub overrides: Vec<CouplingOverride>,
    /// Identify couplings in parallel with rayon (default true). Results are identical either way.
    pub parallel: bool,
}

impl Default for MatrixOptions {
    fn default() -> Self {
        let diagonal = RadiationOptions::default();
        let mut off_diagonal = diagonal.clone();
        off_diagonal.passivity = PassivityMode::Ignore;
        MatrixOptions {
            diagonal,
            off_diagonal,
            estimate_a_inf: false,
            overrides: Vec::new(),
            parallel: true,
        }
    }
}

/// The model of one coupling in a [`MatrixModel`].
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct CouplingModel {
    /// Row (force) DOF, zero-based.
    pub i: usize,
    /// Column (motion) DOF, zero-based.
    pub k: usize,
    /// The identified model.
    pub model: RadiationModel,
}

/// A coupling whose identification failed.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct CouplingFailure {
    /// Row DOF.
    pub i: usize,
    /// Column DOF.
    pub k: usize,
    /// Why.
    pub error: RadiationError,
}

/// All identified couplings.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct MatrixModel {
    /// Number of DOFs.
    pub n_dofs: usize,
    /// Identified couplings, sorted by `(i, k)`.
    pub couplings: Vec<CouplingModel>,
    /// Couplings with all-zero data (not identified), sorted.
    pub zero_couplings: Vec<(usize, usize)>,
    /// Couplings skipped by an override, sorted.
    pub skipped: Vec<(usize, usize)>,
    /// Couplings whose identification failed, sorted.
    pub failures: Vec<CouplingFailure>,
}

/// Identifies every coupling of `data` that carries data, in parallel (rayon) unless
/// `options.parallel` is false. Results are deterministic and sorted by `(i, k)`.
///
/// # Errors
///
/// [`RadiationError::OverrideOutOfRange`] for an override outside the matrix. Failures of single couplings
/// do not stop the others; they are listed in [`MatrixModel::failures`].
pub fn identify_matrix(
    data: &MatrixData,
    options: &MatrixOptions,
) -> Result<MatrixModel, RadiationError> {
    identify_matrix_with_progress(data, options, &|_, _| ())
}

/// As [`identify_matrix`], calling `progress(done, total)` each time a coupling is finished
/// (from the worker thread that finished it, in completion order), e.g. to drive a progress bar.
///
/// # Errors
///
/// As [`identify_matrix`].
pub fn identify_matrix_with_progress(
    data: &MatrixData,
    options: &MatrixOptions,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<MatrixModel, RadiationError> {
    let n = data.n_dofs();
    for o in &options.overrides {
        if o.i >= n || o.k >= n {
            return Err(RadiationError::OverrideOutOfRange { i: o.i, k: o.k, n_dofs: n });
        }
    }
    // One table lookup per coupling (the last override of a coupling wins): a linear search
    // over n² overrides for each of the n² couplings would cost n⁴.
    let mut table: Vec<Option<&CouplingOverride>> = vec![None; n * n];
    for o in &options.overrides {
        table[o.i * n + o.k] = Some(o);
    }
    let mut zero_couplings = Vec::new();
    let mut skipped = Vec::new();
    let mut jobs = Vec::new();
    for i in 0..n {
        for k in 0..n {
            let ov = table[i * n + k];
            if ov.is_some_and(|o| o.skip) {
                skipped.push((i, k));
            } else if !data.has_data(i, k) {
                zero_couplings.push((i, k));
            } else {
                jobs.push((i, k, ov));
            }
        }
    }
    let total = jobs.len();
    let done = std::sync::atomic::AtomicUsize::new(0);
    // Couplings whose data repeat an earlier coupling's (symmetric bodies) are identified once.
    let shared = shared_jobs(data, &jobs);
    let unique: Vec<usize> = (0..jobs.len()).filter(|&j| shared[j].is_none()).collect();
    let mut repeats = vec![0usize; jobs.len()];
    for &(r, _) in shared.iter().flatten() {
        repeats[r] += 1;
    }
    let run = |&j: &usize| {
        let (i, k, ov) = jobs[j];
        let result = identify_coupling(data, options, i, k, ov);
        // Once per coupling, the repeats of this one included.
        for _ in 0..1 + repeats[j] {
            progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1, total);
        }
        result
    };
    let results: Vec<_> = if options.parallel {
        unique.par_iter().map(run).collect()
    } else {
        unique.iter().map(run).collect()
    };
    let mut slot: Vec<Option<usize>> = vec![None; jobs.len()];
    for (p, &j) in unique.iter().enumerate() {
        slot[j] = Some(p);
    }
    let mut couplings = Vec::new();
    let mut failures = Vec::new();
    for (j, &(i, k, ov)) in jobs.iter().enumerate() {
        let r = match (shared[j], slot[j]) {
            (None, Some(p)) => results[p].clone(),
            (Some((rep, sign)), _) => match slot[rep].map(|p| &results[p]) {
                Some(Ok(model)) => Ok(if sign < 0.0 { model.negated() } else { model.clone() }),
                // A failure is not shared: the coupling gets its own attempt and message.
                _ => identify_coupling(data, options, i, k, ov),
            },
            (None, None) => unreachable!("every unshared job is run"),
        };
        match r {
            Ok(model) => couplings.push(CouplingModel { i, k, model }),
            Err(error) => failures.push(CouplingFailure { i, k, error }),
        }
    }
    Ok(MatrixModel { n_dofs: n, couplings, zero_couplings, skipped, failures })
}

/// Data of two couplings closer than this, relative to their largest magnitude, are the same
/// coupling for identification: symmetric bodies repeat couplings (sway as surge, roll as
/// pitch, the pairs `i-k`, `k-i` of a reciprocal solver) to the last few bits of the solver.
pub const SHARE_TOLERANCE: f64 = 1e-12;

/// At most this many distinct couplings per signature are compared against (see [`shared_jobs`]).
const MAX_REPRESENTATIVES: usize = 8;

/// The eigenvalues of the `m × m` Hermitian matrix `h` (row-major), ascending, each once;
/// `None` when the eigensolver fails.
///
/// The whole-matrix test asks this thousands of times of matrices of a few DOFs (a 3 × 3
/// group of a ship's symmetric DOFs): up to [`JACOBI_MAX_DOFS`] they go to [`jacobi`], which
/// needs no allocation beyond its copy and takes half the instructions of the general solver
/// at 3 × 3 (about 5,700 against 11,000); larger ones go to faer.
pub(crate) fn hermitian_eigenvalues(h: &[Complex64], m: usize) -> Option<Vec<f64>> {
    let mut ev = if m <= JACOBI_MAX_DOFS {
        jacobi(h, m)?
    } else {
        Mat::<Complex64>::from_fn(m, m, |r, s| h[r * m + s])
            .self_adjoint_eigenvalues(Side::Lower)
            .ok()?
    };
    ev.sort_by(f64::total_cmp);
    Some(ev)
}

/// Hermitian matrices up to this size take the Jacobi method in [`hermitian_eigenvalues`].
const JACOBI_MAX_DOFS: usize = 6;

/// The eigenvalues of the `m × m` Hermitian matrix `h` (row-major, only its upper triangle
/// read) by the cyclic Jacobi method, in no particular order; `None` for a non-finite entry
/// or no convergence in 30 sweeps (it converges quadratically, in 4 to 6 for these sizes).
///
/// Each rotation annihilates `h[p][q] = b e^{jφ}`: with `D = diag(1, e^{−jφ})` on `(p, q)` the
/// pair is the real `[[a, b], [b, d]]`, which the real rotation with `t = tan θ`,
/// `t² + 2ζt − 1 = 0`, `ζ = (d − a)/(2b)` (the root of smaller modulus) diagonalises to
/// `a − tb`, `d + tb`. The rotations are unitary, so the eigenvalues are those of `h` to
/// within a few ulps of its norm.
fn jacobi(h: &[Complex64], m: usize) -> Option<Vec<f64>> {
    let mut a: Vec<Complex64> = (0..m * m)
        .map(|rs| {
            let (r, s) = (rs / m, rs % m);
            if r <= s { h[rs] } else { h[s * m + r].conj() }
        })
        .collect();
    for r in 0..m {
        a[r * m + r].im = 0.0;
    }
    if a.iter().any(|v| !(v.re.is_finite() && v.im.is_finite())) {
        return None;
    }
    let norm2: f64 = a.iter().map(|v| v.norm_sqr()).sum();
    let off2 = |a: &[Complex64]| -> f64 {
        (0..m).flat_map(|r| (r + 1..m).map(move |s| a[r * m + s].norm_sqr())).sum()
    };
    let diagonal = |a: &[Complex64]| (0..m).map(|r| a[r * m + r].re).collect();
    for _ in 0..30 {
        // Off-diagonal mass below 1e-16 of the norm: the eigenvalues are the diagonal to
        // within (1e-16 ‖h‖)² over their gaps.
        if off2(&a) <= 1e-32 * norm2 {
            return Some(diagonal(&a));
        }
        for p in 0..m {
            for q in p + 1..m {
                let hpq = a[p * m + q];
                let b = hpq.norm();
                if b * b <= 1e-36 * norm2 {
                    continue;
                }
                let phase = hpq / b;
                let (app, aqq) = (a[p * m + p].re, a[q * m + q].re);
                let zeta = (aqq - app) / (2.0 * b);
                let t = zeta.signum() / (zeta.abs() + zeta.hypot(1.0));
                let c = 1.0 / t.hypot(1.0);
                let s = t * c;
                // V = D R on (p, q): V_pp = c, V_qp = −s e^{−jφ}, V_pq = s, V_qq = c e^{−jφ};
                // A ← V^H A V, columns first, then rows.
                let e = phase.conj();
                for k in 0..m {
                    let (xp, xq) = (a[k * m + p], a[k * m + q]);
                    a[k * m + p] = xp * c - xq * e * s;
                    a[k * m + q] = xp * s + xq * e * c;
                }
                for k in 0..m {
                    let (yp, yq) = (a[p * m + k], a[q * m + k]);
                    a[p * m + k] = yp * c - yq * phase * s;
                    a[q * m + k] = yp * s + yq * phase * c;
                }
                a[p * m + p] = Complex64::new(app - t * b, 0.0);
                a[q * m + q] = Complex64::new(aqq + t * b, 0.0);
                a[p * m + q] = Complex64::new(0.0, 0.0);
                a[q * m + p] = Complex64::new(0.0, 0.0);
            }
        }
    }
    (off2(&a) <= 1e-24 * norm2).then(|| diagonal(&a))
}

/// For each job, the earlier job whose coupling it repeats and the sign between them
/// (`+1` or `−1`; `−1` only between off-diagonal couplings), or `None`.
///
/// Two couplings are the same when they are of the same kind (diagonal or not), have the same
/// override, and their added mass, damping and A∞ agree within [`SHARE_TOLERANCE`] of their
/// largest magnitudes up to that sign. Candidates are found by hashing a coarse signature, so
/// the cost is linear in the number of couplings; a pair whose signature rounds apart is
/// simply not shared.
fn shared_jobs(
    data: &MatrixData,
    jobs: &[(usize, usize, Option<&CouplingOverride>)],
) -> Vec<Option<(usize, f64)>> {
    use std::collections::HashMap;
    let peak = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    // The sign that makes the largest damping (else added mass) sample positive.
    let orient = |i: usize, k: usize| {
        let (a, b) = (data.added_mass(i, k), data.damping(i, k));
        let v = if peak(b) > 0.0 { b } else { a };
        let at = v.iter().enumerate().fold(0, |m, (j, x)| if x.abs() > v[m].abs() { j } else { m });
        if v.get(at).is_some_and(|&x| x < 0.0) { -1.0 } else { 1.0 }
    };
    let signature = |i: usize, k: usize, sign: f64| -> Vec<i64> {
        let mut key = vec![i64::from(i == k), if i == k { sign as i64 } else { 0 }];
        for v in [data.added_mass(i, k), data.damping(i, k)] {
            let m = peak(v);
            let n = v.len();
            for j in [0, n / 2, n.saturating_sub(1)] {
                let x = if m > 0.0 { v.get(j).map_or(0.0, |x| sign * x / m) } else { 0.0 };
                key.push((x * 1e6).round() as i64);
            }
        }
        key
    };
    let close = |x: &[f64], y: &[f64], sign: f64| {
        let m = peak(x).max(peak(y));
        x.iter().zip(y).all(|(a, b)| (a - sign * b).abs() <= SHARE_TOLERANCE * m)
    };
    let same = |(i, k, ov): (usize, usize, Option<&CouplingOverride>),
                (r, c, rov): (usize, usize, Option<&CouplingOverride>),
                sign: f64| {
        let ov_eq = match (ov, rov) {
            (None, None) => true,
            (Some(a), Some(b)) => {
                (a.fixed_order, &a.drop_indices, a.omega_range, a.skip)
                    == (b.fixed_order, &b.drop_indices, b.omega_range, b.skip)
            }
            _ => false,
        };
        let a_inf_eq = match (data.a_inf(i, k), data.a_inf(r, c)) {
            (None, None) => true,
            (Some(a), Some(b)) => (a - sign * b).abs() <= SHARE_TOLERANCE * a.abs().max(b.abs()),
            _ => false,
        };
        ov_eq
            && a_inf_eq
            && close(data.added_mass(i, k), data.added_mass(r, c), sign)
            && close(data.damping(i, k), data.damping(r, c), sign)
    };
    let mut buckets: HashMap<Vec<i64>, Vec<(usize, f64)>> = HashMap::new();
    let mut shared = vec![None; jobs.len()];
    for (j, &(i, k, ov)) in jobs.iter().enumerate() {
        let sign = orient(i, k);
        let bucket = buckets.entry(signature(i, k, sign)).or_default();
        let found = bucket.iter().find(|&&(r, rsign)| {
            let s = sign * rsign;
            (i != k || s > 0.0) && same((i, k, ov), jobs[r], s)
        });
        match found {
            Some(&(r, rsign)) => shared[j] = Some((r, sign * rsign)),
            // Bounded work for data crafted to collide: past this many representatives of one
            // signature, further couplings are simply fitted on their own.
            None if bucket.len() < MAX_REPRESENTATIVES => bucket.push((j, sign)),
            None => {}
        }
    }
    shared
}

pub(crate) fn identify_coupling(
    data: &MatrixData,
    options: &MatrixOptions,
    i: usize,
    k: usize,
    ov: Option<&CouplingOverride>,
) -> Result<RadiationModel, RadiationError> {
    let mut opts = if i == k { options.diagonal.clone() } else { options.off_diagonal.clone() };
    let mut cd = data.coupling(i, k);
    if let Some(o) = ov {
        if o.fixed_order.is_some() {
            opts.fixed_order = o.fixed_order;
        }
        if !o.drop_indices.is_empty() {
            cd = cd.without_indices(&o.drop_indices)?;
        }
        if let Some((lo, hi)) = o.omega_range {
            cd = cd.in_range(lo, hi)?;
        }
    }
    match data.a_inf(i, k) {
        Some(a) if !options.estimate_a_inf => identify(&cd, a, &opts),
        _ => identify_estimating_a_inf(&cd, &opts),
    }
}

/// Which states of the assembled system belong to coupling `(i, k)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub struct StateBlock {
    /// Row (force) DOF.
    pub i: usize,
    /// Column (motion) DOF.
    pub k: usize,
    /// Index of the first state.
    pub offset: usize,
    /// Number of states.
    pub n_states: usize,
}

/// The assembled MIMO system `ẋ = A x + B v`, `μ = C x`: `v` the 6N velocities, `μ` the 6N
/// memory forces `μᵢ = Σₖ ∫ Kᵢₖ(t − τ) vₖ(τ) dτ` (the radiation force is `−μ`, plus `−A∞ v̇`).
///
/// `A` is block diagonal with one block per coupling. **States are grouped by motion DOF k**
/// (all couplings `(·, k)` driven by `vₖ` are contiguous, in increasing `i`), the layout of
/// HydroDyn's `.ss` files, whose line 4 is [`states_per_dof`](Self::states_per_dof).
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct MimoStateSpace {
    /// The system, `n_inputs = n_outputs = n_dofs`.
    pub system: StateSpace,
    /// The per-coupling blocks, in state order.
    pub blocks: Vec<StateBlock>,
    /// Number of states driven by each motion DOF.
    pub states_per_dof: Vec<usize>,
}

impl MimoStateSpace {
    /// The largest stable steps of forward Euler, RK4 and HydroDyn's ABM4 on the assembled
    /// system, from the eigenvalues of its state matrix (see [`crate::stepping`]). The state
    /// matrix is block diagonal, so these are the limits of the couplings' poles together.
    ///
    /// # Errors
    ///
    /// As [`StateSpace::step_limits`].
    pub fn step_limits(&self) -> Result<StepLimits, StepLimitsError> {
        self.system.step_limits()
    }
}

/// Minimum eigenvalue of the Hermitian part of `K̂(jω)` over a frequency grid.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct MimoPassivity {
    /// Frequencies, rad/s.
    pub omega: Vec<f64>,
    /// `λ_min((K̂(jω) + K̂(jω)ᴴ)/2)` at each frequency.
    pub min_eigenvalue: Vec<f64>,
    /// Frequency of the smallest value, rad/s.
    pub omega_at_min: f64,
    /// The smallest value.
    pub min: f64,
    /// Whether the Hermitian part is positive semi-definite on the whole grid.
    pub passive_on_grid: bool,
}

impl MatrixModel {
    /// The model of coupling `(i, k)`, if identified.
    pub fn model(&self, i: usize, k: usize) -> Option<&RadiationModel> {
        self.couplings.iter().find(|c| c.i == i && c.k == k).map(|c| &c.model)
    }

    /// `K̂(jω)` as an `n_dofs × n_dofs` row-major matrix (zero where no model).
    pub fn kernel_matrix(&self, omega: f64) -> Vec<Complex64> {
        let n = self.n_dofs;
        let mut k = vec![Complex64::new(0.0, 0.0); n * n];
        for c in &self.couplings {
            k[c.i * n + c.k] = c.model.kernel.eval_jw(omega);
        }
        k
    }

    /// Assembles the MIMO realisation of all identified couplings (see [`MimoStateSpace`]).
    pub fn to_state_space(&self) -> MimoStateSpace {
        let n = self.n_dofs;
        let mut order: Vec<&CouplingModel> = self.couplings.iter().collect();
        order.sort_by_key(|c| (c.k, c.i));
        let parts: Vec<(StateSpace, usize, usize)> =
            order.iter().map(|c| (c.model.to_state_space(), c.i, c.k)).collect();
        let n_states: usize = parts.iter().map(|p| p.0.n_states).sum();
        let mut a = vec![0.0; n_states * n_states];
        let mut b = vec![0.0; n_states * n];
        let mut c = vec![0.0; n * n_states];
        let mut blocks = Vec::with_capacity(parts.len());
        let mut states_per_dof = vec![0; n];
        let mut off = 0;
        for (ss, i, k) in &parts {
            let m = ss.n_states;
            for r in 0..m {
                for s in 0..m {
                    a[(off + r) * n_states + off + s] = ss.a[r * m + s];
                }
                b[(off + r) * n + k] = ss.b[r];
                c[i * n_states + off + r] = ss.c[r];
            }
            blocks.push(StateBlock { i: *i, k: *k, offset: off, n_states: m });
            states_per_dof[*k] += m;
            off += m;
        }
        MimoStateSpace {
            system: StateSpace {
                n_states,
                n_inputs: n,
                n_outputs: n,
                a,
                b,
                c,
                d: vec![0.0; n * n],
                realization: Realization::Assembled,
            },
            blocks,
            states_per_dof,
        }
    }

    /// MIMO passivity on the grid `omega` (rad/s): the minimum eigenvalue of the Hermitian part
    /// of `K̂(jω)`, computed from the real symmetric embedding `[[X, −Y], [Y, X]]` of `X + jY`
    /// (same eigenvalues, each twice) with faer's self-adjoint eigensolver.
    ///
    /// # Errors
    ///
    /// [`RadiationError::EmptyGrid`] for an empty grid, [`RadiationError::Eigensolver`] if the
    /// eigensolver fails.
    pub fn mimo_passivity(&self, omega: &[f64]) -> Result<MimoPassivity, RadiationError> {
        if omega.is_empty() {
            return Err(RadiationError::EmptyGrid);
        }
        let n = self.n_dofs;
        let mut min_eigenvalue = Vec::with_capacity(omega.len());
        for &w in omega {
            let k = self.kernel_matrix(w);
            let herm: Vec<Complex64> =
                (0..n * n).map(|rs| 0.5 * (k[rs] + k[(rs % n) * n + rs / n].conj())).collect();
            // faer's only failure is `EvdError::NoConvergence`.
            let ev =
                hermitian_eigenvalues(&herm, n).ok_or(RadiationError::Eigensolver { omega: w })?;
            min_eigenvalue.push(ev.iter().copied().fold(f64::INFINITY, f64::min));
        }
        let (idx, min) = min_eigenvalue
            .iter()
            .copied()
            .enumerate()
            .fold((0, f64::INFINITY), |acc, (i, v)| if v < acc.1 { (i, v) } else { acc });
        Ok(MimoPassivity {
            omega: omega.to_vec(),
            omega_at_min: omega[idx],
            min,
            passive_on_grid: min >= 0.0,
            min_eigenvalue,
        })
    }

    /// Time-domain comparison of every identified coupling on the times `t` (s): `K(t)` from the
    /// damping data (over the frequency range the coupling used, continued by the coupling's own
    /// model, [`Tail::Model`]) against the model's impulse response.
    pub fn impulse_comparisons(
        &self,
        data: &MatrixData,
        t: &[f64],
    ) -> Vec<(usize, usize, ImpulseComparison)> {
        self.couplings
            .iter()
            .map(|c| {
                let cd = data.coupling(c.i, c.k);
                let (lo, hi) = c.model.omega_range;
                let cd = cd.in_range(lo, hi).unwrap_or(cd);
                (c.i, c.k, compare_impulse(&cd, &c.model, t, Tail::Model(&c.model.kernel)))
            })
            .collect()
    }
}
