//! The acting policy of a DVN trainer: what it plays when it does not explore.

use crate::policy::{Agent, Greedy, Ties};
use crate::search::{Leaf, MctsAgent, RolloutAgent};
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
}

impl LeafSearch for RolloutAgent {
    fn leaf_mut(&mut self) -> &mut Leaf {
        RolloutAgent::leaf_mut(self)
    }
}

impl LeafSearch for MctsAgent {
    fn leaf_mut(&mut self) -> &mut Leaf {
        MctsAgent::leaf_mut(self)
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
}
