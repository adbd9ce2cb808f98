//! The acting policy of a DVN trainer: what it plays when it does not explore.

use super::StateError;
use crate::policy::{argmax, Agent, Greedy, Ties};
use crate::search::{Carry, FinalMove, Leaf, MctsAgent, RolloutAgent};
use crate::value::ValueNet;
use pong_env::{Game, State, MAX_ACTIONS};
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

    /// An exploration move (the trainer explores with probability ε): `None` for a uniformly
    /// random action, drawn by the trainer; an actor with its own way to explore returns the
    /// action and its simulated frames.
    fn explore(
        &mut self,
        _game: &Game,
        _s: &State,
        _online: &mut ValueNet,
    ) -> Option<(usize, u64)> {
        None
    }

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

/// [`LeafSearch`] for search agents whose inherent methods of the same names do the work.
macro_rules! leaf_search {
    ($($agent:ty),*) => {$(
        impl LeafSearch for $agent {
            fn leaf_mut(&mut self) -> &mut Leaf {
                <$agent>::leaf_mut(self)
            }
            fn carry(&self) -> Carry {
                <$agent>::carry(self)
            }
            fn set_carry(&mut self, c: Carry) {
                <$agent>::set_carry(self, c)
            }
        }
    )*};
}
leaf_search!(RolloutAgent, MctsAgent);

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

    /// One search from `s` with the online net's weights in the leaf: the move and the frames
    /// it simulated.
    fn search(&mut self, game: &Game, s: &State, online: &ValueNet) -> (usize, u64) {
        if let Leaf::Dvn(v) = self.agent.leaf_mut() {
            v.net.copy_params_from(&online.net);
        }
        let before = self.agent.sim_frames();
        let a = self.agent.act(game, s);
        (a, self.agent.sim_frames() - before)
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
        self.search(game, s, online)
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

/// The episode, save and restore hooks of an actor whose state is its [`SearchActor`]
/// `inner`'s.
macro_rules! inner_search_actor_state {
    () => {
        fn start_episode(&mut self) {
            self.inner.start_episode();
        }

        fn save(&self) -> Result<Option<String>, StateError> {
            self.inner.save()
        }

        fn restore(&mut self, saved: Option<&str>) -> Result<(), StateError> {
            self.inner.restore(saved)
        }
    };
}

/// The exploration constant of the thesis's exploration moves (§3.6.3: "increased temporarily
/// to 100, in order to properly match the exploitation term").
pub const THESIS_EXPLORATION_C: f32 = 100.0;

/// MCTS + DVN while training as the thesis ran it (algorithm 9, fig. 4.9): an exploration move
/// (probability ε) searches with c = 100 and plays the most visited root child; every other
/// move searches with the agent's own c and plays the best Q. There are no uniformly random
/// moves.
#[derive(Clone, Debug)]
pub struct ThesisMctsActor {
    inner: SearchActor<MctsAgent>,
    c: f32,
}

impl ThesisMctsActor {
    /// Acting with `agent` (its `c` used on the exploiting moves), seeded from `seed`.
    pub fn new(mut agent: MctsAgent, game: &Game, seed: u64) -> Self {
        let c = agent.config_mut().c;
        ThesisMctsActor {
            inner: SearchActor::new(agent, game, seed),
            c,
        }
    }

    fn search(
        &mut self,
        game: &Game,
        s: &State,
        online: &ValueNet,
        c: f32,
        final_move: FinalMove,
    ) -> (usize, u64) {
        let cfg = self.inner.agent.config_mut();
        (cfg.c, cfg.final_move) = (c, final_move);
        self.inner.search(game, s, online)
    }
}

impl Actor for ThesisMctsActor {
    fn act(
        &mut self,
        game: &Game,
        s: &State,
        online: &mut ValueNet,
        _rng: &mut Pcg64Mcg,
    ) -> (usize, u64) {
        let c = self.c;
        self.search(game, s, online, c, FinalMove::Q)
    }

    fn explore(&mut self, game: &Game, s: &State, online: &mut ValueNet) -> Option<(usize, u64)> {
        Some(self.search(game, s, online, THESIS_EXPLORATION_C, FinalMove::Visits))
    }

    inner_search_actor_state!();
}

/// RR + DVN while training as the thesis wrote it (algorithm 8, figs. 4.5 and 4.6): an
/// exploration move (probability ε) plays the search's own `argmax q`; every other move plays
/// `argmax_a q(a) + V(T(s, a))`, the search's values plus the online net's value of each
/// successor (0 where it ends the episode; a frame and an evaluation an action, counted with
/// the search's frames). There are no uniformly random moves.
#[derive(Clone, Debug)]
pub struct ThesisRolloutActor {
    inner: SearchActor<RolloutAgent>,
}

impl ThesisRolloutActor {
    /// Acting with `agent`, seeded from `seed`.
    pub fn new(agent: RolloutAgent, game: &Game, seed: u64) -> Self {
        ThesisRolloutActor {
            inner: SearchActor::new(agent, game, seed),
        }
    }
}

impl Actor for ThesisRolloutActor {
    fn act(
        &mut self,
        game: &Game,
        s: &State,
        online: &mut ValueNet,
        rng: &mut Pcg64Mcg,
    ) -> (usize, u64) {
        let (_, frames) = self.inner.search(game, s, online);
        let n = game.n_actions();
        let mut scores = [0.0f32; MAX_ACTIONS];
        for (a, score) in scores[..n].iter_mut().enumerate() {
            let mut t = *s;
            let alive = !game.step(&mut t, a).terminated;
            let v = if alive { online.value(game, &t) } else { 0.0 };
            *score = self.inner.agent.q[a] + v;
        }
        let a = argmax(&scores[..n], Ties::Random, rng);
        (a, frames + n as u64)
    }

    fn explore(&mut self, game: &Game, s: &State, online: &mut ValueNet) -> Option<(usize, u64)> {
        Some(self.inner.search(game, s, online))
    }

    inner_search_actor_state!();
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::{Mlp, MlpShape, Output};
    use crate::search::{Budget, MctsConfig};
    use crate::value::Features;

    /// One frame from a miss (a hit to the right, misses elsewhere, each a leaf): with the
    /// agent's c = √2 the hit soaks up the visits and the move is the best Q; an exploration
    /// move's c = 100 matches the ±100 rewards, so the visits spread over the three children.
    /// A fresh online net of 4 hidden units on `game`'s observation.
    fn online_net(game: &Game, seed: u64) -> ValueNet {
        let shape = MlpShape {
            input: game.obs_len(),
            hidden: vec![4],
            output: 1,
            out: Output::Linear,
        };
        ValueNet::with_features(Mlp::new(shape, seed), game, Features::Obs, 1)
    }

    #[test]
    fn thesis_exploration_moves_search_with_c_100_and_play_by_visits() {
        let (game, s) = crate::search::falling_ball(225.0, 172.0);
        let mut online = online_net(&game, 0);
        let agent = MctsAgent::new(
            MctsConfig::new(Budget::Count(60)),
            Leaf::Dvn(Box::new(online.clone())),
        );
        let mut actor = ThesisMctsActor::new(agent, &game, 3);
        let visits = |a: &mut ThesisMctsActor| {
            let t = &a.inner.agent.tree;
            let first = t.node[0].first_child as usize;
            (0..3)
                .map(|i| t.node[first + i].visits)
                .collect::<Vec<u32>>()
        };
        let mut rng = rand::SeedableRng::seed_from_u64(0);
        let (a, sim) = actor.act(&game, &s, &mut online, &mut rng);
        assert_eq!(a, 2);
        assert!(sim > 0);
        let exploit = visits(&mut actor);
        assert_eq!(actor.inner.agent.config_mut().final_move, FinalMove::Q);
        let (_, sim) = actor
            .explore(&game, &s, &mut online)
            .expect("MCTS explores");
        assert!(sim > 0);
        let explore = visits(&mut actor);
        assert_eq!(actor.inner.agent.config_mut().c, THESIS_EXPLORATION_C);
        assert_eq!(actor.inner.agent.config_mut().final_move, FinalMove::Visits);
        let spread = |v: &[u32]| v.iter().max().unwrap() - v.iter().min().unwrap();
        assert!(
            spread(&explore) < spread(&exploit),
            "{explore:?} vs {exploit:?}"
        );
        // The default actors leave exploration to the trainer's random move.
        let mut greedy = GreedyActor::new(0.95);
        assert!(greedy.explore(&game, &s, &mut online).is_none());
    }

    /// Algorithm 8 while training: an exploration move is the search's `argmax q`; any other
    /// adds the online net's value of each successor to the search's q (a miss's successor
    /// counting 0) and plays the best.
    #[test]
    fn thesis_rollout_moves_add_the_successors_value_to_q() {
        use crate::search::{Budget, RolloutConfig};
        let (game, s) = crate::search::falling_ball(225.0, 120.0);
        let mut online = online_net(&game, 7);
        let leaf = online.clone();
        let rr = |seed| {
            let cfg = RolloutConfig::new(3, Budget::Count(30));
            let agent = RolloutAgent::new(cfg, Leaf::Dvn(Box::new(leaf.clone())));
            ThesisRolloutActor::new(agent, &game, seed)
        };
        let mut rng = rand::SeedableRng::seed_from_u64(0);
        let mut actor = rr(3);
        let (a, frames) = actor.act(&game, &s, &mut online, &mut rng);
        let q = actor.inner.agent.q;
        let mut best = (f32::NEG_INFINITY, 0);
        for b in 0..3 {
            let mut t = s;
            game.step(&mut t, b);
            let score = q[b] + online.value(&game, &t);
            if score > best.0 {
                best = (score, b);
            }
        }
        assert_eq!(a, best.1);
        assert_eq!(
            frames,
            30 * 3 + 3,
            "30 playouts of 3 frames and the 3 successors"
        );
        let mut explorer = rr(3);
        let (e, _) = explorer.explore(&game, &s, &mut online).unwrap();
        let q = explorer.inner.agent.q;
        assert!((0..3).all(|b| q[b] <= q[e]));
    }
}
