//! `pongsearch`: the command-line surface. Glue only: arguments are parsed and validated into
//! typed values, the work is done by the library crates, and results are printed.

mod args;
mod commands;
mod error;
mod progress;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = match args::Cli::try_parse() {
        Ok(a) => a,
        Err(e) => {
            use clap::error::ErrorKind::*;
            if matches!(
                e.kind(),
                DisplayHelp | DisplayVersion | DisplayHelpOnMissingArgumentOrSubcommand
            ) {
                e.exit();
            }
            // Usage errors on one line, like every other bad input.
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("bad arguments");
            eprintln!("pongsearch: {}", first.trim_start_matches("error: "));
            return ExitCode::from(2);
        }
    };
    let result = match args.command {
        args::Command::Simulate => commands::simulate::run(),
        args::Command::Eval(a) => commands::eval::run(a),
        args::Command::Bench(a) => commands::bench::run(a),
        args::Command::Train(a) => commands::train::run(a),
        args::Command::Tabular(a) => commands::tabular::run(a),
        args::Command::Render(a) => commands::render::run(a),
        args::Command::Reproduce(a) => commands::reproduce::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let code = if e.downcast_ref::<error::BadInput>().is_some() {
                2
            } else {
                1
            };
            eprintln!("pongsearch: {e:#}");
            ExitCode::from(code)
        }
    }
}
