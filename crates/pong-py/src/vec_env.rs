//! N games stepped at once, writing observations, rewards and flags into numpy arrays it
//! allocated once: what `pongsearch.PongVecEnv` steps.

use crate::env_config;
use crate::errors::config_error;
use numpy::{PyArray1, PyArray2, PyArray4, PyArrayMethods, PyReadonlyArray1};
use pong_env::{PixelConfig, PixelRenderer, VecEnv};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

/// Seed distance between consecutive episodes of one env: after `reset(seed=s)`, env `e`'s
/// `j`-th episode is the Rust episode `s + e + j·STRIDE`.
pub const STRIDE: u64 = 1 << 32;

/// The most envs one vector env holds (`pongsearch.vector.MAX_NUM_ENVS`).
const MAX_ENVS: usize = 1 << 20;

/// The vector env core (`num_envs` games of one config) and the arrays it writes into.
#[pyclass(module = "pongsearch._native")]
pub struct NativeVecEnv {
    envs: VecEnv,
    /// The actions as the core takes them, one per env.
    actions: Vec<u32>,
    /// Observations, `[num_envs, obs_len]` float32.
    obs: Py<PyArray2<f32>>,
    /// Rewards, `[num_envs]` float64.
    rewards: Py<PyArray1<f64>>,
    /// Terminated flags, `[num_envs]` bool.
    terminated: Py<PyArray1<bool>>,
    /// Truncated flags, `[num_envs]` bool.
    truncated: Py<PyArray1<bool>>,
    /// Hits and frames so far of each env's episode, `[num_envs]` int64 each (`info`).
    hits: Py<PyArray1<i64>>,
    steps: Py<PyArray1<i64>>,
    /// Pixel observations (docs/game.md §1.9), when asked for.
    pixels: Option<Pixels>,
}

/// The vector env's pixel observations: `[num_envs, stack, height, width]` bytes, and what
/// each env's stack needs at the next publish.
struct Pixels {
    /// One renderer per block of [`PIXEL_ENVS_PER_TASK`] envs, made once: the blocks render
    /// side by side without cloning a renderer every step.
    renderers: Vec<PixelRenderer>,
    obs: Py<PyArray4<u8>>,
    /// Per env: 0 up to date, 1 stepped (push its frame), 2 started afresh (restack).
    pending: Vec<u8>,
}

/// Envs one renderer draws, one after the other (blocks of them render side by side).
const PIXEL_ENVS_PER_TASK: usize = 64;

/// Per-env marks of [`Pixels::pending`].
const STEPPED: u8 = 1;
const FRESH: u8 = 2;

fn contiguous<T>(r: Result<T, numpy::AsSliceError>, what: &str) -> PyResult<T> {
    r.map_err(|_| PyValueError::new_err(format!("{what} must be a contiguous numpy array")))
}

/// The output arrays as Python sees them (observations: float32 states or uint8 pixels).
type Buffers<'py> = (
    Bound<'py, PyAny>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
);

/// Where the core writes a step's results.
struct Out<'a> {
    obs: &'a mut [f32],
    rewards: &'a mut [f64],
    terminated: &'a mut [bool],
    truncated: &'a mut [bool],
}

impl NativeVecEnv {
    /// The output arrays as slices.
    ///
    /// # Safety
    /// The GIL must be held (by `py`) until the slices are dropped, and the call must not run
    /// Python code meanwhile: the arrays are private to this object (Python sees them, but
    /// only while it holds the GIL), so nothing else reads or writes them while we do.
    unsafe fn out<'a>(&'a self, py: Python<'a>) -> PyResult<Out<'a>> {
        // SAFETY: per this function's contract; the arrays were created contiguous by `new`
        // and are never resized.
        unsafe {
            Ok(Out {
                obs: contiguous(self.obs.bind(py).as_slice_mut(), "observations")?,
                rewards: contiguous(self.rewards.bind(py).as_slice_mut(), "rewards")?,
                terminated: contiguous(self.terminated.bind(py).as_slice_mut(), "terminated")?,
                truncated: contiguous(self.truncated.bind(py).as_slice_mut(), "truncated")?,
            })
        }
    }

    /// Brings every env's pixel stack up to date (nothing without pixels).
    fn publish_pixels(&mut self, py: Python<'_>) -> PyResult<()> {
        let Some(p) = &mut self.pixels else {
            return Ok(());
        };
        // SAFETY: `py` holds the GIL for this whole call, which runs no Python code, and the
        // array is private to this object and was created contiguous.
        let all = contiguous(unsafe { p.obs.bind(py).as_slice_mut() }, "observations")?;
        use rayon::prelude::*;
        let len = p.renderers[0].len();
        let envs = &self.envs;
        // Blocks of envs side by side, each with its own renderer (each env's stack is its
        // own: the result does not depend on the threads).
        let block = PIXEL_ENVS_PER_TASK;
        all.par_chunks_mut(block * len)
            .zip(p.pending.par_chunks_mut(block))
            .zip(p.renderers.par_iter_mut())
            .enumerate()
            .for_each(|(k, ((obs, marks), r))| {
                for (i, (obs, mark)) in obs.chunks_exact_mut(len).zip(marks).enumerate() {
                    let e = k * block + i;
                    match std::mem::take(mark) {
                        FRESH => r.reset(envs.game(), &envs.state(e), obs),
                        STEPPED => r.push(envs.game(), &envs.state(e), obs),
                        _ => {}
                    }
                }
            });
        Ok(())
    }

