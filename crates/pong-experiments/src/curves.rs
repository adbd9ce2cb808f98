//! Training curves (thesis figures 4.1, 4.2, 4.5, 4.6, 4.9): a DVN trained once per seed,
//! acting greedily or by search, its hits per episode and their moving average over seeds.

use crate::common::{budget_named, scaled_dvn, Named};
use crate::experiment::{Agreement, Io, ModelRef, Outcome, Scale};
use crate::stats::{bootstrap_mean_ci, mean, sd};
use pong_agents::learn::EpisodeMetrics;
use pong_agents::DvnConfig;
use pong_run::plot::{moving_average, Chart, Series};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// A training-curve experiment, before it is scaled.
#[derive(Clone, Copy)]
pub struct Curve {
    /// The experiment's id (and its models' directory prefix).
    pub id: &'static str,
    /// The env preset.
    pub env: &'static str,
    /// The acting policy, an AGENT string.
    pub search: &'static str,
    /// Episodes at the smoke, quick and full scales.
    pub episodes: [u64; 3],
    /// Training seeds at the smoke, quick and full scales.
    pub seeds: [u64; 3],
    /// The thesis's wall time, seconds.
    pub thesis_s: Option<f64>,
    /// The rule its verdict applies.
    pub rule: crate::rules::Rule,
    /// The curve experiment whose seeds it is compared with (their `metrics.csv`).
    pub baseline: Option<&'static str>,
    /// The curve experiment whose networks its networks are compared with greedily, seed for
    /// seed (the thesis's open question: does training with search give a better network?).
    pub greedy_baseline: Option<&'static str>,
}

/// Everything a training-curve run reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurveConfig {
    /// The experiment's id (and its models' directory prefix).
    pub id: String,
    /// The env preset.
    pub env: String,
    /// The acting policy, its budget scaled.
    pub search: Named,
    /// Training episodes.
    pub episodes: u64,
    /// Training seeds, one run each.
    pub seeds: Vec<u64>,
    /// Hyperparameters (the seed replaced per run).
    pub hyperparameters: DvnConfig,
    /// The thesis's wall time, seconds.
    pub thesis_s: Option<f64>,
    /// The thesis's episode count on this env.
    pub thesis_episodes: u64,
    /// The verdict rule (part of the config, so that a changed rule reruns the experiment).
    pub rule: String,
    /// Greedy evaluation episodes of each seed's best and final weights (seeds
    /// `1 000 000 + S + i`).
    pub greedy_episodes: u64,
    /// The first of those episodes' seeds.
    pub greedy_seed: u64,
    /// Per-seed `metrics.csv` of the curve it is compared with, seed for seed (none: no
    /// comparison).
    pub baseline: Vec<ModelRef>,
    /// Per seed, the best and the final weights (`[model, last]`) of the curve whose networks
    /// are compared greedily with this one's (none: no comparison).
    pub greedy_baseline: Vec<[ModelRef; 2]>,
}

impl CurveConfig {
    /// The experiment id of the greedy comparison's networks (`fig4.1` from
    /// `models/fig4.1-s1/…`).
    fn greedy_baseline_id(&self) -> String {
        self.greedy_baseline
            .first()
            .and_then(|[m, _]| m.0.strip_prefix("models/"))
            .and_then(|p| p.rsplit_once("-s"))
            .map_or(String::new(), |(id, _)| id.to_string())
    }
}

impl Curve {
    /// The thesis table of the curve's env (a preset's, so it always loads).
    fn table(&self) -> DvnConfig {
        pong_env::EnvConfig::preset(self.env)
            .map_or_else(|_| DvnConfig::small(), |env| DvnConfig::for_env(&env))
    }

