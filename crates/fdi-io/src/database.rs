//! The in-memory hydrodynamic database every reader produces.

use std::fmt;

use fdi_radiation::{UnknownName, from_name};
use serde::{Deserialize, Serialize};

/// A square matrix of `n × n` real values in row-major order (`[i * n + k]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Matrix {
    /// Number of rows and columns.
    pub n: usize,
    /// Row-major values.
    pub values: Vec<f64>,
}

impl Matrix {
    /// An `n × n` matrix of zeros.
    pub fn zeros(n: usize) -> Self {
        Matrix { n, values: vec![0.0; n * n] }
    }

    /// Entry `(i, k)`.
    pub fn get(&self, i: usize, k: usize) -> f64 {
        self.values[i * self.n + k]
    }

    /// Sets entry `(i, k)`.
    pub fn set(&mut self, i: usize, k: usize, v: f64) {
        self.values[i * self.n + k] = v;
    }

    /// Nested rows `[i][k]`, as the tool-neutral JSON stores matrices.
    pub fn to_rows(&self) -> Vec<Vec<f64>> {
        self.values.chunks(self.n.max(1)).map(<[f64]>::to_vec).collect()
    }
}

/// Frequency-dependent coefficients of every coupling: `n_dofs × n_dofs × n_freqs`, stored so
/// that the samples of one coupling `(i, k)` are contiguous (`[(i * n_dofs + k) * n_freqs + f]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Coefficients {
    /// Number of degrees of freedom (rows and columns).
    pub n_dofs: usize,
    /// Number of frequencies.
    pub n_freqs: usize,
    /// Values, coupling-major.
    pub values: Vec<f64>,
}

impl Coefficients {
    /// All zeros.
    pub fn zeros(n_dofs: usize, n_freqs: usize) -> Self {
        Coefficients { n_dofs, n_freqs, values: vec![0.0; n_dofs * n_dofs * n_freqs] }
    }

    /// The samples of coupling `(i, k)` over frequency.
    pub fn coupling(&self, i: usize, k: usize) -> &[f64] {
        let start = (i * self.n_dofs + k) * self.n_freqs;
        &self.values[start..start + self.n_freqs]
    }

    /// Mutable samples of coupling `(i, k)`.
    pub fn coupling_mut(&mut self, i: usize, k: usize) -> &mut [f64] {
        let start = (i * self.n_dofs + k) * self.n_freqs;
        &mut self.values[start..start + self.n_freqs]
    }

    /// Value of coupling `(i, k)` at frequency index `f`.
    pub fn get(&self, i: usize, k: usize, f: usize) -> f64 {
        self.values[(i * self.n_dofs + k) * self.n_freqs + f]
    }

    /// Sets the value of coupling `(i, k)` at frequency index `f`.
    pub fn set(&mut self, i: usize, k: usize, f: usize, v: f64) {
        self.values[(i * self.n_dofs + k) * self.n_freqs + f] = v;
    }

    /// Nested `[i][k][f]`, as the tool-neutral JSON stores them.
    pub fn to_nested(&self) -> Vec<Vec<Vec<f64>>> {
        (0..self.n_dofs)
            .map(|i| (0..self.n_dofs).map(|k| self.coupling(i, k).to_vec()).collect())
            .collect()
    }
}

/// Which reader produced a database.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
#[non_exhaustive]
pub enum Format {
    /// WAMIT `.1` (with `.out` / `.cfg` beside it when present).
    Wamit,
    /// Capytaine NetCDF (`.nc`, NetCDF-3 or NetCDF-4/HDF5).
    Capytaine,
    /// Nemoh `RadiationCoefficients.tec` (and `IRF.tec`).
    Nemoh,
    /// ShipX/VERES `.re7`.
    Veres,
    /// fdi's documented CSV layout.
    Csv,
    /// fdi's tool-neutral JSON (what `fdi convert` writes).
    Json,
}

