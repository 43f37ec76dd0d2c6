//! Reader of Nemoh's `RadiationCoefficients.tec` (Nemoh v2 and v3), with A∞ from `IRF.tec`
//! and ρ, g and depth from `Nemoh.cal` when they are beside it.
//!
//! The files are Tecplot ASCII (Nemoh postprocessor; WEC-Sim `readNEMOH.m`, BEMRosetta
//! `nemoh.cpp`):
//!
//! ```text
//! VARIABLES="w (rad/s)"
//! "A   1   1" "B   1   1"
//! ...                                  one pair per force DOF
//! Zone t="Motion of body    1 in DoF   1",I=   308,F=POINT
//!   0.3000000E-01  0.2012319E+05  0.1998146E-07 ...    w, then A, B per force DOF
//! ```
//!
//! - One zone per **radiating** (motion) DOF `k`; in each row the pairs are the **force** DOFs
//!   `i`. The table is therefore the transpose of WAMIT's `(I, J)`: this reader stores the value
//!   of zone `k`, pair `i` as coupling `(i, k)` of the database, so `(force, motion)` as
//!   everywhere in fdi. Values are dimensional (Nemoh multiplies by ρ); axes are Nemoh's (z up).
//! - Variable names may follow `VARIABLES=` on the same line or on the following lines; rows
//!   longer than Fortran's record length may wrap onto several lines; a row is complete when it
//!   holds one number per variable.
//! - v2 and v3 write the same table; they differ in `Nemoh.cal` (the frequency line holds
//!   `N min max` in v2, `type N min max` in v3, type 1 rad/s, 2 Hz, 3 s). The version found is
//!   recorded as `nemoh_version`. The unit of the first column is taken from its name
//!   (`w (rad/s)`, `f (Hz)`, `T (s)`); rad/s when the name says nothing.
//! - `IRF.tec` (written when the IRF post-processing is on) has the same layout with `t (s)`
//!   first and pairs (A∞, K(t)) per force DOF; A∞ is read from its first row.
//! - A radiating DOF without a zone makes its column carry no data (`missing-radiation`
//!   warning); zones with different frequencies are an error.

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use crate::database::{
    Coefficients, Format, HydroDatabase, Matrix, RhoSource, Source, Warning, WarningCode,
};
use crate::error::{ReadError, ReadErrorKind};
use crate::text;

#[cfg(test)]
mod tests;

/// Options of the Nemoh reader.
#[derive(Debug, Clone, PartialEq)]
pub struct NemohOptions {
    /// Density recorded when no `Nemoh.cal` gives it, kg/m³ (default 1025). The data are
    /// dimensional, so it changes no value.
    pub rho: f64,
    /// Gravity recorded when no `Nemoh.cal` gives it, m/s² (`None`: 9.81).
    pub g: Option<f64>,
}

impl Default for NemohOptions {
    fn default() -> Self {
        NemohOptions { rho: 1025.0, g: None }
    }
}

/// Facts read from `Nemoh.cal`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct CalInfo {
    /// Density, kg/m³ (the `RHO` line).
    pub rho: Option<f64>,
    /// Gravity, m/s² (the `G` line).
    pub g: Option<f64>,
    /// Water depth: `Some(None)` for 0 (infinite), `Some(Some(h))` for h metres.
    pub depth: Option<Option<f64>>,
    /// 2 or 3, from the number of values on the "Number of wave frequencies" line.
    pub version: Option<u8>,
}

/// Reads `RadiationCoefficients.tec`, with `IRF.tec` (same directory or `../Results/`) and
/// `Nemoh.cal` (same directory or the parent) when present.
///
/// # Errors
/// As [`parse`]; errors in `IRF.tec` or `Nemoh.cal` name that file.
pub fn read(path: &Path, options: &NemohOptions) -> Result<HydroDatabase, ReadError> {
    let text = text::read_text(path)?;
    let beside = (!text::is_stdin(path)).then_some(path);
    crate::text::attach_path(&text::display_path(path), parse_beside(&text, beside, options))
}

