//! `greedy`: the one-step player on a value net (thesis algorithm 7, docs/algorithms.md §3.1):
//! `argmax_a r(s,a) + γ·V(T(s,a))`, with `V = 0` for a terminated `T(s,a)`.

use super::{agent_seed, argmax, Agent, Ties, Work};
use crate::value::{StateValues, ValueNet};
use pong_env::{Game, State, MAX_ACTIONS};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// The greedy one-step rule with its scratch: every successor is stepped, all are valued in
/// one batched forward pass, and the best `r + γ·V` wins (truncation does not stop the
/// bootstrap; termination does).
#[derive(Clone, Debug)]
pub struct Greedy {
    /// Discount γ.
    pub gamma: f32,
    /// Tie breaking.
    pub ties: Ties,
    /// Successor states (a `Vec`: an `[State; 81]` on the stack is 24 KB to clear a decision).
    succ: Vec<State>,
}

impl Greedy {
    /// The rule with discount `gamma`.
    pub fn new(gamma: f32, ties: Ties) -> Self {
        Greedy {
            gamma,
            ties,
            succ: Vec::with_capacity(MAX_ACTIONS),
        }
    }

    /// The greedy action in `s` on value net `v`.
    pub fn action(
        &mut self,
        game: &Game,
        s: &State,
        v: &mut impl StateValues,
        rng: &mut impl Rng,
    ) -> usize {
        let n = game.n_actions();
        let mut scores = [0.0f32; MAX_ACTIONS];
        self.one_step(
            game,
            s,
            |succ, out| v.values(game, succ, out),
            &mut scores[..n],
        );
        argmax(&scores[..n], self.ties, rng)
    }

    /// Every action's one-step value `r(s,a) + γ·V(T(s,a))` into `out` (`V = 0` where
    /// `T(s,a)` ends the episode), the successors valued together by `value(states, out)`.
    pub fn one_step(
        &mut self,
        game: &Game,
        s: &State,
        value: impl FnOnce(&[State], &mut [f32]),
        out: &mut [f32],
    ) {
        let n = game.n_actions();
        self.succ.clear();
        self.succ.resize(n, *s);
        let mut reward = [0.0f32; MAX_ACTIONS];
        let mut alive = [0.0f32; MAX_ACTIONS];
        for (a, next) in self.succ.iter_mut().enumerate() {
            let st = game.step(next, a);
            reward[a] = st.reward as f32;
            alive[a] = (!st.terminated) as u8 as f32;
        }
        let mut values = [0.0f32; MAX_ACTIONS];
        value(&self.succ, &mut values[..n]);
        for a in 0..n {
            out[a] = reward[a] + self.gamma * alive[a] * values[a];
        }
    }
}

/// The greedy one-step DVN player (thesis algorithm 7), on a net of features or of pixels.
#[derive(Clone, Debug)]
pub struct GreedyAgent<V = ValueNet> {
    v: V,
    rule: Greedy,
    rng: Pcg64Mcg,
    work: Work,
}

impl<V: StateValues> GreedyAgent<V> {
    /// A greedy player on value net `v`.
    pub fn new(v: V, gamma: f32, ties: Ties) -> Self {
        GreedyAgent {
            v,
            rule: Greedy::new(gamma, ties),
            rng: Pcg64Mcg::seed_from_u64(0),
            work: Work::default(),
        }
    }
}

impl<V: StateValues> Agent for GreedyAgent<V> {
    fn reset(&mut self, _game: &Game, seed: u64) {
        self.rng = Pcg64Mcg::seed_from_u64(agent_seed(seed));
        self.work = Work::default();
    }
    fn act(&mut self, game: &Game, state: &State) -> usize {
        let n = game.n_actions() as u64;
        self.work += Work::frames(n);
        self.work += Work::evals(n, self.v.cost());
        self.rule.action(game, state, &mut self.v, &mut self.rng)
    }
    fn work(&self) -> Work {
        self.work
    }
}
