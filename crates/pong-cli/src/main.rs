//! `pongsearch`: the command-line surface of SPEC §6. Glue only: argument parsing, validation
//! into typed values, and output; the work is done by `pong-env` and `pong-agents`.

mod bench;
mod cli;
mod eval;
mod plot;
mod render;
mod reproduce;
mod simulate;
mod train;

use clap::Parser;
use std::process::ExitCode;

fn main() -> ExitCode {
    let args = match cli::Cli::try_parse() {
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
        cli::Command::Simulate => simulate::run(),
        cli::Command::Eval(a) => eval::run(a),
        cli::Command::Bench(a) => bench::run(a),
        cli::Command::Train(a) => train::run(a),
        cli::Command::Tabular(a) => train::tabular(a),
        cli::Command::Render(a) => render::run(a),
        cli::Command::Reproduce(a) => reproduce::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let code = if e.downcast_ref::<cli::BadInput>().is_some() {
                2
            } else {
                1
            };
            eprintln!("pongsearch: {e:#}");
            ExitCode::from(code)
        }
    }
}
