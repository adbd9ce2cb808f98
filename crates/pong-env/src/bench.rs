//! The play of the speed benchmarks, shared by `cargo bench -p pong-env` and `pongsearch
//! bench`: one env stepped through the public step API with random actions, and a vector env
//! stepped with random actions drawn beforehand.

use crate::game::{Game, State};
use crate::vec_env::VecEnv;
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// One env playing random actions, starting the next seed's episode whenever one ends.
pub struct RandomPlay<'a> {
    game: &'a Game,
    rng: Pcg64Mcg,
    state: State,
    episode: u64,
}

impl<'a> RandomPlay<'a> {
    /// Play of `game` from the start of episode 0.
    pub fn new(game: &'a Game) -> Self {
        RandomPlay {
            game,
            rng: Pcg64Mcg::seed_from_u64(1),
            state: game.reset(0),
            episode: 0,
        }
    }

    /// Plays `frames` frames; returns the state reached.
    #[inline]
    pub fn play(&mut self, frames: u64) -> &State {
        let n_actions = self.game.n_actions() as u64;
        for _ in 0..frames {
            // Multiply-shift: a uniform action without a division in the loop.
            let a = ((self.rng.next_u32() as u64 * n_actions) >> 32) as usize;
            if self.game.step(&mut self.state, a).done() {
                self.episode += 1;
                self.state = self.game.reset(self.episode);
            }
        }
        &self.state
    }
}

/// 64 steps' random actions for `n` envs of a game with `n_actions` actions.
pub fn random_actions(n: usize, n_actions: u32) -> Vec<Vec<u32>> {
    let mut rng = Pcg64Mcg::seed_from_u64(2);
    (0..64)
        .map(|_| (0..n).map(|_| rng.next_u32() % n_actions).collect())
        .collect()
}

/// Steps `v` `steps` times, with the rows of `actions` in turn.
#[inline]
pub fn vec_steps(v: &mut VecEnv, actions: &[Vec<u32>], steps: usize) {
    for t in 0..steps {
        v.step(&actions[t % actions.len()]);
    }
}
