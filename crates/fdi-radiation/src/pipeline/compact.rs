//! The compact-realisation step of [`run`](super::run). Three candidates: balanced truncation
//! of the block sum ([`crate::reduce`]), the column realisation (one common set of poles per
//! motion DOF, [`crate::columns`]) and balanced truncation of the column realisation
//! ([`reduce::compact_start`]). Each is kept only when it is smaller, as accurate (each coupling
//! within [`reduce::DEFAULT_TOLERANCE`] of its own model, and at the R² threshold where its own
//! model is), and no less passive than the block sum; the accepted one with the fewest states
//! is used (the earlier in that order on a tie) and [`reduce::Compact::method`] says which.

use super::{Identification, Note};
use crate::columns::{self, Column};
use crate::mimo::{self, MimoTest};
use crate::reduce::{self, Admission, CompactMethod, CompactOptions};
use crate::repair;
use crate::{MatrixData, PassivityMode, RadiationError};

/// How much more negative (relatively) the compact model's smallest eigenvalue may be than the
/// block sum's when the block sum is not passive either.
const PASSIVITY_SLACK: f64 = 0.1;

/// A compact realisation the pipeline kept, with its passivity.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct CompactModel {
    /// The reduction: the system, the states of the block sum, the bound and every coupling's
    /// R² before and after.
    pub reduction: reduce::Compact,
    /// The exact whole-matrix test of the compact system, on the DOFs and scales of the block
    /// sum's ([`Identification::whole_matrix`]); `None` when that has none.
    pub test: Option<MimoTest>,
    /// The columns of the column realisation when the system is one or its balanced truncation
    /// ([`CompactMethod::Columns`], [`CompactMethod::ColumnsBalanced`]); empty otherwise.
    pub columns: Vec<Column>,
    /// The states of each candidate tried: balanced truncation of the block sum, the column
    /// realisation, its balanced truncation (`None`: not found, refused or not smaller).
    pub candidates: [Option<usize>; 3],
}

/// Why a compact realisation was not used.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum CompactRejection {
    /// No smaller order kept every coupling within the tolerance.
    NotSmaller,
    /// Accurate enough, the smaller realisations tried had diagonal `k` (zero-based) not
    /// passive, although its own model is (the last one tried).
    DiagonalNotPassive(usize),
    /// Accurate enough, the smaller realisations tried were less passive as a matrix than the
    /// block sum (more than 10 % lower): the last one's smallest relative eigenvalue, and the
    /// block sum's (0 when passive).
    LessPassive {
        /// The compact system's.
        compact: f64,
        /// The block sum's.
        blocks: f64,
    },
    /// The reduction or its test failed numerically.
    Failed,
}

impl Identification {
    /// What [`reduce::compact`] needs of this identification: the models, the frequency grid
    /// and each coupling's kept samples.
    pub fn fitted(&self) -> reduce::Fitted<'_> {
        let kept =
            self.jobs.iter().map(|j| ((j.i, j.k), j.samples.kept.as_slice())).collect::<Vec<_>>();
        reduce::Fitted::new(&self.matrix, &self.omega, kept)
    }

    /// The compact realisation of these models ([`reduce::compact`]) against `data`, the data
    /// given to [`run`](super::run) (thinned here as `run` thins them).
    ///
    /// # Errors
    ///
    /// As [`reduce::compact`].
    pub fn compaction(
        &self,
        data: &MatrixData,
        options: &CompactOptions,
    ) -> Result<reduce::Compact, RadiationError> {
        self.compaction_accepting(data, options, &|_| Admission::Accepted)
    }

    /// [`Identification::compaction`], every order kept also accepted by `accept`.
    ///
    /// # Errors
    ///
    /// As [`reduce::compact`].
    pub fn compaction_accepting(
        &self,
        data: &MatrixData,
        options: &CompactOptions,
        accept: &dyn Fn(&crate::StateSpace) -> Admission,
    ) -> Result<reduce::Compact, RadiationError> {
        let thinned = data.thinned(super::MAX_FIT_FREQUENCIES);
        reduce::compact(&self.fitted(), thinned.as_ref().unwrap_or(data), options, accept)
    }
}

/// Compacts `id` as the pipeline does; a [`Note`] says what was done or why not.
pub(super) fn run(
    id: &Identification,
    data: &MatrixData,
    passivity: PassivityMode,
    threshold: f64,
    notes: &mut Vec<Note>,
) -> Option<CompactModel> {
    match compact(id, data, passivity, threshold) {
        Ok(model) => {
            let largest_loss = model
                .reduction
                .couplings
                .iter()
                .min_by(|a, b| (a.after() - a.before()).total_cmp(&(b.after() - b.before())))
                .map(|c| ((c.i, c.k), c.before(), c.after()));
            notes.push(Note::Compacted {
                method: model.reduction.method,
                candidates: model.candidates,
                states: model.reduction.states(),
                block_states: model.reduction.full_states,
                bound: model.reduction.bound,
                largest_loss,
                repaired: model.reduction.repaired.clone(),
            });
            Some(model)
        }
        Err(reason) => {
            let block_states = id.matrix.couplings.iter().map(|c| c.model.order).sum();
            notes.push(Note::CompactRejected { block_states, reason });
            None
        }
    }
}