impl Format {
    /// Every format, in the order of the command line's help.
    ///
    /// ```
    /// use fdi_io::Format;
    ///
    /// let names: Vec<&str> = Format::ALL.iter().map(|f| f.name()).collect();
    /// assert_eq!(names, ["wamit", "veres", "nemoh", "capytaine", "csv", "json"]);
    /// ```
    pub const ALL: [Format; 6] =
        [Format::Wamit, Format::Veres, Format::Nemoh, Format::Capytaine, Format::Csv, Format::Json];

    /// Lowercase name as used on the command line (`--format wamit`).
    pub fn name(self) -> &'static str {
        match self {
            Format::Wamit => "wamit",
            Format::Capytaine => "capytaine",
            Format::Nemoh => "nemoh",
            Format::Veres => "veres",
            Format::Csv => "csv",
            Format::Json => "json",
        }
    }

    /// One-line help, as the command line's `--help` shows it.
    ///
    /// ```
    /// assert_eq!(fdi_io::Format::Veres.description(), "ShipX/VERES `.re7`");
    /// ```
    pub fn description(self) -> &'static str {
        match self {
            Format::Wamit => "WAMIT `.1` (with `.out`/`.cfg` beside it)",
            Format::Veres => "ShipX/VERES `.re7`",
            Format::Nemoh => "Nemoh `RadiationCoefficients.tec`",
            Format::Capytaine => "Capytaine NetCDF `.nc`",
            Format::Csv => "fdi's CSV layout (docs/hydro-db-csv.md)",
            Format::Json => "fdi's tool-neutral JSON (docs/hydro-db-json.md)",
        }
    }
}

impl std::str::FromStr for Format {
    type Err = UnknownName;

    /// Parses a [`Format::name`], ignoring ASCII case.
    ///
    /// ```
    /// use fdi_io::Format;
    ///
    /// assert_eq!("Capytaine".parse::<Format>(), Ok(Format::Capytaine));
    /// assert_eq!(
    ///     "hdf5".parse::<Format>().unwrap_err().to_string(),
    ///     "unknown format `hdf5`; expected one of: wamit, veres, nemoh, capytaine, csv, json"
    /// );
    /// ```
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        from_name("format", s, &Format::ALL, Format::name)
    }
}

/// Where a database came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Source {
    /// Path of the main input file, when read from a file.
    pub path: Option<String>,
    /// Code whose output the data are (for the JSON, the format recorded in it: the reader of
    /// the original file, not the JSON reader; [`crate::read`] reports the reader that ran).
    pub format: Format,
    /// Where [`HydroDatabase::rho`] came from, when the reader records it (Nemoh, CSV, a JSON
    /// without `rho`, or the words a JSON database carries). `None` when the reader records
    /// nothing: ρ is the file's, or (WAMIT) the density option.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rho_source: Option<RhoSource>,
    /// Free-form facts the reader found (code version, length scale, IPEROUT, speed chosen, ...).
    pub metadata: Vec<(String, String)>,
}

impl Source {
    /// The metadata with `rho_source` among them, as the tool-neutral JSON writes them and
    /// `fdi inspect` shows them: just before `g_source` (where the readers note it), else before
    /// the first `conversion`, else last.
    ///
    /// ```
    /// use fdi_io::{Format, RhoSource, Source};
    ///
    /// let source = Source {
    ///     path: None,
    ///     format: Format::Nemoh,
    ///     rho_source: Some(RhoSource::NemohCal),
    ///     metadata: vec![
    ///         ("abscissa".into(), "w (rad/s) [rad/s]".into()),
    ///         ("g_source".into(), "Nemoh.cal".into()),
    ///     ],
    /// };
    /// let keys: Vec<&str> = source.metadata_with_rho_source().iter().map(|e| e.0).collect();
    /// assert_eq!(keys, ["abscissa", "rho_source", "g_source"]);
    /// ```
    pub fn metadata_with_rho_source(&self) -> Vec<(&str, &str)> {
        let mut entries: Vec<(&str, &str)> =
            self.metadata.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
        if let Some(rho) = &self.rho_source {
            let at = |key: &str| entries.iter().position(|e| e.0 == key);
            let pos = at("g_source").or_else(|| at("conversion")).unwrap_or(entries.len());
            entries.insert(pos, (RHO_SOURCE_KEY, rho.as_str()));
        }
        entries
    }
}

