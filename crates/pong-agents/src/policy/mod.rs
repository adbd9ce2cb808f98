//! The policy layer: the [`Agent`] trait, how an agent's randomness is seeded, tie-breaking
//! argmax, and the players that need no search: `random`, `oracle`, `greedy` (one-step on a
//! value net) and `dqn`.

mod dqn;
mod greedy;
mod oracle;
mod random;
mod ties;

pub use dqn::DqnAgent;
pub use greedy::{Greedy, GreedyAgent};
pub use oracle::OracleAgent;
pub use random::RandomAgent;
pub use ties::{argmax, Ties};

use pong_env::{Game, State};

/// A player. One agent plays one episode at a time; [`Agent::reset`] starts an episode.
pub trait Agent: Send {
    /// Starts an episode: the agent's own randomness is reseeded from the episode seed.
    fn reset(&mut self, game: &Game, seed: u64);
    /// The joint action to play in `state` (`< game.n_actions()`).
    fn act(&mut self, game: &Game, state: &State) -> usize;
    /// Frames simulated by the agent's search since the last reset (0 for non-search agents).
    fn sim_frames(&self) -> u64 {
        0
    }
}

/// The seed of an agent's own RNG for the episode with seed `seed`: a different stream from the
/// env's (SplitMix64 finaliser of the seed, so nearby episode seeds are far apart).
pub fn agent_seed(seed: u64) -> u64 {
    let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}
