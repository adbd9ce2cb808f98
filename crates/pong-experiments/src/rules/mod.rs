//! Verdict rules, fixed before the data: each names the thesis's claim it tests (quoted, with
//! its section) and the statistic that turns the data into "agrees", "partly" or "differs".
//! A rule's printed statistic is generated from the very constants its code compares with, so
//! the report cannot print one threshold and apply another. Each rule has unit tests on
//! synthetic data that must pass, and data that fails each of its checks.
//!
//! Seed-level comparisons (3–10 training seeds) use Student-t intervals
//! ([`crate::stats::t_interval`]); episode-level ones (tens of episodes) the percentile
//! bootstrap. Claims of no effect use an equivalence margin.

mod curves;
mod learning;
mod search;

pub use curves::{
    optimum_forget_recover, search_helps_training, steady_limited, trend_and_forgetting,
    CurveStats, OPTIMUM_FORGET_RECOVER, SEARCH_HELPS_TRAINING, STEADY_LIMITED,
    TREND_AND_FORGETTING, WINDOW,
};
pub use learning::{hyperparameters, learns, spread, Cell, HYPERPARAMETERS, LEARNS};
pub use search::{
    best_at_every_budget, dvn_shortens_horizon, flat_about_one, no_impact, similar_average,
    HorizonPoint, BEST_AT_EVERY_BUDGET, DVN_SHORTENS_HORIZON, FLAT_ABOUT_ONE, NO_IMPACT,
    SIMILAR_AVERAGE,
};

use serde::{Deserialize, Serialize};

/// How far our result agrees with the thesis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Agreement {
    /// The claim holds.
    Agrees,
    /// Part of it holds.
    Partly,
    /// It does not hold.
    Differs,
    /// The thesis makes no claim: the experiment is ours (an extension), judged by its own
    /// target, stated in the verdict.
    #[serde(rename = "no claim")]
    NoClaim,
}

impl Agreement {
    /// The word the summary lines use.
    pub fn word(self) -> &'static str {
        match self {
            Agreement::Agrees => "agrees",
            Agreement::Partly => "partly agrees",
            Agreement::Differs => "differs",
            Agreement::NoClaim => "no claim (ours)",
        }
    }
}

/// A rule: its id (the report's `rule` column), the claim it tests and its statistic.
#[derive(Clone, Copy, Debug)]
pub struct Rule {
    /// Short id, e.g. `steady-limited`.
    pub id: &'static str,
    /// The thesis's words, with where they are.
    pub claim: &'static str,
    /// What is computed and the thresholds, written from the rule's own constants.
    statistic: fn() -> String,
}

impl Rule {
    /// What is computed and the thresholds, as the report prints them.
    pub fn statistic(&self) -> String {
        (self.statistic)()
    }

    /// The claim and the statistic, one line (the record's `rule_statistic`).
    pub fn text(&self) -> String {
        if self.claim.is_empty() {
            self.statistic()
        } else {
            format!("{} — {}", self.claim, self.statistic())
        }
    }
}

/// Rules are told apart by their ids.
impl PartialEq for Rule {
    fn eq(&self, other: &Self) -> bool {
        self.id == other.id
    }
}
impl Eq for Rule {}

/// A rule applied to data.
#[derive(Clone, Debug, PartialEq)]
pub struct Judged {
    /// The rule.
    pub rule: Rule,
    /// The outcome.
    pub agrees: Agreement,
    /// The statistic's values, one line.
    pub detail: String,
}

/// An experiment of ours judged by a target set in its config before the runs.
pub const TARGET: Rule = Rule {
    id: "target",
    claim: "",
    statistic: || {
        "the target in the experiment's config, fixed before the runs, for every training seed"
            .into()
    },
};

/// An experiment of ours that measures and does not judge.
pub const NONE: Rule = Rule {
    id: "none",
    claim: "",
    statistic: || "no verdict: a table of measurements".into(),
};

