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

/// A run stopped by a signal, with how to resume it; exits with the shell's 128 + signal.
#[derive(Debug)]
pub struct Stopped {
    /// What happened and how to resume.
    pub text: String,
    /// The exit code.
    pub code: u8,
}

impl fmt::Display for Stopped {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

impl std::error::Error for Stopped {}

/// `e` as [`Stopped`] (with `how`, the command that resumes) if a signal stopped the run.
pub fn stopped(e: anyhow::Error, how: &str) -> anyhow::Error {
    let signal = e
        .chain()
        .find_map(|c| match c.downcast_ref::<pong_run::Error>() {
            Some(
                pong_run::Error::Interrupted { signal, .. } | pong_run::Error::Stopped { signal },
            ) => Some(*signal),
            _ => None,
        });
    match signal {
        Some(signal) => anyhow::Error::new(Stopped {
            text: format!("{e:#}; {how}"),
            code: signal.exit_code(),
        }),
        None => e,
    }
}

/// The exit code of an error: 2 for bad input, the shell's 128 + signal for a run stopped by a
/// signal, 1 otherwise.
pub fn exit_code(e: &anyhow::Error) -> u8 {
    if let Some(s) = e.downcast_ref::<Stopped>() {
        return s.code;
    }
    if e.chain().any(|c| c.downcast_ref::<BadInput>().is_some()) {
        return 2;
    }
    1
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

/// Reads `--obs`: `vector` (or nothing) is `None`, `pixels[:scale=S,stack=K]` its settings.
pub fn parse_obs(arg: Option<&str>) -> anyhow::Result<Option<pong_env::pixels::PixelConfig>> {
    match arg {
        None | Some("vector") => Ok(None),
        Some(a) if a.starts_with("pixels") => pong_env::pixels::PixelConfig::parse(a)
            .map(Some)
            .map_err(|e| bad(format!("--obs {a}: {}", e.0))),
        Some(a) => Err(bad(format!(
            "--obs {a}: expected vector or pixels[:scale=S,stack=K]"
        ))),
    }
}
