//! Verdict rules, fixed before the data: each names the thesis's claim it tests (quoted, with
//! its section), the statistic it computes and the thresholds that turn the statistic into
//! "agrees", "partly" or "differs". Each rule has unit tests on synthetic curves that must pass
//! and curves that must fail.
//!
//! The curve rules read per-seed moving averages of hits per episode (window 50). Thresholds:
//! - *rises*: the seed's moving average ends at least 1 hit above where it starts;
//! - *keeps*: it ends at ≥ 80% of its own peak (a seed that peaks and collapses does not);
//! - *forgets*: after its peak (≥ 3 hits) it falls to ≤ 50% of that peak at some point — a fall
//!   of half of what was learnt, which the stable curves of fig. 4.1 (falls of ~1/3 of a peak
//!   of ~12) do not show and a collapse to a few hits does;
//! - *limited*: the bootstrap 95% interval of the seeds' final moving average lies below 80% of
//!   the hit cap.

mod learning;
mod search;

pub use learning::{hyperparameters, learns, spread, Cell, HYPERPARAMETERS, LEARNS};
pub use search::{
    dvn_shortens_horizon, flat_about_one, no_impact, similar_average, HorizonPoint,
    DVN_SHORTENS_HORIZON, FLAT_ABOUT_ONE, NO_IMPACT, SIMILAR_AVERAGE,
};

use crate::stats::{bootstrap_mean_ci, mean};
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
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Rule {
    /// Short id, e.g. `steady-limited`.
    pub id: &'static str,
    /// The thesis's words, with where they are.
    pub claim: &'static str,
    /// What is computed, and the thresholds.
    pub statistic: &'static str,
}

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

/// A verdict whose threshold was written with its experiment's code and is not yet one of the
/// fixed rules here: the report says so.
pub const AD_HOC: Rule = Rule {
    id: "ad hoc",
    claim: "",
    statistic: "a threshold written with the experiment's code (see its verdict), not yet one of the fixed rules",
};

/// An experiment of ours judged by a target set in its config before the runs.
pub const TARGET: Rule = Rule {
    id: "target",
    claim: "",
    statistic:
        "the target in the experiment's config, fixed before the runs, for every training seed",
};

/// An experiment of ours that measures and does not judge.
pub const NONE: Rule = Rule {
    id: "none",
    claim: "",
    statistic: "no verdict: a table of measurements",
};

/// Fig. 4.2's claim.
pub const STEADY_LIMITED: Rule = Rule {
    id: "steady-limited",
    claim: "\"performance steadily increasing but also limited\" (thesis §4.1, fig. 4.2)",
    statistic: "per seed: rises (final MA50 ≥ first + 1) and keeps (final ≥ 80% of its peak); limited: bootstrap 95% CI of the seeds' final MA50 below 80% of the cap. Agrees: every seed rises and keeps, and limited; partly: one of the two; differs: neither",
};

/// Fig. 4.6's and fig. 4.9's claim, with the first part given by the caller.
pub const FORGETTING: Rule = Rule {
    id: "forgetting",
    claim: "\"a lot of catastrophic forgetting\" (thesis §4.2, figs. 4.6 and 4.9)",
    statistic: "a seed forgets when its MA50, after a peak of ≥ 3 hits, falls to ≤ 50% of that peak; agrees: at least half of the seeds forget; partly: at least one; differs: none",
};

/// Every rule, by id.
pub const ALL: [Rule; 13] = [
    AD_HOC,
    TARGET,
    NONE,
    LEARNS,
    STEADY_LIMITED,
    FLAT_ABOUT_ONE,
    SIMILAR_AVERAGE,
    SEARCH_HELPS_TRAINING,
    FORGETTING,
    DVN_SHORTENS_HORIZON,
    BEST_AT_EVERY_BUDGET,
    NO_IMPACT,
    HYPERPARAMETERS,
];

/// Fig. 4.5's claim, against fig. 4.1.
pub const SEARCH_HELPS_TRAINING: Rule = Rule {
    id: "search-helps-training",
    claim: "\"both the amount of training episodes required and training performance is greatly improved. The sequences with zero hits are almost completely gone\" (thesis §5, fig. 4.5 against fig. 4.1)",
    statistic: "paired by training seed against fig. 4.1 over the episodes both ran: (a) fewer episodes until the MA50 first reaches 10 hits (a seed that never does counts all its episodes; bootstrap 95% CI of the paired difference below 0), (b) more hits in the last 50 of those episodes (CI above 0), (c) zero-hit episodes after episode 150 (after the first half, for shorter runs) at most 1% of them and at most a quarter of fig. 4.1's share. Agrees: all three; partly: one or two; differs: none",
};

