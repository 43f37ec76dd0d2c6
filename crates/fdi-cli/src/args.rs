//! Command-line arguments (clap derive): the raw flags. [`crate::options`] turns them into
//! validated settings; the words of enum-valued flags come from the libraries
//! ([`fdi_io::config::Choice`]), so a new reader or method adds no code here.

mod choice;

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use fdi_io::convention::AxesRequest;
use fdi_radiation::pipeline::AInf;
use fdi_radiation::{Method, OrderRule, PassivityMode};

pub(crate) use choice::InputFormat;

/// Frequency-domain identification of radiation-force models (Perez & Fossen 2009).
#[derive(Debug, Parser)]
#[command(name = "fdi", version, about, propagate_version = true)]
pub(crate) struct Cli {
    /// The command to run.
    #[command(subcommand)]
    pub(crate) command: Command,
}

/// Subcommands.
#[derive(Debug, Subcommand)]
pub(crate) enum Command {
    /// Identify radiation-force models of every coupling in a hydrodynamic file.
    Fit(Box<FitArgs>),
    /// Show what a hydrodynamic file holds.
    Inspect(InspectArgs),
    /// Convert a hydrodynamic file to fdi's tool-neutral JSON.
    Convert(ConvertArgs),
    /// Run the whole job on the embedded demo vessel and write the report.
    Demo(DemoArgs),
    /// Generic rational fits of a measured frequency response.
    #[command(subcommand)]
    Fresp(FrespCommand),
}

/// How a hydrodynamic file is read (shared by `fit`, `inspect` and `convert`).
#[derive(Debug, Clone, Args)]
pub(crate) struct ReadArgs {
    /// Input format (default: detected from content and extension).
    #[arg(long, value_parser = choice::input_format())]
    pub(crate) format: Option<InputFormat>,
    /// Water density used to dimensionalise nondimensional formats (WAMIT), kg/m³ [default: 1025].
    #[arg(long, value_name = "RHO")]
    pub(crate) rho: Option<f64>,
    /// WAMIT length scale ULEN, m (default: from the .out file, else 1).
    #[arg(long, value_name = "L")]
    pub(crate) ulen: Option<f64>,
    /// Forward speed to read from multi-speed files (VERES), m/s [default: 0].
    #[arg(long, value_name = "U")]
    pub(crate) speed: Option<f64>,
}

/// Arguments of `fdi fit`.
#[derive(Debug, Args)]
pub(crate) struct FitArgs {
    /// Hydrodynamic file (WAMIT .1, Capytaine .nc, Nemoh .tec, VERES .re7, CSV, JSON); `-` reads
    /// standard input.
    pub(crate) input: PathBuf,
    /// How to read the input.
    #[command(flatten)]
    pub(crate) read: ReadArgs,
    /// A∞ from the file (given) or estimated (default: given when the file has it).
    #[arg(long, value_parser = choice::parser::<AInf>())]
    pub(crate) ainf: Option<AInf>,
    /// Couplings to identify: `all` (with data), `diag`, or a list `3-3,5-3` (1-based force-motion).
    #[arg(long, value_name = "SET")]
    pub(crate) couplings: Option<String>,
    /// Largest order tried [default: 20].
    #[arg(long, value_name = "N")]
    pub(crate) max_order: Option<usize>,
    /// R² threshold of the order selection [default: 0.99].
    #[arg(long, value_name = "R2")]
    pub(crate) r2: Option<f64>,
    /// Order-selection rule [default: both].
    #[arg(long, value_parser = choice::parser::<OrderRule>())]
    pub(crate) order_rule: Option<OrderRule>,
    /// Fixed order of a coupling, e.g. `--order 3-3=4` (repeatable).
    #[arg(long = "order", value_name = "I-K=N")]
    pub(crate) orders: Vec<String>,
    /// Least-squares method [default: sk].
    #[arg(long, value_parser = choice::parser::<Method>())]
    pub(crate) method: Option<Method>,
    /// Lowest frequency used, rad/s.
    #[arg(long, value_name = "W")]
    pub(crate) wmin: Option<f64>,
    /// Highest frequency used, rad/s.
    #[arg(long, value_name = "W")]
    pub(crate) wmax: Option<f64>,
    /// Remove the sample nearest to W rad/s from a coupling, e.g. `--drop 3-3@2.51`, or from all
    /// couplings with `*@2.51` (repeatable).
    #[arg(long = "drop", value_name = "I-K@W")]
    pub(crate) drops: Vec<String>,
    /// Detect and remove wild points (irregular-frequency bands, isolated spikes, negative
    /// diagonal damping), as by default, and list each one removed with its reason.
    #[arg(long, conflicts_with = "no_clean")]
    pub(crate) auto_clean: bool,
    /// Fit every sample in range: no detection of wild points.
    #[arg(long)]
    pub(crate) no_clean: bool,
    /// Passivity handling; `enforce` also makes the whole matrix passive [default: diagonal].
    #[arg(long, value_parser = choice::parser::<PassivityMode>())]
    pub(crate) passivity: Option<PassivityMode>,
    /// Realise the whole matrix compactly (balanced truncation of the couplings' block sum, or
    /// common poles per motion DOF, or both, the fewest states): kept when it has fewer states, every coupling within 0.005 of its own R² and the matrix
    /// no less passive; written to the model file and the `.ss`.
    #[arg(long)]
    pub(crate) compact: bool,
    /// Axes of the data fitted and of the outputs: the data are converted before the fit, so
    /// A, B, A∞ and the models are in these axes. Each output's axes: the model file, the
    /// report, the table and the `.ss` are in these axes (recorded there); `--mss` is always in
    /// MSS's z-down axes; `--wamit` and `--bemio` write HydroDyn's and WEC-Sim's z-up axes and
    /// are refused with `z-down` [default: input]
    #[arg(long, value_parser = choice::parser::<AxesRequest>())]
    pub(crate) axes: Option<AxesRequest>,
    /// TOML file with the same options, and per-coupling ones (command-line flags win).
    #[arg(long, value_name = "FILE")]
    pub(crate) config: Option<PathBuf>,
    /// Model file to write: `.json`, or `.msgpack`/`.mpk` for MessagePack (another extension is
    /// refused), in the axes of `--axes` (its `axes` field); `-` for stdout (the table then goes
    /// to stderr).
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    pub(crate) output: Option<PathBuf>,
    /// Self-contained HTML report to write, in the axes of `--axes`; `-` for stdout.
    #[arg(long, value_name = "FILE")]
    pub(crate) report: Option<PathBuf>,
    /// OpenFAST HydroDyn state-space file to write, in the axes of `--axes` (named on line 1;
    /// HydroDyn's are z-up); `-` for stdout.
    #[arg(long, value_name = "FILE")]
    pub(crate) hydrodyn: Option<PathBuf>,
    /// MSS `vesselABC` structure to write (`.mat`, MSS's z-down axes); `-` for stdout.
    #[arg(long, value_name = "FILE")]
    pub(crate) mss: Option<PathBuf>,
    /// WAMIT `.1` with the A∞ used, for HydroDyn (ρ of the data, ULEN = 1; WAMIT's z-up axes,
    /// refused for z-down data); `-` for stdout.
    #[arg(long, value_name = "FILE")]
    pub(crate) wamit: Option<PathBuf>,
    /// WEC-Sim BEMIO HDF5 file (`.h5`, what `readBEMIOH5` reads) to write (WEC-Sim's z-up
    /// axes, refused for z-down data); `-` for stdout.
    #[arg(long, value_name = "FILE")]
    pub(crate) bemio: Option<PathBuf>,
    /// Print the model document as JSON on stdout instead of the table.
    #[arg(long)]
    pub(crate) json: bool,
    /// Run on one thread (the result is the same).
    #[arg(long)]
    pub(crate) single_thread: bool,
}

