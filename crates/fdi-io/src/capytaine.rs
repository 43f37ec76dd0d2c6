//! Reader of Capytaine's NetCDF output (`.nc`), NetCDF-3 (classic or 64-bit offset) and
//! NetCDF-4/HDF5, in pure Rust (crate `netcdf-reader`).
//!
//! What Capytaine writes (`capytaine/io/xarray.py`, versions 2.x and 3.0):
//! - `added_mass` and `radiation_damping`, dimensional SI, over a main frequency dimension
//!   (`omega`, or `period`, `freq`, `wavenumber`, `wavelength` when the test matrix used them;
//!   then an `omega` variable along that dimension gives rad/s), `radiating_dof` and
//!   `influenced_dof`. The order of the dimensions is not fixed (2.x writes
//!   `(omega, radiating_dof, influenced_dof)`, 3.0 `(omega, influenced_dof, radiating_dof)`,
//!   other tools permute them), so every array is indexed by dimension *name* here.
//! - DOF labels as character arrays (NetCDF-3) or string variables (NetCDF-4); several bodies
//!   are labelled `"<body>__<dof>"` (double underscore).
//! - ω = 0 and ω = ∞ as ordinary entries of the frequency axis; they become
//!   [`HydroDatabase::a_zero`] and [`HydroDatabase::a_inf`].
//! - NaN (the `_FillValue`) where a solve failed: such frequencies are skipped with a
//!   `nan-skipped` [`Warning`]; a coupling that is NaN at every frequency is kept as "no data"
//!   with a `nan-coupling` warning instead.
//! - Scalars `rho`, `g`, `water_depth` (∞ for deep water) and `forward_speed`.
//!
//! Index convention: in Capytaine a radiation problem moves one `radiating_dof` and records the
//! force on every `influenced_dof` (`RadiationResult.forces` is keyed by the influenced DOF, see
//! `capytaine/bem/problems_and_results.py`). So `added_mass[radiating = k, influenced = i]` is
//! the force on DOF `i` per unit acceleration of DOF `k`: the database's `(i, k)` = (force,
//! motion), as WAMIT's `I, J`. Axes are Capytaine's (z up), unchanged.

use std::collections::HashMap;
use std::path::Path;

use netcdf_reader::{NcFile, NcFormat, NcOpenOptions, NcType, NcVariable};

use crate::database::{Coefficients, Format, HydroDatabase, Matrix, Source, Warning, WarningCode};
use crate::error::{ReadError, ReadErrorKind};

#[cfg(test)]
mod tests;

/// Names a Capytaine dataset may use for its main frequency dimension.
const FREQUENCY_DIMS: [&str; 5] = ["omega", "period", "freq", "wavenumber", "wavelength"];

/// Ratio of decoded bytes to file bytes allowed for NetCDF-4 (compressed chunks can expand);
/// a header declaring more than this is treated as corrupt rather than allocated.
const MAX_EXPANSION: usize = 256;

/// Whether `bytes` start like a NetCDF file (`CDF\x01`, `CDF\x02`, `CDF\x05` or the HDF5
/// signature), for format auto-detection.
pub fn is_netcdf(bytes: &[u8]) -> bool {
    crate::text::is_netcdf(bytes)
}

/// Reads a Capytaine NetCDF file.
///
/// # Errors
/// As [`parse`], with the path attached, or [`ReadErrorKind::Io`] when the file cannot be read.
pub fn read(path: &Path) -> Result<HydroDatabase, ReadError> {
    let bytes = crate::text::read_input(path, crate::text::Limit::Binary)?;
    crate::text::attach_path(path, parse(&bytes))
}

