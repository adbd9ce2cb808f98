//! Agents and training actors built from an [`AgentConfig`], its network checkpoints checked
//! against the game first.

use super::SpecError;
use super::{resolved_gamma, AgentConfig, Explore, MctsAgentConfig, PlainLeaf, Prune, PruneConfig};
use crate::learn::ThesisRolloutActor;
use crate::learn::{Actor, DvnConfig, GreedyActor, SearchActor, ThesisMctsActor};
use crate::nn::{Mlp, MlpShape, Output};
use crate::policy::{
    Agent, ClairvoyantAgent, DqnAgent, GreedyAgent, OracleAgent, RandomAgent, SlackAgent,
};
use crate::search::{Budget, GumbelAgent, GumbelConfig, Leaf, MctsAgent, MctsConfig, Pruner};
use crate::search::{RolloutAgent, RolloutConfig, DEFAULT_HORIZON};
use crate::value::{Checkpoint, CheckpointKind, CnnFile, Features, PixelNet, ValueNet};
use pong_env::{EnvConfig, Game};

/// Makes fresh agents of one config (one per worker thread).
pub type AgentFactory = Box<dyn Fn() -> Box<dyn Agent> + Sync>;

/// What an agent may be built from besides its config.
#[derive(Clone, Copy, Default)]
pub struct AgentInputs<'a> {
    /// The value or Q network (`--model`), with the path it came from.
    pub model: Option<(&'a str, &'a Checkpoint)>,
    /// A value network that reads pixels (`--model` naming a CNN file), with its path.
    pub pixels: Option<(&'a str, &'a CnnFile)>,
    /// The fail-state network (`--fnet`), with the path it came from.
    pub fnet: Option<(&'a str, &'a Checkpoint)>,
}

/// `agent` pruning with `pruner` (and whether everywhere) by its own `with_pruner`, if any.
fn pruned<A>(agent: A, pruner: Option<(Pruner, bool)>, with: fn(A, Pruner, bool) -> A) -> A {
    match pruner {
        Some((p, everywhere)) => with(agent, p, everywhere),
        None => agent,
    }
}

/// A factory of copies of `agent`.
fn boxed<A: Agent + Clone + Sync + 'static>(agent: A) -> AgentFactory {
    Box::new(move || Box::new(agent.clone()))
}

impl AgentConfig {
    fn bad(&self, reason: impl Into<String>) -> SpecError {
        SpecError::BadOption {
            agent: self.name().to_string(),
            reason: reason.into(),
        }
    }

    /// Refuses a frame budget below `cheapest`, the least complete decision of the agent built
    /// (every root action's one-step value), naming that minimum.
    /// A multiple of greedy's work is first made frames for `game` and a leaf costing `leaf`.
    fn affords(
        &self,
        budget: Budget,
        game: &Game,
        leaf: u64,
        cheapest: u64,
    ) -> Result<(), SpecError> {
        match budget.in_frames(game.n_actions(), leaf) {
            Budget::Frames(n) if n < cheapest => Err(self.bad(format!(
                "budget={budget} is below its cheapest decision on this game, {cheapest}frames \
                 (every root action's one-step value, network evaluations charged at their cost \
                 in frames)"
            ))),
            _ => Ok(()),
        }
    }

    /// The checkpoint `kind` with `outputs` outputs that this agent needs, checked against the game.
    fn net(
        &self,
        game: &Game,
        inputs: &AgentInputs<'_>,
        kind: CheckpointKind,
        outputs: usize,
    ) -> Result<ValueNet, SpecError> {
        let (path, c) = inputs
            .model
            .ok_or_else(|| SpecError::NeedsModel(self.name().to_string()))?;
        c.check_fits(path, game, kind, outputs)
            .map_err(|e| SpecError::Checkpoint(e.to_string()))?;
        Ok(ValueNet::from_checkpoint(c))
    }

    /// The pixel value net of `--model`, if it names one, checked against the game.
    fn pixel_net(
        &self,
        game: &Game,
        inputs: &AgentInputs<'_>,
    ) -> Result<Option<PixelNet>, SpecError> {
        let Some((path, f)) = inputs.pixels else {
            return Ok(None);
        };
        PixelNet::from_file(path, f.net.clone(), f.meta.clone(), game)
            .map(Some)
            .map_err(|e| SpecError::Checkpoint(e.to_string()))
    }

    /// The leaf of a search agent: zero without a network, else the DVN of `--model`: the
    /// pixel net the factory already read from it (`pixels`), or a net of features.
    fn leaf(
        &self,
        game: &Game,
        inputs: &AgentInputs<'_>,
        pixels: Option<&PixelNet>,
    ) -> Result<Leaf, SpecError> {
        if !self.uses_net() {
            return Ok(Leaf::Zero);
        }
        if let Some(v) = pixels {
            return Ok(Leaf::Custom(Box::new(v.clone())));
        }
        let v = self.net(game, inputs, CheckpointKind::Dvn, 1)?;
        Ok(Leaf::Dvn(Box::new(v)))
    }

