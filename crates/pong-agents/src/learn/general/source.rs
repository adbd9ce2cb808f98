//! What a general run trains on: one game, or a family of games drawn one per episode.

use crate::learn::EVAL_SEED_BASE;
use crate::value::general::Slots;
use pong_env::family::EnvFamily;
use pong_env::EnvConfig;
use serde::{Deserialize, Serialize};

/// What a general run trains on: one game, or a family of games.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Source {
    /// Every episode on this game.
    Env(EnvConfig),
    /// Episode j on the config the family draws with [`family_seed`]`(seed, j)`.
    Family(EnvFamily),
}

impl Source {
    /// The feature slots a net for this source needs.
    pub fn slots(&self) -> Slots {
        match self {
            Source::Env(c) => Slots::of(c),
            Source::Family(f) => {
                let (balls, rackets) = f.max_counts();
                Slots { balls, rackets }
            }
        }
    }

    /// The config of training episode `j` of a run seeded `seed`.
    pub fn config(&self, seed: u64, j: u64) -> EnvConfig {
        match self {
            Source::Env(c) => c.clone(),
            Source::Family(f) => f.sample(family_seed(seed, j)),
        }
    }

    /// The config of validation episode `j`.
    pub fn validation_config(&self, j: u64) -> EnvConfig {
        match self {
            Source::Env(c) => c.clone(),
            Source::Family(f) => f.sample(EVAL_SEED_BASE + j),
        }
    }
}

/// The seed a family draws training episode `j`'s config with.
pub fn family_seed(seed: u64, j: u64) -> u64 {
    seed.wrapping_mul(0x9e37_79b9_7f4a_7c15).wrapping_add(j)
}
