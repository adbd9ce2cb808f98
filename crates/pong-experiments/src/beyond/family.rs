//! `beyond.family`: one network trained by the general recipe on a family of games (sizes,
//! racket sizes and speeds, ball speeds, 1–3 balls, 1–2 rackets), evaluated on configs drawn
//! from the same ranges with seeds no training episode used, beside the oracle.

use super::EVAL_SEED;
use super::{eval_cells, pct, per_seed, train_seeds, validation_chart, EvalCell, Trained};
use crate::common::{quoted, Named};
use crate::experiment::{Io, Outcome, Scale};
use crate::stats::mean;
use pong_agents::learn::general::{GeneralConfig, Source};
use pong_env::family::EnvFamily;
use pong_env::Game;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// Configs drawn for evaluation use seeds from here on (training draws
/// `family_seed(seed, j)`, validation `2^40 + j`).
pub const CONFIG_SEED: u64 = 1 << 50;

/// Everything the family run reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// The ranges.
    pub family: EnvFamily,
    /// The training seed.
    pub seed: u64,
    /// The recipe's settings (its defaults for a family but for `frames`).
    pub recipe: GeneralConfig,
    /// Unseen configs to evaluate on: `family.sample(config_seed + i)`.
    pub configs: u64,
    /// See `configs`.
    pub config_seed: u64,
    /// Episodes per config of the oracle and of greedy (the same episodes, so that the
    /// oracle's score shows what those episodes allow).
    pub episodes: u64,
    /// The first evaluation episode's seed.
    pub eval_seed: u64,
    /// Search agents guided by the kept net.
    pub search: Vec<Named>,
    /// Episodes per search agent and config.
    pub search_episodes: u64,
    /// Target: greedy mean over the configs, at least…
    pub greedy_target: f64,
    /// …or the best search agent's, at least.
    pub search_target: f64,
}

/// Training frames of the family's net (the full run; the quick one trains 100 000): room for
/// its validation to level off and show that it holds (docs/experiments.md, "A family of
/// games").
const FRAMES: u64 = 600_000;

/// The config at `scale`, training seed `seed`.
pub fn config(scale: Scale, seed: u64) -> Config {
    let smoke = scale == Scale::Smoke;
    let mut recipe = GeneralConfig {
        frames: scale.pick(3_000, 100_000, FRAMES),
        ..GeneralConfig::for_source(&Source::Family(EnvFamily::default()))
    };
    if smoke {
        recipe.envs = 4;
        recipe.batch = 32;
        recipe.warmup = 500;
        recipe.eval_every = 1_500;
        recipe.eval_episodes = 2;
    }
    Config {
        family: EnvFamily::default(),
        seed,
        recipe,
        configs: scale.pick(2, 4, 10),
        config_seed: CONFIG_SEED + seed,
        episodes: scale.pick(2, 20, 100),
        eval_seed: EVAL_SEED + seed,
        search: vec![Named::new(if smoke {
            "rollout-dvn:horizon=20,budget=2greedy"
        } else {
            "rollout-dvn:horizon=20,budget=1ms"
        })],
        // 5 a config: an episode on a drawn config lasts ~20 000 decisions, 20 s at 1 ms.
        search_episodes: scale.pick(2, 2, 5),
        greedy_target: 14.0,
        search_target: 14.9,
    }
}

/// The one training run on the family, listing the files written.
fn train(c: &Config, io: &Io, files: &mut Vec<String>) -> anyhow::Result<Vec<Trained>> {
    let source = Source::Family(c.family.clone());
    train_seeds(
        io,
        "beyond.family",
        "family",
        &source,
        &c.recipe,
        &[c.seed],
        files,
    )
}

/// The training alone (the runner's pretrain step).
pub fn pretrain(c: &Config, io: &Io) -> anyhow::Result<()> {
    io.bar.set_length(c.recipe.frames / 1000);
    train(c, io, &mut Vec::new()).map(drop)
}

