//! The policy layer: the [`Agent`] trait, how an agent's randomness is seeded, tie-breaking
//! argmax, and the players that need no search: `random`, `oracle`, `greedy` (one-step on a
//! value net) and `dqn`.

mod dqn;
mod greedy;
mod oracle;
mod random;
mod slack;
mod ties;

pub use dqn::DqnAgent;
pub use greedy::{Greedy, GreedyAgent};
pub use oracle::{ClairvoyantAgent, OracleAgent};
pub use random::RandomAgent;
pub use slack::SlackAgent;
pub use ties::{argmax, Ties};

use pong_env::{Game, State};

/// A player. One agent plays one episode at a time; [`Agent::reset`] starts an episode.
pub trait Agent: Send {
    /// Starts an episode: the agent's own randomness is reseeded from the episode seed.
    fn reset(&mut self, game: &Game, seed: u64);
    /// The joint action to play in `state` (`< game.n_actions()`).
    fn act(&mut self, game: &Game, state: &State) -> usize;
    /// The episode's wind to come (docs/game.md §1.8), handed over after [`Agent::reset`] by
    /// whoever plays the episode. Only the clairvoyant bound listens: every fair agent ignores
    /// it (a test checks that their decisions do not depend on it).
    fn foresee(&mut self, _noise: &pong_env::Noise) {}
    /// The work the agent's decisions have done since the last reset (nothing for agents that
    /// neither simulate nor evaluate a network).
    fn work(&self) -> Work {
        Work::default()
    }
    /// Frames simulated by the agent's search since the last reset.
    fn sim_frames(&self) -> u64 {
        self.work().frames
    }
}

/// What decisions cost, in the one unit budgets are given in: simulated frames, network
/// evaluations (a batched call counts each state), and their sum in frames, each evaluation
/// charged its network's cost in frames ([`crate::value::ValueNet::cost`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Work {
    /// Env frames simulated.
    pub frames: u64,
    /// States a network evaluated.
    pub net_evals: u64,
    /// `frames` plus every evaluation's cost in frames.
    pub cost: u64,
}

impl Work {
    /// `n` simulated frames.
    pub fn frames(n: u64) -> Work {
        Work {
            frames: n,
            net_evals: 0,
            cost: n,
        }
    }
    /// `states` evaluations of a network that costs `per_state` frames each.
    pub fn evals(states: u64, per_state: u64) -> Work {
        Work {
            frames: 0,
            net_evals: states,
            cost: states * per_state,
        }
    }
}

impl std::ops::AddAssign for Work {
    fn add_assign(&mut self, o: Work) {
        self.frames += o.frames;
        self.net_evals += o.net_evals;
        self.cost += o.cost;
    }
}

impl std::ops::Sub for Work {
    type Output = Work;
    fn sub(self, o: Work) -> Work {
        Work {
            frames: self.frames - o.frames,
            net_evals: self.net_evals - o.net_evals,
            cost: self.cost - o.cost,
        }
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
