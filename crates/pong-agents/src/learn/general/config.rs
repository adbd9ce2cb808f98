//! The general recipe's settings: [`GeneralConfig`], its defaults (the recipe, the same for
//! every game) and a family's, and what the net reads ([`Inputs`]).

use super::{Source, MAX_FRAMES};
use crate::learn::dvn::{MAX_EPISODES, MAX_REPLAY};
use crate::learn::error::check;
use crate::learn::HyperparameterError;
use crate::value::general::gamma_per_frame;
use pong_env::EnvConfig;
use serde::{Deserialize, Serialize};

/// Every hyperparameter of the general recipe, one line each; the defaults are the recipe,
/// the same for every game.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GeneralConfig {
    /// Env frames of experience.
    pub frames: u64,
    /// Episodes played at once.
    pub envs: usize,
    /// Adam learning rate at the start.
    pub lr: f32,
    /// The learning rate decays linearly to `lr · lr_end` at the end of the budget (the final
    /// weights then settle instead of wandering).
    pub lr_end: f32,
    /// Minibatch size (replayed states).
    pub batch: usize,
    /// Hidden layer widths.
    pub hidden: Vec<usize>,
    /// Discount over one time unit τ (one average fall of the ball).
    pub gamma_unit: f64,
    /// A fixed discount per frame instead of `gamma_unit` (the thesis's way; for ablations).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gamma_frame: Option<f64>,
    /// What the net reads: the general features, or the thesis's raw observation (one game
    /// only; for ablations).
    pub inputs: Inputs,
    /// Gradient steps between target-network syncs.
    pub target_sync: u64,
    /// Frames each action is held in a target: `max_a [Σ_{j<k} γ^j r_j + γ^k V′(s_k)]`.
    pub target_frames: u64,
    /// Double-Q style targets: the action is the online net's argmax, its value the target
    /// net's (the max over many joint actions of a noisy V′ overestimates).
    pub double_q: bool,
    /// Targets of an ε-greedy player: `(1 − ε)·max_a + ε·mean_a` over the joint actions, with
    /// this ε (0: the max). A player that sometimes slips values room to spare: states one
    /// wrong move from a loss are worth less than states with a margin, which the max alone
    /// does not tell apart.
    #[serde(skip_serializing_if = "is_zero_f64")]
    pub target_eps: f64,
    /// The share of replayed states whose rackets are moved to uniformly drawn places (apart,
    /// in their order) before their targets are computed: the model is exact, so any state can
    /// be valued, and a player that plays well stops visiting the states next to a loss that
    /// its value must keep telling apart.
    #[serde(skip_serializing_if = "is_zero_f64")]
    pub racket_resample: f64,
    /// On a windy game (docs/game.md §1.8): each action's target is the mean over this many
    /// successors whose winds are drawn from the trainer's generator,
    /// `max_a mean_k [r_k + γ^k·V′(s_k)]`; 0 (the default) takes the one successor of the
    /// expected wind. Ignored on a game without wind, whose successor is certain.
    #[serde(skip_serializing_if = "is_zero_u32")]
    pub target_samples: u32,
    /// Replay memory capacity, states.
    pub replay: usize,
    /// Env frames per gradient step.
    pub frames_per_step: u64,
    /// Env frames before the first gradient step.
    pub warmup: u64,
    /// ε at the start.
    pub eps_start: f64,
    /// ε after the decay.
    pub eps_end: f64,
    /// ε decays linearly over this fraction of `frames`.
    pub eps_fraction: f64,
    /// Training episodes end after this many hits.
    pub hit_cap: u64,
    /// Env frames between greedy validations (and one at the end).
    pub eval_every: u64,
    /// Env frames between extra validations early in the run, before `eval_early_until`
    /// frames (0: none). A net learns fastest early; these validations (and the snapshots of
    /// what they judged) catch the strengths it passes through between two regular ones.
    #[serde(skip_serializing_if = "is_zero")]
    pub eval_early_every: u64,
    /// Env frames until which `eval_early_every` applies.
    #[serde(skip_serializing_if = "is_zero")]
    pub eval_early_until: u64,
    /// Episodes per greedy validation.
    pub eval_episodes: u64,
    /// Hit cap of the validation episodes.
    pub eval_hit_cap: u64,
    /// Seed of the run: network init, exploration, sampling.
    pub seed: u64,
}

/// `target_samples` on a windy game by default (docs/algorithms.md §3.5): chosen on
/// validation episodes of `small-windy`, where the expected wind's single successor left the
/// greedy net far behind.
pub const WINDY_TARGET_SAMPLES: u32 = 4;

/// The most successors a target averages over (`target_samples`).
pub const MAX_TARGET_SAMPLES: u32 = 64;

fn is_zero(v: &u64) -> bool {
    *v == 0
}

fn is_zero_u32(v: &u32) -> bool {
    *v == 0
}

fn is_zero_f64(v: &f64) -> bool {
    *v == 0.0
}