    /// The config at `scale`, training seeds `seed, seed + 1, …`.
    pub fn config(&self, scale: Scale, seed: u64) -> CurveConfig {
        let [s, q, f] = self.seeds;
        let [es, eq, ef] = self.episodes;
        let episodes = scale.pick(es, eq, ef);
        CurveConfig {
            id: self.id.to_string(),
            env: self.env.to_string(),
            search: budget_named(scale, Named::new(self.search)),
            episodes,
            seeds: (0..scale.pick(s, q, f)).map(|k| seed + k).collect(),
            hyperparameters: scaled_dvn(
                scale,
                DvnConfig {
                    episodes,
                    ..self.table()
                },
            ),
            thesis_s: self.thesis_s,
            thesis_episodes: self.table().episodes,
            rule: self.rule.id.to_string(),
            greedy_episodes: scale.pick(2, 20, 50),
            greedy_seed: crate::beyond::EVAL_SEED + seed,
            baseline: match self.baseline {
                Some(id) => (0..scale.pick(s, q, f))
                    .map(|k| ModelRef::new(&format!("{id}-s{}/metrics.csv", seed + k)))
                    .collect(),
                None => vec![],
            },
            greedy_baseline: match self.greedy_baseline {
                Some(id) => (0..scale.pick(s, q, f))
                    .map(|k| {
                        let dir = format!("{id}-s{}", seed + k);
                        [
                            ModelRef::new(&format!("{dir}/model.safetensors")),
                            ModelRef::new(&format!("{dir}/last.safetensors")),
                        ]
                    })
                    .collect(),
                None => vec![],
            },
        }
    }
}

impl Curve {
    /// The curve `id` of `search` on `env` over `episodes` (smoke, quick, full), judged by
    /// `rule`, with the seeds most figures have; no thesis wall time and no comparison.
    const fn new(
        id: &'static str,
        env: &'static str,
        search: &'static str,
        episodes: [u64; 3],
        rule: crate::rules::Rule,
    ) -> Self {
        Curve {
            id,
            env,
            search,
            episodes,
            seeds: [2, 3, 5],
            thesis_s: None,
            rule,
            baseline: None,
            greedy_baseline: None,
        }
    }
}

/// Figure 4.1: greedy on `small`.
pub const FIG41: Curve = Curve {
    seeds: [2, 3, 10],
    thesis_s: Some(1848.0),
    ..Curve::new(
        "fig4.1",
        "small",
        "greedy",
        [30, 250, 400],
        crate::rules::LEARNS,
    )
};
/// Figure 4.2: greedy on `large`.
pub const FIG42: Curve = Curve::new(
    "fig4.2",
    "large",
    "greedy",
    [20, 120, 500],
    crate::rules::STEADY_LIMITED,
);
/// Figure 4.5: RR + DVN (D = 5) on `small`, trained as the thesis's algorithm 8 did:
/// exploration moves by the search's `argmax q`, the others by `argmax q + V(T(s, a))`.
pub const FIG45: Curve = Curve {
    thesis_s: Some(8800.0),
    baseline: Some("fig4.1"),
    greedy_baseline: Some("fig4.1"),
    ..Curve::new(
        "fig4.5",
        "small",
        "rollout-dvn:horizon=5,budget=5600frames,explore=thesis",
        [15, 100, 400],
        crate::rules::SEARCH_HELPS_TRAINING,
    )
};
/// Figure 4.6: RR + DVN (D = 20) on `large`, trained as fig. 4.5.
pub const FIG46: Curve = Curve::new(
    "fig4.6",
    "large",
    "rollout-dvn:horizon=20,budget=5600frames,explore=thesis",
    [10, 30, 500],
    crate::rules::OPTIMUM_FORGET_RECOVER,
);
/// Fig. 4.5 with exploration moves uniformly random and the others by the search's `argmax q`
/// alone (`explore=epsilon`): the variant figs. 4.5 and 4.6 were once judged on, kept as an
/// ablation beside the thesis's algorithm 8.
pub const FIG45_EPSILON: Curve = Curve {
    id: "fig4.5-epsilon",
    search: "rollout-dvn:horizon=5,budget=5600frames,explore=epsilon",
    ..FIG45
};
/// Fig. 4.6 with `explore=epsilon`.
pub const FIG46_EPSILON: Curve = Curve {
    id: "fig4.6-epsilon",
    search: "rollout-dvn:horizon=20,budget=5600frames,explore=epsilon",
    ..FIG46
};
/// Figure 4.9: MCTS + DVN, 60 iterations a move, on `small`, trained as the thesis did
/// (§3.6.3): exploration moves by MCTS with c = 100 and visit counts, the others with c = √2
/// and the best Q.
pub const FIG49: Curve = Curve {
    greedy_baseline: Some("fig4.1"),
    ..Curve::new(
        "fig4.9",
        "small",
        "mcts-dvn:budget=60iters,explore=thesis",
        [15, 80, 400],
        crate::rules::TREND_AND_FORGETTING,
    )
};

/// One seed's training run.
pub struct SeedRun {
    /// The training seed.
    pub seed: u64,
    /// One row per episode.
    pub metrics: Vec<EpisodeMetrics>,
    /// Wall-clock seconds.
    pub wall_s: f64,
    /// Mean hits of the best periodic greedy evaluation.
    pub best_hits: f64,
    /// Episodes trained when the best weights were taken.
    pub best_episode: u64,
}

