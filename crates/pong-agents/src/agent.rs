//! The [`Agent`] trait and the players that need no model: `random` and `oracle`.

use pong_env::{oracle, Game, State};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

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

/// The oracle of SPEC §1.6: moves toward the exact intercept ([`oracle::oracle_action`]);
/// with several rackets or balls it plans by exhaustive search ([`oracle::Planner`]).
#[derive(Clone, Debug, Default)]
pub struct OracleAgent {
    planner: oracle::Planner,
}

impl Agent for OracleAgent {
    fn reset(&mut self, _game: &Game, _seed: u64) {
        self.planner.reset();
    }
    fn act(&mut self, game: &Game, state: &State) -> usize {
        self.planner.action(game, state)
    }
}

/// The greedy one-step DVN player (thesis algorithm 7): `argmax_a r(s,a) + γ·V(T(s,a))`.
#[derive(Clone, Debug)]
pub struct GreedyAgent {
    v: crate::learn::ValueNet,
    gamma: f32,
    ties: crate::learn::value::Ties,
    rng: Pcg64Mcg,
    sim: u64,
}

impl GreedyAgent {
    /// A greedy player on value net `v`.
    pub fn new(v: crate::learn::ValueNet, gamma: f32, ties: crate::learn::value::Ties) -> Self {
        GreedyAgent {
            v,
            gamma,
            ties,
            rng: Pcg64Mcg::seed_from_u64(0),
            sim: 0,
        }
    }
}

impl Agent for GreedyAgent {
    fn reset(&mut self, _game: &Game, seed: u64) {
        self.rng = Pcg64Mcg::seed_from_u64(agent_seed(seed));
        self.sim = 0;
    }
    fn act(&mut self, game: &Game, state: &State) -> usize {
        self.sim += game.n_actions() as u64;
        crate::learn::value::greedy_action(
            game,
            state,
            &mut self.v,
            self.gamma,
            self.ties,
            &mut self.rng,
        )
    }
    fn sim_frames(&self) -> u64 {
        self.sim
    }
}

/// The DQN player: `argmax_a Q(s, a)`.
#[derive(Clone, Debug)]
pub struct DqnAgent {
    q: crate::learn::ValueNet,
    ties: crate::learn::value::Ties,
    rng: Pcg64Mcg,
}

impl DqnAgent {
    /// A player on Q-net `q` (one output per joint action).
    pub fn new(q: crate::learn::ValueNet, ties: crate::learn::value::Ties) -> Self {
        DqnAgent {
            q,
            ties,
            rng: Pcg64Mcg::seed_from_u64(0),
        }
    }
}

impl Agent for DqnAgent {
    fn reset(&mut self, _game: &Game, seed: u64) {
        self.rng = Pcg64Mcg::seed_from_u64(agent_seed(seed));
    }
    fn act(&mut self, game: &Game, state: &State) -> usize {
        let mut q = [0.0f32; pong_env::MAX_ACTIONS];
        let n = game.n_actions();
        self.q.outputs(game, state, &mut q[..n]);
        crate::learn::value::argmax(&q[..n], self.ties, &mut self.rng)
    }
}
