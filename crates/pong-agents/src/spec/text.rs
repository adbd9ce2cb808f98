//! AGENT strings (`NAME[:key=value,…]`, docs/algorithms.md §5): read into an [`AgentConfig`]
//! and written back, keys in [`AGENT_KEYS`] order and only those that differ from their
//! defaults, so that `parse(config.to_string()) == config`.

use super::{
    AgentConfig, DqnPlayConfig, Explore, GreedyConfig, MctsAgentConfig, PlainLeaf, Prune,
    PruneConfig, RolloutAgentConfig, SpecError, AGENT_KEYS, AGENT_NAMES,
};
use crate::policy::Ties;
use crate::search::MctsConfig;
use crate::search::{Backup, Budget, FinalMove, GumbelConfig, GumbelFinal, GumbelPrior};
use crate::search::{Chance, RolloutConfig, Selection};
use crate::search::{SimCost, DEFAULT_BUDGET};
use std::collections::BTreeMap;
use std::fmt;
use std::str::FromStr;

/// The `key=value` options of one AGENT string, taken one by one as the agent reads them.
struct Options {
    agent: &'static str,
    map: BTreeMap<String, String>,
}

impl Options {
    fn bad(&self, reason: String) -> SpecError {
        SpecError::BadOption {
            agent: self.agent.to_string(),
            reason,
        }
    }

    /// Refuses any key outside `keys`.
    fn allow_only(&self, keys: &[&str]) -> Result<(), SpecError> {
        match self.map.keys().find(|k| !keys.contains(&k.as_str())) {
            Some(k) => Err(self.bad(if keys.is_empty() {
                format!("takes no options, got `{k}`")
            } else {
                format!("does not take `{k}` (it takes: {})", keys.join(", "))
            })),
            None => Ok(()),
        }
    }

    /// `key`'s value read by `FromStr`, or `None` when not given.
    fn get<T: FromStr>(&self, key: &str) -> Result<Option<T>, SpecError> {
        match self.map.get(key) {
            None => Ok(None),
            Some(v) => v
                .parse()
                .map(Some)
                .map_err(|_| self.bad(format!("`{key}={v}` is not a valid value"))),
        }
    }

    /// `key`'s value, one of `choices` (text, value), or `None` when not given.
    fn choice<T: Copy>(
        &self,
        key: &str,
        choices: &[(&str, T)],
        expected: &str,
    ) -> Result<Option<T>, SpecError> {
        match self.map.get(key) {
            None => Ok(None),
            Some(v) => choices
                .iter()
                .find(|(text, _)| text == v)
                .map(|&(_, x)| Some(x))
                .ok_or_else(|| self.bad(format!("`{key}={v}`: expected {expected}"))),
        }
    }

    fn ties(&self) -> Result<Ties, SpecError> {
        Ok(self
            .choice("ties", &TIES, "random or first")?
            .unwrap_or_default())
    }

    fn budget(&self) -> Result<Budget, SpecError> {
        match self.map.get("budget") {
            None => Ok(DEFAULT_BUDGET),
            Some(v) => Budget::parse(v).map_err(|e| self.bad(e.to_string())),
        }
    }

    fn cost(&self) -> Result<SimCost, SpecError> {
        match self.map.get("cost") {
            None => Ok(SimCost::default()),
            Some(v) => v.parse().map_err(|_| {
                self.bad(format!(
                    "`cost={v}`: expected a time per simulated frame, e.g. 50us"
                ))
            }),
        }
    }

    fn chance(&self) -> Result<Option<Chance>, SpecError> {
        self.choice("chance", &CHANCE, "sampled or expected")
    }

    fn explore(&self) -> Result<Option<Explore>, SpecError> {
        self.choice(
            "explore",
            &EXPLORE,
            "epsilon (uniformly random exploration moves) or thesis (as the thesis explored: the search's own move on exploration moves; see docs/algorithms.md §5)",
        )
    }

