//! Rules for the search experiments: random rollouts alone (figs. 4.3, 4.4), the DVN's gain
//! over the horizon (fig. 4.7) and the fail-state network's impact (thesis §4.7).

use super::{of_checks, yes, Agreement, Judged, Rule};
use crate::stats::{bootstrap_diff_ci, bootstrap_mean_ci, detectable_80, mean, t_interval, trim};

/// How far two averages of hits per episode may be apart and still count as "the same": half a
/// hit, which is half of the thesis's "about 1 hit". Also the equivalence margin of "no
/// impact" and how far ahead another line may be while the claimed best still counts as best.
const SAME: f64 = 0.5;
/// Fig. 4.3's level: "about 1" hit.
const ONE: f64 = 1.0;
/// Fig. 4.7's "roughly optimal": a mean of at least this many hits (of the cap of 15) …
const NEAR_CAP: f64 = 14.0;
/// … the DVN's gain tested at the smallest horizon ≥ this one …
const EARLY_D: u32 = 3;
/// … RR + DVN near the cap by this horizon ("around 10", within a factor 1.5) …
const DVN_BY: u32 = 15;
/// … and RR alone first near the cap inside this range of horizons ("around 30").
const RR_AROUND: (u32, u32) = (20, 45);

/// Fig. 4.3's claim.
pub const FLAT_ABOUT_ONE: Rule = Rule {
    id: "flat-about-one",
    claim: "\"It is clear from the flat averaging curve in figure 4.3 that no learning is present\" (thesis §4.2) and \"the average number of hits fluctuates around 1\" (§5)",
    statistic: || {
        format!(
            "hits per episode; flat: the bootstrap 95% interval of (mean of the second half − mean of the first half) lies inside ±{} hits; about one: the bootstrap 95% interval of the mean lies inside [{}, {}]. Agrees: both; partly: one; differs: neither",
            trim(SAME),
            trim(ONE - SAME),
            trim(ONE + SAME)
        )
    },
};

/// Fig. 4.4's claim, against fig. 4.3.
pub const SIMILAR_AVERAGE: Rule = Rule {
    id: "similar-average",
    claim: "\"a search horizon of 20 is required in order to get a similar average as in figure 4.3\" (thesis §4.2, fig. 4.4)",
    statistic: || {
        format!(
            "bootstrap 95% interval of mean hits per episode, fig. 4.4 − fig. 4.3 (independent episodes). Agrees: inside ±{s} hits (shown similar); partly: contains 0 but reaches past ±{s} (no difference shown, similarity not shown either); differs: excludes 0 and is not inside ±{s}",
            s = trim(SAME)
        )
    },
};

/// Fig. 4.7's claim.
pub const DVN_SHORTENS_HORIZON: Rule = Rule {
    id: "dvn-shortens-horizon",
    claim: "\"a great improvement already at a search depth of three when combining the DVN with the Random rollout search. At a search depth of around 10 the performance is roughly optimal\"; RR alone: \"optimal performance is achieved already at a search depth of around 30\" (thesis §5, fig. 4.7)",
    statistic: || {
        format!(
            "same episodes for both lines; (a) at the smallest horizon ≥ {EARLY_D} the bootstrap 95% interval of the paired per-episode difference RR + DVN − RR lies above 0; (b) RR + DVN first reaches a mean of ≥ {} hits at a horizon ≤ {DVN_BY}; (c) RR alone first does at a horizon in [{}, {}] (\"around 30\" within a factor 1.5). Agrees: all three; partly: one or two; differs: none",
            trim(NEAR_CAP),
            RR_AROUND.0,
            RR_AROUND.1
        )
    },
};

/// Thesis §4.7's claim on the faithful fail-state network.
pub const NO_IMPACT: Rule = Rule {
    id: "no-impact",
    claim: "\"The implementation of the F-Network was not very successful, or at least not successful enough to make an impact\" (thesis §4.7)",
    statistic: || {
        format!(
            "for each search agent, the paired per-episode hit difference (pruned by the faithful F − unpruned, same episodes) with a Student-t 95% interval, and the smallest difference it detects with 80% power; an impact when the interval excludes 0, either way (a significant harm is an impact); no impact shown when it lies inside the equivalence margin ±{} hits. Agrees: no impact shown with every agent; partly: no impact with any agent, but not shown for every one (too few episodes to tell); differs: an impact with any agent",
            trim(SAME)
        )
    },
};

