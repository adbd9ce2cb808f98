//! What every trainer offers a driver — the DVN, DQN, fail-state and general ones alike: step
//! to the end of the next episode, say how far the run is, show its metrics, save its whole
//! state between episodes and restore it, so that one driver runs, checkpoints and resumes
//! them all.

use super::nets::{Nets, NetsConfig};
use super::run_log::RunLog;
use super::{rng_from_text, rng_text};
use super::{EpisodeMetrics, EvalPoint, HyperparameterError, StateError, TrainError};
use super::{TrainOutcome, TrainState};
use crate::nn::{Mlp, Output};
use crate::value::{CheckpointKind, Features};
use pong_env::{EnvConfig, Game, Noise, State};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::fmt;

/// How long a run is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RunLength {
    /// This many training episodes (DVN, DQN, fail-state).
    Episodes(u64),
    /// This many env frames (the general recipe).
    Frames(u64),
}

/// How far a run is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TrainProgress {
    /// Episodes finished.
    pub episodes: u64,
    /// Env frames played.
    pub frames: u64,
    /// The whole run.
    pub length: RunLength,
}

impl fmt::Display for TrainProgress {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.length {
            RunLength::Episodes(n) => write!(f, "episode {} of {n}", self.episodes),
            RunLength::Frames(n) => write!(
                f,
                "{} of {n} frames ({} episodes)",
                self.frames, self.episodes
            ),
        }
    }
}

/// A training run a driver steps one episode at a time and can stop and resume anywhere
/// between episodes, into exactly the run that was not stopped.
pub trait Trainer {
    /// What the run needs besides its saved state, to be built or restored: the acting policy
    /// (DVN), the DVN that collects (fail-state), nothing (DQN, general).
    type Inputs<'a>;
    /// What a finished run gives.
    type Outcome;

    /// The kind of net it trains (and of run its state holds).
    const KIND: CheckpointKind;

    /// The run saved in `st`, going on with `inputs` (those it was started with).
    fn restore(st: &TrainState, inputs: Self::Inputs<'_>) -> Result<Self, TrainError>
    where
        Self: Sized;

    /// The whole state between episodes, to resume from.
    fn save(&self) -> Result<TrainState, StateError>;

    /// Plays and learns until the next episode ends: its metrics row, or `None` when the run
    /// ended first.
    fn step(&mut self) -> Option<EpisodeMetrics>;

    /// Whether the run is complete.
    fn is_done(&self) -> bool;

    /// How far the run is.
    fn progress(&self) -> TrainProgress;

    /// Metrics of the episodes finished so far, in the order they finished.
    fn metrics(&self) -> &[EpisodeMetrics];

    /// The greedy evaluations (or validations) so far.
    fn evals(&self) -> &[EvalPoint];

    /// The run's outcome.
    fn finish(self) -> Self::Outcome
    where
        Self: Sized;
}

/// A fresh state with the entries every trainer saves first: its kind, what it trains on
/// (`on_key`: `env` or `source`), its config, the episode counter and its generator.
pub(crate) fn state_header<E: Serialize, C: Serialize>(
    kind: CheckpointKind,
    on_key: &str,
    on: &E,
    cfg: &C,
    episode: u64,
    rng: &Pcg64Mcg,
) -> Result<TrainState, StateError> {
    let mut st = TrainState::default();
    st.put("kind", kind.as_str())?;
    st.put(on_key, on)?;
    st.put("config", cfg)?;
    st.put("episode", episode)?;
    st.put("rng", rng_text(rng)?)?;
    Ok(st)
}

/// Refuses a state of another kind of run than `kind` (`what` names it in the error).
pub(crate) fn check_kind(
    st: &TrainState,
    kind: CheckpointKind,
    what: &str,
) -> Result<(), StateError> {
    let saved: String = st.get("kind")?;
    if saved == kind.as_str() {
        Ok(())
    } else {
        Err(StateError(format!("holds a `{saved}` run, not {what}")))
    }
}

/// The settings of an episode trainer's config that its [`EpisodeRun`] reads.
pub(crate) trait EpisodeConfig: Clone + Serialize {
    /// Training episodes.
    fn episodes(&self) -> u64;
    /// Episodes between greedy evaluations (0: only at the end).
    fn eval_every(&self) -> u64;
    /// The nets' sizes, rates and seed (the seed of the run).
    fn nets(&self) -> NetsConfig<'_>;
    /// Checks the settings every episode trainer has ([`super::dvn::check_run`]).
    fn check_run(&self) -> Result<(), HyperparameterError>;
}

/// Implements [`EpisodeConfig`] for a config with the fields `episodes`, `hidden`, `lr`,
/// `batch`, `replay`, `target_sync` and `seed`, its evaluation period `eval_every(c)`.
macro_rules! episode_config {
    ($t:ty, |$c:ident| $eval_every:expr) => {
        impl $crate::learn::trainer::EpisodeConfig for $t {
            fn episodes(&self) -> u64 {
                self.episodes
            }

            fn eval_every(&self) -> u64 {
                let $c = self;
                $eval_every
            }

            fn check_run(&self) -> Result<(), $crate::learn::HyperparameterError> {
                $crate::learn::dvn::check_run(
                    self.seed,
                    self.episodes,
                    self.lr,
                    self.batch,
                    self.target_sync,
                    self.replay,
                )
            }

            fn nets(&self) -> $crate::learn::nets::NetsConfig<'_> {
                $crate::learn::nets::NetsConfig {
                    hidden: &self.hidden,
                    lr: self.lr,
                    target_sync: self.target_sync,
                    seed: self.seed,
                }
            }
        }
    };
}
pub(crate) use episode_config;

