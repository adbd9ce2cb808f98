//! Rules for the learning experiments that are not curve shapes of their own: the DVN learns
//! (fig. 4.1) and the hyperparameter search (appendix A).

use super::{Agreement, Judged, Rule};
use crate::stats::{mean, t_interval, trim};

/// A seed has learnt when its last 50 episodes average this many hits more than its first 50.
const GAIN: f64 = 1.0;
/// Episodes at each end of the run whose hits are compared.
const ENDS: usize = 50;
/// A "fierce miss": an episode with at most this many hits …
const FIERCE: f64 = 2.0;
/// … among the last this many episodes.
const FIERCE_LAST: usize = 100;

/// Fig. 4.1's claim.
pub const LEARNS: Rule = Rule {
    id: "learns",
    claim: "fig. 4.1 \"illustrates how the training evolves with the number of episodes for DVN with the greedy one step search\" (thesis §4.1): the DVN learns on the small field, with fierce misses left in its curve",
    statistic: || {
        format!(
            "per seed: mean hits of the last {ENDS} episodes − of the first {ENDS}; (a) every seed gains ≥ {} hit; (b) the Student-t 95% interval of the seeds' mean gain lies above {} hit; (c) fierce misses remain: at least half of the seeds have an episode with ≤ {} hits among their last {FIERCE_LAST}. Agrees: all three; partly: (a) or (b) holds but not all three; differs: neither (a) nor (b)",
            trim(GAIN),
            trim(GAIN),
            trim(FIERCE)
        )
    },
};

/// The best cell the thesis names: learning rate, batch, hidden neurons.
const WINNER: (f32, usize, usize) = (0.001, 500, 64);

/// Appendix A's claim.
pub const HYPERPARAMETERS: Rule = Rule {
    id: "hyperparameters",
    claim: "\"the number of hidden neurons has the largest influence on the learning; in all figures, the accumulated hits is increased with increased number of hidden neurons. The batch size, on the other hand, can be seen to have a smaller impact. A clear winning candidate … a learning rate of 0.001, batch size of 500 and 64 hidden neurons\" (thesis appendix A)",
    statistic: || {
        format!(
            "total hits of one training run per cell; (a) the spread of the marginal means over hidden sizes exceeds that over batch sizes; (b) in every (lr, batch) line the largest hidden size collects more hits than the smallest; (c) the best cell is lr {}, batch {}, {} hidden. One seed per cell, as in the thesis: no interval. Agrees: all three; partly: one or two; differs: none",
            WINNER.0, WINNER.1, WINNER.2
        )
    },
};

/// [`LEARNS`]: each seed's hits per episode.
pub fn learns(seeds: &[Vec<f64>]) -> Judged {
    let gains: Vec<f64> = seeds
        .iter()
        .map(|h| {
            let k = h.len().min(ENDS);
            mean(&h[h.len() - k..]) - mean(&h[..k])
        })
        .collect();
    let every = !gains.is_empty() && gains.iter().all(|&g| g >= GAIN);
    let (lo, hi) = t_interval(&gains);
    let clear = lo > GAIN;
    let fierce = seeds
        .iter()
        .filter(|h| {
            h[h.len().saturating_sub(FIERCE_LAST)..]
                .iter()
                .any(|&x| x <= FIERCE)
        })
        .count();
    let misses = !seeds.is_empty() && 2 * fierce >= seeds.len();
    let agrees = match (every, clear, misses) {
        (true, true, true) => Agreement::Agrees,
        (false, false, _) => Agreement::Differs,
        _ => Agreement::Partly,
    };
    Judged {
        rule: LEARNS,
        agrees,
        detail: format!(
            "gain last {ENDS} − first {ENDS} per seed {} ({}): mean {:+.2} [{lo:.2}, {hi:.2}] ({}); fierce misses in the last {FIERCE_LAST} episodes of {fierce} of {} seeds ({})",
            gains
                .iter()
                .map(|g| format!("{g:+.2}"))
                .collect::<Vec<_>>()
                .join(", "),
            super::yes(every),
            mean(&gains),
            super::yes(clear),
            seeds.len(),
            super::yes(misses)
        ),
    }
}

/// One cell of the appendix-A grid: learning rate, batch, hidden neurons, total hits.
pub type Cell = (f32, usize, usize, f64);

/// The spread (max − min) of the marginal means of total hits over the levels of `key`.
pub fn spread(cells: &[Cell], key: &dyn Fn(&Cell) -> f64) -> f64 {
    let mut levels: Vec<f64> = cells.iter().map(key).collect();
    levels.sort_by(f64::total_cmp);
    levels.dedup();
    let means: Vec<f64> = levels
        .iter()
        .map(|&l| {
            mean(
                &cells
                    .iter()
                    .filter(|c| key(c) == l)
                    .map(|c| c.3)
                    .collect::<Vec<_>>(),
            )
        })
        .collect();
    means.iter().copied().fold(f64::NEG_INFINITY, f64::max)
        - means.iter().copied().fold(f64::INFINITY, f64::min)
}