impl Default for GeneralConfig {
    fn default() -> Self {
        GeneralConfig {
            frames: 300_000,
            envs: 16,
            lr: 0.001,
            lr_end: 0.05,
            batch: 256,
            hidden: vec![64, 64],
            gamma_unit: 0.5,
            gamma_frame: None,
            inputs: Inputs::General,
            target_sync: 200,
            target_frames: 4,
            double_q: false,
            target_eps: 0.0,
            racket_resample: 0.0,
            target_samples: 0,
            replay: 200_000,
            frames_per_step: 4,
            warmup: 2_000,
            eps_start: 1.0,
            eps_end: 0.02,
            eps_fraction: 0.25,
            hit_cap: 15,
            eval_every: 25_000,
            eval_early_every: 0,
            eval_early_until: 0,
            eval_episodes: 20,
            eval_hit_cap: 30,
            seed: 0,
        }
    }
}

impl GeneralConfig {
    /// The recipe's defaults for `source`: [`GeneralConfig::default`] for one game; for a
    /// family, three more settings (docs/algorithms.md §3.5): the plan inputs (which racket
    /// takes which ball), ε-greedy targets and rackets redrawn in half the replayed states.
    /// Without them one net does not learn the two-racket, several-ball games across sizes
    /// (docs/experiments.md). A windy game's targets average over [`WINDY_TARGET_SAMPLES`]
    /// sampled successors; every other single game keeps [`GeneralConfig::default`].
    pub fn for_source(source: &Source) -> Self {
        match source {
            Source::Env(env) if env.is_windy() => GeneralConfig {
                target_samples: WINDY_TARGET_SAMPLES,
                ..GeneralConfig::default()
            },
            Source::Env(_) => GeneralConfig::default(),
            Source::Family(_) => GeneralConfig {
                inputs: Inputs::Plan,
                target_eps: 0.1,
                racket_resample: 0.5,
                ..GeneralConfig::default()
            },
        }
    }

    /// Checks every field before anything is built.
    pub fn validate(&self) -> Result<(), HyperparameterError> {
        check::count("frames", self.frames, MAX_FRAMES)?;
        // Episode j of a run plays seed S + j, and a run has at most one episode a frame.
        let last = crate::seeds::VALIDATION.saturating_sub(self.frames);
        let why = "training episodes S, S + 1, … stay below the validation seeds at 2^40";
        check::at_most("seed", self.seed, last, why)?;
        check::count("envs", self.envs as u64, 4096)?;
        check::positive("lr", self.lr as f64)?;
        check::unit("lr_end", self.lr_end as f64)?;
        check::count("batch", self.batch as u64, 65_536)?;
        check::widths("hidden", &self.hidden)?;
        check::unit("gamma_unit", self.gamma_unit)?;
        if let Some(g) = self.gamma_frame {
            check::unit("gamma_frame", g)?;
        }
        check::count("target_sync", self.target_sync, u64::MAX)?;
        check::count("target_frames", self.target_frames, 1000)?;
        check::at_most(
            "target_samples",
            self.target_samples as u64,
            MAX_TARGET_SAMPLES as u64,
            "each replayed state's targets step every joint action that many times",
        )?;
        check::count("replay", self.replay as u64, MAX_REPLAY as u64)?;
        check::count("frames_per_step", self.frames_per_step, u64::MAX)?;
        check::finite("warmup", self.warmup as f64)?;
        check::unit("eps_start", self.eps_start)?;
        check::unit("eps_end", self.eps_end)?;
        check::unit("eps_fraction", self.eps_fraction)?;
        check::unit("target_eps", self.target_eps)?;
        check::unit("racket_resample", self.racket_resample)?;
        check::count("hit_cap", self.hit_cap, u64::MAX)?;
        check::count("eval_every", self.eval_every, u64::MAX)?;
        // One of the pair without the other would ask for early validations and get none.
        if self.eval_early_until > 0 || self.eval_early_every > 0 {
            check::count("eval_early_every", self.eval_early_every, u64::MAX)?;
            check::count("eval_early_until", self.eval_early_until, u64::MAX)?;
        }
        check::count("eval_episodes", self.eval_episodes, MAX_EPISODES)?;
        check::count("eval_hit_cap", self.eval_hit_cap, u64::MAX)?;
        if self.batch > self.replay {
            return Err(HyperparameterError {
                field: "batch",
                reason: format!(
                    "must be at most replay ({}), got {}",
                    self.replay, self.batch
                ),
            });
        }
        Ok(())
    }

    /// The discount per frame on `game`.
    pub fn gamma_on(&self, game: &EnvConfig) -> f32 {
        match self.gamma_frame {
            Some(g) => g as f32,
            None => gamma_per_frame(game, self.gamma_unit),
        }
    }

    /// The frame count of the first validation after `frames` frames.
    pub fn next_validation(&self, frames: u64) -> u64 {
        let next = |every: u64| (frames / every + 1) * every;
        let regular = next(self.eval_every);
        if self.eval_early_every > 0 && frames < self.eval_early_until {
            regular.min(next(self.eval_early_every))
        } else {
            regular
        }
    }

    /// ε after `frames` frames.
    pub fn epsilon(&self, frames: u64) -> f64 {
        let span = self.eps_fraction * self.frames as f64;
        if span <= 0.0 {
            return self.eps_end;
        }
        let f = (frames as f64 / span).min(1.0);
        self.eps_start + (self.eps_end - self.eps_start) * f
    }
}

/// What a general-recipe net reads.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Inputs {
    /// [`crate::value::general`]: any game of the family.
    #[default]
    General,
    /// The general inputs and the best assignment of balls to rackets
    /// ([`crate::value::general::write_plan`]): any game of the family.
    Plan,
    /// The observation of docs/game.md §1.5, min-max scaled: one game only.
    Obs,
}
