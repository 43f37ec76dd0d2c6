//! The in-memory hydrodynamic database every reader produces.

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
    /// Reader that produced the database.
    pub format: Format,
    /// Free-form facts the reader found (code version, length scale, IPEROUT, speed chosen, ...).
    pub metadata: Vec<(String, String)>,
}

/// A named, non-fatal observation made while reading (the data were used anyway).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Warning {
    /// Line in the input (1-based), when one line is concerned.
    pub line: Option<usize>,
    /// Short machine-readable name, e.g. `nan-skipped`, `duplicate-row`.
    pub code: String,
    /// Human-readable explanation.
    pub message: String,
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