/// Fig. 4.8's claim.
pub const BEST_AT_EVERY_BUDGET: Rule = Rule {
    id: "best-at-every-budget",
    claim: "\"DVN + RR at D = 20 best at every budget\" (thesis §4.3, fig. 4.8)",
    statistic: || {
        format!(
            "at each budget, the paired per-episode differences (other − DVN + RR D = 20) of every other line and of the greedy DVN, with a bootstrap 95% interval; DVN + RR D = 20 holds at a budget when no line is ahead by more than {} hits on average and no interval lies above 0. Agrees: holds at every budget; partly: at half of them or more; differs: fewer",
            trim(SAME)
        )
    },
};

/// [`FLAT_ABOUT_ONE`] on hits per episode in play order.
pub fn flat_about_one(hits: &[f64], seed: u64) -> Judged {
    let (a, b) = hits.split_at(hits.len() / 2);
    let (d_lo, d_hi) = bootstrap_diff_ci(b, a, 2000, seed);
    let flat = d_lo >= -SAME && d_hi <= SAME;
    let (lo, hi) = bootstrap_mean_ci(hits, 2000, seed ^ 1);
    let about_one = lo >= ONE - SAME && hi <= ONE + SAME;
    Judged {
        rule: FLAT_ABOUT_ONE,
        agrees: super::of_two(flat, about_one),
        detail: format!(
            "second − first half {:+.2} [{d_lo:.2}, {d_hi:.2}] ({}); mean {:.2} [{lo:.2}, {hi:.2}] ({})",
            mean(b) - mean(a),
            if flat { "flat" } else { "not shown flat" },
            mean(hits),
            if about_one { "about 1" } else { "not shown about 1" }
        ),
    }
}

/// [`SIMILAR_AVERAGE`]: hits per episode of the claim's run (`run`) and of its reference.
pub fn similar_average(run: &[f64], reference: &[f64], seed: u64) -> Judged {
    let (lo, hi) = bootstrap_diff_ci(run, reference, 2000, seed);
    let agrees = if lo >= -SAME && hi <= SAME {
        Agreement::Agrees
    } else if lo <= 0.0 && hi >= 0.0 {
        Agreement::Partly
    } else {
        Agreement::Differs
    };
    Judged {
        rule: SIMILAR_AVERAGE,
        agrees,
        detail: format!(
            "{:.2} vs {:.2} hits per episode, difference {:+.2} [{lo:.2}, {hi:.2}]",
            mean(run),
            mean(reference),
            mean(run) - mean(reference)
        ),
    }
}

/// One horizon's per-episode hits, RR alone and RR + DVN, the same episodes.
pub struct HorizonPoint<'a> {
    /// The horizon D.
    pub horizon: u32,
    /// RR alone.
    pub rr: &'a [f64],
    /// RR + DVN.
    pub dvn: &'a [f64],
}

/// [`DVN_SHORTENS_HORIZON`] over horizons in increasing order.
pub fn dvn_shortens_horizon(points: &[HorizonPoint], seed: u64) -> Judged {
    let at3 = points.iter().find(|p| p.horizon >= EARLY_D);
    let gain = at3.map(|p| {
        let d: Vec<f64> = p.dvn.iter().zip(p.rr).map(|(a, b)| a - b).collect();
        (p.horizon, mean(&d), bootstrap_mean_ci(&d, 2000, seed))
    });
    let early = gain.is_some_and(|(_, _, (lo, _))| lo > 0.0);
    let first = |pick: &dyn Fn(&HorizonPoint) -> f64| {
        points
            .iter()
            .find(|p| pick(p) >= NEAR_CAP)
            .map(|p| p.horizon)
    };
    let d_dvn = first(&|p| mean(p.dvn));
    let d_rr = first(&|p| mean(p.rr));
    let checks = [
        early,
        d_dvn.is_some_and(|d| d <= DVN_BY),
        d_rr.is_some_and(|d| (RR_AROUND.0..=RR_AROUND.1).contains(&d)),
    ];
    let show = |d: Option<u32>| d.map_or("never".to_string(), |d| d.to_string());
    Judged {
        rule: DVN_SHORTENS_HORIZON,
        agrees: of_checks(&checks),
        detail: format!(
            "{} ({}); first D with ≥ {} hits: RR + DVN {} ({}), RR {} ({})",
            match gain {
                Some((h, m, (lo, hi))) =>
                    format!("gain of the DVN at D = {h} {m:+.2} [{lo:.2}, {hi:.2}]"),
                None => format!("no horizon ≥ {EARLY_D}"),
            },
            yes(checks[0]),
            trim(NEAR_CAP),
            show(d_dvn),
            yes(checks[1]),
            show(d_rr),
            yes(checks[2])
        ),
    }
}

