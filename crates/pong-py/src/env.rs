//! One game and its state: what `pongsearch.PongEnv` steps.

use crate::errors::{config_error, state_error};
use crate::{env_config, value_error};
use numpy::{PyArray1, PyArray3, PyArrayMethods};
use pong_env::render::Canvas;
use pong_env::{Game, Noise, PixelConfig, PixelRenderer, State, PRESETS};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The names of the presets.
#[pyfunction]
pub fn presets() -> Vec<&'static str> {
    PRESETS.to_vec()
}

/// One game (`config`: a preset name or a JSON config document) and its current state.
#[pyclass(module = "pongsearch._native")]
pub struct NativeEnv {
    pub(crate) game: Game,
    pub(crate) state: State,
    /// The episode's wind to come (docs/game.md §1.8).
    noise: Noise,
    canvas: Option<Canvas>,
    obs: Vec<f32>,
    /// Pixel observations (docs/game.md §1.9), when asked for: the renderer and the stack.
    pixels: Option<(PixelRenderer, Vec<u8>)>,
    /// Episodes started by `reset`: the render's episode counter.
    episodes: u64,
}

impl NativeEnv {
    fn obs_array<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        self.game.observe(&self.state, &mut self.obs);
        PyArray1::from_slice(py, &self.obs)
    }

    /// Starts the pixel stack afresh from the current state (`fresh`) or pushes its frame.
    fn render_pixels(&mut self, fresh: bool) {
        if let Some((r, buf)) = &mut self.pixels {
            if fresh {
                r.reset(&self.game, &self.state, buf);
            } else {
                r.push(&self.game, &self.state, buf);
            }
        }
    }
}

#[pymethods]
impl NativeEnv {
    #[new]
    fn new(config: &str) -> PyResult<Self> {
        let game = Game::new(env_config(config)?).map_err(config_error)?;
        let state = game.reset(0);
        let obs = vec![0.0; game.obs_len()];
        Ok(NativeEnv {
            game,
            state,
            noise: Noise::of_episode(0),
            canvas: None,
            obs,
            pixels: None,
            episodes: 0,
        })
    }

    /// Turns on pixel observations made as `spec` says (`pixels[:scale=S,stack=K]`), stacked
    /// from the current state; returns their shape `(stack, height, width)`.
    fn use_pixels(&mut self, spec: &str) -> PyResult<(usize, usize, usize)> {
        let cfg = PixelConfig::parse(spec).map_err(config_error)?;
        let r = PixelRenderer::new(&self.game, cfg).map_err(config_error)?;
        let [k, h, w] = r.shape();
        let buf = vec![0u8; r.len()];
        self.pixels = Some((r, buf));
        self.render_pixels(true);
        Ok((k, h, w))
    }

    /// The pixel observation of the current state and the frames before it, `(stack, height,
    /// width)` grey levels.
    fn pixel_obs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let Some((r, buf)) = &self.pixels else {
            return Err(PyValueError::new_err(
                "this env makes no pixel observations (obs_type=\"pixels\" turns them on)",
            ));
        };
        PyArray1::from_slice(py, buf)
            .reshape(r.shape())
            .map_err(value_error)
    }

    /// Joint actions, `3^rackets`.
    #[getter]
    fn n_actions(&self) -> usize {
        self.game.n_actions()
    }

    /// Length of the observation, `4·balls + rackets`.
    #[getter]
    fn obs_len(&self) -> usize {
        self.game.obs_len()
    }

    /// The config as a JSON document.
    #[getter]
    fn config_json(&self) -> String {
        serde_json::to_string(self.game.config()).unwrap_or_default()
    }

    /// Hits so far in this episode.
    #[getter]
    fn hits(&self) -> u64 {
        self.state.hits
    }

    /// Frames so far in this episode.
    #[getter]
    fn steps(&self) -> u64 {
        self.state.steps
    }

    /// Bounds of every observation entry that any reachable state stays within: those of
    /// docs/game.md §1.5, with room below the floor for a ball's last step of a miss.
    fn observation_bounds(&self) -> (Vec<f32>, Vec<f32>) {
        let (lo, mut hi) = self.game.obs_bounds();
        let below = self.game.config().max_abs_vy() as f32;
        for b in 0..self.game.n_balls() {
            hi[4 * b + 1] += below;
        }
        (lo, hi)
    }

    /// Starts episode `seed` (the Rust `Game::reset(seed)`); returns its observation.
    fn reset<'py>(&mut self, py: Python<'py>, seed: u64) -> Bound<'py, PyArray1<f32>> {
        self.state = self.game.reset(seed);
        self.noise = Noise::of_episode(seed);
        self.episodes += 1;
        self.render_pixels(true);
        self.obs_array(py)
    }

    /// One frame with joint action `action`: `(observation, reward, terminated, truncated)`.
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: i64,
    ) -> PyResult<(Bound<'py, PyArray1<f32>>, f64, bool, bool)> {
        let n = self.game.n_actions() as i64;
        if !(0..n).contains(&action) {
            return Err(PyValueError::new_err(format!(
                "action {action} is out of range: this game has actions 0..{}",
                n - 1
            )));
        }
        let st = self
            .game
            .step_noisy(&mut self.state, action as usize, &self.noise);
        self.render_pixels(false);
        Ok((self.obs_array(py), st.reward, st.terminated, st.truncated))
    }

    /// The current observation.
    fn observe<'py>(&mut self, py: Python<'py>) -> Bound<'py, PyArray1<f32>> {
        self.obs_array(py)
    }

    /// The current state as JSON (`{"balls": [...], "rackets": [...], "hits", "steps"}`).
    fn state_json(&self) -> String {
        pong_env::simulate::state_to_json(&self.game, &self.state)
    }

    /// Sets the current state from JSON (as [`NativeEnv::state_json`] gives it).
    fn set_state_json(&mut self, text: &str) -> PyResult<()> {
        self.state = pong_env::simulate::state_from_json(&self.game, text).map_err(state_error)?;
        self.render_pixels(true);
        Ok(())
    }

    /// The current state drawn as `pongsearch render` draws it, `(height, width, 3)` RGB.
    fn render<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let canvas = self.canvas.get_or_insert_with(|| Canvas::new(&self.game));
        canvas.draw(&self.game, &self.state, self.episodes.max(1));
        let (h, w) = (canvas.height(), canvas.width());
        let mut rgb = vec![0u8; h * w * 3];
        canvas.rgb(&mut rgb);
        PyArray1::from_vec(py, rgb)
            .reshape([h, w, 3])
            .map_err(value_error)
    }
}
