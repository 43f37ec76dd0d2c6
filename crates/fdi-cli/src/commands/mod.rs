//! One module per subcommand; [`run`] dispatches.

mod fresp;

use crate::args::{Cli, Command, FrespCommand};

/// Runs the parsed command.
pub(crate) fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        Command::Fresp(FrespCommand::Fit(args)) => fresp::fit(&args),
    }
}
