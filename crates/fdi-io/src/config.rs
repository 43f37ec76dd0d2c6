//! The fit configuration: a TOML file, the `options` a model file records, and the typed
//! [`Plan`] of fdi-radiation's pipeline it becomes.
//!
//! [`FitConfig`] holds every choice of a fit with the spelling users write (`"3-3"`,
//! `"3-3@2.51"`, `"*@2.51"`, 1-based); fields left out take the defaults of `fdi fit --help`,
//! which [`FitConfig::effective`] fills in. A model file written by `fdi fit` records the merged
//! configuration with every default filled in and the wild points found turned into explicit
//! drops ([`FitConfig::record_cleaning`]), so reading its options back ([`FitConfig::load`])
//! reproduces the fit, byte for byte, without rerunning the detector. Every key is documented in
//! `docs/config.md`.
//! [`FitConfig::to_plan`] checks what can be checked without the data (names of couplings,
//! orders, thresholds) and gives the [`Plan`]; the pipeline checks the rest against the data.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use fdi_radiation::pipeline::{AInf, CouplingRequest, DropRequest, OrderRequest, Plan, Selection};
use fdi_radiation::{Method, OrderRule, PassivityMode};
use serde::{Deserialize, Serialize};

use crate::convention::AxesRequest;
use crate::database::Format;
use crate::error::ReadError;
use crate::read::ReadOptions;

#[cfg(test)]
mod tests;

/// Every choice of a fit, as a TOML configuration file holds it and as the model file records it.
///
/// A field that is `None` (or empty) takes its default; [`FitConfig::effective`] fills the
/// defaults in, as the model file records them. Every key is documented in `docs/config.md`;
/// an unknown key is refused with the list of the known ones (`deny_unknown_fields`), at every
/// level.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FitConfig {
    /// The fdi version that wrote these options (a model file's `options`); informational:
    /// read back and ignored by the fit, and replaced by the running version when recorded.
    pub fdi_version: Option<String>,
    /// Input format.
    pub format: Option<Format>,
    /// Water density for nondimensional formats, kg/m³.
    pub rho: Option<f64>,
    /// WAMIT length scale, m.
    pub ulen: Option<f64>,
    /// Forward speed, m/s.
    pub speed: Option<f64>,
    /// A∞ `given` or `estimate`.
    #[serde(default, with = "choice")]
    pub ainf: Option<AInf>,
    /// `all`, `diag` or `3-3,5-3` (default [`COUPLINGS_DEFAULT`]).
    pub couplings: Option<String>,
    /// Largest order.
    pub max_order: Option<usize>,
    /// R² threshold.
    pub r2: Option<f64>,
    /// Order rule, `both` or `either`.
    #[serde(default, with = "choice")]
    pub order_rule: Option<OrderRule>,
    /// Method, `levy`, `sk` or `gn`.
    #[serde(default, with = "choice")]
    pub method: Option<Method>,
    /// Lowest frequency, rad/s.
    pub wmin: Option<f64>,
    /// Highest frequency, rad/s.
    pub wmax: Option<f64>,
    /// Detect and remove wild points (default [`AUTO_CLEAN_DEFAULT`]).
    pub auto_clean: Option<bool>,
    /// Passivity handling, `check`, `select` or `enforce`.
    #[serde(default, with = "choice")]
    pub passivity: Option<PassivityMode>,
    /// Offer a compact realisation of the whole matrix (balanced truncation; default false).
    pub compact: Option<bool>,
    /// The axes the data are converted to before the fit, `input`, `z-down` or `z-up` (default
    /// `input`: the producing code's, unconverted).
    #[serde(default, with = "choice")]
    pub axes: Option<AxesRequest>,
    /// Fixed orders, `"3-3" = 4`.
    #[serde(default)]
    pub orders: BTreeMap<String, usize>,
    /// Dropped samples, `"3-3@2.51"` or `"*@2.51"`.
    #[serde(default)]
    pub drop: Vec<String>,
    /// Samples an earlier run's cleaning removed, with its reasons (`record_cleaning`): removed
    /// again without running the detector, so that the replay reproduces that model file.
    #[serde(default)]
    pub cleaned: Vec<CleanedSample>,
    /// Per-coupling settings, keyed `"5-3"`.
    #[serde(default)]
    pub coupling: BTreeMap<String, CouplingConfig>,
}