/// Episodes until a moving average (50) of `hits` first reaches `level` (all of them if never).
fn episodes_to(hits: &[f64], level: f64) -> f64 {
    let w = 50usize;
    let mut sum = 0.0;
    for (i, &h) in hits.iter().enumerate() {
        sum += h;
        if i >= w {
            sum -= hits[i - w];
        }
        if sum / (i + 1).min(w) as f64 >= level {
            return (i + 1) as f64;
        }
    }
    hits.len() as f64
}

/// [`SEARCH_HELPS_TRAINING`]: hits per episode of each training seed with search (`with`) and
/// of the same seeds without (`without`, fig. 4.1).
pub fn search_helps_training(with: &[Vec<f64>], without: &[Vec<f64>], seed: u64) -> Judged {
    let pairs: Vec<(&[f64], &[f64])> = with
        .iter()
        .zip(without)
        .map(|(a, b)| {
            let n = a.len().min(b.len());
            (&a[..n], &b[..n])
        })
        .filter(|(a, _)| !a.is_empty())
        .collect();
    let diff = |f: &dyn Fn(&[f64]) -> f64| -> Vec<f64> {
        pairs.iter().map(|(a, b)| f(a) - f(b)).collect()
    };
    let sooner = diff(&|h| episodes_to(h, 10.0));
    let tail = |h: &[f64]| mean(&h[h.len().saturating_sub(50)..]);
    let better = diff(&tail);
    let zeros = |h: &[f64]| {
        let from = 150.min(h.len() / 2);
        let rest = &h[from..];
        rest.iter().filter(|&&x| x == 0.0).count() as f64 / rest.len().max(1) as f64
    };
    let z_with = mean(&pairs.iter().map(|(a, _)| zeros(a)).collect::<Vec<_>>());
    let z_without = mean(&pairs.iter().map(|(_, b)| zeros(b)).collect::<Vec<_>>());
    let (s_lo, s_hi) = bootstrap_mean_ci(&sooner, 2000, seed);
    let (b_lo, b_hi) = bootstrap_mean_ci(&better, 2000, seed ^ 1);
    let checks = [
        s_hi < 0.0,
        b_lo > 0.0,
        z_with <= 0.01 && z_with <= 0.25 * z_without,
    ];
    let held = checks.iter().filter(|&&c| c).count();
    let agrees = match held {
        3 => Agreement::Agrees,
        0 => Agreement::Differs,
        _ => Agreement::Partly,
    };
    let yes = |c: bool| if c { "yes" } else { "no" };
    Judged {
        rule: SEARCH_HELPS_TRAINING,
        agrees,
        detail: format!(
            "{} seeds: episodes to MA50 ≥ 10 {:+.0} [{s_lo:.0}, {s_hi:.0}] ({}); last-50 hits {:+.2} [{b_lo:.2}, {b_hi:.2}] ({}); zero-hit episodes after episode 150 {:.1}% vs {:.1}% ({})",
            pairs.len(),
            mean(&sooner),
            yes(checks[0]),
            mean(&better),
            yes(checks[1]),
            100.0 * z_with,
            100.0 * z_without,
            yes(checks[2])
        ),
    }
}

/// The rule named `id` (ad hoc for an unknown id).
pub fn by_id(id: &str) -> Rule {
    ALL.into_iter().find(|r| r.id == id).unwrap_or(AD_HOC)
}

/// Fig. 4.8's claim.
pub const BEST_AT_EVERY_BUDGET: Rule = Rule {
    id: "best-at-every-budget",
    claim: "\"DVN + RR at D = 20 best at every budget\" (thesis §4.3, fig. 4.8)",
    statistic: "at each budget, the paired per-episode differences (other − DVN + RR D = 20) of every other line and of the greedy DVN, with a bootstrap 95% interval; DVN + RR D = 20 holds at a budget when no line is ahead by more than 0.5 hits on average and no interval lies above 0. Agrees: holds at every budget; partly: at half of them or more; differs: fewer",
};

/// How far ahead on average another line may be and the claimed best still count as best.
const MARGIN: f64 = 0.5;