    /// The pruner of `prune=true` or `prune=root` (which need `--fnet`) and whether it prunes
    /// everywhere (`true`) or at the root only, or `None`. Its threshold is the checkpoint's
    /// unless `fthreshold` says otherwise.
    fn pruner(
        &self,
        p: &PruneConfig,
        game: &Game,
        inputs: &AgentInputs<'_>,
    ) -> Result<Option<(Pruner, bool)>, SpecError> {
        let everywhere = match p.prune {
            Prune::Off => return Ok(None),
            Prune::Everywhere => true,
            Prune::Root => false,
        };
        let (path, c) = inputs
            .fnet
            .ok_or_else(|| self.bad("prune=true needs a fail-state network: give --fnet PATH"))?;
        c.check_fits(path, game, CheckpointKind::Fnet, 1)
            .map_err(|e| SpecError::Checkpoint(e.to_string()))?;
        let threshold: f32 = match p.fthreshold {
            Some(t) => t,
            None => c
                .extra
                .get("threshold")
                .and_then(|t| t.parse().ok())
                .ok_or_else(|| {
                    SpecError::Checkpoint(format!(
                        "{path}: no threshold in the fail-state checkpoint"
                    ))
                })?,
        };
        Ok(Some((
            Pruner::new(ValueNet::from_checkpoint(c), threshold),
            everywhere,
        )))
    }

    /// A factory for this agent, after checking its settings and inputs. An agent with a value
    /// network and no `gamma` of its own discounts as the network was trained (the general
    /// recipe records its discount): a leaf value is only meaningful under its own discount.
    pub fn factory(
        &self,
        game: &Game,
        inputs: &AgentInputs<'_>,
    ) -> Result<AgentFactory, SpecError> {
        self.validate()?;
        let pixels = match self {
            AgentConfig::Dqn(_) if inputs.pixels.is_some() => {
                return Err(self.bad("reads a Q network; --model names a pixel value net"))
            }
            _ if self.uses_net() => self.pixel_net(game, inputs)?,
            _ => None,
        };
        let model_gamma = match self {
            AgentConfig::Dqn(_) => None,
            _ if pixels.is_some() => pixels.as_ref().and_then(|p| p.gamma_for(game)),
            _ if self.uses_net() => inputs.model.and_then(|(_, c)| c.gamma_for(game)),
            _ => None,
        };
        let gamma = |given: Option<f32>| Some(resolved_gamma(given, model_gamma));
        Ok(match self {
            AgentConfig::Random => boxed(RandomAgent::default()),
            AgentConfig::Oracle => boxed(OracleAgent::default()),
            AgentConfig::Clairvoyant => boxed(ClairvoyantAgent::default()),
            AgentConfig::Slack(d) => boxed(SlackAgent::new(d.ties)),
            AgentConfig::Greedy(g) => {
                let gamma = resolved_gamma(g.gamma, model_gamma);
                match pixels {
                    Some(v) => boxed(GreedyAgent::new(v, gamma, g.ties)),
                    None => {
                        let v = self.net(game, inputs, CheckpointKind::Dvn, 1)?;
                        boxed(GreedyAgent::new(v, gamma, g.ties))
                    }
                }
            }
            AgentConfig::Dqn(d) => {
                let q = self.net(game, inputs, CheckpointKind::Dqn, game.n_actions())?;
                boxed(DqnAgent::new(q, d.ties))
            }
            AgentConfig::Rollout(r) | AgentConfig::RolloutDvn(r) => {
                if r.explore.is_some() {
                    return Err(
                        self.bad("`explore` applies to train dvn --search rollout-dvn only")
                    );
                }
                let search = RolloutConfig {
                    gamma: gamma(r.search.gamma),
                    ..r.search.clone()
                };
                let leaf = self.leaf(game, inputs, pixels.as_ref())?;
                let leaf_cost = leaf.cost();
                let agent = RolloutAgent::new(search, leaf);
                let pruner = self.pruner(&r.prune, game, inputs)?;
                let agent = pruned(agent, pruner, RolloutAgent::with_pruner);
                self.affords(r.search.budget, game, leaf_cost, agent.cheapest(game))?;
                boxed(agent)
            }
            AgentConfig::Mcts(m) | AgentConfig::MctsDvn(m) => {
                if m.explore.is_some() {
                    return Err(self.bad("`explore` applies to train dvn --search mcts-dvn only"));
                }
                let search = MctsConfig {
                    gamma: gamma(m.search.gamma),
                    ..m.search.clone()
                };
                let leaf = self.leaf(game, inputs, pixels.as_ref())?;
                let leaf_cost = leaf.cost();
                let mut agent = MctsAgent::new(search, leaf);
                if let AgentConfig::Mcts(m) = self {
                    if m.leaf != Some(PlainLeaf::Zero) {
                        agent = agent.with_playout_leaf(m.horizon.unwrap_or(DEFAULT_HORIZON));
                    }
                }
                let pruner = self.pruner(&m.prune, game, inputs)?;
                let agent = pruned(agent, pruner, MctsAgent::with_pruner);
                self.affords(m.search.budget, game, leaf_cost, agent.cheapest(game))?;
                boxed(agent)
            }
            AgentConfig::Gumbel(g) | AgentConfig::GumbelDvn(g) => {
                let search = GumbelConfig {
                    gamma: gamma(g.gamma),
                    ..g.clone()
                };
                let leaf = self.leaf(game, inputs, pixels.as_ref())?;
                let leaf_cost = leaf.cost();
                let agent = GumbelAgent::new(search, leaf);
                self.affords(g.budget, game, leaf_cost, agent.cheapest(game))?;
                boxed(agent)
            }
        })
    }

