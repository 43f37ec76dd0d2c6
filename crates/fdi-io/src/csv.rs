//! fdi's plain CSV layout for data from any code (documented in `docs/hydro-db-csv.md`):
//! one row per `(ω, i, k)`, dimensional SI.
//!
//! ```text
//! # rho = 1025
//! # g = 9.81
//! omega,i,k,added_mass,damping
//! inf,3,3,1.7e8,
//! 0,3,3,2.9e8,
//! 0.5,3,3,2.5e8,3.1e6
//! ```
//!
//! - Header `omega,i,k,added_mass,damping` (case-insensitive, spaces and double quotes around
//!   names allowed), then rows in any order. `i` is the force DOF and `k` the motion DOF,
//!   1-based (as WAMIT's `I, J`).
//! - `omega` in rad/s; `inf` gives A∞ and `0` gives A(0): on those rows the damping may be
//!   empty (a value there must be 0, anything else is dropped with a `limit-damping-ignored`
//!   warning).
//! - Absent `(i, k)` pairs are 0 and carry no data; a pair absent at some frequencies only is
//!   0 there, with a `missing-rows` warning. Repeated rows with identical values are a
//!   `duplicate-row` warning, with different values an error.
//! - Blank lines and lines starting with `#` are ignored, except directives `# key = value`
//!   before the header: `rho`, `g`, `depth` (`inf` for infinite), `forward_speed`,
//!   `dof_labels` and `bodies` (comma-separated).

use std::path::Path;

use crate::database::{Format, HydroDatabase, RhoSource, Source, Warning, WarningCode};
use crate::error::{ReadError, ReadErrorKind};
use crate::table::{self, DuplicateTally, Freq, LongTable};
use crate::text;

#[cfg(test)]
mod tests;

/// The header line.
pub const HEADER: &str = "omega,i,k,added_mass,damping";

/// Values recorded when the file has no directive for them.
#[derive(Debug, Clone, PartialEq)]
pub struct CsvOptions {
    /// Density, kg/m³ (default 1025). Only recorded: the data are dimensional.
    pub rho: f64,
    /// Gravity, m/s² (default 9.81).
    pub g: f64,
}

impl Default for CsvOptions {
    fn default() -> Self {
        CsvOptions { rho: 1025.0, g: 9.81 }
    }
}

/// Reads a CSV file in fdi's layout.
///
/// # Errors
/// As [`parse`], with the path attached.
pub fn read(path: &Path, options: &CsvOptions) -> Result<HydroDatabase, ReadError> {
    crate::text::attach_path(path, parse(&text::read_text(path)?, options))
}

