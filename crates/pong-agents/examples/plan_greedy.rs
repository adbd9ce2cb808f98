//! Greedy on the plan inputs' best-assignment slack alone, with no net: how far the formula
//! of `plan-bBrM` (docs/algorithms.md §3.5) carries a player by itself.
//!
//!     cargo run --release -p pong-agents --example plan_greedy -- HOLD ENV…
//!
//! Each decision steps every joint action HOLD frames on a copy and takes the one whose state
//! has the largest slack (plus any reward on the way; a loss is never taken if anything else
//! is left). ENV is a preset or a TOML file; 100 episodes each, seeds 1 000 001 + i.

use pong_agents::evaluate;
use pong_agents::policy::Agent;
use pong_agents::value::general::{write_plan, Slots};
use pong_env::{EnvConfig, Game, State};

#[derive(Clone)]
struct PlanGreedy {
    slots: Slots,
    hold: u64,
    inputs: Vec<f32>,
}

impl Agent for PlanGreedy {
    fn reset(&mut self, _game: &Game, _seed: u64) {}

    fn act(&mut self, game: &Game, s: &State) -> usize {
        let mut best = (f32::NEG_INFINITY, 0);
        let slack_at = self.slots.len();
        'actions: for a in 0..game.n_actions() {
            let mut next = *s;
            let mut reward = 0.0;
            for _ in 0..self.hold {
                let st = game.step(&mut next, a);
                reward += st.reward as f32;
                if st.terminated {
                    continue 'actions;
                }
            }
            write_plan(game, self.slots, &next, &mut self.inputs);
            let v = reward + self.inputs[slack_at];
            if v > best.0 {
                best = (v, a);
            }
        }
        best.1
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let hold: u64 = args
        .get(1)
        .and_then(|h| h.parse().ok())
        .expect("HOLD frames");
    for arg in &args[2..] {
        let game = Game::new(EnvConfig::from_arg(arg).expect("env")).expect("game");
        let slots = Slots::of(game.config());
        let agent = PlanGreedy {
            slots,
            hold,
            inputs: vec![0.0; slots.len() + slots.plan_len()],
        };
        let r = evaluate(&game, || Box::new(agent.clone()), 100, 1_000_001, &|| {});
        println!(
            "{arg}: {:.2} mean hits, {:.0}% at the cap",
            r.mean_hits,
            r.at_cap * 100.0
        );
    }
}
