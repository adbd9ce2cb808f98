//! `slack`: the greedy one-step rule on a formula instead of a network. Each action's
//! successor is scored by the plan inputs' best-assignment slack
//! ([`crate::value::general::write_plan`]: how much room the best assignment of balls to
//! rackets leaves), `r(s,a) + slack(T(s,a))`, 0 for a successor that ends the episode. No net:
//! the baseline that shows what a network reading those inputs adds over the inputs themselves.

use super::greedy::Greedy;
use super::{agent_seed, argmax, Agent, Ties, Work};
use crate::value::general::{write_plan, Slots};
use pong_env::{Game, State, MAX_ACTIONS};
use rand::SeedableRng;
use rand_pcg::Pcg64Mcg;

/// Greedy on the best assignment's slack.
#[derive(Clone, Debug)]
pub struct SlackAgent {
    rule: Greedy,
    rng: Pcg64Mcg,
    work: Work,
    /// The general and plan inputs of one successor.
    inputs: Vec<f32>,
}

impl SlackAgent {
    /// The player, ties broken by `ties`.
    pub fn new(ties: Ties) -> Self {
        SlackAgent {
            rule: Greedy::new(1.0, ties),
            rng: Pcg64Mcg::seed_from_u64(0),
            work: Work::default(),
            inputs: Vec::new(),
        }
    }
}

impl Agent for SlackAgent {
    fn reset(&mut self, game: &Game, seed: u64) {
        self.rng = Pcg64Mcg::seed_from_u64(agent_seed(seed));
        self.work = Work::default();
        let slots = Slots::of(game.config());
        self.inputs.resize(slots.len() + slots.plan_len(), 0.0);
    }

    fn act(&mut self, game: &Game, state: &State) -> usize {
        let n = game.n_actions();
        self.work += Work::frames(n as u64);
        let slots = Slots::of(game.config());
        let at = slots.len();
        // Sized by `reset`; a first decision without one sizes it here, once.
        self.inputs.resize(at + slots.plan_len(), 0.0);
        let inputs = &mut self.inputs;
        let mut scores = [0.0f32; MAX_ACTIONS];
        self.rule.one_step(
            game,
            state,
            |succ, out| {
                for (s, o) in succ.iter().zip(out.iter_mut()) {
                    write_plan(game, slots, s, inputs);
                    *o = inputs[at];
                }
            },
            &mut scores[..n],
        );
        argmax(&scores[..n], self.rule.ties, &mut self.rng)
    }

    fn work(&self) -> Work {
        self.work
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pong_env::EnvConfig;

    /// Hits of `agent` in one episode from `seed` (to the hit cap or the first miss).
    fn episode(game: &Game, agent: &mut dyn Agent, seed: u64) -> u64 {
        agent.reset(game, seed);
        let mut s = game.reset(seed);
        loop {
            let a = agent.act(game, &s);
            let st = game.step(&mut s, a);
            if st.terminated || st.truncated {
                return s.hits;
            }
        }
    }

    /// On `small` the slack is the oracle's question answered by formula: the slack player
    /// reaches the cap (15) in every episode, a random one does not come close; and it is
    /// charged its three one-step frames a decision, no network evaluation.
    #[test]
    fn slack_plays_small_to_the_cap() {
        let game = Game::new(EnvConfig::preset("small").unwrap()).unwrap();
        let mut slack = SlackAgent::new(Ties::default());
        let mut random = crate::policy::RandomAgent::default();
        for seed in 0..5 {
            assert_eq!(episode(&game, &mut slack, seed), 15, "seed {seed}");
            assert!(episode(&game, &mut random, seed) < 8, "seed {seed}");
        }
        let s = game.reset(1);
        slack.reset(&game, 1);
        slack.act(&game, &s);
        assert_eq!((slack.work().frames, slack.work().net_evals), (3, 0));
    }
}
