//! DVN training from Python: the same run directory as `pongsearch train dvn`.

use crate::errors::{config_error, run_error, spec_error};
use crate::{env_config, value_error};
use pong_agents::{AgentSpec, DvnConfig};
use pong_run::resume::Options;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use std::path::Path;

/// Trains a DVN on `config` into `out` (resuming a run with the same settings found there);
/// `hyperparameters` is a JSON object of `DvnConfig` fields over the table the env gets (thesis
/// tables 3.2/3.3, [`pong_agents::learn::TableChoice`]). Returns the run directory.
#[pyfunction]
#[pyo3(signature = (config, out, hyperparameters, search="greedy", checkpoint_every=20, env_name="custom"))]
pub fn train_dvn(
    py: Python<'_>,
    config: &str,
    out: &str,
    hyperparameters: &str,
    search: &str,
    checkpoint_every: u64,
    env_name: &str,
) -> PyResult<String> {
    let env = env_config(config)?;
    let base = DvnConfig::for_env(&env);
    let mut merged = serde_json::to_value(&base).map_err(value_error)?;
    let over: serde_json::Value = serde_json::from_str(hyperparameters).map_err(config_error)?;
    match (&mut merged, over) {
        (serde_json::Value::Object(m), serde_json::Value::Object(o)) => m.extend(o),
        _ => return Err(config_error("hyperparameters must be a JSON object")),
    }
    let cfg: DvnConfig = serde_json::from_value(merged).map_err(config_error)?;
    cfg.validate().map_err(config_error)?;
    let spec = AgentSpec::parse(search).map_err(|e| spec_error(&e))?;
    let opts = Options {
        checkpoint_every: checkpoint_every.max(1),
        ..Options::default()
    };
    let dir = Path::new(out).to_path_buf();
    let mut raised = None;
    let run = py.detach(|| {
        std::thread::scope(|scope| {
            let run = scope.spawn(|| {
                pong_run::train::dvn(env_name, &env, &cfg, &spec, &dir, &opts, &mut |_| {})
            });
            // Python's signal handlers run on this thread: look every POLL whether one raised
            // (Ctrl-C's KeyboardInterrupt), and if so ask the run to stop after its episode,
            // which writes the checkpoint.
            while !run.is_finished() {
                std::thread::sleep(POLL);
                if raised.is_none() {
                    if let Err(e) = Python::attach(|py| py.check_signals()) {
                        raised = Some(e);
                        pong_run::interrupt::request(2);
                    }
                }
            }
            run.join()
        })
    });
    if let Some(e) = raised {
        pong_run::interrupt::clear();
        return Err(e);
    }
    match run {
        Ok(r) => r.map_err(|e| run_error(&e))?,
        Err(_) => return Err(PyRuntimeError::new_err("the training thread panicked")),
    };
    Ok(dir.display().to_string())
}

/// How often a training run from Python looks for Ctrl-C.
const POLL: std::time::Duration = std::time::Duration::from_millis(50);