/// [`HYPERPARAMETERS`] on the grid's cells.
pub fn hyperparameters(cells: &[Cell]) -> Judged {
    let s_batch = spread(cells, &|c| c.1 as f64);
    let s_hidden = spread(cells, &|c| c.2 as f64);
    let mut lines: Vec<(f32, usize)> = cells.iter().map(|c| (c.0, c.1)).collect();
    lines.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    lines.dedup();
    let rising = lines
        .iter()
        .filter(|&&(lr, batch)| {
            let line: Vec<&Cell> = cells.iter().filter(|c| c.0 == lr && c.1 == batch).collect();
            let lo = line.iter().min_by_key(|c| c.2);
            let hi = line.iter().max_by_key(|c| c.2);
            matches!((lo, hi), (Some(a), Some(b)) if b.2 > a.2 && b.3 > a.3)
        })
        .count();
    let best = cells.iter().max_by(|a, b| a.3.total_cmp(&b.3));
    let winner = best.is_some_and(|b| (b.0, b.1, b.2) == WINNER);
    let checks = [
        s_hidden > s_batch,
        !lines.is_empty() && rising == lines.len(),
        winner,
    ];
    let held = checks.iter().filter(|&&c| c).count();
    Judged {
        rule: HYPERPARAMETERS,
        agrees: match held {
            3 => Agreement::Agrees,
            0 => Agreement::Differs,
            _ => Agreement::Partly,
        },
        detail: format!(
            "spread over hidden {s_hidden:.0} vs over batch {s_batch:.0} total hits; more hidden → more hits in {rising} of {} lines; best cell {}",
            lines.len(),
            best.map_or("none".to_string(), |b| format!(
                "lr {}, batch {}, {} hidden ({} hits)",
                b.0, b.1, b.2, b.3
            ))
        ),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(from: f64, to: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|i| (from + (to - from) * i as f64 / (n - 1) as f64).round())
            .collect()
    }

    #[test]
    fn learns_needs_gains_on_every_seed_and_misses() {
        let with_misses = |mut h: Vec<f64>| {
            let n = h.len();
            h[n - 10] = 1.0;
            h
        };
        let good = vec![
            with_misses(ramp(0.0, 13.0, 400)),
            with_misses(ramp(1.0, 12.0, 400)),
            ramp(0.0, 14.0, 400),
        ];
        assert_eq!(learns(&good).agrees, Agreement::Agrees);
        // Learning but never missing: partly.
        let clean = vec![ramp(0.0, 13.0, 400), ramp(1.0, 12.0, 400)];
        assert_eq!(learns(&clean).agrees, Agreement::Partly);
        // One seed of five never learns: (a) fails, (b) still holds.
        let mut one_flat = good.clone();
        one_flat.push(good[0].clone());
        one_flat.push(vec![1.0; 400]);
        let j = learns(&one_flat);
        assert_eq!(j.agrees, Agreement::Partly, "{}", j.detail);
        // Every seed gains a hit, but too unevenly over three seeds for the interval: (b)
        // fails alone.
        let uneven = vec![
            with_misses(ramp(0.0, 2.0, 400)),
            with_misses(ramp(0.0, 2.4, 400)),
            with_misses(ramp(0.0, 10.0, 400)),
        ];
        let j = learns(&uneven);
        assert_eq!(j.agrees, Agreement::Partly, "{}", j.detail);
        assert!(
            j.detail.contains("(yes): mean") && j.detail.contains("] (no)"),
            "{}",
            j.detail
        );
        // Flat curves: differs.
        let flat = vec![vec![1.0; 400], ramp(1.0, 1.4, 400)];
        assert_eq!(learns(&flat).agrees, Agreement::Differs);
    }

    #[test]
    fn hyperparameters_checks_spread_monotony_and_winner() {
        let mut thesis = Vec::new();
        for lr in [0.01f32, 0.001, 0.0001] {
            for batch in [100usize, 500] {
                for hidden in [8usize, 32, 64] {
                    let mut hits = hidden as f64 * 10.0 + batch as f64 / 100.0;
                    if lr == 0.001 {
                        hits += 50.0;
                    }
                    thesis.push((lr, batch, hidden, hits));
                }
            }
        }
        let j = hyperparameters(&thesis);
        assert_eq!(j.agrees, Agreement::Agrees, "{}", j.detail);
        // Batch matters most and the best cell is elsewhere, but hidden still helps: partly.
        let batchy: Vec<Cell> = thesis
            .iter()
            .map(|&(lr, b, h, _)| (lr, b, h, b as f64 * 10.0 + h as f64))
            .collect();
        let j = hyperparameters(&batchy);
        assert_eq!(j.agrees, Agreement::Partly, "{}", j.detail);
        // More hidden neurons hurt everywhere and the winner is small: differs.
        let shrinking: Vec<Cell> = thesis
            .iter()
            .map(|&(lr, b, h, _)| (lr, b, h, 1000.0 - h as f64 * 10.0 + b as f64 * 2.0))
            .collect();
        assert_eq!(hyperparameters(&shrinking).agrees, Agreement::Differs);
    }
}