/// Parses the bytes of a Capytaine NetCDF file (NetCDF-3 or NetCDF-4) into a database.
///
/// # Errors
/// - [`ReadErrorKind::Empty`] for no bytes, [`ReadErrorKind::Invalid`] when the bytes are not
///   NetCDF (the format was named, so the content is at fault) or the NetCDF structure is
///   corrupt or truncated;
/// - [`ReadErrorKind::Unsupported`] when the declared dimensions exceed the reader's limits
///   (checked before any data are read or decompressed, so a small file declaring a huge
///   compressed array is rejected without allocating it);
/// - [`ReadErrorKind::Missing`] when `added_mass`, `radiation_damping`, a DOF or frequency
///   dimension, the DOF labels or the `omega` values are absent, or no frequency is left;
/// - [`ReadErrorKind::Invalid`] for non-float data, wrong shapes, negative or NaN frequencies,
///   infinite coefficients;
/// - [`ReadErrorKind::Inconsistent`] for duplicate DOF labels or duplicate frequencies with
///   different values;
/// - [`ReadErrorKind::Unsupported`] when the radiation data vary along another dimension
///   (several water depths, densities, speeds, or wave directions with different values).
pub fn parse(bytes: &[u8]) -> Result<HydroDatabase, ReadError> {
    if bytes.is_empty() {
        return Err(ReadError::new(ReadErrorKind::Empty));
    }
    if !is_netcdf(bytes) {
        return Err(not_netcdf());
    }
    let max_bytes = bytes.len().saturating_mul(MAX_EXPANSION).saturating_add(1 << 20);
    let options = NcOpenOptions { max_read_bytes: max_bytes, ..NcOpenOptions::default() };
    let file =
        NcFile::from_bytes_with_options(bytes, options).map_err(|e| nc_error("NetCDF file", &e))?;
    let limit = if file.as_classic().is_some() { bytes.len() } else { max_bytes };
    Reader { file: &file, limit, warnings: Vec::new() }.run()
}

/// Converts an error of the NetCDF crate.
fn nc_error(what: &str, e: &netcdf_reader::Error) -> ReadError {
    let kind = match e {
        netcdf_reader::Error::InvalidMagic => return not_netcdf(),
        netcdf_reader::Error::UnexpectedEof { .. } => {
            ReadErrorKind::Invalid { what: what.into(), detail: format!("file truncated ({e})") }
        }
        _ => ReadErrorKind::Invalid { what: what.into(), detail: e.to_string() },
    };
    ReadError::new(kind)
}

/// Bytes without a NetCDF signature, read as NetCDF: a data error (the format was named or
/// detected from the extension), not an unrecognised format.
fn not_netcdf() -> ReadError {
    invalid("NetCDF file", "no `CDF` or HDF5 signature (not a NetCDF file)")
}

fn invalid(what: impl Into<String>, detail: impl Into<String>) -> ReadError {
    ReadError::new(ReadErrorKind::Invalid { what: what.into(), detail: detail.into() })
}

fn missing(what: impl Into<String>) -> ReadError {
    ReadError::new(ReadErrorKind::Missing(what.into()))
}

/// One radiation array (`added_mass` or `radiation_damping`) rearranged to
/// `[f][r][i]` = (frequency entry, radiating DOF, influenced DOF).
struct Radiation {
    n_r: usize,
    n_i: usize,
    values: Vec<f64>,
}

impl Radiation {
    fn get(&self, f: usize, r: usize, i: usize) -> f64 {
        self.values[(f * self.n_r + r) * self.n_i + i]
    }
}

/// What the file says about one frequency entry.
#[derive(Clone, Copy, PartialEq, Debug)]
enum Entry {
    Zero,
    Finite(f64),
    Infinite,
}

struct Reader<'a> {
    file: &'a NcFile,
    /// Largest number of decoded bytes a variable may declare.
    limit: usize,
    warnings: Vec<Warning>,
}

