//! CSV of the data and the model's reconstruction of one coupling, for plotting elsewhere.
//!
//! Columns, one row per frequency, ascending:
//!
//! | column | meaning | units |
//! |---|---|---|
//! | `omega` | frequency | rad/s |
//! | `A`, `A_hat` | added mass: data, reconstruction Â(ω) = A∞ + Im K̂(jω)/ω | kg, kg·m, kg·m² |
//! | `B`, `B_hat` | damping: data, reconstruction B̂(ω) = Re K̂(jω) | kg/s, kg·m/s, kg·m²/s |
//! | `absK`, `argK` | \|K(jω)\| and arg K(jω) of the data, K = B + jω(A − A∞) | as B; rad in (−π, π] |
//! | `absK_hat`, `argK_hat` | the same for the model K̂(jω) | as B; rad |
//!
//! Rows where the data are missing (outside the data's range, when the reconstruction is
//! evaluated on an extended grid) leave `A`, `B`, `absK` and `argK` empty. Numbers are written
//! in Rust's shortest round-trip notation (`0.5`, `1.2e-7`). Comma-separated, `\n` line ends,
//! one header line, no comments.

use std::fmt::Write as _;
use std::path::Path;

use crate::error::WriteError;
use crate::output::write_atomic;

#[cfg(test)]
mod tests;

/// The header line (without the line end).
pub const HEADER: &str = "omega,A,A_hat,B,B_hat,absK,argK,absK_hat,argK_hat";

/// Data and reconstruction of one coupling on one frequency grid (all vectors of equal length).
#[derive(Debug, Clone, PartialEq)]
pub struct CouplingReconstruction {
    /// Frequencies, rad/s, strictly ascending, finite and positive.
    pub omega: Vec<f64>,
    /// Added-mass data A(ω); NaN where there are no data.
    pub added_mass: Vec<f64>,
    /// Damping data B(ω); NaN where there are no data.
    pub damping: Vec<f64>,
    /// Reconstructed added mass Â(ω).
    pub added_mass_hat: Vec<f64>,
    /// Reconstructed damping B̂(ω).
    pub damping_hat: Vec<f64>,
    /// A∞ used by the model (to form K of the data and K̂ from Â).
    pub a_inf: f64,
}

/// `|z|` and `arg z` of z = re + j·im.
fn polar(re: f64, im: f64) -> (f64, f64) {
    (re.hypot(im), im.atan2(re))
}

/// The CSV text.
///
/// # Errors
/// [`WriteErrorKind::Invalid`](crate::WriteErrorKind::Invalid) for vectors of different lengths or a frequency grid that is not
/// ascending, finite and positive; [`WriteErrorKind::NonFinite`](crate::WriteErrorKind::NonFinite) for a non-finite
/// reconstruction, A∞ or data value (NaN marks missing data; ±∞ is an error).
pub fn to_csv_string(r: &CouplingReconstruction) -> Result<String, WriteError> {
    let n = r.omega.len();
    for (name, v) in [
        ("added_mass", &r.added_mass),
        ("damping", &r.damping),
        ("added_mass_hat", &r.added_mass_hat),
        ("damping_hat", &r.damping_hat),
    ] {
        if v.len() != n {
            return Err(WriteError::invalid(
                name,
                format!("{} values for {n} frequencies", v.len()),
            ));
        }
    }
    if let Some(f) = (0..n).find(|&f| !(r.omega[f].is_finite() && r.omega[f] > 0.0)) {
        return Err(WriteError::invalid(
            "omega",
            format!("entry {} is {}, expected a finite positive frequency", f + 1, r.omega[f]),
        ));
    }
    if let Some(f) = (1..n).find(|&f| r.omega[f] <= r.omega[f - 1]) {
        return Err(WriteError::invalid(
            "omega",
            format!("not ascending at entry {} ({} after {})", f + 1, r.omega[f], r.omega[f - 1]),
        ));
    }
    let non_finite = |what: &str, f: usize, v: f64| {
        WriteError::non_finite(format!("{what} at omega = {} rad/s", r.omega[f]), v)
    };
    if !r.a_inf.is_finite() {
        return Err(WriteError::non_finite("a_inf", r.a_inf));
    }
    let mut out = String::with_capacity(64 * (n + 1));
    out.push_str(HEADER);
    out.push('\n');
    for f in 0..n {
        let w = r.omega[f];
        let (a, b, ah, bh) = (r.added_mass[f], r.damping[f], r.added_mass_hat[f], r.damping_hat[f]);
        for (what, v) in [("added_mass_hat", ah), ("damping_hat", bh)] {
            if !v.is_finite() {
                return Err(non_finite(what, f, v));
            }
        }
        for (what, v) in [("added_mass", a), ("damping", b)] {
            if v.is_infinite() {
                return Err(non_finite(what, f, v));
            }
        }
        let (abs_kh, arg_kh) = polar(bh, w * (ah - r.a_inf));
        let _ = write!(out, "{w:?},");
        if a.is_nan() || b.is_nan() {
            // No data here: K of the data is undefined too.
            let cell = |v: f64| if v.is_nan() { String::new() } else { format!("{v:?}") };
            let _ = write!(out, "{},{ah:?},{},{bh:?},,", cell(a), cell(b));
        } else {
            let (abs_k, arg_k) = polar(b, w * (a - r.a_inf));
            let _ = write!(out, "{a:?},{ah:?},{b:?},{bh:?},{abs_k:?},{arg_k:?}");
        }
        let _ = writeln!(out, ",{abs_kh:?},{arg_kh:?}");
    }
    Ok(out)
}

/// Writes the CSV atomically (temporary file in the same directory, then rename).
///
/// # Errors
/// As [`to_csv_string`] (nothing is written then), or [`WriteErrorKind::Io`](crate::WriteErrorKind::Io).
pub fn write_csv(path: &Path, r: &CouplingReconstruction) -> Result<(), WriteError> {
    let text = to_csv_string(r).map_err(|e| e.with_path(path))?;
    write_atomic(path, text.as_bytes())
}
