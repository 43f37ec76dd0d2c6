//! Reader of WAMIT's added-mass and damping file `<root>.1`, with the `<root>.out` log and the
//! `<root>.cfg` configuration beside it when present.
//!
//! What the file holds (WAMIT manual §4; seen in MSS `fpso.1` and OpenFAST `spar.1`):
//! - No header (unless `NUMHDR=1`, then one text line, skipped here), whitespace-separated rows
//!   `PER I J Ā B̄` in Fortran `E` format; `D` exponents and tabs are accepted too.
//! - `PER = -1` is the infinite period (ω = 0) and `PER = 0` the zero period (ω = ∞); those rows
//!   have four columns (no damping) and become [`HydroDatabase::a_zero`] and
//!   [`HydroDatabase::a_inf`]. They are flags, so they keep this meaning whatever `IPEROUT` is.
//! - `IPEROUT` (or `IPERIO`) in the `.cfg` says what a positive first column is: 1 = period in s
//!   (the default), 2 = frequency in rad/s. Wavenumber outputs (3, 4) and wavelengths (5) are
//!   rejected as unsupported rather than guessed.
//! - Rows come in any order (MSS `fpso.1` has ascending periods, OpenFAST `spar.1` descending):
//!   they are grouped by unique `PER` and sorted by ω. Pairs `(I, J)` absent from the file are
//!   0 and marked as carrying no data ([`HydroDatabase::has_data`]).
//! - `I, J` run to `6·NBODY`, then generalised modes. `I` is the force mode and `J` the motion
//!   mode (WAMIT's `A_ij`: force in mode i per unit acceleration in mode j), the database's
//!   `(i, k)` order. Axes are WAMIT's (z up), unchanged; see [`crate::convention`].
//!
//! Dimensionalisation (WAMIT manual §4.2; HydroDyn `WAMIT.f90`; MSS `wamit2vessel.m`), with
//! ρ the density option (default 1025 kg/m³, always recorded in [`HydroDatabase::rho`]) and
//! L = `ULEN`, the "Length scale" of the `.out`:
//!
//! A_ij = Ā_ij ρ Lᵏ,  B_ij = B̄_ij ρ ω Lᵏ,  k = 3 + (i is a rotation) + (j is a rotation),
//!
//! so k = 3 for translation–translation, 4 for mixed, 5 for rotation–rotation couplings. A
//! generalised mode (index above `6·NBODY`) counts as a translation in this rule and is accepted
//! only with L = 1, as HydroDyn does, because its normalisation depends on the user's mode shape.
//!
//! `NBODY` comes from the `.out` (one `XBODY =` line per body) or [`WamitOptions::nbody`];
//! without either, every index is taken as a rigid-body mode of `⌈max(I, J)/6⌉` bodies.
//!
//! HAMS writes its results in this format to `<project>/Output/Wamit_format/Buoy.1`, with no
//! `.out` or `.cfg`; what its first column holds is `Output_frequency_type` in
//! `<project>/Input/ControlFile.in`, which is read when the `.1` lies in a `Wamit_format`
//! directory of that layout ([`parse_hams_control`]; HAMS `InputFiles.f90`, `ImplementSubs.f90`
//! and `PotentWavForce.f90`, and the files of HAMS runs in `tests/data/hams/`):
//! - 1 the infinite-depth wavenumber ν = ω²/g, 2 the wavenumber k of the water depth h
//!   (ω² = g k tanh kh), 3 the frequency in rad/s, 4 the period in s, 5 the wavelength 2π/k, with
//!   the control file's `Waterdepth` (a depth ≤ 0 is infinite) and HAMS's own gravity: 9.80665
//!   m/s², but 9.807 in its finite-depth dispersion solver (so for k and 2π/k of a finite depth).
//! - The limits are flagged by the value the column would take there: 0 is ω = 0 and -1 ω = ∞
//!   for the types that grow with ω (1–3), -1 is ω = 0 and 0 is ω = ∞ for the period and the
//!   wavelength (4, 5, as in WAMIT).
//! - The coefficients are Ā = A/ρ and B̄ = B/(ρω) with HAMS's ρ = 1025 kg/m³: WAMIT's rule with
//!   L = 1, which is the length scale taken (no `ulen-assumed` warning).
//! - HAMS computes the ω = 0 and ω = ∞ rows with the Green function of infinite depth whatever
//!   the water depth (`FINGREEN3D` takes the source and its free-surface image alone there; the
//!   rows of the 20 m fixture equal those of the infinite-depth one to every printed digit),
//!   and its finite-depth rows need not tend to them: on the 20 m fixture they lie 10 % (heave)
//!   to 28 % (roll) above the infinite-depth rows at 3 rad/s, where kh ≈ 18, and with those rows
//!   as A∞ roll and pitch fit to R² 0.88. For a finite depth they are left out, with a
//!   `hams-deep-limits` warning, so that A∞ is estimated from the rows it goes with.
//!
//! Options still win over what the files say (`iperout` keeps WAMIT's meaning then).

use std::f64::consts::PI;
use std::path::{Component, Path, PathBuf};

use crate::database::{Format, HydroDatabase, Source, Warning, WarningCode};
use crate::error::{ReadError, ReadErrorKind};
use crate::table::{self, DuplicateTally, Freq, LongTable};
use crate::text;

#[cfg(test)]
mod tests;