    /// Writes each env's hits and frames so far.
    fn publish_counters(&self, py: Python<'_>) -> PyResult<()> {
        // SAFETY: as for `out`: the GIL is held and no Python code runs; private arrays.
        let (hits, steps) = unsafe {
            (
                contiguous(self.hits.bind(py).as_slice_mut(), "hits")?,
                contiguous(self.steps.bind(py).as_slice_mut(), "steps")?,
            )
        };
        for (h, &v) in hits.iter_mut().zip(self.envs.hits()) {
            *h = v as i64;
        }
        for (s, &v) in steps.iter_mut().zip(self.envs.steps()) {
            *s = v as i64;
        }
        Ok(())
    }

    /// Marks env `e`'s pixel stack to start afresh.
    fn restack(&mut self, e: usize) {
        if let Some(p) = &mut self.pixels {
            p.pending[e] = FRESH;
        }
    }

    /// Writes the observations, rewards and flags of every env.
    fn publish(&mut self, py: Python<'_>) -> PyResult<()> {
        self.publish_pixels(py)?;
        // SAFETY: `py` holds the GIL for this whole call, which runs no Python code.
        let out = unsafe { self.out(py)? };
        if self.pixels.is_none() {
            // With pixels the state observations are not handed out: not made.
            self.envs.observe(out.obs);
        }
        self.publish_counters(py)?;
        out.rewards.copy_from_slice(self.envs.rewards());
        for (f, &t) in out.terminated.iter_mut().zip(self.envs.terminated()) {
            *f = t != 0;
        }
        for (f, &t) in out.truncated.iter_mut().zip(self.envs.truncated()) {
            *f = t != 0;
        }
        Ok(())
    }
}

#[pymethods]
impl NativeVecEnv {
    /// `num_envs` envs of `config`, env `e` on base seed `seeds[e]`; with `pixels`
    /// (`pixels[:scale=S,stack=K]`) their observations are pixel stacks.
    #[new]
    #[pyo3(signature = (config, seeds, pixels=None))]
    fn new(py: Python<'_>, config: &str, seeds: Vec<u64>, pixels: Option<&str>) -> PyResult<Self> {
        if seeds.len() > MAX_ENVS {
            return Err(PyValueError::new_err(format!(
                "at most {MAX_ENVS} envs, got {}",
                seeds.len()
            )));
        }
        let envs = VecEnv::with_seeds(env_config(config)?, &seeds, STRIDE).map_err(config_error)?;
        let (n, d) = (envs.len(), envs.game().obs_len());
        let pixels = match pixels {
            None => None,
            Some(spec) => {
                let cfg = PixelConfig::parse(spec).map_err(config_error)?;
                let renderer = PixelRenderer::new(envs.game(), cfg).map_err(config_error)?;
                let [k, h, w] = renderer.shape();
                Some(Pixels {
                    renderers: vec![renderer; n.div_ceil(PIXEL_ENVS_PER_TASK).max(1)],
                    obs: PyArray4::zeros(py, [n, k, h, w], false).unbind(),
                    pending: vec![FRESH; n],
                })
            }
        };
        let mut v = NativeVecEnv {
            actions: vec![0; n],
            obs: PyArray2::zeros(py, [n, d], false).unbind(),
            rewards: PyArray1::zeros(py, n, false).unbind(),
            terminated: PyArray1::zeros(py, n, false).unbind(),
            truncated: PyArray1::zeros(py, n, false).unbind(),
            hits: PyArray1::zeros(py, n, false).unbind(),
            steps: PyArray1::zeros(py, n, false).unbind(),
            pixels,
            envs,
        };
        v.publish(py)?;
        Ok(v)
    }

