//! The validated-options stage between the raw flags ([`crate::args`]) and the commands:
//! a configuration file and the command line merged into one [`FitConfig`] (flags win), the
//! outputs asked for, and the reader options. Errors here are usage errors (exit 2) unless the
//! configuration file itself cannot be read or is an invalid model file (exit 1).

use std::path::PathBuf;

use fdi_io::ReadOptions;
use fdi_io::config::{ConfigError, FitConfig};

use crate::args::{FitArgs, ReadArgs};
use crate::error::usage;

/// What to write besides the summary.
#[derive(Debug, Default)]
pub(crate) struct Outputs {
    /// Model file (`.json` or `.msgpack`).
    pub(crate) model: Option<PathBuf>,
    /// HTML report.
    pub(crate) report: Option<PathBuf>,
    /// HydroDyn `.ss` file.
    pub(crate) hydrodyn: Option<PathBuf>,
    /// MSS `.mat` file.
    pub(crate) mss: Option<PathBuf>,
    /// WAMIT `.1` file.
    pub(crate) wamit: Option<PathBuf>,
    /// WEC-Sim BEMIO `.h5` file.
    pub(crate) bemio: Option<PathBuf>,
    /// Print the model document on stdout.
    pub(crate) json: bool,
    /// Run on one thread.
    pub(crate) single_thread: bool,
    /// List every removed sample with its reason under the table (`--auto-clean`).
    pub(crate) list_removed: bool,
}

/// Everything `fdi fit` was asked to do.
#[derive(Debug)]
pub(crate) struct FitSettings {
    /// The merged configuration (recorded in the model file).
    pub(crate) config: FitConfig,
    /// What to write.
    pub(crate) outputs: Outputs,
}

/// Merges `--config` and the flags of `fdi fit`.
pub(crate) fn fit(args: &FitArgs) -> anyhow::Result<FitSettings> {
    let mut config = match &args.config {
        Some(p) => FitConfig::load(p).map_err(config_error)?,
        None => FitConfig::default(),
    };
    let r = &args.read;
    set(&mut config.format, r.format.and_then(|f| f.0));
    set(&mut config.rho, r.rho);
    set(&mut config.ulen, r.ulen);
    set(&mut config.speed, r.speed);
    set(&mut config.ainf, args.ainf);
    set(&mut config.couplings, args.couplings.clone());
    set(&mut config.max_order, args.max_order);
    set(&mut config.r2, args.r2);
    set(&mut config.order_rule, args.order_rule);
    set(&mut config.method, args.method);
    set(&mut config.wmin, args.wmin);
    set(&mut config.wmax, args.wmax);
    set(&mut config.passivity, args.passivity);
    set(&mut config.axes, args.axes);
    if args.no_clean {
        config.auto_clean = Some(false);
    }
    if args.auto_clean {
        config.auto_clean = Some(true);
    }
    if args.compact {
        config.compact = Some(true);
    }
    for o in &args.orders {
        let (c, n) = o.split_once('=').ok_or_else(|| invalid_order(o))?;
        let n: usize = n.trim().parse().map_err(|_| invalid_order(o))?;
        config.orders.insert(c.trim().to_string(), n);
    }
    config.drop.extend(args.drops.iter().cloned());
    config.check().map_err(config_error)?;
    let outputs = Outputs {
        model: args.output.clone(),
        report: args.report.clone(),
        hydrodyn: args.hydrodyn.clone(),
        mss: args.mss.clone(),
        wamit: args.wamit.clone(),
        bemio: args.bemio.clone(),
        json: args.json,
        single_thread: args.single_thread,
        list_removed: args.auto_clean,
    };
    Ok(FitSettings { config, outputs })
}

/// The reader options of `inspect` and `convert`; a value outside its domain is a usage error.
pub(crate) fn read_options(args: &ReadArgs) -> anyhow::Result<ReadOptions> {
    let config = FitConfig {
        format: args.format.and_then(|f| f.0),
        rho: args.rho,
        ulen: args.ulen,
        speed: args.speed,
        ..FitConfig::default()
    };
    config.check().map_err(config_error)?;
    Ok(config.read_options())
}

fn set<T>(slot: &mut Option<T>, value: Option<T>) {
    if value.is_some() {
        *slot = value;
    }
}

fn invalid_order(o: &str) -> anyhow::Error {
    config_error(ConfigError::InvalidOrder(o.to_string()))
}

/// A configuration error with its exit class: the file's own problems (unreadable, an invalid
/// model file) are data errors, everything the user wrote wrongly is a usage error.
pub(crate) fn config_error(e: ConfigError) -> anyhow::Error {
    match e {
        ConfigError::Read(_) | ConfigError::NotAConfig { .. } => e.into(),
        _ => usage(e.to_string()),
    }
}
