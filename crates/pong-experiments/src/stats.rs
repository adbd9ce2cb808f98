//! Small statistics for the report: means, standard errors, 95% confidence intervals, and a
//! stable hash for "has this experiment's config changed".

/// Arithmetic mean (0 for no data).
pub fn mean(xs: &[f64]) -> f64 {
    if xs.is_empty() {
        return 0.0;
    }
    xs.iter().sum::<f64>() / xs.len() as f64
}

/// Sample standard deviation (ddof = 1; 0 for fewer than two values).
pub fn sd(xs: &[f64]) -> f64 {
    if xs.len() < 2 {
        return 0.0;
    }
    let m = mean(xs);
    (xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (xs.len() - 1) as f64).sqrt()
}

/// Standard error of the mean.
pub fn se(xs: &[f64]) -> f64 {
    sd(xs) / (xs.len().max(1) as f64).sqrt()
}

/// The 0.975 quantile of Student's t with `df` degrees of freedom (two-sided 95%), to 3
/// decimals up to 30 degrees of freedom: the confidence intervals in `docs/` were computed
/// with these rounded values.
pub fn t975(df: usize) -> f64 {
    use statrs::distribution::{ContinuousCDF, StudentsT};
    match df {
        0 => f64::NAN,
        // `new` fails only for df ≤ 0.
        1..=30 => StudentsT::new(0.0, 1.0, df as f64).map_or(f64::NAN, |t| {
            (t.inverse_cdf(0.975) * 1000.0).round() / 1000.0
        }),
        // Beyond 30 the normal quantile with the first-order correction is within 0.002, and
        // the full-scale intervals in `docs/full` were computed with it.
        _ => 1.960 + 2.4 / df as f64,
    }
}

/// Half-width of the 95% confidence interval of the mean (0 for fewer than two values).
pub fn ci95(xs: &[f64]) -> f64 {
    if xs.len() < 2 {
        0.0
    } else {
        t975(xs.len() - 1) * se(xs)
    }
}

/// The Student-t 95% interval of the mean of `xs`: mean ± t(0.975, n − 1) · se, valid for
/// small samples of roughly normal values (the seed-level comparisons, n = 3–10). `(x, x)` for
/// a single value, `(NaN, NaN)` for none.
pub fn t_interval(xs: &[f64]) -> (f64, f64) {
    match xs.len() {
        0 => (f64::NAN, f64::NAN),
        _ => (mean(xs) - ci95(xs), mean(xs) + ci95(xs)),
    }
}

/// The exact two-sided sign test of the differences `d`: the binomial probability, under
/// "positive and negative equally likely", of a split at least as uneven as the observed one
/// among the non-zero differences (1 when there are none).
pub fn sign_test_p(d: &[f64]) -> f64 {
    let plus = d.iter().filter(|&&x| x > 0.0).count();
    let n = plus + d.iter().filter(|&&x| x < 0.0).count();
    if n == 0 {
        return 1.0;
    }
    let k = plus.min(n - plus);
    // P(X ≤ k) for X ~ Binomial(n, 1/2), doubled and capped at 1.
    let mut term = 0.5f64.powi(n as i32);
    let mut tail = 0.0;
    for i in 0..=k {
        tail += term;
        term *= (n - i) as f64 / (i + 1) as f64;
    }
    (2.0 * tail).min(1.0)
}

/// The smallest true difference a paired comparison with these differences detects with 80%
/// power at two-sided 5%: (t(0.975, n − 1) + z(0.8)) · se. It tells how small an effect "no
/// effect shown" can rule out.
pub fn detectable_80(d: &[f64]) -> f64 {
    if d.len() < 2 {
        return f64::INFINITY;
    }
    (t975(d.len() - 1) + 0.841_621) * se(d)
}

