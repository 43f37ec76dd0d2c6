//! Writer of an MSS-compatible MATLAB `.mat` file (level 5, "MATLAB 5.0 MAT-file") holding a
//! `vesselABC`-like struct, for the Simulink templates of the MSS toolbox, with the pure-Rust
//! crate `matrw`.
//!
//! The struct has the fields MSS's radiation state-space models use:
//! - `Ar`, `Br`, `Cr`, `Dr`: `n × n` cell arrays (n = 6 per body); cell `{i, k}` (1-based,
//!   i = force DOF, k = motion DOF) holds the realisation of coupling i-k,
//!   ẋ = Ar{i,k} x + Br{i,k} ν_k, μ_ik = Cr{i,k} x + Dr{i,k} ν_k, with `Ar` `m × m`,
//!   `Br` `m × 1`, `Cr` `1 × m`, `Dr` `1 × 1`;
//! - `MA`: the `n × n` infinite-frequency added mass A∞.
//!
//! Couplings without a model get scalar zeros in all four cells (a state that stays at zero),
//! so every cell is a valid state-space block. The sign is MSS's: μ is the convolution term
//! and the radiation force is −A∞ ν̇ − Σ_k μ_ik (Fossen), so `Cr` is not negated (unlike
//! HydroDyn's `.ss`). Axes are whatever the caller's data use: for the MSS templates convert
//! to MSS's z-down axes first (`crate::convention`).
//!
//! - `axes`: a string naming the axes ([`crate::convention::Axes::description`]);
//! - `source`: a string naming fdi and the input the model was fitted to.
//!
//! [`MssRadiation::from_model`] builds it from a model file and its database in MSS's z-down
//! axes. `MRB`, `G` and `Minv` (the rigid-body mass, the restoring and the inverse of the
//! total mass of `vessel2ss.m`) are not written: no reader of fdi keeps mass or restoring data,
//! so `vesselABC.MRB`, `.G` and `.Minv` must come from the user's `vessel` structure.
//!
//! `matrw` writes only to a path and does not report write failures, so [`to_mat_bytes`]
//! writes to a temporary file, reads it back and compares every number with what was meant, and
//! returns the bytes checked, for the one output path of the run
//! ([`OutputSet`](crate::output::OutputSet)); [`write_mat`] writes them atomically.

use std::path::Path;

use matrw::{CellArray, MatFile, MatVariable, MatlabType, NumericArray, matvar};

use crate::database::HydroDatabase;
use crate::error::{WriteError, WriteErrorKind};
use crate::model::ModelFile;

#[cfg(test)]
mod tests;

/// The state-space realisation of one coupling, for the `.mat` cells.
#[derive(Debug, Clone, PartialEq)]
pub struct CouplingRealisation {
    /// Force DOF, 0-based.
    pub i: usize,
    /// Motion DOF, 0-based.
    pub k: usize,
    /// `m × m` state matrix (rows).
    pub a: Vec<Vec<f64>>,
    /// Input vector (length m).
    pub b: Vec<f64>,
    /// Output vector (length m).
    pub c: Vec<f64>,
    /// Direct term (0 for fdi's strictly proper kernels).
    pub d: f64,
}

/// What goes into the `vesselABC`-like struct.
#[derive(Debug, Clone, PartialEq)]
pub struct MssRadiation {
    /// Number of DOFs (the cells are `n_dofs × n_dofs`).
    pub n_dofs: usize,
    /// Infinite-frequency added mass A∞, `n_dofs × n_dofs` rows, SI.
    pub ma: Vec<Vec<f64>>,
    /// The couplings with a model; at most one per `(i, k)`.
    pub couplings: Vec<CouplingRealisation>,
    /// The axes of the numbers, written as the string field `axes`.
    pub axes: String,
    /// Provenance, written as the string field `source`.
    pub source: String,
}