/// Parses the text of `RadiationCoefficients.tec` read from `path`, with `IRF.tec` and
/// `Nemoh.cal` beside `path` when present (`None`: standard input, nothing beside it). Errors
/// in the `.tec` itself carry no path (the caller adds it); errors in `IRF.tec` or
/// `Nemoh.cal` name that file.
///
/// # Errors
/// As [`parse`] and [`read`].
pub fn parse_beside(
    text: &str,
    path: Option<&Path>,
    options: &NemohOptions,
) -> Result<HydroDatabase, ReadError> {
    let (irf_path, cal_path) = match path {
        Some(p) => side_files(p),
        None => (None, None),
    };
    let irf = irf_path.as_ref().map(|p| text::read_text(p).map(|t| (p.clone(), t))).transpose()?;
    let cal = match &cal_path {
        Some(p) => Some(parse_cal(&text::read_text(p)?).map_err(|e| e.with_path(p))?),
        None => None,
    };
    let irf = irf.as_ref().map(|(p, t)| (p.clone(), t.as_str()));
    let mut db = build(text, irf, cal, options)?;
    if let Some(p) = cal_path {
        db.source.metadata.push(("cal_file".into(), p.display().to_string()));
    }
    Ok(db)
}

/// `IRF.tec` and `Nemoh.cal` of the run of the `RadiationCoefficients.tec` at `path`, where
/// they exist: beside it, or `Results/IRF.tec` and `Nemoh.cal` one directory up.
fn side_files(path: &Path) -> (Option<PathBuf>, Option<PathBuf>) {
    let dir = path.parent().unwrap_or(Path::new("."));
    let parent = dir.parent();
    let irf = [Some(dir.join("IRF.tec")), parent.map(|p| p.join("Results").join("IRF.tec"))]
        .into_iter()
        .flatten()
        .find(|p| p.is_file());
    let cal = [Some(dir.join("Nemoh.cal")), parent.map(|p| p.join("Nemoh.cal"))]
        .into_iter()
        .flatten()
        .find(|p| p.is_file());
    (irf, cal)
}

/// The files [`parse_beside`] reads beside the `.tec` at `path` that exist (`IRF.tec`,
/// `Nemoh.cal`).
pub fn companion_files(path: &Path) -> Vec<PathBuf> {
    let (irf, cal) = side_files(path);
    irf.into_iter().chain(cal).collect()
}

/// Parses the text of `RadiationCoefficients.tec`, and of `IRF.tec` when given (for A∞).
///
/// # Errors
/// - [`ReadErrorKind::Empty`] for blank text;
/// - [`ReadErrorKind::Syntax`] when the Tecplot header, a zone line or a row is malformed
///   (`line 9: expected 13 numbers per row (w, then A and B for 6 force DOFs), found 12`);
/// - [`ReadErrorKind::NonFinite`] for NaN or infinite values;
/// - [`ReadErrorKind::Invalid`] for non-positive or repeated frequencies;
/// - [`ReadErrorKind::Inconsistent`] when zones disagree on the frequencies or row counts, or
///   `IRF.tec` does not match (errors in it carry the path `IRF.tec`);
/// - [`ReadErrorKind::Unsupported`] for Tecplot `BLOCK` packing.
pub fn parse(
    radiation: &str,
    irf: Option<&str>,
    options: &NemohOptions,
) -> Result<HydroDatabase, ReadError> {
    build(radiation, irf.map(|t| (PathBuf::from("IRF.tec"), t)), None, options)
}

