//! The package's exceptions, and the errors of the Rust crates in Python's terms.
//!
//! Each invalid-input error is a `ValueError` subclass a caller can catch on its own
//! (`ConfigError`, `AgentError`, `CheckpointError`, `StateError`); a file that cannot be read is
//! the `OSError` its errno names (`FileNotFoundError`, `PermissionError`, …), as `open` raises.
//! Messages are one line and speak of the Python call's arguments (`model=`), not of the
//! command line's flags.

use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::{create_exception, PyErr};
use std::fmt::Display;

create_exception!(
    pongsearch,
    ConfigError,
    PyValueError,
    "An env config, pixel spec or training setting that is not valid."
);
create_exception!(
    pongsearch,
    AgentError,
    PyValueError,
    "An AGENT string that is not valid, or an agent without the network it needs."
);
create_exception!(
    pongsearch,
    CheckpointError,
    PyValueError,
    "A network file that is damaged, not a pongsearch checkpoint, or does not fit its use."
);
create_exception!(
    pongsearch,
    StateError,
    PyValueError,
    "A game state that is not valid for the env."
);

/// `msg` as one line in the Python API's words: the command line's flags become the keyword
/// arguments that stand for them, and a JSON parser's position (the config went through JSON
/// on its way in, the caller never wrote any) is left out.
pub(crate) fn python_terms(msg: &str) -> String {
    let mut s = pong_env::fold_line(msg);
    for (flag, arg) in [
        ("give --model PATH", "pass model=PATH"),
        ("give --fnet PATH", "pass fnet=PATH"),
        ("--model", "model="),
        ("--fnet", "fnet="),
    ] {
        s = s.replace(flag, arg);
    }
    if let Some(at) = s.rfind(" at line ") {
        let tail = &s[at + " at line ".len()..];
        let mut words = tail.split(' ');
        let is_position = words.next().is_some_and(|n| n.parse::<u64>().is_ok())
            && words.next() == Some("column")
            && words.next().is_some_and(|n| n.parse::<u64>().is_ok())
            && words.next().is_none();
        if is_position {
            s.truncate(at);
            if s.ends_with(',') {
                s.pop();
            }
        }
    }
    s
}

/// An invalid env config, pixel spec or training setting.
pub(crate) fn config_error(e: impl Display) -> PyErr {
    ConfigError::new_err(python_terms(&e.to_string()))
}

/// An invalid game state.
pub(crate) fn state_error(e: impl Display) -> PyErr {
    StateError::new_err(python_terms(&e.to_string()))
}

/// A file that could not be read or written: the `OSError` subclass of its errno
/// (`OSError(errno, strerror, filename)` picks it, as for `open`).
pub(crate) fn io_error(path: &str, e: &std::io::Error) -> PyErr {
    match e.raw_os_error() {
        Some(errno) => {
            let text = std::io::Error::from_raw_os_error(errno).to_string();
            // Rust's text ends with " (os error N)": Python's strerror does not.
            let strerror = text.split(" (os error").next().unwrap_or(&text).to_string();
            PyOSError::new_err((errno, strerror, path.to_string()))
        }
        None => PyOSError::new_err(format!("{path}: {e}")),
    }
}

/// A checkpoint that could not be read, is damaged or does not fit.
pub(crate) fn checkpoint_error(e: &pong_agents::CheckpointError) -> PyErr {
    match e {
        pong_agents::CheckpointError::Io { path, source } => io_error(path, source),
        _ => CheckpointError::new_err(python_terms(&e.to_string())),
    }
}

/// An AGENT string, or what it was built from, that is not valid.
pub(crate) fn spec_error(e: &pong_agents::SpecError) -> PyErr {
    use pong_agents::SpecError as E;
    match e {
        E::Env(_) => config_error(e),
        E::Checkpoint(_) => CheckpointError::new_err(python_terms(&e.to_string())),
        _ => AgentError::new_err(python_terms(&e.to_string())),
    }
}

/// An error of a whole run (loading its networks, training).
pub(crate) fn run_error(e: &pong_run::Error) -> PyErr {
    use pong_run::Error as E;
    match e {
        E::Io { path, source } => io_error(path, source),
        E::Checkpoint(c) => checkpoint_error(c),
        E::Spec(s) => spec_error(s),
        E::Train(_) | E::Input(_) => config_error(e),
        _ => PyValueError::new_err(python_terms(&e.to_string())),
    }
}