impl MssRadiation {
    /// The realisations of `model` (fitted to `db`) and its A∞, in MSS's z-down axes: coupling
    /// `i-k` is the block of `model.state_space` of that coupling, its `Cr` and `MA(i, k)`
    /// multiplied by `t_i t_k` ([`convention::signs_to_z_down`](crate::convention::signs_to_z_down)).
    /// `MA` is [`ModelFile::a_inf_matrix`], 0 where no A∞ is known.
    ///
    /// # Errors
    /// [`WriteErrorKind::Invalid`] when the axes of `db` cannot be told (fdi's CSV layout), the
    /// model has no state space or other DOFs than `db`, or a block of the state space is not
    /// one coupling's.
    pub fn from_model(db: &HydroDatabase, model: &ModelFile) -> Result<Self, WriteError> {
        let n = db.n_dofs();
        if model.dofs.len() != n {
            return Err(WriteError::invalid(
                "model",
                format!("{} DOFs, the data have {n}", model.dofs.len()),
            ));
        }
        let t = crate::convention::signs_to_z_down(db).ok_or_else(|| {
            WriteError::invalid(
                "axes",
                format!(
                    "the axes of these {} data are not recorded, so they cannot be turned into MSS's z-down axes",
                    db.source.format.name()
                ),
            )
        })?;
        let ss = model
            .state_space
            .as_ref()
            .ok_or_else(|| WriteError::invalid("model", "no state space"))?;
        let mut couplings = Vec::new();
        for blk in ss.states_per_coupling.iter().filter(|b| b.n_states > 0) {
            let name = format!("state block of coupling {}-{}", blk.i, blk.k);
            let (i, k, r) =
                (blk.i.wrapping_sub(1), blk.k.wrapping_sub(1), blk.start..blk.start + blk.n_states);
            let fits = i < n
                && k < n
                && r.end <= ss.n_states
                && ss.a.len() == ss.n_states
                && ss.b.len() == ss.n_states
                && ss.c.len() == n;
            // Only column k of B and row i of C may touch the block's states.
            let own = fits
                && r.clone()
                    .all(|s| ss.b[s].iter().enumerate().all(|(col, &v)| col == k || v == 0.0))
                && ss
                    .c
                    .iter()
                    .enumerate()
                    .all(|(row, c)| row == i || r.clone().all(|s| c.get(s) == Some(&0.0)));
            if !own {
                return Err(WriteError::invalid(name, "not the states of one coupling"));
            }
            let sign = t[i] * t[k];
            couplings.push(CouplingRealisation {
                i,
                k,
                a: r.clone().map(|row| ss.a[row][r.clone()].to_vec()).collect(),
                b: r.clone().map(|row| ss.b[row][k]).collect(),
                // `+ 0.0` turns a −0 into +0: the bytes do not depend on the axes fitted in.
                c: r.clone().map(|s| sign * ss.c[i][s] + 0.0).collect(),
                d: 0.0,
            });
        }
        let a_inf = model.a_inf_matrix(db.a_inf.as_ref());
        let ma = (0..n)
            .map(|i| (0..n).map(|k| t[i] * t[k] * a_inf[i * n + k].unwrap_or(0.0) + 0.0).collect())
            .collect();
        Ok(MssRadiation {
            n_dofs: n,
            ma,
            couplings,
            axes: crate::convention::Axes::ZDown.description().to_string(),
            source: format!(
                "fdi {} model of {} ({})",
                model.fdi_version, model.source.file, model.source.format
            ),
        })
    }

