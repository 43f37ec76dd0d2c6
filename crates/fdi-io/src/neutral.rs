//! The tool-neutral JSON database (`"schema": "fdi-hydro-db"`, version 1): what `fdi convert`
//! writes, and an input format for data from any other code. The schema is documented in
//! `docs/hydro-db-json.md`.
//!
//! All values are dimensional SI; indices are 0-based with `i` = force DOF and `k` = motion DOF
//! (WAMIT's `I, J`); `added_mass` and `damping` are `[i][k][f]`, `a_inf` and `a_zero` `[i][k]`
//! or `null`. Frequencies are in rad/s, finite, positive and strictly ascending.
//!
//! Reading keeps [`HydroDatabase::source`] as written, so the provenance of converted data
//! (the original file, its format, ULEN, ...) survives the conversion. The `rho_source` entry of
//! `source.metadata` is [`Source::rho_source`] in memory, written back in its place
//! ([`Source::metadata_with_rho_source`]).

use std::io;
use std::path::Path;

use serde::de::{MapAccess, Visitor};
use serde::ser::SerializeMap;
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use crate::database::{
    Coefficients, Format, HydroDatabase, Matrix, RHO_SOURCE_KEY, RhoSource, Source, Warning,
};
use crate::error::{ReadError, ReadErrorKind, WriteError};
use crate::text;

#[cfg(test)]
mod tests;

/// Value of the `schema` field.
pub const SCHEMA: &str = "fdi-hydro-db";

/// Version of the schema this build writes and reads.
pub const SCHEMA_VERSION: u64 = 1;

/// Default density (kg/m³) when a file written by another tool has no `rho`.
const DEFAULT_RHO: f64 = 1025.0;

/// Default gravity (m/s²) when a file written by another tool has no `g`.
const DEFAULT_G: f64 = 9.81;

/// Serialises a database as the tool-neutral JSON: two-space indentation, each innermost array
/// (the samples of one coupling, one matrix row) on one line, numbers in their shortest
/// round-trip form, and a final newline.
///
/// Values must be finite (every reader guarantees it); JSON has no NaN, so a non-finite value
/// would be written as `null` and rejected by [`parse`].
///
/// # Errors
/// [`WriteErrorKind::Serialize`](crate::WriteErrorKind::Serialize) if serde_json fails (it does
/// not for the strings and numbers of a database).
pub fn to_json(db: &HydroDatabase) -> Result<String, WriteError> {
    let wire = WireOut {
        schema: SCHEMA,
        schema_version: SCHEMA_VERSION,
        source: SourceOut {
            path: db.source.path.as_deref(),
            format: db.source.format,
            metadata: MetaMap(db.source.metadata_with_rho_source()),
        },
        warnings: &db.warnings,
        rho: db.rho,
        g: db.g,
        depth: db.depth,
        forward_speed: db.forward_speed,
        bodies: &db.bodies,
        dof_labels: &db.dof_labels,
        has_data: db.has_data.chunks(db.n_dofs().max(1)).collect(),
        omega: &db.omega,
        a_inf: db.a_inf.as_ref().map(Matrix::to_rows),
        a_zero: db.a_zero.as_ref().map(Matrix::to_rows),
        added_mass: db.added_mass.to_nested(),
        damping: db.damping.to_nested(),
    };
    let mut out = Vec::new();
    let mut ser = serde_json::Serializer::with_formatter(&mut out, LeafArraysInline::default());
    wire.serialize(&mut ser).map_err(|e| WriteError::serialize("database", e))?;
    out.push(b'\n');
    String::from_utf8(out).map_err(|e| WriteError::serialize("database", e))
}

/// Reads a tool-neutral JSON file.
///
/// # Errors
/// As [`parse`], with the path attached.
pub fn read(path: &Path) -> Result<HydroDatabase, ReadError> {
    let text = text::read_text(path)?;
    parse(&text).map_err(|e| e.with_path(text::display_path(path)))
}

