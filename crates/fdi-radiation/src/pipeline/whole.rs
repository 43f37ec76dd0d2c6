//! The whole-matrix passivity step of [`run`](super::run): test, data level, enforcement, notes.

use super::{Note, PlanError};
use crate::mimo::{self, CouplingSamples, DATA_TOLERANCE, WholeMatrix};
use crate::{MatrixData, MatrixModel, PassivityMode};

/// The factor on the data's (negative) level that enforcement limited by the data aims at.
const DATA_SLACK: f64 = 1.05;

/// The DOF scales of the relative eigenvalues: the peak of each diagonal damping over the data
/// (1 where a diagonal has none).
pub(super) fn dof_scales(data: &MatrixData) -> Vec<f64> {
    (0..data.n_dofs())
        .map(|d| {
            let peak = data.damping(d, d).iter().copied().fold(0.0, f64::max);
            if peak > 0.0 && peak.is_finite() { peak } else { 1.0 }
        })
        .collect()
}

/// What [`run`] found, and the passive matrix it made when it made one.
pub(super) struct Outcome {
    /// The whole-matrix result; `None` when not tested.
    pub(super) whole: Option<WholeMatrix>,
    /// The enforced models, replacing the identification's; `None` when nothing was changed.
    pub(super) enforced: Option<MatrixModel>,
}

/// The whole-matrix step of one identification: what it tests, and how.
pub(super) struct Step<'a> {
    pub(super) data: &'a MatrixData,
    /// The identified models.
    pub(super) matrix: &'a MatrixModel,
    /// The kept samples of each coupling, sorted by `(i, k)`.
    pub(super) samples: &'a [CouplingSamples<'a>],
    pub(super) mode: PassivityMode,
    /// The R² threshold of the plan: enforcement may not take a coupling below it.
    pub(super) threshold: f64,
    /// Whether the groups of coupled DOFs are tested in parallel.
    pub(super) parallel: bool,
}

impl Step<'_> {
    /// Tests the matrix as a whole and, with [`PassivityMode::Enforce`], makes it passive (only
    /// then is [`Outcome::enforced`] given); pushes the notes. `beside` runs on the worker
    /// threads during the test when it is parallel (work that does not depend on it;
    /// [`mimo::test_beside`]), else before or after it.
    pub(super) fn run<R: Send>(
        &self,
        notes: &mut Vec<Note>,
        beside: impl FnOnce() -> R + Send,
    ) -> (Result<Outcome, PlanError>, R) {
        if self.mode == PassivityMode::Ignore {
            return (Ok(Outcome { whole: None, enforced: None }), beside());
        }
        let scale = dof_scales(self.data);
        let (before, side) = mimo::test_beside(self.matrix, &scale, self.parallel, beside);
        let outcome = before.map_err(PlanError::from).and_then(|before| match before {
            Some(before) => self.after_test(notes, scale, before),
            None => Ok(Outcome { whole: None, enforced: None }),
        });
        (outcome, side)
    }

    /// [`Self::run`] once the matrix is tested: the data level, enforcement and the notes.
    fn after_test(
        &self,
        notes: &mut Vec<Note>,
        scale: Vec<f64>,
        before: mimo::MimoTest,
    ) -> Result<Outcome, PlanError> {
        let Step { data, matrix, samples, mode, threshold, parallel } = *self;
        let n_freqs = data.n_freqs();
        let kept: Vec<((usize, usize), Vec<bool>)> = samples
            .iter()
            .map(|j| {
                let mut mask = vec![false; n_freqs];
                for &f in j.kept {
                    mask[f] = true;
                }
                ((j.i, j.k), mask)
            })
            .collect();
        let usable = |i: usize, k: usize, f: usize| {
            kept.binary_search_by_key(&(i, k), |e| e.0).is_ok_and(|p| kept[p].1[f])
        };
        let level = mimo::data_level(data, matrix, &scale, &usable);
        let data_limited = level.is_some_and(|l| l.min < -DATA_TOLERANCE);
        if let Some(l) = level.filter(|_| data_limited) {
            notes.push(Note::DataNotPassive { level: l });
        }
        // The data's minimum is over their samples; the model's lies between them too, so the
        // data-limited target allows 5 % more.
        let target = if data_limited { level.map_or(0.0, |l| DATA_SLACK * l.min) } else { 0.0 };
        let mut enforced = None;
        let mut whole = WholeMatrix {
            scale,
            before,
            data: level,
            target,
            enforcement: None,
            after: None,
            rejected: None,
        };
        if mode == PassivityMode::Enforce && !whole.before.passive {
            let states: usize = matrix.couplings.iter().map(|c| c.model.order).sum();
            let needed = whole.before.worst().is_some_and(|(_, v)| v < target - mimo::NEGATIVE);
            if needed && states > mimo::MAX_ENFORCE_STATES {
                notes.push(Note::MatrixNotPassive {
                    bands: whole.before.bands.clone(),
                    enforced: false,
                    data_limited: false,
                    rejected: None,
                    too_large: Some(states),
                });
                return Ok(Outcome { whole: Some(whole), enforced: None });
            }
            if needed {
                let mut candidate = matrix.clone();
                let e = mimo::enforce_in(
                    &mut candidate,
                    data,
                    samples,
                    &whole.scale,
                    target,
                    parallel,
                )?;
                let rejected = e
                    .changes
                    .iter()
                    .map(|c| ((c.i, c.k), c.r2_a.0.min(c.r2_b.0), c.r2_a.1.min(c.r2_b.1)))
                    .filter(|&(_, b, a)| a < b.min(threshold) - mimo::MAX_LOSS)
                    .min_by(|x, y| x.2.total_cmp(&y.2));
                if rejected.is_some() {
                    whole.rejected = rejected;
                    whole.enforcement = Some(e);
                    notes.push(Note::MatrixNotPassive {
                        bands: whole.before.bands.clone(),
                        enforced: true,
                        data_limited: false,
                        rejected,
                        too_large: None,
                    });
                    return Ok(Outcome { whole: Some(whole), enforced: None });
                }
                let after = mimo::test_in(&candidate, &whole.scale, parallel)?;
                enforced = Some(candidate);
                let largest_loss = e
                    .changes
                    .iter()
                    .map(|c| ((c.i, c.k), c.r2_a.0.min(c.r2_b.0), c.r2_a.1.min(c.r2_b.1)))
                    .max_by(|a, b| (a.1 - a.2).total_cmp(&(b.1 - b.2)));
                if e.success {
                    notes.push(Note::MatrixEnforced {
                        worst_before: whole.before.worst().map_or(0.0, |w| w.1),
                        target,
                        largest_loss,
                    });
                }
                whole.enforcement = Some(e);
                whole.after = after;
            }
        }
        if !whole.test().passive {
            notes.push(Note::MatrixNotPassive {
                bands: whole.test().bands.clone(),
                enforced: whole.enforcement.is_some(),
                data_limited: target < 0.0 && whole.acceptable(),
                rejected: None,
                too_large: None,
            });
        }
        Ok(Outcome { whole: Some(whole), enforced })
    }
}
