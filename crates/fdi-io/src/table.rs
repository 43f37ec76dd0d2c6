//! Assembling a [`HydroDatabase`] from long-format rows `(ω, i, k, A, B)` as WAMIT `.1` and
//! the fdi CSV store them: rows in any order, missing pairs = 0, duplicates detected.

use std::collections::BTreeMap;

use crate::database::{Coefficients, Matrix, Warning, WarningCode};
use crate::error::{ReadError, ReadErrorKind};
use crate::text;

/// The frequency a row belongs to.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum Freq {
    /// ω = 0 (A(0)).
    Zero,
    /// A finite positive frequency, rad/s.
    Finite(f64),
    /// ω = ∞ (A∞).
    Infinite,
}

impl Freq {
    /// Sort key: positive `f64` bit patterns order like the numbers (0 < finite < ∞).
    fn key(self) -> u64 {
        match self {
            Freq::Zero => 0,
            Freq::Finite(w) => w.to_bits(),
            Freq::Infinite => f64::INFINITY.to_bits(),
        }
    }
}

/// One stored row.
#[derive(Debug, Clone, Copy)]
struct Row {
    line: usize,
    added_mass: f64,
    damping: f64,
}

/// A repeated `(ω, i, k)`: the earlier line and whether the values agree.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Duplicate {
    /// Line of the first occurrence.
    pub(crate) first_line: usize,
    /// Whether both rows hold the same values (bit for bit).
    pub(crate) identical: bool,
    /// Added mass of the first occurrence.
    pub(crate) first_added_mass: f64,
    /// Damping of the first occurrence.
    pub(crate) first_damping: f64,
}

/// Rows collected so far, keyed by `(ω, i, k)` (0-based `i`, `k`).
#[derive(Debug, Default)]
pub(crate) struct LongTable {
    rows: BTreeMap<(u64, usize, usize), Row>,
    max_dof: usize,
}

/// What [`LongTable::assemble`] produces.
#[derive(Debug)]
pub(crate) struct Assembled {
    pub(crate) omega: Vec<f64>,
    pub(crate) added_mass: Coefficients,
    pub(crate) damping: Coefficients,
    pub(crate) a_inf: Option<Matrix>,
    pub(crate) a_zero: Option<Matrix>,
    pub(crate) has_data: Vec<bool>,
    pub(crate) warnings: Vec<Warning>,
}

impl LongTable {
    /// Adds a row; a repeated key keeps the first row and reports the repetition.
    pub(crate) fn insert(
        &mut self,
        freq: Freq,
        i: usize,
        k: usize,
        line: usize,
        added_mass: f64,
        damping: f64,
    ) -> Option<Duplicate> {
        self.max_dof = self.max_dof.max(i + 1).max(k + 1);
        let row = Row { line, added_mass, damping };
        match self.rows.entry((freq.key(), i, k)) {
            std::collections::btree_map::Entry::Vacant(slot) => {
                slot.insert(row);
                None
            }
            std::collections::btree_map::Entry::Occupied(slot) => {
                let first = *slot.get();
                Some(Duplicate {
                    first_line: first.line,
                    identical: first.added_mass.to_bits() == added_mass.to_bits()
                        && first.damping.to_bits() == damping.to_bits(),
                    first_added_mass: first.added_mass,
                    first_damping: first.damping,
                })
            }
        }
    }

    /// Number of DOFs the rows need (largest index + 1).
    pub(crate) fn max_dof(&self) -> usize {
        self.max_dof
    }

    /// Whether no row was inserted.
    pub(crate) fn is_empty(&self) -> bool {
        self.rows.is_empty()
    }

