//! One entry point for every reader: [`read`] detects the format of a file (by content, then
//! extension) unless [`ReadOptions::format`] names it, and passes on the options that apply.

use std::path::{Path, PathBuf};

use crate::database::{Format, HydroDatabase, Warning, WarningCode};
use crate::error::{ReadError, ReadErrorKind};
use crate::text::{self, Limit};
use crate::{capytaine, csv, nemoh, neutral, veres, wamit};

/// Bytes read from the start of a file for [`detect`].
const HEAD_LEN: usize = 4096;

/// Options of [`read`]. Each reader uses those that apply to its format; an option that
/// cannot apply (a length scale for a dimensional format, a speed for a zero-speed code) adds
/// an `option-ignored` warning.
#[derive(Debug, Clone, PartialEq)]
pub struct ReadOptions {
    /// Format to use instead of detecting it.
    pub format: Option<Format>,
    /// Water density, kg/m³ (default 1025): dimensionalises WAMIT data and is recorded where the
    /// file does not give it (Nemoh without `Nemoh.cal`, CSV).
    pub rho: f64,
    /// WAMIT length scale `ULEN`, m (default: from the `.out`, else 1).
    pub ulen: Option<f64>,
    /// Gravity, m/s² (default: from the file, else 9.81).
    pub g: Option<f64>,
    /// VERES forward speed to read (default 0).
    pub speed: Option<f64>,
    /// WAMIT `IPEROUT` (1 period, 2 frequency; default: from the `.cfg`, else 1).
    pub iperout: Option<u8>,
}

impl Default for ReadOptions {
    fn default() -> Self {
        ReadOptions { format: None, rho: 1025.0, ulen: None, g: None, speed: None, iperout: None }
    }
}

/// What [`read`] returns: the database, the reader that produced it, and the SHA-256 of the
/// bytes it parsed.
///
/// The reader is not always [`Source::format`](crate::Source::format): the JSON reader keeps the
/// format recorded in the file (the code the data came from), so a converted WAMIT file reads as
/// `reader: Format::Json` with `database.source.format == Format::Wamit`.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub struct Read {
    /// The database read.
    pub database: HydroDatabase,
    /// The reader that ran: [`ReadOptions::format`] when given, else what [`detect`] found.
    pub reader: Format,
    /// SHA-256 of exactly the bytes parsed, lowercase hex (the input is read once, so this is
    /// right for a pipe or standard input too).
    pub sha256: String,
    /// The input's name in messages: the path, or `<stdin>` for `-`.
    pub name: String,
    /// The files of the same run read or kept beside the input (WAMIT's `.out`, `.cfg` and
    /// `.hst`, Nemoh's `IRF.tec` and `Nemoh.cal`) that exist; empty for standard input. A
    /// front end protects them, like the input, from being overwritten by an output.
    pub companions: Vec<PathBuf>,
}

