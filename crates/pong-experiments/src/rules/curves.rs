//! Rules on training curves (figs. 4.2, 4.5, 4.6, 4.9). They read each training seed's hits
//! per episode, in play order, and its moving average over [`WINDOW`] episodes (MA50).

use super::{list, of_checks, of_two, pct, yes, Judged, Rule};
use crate::stats::{mean, sign_test_p, t_interval, trim};
use pong_run::plot::moving_average;

/// Episodes in every moving average the curve rules read.
pub const WINDOW: usize = 50;
/// A seed rises when its plateau is this many hits above its first MA50.
const RISE: f64 = 1.0;
/// A seed keeps what it learnt when its last MA50 is at least this share of its plateau.
const KEEP: f64 = 0.8;
/// Performance is limited when a seed's plateau stays below this share of the hit cap.
const LIMIT: f64 = 0.8;
/// Forgetting needs a peak of at least this many hits …
const MIN_PEAK: f64 = 3.0;
/// … and a fall after it to at most this share of the peak: half of what was learnt, which
/// the stable curves of fig. 4.1 (dips of a third) do not show and a collapse does.
const FALL: f64 = 0.5;
/// A seed that forgot recovers when, after its trough, its MA50 climbs back to this share of
/// its peak.
const RECOVER: f64 = 0.8;
/// "Optimal performance": a plateau of at least this share of the hit cap.
const OPTIMUM: f64 = 0.85;
/// Fig. 4.5's learning speed: episodes until the MA50 first reaches this many hits.
const LEVEL: f64 = 10.0;
/// "Greatly improved": at least this share fewer episodes than fig. 4.1 needs.
const GREAT: f64 = 0.25;
/// "Almost completely gone": zero-hit episodes at most this share of the episodes …
const ZERO_SHARE: f64 = 0.01;
/// … and at most this share of fig. 4.1's.
const ZERO_RATIO: f64 = 0.25;
/// Zero-hit episodes are counted from this episode on (from the middle, for shorter runs).
const ZERO_FROM: usize = 150;
/// A trend after ε's decay compares two runs of at least this many episodes after ε reached
/// its floor; with fewer, no trend is measured.
const TREND_MIN: usize = 10;

/// One seed's moving average summarised: its plateau, and its deepest fall below an earlier
/// peak of at least [`MIN_PEAK`] hits (a seed that collapses and later climbs higher still
/// forgot).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CurveStats {
    /// First value.
    pub first: f64,
    /// Last value.
    pub last: f64,
    /// The plateau: the highest value.
    pub peak: f64,
    /// Where the plateau is (index).
    pub peak_at: usize,
    /// The peak the deepest fall starts from (0 if no value reaches [`MIN_PEAK`]).
    pub fall_from: f64,
    /// The lowest value after that peak, as a share of it (1: no fall).
    pub trough_after_peak: f64,
    /// Where that trough is (index).
    pub trough_at: usize,
    /// The highest value after that trough, as a share of the peak the fall starts from.
    pub back_to: f64,
}

impl CurveStats {
    /// Of a moving average.
    pub fn of(ma: &[f64]) -> Self {
        let (mut peak, mut peak_at) = (f64::NEG_INFINITY, 0);
        let (mut running, mut fall_from, mut trough, mut trough_at) = (0.0f64, 0.0, 1.0, 0);
        for (i, &y) in ma.iter().enumerate() {
            if y > peak {
                (peak, peak_at) = (y, i);
            }
            running = running.max(y);
            if running >= MIN_PEAK && y / running < trough {
                (fall_from, trough, trough_at) = (running, y / running, i);
            }
        }
        let back = ma
            .get(trough_at..)
            .unwrap_or(&[])
            .iter()
            .copied()
            .fold(f64::NEG_INFINITY, f64::max);
        CurveStats {
            first: ma.first().copied().unwrap_or(0.0),
            last: ma.last().copied().unwrap_or(0.0),
            peak,
            peak_at,
            fall_from,
            trough_after_peak: trough,
            trough_at,
            back_to: if fall_from > 0.0 {
                back / fall_from
            } else {
                1.0
            },
        }
    }

    /// Of hits per episode, through their MA50.
    pub fn of_hits(hits: &[f64]) -> Self {
        Self::of(&moving_average(hits, WINDOW))
    }

    /// Its plateau lies [`RISE`] hits above its start.
    pub fn rises(&self) -> bool {
        self.peak >= self.first + RISE
    }