/// Trains a DVN once per seed, the seeds in parallel (each run is independent and seeded, so
/// its result does not depend on the thread count); each run's directory is
/// `models/<id>-s<seed>/`.
pub fn train_seeds(
    c: &CurveConfig,
    io: &Io,
    files: &mut Vec<String>,
) -> anyhow::Result<Vec<SeedRun>> {
    use rayon::prelude::*;
    let env_cfg = crate::common::env(&c.env)?;
    let spec = &c.search.agent;
    io.bar.set_length(c.episodes * c.seeds.len() as u64);
    io.bar.set_message(format!("{} seeds", c.seeds.len()));
    let opts = io.run_options();
    let dirs: Vec<std::path::PathBuf> = c
        .seeds
        .iter()
        .map(|seed| io.model_out(&format!("{}-s{seed}", c.id)))
        .collect();
    let bar = io.bar;
    let runs = c
        .seeds
        .par_iter()
        .zip(&dirs)
        .map(|(&seed, dir)| -> anyhow::Result<SeedRun> {
            let cfg = DvnConfig {
                seed,
                ..c.hyperparameters.clone()
            };
            let on_progress = &mut |_: &pong_run::resume::Progress| bar.inc(1);
            let run = pong_run::train::dvn(&c.env, &env_cfg, &cfg, spec, dir, &opts, on_progress)?;
            let out = run.outcome;
            Ok(SeedRun {
                seed,
                metrics: out.metrics,
                wall_s: out.wall_s,
                best_hits: out.best_hits,
                best_episode: out.best_episode,
            })
        })
        .collect::<anyhow::Result<Vec<SeedRun>>>()?;
    for dir in &dirs {
        for f in ["model.safetensors", "last.safetensors", "metrics.csv"] {
            files.push(io.rel(&dir.join(f)));
        }
    }
    Ok(runs)
}

/// Per-episode moving averages (50) of every seed, and their mean with its bootstrap 95%
/// interval over seeds (which stays inside the range the seeds' values span, so inside
/// `[0, cap]`).
pub struct Bands {
    /// Each seed's moving average.
    pub ma: Vec<Vec<f64>>,
    /// Their mean, episode by episode.
    pub mean: Vec<f64>,
    /// Lower end of the bootstrap 95% interval of that mean.
    pub lo: Vec<f64>,
    /// Upper end.
    pub hi: Vec<f64>,
}

fn bands(runs: &[SeedRun]) -> Bands {
    let ma: Vec<Vec<f64>> = runs
        .iter()
        .map(|r| {
            let hits: Vec<f64> = r.metrics.iter().map(|m| m.hits as f64).collect();
            moving_average(&hits, 50)
        })
        .collect();
    let n = ma.iter().map(Vec::len).min().unwrap_or(0);
    let at = |i: usize| ma.iter().map(|m| m[i]).collect::<Vec<f64>>();
    let ci: Vec<(f64, f64)> = (0..n)
        .map(|i| bootstrap_mean_ci(&at(i), 1000, i as u64))
        .collect();
    Bands {
        mean: (0..n).map(|i| mean(&at(i))).collect(),
        lo: ci.iter().map(|c| c.0).collect(),
        hi: ci.iter().map(|c| c.1).collect(),
        ma,
    }
}

/// The curves' CSV: ε and every seed's hits per episode, and the moving average's mean and CI.
fn curve_csv(runs: &[SeedRun], b: &Bands) -> String {
    let mut csv = String::from("episode,epsilon");
    for r in runs {
        let _ = write!(csv, ",hits_s{}", r.seed);
    }
    csv.push_str(",ma50_mean,ma50_boot95_lo,ma50_boot95_hi\n");
    for i in 0..b.mean.len() {
        let _ = write!(csv, "{},{}", i, runs[0].metrics[i].epsilon);
        for r in runs {
            let _ = write!(csv, ",{}", r.metrics[i].hits);
        }
        let _ = writeln!(csv, ",{:.4},{:.4},{:.4}", b.mean[i], b.lo[i], b.hi[i]);
    }
    csv
}