fn compact(
    id: &Identification,
    data: &MatrixData,
    passivity: PassivityMode,
    threshold: f64,
) -> Result<CompactModel, CompactRejection> {
    let options = CompactOptions::new(reduce::DEFAULT_TOLERANCE, Some(threshold));
    // The diagonals that were made passive, and the matrix level the compact model must keep.
    let diagonals: Vec<usize> = if passivity.enforces() {
        id.matrix
            .couplings
            .iter()
            .filter(|c| c.i == c.k)
            .filter(|c| c.model.passivity.as_ref().is_some_and(|p| p.passive))
            .map(|c| c.i)
            .collect()
    } else {
        Vec::new()
    };
    let matrix = id.whole_matrix.as_ref().map(|w| {
        let blocks = w.test().worst().map_or(0.0, |(_, v)| v);
        (w, blocks, blocks - PASSIVITY_SLACK * blocks.abs() - mimo::NEGATIVE)
    });
    // Each diagonal is tested relative to its damping peak, as the matrix is: the Hamiltonian of
    // the test is scaled by 1/ε (ε = 2e-9 relative), and a diagonal in its own units (10⁶ and
    // more) left its eigenvalues scattered.
    let scale = super::whole::dof_scales(data);
    // Why the last order tried was refused (the search tries several).
    let refused = std::cell::Cell::new(None);
    let thinned = data.thinned(super::MAX_FIT_FREQUENCIES);
    let data = thinned.as_ref().unwrap_or(data);
    // The matrix test: whether `sys` is no less passive than the block sum (`None`: refused),
    // and whether it is passive.
    let matrix_check = |sys: &crate::StateSpace| -> Option<bool> {
        let Some((w, blocks, allowed)) = matrix else { return Some(false) };
        match mimo::test_system(sys, &w.test().dofs, &w.scale) {
            Ok(Some(t)) => {
                let compact = t.worst().map_or(0.0, |(_, v)| v);
                if compact < allowed {
                    refused.set(Some(CompactRejection::LessPassive { compact, blocks }));
                    return None;
                }
                Some(t.passive)
            }
            Ok(None) => Some(false),
            Err(_) => {
                refused.set(Some(CompactRejection::Failed));
                None
            }
        }
    };
    let admit = |sys: &crate::StateSpace| -> Admission {
        // The matrix first: a passive matrix has passive diagonals, so they need their own
        // test only when the block sum is not passive as a matrix.
        match matrix_check(sys) {
            None => return Admission::Refused,
            Some(true) => return Admission::Accepted,
            Some(false) => {}
        }
        if diagonals.is_empty() {
            return Admission::Accepted;
        }
        // The diagonals that are not passive are repaired (`crate::repair`); the repaired system
        // is tested as a matrix again.
        let (system, changed) = match repair::diagonals(sys, &diagonals, &scale, data.omega()) {
            Ok(repaired) => repaired,
            Err(k) => {
                refused.set(Some(CompactRejection::DiagonalNotPassive(k)));
                return Admission::Refused;
            }
        };
        if changed.is_empty() {
            return Admission::Accepted;
        }
        if matrix_check(&system).is_none() {
            return Admission::Refused;
        }
        Admission::Repaired { system, diagonals: changed }
    };
    // The search tries some orders more than once (its bisections, and the same truncation of
    // the column realisation from two starts): each system's admission is kept, by a hash of
    // its matrices, with the reason of a refusal.
    let seen: std::cell::RefCell<Vec<(u64, Admission, Option<CompactRejection>)>> =
        std::cell::RefCell::new(Vec::new());
    let accept = |sys: &crate::StateSpace| -> Admission {
        let key = system_hash(sys);
        if let Some((_, admission, why)) = seen.borrow().iter().find(|e| e.0 == key) {
            if why.is_some() {
                refused.set(*why);
            }
            return admission.clone();
        }
        let admission = admit(sys);
        let why = matches!(admission, Admission::Refused).then(|| refused.get()).flatten();
        seen.borrow_mut().push((key, admission.clone(), why));
        admission
    };
    let fitted = id.fitted();
    let balanced =
        reduce::compact(&fitted, data, &options, &accept).map_err(|_| CompactRejection::Failed)?;
    let column = columns::columns(&fitted, data, &options, &accept).ok().flatten();
    let column_balanced = column.as_ref().and_then(|c| {
        let mut out =
            reduce::compact_start(&fitted, data, &options, &accept, &c.compact.system).ok()?;
        out.method = CompactMethod::ColumnsBalanced;
        // The rows repaired in the column realisation it starts from are changed here too.
        out.repaired.extend_from_slice(&c.compact.repaired);
        out.repaired.sort_unstable();
        out.repaired.dedup();
        out.reduced.then_some(out)
    });
    let candidates = [
        balanced.reduced.then(|| balanced.states()),
        column.as_ref().map(|c| c.compact.states()),
        column_balanced.as_ref().map(reduce::Compact::states),
    ];
    let mut best: Option<reduce::Compact> = balanced.reduced.then_some(balanced);
    for candidate in [column.as_ref().map(|c| c.compact.clone()), column_balanced] {
        let Some(candidate) = candidate else { continue };
        if best.as_ref().is_none_or(|b| candidate.states() < b.states()) {
            best = Some(candidate);
        }
    }
    let Some(reduction) = best else {
        return Err(refused.get().unwrap_or(CompactRejection::NotSmaller));
    };
    let columns = match reduction.method {
        CompactMethod::Balanced => Vec::new(),
        _ => column.map(|c| c.columns).unwrap_or_default(),
    };
    let test = match &id.whole_matrix {
        Some(w) => mimo::test_system(&reduction.system, &w.test().dofs, &w.scale)
            .map_err(|_| CompactRejection::Failed)?,
        None => None,
    };
    Ok(CompactModel { reduction, test, columns, candidates })
}

/// A hash of the dimensions and matrices of `sys` (bit patterns): equal systems hash alike.
fn system_hash(sys: &crate::StateSpace) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    (sys.n_states, sys.n_inputs, sys.n_outputs).hash(&mut h);
    for v in sys.a.iter().chain(&sys.b).chain(&sys.c).chain(&sys.d) {
        v.to_bits().hash(&mut h);
    }
    h.finish()
}
