//! Rules for the search experiments: random rollouts alone (figs. 4.3, 4.4), the DVN's gain
//! over the horizon (fig. 4.7) and the fail-state network's impact (thesis §4.7).

use super::{Agreement, Judged, Rule};
use crate::stats::{bootstrap_diff_ci, bootstrap_mean_ci, mean};

/// How far two averages of hits per episode may be apart and still count as "the same": half a
/// hit, which is half of the thesis's "about 1 hit".
const SAME: f64 = 0.5;

/// Fig. 4.3's claim.
pub const FLAT_ABOUT_ONE: Rule = Rule {
    id: "flat-about-one",
    claim: "\"It is clear from the flat averaging curve in figure 4.3 that no learning is present\" (thesis §4.2) and \"the average number of hits fluctuates around 1\" (§5)",
    statistic: "hits per episode; flat: the bootstrap 95% CI of (mean of the second half − mean of the first half) lies inside ±0.5 hits; about one: the bootstrap 95% CI of the mean lies inside [0.5, 1.5]. Agrees: both; partly: one; differs: neither",
};

/// Fig. 4.4's claim, against fig. 4.3.
pub const SIMILAR_AVERAGE: Rule = Rule {
    id: "similar-average",
    claim: "\"a search horizon of 20 is required in order to get a similar average as in figure 4.3\" (thesis §4.2, fig. 4.4)",
    statistic: "bootstrap 95% CI of mean hits per episode, fig. 4.4 − fig. 4.3 (independent episodes). Agrees: inside ±0.5 hits (shown similar); partly: contains 0 but reaches past ±0.5 (no difference shown, similarity not shown either); differs: excludes 0 and is not inside ±0.5",
};

/// Fig. 4.7's claim.
pub const DVN_SHORTENS_HORIZON: Rule = Rule {
    id: "dvn-shortens-horizon",
    claim: "\"a great improvement already at a search depth of three when combining the DVN with the Random rollout search. At a search depth of around 10 the performance is roughly optimal\"; RR alone: \"optimal performance is achieved already at a search depth of around 30\" (thesis §5, fig. 4.7)",
    statistic: "same episodes for both lines; (a) at the smallest horizon ≥ 3 the bootstrap 95% CI of the paired per-episode difference RR + DVN − RR lies above 0; (b) RR + DVN first reaches a mean of ≥ 14 of 15 hits at a horizon ≤ 15; (c) RR alone first does at a horizon in [20, 45] (\"around 30\" within a factor 1.5). Agrees: all three; partly: one or two; differs: none",
};

/// Thesis §4.7's claim on the faithful fail-state network.
pub const NO_IMPACT: Rule = Rule {
    id: "no-impact",
    claim: "\"The implementation of the F-Network was not very successful, or at least not successful enough to make an impact\" (thesis §4.7)",
    statistic: "for each search agent, the paired per-episode hit difference (pruned by the faithful F − unpruned, same episodes) with a bootstrap 95% CI; pruning has an impact with an agent when the CI lies above 0. Agrees: impact with no agent; partly: with fewer than half of them; differs: with half or more",
};

/// [`FLAT_ABOUT_ONE`] on hits per episode in play order.
pub fn flat_about_one(hits: &[f64], seed: u64) -> Judged {
    let (a, b) = hits.split_at(hits.len() / 2);
    let (d_lo, d_hi) = bootstrap_diff_ci(b, a, 2000, seed);
    let flat = d_lo >= -SAME && d_hi <= SAME;
    let (lo, hi) = bootstrap_mean_ci(hits, 2000, seed ^ 1);
    let about_one = lo >= 1.0 - SAME && hi <= 1.0 + SAME;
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
    let at3 = points.iter().find(|p| p.horizon >= 3);
    let gain = at3.map(|p| {
        let d: Vec<f64> = p.dvn.iter().zip(p.rr).map(|(a, b)| a - b).collect();
        (p.horizon, mean(&d), bootstrap_mean_ci(&d, 2000, seed))
    });
    let early = gain.is_some_and(|(_, _, (lo, _))| lo > 0.0);
    let first = |pick: &dyn Fn(&HorizonPoint) -> f64| {
        points.iter().find(|p| pick(p) >= 14.0).map(|p| p.horizon)
    };
    let d_dvn = first(&|p| mean(p.dvn));
    let d_rr = first(&|p| mean(p.rr));
    let checks = [
        early,
        d_dvn.is_some_and(|d| d <= 15),
        d_rr.is_some_and(|d| (20..=45).contains(&d)),
    ];
    let held = checks.iter().filter(|&&c| c).count();
    let show = |d: Option<u32>| d.map_or("never".to_string(), |d| d.to_string());
    let yes = |c: bool| if c { "yes" } else { "no" };
    Judged {
        rule: DVN_SHORTENS_HORIZON,
        agrees: match held {
            3 => Agreement::Agrees,
            0 => Agreement::Differs,
            _ => Agreement::Partly,
        },
        detail: format!(
            "{} ({}); first D with ≥ 14 hits: RR + DVN {} ({}), RR {} ({})",
            match gain {
                Some((h, m, (lo, hi))) =>
                    format!("gain of the DVN at D = {h} {m:+.2} [{lo:.2}, {hi:.2}]"),
                None => "no horizon ≥ 3".to_string(),
            },
            yes(checks[0]),
            show(d_dvn),
            yes(checks[1]),
            show(d_rr),
            yes(checks[2])
        ),
    }
}

/// [`NO_IMPACT`]: per agent, its name and the per-episode hits pruned and unpruned (paired).
pub fn no_impact(agents: &[(String, Vec<f64>, Vec<f64>)], seed: u64) -> Judged {
    let mut helped = Vec::new();
    let mut cells = Vec::new();
    for (k, (name, pruned, plain)) in agents.iter().enumerate() {
        let d: Vec<f64> = pruned.iter().zip(plain).map(|(a, b)| a - b).collect();
        let (lo, hi) = bootstrap_mean_ci(&d, 2000, seed ^ k as u64);
        if lo > 0.0 {
            helped.push(name.clone());
        }
        cells.push(format!("{name} {:+.2} [{lo:.2}, {hi:.2}]", mean(&d)));
    }
    let n = agents.len();
    let agrees = if helped.is_empty() {
        Agreement::Agrees
    } else if 2 * helped.len() < n {
        Agreement::Partly
    } else {
        Agreement::Differs
    };
    Judged {
        rule: NO_IMPACT,
        agrees,
        detail: format!(
            "pruned − unpruned hits: {}; an impact with {} of {n}",
            cells.join("; "),
            helped.len()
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
    fn no_impact_counts_agents_that_pruning_helps() {
        let base = eps(&[3.0, 4.0, 5.0], 30);
        let plus2: Vec<f64> = base.iter().map(|x| x + 2.0).collect();
        let noise: Vec<f64> = base
            .iter()
            .enumerate()
            .map(|(i, x)| x + if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        let same = ("a".to_string(), noise.clone(), base.clone());
        let helps = ("b".to_string(), plus2, base.clone());
        assert_eq!(
            no_impact(&[same.clone(), same.clone()], 1).agrees,
            Agreement::Agrees
        );
        assert_eq!(
            no_impact(&[same.clone(), same.clone(), helps.clone()], 1).agrees,
            Agreement::Partly
        );
        let j = no_impact(&[same, helps.clone(), helps], 1);
        assert_eq!(j.agrees, Agreement::Differs, "{}", j.detail);
        assert!(j.detail.ends_with("an impact with 2 of 3"), "{}", j.detail);
    }
}
