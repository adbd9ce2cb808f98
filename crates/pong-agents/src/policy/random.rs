//! `random`: uniformly random joint actions.

use super::{agent_seed, Agent};
use pong_env::{Game, State};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Uniformly random joint actions.
#[derive(Clone, Debug)]
pub struct RandomAgent {
    rng: Pcg64Mcg,
}

impl Default for RandomAgent {
    fn default() -> Self {
        RandomAgent {
            rng: Pcg64Mcg::seed_from_u64(agent_seed(0)),
        }
    }
}

impl Agent for RandomAgent {
    fn reset(&mut self, _game: &Game, seed: u64) {
        self.rng = Pcg64Mcg::seed_from_u64(agent_seed(seed));
    }
    fn act(&mut self, game: &Game, _state: &State) -> usize {
        // Lemire's multiply-shift: unbiased enough for n ≤ 81 and branch-free.
        ((self.rng.next_u32() as u64 * game.n_actions() as u64) >> 32) as usize
    }
}
