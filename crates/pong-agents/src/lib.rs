//! pongsearch agents: learned value functions, search under a budget, and the trainers that
//! combine them, on the game of `pong-env`.
//!
//! The modules are layers; each uses only the ones above it in this list:
//!
//! - [`nn`]: the tiny-MLP core (dense layers, losses, Adam).
//! - [`value`]: a network bound to its input [`Features`] and scaling ([`ValueNet`]), and its
//!   safetensors [`Checkpoint`].
//! - [`policy`]: the [`Agent`] trait, seeding, tie-breaking argmax, and the players without
//!   search (`random`, `oracle`, `greedy`, `dqn`).
//! - [`eval`]: many episodes in parallel, episode *i* seeded `S + i`, independent of threads;
//!   how several rackets share the work ([`Coordination`]).
//! - [`search`]: budgets, random rollout (± DVN) and Monte Carlo tree search (± DVN).
//! - [`learn`]: replay, ε schedule, the DVN, DQN and fail-state trainers, the tabular warm-up.
//! - [`spec`]: AGENT strings (`mcts-dvn:budget=60iters`) turned into agents and actors.
//!
//! Below them all, [`io`] (atomic file writes, the safetensors layout, a stable hash) uses no
//! layer. `crates/pong-layers` checks the order from the source.
//!
//! Everything can be built without AGENT strings. Train a DVN for a few episodes, then search
//! with it:
//!
//! ```
//! use pong_agents::{evaluate, Budget, DvnConfig, GreedyActor, Leaf, MctsAgent, MctsConfig};
//! use pong_agents::ValueNet;
//! use pong_env::{EnvConfig, Game};
//!
//! let env = EnvConfig::small();
//! let cfg = DvnConfig { episodes: 3, batch: 32, eval_episodes: 2, ..DvnConfig::small() };
//! let actor = Box::new(GreedyActor::new(cfg.gamma));
//! let run = pong_agents::learn::dvn::train(&env, &cfg, actor, &mut |_| {})?;
//! assert_eq!(run.metrics.len(), 3);
//!
//! let game = Game::new(env)?;
//! let dvn = ValueNet::with_features(run.last, &game, Default::default(), 1);
//! let mcts = MctsAgent::new(MctsConfig::new(Budget::Count(60)), Leaf::Dvn(Box::new(dvn)));
//! let report = evaluate(&game, || Box::new(mcts.clone()), 2, 0, &|| {});
//! assert_eq!(report.episodes.len(), 2);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

pub mod eval;
pub mod io;
pub mod learn;
pub mod nn;
pub mod policy;
pub mod search;
pub mod seeds;
pub mod spec;
pub mod value;

pub use eval::coordination::{evaluate_coordination, Coordination};
pub use eval::{evaluate, play_episode, play_episode_observed, EpisodeResult, EvalReport};
pub use learn::{
    Actor, DqnConfig, DvnConfig, DvnTrainer, FnetConfig, GreedyActor, SearchActor, TrainError,
    TrainOutcome,
};
pub use nn::{Mlp, MlpShape, Output};
pub use policy::{
    agent_seed, Agent, ClairvoyantAgent, DqnAgent, GreedyAgent, OracleAgent, RandomAgent,
    SlackAgent, Ties, Work,
};
pub use search::{
    Budget, BudgetError, FinalMove, GumbelAgent, GumbelConfig, GumbelFinal, Leaf, MctsAgent,
    MctsConfig, Pruner, RolloutAgent, RolloutConfig, SimCost,
};
pub use spec::{AgentConfig, AgentFactory, AgentInputs, AgentSpec, SpecError};
pub use value::{Checkpoint, CheckpointError, CheckpointKind, Features, ValueNet};
