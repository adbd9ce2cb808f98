//! `oracle`: the exact player of docs/game.md §1.6.

use super::Agent;
use pong_env::{oracle, Game, State};

/// The oracle of docs/game.md §1.6: moves toward the exact intercept ([`oracle::oracle_action`]);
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
