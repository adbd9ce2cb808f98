//! The top layer: AGENT strings (docs/algorithms.md §5, `NAME[:key=value,…]`) parsed into an [`AgentSpec`],
//! validated before anything is built, and turned into agents ([`AgentSpec::factory`]) or into
//! the acting policy of a DVN trainer ([`AgentSpec::actor`]).

#![deny(clippy::unwrap_used, clippy::expect_used)]

use crate::learn::{Actor, DvnConfig, GreedyActor, SearchActor, ThesisMctsActor};
use crate::nn::{Mlp, MlpShape, Output};
use crate::policy::{Agent, DqnAgent, GreedyAgent, OracleAgent, RandomAgent, Ties};
use crate::search::{Budget, Leaf, MctsAgent, MctsConfig, Pruner, RolloutAgent, RolloutConfig};
use crate::search::{FinalMove, GumbelAgent, GumbelConfig, GumbelFinal, SimCost};
use crate::value::{Checkpoint, CheckpointKind, Features, ValueNet};
use pong_env::{EnvConfig, Game};
use std::collections::BTreeMap;
use std::fmt;

/// Every agent name of docs/algorithms.md §5.
pub const AGENT_NAMES: [&str; 10] = [
    "random",
    "oracle",
    "greedy",
    "dqn",
    "rollout",
    "rollout-dvn",
    "mcts",
    "mcts-dvn",
    "gumbel",
    "gumbel-dvn",
];

/// Every key of docs/algorithms.md §5, `fthreshold` (the fail-state threshold, overriding the
/// checkpoint's), `crn` (common random numbers across root actions in RR), and the Gumbel
/// root's `k` and `gumbel_scale`; `explore` (`train dvn --search mcts-dvn:…` only) chooses how
/// its exploration moves are made.
pub const AGENT_KEYS: [&str; 15] = [
    "horizon",
    "budget",
    "cost",
    "c",
    "gamma",
    "reuse",
    "prune",
    "ties",
    "final",
    "norm",
    "fthreshold",
    "crn",
    "k",
    "gumbel_scale",
    "explore",
];

/// A parsed AGENT string.
#[derive(Clone, Debug, PartialEq)]
pub struct AgentSpec {
    /// The agent's name, one of [`AGENT_NAMES`].
    pub name: String,
    /// Its `key=value` options, each key one of [`AGENT_KEYS`].
    pub options: BTreeMap<String, String>,
}

/// Why an AGENT string was rejected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SpecError {
    /// Not an AGENT string at all.
    #[error("agent: {0}")]
    Malformed(String),
    /// Not a name of docs/algorithms.md §5.
    #[error("unknown agent `{0}` (expected one of: random, oracle, greedy, dqn, rollout, rollout-dvn, mcts, mcts-dvn, gumbel, gumbel-dvn)")]
    UnknownAgent(String),
    /// Not a key of docs/algorithms.md §5, or malformed.
    #[error("agent `{agent}`: {reason}")]
    BadOption {
        /// The agent's name.
        agent: String,
        /// What is wrong.
        reason: String,
    },
    /// An agent this build does not provide yet.
    #[error("agent `{0}` is not available in this version of pongsearch yet")]
    NotAvailable(String),
    /// The agent needs a network checkpoint (`--model`).
    #[error("agent `{0}` needs a trained network: give --model PATH")]
    NeedsModel(String),
    /// The checkpoint does not fit the agent or the env.
    #[error("{0}")]
    Checkpoint(String),
    /// The env config is invalid.
    #[error(transparent)]
    Env(#[from] pong_env::ConfigError),
}

