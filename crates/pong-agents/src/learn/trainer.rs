//! What every trainer offers a driver — the DVN, DQN, fail-state and general ones alike: step
//! to the end of the next episode, say how far the run is, show its metrics, save its whole
//! state between episodes and restore it, so that one driver runs, checkpoints and resumes
//! them all.

use super::nets::Nets;
use super::run_log::RunLog;
use super::{rng_from_text, rng_text};
use super::{EpisodeMetrics, EvalPoint, StateError, TrainError, TrainState};
use crate::value::CheckpointKind;
use rand_pcg::Pcg64Mcg;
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

/// Restores what every episode trainer saves beside its own parts: the episode counter and
/// the generator of [`state_header`], the nets and the log, and checks that the counter fits
/// the log and the run's `episodes`.
pub(crate) fn restore_run(
    st: &TrainState,
    episode: &mut u64,
    rng: &mut Pcg64Mcg,
    nets: &mut Nets,
    log: &mut RunLog,
    episodes: u64,
) -> Result<(), StateError> {
    *episode = st.get("episode")?;
    *rng = rng_from_text(&st.get::<String>("rng")?)?;
    nets.restore(st)?;
    log.restore(st)?;
    if *episode > episodes || log.metrics.len() as u64 != *episode {
        return Err(StateError(format!(
            "episode {} does not fit its {} metrics rows and {} episodes",
            episode,
            log.metrics.len(),
            episodes
        )));
    }
    Ok(())
}

/// The [`Trainer`] methods of a run counted in episodes: episode `self.episode` of
/// `self.cfg.episodes`, one per `self.train_episode()`, recorded in `self.log`.
macro_rules! episodic_trainer {
    () => {
        fn step(&mut self) -> Option<$crate::learn::EpisodeMetrics> {
            Some(self.train_episode().clone())
        }

        fn is_done(&self) -> bool {
            self.episode >= self.cfg.episodes
        }

        fn progress(&self) -> $crate::learn::TrainProgress {
            $crate::learn::TrainProgress {
                episodes: self.episode,
                frames: self.log.frames,
                length: $crate::learn::RunLength::Episodes(self.cfg.episodes),
            }
        }

        fn metrics(&self) -> &[$crate::learn::EpisodeMetrics] {
            &self.log.metrics
        }
    };
}
pub(crate) use episodic_trainer;
