//! `beyond.family`: one network trained by the general recipe on a family of games (sizes,
//! racket sizes and speeds, ball speeds, 1–3 balls, 1–2 rackets), once per training seed,
//! evaluated on held-out configs drawn from the same ranges by a seed fixed in `targets.toml`
//! (never drawn before, never used for a choice), beside the oracle on the same episodes.

use super::targets::TUNING_CONFIG_SEED;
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

/// Everything the family run reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// The ranges.
    pub family: EnvFamily,
    /// The training seeds, one net each.
    pub seeds: Vec<u64>,
    /// The recipe's settings (its defaults for a family but for `frames`).
    pub recipe: GeneralConfig,
    /// Held-out configs to evaluate on: `family.sample(config_seed + i)`.
    pub configs: u64,
    /// See `configs` (`targets.toml`'s `held_out_config_seed` + S).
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
    /// The target (`targets.toml`): per training seed, greedy within `greedy_gap` hits of the
    /// oracle on the same configs and episodes, or the best search agent within `search_gap`.
    pub target: super::targets::FamilyTarget,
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
    let target = super::targets::targets().family;
    Config {
        family: EnvFamily::default(),
        seeds: (0..scale.pick(1, 3, 3)).map(|k| seed + k).collect(),
        recipe,
        configs: scale.pick(2, 4, 10),
        config_seed: target.held_out_config_seed + seed,
        episodes: scale.pick(2, 20, 100),
        eval_seed: EVAL_SEED + seed,
        search: vec![Named::new(if smoke {
            "rollout-dvn:horizon=20,budget=2greedy"
        } else {
            "rollout-dvn:horizon=20,budget=1ms"
        })],
        // 5 a config: an episode on a drawn config lasts ~20 000 decisions, 20 s at 1 ms.
        search_episodes: scale.pick(2, 2, 5),
        target,
    }
}

/// The training runs on the family, one a seed, listing the files written.
fn train(c: &Config, io: &Io, files: &mut Vec<String>) -> anyhow::Result<Vec<Trained>> {
    let source = Source::Family(c.family.clone());
    train_seeds(
        io,
        "beyond.family",
        "family",
        &source,
        &c.recipe,
        &c.seeds,
        files,
    )
}

/// The training alone (the runner's pretrain step).
pub fn pretrain(c: &Config, io: &Io) -> anyhow::Result<()> {
    io.bar
        .set_length(c.recipe.frames / 1000 * c.seeds.len() as u64);
    train(c, io, &mut Vec::new()).map(drop)
}

