//! The top layer: agents as typed, serialisable configs ([`AgentConfig`], one variant per agent
//! of docs/algorithms.md §5), read from and written as AGENT strings (`NAME[:key=value,…]`,
//! [`AgentConfig::parse`] and `Display`, which read back to the same config), validated before
//! anything is built, and turned into agents ([`AgentConfig::factory`]) or into the acting
//! policy of a DVN trainer ([`AgentConfig::actor`]).

#![deny(clippy::unwrap_used, clippy::expect_used)]

mod build;
mod text;

pub use build::{AgentFactory, AgentInputs};

use crate::policy::Ties;
use crate::search::{Budget, GumbelConfig, MctsConfig, RolloutConfig, SimCost, DEFAULT_GAMMA};
use serde::{Deserialize, Serialize};

/// Another name of [`AgentConfig`], as callers that parse AGENT strings spell it
/// (`AgentSpec::parse("mcts-dvn:budget=60iters")`).
pub type AgentSpec = AgentConfig;

/// Every agent name of docs/algorithms.md §5.
pub const AGENT_NAMES: [&str; 12] = [
    "random",
    "oracle",
    "clairvoyant",
    "slack",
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
/// its exploration moves are made; MCTS's interior `select` rule and its `backup`; plain MCTS's
/// `leaf` (`playout`, the default, or `zero`) with the playout's `horizon`; `netcost`, the frames
/// one evaluation of the leaf network is charged (instead of the network's own cost). An AGENT
/// string is written with its keys in this order; MCTS's `hold`, the frames a tree edge holds
/// its joint action; the Gumbel root's `prior` (`uniform` or `greedy`); `chance`, how a search's
/// playouts meet a windy game's wind (`sampled` or `expected`).
pub const AGENT_KEYS: [&str; 22] = [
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
    "select",
    "backup",
    "leaf",
    "netcost",
    "hold",
    "prior",
    "chance",
];

/// An agent of docs/algorithms.md §5 with all its settings. In JSON and TOML it is an object
/// whose `agent` field is the name and whose other fields are the AGENT keys (any left out take
/// their defaults): `{"agent": "mcts-dvn", "budget": "60iters", "norm": true}`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(
    tag = "agent",
    rename_all = "kebab-case",
    try_from = "serde_json::Value"
)]
pub enum AgentConfig {
    /// Uniformly random joint actions.
    Random,
    /// The exhaustive planner on the true model (on a windy game: on the expected wind).
    Oracle,
    /// The exhaustive planner on the episode's realised wind: an upper bound no fair agent
    /// can reach (docs/game.md §1.8).
    Clairvoyant,
    /// The greedy one-step rule on the plan inputs' slack formula, no network.
    Slack(DqnPlayConfig),
    /// One-step lookahead on a DVN (thesis algorithm 7).
    Greedy(GreedyConfig),
    /// argmax of a Q network.
    Dqn(DqnPlayConfig),
    /// Random rollout, no network (thesis algorithm 6).
    Rollout(RolloutAgentConfig),
    /// Random rollout with DVN leaves (thesis algorithm 8).
    RolloutDvn(RolloutAgentConfig),
    /// MCTS without a network, new nodes valued by a random playout (or at zero).
    Mcts(MctsAgentConfig),
    /// MCTS with DVN leaves (thesis algorithm 9).
    MctsDvn(MctsAgentConfig),
    /// A Gumbel root with sequential halving over playouts, no network.
    Gumbel(GumbelConfig),
    /// A Gumbel root over playouts with DVN leaves.
    GumbelDvn(GumbelConfig),
}

/// Settings of `greedy`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GreedyConfig {
    /// Discount γ of the successor's value; `None`: the network's own, else
    /// [`DEFAULT_GAMMA`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gamma: Option<f32>,
    /// Tie breaking of the argmax.
    pub ties: Ties,
}

/// Settings of `dqn`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DqnPlayConfig {
    /// Tie breaking of the argmax.
    pub ties: Ties,
}

/// Where a fail-state network prunes (`prune=`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Prune {
    /// No pruning (`false`).
    #[default]
    #[serde(rename = "false")]
    Off,
    /// At the root and inside the search (`true`).
    #[serde(rename = "true")]
    Everywhere,
    /// At the root only (`root`).
    #[serde(rename = "root")]
    Root,
}

impl std::fmt::Display for Prune {
    /// As the `prune` option writes it: `false`, `true` or `root`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(text::text_of(&text::PRUNE, self))
    }
}

/// Fail-state pruning of a search agent (needs `--fnet`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PruneConfig {
    /// Where to prune.
    pub prune: Prune,
    /// The fail-state threshold in [0, 1]; `None`: the checkpoint's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fthreshold: Option<f32>,
}

