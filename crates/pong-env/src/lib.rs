//! The pongsearch game (docs/game.md §1): a family of Pong games with one or more rackets at the
//! bottom of a box and one or more balls, exact to the bit, cheap to copy and fast to step.
//!
//! - [`EnvConfig`]: the parameters, presets, TOML/JSON loading and validation (§1.1).
//! - [`family::EnvFamily`]: ranges of parameters from which configs are drawn.
//! - [`Game`] and [`State`]: reset, one step, observation (§1.2–§1.5); [`Env`] bundles them.
//! - [`VecEnv`]: N games in struct-of-arrays layout with auto-reset, for throughput.
//! - [`oracle`]: exact landing points, savability and the oracle player (§1.6).
//! - [`render`]: a state drawn as a small picture (GIFs, Gymnasium's `rgb_array`).
//! - [`simulate`]: the JSON machine interface (`pongsearch simulate`, §1.7).
//! - [`wind`]: the episode's noise and the wind processes (§1.8).
//!
//! ```
//! use pong_env::{EnvConfig, Env};
//! let mut env = Env::new(EnvConfig::small()).unwrap();
//! env.reset(42);
//! let mut hits = 0;
//! loop {
//!     let a = pong_env::oracle::oracle_action(&env.game, &env.state);
//!     let step = env.step(a);
//!     hits += (step.reward > 0.0) as u32;
//!     if step.terminated || step.truncated { break; }
//! }
//! assert_eq!(hits, 15); // the oracle never misses on `small`
//! ```
#![deny(missing_docs)]

pub mod bench;
mod config;
pub mod family;
mod game;
pub mod oracle;
pub mod pixels;
pub mod render;
pub mod simulate;
mod vec_env;
pub mod wind;

pub use config::{
    fold_line, ConfigError, EnvConfig, WindProcess, DEFAULT_WIND_CHANGE, MAX_BALLS, MAX_RACKETS,
    PRESETS,
};
pub use game::{Ball, Env, Game, State, Step, MAX_ACTIONS};
pub use pixels::{PixelConfig, PixelError, PixelRenderer};
pub use vec_env::VecEnv;
#[doc(hidden)]
pub use vec_env::{Isa, Kernel};
pub use wind::Noise;