impl<'a> Reader<'a> {
    fn variable(&self, name: &str) -> Result<Option<&'a NcVariable>, ReadError> {
        let vars = self.file.variables().map_err(|e| nc_error("NetCDF variables", &e))?;
        Ok(vars.iter().find(|v| v.name() == name))
    }

    /// Checks the declared size of `var` against what the file can hold, before reading it.
    fn check_size(&self, var: &NcVariable) -> Result<usize, ReadError> {
        let elements = var.num_elements().ok().and_then(|n| usize::try_from(n).ok());
        let elem_size = var.dtype().size().unwrap_or(1).max(1);
        match elements.and_then(|n| n.checked_mul(elem_size).map(|b| (n, b))) {
            Some((n, _)) if n > crate::text::MAX_VALUES => {
                Err(ReadError::new(ReadErrorKind::Unsupported(format!(
                    "variable `{}` declares {n} values (shape {:?}), more than the limit of {} values",
                    var.name(),
                    var.shape(),
                    crate::text::MAX_VALUES
                ))))
            }
            Some((n, b)) if b <= self.limit => Ok(n),
            _ => Err(invalid(
                format!("variable `{}`", var.name()),
                format!("declared shape {:?} does not fit in a file of this size", var.shape()),
            )),
        }
    }

    /// Reads a numeric variable as `f64` in C order of its own dimensions.
    fn read_f64(&self, var: &NcVariable) -> Result<Vec<f64>, ReadError> {
        let n = self.check_size(var)?;
        let what = format!("variable `{}`", var.name());
        // Doubles are read as they are (`read_variable_as_f64` would map them into a second
        // array), and the array's own buffer is kept when it is in C order: one copy of the data.
        let arr = match var.dtype() {
            NcType::Double => self.file.read_variable::<f64>(var.name()),
            _ => self.file.read_variable_as_f64(var.name()),
        }
        .map_err(|e| nc_error(&what, &e))?;
        let shape = var.shape();
        if arr.len() != n || arr.shape().iter().map(|&s| s as u64).ne(shape.iter().copied()) {
            return Err(invalid(what, format!("read shape {:?}, declared {shape:?}", arr.shape())));
        }
        if arr.is_standard_layout() {
            let (values, offset) = arr.into_raw_vec_and_offset();
            if offset.unwrap_or(0) == 0 && values.len() == n {
                return Ok(values);
            }
            return Ok(values.into_iter().skip(offset.unwrap_or(0)).take(n).collect());
        }
        Ok(arr.iter().copied().collect())
    }

    /// Reads a float variable (`float` or `double`), rejecting other types.
    fn read_float(&self, var: &NcVariable) -> Result<Vec<f64>, ReadError> {
        match var.dtype() {
            NcType::Float | NcType::Double => self.read_f64(var),
            other => Err(invalid(
                format!("type of variable `{}`", var.name()),
                format!("expected float or double, found {other:?}"),
            )),
        }
    }

    /// Reads the labels of a DOF dimension (char array or string variable).
    fn read_labels(&self, dim: &str, size: usize) -> Result<Vec<String>, ReadError> {
        let var = self
            .variable(dim)?
            .ok_or_else(|| missing(format!("variable `{dim}` (the DOF labels)")))?;
        if !matches!(var.dtype(), NcType::Char | NcType::String) {
            return Err(invalid(
                format!("type of variable `{dim}`"),
                format!("expected char or string labels, found {:?}", var.dtype()),
            ));
        }
        let dims = var.dimensions();
        if dims.first().map(|d| d.name.as_str()) != Some(dim) {
            let names: Vec<&str> = dims.iter().map(|d| d.name.as_str()).collect();
            return Err(invalid(
                format!("variable `{dim}`"),
                format!("expected dimensions ({dim}, ...), found {names:?}"),
            ));
        }
        self.check_size(var)?;
        let what = format!("variable `{dim}`");
        let labels = self.file.read_variable_as_strings(dim).map_err(|e| nc_error(&what, &e))?;
        if labels.len() != size {
            return Err(invalid(what, format!("expected {size} labels, found {}", labels.len())));
        }
        let labels: Vec<String> =
            labels.into_iter().map(|s| s.trim_end_matches(['\0', ' ']).to_string()).collect();
        for (a, label) in labels.iter().enumerate() {
            if label.is_empty() {
                return Err(invalid(what, format!("label {} is empty", a + 1)));
            }
            if labels[..a].contains(label) {
                return Err(ReadError::new(ReadErrorKind::Inconsistent(format!(
                    "DOF label `{label}` appears twice in `{dim}`"
                ))));
            }
        }
        Ok(labels)
    }

    /// A scalar (0-d variable, or one value along its own dimension), if present.
    fn read_scalar(&self, name: &str) -> Result<Option<f64>, ReadError> {
        let Some(var) = self.variable(name)? else { return Ok(None) };
        if matches!(var.dtype(), NcType::Char | NcType::String) {
            return Err(invalid(format!("variable `{name}`"), "expected a number, found text"));
        }
        match self.read_f64(var)?.as_slice() {
            [v] => Ok(Some(*v)),
            values => Err(ReadError::new(ReadErrorKind::Unsupported(format!(
                "`{name}` has {} values; select one case before exporting",
                values.len()
            )))),
        }
    }

    /// Rearranges a radiation variable to `[f][r][i]`, indexing by dimension name. Extra
    /// dimensions must have one entry, except `wave_direction` (radiation does not depend on it
    /// at zero speed), whose entries must then agree.
    fn read_radiation(
        &self,
        var: &NcVariable,
        dims: &[&str; 3],
        sizes: &[usize; 3],
    ) -> Result<Radiation, ReadError> {
        let name = var.name();
        let values = self.read_float(var)?;
        let var_dims: Vec<(&str, usize)> =
            var.dimensions().iter().map(|d| (d.name.as_str(), d.size as usize)).collect();
        let mut strides = vec![0usize; var_dims.len()];
        let mut acc = 1usize;
        for (s, &(_, size)) in strides.iter_mut().zip(&var_dims).rev() {
            *s = acc;
            acc = acc.saturating_mul(size);
        }
        let mut main_stride = [0usize; 3];
        for (a, dim) in dims.iter().enumerate() {
            let pos = var_dims.iter().position(|(n, _)| n == dim).ok_or_else(|| {
                let names: Vec<&str> = var_dims.iter().map(|d| d.0).collect();
                invalid(
                    format!("variable `{name}`"),
                    format!("expected a dimension `{dim}`, found {names:?}"),
                )
            })?;
            if var_dims[pos].1 != sizes[a] {
                return Err(invalid(
                    format!("variable `{name}`"),
                    format!(
                        "dimension `{dim}` has {} entries, expected {}",
                        var_dims[pos].1, sizes[a]
                    ),
                ));
            }
            main_stride[a] = strides[pos];
        }
        // Offsets of every combination of the extra dimensions.
        let mut extra_offsets = vec![0usize];
        for (pos, &(dim, size)) in var_dims.iter().enumerate() {
            if dims.contains(&dim) {
                continue;
            }
            if size > 1 && dim != "wave_direction" {
                return Err(ReadError::new(ReadErrorKind::Unsupported(format!(
                    "`{name}` varies along `{dim}` ({size} values); select one case before exporting"
                ))));
            }
            let stride = strides[pos];
            extra_offsets = extra_offsets
                .iter()
                .flat_map(|&o| (0..size).map(move |j| o + j * stride))
                .collect();
        }
        let [n_f, n_r, n_i] = *sizes;
        if extra_offsets == [0] && main_stride == [n_r * n_i, n_i, 1] {
            // Already `[f][r][i]` (Capytaine 2.x): no rearranged copy.
            return Ok(Radiation { n_r, n_i, values });
        }
        let mut out = Vec::with_capacity(n_f * n_r * n_i);
        for f in 0..n_f {
            for r in 0..n_r {
                for i in 0..n_i {
                    let base = f * main_stride[0] + r * main_stride[1] + i * main_stride[2];
                    let v = values[base + extra_offsets[0]];
                    for &o in &extra_offsets[1..] {
                        let w = values[base + o];
                        if !same_value(w, v) {
                            return Err(ReadError::new(ReadErrorKind::Unsupported(format!(
                                "`{name}` differs between wave directions ({v} and {w}); \
                                 forward-speed radiation per heading is not supported"
                            ))));
                        }
                    }
                    out.push(v);
                }
            }
        }
        Ok(Radiation { n_r, n_i, values: out })
    }

    /// Angular frequencies (rad/s) along the main frequency dimension `dim` of `n` entries.
    fn read_omega(&self, dim: &str, n: usize) -> Result<Vec<f64>, ReadError> {
        let along =
            |var: &NcVariable| var.dimensions().len() == 1 && var.dimensions()[0].name == dim;
        if let Some(var) = self.variable("omega")? {
            if along(var) {
                return self.read_float(var);
            }
            if dim == "omega" {
                let names: Vec<&str> = var.dimensions().iter().map(|d| d.name.as_str()).collect();
                return Err(invalid(
                    "variable `omega`",
                    format!("expected dimensions [\"omega\"], found {names:?}"),
                ));
            }
        }
        // No `omega` variable along the axis: convert the axis' own coordinate.
        let var = self.variable(dim)?.filter(|v| along(v)).ok_or_else(|| {
            missing(format!("variable `omega` or `{dim}` giving the frequencies along `{dim}`"))
        })?;
        let values = self.read_float(var)?;
        if values.len() != n {
            return Err(invalid(
                format!("variable `{dim}`"),
                format!("expected {n} values, found {}", values.len()),
            ));
        }
        let two_pi = 2.0 * std::f64::consts::PI;
        let g = self.read_scalar("g")?.unwrap_or(9.81);
        let depth = self.read_scalar("water_depth")?.filter(|h| h.is_finite());
        // Dispersion relation ω² = g k tanh(k h) (deep water: ω² = g k).
        let from_k = |k: f64| (g * k * depth.map_or(1.0, |h| (k * h).tanh())).sqrt();
        Ok(values
            .into_iter()
            .map(|x| match dim {
                "period" => two_pi / x,
                "freq" => two_pi * x,
                "wavenumber" => from_k(x),
                _ => from_k(two_pi / x),
            })
            .collect())
    }

    /// At forward speed, Capytaine solves the radiation problems at the encounter frequency
    /// ω_e, stored in `encounter_omega(forward_speed, wave_direction, <freq dim>)` while the
    /// main axis stays the wave frequency: the radiation coefficients belong to ω_e.
    fn encounter_omega(&mut self, dim: &str, omega: Vec<f64>) -> Result<Vec<f64>, ReadError> {
        let Some(var) = self.variable("encounter_omega")? else {
            self.warnings.push(Warning {
                line: None,
                code: WarningCode::WaveFrequencyAtSpeed,
                message: "forward speed is not zero but the file has no `encounter_omega`; \
                          the frequencies are taken as given (wave frequencies)"
                    .into(),
            });
            return Ok(omega);
        };
        let dims: Vec<(&str, u64)> =
            var.dimensions().iter().map(|d| (d.name.as_str(), d.size)).collect();
        if let Some(&(other, size)) = dims.iter().find(|&&(d, size)| d != dim && size != 1) {
            return Err(ReadError::new(ReadErrorKind::Unsupported(format!(
                "`encounter_omega` varies along `{other}` ({size} values); select one heading and speed before exporting"
            ))));
        }
        let along = dims.iter().any(|&(d, _)| d == dim);
        let values = self.read_float(var)?;
        if !along || values.len() != omega.len() {
            return Err(invalid(
                "variable `encounter_omega`",
                format!("expected one value per `{dim}` entry, found dimensions {dims:?}"),
            ));
        }
        Ok(values)
    }

    fn run(mut self) -> Result<HydroDatabase, ReadError> {
        let am_var = self
            .variable("added_mass")?
            .ok_or_else(|| missing("variable `added_mass` (no radiation results in this file?)"))?;
        let bd_var = self
            .variable("radiation_damping")?
            .ok_or_else(|| missing("variable `radiation_damping`"))?;
        let dim_size = |name: &str| {
            am_var.dimensions().iter().find(|d| d.name == name).map(|d| d.size as usize)
        };
        let freq_dims: Vec<&str> =
            FREQUENCY_DIMS.iter().copied().filter(|d| dim_size(d).is_some()).collect();
        let freq_dim = match freq_dims.as_slice() {
            [d] => *d,
            [] => {
                let names: Vec<&str> =
                    am_var.dimensions().iter().map(|d| d.name.as_str()).collect();
                return Err(missing(format!(
                    "a frequency dimension (omega, period, freq, wavenumber or wavelength) of `added_mass`, \
                     found {names:?}"
                )));
            }
            several => {
                return Err(invalid(
                    "dimensions of `added_mass`",
                    format!("several frequency dimensions {several:?}"),
                ));
            }
        };
        let n_f = dim_size(freq_dim).unwrap_or(0);
        let n_r = dim_size("radiating_dof")
            .ok_or_else(|| missing("dimension `radiating_dof` of `added_mass`"))?;
        let n_i = dim_size("influenced_dof")
            .ok_or_else(|| missing("dimension `influenced_dof` of `added_mass`"))?;
        if n_f == 0 || n_r == 0 || n_i == 0 {
            return Err(missing(format!(
                "data: `added_mass` has {n_f} frequencies, {n_r} radiating and {n_i} influenced DOFs"
            )));
        }
        // The declared sizes against the reader's limits before any data are read: a small
        // NetCDF-4 can declare millions of frequencies of compressed zeros.
        for n in [n_r, n_i] {
            if n > crate::text::MAX_DOFS {
                return Err(ReadError::new(ReadErrorKind::Unsupported(format!(
                    "`added_mass` declares {n} DOFs, more than the supported maximum {}",
                    crate::text::MAX_DOFS
                ))));
            }
        }
        crate::text::check_size(n_r.max(n_i), n_f)?;
        let dims = ["", "radiating_dof", "influenced_dof"]
            .map(|d| if d.is_empty() { freq_dim } else { d });
        let sizes = [n_f, n_r, n_i];
        let am = self.read_radiation(am_var, &dims, &sizes)?;
        let bd = self.read_radiation(bd_var, &dims, &sizes)?;
        let rad_labels = self.read_labels("radiating_dof", n_r)?;
        let inf_labels = self.read_labels("influenced_dof", n_i)?;
        let mut omega_raw = self.read_omega(freq_dim, n_f)?;
        let at_speed = self.read_scalar("forward_speed")?.is_some_and(|u| u != 0.0);
        if at_speed {
            omega_raw = self.encounter_omega(freq_dim, omega_raw)?;
        }
        self.check_complex()?;

        // DOFs: the force (influenced) DOFs in file order, then radiating-only ones.
        let mut dofs = inf_labels.clone();
        dofs.extend(rad_labels.iter().filter(|l| !inf_labels.contains(l)).cloned());
        let n = dofs.len();
        crate::text::check_size(n, n_f)?;
        let rad_idx: HashMap<&str, usize> =
            rad_labels.iter().enumerate().map(|(a, l)| (l.as_str(), a)).collect();
        // (i, k) -> (r, i_file) for the couplings the file holds.
        let file_idx = |i: usize, k: usize| -> Option<(usize, usize)> {
            let r = *rad_idx.get(dofs[k].as_str())?;
            (i < n_i).then_some((r, i))
        };

        let entries = classify(&omega_raw)?;
        let mut has_data: Vec<bool> =
            (0..n * n).map(|c| file_idx(c / n, c % n).is_some()).collect();
        let finite: Vec<usize> =
            (0..n_f).filter(|&f| matches!(entries[f], Entry::Finite(_))).collect();

        // Infinite coefficients are not a failed solve: reject them.
        for (f, entry) in entries.iter().enumerate() {
            for (arr, what) in [(&am, "added_mass"), (&bd, "radiation_damping")] {
                // B at ω = 0 and ω = ∞ is not used (it vanishes there).
                if what == "radiation_damping" && !matches!(entry, Entry::Finite(_)) {
                    continue;
                }
                for (r, rad) in rad_labels.iter().enumerate() {
                    for (i, inf) in inf_labels.iter().enumerate() {
                        let v = arr.get(f, r, i);
                        if v.is_infinite() {
                            return Err(ReadError::new(ReadErrorKind::NonFinite {
                                what: format!(
                                    "{what} at omega = {} rad/s, force DOF `{inf}`, motion DOF `{rad}`",
                                    omega_raw[f]
                                ),
                                value: v.to_string(),
                            }));
                        }
                    }
                }
            }
        }
        let ok = |f: usize, r: usize, i: usize| {
            am.get(f, r, i).is_finite() && bd.get(f, r, i).is_finite()
        };

        // A coupling NaN at every finite frequency carries no data.
        for i in 0..n {
            for k in 0..n {
                let Some((r, fi)) = file_idx(i, k) else { continue };
                if !finite.iter().any(|&f| ok(f, r, fi)) {
                    has_data[i * n + k] = false;
                    self.warnings.push(Warning {
                        line: None,
                        code: WarningCode::NanCoupling,
                        message: format!(
                            "coupling {}-{} (force `{}`, motion `{}`) is NaN at every frequency; treated as without data",
                            i + 1,
                            k + 1,
                            dofs[i],
                            dofs[k]
                        ),
                    });
                }
            }
        }
        let with_data: Vec<(usize, usize, usize, usize)> = (0..n * n)
            .filter(|&c| has_data[c])
            .filter_map(|c| file_idx(c / n, c % n).map(|(r, fi)| (c / n, c % n, r, fi)))
            .collect();
        if with_data.is_empty() {
            return Err(missing(format!(
                "a coupling with a finite value: `added_mass` or `radiation_damping` is NaN at every one of \
                 the {} finite frequencies",
                finite.len()
            )));
        }

        // Keep the finite frequencies where every coupling with data is a number.
        let mut kept: Vec<(f64, usize)> = Vec::new();
        for &f in &finite {
            let bad = with_data.iter().filter(|&&(_, _, r, fi)| !ok(f, r, fi)).count();
            if bad > 0 {
                self.warnings.push(Warning {
                    line: None,
                    code: WarningCode::NanSkipped,
                    message: format!(
                        "omega = {} rad/s skipped: {bad} of {} couplings are NaN (failed solve)",
                        omega_raw[f],
                        with_data.len()
                    ),
                });
            } else {
                kept.push((omega_raw[f], f));
            }
        }
        kept.sort_by(|a, b| a.0.total_cmp(&b.0));
        let same = |f1: usize, f2: usize, all: bool| {
            with_data.iter().all(|&(_, _, r, fi)| {
                same_value(am.get(f1, r, fi), am.get(f2, r, fi))
                    && (!all || same_value(bd.get(f1, r, fi), bd.get(f2, r, fi)))
            })
        };
        let mut unique: Vec<(f64, usize)> = Vec::with_capacity(kept.len());
        for (w, f) in kept {
            if let Some(&(w0, f0)) = unique.last()
                && w0.total_cmp(&w).is_eq()
            {
                if !same(f0, f, true) {
                    return Err(ReadError::new(ReadErrorKind::Inconsistent(format!(
                        "frequency omega = {w} rad/s appears twice with different coefficients"
                    ))));
                }
                self.warnings.push(Warning {
                    line: None,
                    code: WarningCode::DuplicateFrequency,
                    message: format!(
                        "omega = {w} rad/s appears twice with the same values; kept once"
                    ),
                });
                continue;
            }
            unique.push((w, f));
        }
        if unique.is_empty() {
            return Err(missing(format!(
                "a finite positive frequency with data ({} frequency entries, {} finite, none usable)",
                n_f,
                finite.len()
            )));
        }

        let n_freqs = unique.len();
        let mut added_mass = Coefficients::zeros(n, n_freqs);
        let mut damping = Coefficients::zeros(n, n_freqs);
        for &(i, k, r, fi) in &with_data {
            for (col, &(_, f)) in unique.iter().enumerate() {
                added_mass.set(i, k, col, am.get(f, r, fi));
                damping.set(i, k, col, bd.get(f, r, fi));
            }
        }

        let a_zero =
            self.limit_matrix(&entries, Entry::Zero, &am, &with_data, &same, n, "omega = 0")?;
        let a_inf =
            self.limit_matrix(&entries, Entry::Infinite, &am, &with_data, &same, n, "omega = inf")?;

        let rho = self.scalar_or("rho", 1000.0, WarningCode::MissingRho)?;
        let g = self.scalar_or("g", 9.81, WarningCode::MissingG)?;
        let depth = match self.read_scalar("water_depth")? {
            Some(h) if h.is_infinite() && h > 0.0 => None,
            Some(h) if h.is_finite() && h > 0.0 => Some(h),
            Some(h) => {
                return Err(invalid(
                    "water_depth",
                    format!("expected a positive depth or inf, found {h}"),
                ));
            }
            None => None,
        };
        let forward_speed = match self.read_scalar("forward_speed")? {
            Some(u) if u.is_finite() => u,
            Some(u) => {
                return Err(invalid(
                    "forward_speed",
                    format!("expected a finite speed, found {u}"),
                ));
            }
            None => 0.0,
        };

        let bodies = self.bodies(&dofs)?;
        let mut metadata = vec![
            ("netcdf_format".to_string(), format_name(self.file.format()).to_string()),
            ("frequency_dimension".to_string(), freq_dim.to_string()),
        ];
        if at_speed {
            metadata.push(("frequency".to_string(), "encounter".to_string()));
        }
        for attr in ["capytaine_version", "method", "green_function"] {
            if let Some(s) = self.file.global_attribute(attr).ok().and_then(|a| a.value.as_string())
            {
                metadata.push((attr.to_string(), s));
            }
        }

        Ok(HydroDatabase {
            omega: unique.iter().map(|&(w, _)| w).collect(),
            added_mass,
            damping,
            a_inf,
            a_zero,
            rho,
            g,
            depth,
            forward_speed,
            bodies,
            dof_labels: dofs,
            has_data,
            source: Source { path: None, format: Format::Capytaine, rho_source: None, metadata },
            warnings: self.warnings,
        })
    }

    /// The added mass at a limit entry (ω = 0 or ω = ∞), `None` when absent or NaN.
    #[allow(clippy::too_many_arguments)] // private helper; the arguments are the reader's state
    fn limit_matrix(
        &mut self,
        entries: &[Entry],
        which: Entry,
        am: &Radiation,
        with_data: &[(usize, usize, usize, usize)],
        same: &dyn Fn(usize, usize, bool) -> bool,
        n: usize,
        name: &str,
    ) -> Result<Option<Matrix>, ReadError> {
        let rows: Vec<usize> = (0..entries.len()).filter(|&f| entries[f] == which).collect();
        let Some(&f) = rows.first() else { return Ok(None) };
        if rows[1..].iter().any(|&f2| !same(f, f2, false)) {
            return Err(ReadError::new(ReadErrorKind::Inconsistent(format!(
                "{name} appears {} times with different added mass",
                rows.len()
            ))));
        }
        let bad = with_data.iter().filter(|&&(_, _, r, fi)| am.get(f, r, fi).is_nan()).count();
        if bad > 0 {
            self.warnings.push(Warning {
                line: None,
                code: WarningCode::NanLimit,
                message: format!(
                    "added mass at {name} is NaN in {bad} couplings (failed solve); not used"
                ),
            });
            return Ok(None);
        }
        let mut m = Matrix::zeros(n);
        for &(i, k, r, fi) in with_data {
            m.set(i, k, am.get(f, r, fi));
        }
        Ok(Some(m))
    }

    /// The positive scalar `name`, else `default` with a `missing` warning.
    fn scalar_or(
        &mut self,
        name: &str,
        default: f64,
        missing: WarningCode,
    ) -> Result<f64, ReadError> {
        match self.read_scalar(name)? {
            Some(v) if v.is_finite() && v > 0.0 => Ok(v),
            Some(v) => Err(invalid(name, format!("expected a positive finite value, found {v}"))),
            None => {
                self.warnings.push(Warning {
                    line: None,
                    code: missing,
                    message: format!(
                        "no `{name}` in the file; assumed Capytaine's default {default}"
                    ),
                });
                Ok(default)
            }
        }
    }

    /// Body names: the prefixes of `"<body>__<dof>"` labels, else the `body` (3.0) or
    /// `body_name` (2.x) variable, else `Body 1`.
    fn bodies(&self, dofs: &[String]) -> Result<Vec<String>, ReadError> {
        let prefixes: Vec<&str> =
            dofs.iter().filter_map(|l| l.rsplit_once("__").map(|(b, _)| b)).collect();
        if prefixes.len() == dofs.len() {
            let mut bodies: Vec<String> = Vec::new();
            for b in prefixes {
                if !bodies.iter().any(|x| x == b) {
                    bodies.push(b.to_string());
                }
            }
            return Ok(bodies);
        }
        for name in ["body", "body_name"] {
            let Some(var) = self.variable(name)? else { continue };
            if !matches!(var.dtype(), NcType::Char | NcType::String) || var.dimensions().len() > 1 {
                continue;
            }
            self.check_size(var)?;
            if let Ok(v) = self.file.read_variable_as_strings(name)
                && let [label] = v.as_slice()
                && !label.trim_end_matches('\0').is_empty()
            {
                return Ok(vec![label.trim_end_matches('\0').to_string()]);
            }
        }
        Ok(vec!["Body 1".to_string()])
    }

    /// The `complex` dimension, when present, must be labelled `re`, `im` (it is not needed for
    /// radiation, but a different layout means the file is not what this reader expects).
    fn check_complex(&mut self) -> Result<(), ReadError> {
        let Some(var) = self.variable("complex")? else { return Ok(()) };
        let labels = if matches!(var.dtype(), NcType::Char | NcType::String)
            && var.dimensions().len() <= 2
        {
            self.check_size(var)?;
            self.file.read_variable_as_strings("complex").ok()
        } else {
            None
        };
        let ok = labels.as_deref().is_some_and(|l| l.len() == 2 && l[0] == "re" && l[1] == "im");
        if !ok {
            self.warnings.push(Warning {
                line: None,
                code: WarningCode::ComplexLabels,
                message: format!(
                    "the `complex` coordinate is {:?} {:?}, not the labels `re`, `im` Capytaine writes",
                    var.dtype(),
                    labels
                ),
            });
        }
        Ok(())
    }
}