/// Options of the WAMIT reader. Values given here override what the `.out` and `.cfg` say.
#[derive(Debug, Clone, PartialEq)]
pub struct WamitOptions {
    /// Water density used to dimensionalise, kg/m³ (WAMIT files do not record it). Default 1025.
    pub rho: f64,
    /// Length scale `ULEN` in m; `None`: from the `.out`, else 1 (with a `ulen-assumed` warning).
    pub ulen: Option<f64>,
    /// Gravity in m/s²; `None`: from the `.out`, else 9.81. Only recorded: the `.1` coefficients
    /// do not depend on it.
    pub g: Option<f64>,
    /// Meaning of the first column (1 = period in s, 2 = frequency in rad/s); `None`: from the
    /// `.cfg` (`IPEROUT`, else `IPERIO`), else 1.
    pub iperout: Option<u8>,
    /// Number of bodies; `None`: from the `.out`, else `⌈max(I, J)/6⌉`.
    pub nbody: Option<usize>,
}

impl Default for WamitOptions {
    fn default() -> Self {
        WamitOptions { rho: 1025.0, ulen: None, g: None, iperout: None, nbody: None }
    }
}

/// Facts read from a WAMIT `.out` log.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct OutInfo {
    /// `ULEN`, from the "Length scale:" line, m.
    pub ulen: Option<f64>,
    /// From the "Gravity:" line, m/s².
    pub g: Option<f64>,
    /// From the "Water depth:" line: `Some(None)` for "infinite", `Some(Some(h))` for h metres.
    pub depth: Option<Option<f64>>,
    /// Number of bodies (`XBODY =` lines before the first result), when any was seen.
    pub nbody: Option<usize>,
    /// WAMIT version, from the "WAMIT  Version" banner.
    pub version: Option<String>,
}

/// Facts read from a WAMIT `.cfg` configuration file.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct CfgInfo {
    /// `IPEROUT`, or `IPERIO` (which sets both input and output) when `IPEROUT` is absent.
    pub iperout: Option<u8>,
    /// `NUMHDR`: whether output files start with a header line.
    pub numhdr: Option<bool>,
}

/// Facts read from a HAMS `ControlFile.in`.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct HamsControl {
    /// `Output_frequency_type`: what the first column of the `.1` holds (1 infinite-depth
    /// wavenumber, 2 wavenumber, 3 frequency, 4 period, 5 wavelength).
    pub output_frequency_type: Option<u8>,
    /// `Waterdepth`: `Some(None)` for infinite depth (HAMS takes a depth ≤ 0 so), `Some(Some(h))`
    /// for h metres.
    pub depth: Option<Option<f64>>,
}

/// HAMS's gravity (`WavDynMods.f90`), which its infinite-depth wavenumbers and wavelengths are
/// computed with.
pub const HAMS_GRAVITY: f64 = 9.80665;

/// The gravity of HAMS's finite-depth dispersion solver (`DISPERSION` in `WavDynSubs.f90`), which
/// its wavenumbers and wavelengths of a finite depth are computed with: not [`HAMS_GRAVITY`], so
/// converting them back with that would move ω by 1.8e-5 of itself.
pub const HAMS_DISPERSION_GRAVITY: f64 = 9.807;

/// Reads `<root>.1`, looking beside it for `<root>.out` (ULEN, gravity, depth, NBODY) and
/// `<root>.cfg` (IPEROUT), or for HAMS's `ControlFile.in` (see the module docs). `options`
/// override them.
///
/// # Errors
/// As [`parse`], with the path attached; [`ReadErrorKind::Io`] when a file exists but cannot be
/// read; errors in the `.out` or `.cfg` name that file.
pub fn read(path: &Path, options: &WamitOptions) -> Result<HydroDatabase, ReadError> {
    let text = text::read_text(path)?;
    let beside = (!text::is_stdin(path)).then_some(path);
    crate::text::attach_path(&text::display_path(path), parse_beside(&text, beside, options))
}

/// Parses the text of a `.1` file read from `path`, with the `<root>.out` and `<root>.cfg`
/// beside `path` when they exist (`None`: standard input, nothing beside it). Errors in the
/// `.1` itself carry no path (the caller adds it); errors in the `.out` or `.cfg` name that
/// file.
///
/// # Errors
/// As [`parse`] and [`read`].
pub fn parse_beside(
    text: &str,
    path: Option<&Path>,
    options: &WamitOptions,
) -> Result<HydroDatabase, ReadError> {
    let mut ctx = Context::from_options(options);
    if let Some(out_path) = path.and_then(|p| sibling(p, "out")) {
        let out = read_out(&out_path)?;
        ctx.metadata.push(("out_file".into(), out_path.display().to_string()));
        ctx.out_file = Some(out_path.display().to_string());
        ctx.apply_out(&out, options);
    }
    if let Some(cfg_path) = path.and_then(|p| sibling(p, "cfg")) {
        let cfg = parse_cfg(&text::read_text(&cfg_path)?).map_err(|e| e.with_path(&cfg_path))?;
        ctx.metadata.push(("cfg_file".into(), cfg_path.display().to_string()));
        ctx.apply_cfg(&cfg, options);
    }
    if let Some(control_path) = path.and_then(hams_control_file) {
        let control = parse_hams_control(&text::read_text(&control_path)?)
            .map_err(|e| e.with_path(&control_path))?;
        ctx.apply_hams(&control, &control_path, options)?;
    }
    parse_with(text, ctx)
}

