//! Beyond the thesis (ids `beyond.*`, ours): the general recipe of docs/algorithms.md §3.5
//! trained on every game of the family and judged by targets set before the runs (the
//! thesis's large-field DVN stayed "limited"; it never trained on double pong or several
//! balls).
//!
//! Evaluation episodes use seeds `EVAL_SEED + S + i` (S the reproduce seed): far from every
//! training episode (`seed + j`, j < 10⁶) and from the validation seeds `2^40 + j` that pick
//! the kept network.

pub mod ablation;
pub mod coordination;
pub mod family;
pub mod fnet_double;
pub mod mastery;
pub mod pixels;
pub mod stochastic;
pub mod targets;

use crate::experiment::Io;
use pong_agents::learn::general::{GeneralConfig, Source};
use pong_agents::learn::EvalPoint;
use pong_agents::{evaluate, AgentConfig, EvalReport};
use pong_env::pixels::PixelConfig;
use pong_env::Game;
use pong_run::plot::{Chart, Series};
use pong_run::Models;
use std::path::PathBuf;

pub use crate::common::EVAL_SEED;

/// One general-recipe training run, as the experiments read it back.
pub struct Trained {
    /// The training seed.
    pub seed: u64,
    /// `model.safetensors`: the net the recipe keeps (best validation).
    pub kept: PathBuf,
    /// `last.safetensors`: the final weights.
    pub last: PathBuf,
    /// Every validation.
    pub evals: Vec<EvalPoint>,
    /// Wall-clock seconds of the run (the original run's, when resumed from a finished one).
    pub wall_s: f64,
    /// Training episodes.
    pub episodes: usize,
}

impl Trained {
    /// What the run was, for the facts: `frames` (its recipe's), its episodes and wall time.
    pub fn described(&self, frames: u64) -> String {
        format!(
            "{frames} frames, {} episodes, {:.0} s",
            self.episodes, self.wall_s
        )
    }

    /// The kept and the final net, each played greedily on `game`, episodes `seed, seed + 1,
    /// …`: `[("kept", its report), ("last", its report)]`.
    pub fn greedy_reports(
        &self,
        io: &Io,
        game: &Game,
        episodes: u64,
        seed: u64,
    ) -> anyhow::Result<[(&'static str, EvalReport); 2]> {
        let greedy = |path: &PathBuf| {
            eval_with(io, game, &AgentConfig::greedy(), Some(path), episodes, seed)
        };
        Ok([("kept", greedy(&self.kept)?), ("last", greedy(&self.last)?)])
    }
}

/// One general-recipe training run to make: `models/<prefix>-s<seed>/`, on `source` (called
/// `name` in its files).
pub struct Job<'a> {
    /// The run directory's prefix.
    pub prefix: &'a str,
    /// The env's or family's name.
    pub name: &'a str,
    /// What it trains on.
    pub source: &'a Source,
    /// The recipe (its seed replaced by `seed`).
    pub recipe: &'a GeneralConfig,
    /// The training seed.
    pub seed: u64,
    /// A value net on these pixels (docs/algorithms.md §3.6; one game) instead of the
    /// recipe's MLP.
    pub pixels: Option<PixelConfig>,
}