/// The curves' chart: every seed's moving average (50), thin, one colour each; their mean,
/// thick, with its bootstrap band; ε's floor. (The CSV keeps every seed's raw hits.)
fn curve_chart(c: &CurveConfig, runs: &[SeedRun], b: &Bands, floor: u64) -> Chart {
    let walls: Vec<f64> = runs.iter().map(|r| r.wall_s).collect();
    let xs = || (0..b.mean.len()).map(|i| i as f64);
    // The mean takes orange; the seeds the other colours of the palette.
    const SEED_COLORS: [usize; 9] = [0, 2, 3, 4, 5, 6, 7, 8, 9];
    let mut series: Vec<Series> = runs
        .iter()
        .zip(&b.ma)
        .enumerate()
        .map(|(k, (r, ma))| {
            Series::line(
                &format!("seed {} MA50", r.seed),
                xs().zip(ma.iter().copied()).collect(),
                SEED_COLORS[k % SEED_COLORS.len()],
                false,
            )
        })
        .collect();
    let mut band = Series::line(
        &if runs.len() > 1 {
            format!("mean MA50 of {} seeds, bootstrap 95% band", runs.len())
        } else {
            "MA50 (one seed)".to_string()
        },
        xs().zip(b.mean.iter().copied()).collect(),
        1,
        true,
    );
    if runs.len() > 1 {
        band.band = xs()
            .zip(b.lo.iter().zip(&b.hi))
            .map(|(x, (lo, hi))| (x, *lo, *hi))
            .collect();
    }
    series.push(band);
    Chart {
        title: format!(
            "{}: {} on {}, {:.0} s a run{}",
            c.id,
            c.search.label,
            c.env,
            mean(&walls),
            c.thesis_s
                .map(|t| format!(" (thesis {t:.0} s)"))
                .unwrap_or_default()
        ),
        x_label: "episode".into(),
        y_label: "hits, moving average of 50 episodes".into(),
        series,
        marks: vec![(floor as f64, "ε reaches 0.05".into())],
        log_x: false,
    }
}

/// CSV, chart and common facts of a training-curve experiment.
pub fn curve_outcome(c: &CurveConfig, runs: &[SeedRun], files: Vec<String>) -> (Outcome, Bands) {
    let b = bands(runs);
    let floor = c.hyperparameters.schedule().floor_episode(c.episodes);
    let walls: Vec<f64> = runs.iter().map(|r| r.wall_s).collect();
    let last = b.mean.last().copied().unwrap_or(0.0);
    let (last_lo, last_hi) = (
        b.lo.last().copied().unwrap_or(0.0),
        b.hi.last().copied().unwrap_or(0.0),
    );
    let mut facts = vec![
        (
            "seeds × episodes".into(),
            format!("{} × {}", runs.len(), c.episodes),
        ),
        (
            "wall time per run".into(),
            format!(
                "{:.1} s (sd {:.1}){}",
                mean(&walls),
                sd(&walls),
                c.thesis_s
                    .map(|t| format!("; thesis {t:.0} s, {:.0}× faster", t / mean(&walls)))
                    .unwrap_or_default()
            ),
        ),
        (
            "moving average (50) at the end".into(),
            format!("{last:.2} [{last_lo:.2}, {last_hi:.2}] (bootstrap 95% over seeds)"),
        ),
        ("ε reaches 0.05 at episode".into(), floor.to_string()),
        (
            "best periodic greedy evaluation (cap 100) per seed".into(),
            runs.iter()
                .map(|r| format!("{:.1} @ {}", r.best_hits, r.best_episode))
                .collect::<Vec<_>>()
                .join(", "),
        ),
    ];
    if c.episodes != c.thesis_episodes {
        facts.push((
            "note".into(),
            format!(
                "{} episodes at this scale (the thesis: {}); ε decays over them",
                c.episodes, c.thesis_episodes
            ),
        ));
    }
    let outcome = Outcome {
        csv: Some(curve_csv(runs, &b)),
        chart: Some(curve_chart(c, runs, &b, floor)),
        extra_files: files,
        facts,
        agrees: Agreement::Agrees,
        rule: crate::rules::by_id(&c.rule).unwrap_or(crate::rules::NONE),
        verdict: String::new(),
        notes: vec![format!(
            "Per-seed metrics (with wall time) and checkpoints: `models/{}-s<seed>/`.",
            c.id
        )],
    };
    (outcome, b)
}