/// The default of [`FitConfig::couplings`]: every coupling with data.
pub const COUPLINGS_DEFAULT: &str = "all";

/// The default of [`FitConfig::auto_clean`]: `fdi fit` removes wild points unless told not to
/// (the pipeline's own [`Plan::default`] does not, so that library callers opt in).
pub const AUTO_CLEAN_DEFAULT: bool = true;

/// A sample an earlier run's cleaning removed.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CleanedSample {
    /// The sample, `"3-3@2.51"` (as a drop).
    pub at: String,
    /// Why it was removed, as that run said.
    pub reason: String,
}

/// Settings of one coupling in a configuration file.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CouplingConfig {
    /// Lowest frequency, rad/s.
    pub wmin: Option<f64>,
    /// Highest frequency, rad/s.
    pub wmax: Option<f64>,
    /// Fixed order.
    pub order: Option<usize>,
    /// Frequencies to drop, rad/s.
    #[serde(default)]
    pub drop: Vec<f64>,
}

/// What is wrong with a configuration.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ConfigError {
    /// The configuration file does not exist.
    #[error("{}: no such file", .0.display())]
    Missing(PathBuf),
    /// The configuration path is a directory.
    #[error("{}: is a directory, not a configuration file", .0.display())]
    Directory(PathBuf),
    /// The TOML text does not parse or has unknown keys.
    #[error("{}: {message}", path.display())]
    Toml {
        /// The file.
        path: PathBuf,
        /// What the TOML parser said.
        message: String,
    },
    /// The file could not be read, or a model file given as configuration is invalid.
    #[error(transparent)]
    Read(#[from] ReadError),
    /// A model file's options are not a fit configuration.
    #[error("{}: the model file's options are not a fit configuration: {message}", path.display())]
    NotAConfig {
        /// The file.
        path: PathBuf,
        /// What did not match.
        message: String,
    },
    /// A coupling name is not `i-k`.
    #[error("invalid coupling `{0}`: expected `i-k` with 1-based DOF numbers, e.g. 3-5")]
    InvalidCoupling(String),
    /// A coupling is outside the matrix.
    #[error("coupling {i}-{k} is out of range: the file has DOFs 1..{n_dofs}")]
    CouplingOutOfRange {
        /// Force DOF as written, 1-based.
        i: usize,
        /// Motion DOF as written, 1-based.
        k: usize,
        /// Number of DOFs of the data.
        n_dofs: usize,
    },
    /// An order is not a number >= 2.
    #[error("invalid order `{0}`: expected `i-k=N` with N >= 2")]
    InvalidOrder(String),
    /// A drop is not `i-k@omega` or `*@omega`.
    #[error("invalid --drop `{0}`: expected `i-k@omega` or `*@omega`")]
    InvalidDrop(String),
    /// A drop's frequency is not a finite positive number.
    #[error(
        "invalid --drop `{drop}`: `{omega}` is not a frequency (expected a finite number > 0 rad/s)"
    )]
    InvalidDropFrequency {
        /// The drop as written.
        drop: String,
        /// Its frequency part.
        omega: String,
    },
    /// The largest order is below the smallest radiation model.
    #[error("--max-order {0}: the smallest radiation model has order 2")]
    MaxOrder(usize),
    /// An order is above the largest the drivers fit ([`fdi_radiation::MAX_ORDER`]).
    #[error("{what}: the largest order fdi fits is {max}")]
    OrderTooHigh {
        /// The option as the user spelled it (`--max-order 1000`, `--order 3-3=99`).
        what: String,
        /// The order asked.
        order: usize,
        /// The largest order.
        max: usize,
    },
    /// A number is outside its domain (NaN, infinite, negative, zero where it must be positive).
    #[error("{what} {value}: expected {expected}")]
    Value {
        /// The option as the user spelled it (`--rho`, `[coupling."3-3"] wmin`).
        what: String,
        /// The value given.
        value: f64,
        /// What the value must be.
        expected: &'static str,
    },
    /// The R² threshold is not in (0, 1].
    #[error("--r2 {0}: expected a threshold in (0, 1]")]
    R2(f64),
}