    fn prune(&self) -> Result<PruneConfig, SpecError> {
        let prune = self
            .choice("prune", &PRUNE, "true, false or root")?
            .unwrap_or_default();
        let fthreshold = match self.map.get("fthreshold") {
            None => None,
            Some(t) => Some(
                t.parse()
                    .ok()
                    .filter(|t: &f32| (0.0..=1.0).contains(t))
                    .ok_or_else(|| {
                        self.bad(format!("`fthreshold={t}`: expected a number in [0, 1]"))
                    })?,
            ),
        };
        Ok(PruneConfig { prune, fthreshold })
    }
}

const TIES: [(&str, Ties); 2] = [("random", Ties::Random), ("first", Ties::First)];
pub(super) const PRUNE: [(&str, Prune); 3] = [
    ("false", Prune::Off),
    ("true", Prune::Everywhere),
    ("root", Prune::Root),
];
const MCTS_FINAL: [(&str, FinalMove); 2] = [("visits", FinalMove::Visits), ("q", FinalMove::Q)];
const GUMBEL_FINAL: [(&str, GumbelFinal); 2] =
    [("q", GumbelFinal::Q), ("score", GumbelFinal::Score)];
const GUMBEL_PRIOR: [(&str, GumbelPrior); 2] = [
    ("uniform", GumbelPrior::Uniform),
    ("greedy", GumbelPrior::Greedy),
];
const SELECT: [(&str, Selection); 3] = [
    ("ucb1", Selection::Ucb1),
    ("puct", Selection::Puct),
    ("breadth", Selection::Breadth),
];
const BACKUP: [(&str, Backup); 3] = [
    ("mean", Backup::Mean),
    ("max", Backup::Max),
    ("bellman", Backup::Bellman),
];
const PLAIN_LEAF: [(&str, PlainLeaf); 2] =
    [("playout", PlainLeaf::Playout), ("zero", PlainLeaf::Zero)];
const CHANCE: [(&str, Chance); 2] = [("sampled", Chance::Sampled), ("expected", Chance::Expected)];
const EXPLORE: [(&str, Explore); 2] = [("epsilon", Explore::Epsilon), ("thesis", Explore::Thesis)];