/// Every rule, by id.
pub const ALL: [Rule; 13] = [
    TARGET,
    NONE,
    LEARNS,
    STEADY_LIMITED,
    FLAT_ABOUT_ONE,
    SIMILAR_AVERAGE,
    SEARCH_HELPS_TRAINING,
    OPTIMUM_FORGET_RECOVER,
    TREND_AND_FORGETTING,
    DVN_SHORTENS_HORIZON,
    BEST_AT_EVERY_BUDGET,
    NO_IMPACT,
    HYPERPARAMETERS,
];

/// The rule named `id`.
pub fn by_id(id: &str) -> Option<Rule> {
    ALL.into_iter().find(|r| r.id == id)
}

/// The experiments a rule judges, for the table of rules.
fn used_by(id: &str) -> &'static str {
    match id {
        "learns" => "fig4.1",
        "steady-limited" => "fig4.2",
        "flat-about-one" => "fig4.3",
        "similar-average" => "fig4.4",
        "search-helps-training" => "fig4.5, fig4.5-epsilon",
        "optimum-forget-recover" => "fig4.6, fig4.6-epsilon",
        "trend-and-forgetting" => "fig4.9",
        "dvn-shortens-horizon" => "fig4.7",
        "best-at-every-budget" => "fig4.8",
        "no-impact" => "fnet",
        "hyperparameters" => "appA",
        "target" => "stress, beyond.*",
        _ => "planners, play, baselines",
    }
}

/// Every rule as a Markdown table (id, experiments, statistic), printed from the rules
/// themselves: `docs/experiments.md` carries it between `<!-- rules -->` and
/// `<!-- /rules -->`, and a test keeps the two equal.
pub fn markdown_table() -> String {
    let mut t = String::from("| rule | experiment | statistic |\n|---|---|---|\n");
    for r in ALL {
        t += &format!("| `{}` | {} | {} |\n", r.id, used_by(r.id), r.statistic());
    }
    t
}

/// Three outcomes from two parts of a claim.
pub(crate) fn of_two(a: bool, b: bool) -> Agreement {
    match (a, b) {
        (true, true) => Agreement::Agrees,
        (false, false) => Agreement::Differs,
        _ => Agreement::Partly,
    }
}

/// Three outcomes from several checks: all hold, none, some.
fn of_checks(checks: &[bool]) -> Agreement {
    match checks.iter().filter(|&&c| c).count() {
        n if n == checks.len() && n > 0 => Agreement::Agrees,
        0 => Agreement::Differs,
        _ => Agreement::Partly,
    }
}

/// "yes" or "no", for the detail lines.
fn yes(c: bool) -> &'static str {
    if c {
        "yes"
    } else {
        "no"
    }
}

/// A share as a percentage for the printed rules: 0.8 → "80%".
fn pct(share: f64) -> String {
    format!("{}%", crate::stats::trim(100.0 * share))
}

/// Values joined for a detail line, each formatted by `f`.
fn list(xs: &[f64], f: impl Fn(f64) -> String) -> String {
    xs.iter().map(|&x| f(x)).collect::<Vec<_>>().join(", ")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rules_are_found_by_their_ids_and_print_a_statistic() {
        for r in ALL {
            assert_eq!(by_id(r.id), Some(r));
            assert!(!r.statistic().is_empty(), "{}", r.id);
            assert!(r.text().ends_with(&r.statistic()));
        }
        assert_eq!(by_id("nonsense"), None);
    }

    /// The docs print the rules' own text; after a change of a rule, paste the table this
    /// test prints between the markers.
    #[test]
    fn docs_carry_the_rules_as_they_are() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../docs/experiments.md");
        let docs = std::fs::read_to_string(path).unwrap_or_default();
        let inside = docs
            .split_once("<!-- rules -->\n")
            .and_then(|(_, rest)| rest.split_once("<!-- /rules -->"))
            .map(|(table, _)| table);
        let want = markdown_table();
        assert_eq!(
            inside,
            Some(want.as_str()),
            "docs/experiments.md should carry:\n{want}"
        );
    }

    #[test]
    fn shares_print_as_percentages() {
        assert_eq!(pct(0.8), "80%");
        assert_eq!(pct(0.25), "25%");
        assert_eq!(pct(0.01), "1%");
        assert_eq!(pct(0.875), "87.5%");
    }
}
