//! Does fail-state pruning pay? RR + DVN on a game (the slow racket, double pong) over a sweep of frame budgets, with
//! no pruning and with each pruning mode, paired over the same episode seeds.

use crate::common::{eval, quoted, spent, SPENT_COLUMNS};
use crate::experiment::Io;
use pong_agents::spec::{Prune, PruneConfig, RolloutAgentConfig};
use pong_agents::{AgentConfig, Budget, EvalReport, RolloutConfig};
use pong_env::Game;
use pong_run::files::write_text;
use pong_run::plot::{write_chart, Chart, Series};
use pong_run::Models;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// Mean and standard error of the per-episode hit differences `a − b` (same seeds).
pub fn paired_diff(a: &EvalReport, b: &EvalReport) -> (f64, f64) {
    let d: Vec<f64> = a
        .episodes
        .iter()
        .zip(&b.episodes)
        .map(|(x, y)| x.hits as f64 - y.hits as f64)
        .collect();
    let n = d.len() as f64;
    let mean = d.iter().sum::<f64>() / n;
    let var = d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (mean, (var / n).sqrt())
}

/// The largest saving `1 − f / f_base(h)` over the points `(f, h)` of `pruned`, where
/// `f_base(h)` is the frames the `base` curve needs for `h` hits: linear between its points,
/// after making it monotone (the best hits at up to that many frames). Only levels where the
/// base curve still rises count: above its first point and more than 0.5 below its best (on
/// the plateau any noise would pass for a saving). Returns the saving and its hit level.
pub fn frames_saved(base: &[(f64, f64)], pruned: &[(f64, f64)]) -> Option<(f64, f64)> {
    let mut curve: Vec<(f64, f64)> = base.to_vec();
    curve.sort_by(|a, b| a.0.total_cmp(&b.0));
    for i in 1..curve.len() {
        curve[i].1 = curve[i].1.max(curve[i - 1].1);
    }
    let needs = |h: f64| -> Option<f64> {
        let (first, top) = (curve.first()?, curve.last()?.1);
        if h <= first.1 || h > top - 0.5 {
            return None;
        }
        curve.windows(2).find_map(|w| {
            let ((f0, h0), (f1, h1)) = (w[0], w[1]);
            (h > h0 && h <= h1).then(|| f0 + (f1 - f0) * (h - h0) / (h1 - h0))
        })
    };
    pruned
        .iter()
        .filter_map(|&(f, h)| needs(h).map(|fb| (1.0 - f / fb, h)))
        .fold(None, |best: Option<(f64, f64)>, x| match best {
            Some(b) if b.0 >= x.0 => Some(b),
            _ => Some(x),
        })
}

/// The sweep's settings.
pub struct Sweep<'a> {
    /// The game.
    pub game: &'a Game,
    /// The DVN and the F of that game.
    pub models: &'a Models,
    /// Frame budgets a decision.
    pub budgets: &'a [u64],
    /// Pruning modes, `false` (none) first.
    pub modes: &'a [PruneMode],
    /// Episodes a point.
    pub episodes: u64,
    /// Episode i uses seed `seed + i`.
    pub seed: u64,
    /// The files' stem: `<stem>.csv`, `.svg`, `.png`.
    pub stem: &'a str,
    /// The chart's title.
    pub title: &'a str,
}

/// A pruning mode of the sweep, with the label its CSV rows and plot give it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PruneMode {
    /// The label (the mode's options as an AGENT string writes them).
    pub label: String,
    /// Where and at which threshold to prune.
    pub prune: PruneConfig,
}

impl PruneMode {
    /// Pruning `prune`, at the checkpoint's threshold or at `fthreshold`.
    pub fn new(label: &str, prune: Prune, fthreshold: Option<f32>) -> Self {
        PruneMode {
            label: label.to_string(),
            prune: PruneConfig { prune, fthreshold },
        }
    }
}

impl std::fmt::Display for PruneMode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.label)
    }
}

/// RR + DVN at D = 20 pruning per `prune`.
fn pruning(prune: PruneConfig) -> AgentConfig {
    AgentConfig::RolloutDvn(RolloutAgentConfig {
        search: RolloutConfig::default(),
        prune,
        explore: None,
    })
}