/// Whether two values read from a file are the same number (NaN equals NaN).
fn same_value(x: f64, y: f64) -> bool {
    x.total_cmp(&y).is_eq() || (x.is_nan() && y.is_nan())
}

/// Classifies each frequency entry; NaN and negative frequencies are errors.
fn classify(omega: &[f64]) -> Result<Vec<Entry>, ReadError> {
    omega
        .iter()
        .enumerate()
        .map(|(f, &w)| {
            if w.is_nan() {
                Err(ReadError::new(ReadErrorKind::NonFinite {
                    what: format!("omega (entry {} of the frequency axis)", f + 1),
                    value: w.to_string(),
                }))
            } else if w < 0.0 {
                Err(invalid("omega", format!("entry {} is negative ({w} rad/s)", f + 1)))
            } else if w == 0.0 {
                Ok(Entry::Zero)
            } else if w.is_infinite() {
                Ok(Entry::Infinite)
            } else {
                Ok(Entry::Finite(w))
            }
        })
        .collect()
}

fn format_name(format: NcFormat) -> &'static str {
    match format {
        NcFormat::Classic => "NetCDF-3 classic",
        NcFormat::Offset64 => "NetCDF-3 64-bit offset",
        NcFormat::Cdf5 => "NetCDF-3 CDF-5",
        NcFormat::Nc4 => "NetCDF-4",
        NcFormat::Nc4Classic => "NetCDF-4 classic model",
    }
}
