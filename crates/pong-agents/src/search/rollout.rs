//! Random rollout (RR), thesis algorithm 6, and RR + DVN, algorithm 8 (SPEC §4).
//!
//! Each playout starts at the root with a first action taken round-robin (so every root
//! action gets a playout before any gets two, and each gets its first one even past the
//! budget), then plays uniformly random joint actions until the horizon D (frames, the first
//! included) or termination. Its return is `Σ_t γ^t r_t`, plus `γ^D·V(s_D)` when it reaches
//! the horizon alive (RR + DVN). `q(s0, a0)` is the running mean of the returns of the playouts
//! that began with `a0`; the agent plays `argmax q` (ties per [`Ties`]). Playouts ignore
//! `hit_cap` and `max_steps`. RR + DVN evaluates the leaves of up to [`LEAF_BATCH`] playouts in
//! one batched forward pass.

use super::{Budget, Leaf, Meter, SimCost};
use crate::agent::{agent_seed, Agent};
use crate::learn::value::{argmax, Ties};
use pong_env::{Game, State, MAX_ACTIONS};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Playouts whose leaves are evaluated together (RR + DVN).
pub const LEAF_BATCH: usize = 16;

/// Settings of a rollout agent.
#[derive(Clone, Debug)]
pub struct RolloutConfig {
    /// Horizon D: frames per playout, the first action included (≥ 1).
    pub horizon: u32,
    /// Budget per decision.
    pub budget: Budget,
    /// Discount γ.
    pub gamma: f32,
    /// Busy work per simulated frame.
    pub cost: SimCost,
    /// Tie breaking of the final argmax.
    pub ties: Ties,
}

/// The RR / RR + DVN player.
#[derive(Clone, Debug)]
pub struct RolloutAgent {
    cfg: RolloutConfig,
    leaf: Leaf,
    rng: Pcg64Mcg,
    sim: u64,
    /// `q` of the last decision, per root action.
    pub q: [f32; MAX_ACTIONS],
    /// Playouts of the last decision, per root action.
    pub n: [u32; MAX_ACTIONS],
}

impl RolloutAgent {
    /// RR with `leaf = Leaf::Zero`, RR + DVN with `Leaf::Dvn`.
    pub fn new(cfg: RolloutConfig, leaf: Leaf) -> Self {
        RolloutAgent {
            cfg,
            leaf,
            rng: Pcg64Mcg::seed_from_u64(0),
            sim: 0,
            q: [0.0; MAX_ACTIONS],
            n: [0; MAX_ACTIONS],
        }
    }

    /// One playout from `root` with first action `a0`: its discounted return, the leaf state and
    /// whether it reached the horizon alive (then `γ^D` is the leaf's weight).
    #[inline]
    fn playout(
        &mut self,
        game: &Game,
        root: &State,
        a0: usize,
        meter: &mut Meter,
    ) -> (f32, State, bool) {
        let n = game.n_actions() as u64;
        let mut s = *root;
        let (mut ret, mut disc) = (0.0f32, 1.0f32);
        let mut a = a0;
        for step in 0..self.cfg.horizon {
            if step > 0 {
                a = ((self.rng.next_u32() as u64 * n) >> 32) as usize;
            }
            let st = game.step(&mut s, a);
            self.cfg.cost.pay();
            meter.frames += 1;
            ret += disc * st.reward as f32;
            disc *= self.cfg.gamma;
            if st.terminated {
                return (ret, s, false);
            }
        }
        (ret, s, true)
    }

    /// The leaf value (to refresh a DVN leaf while it trains).
    pub fn leaf_mut(&mut self) -> &mut Leaf {
        &mut self.leaf
    }

    /// Adds a playout's return to its root action's running mean.
    #[inline]
    fn record(&mut self, a0: usize, g: f32) {
        self.n[a0] += 1;
        self.q[a0] += (g - self.q[a0]) / self.n[a0] as f32;
    }

    /// Evaluates deferred leaves in one batch and records their playouts.
    fn flush(&mut self, game: &Game, leaves: &[State], owners: &[(usize, f32)], weight: f32) {
        let mut values = [0.0f32; LEAF_BATCH];
        let m = leaves.len();
        self.leaf.values(game, leaves, &mut values[..m]);
        for (&(a0, ret), v) in owners.iter().zip(&values[..m]) {
            self.record(a0, ret + weight * v);
        }
    }

