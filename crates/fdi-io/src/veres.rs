//! Reader of ShipX/VERES hydrodynamic coefficients `.re7`, versions 1 and 2.
//!
//! Layout (MSS `read_veres_ABC.m`; the ShipX 4.02 sample in `../shared/data`):
//!
//! ```text
//! lines 1-6   run information (line 1 "HYDRODYNAMIC COEFFICIENTS (Version 2) ...")
//! line 7      ρ g
//! line 8      Lpp B T
//! line 9      LCG VCG
//! (v2 only)   one line of extra information
//! next        nvel nhead nfreq ndof
//! 6 rows      rigid-body mass matrix
//! for each speed:      speed [sinkage trim XMTN ZMTN]     (v2 writes five numbers)
//!   for each heading:  heading (deg)
//!     for each freq:   ω (rad/s)
//!                      6 rows added mass   (v2: then 6 rows of additional added mass)
//!                      6 rows damping      (v2: then 6 rows of additional damping)
//!                      6 rows restoring    (v2: then 6 rows of additional restoring)
//!                      [one line of roll viscous-damping terms]
//! ```
//!
//! - The version is read from line 1 ("Version 2"); without it, a counts line followed by a
//!   6-number row means version 1 (MSS's test). The roll-damping line is present when the
//!   line count says so (or, for a truncated file, when the line after the first restoring
//!   matrix holds several numbers).
//! - Several speeds: one is chosen ([`VeresOptions::speed`], default 0); when absent, the error
//!   lists the speeds available. Several headings: the radiation coefficients do not depend on
//!   heading, so the first heading's are used (recorded as `heading_used`); a
//!   `heading-dependent` warning says if another heading's values differ.
//! - Only the first (potential-flow) matrices go into the database. Nonzero version-2
//!   additional matrices are reported with an `additional-matrices-ignored` warning.
//! - Values are dimensional SI. Axes are VERES's, kept as in the file: x towards the stern,
//!   y to starboard, z up, origin at the motion reference point (`XMTN`, `ZMTN` of the speed
//!   line, recorded in the metadata); [`crate::convention::veres_to_fossen`] converts to
//!   Fossen's axes. Strip theory gives no ω = 0 / ω = ∞ values (`a_inf` is `None`) and no surge
//!   coupling; a coupling that is zero at every frequency is marked as carrying no data.

use std::path::Path;

use crate::database::{Coefficients, Format, HydroDatabase, Source, Warning, WarningCode};
use crate::error::{ReadError, ReadErrorKind};
use crate::text;

#[cfg(test)]
mod tests;

/// Number of DOFs of a VERES ship.
const NDOF: usize = 6;

/// Options of the VERES reader.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct VeresOptions {
    /// Forward speed to read, as written in the file (m/s); `None`: zero speed. A file speed
    /// matches within 1e-6 (relative, or absolute below 1).
    pub speed: Option<f64>,
}

/// Reads a `.re7` file.
///
/// # Errors
/// As [`parse`], with the path attached.
pub fn read(path: &Path, options: &VeresOptions) -> Result<HydroDatabase, ReadError> {
    crate::text::attach_path(path, parse(&text::read_text(path)?, options))
}