/// Parses the text of a `.1` file with `options` only (no `.out` / `.cfg`): ULEN defaults to 1
/// (with a `ulen-assumed` warning), gravity to 9.81, IPEROUT to 1.
///
/// # Errors
/// - [`ReadErrorKind::Empty`] when there is no row;
/// - [`ReadErrorKind::Syntax`] for a wrong column count or a token that is not a number
///   (`line 3: expected 5 columns \`PER I J A B\`, found 3`);
/// - [`ReadErrorKind::NonFinite`] for NaN or infinite values;
/// - [`ReadErrorKind::Invalid`] for negative periods other than -1, index 0, or bad options;
/// - [`ReadErrorKind::Inconsistent`] for repeated `(PER, I, J)` rows with different values
///   (identical repeats are a `duplicate-row` warning);
/// - [`ReadErrorKind::Unsupported`] for IPEROUT 3, 4, 5 and for generalised modes with ULEN ≠ 1.
///
/// # Examples
/// ```
/// use fdi_io::wamit::{parse, WamitOptions};
/// let text = " -1.0  3  3  1.0\n  0.0  3  3  0.5\n  6.283185307179586  3  3  0.6  0.1\n";
/// let db = parse(text, &WamitOptions::default())?;
/// assert_eq!(db.omega.len(), 1);
/// assert!((db.omega[0] - 1.0).abs() < 1e-12);
/// assert!((db.added_mass.get(2, 2, 0) - 0.6 * 1025.0).abs() < 1e-9);
/// assert!((db.a_inf.as_ref().unwrap().get(2, 2) - 0.5 * 1025.0).abs() < 1e-9);
/// # Ok::<(), fdi_io::ReadError>(())
/// ```
pub fn parse(text: &str, options: &WamitOptions) -> Result<HydroDatabase, ReadError> {
    parse_with(text, Context::from_options(options))
}

/// The facts of the `.out` at `path` ([`parse_out`]), read from its header alone when the
/// header gives all four values (version, length scale, gravity, water depth): a log is mostly
/// results, megabytes of them beside a `.1` of kilobytes, and they are neither read nor
/// decoded. Bodies are then counted in the header, where WAMIT lists them. A header that leaves
/// a value unanswered (or a log without a "Wave period" line) is read whole.
fn read_out(path: &Path) -> Result<OutInfo, ReadError> {
    // The header's facts, kept when they answer every value; a header that fails to parse
    // reads on too, and the whole log's parse (which reads the header first) reports it.
    let answered = std::cell::Cell::new(None);
    let text = text::read_text_head(path, |bytes| {
        let end = out_header_end(bytes)?;
        let info = parse_out(&String::from_utf8_lossy(&bytes[..end])).ok()?;
        (0..OutInfo::VALUES).all(|which| info.has(which)).then(|| answered.set(Some(info)))?;
        Some(end)
    })?;
    match answered.take() {
        Some(info) => Ok(info),
        None => parse_out(&text).map_err(|e| e.with_path(path)),
    }
}

/// Where the header of a `.out` ends: after the line of its first "Wave period".
fn out_header_end(bytes: &[u8]) -> Option<usize> {
    let pos = memchr::memmem::find(bytes, b"Wave period")?;
    memchr::memchr(b'\n', &bytes[pos..]).map(|p| pos + p + 1)
}

/// Extracts ULEN, gravity, depth, NBODY and the version from the text of a `.out` log.
///
/// Each value is the first one the log gives (a label with no value after it on its line is
/// passed over). The header, up to the first "Wave period" line, is read line by line; the
/// results after it (nearly all of a log) are only searched for what the header left
/// unanswered and for further "Body number" lines, so a long log costs a few byte scans.
///
/// # Errors
/// [`ReadErrorKind::Syntax`] or [`ReadErrorKind::Invalid`] when a "Length scale", "Gravity" or
/// "Water depth" line holds no positive finite number.
pub fn parse_out(text: &str) -> Result<OutInfo, ReadError> {
    let labels = OutLabels::new();
    let mut info = OutInfo::default();
    let mut xbody_lines = 0usize;
    let mut max_body_number = 0usize;
    // The header ends with the first "Wave period" line (included: it is read like the others).
    let header_len = labels.wave_period.find(text.as_bytes()).map_or(text.len(), |pos| {
        memchr::memchr(b'\n', &text.as_bytes()[pos..]).map_or(text.len(), |p| pos + p + 1)
    });
    let (header, tail) = text.split_at(header_len);
    for (line_no, line) in text::lines(header) {
        for (which, label) in labels.values.iter().enumerate() {
            if !info.has(which)
                && let Some(v) = token_after(label, line)
            {
                info.set(which, v, line_no)?;
            }
        }
        // Bodies are counted before the results, not on the "Wave period" line itself.
        if line.trim_start().starts_with("XBODY =")
            && labels.wave_period.find(line.as_bytes()).is_none()
        {
            xbody_lines += 1;
        }
        if let Some(n) = body_number(&labels.body_number, line) {
            max_body_number = max_body_number.max(n);
        }
    }
    if !tail.is_empty() {
        let first_line = 1 + memchr::memchr_iter(b'\n', header.as_bytes()).count();
        // The values the header did not give, each at its first line with a value, taken in
        // the order of the lines (and of the labels on one line), as a line-by-line reading would.
        let mut found: Vec<(usize, usize, &str)> = Vec::new();
        for (which, label) in labels.values.iter().enumerate() {
            if info.has(which) {
                continue;
            }
            let hit = label.finder.find_iter(tail.as_bytes()).find_map(|pos| {
                token_after(label, line_at(tail, pos)).map(|v| (line_start(tail, pos), v))
            });
            if let Some((start, v)) = hit {
                found.push((start, which, v));
            }
        }
        found.sort_unstable_by_key(|&(start, which, _)| (start, which));
        for (line_start, which, v) in found {
            let line_no =
                first_line + memchr::memchr_iter(b'\n', &tail.as_bytes()[..line_start]).count();
            info.set(which, v, line_no)?;
        }
        let mut line_end = 0;
        for pos in labels.body_number.finder.find_iter(tail.as_bytes()) {
            if pos < line_end {
                // Only the first "Body number" of a line counts.
                continue;
            }
            let line = line_at(tail, pos);
            line_end = line_start(tail, pos) + line.len();
            if let Some(n) = body_number(&labels.body_number, line) {
                max_body_number = max_body_number.max(n);
            }
        }
    }
    let nbody = xbody_lines.max(max_body_number);
    info.nbody = (nbody > 0).then_some(nbody);
    Ok(info)
}