impl AgentSpec {
    /// Parses `NAME[:key=value,…]`.
    pub fn parse(text: &str) -> Result<Self, SpecError> {
        if let Some(c) = text.chars().find(|c| c.is_control()) {
            return Err(SpecError::Malformed(format!(
                "control character {} in `{}`",
                c.escape_unicode(),
                pong_env::fold_line(text)
            )));
        }
        let (name, rest) = match text.split_once(':') {
            Some((n, r)) => (n.trim(), Some(r)),
            None => (text.trim(), None),
        };
        if !AGENT_NAMES.contains(&name) {
            return Err(SpecError::UnknownAgent(name.to_string()));
        }
        let mut options = BTreeMap::new();
        for item in rest.into_iter().flat_map(|r| r.split(',')) {
            let bad = |reason: String| SpecError::BadOption {
                agent: name.to_string(),
                reason,
            };
            let (k, v) = item
                .split_once('=')
                .ok_or_else(|| bad(format!("option `{item}` is not key=value")))?;
            let (k, v) = (k.trim(), v.trim());
            if !AGENT_KEYS.contains(&k) {
                return Err(bad(format!(
                    "unknown option `{k}` (expected one of: {})",
                    AGENT_KEYS.join(", ")
                )));
            }
            if options.insert(k.to_string(), v.to_string()).is_some() {
                return Err(bad(format!("option `{k}` given twice")));
            }
        }
        Ok(AgentSpec {
            name: name.to_string(),
            options,
        })
    }
}

impl fmt::Display for AgentSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.name)?;
        for (i, (k, v)) in self.options.iter().enumerate() {
            write!(f, "{}{k}={v}", if i == 0 { ':' } else { ',' })?;
        }
        Ok(())
    }
}

/// Makes fresh agents of one spec (one per worker thread).
pub type AgentFactory = Box<dyn Fn() -> Box<dyn Agent> + Sync>;

/// What an agent may be built from besides its spec.
#[derive(Clone, Copy, Default)]
pub struct AgentInputs<'a> {
    /// The value or Q network (`--model`), with the path it came from.
    pub model: Option<(&'a str, &'a Checkpoint)>,
    /// The fail-state network (`--fnet`), with the path it came from.
    pub fnet: Option<(&'a str, &'a Checkpoint)>,
}

impl AgentSpec {
    fn take<T: std::str::FromStr>(&self, key: &str, default: T) -> Result<T, SpecError> {
        match self.options.get(key) {
            None => Ok(default),
            Some(v) => v.parse().map_err(|_| SpecError::BadOption {
                agent: self.name.clone(),
                reason: format!("`{key}={v}` is not a valid value"),
            }),
        }
    }

    fn allow_only(&self, keys: &[&str]) -> Result<(), SpecError> {
        match self.options.keys().find(|k| !keys.contains(&k.as_str())) {
            Some(k) => Err(SpecError::BadOption {
                agent: self.name.clone(),
                reason: if keys.is_empty() {
                    format!("takes no options, got `{k}`")
                } else {
                    format!("does not take `{k}` (it takes: {})", keys.join(", "))
                },
            }),
            None => Ok(()),
        }
    }