/// Extracts ρ, g, depth and the version from the text of `Nemoh.cal` (values before `!`,
/// identified by the comment after it).
///
/// # Errors
/// [`ReadErrorKind::Syntax`] or [`ReadErrorKind::Invalid`] when the `RHO`, `G` or `DEPTH` line
/// holds no valid number.
pub fn parse_cal(text: &str) -> Result<CalInfo, ReadError> {
    let mut info = CalInfo::default();
    for (line_no, line) in text::lines(text) {
        let Some((values, comment)) = line.split_once('!') else { continue };
        let comment = comment.trim().to_ascii_uppercase();
        let mut numbers = values.split_whitespace();
        let first = || -> Result<f64, ReadError> {
            let token = values.split_whitespace().next().unwrap_or("");
            text::number(token, line_no, &comment_name(&comment))
        };
        let key = comment.split_whitespace().next().unwrap_or("");
        if key == "RHO" && info.rho.is_none() {
            info.rho = Some(text::positive(first()?, line_no, "RHO")?);
        } else if key == "G" && info.g.is_none() {
            info.g = Some(text::positive(first()?, line_no, "G")?);
        } else if key == "DEPTH" && info.depth.is_none() {
            let d = first()?;
            info.depth =
                Some(if d == 0.0 { None } else { Some(text::positive(d, line_no, "DEPTH")?) });
        } else if comment.contains("NUMBER OF WAVE FREQUENCIES") && info.version.is_none() {
            let n = numbers.by_ref().take_while(|t| text::parse_f64(t).is_some()).count();
            info.version = match n {
                3 => Some(2),
                4 => Some(3),
                _ => None,
            };
        }
    }
    Ok(info)
}

fn comment_name(comment: &str) -> String {
    comment.split_whitespace().next().unwrap_or("value").to_string()
}

/// A Tecplot ASCII file of POINT zones.
#[derive(Debug)]
struct Tec {
    /// Variable names, the first being the abscissa (frequency or time).
    variables: Vec<String>,
    /// Line of the `VARIABLES` keyword.
    variables_line: usize,
    zones: Vec<Zone>,
}

#[derive(Debug)]
struct Zone {
    title: String,
    line: usize,
    /// Row-major values, `variables.len()` per row.
    values: Vec<f64>,
    /// First line of each row.
    row_lines: Vec<usize>,
}

impl Zone {
    fn n_rows(&self) -> usize {
        self.row_lines.len()
    }
}

/// Strings between double quotes on `line`.
fn quoted(line: &str) -> Vec<String> {
    line.split('"')
        .skip(1)
        .step_by(2)
        .map(|s| s.split_whitespace().collect::<Vec<_>>().join(" "))
        .collect()
}

fn starts_with_ignore_case(line: &str, word: &str) -> bool {
    line.len() >= word.len() && line.as_bytes()[..word.len()].eq_ignore_ascii_case(word.as_bytes())
}

/// The value after `key=` on a zone line, outside the quoted title.
fn zone_field<'a>(line: &'a str, key: &str) -> Option<&'a str> {
    let unquoted: Vec<(usize, &str)> = {
        let mut parts = Vec::new();
        let mut offset = 0;
        for (idx, part) in line.split('"').enumerate() {
            if idx % 2 == 0 {
                parts.push((offset, part));
            }
            offset += part.len() + 1;
        }
        parts
    };
    for (offset, part) in unquoted {
        for (pos, _) in part.match_indices('=') {
            let name = part[..pos].rsplit([',', ' ', '\t']).next().unwrap_or("").trim();
            if name.eq_ignore_ascii_case(key) {
                let rest = &line[offset + pos + 1..];
                let rest = rest.trim_start();
                let end = rest.find([',', ' ', '\t']).unwrap_or(rest.len());
                return Some(&rest[..end]);
            }
        }
    }
    None
}

