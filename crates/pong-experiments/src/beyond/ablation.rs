//! `beyond.ablation`: which parts of the general recipe matter, on `large` (where a ball falls
//! for 160–800 frames): the recipe against itself with one part swapped for the thesis's —
//! a discount of 0.95 per frame, the raw observation as input, one-frame targets — and a
//! wider net. Every variant gets the same frames, seeds and evaluation episodes.

use super::{pct, train_seeds, validation_chart, EVAL_SEED};
use crate::common::env;
use crate::experiment::{Io, Outcome, Scale};
use crate::stats::{ci95, mean};
use pong_agents::learn::general::{GeneralConfig, Inputs, Source};
use pong_env::Game;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// One variant of the recipe.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Variant {
    /// Its name in the table (and its models' directory).
    pub name: String,
    /// Its complete settings.
    pub recipe: GeneralConfig,
}

/// Everything the ablation reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// The env preset.
    pub env: String,
    /// Training seeds of every variant.
    pub seeds: Vec<u64>,
    /// The variants, the recipe first.
    pub variants: Vec<Variant>,
    /// Greedy evaluation episodes per net.
    pub episodes: u64,
    /// The first evaluation episode's seed.
    pub eval_seed: u64,
}

/// The config at `scale`, training seeds `seed, seed + 1, …`.
pub fn config(scale: Scale, seed: u64) -> Config {
    let mut base = GeneralConfig {
        frames: scale.pick(3_000, 30_000, 150_000),
        ..GeneralConfig::default()
    };
    if scale == Scale::Smoke {
        base.envs = 4;
        base.batch = 32;
        base.warmup = 500;
        base.eval_every = 1_500;
        base.eval_episodes = 2;
    }
    let variant = |name: &str, recipe: GeneralConfig| Variant {
        name: name.to_string(),
        recipe,
    };
    Config {
        env: "large".into(),
        seeds: (0..scale.pick(1, 1, 2)).map(|k| seed + k).collect(),
        variants: vec![
            variant("recipe", base.clone()),
            variant(
                "gamma 0.95 a frame",
                GeneralConfig {
                    gamma_frame: Some(0.95),
                    ..base.clone()
                },
            ),
            variant(
                "raw observation",
                GeneralConfig {
                    inputs: Inputs::Obs,
                    ..base.clone()
                },
            ),
            variant(
                "1-frame targets",
                GeneralConfig {
                    target_frames: 1,
                    ..base.clone()
                },
            ),
            variant(
                "hidden 128-128",
                GeneralConfig {
                    hidden: vec![128, 128],
                    ..base
                },
            ),
        ],
        episodes: scale.pick(3, 30, 100),
        eval_seed: EVAL_SEED + seed,
    }
}

/// Trains every variant on every seed and plays the kept and final nets greedily.
pub fn run(c: &Config, io: &Io) -> anyhow::Result<Outcome> {
    let game = Game::new(env(&c.env)?)?;
    let source = Source::Env(game.config().clone());
    let per_run = |v: &Variant| v.recipe.frames / 1000 + 2 * c.episodes;
    io.bar
        .set_length(c.variants.iter().map(per_run).sum::<u64>() * c.seeds.len() as u64);
    let mut files = Vec::new();
    let mut csv = String::from("variant,seed,net,episodes,mean_hits,ci95,at_cap,wall_train_s\n");
    let mut facts = Vec::new();
    let mut scores: Vec<(String, f64)> = Vec::new();
    let mut all_runs = Vec::new();
    for (i, v) in c.variants.iter().enumerate() {
        let prefix = format!("beyond.ablation-v{i}");
        let runs = train_seeds(
            io, &prefix, &c.env, &source, &v.recipe, &c.seeds, &mut files,
        )?;
        let mut kept = Vec::new();
        for r in &runs {
            for (net, rep) in r.greedy_reports(io, &game, c.episodes, c.eval_seed)? {
                let hits: Vec<f64> = rep.hits();
                let _ = writeln!(
                    csv,
                    "{},{},{net},{},{},{},{},{}",
                    v.name,
                    r.seed,
                    hits.len(),
                    rep.mean_hits,
                    ci95(&hits),
                    rep.at_cap,
                    r.wall_s
                );
                if net == "kept" {
                    kept.push(rep.mean_hits);
                }
                facts.push((
                    format!("{}, seed {}, {net} net", v.name, r.seed),
                    format!(
                        "{:.2} hits greedy, {} at the cap",
                        rep.mean_hits,
                        pct(rep.at_cap)
                    ),
                ));
            }
        }
        scores.push((v.name.clone(), mean(&kept)));
        all_runs.extend(runs.into_iter().map(|r| (v.name.clone(), r)));
    }
    let lines: Vec<(String, &[pong_agents::learn::EvalPoint])> = all_runs
        .iter()
        .map(|(name, r)| (format!("{name}, seed {}", r.seed), &r.evals[..]))
        .collect();
    let chart = validation_chart(
        &format!("Ablation of the general recipe on {}", c.env),
        &lines,
    );
    let recipe = scores.first().map_or(0.0, |s| s.1);
    let worse: Vec<String> = scores[1..]
        .iter()
        .filter(|(_, v)| *v < recipe - 1.0)
        .map(|(n, v)| format!("{n} ({v:.2})"))
        .collect();
    let verdict = format!(
        "kept nets, greedy mean over seeds: recipe {recipe:.2}; more than one hit worse: {}",
        if worse.is_empty() {
            "none".to_string()
        } else {
            worse.join(", ")
        }
    );
    Ok(Outcome {
        csv: Some(csv),
        chart: Some(chart),
        extra_files: files,
        facts,
        notes: vec![format!(
            "Ours. Each variant changes one setting of the recipe ({} frames); evaluation seeds {}+i. The rule \"more than one hit worse than the recipe\" was fixed before the runs.",
            c.variants.first().map_or(0, |v| v.recipe.frames),
            c.eval_seed
        )],
        ..Outcome::no_claim(crate::rules::TARGET, verdict)
    })
}