/// Adds each seed's greedy score of its best and its final weights (`c.greedy_episodes`
/// episodes from `c.greedy_seed`, cap 15) to `out`'s facts, and returns the final weights'
/// scores, one a seed (none when `c.greedy_episodes` is 0).
pub fn greedy_scores(
    c: &CurveConfig,
    io: &Io,
    runs: &[SeedRun],
    out: &mut Outcome,
) -> anyhow::Result<Vec<f64>> {
    if c.greedy_episodes == 0 {
        return Ok(Vec::new());
    }
    let game = pong_env::Game::new(crate::common::env(&c.env)?)?;
    let greedy = |path: &std::path::Path| -> anyhow::Result<f64> {
        let rep = crate::beyond::eval_with(
            io,
            &game,
            &pong_agents::AgentConfig::greedy(),
            Some(path),
            c.greedy_episodes,
            c.greedy_seed,
        )?;
        Ok(rep.mean_hits)
    };
    let (mut best, mut last) = (Vec::new(), Vec::new());
    for r in runs {
        let dir = io.model_out(&format!("{}-s{}", c.id, r.seed));
        best.push(greedy(&dir.join("model.safetensors"))?);
        last.push(greedy(&dir.join("last.safetensors"))?);
    }
    let (bm, lm) = (mean(&best), mean(&last));
    if !c.greedy_baseline.is_empty() {
        let mut base: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
        for pair in c.greedy_baseline.iter().take(runs.len()) {
            for (m, into) in pair.iter().zip(base.iter_mut()) {
                into.push(greedy(&io.model_path(m)?)?);
            }
        }
        let cells: Vec<String> = [("best", &best), ("final", &last)]
            .iter()
            .zip(&base)
            .enumerate()
            .map(|(k, ((what, ours), theirs))| {
                let d: Vec<f64> = ours.iter().zip(theirs.iter()).map(|(a, b)| a - b).collect();
                let (lo, hi) = bootstrap_mean_ci(&d, 2000, c.greedy_seed ^ k as u64);
                format!(
                    "{what} weights {:.2} vs {:.2}, paired difference {:+.2} [{lo:.2}, {hi:.2}]",
                    mean(&ours[..d.len()]),
                    mean(theirs),
                    mean(&d)
                )
            })
            .collect();
        out.facts.push((
            format!(
                "greedy play of these networks against the same seeds' networks of {} (ours: the thesis's open question, bootstrap 95% CI over {} seeds)",
                c.greedy_baseline_id(),
                base[0].len()
            ),
            cells.join("; "),
        ));
    }
    out.facts.push((
        format!(
            "greedy score of each seed's best / final weights ({} episodes from seed {}, cap 15)",
            c.greedy_episodes, c.greedy_seed
        ),
        runs.iter()
            .zip(best.iter().zip(&last))
            .map(|(r, (b, l))| format!("s{}: {b:.2} / {l:.2}", r.seed))
            .collect::<Vec<_>>()
            .join(", ")
            + &format!("; mean {bm:.2} / {lm:.2}"),
    ));
    Ok(last)
}

/// Mean over seeds of the hits in the first and in the last 50 episodes.
pub fn first_last(runs: &[SeedRun]) -> (f64, f64) {
    let part = |f: fn(&[EpisodeMetrics]) -> &[EpisodeMetrics]| {
        mean(
            &runs
                .iter()
                .map(|r| {
                    mean(
                        &f(&r.metrics)
                            .iter()
                            .map(|m| m.hits as f64)
                            .collect::<Vec<_>>(),
                    )
                })
                .collect::<Vec<_>>(),
        )
    };
    (
        part(|m| &m[..m.len().min(50)]),
        part(|m| &m[m.len().saturating_sub(50)..]),
    )
}

/// The largest fall of a moving average below its running peak.
pub fn largest_drop(ma: &[f64]) -> f64 {
    let mut peak = f64::NEG_INFINITY;
    let mut drop: f64 = 0.0;
    for &y in ma {
        peak = peak.max(y);
        drop = drop.max(peak - y);
    }
    drop
}

/// A curve experiment's seeds trained, with the common outcome (CSV, chart, facts, each seed's
/// greedy best/final scores) that its verdict is then added to.
struct Trained {
    runs: Vec<SeedRun>,
    /// Mean hits in the first and the last 50 episodes.
    first: f64,
    last: f64,
    out: Outcome,
    b: Bands,
}

fn trained(c: &CurveConfig, io: &Io) -> anyhow::Result<Trained> {
    let mut files = Vec::new();
    let runs = train_seeds(c, io, &mut files)?;
    let (first, last) = first_last(&runs);
    let (mut out, b) = curve_outcome(c, &runs, files);
    greedy_scores(c, io, &runs, &mut out)?;
    Ok(Trained {
        runs,
        first,
        last,
        out,
        b,
    })
}