fn parse_tec(text: &str) -> Result<Tec, ReadError> {
    let mut lines = text::lines(text).filter(|(_, l)| !l.trim().is_empty()).peekable();
    // Optional TITLE line, then VARIABLES.
    let (variables_line, first) = loop {
        let Some((no, line)) = lines.next() else {
            return Err(ReadError::new(ReadErrorKind::Empty));
        };
        let t = line.trim();
        if starts_with_ignore_case(t, "TITLE") {
            continue;
        }
        if !starts_with_ignore_case(t, "VARIABLES") {
            return Err(ReadError::at(
                no,
                ReadErrorKind::Syntax {
                    expected: "a Tecplot `VARIABLES=` line".into(),
                    found: format!("`{}`", text::clip(t)),
                },
            ));
        }
        break (no, t);
    };
    let after = first.split_once('=').map_or("", |(_, r)| r);
    let mut variables = unquoted_or_quoted(after);
    while let Some(&(_, line)) = lines.peek() {
        let t = line.trim();
        if starts_with_ignore_case(t, "ZONE") || !t.starts_with('"') {
            break;
        }
        variables.extend(quoted(t));
        lines.next();
    }
    if variables.len() > 2 * text::MAX_DOFS + 1 {
        return Err(ReadError::at(
            variables_line,
            ReadErrorKind::Invalid {
                what: "variables".into(),
                detail: format!("{} exceed the supported maximum", variables.len()),
            },
        ));
    }
    let n_cols = variables.len();
    if n_cols == 0 {
        return Err(ReadError::at(
            variables_line,
            ReadErrorKind::Syntax {
                expected: "variable names after `VARIABLES=`".into(),
                found: "none".into(),
            },
        ));
    }
    let mut zones: Vec<Zone> = Vec::new();
    let mut declared: Vec<Option<usize>> = Vec::new();
    let mut partial: Option<(usize, usize)> = None; // (first line of the row, numbers so far)
    let mut row_start = (0usize, 0usize); // (line where the current row began, numbers on it)
    for (no, line) in lines {
        let t = line.trim();
        if starts_with_ignore_case(t, "ZONE") {
            check_zone_end(zones.last(), declared.last().copied().flatten(), partial, n_cols, no)?;
            partial = None;
            if let Some(packing) = zone_field(t, "F").or_else(|| zone_field(t, "DATAPACKING"))
                && !packing.eq_ignore_ascii_case("POINT")
            {
                return Err(ReadError::at(
                    no,
                    ReadErrorKind::Unsupported(format!(
                        "Tecplot zone packing `{}` (only POINT is read)",
                        text::clip(packing)
                    )),
                ));
            }
            let rows = match zone_field(t, "I") {
                Some(v) => Some(v.parse::<usize>().map_err(|_| {
                    ReadError::at(
                        no,
                        ReadErrorKind::Syntax {
                            expected: "a row count after `I=`".into(),
                            found: format!("`{}`", text::clip(v)),
                        },
                    )
                })?),
                None => None,
            };
            let title = zone_field(t, "T")
                .map(|_| ())
                .and_then(|_| quoted(t).into_iter().next())
                .unwrap_or_default();
            zones.push(Zone { title, line: no, values: Vec::new(), row_lines: Vec::new() });
            declared.push(rows);
            continue;
        }
        let Some(zone) = zones.last_mut() else {
            return Err(ReadError::at(
                no,
                ReadErrorKind::Syntax {
                    expected: "a `Zone` line after the variable names".into(),
                    found: format!("`{}`", text::clip(t)),
                },
            ));
        };
        let n_tokens = t.split_whitespace().count();
        for (idx, token) in t.split_whitespace().enumerate() {
            let (start, count) = partial.unwrap_or((no, 0));
            if count == 0 {
                if idx > 0 {
                    // A row ended inside this line: the row before was short and took numbers
                    // from here. Report the line where that row started.
                    return Err(row_error(row_start.0, n_cols, row_start.1));
                }
                row_start = (no, n_tokens);
                zone.row_lines.push(no);
            }
            zone.values.push(text::number(token, no, "a Tecplot value")?);
            partial = if count + 1 == n_cols { None } else { Some((start, count + 1)) };
        }
    }
    check_zone_end(zones.last(), declared.last().copied().flatten(), partial, n_cols, 0)?;
    Ok(Tec { variables, variables_line, zones })
}

fn unquoted_or_quoted(text: &str) -> Vec<String> {
    if text.contains('"') {
        quoted(text)
    } else {
        text.split([',', ' ', '\t']).filter(|s| !s.is_empty()).map(str::to_string).collect()
    }
}

fn row_error(line: usize, n_cols: usize, found: usize) -> ReadError {
    let n_force = n_cols.saturating_sub(1) / 2;
    ReadError::at(
        line,
        ReadErrorKind::Syntax {
            expected: format!(
                "{n_cols} numbers per row (the abscissa, then 2 values for each of {n_force} DOFs)"
            ),
            found: found.to_string(),
        },
    )
}