impl FitConfig {
    /// Reads a configuration: TOML, or the `options` of a model file written by `fdi fit` (JSON
    /// or MessagePack, by extension), which reproduces that fit.
    ///
    /// # Errors
    ///
    /// [`ConfigError::Missing`], [`ConfigError::Directory`], [`ConfigError::Toml`],
    /// [`ConfigError::Read`] or [`ConfigError::NotAConfig`].
    pub fn load(path: &Path) -> Result<Self, ConfigError> {
        if !path.exists() {
            return Err(ConfigError::Missing(path.to_path_buf()));
        }
        if path.is_dir() {
            return Err(ConfigError::Directory(path.to_path_buf()));
        }
        let ext = path.extension().map(|e| e.to_string_lossy().to_ascii_lowercase());
        if matches!(ext.as_deref(), Some("json" | "msgpack" | "mpk")) {
            let model = crate::model::read_model(path)?;
            return serde_json::from_value(model.options).map_err(|e| ConfigError::NotAConfig {
                path: path.to_path_buf(),
                message: e.to_string(),
            });
        }
        let text = crate::text::read_text(path)?;
        toml::from_str(&text).map_err(|e| ConfigError::Toml {
            path: path.to_path_buf(),
            message: e.to_string().trim_end().to_string(),
        })
    }

    /// Checks every number of the configuration against its domain, without the data: ρ and
    /// ULEN finite and positive, the speed finite, frequency bounds finite and non-negative with
    /// `wmin < wmax`, drop frequencies finite and positive, orders at most
    /// [`fdi_radiation::MAX_ORDER`] and `r2` in (0, 1]. [`FitConfig::to_plan`] calls it; a front
    /// end calls it before reading any data, so that a wrong option is reported first.
    ///
    /// # Errors
    ///
    /// [`ConfigError::Value`], [`ConfigError::OrderTooHigh`], [`ConfigError::MaxOrder`],
    /// [`ConfigError::R2`] or [`ConfigError::InvalidOrder`], naming the option.
    pub fn check(&self) -> Result<(), ConfigError> {
        const POSITIVE: &str = "a finite positive number";
        const FINITE: &str = "a finite number";
        const FREQUENCY: &str = "a finite frequency >= 0 rad/s";
        let value = |what: &str, value: f64, expected| ConfigError::Value {
            what: what.to_string(),
            value,
            expected,
        };
        let check = |what: &str, v: Option<f64>, ok: fn(f64) -> bool, expected| match v {
            Some(x) if !ok(x) => Err(value(what, x, expected)),
            _ => Ok(()),
        };
        let positive = |x: f64| x.is_finite() && x > 0.0;
        let frequency = |x: f64| x.is_finite() && x >= 0.0;
        check("--rho", self.rho, positive, POSITIVE)?;
        check("--ulen", self.ulen, positive, POSITIVE)?;
        check("--speed", self.speed, f64::is_finite, FINITE)?;
        check_range("--wmin", self.wmin, "--wmax", self.wmax, frequency, FREQUENCY)?;
        if let Some(m) = self.max_order {
            if m < 2 {
                return Err(ConfigError::MaxOrder(m));
            }
            check_order(format!("--max-order {m}"), m)?;
        }
        if let Some(r2) = self.r2
            && !(r2 > 0.0 && r2 <= 1.0)
        {
            return Err(ConfigError::R2(r2));
        }
        for (c, &order) in &self.orders {
            if order < 2 {
                return Err(ConfigError::InvalidOrder(format!("{c}={order}")));
            }
            check_order(format!("--order {c}={order}"), order)?;
        }
        for (c, cc) in &self.coupling {
            let key = |k: &str| format!("[coupling.\"{c}\"] {k}");
            check_range(&key("wmin"), cc.wmin, &key("wmax"), cc.wmax, frequency, FREQUENCY)?;
            if let Some(order) = cc.order {
                if order < 2 {
                    return Err(ConfigError::InvalidOrder(format!("{c}={order}")));
                }
                check_order(format!("{} = {order}", key("order")), order)?;
            }
            for &w in &cc.drop {
                check(&key("drop"), Some(w), positive, "a finite frequency > 0 rad/s")?;
            }
        }
        for d in self.drop.iter().chain(self.cleaned.iter().map(|c| &c.at)) {
            drop_frequency(d)?;
        }
        Ok(())
    }