/// [`BEST_AT_EVERY_BUDGET`]: `target[b]` are the claimed best line's hits per episode at budget
/// `b`, `others` every other line's (name, hits per episode at each budget), episodes paired.
pub fn best_at_every_budget(
    budgets: &[String],
    target: &[Vec<f64>],
    others: &[(String, Vec<Vec<f64>>)],
    seed: u64,
) -> Judged {
    let mut held = 0;
    let mut beaten = Vec::new();
    for (b, label) in budgets.iter().enumerate() {
        let mut by: Vec<String> = Vec::new();
        for (name, hits) in others {
            let d: Vec<f64> = hits[b].iter().zip(&target[b]).map(|(o, t)| o - t).collect();
            let (lo, hi) = bootstrap_mean_ci(&d, 2000, seed ^ b as u64);
            if lo > 0.0 || mean(&d) > MARGIN {
                by.push(format!("{name} +{:.2} [{lo:.2}, {hi:.2}]", mean(&d)));
            }
        }
        if by.is_empty() {
            held += 1;
        } else {
            beaten.push(format!("{label}: {}", by.join(", ")));
        }
    }
    let n = budgets.len();
    let agrees = if n > 0 && held == n {
        Agreement::Agrees
    } else if n > 0 && 2 * held >= n {
        Agreement::Partly
    } else {
        Agreement::Differs
    };
    Judged {
        rule: BEST_AT_EVERY_BUDGET,
        agrees,
        detail: format!(
            "not beaten at {held} of {n} budgets{}",
            if beaten.is_empty() {
                String::new()
            } else {
                format!("; beaten at {}", beaten.join("; "))
            }
        ),
    }
}

/// One seed's curve summarised.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurveStats {
    /// First value of the moving average.
    pub first: f64,
    /// Last value.
    pub last: f64,
    /// Peak.
    pub peak: f64,
    /// The lowest value after the peak, as a fraction of the peak.
    pub trough_after_peak: f64,
}

impl CurveStats {
    /// Of a moving average.
    pub fn of(ma: &[f64]) -> Self {
        let (mut peak, mut at) = (f64::NEG_INFINITY, 0);
        for (i, &y) in ma.iter().enumerate() {
            if y > peak {
                (peak, at) = (y, i);
            }
        }
        let low = ma[at..].iter().copied().fold(f64::INFINITY, f64::min);
        CurveStats {
            first: ma.first().copied().unwrap_or(0.0),
            last: ma.last().copied().unwrap_or(0.0),
            peak,
            trough_after_peak: if peak > 0.0 { low / peak } else { 1.0 },
        }
    }
    /// Ends ≥ 1 hit above its start.
    pub fn rises(&self) -> bool {
        self.last >= self.first + 1.0
    }
    /// Ends at ≥ 80% of its peak.
    pub fn keeps(&self) -> bool {
        self.last >= 0.8 * self.peak
    }
    /// Falls to ≤ 50% of a peak of ≥ 3 hits after reaching it.
    pub fn forgets(&self) -> bool {
        self.peak >= 3.0 && self.trough_after_peak <= 0.5
    }
}

/// Three outcomes from two parts of a claim.
pub(crate) fn of_two(a: bool, b: bool) -> Agreement {
    match (a, b) {
        (true, true) => Agreement::Agrees,
        (false, false) => Agreement::Differs,
        _ => Agreement::Partly,
    }
}