    /// The arrays every call writes into: `(observations, rewards, terminated, truncated)`;
    /// the observations are the pixel stacks when the envs make them.
    fn buffers<'py>(&self, py: Python<'py>) -> Buffers<'py> {
        let obs = match &self.pixels {
            Some(p) => p.obs.bind(py).clone().into_any(),
            None => self.obs.bind(py).clone().into_any(),
        };
        (
            obs,
            self.rewards.bind(py).clone(),
            self.terminated.bind(py).clone(),
            self.truncated.bind(py).clone(),
        )
    }

    /// The arrays of each env's hits and frames so far, `(hits, steps)` int64, written by
    /// every call as the other buffers are.
    fn counters<'py>(
        &self,
        py: Python<'py>,
    ) -> (Bound<'py, PyArray1<i64>>, Bound<'py, PyArray1<i64>>) {
        (self.hits.bind(py).clone(), self.steps.bind(py).clone())
    }

    /// Number of envs.
    #[getter]
    fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// Joint actions, `3^rackets`.
    #[getter]
    fn n_actions(&self) -> usize {
        self.envs.game().n_actions()
    }

    /// Length of one observation.
    #[getter]
    fn obs_len(&self) -> usize {
        self.envs.game().obs_len()
    }

    /// Env `e` starts afresh on base seed `seed`.
    fn reseed(&mut self, e: usize, seed: u64) -> PyResult<()> {
        self.check_env(e)?;
        self.envs.reseed(e, seed);
        self.restack(e);
        Ok(())
    }

    /// Env `e` starts its next episode now.
    fn restart(&mut self, e: usize) -> PyResult<()> {
        self.check_env(e)?;
        self.envs.restart(e);
        self.restack(e);
        Ok(())
    }

    /// Writes every env's observation, reward and flags into the buffers (after resets).
    fn publish_all(&mut self, py: Python<'_>) -> PyResult<()> {
        self.publish(py)
    }

    /// Writes every env's observation into the buffer, leaving rewards and flags as they are
    /// (SAME_STEP: the ended envs' flags stay true while their observations are the next
    /// episodes' first).
    fn publish_obs(&mut self, py: Python<'_>) -> PyResult<()> {
        self.publish_pixels(py)?;
        self.publish_counters(py)?;
        if self.pixels.is_none() {
            // SAFETY: `py` holds the GIL for this whole call, which runs no Python code.
            let out = unsafe { self.out(py)? };
            self.envs.observe(out.obs);
        }
        Ok(())
    }

    /// Steps every env (envs whose episode ended on the previous step are reset instead,
    /// unless `disabled`: then stepping such an env is an error) and writes the results into
    /// the buffers.
    fn step(
        &mut self,
        py: Python<'_>,
        actions: PyReadonlyArray1<'_, i64>,
        disabled: bool,
    ) -> PyResult<()> {
        let n = self.envs.len();
        let acts = contiguous(actions.as_slice(), "the actions")?;
        if acts.len() != n {
            return Err(PyValueError::new_err(format!(
                "actions of shape ({},), expected ({n},)",
                acts.len()
            )));
        }
        let n_actions = self.envs.game().n_actions() as i64;
        let (lo, hi) = acts
            .iter()
            .fold((i64::MAX, i64::MIN), |(l, h), &a| (l.min(a), h.max(a)));
        if n > 0 && (lo < 0 || hi >= n_actions) {
            let bad = acts
                .iter()
                .position(|a| !(0..n_actions).contains(a))
                .unwrap_or(0);
            return Err(PyValueError::new_err(format!(
                "actions[{bad}] = {} is out of range: this game has actions 0..{}",
                acts[bad],
                n_actions - 1
            )));
        }
        if disabled {
            let ended = self.envs.terminated().iter().zip(self.envs.truncated());
            if let Some(e) = ended.map(|(t, u)| t | u).position(|f| f != 0) {
                return Err(PyRuntimeError::new_err(format!(
                    "env {e} ended and autoreset is disabled: reset it with \
                     reset(options={{\"reset_mask\": mask}}) before stepping"
                )));
            }
        }
        for (a, &x) in self.actions.iter_mut().zip(acts) {
            *a = x as u32;
        }
        if let Some(p) = &mut self.pixels {
            // An env that ended on the previous step is reset by this one.
            let ended = self.envs.terminated().iter().zip(self.envs.truncated());
            for (mark, (t, u)) in p.pending.iter_mut().zip(ended) {
                *mark = if t | u != 0 { FRESH } else { STEPPED };
            }
        }
        self.envs.step(&self.actions);
        self.publish(py)
    }

    /// The seed of env `e`'s current episode.
    fn episode_seed(&self, e: usize) -> PyResult<u64> {
        self.check_env(e)?;
        Ok(self.envs.episode_seed(e))
    }

    /// Env `e`'s state as JSON.
    fn state_json(&self, e: usize) -> PyResult<String> {
        self.check_env(e)?;
        Ok(pong_env::simulate::state_to_json(
            self.envs.game(),
            &self.envs.state(e),
        ))
    }
}

impl NativeVecEnv {
    fn check_env(&self, e: usize) -> PyResult<()> {
        if e < self.envs.len() {
            Ok(())
        } else {
            Err(PyValueError::new_err(format!(
                "env {e} out of range: there are {} envs",
                self.envs.len()
            )))
        }
    }
}