/// Checks the zone that ends before `next_line` (0 at the end of the file).
fn check_zone_end(
    zone: Option<&Zone>,
    declared: Option<usize>,
    partial: Option<(usize, usize)>,
    n_cols: usize,
    next_line: usize,
) -> Result<(), ReadError> {
    let Some(zone) = zone else { return Ok(()) };
    if let Some((start, count)) = partial {
        return Err(row_error(start, n_cols, count));
    }
    if let Some(rows) = declared
        && rows != zone.n_rows()
    {
        let end = if next_line == 0 {
            "the end of the file".to_string()
        } else {
            format!("line {next_line}")
        };
        return Err(ReadError::at(
            zone.line,
            ReadErrorKind::Inconsistent(format!(
                "the zone declares I={rows} rows, {} found before {end}",
                zone.n_rows()
            )),
        ));
    }
    Ok(())
}

/// The two integers in a label such as `A   1   3` or `Motion of body 1 in DoF 3`.
fn two_numbers(label: &str) -> Option<(usize, usize)> {
    let mut nums = label
        .split(|c: char| !c.is_ascii_digit())
        .filter(|s| !s.is_empty())
        .map(|s| s.parse::<usize>().ok());
    let a = nums.next()??;
    let b = nums.next()??;
    nums.next().is_none().then_some((a, b))
}

/// Converts the abscissa to rad/s according to its name.
fn to_omega(name: &str) -> (fn(f64) -> f64, &'static str) {
    let lower = name.to_ascii_lowercase();
    if lower.contains("rad/s") {
        (|w| w, "rad/s")
    } else if lower.contains("hz") {
        (|f| 2.0 * PI * f, "Hz")
    } else if lower.contains("(s)") {
        (|t| 2.0 * PI / t, "s (period)")
    } else {
        (|w| w, "rad/s (assumed)")
    }
}