/// Reads the hydrodynamic database in `path`, whatever code wrote it, and says which reader
/// read it.
///
/// The input is read once, whatever it is: a regular file, a pipe or FIFO, a character
/// device, or standard input when `path` is `-`. Its size is bounded (1 GiB for NetCDF,
/// 256 MiB for text) so that a link to `/dev/zero` or an endless pipe fails instead of
/// exhausting memory. Detection and the reader work on those bytes; the files that belong
/// beside an input (WAMIT's `.out` and `.cfg`, Nemoh's `IRF.tec` and `Nemoh.cal`) are looked
/// for beside a real path only, not for standard input.
///
/// # Errors
/// [`ReadErrorKind::Io`] when the input cannot be read (or is a directory),
/// [`ReadErrorKind::TooLarge`] beyond the size limit, [`ReadErrorKind::UnknownFormat`] when
/// its format is not recognised (see [`detect`]), the errors of the reader concerned, and
/// [`ReadErrorKind::NoFrequencies`] when the database holds no finite frequency; all name
/// `path` (`<stdin>` for `-`).
///
/// # Examples
/// ```no_run
/// use fdi_io::{read, ReadOptions};
/// let read = read(std::path::Path::new("fpso.1"), &ReadOptions { ulen: Some(1.0), ..ReadOptions::default() })?;
/// let db = &read.database;
/// println!("{} DOFs, {} frequencies, read as {}", db.n_dofs(), db.n_freqs(), read.reader.name());
/// # Ok::<(), fdi_io::ReadError>(())
/// ```
pub fn read(path: &Path, options: &ReadOptions) -> Result<Read, ReadError> {
    let limit = match options.format {
        Some(Format::Capytaine) => Limit::Binary,
        Some(_) => Limit::Text,
        None => Limit::BySignature,
    };
    let bytes = text::read_input(path, limit)?;
    let shown = text::display_path(path);
    let beside = (!text::is_stdin(path)).then_some(path);
    let format = match options.format {
        Some(f) => f,
        None => detect(path, &bytes[..bytes.len().min(HEAD_LEN)])?,
    };
    let text = || text::decode(&bytes);
    let parsed = match format {
        Format::Wamit => wamit::parse_beside(
            &text(),
            beside,
            &wamit::WamitOptions {
                rho: options.rho,
                ulen: options.ulen,
                g: options.g,
                iperout: options.iperout,
                nbody: None,
            },
        ),
        Format::Capytaine => capytaine::parse(&bytes),
        Format::Nemoh => nemoh::parse_beside(
            &text(),
            beside,
            &nemoh::NemohOptions { rho: options.rho, g: options.g },
        ),
        Format::Veres => veres::parse(&text(), &veres::VeresOptions { speed: options.speed }),
        Format::Csv => {
            csv::parse(&text(), &csv::CsvOptions { rho: options.rho, g: options.g.unwrap_or(9.81) })
        }
        // The JSON database keeps the source it records (the file the data came from).
        Format::Json => neutral::parse(&text()),
    };
    let mut db = if format == Format::Json {
        parsed.map_err(|e| e.with_path(&shown))?
    } else {
        text::attach_path(&shown, parsed)?
    };
    if db.omega.is_empty() {
        return Err(ReadError::new(ReadErrorKind::NoFrequencies).with_path(&shown));
    }
    let applies = |name: &str| match name {
        "ulen" | "iperout" => format == Format::Wamit,
        "speed" => format == Format::Veres,
        _ => matches!(format, Format::Wamit | Format::Nemoh | Format::Csv),
    };
    let given = [
        ("ulen", options.ulen.is_some()),
        ("iperout", options.iperout.is_some()),
        ("speed", options.speed.is_some()),
        ("g", options.g.is_some()),
    ];
    for (name, _) in given.iter().filter(|(name, set)| *set && !applies(name)) {
        db.warnings.push(Warning {
            line: None,
            code: WarningCode::OptionIgnored,
            message: format!(
                "the {name} option does not apply to {} files and was ignored",
                format.name()
            ),
        });
    }
    let companions = match (beside, format) {
        (Some(p), Format::Wamit) => wamit::companion_files(p),
        (Some(p), Format::Nemoh) => nemoh::companion_files(p),
        _ => Vec::new(),
    };
    Ok(Read {
        database: db,
        reader: format,
        sha256: text::sha256_hex(&bytes),
        name: shown.display().to_string(),
        companions,
    })
}

/// Reads a text input that is not a hydrodynamic database (a frequency-response CSV, say) the
/// way [`read`] reads its inputs: once, from a file, a pipe or FIFO, a character device or `-`
/// (standard input), never beyond the text limit (256 MiB).
///
/// # Errors
/// [`ReadErrorKind::Io`] when the input cannot be read or is a directory,
/// [`ReadErrorKind::TooLarge`] beyond the limit; both name the path (`<stdin>` for `-`).
pub fn read_text_input(path: &Path) -> Result<String, ReadError> {
    crate::text::read_text(path)
}