/// A label of the `.out` and its precomputed searcher.
struct OutLabel {
    text: &'static str,
    finder: memchr::memmem::Finder<'static>,
}

impl OutLabel {
    fn new(text: &'static str) -> Self {
        OutLabel { text, finder: memchr::memmem::Finder::new(text) }
    }
}

/// The labels [`parse_out`] looks for.
struct OutLabels {
    /// Version, length scale, gravity, water depth: the order of [`OutInfo::has`].
    values: [OutLabel; OutInfo::VALUES],
    wave_period: memchr::memmem::Finder<'static>,
    body_number: OutLabel,
}

impl OutLabels {
    fn new() -> Self {
        OutLabels {
            values: [
                OutLabel::new("WAMIT  Version"),
                OutLabel::new("Length scale:"),
                OutLabel::new("Gravity:"),
                OutLabel::new("Water depth:"),
            ],
            wave_period: memchr::memmem::Finder::new("Wave period"),
            body_number: OutLabel::new("Body number: N="),
        }
    }
}

impl OutInfo {
    /// The number of values [`OutInfo::has`] tells about.
    const VALUES: usize = 4;

    /// Whether value `which` (in the order of [`OutLabels::values`]) is known.
    fn has(&self, which: usize) -> bool {
        match which {
            0 => self.version.is_some(),
            1 => self.ulen.is_some(),
            2 => self.g.is_some(),
            _ => self.depth.is_some(),
        }
    }

    /// Records `value`, the token after label `which` on line `line_no`.
    fn set(&mut self, which: usize, value: &str, line_no: usize) -> Result<(), ReadError> {
        match which {
            0 => self.version = Some(value.to_string()),
            1 => self.ulen = Some(text::positive_number(value, line_no, "length scale")?),
            2 => self.g = Some(text::positive_number(value, line_no, "gravity")?),
            _ => {
                self.depth = Some(if value.eq_ignore_ascii_case("infinite") {
                    None
                } else {
                    Some(text::positive_number(value, line_no, "water depth")?)
                });
            }
        }
        Ok(())
    }
}

/// The first token after `label` on `line`.
fn token_after<'a>(label: &OutLabel, line: &'a str) -> Option<&'a str> {
    let pos = label.finder.find(line.as_bytes())?;
    line.get(pos + label.text.len()..)?.split_whitespace().next()
}

/// The body number of a "Body number: N=" line, when it is one within the DOF bound.
fn body_number(label: &OutLabel, line: &str) -> Option<usize> {
    let n = token_after(label, line)?.parse::<usize>().ok()?;
    (n <= text::MAX_DOFS / 6).then_some(n)
}

/// The byte offset in `text` of the start of the line holding offset `pos`.
fn line_start(text: &str, pos: usize) -> usize {
    memchr::memrchr(b'\n', &text.as_bytes()[..pos]).map_or(0, |p| p + 1)
}

/// The line of `text` holding offset `pos` (without its `\n` or `\r\n`).
fn line_at(text: &str, pos: usize) -> &str {
    let start = line_start(text, pos);
    let end = memchr::memchr(b'\n', &text.as_bytes()[pos..]).map_or(text.len(), |p| pos + p);
    let line = text.get(start..end).unwrap_or("");
    line.strip_suffix('\r').unwrap_or(line)
}

/// Extracts `IPEROUT` (or `IPERIO`) and `NUMHDR` from the text of a `.cfg` file (`KEY=value`
/// lines; keys are case-insensitive, text after `!` is a comment).
///
/// # Errors
/// [`ReadErrorKind::Syntax`] when one of those keys has a value that is not a small integer.
pub fn parse_cfg(text: &str) -> Result<CfgInfo, ReadError> {
    let mut info = CfgInfo::default();
    let mut iperio = None;
    for (line_no, line) in text::lines(text) {
        let line = line.split('!').next().unwrap_or("");
        let Some((key, value)) = line.split_once('=') else { continue };
        let key = key.trim().to_ascii_uppercase();
        if !matches!(key.as_str(), "IPEROUT" | "IPERIO" | "NUMHDR") {
            continue;
        }
        let value = value.split_whitespace().next().unwrap_or("");
        let parsed = small_integer(value, line_no, &key)?;
        match key.as_str() {
            "IPEROUT" => info.iperout = Some(parsed),
            "IPERIO" => iperio = Some(parsed),
            _ => info.numhdr = Some(parsed != 0),
        }
    }
    if info.iperout.is_none() {
        info.iperout = iperio;
    }
    Ok(info)
}

/// Extracts `Output_frequency_type` and `Waterdepth` from the text of a HAMS `ControlFile.in`
/// (lines `Key value`, the key case-insensitive, Fortran `D` exponents accepted).
///
/// # Errors
/// [`ReadErrorKind::Syntax`] when one of those keys has a value that is not a number (an
/// integer for `Output_frequency_type`).
pub fn parse_hams_control(text: &str) -> Result<HamsControl, ReadError> {
    let mut info = HamsControl::default();
    for (line_no, line) in text::lines(text) {
        let mut tokens = line.split_whitespace();
        let (Some(key), value) = (tokens.next(), tokens.next().unwrap_or("")) else { continue };
        if key.eq_ignore_ascii_case("Output_frequency_type") && info.output_frequency_type.is_none()
        {
            info.output_frequency_type =
                Some(small_integer(value, line_no, "Output_frequency_type")?);
        } else if key.eq_ignore_ascii_case("Waterdepth") && info.depth.is_none() {
            let h = text::number(value, line_no, "Waterdepth")?;
            info.depth = Some((h > 0.0).then_some(h));
        }
    }
    Ok(info)
}

