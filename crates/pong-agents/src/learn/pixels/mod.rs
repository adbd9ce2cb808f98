//! The general recipe on pixels (docs/algorithms.md §3.6; beyond the thesis, after its §5.1):
//! a convolutional value net ([`PixelNet`]) that sees only the state's picture, trained as the
//! general recipe trains its MLP — model-based targets `max_a [r(s,a) + γ^k·V′(T(s,a))]` whose
//! successors are rendered, the discount per fall of the ball, experience from `envs` episodes
//! played at once, greedy validations on seeds `2^40 + j`.
//!
//! One game at a time (a picture's size is its box's). Every forward pass of a batch is cut in
//! two halves that two threads run side by side; each state's value does not depend on the
//! others in its batch, and the gradient is the halves' sum in a fixed order, so a run is the
//! same on any number of threads.

mod play;
mod targets;
mod trainer;

use super::general::GeneralConfig;
use super::run_log::RunLog;
use super::{EvalPoint, HyperparameterError};
use crate::nn::{Adam, Cnn, CnnWorkspace};
use crate::value::PixelNet;
use pong_env::pixels::PixelConfig;
use pong_env::{EnvConfig, Game, Noise, State};
use rand_pcg::Pcg64Mcg;

/// The recipe's name in files and run configs.
pub const RECIPE: &str = "general-pixels";

/// The recipe's defaults on pixels: [`GeneralConfig::for_source`]'s, with a smaller budget
/// and batch (a CNN forward pass costs about as much as a thousand MLP ones) and validations
/// of 10 episodes every 20 000 frames: on `small` about 13 minutes on 2 cores.
pub fn pixel_defaults(env: &EnvConfig) -> GeneralConfig {
    GeneralConfig {
        frames: 150_000,
        batch: 32,
        replay: 50_000,
        eval_every: 20_000,
        eval_episodes: 10,
        ..GeneralConfig::for_source(&super::general::Source::Env(env.clone()))
    }
}

/// One of the episodes being played.
#[derive(Clone, Copy, Debug)]
struct Slot {
    episode: u64,
    state: State,
    noise: Noise,
}

/// A forward pass's buffers for each of the two halves of a batch.
#[derive(Clone, Debug)]
struct Halves([CnnWorkspace; 2]);

impl Halves {
    fn new(net: &Cnn, capacity: usize) -> Self {
        let half = capacity.div_ceil(2).max(1);
        Halves([net.workspace(half), net.workspace(half)])
    }

    /// The outputs of `n` inputs `x` into `out`, the two halves on two threads.
    fn forward(&mut self, net: &Cnn, x: &[f32], n: usize, out: &mut [f32]) {
        let len = net.input_len();
        let h = n.div_ceil(2);
        let (xa, xb) = x[..n * len].split_at(h * len);
        let (oa, ob) = out[..n].split_at_mut(h);
        let [wa, wb] = &mut self.0;
        rayon::join(
            || net.forward(xa, h, wa, oa),
            || {
                if n > h {
                    net.forward(xb, n - h, wb, ob)
                }
            },
        );
    }
}

/// Buffers of one gradient step and one collection step, allocated once.
#[derive(Clone, Debug)]
struct Scratch {
    rows: Vec<usize>,
    x: Vec<f32>,
    succ_x: Vec<f32>,
    succ_r: Vec<f32>,
    succ_alive: Vec<f32>,
    succ_start: Vec<usize>,
    vt: Vec<f32>,
    y: Vec<f32>,
    t: Vec<f32>,
    dz: Vec<f32>,
    grads: [Vec<f32>; 2],
    actions: Vec<usize>,
    greedy: Vec<usize>,
    values: Vec<f32>,
    train: Halves,
    succ: Halves,
}

/// A run of the general recipe on pixels, stepped one finished episode at a time.
pub struct PixelTrainer {
    env: EnvConfig,
    cfg: GeneralConfig,
    pixels: PixelConfig,
    /// The game played (the run's hit cap) and its discount per frame.
    game: Game,
    gamma: f32,
    /// The online net with the renderer that makes its inputs.
    online: PixelNet,
    target: Cnn,
    adam: Adam,
    rng: Pcg64Mcg,
    replay: Vec<State>,
    replay_next: usize,
    slots: Vec<Slot>,
    next_episode: u64,
    frames: u64,
    log: RunLog<Cnn>,
    next_eval: u64,
    scratch: Scratch,
}

/// A setting of [`GeneralConfig`] the pixel recipe does not have, refused rather than ignored.
fn unsupported(cfg: &GeneralConfig) -> Result<(), HyperparameterError> {
    let plain = GeneralConfig::default();
    let off = [
        ("double_q", cfg.double_q != plain.double_q),
        ("target_eps", cfg.target_eps != plain.target_eps),
        (
            "racket_resample",
            cfg.racket_resample != plain.racket_resample,
        ),
        ("inputs", cfg.inputs != plain.inputs),
    ];
    match off.iter().find(|(_, set)| *set) {
        Some((field, _)) => Err(HyperparameterError {
            field,
            reason: "is not part of the pixel recipe (leave it at its default)".into(),
        }),
        None => Ok(()),
    }
}

impl PixelTrainer {
    /// The pixel settings its net sees.
    pub fn pixels(&self) -> PixelConfig {
        self.pixels
    }

    /// The run's config.
    pub fn config(&self) -> &GeneralConfig {
        &self.cfg
    }

    /// The env it trains on.
    pub fn env(&self) -> &EnvConfig {
        &self.env
    }

    /// Episodes finished so far.
    pub fn episodes_done(&self) -> u64 {
        self.log.metrics.len() as u64
    }

    /// The online net as it is now, in the game's reward units.
    pub fn online(&self) -> Cnn {
        in_reward_units(&self.online.net)
    }

    /// The validations so far.
    pub fn validations(&self) -> &[EvalPoint] {
        &self.log.evals
    }
}

/// `net` trained on rewards scaled by the recipe's reward scale, in the game's reward units.
fn in_reward_units(net: &Cnn) -> Cnn {
    let mut out = net.clone();
    out.scale_output(1.0 / super::general::REWARD_SCALE);
    out
}

#[cfg(test)]
mod tests;
