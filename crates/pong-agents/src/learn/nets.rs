//! The networks of a trainer — the online net with its input scaling, the target copy and
//! Adam — built and stepped the same way by the DVN, DQN and fail-state trainers.

use super::run_log::RunLog;
use super::state::{Array, StateError, TrainState};
use crate::nn::{Adam, AdamConfig, Mlp, MlpShape, Output, Weights};
use crate::value::{Features, ValueNet};
use pong_env::Game;

/// The sizes and rates [`Nets`] is built from.
pub(crate) struct NetsConfig<'a> {
    /// Hidden layer widths.
    pub hidden: &'a [usize],
    /// Adam's learning rate.
    pub lr: f32,
    /// Gradient steps between target syncs.
    pub target_sync: u64,
    /// Seed of the initial weights.
    pub seed: u64,
}

/// Online net, target net and optimiser.
#[derive(Clone, Debug)]
pub(crate) struct Nets {
    /// The net being trained.
    pub online: ValueNet,
    /// The target net V′ (Q′, F′).
    pub target: Mlp,
    pub adam: Adam,
    target_sync: u64,
}

impl Nets {
    /// Fresh nets reading `features` of `game`, with `output` outputs.
    pub fn new(
        game: &Game,
        cfg: NetsConfig<'_>,
        output: usize,
        out: Output,
        features: Features,
    ) -> Self {
        let shape = MlpShape::new(features.len(game), cfg.hidden, output, out);
        let online = ValueNet::with_features(Mlp::new(shape, cfg.seed), game, features, 1);
        let adam = Adam::new(
            AdamConfig {
                lr: cfg.lr,
                ..AdamConfig::default()
            },
            online.net.params().len(),
        );
        Nets {
            target: online.net.clone(),
            online,
            adam,
            target_sync: cfg.target_sync,
        }
    }

    /// Saves the weights and the optimiser into `st`.
    pub fn save(&self, st: &mut TrainState) -> Result<(), StateError> {
        save_weights(st, &self.online.net, &self.target, &self.adam)
    }

    /// Restores what [`Nets::save`] saved into nets of the same shape.
    pub fn restore(&mut self, st: &TrainState) -> Result<(), StateError> {
        restore_weights(st, &mut self.online.net, &mut self.target, &mut self.adam)
    }

    /// One gradient step with `grads` (of loss `loss`), recorded in `log`; every
    /// `target_sync` steps the target copies the online net.
    pub fn step(&mut self, grads: &[f32], loss: f32, log: &mut RunLog) {
        let adam = &mut self.adam;
        self.online.net.update(|p| adam.step(p, grads));
        log.step(loss);
        if log.grad_steps.is_multiple_of(self.target_sync) {
            self.target.copy_params_from(&self.online.net);
        }
    }
}

/// Saves an online net, its target copy and their optimiser into `st` (any kind of net).
pub(crate) fn save_weights(
    st: &mut TrainState,
    online: &impl Weights,
    target: &impl Weights,
    adam: &Adam,
) -> Result<(), StateError> {
    let (m, v, t) = adam.moments();
    st.put("adam.t", t)?;
    st.put_array("online", Array::F32(online.params().to_vec()));
    st.put_array("target", Array::F32(target.params().to_vec()));
    st.put_array("adam.m", Array::F32(m.to_vec()));
    st.put_array("adam.v", Array::F32(v.to_vec()));
    Ok(())
}

/// Restores what [`save_weights`] saved into nets of the same shape.
pub(crate) fn restore_weights(
    st: &TrainState,
    online: &mut impl Weights,
    target: &mut impl Weights,
    adam: &mut Adam,
) -> Result<(), StateError> {
    let n = online.params().len();
    let ok = online.set_params(st.f32s("online", n)?)
        && target.set_params(st.f32s("target", n)?)
        && adam.restore(
            st.f32s("adam.m", n)?,
            st.f32s("adam.v", n)?,
            st.get("adam.t")?,
        );
    if ok {
        Ok(())
    } else {
        Err(StateError("weights of the wrong shape".into()))
    }
}
