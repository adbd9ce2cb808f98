//! Any agent of the AGENT strings, built from Python: what `pongsearch.Agent` acts with.

use crate::env_config;
use crate::errors::{config_error, run_error, spec_error, state_error};
use numpy::PyReadonlyArray1;
use pong_agents::{Agent, AgentSpec};
use pong_env::{Ball, Game, State};
use pong_run::Models;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::Path;
use std::sync::Mutex;

/// An agent (`spec`: an AGENT string) on `config`, with the checkpoints it needs. Frozen: a
/// Python agent used from several threads takes turns at the lock (one decision at a time)
/// instead of failing to borrow.
#[pyclass(module = "pongsearch._native", frozen)]
pub struct NativeAgent {
    game: Game,
    agent: Mutex<Box<dyn Agent>>,
    spec: String,
}

impl NativeAgent {
    /// The agent, for one call (a panic in another thread's search leaves it usable).
    fn agent(&self) -> std::sync::MutexGuard<'_, Box<dyn Agent>> {
        self.agent.lock().unwrap_or_else(|p| p.into_inner())
    }

    /// The agent's action in `s`, the GIL released while it waits for the agent and searches.
    fn act(&self, py: Python<'_>, s: &State) -> usize {
        py.detach(|| self.agent().act(&self.game, s))
    }

    /// The state an observation describes (counters 0: search ignores them).
    fn state_of(&self, obs: &[f32]) -> PyResult<State> {
        let (k, m) = (self.game.n_balls(), self.game.n_rackets());
        if obs.len() != 4 * k + m {
            return Err(PyValueError::new_err(format!(
                "an observation of {} values, this game's have {}",
                obs.len(),
                4 * k + m
            )));
        }
        let mut s = State::default();
        for (b, ball) in s.balls.iter_mut().enumerate().take(k) {
            let v = &obs[4 * b..4 * b + 4];
            *ball = Ball {
                x: v[0] as f64,
                y: v[1] as f64,
                vx: v[2] as f64,
                vy: v[3] as f64,
            };
        }
        for (i, c) in s.rackets.iter_mut().enumerate().take(m) {
            *c = obs[4 * k + i] as f64;
        }
        Ok(s)
    }
}

#[pymethods]
impl NativeAgent {
    #[new]
    #[pyo3(signature = (spec, config, model=None, fnet=None))]
    fn new(spec: &str, config: &str, model: Option<&str>, fnet: Option<&str>) -> PyResult<Self> {
        let game = Game::new(env_config(config)?).map_err(config_error)?;
        let parsed = AgentSpec::parse(spec).map_err(|e| spec_error(&e))?;
        let models =
            Models::load(model.map(Path::new), fnet.map(Path::new)).map_err(|e| run_error(&e))?;
        let factory = parsed
            .factory(&game, &models.inputs())
            .map_err(|e| spec_error(&e))?;
        let mut agent = factory();
        agent.reset(&game, 0);
        Ok(NativeAgent {
            game,
            agent: Mutex::new(agent),
            spec: parsed.to_string(),
        })
    }

    /// The AGENT string, normalised.
    #[getter]
    fn spec(&self) -> String {
        self.spec.clone()
    }

    /// Starts an episode: the agent's own randomness reseeded from `seed`.
    fn reset(&self, py: Python<'_>, seed: u64) {
        py.detach(|| self.agent().reset(&self.game, seed));
    }

    /// The joint action in the state an observation describes.
    fn act_obs(&self, py: Python<'_>, obs: PyReadonlyArray1<'_, f32>) -> PyResult<usize> {
        let s = match obs.as_slice() {
            Ok(v) => self.state_of(v)?,
            Err(_) => self.state_of(&obs.as_array().to_vec())?,
        };
        Ok(self.act(py, &s))
    }

    /// The joint action in a state given as JSON (as `PongEnv.state` gives it).
    fn act_state_json(&self, py: Python<'_>, text: &str) -> PyResult<usize> {
        let s = pong_env::simulate::state_from_json(&self.game, text).map_err(state_error)?;
        Ok(self.act(py, &s))
    }

    /// Frames its search simulated since the last reset.
    #[getter]
    fn sim_frames(&self, py: Python<'_>) -> u64 {
        py.detach(|| self.agent().sim_frames())
    }

    /// States its networks evaluated since the last reset.
    #[getter]
    fn net_evals(&self, py: Python<'_>) -> u64 {
        py.detach(|| self.agent().work().net_evals)
    }

    /// Its decisions' work since the last reset, in frames: simulated frames plus every network
    /// evaluation at its cost in frames (what frame budgets are spent by).
    #[getter]
    fn work(&self, py: Python<'_>) -> u64 {
        py.detach(|| self.agent().work().cost)
    }

    /// Observation length it expects.
    #[getter]
    fn obs_len(&self) -> usize {
        self.game.obs_len()
    }
}