/// The text of `value` among `choices`.
pub(super) fn text_of<T: PartialEq>(choices: &[(&'static str, T)], value: &T) -> &'static str {
    choices
        .iter()
        .find(|(_, x)| x == value)
        .map_or("", |(text, _)| text)
}

pub(super) const ROLLOUT_KEYS: [&str; 11] = [
    "horizon",
    "budget",
    "cost",
    "gamma",
    "ties",
    "prune",
    "fthreshold",
    "crn",
    "netcost",
    "explore",
    "chance",
];
pub(super) const MCTS_KEYS: [&str; 18] = [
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
    "explore",
    "select",
    "backup",
    "hold",
    "netcost",
    "chance",
    // `mcts` only: the last two.
    "leaf",
    "horizon",
];
pub(super) const GUMBEL_KEYS: [&str; 10] = [
    "budget",
    "k",
    "gumbel_scale",
    "horizon",
    "cost",
    "gamma",
    "final",
    "netcost",
    "prior",
    "chance",
];

impl AgentConfig {
    /// Parses `NAME[:key=value,…]` and checks every setting.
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
        let agent = *AGENT_NAMES
            .iter()
            .find(|&&n| n == name)
            .ok_or_else(|| SpecError::UnknownAgent(name.to_string()))?;
        let mut o = Options {
            agent,
            map: BTreeMap::new(),
        };
        for item in rest.into_iter().flat_map(|r| r.split(',')) {
            let (k, v) = item
                .split_once('=')
                .ok_or_else(|| o.bad(format!("option `{item}` is not key=value")))?;
            let (k, v) = (k.trim(), v.trim());
            if !AGENT_KEYS.contains(&k) {
                return Err(o.bad(format!(
                    "unknown option `{k}` (expected one of: {})",
                    AGENT_KEYS.join(", ")
                )));
            }
            if o.map.insert(k.to_string(), v.to_string()).is_some() {
                return Err(o.bad(format!("option `{k}` given twice")));
            }
        }
        let config = Self::from_options(&o)?;
        config.validate()?;
        Ok(config)
    }

    fn from_options(o: &Options) -> Result<Self, SpecError> {
        o.allow_only(keys_of(o.agent).unwrap_or(&[]))?;
        let rollout = || -> Result<RolloutAgentConfig, SpecError> {
            let d = RolloutConfig::default();
            Ok(RolloutAgentConfig {
                search: RolloutConfig {
                    horizon: o.get("horizon")?.unwrap_or(d.horizon),
                    budget: o.budget()?,
                    gamma: o.get("gamma")?,
                    cost: o.cost()?,
                    ties: o.ties()?,
                    crn: o.get("crn")?.unwrap_or(d.crn),
                    netcost: o.get("netcost")?,
                    chance: o.chance()?.unwrap_or(d.chance),
                },
                prune: o.prune()?,
                explore: o.explore()?,
            })
        };
        let mcts = || -> Result<MctsAgentConfig, SpecError> {
            let d = MctsConfig::default();
            Ok(MctsAgentConfig {
                search: MctsConfig {
                    budget: o.budget()?,
                    c: o.get("c")?.unwrap_or(d.c),
                    gamma: o.get("gamma")?,
                    reuse: o.get("reuse")?.unwrap_or(d.reuse),
                    norm: o.get("norm")?.unwrap_or(d.norm),
                    final_move: o
                        .choice("final", &MCTS_FINAL, "visits or q")?
                        .unwrap_or(d.final_move),
                    cost: o.cost()?,
                    ties: o.ties()?,
                    select: o
                        .choice("select", &SELECT, "ucb1, puct or breadth")?
                        .unwrap_or(d.select),
                    backup: o
                        .choice("backup", &BACKUP, "mean, max or bellman")?
                        .unwrap_or(d.backup),
                    hold: o.get("hold")?.unwrap_or(d.hold),
                    netcost: o.get("netcost")?,
                    chance: o.chance()?.unwrap_or(d.chance),
                },
                prune: o.prune()?,
                explore: o.explore()?,
                leaf: o.choice("leaf", &PLAIN_LEAF, "playout or zero")?,
                horizon: o.get("horizon")?,
            })
        };
        let gumbel = || -> Result<GumbelConfig, SpecError> {
            let d = GumbelConfig::default();
            Ok(GumbelConfig {
                budget: o.budget()?,
                k: o.get("k")?.unwrap_or(d.k),
                gumbel_scale: o.get("gumbel_scale")?.unwrap_or(d.gumbel_scale),
                horizon: o.get("horizon")?.unwrap_or(d.horizon),
                gamma: o.get("gamma")?,
                cost: o.cost()?,
                final_move: o
                    .choice("final", &GUMBEL_FINAL, "q or score")?
                    .unwrap_or(d.final_move),
                netcost: o.get("netcost")?,
                prior: o
                    .choice("prior", &GUMBEL_PRIOR, "uniform or greedy")?
                    .unwrap_or(d.prior),
                chance: o.chance()?.unwrap_or(d.chance),
            })
        };
        Ok(match o.agent {
            "random" => AgentConfig::Random,
            "oracle" => AgentConfig::Oracle,
            "clairvoyant" => AgentConfig::Clairvoyant,
            "slack" => AgentConfig::Slack(DqnPlayConfig { ties: o.ties()? }),
            "greedy" => AgentConfig::Greedy(GreedyConfig {
                gamma: o.get("gamma")?,
                ties: o.ties()?,
            }),
            "dqn" => AgentConfig::Dqn(DqnPlayConfig { ties: o.ties()? }),
            "rollout" => AgentConfig::Rollout(rollout()?),
            "rollout-dvn" => AgentConfig::RolloutDvn(rollout()?),
            "mcts" => AgentConfig::Mcts(mcts()?),
            "mcts-dvn" => AgentConfig::MctsDvn(mcts()?),
            "gumbel" => AgentConfig::Gumbel(gumbel()?),
            "gumbel-dvn" => AgentConfig::GumbelDvn(gumbel()?),
            other => return Err(SpecError::NotAvailable(other.to_string())),
        })
    }

    /// The options that differ from their defaults, as `(key, value)` in [`AGENT_KEYS`] order.
    pub fn options(&self) -> Vec<(&'static str, String)> {
        let mut out: Vec<(&'static str, String)> = Vec::new();
        let mut put = |key: &'static str, value: Option<String>| {
            if let Some(v) = value {
                out.push((key, v));
            }
        };
        match self {
            AgentConfig::Random | AgentConfig::Oracle | AgentConfig::Clairvoyant => {}
            AgentConfig::Greedy(g) => {
                put("gamma", g.gamma.map(fmt_f32));
                put("ties", chosen(&TIES, &g.ties, &Ties::default()));
            }
            AgentConfig::Dqn(d) | AgentConfig::Slack(d) => {
                put("ties", chosen(&TIES, &d.ties, &Ties::default()))
            }
            AgentConfig::Rollout(r) | AgentConfig::RolloutDvn(r) => {
                let (s, d) = (&r.search, RolloutConfig::default());
                put("horizon", changed(&s.horizon, &d.horizon));
                put("budget", changed(&s.budget, &d.budget));
                put("cost", changed(&s.cost, &d.cost));
                put("gamma", s.gamma.map(fmt_f32));
                put("ties", chosen(&TIES, &s.ties, &d.ties));
                put_prune(&mut put, &r.prune);
                put("crn", changed(&s.crn, &d.crn));
                put("netcost", s.netcost.map(|k| k.to_string()));
                put("explore", r.explore.map(|e| text_of(&EXPLORE, &e).into()));
                put("chance", chosen(&CHANCE, &s.chance, &d.chance));
            }
            AgentConfig::Mcts(m) | AgentConfig::MctsDvn(m) => {
                let (s, d) = (&m.search, MctsConfig::default());
                put("budget", changed(&s.budget, &d.budget));
                put("cost", changed(&s.cost, &d.cost));
                put("c", (s.c.to_bits() != d.c.to_bits()).then(|| fmt_f32(s.c)));
                put("gamma", s.gamma.map(fmt_f32));
                put("reuse", changed(&s.reuse, &d.reuse));
                put("ties", chosen(&TIES, &s.ties, &d.ties));
                put("final", chosen(&MCTS_FINAL, &s.final_move, &d.final_move));
                put("norm", changed(&s.norm, &d.norm));
                put("select", chosen(&SELECT, &s.select, &d.select));
                put("backup", chosen(&BACKUP, &s.backup, &d.backup));
                put("hold", changed(&s.hold, &d.hold));
                put_prune(&mut put, &m.prune);
                put("netcost", s.netcost.map(|k| k.to_string()));
                put("explore", m.explore.map(|e| text_of(&EXPLORE, &e).into()));
                put("leaf", m.leaf.map(|l| text_of(&PLAIN_LEAF, &l).into()));
                put("horizon", m.horizon.map(|h| h.to_string()));
                put("chance", chosen(&CHANCE, &s.chance, &d.chance));
            }
            AgentConfig::Gumbel(g) | AgentConfig::GumbelDvn(g) => {
                let d = GumbelConfig::default();
                put("budget", changed(&g.budget, &d.budget));
                put("cost", changed(&g.cost, &d.cost));
                put("gamma", g.gamma.map(fmt_f32));
                put("horizon", changed(&g.horizon, &d.horizon));
                put("final", chosen(&GUMBEL_FINAL, &g.final_move, &d.final_move));
                put("k", changed(&g.k, &d.k));
                let scale = g.gumbel_scale.to_bits() != d.gumbel_scale.to_bits();
                put("gumbel_scale", scale.then(|| fmt_f32(g.gumbel_scale)));
                put("prior", chosen(&GUMBEL_PRIOR, &g.prior, &d.prior));
                put("netcost", g.netcost.map(|k| k.to_string()));
                put("chance", chosen(&CHANCE, &g.chance, &d.chance));
            }
        }
        out.sort_by_key(|(k, _)| AGENT_KEYS.iter().position(|x| x == k));
        out
    }
}

/// `value`'s text where it differs from the default `default`.
fn changed<T: PartialEq + fmt::Display>(value: &T, default: &T) -> Option<String> {
    (value != default).then(|| value.to_string())
}

/// The text in `choices` of `value` where it differs from the default `default`.
fn chosen<T: PartialEq>(choices: &[(&'static str, T)], value: &T, default: &T) -> Option<String> {
    (value != default).then(|| text_of(choices, value).into())
}

fn put_prune(put: &mut impl FnMut(&'static str, Option<String>), p: &PruneConfig) {
    put("prune", chosen(&PRUNE, &p.prune, &Prune::Off));
    put("fthreshold", p.fthreshold.map(fmt_f32));
}

/// An `f32` as the shortest text that reads back to it.
fn fmt_f32(x: f32) -> String {
    x.to_string()
}

impl fmt::Display for AgentConfig {
    /// The AGENT string: the name, then the options that differ from their defaults.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.name())?;
        for (i, (k, v)) in self.options().iter().enumerate() {
            write!(f, "{}{k}={v}", if i == 0 { ':' } else { ',' })?;
        }
        Ok(())
    }
}

/// The keys each agent takes, by name (`None`: not an agent).
pub(super) fn keys_of(name: &str) -> Option<&'static [&'static str]> {
    Some(match name {
        "random" | "oracle" | "clairvoyant" => &[],
        "greedy" => &["gamma", "ties"],
        "dqn" | "slack" => &["ties"],
        "rollout" | "rollout-dvn" => &ROLLOUT_KEYS,
        "mcts" => &MCTS_KEYS,
        "mcts-dvn" => &MCTS_KEYS[..MCTS_KEYS.len() - 2],
        "gumbel" | "gumbel-dvn" => &GUMBEL_KEYS,
        _ => return None,
    })
}

impl TryFrom<serde_json::Value> for AgentConfig {
    type Error = String;
    /// An agent's JSON or TOML form: its name in `agent`, and only keys that agent takes.
    fn try_from(mut v: serde_json::Value) -> Result<Self, String> {
        let map = v
            .as_object_mut()
            .ok_or("an agent is a table with its name in `agent`")?;
        let name = match map.remove("agent") {
            Some(serde_json::Value::String(n)) => n,
            _ => return Err("an agent needs its name in `agent`".into()),
        };
        let keys =
            keys_of(&name).ok_or_else(|| SpecError::UnknownAgent(name.clone()).to_string())?;
        if let Some(k) = map.keys().find(|k| !keys.contains(&k.as_str())) {
            return Err(format!(
                "agent `{name}`: unknown key `{k}` (it takes: {})",
                keys.join(", ")
            ));
        }
        let fields = serde_json::Value::Object(std::mem::take(map));
        let read = |e: serde_json::Error| format!("agent `{name}`: {e}");
        Ok(match name.as_str() {
            "random" => AgentConfig::Random,
            "oracle" => AgentConfig::Oracle,
            "clairvoyant" => AgentConfig::Clairvoyant,
            "slack" => AgentConfig::Slack(serde_json::from_value(fields).map_err(read)?),
            "greedy" => AgentConfig::Greedy(serde_json::from_value(fields).map_err(read)?),
            "dqn" => AgentConfig::Dqn(serde_json::from_value(fields).map_err(read)?),
            "rollout" => AgentConfig::Rollout(serde_json::from_value(fields).map_err(read)?),
            "rollout-dvn" => AgentConfig::RolloutDvn(serde_json::from_value(fields).map_err(read)?),
            "mcts" => AgentConfig::Mcts(serde_json::from_value(fields).map_err(read)?),
            "mcts-dvn" => AgentConfig::MctsDvn(serde_json::from_value(fields).map_err(read)?),
            "gumbel" => AgentConfig::Gumbel(serde_json::from_value(fields).map_err(read)?),
            _ => AgentConfig::GumbelDvn(serde_json::from_value(fields).map_err(read)?),
        })
    }
}

impl FromStr for AgentConfig {
    type Err = SpecError;
    fn from_str(text: &str) -> Result<Self, SpecError> {
        AgentConfig::parse(text)
    }
}