    /// Ends at ≥ [`KEEP`] of its plateau.
    pub fn keeps(&self) -> bool {
        self.last >= KEEP * self.peak
    }

    /// Falls to ≤ [`FALL`] of an earlier peak of ≥ [`MIN_PEAK`] hits.
    pub fn forgets(&self) -> bool {
        self.fall_from >= MIN_PEAK && self.trough_after_peak <= FALL
    }

    /// Forgets, and climbs back to ≥ [`RECOVER`] of its peak after the trough.
    pub fn recovers(&self) -> bool {
        self.forgets() && self.back_to >= RECOVER
    }
}

/// Fig. 4.2's claim.
pub const STEADY_LIMITED: Rule = Rule {
    id: "steady-limited",
    claim: "\"the performance is steadily increasing but also limited\" (thesis §4.1, fig. 4.2)",
    statistic: || {
        format!(
            "per seed, on its MA{WINDOW} (the moving average of {WINDOW} episodes' hits): it rises when its plateau (the MA{WINDOW}'s highest value) is ≥ its first value + {} hit, keeps when its last value is ≥ {} of its plateau, and is limited when its plateau is < {} of the hit cap. Steady: every seed rises and keeps; limited: every seed is limited. Agrees: steady and limited; partly: one of the two; differs: neither",
            trim(RISE),
            pct(KEEP),
            pct(LIMIT)
        )
    },
};

/// [`STEADY_LIMITED`] on each seed's hits per episode, hit cap `cap`.
pub fn steady_limited(hits: &[Vec<f64>], cap: f64) -> Judged {
    let stats: Vec<CurveStats> = hits.iter().map(|h| CurveStats::of_hits(h)).collect();
    let steady = !stats.is_empty() && stats.iter().all(|s| s.rises() && s.keeps());
    let limited_seed = |s: &CurveStats| s.peak < LIMIT * cap;
    let limited = !stats.is_empty() && stats.iter().all(limited_seed);
    let per_seed = stats
        .iter()
        .map(|s| {
            let mut flags = Vec::new();
            if !s.rises() {
                flags.push("does not rise");
            }
            if !s.keeps() {
                flags.push("collapses");
            }
            if !limited_seed(s) {
                flags.push("not limited");
            }
            format!(
                "{:.2} → plateau {:.2} → {:.2}{}",
                s.first,
                s.peak,
                s.last,
                if flags.is_empty() {
                    String::new()
                } else {
                    format!(" ({})", flags.join(", "))
                }
            )
        })
        .collect::<Vec<_>>()
        .join("; ");
    Judged {
        rule: STEADY_LIMITED,
        agrees: of_two(steady, limited),
        detail: format!(
            "per seed MA{WINDOW} first → plateau → last: {per_seed}; steady: {}; limited (plateaus below {:.1} = {} of the cap {cap}): {}",
            yes(steady),
            LIMIT * cap,
            pct(LIMIT),
            yes(limited)
        ),
    }
}

/// Fig. 4.5's claim, against fig. 4.1.
pub const SEARCH_HELPS_TRAINING: Rule = Rule {
    id: "search-helps-training",
    claim: "\"both the amount of training episodes required and training performance is greatly improved. The sequences with zero hits are almost completely gone\" (thesis §5, fig. 4.5 against fig. 4.1)",
    statistic: || {
        format!(
            "paired by training seed against fig. 4.1 over the episodes both ran, each paired difference with a Student-t 95% interval over seeds (per-seed values and an exact sign test's p printed): (a) greatly sooner: the episodes until the MA{WINDOW} first reaches {} hits (all of them for a seed that never does) fall, the interval below 0 and the mean fall ≥ {} of fig. 4.1's mean; (b) better: more hits in the last {WINDOW} of those episodes, the interval above 0; (c) zero-hit episodes almost gone: from episode {ZERO_FROM} on (from the middle, for shorter runs) at most {} of the episodes and at most {} of fig. 4.1's share. Agrees: all three; partly: one or two; differs: none",
            trim(LEVEL),
            pct(GREAT),
            pct(ZERO_SHARE),
            pct(ZERO_RATIO)
        )
    },
};

/// Episodes until the MA50 of `hits` first reaches `level` (all of them if never).
fn episodes_to(hits: &[f64], level: f64) -> f64 {
    moving_average(hits, WINDOW)
        .iter()
        .position(|&m| m >= level)
        .map_or(hits.len(), |i| i + 1) as f64
}

