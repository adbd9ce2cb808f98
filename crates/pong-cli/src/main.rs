//! `pongsearch`: the command-line surface. Glue only: arguments are parsed and validated into
//! typed values, the work is done by the library crates, and results are printed.

// Nothing a user gives may reach an unwrap or expect: bad input is an error, never a panic.
#![deny(clippy::unwrap_used, clippy::expect_used)]

mod args;
mod commands;
mod error;
mod progress;

use clap::Parser;
use std::process::ExitCode;

/// Like other Unix tools, end quietly when stdout is closed early (`pongsearch … | head`)
/// instead of failing on the broken pipe.
fn default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to its default is always sound; no handler runs.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    default_sigpipe();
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
            // One line whatever the message quotes.
            eprintln!("pongsearch: {}", pong_env::fold_line(&format!("{e:#}")));
            ExitCode::from(error::exit_code(&e))
        }
    }
}