/// The core the DVN, DQN and fail-state trainers run on: the game, the nets, the generator,
/// the log and the episode counter, built, stepped through episodes, saved and restored the
/// same way for all three.
#[derive(Clone, Debug)]
pub(crate) struct EpisodeRun<C> {
    pub env: EnvConfig,
    pub cfg: C,
    /// `env` with the config's hit cap.
    pub game: Game,
    pub nets: Nets,
    pub rng: Pcg64Mcg,
    pub log: RunLog,
    /// Episodes trained so far.
    pub episode: u64,
}

impl<C: EpisodeConfig> EpisodeRun<C> {
    /// A fresh run on `game` (`env` with the config's hit cap), its nets reading `features`
    /// with `outputs` outputs through `out`.
    pub fn new(
        env: &EnvConfig,
        game: Game,
        cfg: &C,
        outputs: usize,
        out: Output,
        features: Features,
    ) -> Self {
        let nets = Nets::new(&game, cfg.nets(), outputs, out, features);
        EpisodeRun {
            env: env.clone(),
            rng: Pcg64Mcg::seed_from_u64(crate::policy::agent_seed(cfg.nets().seed)),
            log: RunLog::new(&nets.online.net, cfg.episodes(), cfg.eval_every()),
            cfg: cfg.clone(),
            game,
            nets,
            episode: 0,
        }
    }

    /// The env and config saved in `st`, a run of `kind` (`what` names it in the error).
    pub fn saved_setup(
        st: &TrainState,
        kind: CheckpointKind,
        what: &str,
    ) -> Result<(EnvConfig, C), StateError>
    where
        C: DeserializeOwned,
    {
        check_kind(st, kind, what)?;
        Ok((st.get("env")?, st.get("config")?))
    }

    /// The first state of the next episode (env seed `seed + episode`).
    pub fn reset(&self) -> State {
        self.game
            .reset(self.cfg.nets().seed.wrapping_add(self.episode))
    }

    /// The wind to come of the episode [`EpisodeRun::reset`] starts (docs/game.md §1.8): the
    /// env's, which the learner's own steps never read.
    pub fn noise(&self) -> Noise {
        Noise::of_episode(self.cfg.nets().seed.wrapping_add(self.episode))
    }