    /// Checks shapes, indices and finiteness.
    ///
    /// # Errors
    /// [`WriteErrorKind::Invalid`] or [`WriteErrorKind::NonFinite`] naming the coupling.
    pub fn validate(&self) -> Result<(), WriteError> {
        let n = self.n_dofs;
        if n == 0 {
            return Err(WriteError::invalid("number of DOFs", "0"));
        }
        if self.ma.len() != n || self.ma.iter().any(|r| r.len() != n) {
            return Err(WriteError::invalid("MA", format!("expected {n} × {n}")));
        }
        check_finite("MA", self.ma.iter().flatten().copied())?;
        let mut seen = vec![false; n * n];
        for c in &self.couplings {
            let name = format!("coupling {}-{}", c.i + 1, c.k + 1);
            if c.i >= n || c.k >= n {
                return Err(WriteError::invalid(name, format!("DOF outside 1..={n}")));
            }
            if std::mem::replace(&mut seen[c.i * n + c.k], true) {
                return Err(WriteError::invalid(name, "given twice"));
            }
            let m = c.a.len();
            if m == 0 || c.a.iter().any(|r| r.len() != m) || c.b.len() != m || c.c.len() != m {
                return Err(WriteError::invalid(
                    name,
                    format!(
                        "expected A m × m, B and C of length m with m ≥ 1; found A with {m} rows, B {}, C {}",
                        c.b.len(),
                        c.c.len()
                    ),
                ));
            }
            check_finite(
                &name,
                c.a.iter().flatten().chain(&c.b).chain(&c.c).chain([&c.d]).copied(),
            )?;
        }
        Ok(())
    }
}

fn check_finite(what: &str, values: impl Iterator<Item = f64>) -> Result<(), WriteError> {
    let mut values = values;
    match values.find(|v| !v.is_finite()) {
        Some(v) => Err(WriteError::non_finite(what, v)),
        None => Ok(()),
    }
}

/// A real matrix `rows` × `cols` from row-major values (MAT files are column-major).
fn matrix(rows: usize, cols: usize, row_major: &[f64]) -> Result<MatVariable, WriteError> {
    let col_major: Vec<f64> =
        (0..cols).flat_map(|c| (0..rows).map(move |r| row_major[r * cols + c])).collect();
    NumericArray::new(vec![rows, cols], MatlabType::F64(col_major), None)
        .map(MatVariable::NumericArray)
        .map_err(|e| WriteError::serialize("matrix", format!("{e:?}")))
}

/// A real matrix as (rows, cols, row-major values).
type Dense = (usize, usize, Vec<f64>);

/// The four `n × n` cells of the realisations, in MATLAB's column-major cell order.
type Cells = [Vec<Dense>; 4];

/// (rows, cols, row-major values) of Ar, Br, Cr, Dr for every cell `{i, k}`.
fn cells(model: &MssRadiation) -> Cells {
    let n = model.n_dofs;
    let mut out: Cells = std::array::from_fn(|_| vec![(1, 1, vec![0.0]); n * n]);
    for c in &model.couplings {
        let m = c.a.len();
        let idx = c.i + c.k * n; // column-major cell index of {i+1, k+1}
        out[0][idx] = (m, m, c.a.iter().flatten().copied().collect());
        out[1][idx] = (m, 1, c.b.clone());
        out[2][idx] = (1, m, c.c.clone());
        out[3][idx] = (1, 1, vec![c.d]);
    }
    out
}

fn build(model: &MssRadiation) -> Result<MatVariable, WriteError> {
    let n = model.n_dofs;
    let [ar, br, cr, dr] = cells(model).map(|cell| {
        let values: Result<Vec<MatVariable>, WriteError> =
            cell.iter().map(|(r, c, v)| matrix(*r, *c, v)).collect();
        values.and_then(|v| {
            CellArray::new(vec![n, n], v)
                .map(MatVariable::CellArray)
                .map_err(|e| WriteError::serialize("cell array", format!("{e:?}")))
        })
    });
    let ma_values: Vec<f64> = model.ma.iter().flatten().copied().collect();
    let (ar, br, cr, dr, ma) = (ar?, br?, cr?, dr?, matrix(n, n, &ma_values)?);
    let (axes, source) =
        (MatVariable::from(model.axes.as_str()), MatVariable::from(model.source.as_str()));
    Ok(matvar!({ Ar: ar, Br: br, Cr: cr, Dr: dr, MA: ma, axes: axes, source: source }))
}

