//! The states F learns from and is measured on: play with 80% uniformly random actions and 20%
//! greedy-DVN actions (thesis algorithm 5; all random without a DVN).

use crate::policy::{agent_seed, Greedy, Ties};
use crate::value::ValueNet;
use pong_env::{Game, State};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Fraction of random actions while collecting states (thesis: 0.8).
pub const RANDOM_FRACTION: f64 = 0.8;

/// Discount of the collection policy's greedy moves (the DVN's own γ, thesis: 0.95).
const GREEDY_GAMMA: f32 = 0.95;

/// The collection policy: random with probability [`RANDOM_FRACTION`], else greedy on the DVN.
#[derive(Clone, Debug)]
pub(crate) struct Collector {
    dvn: Option<ValueNet>,
    greedy: Greedy,
}

impl Collector {
    /// Collection with the greedy moves of `dvn` (none: every move random).
    pub fn new(dvn: Option<&ValueNet>) -> Self {
        Collector {
            dvn: dvn.cloned(),
            greedy: Greedy::new(GREEDY_GAMMA, Ties::Random),
        }
    }

    /// The move in `s`.
    pub fn act(&mut self, game: &Game, s: &State, rng: &mut Pcg64Mcg) -> usize {
        match &mut self.dvn {
            Some(v) if rng.random::<f64>() >= RANDOM_FRACTION => {
                self.greedy.action(game, s, v, rng)
            }
            _ => rng.random_range(0..game.n_actions()),
        }
    }
}

/// Plays `episodes` episodes from seeds `base + j` with the collection policy and returns
/// every state met (the states before each action), at most `max_states`.
pub fn collect_states(
    game: &Game,
    dvn: Option<&ValueNet>,
    episodes: u64,
    base: u64,
    max_states: usize,
) -> Vec<State> {
    let mut out = Vec::new();
    let mut policy = Collector::new(dvn);
    let mut rng = Pcg64Mcg::seed_from_u64(agent_seed(base));
    for j in 0..episodes {
        let mut s = game.reset(base + j);
        let noise = pong_env::Noise::of_episode(base + j);
        loop {
            out.push(s);
            if out.len() >= max_states {
                return out;
            }
            let a = policy.act(game, &s, &mut rng);
            if game.step_noisy(&mut s, a, &noise).done() {
                break;
            }
        }
    }
    out
}