/// A paired difference over seeds, one line: per-seed values, mean, t interval, sign test.
fn paired(d: &[f64], digits: usize) -> (String, (f64, f64)) {
    let (lo, hi) = t_interval(d);
    (
        format!(
            "{:+.digits$} [{lo:.digits$}, {hi:.digits$}] (per seed {}; sign test p = {:.3})",
            mean(d),
            list(d, |x| format!("{x:+.digits$}")),
            sign_test_p(d)
        ),
        (lo, hi),
    )
}

/// [`SEARCH_HELPS_TRAINING`]: hits per episode of each training seed with search (`with`) and
/// of the same seeds without (`without`, fig. 4.1).
pub fn search_helps_training(with: &[Vec<f64>], without: &[Vec<f64>]) -> Judged {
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
    let sooner = diff(&|h| episodes_to(h, LEVEL));
    let base = mean(
        &pairs
            .iter()
            .map(|(_, b)| episodes_to(b, LEVEL))
            .collect::<Vec<_>>(),
    );
    let tail = |h: &[f64]| mean(&h[h.len().saturating_sub(WINDOW)..]);
    let better = diff(&tail);
    let zeros = |h: &[f64]| {
        let from = ZERO_FROM.min(h.len() / 2);
        let rest = &h[from..];
        rest.iter().filter(|&&x| x == 0.0).count() as f64 / rest.len().max(1) as f64
    };
    let z_with = mean(&pairs.iter().map(|(a, _)| zeros(a)).collect::<Vec<_>>());
    let z_without = mean(&pairs.iter().map(|(_, b)| zeros(b)).collect::<Vec<_>>());
    let (s_line, (_, s_hi)) = paired(&sooner, 0);
    let (b_line, (b_lo, _)) = paired(&better, 2);
    let checks = [
        s_hi < 0.0 && -mean(&sooner) >= GREAT * base,
        b_lo > 0.0,
        z_with <= ZERO_SHARE && z_with <= ZERO_RATIO * z_without,
    ];
    Judged {
        rule: SEARCH_HELPS_TRAINING,
        agrees: of_checks(&checks),
        detail: format!(
            "{} seeds: episodes to MA{WINDOW} ≥ {} {s_line}, against fig. 4.1's {base:.0} (a fall of ≥ {:.0} needed) ({}); last-{WINDOW} hits {b_line} ({}); zero-hit episodes from episode {ZERO_FROM} {:.1}% vs {:.1}% ({})",
            pairs.len(),
            trim(LEVEL),
            GREAT * base,
            yes(checks[0]),
            yes(checks[1]),
            100.0 * z_with,
            100.0 * z_without,
            yes(checks[2])
        ),
    }
}

/// Fig. 4.6's claim.
pub const OPTIMUM_FORGET_RECOVER: Rule = Rule {
    id: "optimum-forget-recover",
    claim: "\"optimal performance is reached after about 300 episodes. Then some catastrophic forgetting appears and after that the algorithm approaches the optimum for the weights again\" (thesis §4.2, fig. 4.6)",
    statistic: || {
        format!(
            "per seed, on its MA{WINDOW}: (a) optimum: its plateau (highest value) is ≥ {} of the hit cap; (b) forgetting: after some peak of ≥ {} hits it falls to ≤ {} of that peak; (c) recovery: after the deepest such fall it climbs back to ≥ {} of the peak it fell from. Each part holds when at least half of the seeds show it ((c): half of the seeds that forget; none forgetting fails it). Agrees: all three; partly: one or two; differs: none",
            pct(OPTIMUM),
            trim(MIN_PEAK),
            pct(FALL),
            pct(RECOVER)
        )
    },
};