    /// Searches from `root` and returns `argmax q`.
    pub fn search(&mut self, game: &Game, root: &State) -> usize {
        let n_actions = game.n_actions();
        self.q[..n_actions].fill(0.0);
        self.n[..n_actions].fill(0);
        let mut meter = Meter::start(self.cfg.budget);
        let weight = self.cfg.gamma.powi(self.cfg.horizon as i32);
        let mut leaves = [State::default(); LEAF_BATCH];
        let mut owners = [(0usize, 0.0f32); LEAF_BATCH];
        let mut m = 0;
        let mut k = 0usize;
        while k < n_actions || meter.more() {
            let a0 = k % n_actions;
            k += 1;
            let (ret, s, alive) = self.playout(game, root, a0, &mut meter);
            meter.count += 1;
            match (&self.leaf, alive) {
                (Leaf::Zero, _) | (_, false) => self.record(a0, ret),
                (Leaf::Dvn(_), true) => {
                    leaves[m] = s;
                    owners[m] = (a0, ret);
                    m += 1;
                    if m == LEAF_BATCH {
                        self.flush(game, &leaves, &owners, weight);
                        m = 0;
                    }
                }
                (Leaf::Trivial, true) => {
                    let v = self.leaf.value(game, &s);
                    self.record(a0, ret + weight * v);
                }
            }
        }
        if m > 0 {
            self.flush(game, &leaves[..m], &owners[..m], weight);
        }
        self.sim += meter.frames;
        argmax(&self.q[..n_actions], self.cfg.ties, &mut self.rng)
    }
}

impl Agent for RolloutAgent {
    fn reset(&mut self, _game: &Game, seed: u64) {
        self.rng = Pcg64Mcg::seed_from_u64(agent_seed(seed));
        self.sim = 0;
    }
    fn act(&mut self, game: &Game, state: &State) -> usize {
        self.search(game, state)
    }
    fn sim_frames(&self) -> u64 {
        self.sim
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pong_env::{Ball, EnvConfig};

    fn agent(horizon: u32, budget: Budget, leaf: Leaf) -> RolloutAgent {
        let mut a = RolloutAgent::new(
            RolloutConfig {
                horizon,
                budget,
                gamma: 0.95,
                cost: SimCost::default(),
                ties: Ties::First,
            },
            leaf,
        );
        a.reset(&Game::new(EnvConfig::small()).unwrap(), 7);
        a
    }

    /// A ball one frame from the floor at x = 225, racket at 190: moving right (to 200) hits
    /// (|225 − 200| = 25 ≤ 30), staying (35) or moving left (45) misses with reward −35·100/380
    /// and −45·100/380. With D = 1 every playout is exactly that one frame.
    #[test]
    fn one_frame_from_a_miss() {
        let game = Game::new(EnvConfig::small()).unwrap();
        let mut s = game.reset(0);
        s.balls[0] = Ball {
            x: 225.0,
            y: 172.0,
            vx: 0.0,
            vy: 5.0,
        };
        s.rackets[0] = 190.0;
        let mut a = agent(1, Budget::Count(30), Leaf::Zero);
        assert_eq!(a.search(&game, &s), 2);
        assert_eq!(&a.n[..3], &[10, 10, 10]);
        assert_eq!(a.q[2], 100.0);
        assert!((a.q[0] - (-45.0 * 100.0 / 380.0)).abs() < 1e-4);
        assert!((a.q[1] - (-35.0 * 100.0 / 380.0)).abs() < 1e-4);
    }

    /// Returns computed by hand: D = 3 from a ball three frames above the floor, far from any
    /// racket reach. Every playout misses at its third frame; the miss distance depends only on
    /// the racket's path, so q(a0) is the mean over the 9 equally likely continuations.
    #[test]
    fn rollout_values_by_hand() {
        let game = Game::new(EnvConfig::small()).unwrap();
        let mut s = game.reset(0);
        s.balls[0] = Ball {
            x: 350.0,
            y: 162.0,
            vx: 0.0,
            vy: 5.0,
        };
        s.rackets[0] = 190.0;
        let mut a = agent(3, Budget::Count(3 * 9000), Leaf::Zero);
        a.search(&game, &s);
        // Racket after 3 moves: 190 + 10·(d0 + d1 + d2); reward at t = 2 discounted by 0.95².
        for a0 in 0..3i32 {
            let mut mean = 0.0f64;
            for d1 in -1..=1i32 {
                for d2 in -1..=1i32 {
                    let c = 190.0 + 10.0 * ((a0 - 1) + d1 + d2) as f64;
                    mean += 0.95f64.powi(2) * -(350.0 - c) * 100.0 / 380.0 / 9.0;
                }
            }
            let got = a.q[a0 as usize] as f64;
            assert!((got - mean).abs() < 0.3, "a0 {a0}: {got} vs {mean}");
        }
    }

    #[test]
    fn frame_budget_is_exact_and_reproducible() {
        let game = Game::new(EnvConfig::small()).unwrap();
        let s = game.reset(3);
        let mut a = agent(20, Budget::Frames(2000), Leaf::Zero);
        let first = a.search(&game, &s);
        let (q, n) = (a.q, a.n);
        let mut b = agent(20, Budget::Frames(2000), Leaf::Zero);
        assert_eq!(b.search(&game, &s), first);
        assert_eq!((b.q, b.n), (q, n));
        // Playouts until the budget is spent: 2000 frames of 20 → 100 playouts.
        assert_eq!(n[..3].iter().sum::<u32>(), 100);
    }
}
