//! Why a trainer could not start: its env or its hyperparameters.

/// A hyperparameter outside its range; names the field.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("hyperparameters: {field}: {reason}")]
pub struct HyperparameterError {
    /// The field at fault.
    pub field: &'static str,
    /// What is wrong with it.
    pub reason: String,
}

/// Why a training run could not start.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum TrainError {
    /// The env config is invalid.
    #[error(transparent)]
    Env(#[from] pong_env::ConfigError),
    /// A hyperparameter is invalid.
    #[error(transparent)]
    Hyperparameter(#[from] HyperparameterError),
    /// A saved training state is damaged or does not fit.
    #[error("training state: {0}")]
    State(#[from] super::StateError),
    /// Pixel observations that do not fit the game, or a net that does not fit them.
    #[error("{0}")]
    Pixels(String),
}

/// Checks of hyperparameter values, each naming its field.
pub(crate) mod check {
    use super::HyperparameterError;

    fn bad(field: &'static str, reason: impl Into<String>) -> HyperparameterError {
        HyperparameterError {
            field,
            reason: reason.into(),
        }
    }

    /// `v > 0` (and finite).
    pub fn positive(field: &'static str, v: f64) -> Result<(), HyperparameterError> {
        if v > 0.0 && v.is_finite() {
            Ok(())
        } else {
            Err(bad(field, format!("must be positive, got {v}")))
        }
    }

    /// `0 ≤ v ≤ 1`.
    pub fn unit(field: &'static str, v: f64) -> Result<(), HyperparameterError> {
        if (0.0..=1.0).contains(&v) {
            Ok(())
        } else {
            Err(bad(field, format!("must be in [0, 1], got {v}")))
        }
    }

    /// A finite number.
    pub fn finite(field: &'static str, v: f64) -> Result<(), HyperparameterError> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(bad(field, format!("must be finite, got {v}")))
        }
    }

    /// A number from 0 to `max`; `why` says what the limit keeps.
    pub fn at_most(
        field: &'static str,
        v: u64,
        max: u64,
        why: &str,
    ) -> Result<(), HyperparameterError> {
        if v > max {
            Err(bad(
                field,
                format!("must be at most {max} ({why}), got {v}"),
            ))
        } else {
            Ok(())
        }
    }

    /// A count from 1 to `max`.
    pub fn count(field: &'static str, v: u64, max: u64) -> Result<(), HyperparameterError> {
        if v == 0 {
            Err(bad(field, "must be at least 1"))
        } else if v > max {
            Err(bad(field, format!("must be at most {max}, got {v}")))
        } else {
            Ok(())
        }
    }

    /// Widest hidden layer a net may have.
    pub const MAX_WIDTH: usize = 4096;
    /// Most hidden layers a net may have.
    pub const MAX_DEPTH: usize = 8;

    /// Hidden widths from 1 to [`MAX_WIDTH`], at most [`MAX_DEPTH`] of them.
    pub fn widths(field: &'static str, hidden: &[usize]) -> Result<(), HyperparameterError> {
        if hidden.contains(&0) {
            Err(bad(field, "hidden widths must be positive"))
        } else if hidden.iter().any(|&w| w > MAX_WIDTH) {
            Err(bad(
                field,
                format!("hidden widths must be at most {MAX_WIDTH}"),
            ))
        } else if hidden.len() > MAX_DEPTH {
            Err(bad(field, format!("at most {MAX_DEPTH} hidden layers")))
        } else {
            Ok(())
        }
    }
}
