//! The search layer (docs/algorithms.md §4): one core over two small interfaces — the game model
//! ([`pong_env::Game`] stepping a `Copy` [`pong_env::State`]) and a [`Leaf`] value — with
//! random rollout ([`RolloutAgent`]), Monte Carlo tree search ([`MctsAgent`]) and a Gumbel root
//! with sequential halving over playouts ([`GumbelAgent`]) as thin policies on it.
//!
//! Budgets per decision ([`Budget`]): wall-clock time, rollouts, simulated frames, or MCTS
//! iterations. Frame and iteration budgets are bit-for-bit reproducible; time budgets are
//! realistic. A frame budget is spent by frames and network evaluations alike (each charged
//! its network's cost in frames) and never exceeded: a playout that would cross it stops there
//! and is valued by the leaf. A time budget is checked before each playout or iteration, so a
//! decision may overrun it by one. Whatever the budget, every root action gets a value: when
//! the budget is spent before an action has one, it gets the one-step value `r + γ·V(s')`,
//! and a budget below that cheapest complete decision is refused when the agent is built. [`SimCost`] adds a fixed amount of busy CPU work to every simulated frame
//! (the thesis's stress-test dummy loop), calibrated once per process.

use crate::policy::Work;

mod budget;
pub mod gumbel;
mod leaf;
pub mod mcts;
mod prune;
pub mod rollout;

pub use budget::{
    Budget, BudgetError, Meter, SimCost, DEFAULT_BUDGET, DEFAULT_GAMMA, DEFAULT_HORIZON,
};
pub use gumbel::{GumbelAgent, GumbelConfig, GumbelFinal, GumbelPrior};
pub use leaf::{FnLeaf, Leaf, LeafValue};
pub use mcts::{Backup, FinalMove, MctsAgent, MctsConfig, Selection};
pub use prune::Pruner;
pub use rollout::{Chance, RolloutAgent, RolloutConfig};

/// [`crate::policy::Agent`] for a search agent: an episode starts from the carry its seed gives
/// (its `set_carry` drops anything else it kept), a move is a search, and its work is what its
/// carry has counted.
macro_rules! search_agent {
    ($agent:ty) => {
        impl crate::policy::Agent for $agent {
            fn reset(&mut self, _game: &pong_env::Game, seed: u64) {
                self.set_carry(crate::search::Carry::seeded(seed));
            }
            fn act(&mut self, game: &pong_env::Game, state: &pong_env::State) -> usize {
                self.search(game, state)
            }
            fn work(&self) -> crate::policy::Work {
                self.carry.work
            }
        }
    };
}
pub(crate) use search_agent;

/// What a search agent carries from one decision to the next besides its settings and its
/// tree: its random generator and the work it has done.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Carry {
    /// The agent's own generator.
    pub rng: rand_pcg::Pcg64Mcg,
    /// Frames simulated and network evaluations since the last reset.
    #[serde(default)]
    pub work: Work,
}

impl Carry {
    /// A fresh start for an episode of seed `seed` (the generator seeded by
    /// [`crate::policy::agent_seed`]).
    pub fn seeded(seed: u64) -> Self {
        use rand::SeedableRng;
        Carry {
            rng: rand_pcg::Pcg64Mcg::seed_from_u64(crate::policy::agent_seed(seed)),
            work: Work::default(),
        }
    }
}

impl Default for Carry {
    fn default() -> Self {
        use rand::SeedableRng;
        Carry {
            rng: rand_pcg::Pcg64Mcg::seed_from_u64(0),
            work: Work::default(),
        }
    }
}

/// `small` with its ball at `(x, y)` falling straight down at 5 px a frame and the racket at
/// 190: the hand-checkable states of the search tests.
#[cfg(test)]
pub(crate) fn falling_ball(x: f64, y: f64) -> (pong_env::Game, pong_env::State) {
    let game = pong_env::Game::new(pong_env::EnvConfig::small()).expect("preset");
    let mut s = game.reset(0);
    s.balls[0] = pong_env::Ball {
        x,
        y,
        vx: 0.0,
        vy: 5.0,
    };
    s.rackets[0] = 190.0;
    (game, s)
}

/// A fail-state pruner whose net calls every state safe (F ≈ 0), so that exactly the terminal
/// successors are pruned: for tests.
#[cfg(test)]
pub(crate) fn safe_everywhere(game: &pong_env::Game) -> Pruner {
    use crate::nn::{Mlp, MlpShape, Output};
    use crate::value::ValueNet;
    let shape = MlpShape {
        input: game.obs_len(),
        hidden: vec![4],
        output: 1,
        out: Output::Sigmoid,
    };
    let mut net = Mlp::new(shape, 0);
    net.update(|p| p.iter_mut().for_each(|v| *v = 0.0));
    let w = net.weight_out_in(1);
    net.set_layer(1, &w, &[-10.0]);
    let (lo, hi) = game.obs_bounds();
    Pruner::new(ValueNet::new(net, lo, hi, 4), 0.5)
}