/// The small integer value of configuration key `key` at `line_no`.
fn small_integer(value: &str, line_no: usize, key: &str) -> Result<u8, ReadError> {
    value.parse().map_err(|_| {
        ReadError::at(
            line_no,
            ReadErrorKind::Syntax {
                expected: format!("an integer value of {key}"),
                found: format!("`{}`", text::clip(value)),
            },
        )
    })
}

/// `<project>/Input/ControlFile.in` for a `.1` at `<project>/Output/Wamit_format/NAME.1`, the
/// layout HAMS writes, when that file exists.
fn hams_control_file(path: &Path) -> Option<PathBuf> {
    // Named as the `.1` is when its path holds the directories plainly; otherwise (`Buoy.1`
    // read from inside `Wamit_format`, a path through `..`) from the canonical path.
    let plain = path.components().all(|c| matches!(c, Component::Normal(_) | Component::RootDir));
    let lexical = path.parent().and_then(Path::parent).and_then(Path::parent);
    let file = match lexical {
        Some(_) if plain => path.to_path_buf(),
        _ => path.canonicalize().ok()?,
    };
    let wamit_format = file.parent()?;
    let name = wamit_format.file_name()?.to_str()?;
    if !name.eq_ignore_ascii_case("Wamit_format") {
        return None;
    }
    let control = wamit_format.parent()?.parent()?.join("Input").join("ControlFile.in");
    control.is_file().then_some(control)
}

/// The files of the same run beside a WAMIT `.1` file that exist: `<root>.out`, `<root>.cfg`
/// (both read with it) and `<root>.hst` (hydrostatics), in either case of the extension, and
/// HAMS's `ControlFile.in` for a `.1` in HAMS's layout. A front end protects them from being
/// overwritten by an output.
pub fn companion_files(path: &Path) -> Vec<PathBuf> {
    let mut files: Vec<PathBuf> =
        ["out", "cfg", "hst"].into_iter().filter_map(|ext| sibling(path, ext)).collect();
    files.extend(hams_control_file(path));
    files
}

/// `<root>.<ext>` (or upper-case `<ext>`) beside `path`, when it exists.
fn sibling(path: &Path, ext: &str) -> Option<PathBuf> {
    [ext.to_string(), ext.to_ascii_uppercase()]
        .into_iter()
        .map(|e| path.with_extension(e))
        .find(|p| p.is_file())
}

