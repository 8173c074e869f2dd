//! The `mico` command-line program.

mod cli;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    let code = match cli::run(args) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            let mut source = std::error::Error::source(e.as_ref());
            while let Some(s) = source {
                eprintln!("  caused by: {s}");
                source = s.source();
            }
            ExitCode::from(2)
        }
    };
    // A race returns before its loser stops (its output is printed by now): let the loser
    // reach its stop check, so that the process never exits under a solver still running.
    mico::backends::race::join_stragglers();
    code
}