/// [`OPTIMUM_FORGET_RECOVER`] on each seed's hits per episode, hit cap `cap`.
pub fn optimum_forget_recover(hits: &[Vec<f64>], cap: f64) -> Judged {
    let stats: Vec<CurveStats> = hits.iter().map(|h| CurveStats::of_hits(h)).collect();
    let n = stats.len();
    let optimal = stats.iter().filter(|s| s.peak >= OPTIMUM * cap).count();
    let forget = stats.iter().filter(|s| s.forgets()).count();
    let recover = stats.iter().filter(|s| s.recovers()).count();
    let checks = [
        n > 0 && 2 * optimal >= n,
        n > 0 && 2 * forget >= n,
        forget > 0 && 2 * recover >= forget,
    ];
    Judged {
        rule: OPTIMUM_FORGET_RECOVER,
        agrees: of_checks(&checks),
        detail: format!(
            "per seed plateau @ episode, deepest fall (share of the peak it fell from @ episode), highest after it (share of that peak): {}; optimum (≥ {:.2}) in {optimal} of {n} ({}); forgetting in {forget} of {n} ({}); recovery in {recover} of {forget} ({})",
            stats
                .iter()
                .map(|s| format!(
                    "{:.2} @ {}, {:.0}% @ {}, {:.0}%",
                    s.peak,
                    s.peak_at,
                    100.0 * s.trough_after_peak,
                    s.trough_at,
                    100.0 * s.back_to
                ))
                .collect::<Vec<_>>()
                .join("; "),
            OPTIMUM * cap,
            yes(checks[0]),
            yes(checks[1]),
            yes(checks[2])
        ),
    }
}

/// Fig. 4.9's claim.
pub const TREND_AND_FORGETTING: Rule = Rule {
    id: "trend-and-forgetting",
    claim: "\"the trend is pointing upwards but also that there is a lot of catastrophic forgetting\" (thesis §4.4, fig. 4.9)",
    statistic: || {
        format!(
            "(a) trend upwards once exploration has decayed: per seed, mean hits of the last w episodes − of the first w after ε reaches its floor (w = {WINDOW}, or half the episodes after the floor if fewer; fewer than {} after the floor: not measured, fails), a Student-t 95% interval over seeds above 0; (b) a lot of forgetting: at least half of the seeds' MA{WINDOW}, after some peak of ≥ {} hits, fall to ≤ {} of that peak. Agrees: both; partly: one; differs: neither",
            2 * TREND_MIN,
            trim(MIN_PEAK),
            pct(FALL)
        )
    },
};

