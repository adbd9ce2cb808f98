//! Any agent of the AGENT strings, built from Python: what `pongsearch.Agent` acts with.

use crate::{env_config, value_error};
use numpy::PyReadonlyArray1;
use pong_agents::{Agent, AgentSpec};
use pong_env::{Ball, Game, State};
use pong_run::Models;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::path::Path;
use std::sync::Mutex;

/// An agent (`spec`: an AGENT string) on `config`, with the checkpoints it needs.
#[pyclass(module = "pongsearch._native")]
pub struct NativeAgent {
    game: Game,
    /// Behind a lock because Python objects may be shared between threads.
    agent: Mutex<Box<dyn Agent>>,
    spec: String,
}

impl NativeAgent {
    fn agent_mut(&mut self) -> &mut Box<dyn Agent> {
        self.agent.get_mut().unwrap_or_else(|p| p.into_inner())
    }

    /// The agent's action in `s`, the GIL released while it searches.
    fn act(&mut self, py: Python<'_>, s: &State) -> usize {
        let game = &self.game;
        let agent = self.agent.get_mut().unwrap_or_else(|p| p.into_inner());
        py.detach(|| agent.act(game, s))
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
        let game = Game::new(env_config(config)?).map_err(value_error)?;
        let parsed = AgentSpec::parse(spec).map_err(value_error)?;
        let models =
            Models::load(model.map(Path::new), fnet.map(Path::new)).map_err(value_error)?;
        let factory = parsed
            .factory(&game, &models.inputs())
            .map_err(value_error)?;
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
    fn reset(&mut self, seed: u64) {
        let game = &self.game;
        let agent = self.agent.get_mut().unwrap_or_else(|p| p.into_inner());
        agent.reset(game, seed);
    }

    /// The joint action in the state an observation describes.
    fn act_obs(&mut self, py: Python<'_>, obs: PyReadonlyArray1<'_, f32>) -> PyResult<usize> {
        let s = match obs.as_slice() {
            Ok(v) => self.state_of(v)?,
            Err(_) => self.state_of(&obs.as_array().to_vec())?,
        };
        Ok(self.act(py, &s))
    }

    /// The joint action in a state given as JSON (as `PongEnv.state` gives it).
    fn act_state_json(&mut self, py: Python<'_>, text: &str) -> PyResult<usize> {
        let s = pong_env::simulate::state_from_json(&self.game, text).map_err(value_error)?;
        Ok(self.act(py, &s))
    }

    /// Frames its search simulated since the last reset.
    #[getter]
    fn sim_frames(&mut self) -> u64 {
        self.agent_mut().sim_frames()
    }

    /// States its networks evaluated since the last reset.
    #[getter]
    fn net_evals(&mut self) -> u64 {
        self.agent_mut().work().net_evals
    }

    /// Its decisions' work since the last reset, in frames: simulated frames plus every network
    /// evaluation at its cost in frames (what frame budgets are spent by).
    #[getter]
    fn work(&mut self) -> u64 {
        self.agent_mut().work().cost
    }

    /// Observation length it expects.
    #[getter]
    fn obs_len(&self) -> usize {
        self.game.obs_len()
    }
}