    /// The acting policy of a DVN trainer for this config: `greedy` (thesis algorithm 7),
    /// `rollout-dvn` or `mcts-dvn` (algorithms 8 and 9 while training), whose DVN leaf follows
    /// the online net being trained on `env` with `cfg`'s hidden widths.
    pub fn actor(&self, env: &EnvConfig, cfg: &DvnConfig) -> Result<Box<dyn Actor>, SpecError> {
        self.validate()?;
        let game = Game::new(env.clone())?;
        let leaf = || {
            let shape = MlpShape {
                input: game.obs_len(),
                hidden: cfg.hidden.clone(),
                output: 1,
                out: Output::Linear,
            };
            let net = ValueNet::with_features(Mlp::new(shape, 0), &game, Features::Obs, 1);
            let cost = net.cost();
            (Leaf::Dvn(Box::new(net)), cost)
        };
        let no_pruning = |p: &PruneConfig| {
            if p.prune == Prune::Off {
                Ok(())
            } else {
                Err(self.bad("train dvn --search does not prune"))
            }
        };
        match self {
            AgentConfig::Greedy(g) => {
                if *g != Default::default() {
                    return Err(self.bad("takes no options here (train dvn --search greedy)"));
                }
                Ok(Box::new(GreedyActor::new(cfg.gamma)))
            }
            AgentConfig::RolloutDvn(r) => {
                no_pruning(&r.prune)?;
                let (leaf, leaf_cost) = leaf();
                let agent = RolloutAgent::new(r.search.clone(), leaf);
                self.affords(r.search.budget, &game, leaf_cost, agent.cheapest(&game))?;
                match r.explore.unwrap_or_default() {
                    Explore::Epsilon => Ok(Box::new(SearchActor::new(agent, &game, cfg.seed))),
                    Explore::Thesis => {
                        Ok(Box::new(ThesisRolloutActor::new(agent, &game, cfg.seed)))
                    }
                }
            }
            AgentConfig::MctsDvn(MctsAgentConfig {
                search,
                prune,
                explore,
                ..
            }) => {
                no_pruning(prune)?;
                let (leaf, leaf_cost) = leaf();
                let agent = MctsAgent::new(search.clone(), leaf);
                self.affords(search.budget, &game, leaf_cost, agent.cheapest(&game))?;
                match explore.unwrap_or_default() {
                    Explore::Epsilon => Ok(Box::new(SearchActor::new(agent, &game, cfg.seed))),
                    Explore::Thesis => Ok(Box::new(ThesisMctsActor::new(agent, &game, cfg.seed))),
                }
            }
            _ => Err(self.bad("train dvn --search takes greedy, rollout-dvn or mcts-dvn")),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::GumbelFinal;

    #[test]
    fn parses_names_and_options() {
        let s = AgentConfig::parse("rollout:horizon=30,budget=10ms").unwrap();
        assert_eq!(s.name(), "rollout");
        let AgentConfig::Rollout(r) = &s else {
            panic!("{s:?}")
        };
        assert_eq!(r.search.horizon, 30);
        assert_eq!(s.to_string(), "rollout:horizon=30");
        assert_eq!(AgentConfig::parse("oracle").unwrap(), AgentConfig::Oracle);
    }

    /// RR and Gumbel sample the wind by default, MCTS takes the expected wind: only the other
    /// choice is written, and it reads back.
    #[test]
    fn chance_defaults_per_search_and_round_trips() {
        use crate::search::Chance;
        for (text, default) in [
            ("rollout", Chance::Sampled),
            ("mcts", Chance::Expected),
            ("gumbel", Chance::Sampled),
        ] {
            let chance = |c: &AgentConfig| match c {
                AgentConfig::Rollout(r) => r.search.chance,
                AgentConfig::Mcts(m) => m.search.chance,
                AgentConfig::Gumbel(g) => g.chance,
                other => panic!("{other:?}"),
            };
            assert_eq!(chance(&AgentConfig::parse(text).unwrap()), default);
            let other = match default {
                Chance::Sampled => "expected",
                Chance::Expected => "sampled",
            };
            let written = format!("{text}:chance={other}");
            let c = AgentConfig::parse(&written).unwrap();
            assert_ne!(chance(&c), default);
            assert_eq!(c.to_string(), written);
            let named = format!(
                "{text}:chance={}",
                if other == "sampled" {
                    "expected"
                } else {
                    "sampled"
                }
            );
            assert_eq!(AgentConfig::parse(&named).unwrap().to_string(), text);
        }
    }

    /// Why `text` is refused, parsed and built for `small` without networks ("" if it is not).
    fn err(text: &str) -> String {
        let game = pong_env::Game::new(pong_env::EnvConfig::small()).unwrap();
        AgentConfig::parse(text)
            .and_then(|s| s.factory(&game, &AgentInputs::default()).map(|_| ()))
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    }

    #[test]
    fn prune_takes_true_false_or_root() {
        assert!(err("rollout:prune=maybe").contains("true, false or root"));
        assert!(err("rollout:prune=root,fthreshold=2").contains("[0, 1]"));
        assert!(err("rollout:prune=root").contains("--fnet"));
        assert!(err("mcts:prune=true").contains("--fnet"));
        assert_eq!(err("rollout:prune=false"), "");
    }

    #[test]
    fn rejects_bad_strings() {
        assert!(matches!(
            AgentConfig::parse("alphazero"),
            Err(SpecError::UnknownAgent(_))
        ));
        assert!(matches!(
            AgentConfig::parse("rollout:cost=5\n0us"),
            Err(SpecError::Malformed(m)) if !m.contains('\n')
        ));
        for bad in [
            "rollout:depth=3",
            "rollout:horizon",
            "rollout:horizon=1,horizon=2",
            "rollout:horizon=0",
            "rollout:c=2",
            "mcts:c=-1",
            "greedy:gamma=1.5",
            "oracle:ties=first",
            "rollout:chance=random",
            "greedy:chance=sampled",
        ] {
            assert!(
                matches!(AgentConfig::parse(bad), Err(SpecError::BadOption { .. })),
                "{bad}"
            );
        }
    }

    #[test]
    fn gumbel_options_are_checked() {
        assert_eq!(
            err("gumbel:budget=60iters,k=2,gumbel_scale=0.5,final=score"),
            ""
        );
        assert!(err("gumbel:k=0").contains("k must be at least 1"));
        assert!(err("gumbel:gumbel_scale=-1").contains("non-negative"));
        assert!(err("gumbel:final=visits").contains("q or score"));
        assert!(err("gumbel:c=2").contains("does not take `c`"));
        assert!(err("gumbel-dvn:budget=60iters").contains("--model"));
        let AgentConfig::Gumbel(c) = AgentConfig::parse("gumbel:budget=500frames,k=4").unwrap()
        else {
            panic!("not gumbel")
        };
        assert_eq!((c.k, c.budget, c.horizon), (4, Budget::Frames(500), 20));
        assert_eq!(c.final_move, GumbelFinal::Q);
    }

    #[test]
    fn explore_is_for_training_mcts_dvn_only() {
        let game = pong_env::Game::new(pong_env::EnvConfig::small()).unwrap();
        let spec = AgentConfig::parse("mcts:explore=thesis").unwrap();
        let e = spec.factory(&game, &AgentInputs::default()).err().unwrap();
        assert!(
            e.to_string().contains("train dvn --search mcts-dvn only"),
            "{e}"
        );
        let env = pong_env::EnvConfig::small();
        let cfg = DvnConfig::small();
        assert!(AgentConfig::parse("mcts-dvn:explore=thesis,budget=60iters")
            .unwrap()
            .actor(&env, &cfg)
            .is_ok());
        assert!(AgentConfig::parse("rollout:horizon=5")
            .unwrap()
            .actor(&env, &cfg)
            .is_err());
        assert!(AgentConfig::parse("rollout-dvn:explore=thesis")
            .unwrap()
            .actor(&env, &cfg)
            .is_ok());
        assert!(err("rollout-dvn:explore=thesis").contains("train dvn --search rollout-dvn"));
        assert!(AgentConfig::parse("gumbel-dvn:explore=thesis").is_err());
    }
}
