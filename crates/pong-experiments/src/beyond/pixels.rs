//! `beyond.pixels` (ours, after the thesis's §5.1): a value net that sees only the screen. On
//! each game the convolutional value net of docs/algorithms.md §3.6 (trained on the picture)
//! against the general recipe's MLP on the raw observation and on the general features, all
//! three trained for the same env frames, each played greedily and guiding random-rollout
//! search at 1 ms (real time, the network's cost included) and at a matched frame budget (every
//! network evaluation charged its cost in frames); what training cost per frame.

use super::EVAL_SEED;
use super::{eval_cells, pct, train_all, validation_chart, EvalCell, Job, Trained};
use crate::common::{quoted, Named};
use crate::experiment::{Io, Outcome, Scale};
use crate::stats::ci95;
use pong_agents::learn::general::{GeneralConfig, Inputs, Source};
use pong_agents::learn::pixels::pixel_defaults;
use pong_agents::{Budget, EvalReport};
use pong_env::pixels::PixelConfig;
use pong_env::{EnvConfig, Game};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// The targets, fixed in code before the runs (ours; the issue's): on `small`, the pixel net
/// played greedily scores at least this many hits on average over its seeds …
pub const GREEDY_TARGET: f64 = 14.0;
/// … and guiding RR at 1 ms at least this many …
pub const SEARCH_TARGET: f64 = 14.5;
/// … after at most this many minutes of training on the machine at hand.
pub const TRAIN_MINUTES: f64 = 15.0;

/// One game of the experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PixelGame {
    /// Its name in the tables and its models' directories.
    pub name: String,
    /// The complete config.
    pub env: EnvConfig,
}

/// One learner: a net and what it reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Learner {
    /// Its label and directory key.
    pub key: String,
    /// The pixels a convolutional net sees (`pixels:…`), or none for an MLP.
    pub pixels: Option<String>,
    /// The recipe (its seed replaced per run; `inputs` says what an MLP reads).
    pub recipe: GeneralConfig,
}

/// Everything the experiment reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// The games.
    pub games: Vec<PixelGame>,
    /// Training seeds of every learner on every game.
    pub seeds: Vec<u64>,
    /// The learners, the pixel net first; all train for the same frames.
    pub learners: Vec<Learner>,
    /// The agents each kept net plays.
    pub agents: Vec<Named>,
    /// Episodes per cell.
    pub episodes: u64,
    /// The first evaluation episode's seed.
    pub eval_seed: u64,
}

