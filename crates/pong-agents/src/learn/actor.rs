//! The acting policy of a DVN trainer: what it plays when it does not explore.

use super::StateError;
use crate::policy::{Agent, Greedy, Ties};
use crate::search::{Carry, Leaf, MctsAgent, RolloutAgent};
use crate::value::ValueNet;
use pong_env::{Game, State};
use rand_pcg::Pcg64Mcg;

/// The acting policy during training: the action in `s` given the current online net (ε
/// exploration is applied on top by the trainer), with the frames its search simulated.
pub trait Actor: Send {
    /// The action in `s`; `rng` is the trainer's own generator (an actor with randomness of
    /// its own may ignore it).
    fn act(
        &mut self,
        game: &Game,
        s: &State,
        online: &mut ValueNet,
        rng: &mut Pcg64Mcg,
    ) -> (usize, u64);

    /// Called before every training episode: what the actor keeps across episodes is then only
    /// what [`Actor::save`] saves.
    fn start_episode(&mut self) {}

    /// The actor's own state between episodes, as text (none for actors without any).
    fn save(&self) -> Result<Option<String>, StateError> {
        Ok(None)
    }

    /// Goes on from what [`Actor::save`] saved.
    fn restore(&mut self, _saved: Option<&str>) -> Result<(), StateError> {
        Ok(())
    }
}

/// The greedy one-step actor (thesis algorithm 7), drawing its ties from the trainer's RNG.
#[derive(Clone, Debug)]
pub struct GreedyActor(Greedy);

impl GreedyActor {
    /// Greedy one-step play with discount `gamma`, random ties.
    pub fn new(gamma: f32) -> Self {
        GreedyActor(Greedy::new(gamma, Ties::Random))
    }
}

impl Actor for GreedyActor {
    fn act(
        &mut self,
        game: &Game,
        s: &State,
        online: &mut ValueNet,
        rng: &mut Pcg64Mcg,
    ) -> (usize, u64) {
        (self.0.action(game, s, online, rng), game.n_actions() as u64)
    }
}

/// A search agent whose leaf value can follow the online net.
pub trait LeafSearch: Agent {
    /// The leaf value.
    fn leaf_mut(&mut self) -> &mut Leaf;
    /// Its generator and simulated frames.
    fn carry(&self) -> Carry;
    /// Goes on from `c` with nothing else kept from earlier decisions.
    fn set_carry(&mut self, c: Carry);
}

impl LeafSearch for RolloutAgent {
    fn leaf_mut(&mut self) -> &mut Leaf {
        RolloutAgent::leaf_mut(self)
    }
    fn carry(&self) -> Carry {
        RolloutAgent::carry(self)
    }
    fn set_carry(&mut self, c: Carry) {
        RolloutAgent::set_carry(self, c)
    }
}

impl LeafSearch for MctsAgent {
    fn leaf_mut(&mut self) -> &mut Leaf {
        MctsAgent::leaf_mut(self)
    }
    fn carry(&self) -> Carry {
        MctsAgent::carry(self)
    }
    fn set_carry(&mut self, c: Carry) {
        MctsAgent::set_carry(self, c)
    }
}

/// Acting by search (thesis algorithms 8 and 9 while training: figures 4.5/4.6 and 4.9): the
/// agent's DVN leaf takes the online net's weights before every decision. The agent keeps its
/// own random stream, seeded once.
#[derive(Clone, Debug)]
pub struct SearchActor<A> {
    agent: A,
}

impl<A: LeafSearch> SearchActor<A> {
    /// Acting with `agent`, its randomness seeded from `seed` (the run's seed).
    pub fn new(mut agent: A, game: &Game, seed: u64) -> Self {
        agent.reset(game, seed);
        SearchActor { agent }
    }
}

impl<A: LeafSearch> Actor for SearchActor<A> {
    fn act(
        &mut self,
        game: &Game,
        s: &State,
        online: &mut ValueNet,
        _rng: &mut Pcg64Mcg,
    ) -> (usize, u64) {
        if let Leaf::Dvn(v) = self.agent.leaf_mut() {
            v.net.copy_params_from(&online.net);
        }
        let before = self.agent.sim_frames();
        let a = self.agent.act(game, s);
        (a, self.agent.sim_frames() - before)
    }

    fn start_episode(&mut self) {
        let c = self.agent.carry();
        self.agent.set_carry(c);
    }

    fn save(&self) -> Result<Option<String>, StateError> {
        serde_json::to_string(&self.agent.carry())
            .map(Some)
            .map_err(|e| StateError(format!("actor: {e}")))
    }

    fn restore(&mut self, saved: Option<&str>) -> Result<(), StateError> {
        let text = saved.ok_or_else(|| StateError("lacks the search actor's state".into()))?;
        let c = serde_json::from_str(text).map_err(|e| StateError(format!("actor: {e}")))?;
        self.agent.set_carry(c);
        Ok(())
    }
}