/// Parses and validates a tool-neutral JSON database.
///
/// Required fields: `schema`, `schema_version`, `omega`, `added_mass`, `damping`. The others
/// may be absent (for files written by other tools): `a_inf`, `a_zero`, `depth` → `null`;
/// `rho` → 1025, `g` → 9.81 (noted as [`RhoSource::JsonDefault`] and a `g_source` entry);
/// `forward_speed` → 0; `dof_labels` → `Surge` ... `Yaw` per body; `bodies` → one per 6 DOFs;
/// `has_data` → all true; `source` → format `json`; `warnings` → none. Unknown fields are
/// ignored.
///
/// # Errors
/// - [`ReadErrorKind::Empty`] for blank text;
/// - [`ReadErrorKind::Json`] for malformed JSON or wrong types, at serde_json's line and column;
/// - [`ReadErrorKind::Invalid`] for a wrong `schema`, a shape mismatch (named by its JSON path,
///   e.g. `added_mass[2][3]`), frequencies not positive and strictly ascending, non-positive
///   `rho`, `g` or `depth`;
/// - [`ReadErrorKind::Unsupported`] for a `schema_version` other than 1.
///
/// # Examples
/// ```
/// let text = r#"{"schema": "fdi-hydro-db", "schema_version": 1, "omega": [0.5, 1.0],
///   "added_mass": [[[2.0, 1.5]]], "damping": [[[0.1, 0.3]]]}"#;
/// let db = fdi_io::neutral::parse(text)?;
/// assert_eq!(db.n_dofs(), 1);
/// assert_eq!(db.added_mass.coupling(0, 0), [2.0, 1.5]);
/// assert_eq!(fdi_io::neutral::parse(&fdi_io::neutral::to_json(&db)?)?, db);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub fn parse(text: &str) -> Result<HydroDatabase, ReadError> {
    if text.trim().is_empty() {
        return Err(ReadError::new(ReadErrorKind::Empty));
    }
    let body = text.trim_start_matches(['\u{feff}', ' ', '\t', '\r', '\n']);
    if !body.starts_with('{') {
        let line = 1 + text[..text.len() - body.len()].matches('\n').count();
        let found = body.chars().next().map(String::from).unwrap_or_default();
        return Err(ReadError::at(
            line,
            ReadErrorKind::Syntax {
                expected: "a JSON object `{ ... }`".into(),
                found: format!("`{found}`"),
            },
        ));
    }
    let text = body;
    let probe: Probe = serde_json::from_str(text).map_err(|e| ReadError::json(&e))?;
    match probe.schema.as_deref() {
        Some(SCHEMA) => {}
        Some(other) => {
            return Err(invalid(
                "schema",
                format!("`{}` (expected `{SCHEMA}`)", text::clip(other)),
            ));
        }
        None => {
            return Err(invalid(
                "schema",
                format!(
                    "missing (not an fdi hydrodynamic database: expected \"schema\": \"{SCHEMA}\")"
                ),
            ));
        }
    }
    match probe.schema_version {
        Some(SCHEMA_VERSION) => {}
        Some(v) => {
            return Err(ReadError::new(ReadErrorKind::Unsupported(format!(
                "schema_version {v} (this version of fdi reads {SCHEMA_VERSION})"
            ))));
        }
        None => return Err(invalid("schema_version", "missing".into())),
    }
    let wire: WireIn = serde_json::from_str(text).map_err(|e| ReadError::json(&e))?;
    from_wire(wire)
}

fn invalid(what: &str, detail: String) -> ReadError {
    ReadError::new(ReadErrorKind::Invalid { what: what.into(), detail })
}