/// Recognises the format of a file from its first bytes `head` and its extension.
///
/// NetCDF signatures (`CDF\x01`, `CDF\x02`, `CDF\x05`, `\x89HDF`) mean Capytaine whatever the
/// extension. Then `.1` is WAMIT, `.nc` Capytaine, `.tec` Nemoh (when it has a Tecplot
/// `VARIABLES` line), `.re7` VERES, `.json` the fdi JSON and `.csv` the fdi CSV. Other
/// extensions are recognised by content: the JSON `schema`, the CSV header, a `VARIABLES` line,
/// the VERES title.
///
/// # Errors
/// [`ReadErrorKind::UnknownFormat`] naming the extension and the supported formats (with a
/// hint for WAMIT's other outputs; for standard input, that it has no extension);
/// [`ReadErrorKind::Invalid`] for a `.tec` file without a Tecplot `VARIABLES` line (the
/// extension names Nemoh, the content is wrong; with a hint for Capytaine's placeholder Nemoh
/// export); [`ReadErrorKind::Empty`] for an empty file whose extension says nothing.
pub fn detect(path: &Path, head: &[u8]) -> Result<Format, ReadError> {
    let fail = |kind: ReadErrorKind| Err(ReadError::new(kind).with_path(text::display_path(path)));
    if head.starts_with(b"CDF\x01")
        || head.starts_with(b"CDF\x02")
        || head.starts_with(b"CDF\x05")
        || head.starts_with(b"\x89HDF")
    {
        return Ok(Format::Capytaine);
    }
    let head = head.strip_prefix("\u{feff}".as_bytes()).unwrap_or(head);
    let text = String::from_utf8_lossy(head);
    let upper = text.to_ascii_uppercase();
    let has_variables = upper.lines().any(|l| l.trim_start().starts_with("VARIABLES"));
    let ext =
        path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase()).unwrap_or_default();
    match ext.as_str() {
        "1" => return Ok(Format::Wamit),
        "nc" => return Ok(Format::Capytaine),
        "re7" => return Ok(Format::Veres),
        "json" => return Ok(Format::Json),
        "csv" => return Ok(Format::Csv),
        "tec" if has_variables || head.is_empty() => return Ok(Format::Nemoh),
        // The extension names the format and the content is not it: a data error.
        "tec" => {
            return fail(ReadErrorKind::Invalid {
                what: "Nemoh file".into(),
                detail: "no Tecplot `VARIABLES` line (Capytaine's Nemoh-style export writes `...` placeholders; \
                         read Capytaine's NetCDF instead)"
                    .into(),
            });
        }
        _ => {}
    }
    let trimmed = text.trim_start();
    if trimmed.starts_with('{') && trimmed.contains(neutral::SCHEMA) {
        return Ok(Format::Json);
    }
    let first_line = trimmed
        .lines()
        .find(|l| !l.trim_start().starts_with('#') && !l.trim().is_empty())
        .unwrap_or("");
    if first_line.trim().replace(['"', ' '], "").eq_ignore_ascii_case(csv::HEADER) {
        return Ok(Format::Csv);
    }
    if has_variables {
        return Ok(Format::Nemoh);
    }
    if upper.lines().next().is_some_and(|l| l.contains("HYDRODYNAMIC COEFFICIENTS")) {
        return Ok(Format::Veres);
    }
    if head.is_empty() {
        return fail(ReadErrorKind::Empty);
    }
    let shown = if text::is_stdin(path) {
        "standard input has no extension to tell the format by".to_string()
    } else if ext.is_empty() {
        "no extension".to_string()
    } else {
        format!("extension `.{ext}`")
    };
    let hint = match ext.as_str() {
        "2" | "3" | "4" | "hst" | "out" | "frc" | "pot" | "cfg" | "gdf" => {
            "; this is another WAMIT file: the added mass and damping are in the `.1` beside it"
        }
        _ => "",
    };
    fail(ReadErrorKind::UnknownFormat(format!(
        "{shown}{hint}; supported: WAMIT `.1`, Capytaine `.nc`, Nemoh `RadiationCoefficients.tec`, VERES `.re7`, \
         fdi JSON `.json`, fdi CSV `.csv` (or name the format with the format option)"
    )))
}

#[cfg(test)]
mod tests;