/// Trains every job, side by side (each run is seeded and independent, so its result does
/// not depend on the thread count), ticking the progress bar once per 1 000 frames, and lists
/// the files written.
pub fn train_all(io: &Io, jobs: &[Job], files: &mut Vec<String>) -> anyhow::Result<Vec<Trained>> {
    use rayon::prelude::*;
    let opts = io.run_options();
    let dirs: Vec<PathBuf> = jobs
        .iter()
        .map(|j| io.model_out(&format!("{}-s{}", j.prefix, j.seed)))
        .collect();
    if let [only] = jobs {
        io.bar
            .set_message(format!("{} seed {}", only.prefix, only.seed));
    }
    let bar = io.bar;
    let out = jobs
        .par_iter()
        .zip(&dirs)
        .map(|(j, dir)| -> anyhow::Result<Trained> {
            let cfg = GeneralConfig {
                seed: j.seed,
                ..j.recipe.clone()
            };
            let mut ticks = 0;
            let on_progress = &mut |p: &pong_run::resume::Progress| {
                let now = p.env_frames / 1000;
                bar.inc(now.saturating_sub(ticks));
                ticks = ticks.max(now);
            };
            let (kept, evals, wall_s, episodes) = match (j.pixels, j.source) {
                (None, source) => {
                    let r =
                        pong_run::general::train(j.name, source, &cfg, dir, &opts, on_progress)?;
                    let o = r.outcome;
                    (r.model, o.evals, o.wall_s, o.metrics.len())
                }
                (Some(px), Source::Env(env)) => {
                    let r =
                        pong_run::pixels::train(j.name, env, &cfg, px, dir, &opts, on_progress)?;
                    let o = r.outcome;
                    (r.model, o.evals, o.wall_s, o.metrics.len())
                }
                (Some(_), Source::Family(_)) => {
                    anyhow::bail!("{}: a net on pixels trains on one game", j.prefix)
                }
            };
            bar.inc((cfg.frames / 1000).saturating_sub(ticks));
            Ok(Trained {
                seed: j.seed,
                kept,
                last: dir.join("last.safetensors"),
                evals,
                wall_s,
                episodes,
            })
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    for dir in &dirs {
        for f in ["model.safetensors", "last.safetensors", "evals.csv"] {
            files.push(io.rel(&dir.join(f)));
        }
    }
    Ok(out)
}

/// Trains `recipe` on `source` once per seed into `models/<prefix>-s<seed>/` (see
/// [`train_all`]).
pub fn train_seeds(
    io: &Io,
    prefix: &str,
    name: &str,
    source: &Source,
    recipe: &GeneralConfig,
    seeds: &[u64],
    files: &mut Vec<String>,
) -> anyhow::Result<Vec<Trained>> {
    let jobs: Vec<Job> = seeds
        .iter()
        .map(|&seed| Job {
            prefix,
            name,
            source,
            recipe,
            seed,
            pixels: None,
        })
        .collect();
    train_all(io, &jobs, files)
}

/// `agent` with the net at `model` (none for agents without one) on `game`, episodes
/// `seed, seed + 1, …`.
pub fn eval_with(
    io: &Io,
    game: &Game,
    agent: &AgentConfig,
    model: Option<&std::path::Path>,
    episodes: u64,
    seed: u64,
) -> anyhow::Result<EvalReport> {
    let models = models_for(agent, model)?;
    crate::common::eval(io, game, agent, &models, episodes, seed)
}

/// The net at `model` loaded for `agent`, or none for agents that take no net.
pub(crate) fn models_for(
    agent: &AgentConfig,
    model: Option<&std::path::Path>,
) -> anyhow::Result<Models> {
    Ok(Models::load(model.filter(|_| agent.uses_net()), None)?)
}

/// One evaluation of [`eval_cells`]: `agent` (with the net at `model`, for agents that take
/// one) on `game`, `episodes` episodes.
pub struct EvalCell<'a> {
    /// The game.
    pub game: &'a Game,
    /// The agent.
    pub agent: AgentConfig,
    /// The network, for `greedy` and `-dvn` agents.
    pub model: Option<PathBuf>,
    /// Episodes, seeds `seed, seed + 1, …`.
    pub episodes: u64,
}

/// Plays every cell, episodes `seed, seed + 1, …` each, the cells side by side: the machine's
/// threads take one episode at a time from every cell, so a real-time budget still gets one
/// core, and no core waits while another plays a cell's last episode.
pub fn eval_cells(io: &Io, cells: &[EvalCell], seed: u64) -> anyhow::Result<Vec<EvalReport>> {
    crate::common::evaluation_seeds(seed)?;
    use rayon::prelude::*;
    let factories = cells
        .iter()
        .map(|c| {
            let models = models_for(&c.agent, c.model.as_deref())?;
            Ok(c.agent.factory(c.game, &models.inputs())?)
        })
        .collect::<anyhow::Result<Vec<_>>>()?;
    let bar = io.bar;
    cells
        .par_iter()
        .zip(&factories)
        .map(|(c, make)| {
            pong_run::interrupt::check()?;
            Ok(evaluate(c.game, make, c.episodes, seed, &|| bar.inc(1)))
        })
        .collect()
}

/// Validation hits against the env frames trained when each validation ran, one line per
/// `(label, evaluations)`, a marker at every validation. Seeds often score alike (many at the
/// cap), so the i-th line is drawn shifted by `(i − (n − 1)/2) · 0.4%` of the frame range, which
/// the x label says; the CSVs and facts keep the frames as trained.
pub fn validation_chart(title: &str, lines: &[(String, &[EvalPoint])]) -> Chart {
    let frames = lines
        .iter()
        .flat_map(|(_, e)| e.iter().map(|p| p.frames as f64));
    let (lo, hi) = frames.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
        (lo.min(x), hi.max(x))
    });
    let span = if hi > lo { hi - lo } else { hi.abs().max(1.0) };
    let step = 0.004 * span;
    let n = lines.len();
    let most = lines.iter().map(|(_, e)| e.len()).max().unwrap_or(0);
    Chart {
        title: title.to_string(),
        x_label: format!(
            "env frames of training when validated ({most} validations a seed{})",
            if n > 1 {
                "; seeds drawn a little apart in x so that equal scores stay visible"
            } else {
                ""
            }
        ),
        y_label: "greedy validation hits (validation seeds)".into(),
        series: lines
            .iter()
            .enumerate()
            .map(|(i, (label, evals))| {
                let shift = step * (i as f64 - (n as f64 - 1.0) / 2.0);
                let pts = evals
                    .iter()
                    .map(|e| (e.frames as f64 + shift, e.mean_hits))
                    .collect();
                Series::line(label, pts, i, false)
            })
            .collect(),
        marks: Vec::new(),
        log_x: false,
    }
}

/// One chart line per training seed.
pub fn per_seed(runs: &[Trained]) -> Vec<(String, &[EvalPoint])> {
    runs.iter()
        .map(|r| (format!("seed {}", r.seed), &r.evals[..]))
        .collect()
}

/// `at_cap` as a percentage.
pub fn pct(x: f64) -> String {
    format!("{:.0}%", 100.0 * x)
}