fn from_wire(w: WireIn) -> Result<HydroDatabase, ReadError> {
    let n = w.added_mass.len();
    let n_freqs = w.omega.len();
    if n == 0 {
        return Err(invalid("added_mass", "empty (at least one DOF is needed)".into()));
    }
    if n > text::MAX_DOFS {
        return Err(invalid(
            "added_mass",
            format!("{n} DOFs exceed the supported maximum {}", text::MAX_DOFS),
        ));
    }
    text::check_size(n, n_freqs)?;
    for (f, &v) in w.omega.iter().enumerate() {
        if !(v.is_finite() && v > 0.0) {
            return Err(invalid(
                &format!("omega[{f}]"),
                format!(
                    "{} (frequencies must be finite and positive; ω = 0 and ω = ∞ go to a_zero and a_inf)",
                    text::show(v)
                ),
            ));
        }
        if f > 0 && v <= w.omega[f - 1] {
            return Err(invalid(
                &format!("omega[{f}]"),
                format!(
                    "{} is not above omega[{}] = {} (frequencies must be strictly ascending)",
                    text::show(v),
                    f - 1,
                    text::show(w.omega[f - 1])
                ),
            ));
        }
    }
    let added_mass = coefficients("added_mass", &w.added_mass, n, n_freqs)?;
    let damping = coefficients("damping", &w.damping, n, n_freqs)?;
    let a_inf = w.a_inf.as_deref().map(|m| matrix("a_inf", m, n)).transpose()?;
    let a_zero = w.a_zero.as_deref().map(|m| matrix("a_zero", m, n)).transpose()?;
    let has_data = match &w.has_data {
        None => vec![true; n * n],
        Some(rows) => {
            check_len("has_data", rows.len(), n, "rows (one per DOF)")?;
            let mut flat = Vec::with_capacity(n * n);
            for (i, row) in rows.iter().enumerate() {
                check_len(&format!("has_data[{i}]"), row.len(), n, "values (one per DOF)")?;
                flat.extend_from_slice(row);
            }
            flat
        }
    };
    let mut metadata_notes = Vec::new();
    let rho = w.rho.map(|v| positive("rho", v)).transpose()?;
    let g = match w.g {
        Some(v) => positive("g", v)?,
        None => {
            metadata_notes
                .push(("g_source".to_string(), "default (absent from the JSON)".to_string()));
            DEFAULT_G
        }
    };
    let depth = w.depth.map(|d| positive("depth", d)).transpose()?;
    let forward_speed = w.forward_speed.unwrap_or(0.0);
    if !forward_speed.is_finite() {
        return Err(invalid("forward_speed", text::show(forward_speed)));
    }
    let n_bodies_default = n.div_ceil(6).max(1);
    let bodies =
        w.bodies.unwrap_or_else(|| (1..=n_bodies_default).map(|b| format!("Body {b}")).collect());
    let dof_labels = match w.dof_labels {
        Some(labels) => {
            check_len("dof_labels", labels.len(), n, "labels (one per DOF)")?;
            labels
        }
        None => HydroDatabase::dof_labels_for_bodies(n_bodies_default, n),
    };
    let mut source = match w.source {
        Some(s) => Source {
            path: s.path,
            format: s.format.unwrap_or(Format::Json),
            rho_source: None,
            metadata: s.metadata.unwrap_or_default(),
        },
        None => Source { path: None, format: Format::Json, rho_source: None, metadata: Vec::new() },
    };
    // The `rho_source` entry is the typed field (put back in its place by `to_json`); without
    // `rho`, the default is.
    source.rho_source = match rho {
        Some(_) => source
            .metadata
            .iter()
            .position(|(k, _)| k == RHO_SOURCE_KEY)
            .map(|at| RhoSource::from_words(&source.metadata.remove(at).1)),
        None => Some(RhoSource::JsonDefault),
    };
    let rho = rho.unwrap_or(DEFAULT_RHO);
    source.metadata.extend(metadata_notes);
    Ok(HydroDatabase {
        omega: w.omega,
        added_mass,
        damping,
        a_inf,
        a_zero,
        rho,
        g,
        depth,
        forward_speed,
        bodies,
        dof_labels,
        has_data,
        source,
        warnings: w.warnings,
    })
}

fn check_len(what: &str, got: usize, want: usize, unit: &str) -> Result<(), ReadError> {
    if got == want {
        Ok(())
    } else {
        Err(invalid(what, format!("expected {want} {unit}, found {got}")))
    }
}

fn positive(what: &str, v: f64) -> Result<f64, ReadError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(what, format!("{} (must be positive)", text::show(v))))
    }
}