/// Trains one net on the family and plays every unseen config.
pub fn run(c: &Config, io: &Io) -> anyhow::Result<Outcome> {
    let source = Source::Family(c.family.clone());
    let per_config = 2 * c.episodes + c.search.len() as u64 * c.search_episodes;
    io.bar
        .set_length(c.recipe.frames / 1000 + c.configs * per_config);
    let mut files = Vec::new();
    let runs = train(c, io, &mut files)?;
    let Some(net) = runs.first() else {
        anyhow::bail!("no training run");
    };
    let mut csv = String::from(
        "config,width,height,rackets,racket_width,racket_speed,balls,vx_max,vy_max,agent,episodes,mean_hits,at_cap\n",
    );
    let mut by_agent: Vec<(String, Vec<f64>)> = Vec::new();
    let mut greedy_at_cap = Vec::new();
    // Every config's every agent, then all of them played side by side.
    let games = (0..c.configs)
        .map(|i| Ok(Game::new(c.family.sample(c.config_seed + i))?))
        .collect::<anyhow::Result<Vec<Game>>>()?;
    let agents: Vec<Named> = [Named::new("oracle"), Named::new("greedy")]
        .into_iter()
        .chain(c.search.iter().cloned())
        .collect();
    let cells: Vec<EvalCell> = games
        .iter()
        .flat_map(|game| {
            agents.iter().map(move |named| EvalCell {
                game,
                agent: named.agent.clone(),
                model: named.agent.uses_net().then(|| net.kept.clone()),
                episodes: if named.agent.budget().is_some() {
                    c.search_episodes
                } else {
                    c.episodes
                },
            })
        })
        .collect();
    io.bar.set_message(format!("{} configs", c.configs));
    let reports = eval_cells(io, &cells, c.eval_seed)?;
    for (k, (cell, r)) in cells.iter().zip(&reports).enumerate() {
        let (i, cfg) = (k / agents.len(), cell.game.config());
        let agent = &agents[k % agents.len()].label;
        let episodes = cell.episodes;
        let _ = writeln!(
            csv,
            "{i},{},{},{},{},{},{},{},{},{},{episodes},{},{}",
            cfg.width,
            cfg.height,
            cfg.rackets,
            cfg.racket_width,
            cfg.racket_speed,
            cfg.balls,
            cfg.vx_range[1],
            cfg.vy_range[1],
            quoted(agent),
            r.mean_hits,
            r.at_cap
        );
        if agent == "greedy" {
            greedy_at_cap.push(r.at_cap);
        }
        match by_agent.iter_mut().find(|(a, _)| a == agent) {
            Some((_, v)) => v.push(r.mean_hits),
            None => by_agent.push((agent.clone(), vec![r.mean_hits])),
        }
    }
    let score = |name: &str| {
        by_agent
            .iter()
            .find(|(a, _)| a == name)
            .map_or(0.0, |(_, v)| mean(v))
    };
    let greedy = score("greedy");
    let search = c.search.iter().map(|a| score(&a.label)).fold(0.0, f64::max);
    let met = greedy >= c.greedy_target || search >= c.search_target;
    let facts = by_agent
        .iter()
        .map(|(a, v)| {
            let min = v.iter().copied().fold(f64::INFINITY, f64::min);
            (
                format!("`{a}` over {} unseen configs", v.len()),
                format!("mean {:.2} hits (worst config {min:.2})", mean(v)),
            )
        })
        .chain(std::iter::once((
            "training".to_string(),
            net.described(c.recipe.frames),
        )))
        .collect();
    let verdict = format!(
        "target {}: greedy {greedy:.2} (target ≥ {}) or search {search:.2} (target ≥ {}), mean over {} configs never trained on",
        if met { "met" } else { "missed" },
        c.greedy_target,
        c.search_target,
        c.configs
    );
    Ok(Outcome {
        csv: Some(csv),
        chart: Some(validation_chart("General recipe on a family of games: greedy validation on drawn configs", &per_seed(&runs))),
        extra_files: files,
        facts,
        notes: vec![format!(
            "Ours: one net for every game of the family ({}). Evaluation configs are drawn with seeds {}+i, episodes with seeds {}+i; the oracle's score shows what each config allows. Greedy episodes at the cap: {} on average over the configs (per config in the CSV).",
            pong_run::general::describe(&source),
            c.config_seed,
            c.eval_seed,
            pct(mean(&greedy_at_cap))
        )],
        ..Outcome::no_claim(crate::rules::TARGET, verdict)
    })
}