/// [`NO_IMPACT`]: per agent, its name and the per-episode hits pruned and unpruned (paired).
pub fn no_impact(agents: &[(String, Vec<f64>, Vec<f64>)]) -> Judged {
    let (mut impact, mut shown) = (0, 0);
    let mut cells = Vec::new();
    for (name, pruned, plain) in agents {
        let d: Vec<f64> = pruned.iter().zip(plain).map(|(a, b)| a - b).collect();
        let (lo, hi) = t_interval(&d);
        let word = if lo > 0.0 {
            impact += 1;
            "helps"
        } else if hi < 0.0 {
            impact += 1;
            "harms"
        } else if lo >= -SAME && hi <= SAME {
            shown += 1;
            "no impact shown"
        } else {
            "undecided"
        };
        cells.push(format!(
            "{name} {:+.2} [{lo:.2}, {hi:.2}] over {} episodes, detects ±{:.2} ({word})",
            mean(&d),
            d.len(),
            detectable_80(&d)
        ));
    }
    let n = agents.len();
    let agrees = if impact > 0 {
        Agreement::Differs
    } else if n > 0 && shown == n {
        Agreement::Agrees
    } else {
        Agreement::Partly
    };
    Judged {
        rule: NO_IMPACT,
        agrees,
        detail: format!(
            "pruned − unpruned hits: {}; an impact with {impact} of {n}, no impact shown with {shown} of {n}",
            cells.join("; ")
        ),
    }
}