/// Parses the text of a `.re7` file.
///
/// # Errors
/// - [`ReadErrorKind::Empty`] for blank text;
/// - [`ReadErrorKind::Syntax`] for a line with the wrong count of numbers or a premature end
///   (`line 25: expected 6 numbers (row 2 of the added mass at speed 0, heading 0, ω = 0.1047), found 5`);
/// - [`ReadErrorKind::NonFinite`] for NaN or infinite values;
/// - [`ReadErrorKind::Invalid`] for zero counts, non-positive or repeated frequencies;
/// - [`ReadErrorKind::Inconsistent`] when headings of one speed have different frequencies;
/// - [`ReadErrorKind::Missing`] when the requested speed is not in the file (listing those that
///   are);
/// - [`ReadErrorKind::Unsupported`] for `ndof` other than 6 or versions other than 1 and 2.
pub fn parse(text: &str, options: &VeresOptions) -> Result<HydroDatabase, ReadError> {
    if text.trim().is_empty() {
        return Err(ReadError::new(ReadErrorKind::Empty));
    }
    let all: Vec<(usize, &str)> = text::lines(text).collect();
    let n_lines = all.len();
    if n_lines < 7 {
        return Err(ReadError::at(
            n_lines + 1,
            ReadErrorKind::Syntax {
                expected: "6 lines of run information, then ρ and g".into(),
                found: "end of file".into(),
            },
        ));
    }
    let info: Vec<String> = all[..6].iter().map(|(_, l)| l.trim().to_string()).collect();
    let mut cur = Cursor {
        lines: all[6..].iter().filter(|(_, l)| !l.trim().is_empty()).copied().collect(),
        pos: 0,
        end_line: n_lines + 1,
    };

    let (env_line, env) = cur.numbers(Some(2), &|| "ρ and g".into())?;
    // Finite already; a zero or negative density or gravity is a corrupt file, not physics.
    let rho = text::positive(env[0], env_line, "density ρ (kg/m³)")?;
    let g = text::positive(env[1], env_line, "gravity g (m/s²)")?;
    let (_, main) = cur.numbers(Some(3), &|| "Lpp, breadth and draught".into())?;
    let (_, cg) = cur.numbers(Some(2), &|| "LCG and VCG".into())?;
    let version = match version_in(&info[0]) {
        Some(v) => v,
        None => {
            // MSS: version 1 when the line after the counts holds 6 numbers.
            let second = cur.peek_count(1);
            if second == Some(NDOF) { 1 } else { 2 }
        }
    };
    if version != 1 && version != 2 {
        return Err(ReadError::at(
            1,
            ReadErrorKind::Unsupported(format!(
                "VERES .re7 version {version} (this reader handles 1 and 2)"
            )),
        ));
    }
    let extra = if version == 2 {
        Some(cur.numbers(None, &|| "the version-2 information line".into())?.1)
    } else {
        None
    };
    let (counts_line, counts) = cur.numbers(Some(4), &|| "nvel, nhead, nfreq and ndof".into())?;
    let count = |idx: usize, what: &str| -> Result<usize, ReadError> {
        let v = counts[idx];
        if v.fract() != 0.0 || !(1.0..=1e9).contains(&v) {
            return Err(ReadError::at(
                counts_line,
                ReadErrorKind::Invalid {
                    what: what.into(),
                    detail: format!("{} (must be a positive integer)", text::show(v)),
                },
            ));
        }
        // Checked above: a positive integer of at most 1e9.
        Ok(v as usize)
    };
    let (nvel, nhead, nfreq, ndof) =
        (count(0, "nvel")?, count(1, "nhead")?, count(2, "nfreq")?, count(3, "ndof")?);
    if ndof != NDOF {
        return Err(ReadError::at(
            counts_line,
            ReadErrorKind::Unsupported(format!(
                "ndof {ndof} (this reader handles 6 degrees of freedom)"
            )),
        ));
    }
    for r in 0..NDOF {
        cur.numbers(Some(NDOF), &|| format!("row {} of the rigid-body mass matrix", r + 1))?;
    }
    let blocks = if version == 2 { 2 } else { 1 };
    // Roll-damping line: decided by the line count when it fits exactly.
    let remaining = (cur.lines.len() - cur.pos) as u128;
    let expected = |roll: u128| {
        let per_freq = 1 + 3 * blocks as u128 * NDOF as u128 + roll;
        nvel as u128 * (1 + nhead as u128 * (1 + nfreq as u128 * per_freq))
    };
    let mut roll_line = if remaining == expected(1) {
        Some(true)
    } else if remaining == expected(0) {
        Some(false)
    } else {
        None
    };

    let mut speeds: Vec<Speed> = Vec::new();
    let mut heading_dependent: Option<usize> = None;
    let mut additional_nonzero: Option<usize> = None;
    let mut first_heading = None;
    let mut matrix = vec![0.0; NDOF * NDOF];
    for _ in 0..nvel {
        let (speed_line, speed_values) =
            cur.numbers(None, &|| format!("a speed line (speed {} of {nvel})", speeds.len() + 1))?;
        let mut sp = Speed {
            speed: speed_values[0],
            line: speed_line,
            extra: speed_values[1..].to_vec(),
            omega: Vec::new(),
            added_mass: Vec::new(),
            damping: Vec::new(),
        };
        let vtag = text::show(sp.speed);
        for h in 0..nhead {
            let (_, head) = cur.numbers(None, &|| {
                format!("a heading line (heading {} of {nhead} at speed {vtag})", h + 1)
            })?;
            let heading = head[0];
            if first_heading.is_none() {
                first_heading = Some(heading);
            }
            let htag = text::show(heading);
            for f in 0..nfreq {
                let (freq_line, freq) = cur.numbers(None, &|| format!("a frequency line (frequency {} of {nfreq} at speed {vtag}, heading {htag})", f + 1))?;
                let omega = freq[0];
                let wtag = text::show(omega);
                if h == 0 {
                    sp.omega.push((omega, freq_line));
                } else if sp.omega.get(f).map(|&(w, _)| w.to_bits()) != Some(omega.to_bits()) {
                    return Err(ReadError::at(
                        freq_line,
                        ReadErrorKind::Inconsistent(format!(
                            "frequency {wtag} at heading {htag}, the first heading has {}",
                            sp.omega.get(f).map_or("none".into(), |&(w, _)| text::show(w))
                        )),
                    ));
                }
                for (name, kind) in [("added mass", 0), ("damping", 1), ("restoring", 2)] {
                    for block in 0..blocks {
                        let label = if block == 0 {
                            name.to_string()
                        } else {
                            format!("additional {name}")
                        };
                        let mut first_nonzero_line = None;
                        for r in 0..NDOF {
                            let (row_line, row) = cur.numbers(Some(NDOF), &|| {
                                format!("row {} of the {label} at speed {vtag}, heading {htag}, ω = {wtag}", r + 1)
                            })?;
                            matrix[r * NDOF..(r + 1) * NDOF].copy_from_slice(&row);
                            if first_nonzero_line.is_none() && row.iter().any(|&v| v != 0.0) {
                                first_nonzero_line = Some(row_line);
                            }
                        }
                        if block == 1 && kind < 2 && additional_nonzero.is_none() {
                            additional_nonzero = first_nonzero_line;
                        }
                        if block != 0 || kind == 2 {
                            continue;
                        }
                        let target = if kind == 0 { &mut sp.added_mass } else { &mut sp.damping };
                        if h == 0 {
                            target.extend_from_slice(&matrix);
                        } else if target[f * NDOF * NDOF..(f + 1) * NDOF * NDOF] != matrix[..]
                            && heading_dependent.is_none()
                        {
                            heading_dependent = first_nonzero_line.or(Some(freq_line));
                        }
                    }
                }
                let roll =
                    *roll_line.get_or_insert_with(|| cur.peek_count(0).is_some_and(|n| n >= 2));
                if roll {
                    cur.numbers(None, &|| {
                        format!("the roll-damping line at speed {vtag}, heading {htag}, ω = {wtag}")
                    })?;
                }
            }
        }
        speeds.push(sp);
    }
    if let Some(&(line, _)) = cur.lines.get(cur.pos) {
        return Err(ReadError::at(
            line,
            ReadErrorKind::Syntax {
                expected: format!(
                    "the end of the file after {nvel} speeds × {nhead} headings × {nfreq} frequencies"
                ),
                found: "more lines".into(),
            },
        ));
    }

    let wanted = options.speed.unwrap_or(0.0);
    let Some(chosen) =
        speeds.iter().position(|s| (s.speed - wanted).abs() <= 1e-6 * wanted.abs().max(1.0))
    else {
        let list: Vec<String> = speeds.iter().map(|s| text::show(s.speed)).collect();
        return Err(ReadError::new(ReadErrorKind::Missing(format!(
            "speed {} m/s in the file (available: {} m/s; choose one with the speed option)",
            text::show(wanted),
            list.join(", ")
        ))));
    };
    let sp = &speeds[chosen];
    let mut order: Vec<usize> = (0..sp.omega.len()).collect();
    for &(w, line) in &sp.omega {
        if w <= 0.0 {
            return Err(ReadError::at(
                line,
                ReadErrorKind::Invalid {
                    what: "frequency".into(),
                    detail: format!("{} rad/s (must be positive)", text::show(w)),
                },
            ));
        }
    }
    order.sort_by(|&a, &b| sp.omega[a].0.total_cmp(&sp.omega[b].0));
    if let Some(p) =
        order.windows(2).find(|p| sp.omega[p[0]].0.to_bits() == sp.omega[p[1]].0.to_bits())
    {
        let (w, line) = sp.omega[p[1]];
        return Err(ReadError::at(
            line,
            ReadErrorKind::Invalid {
                what: "frequency".into(),
                detail: format!("{} rad/s appears twice", text::show(w)),
            },
        ));
    }
    let n_freqs = order.len();
    let mut added_mass = Coefficients::zeros(NDOF, n_freqs);
    let mut damping = Coefficients::zeros(NDOF, n_freqs);
    for (f, &src) in order.iter().enumerate() {
        for i in 0..NDOF {
            for k in 0..NDOF {
                added_mass.set(i, k, f, sp.added_mass[src * NDOF * NDOF + i * NDOF + k]);
                damping.set(i, k, f, sp.damping[src * NDOF * NDOF + i * NDOF + k]);
            }
        }
    }
    let has_data = (0..NDOF * NDOF)
        .map(|c| {
            let (i, k) = (c / NDOF, c % NDOF);
            added_mass.coupling(i, k).iter().chain(damping.coupling(i, k)).any(|&v| v != 0.0)
        })
        .collect();

    let mut warnings = Vec::new();
    if let Some(line) = heading_dependent {
        warnings.push(Warning {
            line: Some(line),
            code: WarningCode::HeadingDependent,
            message: "added mass or damping differ between headings; the first heading's values were used".into(),
        });
    }
    if let Some(line) = additional_nonzero {
        warnings.push(Warning {
            line: Some(line),
            code: WarningCode::AdditionalMatricesIgnored,
            message: "the version-2 additional added-mass/damping matrices are nonzero; only the first matrices are in the database".into(),
        });
    }
    let ship = info[2].split_once(':').map_or("", |(_, n)| n.trim());
    let mut metadata = vec![
        ("veres_version".to_string(), version.to_string()),
        (
            "run_info".into(),
            info.iter().filter(|l| !l.is_empty()).cloned().collect::<Vec<_>>().join(" | "),
        ),
        ("lpp".into(), text::show(main[0])),
        ("breadth".into(), text::show(main[1])),
        ("draught".into(), text::show(main[2])),
        ("lcg".into(), text::show(cg[0])),
        ("vcg".into(), text::show(cg[1])),
        (
            "speeds".into(),
            speeds.iter().map(|s| text::show(s.speed)).collect::<Vec<_>>().join(", "),
        ),
        ("speed_used".into(), text::show(sp.speed)),
        ("speed_line".into(), sp.line.to_string()),
        ("headings".into(), nhead.to_string()),
        ("heading_used".into(), first_heading.map_or("none".into(), text::show)),
        ("roll_damping_lines".into(), if roll_line == Some(true) { "yes" } else { "no" }.into()),
        (
            "axes".into(),
            "VERES: x to the stern, y to starboard, z up (see convention::veres_to_fossen)".into(),
        ),
        ("depth".into(), "not recorded in the .re7".into()),
    ];
    if version == 2 {
        for (name, v) in ["sinkage", "trim", "xmtn", "zmtn"].iter().zip(&sp.extra) {
            metadata.push((name.to_string(), text::show(*v)));
        }
    } else if !sp.extra.is_empty() {
        metadata.push((
            "speed_line_values".into(),
            sp.extra.iter().map(|v| text::show(*v)).collect::<Vec<_>>().join(" "),
        ));
    }
    if let Some(extra) = extra {
        metadata.push((
            "version2_info".into(),
            extra.iter().map(|v| text::show(*v)).collect::<Vec<_>>().join(" "),
        ));
    }
    Ok(HydroDatabase {
        omega: order.iter().map(|&f| sp.omega[f].0).collect(),
        added_mass,
        damping,
        a_inf: None,
        a_zero: None,
        rho,
        g,
        depth: None,
        forward_speed: sp.speed,
        bodies: vec![if ship.is_empty() { "Ship".to_string() } else { ship.to_string() }],
        dof_labels: HydroDatabase::dof_labels_for_bodies(1, NDOF),
        has_data,
        source: Source { path: None, format: Format::Veres, rho_source: None, metadata },
        warnings,
    })
}

