//! The native core of the `pongsearch` Python package: the game, a vector env writing into
//! numpy arrays, search agents, value networks and DVN training, each a thin PyO3 layer over
//! the Rust crates. The Gymnasium classes live in Python (`python/pongsearch/`).
#![deny(clippy::unwrap_used, clippy::expect_used)]

mod agent;
mod env;
mod errors;
mod nets;
mod train;
mod vec_env;

use pyo3::prelude::*;

/// Other errors of the Rust crates as Python `ValueError`s (one line each); invalid input has
/// the exceptions of [`errors`].
pub(crate) fn value_error(e: impl std::fmt::Display) -> PyErr {
    pyo3::exceptions::PyValueError::new_err(errors::python_terms(&e.to_string()))
}

/// A config from a preset name or a JSON document (any `EnvConfig` field, or a preset with
/// overrides).
pub(crate) fn env_config(config: &str) -> PyResult<pong_env::EnvConfig> {
    let trimmed = config.trim_start();
    if trimmed.starts_with('{') {
        pong_env::EnvConfig::from_json_str(config).map_err(errors::config_error)
    } else {
        pong_env::EnvConfig::preset(config).map_err(errors::config_error)
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<env::NativeEnv>()?;
    m.add_class::<vec_env::NativeVecEnv>()?;
    m.add_class::<agent::NativeAgent>()?;
    m.add_function(wrap_pyfunction!(nets::values, m)?)?;
    m.add_function(wrap_pyfunction!(nets::cnn_values, m)?)?;
    m.add_function(wrap_pyfunction!(nets::cnn_info, m)?)?;
    m.add_function(wrap_pyfunction!(nets::features, m)?)?;
    m.add_function(wrap_pyfunction!(nets::feature_bounds, m)?)?;
    m.add_function(wrap_pyfunction!(nets::checkpoint_info, m)?)?;
    m.add_function(wrap_pyfunction!(train::train_dvn, m)?)?;
    m.add_function(wrap_pyfunction!(env::presets, m)?)?;
    let py = m.py();
    m.add("ConfigError", py.get_type::<errors::ConfigError>())?;
    m.add("AgentError", py.get_type::<errors::AgentError>())?;
    m.add("CheckpointError", py.get_type::<errors::CheckpointError>())?;
    m.add("StateError", py.get_type::<errors::StateError>())?;
    m.add("EPISODE_STRIDE", vec_env::STRIDE)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