/// How `train dvn --search mcts-dvn` makes its exploration moves (`explore=`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Explore {
    /// Uniformly random exploration moves.
    #[default]
    Epsilon,
    /// As the thesis explored: MCTS + DVN's exploration moves search with c = 100 and play
    /// the most visited child, the others play the best Q (algorithm 9); RR + DVN's play
    /// `argmax q` of the search, the others `argmax q + V(T(s, a))` (algorithm 8).
    Thesis,
}

/// Settings of `rollout` and `rollout-dvn`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct RolloutAgentConfig {
    /// The search.
    #[serde(flatten)]
    pub search: RolloutConfig,
    /// Fail-state pruning.
    #[serde(flatten)]
    pub prune: PruneConfig,
    /// Exploration moves while training (`train dvn --search rollout-dvn` only); `None` there
    /// means [`Explore::Epsilon`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub explore: Option<Explore>,
}

/// Settings of `mcts` and `mcts-dvn`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct MctsAgentConfig {
    /// The search.
    #[serde(flatten)]
    pub search: MctsConfig,
    /// Fail-state pruning.
    #[serde(flatten)]
    pub prune: PruneConfig,
    /// Exploration moves while training (`train dvn --search mcts-dvn` only); `None` there
    /// means [`Explore::Epsilon`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub explore: Option<Explore>,
    /// `mcts` only: how a new node is valued without a network; `None` means
    /// [`PlainLeaf::Playout`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub leaf: Option<PlainLeaf>,
    /// `mcts` only: the frames of the playout that values a new node; `None` means
    /// [`crate::search::DEFAULT_HORIZON`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub horizon: Option<u32>,
}

/// How MCTS without a network values a new node (`leaf=`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PlainLeaf {
    /// The discounted return of a random playout from it, its frames charged.
    #[default]
    Playout,
    /// Zero: the node's value is the reward into it.
    Zero,
}

/// The settings every search agent has, borrowed from its config.
struct Shared<'a> {
    budget: &'a mut Budget,
    cost: &'a mut SimCost,
    gamma: &'a mut Option<f32>,
    netcost: &'a mut Option<u64>,
}

/// Why an AGENT string or config was rejected.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SpecError {
    /// Not an AGENT string at all.
    #[error("agent: {0}")]
    Malformed(String),
    /// Not a name of docs/algorithms.md §5.
    #[error("unknown agent `{0}` (expected one of: random, oracle, clairvoyant, slack, greedy, dqn, rollout, rollout-dvn, mcts, mcts-dvn, gumbel, gumbel-dvn)")]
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

impl AgentConfig {
    /// `greedy` with its defaults.
    pub fn greedy() -> Self {
        AgentConfig::Greedy(GreedyConfig::default())
    }

    /// RR with `search` (`rollout`), or RR + DVN (`rollout-dvn`) when `dvn`; no pruning.
    pub fn rollout(dvn: bool, search: RolloutConfig) -> Self {
        let r = RolloutAgentConfig {
            search,
            ..Default::default()
        };
        if dvn {
            AgentConfig::RolloutDvn(r)
        } else {
            AgentConfig::Rollout(r)
        }
    }

