//! Value networks from Python: a checkpoint's outputs on observations (to check a PyTorch copy
//! against), the input features it reads, its metadata.

use crate::errors::{checkpoint_error, config_error};
use crate::{env_config, value_error};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pong_agents::{Checkpoint, Features, ValueNet};
use pong_env::{Ball, Game, State};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::Path;

/// The states that the rows of `obs` (`[n, obs_len]` raw observations of `game`) describe.
fn states_of(game: &Game, obs: &PyReadonlyArray2<'_, f32>) -> PyResult<Vec<State>> {
    let (k, m) = (game.n_balls(), game.n_rackets());
    let d = 4 * k + m;
    if obs.shape()[1] != d {
        return Err(PyValueError::new_err(format!(
            "observations of {} values, this game's have {d}",
            obs.shape()[1]
        )));
    }
    let a = obs.as_array();
    Ok(a.rows()
        .into_iter()
        .map(|row| {
            let mut s = State::default();
            for (b, ball) in s.balls.iter_mut().enumerate().take(k) {
                *ball = Ball {
                    x: row[4 * b] as f64,
                    y: row[4 * b + 1] as f64,
                    vx: row[4 * b + 2] as f64,
                    vy: row[4 * b + 3] as f64,
                };
            }
            for (i, c) in s.rackets.iter_mut().enumerate().take(m) {
                *c = row[4 * k + i] as f64;
            }
            s
        })
        .collect())
}

/// Every output of the checkpoint at `path` on the states of `obs` (rows of raw observations
/// of `config`), `[n, outputs]`: what the Rust agents see.
#[pyfunction]
pub fn values<'py>(
    py: Python<'py>,
    path: &str,
    config: &str,
    obs: PyReadonlyArray2<'py, f32>,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let game = Game::new(env_config(config)?).map_err(config_error)?;
    let c = Checkpoint::load(Path::new(path)).map_err(|e| checkpoint_error(&e))?;
    c.check_fits(path, &game, c.kind, c.net.shape().output)
        .map_err(|e| checkpoint_error(&e))?;
    let mut v = ValueNet::from_checkpoint(&c);
    let k = c.net.shape().output;
    per_state(py, &game, &obs, k, |s, o| v.outputs(&game, s, o))
}

/// An `(n, width)` array: for each of the `n` states of `obs`, the row `row` writes.
fn per_state<'py>(
    py: Python<'py>,
    game: &Game,
    obs: &PyReadonlyArray2<'py, f32>,
    width: usize,
    mut row: impl FnMut(&State, &mut [f32]),
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let states = states_of(game, obs)?;
    let mut out = vec![0.0f32; states.len() * width];
    for (s, o) in states.iter().zip(out.chunks_exact_mut(width)) {
        row(s, o);
    }
    PyArray1::from_vec(py, out)
        .reshape([states.len(), width])
        .map_err(value_error)
}

/// The raw (unscaled) input features `name` (`obs`, `landing`) of the states of `obs`.
#[pyfunction]
pub fn features<'py>(
    py: Python<'py>,
    config: &str,
    obs: PyReadonlyArray2<'py, f32>,
    name: &str,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let game = Game::new(env_config(config)?).map_err(config_error)?;
    let f = Features::parse(name)
        .ok_or_else(|| PyValueError::new_err(format!("features `{name}`: obs or landing")))?;
    per_state(py, &game, &obs, f.len(&game), |s, o| f.write(&game, s, o))
}

/// The bounds networks scale features `name` of `config` with (min-max to [0, 1]).
#[pyfunction]
pub fn feature_bounds(config: &str, name: &str) -> PyResult<(Vec<f32>, Vec<f32>)> {
    let game = Game::new(env_config(config)?).map_err(config_error)?;
    let f = Features::parse(name)
        .ok_or_else(|| PyValueError::new_err(format!("features `{name}`: obs or landing")))?;
    Ok(f.bounds(&game))
}

/// A checkpoint's metadata as a JSON object (kind, shape, env, obs_lo, obs_hi, features, …),
/// after the same checks the Rust loader makes.
#[pyfunction]
pub fn checkpoint_info(path: &str) -> PyResult<String> {
    let c = Checkpoint::load(Path::new(path)).map_err(|e| checkpoint_error(&e))?;
    let mut m = serde_json::Map::new();
    m.insert("kind".into(), c.kind.as_str().into());
    m.insert(
        "shape".into(),
        serde_json::to_value(c.net.shape()).map_err(value_error)?,
    );
    m.insert(
        "env".into(),
        serde_json::to_value(&c.env).map_err(value_error)?,
    );
    m.insert("obs_lo".into(), c.obs_lo.clone().into());
    m.insert("obs_hi".into(), c.obs_hi.clone().into());
    m.insert("features".into(), c.features().name().into());
    m.insert("hyperparameters".into(), c.hyperparameters.clone().into());
    for (k, v) in &c.extra {
        m.entry(k.clone()).or_insert_with(|| v.clone().into());
    }
    Ok(serde_json::Value::Object(m).to_string())
}

/// The outputs of the convolutional net at `path` (a `pongsearch-cnn/1` file) on `x`
/// (`[n, channels, height, width]`, float32, as it reads them), `[n, outputs]`.
#[pyfunction]
pub fn cnn_values<'py>(
    py: Python<'py>,
    path: &str,
    x: numpy::PyReadonlyArray4<'py, f32>,
) -> PyResult<Bound<'py, PyArray2<f32>>> {
    let (net, _) =
        pong_agents::value::load_cnn(Path::new(path)).map_err(|e| checkpoint_error(&e))?;
    let shape = x.shape();
    let want = net.shape().input;
    if shape[1..] != want[..] {
        return Err(PyValueError::new_err(format!(
            "inputs of shape {:?}, this net reads [n, {}, {}, {}]",
            shape, want[0], want[1], want[2]
        )));
    }
    let n = shape[0];
    let data = x
        .as_slice()
        .map_err(|_| PyValueError::new_err("the inputs must be a contiguous array"))?;
    let k = net.shape().output;
    let mut ws = net.workspace(n);
    let mut out = vec![0.0f32; n * k];
    net.forward(data, n, &mut ws, &mut out);
    PyArray1::from_vec(py, out)
        .reshape([n, k])
        .map_err(value_error)
}

/// The metadata of the convolutional net at `path` (its `shape` as JSON, its `format`, …).
#[pyfunction]
pub fn cnn_info(path: &str) -> PyResult<std::collections::BTreeMap<String, String>> {
    let (_, meta) =
        pong_agents::value::load_cnn(Path::new(path)).map_err(|e| checkpoint_error(&e))?;
    Ok(meta)
}
