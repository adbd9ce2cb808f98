//! The error that maps to exit code 2: bad input from the user (a config, a file, an argument
//! value), reported in one line.

use std::fmt;

/// Bad input from the user: exit code 2.
#[derive(Debug)]
pub struct BadInput(pub String);

impl fmt::Display for BadInput {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BadInput {}

/// Wraps any displayable error as [`BadInput`].
pub fn bad(e: impl fmt::Display) -> anyhow::Error {
    anyhow::Error::new(BadInput(e.to_string()))
}

/// A run's error: bad input unless the program itself failed (drawing a chart).
pub fn from_run(e: pong_run::Error) -> anyhow::Error {
    if e.is_bad_input() {
        bad(e)
    } else {
        anyhow::Error::new(e)
    }
}

/// Loads `--env`: a preset name or a config file; errors are bad input.
pub fn load_env(arg: &str) -> anyhow::Result<pong_env::EnvConfig> {
    pong_env::EnvConfig::from_arg(arg).map_err(|e| bad(format!("--env {arg}: {e}")))
}