fn coefficients(
    name: &str,
    nested: &[Vec<Vec<f64>>],
    n: usize,
    n_freqs: usize,
) -> Result<Coefficients, ReadError> {
    check_len(name, nested.len(), n, "rows (one per force DOF)")?;
    let mut c = Coefficients::zeros(n, n_freqs);
    for (i, row) in nested.iter().enumerate() {
        check_len(&format!("{name}[{i}]"), row.len(), n, "columns (one per motion DOF)")?;
        for (k, samples) in row.iter().enumerate() {
            check_len(
                &format!("{name}[{i}][{k}]"),
                samples.len(),
                n_freqs,
                "values (one per frequency)",
            )?;
            if let Some(f) = samples.iter().position(|v| !v.is_finite()) {
                return Err(invalid(&format!("{name}[{i}][{k}][{f}]"), "non-finite value".into()));
            }
            c.coupling_mut(i, k).copy_from_slice(samples);
        }
    }
    Ok(c)
}

fn matrix(name: &str, rows: &[Vec<f64>], n: usize) -> Result<Matrix, ReadError> {
    check_len(name, rows.len(), n, "rows (one per force DOF)")?;
    let mut m = Matrix::zeros(n);
    for (i, row) in rows.iter().enumerate() {
        check_len(&format!("{name}[{i}]"), row.len(), n, "values (one per motion DOF)")?;
        for (k, &v) in row.iter().enumerate() {
            if !v.is_finite() {
                return Err(invalid(&format!("{name}[{i}][{k}]"), "non-finite value".into()));
            }
            m.set(i, k, v);
        }
    }
    Ok(m)
}

/// The two fields checked before the full parse, so that any other JSON gets a clear error.
#[derive(Deserialize)]
struct Probe {
    schema: Option<String>,
    schema_version: Option<u64>,
}

#[derive(Serialize)]
struct WireOut<'a> {
    schema: &'static str,
    schema_version: u64,
    source: SourceOut<'a>,
    warnings: &'a [Warning],
    rho: f64,
    g: f64,
    depth: Option<f64>,
    forward_speed: f64,
    bodies: &'a [String],
    dof_labels: &'a [String],
    has_data: Vec<&'a [bool]>,
    omega: &'a [f64],
    a_inf: Option<Vec<Vec<f64>>>,
    a_zero: Option<Vec<Vec<f64>>>,
    added_mass: Vec<Vec<Vec<f64>>>,
    damping: Vec<Vec<Vec<f64>>>,
}

#[derive(Serialize)]
struct SourceOut<'a> {
    path: Option<&'a str>,
    format: Format,
    metadata: MetaMap<'a>,
}

#[derive(Deserialize)]
struct WireIn {
    omega: Vec<f64>,
    added_mass: Vec<Vec<Vec<f64>>>,
    damping: Vec<Vec<Vec<f64>>>,
    a_inf: Option<Vec<Vec<f64>>>,
    a_zero: Option<Vec<Vec<f64>>>,
    rho: Option<f64>,
    g: Option<f64>,
    depth: Option<f64>,
    forward_speed: Option<f64>,
    dof_labels: Option<Vec<String>>,
    bodies: Option<Vec<String>>,
    has_data: Option<Vec<Vec<bool>>>,
    source: Option<SourceIn>,
    #[serde(default)]
    warnings: Vec<Warning>,
}

#[derive(Deserialize)]
struct SourceIn {
    path: Option<String>,
    format: Option<Format>,
    #[serde(default, deserialize_with = "metadata_in")]
    metadata: Option<Vec<(String, String)>>,
}

/// Metadata as a JSON object whose key order is the database's order.
struct MetaMap<'a>(Vec<(&'a str, &'a str)>);

impl Serialize for MetaMap<'_> {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (k, v) in &self.0 {
            map.serialize_entry(k, v)?;
        }
        map.end()
    }
}

fn metadata_in<'de, D: Deserializer<'de>>(d: D) -> Result<Option<Vec<(String, String)>>, D::Error> {
    struct Ordered;
    impl<'de> Visitor<'de> for Ordered {
        type Value = Option<Vec<(String, String)>>;
        fn expecting(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
            f.write_str("an object of strings")
        }
        fn visit_unit<E>(self) -> Result<Self::Value, E> {
            Ok(None)
        }
        fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Self::Value, A::Error> {
            let mut out = Vec::new();
            while let Some((k, v)) = map.next_entry::<String, String>()? {
                out.push((k, v));
            }
            Ok(Some(out))
        }
    }
    d.deserialize_any(Ordered)
}

