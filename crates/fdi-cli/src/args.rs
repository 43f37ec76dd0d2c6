//! Command-line arguments (clap derive). Raw arguments only; validation happens in the commands.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand, ValueEnum};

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
    /// Generic rational fits of a measured frequency response.
    #[command(subcommand)]
    Fresp(FrespCommand),
}

/// `fdi fresp ...`
#[derive(Debug, Subcommand)]
pub(crate) enum FrespCommand {
    /// Fit H(s) = P(s)/Q(s) (Q monic) to samples in a CSV file with columns omega,re,im[,weight].
    Fit(FrespFitArgs),
}

/// Estimation method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub(crate) enum MethodArg {
    /// Levy's linearised least squares (one solve).
    Levy,
    /// Sanathanan–Koerner iteration (default).
    Sk,
    /// Gauss–Newton / Levenberg–Marquardt on the output error, started from SK.
    Gn,
}

impl MethodArg {
    /// The library's method.
    pub(crate) fn to_method(self) -> fdi_fit::Method {
        match self {
            MethodArg::Levy => fdi_fit::Method::Levy,
            MethodArg::Sk => fdi_fit::Method::SanathananKoerner,
            MethodArg::Gn => fdi_fit::Method::GaussNewton,
        }
    }
}

/// Arguments of `fdi fresp fit`.
#[derive(Debug, Args)]
pub(crate) struct FrespFitArgs {
    /// CSV file with a header and columns `omega,re,im` (rad/s, real part, imaginary part), optional `weight`.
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
    #[arg(long, value_enum, default_value_t = MethodArg::Sk)]
    pub(crate) method: MethodArg,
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