/// [`TREND_AND_FORGETTING`] on each seed's hits per episode and the run's ε per episode.
pub fn trend_and_forgetting(hits: &[Vec<f64>], epsilon: &[f64]) -> Judged {
    let floor_value = epsilon.iter().copied().fold(f64::INFINITY, f64::min);
    let floor = epsilon
        .iter()
        .position(|&e| e <= floor_value)
        .unwrap_or(epsilon.len());
    let n = hits.iter().map(Vec::len).min().unwrap_or(0);
    let after = n.saturating_sub(floor);
    let (trend, trend_line) = if after < 2 * TREND_MIN || hits.is_empty() {
        (
            false,
            format!(
                "trend not measured: {after} episodes after ε reaches its floor at episode {floor}"
            ),
        )
    } else {
        let w = WINDOW.min(after / 2);
        let d: Vec<f64> = hits
            .iter()
            .map(|h| mean(&h[n - w..n]) - mean(&h[floor..floor + w]))
            .collect();
        let (line, (lo, _)) = paired(&d, 2);
        (
            lo > 0.0,
            format!("last {w} − first {w} episodes after ε's floor (episode {floor}): {line}"),
        )
    };
    let stats: Vec<CurveStats> = hits.iter().map(|h| CurveStats::of_hits(h)).collect();
    let forget = stats.iter().filter(|s| s.forgets()).count();
    let forgets = !stats.is_empty() && 2 * forget >= stats.len();
    Judged {
        rule: TREND_AND_FORGETTING,
        agrees: of_two(trend, forgets),
        detail: format!(
            "{trend_line} ({}); {forget} of {} seeds forget (deepest fall of the MA{WINDOW}, as a share of the peak it fell from: {}) ({})",
            yes(trend),
            stats.len(),
            stats
                .iter()
                .map(|s| format!("{:.0}% of {:.2}", 100.0 * s.trough_after_peak, s.fall_from))
                .collect::<Vec<_>>()
                .join(", "),
            yes(forgets)
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rules::Agreement;

    /// Hits per episode that go linearly from `a` to `b` over `n` episodes (not rounded, so
    /// the MA50 follows the ramp after its first 50 episodes).
    fn ramp(a: f64, b: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| a + (b - a) * i as f64 / (n - 1).max(1) as f64)
            .collect()
    }

    fn then(mut a: Vec<f64>, b: Vec<f64>) -> Vec<f64> {
        a.extend(b);
        a
    }

    #[test]
    fn steady_limited_checks_each_part() {
        let steady_low = vec![
            ramp(0.2, 4.0, 400),
            ramp(0.5, 5.0, 400),
            ramp(0.1, 3.5, 400),
        ];
        let j = steady_limited(&steady_low, 15.0);
        assert_eq!(j.agrees, Agreement::Agrees, "{}", j.detail);
        // Fig. 4.2 as measured: seeds rising near the cap and collapsing. Neither steady nor
        // limited: the plateau, not the final average after a collapse, decides "limited".
        let collapsing = vec![
            ramp(0.2, 1.1, 500),
            then(ramp(0.2, 14.7, 300), ramp(14.7, 2.2, 200)),
            then(ramp(0.3, 12.7, 300), ramp(12.7, 6.0, 200)),
        ];
        let j = steady_limited(&collapsing, 15.0);
        assert_eq!(j.agrees, Agreement::Differs, "{}", j.detail);
        assert!(j.detail.contains("collapses") && j.detail.contains("not limited"));
        // Limited but not steady (a collapse below the limit): partly.
        let low_collapse = vec![then(ramp(0.0, 8.0, 300), ramp(8.0, 2.0, 200)); 2];
        let j = steady_limited(&low_collapse, 15.0);
        assert_eq!(j.agrees, Agreement::Partly, "{}", j.detail);
        // Steady to the cap: steady, not limited: partly.
        let top = vec![ramp(0.0, 14.9, 400); 3];
        assert_eq!(steady_limited(&top, 15.0).agrees, Agreement::Partly);
        // Flat curves do not rise.
        let flat = vec![vec![2.0; 200]; 2];
        let j = steady_limited(&flat, 15.0);
        assert!(j.detail.contains("does not rise"), "{}", j.detail);
        assert_eq!(j.agrees, Agreement::Partly);
    }

    /// The printed limit is the computed one: a plateau just under 80% of the cap is limited,
    /// just over is not.
    #[test]
    fn steady_limited_threshold_is_the_printed_one() {
        assert!(STEADY_LIMITED.statistic().contains("< 80% of the hit cap"));
        let under = vec![then(ramp(0.0, 11.9, 200), vec![11.9; 100])];
        let over = vec![then(ramp(0.0, 12.1, 200), vec![12.1; 100])];
        assert_eq!(steady_limited(&under, 15.0).agrees, Agreement::Agrees);
        assert_eq!(steady_limited(&over, 15.0).agrees, Agreement::Partly);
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
    fn search_helps_training_fails_each_check_alone() {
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
        let j = search_helps_training(&good, &thesis41);
        assert_eq!(j.agrees, Agreement::Agrees, "{}", j.detail);
        assert!(j.detail.contains("sign test p"), "{}", j.detail);
        // (c) fails: sooner, but as many zero-hit episodes.
        let zeros = vec![
            learner(100, 400, 12),
            learner(120, 400, 10),
            learner(90, 400, 15),
        ];
        let j = search_helps_training(&zeros, &thesis41);
        assert!(j.detail.ends_with("(no)"), "{}", j.detail);
        assert_eq!(j.agrees, Agreement::Partly, "{}", j.detail);
        // (a) fails on size: sooner on every seed, but by less than 25%.
        let slightly = vec![
            learner(270, 400, 0),
            learner(250, 400, 0),
            learner(290, 400, 0),
        ];
        let j = search_helps_training(&slightly, &thesis41);
        assert!(j.detail.contains("needed) (no)"), "{}", j.detail);
        // (a) fails on noise: every seed sooner, by more than 25% on average, but by very
        // different amounts (two seeds by ~150 episodes, three by ~7): the t interval over
        // the five seeds reaches above 0.
        let base: Vec<Vec<f64>> = [300, 300, 300, 300, 300]
            .iter()
            .map(|&a| learner(a, 500, 0))
            .collect();
        let noisy: Vec<Vec<f64>> = [100, 290, 290, 290, 60]
            .iter()
            .map(|&a| learner(a, 500, 0))
            .collect();
        let j = search_helps_training(&noisy, &base);
        assert!(j.detail.contains("needed) (no)"), "{}", j.detail);
        // (b) fails: the same curves end no better; all three fail: differs.
        assert_eq!(
            search_helps_training(&thesis41, &thesis41).agrees,
            Agreement::Differs
        );
        // Runs of different lengths are compared over the episodes both ran.
        let short: Vec<Vec<f64>> = good.iter().map(|h| h[..100].to_vec()).collect();
        let j = search_helps_training(&short, &thesis41);
        assert!(j.detail.starts_with("3 seeds"), "{}", j.detail);
    }

    #[test]
    fn optimum_forget_recover_checks_each_part() {
        let thesis = then(
            ramp(0.0, 15.0, 300),
            then(ramp(15.0, 4.0, 60), ramp(4.0, 14.5, 140)),
        );
        let j = optimum_forget_recover(&[thesis.clone(), thesis.clone()], 15.0);
        assert_eq!(j.agrees, Agreement::Agrees, "{}", j.detail);
        // No recovery: the seeds bottom out at the end.
        let down = then(ramp(0.0, 15.0, 300), ramp(15.0, 4.0, 200));
        let j = optimum_forget_recover(&[down.clone(), down], 15.0);
        assert_eq!(j.agrees, Agreement::Partly, "{}", j.detail);
        assert!(
            j.detail.ends_with("recovery in 0 of 2 (no)"),
            "{}",
            j.detail
        );
        // Never near the optimum, never forgetting: differs.
        let low = ramp(0.0, 9.0, 400);
        let j = optimum_forget_recover(&[low.clone(), low], 15.0);
        assert_eq!(j.agrees, Agreement::Differs, "{}", j.detail);
        // Optimal and stable: only (a).
        let stable = ramp(0.0, 14.5, 400);
        assert_eq!(
            optimum_forget_recover(&[stable], 15.0).agrees,
            Agreement::Partly
        );
    }

    fn decaying(n: usize, floor_at: usize) -> Vec<f64> {
        (0..n)
            .map(|i| (1.0 - i as f64 / floor_at as f64).max(0.05))
            .collect()
    }

    #[test]
    fn trend_is_measured_after_epsilon_decays() {
        let eps = decaying(400, 200);
        // Rises during exploration, then flat: no trend once ε has decayed.
        let early = then(ramp(0.0, 8.0, 150), vec![8.0; 250]);
        let wobble = |h: &[f64], k: usize| -> Vec<f64> {
            h.iter()
                .enumerate()
                .map(|(i, x)| x + if (i + k).is_multiple_of(2) { 0.5 } else { -0.5 })
                .collect()
        };
        let flat_after = vec![wobble(&early, 0), wobble(&early, 1), early.clone()];
        let j = trend_and_forgetting(&flat_after, &eps);
        assert_eq!(j.agrees, Agreement::Differs, "{}", j.detail);
        // Still rising after the floor, with collapses: agrees.
        let rising = |top: f64| {
            then(
                ramp(0.0, 10.0, 150),
                then(vec![0.0; 60], ramp(2.0, top, 190)),
            )
        };
        let up = vec![rising(12.0), rising(13.0), rising(11.0)];
        let j = trend_and_forgetting(&up, &eps);
        assert_eq!(j.agrees, Agreement::Agrees, "{}", j.detail);
        // Too few episodes after the floor: the trend is not measured.
        let short_eps = decaying(210, 200);
        let short: Vec<Vec<f64>> = up.iter().map(|h| h[..210].to_vec()).collect();
        let j = trend_and_forgetting(&short, &short_eps);
        assert!(j.detail.starts_with("trend not measured"), "{}", j.detail);
        assert_eq!(j.agrees, Agreement::Partly, "{}", j.detail);
    }

    /// Fig. 4.1-like curves (a rise to ~12, dips of a third) are stable; collapses to a few
    /// hits are forgetting.
    #[test]
    fn forgetting_separates_dips_from_collapses() {
        let stable = then(
            ramp(0.5, 12.0, 250),
            then(ramp(12.0, 7.5, 50), ramp(7.5, 12.5, 100)),
        );
        assert!(!CurveStats::of(&stable).forgets());
        let collapsing = then(
            ramp(0.5, 14.0, 250),
            then(ramp(14.0, 3.0, 50), ramp(3.0, 13.0, 100)),
        );
        let s = CurveStats::of(&collapsing);
        assert!(s.forgets() && s.recovers(), "{s:?}");
        // A curve that never learns cannot forget.
        assert!(!CurveStats::of(&ramp(0.5, 2.0, 100)).forgets());
    }
}
