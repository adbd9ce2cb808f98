//! pongsearch agents: the players of the game and the machinery that evaluates them.
//!
//! - [`agent`]: the [`Agent`] trait and the built-in players (`random`, `oracle`).
//! - [`spec`]: the AGENT strings of SPEC §6 (`NAME[:key=value,…]`), parsed and validated.
//! - [`nn`]: the tiny-MLP core (dense layers, losses, Adam, safetensors checkpoints).
//! - [`learn`]: replay, ε schedule, DVN and DQN trainers, the tabular warm-up.
//! - [`search`]: budgets, random rollout (± DVN) and MCTS (± DVN).
//! - [`eval`]: many episodes in parallel, episode *i* seeded `S + i`, independent of threads.
#![deny(missing_docs)]

pub mod agent;
pub mod eval;
pub mod io;
pub mod learn;
pub mod nn;
pub mod search;
pub mod spec;

pub use agent::{Agent, DqnAgent, GreedyAgent, OracleAgent, RandomAgent};
pub use eval::{evaluate, EpisodeResult, EvalReport};
pub use spec::{AgentInputs, AgentSpec, SpecError};