    /// Closes the episode that ended in `s` (exploration `eps`): counts it, and records its
    /// metrics row and, when due, a greedy evaluation `eval(env, cfg, net)` of the online net.
    pub fn end_episode(
        &mut self,
        s: &State,
        eps: f64,
        eval: impl Fn(&EnvConfig, &C, &Mlp) -> f64,
    ) -> &EpisodeMetrics {
        let ep = self.episode;
        self.episode += 1;
        let (env, cfg) = (&self.env, &self.cfg);
        self.log
            .end_episode(ep, s, eps, &self.nets.online.net, |net| eval(env, cfg, net))
    }

    /// The [`state_header`] of this run (of `kind`), to which a trainer adds its own parts.
    pub fn save_header(&self, kind: CheckpointKind) -> Result<TrainState, StateError> {
        state_header(kind, "env", &self.env, &self.cfg, self.episode, &self.rng)
    }

    /// Saves the nets and the log into `st`.
    pub fn save_nets_and_log(&self, st: &mut TrainState) -> Result<(), StateError> {
        self.nets.save(st)?;
        self.log.save(st)
    }

    /// Restores what [`EpisodeRun::save_header`] and [`EpisodeRun::save_nets_and_log`] saved,
    /// and checks that the episode counter fits the log and the run's episodes.
    pub fn restore(&mut self, st: &TrainState) -> Result<(), StateError> {
        self.episode = st.get("episode")?;
        self.rng = rng_from_text(&st.get::<String>("rng")?)?;
        self.nets.restore(st)?;
        self.log.restore(st)?;
        let episodes = self.cfg.episodes();
        if self.episode > episodes || self.log.metrics.len() as u64 != self.episode {
            return Err(StateError(format!(
                "episode {} does not fit its {} metrics rows and {} episodes",
                self.episode,
                self.log.metrics.len(),
                episodes
            )));
        }
        Ok(())
    }

    /// Whether every episode is trained.
    pub fn is_done(&self) -> bool {
        self.episode >= self.cfg.episodes()
    }

    /// How far the run is.
    pub fn progress(&self) -> TrainProgress {
        TrainProgress {
            episodes: self.episode,
            frames: self.log.frames,
            length: RunLength::Episodes(self.cfg.episodes()),
        }
    }

    /// Metrics, evaluations, final and best weights.
    pub fn finish(self) -> TrainOutcome {
        self.log.finish(self.nets.online.net)
    }
}

/// Runs `trainer` to its end, `on_episode` seeing every episode's metrics as it ends.
pub(crate) fn train_to_end<T: Trainer>(
    mut trainer: T,
    on_episode: &mut dyn FnMut(&EpisodeMetrics),
) -> T::Outcome {
    while !trainer.is_done() {
        if let Some(m) = trainer.step() {
            on_episode(&m);
        }
    }
    trainer.finish()
}

/// The [`Trainer`] methods of a run counted in episodes: those of its [`EpisodeRun`]
/// `self.run`, one episode per `self.train_episode()`; with `evaluated`, also its periodic
/// greedy evaluations and its [`EpisodeRun::finish`] as the outcome.
macro_rules! episodic_trainer {
    (evaluated) => {
        $crate::learn::trainer::episodic_trainer!();

        fn evals(&self) -> &[$crate::learn::EvalPoint] {
            &self.run.log.evals
        }

        /// Metrics, evaluations, final and best weights.
        fn finish(self) -> $crate::learn::TrainOutcome {
            self.run.finish()
        }
    };
    () => {
        fn step(&mut self) -> Option<$crate::learn::EpisodeMetrics> {
            Some(self.train_episode().clone())
        }

        fn is_done(&self) -> bool {
            self.run.is_done()
        }

        fn progress(&self) -> $crate::learn::TrainProgress {
            self.run.progress()
        }

        fn metrics(&self) -> &[$crate::learn::EpisodeMetrics] {
            &self.run.log.metrics
        }
    };
}
pub(crate) use episodic_trainer;