    /// The agent's name, one of [`AGENT_NAMES`].
    pub fn name(&self) -> &'static str {
        match self {
            AgentConfig::Random => "random",
            AgentConfig::Oracle => "oracle",
            AgentConfig::Clairvoyant => "clairvoyant",
            AgentConfig::Slack(_) => "slack",
            AgentConfig::Greedy(_) => "greedy",
            AgentConfig::Dqn(_) => "dqn",
            AgentConfig::Rollout(_) => "rollout",
            AgentConfig::RolloutDvn(_) => "rollout-dvn",
            AgentConfig::Mcts(_) => "mcts",
            AgentConfig::MctsDvn(_) => "mcts-dvn",
            AgentConfig::Gumbel(_) => "gumbel",
            AgentConfig::GumbelDvn(_) => "gumbel-dvn",
        }
    }

    /// Whether the agent plays with a network (`--model`): greedy, dqn and the `-dvn` searches.
    pub fn uses_net(&self) -> bool {
        matches!(
            self,
            AgentConfig::Greedy(_)
                | AgentConfig::Dqn(_)
                | AgentConfig::RolloutDvn(_)
                | AgentConfig::MctsDvn(_)
                | AgentConfig::GumbelDvn(_)
        )
    }

    /// The settings every search agent has: budget, simulated cost, discount and net cost
    /// (`None` for the agents that do not search).
    fn shared_mut(&mut self) -> Option<Shared<'_>> {
        match self {
            AgentConfig::Rollout(r) | AgentConfig::RolloutDvn(r) => Some(Shared {
                budget: &mut r.search.budget,
                cost: &mut r.search.cost,
                gamma: &mut r.search.gamma,
                netcost: &mut r.search.netcost,
            }),
            AgentConfig::Mcts(m) | AgentConfig::MctsDvn(m) => Some(Shared {
                budget: &mut m.search.budget,
                cost: &mut m.search.cost,
                gamma: &mut m.search.gamma,
                netcost: &mut m.search.netcost,
            }),
            AgentConfig::Gumbel(g) | AgentConfig::GumbelDvn(g) => Some(Shared {
                budget: &mut g.budget,
                cost: &mut g.cost,
                gamma: &mut g.gamma,
                netcost: &mut g.netcost,
            }),
            _ => None,
        }
    }

    /// The budget a decision of a search agent, `None` for the others.
    pub fn budget(&self) -> Option<Budget> {
        // A config is a few dozen bytes: reading through a copy keeps one accessor.
        self.clone().shared_mut().map(|s| *s.budget)
    }

    /// This search agent with `budget` a decision; an agent without search as it is.
    pub fn with_budget(mut self, budget: Budget) -> Self {
        if let Some(s) = self.shared_mut() {
            *s.budget = budget;
        }
        self
    }

    /// This search agent with `cost` of busy work a simulated frame; another agent as it is.
    pub fn with_cost(mut self, cost: SimCost) -> Self {
        if let Some(s) = self.shared_mut() {
            *s.cost = cost;
        }
        self
    }

    /// This RR or MCTS agent pruning per `prune`; another agent as it is.
    pub fn with_prune(mut self, prune: PruneConfig) -> Self {
        match &mut self {
            AgentConfig::Rollout(r) | AgentConfig::RolloutDvn(r) => r.prune = prune,
            AgentConfig::Mcts(m) | AgentConfig::MctsDvn(m) => m.prune = prune,
            _ => {}
        }
        self
    }

    /// The discount the agent was given (`gamma=`), if it takes one and it was given.
    fn gamma(&self) -> Option<f32> {
        match self {
            AgentConfig::Greedy(g) => g.gamma,
            _ => self.clone().shared_mut().and_then(|s| *s.gamma),
        }
    }

    /// Checks every setting's range (a config read from JSON or TOML has not been through
    /// [`AgentConfig::parse`]'s checks).
    pub fn validate(&self) -> Result<(), SpecError> {
        let bad = |reason: &str| {
            Err(SpecError::BadOption {
                agent: self.name().to_string(),
                reason: reason.to_string(),
            })
        };
        if self.gamma().is_some_and(|g| !(0.0..=1.0).contains(&g)) {
            return bad("gamma must be in [0, 1]");
        }
        let netcost = self.clone().shared_mut().and_then(|s| *s.netcost);
        if netcost.is_some() && !self.uses_net() {
            return bad("netcost is what a network's evaluation is charged: give it to an agent with a network");
        }
        let fthreshold = match self {
            AgentConfig::Rollout(r) | AgentConfig::RolloutDvn(r) => r.prune.fthreshold,
            AgentConfig::Mcts(m) | AgentConfig::MctsDvn(m) => m.prune.fthreshold,
            _ => None,
        };
        if fthreshold.is_some_and(|t| !(0.0..=1.0).contains(&t)) {
            return bad("fthreshold must be a number in [0, 1]");
        }
        match self {
            AgentConfig::Rollout(r) | AgentConfig::RolloutDvn(r) if r.search.horizon == 0 => {
                bad("horizon must be at least 1")
            }
            AgentConfig::Mcts(m) | AgentConfig::MctsDvn(m)
                if !(m.search.c >= 0.0 && m.search.c.is_finite()) =>
            {
                bad("c must be a non-negative number")
            }
            AgentConfig::Mcts(m) | AgentConfig::MctsDvn(m) if m.search.hold == 0 => {
                bad("hold must be at least 1")
            }
            AgentConfig::MctsDvn(m) if m.leaf.is_some() || m.horizon.is_some() => {
                bad("`leaf` and `horizon` apply to mcts without a network")
            }
            AgentConfig::Mcts(m) if m.horizon == Some(0) => bad("horizon must be at least 1"),
            AgentConfig::Mcts(m) if m.leaf == Some(PlainLeaf::Zero) && m.horizon.is_some() => {
                bad("horizon is the playout leaf's: leaf=zero takes none")
            }
            AgentConfig::Gumbel(g) | AgentConfig::GumbelDvn(g) => {
                if g.horizon == 0 {
                    bad("horizon must be at least 1")
                } else if g.k == 0 {
                    bad("k must be at least 1")
                } else if !(g.gumbel_scale >= 0.0 && g.gumbel_scale.is_finite()) {
                    bad("gumbel_scale must be a non-negative number")
                } else {
                    Ok(())
                }
            }
            _ => Ok(()),
        }
    }
}

/// The discount of an agent given none: the network's own when it has one, else
/// [`DEFAULT_GAMMA`].
fn resolved_gamma(given: Option<f32>, model: Option<f32>) -> f32 {
    given.or(model).unwrap_or(DEFAULT_GAMMA)
}