    /// The reader options of this configuration.
    pub fn read_options(&self) -> ReadOptions {
        let mut options = ReadOptions { format: self.format, ..ReadOptions::default() };
        if let Some(rho) = self.rho {
            options.rho = rho;
        }
        options.ulen = self.ulen;
        options.speed = self.speed;
        options
    }

    /// The pipeline's plan for data of `n_dofs` DOFs.
    ///
    /// # Errors
    ///
    /// [`ConfigError`] for a coupling name that does not parse or is out of range, a drop that
    /// does not parse, and every value [`FitConfig::check`] refuses.
    pub fn to_plan(&self, n_dofs: usize) -> Result<Plan, ConfigError> {
        self.check()?;
        let mut plan = Plan::default();
        plan.selection = match self.couplings.as_deref().unwrap_or(COUPLINGS_DEFAULT).trim() {
            "all" => Selection::All,
            "diag" => Selection::Diagonal,
            list => Selection::List(
                list.split(',')
                    .map(|c| parse_coupling(c.trim(), n_dofs))
                    .collect::<Result<_, _>>()?,
            ),
        };
        plan.a_inf = self.ainf.unwrap_or(plan.a_inf);
        let options = &mut plan.options;
        options.method = self.method.unwrap_or(options.method);
        // Every value was checked above (`check`).
        if let Some(m) = self.max_order {
            options.max_order = m;
        }
        if let Some(r2) = self.r2 {
            options.r2_threshold = r2;
        }
        options.order_rule = self.order_rule.unwrap_or(options.order_rule);
        plan.passivity = self.passivity.unwrap_or(plan.passivity);
        plan.wmin = self.wmin;
        plan.wmax = self.wmax;
        for (c, &order) in &self.orders {
            let coupling = parse_coupling(c, n_dofs)?;
            plan.orders.push(OrderRequest {
                coupling,
                order,
                label: format!("--order {c}={order}"),
            });
        }
        for (c, cc) in &self.coupling {
            let coupling = parse_coupling(c, n_dofs)?;
            plan.couplings.push(CouplingRequest {
                coupling,
                wmin: cc.wmin,
                wmax: cc.wmax,
                order: cc.order,
                drops: cc.drop.clone(),
                label: format!("[coupling.\"{c}\"]"),
            });
        }
        for d in &self.drop {
            let (c, omega) = drop_frequency(d)?;
            let coupling =
                if c.trim() == "*" { None } else { Some(parse_coupling(c.trim(), n_dofs)?) };
            plan.drops.push(DropRequest {
                coupling,
                omega,
                label: format!("--drop {d}"),
                reason: None,
            });
        }
        for c in &self.cleaned {
            let (coupling, omega) = drop_frequency(&c.at)?;
            let coupling = Some(parse_coupling(coupling.trim(), n_dofs)?);
            plan.drops.push(DropRequest {
                coupling,
                omega,
                label: format!("cleaned {}", c.at),
                reason: Some(c.reason.clone()),
            });
        }
        plan.auto_clean = self.auto_clean.unwrap_or(AUTO_CLEAN_DEFAULT);
        plan.compact = self.compact.unwrap_or(plan.compact);
        Ok(plan)
    }