fn build(
    radiation: &str,
    irf: Option<(PathBuf, &str)>,
    cal: Option<CalInfo>,
    options: &NemohOptions,
) -> Result<HydroDatabase, ReadError> {
    let tec = parse_tec(radiation)?;
    let n_cols = tec.variables.len();
    if n_cols < 3 || n_cols % 2 == 0 {
        return Err(ReadError::at(
            tec.variables_line,
            ReadErrorKind::Syntax {
                expected: "the frequency and an `A`, `B` pair per force DOF (an odd number of variables, at least 3)".into(),
                found: format!("{n_cols} variables"),
            },
        ));
    }
    let n = (n_cols - 1) / 2;
    if tec.zones.is_empty() {
        return Err(ReadError::new(ReadErrorKind::Missing("zones (no `Zone` line)".into())));
    }
    // Force DOFs from the `A b k` names (position = database index).
    let force: Vec<Option<(usize, usize)>> =
        (0..n).map(|p| two_numbers(&tec.variables[1 + 2 * p])).collect();
    // Zone -> motion DOF.
    let mut motion_of_zone = Vec::with_capacity(tec.zones.len());
    let mut zone_of_motion: Vec<Option<usize>> = vec![None; n];
    for (z, zone) in tec.zones.iter().enumerate() {
        // Match the zone title's (body, DoF) with the force DOFs; when it is absent or numbered
        // differently, zones follow the force DOFs in order.
        let named =
            two_numbers(&zone.title).and_then(|bm| force.iter().position(|f| *f == Some(bm)));
        let k = match named {
            Some(k) => k,
            None if z < n => z,
            None => {
                return Err(ReadError::at(
                    zone.line,
                    ReadErrorKind::Inconsistent(format!(
                        "{} zones for {n} force DOFs",
                        tec.zones.len()
                    )),
                ));
            }
        };
        if let Some(previous) = zone_of_motion[k] {
            return Err(ReadError::at(
                zone.line,
                ReadErrorKind::Inconsistent(format!(
                    "a second zone for the DOF of the zone at line {}",
                    tec.zones[previous].line
                )),
            ));
        }
        zone_of_motion[k] = Some(z);
        motion_of_zone.push(k);
    }
    // Frequencies: those of the first zone, identical in every zone.
    let (convert, unit) = to_omega(&tec.variables[0]);
    let first = &tec.zones[0];
    let n_freqs = first.n_rows();
    text::check_size(n, n_freqs)?;
    for zone in &tec.zones[1..] {
        if zone.n_rows() != n_freqs {
            return Err(ReadError::at(
                zone.line,
                ReadErrorKind::Inconsistent(format!(
                    "{} rows, the first zone (line {}) has {n_freqs}",
                    zone.n_rows(),
                    first.line
                )),
            ));
        }
        for r in 0..n_freqs {
            let (a, b) = (zone.values[r * n_cols], first.values[r * n_cols]);
            if (a - b).abs() > 1e-9 * b.abs() {
                return Err(ReadError::at(
                    zone.row_lines[r],
                    ReadErrorKind::Inconsistent(format!(
                        "frequency {} of this zone, the first zone has {} in row {}",
                        text::show(a),
                        text::show(b),
                        r + 1
                    )),
                ));
            }
        }
    }
    let mut order: Vec<(f64, usize)> = Vec::with_capacity(n_freqs);
    for r in 0..n_freqs {
        let raw = first.values[r * n_cols];
        let omega = convert(raw);
        if !(raw > 0.0 && omega.is_finite() && omega > 0.0) {
            return Err(ReadError::at(
                first.row_lines[r],
                ReadErrorKind::Invalid {
                    what: "frequency".into(),
                    detail: format!("{} {unit} (must be positive)", text::show(raw)),
                },
            ));
        }
        order.push((omega, r));
    }
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    if let Some(pair) = order.windows(2).find(|p| p[0].0.to_bits() == p[1].0.to_bits()) {
        return Err(ReadError::at(
            first.row_lines[pair[1].1],
            ReadErrorKind::Invalid {
                what: "frequency".into(),
                detail: format!(
                    "{} {unit} appears twice",
                    text::show(first.values[pair[1].1 * n_cols])
                ),
            },
        ));
    }
    let mut added_mass = Coefficients::zeros(n, n_freqs);
    let mut damping = Coefficients::zeros(n, n_freqs);
    let mut has_data = vec![false; n * n];
    for (z, zone) in tec.zones.iter().enumerate() {
        let k = motion_of_zone[z];
        for (f, &(_, r)) in order.iter().enumerate() {
            let row = &zone.values[r * n_cols..(r + 1) * n_cols];
            for i in 0..n {
                added_mass.set(i, k, f, row[1 + 2 * i]);
                damping.set(i, k, f, row[2 + 2 * i]);
            }
        }
        for i in 0..n {
            has_data[i * n + k] = true;
        }
    }
    let labels = dof_labels(&force, n);
    let mut warnings = Vec::new();
    let missing: Vec<&str> =
        (0..n).filter(|&k| zone_of_motion[k].is_none()).map(|k| labels.0[k].as_str()).collect();
    if !missing.is_empty() {
        warnings.push(Warning {
            line: None,
            code: WarningCode::MissingRadiation,
            message: format!(
                "no zone (radiation problem) for {}: those motion columns carry no data",
                missing.join(", ")
            ),
        });
    }
    let mut metadata = vec![("abscissa".to_string(), format!("{} [{unit}]", tec.variables[0]))];
    let a_inf = match irf {
        Some((irf_path, irf_text)) => {
            let (m, mut w) = irf_a_inf(irf_text, n, &tec, &motion_of_zone)
                .map_err(|e| e.with_path(&irf_path))?;
            warnings.append(&mut w);
            metadata.push(("irf_file".into(), irf_path.display().to_string()));
            Some(m)
        }
        None => None,
    };
    let cal = cal.unwrap_or_default();
    let rho = cal.rho.unwrap_or(options.rho);
    let g = cal.g.or(options.g).unwrap_or(9.81);
    let rho_source = if cal.rho.is_some() { RhoSource::NemohCal } else { RhoSource::NemohOption };
    metadata.push((
        "g_source".into(),
        if cal.g.is_some() {
            "Nemoh.cal"
        } else if options.g.is_some() {
            "option"
        } else {
            "assumed"
        }
        .into(),
    ));
    if let Some(v) = cal.version {
        metadata.push(("nemoh_version".into(), v.to_string()));
    }
    Ok(HydroDatabase {
        omega: order.iter().map(|&(w, _)| w).collect(),
        added_mass,
        damping,
        a_inf,
        a_zero: None,
        rho,
        g,
        depth: cal.depth.flatten(),
        forward_speed: 0.0,
        bodies: labels.1,
        dof_labels: labels.0,
        has_data,
        source: Source {
            path: None,
            format: Format::Nemoh,
            rho_source: Some(rho_source),
            metadata,
        },
        warnings,
    })
}