/// The metadata key under which [`Source::rho_source`] is written.
pub(crate) const RHO_SOURCE_KEY: &str = "rho_source";

/// Where a reader took the water density from, when it says so ([`Source::rho_source`]).
///
/// Written and shown as the words of [`RhoSource::as_str`] (`rho_source` in the metadata of
/// the tool-neutral JSON).
#[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(from = "String", into = "String")]
#[non_exhaustive]
pub enum RhoSource {
    /// The `Nemoh.cal` beside a Nemoh file: `Nemoh.cal`.
    NemohCal,
    /// The density option, no `Nemoh.cal` being found (Nemoh): `option`.
    NemohOption,
    /// The density option, the CSV having no `# rho` directive: ``option (no `# rho` directive)``.
    CsvOption,
    /// The default 1025 kg/m³, the JSON having no `rho`: `default (absent from the JSON)`.
    JsonDefault,
    /// Other words, read from the `rho_source` of a JSON database (written by another tool).
    Other(String),
}

impl RhoSource {
    /// The words readers record and `fdi inspect` shows.
    ///
    /// ```
    /// use fdi_io::RhoSource;
    ///
    /// assert_eq!(RhoSource::CsvOption.as_str(), "option (no `# rho` directive)");
    /// assert_eq!(RhoSource::from_words("Nemoh.cal"), RhoSource::NemohCal);
    /// ```
    pub fn as_str(&self) -> &str {
        match self {
            RhoSource::NemohCal => "Nemoh.cal",
            RhoSource::NemohOption => "option",
            RhoSource::CsvOption => "option (no `# rho` directive)",
            RhoSource::JsonDefault => "default (absent from the JSON)",
            RhoSource::Other(words) => words,
        }
    }

    /// The source [`RhoSource::as_str`] describes with `words` ([`RhoSource::Other`] for words
    /// of no reader of this build).
    pub fn from_words(words: &str) -> Self {
        [RhoSource::NemohCal, RhoSource::NemohOption, RhoSource::CsvOption, RhoSource::JsonDefault]
            .into_iter()
            .find(|r| r.as_str() == words)
            .unwrap_or_else(|| RhoSource::Other(words.to_string()))
    }
}

impl fmt::Display for RhoSource {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl From<String> for RhoSource {
    fn from(words: String) -> Self {
        RhoSource::from_words(&words)
    }
}

impl From<RhoSource> for String {
    fn from(r: RhoSource) -> Self {
        r.as_str().to_string()
    }
}

/// A named, non-fatal observation made while reading (the data were used anyway).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Warning {
    /// Line in the input (1-based), when one line is concerned.
    pub line: Option<usize>,
    /// What was observed (written as its kebab-case name, e.g. `nan-skipped`).
    pub code: WarningCode,
    /// Human-readable explanation.
    pub message: String,
}