/// Parses CSV text in fdi's layout.
///
/// # Errors
/// - [`ReadErrorKind::Empty`] without header or without rows;
/// - [`ReadErrorKind::Syntax`] for a wrong header, a wrong field count or a field that is not a
///   number (`line 4: expected 5 fields \`omega,i,k,added_mass,damping\`, found 3`);
/// - [`ReadErrorKind::NonFinite`] for NaN or infinite coefficients;
/// - [`ReadErrorKind::Invalid`] for negative frequencies, index 0, bad directives;
/// - [`ReadErrorKind::Inconsistent`] for repeated rows with different values.
///
/// # Examples
/// ```
/// use fdi_io::csv::{parse, CsvOptions};
/// let text = "omega,i,k,added_mass,damping\ninf,1,1,5.0,\n0.5,1,1,6.0,0.25\n";
/// let db = parse(text, &CsvOptions::default())?;
/// assert_eq!(db.omega, [0.5]);
/// assert_eq!(db.a_inf.unwrap().get(0, 0), 5.0);
/// # Ok::<(), fdi_io::ReadError>(())
/// ```
pub fn parse(text: &str, options: &CsvOptions) -> Result<HydroDatabase, ReadError> {
    let mut d = Directives {
        rho: None,
        g: None,
        depth: None,
        forward_speed: None,
        dof_labels: None,
        bodies: None,
    };
    let mut header_seen = false;
    let mut table = LongTable::default();
    let mut tally = DuplicateTally::default();
    let mut limit_damping = None;
    let mut labels_line = 0;
    for (line_no, line) in text::lines(text) {
        let trimmed = line.trim();
        if trimmed.is_empty() {
            continue;
        }
        if let Some(comment) = trimmed.strip_prefix('#') {
            if !header_seen {
                d.apply(comment, line_no, &mut labels_line)?;
            }
            continue;
        }
        let fields: Vec<&str> =
            trimmed.split(',').map(|f| f.trim().trim_matches('"').trim()).collect();
        if !header_seen {
            let names: Vec<String> = fields.iter().map(|f| f.to_ascii_lowercase()).collect();
            if names.join(",") != HEADER {
                return Err(ReadError::at(
                    line_no,
                    ReadErrorKind::Syntax {
                        expected: format!("the header `{HEADER}`"),
                        found: format!("`{}`", text::clip(trimmed)),
                    },
                ));
            }
            header_seen = true;
            continue;
        }
        if !(4..=5).contains(&fields.len()) {
            return Err(ReadError::at(
                line_no,
                ReadErrorKind::Syntax {
                    expected: format!("5 fields `{HEADER}`"),
                    found: fields.len().to_string(),
                },
            ));
        }
        let omega = text::parse_f64(fields[0]).ok_or_else(|| {
            ReadError::at(
                line_no,
                ReadErrorKind::Syntax {
                    expected: "a frequency in rad/s, `inf` or `0` (omega)".into(),
                    found: format!("`{}`", text::clip(fields[0])),
                },
            )
        })?;
        // Only the word `inf` means ω = ∞: a number too large for f64 (`1e999`) overflows to
        // infinity in the parser and would otherwise become an A∞ row.
        let is_inf_word = {
            let w = fields[0].trim_start_matches(['+', '-']);
            w.eq_ignore_ascii_case("inf") || w.eq_ignore_ascii_case("infinity")
        };
        if omega.is_infinite() && !is_inf_word {
            return Err(ReadError::at(
                line_no,
                ReadErrorKind::Invalid {
                    what: "frequency".into(),
                    detail: format!(
                        "`{}` overflows to infinity (write `inf` for the infinite frequency)",
                        text::clip(fields[0])
                    ),
                },
            ));
        }
        let freq = if omega.is_infinite() && omega > 0.0 {
            Freq::Infinite
        } else if omega.is_nan() {
            return Err(ReadError::at(
                line_no,
                ReadErrorKind::NonFinite { what: "omega".into(), value: fields[0].into() },
            ));
        } else if omega < 0.0 {
            return Err(ReadError::at(
                line_no,
                ReadErrorKind::Invalid {
                    what: "frequency".into(),
                    detail: format!("{} rad/s (must not be negative)", text::show(omega)),
                },
            ));
        } else if omega > 0.0 {
            Freq::Finite(omega)
        } else {
            Freq::Zero
        };
        let limit = !matches!(freq, Freq::Finite(_));
        let i = text::dof_index(fields[1], line_no, "i")?;
        let k = text::dof_index(fields[2], line_no, "k")?;
        let a = text::number(fields[3], line_no, "added_mass")?;
        let b_field = fields.get(4).copied().unwrap_or("");
        let b = if b_field.is_empty() {
            if !limit {
                return Err(ReadError::at(
                    line_no,
                    ReadErrorKind::Syntax {
                        expected: "a damping value (omega is finite)".into(),
                        found: "an empty field".into(),
                    },
                ));
            }
            0.0
        } else {
            text::number(b_field, line_no, "damping")?
        };
        let b = table::row_damping(b, limit, line_no, &mut limit_damping);
        if let Some(dup) = table.insert(freq, i - 1, k - 1, line_no, a, b) {
            let what = format!("row omega {} i {i} k {k}", fields[0]);
            table::duplicate(dup, line_no, &what, a, (!limit).then_some(b), &mut tally)?;
        }
    }
    if !header_seen || table.is_empty() {
        return Err(ReadError::new(ReadErrorKind::Empty));
    }
    let n_labels = d.dof_labels.as_ref().map_or(0, Vec::len);
    if n_labels > 0 && table.max_dof() > n_labels {
        return Err(ReadError::at(
            labels_line,
            ReadErrorKind::Inconsistent(format!(
                "{n_labels} DOF labels but rows use index {}",
                table.max_dof()
            )),
        ));
    }
    let n_dofs = table.max_dof().max(n_labels);
    let mut asm = table.assemble(n_dofs, |i, k| format!("({},{})", i + 1, k + 1))?;
    let mut warnings: Vec<Warning> = tally.warning().into_iter().collect();
    if let Some(line) = limit_damping {
        warnings.push(Warning {
            line: Some(line),
            code: WarningCode::LimitDampingIgnored,
            message: "a row at omega = 0 or inf has a nonzero damping; damping there is taken as 0"
                .into(),
        });
    }
    warnings.append(&mut asm.warnings);
    let mut metadata = Vec::new();
    let rho_source = d.rho.is_none().then_some(RhoSource::CsvOption);
    let rho = d.rho.unwrap_or(options.rho);
    let g = d.g.unwrap_or_else(|| {
        metadata.push(("g_source".to_string(), "option (no `# g` directive)".to_string()));
        options.g
    });
    let n_bodies = n_dofs.div_ceil(6);
    Ok(HydroDatabase {
        omega: asm.omega,
        added_mass: asm.added_mass,
        damping: asm.damping,
        a_inf: asm.a_inf,
        a_zero: asm.a_zero,
        rho,
        g,
        depth: d.depth.flatten(),
        forward_speed: d.forward_speed.unwrap_or(0.0),
        bodies: d
            .bodies
            .unwrap_or_else(|| (1..=n_dofs.div_ceil(6)).map(|b| format!("Body {b}")).collect()),
        dof_labels: d
            .dof_labels
            .unwrap_or_else(|| HydroDatabase::dof_labels_for_bodies(n_bodies, n_dofs)),
        has_data: asm.has_data,
        source: Source { path: None, format: Format::Csv, rho_source, metadata },
        warnings,
    })
}

