//! N games stepped at once, writing observations, rewards and flags into numpy arrays that
//! the caller allocated once: what `pongsearch.PongVecEnv` steps.

use crate::{env_config, value_error};
use numpy::{PyReadonlyArray1, PyReadwriteArray1, PyReadwriteArray2, PyUntypedArrayMethods};
use pong_env::VecEnv;
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;

/// Seed distance between consecutive episodes of one env: after `reset(seed=s)`, env `e`'s
/// `j`-th episode is the Rust episode `s + e + j·STRIDE`.
pub const STRIDE: u64 = 1 << 32;

/// The vector env core (`num_envs` games of one config).
#[pyclass(module = "pongsearch._native")]
pub struct NativeVecEnv {
    envs: VecEnv,
    /// The actions as the core takes them, one per env.
    actions: Vec<u32>,
}

fn contiguous<T>(r: Result<T, numpy::AsSliceError>, what: &str) -> PyResult<T> {
    r.map_err(|_| PyValueError::new_err(format!("{what} must be a contiguous numpy array")))
}

impl NativeVecEnv {
    fn check_obs(&self, obs: &PyReadwriteArray2<'_, f32>) -> PyResult<()> {
        let want = [self.envs.len(), self.envs.game().obs_len()];
        if obs.shape() != want {
            return Err(PyValueError::new_err(format!(
                "observation buffer of shape {:?}, expected {want:?}",
                obs.shape()
            )));
        }
        Ok(())
    }
}

#[pymethods]
impl NativeVecEnv {
    /// `num_envs` envs of `config`, env `e` on base seed `seeds[e]`.
    #[new]
    fn new(config: &str, seeds: Vec<u64>) -> PyResult<Self> {
        let envs = VecEnv::with_seeds(env_config(config)?, &seeds, STRIDE).map_err(value_error)?;
        Ok(NativeVecEnv {
            actions: vec![0; envs.len()],
            envs,
        })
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
        Ok(())
    }

    /// Env `e` starts its next episode now.
    fn restart(&mut self, e: usize) -> PyResult<()> {
        self.check_env(e)?;
        self.envs.restart(e);
        Ok(())
    }

    /// Writes every env's observation into `obs` (`[num_envs, obs_len]` float32).
    fn observe(&self, mut obs: PyReadwriteArray2<'_, f32>) -> PyResult<()> {
        self.check_obs(&obs)?;
        self.envs
            .observe(contiguous(obs.as_slice_mut(), "the observation buffer")?);
        Ok(())
    }

    /// Steps every env (envs whose episode ended on the previous step are reset instead,
    /// unless `disabled`: then stepping such an env is an error) and writes the results in
    /// place.
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        py: Python<'_>,
        actions: PyReadonlyArray1<'_, i64>,
        mut obs: PyReadwriteArray2<'_, f32>,
        mut rewards: PyReadwriteArray1<'_, f64>,
        mut terminated: PyReadwriteArray1<'_, bool>,
        mut truncated: PyReadwriteArray1<'_, bool>,
        disabled: bool,
    ) -> PyResult<()> {
        let n = self.envs.len();
        let acts = contiguous(actions.as_slice(), "the actions")?;
        if acts.len() != n {
            return Err(PyValueError::new_err(format!(
                "{} actions for {n} envs",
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
        self.check_obs(&obs)?;
        let obs = contiguous(obs.as_slice_mut(), "the observation buffer")?;
        let rewards = contiguous(rewards.as_slice_mut(), "the reward buffer")?;
        let terminated = contiguous(terminated.as_slice_mut(), "the terminated buffer")?;
        let truncated = contiguous(truncated.as_slice_mut(), "the truncated buffer")?;
        if rewards.len() != n || terminated.len() != n || truncated.len() != n {
            return Err(PyValueError::new_err(format!(
                "reward and flag buffers must hold {n} values"
            )));
        }
        for (a, &x) in self.actions.iter_mut().zip(acts) {
            *a = x as u32;
        }
        let (envs, actions) = (&mut self.envs, &self.actions);
        py.detach(|| {
            envs.step(actions);
            envs.observe(obs);
            rewards.copy_from_slice(envs.rewards());
            for (f, &t) in terminated.iter_mut().zip(envs.terminated()) {
                *f = t != 0;
            }
            for (f, &t) in truncated.iter_mut().zip(envs.truncated()) {
                *f = t != 0;
            }
        });
        Ok(())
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