/// Declares [`WarningCode`] with its names, written once.
macro_rules! warning_codes {
    ($($(#[$doc:meta])* $variant:ident = $name:literal,)*) => {
        /// What a [`Warning`] is about. Serialised (in the tool-neutral JSON, in `fdi inspect
        /// --json`) as its kebab-case name, [`WarningCode::as_str`].
        #[derive(Debug, Clone, PartialEq, Eq, Hash, Serialize, Deserialize)]
        #[serde(from = "String", into = "String")]
        #[non_exhaustive]
        pub enum WarningCode {
            $($(#[$doc])* $variant,)*
            /// A code no reader of this build writes, read from the `warnings` of a JSON
            /// database (written by another tool, or by a later fdi).
            Other(String),
        }

        impl WarningCode {
            /// Every code the readers of this build write.
            pub const KNOWN: &[WarningCode] = &[$(WarningCode::$variant,)*];

            /// The kebab-case name, e.g. `nan-skipped`.
            ///
            /// ```
            /// use fdi_io::WarningCode;
            ///
            /// assert_eq!(WarningCode::MissingRho.as_str(), "missing-rho");
            /// assert_eq!(WarningCode::from_name("duplicate-row"), WarningCode::DuplicateRow);
            /// assert_eq!(WarningCode::from_name("x-y").as_str(), "x-y");
            /// ```
            pub fn as_str(&self) -> &str {
                match self {
                    $(WarningCode::$variant => $name,)*
                    WarningCode::Other(name) => name,
                }
            }

            /// The code named `name` ([`WarningCode::Other`] for a name of no reader of this
            /// build).
            pub fn from_name(name: &str) -> Self {
                match name {
                    $($name => WarningCode::$variant,)*
                    other => WarningCode::Other(other.to_string()),
                }
            }
        }
    };
}

warning_codes! {
    /// WAMIT: the `.out` declares a body of which the `.1` has no row at all.
    BodyWithoutData = "body-without-data",
    /// VERES: nonzero version-2 additional added-mass and damping matrices are not in the
    /// database (only the first matrices are).
    AdditionalMatricesIgnored = "additional-matrices-ignored",
    /// Capytaine: the `complex` coordinate is not labelled `re`, `im`.
    ComplexLabels = "complex-labels",
    /// Capytaine: a frequency appears twice with the same values; kept once.
    DuplicateFrequency = "duplicate-frequency",
    /// WAMIT, CSV: rows repeat earlier rows with identical values and were ignored.
    DuplicateRow = "duplicate-row",
    /// HAMS: a finite-depth run's ω = 0 and ω = ∞ rows, which HAMS computes for infinite depth,
    /// were left out.
    HamsDeepLimits = "hams-deep-limits",
    /// VERES: the coefficients depend on the heading; one heading was read.
    HeadingDependent = "heading-dependent",
    /// Nemoh: the A∞ column of `IRF.tec` changes between rows; its first row was used.
    IrfAinfVaries = "irf-ainf-varies",
    /// WAMIT, CSV: a nonzero damping at ω = 0 or ω = ∞ was taken as 0.
    LimitDampingIgnored = "limit-damping-ignored",
    /// Capytaine: no `g` in the file; Capytaine's default assumed.
    MissingG = "missing-g",
    /// Nemoh: a radiating DOF has no zone; its column carries no data.
    MissingRadiation = "missing-radiation",
    /// Capytaine: no `rho` in the file; Capytaine's default assumed.
    MissingRho = "missing-rho",
    /// WAMIT, CSV: a coupling lacks rows at some frequencies (0 there).
    MissingRows = "missing-rows",
    /// Capytaine: a coupling is NaN at every frequency; treated as without data.
    NanCoupling = "nan-coupling",
    /// Capytaine: the added mass at ω = 0 or ω = ∞ is NaN; not used.
    NanLimit = "nan-limit",
    /// Capytaine: a frequency with NaN (a failed solve) was skipped.
    NanSkipped = "nan-skipped",
    /// WAMIT, CSV: rows only at ω = 0 or ω = ∞, no finite frequency.
    NoFrequencies = "no-frequencies",
    /// [`crate::read`]: an option that does not apply to the format was ignored.
    OptionIgnored = "option-ignored",
    /// WAMIT: no `.out` and no length-scale option; ULEN = 1 assumed.
    UlenAssumed = "ulen-assumed",
    /// WAMIT: the length-scale option overrides the `.out`'s.
    UlenOverridden = "ulen-overridden",
    /// Capytaine: forward speed without `encounter_omega`; wave frequencies taken as given.
    WaveFrequencyAtSpeed = "wave-frequency-at-speed",
}

impl fmt::Display for WarningCode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

impl From<String> for WarningCode {
    fn from(name: String) -> Self {
        WarningCode::from_name(&name)
    }
}

impl From<WarningCode> for String {
    fn from(code: WarningCode) -> Self {
        code.as_str().to_string()
    }
}

/// Added mass and damping of all couplings of `n_dofs` degrees of freedom (6 per body, plus
/// generalised modes), dimensional SI, on an ascending grid of finite positive frequencies.
///
/// Index convention: `(i, k)` = (force DOF, motion DOF), zero-based, as WAMIT's `I, J`; axes as
/// the producing code defines them (WAMIT and Capytaine: z up). Conversions between conventions
/// are explicit functions (see [`crate::convention`]), never done by a reader.
///
/// Units: added mass kg (translation–translation), kg·m (mixed), kg·m² (rotation–rotation);
/// damping kg/s, kg·m/s, kg·m²/s.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HydroDatabase {
    /// Frequencies in rad/s, strictly ascending, finite and positive (ω = 0 and ω = ∞ go to
    /// [`HydroDatabase::a_zero`] and [`HydroDatabase::a_inf`]).
    pub omega: Vec<f64>,
    /// Added mass `A(ω)`.
    pub added_mass: Coefficients,
    /// Potential damping `B(ω)`.
    pub damping: Coefficients,
    /// Infinite-frequency added mass, when the file has it.
    pub a_inf: Option<Matrix>,
    /// Zero-frequency added mass, when the file has it.
    pub a_zero: Option<Matrix>,
    /// Water density, kg/m³ (for nondimensional formats: the value used to dimensionalise).
    pub rho: f64,
    /// Gravity, m/s².
    pub g: f64,
    /// Water depth in m, `None` for infinite depth or unknown.
    pub depth: Option<f64>,
    /// Forward speed in m/s the coefficients belong to (0 for zero speed).
    pub forward_speed: f64,
    /// Body names, one per body.
    pub bodies: Vec<String>,
    /// One label per DOF, e.g. `Surge` or `Body 1__Heave`.
    pub dof_labels: Vec<String>,
    /// Whether coupling `(i, k)` carries data in the file (`[i * n_dofs + k]`).
    pub has_data: Vec<bool>,
    /// Provenance.
    pub source: Source,
    /// Non-fatal observations made while reading.
    pub warnings: Vec<Warning>,
}

impl HydroDatabase {
    /// Number of degrees of freedom.
    pub fn n_dofs(&self) -> usize {
        self.added_mass.n_dofs
    }

    /// Number of finite positive frequencies.
    pub fn n_freqs(&self) -> usize {
        self.omega.len()
    }

    /// Whether coupling `(i, k)` (zero-based) carries data.
    pub fn coupling_has_data(&self, i: usize, k: usize) -> bool {
        self.has_data[i * self.n_dofs() + k]
    }

    /// Labels for `n_bodies` rigid bodies (6 DOFs each: `Surge` ... `Yaw`, prefixed `Body b__`
    /// when there are several bodies) followed by generalised modes `Mode7`, `Mode8`, ... up to
    /// `n_dofs` in total (WAMIT numbering: the first generalised mode is `6 * n_bodies + 1`).
    pub fn dof_labels_for_bodies(n_bodies: usize, n_dofs: usize) -> Vec<String> {
        const NAMES: [&str; 6] = ["Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw"];
        (0..n_dofs)
            .map(|d| {
                if d >= n_bodies * 6 {
                    format!("Mode{}", d + 1)
                } else if n_bodies > 1 {
                    format!("Body {}__{}", d / 6 + 1, NAMES[d % 6])
                } else {
                    NAMES[d % 6].to_string()
                }
            })
            .collect()
    }

    /// Standard 6-DOF labels for `n_bodies` bodies (`Surge` ... `Yaw`, prefixed `Body b__` when
    /// there are several bodies).
    pub fn default_dof_labels(n_dofs: usize) -> Vec<String> {
        const NAMES: [&str; 6] = ["Surge", "Sway", "Heave", "Roll", "Pitch", "Yaw"];
        let n_bodies = n_dofs.div_ceil(6);
        (0..n_dofs)
            .map(|d| {
                let name = if d < n_bodies * 6 {
                    NAMES[d % 6].to_string()
                } else {
                    format!("Mode{}", d + 1)
                };
                if n_bodies > 1 { format!("Body {}__{}", d / 6 + 1, name) } else { name }
            })
            .collect()
    }
}