/// A number for printed text: integers without a decimal point, others with up to 3 decimals
/// (1 → "1", 0.5 → "0.5", 87.5 → "87.5").
pub fn trim(v: f64) -> String {
    let s = format!("{v:.3}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The mean of one resample of `xs` (with replacement, `xs.len()` draws from `rng`).
fn resampled_mean(xs: &[f64], rng: &mut impl rand::Rng) -> f64 {
    let n = xs.len();
    let mut s = 0.0;
    for _ in 0..n {
        s += xs[((rng.next_u32() as u64 * n as u64) >> 32) as usize];
    }
    s / n as f64
}

/// The 2.5% and 97.5% quantiles of `v` (sorted here; not empty).
fn central_95(mut v: Vec<f64>) -> (f64, f64) {
    v.sort_by(f64::total_cmp);
    let at = |q: f64| v[((q * (v.len() - 1) as f64).round() as usize).min(v.len() - 1)];
    (at(0.025), at(0.975))
}

/// The percentile-bootstrap 95% interval of the mean of `xs` (`reps` resamples drawn with a
/// generator seeded by `seed`): the 2.5% and 97.5% quantiles of the resampled means. Means of
/// resamples lie between the smallest and the largest value, so the interval never leaves the
/// range the data can take. `(x, x)` for a single value, `(NaN, NaN)` for none.
pub fn bootstrap_mean_ci(xs: &[f64], reps: usize, seed: u64) -> (f64, f64) {
    use rand::SeedableRng;
    match xs.len() {
        0 => return (f64::NAN, f64::NAN),
        1 => return (xs[0], xs[0]),
        _ => {}
    }
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    central_95(
        (0..reps.max(1))
            .map(|_| resampled_mean(xs, &mut rng))
            .collect(),
    )
}

/// The percentile-bootstrap 95% interval of `mean(a) − mean(b)` for two independent samples
/// (each resampled on its own, `reps` times, from a generator seeded by `seed`). `(NaN, NaN)`
/// when either is empty.
pub fn bootstrap_diff_ci(a: &[f64], b: &[f64], reps: usize, seed: u64) -> (f64, f64) {
    use rand::SeedableRng;
    if a.is_empty() || b.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    central_95(
        (0..reps.max(1))
            .map(|_| resampled_mean(a, &mut rng) - resampled_mean(b, &mut rng))
            .collect(),
    )
}

/// The two-sided p-value of a paired sign-flip permutation test that the differences `d` have
/// mean 0: the share of `reps` random sign flips (from a generator seeded by `seed`) whose mean
/// is at least as far from 0 as the observed one, counting the observed itself (so never 0).
/// 1 for no differences or all of them 0.
pub fn sign_flip_p(d: &[f64], reps: usize, seed: u64) -> f64 {
    use rand::{Rng, SeedableRng};
    let observed = mean(d).abs();
    if d.is_empty() || d.iter().all(|&x| x == 0.0) {
        return 1.0;
    }
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
    let mut beyond = 1usize;
    for _ in 0..reps {
        let mut s = 0.0;
        for &x in d {
            s += if rng.next_u32() & 1 == 1 { x } else { -x };
        }
        // A relative tolerance, so that a flip summing to the observed mean counts.
        if (s / d.len() as f64).abs() >= observed * (1.0 - 1e-12) {
            beyond += 1;
        }
    }
    beyond as f64 / (reps + 1) as f64
}

/// Holm's step-down adjustment of the p-values `ps` of one family of comparisons: the k-th
/// smallest is multiplied by `m − k` (k from 0), kept at least the previous adjusted value, and
/// capped at 1; returned in the order given. A comparison is significant at 5% when its
/// adjusted p-value is below 0.05, which holds the chance of any false positive in the family
/// to 5%.
pub fn holm(ps: &[f64]) -> Vec<f64> {
    let m = ps.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| ps[a].total_cmp(&ps[b]));
    let mut adjusted = vec![0.0; m];
    let mut running = 0.0f64;
    for (k, &i) in order.iter().enumerate() {
        running = running.max((ps[i] * (m - k) as f64).min(1.0));
        adjusted[i] = running;
    }
    adjusted
}

pub use pong_agents::io::fnv1a;

/// Least-squares slope of `ys` against `0, 1, 2, …`.
pub fn slope(ys: &[f64]) -> f64 {
    let n = ys.len() as f64;
    if ys.len() < 2 {
        return 0.0;
    }
    let mx = (n - 1.0) / 2.0;
    let my = mean(ys);
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, y) in ys.iter().enumerate() {
        sxy += (i as f64 - mx) * (y - my);
        sxx += (i as f64 - mx).powi(2);
    }
    sxy / sxx
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Holm by hand: p = (0.01, 0.04, 0.03) with m = 3 → sorted 0.01·3 = 0.03, 0.03·2 = 0.06,
    /// 0.04·1 = 0.04 → kept monotone 0.06; in the given order (0.03, 0.06, 0.06).
    #[test]
    fn holm_adjusts_by_hand() {
        let a = holm(&[0.01, 0.04, 0.03]);
        for (got, want) in a.iter().zip([0.03, 0.06, 0.06]) {
            assert!((got - want).abs() < 1e-12, "{a:?}");
        }
        assert_eq!(holm(&[0.9, 0.8]), vec![1.0, 1.0]);
    }

    /// No differences: p = 1. Twelve equal positive differences: only the all-plus and
    /// all-minus flips reach the mean, 2/4096 of them, so p ≈ 1/2048. Mixed signs of a null
    /// effect: a large p.
    #[test]
    fn sign_flip_p_values() {
        assert_eq!(sign_flip_p(&[0.0; 10], 2000, 1), 1.0);
        let p = sign_flip_p(&[1.0; 12], 20_000, 1);
        assert!(p < 0.002, "{p}");
        let p = sign_flip_p(&[1.0, -1.0, 2.0, -2.0, 0.5, -0.5], 5000, 1);
        assert!(p > 0.5, "{p}");
    }

    #[test]
    fn summary_statistics_by_hand() {
        // Python: statistics.stdev([2, 4, 4, 4, 5, 5, 7, 9]) = 2.1380899352993947.
        let xs = [2.0, 4.0, 4.0, 4.0, 5.0, 5.0, 7.0, 9.0];
        assert_eq!(mean(&xs), 5.0);
        assert!((sd(&xs) - 2.138_089_935_299_394_7).abs() < 1e-12);
        assert!((se(&xs) - 2.138_089_935_299_394_7 / 8f64.sqrt()).abs() < 1e-12);
        // t(0.975, 7) = 2.365.
        assert!((ci95(&xs) - 2.365 * se(&xs)).abs() < 1e-12);
        assert_eq!(ci95(&[3.0]), 0.0);
        assert_eq!(sd(&[]), 0.0);
    }

    #[test]
    fn t_quantiles_approach_the_normal() {
        // scipy.stats.t.ppf(0.975, df) for df = 1…30, rounded to 3 decimals.
        const SCIPY: [f64; 30] = [
            12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228, 2.201, 2.179,
            2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086, 2.080, 2.074, 2.069, 2.064,
            2.060, 2.056, 2.052, 2.048, 2.045, 2.042,
        ];
        for (i, t) in SCIPY.iter().enumerate() {
            assert_eq!(t975(i + 1), *t, "df = {}", i + 1);
        }
        // scipy.stats.t.ppf(0.975, 60) = 2.000298, (0.975, 120) = 1.979930.
        assert!((t975(60) - 2.0003).abs() < 0.002);
        assert!((t975(120) - 1.9799).abs() < 0.002);
        assert!(t975(0).is_nan());
    }

    #[test]
    fn bootstrap_intervals_cover_the_mean_and_stay_in_range() {
        let xs = [0.0, 15.0, 15.0, 15.0, 14.0, 0.0, 15.0, 15.0];
        let (lo, hi) = bootstrap_mean_ci(&xs, 2000, 1);
        assert!(lo < mean(&xs) && mean(&xs) < hi, "{lo} {hi}");
        assert!(lo >= 0.0 && hi <= 15.0);
        assert_eq!(bootstrap_mean_ci(&[3.0, 3.0, 3.0], 500, 1), (3.0, 3.0));
        assert_eq!(bootstrap_mean_ci(&[4.0], 500, 1), (4.0, 4.0));
        assert!(bootstrap_mean_ci(&[], 500, 1).0.is_nan());
        // Same seed, same interval.
        assert_eq!(bootstrap_mean_ci(&xs, 2000, 1), (lo, hi));
        // For many values it approaches the normal interval mean ± 1.96·sd/√n: 400 values
        // alternating 0 and 10 (sd 5.006), so ± 0.4906.
        let ys: Vec<f64> = (0..400)
            .map(|i| if i % 2 == 0 { 0.0 } else { 10.0 })
            .collect();
        let (lo, hi) = bootstrap_mean_ci(&ys, 4000, 2);
        let half = (hi - lo) / 2.0;
        assert!((half - 1.96 * sd(&ys) / 20.0).abs() < 0.06, "{half}");
    }

    #[test]
    fn bootstrap_difference_of_independent_samples() {
        let a: Vec<f64> = (0..200).map(|i| (i % 3) as f64 + 1.0).collect(); // mean 2
        let b: Vec<f64> = (0..100).map(|i| (i % 3) as f64).collect(); // mean ~0.99
        let (lo, hi) = bootstrap_diff_ci(&a, &b, 2000, 3);
        let d = mean(&a) - mean(&b);
        assert!(lo < d && d < hi && lo > 0.5 && hi < 1.5, "{lo} {hi}");
        // Normal approximation: sd of each ≈ 0.82, se of the difference
        // √(0.818²/200 + 0.823²/100) = 0.1005 (Python statistics.stdev), so a half-width near 0.197.
        assert!(((hi - lo) / 2.0 - 0.197).abs() < 0.03, "{lo} {hi}");
        assert_eq!(bootstrap_diff_ci(&[2.0; 5], &[1.0; 7], 100, 1), (1.0, 1.0));
        assert!(bootstrap_diff_ci(&[], &[1.0], 100, 1).0.is_nan());
    }

    /// The review's numbers for fig. 4.5 against fig. 4.1 (episodes to MA50 ≥ 10, seed for
    /// seed): −2, −8, −60, −15, −5, whose Student-t interval it quoted as [−47.8, 11.8] and
    /// sign-test p as 0.0625. By hand (Python's `statistics`): mean −18, se 10.7191;
    /// −18 ± 2.776 · 10.7191 = (−47.76, 11.76) with t(0.975, 4) = 2.776 as in the quantile test
    /// below; two-sided sign test with 0 of 5 positive: 2 · (1/2)^5 = 0.0625.
    #[test]
    fn small_sample_interval_and_sign_test_by_hand() {
        let d = [-2.0, -8.0, -60.0, -15.0, -5.0];
        let (lo, hi) = t_interval(&d);
        assert!(
            (lo + 47.76).abs() < 0.01 && (hi - 11.76).abs() < 0.01,
            "{lo} {hi}"
        );
        assert!((sign_test_p(&d) - 0.0625).abs() < 1e-12);
        // 2 of 10 positive: 2 · (1 + 10 + 45) / 1024 = 0.109375; zeros do not count.
        let mixed = [
            1.0, 1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -1.0, -1.0, 0.0,
        ];
        assert!((sign_test_p(&mixed) - 0.109375).abs() < 1e-12);
        assert_eq!(sign_test_p(&[0.0, 0.0]), 1.0);
        assert_eq!(sign_test_p(&[1.0, -1.0]), 1.0);
        assert_eq!(t_interval(&[2.0]), (2.0, 2.0));
        // (2.776 + 0.8416) · se: se of d is 10.7191.
        assert!((detectable_80(&d) - 3.6176 * 10.7191).abs() < 0.01);
    }

    #[test]
    fn slope_of_a_line() {
        assert!((slope(&[1.0, 3.0, 5.0, 7.0]) - 2.0).abs() < 1e-12);
        assert_eq!(slope(&[4.0]), 0.0);
    }
}