/// Trains one net a seed on the family and plays every held-out config with each.
pub fn run(c: &Config, io: &Io) -> anyhow::Result<Outcome> {
    let source = Source::Family(c.family.clone());
    let n = c.seeds.len() as u64;
    let per_config = 2 * c.episodes + n * (c.episodes + c.search.len() as u64 * c.search_episodes);
    io.bar
        .set_length(c.recipe.frames / 1000 * n + c.configs * per_config);
    let mut files = Vec::new();
    let runs = train(c, io, &mut files)?;
    anyhow::ensure!(!runs.is_empty(), "no training run");
    let mut csv = String::from(
        "config,width,height,rackets,racket_width,racket_speed,balls,vx_max,vy_max,seed,agent,episodes,mean_hits,at_cap\n",
    );
    let games = (0..c.configs)
        .map(|i| Ok(Game::new(c.family.sample(c.config_seed + i))?))
        .collect::<anyhow::Result<Vec<Game>>>()?;
    // Per config: the oracle once, then every seed's greedy and search agents; all played side
    // by side, each on the same episodes.
    // The slack formula alone (no net) shows what the nets add over their inputs.
    let mut players: Vec<(Option<&Trained>, Named)> =
        vec![(None, Named::new("oracle")), (None, Named::new("slack"))];
    for r in &runs {
        players.push((Some(r), Named::new("greedy")));
        players.extend(c.search.iter().map(|a| (Some(r), a.clone())));
    }
    let cells: Vec<EvalCell> = games
        .iter()
        .flat_map(|game| {
            players.iter().map(move |(run, named)| EvalCell {
                game,
                agent: named.agent.clone(),
                model: run
                    .filter(|_| named.agent.uses_net())
                    .map(|r| r.kept.clone()),
                episodes: if named.agent.budget().is_some() {
                    c.search_episodes
                } else {
                    c.episodes
                },
            })
        })
        .collect();
    io.bar
        .set_message(format!("{} configs × {} nets", c.configs, runs.len()));
    let reports = eval_cells(io, &cells, c.eval_seed)?;
    // Mean hits over the configs, by (training seed, agent); the oracle's under seed 0.
    let mut by: Vec<((u64, String), Vec<f64>)> = Vec::new();
    let mut greedy_at_cap = Vec::new();
    for (k, (cell, r)) in cells.iter().zip(&reports).enumerate() {
        let (i, cfg) = (k / players.len(), cell.game.config());
        let (run, named) = &players[k % players.len()];
        let seed = run.map_or(0, |r| r.seed);
        let _ = writeln!(
            csv,
            "{i},{},{},{},{},{},{},{},{},{seed},{},{},{},{}",
            cfg.width,
            cfg.height,
            cfg.rackets,
            cfg.racket_width,
            cfg.racket_speed,
            cfg.balls,
            cfg.vx_range[1],
            cfg.vy_range[1],
            quoted(&named.label),
            cell.episodes,
            r.mean_hits,
            r.at_cap
        );
        if named.label == "greedy" {
            greedy_at_cap.push(r.at_cap);
        }
        let key = (seed, named.label.clone());
        match by.iter_mut().find(|(k, _)| *k == key) {
            Some((_, v)) => v.push(r.mean_hits),
            None => by.push((key, vec![r.mean_hits])),
        }
    }
    let score = |seed: u64, name: &str| {
        by.iter()
            .find(|((s, a), _)| *s == seed && a == name)
            .map_or(0.0, |(_, v)| mean(v))
    };
    let (oracle, slack) = (score(0, "oracle"), score(0, "slack"));
    let t = &c.target;
    let per_seed_line: Vec<(bool, String)> = runs
        .iter()
        .map(|r| {
            let greedy = score(r.seed, "greedy");
            let search = c
                .search
                .iter()
                .map(|a| score(r.seed, &a.label))
                .fold(f64::NEG_INFINITY, f64::max);
            let met = greedy >= oracle - t.greedy_gap - 1e-9
                || (!c.search.is_empty() && search >= oracle - t.search_gap - 1e-9);
            (
                met,
                format!(
                    "seed {}: greedy {greedy:.2}{} ({})",
                    r.seed,
                    if c.search.is_empty() {
                        String::new()
                    } else {
                        format!(", search {search:.2}")
                    },
                    if met { "met" } else { "missed" }
                ),
            )
        })
        .collect();
    let met = per_seed_line.iter().all(|(m, _)| *m);
    let facts = by
        .iter()
        .map(|((seed, a), v)| {
            let min = v.iter().copied().fold(f64::INFINITY, f64::min);
            (
                if *seed == 0 {
                    format!("`{a}` over {} held-out configs", v.len())
                } else {
                    format!("seed {seed}, `{a}` over {} held-out configs", v.len())
                },
                format!("mean {:.2} hits (worst config {min:.2})", mean(v)),
            )
        })
        .chain(runs.iter().map(|r| {
            (
                format!("training, seed {}", r.seed),
                r.described(c.recipe.frames),
            )
        }))
        .collect();
    let verdict = format!(
        "target {} for every seed: greedy within {} hits of the oracle ({oracle:.2} on the same configs and episodes) or search within {}, mean over {} held-out configs; {}; greedy on the slack formula alone, no net: {slack:.2}",
        if met { "met" } else { "missed" },
        t.greedy_gap,
        t.search_gap,
        c.configs,
        per_seed_line
            .iter()
            .map(|(_, l)| l.as_str())
            .collect::<Vec<_>>()
            .join("; ")
    );
    Ok(Outcome {
        csv: Some(csv),
        chart: Some(validation_chart("General recipe on a family of games: greedy validation on drawn configs", &per_seed(&runs))),
        extra_files: files,
        facts,
        notes: vec![format!(
            "Ours: one net for every game of the family ({}), one a training seed. Held-out configs are drawn with seeds {}+i (`targets.toml`; no run drew from that range before the target was committed, and no setting was chosen on it), episodes with seeds {}+i; the oracle's score shows what each config allows. The family settings of the recipe were tuned on the configs drawn with seeds {}+S+i, which judge nothing. Greedy episodes at the cap: {} on average over configs and seeds (per config in the CSV).",
            pong_run::general::describe(&source),
            c.config_seed,
            c.eval_seed,
            TUNING_CONFIG_SEED,
            pct(mean(&greedy_at_cap))
        )],
        ..Outcome::no_claim(crate::rules::TARGET, verdict)
    })
}