/// Settings with where each came from, before the rows are read.
#[derive(Debug)]
struct Context {
    rho: f64,
    ulen: Option<(f64, &'static str)>,
    g: Option<(f64, &'static str)>,
    iperout: Option<(u8, &'static str)>,
    /// HAMS's `Output_frequency_type`, when a control file was read and no option overrides it.
    hams_type: Option<u8>,
    /// Whether a HAMS control file was read.
    hams: bool,
    nbody: Option<(usize, &'static str)>,
    depth: Option<f64>,
    depth_known: bool,
    /// The `.out` read, for messages.
    out_file: Option<String>,
    metadata: Vec<(String, String)>,
    warnings: Vec<Warning>,
}

impl Context {
    fn from_options(options: &WamitOptions) -> Self {
        Context {
            rho: options.rho,
            ulen: options.ulen.map(|v| (v, "option")),
            g: options.g.map(|v| (v, "option")),
            iperout: options.iperout.map(|v| (v, "option")),
            hams_type: None,
            hams: false,
            nbody: options.nbody.map(|v| (v, "option")),
            depth: None,
            depth_known: false,
            out_file: None,
            metadata: Vec::new(),
            warnings: Vec::new(),
        }
    }

    fn apply_out(&mut self, out: &OutInfo, options: &WamitOptions) {
        if let Some(v) = &out.version {
            self.metadata.push(("wamit_version".into(), v.clone()));
        }
        if let Some(l) = out.ulen {
            match options.ulen {
                None => self.ulen = Some((l, ".out")),
                Some(o) if o.to_bits() != l.to_bits() => self.warnings.push(Warning {
                    line: None,
                    code: WarningCode::UlenOverridden,
                    message: format!(
                        "the .out gives length scale {}, the option {} was used",
                        text::show(l),
                        text::show(o)
                    ),
                }),
                Some(_) => {}
            }
        }
        if let (Some(g), None) = (out.g, options.g) {
            self.g = Some((g, ".out"));
        }
        if let (Some(n), None) = (out.nbody, options.nbody) {
            self.nbody = Some((n, ".out"));
        }
        if let Some(depth) = out.depth {
            self.depth = depth;
            self.depth_known = true;
        }
    }

    fn apply_cfg(&mut self, cfg: &CfgInfo, options: &WamitOptions) {
        if let (Some(v), None) = (cfg.iperout, options.iperout) {
            self.iperout = Some((v, ".cfg"));
        }
    }

    /// What a HAMS control file says: the first column (unless an `iperout` option or a `.cfg`
    /// already says), the depth, HAMS's gravity and the length scale 1 (unless options say).
    fn apply_hams(
        &mut self,
        control: &HamsControl,
        control_path: &Path,
        options: &WamitOptions,
    ) -> Result<(), ReadError> {
        self.hams = true;
        self.metadata.push(("hams_control_file".into(), control_path.display().to_string()));
        if let (Some(t), None) = (control.output_frequency_type, self.iperout) {
            if !(1..=5).contains(&t) {
                return Err(ReadError::new(ReadErrorKind::Unsupported(format!(
                    "HAMS Output_frequency_type {t} (HAMS defines 1 = infinite-depth wavenumber, \
                     2 = wavenumber, 3 = frequency, 4 = period, 5 = wavelength)"
                )))
                .with_path(control_path));
            }
            self.hams_type = Some(t);
        }
        if let Some(depth) = control.depth {
            self.depth = depth;
            self.depth_known = true;
        }
        if options.g.is_none() {
            self.g = Some((HAMS_GRAVITY, "HAMS"));
        }
        if options.ulen.is_none() {
            self.ulen = Some((1.0, "HAMS"));
        }
        Ok(())
    }

    /// What the first column holds, from the options and files read, with its metadata value
    /// (WAMIT's `IPEROUT`, or a description of HAMS's type) and where that came from.
    fn first_column(&self) -> Result<(FirstColumn, String, &'static str), ReadError> {
        if let Some(t) = self.hams_type {
            // HAMS's own two constants, unless a gravity option replaces both.
            let g = self.g.map_or(HAMS_GRAVITY, |(g, _)| g);
            let dispersion = match (self.depth, self.g) {
                (None, _) => Dispersion { g, depth: None },
                (Some(h), Some((g, "option"))) => Dispersion { g, depth: Some(h) },
                (Some(h), _) => Dispersion { g: HAMS_DISPERSION_GRAVITY, depth: Some(h) },
            };
            let column = match t {
                1 => FirstColumn::DeepWavenumber { g },
                2 => FirstColumn::Wavenumber(dispersion),
                3 => FirstColumn::Frequency { hams: true },
                4 => FirstColumn::Period,
                _ => FirstColumn::Wavelength(dispersion),
            };
            let (what, unit) = column.describe();
            let shown = format!("{what} in {unit} (HAMS Output_frequency_type {t})");
            return Ok((column, shown, "ControlFile.in"));
        }
        let (iperout, source) = self.iperout.unwrap_or((1, "default"));
        match iperout {
            1 => Ok((FirstColumn::Period, iperout.to_string(), source)),
            2 => Ok((FirstColumn::Frequency { hams: false }, iperout.to_string(), source)),
            _ => {
                let meaning = match iperout {
                    3 => "infinite-depth nondimensional wavenumber KL",
                    4 => "finite-depth nondimensional wavenumber",
                    5 => "wavelength",
                    _ => "not defined by WAMIT",
                };
                Err(ReadError::new(ReadErrorKind::Unsupported(format!(
                    "IPEROUT {iperout} ({meaning}; this reader handles 1 = period in s and 2 = frequency in rad/s)"
                ))))
            }
        }
    }
}

/// What the positive values of a `.1` file's first column are, and how its limits are flagged.
#[derive(Debug, Clone, Copy, PartialEq)]
enum FirstColumn {
    /// The period in s (WAMIT `IPEROUT` 1, HAMS 4).
    Period,
    /// The frequency in rad/s (WAMIT `IPEROUT` 2; `hams`: HAMS 3, whose limit flags are those of
    /// a frequency, 0 at ω = 0 and -1 at ω = ∞).
    Frequency { hams: bool },
    /// HAMS 1: ν = ω²/g, 1/m.
    DeepWavenumber { g: f64 },
    /// HAMS 2: the wavenumber k, 1/m, ω² = g k tanh kh.
    Wavenumber(Dispersion),
    /// HAMS 5: the wavelength 2π/k, m.
    Wavelength(Dispersion),
}

/// The dispersion relation a wavenumber was computed with: ω² = g k tanh kh, or g k for an
/// infinite depth (`None`).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Dispersion {
    g: f64,
    depth: Option<f64>,
}

impl Dispersion {
    /// ω for the wavenumber `k`.
    fn omega(self, k: f64) -> f64 {
        (self.g * k * self.depth.map_or(1.0, |h| (k * h).tanh())).sqrt()
    }
}

impl FirstColumn {
    /// Whether the value flagging ω = 0 is 0 (and -1 flags ω = ∞): the columns that grow with ω
    /// in HAMS's files. Elsewhere -1 flags ω = 0 and 0 flags ω = ∞ (WAMIT's rule).
    fn zero_flag_is_zero(self) -> bool {
        matches!(
            self,
            FirstColumn::Frequency { hams: true }
                | FirstColumn::DeepWavenumber { .. }
                | FirstColumn::Wavenumber { .. }
        )
    }

    /// What the column is, and its unit, for messages.
    fn describe(self) -> (&'static str, &'static str) {
        match self {
            FirstColumn::Period => ("period", "s"),
            FirstColumn::Frequency { .. } => ("frequency", "rad/s"),
            FirstColumn::DeepWavenumber { .. } => ("infinite-depth wavenumber", "1/m"),
            FirstColumn::Wavenumber { .. } => ("wavenumber", "1/m"),
            FirstColumn::Wavelength { .. } => ("wavelength", "m"),
        }
    }

    /// ω for a positive value `v` of the column.
    fn omega(self, v: f64) -> f64 {
        match self {
            FirstColumn::Period => 2.0 * PI / v,
            FirstColumn::Frequency { .. } => v,
            FirstColumn::DeepWavenumber { g } => (g * v).sqrt(),
            FirstColumn::Wavenumber(dispersion) => dispersion.omega(v),
            FirstColumn::Wavelength(dispersion) => dispersion.omega(2.0 * PI / v),
        }
    }
}

/// The limit a flag value of the first column stands for: -1 or 0, which is ω = 0 and which
/// ω = ∞ as `column` says.
fn limit_flag(per: f64, column: FirstColumn) -> Option<Freq> {
    let (minus_one, zero) = if column.zero_flag_is_zero() {
        (Freq::Infinite, Freq::Zero)
    } else {
        (Freq::Zero, Freq::Infinite)
    };
    // Fortran prints the flags exactly (`-0.100000E+01`, `0.000000E+00`), so exact comparison
    // is what identifies them.
    #[allow(clippy::float_cmp)]
    let flag = if per == -1.0 {
        Some(minus_one)
    } else if per == 0.0 {
        Some(zero)
    } else {
        None
    };
    flag
}

/// Row classification by the first column.
fn classify(per: f64, column: FirstColumn, line: usize) -> Result<Freq, ReadError> {
    if let Some(flag) = limit_flag(per, column) {
        return Ok(flag);
    }
    let (what, unit) = column.describe();
    if per < 0.0 {
        let limit = match column {
            FirstColumn::Wavelength(_) => "the infinite wavelength",
            _ if column.zero_flag_is_zero() => "HAMS's flag of ω = ∞",
            _ => "the infinite period",
        };
        return Err(ReadError::at(
            line,
            ReadErrorKind::Invalid {
                what: what.into(),
                detail: format!(
                    "{} {unit} (the only negative value allowed is -1, {limit})",
                    text::show(per)
                ),
            },
        ));
    }
    let omega = column.omega(per);
    if !omega.is_finite() {
        return Err(ReadError::at(
            line,
            ReadErrorKind::Invalid {
                what: what.into(),
                detail: format!("{} {unit} gives no finite frequency", text::show(per)),
            },
        ));
    }
    Ok(Freq::Finite(omega))
}

fn parse_with(text: &str, mut ctx: Context) -> Result<HydroDatabase, ReadError> {
    if !(ctx.rho.is_finite() && ctx.rho > 0.0) {
        return Err(ReadError::new(ReadErrorKind::Invalid {
            what: "density".into(),
            detail: format!("{} kg/m³ (must be positive)", text::show(ctx.rho)),
        }));
    }
    if let Some((l, _)) = ctx.ulen
        && !(l.is_finite() && l > 0.0)
    {
        return Err(ReadError::new(ReadErrorKind::Invalid {
            what: "length scale".into(),
            detail: format!("{} m (must be positive)", text::show(l)),
        }));
    }
    // The first column's meaning: WAMIT's IPEROUT, or what HAMS's control file says.
    let (column, first_column, first_column_source) = ctx.first_column()?;
    let first_column_key = if ctx.hams_type.is_some() { "first_column" } else { "iperout" };

    let mut table = LongTable::default();
    let mut tally = DuplicateTally::default();
    let mut header: Option<String> = None;
    let mut seen_row = false;
    let mut limit_damping = None;
    for (line_no, line) in text::lines(text) {
        let mut tokens = [""; 5];
        let mut n = 0;
        for token in text::tokens(line) {
            if n < tokens.len() {
                tokens[n] = token;
            }
            n += 1;
        }
        if n == 0 {
            continue;
        }
        let first = text::parse_f64(tokens[0]);
        if !seen_row && header.is_none() && first.is_none() {
            // NUMHDR=1 writes one text line first.
            header = Some(text::clip(line));
            continue;
        }
        seen_row = true;
        let limit = first.and_then(|v| limit_flag(v, column)).is_some();
        if limit && !(4..=5).contains(&n) {
            return Err(ReadError::at(
                line_no,
                ReadErrorKind::Syntax {
                    expected: "4 columns `PER I J A`".into(),
                    found: n.to_string(),
                },
            ));
        }
        if !limit && n != 5 {
            return Err(ReadError::at(
                line_no,
                ReadErrorKind::Syntax {
                    expected: "5 columns `PER I J A B`".into(),
                    found: n.to_string(),
                },
            ));
        }
        let per = text::checked_number(tokens[0], first, line_no, "PER")?;
        let freq = classify(per, column, line_no)?;
        let i = text::dof_index(tokens[1], line_no, "I")?;
        let j = text::dof_index(tokens[2], line_no, "J")?;
        let a = text::number(tokens[3], line_no, "A")?;
        let b = if n == 5 { text::number(tokens[4], line_no, "B")? } else { 0.0 };
        let b = table::row_damping(b, limit, line_no, &mut limit_damping);
        if let Some(dup) = table.insert(freq, i - 1, j - 1, line_no, a, b) {
            let what = format!("row PER {} I {i} J {j}", text::show(per));
            table::duplicate(dup, line_no, &what, a, (!limit).then_some(b), &mut tally)?;
        }
    }
    if table.is_empty() {
        return Err(ReadError::new(ReadErrorKind::Empty));
    }

    let max_dof = table.max_dof();
    let (n_bodies, nbody_source) = match ctx.nbody {
        Some((n, source)) if n > 0 => (n.min(text::MAX_DOFS / 6), source),
        _ => (max_dof.div_ceil(6), "indices"),
    };
    let n_rigid = 6 * n_bodies;
    let n_dofs = n_rigid.max(max_dof);
    if nbody_source != "indices" && n_bodies > 1 && max_dof <= 6 * (n_bodies - 1) {
        // A body of the `.out` without a single row: a `.1` may omit zero couplings, or the
        // modes of a fixed body, but the `.out` of another run beside this `.1` looks the same;
        // the user must be told rather than handed silent zero-data DOFs.
        let from = match (nbody_source, &ctx.out_file) {
            (".out", Some(out)) => format!("{out} says"),
            _ => "the nbody option says".to_string(),
        };
        let first_empty = max_dof.div_ceil(6) + 1;
        let bodies = if first_empty == n_bodies {
            format!("body {n_bodies}")
        } else {
            format!("bodies {first_empty} to {n_bodies}")
        };
        ctx.warnings.push(Warning {
            line: None,
            code: WarningCode::BodyWithoutData,
            message: format!(
                "{from} NBODY = {n_bodies} ({n_rigid} DOFs) but the .1 has no row for DOFs {} to \
                 {n_rigid} ({bodies}); their couplings carry no data (check that the .out belongs \
                 to the same run)",
                6 * (first_empty - 1) + 1,
            ),
        });
    }
    let (ulen, ulen_source) = match ctx.ulen {
        Some(v) => v,
        None => {
            ctx.warnings.push(Warning {
                line: None,
                code: WarningCode::UlenAssumed,
                message: "no .out beside the file and no length-scale option: ULEN = 1 m assumed"
                    .into(),
            });
            (1.0, "assumed")
        }
    };
    if n_dofs > n_rigid && ulen.to_bits() != 1.0f64.to_bits() {
        return Err(ReadError::new(ReadErrorKind::Unsupported(format!(
            "generalised modes (indices {} to {n_dofs} above 6·NBODY = {n_rigid}) with length scale {} m; \
             their nondimensionalisation depends on the mode shape, so ULEN must be 1 (as in HydroDyn)",
            n_rigid + 1,
            text::show(ulen)
        ))));
    }
    let (g, g_source) = ctx.g.unwrap_or((9.81, "assumed"));

    let mut asm = table.assemble(n_dofs, |i, k| format!("({},{})", i + 1, k + 1))?;
    if let (true, Some(h)) = (ctx.hams, ctx.depth)
        && (asm.a_inf.is_some() || asm.a_zero.is_some())
    {
        // HAMS's Green function at ω = 0 and ω = ∞ is the source and its free-surface image
        // alone, without the seabed's images (`FINGREEN3D`), whatever the depth: not the one
        // of the finite frequencies.
        asm.a_inf = None;
        asm.a_zero = None;
        ctx.warnings.push(Warning {
            line: None,
            code: WarningCode::HamsDeepLimits,
            message: format!(
                "HAMS computes the ω = 0 and ω = ∞ rows with the Green function of infinite depth \
                 whatever the water depth ({} m here), not with that of the other rows: they were \
                 left out (fdi fit then estimates A∞ from the data)",
                text::show(h)
            ),
        });
    }
    // Dimensionalise: A = Ā ρ Lᵏ, B = B̄ ρ ω Lᵏ, k = 3 + rotations among (i, j).
    let is_rotation = |d: usize| d < n_rigid && d % 6 >= 3;
    let length_power =
        |i: usize, k: usize| 3 + i32::from(is_rotation(i)) + i32::from(is_rotation(k));
    for i in 0..n_dofs {
        for k in 0..n_dofs {
            let scale = ctx.rho * ulen.powi(length_power(i, k));
            for a in asm.added_mass.coupling_mut(i, k) {
                *a *= scale;
            }
            for (b, w) in asm.damping.coupling_mut(i, k).iter_mut().zip(&asm.omega) {
                *b *= scale * w;
            }
            for m in [asm.a_inf.as_mut(), asm.a_zero.as_mut()].into_iter().flatten() {
                m.set(i, k, m.get(i, k) * scale);
            }
        }
    }
    let all_finite = asm.added_mass.values.iter().chain(&asm.damping.values).all(|v| v.is_finite())
        && [&asm.a_inf, &asm.a_zero]
            .into_iter()
            .flatten()
            .all(|m| m.values.iter().all(|v| v.is_finite()));
    if !all_finite {
        return Err(ReadError::new(ReadErrorKind::NonFinite {
            what: "coefficients after dimensionalisation".into(),
            value: "overflow".into(),
        }));
    }

    let mut warnings = ctx.warnings;
    warnings.extend(tally.warning());
    if let Some(line) = limit_damping {
        warnings.push(Warning {
            line: Some(line),
            code: WarningCode::LimitDampingIgnored,
            message: "a PER = -1 or 0 row has a nonzero fifth column; damping at ω = 0 and ω = ∞ is taken as 0".into(),
        });
    }
    warnings.append(&mut asm.warnings);

    let mut metadata = vec![
        ("rho".to_string(), text::show(ctx.rho)),
        ("ulen".into(), text::show(ulen)),
        ("ulen_source".into(), ulen_source.into()),
        ("g_source".into(), g_source.into()),
        (first_column_key.into(), first_column),
        (format!("{first_column_key}_source"), first_column_source.into()),
        ("nbody".into(), n_bodies.to_string()),
        ("nbody_source".into(), nbody_source.into()),
    ];
    if n_dofs > n_rigid {
        metadata.push(("generalised_modes".into(), (n_dofs - n_rigid).to_string()));
    }
    if !ctx.depth_known {
        metadata.push(("depth_source".into(), "unknown (no .out)".into()));
    }
    if let Some(h) = header {
        metadata.push(("header".into(), h));
    }
    metadata.append(&mut ctx.metadata);

    Ok(HydroDatabase {
        omega: asm.omega,
        added_mass: asm.added_mass,
        damping: asm.damping,
        a_inf: asm.a_inf,
        a_zero: asm.a_zero,
        rho: ctx.rho,
        g,
        depth: ctx.depth,
        forward_speed: 0.0,
        bodies: (1..=n_bodies).map(|b| format!("Body {b}")).collect(),
        dof_labels: HydroDatabase::dof_labels_for_bodies(n_bodies, n_dofs),
        has_data: asm.has_data,
        source: Source { path: None, format: Format::Wamit, rho_source: None, metadata },
        warnings,
    })
}