/// The config at `scale`, training seeds `seed, seed + 1, …`.
pub fn config(scale: Scale, seed: u64) -> Config {
    let frames = scale.pick(600, 15_000, 150_000);
    let small = EnvConfig::small();
    let mut pixel = GeneralConfig {
        frames,
        ..pixel_defaults(&small)
    };
    let mut vector = GeneralConfig {
        frames,
        ..GeneralConfig::default()
    };
    // Validations at the same frames for every learner, so that the curves compare.
    vector.eval_every = pixel.eval_every;
    vector.eval_episodes = pixel.eval_episodes;
    if scale == Scale::Quick {
        pixel.eval_every = 5_000;
        vector.eval_every = 5_000;
    }
    if scale == Scale::Smoke {
        for r in [&mut pixel, &mut vector] {
            r.envs = 3;
            r.batch = 5;
            r.replay = 400;
            r.warmup = 100;
            r.eval_every = 300;
            r.eval_episodes = 2;
            r.eval_hit_cap = 2;
        }
    }
    // Two frames a stack: a leaf then costs 4 306 frames instead of 6 566 with four, and the
    // two scored alike on validation episodes (docs/algorithms.md §3.6). The smoke test's
    // picture is small enough for its tiny budgets.
    let pixels = match scale {
        Scale::Smoke => PixelConfig { scale: 8, stack: 2 },
        _ => PixelConfig { scale: 4, stack: 2 },
    };
    let mut games = vec![
        PixelGame {
            name: "small".into(),
            env: small,
        },
        PixelGame {
            name: "double".into(),
            env: EnvConfig::double(),
        },
        PixelGame {
            name: "large".into(),
            env: EnvConfig::large(),
        },
    ];
    games.truncate(scale.pick(1, 1, 3));
    let learners = vec![
        Learner {
            key: "cnn-pixels".into(),
            pixels: Some(pixels.to_string()),
            recipe: pixel,
        },
        Learner {
            key: "mlp-observation".into(),
            pixels: None,
            recipe: GeneralConfig {
                inputs: Inputs::Obs,
                ..vector.clone()
            },
        },
        Learner {
            key: "mlp-general".into(),
            pixels: None,
            recipe: vector,
        },
    ];
    // A matched frame budget: above the pixel net's cheapest decision on double pong (nine
    // root actions, each valued once at about 5 600 frames an evaluation).
    // The smoke test plays frame budgets only, so that two smoke runs give the same tables.
    let (clock, matched) = match scale {
        Scale::Smoke => (Some(20_000), 30_000),
        _ => (None, 100_000),
    };
    let agents = ["greedy", "rollout-dvn:budget=1ms", "rollout-dvn"]
        .iter()
        .map(|a| {
            let n = Named::new(a);
            let frames = match *a {
                "rollout-dvn:budget=1ms" => clock,
                "rollout-dvn" => Some(matched),
                _ => None,
            };
            match frames {
                Some(f) => {
                    let agent = n.agent.clone().with_budget(Budget::Frames(f));
                    n.with_agent(agent)
                }
                None => n,
            }
        })
        .collect();
    Config {
        games,
        seeds: (0..scale.pick(1, 1, 2)).map(|k| seed + k).collect(),
        learners,
        agents,
        episodes: scale.pick(2, 20, 100),
        eval_seed: EVAL_SEED + seed,
    }
}

/// Trains every learner on every game and seed (no clock: beside the other experiments).
pub fn pretrain(c: &Config, io: &Io) -> anyhow::Result<()> {
    train(c, io, &mut Vec::new()).map(|_| ())
}

/// A learner's pixels, read.
fn pixels_of(l: &Learner) -> anyhow::Result<Option<PixelConfig>> {
    l.pixels
        .as_deref()
        .map(|p| PixelConfig::parse(p).map_err(|e| anyhow::anyhow!("{}: {}", l.key, e.0)))
        .transpose()
}

/// Every run, indexed `[game][learner][seed]`.
fn train(c: &Config, io: &Io, files: &mut Vec<String>) -> anyhow::Result<Vec<Vec<Vec<Trained>>>> {
    let sources: Vec<Source> = c.games.iter().map(|g| Source::Env(g.env.clone())).collect();
    let pixels = c
        .learners
        .iter()
        .map(pixels_of)
        .collect::<anyhow::Result<Vec<_>>>()?;
    let prefixes: Vec<Vec<String>> = c
        .games
        .iter()
        .map(|g| {
            c.learners
                .iter()
                .map(|l| format!("beyond.pixels-{}-{}", g.name, l.key))
                .collect()
        })
        .collect();
    let mut jobs = Vec::new();
    for (g, pg) in c.games.iter().enumerate() {
        for (l, learner) in c.learners.iter().enumerate() {
            for &seed in &c.seeds {
                jobs.push(Job {
                    prefix: &prefixes[g][l],
                    name: &pg.name,
                    source: &sources[g],
                    recipe: &learner.recipe,
                    seed,
                    pixels: pixels[l],
                });
            }
        }
    }
    let mut runs = train_all(io, &jobs, files)?.into_iter();
    let mut out = Vec::new();
    for _ in &c.games {
        let mut per = Vec::new();
        for _ in &c.learners {
            per.push(runs.by_ref().take(c.seeds.len()).collect());
        }
        out.push(per);
    }
    Ok(out)
}

