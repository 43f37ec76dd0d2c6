//! The `fdi` command-line tool: identification of radiation-force models from hydrodynamic
//! data, and generic rational fits of frequency responses.
//!
//! `main` parses the arguments, runs the command and maps the outcome to an exit code:
//! 0 success, 1 the data are bad or cannot support the request, 2 the command line is wrong,
//! 3 `fdi fit` wrote its outputs but the verdict on some coupling is `fail`; a signal that
//! interrupts the run ([`signals`]) exits with 128 + its number.

mod args;
mod commands;
mod error;
mod options;
mod output;
mod render;
mod signals;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    signals::install();
    let cli = match args::Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            // clap formats help, version and usage errors itself.
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    match commands::run(cli) {
        Ok(code) => ExitCode::from(code),
        Err(err) => {
            if error::is_broken_pipe(&err) {
                return ExitCode::SUCCESS;
            }
            output::error(&err);
            ExitCode::from(error::exit_code(&err))
        }
    }
}
