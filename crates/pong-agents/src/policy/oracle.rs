//! `oracle`: the exact player of docs/game.md §1.6; `clairvoyant`: the same player planning on
//! the episode's realised wind (§1.8).

use super::Agent;
use pong_env::oracle::Foresight;
use pong_env::{oracle, Game, Noise, State};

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

/// The oracle's planner given the episode's realised wind ([`Agent::foresee`]): on a windy game
/// an upper bound no fair agent can reach; on any other game the oracle itself.
#[derive(Clone, Debug, Default)]
pub struct ClairvoyantAgent {
    planner: oracle::Planner,
}

impl Agent for ClairvoyantAgent {
    fn reset(&mut self, _game: &Game, _seed: u64) {
        self.planner.reset();
    }
    fn foresee(&mut self, noise: &Noise) {
        self.planner.reset_with(Foresight::Realised(*noise));
    }
    fn act(&mut self, game: &Game, state: &State) -> usize {
        self.planner.action(game, state)
    }
}
