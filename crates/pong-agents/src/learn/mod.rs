//! The learning layer (docs/algorithms.md §3): replay, the ε schedule, the Deep Value Network, DQN and
//! fail-state trainers, and the tabular warm-up.
//!
//! Every trainer is a value that plays and learns one episode per call and offers a driver the
//! same [`Trainer`] interface (step, progress, metrics, save, restore), so that one driver can
//! show progress, checkpoint, stop and resume any of them between episodes; `train` runs a
//! whole run in one call.

mod actor;
pub mod dqn;
pub mod dvn;
mod error;
pub mod fnet;
pub mod general;
mod nets;
pub mod pixels;
pub mod replay;
mod run_log;
pub mod schedule;
pub mod state;
mod tables;
pub mod tabular;
mod trainer;

pub use actor::ThesisRolloutActor;
pub use actor::{Actor, GreedyActor, LeafSearch, SearchActor, ThesisMctsActor};
pub use dqn::{DqnConfig, DqnTrainer};
pub use dvn::{DvnConfig, DvnTrainer, EVAL_SEED_BASE};
pub use error::{HyperparameterError, TrainError};
pub use fnet::{FnetConfig, FnetTrainer};
pub use general::{GeneralConfig, GeneralTrainer, Source};
pub use pixels::PixelTrainer;
pub use replay::ReplayBuffer;
pub use run_log::{EpisodeMetrics, EvalPoint, TrainOutcome};
pub use schedule::EpsilonSchedule;
pub use state::{StateError, TrainState};
pub use tables::{Table, TableChoice};
pub use trainer::{RunLength, TrainProgress, Trainer};

/// A generator's state as text (its 128-bit state does not fit a JSON number).
pub(crate) fn rng_text(rng: &rand_pcg::Pcg64Mcg) -> Result<String, StateError> {
    serde_json::to_string(rng).map_err(|e| StateError(format!("rng: {e}")))
}

/// The inverse of [`rng_text`].
pub(crate) fn rng_from_text(text: &str) -> Result<rand_pcg::Pcg64Mcg, StateError> {
    serde_json::from_str(text).map_err(|e| StateError(format!("rng: {e}")))
}

/// `env` with hit cap `hit_cap`: the game a trainer plays, or evaluates on.
pub(crate) fn capped_game(
    env: &pong_env::EnvConfig,
    hit_cap: u64,
) -> Result<pong_env::Game, pong_env::ConfigError> {
    pong_env::Game::new(pong_env::EnvConfig {
        hit_cap,
        ..env.clone()
    })
}