/// Arguments of `fdi inspect`.
#[derive(Debug, Args)]
pub(crate) struct InspectArgs {
    /// Hydrodynamic file; `-` reads standard input.
    pub(crate) input: PathBuf,
    /// How to read the input.
    #[command(flatten)]
    pub(crate) read: ReadArgs,
    /// Print one JSON object instead of the text summary.
    #[arg(long)]
    pub(crate) json: bool,
}

/// Arguments of `fdi convert`.
#[derive(Debug, Args)]
pub(crate) struct ConvertArgs {
    /// Hydrodynamic file; `-` reads standard input.
    pub(crate) input: PathBuf,
    /// How to read the input.
    #[command(flatten)]
    pub(crate) read: ReadArgs,
    /// Output JSON file (tool-neutral database, docs/hydro-db-json.md); `-` for stdout.
    #[arg(short = 'o', long = "output", value_name = "FILE")]
    pub(crate) output: PathBuf,
    /// Axes of the data written (the conversion is recorded in `source.metadata`) [default:
    /// input]
    #[arg(long, value_parser = choice::parser::<AxesRequest>())]
    pub(crate) axes: Option<AxesRequest>,
}

/// Arguments of `fdi demo`.
#[derive(Debug, Args)]
pub(crate) struct DemoArgs {
    /// Directory for the model, report and HydroDyn files.
    #[arg(long, value_name = "DIR", default_value = "fdi-demo")]
    pub(crate) out_dir: PathBuf,
}

/// `fdi fresp ...`
#[derive(Debug, Subcommand)]
pub(crate) enum FrespCommand {
    /// Fit H(s) = P(s)/Q(s) (Q monic) to samples in a CSV file with columns `omega,re,im` and optional `weight`.
    Fit(FrespFitArgs),
}

/// Arguments of `fdi fresp fit`.
#[derive(Debug, Args)]
pub(crate) struct FrespFitArgs {
    /// CSV file (`-` for standard input) with a header and columns `omega,re,im` (rad/s, real part, imaginary part), optional `weight`.
    pub(crate) data: PathBuf,
    /// Numerator degree M.
    #[arg(long = "num", value_name = "M")]
    pub(crate) num: usize,
    /// Denominator degree N (monic).
    #[arg(long = "den", value_name = "N")]
    pub(crate) den: usize,
    /// Prescribed zeros at s = 0 (included in M).
    #[arg(long, value_name = "Z", default_value_t = 0)]
    pub(crate) zeros_at_origin: usize,
    /// Estimation method.
    #[arg(long, value_parser = choice::parser::<Method>(), default_value = "sk")]
    pub(crate) method: Method,
    /// Iteration limit of the SK iteration.
    #[arg(long, value_name = "K", default_value_t = 20)]
    pub(crate) iterations: usize,
    /// Enforce stability: reflect unstable poles and re-estimate the numerator.
    #[arg(long)]
    pub(crate) stable: bool,
    /// Print one JSON object on stdout instead of the human-readable summary.
    #[arg(long)]
    pub(crate) json: bool,
}