/// [`BEST_AT_EVERY_BUDGET`]: `target[b]` are the claimed best line's hits per episode at
/// budget `b`, `others` every other line's (name, hits per episode at each budget), episodes
/// paired.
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
            if lo > 0.0 || mean(&d) > SAME {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` episodes whose hits cycle through `pattern`.
    fn eps(pattern: &[f64], n: usize) -> Vec<f64> {
        (0..n).map(|i| pattern[i % pattern.len()]).collect()
    }

    #[test]
    fn flat_about_one_needs_both() {
        let flat1 = eps(&[0.0, 1.0, 2.0, 1.0], 200);
        assert_eq!(flat_about_one(&flat1, 1).agrees, Agreement::Agrees);
        // Rising from 0.5 to 3 hits: neither flat nor about one.
        let rising: Vec<f64> = (0..200).map(|i| (i / 40) as f64 * 0.7).collect();
        let j = flat_about_one(&rising, 1);
        assert_eq!(j.agrees, Agreement::Differs, "{}", j.detail);
        // Flat at 3 hits: partly.
        let flat3 = eps(&[2.0, 3.0, 4.0, 3.0], 200);
        assert_eq!(flat_about_one(&flat3, 1).agrees, Agreement::Partly);
    }

    #[test]
    fn similar_average_is_an_equivalence_test() {
        let small = eps(&[0.0, 1.0, 1.0, 2.0], 400);
        let same = eps(&[1.0, 0.0, 2.0, 1.0, 1.0], 500);
        assert_eq!(similar_average(&same, &small, 1).agrees, Agreement::Agrees);
        // Twice as many hits, many episodes: differs.
        let double = eps(&[1.0, 2.0, 2.0, 3.0], 500);
        let j = similar_average(&double, &small, 1);
        assert_eq!(j.agrees, Agreement::Differs, "{}", j.detail);
        // Too few, too noisy episodes to tell: partly.
        let noisy = eps(&[0.0, 4.0, 0.0, 0.0, 3.0], 10);
        let j = similar_average(&noisy, &small, 1);
        assert_eq!(j.agrees, Agreement::Partly, "{}", j.detail);
    }

    #[test]
    fn dvn_shortens_horizon_checks_three_parts() {
        let hs = [1u32, 3, 5, 10, 20, 30, 40, 60];
        let rr_at = |h: u32| (h as f64 / 2.0).min(14.5);
        let dvn_at = |h: u32| (4.0 + h as f64).min(15.0);
        let series: Vec<(Vec<f64>, Vec<f64>)> = hs
            .iter()
            .map(|&h| {
                let jitter = [-1.0, 0.0, 1.0, 0.0];
                (
                    jitter
                        .iter()
                        .map(|j| (rr_at(h) + j).clamp(0.0, 15.0))
                        .cycle()
                        .take(24)
                        .collect(),
                    jitter
                        .iter()
                        .map(|j| (dvn_at(h) + j).clamp(0.0, 15.0))
                        .cycle()
                        .take(24)
                        .collect(),
                )
            })
            .collect();
        let points: Vec<HorizonPoint> = hs
            .iter()
            .zip(&series)
            .map(|(&horizon, (rr, dvn))| HorizonPoint { horizon, rr, dvn })
            .collect();
        let j = dvn_shortens_horizon(&points, 1);
        assert_eq!(j.agrees, Agreement::Agrees, "{}", j.detail);
        // The DVN adds nothing: only RR's horizon part can hold.
        let same: Vec<HorizonPoint> = hs
            .iter()
            .zip(&series)
            .map(|(&horizon, (rr, _))| HorizonPoint {
                horizon,
                rr,
                dvn: rr,
            })
            .collect();
        let j = dvn_shortens_horizon(&same, 1);
        assert_eq!(j.agrees, Agreement::Partly, "{}", j.detail);
        // Neither line ever reaches 14 and the DVN hurts: differs.
        let low: Vec<HorizonPoint> = hs
            .iter()
            .map(|&horizon| HorizonPoint {
                horizon,
                rr: &series[0].0,
                dvn: &series[0].0,
            })
            .collect();
        assert_eq!(dvn_shortens_horizon(&low, 1).agrees, Agreement::Differs);
    }

    #[test]
    fn no_impact_needs_equivalence_and_counts_harm_as_impact() {
        let base = eps(&[3.0, 4.0, 5.0], 200);
        let shift = |by: f64| -> Vec<f64> { base.iter().map(|x| x + by).collect() };
        // ±0.2 by turns over 200 episodes: inside ±0.5, no impact shown.
        let tiny: Vec<f64> = base
            .iter()
            .enumerate()
            .map(|(i, x)| x + if i % 2 == 0 { 0.2 } else { -0.2 })
            .collect();
        let same = ("a".to_string(), tiny, base.clone());
        let j = no_impact(&[same.clone(), same.clone()]);
        assert_eq!(j.agrees, Agreement::Agrees, "{}", j.detail);
        // ±3 by turns over 10 episodes: no difference shown, no equivalence either.
        let wide: Vec<f64> = (0..10)
            .map(|i| 4.0 + if i % 2 == 0 { 3.0 } else { -3.0 })
            .collect();
        let undecided = ("b".to_string(), wide, vec![4.0; 10]);
        let j = no_impact(&[same.clone(), undecided]);
        assert_eq!(j.agrees, Agreement::Partly, "{}", j.detail);
        assert!(j.detail.contains("(undecided)"), "{}", j.detail);
        // A significant harm is an impact, as a gain is.
        let harm = ("c".to_string(), shift(-2.0), base.clone());
        let j = no_impact(&[same.clone(), harm]);
        assert_eq!(j.agrees, Agreement::Differs, "{}", j.detail);
        assert!(j.detail.contains("(harms)"), "{}", j.detail);
        let helps = ("d".to_string(), shift(2.0), base.clone());
        let j = no_impact(&[same, helps]);
        assert_eq!(j.agrees, Agreement::Differs, "{}", j.detail);
        assert!(j
            .detail
            .ends_with("an impact with 1 of 2, no impact shown with 1 of 2"));
    }

    /// The printed margin is the computed one. Ten differences of ±x by turns have mean 0
    /// and a t interval of ±2.262 · x/3: inside ±0.5 for x = 0.6 (±0.452), not for x = 0.75
    /// (±0.565).
    #[test]
    fn no_impact_margin_is_the_printed_one() {
        assert!(NO_IMPACT.statistic().contains("±0.5 hits"));
        let by = |x: f64| -> (String, Vec<f64>, Vec<f64>) {
            let d: Vec<f64> = (0..10).map(|i| if i % 2 == 0 { x } else { -x }).collect();
            ("x".to_string(), d, vec![0.0; 10])
        };
        assert_eq!(no_impact(&[by(0.6)]).agrees, Agreement::Agrees);
        assert_eq!(no_impact(&[by(0.75)]).agrees, Agreement::Partly);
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
}
