//! The one place where fdi-io's file-side types meet fdi-radiation's: a [`HydroDatabase`] as
//! the radiation crate's [`MatrixData`], and an [`Identification`] as a [`ModelFile`].
//!
//! Both sides store a coupling's samples contiguously, `(i * n + k) * n_freqs + f` with
//! zero-based `(i, k)` = (force, motion), and A∞ row-major `i * n + k`; the conversions rely on
//! that layout, and the tests in `bridge/tests.rs` check it coupling by coupling. The model file
//! is 1-based with descending coefficients (`docs/model-file.md`); the conversion to it is here
//! and nowhere else.

use fdi_radiation::pipeline::{CouplingClass, Identification};
use fdi_radiation::{MatrixData, RadiationError};

use crate::HydroDatabase;
use crate::model::{
    BandFile, CompactCoupling, CompactFile, ConcernEntry, CouplingModel, CouplingStates,
    LeftOutEntry, ModelFile, OrderScanEntry, RemovedSample, SourceInfo, StateSpaceFile,
    StepLimitsFile, WholeMatrixFile,
};

#[cfg(test)]
mod tests;

impl HydroDatabase {
    /// The added mass, damping and (when the file has it) A∞ of every coupling, for
    /// [`fdi_radiation::pipeline::run`]; which couplings the file declares is
    /// [`HydroDatabase::has_data`], passed to the pipeline beside it.
    ///
    /// # Errors
    ///
    /// [`RadiationError`] when the database breaks the rules its readers guarantee (no DOFs,
    /// inconsistent lengths, non-finite values, frequencies not positive and increasing).
    pub fn to_matrix_data(&self) -> Result<MatrixData, RadiationError> {
        MatrixData::new(
            self.n_dofs(),
            self.omega.clone(),
            self.added_mass.values.clone(),
            self.damping.values.clone(),
            self.a_inf.as_ref().map(|m| m.values.clone()),
        )
    }
}