/// DOF labels and body names from the `(body, dof)` of each force DOF: `Surge` ... `Yaw`
/// (prefixed `Body b__` for several bodies) when every body lists DoF 1 to 6 in order,
/// `Body b__DoF m` otherwise.
fn dof_labels(force: &[Option<(usize, usize)>], n: usize) -> (Vec<String>, Vec<String>) {
    let n_bodies = n.div_ceil(6);
    let default = || {
        (
            HydroDatabase::dof_labels_for_bodies(n_bodies, n),
            (1..=n_bodies).map(|b| format!("Body {b}")).collect(),
        )
    };
    let Some(pairs) = force.iter().copied().collect::<Option<Vec<(usize, usize)>>>() else {
        return default();
    };
    let mut bodies: Vec<usize> = pairs.iter().map(|&(b, _)| b).collect();
    bodies.dedup();
    let rigid = n.is_multiple_of(6)
        && pairs.iter().enumerate().all(|(p, &(b, m))| m == p % 6 + 1 && b == pairs[p - p % 6].0);
    if rigid && bodies.len() == n / 6 {
        let names = bodies.iter().map(|b| format!("Body {b}")).collect();
        let labels = HydroDatabase::dof_labels_for_bodies(n / 6, n)
            .into_iter()
            .enumerate()
            .map(|(d, l)| {
                if n > 6 {
                    format!("Body {}__{}", pairs[d].0, l.rsplit("__").next().unwrap_or(&l))
                } else {
                    l
                }
            })
            .collect();
        return (labels, names);
    }
    let mut names: Vec<usize> = bodies.clone();
    names.sort_unstable();
    names.dedup();
    (
        pairs.iter().map(|&(b, m)| format!("Body {b}__DoF {m}")).collect(),
        names.iter().map(|b| format!("Body {b}")).collect(),
    )
}

/// A∞ from `IRF.tec`: zone `z` holds, per row, `t` then (A∞, K(t)) per force DOF.
fn irf_a_inf(
    text: &str,
    n: usize,
    radiation: &Tec,
    motion_of_zone: &[usize],
) -> Result<(Matrix, Vec<Warning>), ReadError> {
    let tec = parse_tec(text)?;
    if tec.variables.len() != 2 * n + 1 {
        return Err(ReadError::at(
            tec.variables_line,
            ReadErrorKind::Inconsistent(format!(
                "{} variables, expected {} (t, then A∞ and K for each of the {n} force DOFs of RadiationCoefficients.tec)",
                tec.variables.len(),
                2 * n + 1
            )),
        ));
    }
    if tec.zones.len() != radiation.zones.len() {
        return Err(ReadError::new(ReadErrorKind::Inconsistent(format!(
            "{} zones, RadiationCoefficients.tec has {}",
            tec.zones.len(),
            radiation.zones.len()
        ))));
    }
    let n_cols = 2 * n + 1;
    let mut a_inf = Matrix::zeros(n);
    let mut varies = None;
    for (z, zone) in tec.zones.iter().enumerate() {
        if zone.n_rows() == 0 {
            return Err(ReadError::at(
                zone.line,
                ReadErrorKind::Missing("rows in the zone".into()),
            ));
        }
        let k = motion_of_zone[z];
        for i in 0..n {
            let v = zone.values[1 + 2 * i];
            a_inf.set(i, k, v);
            let spread = (1..zone.n_rows())
                .map(|r| (zone.values[r * n_cols + 1 + 2 * i] - v).abs())
                .fold(0.0, f64::max);
            if spread > 1e-6 * v.abs().max(f64::MIN_POSITIVE) && varies.is_none() {
                varies = Some(zone.line);
            }
        }
    }
    let warnings = varies
        .map(|line| Warning {
            line: Some(line),
            code: WarningCode::IrfAinfVaries,
            message: "the A∞ column of IRF.tec changes between rows; its first row was used".into(),
        })
        .into_iter()
        .collect();
    Ok((a_inf, warnings))
}