    /// Builds dense arrays of `n_dofs` DOFs (at least [`LongTable::max_dof`]). Pairs absent at
    /// a frequency are 0; a pair present at some finite frequencies but not others gets a
    /// `missing-rows` warning; `has_data` marks the pairs present at any finite frequency.
    pub(crate) fn assemble(
        &self,
        n_dofs: usize,
        label: impl Fn(usize, usize) -> String,
    ) -> Result<Assembled, ReadError> {
        let n_dofs = n_dofs.max(self.max_dof);
        let zero = Freq::Zero.key();
        let inf = Freq::Infinite.key();
        let mut keys: Vec<u64> =
            self.rows.keys().map(|&(f, _, _)| f).filter(|&f| f != zero && f != inf).collect();
        keys.dedup();
        let n_freqs = keys.len();
        text::check_size(n_dofs, n_freqs)?;
        // A few rows with a huge index would still make the dense arrays large: allow at most
        // 1024 dense values per row read (a file listing only the diagonal of 1000 DOFs needs
        // 1000), or 2²⁰ values whatever the rows.
        let dense = n_dofs * n_dofs * n_freqs.max(1);
        if dense > (1 << 20) && dense / 1024 > self.rows.len() {
            return Err(ReadError::new(ReadErrorKind::Invalid {
                what: "DOF indices".into(),
                detail: format!(
                    "the largest index is {n_dofs} but the file has only {} rows; {n_dofs} × {n_dofs} couplings × {n_freqs} \
                     frequencies would need {dense} values (a corrupt index?)",
                    self.rows.len()
                ),
            }));
        }
        let mut added_mass = Coefficients::zeros(n_dofs, n_freqs);
        let mut damping = Coefficients::zeros(n_dofs, n_freqs);
        let mut has_data = vec![false; n_dofs * n_dofs];
        let mut counts = vec![0usize; n_dofs * n_dofs];
        let mut a_inf: Option<Matrix> = None;
        let mut a_zero: Option<Matrix> = None;
        let mut f_idx = 0;
        let mut current = None;
        for (&(f, i, k), row) in &self.rows {
            if f == zero || f == inf {
                let target = if f == zero { &mut a_zero } else { &mut a_inf };
                target.get_or_insert_with(|| Matrix::zeros(n_dofs)).set(i, k, row.added_mass);
                continue;
            }
            if current != Some(f) {
                if current.is_some() {
                    f_idx += 1;
                }
                current = Some(f);
            }
            added_mass.set(i, k, f_idx, row.added_mass);
            damping.set(i, k, f_idx, row.damping);
            has_data[i * n_dofs + k] = true;
            counts[i * n_dofs + k] += 1;
        }
        let mut warnings = Vec::new();
        let partial: Vec<String> = (0..n_dofs * n_dofs)
            .filter(|&c| has_data[c] && counts[c] < n_freqs)
            .map(|c| format!("{} at {} of {n_freqs}", label(c / n_dofs, c % n_dofs), counts[c]))
            .collect();
        if !partial.is_empty() {
            warnings.push(Warning {
                line: None,
                code: WarningCode::MissingRows,
                message: format!(
                    "couplings present at only some frequencies, set to 0 at the others: {}",
                    partial.join(", ")
                ),
            });
        }
        if n_freqs == 0 {
            warnings.push(Warning {
                line: None,
                code: WarningCode::NoFrequencies,
                message: "the file has no finite positive frequency, only limit values".into(),
            });
        }
        let omega = keys.iter().map(|&b| f64::from_bits(b)).collect();
        Ok(Assembled { omega, added_mass, damping, a_inf, a_zero, has_data, warnings })
    }
}

/// Reports a repeated row: identical values are counted for a `duplicate-row` warning, different
/// The damping to store for a row: at the limits ω = 0 and ω = ∞ it is zero by definition, so a
/// nonzero value there is dropped and the first line that carried one is remembered in `first`
/// (for a warning).
pub(crate) fn row_damping(b: f64, limit: bool, line: usize, first: &mut Option<usize>) -> f64 {
    if !limit {
        return b;
    }
    if b != 0.0 && first.is_none() {
        *first = Some(line);
    }
    0.0
}

/// values are an error at `line` describing the row with `what`.
pub(crate) fn duplicate(
    dup: Duplicate,
    line: usize,
    what: &str,
    added_mass: f64,
    damping: Option<f64>,
    tally: &mut DuplicateTally,
) -> Result<(), ReadError> {
    if dup.identical {
        tally.count += 1;
        tally.first.get_or_insert((line, dup.first_line));
        return Ok(());
    }
    let values = match damping {
        Some(b) => format!(
            "A {} B {} there, A {} B {} here",
            text::show(dup.first_added_mass),
            text::show(dup.first_damping),
            text::show(added_mass),
            text::show(b)
        ),
        None => format!(
            "A {} there, A {} here",
            text::show(dup.first_added_mass),
            text::show(added_mass)
        ),
    };
    Err(ReadError::at(
        line,
        ReadErrorKind::Inconsistent(format!(
            "{what} repeats line {} with different values ({values})",
            dup.first_line
        )),
    ))
}

/// Identical repeated rows seen so far.
#[derive(Debug, Default)]
pub(crate) struct DuplicateTally {
    count: usize,
    first: Option<(usize, usize)>,
}

impl DuplicateTally {
    /// The `duplicate-row` warning, if any row was repeated.
    pub(crate) fn warning(&self) -> Option<Warning> {
        let (line, first) = self.first?;
        Some(Warning {
            line: Some(line),
            code: WarningCode::DuplicateRow,
            message: format!(
                "{} row(s) repeat an earlier row with identical values and were ignored (first: line {line} repeats line {first})",
                self.count
            ),
        })
    }
}