/// The numbers of a numeric matrix as (rows, cols, row-major values).
fn numbers(v: &MatVariable) -> Option<Dense> {
    let MatVariable::NumericArray(a) = v else { return None };
    let [rows, cols] = a.dim[..] else { return None };
    let col_major: Vec<f64> = a.real_to_vec()?;
    if col_major.len() != rows * cols {
        return None;
    }
    Some((
        rows,
        cols,
        (0..rows)
            .flat_map(|r| (0..cols).map(move |c| (r, c)))
            .map(|(r, c)| col_major[r + c * rows])
            .collect(),
    ))
}

/// Reads the struct `name` of a `.mat` file this module wrote back into its cells and `MA`.
fn read_back(bytes: &[u8], name: &str, n: usize) -> Option<(Cells, Dense)> {
    let file = matrw::load_matfile_from_u8(bytes).ok()?;
    let (_, var) = file.iter().find(|(k, _)| k.as_str() == name)?;
    let MatVariable::Structure(s) = var else { return None };
    let mut cells: Cells = Default::default();
    for (slot, field) in cells.iter_mut().zip(["Ar", "Br", "Cr", "Dr"]) {
        let MatVariable::CellArray(c) = s.get(field)? else { return None };
        if c.dim != [n, n] {
            return None;
        }
        *slot = c.value.iter().map(numbers).collect::<Option<Vec<_>>>()?;
    }
    Some((cells, numbers(s.get("MA")?)?))
}

/// The bytes of a MAT-file holding `model` as the struct variable `name` (e.g. `vesselABC`),
/// checked to read back to exactly these numbers; `dir` is where the temporary file `matrw`
/// needs is made (the target's directory).
///
/// # Errors
/// As [`MssRadiation::validate`]; [`WriteErrorKind::Invalid`] for a name MATLAB does not accept;
/// [`WriteErrorKind::Io`] when the temporary file cannot be written or does not read back.
pub fn to_mat_bytes(dir: &Path, name: &str, model: &MssRadiation) -> Result<Vec<u8>, WriteError> {
    model.validate()?;
    let valid_name = name.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
        && name.len() <= 63
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_');
    if !valid_name {
        return Err(WriteError::invalid("MATLAB variable name", format!("`{name}`")));
    }
    let mut file = MatFile::new();
    file.insert(name, build(model)?);
    let tmp =
        crate::temp::TempFile::new_in(dir, ".mat.tmp").map_err(|e| WriteError::io(dir, &e))?;
    let io = |detail: String| WriteError::new(WriteErrorKind::Io(detail)).with_path(tmp.path());
    let tmp_str = tmp
        .path()
        .to_str()
        .ok_or_else(|| io(format!("temporary path {} is not UTF-8", tmp.path().display())))?;
    matrw::save_matfile_v7(tmp_str, file, false)
        .map_err(|e| io(format!("writing the MAT-file: {e:?}")))?;
    let bytes = std::fs::read(tmp.path()).map_err(|e| WriteError::io(tmp.path(), &e))?;
    let expected =
        (cells(model), (model.n_dofs, model.n_dofs, model.ma.iter().flatten().copied().collect()));
    if read_back(&bytes, name, model.n_dofs).as_ref() != Some(&expected) {
        return Err(io(
            "the MAT-file written does not read back to the model (incomplete write?)".into()
        ));
    }
    Ok(bytes)
}

/// Writes `model` as the struct variable `name` (e.g. `vesselABC`) of a MAT-file, atomically,
/// after checking that the file reads back to exactly these numbers ([`to_mat_bytes`]).
///
/// # Errors
/// As [`to_mat_bytes`], with the path.
pub fn write_mat(path: &Path, name: &str, model: &MssRadiation) -> Result<(), WriteError> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let bytes = to_mat_bytes(dir, name, model).map_err(|e| e.with_path(path))?;
    // The checked bytes go through the one output path (a FIFO or a link is handled there).
    crate::output::write_atomic(path, &bytes)
}
