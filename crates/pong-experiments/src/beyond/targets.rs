//! The targets of the `beyond.*` experiments, read from `crates/pong-experiments/targets.toml`
//! (compiled in): one file, committed before the runs that test it, so that its last commit
//! can be named beside every result it judges.

use serde::{Deserialize, Serialize};

/// The file, as committed.
pub const TEXT: &str = include_str!("../../targets.toml");

/// Its path in the repository, for the report.
pub const PATH: &str = "crates/pong-experiments/targets.toml";

/// What must hold, each for every training seed (None: not asked), as `targets.toml` gives it.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Target {
    /// Greedy mean hits of the kept net, at least.
    pub kept_greedy: Option<f64>,
    /// Share of greedy episodes of the kept net that reach the cap, at least.
    pub kept_at_cap: Option<f64>,
    /// Greedy mean hits of the final weights, at least.
    pub last_greedy: Option<f64>,
    /// Mean hits of the best search agent with the kept net, at least.
    pub search_mean: Option<f64>,
    /// Share of that agent's episodes at the cap, at least.
    pub search_at_cap: Option<f64>,
}

/// The family's tuning configs are `family.sample(TUNING_CONFIG_SEED + S + i)`: the recipe's
/// family settings were chosen on them, so they judge nothing; held-out configs are drawn from
/// `held_out_config_seed` on. Training draws `family_seed(seed, j)`, validation `2^40 + j`.
pub const TUNING_CONFIG_SEED: u64 = 1 << 50;

/// `beyond.family`'s target and held-out configs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FamilyTarget {
    /// Held-out configs are `family.sample(held_out_config_seed + S + i)`.
    pub held_out_config_seed: u64,
    /// Greedy mean hits at least the oracle's on the same configs and episodes minus this …
    pub greedy_gap: f64,
    /// … or the best search agent's at least the oracle's minus this.
    pub search_gap: f64,
}

/// Every target in the file.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Targets {
    /// `beyond.small`.
    pub small: Target,
    /// `beyond.large`.
    pub large: Target,
    /// `beyond.double`.
    pub double: Target,
    /// `beyond.double-2ball`.
    #[serde(rename = "double-2ball")]
    pub double_2ball: Target,
    /// `beyond.family`.
    pub family: FamilyTarget,
}

/// The committed targets. The file is part of the build and a test parses it, so a malformed
/// edit fails the test suite before any run reads it.
pub fn targets() -> Targets {
    // Only an edit of the committed file can fail here, and the tests catch it first.
    toml::from_str(TEXT).unwrap_or_else(|e| panic!("{PATH}: {e}"))
}

/// The game's target (`small`, `large`, `double`, `double-2ball`).
pub fn of_game(env: &str) -> Target {
    let t = targets();
    match env {
        "small" => t.small,
        "large" => t.large,
        "double" => t.double,
        "double-2ball" => t.double_2ball,
        _ => Target::default(),
    }
}

/// The experiments whose targets the file holds.
pub const JUDGED: [&str; 5] = [
    "beyond.small",
    "beyond.large",
    "beyond.double",
    "beyond.double-2ball",
    "beyond.family",
];

/// Where the targets come from, for a run at `revision` (as `pong_run::revision()` gives it):
/// the file's last commit, and whether the run's revision comes after it, as git knows.
pub fn provenance(revision: &str) -> String {
    use pong_run::git;
    let Some(commit) = git(&["log", "-1", "--format=%h", "--", PATH]).filter(|c| !c.is_empty())
    else {
        return format!("`{PATH}` (its commit is unknown here: no git history)");
    };
    let run = revision.trim_end_matches("+dirty");
    let after = match (git(&["rev-parse", &commit]), git(&["rev-parse", run])) {
        (Some(t), Some(r)) if t == r => "no: the run's revision is that commit itself".to_string(),
        (Some(_), Some(_)) => {
            if git(&["merge-base", "--is-ancestor", &commit, run]).is_some() {
                format!("yes, `{commit}` precedes `{run}`")
            } else {
                format!("no: `{commit}` is not an ancestor of `{run}`")
            }
        }
        _ => format!("unknown (revision `{run}` is not in this repository)"),
    };
    format!("`{PATH}`, last changed in commit `{commit}`; committed before this run: {after}")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_committed_targets_parse() {
        let t = targets();
        assert!(t.small.kept_greedy.is_some());
        assert!(t.double_2ball.search_at_cap.is_some());
        assert!(t.family.greedy_gap > 0.0);
        // The held-out configs are drawn apart from the tuning configs (2^50 + S + i).
        assert!(t.family.held_out_config_seed >= TUNING_CONFIG_SEED + (1 << 40));
        assert!(toml::from_str::<Targets>("[small]\nkept_greedy = 1\n").is_err());
    }
}