/// Writes a database in fdi's CSV layout: directives for ρ, g, depth, speed and labels, then
/// A∞ and A(0) rows (couplings with data or a nonzero limit value), then every frequency of
/// every coupling with data. Numbers are written in their shortest round-trip form.
pub fn to_csv(db: &HydroDatabase) -> String {
    let n = db.n_dofs();
    let mut out = String::new();
    out.push_str("# fdi hydrodynamic database, CSV layout (docs/hydro-db-csv.md)\n");
    out.push_str(&format!("# rho = {}\n# g = {}\n", num(db.rho), num(db.g)));
    out.push_str(&format!("# depth = {}\n", db.depth.map_or("inf".to_string(), num)));
    out.push_str(&format!("# forward_speed = {}\n", num(db.forward_speed)));
    let clean = |s: &String| s.replace([',', '\n', '\r'], " ");
    out.push_str(&format!(
        "# dof_labels = {}\n",
        db.dof_labels.iter().map(clean).collect::<Vec<_>>().join(",")
    ));
    out.push_str(&format!(
        "# bodies = {}\n",
        db.bodies.iter().map(clean).collect::<Vec<_>>().join(",")
    ));
    out.push_str(HEADER);
    out.push('\n');
    for (name, m) in [("inf", &db.a_inf), ("0", &db.a_zero)] {
        let Some(m) = m else { continue };
        for i in 0..n {
            for k in 0..n {
                let v = m.get(i, k);
                if db.coupling_has_data(i, k) || v != 0.0 {
                    out.push_str(&format!("{name},{},{},{},\n", i + 1, k + 1, num(v)));
                }
            }
        }
    }
    for (f, &w) in db.omega.iter().enumerate() {
        for i in 0..n {
            for k in 0..n {
                if db.coupling_has_data(i, k) {
                    let (a, b) = (db.added_mass.get(i, k, f), db.damping.get(i, k, f));
                    out.push_str(&format!(
                        "{},{},{},{},{}\n",
                        num(w),
                        i + 1,
                        k + 1,
                        num(a),
                        num(b)
                    ));
                }
            }
        }
    }
    out
}

/// Shortest round-trip text, in exponent form outside 1e-4 ≤ |v| < 1e15.
fn num(v: f64) -> String {
    if v == 0.0 || (1e-4..1e15).contains(&v.abs()) { format!("{v}") } else { format!("{v:e}") }
}

/// Directives found before the header.
#[derive(Debug)]
struct Directives {
    rho: Option<f64>,
    g: Option<f64>,
    depth: Option<Option<f64>>,
    forward_speed: Option<f64>,
    dof_labels: Option<Vec<String>>,
    bodies: Option<Vec<String>>,
}

impl Directives {
    fn apply(
        &mut self,
        comment: &str,
        line: usize,
        labels_line: &mut usize,
    ) -> Result<(), ReadError> {
        let Some((key, value)) = comment.split_once('=') else { return Ok(()) };
        let key = key.trim().to_ascii_lowercase();
        let value = value.trim();
        let positive = |what: &str| text::positive_number(value, line, what);
        let list = || value.split(',').map(|s| s.trim().to_string()).collect::<Vec<_>>();
        match key.as_str() {
            "rho" => self.rho = Some(positive("rho")?),
            "g" => self.g = Some(positive("g")?),
            "depth"
                if value.eq_ignore_ascii_case("inf") || value.eq_ignore_ascii_case("infinite") =>
            {
                self.depth = Some(None)
            }
            "depth" => self.depth = Some(Some(positive("depth")?)),
            "forward_speed" => {
                self.forward_speed = Some(text::number(value, line, "forward_speed")?)
            }
            "dof_labels" => {
                let labels = list();
                if labels.len() > text::MAX_DOFS {
                    return Err(ReadError::at(
                        line,
                        ReadErrorKind::Invalid {
                            what: "dof_labels".into(),
                            detail: format!(
                                "{} labels exceed the supported maximum {}",
                                labels.len(),
                                text::MAX_DOFS
                            ),
                        },
                    ));
                }
                for (a, label) in labels.iter().enumerate() {
                    if label.is_empty() {
                        return Err(ReadError::at(
                            line,
                            ReadErrorKind::Invalid {
                                what: "dof_labels".into(),
                                detail: format!("label {} is empty", a + 1),
                            },
                        ));
                    }
                    if labels[..a].contains(label) {
                        return Err(ReadError::at(
                            line,
                            ReadErrorKind::Invalid {
                                what: "dof_labels".into(),
                                detail: format!(
                                    "`{}` appears twice (labels {} and {})",
                                    text::clip(label),
                                    labels[..a].iter().position(|l| l == label).unwrap_or(0) + 1,
                                    a + 1
                                ),
                            },
                        ));
                    }
                }
                *labels_line = line;
                self.dof_labels = Some(labels);
            }
            "bodies" => self.bodies = Some(list()),
            _ => {}
        }
        Ok(())
    }
}
