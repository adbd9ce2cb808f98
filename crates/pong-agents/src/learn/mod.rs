//! Learning (SPEC §3): replay, exploration schedule, the Deep Value Network and DQN trainers,
//! and the tabular warm-up.

pub mod dqn;
pub mod dvn;
pub mod replay;
pub mod schedule;
pub mod tabular;
pub mod value;

pub use replay::ReplayBuffer;
pub use value::ValueNet;

/// One row of `metrics.csv`: what one training episode did.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct EpisodeMetrics {
    /// Episode index, from 0.
    pub episode: u64,
    /// Hits in the episode.
    pub hits: u64,
    /// Frames in the episode.
    pub steps: u64,
    /// Exploration rate during the episode.
    pub epsilon: f64,
    /// Mean training loss over the episode's gradient steps (0 before training starts).
    pub mean_loss: f64,
    /// Wall-clock seconds since training started, at the end of the episode.
    pub wall_s: f64,
}

/// A periodic greedy evaluation during training.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct EvalPoint {
    /// Episodes trained when it ran.
    pub episode: u64,
    /// Mean hits of the greedy policy on the fixed evaluation seeds.
    pub mean_hits: f64,
}
