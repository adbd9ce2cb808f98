//! `dqn`: the player of a Q-network, `argmax_a Q(s, a)`.

use super::{agent_seed, argmax, Agent, Ties, Work};
use crate::value::ValueNet;
use pong_env::{Game, State, MAX_ACTIONS};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

/// The DQN player: `argmax_a Q(s, a)`.
#[derive(Clone, Debug)]
pub struct DqnAgent {
    q: ValueNet,
    ties: Ties,
    rng: Pcg64Mcg,
    work: Work,
}

impl DqnAgent {
    /// A player on Q-net `q` (one output per joint action).
    pub fn new(q: ValueNet, ties: Ties) -> Self {
        DqnAgent {
            q,
            ties,
            rng: Pcg64Mcg::seed_from_u64(0),
            work: Work::default(),
        }
    }
}

impl Agent for DqnAgent {
    fn reset(&mut self, _game: &Game, seed: u64) {
        self.rng = Pcg64Mcg::seed_from_u64(agent_seed(seed));
        self.work = Work::default();
    }
    fn act(&mut self, game: &Game, state: &State) -> usize {
        let mut q = [0.0f32; MAX_ACTIONS];
        let n = game.n_actions();
        self.q.outputs(game, state, &mut q[..n]);
        self.work += Work::evals(1, self.q.cost());
        argmax(&q[..n], self.ties, &mut self.rng)
    }
    fn work(&self) -> Work {
        self.work
    }
}