    /// This configuration with every default filled in, as the model file records it: the
    /// defaults are those of [`Plan::default`] (A∞ mode, method, order limit and rule, R²
    /// threshold, passivity mode, compact), [`ReadOptions::default`] (ρ),
    /// [`COUPLINGS_DEFAULT`], [`AUTO_CLEAN_DEFAULT`] and [`AxesRequest::default`], the ones [`FitConfig::to_plan`] applies,
    /// so both configurations give the same plan. Options without a default stay `None`:
    /// `format` (detected from the file), `ulen` and `speed` (the file's own), `wmin` and `wmax`
    /// (the data's band), and the per-coupling settings (the global ones).
    pub fn effective(&self) -> FitConfig {
        let plan = Plan::default();
        let mut c = self.clone();
        c.rho.get_or_insert(ReadOptions::default().rho);
        c.ainf.get_or_insert(plan.a_inf);
        c.couplings.get_or_insert_with(|| COUPLINGS_DEFAULT.to_string());
        c.max_order.get_or_insert(plan.options.max_order);
        c.r2.get_or_insert(plan.options.r2_threshold);
        c.order_rule.get_or_insert(plan.options.order_rule);
        c.method.get_or_insert(plan.options.method);
        c.auto_clean.get_or_insert(AUTO_CLEAN_DEFAULT);
        c.passivity.get_or_insert(plan.passivity);
        c.compact.get_or_insert(plan.compact);
        c.axes.get_or_insert(AxesRequest::default());
        c
    }

    /// Records the wild points that cleaning removed, with their reasons, in
    /// [`FitConfig::cleaned`] and switches cleaning off, so that this configuration reproduces
    /// `identification`, model file byte for byte, without the detector.
    pub fn record_cleaning(&mut self, identification: &fdi_radiation::pipeline::Identification) {
        if self.auto_clean == Some(false) {
            return;
        }
        for job in &identification.jobs {
            for (f, why) in &job.samples.removed {
                if let fdi_radiation::pipeline::Removal::WildPoint(_) = why {
                    self.cleaned.push(CleanedSample {
                        at: format!("{}-{}@{}", job.i + 1, job.k + 1, identification.omega[*f]),
                        reason: why.to_string(),
                    });
                }
            }
        }
        self.auto_clean = Some(false);
    }
}

/// `lo` and `hi` each valid by `ok`, and `lo < hi` when both are given.
fn check_range(
    lo_name: &str,
    lo: Option<f64>,
    hi_name: &str,
    hi: Option<f64>,
    ok: fn(f64) -> bool,
    expected: &'static str,
) -> Result<(), ConfigError> {
    for (what, v) in [(lo_name, lo), (hi_name, hi)] {
        if let Some(x) = v.filter(|&x| !ok(x)) {
            return Err(ConfigError::Value { what: what.to_string(), value: x, expected });
        }
    }
    match (lo, hi) {
        (Some(l), Some(h)) if l >= h => Err(ConfigError::Value {
            what: hi_name.to_string(),
            value: h,
            expected: "a frequency above the lower bound",
        }),
        _ => Ok(()),
    }
}

/// An order within [`fdi_radiation::MAX_ORDER`].
fn check_order(what: String, order: usize) -> Result<(), ConfigError> {
    if order > fdi_radiation::MAX_ORDER {
        return Err(ConfigError::OrderTooHigh { what, order, max: fdi_radiation::MAX_ORDER });
    }
    Ok(())
}