/// The coefficients of one speed at the first heading.
#[derive(Debug)]
struct Speed {
    speed: f64,
    line: usize,
    extra: Vec<f64>,
    /// Frequency and its line, in file order.
    omega: Vec<(f64, usize)>,
    /// 36 values per frequency, row-major `(i, k)`.
    added_mass: Vec<f64>,
    damping: Vec<f64>,
}

/// "Version N" on the first line.
fn version_in(line: &str) -> Option<u32> {
    let pos = line.to_ascii_lowercase().find("version")?;
    let digits: String =
        line[pos + 7..].trim_start().chars().take_while(char::is_ascii_digit).collect();
    digits.parse().ok()
}

/// Non-blank lines after the run information.
struct Cursor<'a> {
    lines: Vec<(usize, &'a str)>,
    pos: usize,
    /// Line number reported at the end of the file.
    end_line: usize,
}

impl Cursor<'_> {
    /// The next line as numbers, `n` of them when given (at least one otherwise).
    fn numbers(
        &mut self,
        n: Option<usize>,
        what: &dyn Fn() -> String,
    ) -> Result<(usize, Vec<f64>), ReadError> {
        let Some(&(line, textline)) = self.lines.get(self.pos) else {
            return Err(ReadError::at(
                self.end_line,
                ReadErrorKind::Syntax { expected: what(), found: "end of file".into() },
            ));
        };
        self.pos += 1;
        let tokens: Vec<&str> = textline.split_whitespace().collect();
        if let Some(n) = n
            && tokens.len() != n
        {
            return Err(ReadError::at(
                line,
                ReadErrorKind::Syntax {
                    expected: format!("{n} numbers ({})", what()),
                    found: tokens.len().to_string(),
                },
            ));
        }
        let mut values = Vec::with_capacity(tokens.len());
        for t in tokens {
            match text::parse_f64(t) {
                Some(v) if v.is_finite() => values.push(v),
                // Build the description only on failure: this runs for every line of the file.
                _ => return Err(text::number(t, line, &what()).expect_err("not a finite number")),
            }
        }
        Ok((line, values))
    }

    /// Token count of the line `ahead` lines after the next one.
    fn peek_count(&self, ahead: usize) -> Option<usize> {
        self.lines.get(self.pos + ahead).map(|(_, l)| l.split_whitespace().count())
    }
}