/// One evaluated cell.
struct Row {
    game: usize,
    learner: usize,
    seed: u64,
    agent: String,
    report: EvalReport,
    /// The run's training time and frames.
    wall_s: f64,
    frames: u64,
}

/// Trains every learner, plays every agent with every kept net, judges the targets.
pub fn run(c: &Config, io: &Io) -> anyhow::Result<Outcome> {
    let runs_n = c.games.len() * c.learners.len() * c.seeds.len();
    let frames: u64 = c
        .learners
        .iter()
        .map(|l| l.recipe.frames / 1000)
        .sum::<u64>()
        * (c.games.len() * c.seeds.len()) as u64;
    io.bar
        .set_length(frames + (runs_n * c.agents.len()) as u64 * c.episodes);
    let mut files = Vec::new();
    let runs = train(c, io, &mut files)?;
    let games: Vec<Game> = c
        .games
        .iter()
        .map(|g| Game::new(g.env.clone()))
        .collect::<Result<_, _>>()?;
    let mut cells = Vec::new();
    let mut keys = Vec::new();
    for (g, game) in games.iter().enumerate() {
        for (l, per_seed) in runs[g].iter().enumerate() {
            for r in per_seed {
                for n in &c.agents {
                    cells.push(EvalCell {
                        game,
                        agent: n.agent.clone(),
                        model: Some(r.kept.clone()),
                        episodes: c.episodes,
                    });
                    keys.push((g, l, r.seed, n.label.clone(), r.wall_s));
                }
            }
        }
    }
    let reports = eval_cells(io, &cells, c.eval_seed)?;
    let rows: Vec<Row> = keys
        .into_iter()
        .zip(reports)
        .map(|((game, learner, seed, agent, wall_s), report)| Row {
            game,
            learner,
            seed,
            agent,
            report,
            wall_s,
            frames: c.learners[learner].recipe.frames,
        })
        .collect();
    let mut facts = Vec::new();
    for row in &rows {
        facts.push((
            format!(
                "{}, {}, seed {}, `{}`",
                c.games[row.game].name, c.learners[row.learner].key, row.seed, row.agent
            ),
            format!(
                "{:.2} hits, {} at the cap, {:.0} frames and {:.1} net evaluations a decision; trained {} frames in {:.0} s ({:.0} µs a frame)",
                row.report.mean_hits,
                pct(row.report.at_cap),
                row.report.frames_used.mean,
                row.report.net_evals.mean,
                row.frames,
                row.wall_s,
                1e6 * row.wall_s / row.frames.max(1) as f64
            ),
        ));
    }
    let verdict = judge(c, &rows);
    let mut lines: Vec<(String, &[pong_agents::learn::EvalPoint])> = Vec::new();
    for (g, per_learner) in runs.iter().enumerate() {
        for (l, per_seed) in per_learner.iter().enumerate() {
            for r in per_seed {
                let label = format!(
                    "{}, {}, seed {}",
                    c.games[g].name, c.learners[l].key, r.seed
                );
                lines.push((label, &r.evals[..]));
            }
        }
    }
    let chart = validation_chart(
        "A value net on pixels against MLPs on vectors, equal env frames",
        &lines,
    );
    Ok(Outcome {
        csv: Some(table(c, &rows)),
        chart: Some(chart),
        extra_files: files,
        facts,
        notes: vec![format!(
            "Ours. `cnn-pixels`: the convolutional value net of docs/algorithms.md §3.6 on {}; `mlp-observation`: the general recipe's MLP on the raw observation (min-max scaled); `mlp-general`: the general recipe as it is (its features read closed-form pieces of the exact model). Every learner trains {} env frames, seeds {:?}. Search budgets: 1 ms of real time (the network's cost included) and a frame budget in which every network evaluation is charged its cost in frames, 4 + ⌈multiply-adds / 200⌉ (the pixel net 4 306 frames on small, an MLP a few dozen). Evaluation episodes {}+i, {} per cell. The targets were fixed in code before the runs (≥ {GREEDY_TARGET} greedy and ≥ {SEARCH_TARGET} with RR at 1 ms on small, ≤ {TRAIN_MINUTES} min of training).",
            c.learners[0].pixels.as_deref().unwrap_or("pixels"),
            c.learners[0].recipe.frames,
            c.seeds,
            c.eval_seed,
            c.episodes
        )],
        ..Outcome::no_claim(crate::rules::TARGET, verdict)
    })
}