impl ModelFile {
    /// The model file of `identification`: one entry per identified coupling (1-based indices,
    /// descending coefficients, the removed frequencies from its sample set) and the assembled
    /// state space. `options` is the configuration that reproduces the fit; `dofs` the input's
    /// DOF labels. Check the result with [`ModelFile::validate`] before writing it.
    pub fn from_identification(
        fdi_version: &str,
        source: SourceInfo,
        options: serde_json::Value,
        dofs: Vec<String>,
        identification: &Identification,
    ) -> Self {
        let mut file = ModelFile::new(fdi_version, source, options, dofs);
        let omega = &identification.omega;
        for c in &identification.matrix.couplings {
            let m = &c.model;
            let job = identification.job(c.i, c.k);
            let removed = job.map(|j| j.samples.removed.as_slice()).unwrap_or(&[]);
            let assessment = job.and_then(|j| j.assessment.as_ref());
            file.couplings.push(CouplingModel {
                i: c.i + 1,
                k: c.k + 1,
                order: m.order,
                method: m.fit_report.method.name().to_string(),
                ainf: m.a_inf,
                ainf_estimated: m.a_inf_estimated,
                num: m.kernel.num.padded(m.order).iter().rev().copied().collect(),
                den: m.kernel.den.to_descending(),
                poles: m.poles.iter().map(|p| [p.re, p.im]).collect(),
                r2_a: m.r2_a,
                r2_b: m.r2_b,
                stable: m.stable,
                passive: m.passivity.as_ref().map(|p| p.passive),
                dropped: removed.iter().map(|r| omega[r.0]).collect(),
                order_scan: m
                    .order_scan
                    .iter()
                    .map(|e| OrderScanEntry {
                        order: e.order,
                        r2_a: e.r2_a,
                        r2_b: e.r2_b,
                        stable: e.stable,
                        passive: e.passive,
                    })
                    .collect(),
                negative_bands: m
                    .passivity
                    .as_ref()
                    .map(|p| {
                        p.negative_bands
                            .iter()
                            .map(|b| (b.0, b.1.is_finite().then_some(b.1)))
                            .collect()
                    })
                    .unwrap_or_default(),
                rms_rel_error: Some(m.fit_report.rms_rel_error),
                n_points: Some(m.n_freqs),
                removed: removed
                    .iter()
                    .map(|r| RemovedSample { omega: omega[r.0], reason: r.1.to_string() })
                    .collect(),
                verdict: assessment.map(|a| a.verdict.name().to_string()),
                concerns: assessment
                    .map(|a| {
                        a.concerns
                            .iter()
                            .map(|c| ConcernEntry {
                                code: c.code().to_string(),
                                severity: c.severity().name().to_string(),
                                message: c.to_string(),
                            })
                            .collect()
                    })
                    .unwrap_or_default(),
                impulse_error: assessment.map(|a| a.impulse_error).filter(|e| e.is_finite()),
                min_damping_ratio: m
                    .admissibility
                    .checks
                    .iter()
                    .map(|c| c.zeta)
                    .filter(|z| z.is_finite())
                    .reduce(f64::min),
            });
        }
        file.verdict = Some(identification.verdict().name().to_string());
        file.left_out = identification
            .left_out
            .iter()
            .map(|l| {
                let (added_mass, message) = match l.class {
                    CouplingClass::SolverNoise => (None, "solver noise".to_string()),
                    CouplingClass::NoMemory { added_mass } => {
                        (Some(added_mass), "no fluid memory: K = 0, zero states".to_string())
                    }
                    CouplingClass::NonPhysical(band) => (None, format!("not fitted: {band}")),
                };
                LeftOutEntry {
                    i: l.i + 1,
                    k: l.k + 1,
                    class: l.class.code().to_string(),
                    added_mass,
                    message,
                }
            })
            .collect();
        file.state_space = Some(match &identification.compact {
            Some(compact) => {
                let r = &compact.reduction;
                let info = CompactFile {
                    block_states: r.full_states,
                    error_bound: r.bound,
                    refitted: r.refitted,
                    method: r.method.name().to_owned(),
                    repaired_diagonals: r.repaired.iter().map(|k| k + 1).collect(),
                    couplings: r
                        .couplings
                        .iter()
                        .map(|c| CompactCoupling {
                            i: c.i + 1,
                            k: c.k + 1,
                            r2_a: c.r2_a_after,
                            r2_b: c.r2_b_after,
                        })
                        .collect(),
                };
                state_space_file(&r.system, r.system.step_limits().ok(), Vec::new(), Some(info))
            }
            None => {
                let (ss, limits) = &identification.state_space;
                let blocks = ss
                    .blocks
                    .iter()
                    .map(|b| CouplingStates {
                        i: b.i + 1,
                        k: b.k + 1,
                        start: b.offset,
                        n_states: b.n_states,
                    })
                    .collect();
                state_space_file(&ss.system, *limits, blocks, None)
            }
        });
        file.whole_matrix = identification.whole_matrix.as_ref().map(|w| {
            let (of, test) = match identification.compact.as_ref().and_then(|c| c.test.as_ref()) {
                Some(t) => ("compact", t),
                None => ("blocks", w.test()),
            };
            WholeMatrixFile {
                of: of.to_string(),
                passive: test.passive,
                exact: test.exact,
                dofs: test.dofs.iter().map(|d| d + 1).collect(),
                bands: test
                    .bands
                    .iter()
                    .map(|b| BandFile {
                        lo: b.lo,
                        hi: b.hi.is_finite().then_some(b.hi),
                        worst: b.worst,
                        omega_worst: b.omega_worst,
                    })
                    .collect(),
                data_level: w.data.map(|l| [l.min, l.omega]),
                target: w.target,
                enforced: w.after.is_some(),
            }
        });
        file
    }
}

/// The model file's record of the state space `sys`, with its step limits `limits`.
fn state_space_file(
    sys: &fdi_radiation::StateSpace,
    limits: Option<fdi_radiation::stepping::StepLimits>,
    states_per_coupling: Vec<CouplingStates>,
    compact: Option<CompactFile>,
) -> StateSpaceFile {
    let rows = |v: &[f64], r: usize, c: usize| {
        (0..r).map(|i| v[i * c..(i + 1) * c].to_vec()).collect::<Vec<_>>()
    };
    StateSpaceFile {
        a: rows(&sys.a, sys.n_states, sys.n_states),
        b: rows(&sys.b, sys.n_states, sys.n_inputs),
        c: rows(&sys.c, sys.n_outputs, sys.n_states),
        n_states: sys.n_states,
        states_per_coupling,
        step_limits: limits.map(|l| StepLimitsFile {
            forward_euler: l.forward_euler,
            rk4: l.rk4,
            abm4: l.abm4,
            limiting_pole: [l.limiting_pole.re, l.limiting_pole.im],
        }),
        compact,
    }
}
