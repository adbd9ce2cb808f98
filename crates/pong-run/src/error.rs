//! What can go wrong with a run, each in one line naming the file or the setting at fault.

use pong_agents::{CheckpointError, SpecError, TrainError};

/// Why a run could not be done.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The cause.
        source: std::io::Error,
    },
    /// A checkpoint is damaged or does not fit.
    #[error(transparent)]
    Checkpoint(#[from] CheckpointError),
    /// The env or the hyperparameters are invalid.
    #[error(transparent)]
    Train(#[from] TrainError),
    /// An AGENT string is invalid.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// Another input is invalid (a config file, an option).
    #[error("{0}")]
    Input(String),
    /// Drawing a chart or a picture failed.
    #[error("{0}")]
    Draw(String),
    /// A signal asked the program to stop between two steps of work.
    #[error("stopped by {}", signal.name())]
    Stopped {
        /// The signal.
        signal: Signal,
    },
    /// A signal asked the run to stop; its checkpoint is written.
    #[error("stopped by {} after {at}; its checkpoint is in {dir}", signal.name())]
    Interrupted {
        /// The signal.
        signal: Signal,
        /// How far the run got (`episode 40 of 400`).
        at: String,
        /// The run directory.
        dir: String,
    },
}

impl Error {
    /// The error of an I/O operation on `path`.
    pub fn io(path: &std::path::Path, source: std::io::Error) -> Self {
        Error::Io {
            path: path.display().to_string(),
            source,
        }
    }

    /// Whether the user's input is at fault (a file, a setting), not the program.
    pub fn is_bad_input(&self) -> bool {
        !matches!(
            self,
            Error::Draw(_) | Error::Interrupted { .. } | Error::Stopped { .. }
        )
    }
}

/// A signal number.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Signal(pub i32);

impl Signal {
    /// Its name (`SIGINT`, `SIGTERM`).
    pub fn name(self) -> String {
        match self.0 {
            2 => "SIGINT".into(),
            15 => "SIGTERM".into(),
            n => format!("signal {n}"),
        }
    }

    /// The exit code a shell reports for it, 128 + signal.
    pub fn exit_code(self) -> u8 {
        (128 + self.0).clamp(0, 255) as u8
    }
}