/// The coupling part and the frequency of a drop `i-k@omega` / `*@omega`; the frequency must be
/// a finite positive number (`inf` and `nan` parse as floats but name no sample).
fn drop_frequency(d: &str) -> Result<(&str, f64), ConfigError> {
    let (c, w) = d.split_once('@').ok_or_else(|| ConfigError::InvalidDrop(d.to_string()))?;
    match w.trim().parse::<f64>() {
        Ok(omega) if omega.is_finite() && omega > 0.0 => Ok((c, omega)),
        _ => Err(ConfigError::InvalidDropFrequency { drop: d.to_string(), omega: w.to_string() }),
    }
}

/// Parses a 1-based `i-k` into 0-based indices within `n_dofs`.
///
/// # Errors
///
/// [`ConfigError::InvalidCoupling`] or [`ConfigError::CouplingOutOfRange`].
pub fn parse_coupling(s: &str, n_dofs: usize) -> Result<(usize, usize), ConfigError> {
    let parsed = s.split_once('-').and_then(|(a, b)| {
        Some((a.trim().parse::<usize>().ok()?, b.trim().parse::<usize>().ok()?))
    });
    match parsed {
        Some((i, k)) if (1..=n_dofs).contains(&i) && (1..=n_dofs).contains(&k) => {
            Ok((i - 1, k - 1))
        }
        Some((i, k)) => Err(ConfigError::CouplingOutOfRange { i, k, n_dofs }),
        None => Err(ConfigError::InvalidCoupling(s.to_string())),
    }
}

/// A library enum that configurations and the command line name by a lowercase word: the one
/// list of its words and their help, so that the CLI's value parsers, the TOML keys and the
/// model file's `options` agree, and a new variant is added in one place.
pub trait Choice: Copy + Sized + Send + Sync + 'static {
    /// The values a user can name, in the order documented.
    const ALL: &'static [Self];
    /// The word of `self`.
    fn word(self) -> &'static str;
    /// One line of help on `self`.
    fn help(self) -> &'static str;
    /// The value of a word (exact, lowercase).
    fn from_word(word: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|v| v.word() == word)
    }
}

/// The library enums name themselves (`ALL`, `name`, `description`); this only lists which of
/// their values a user may name.
macro_rules! choice {
    ($t:ty, $all:expr) => {
        impl Choice for $t {
            const ALL: &'static [Self] = &$all;
            fn word(self) -> &'static str {
                self.name()
            }
            fn help(self) -> &'static str {
                self.description()
            }
        }
    };
}

choice!(Format, Format::ALL);
// `auto`, the default, is named too: the model file records the effective mode.
choice!(AInf, [AInf::Auto, AInf::Given, AInf::Estimate]);
choice!(OrderRule, OrderRule::ALL);
choice!(Method, Method::ALL);
choice!(PassivityMode, PassivityMode::USER_FACING);
choice!(AxesRequest, AxesRequest::ALL);

/// Serde of an optional [`Choice`] as its word.
mod choice {
    use serde::{Deserialize, Deserializer, Serializer, de::Error};

    use super::Choice;

    pub(super) fn serialize<S: Serializer, T: Choice>(
        value: &Option<T>,
        serializer: S,
    ) -> Result<S::Ok, S::Error> {
        match value {
            Some(v) => serializer.serialize_str(v.word()),
            None => serializer.serialize_none(),
        }
    }

    pub(super) fn deserialize<'de, D: Deserializer<'de>, T: Choice>(
        deserializer: D,
    ) -> Result<Option<T>, D::Error> {
        // `null` (a model file's option without a value) is `None`, as for the other keys.
        let Some(word) = Option::<String>::deserialize(deserializer)? else {
            return Ok(None);
        };
        T::from_word(&word).map(Some).ok_or_else(|| {
            // serde's own wording for an unknown enum variant.
            let names: Vec<String> = T::ALL.iter().map(|v| format!("`{}`", v.word())).collect();
            let expected = match names.as_slice() {
                [one] => one.clone(),
                [a, b] => format!("{a} or {b}"),
                _ => format!("one of {}", names.join(", ")),
            };
            D::Error::custom(format!("unknown variant `{word}`, expected {expected}"))
        })
    }
}