/// Layout of an open JSON container while writing.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Layout {
    /// An array whose first element has not been seen yet.
    Undecided,
    /// An array of scalars, on one line.
    Inline,
    /// An array holding containers, one element per line.
    Multiline,
    /// An object (always one member per line); `true` once it has a member.
    Object(bool),
}

/// A serde_json formatter that indents like `to_string_pretty` but keeps arrays of scalars on
/// one line, so a coupling's samples or a matrix row read as one line.
#[derive(Debug, Default)]
struct LeafArraysInline {
    stack: Vec<Layout>,
    /// Set between `begin_array_value` and the value: whether it is the first element.
    pending: Option<bool>,
}

impl LeafArraysInline {
    fn indent<W: ?Sized + io::Write>(&self, w: &mut W) -> io::Result<()> {
        for _ in 0..self.stack.len() {
            w.write_all(b"  ")?;
        }
        Ok(())
    }

    /// Writes the separator before an array element once its kind is known.
    fn flush<W: ?Sized + io::Write>(&mut self, w: &mut W, container: bool) -> io::Result<()> {
        let Some(first) = self.pending.take() else { return Ok(()) };
        let Some(top) = self.stack.last_mut() else { return Ok(()) };
        if container {
            *top = Layout::Multiline;
            w.write_all(if first { b"\n" } else { b",\n" })?;
            self.indent(w)
        } else {
            if *top == Layout::Undecided {
                *top = Layout::Inline;
            }
            if first { Ok(()) } else { w.write_all(b", ") }
        }
    }
}

macro_rules! scalar {
    ($($name:ident($ty:ty)),* $(,)?) => {$(
        fn $name<W: ?Sized + io::Write>(&mut self, w: &mut W, value: $ty) -> io::Result<()> {
            self.flush(w, false)?;
            serde_json::ser::CompactFormatter.$name(w, value)
        }
    )*};
}

impl serde_json::ser::Formatter for LeafArraysInline {
    scalar!(
        write_bool(bool),
        write_i8(i8),
        write_i16(i16),
        write_i32(i32),
        write_i64(i64),
        write_i128(i128),
        write_u8(u8),
        write_u16(u16),
        write_u32(u32),
        write_u64(u64),
        write_u128(u128),
        write_f32(f32),
        write_f64(f64),
        write_number_str(&str),
    );

    fn write_null<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.flush(w, false)?;
        w.write_all(b"null")
    }

    fn begin_string<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.flush(w, false)?;
        w.write_all(b"\"")
    }

    fn begin_array<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.flush(w, true)?;
        self.stack.push(Layout::Undecided);
        w.write_all(b"[")
    }

    fn end_array<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        let layout = self.stack.pop();
        if layout == Some(Layout::Multiline) {
            w.write_all(b"\n")?;
            self.indent(w)?;
        }
        w.write_all(b"]")
    }

    fn begin_array_value<W: ?Sized + io::Write>(
        &mut self,
        _w: &mut W,
        first: bool,
    ) -> io::Result<()> {
        self.pending = Some(first);
        Ok(())
    }

    fn end_array_value<W: ?Sized + io::Write>(&mut self, _w: &mut W) -> io::Result<()> {
        Ok(())
    }

    fn begin_object<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.flush(w, true)?;
        self.stack.push(Layout::Object(false));
        w.write_all(b"{")
    }

    fn end_object<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        let layout = self.stack.pop();
        if layout == Some(Layout::Object(true)) {
            w.write_all(b"\n")?;
            self.indent(w)?;
        }
        w.write_all(b"}")
    }

    fn begin_object_key<W: ?Sized + io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> io::Result<()> {
        if let Some(top) = self.stack.last_mut() {
            *top = Layout::Object(true);
        }
        w.write_all(if first { b"\n" } else { b",\n" })?;
        self.indent(w)
    }

    fn begin_object_value<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        w.write_all(b": ")
    }

    fn end_object_value<W: ?Sized + io::Write>(&mut self, _w: &mut W) -> io::Result<()> {
        Ok(())
    }
}