/// Runs the sweep, writes `<stem>.csv` / `.svg` / `.png`, and returns a fact line per
/// pruning mode and whether any mode pays (significantly more hits somewhere, significantly
/// fewer nowhere).
pub fn run(s: &Sweep, io: &Io) -> anyhow::Result<(Vec<(String, String)>, bool)> {
    let n_prune = s.episodes;
    let mut sweep = format!(
        "budget_frames,prune,mean_hits,se,diff_vs_unpruned,se_diff,{SPENT_COLUMNS},wall_decisions_per_s\n",
    );
    let mut points: Vec<Vec<(f64, f64)>> = vec![Vec::new(); s.modes.len()];
    let mut paired: Vec<Vec<(u64, f64, f64)>> = vec![Vec::new(); s.modes.len()];
    // ±1 standard error of each point, drawn as error bars.
    let mut errors: Vec<Vec<(f64, f64, f64)>> = vec![Vec::new(); s.modes.len()];
    for &b in s.budgets {
        let mut base: Option<EvalReport> = None;
        for (k, mode) in s.modes.iter().enumerate() {
            let agent = pruning(mode.prune).with_budget(Budget::Frames(b));
            let r = eval(io, s.game, &agent, s.models, n_prune, s.seed)?;
            // Paired over the same episode seeds: the difference's standard error.
            let (diff, se_diff) = match &base {
                Some(u) => paired_diff(&r, u),
                None => (0.0, 0.0),
            };
            writeln!(
                sweep,
                "{b},{},{:.4},{:.4},{diff:.4},{se_diff:.4},{},{:.0}",
                quoted(&mode.label),
                r.mean_hits,
                r.stderr_hits(),
                spent(&r),
                r.decisions_per_s
            )?;
            points[k].push((r.sim_frames_per_decision, r.mean_hits));
            let se = r.stderr_hits();
            errors[k].push((
                r.sim_frames_per_decision,
                r.mean_hits - se,
                r.mean_hits + se,
            ));
            paired[k].push((b, diff, se_diff));
            if base.is_none() {
                base = Some(r);
            }
        }
    }
    write_text(&io.path(&format!("{}.csv", s.stem)), &sweep)?;
    write_chart(
        &io.path(s.stem),
        &Chart {
            title: s.title.into(),
            x_label: "simulated frames per decision".into(),
            y_label: "mean hits (cap 15; bars: ±1 standard error)".into(),
            series: s
                .modes
                .iter()
                .zip(points.iter().zip(&errors))
                .enumerate()
                .map(|(k, (mode, (pts, errs)))| {
                    Series::line(&format!("prune={mode}"), pts.clone(), k, k == 2)
                        .with_errors(errs.clone())
                })
                .collect(),
            marks: vec![],
            log_x: true,
        },
    )?;
    // One family of comparisons, every mode at every budget: Holm-adjusted two-sided p-values
    // of the paired differences (normal, d / se), so that trying more modes and budgets does
    // not make "pays somewhere" likelier by chance.
    let z_p = |d: f64, se: f64| {
        use statrs::distribution::{ContinuousCDF, Normal};
        match (se > 0.0, Normal::new(0.0, 1.0)) {
            (true, Ok(n)) => 2.0 * (1.0 - n.cdf((d / se).abs())),
            _ => 1.0,
        }
    };
    let family: Vec<f64> = paired
        .iter()
        .skip(1)
        .flat_map(|m| m.iter().map(|&(_, d, se)| z_p(d, se)))
        .collect();
    let adjusted = crate::stats::holm(&family);
    let mut facts = Vec::new();
    let mut pays = false;
    for (k, mode) in s.modes.iter().enumerate().skip(1) {
        let holm_p = &adjusted[(k - 1) * s.budgets.len()..k * s.budgets.len()];
        // Frames for the same hits, at the budgets where pruning is significantly ahead (on a
        // flat stretch of the unpruned curve, noise alone would pass for a saving).
        let ahead_pts: Vec<(f64, f64)> = points[k]
            .iter()
            .zip(&paired[k])
            .filter(|(_, &(_, d, se))| d > 2.0 * se)
            .map(|(p, _)| *p)
            .collect();
        let saving = frames_saved(&points[0], &ahead_pts);
        let better: Vec<String> = paired[k]
            .iter()
            .zip(holm_p)
            .filter(|&(&(_, d, _), &p)| d > 0.5 && p < 0.05)
            .map(|((b, d, se), p)| format!("{b} frames: +{d:.2} ± {se:.2} (Holm p {p:.3})"))
            .collect();
        let worse = paired[k]
            .iter()
            .zip(holm_p)
            .filter(|&(&(_, d, _), &p)| d < -0.5 && p < 0.05)
            .count();
        let ahead = paired[k].iter().filter(|&&(_, d, _)| d > 0.0).count();
        let this = !better.is_empty() && worse == 0;
        pays |= this;
        facts.push((
            format!("pruning pays? slow racket, `{}`, improved F", pruning(mode.prune)),
            format!(
                "{}: more hits than without pruning at {ahead} of {} budgets (paired over the same seeds); by > 0.5 hits with a Holm-adjusted p < 0.05 (over all {} mode × budget comparisons) at {}; as much fewer at {worse}; {}; {n_prune} episodes a point (`fnet-pruning.csv`)",
                if this { "yes" } else { "no" },
                s.budgets.len(),
                family.len(),
                if better.is_empty() { "none".to_string() } else { better.join(", ") },
                match saving {
                    Some((f, h)) => format!(
                        "at best {:.0}% fewer frames a decision than unpruned search needs for the same hits ({h:.2}; interpolated, at budgets where pruning is significantly ahead)",
                        100.0 * f
                    ),
                    None => "no budget where it is significantly ahead, so no frame saving".to_string(),
                }
            ),
        ));
    }
    Ok((facts, pays))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The base curve (100, 2), (200, 4), (400, 8) needs 300 frames for 6 hits, so a pruned
    /// point (200, 6) saves 1 − 200/300 = 1/3; (400, 9) is above the base's best, (300, 7.8)
    /// within 0.5 of it (the plateau) and (50, 1) below its first point, so none of them
    /// counts. A dip in the base curve is flattened first.
    #[test]
    fn frame_savings_interpolate_the_base_curve() {
        let base = [(100.0, 2.0), (200.0, 4.0), (400.0, 8.0)];
        let (f, h) = frames_saved(&base, &[(200.0, 6.0), (400.0, 9.0), (50.0, 1.0)]).unwrap();
        assert!((f - 1.0 / 3.0).abs() < 1e-12 && h == 6.0, "{f} {h}");
        assert_eq!(
            frames_saved(&base, &[(400.0, 9.0), (300.0, 7.8), (50.0, 1.0)]),
            None
        );
        // (200, 1) dips: monotone it is (200, 2), so 3 hits need 300 frames.
        let dip = [(100.0, 2.0), (200.0, 1.0), (400.0, 4.0)];
        let (f, _) = frames_saved(&dip, &[(150.0, 3.0)]).unwrap();
        assert!((f - 0.5).abs() < 1e-12, "{f}");
        // A pruned curve that needs more frames saves a negative amount.
        let (f, _) = frames_saved(&base, &[(400.0, 6.0)]).unwrap();
        assert!((f + 1.0 / 3.0).abs() < 1e-12, "{f}");
    }

    /// Paired differences: hits (3, 5, 7) against (2, 5, 5) differ by (1, 0, 2): mean 1,
    /// sample variance 1, standard error √(1/3).
    #[test]
    fn paired_differences() {
        let report = |hits: &[u64]| {
            EvalReport::from_episodes(
                hits.iter()
                    .enumerate()
                    .map(|(i, &h)| pong_agents::EpisodeResult {
                        seed: i as u64,
                        hits: h,
                        steps: 10,
                        reward: 0.0,
                        terminated: true,
                        truncated: false,
                        at_cap: false,
                        ..Default::default()
                    })
                    .collect(),
            )
        };
        let (d, se) = paired_diff(&report(&[3, 5, 7]), &report(&[2, 5, 5]));
        assert!((d - 1.0).abs() < 1e-12 && (se - (1.0f64 / 3.0).sqrt()).abs() < 1e-12);
    }
}