/// [`STEADY_LIMITED`] on per-seed moving averages, hit cap `cap`.
pub fn steady_limited(mas: &[Vec<f64>], cap: f64, seed: u64) -> Judged {
    let stats: Vec<CurveStats> = mas.iter().map(|m| CurveStats::of(m)).collect();
    let steady = !stats.is_empty() && stats.iter().all(|s| s.rises() && s.keeps());
    let lasts: Vec<f64> = stats.iter().map(|s| s.last).collect();
    let (lo, hi) = bootstrap_mean_ci(&lasts, 2000, seed);
    let limited = hi < 0.8 * cap;
    let per_seed = stats
        .iter()
        .map(|s| {
            format!(
                "{:.2} → {:.2} (peak {:.2}{})",
                s.first,
                s.last,
                s.peak,
                match (s.rises(), s.keeps()) {
                    (true, true) => "",
                    (false, true) => ", does not rise",
                    (true, false) => ", collapses",
                    (false, false) => ", neither rises nor keeps",
                }
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    Judged {
        rule: STEADY_LIMITED,
        agrees: of_two(steady, limited),
        detail: format!(
            "per seed MA50 {per_seed}; final MA50 {:.2} [{lo:.2}, {hi:.2}] ({} 80% of the cap {cap})",
            mean(&lasts),
            if limited { "below" } else { "not below" }
        ),
    }
}

/// [`FORGETTING`] on per-seed moving averages.
pub fn forgetting(mas: &[Vec<f64>]) -> Judged {
    let stats: Vec<CurveStats> = mas.iter().map(|m| CurveStats::of(m)).collect();
    let n = stats.iter().filter(|s| s.forgets()).count();
    let agrees = if n > 0 && 2 * n >= stats.len() {
        Agreement::Agrees
    } else if n > 0 {
        Agreement::Partly
    } else {
        Agreement::Differs
    };
    Judged {
        rule: FORGETTING,
        agrees,
        detail: format!(
            "{n} of {} seeds forget (lowest MA50 after the peak as a share of the peak: {})",
            stats.len(),
            stats
                .iter()
                .map(|s| format!("{:.0}% of {:.2}", 100.0 * s.trough_after_peak, s.peak))
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A moving average that goes linearly from `a` to `b` over `n` points.
    fn ramp(a: f64, b: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| a + (b - a) * i as f64 / (n - 1) as f64)
            .collect()
    }

    fn then(mut a: Vec<f64>, b: Vec<f64>) -> Vec<f64> {
        a.extend(b);
        a
    }

    #[test]
    fn steady_and_limited_curves_agree() {
        let mas = vec![
            ramp(0.2, 4.0, 400),
            ramp(0.5, 5.0, 400),
            ramp(0.1, 3.5, 400),
        ];
        let j = steady_limited(&mas, 15.0, 1);
        assert_eq!(j.agrees, Agreement::Agrees, "{}", j.detail);
    }

    /// Fig. 4.2 as measured: one seed never learns, two rise to near the cap and collapse.
    #[test]
    fn rise_and_collapse_is_not_steady() {
        let mas = vec![
            ramp(0.2, 1.1, 500),
            then(ramp(0.2, 14.7, 300), ramp(14.7, 2.2, 200)),
            then(ramp(0.3, 12.7, 300), ramp(12.7, 6.0, 200)),
        ];
        let j = steady_limited(&mas, 15.0, 1);
        assert_eq!(j.agrees, Agreement::Partly, "{}", j.detail);
        assert!(j.detail.contains("collapses") && j.detail.contains("does not rise"));
        // Every seed rising to the cap: steady, but not limited.
        let top = vec![ramp(0.0, 14.9, 400); 3];
        assert_eq!(steady_limited(&top, 15.0, 1).agrees, Agreement::Partly);
        // Collapsing to the floor near the cap: neither.
        let bad = vec![then(ramp(0.0, 15.0, 300), ramp(15.0, 13.0, 10)); 2];
        let worse = vec![then(ramp(0.0, 15.0, 200), ramp(15.0, 0.5, 200)); 2];
        assert_eq!(steady_limited(&bad, 15.0, 1).agrees, Agreement::Partly);
        assert_eq!(steady_limited(&worse, 15.0, 1).agrees, Agreement::Partly);
        let flat_high = vec![vec![14.0; 100], vec![14.5; 100]];
        assert_eq!(
            steady_limited(&flat_high, 15.0, 1).agrees,
            Agreement::Differs
        );
    }

    /// Hits per episode that rise linearly to 14 by episode `at`, with a zero every `zero_every`
    /// episodes (0: none).
    fn learner(at: usize, n: usize, zero_every: usize) -> Vec<f64> {
        (0..n)
            .map(|i| {
                if zero_every > 0 && i % zero_every == 0 {
                    0.0
                } else {
                    (14.0 * i as f64 / at as f64).clamp(1.0, 14.0).round()
                }
            })
            .collect()
    }

    #[test]
    fn search_helps_training_needs_sooner_better_and_no_zeros() {
        let thesis41 = vec![
            learner(300, 400, 12),
            learner(280, 400, 10),
            learner(320, 400, 15),
        ];
        let good = vec![
            learner(100, 400, 0),
            learner(120, 400, 0),
            learner(90, 400, 0),
        ];
        let j = search_helps_training(&good, &thesis41, 1);
        assert_eq!(j.agrees, Agreement::Agrees, "{}", j.detail);
        // Sooner, but as many zero-hit episodes and no better at the end: partly.
        let zeros = vec![
            learner(100, 400, 12),
            learner(120, 400, 10),
            learner(90, 400, 15),
        ];
        let j = search_helps_training(&zeros, &thesis41, 1);
        assert_eq!(j.agrees, Agreement::Partly, "{}", j.detail);
        // The same curves: differs.
        assert_eq!(
            search_helps_training(&thesis41, &thesis41, 1).agrees,
            Agreement::Differs
        );
        // Runs of different lengths are compared over the episodes both ran.
        let short: Vec<Vec<f64>> = good.iter().map(|h| h[..100].to_vec()).collect();
        let j = search_helps_training(&short, &thesis41, 1);
        assert!(j.detail.starts_with("3 seeds"), "{}", j.detail);
    }

    #[test]
    fn rules_are_found_by_their_ids() {
        for r in ALL {
            assert_eq!(by_id(r.id), r);
        }
        assert_eq!(by_id("nonsense"), AD_HOC);
    }

    #[test]
    fn best_at_every_budget_needs_no_line_significantly_above() {
        let budgets: Vec<String> = ["1 ms", "2 ms", "4 ms"].map(String::from).to_vec();
        let eps = |v: f64| -> Vec<f64> { (0..15).map(|i| v + (i % 3) as f64).collect() };
        let target = vec![eps(5.0), eps(8.0), eps(12.0)];
        let level = vec![("RR".to_string(), vec![eps(5.0), eps(7.0), eps(11.0)])];
        let j = best_at_every_budget(&budgets, &target, &level, 1);
        assert_eq!(j.agrees, Agreement::Agrees, "{}", j.detail);
        // Greedy far ahead at the smallest budget: beaten once of three.
        let greedy_early = vec![("greedy".to_string(), vec![eps(9.0), eps(8.0), eps(8.0)])];
        let j = best_at_every_budget(&budgets, &target, &greedy_early, 1);
        assert_eq!(j.agrees, Agreement::Partly, "{}", j.detail);
        assert!(j.detail.contains("1 ms: greedy"), "{}", j.detail);
        // Ahead by more than half a hit on average at one budget, though not significantly.
        // Differences of +3 and −2 by turns: a mean of +0.67, its interval across 0.
        let swing: Vec<f64> = (0..15)
            .map(|i| 6.0 + if i % 2 == 0 { 3.0 } else { -2.0 })
            .collect();
        let slightly = vec![("RR".to_string(), vec![swing, eps(7.0), eps(11.0)])];
        let flat = vec![vec![6.0; 15], eps(8.0), eps(12.0)];
        let j = best_at_every_budget(&budgets, &flat, &slightly, 1);
        assert_eq!(j.agrees, Agreement::Partly, "{}", j.detail);
        assert!(j.detail.contains("RR +0.67 [-"), "{}", j.detail);
        // Beaten everywhere.
        let ahead = vec![("RR".to_string(), vec![eps(7.0), eps(10.0), eps(14.0)])];
        assert_eq!(
            best_at_every_budget(&budgets, &target, &ahead, 1).agrees,
            Agreement::Differs
        );
    }

    /// Fig. 4.1-like curves (a rise to ~12, dips of a third) are stable; collapses to a few
    /// hits are forgetting.
    #[test]
    fn forgetting_separates_dips_from_collapses() {
        let stable = vec![
            then(
                ramp(0.5, 12.0, 250),
                then(ramp(12.0, 7.5, 50), ramp(7.5, 12.5, 100)),
            ),
            then(ramp(0.5, 13.0, 300), ramp(13.0, 9.0, 100)),
        ];
        assert_eq!(forgetting(&stable).agrees, Agreement::Differs);
        let collapsing = vec![
            then(
                ramp(0.5, 14.0, 250),
                then(ramp(14.0, 3.0, 50), ramp(3.0, 13.0, 100)),
            ),
            then(ramp(0.5, 12.0, 300), ramp(12.0, 5.0, 100)),
        ];
        assert_eq!(forgetting(&collapsing).agrees, Agreement::Agrees);
        let one = vec![collapsing[0].clone(), stable[0].clone(), stable[1].clone()];
        assert_eq!(forgetting(&one).agrees, Agreement::Partly);
        // A curve that never learns cannot forget.
        assert_eq!(
            forgetting(&[ramp(0.5, 2.0, 100)]).agrees,
            Agreement::Differs
        );
    }
}