/// Each seed's hits per episode.
fn hits_per_seed(runs: &[SeedRun]) -> Vec<Vec<f64>> {
    runs.iter()
        .map(|r| r.metrics.iter().map(|m| m.hits as f64).collect())
        .collect()
}

/// A curve experiment's seeds trained and judged by `judge` (from the runs and the env's hit
/// cap); the verdict line starts with the curve's first and last 50 episodes.
fn judged_curve(
    c: &CurveConfig,
    io: &Io,
    judge: impl Fn(&[SeedRun], f64) -> anyhow::Result<crate::rules::Judged>,
) -> anyhow::Result<Outcome> {
    let Trained {
        runs,
        first,
        last,
        mut out,
        b,
    } = trained(c, io)?;
    let cap = crate::common::env(&c.env)?.hit_cap as f64;
    let peak = b.mean.iter().copied().fold(0.0, f64::max);
    let drop = mean(&b.ma.iter().map(|m| largest_drop(m)).collect::<Vec<_>>());
    out.facts.push((
        "peak of the mean moving average".into(),
        format!("{peak:.2}"),
    ));
    out.facts.push((
        "largest fall of a seed's moving average below its peak (mean over seeds)".into(),
        format!("{drop:.2} hits"),
    ));
    let j = judge(&runs, cap)?;
    let wall = mean(&runs.iter().map(|r| r.wall_s).collect::<Vec<_>>());
    out.agrees = j.agrees;
    out.rule = j.rule;
    out.verdict = format!(
        "mean hits {first:.2} in the first 50 episodes → {last:.2} in the last 50; {}; {wall:.0} s a run{}",
        j.detail,
        c.thesis_s
            .map(|t| format!(" vs the thesis's {t:.0} s"))
            .unwrap_or_default()
    );
    Ok(out)
}

/// Figure 4.2's run: greedy on `large`, judged by [`crate::rules::STEADY_LIMITED`].
pub fn fig4_2(c: &CurveConfig, io: &Io) -> anyhow::Result<Outcome> {
    judged_curve(c, io, |runs, cap| {
        Ok(crate::rules::steady_limited(&hits_per_seed(runs), cap))
    })
}

/// Hits per episode from a `metrics.csv` (its `hits` column).
fn hits_of(path: &std::path::Path) -> anyhow::Result<Vec<f64>> {
    crate::table::Table::read(path)?.floats("hits")
}

/// Figure 4.5's run: RR + DVN acting on `small`, judged by
/// [`crate::rules::SEARCH_HELPS_TRAINING`] against fig. 4.1's seeds.
pub fn fig4_5(c: &CurveConfig, io: &Io) -> anyhow::Result<Outcome> {
    judged_curve(c, io, |runs, _| {
        let without = c
            .baseline
            .iter()
            .map(|m| hits_of(&io.model_path(m)?))
            .collect::<anyhow::Result<Vec<_>>>()?;
        Ok(crate::rules::search_helps_training(
            &hits_per_seed(runs),
            &without,
        ))
    })
}

/// Figure 4.6's run: RR + DVN acting on `large`, judged by
/// [`crate::rules::OPTIMUM_FORGET_RECOVER`].
pub fn fig4_6(c: &CurveConfig, io: &Io) -> anyhow::Result<Outcome> {
    judged_curve(c, io, |runs, cap| {
        Ok(crate::rules::optimum_forget_recover(
            &hits_per_seed(runs),
            cap,
        ))
    })
}

/// Figure 4.9's run: MCTS + DVN acting on `small`, judged by
/// [`crate::rules::TREND_AND_FORGETTING`].
pub fn fig4_9(c: &CurveConfig, io: &Io) -> anyhow::Result<Outcome> {
    judged_curve(c, io, |runs, _| {
        let epsilon: Vec<f64> = runs
            .first()
            .map(|r| r.metrics.iter().map(|m| m.epsilon).collect())
            .unwrap_or_default();
        Ok(crate::rules::trend_and_forgetting(
            &hits_per_seed(runs),
            &epsilon,
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn largest_drop_below_a_running_peak() {
        assert_eq!(largest_drop(&[1.0, 5.0, 2.0, 6.0, 4.0]), 3.0);
        assert_eq!(largest_drop(&[1.0, 2.0, 3.0]), 0.0);
    }
}
