//! One module per subcommand; [`run`] dispatches.

mod convert;
mod demo;
mod fit;
mod fresp;
mod inspect;
mod targets;

use std::path::Path;

use crate::args::{Cli, Command, FrespCommand};
use crate::error::usage;

/// Runs the parsed command; `Ok` carries the exit code of a command that did its job (0, or
/// [`crate::error::EXIT_FAILED_MODELS`] when `fdi fit` wrote models of which some failed).
pub(crate) fn run(cli: Cli) -> anyhow::Result<u8> {
    let done = |r: anyhow::Result<()>| r.map(|()| 0);
    match cli.command {
        Command::Fit(args) => fit::run(&args),
        Command::Inspect(args) => done(inspect::run(&args)),
        Command::Convert(args) => done(convert::run(&args)),
        Command::Demo(args) => done(demo::run(&args)),
        Command::Fresp(FrespCommand::Fit(args)) => done(fresp::fit(&args)),
    }
}

/// Reads a hydrodynamic database with `options`, with the reader that ran; `-` is standard
/// input. A missing file is a usage error (exit 2), and so is a format that cannot be told at
/// all; a file that cannot be read or parsed is a data error (exit 1).
pub(crate) fn read_database(
    path: &Path,
    options: &fdi_io::ReadOptions,
) -> anyhow::Result<fdi_io::Read> {
    if path.as_os_str() != "-" && !path.exists() {
        return Err(usage(format!("{}: no such file", path.display())));
    }
    fdi_io::read(path, options).map_err(|e| {
        if matches!(e.kind, fdi_io::ReadErrorKind::UnknownFormat(_)) {
            usage(e.to_string())
        } else {
            e.into()
        }
    })
}