/// The mean over seeds of `agent`'s hits with learner `l`'s nets on game `g`.
fn mean_of(rows: &[Row], g: usize, l: usize, agent: &str) -> f64 {
    let xs: Vec<f64> = rows
        .iter()
        .filter(|r| r.game == g && r.learner == l && r.agent == agent)
        .map(|r| r.report.mean_hits)
        .collect();
    if xs.is_empty() {
        f64::NAN
    } else {
        xs.iter().sum::<f64>() / xs.len() as f64
    }
}

/// The targets on `small` (the first game) for the pixel net (the first learner).
fn judge(c: &Config, rows: &[Row]) -> String {
    let greedy = mean_of(rows, 0, 0, &c.agents[0].label);
    let search = mean_of(rows, 0, 0, &c.agents[1].label);
    let minutes = rows
        .iter()
        .filter(|r| r.game == 0 && r.learner == 0)
        .map(|r| r.wall_s / 60.0)
        .fold(0.0, f64::max);
    let checks = [
        greedy >= GREEDY_TARGET,
        search >= SEARCH_TARGET,
        minutes <= TRAIN_MINUTES,
    ];
    let met = checks.iter().all(|&b| b);
    let others: Vec<String> = (1..c.learners.len())
        .map(|l| {
            format!(
                "{} greedy {:.2}, `{}` {:.2}",
                c.learners[l].key,
                mean_of(rows, 0, l, &c.agents[0].label),
                c.agents[1].label,
                mean_of(rows, 0, l, &c.agents[1].label)
            )
        })
        .collect();
    format!(
        "target {} on {}: pixel net greedy {greedy:.2} (≥ {GREEDY_TARGET}), `{}` {search:.2} (≥ {SEARCH_TARGET}), trained in {minutes:.1} min (≤ {TRAIN_MINUTES}); at equal frames {}",
        if met { "met" } else { "missed" },
        c.games[0].name,
        c.agents[1].label,
        others.join("; ")
    )
}

fn table(c: &Config, rows: &[Row]) -> String {
    let mut csv = String::from(
        "game,learner,seed,agent,episodes,mean_hits,ci95,at_cap,frames_used_mean,net_evals_mean,work_mean,work_max,train_frames,wall_train_s,wall_train_us_per_frame\n",
    );
    for row in rows {
        let hits = row.report.hits();
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            quoted(&c.games[row.game].name),
            quoted(&c.learners[row.learner].key),
            row.seed,
            quoted(&row.agent),
            hits.len(),
            row.report.mean_hits,
            ci95(&hits),
            row.report.at_cap,
            row.report.frames_used.mean,
            row.report.net_evals.mean,
            row.report.work.mean,
            row.report.work.max,
            row.frames,
            row.wall_s,
            1e6 * row.wall_s / row.frames.max(1) as f64
        );
    }
    csv
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn learners_train_equal_frames_and_the_pixel_net_comes_first() {
        for scale in [Scale::Smoke, Scale::Quick, Scale::Full] {
            let c = config(scale, 1);
            assert!(c.learners[0].pixels.is_some());
            assert!(c.learners[1..].iter().all(|l| l.pixels.is_none()));
            let f = c.learners[0].recipe.frames;
            assert!(c.learners.iter().all(|l| l.recipe.frames == f));
            assert_eq!(c.games[0].name, "small");
            assert!(c.learners.iter().all(|l| pixels_of(l).is_ok()));
        }
        assert_eq!(config(Scale::Full, 1).games.len(), 3);
    }
}