    fn ties(&self) -> Result<Ties, SpecError> {
        match self.options.get("ties").map(String::as_str) {
            None | Some("random") => Ok(Ties::Random),
            Some("first") => Ok(Ties::First),
            Some(v) => Err(SpecError::BadOption {
                agent: self.name.clone(),
                reason: format!("`ties={v}`: expected random or first"),
            }),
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
            .ok_or_else(|| SpecError::NeedsModel(self.name.clone()))?;
        c.check_fits(path, game, kind, outputs)
            .map_err(|e| SpecError::Checkpoint(e.to_string()))?;
        Ok(ValueNet::from_checkpoint(c))
    }

    /// The pruner of `prune=true` or `prune=root` (which need `--fnet`) and whether it prunes
    /// everywhere (`true`) or at the root only, or `None`. Its threshold is the checkpoint's
    /// unless `fthreshold` says otherwise.
    fn pruner(
        &self,
        game: &Game,
        inputs: &AgentInputs<'_>,
    ) -> Result<Option<(Pruner, bool)>, SpecError> {
        let everywhere = match self.options.get("prune").map(String::as_str) {
            None | Some("false") => return Ok(None),
            Some("true") => true,
            Some("root") => false,
            Some(v) => {
                return Err(SpecError::BadOption {
                    agent: self.name.clone(),
                    reason: format!("`prune={v}`: prune is true, false or root"),
                })
            }
        };
        let (path, c) = inputs.fnet.ok_or_else(|| SpecError::BadOption {
            agent: self.name.clone(),
            reason: "prune=true needs a fail-state network: give --fnet PATH".into(),
        })?;
        c.check_fits(path, game, CheckpointKind::Fnet, 1)
            .map_err(|e| SpecError::Checkpoint(e.to_string()))?;
        let threshold: f32 = match self.options.get("fthreshold") {
            Some(t) => t
                .parse()
                .ok()
                .filter(|t: &f32| (0.0..=1.0).contains(t))
                .ok_or_else(|| SpecError::BadOption {
                    agent: self.name.clone(),
                    reason: format!("`fthreshold={t}`: expected a number in [0, 1]"),
                })?,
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

    /// This spec with `gamma` set to the discount its value network was trained with, when the
    /// network records one (the general recipe's discount per time unit) and the spec does not
    /// give `gamma` itself: a leaf value is only meaningful under its own discount.
    fn with_model_gamma(&self, game: &Game, inputs: &AgentInputs<'_>) -> AgentSpec {
        let uses_value_net = matches!(
            self.name.as_str(),
            "greedy" | "rollout-dvn" | "mcts-dvn" | "gumbel-dvn"
        );
        let model_gamma = inputs.model.and_then(|(_, c)| c.gamma_for(game));
        match model_gamma {
            Some(g) if uses_value_net && !self.options.contains_key("gamma") => {
                let mut spec = self.clone();
                spec.options.insert("gamma".into(), g.to_string());
                spec
            }
            _ => self.clone(),
        }
    }

    /// A factory for this agent, after checking its options and inputs.
    pub fn factory(
        &self,
        game: &Game,
        inputs: &AgentInputs<'_>,
    ) -> Result<AgentFactory, SpecError> {
        self.with_model_gamma(game, inputs).build(game, inputs)
    }

    fn build(&self, game: &Game, inputs: &AgentInputs<'_>) -> Result<AgentFactory, SpecError> {
        match self.name.as_str() {
            "random" => {
                self.allow_only(&[])?;
                Ok(Box::new(|| Box::new(RandomAgent::default())))
            }
            "oracle" => {
                self.allow_only(&[])?;
                Ok(Box::new(|| Box::new(OracleAgent::default())))
            }
            "greedy" => {
                self.allow_only(&["gamma", "ties"])?;
                let gamma = self.gamma()?;
                let v = self.net(game, inputs, CheckpointKind::Dvn, 1)?;
                let agent = GreedyAgent::new(v, gamma, self.ties()?);
                Ok(Box::new(move || Box::new(agent.clone())))
            }
            "dqn" => {
                self.allow_only(&["ties"])?;
                let q = self.net(game, inputs, CheckpointKind::Dqn, game.n_actions())?;
                let agent = DqnAgent::new(q, self.ties()?);
                Ok(Box::new(move || Box::new(agent.clone())))
            }
            "rollout" | "rollout-dvn" => {
                self.allow_only(&[
                    "horizon",
                    "budget",
                    "cost",
                    "gamma",
                    "ties",
                    "prune",
                    "fthreshold",
                    "crn",
                ])?;
                let leaf = if self.name == "rollout" {
                    Leaf::Zero
                } else {
                    Leaf::Dvn(Box::new(self.net(game, inputs, CheckpointKind::Dvn, 1)?))
                };
                let cfg = self.rollout_config()?;
                let mut agent = RolloutAgent::new(cfg, leaf);
                if let Some((p, everywhere)) = self.pruner(game, inputs)? {
                    agent = agent.with_pruner(p, everywhere);
                }
                Ok(Box::new(move || Box::new(agent.clone())))
            }
            "mcts" | "mcts-dvn" => {
                self.allow_only(&[
                    "budget",
                    "cost",
                    "c",
                    "gamma",
                    "reuse",
                    "ties",
                    "final",
                    "norm",
                    "prune",
                    "fthreshold",
                ])?;
                let leaf = if self.name == "mcts" {
                    Leaf::Zero
                } else {
                    Leaf::Dvn(Box::new(self.net(game, inputs, CheckpointKind::Dvn, 1)?))
                };
                let cfg = self.mcts_config()?;
                let mut agent = MctsAgent::new(cfg, leaf);
                if let Some((p, everywhere)) = self.pruner(game, inputs)? {
                    agent = agent.with_pruner(p, everywhere);
                }
                Ok(Box::new(move || Box::new(agent.clone())))
            }
            "gumbel" | "gumbel-dvn" => {
                self.allow_only(&[
                    "budget",
                    "k",
                    "gumbel_scale",
                    "horizon",
                    "cost",
                    "gamma",
                    "final",
                ])?;
                let leaf = if self.name == "gumbel" {
                    Leaf::Zero
                } else {
                    Leaf::Dvn(Box::new(self.net(game, inputs, CheckpointKind::Dvn, 1)?))
                };
                let agent = GumbelAgent::new(self.gumbel_config()?, leaf);
                Ok(Box::new(move || Box::new(agent.clone())))
            }
            other => Err(SpecError::NotAvailable(other.to_string())),
        }
    }

    /// The acting policy of a DVN trainer for this spec: `greedy` (thesis algorithm 7),
    /// `rollout-dvn` or `mcts-dvn` (algorithms 8 and 9 while training), whose DVN leaf follows
    /// the online net being trained on `env` with `cfg`'s hidden widths.
    pub fn actor(&self, env: &EnvConfig, cfg: &DvnConfig) -> Result<Box<dyn Actor>, SpecError> {
        let game = Game::new(env.clone())?;
        let leaf = || {
            let shape = MlpShape {
                input: game.obs_len(),
                hidden: cfg.hidden.clone(),
                output: 1,
                out: Output::Linear,
            };
            let net = ValueNet::with_features(Mlp::new(shape, 0), &game, Features::Obs, 1);
            Leaf::Dvn(Box::new(net))
        };
        match self.name.as_str() {
            "greedy" => {
                self.allow_only(&[])?;
                Ok(Box::new(GreedyActor::new(cfg.gamma)))
            }
            _ if self.name != "mcts-dvn" && self.options.contains_key("explore") => {
                Err(SpecError::BadOption {
                    agent: self.name.clone(),
                    reason: "`explore` applies to train dvn --search mcts-dvn only".into(),
                })
            }
            "rollout-dvn" => {
                let agent = RolloutAgent::new(self.rollout_config()?, leaf());
                Ok(Box::new(SearchActor::new(agent, &game, cfg.seed)))
            }
            "mcts-dvn" => {
                let agent = MctsAgent::new(self.mcts_config()?, leaf());
                match self.options.get("explore").map(String::as_str) {
                    None | Some("epsilon") => {
                        Ok(Box::new(SearchActor::new(agent, &game, cfg.seed)))
                    }
                    Some("thesis") => Ok(Box::new(ThesisMctsActor::new(agent, &game, cfg.seed))),
                    Some(v) => Err(SpecError::BadOption {
                        agent: self.name.clone(),
                        reason: format!("`explore={v}`: expected epsilon (uniformly random exploration moves) or thesis (exploration moves by MCTS with c = 100 and visit counts, the others by Q)"),
                    }),
                }
            }
            other => Err(SpecError::BadOption {
                agent: other.to_string(),
                reason: "train dvn --search takes greedy, rollout-dvn or mcts-dvn".into(),
            }),
        }
    }

    fn budget(&self) -> Result<Budget, SpecError> {
        Budget::parse(
            self.options
                .get("budget")
                .map(String::as_str)
                .unwrap_or("10ms"),
        )
        .map_err(|e| SpecError::BadOption {
            agent: self.name.clone(),
            reason: e.to_string(),
        })
    }

    fn cost(&self) -> Result<SimCost, SpecError> {
        let zero = |v: &str| {
            let num = v.trim_end_matches(|c: char| c.is_ascii_alphabetic() || c == 'µ');
            num.parse::<f64>().is_ok_and(|x| x == 0.0)
        };
        match self.options.get("cost") {
            None => Ok(SimCost::default()),
            Some(v) if zero(v) => Ok(SimCost::default()),
            Some(v) => match Budget::parse(v) {
                Ok(Budget::Time(d)) => Ok(SimCost::new(d)),
                _ => Err(SpecError::BadOption {
                    agent: self.name.clone(),
                    reason: format!("`cost={v}`: expected a time per simulated frame, e.g. 50us"),
                }),
            },
        }
    }

    /// The settings of a `rollout` / `rollout-dvn` spec (defaults: horizon 20, budget 10ms,
    /// gamma 0.95, no cost, random ties).
    pub fn rollout_config(&self) -> Result<RolloutConfig, SpecError> {
        Ok(RolloutConfig {
            horizon: self.horizon()?,
            budget: self.budget()?,
            gamma: self.gamma()?,
            cost: self.cost()?,
            ties: self.ties()?,
            crn: self.take("crn", false)?,
        })
    }

    /// The settings of an `mcts` / `mcts-dvn` spec (defaults: budget 10ms, c = √2, gamma 0.95,
    /// no reuse, no normalisation, final move by visits).
    pub fn mcts_config(&self) -> Result<MctsConfig, SpecError> {
        let c: f32 = self.take("c", std::f32::consts::SQRT_2)?;
        if !(c >= 0.0 && c.is_finite()) {
            return Err(SpecError::BadOption {
                agent: self.name.clone(),
                reason: "c must be a non-negative number".into(),
            });
        }
        let final_move = match self.options.get("final").map(String::as_str) {
            None | Some("visits") => FinalMove::Visits,
            Some("q") => FinalMove::Q,
            Some(v) => {
                return Err(SpecError::BadOption {
                    agent: self.name.clone(),
                    reason: format!("`final={v}`: expected visits or q"),
                })
            }
        };
        Ok(MctsConfig {
            budget: self.budget()?,
            c,
            gamma: self.gamma()?,
            reuse: self.take("reuse", false)?,
            norm: self.take("norm", false)?,
            final_move,
            cost: self.cost()?,
            ties: self.ties()?,
        })
    }

    /// The settings of a `gumbel` / `gumbel-dvn` spec (defaults: budget 10ms, every action
    /// considered, Gumbel scale 1, horizon 20, gamma 0.95, no cost, the move by Q).
    pub fn gumbel_config(&self) -> Result<GumbelConfig, SpecError> {
        let bad = |reason: String| SpecError::BadOption {
            agent: self.name.clone(),
            reason,
        };
        let k: usize = self.take("k", pong_env::MAX_ACTIONS)?;
        if k == 0 {
            return Err(bad("k must be at least 1".into()));
        }
        let gumbel_scale: f32 = self.take("gumbel_scale", 1.0)?;
        if !(gumbel_scale >= 0.0 && gumbel_scale.is_finite()) {
            return Err(bad("gumbel_scale must be a non-negative number".into()));
        }
        let final_move = match self.options.get("final").map(String::as_str) {
            None | Some("q") => GumbelFinal::Q,
            Some("score") => GumbelFinal::Score,
            Some(v) => return Err(bad(format!("`final={v}`: expected q or score"))),
        };
        Ok(GumbelConfig {
            budget: self.budget()?,
            k,
            gumbel_scale,
            horizon: self.horizon()?,
            gamma: self.gamma()?,
            cost: self.cost()?,
            final_move,
        })
    }

    /// `horizon=D` of a playout (default 20, at least 1).
    fn horizon(&self) -> Result<u32, SpecError> {
        let horizon: u32 = self.take("horizon", 20)?;
        if horizon == 0 {
            return Err(SpecError::BadOption {
                agent: self.name.clone(),
                reason: "horizon must be at least 1".into(),
            });
        }
        Ok(horizon)
    }

    fn gamma(&self) -> Result<f32, SpecError> {
        let g: f32 = self.take("gamma", 0.95)?;
        if !(0.0..=1.0).contains(&g) {
            return Err(SpecError::BadOption {
                agent: self.name.clone(),
                reason: "gamma must be in [0, 1]".into(),
            });
        }
        Ok(g)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_names_and_options() {
        let s = AgentSpec::parse("rollout:horizon=20,budget=10ms").unwrap();
        assert_eq!(s.name, "rollout");
        assert_eq!(s.options["horizon"], "20");
        assert_eq!(s.to_string(), "rollout:budget=10ms,horizon=20");
        assert_eq!(AgentSpec::parse("oracle").unwrap().options.len(), 0);
    }

    #[test]
    fn prune_takes_true_false_or_root() {
        let game = pong_env::Game::new(pong_env::EnvConfig::small()).unwrap();
        let err = |text: &str| {
            AgentSpec::parse(text)
                .unwrap()
                .factory(&game, &AgentInputs::default())
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default()
        };
        assert!(err("rollout:prune=maybe").contains("true, false or root"));
        assert!(err("rollout:prune=root,fthreshold=2").contains("--fnet"));
        assert!(err("rollout:prune=root").contains("--fnet"));
        assert!(err("mcts:prune=true").contains("--fnet"));
        assert_eq!(err("rollout:prune=false"), "");
    }

    #[test]
    fn rejects_bad_strings() {
        assert!(matches!(
            AgentSpec::parse("alphazero"),
            Err(SpecError::UnknownAgent(_))
        ));
        assert!(matches!(
            AgentSpec::parse("rollout:cost=5\n0us"),
            Err(SpecError::Malformed(m)) if !m.contains('\n')
        ));
        for bad in [
            "rollout:depth=3",
            "rollout:horizon",
            "rollout:horizon=1,horizon=2",
        ] {
            assert!(
                matches!(AgentSpec::parse(bad), Err(SpecError::BadOption { .. })),
                "{bad}"
            );
        }
    }

    #[test]
    fn gumbel_options_are_checked() {
        let game = pong_env::Game::new(pong_env::EnvConfig::small()).unwrap();
        let err = |text: &str| {
            AgentSpec::parse(text)
                .and_then(|s| s.factory(&game, &AgentInputs::default()).map(|_| ()))
                .err()
                .map(|e| e.to_string())
                .unwrap_or_default()
        };
        assert_eq!(
            err("gumbel:budget=60iters,k=2,gumbel_scale=0.5,final=score"),
            ""
        );
        assert!(err("gumbel:k=0").contains("k must be at least 1"));
        assert!(err("gumbel:gumbel_scale=-1").contains("non-negative"));
        assert!(err("gumbel:final=visits").contains("q or score"));
        assert!(err("gumbel:c=2").contains("does not take `c`"));
        assert!(err("gumbel-dvn:budget=60iters").contains("--model"));
        let c = AgentSpec::parse("gumbel:budget=500frames,k=4")
            .unwrap()
            .gumbel_config()
            .unwrap();
        assert_eq!((c.k, c.budget, c.horizon), (4, Budget::Frames(500), 20));
        assert_eq!(c.final_move, GumbelFinal::Q);
    }
}
