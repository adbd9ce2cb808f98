//! `beyond.stochastic` (ours): the windy games of docs/game.md §1.8, where no player can know
//! the wind to come. On each windy preset, and on `small` over a sweep of wind strength, the
//! clairvoyant bound (it plans on the episode's realised wind), the fair model-based baseline
//! (`oracle`, planning on the expected wind), greedy on the slack formula, plain search at 1 ms,
//! and the general recipe's DVN trained on that game, greedy and guiding search at 1 ms: how far
//! each falls below the bound as the wind grows, and whether learning + search beats both search
//! alone and the net alone.

use super::EVAL_SEED;
use super::{eval_cells, pct, per_seed, train_all, validation_chart, EvalCell, Job, Trained};
use crate::common::{quoted, Named};
use crate::experiment::{Io, Outcome, Scale};
use crate::stats::ci95;
use pong_agents::learn::general::{GeneralConfig, Source, WINDY_TARGET_SAMPLES};
use pong_agents::{Budget, EvalReport};
use pong_env::{EnvConfig, Game};
use pong_run::plot::{Chart, Series};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// The target, fixed in code before the runs (ours): on at least this many of the three windy
/// presets, the best DVN-guided search at 1 ms scores above both the greedy DVN and the best
/// plain search at 1 ms (mean hits over the same evaluation episodes).
pub const LEARNING_AND_SEARCH_WIN_ON: usize = 2;

/// One game of the experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WindyGame {
    /// Its name in the tables and its models' directory.
    pub name: String,
    /// The complete config.
    pub env: EnvConfig,
    /// Whether it is one of the windy presets (the target is judged on those).
    pub preset: bool,
}

/// Everything the experiment reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// The games: the windy presets, then `small` with the presets' friction and air
    /// resistance at other wind strengths.
    pub games: Vec<WindyGame>,
    /// Training seeds of the recipe on each game.
    pub seeds: Vec<u64>,
    /// The recipe (its seed replaced per run).
    pub recipe: GeneralConfig,
    /// Agents without a network (the bound first).
    pub plain: Vec<Named>,
    /// Agents guided by each game's kept net.
    pub learned: Vec<Named>,
    /// Episodes per agent, game and seed.
    pub episodes: u64,
    /// The first evaluation episode's seed.
    pub eval_seed: u64,
}

/// The wind strengths of the sweep on `small` (both components; 0.2 is `small-windy`'s).
pub const SWEEP: [f64; 4] = [0.0, 0.1, 0.2, 0.3];

/// The config at `scale`, training seeds `seed, seed + 1, …`.
pub fn config(scale: Scale, seed: u64) -> Config {
    // The recipe's defaults for a windy game (ignored on the calm end of the sweep).
    let mut recipe = GeneralConfig {
        frames: scale.pick(3_000, 50_000, 150_000),
        target_samples: WINDY_TARGET_SAMPLES,
        ..GeneralConfig::default()
    };
    if scale == Scale::Smoke {
        recipe.envs = 4;
        recipe.batch = 32;
        recipe.warmup = 500;
        recipe.eval_every = 1_500;
        recipe.eval_episodes = 2;
    }
    let mut games: Vec<WindyGame> = [
        ("small-windy", EnvConfig::small()),
        ("double-windy", EnvConfig::double()),
        ("double-2ball-windy", EnvConfig::double_2ball()),
    ]
    .into_iter()
    .map(|(name, calm)| WindyGame {
        name: name.into(),
        env: calm.windy(),
        preset: true,
    })
    .collect();
    for sigma in SWEEP.into_iter().filter(|&s| s != 0.2) {
        games.push(WindyGame {
            name: format!("small, wind {sigma}"),
            env: EnvConfig {
                wind: sigma,
                wind_vertical: sigma,
                ..EnvConfig::small().windy()
            },
            preset: false,
        });
    }
    if scale == Scale::Smoke {
        games.truncate(2);
    }
    // The smoke test's budget in frames, above the cheapest decision on double pong (nine
    // root actions), so that two smoke runs give the same tables.
    let named = |list: &[&str]| -> Vec<Named> {
        list.iter()
            .map(|a| {
                let n = Named::new(a);
                match (scale, n.agent.budget()) {
                    (Scale::Smoke, Some(_)) => {
                        let agent = n.agent.clone().with_budget(Budget::Frames(1000));
                        n.with_agent(agent)
                    }
                    _ => n,
                }
            })
            .collect()
    };
    Config {
        games,
        seeds: (0..scale.pick(1, 1, 2)).map(|k| seed + k).collect(),
        recipe,
        plain: named(&[
            "clairvoyant",
            "oracle",
            "slack",
            // Common random numbers: chosen on validation episodes (docs/algorithms.md §4,
            // chance), where RR sampling the wind played best with them.
            "rollout:budget=1ms,crn=true",
            "mcts:budget=1ms,norm=true",
        ]),
        learned: named(&[
            "greedy",
            "rollout-dvn:budget=1ms,crn=true",
            "mcts-dvn:budget=1ms,norm=true",
        ]),
        episodes: scale.pick(2, 10, 50),
        eval_seed: EVAL_SEED + seed,
    }
}

/// The models' directory prefix of game `g` (names with spaces and commas make poor paths).
fn prefix(g: usize) -> String {
    format!("beyond.stochastic-g{g}")
}

/// Trains the recipe on every game and seed (no clock: beside the other experiments).
pub fn pretrain(c: &Config, io: &Io) -> anyhow::Result<()> {
    train(c, io, &mut Vec::new()).map(|_| ())
}

/// The recipe on every game and seed, side by side, game by game in the result.
fn train(c: &Config, io: &Io, files: &mut Vec<String>) -> anyhow::Result<Vec<Vec<Trained>>> {
    let sources: Vec<Source> = c.games.iter().map(|g| Source::Env(g.env.clone())).collect();
    let prefixes: Vec<String> = (0..c.games.len()).map(prefix).collect();
    let mut jobs = Vec::new();
    for (g, wg) in c.games.iter().enumerate() {
        for &seed in &c.seeds {
            jobs.push(Job {
                prefix: &prefixes[g],
                name: &wg.name,
                source: &sources[g],
                recipe: &c.recipe,
                seed,
                pixels: None,
            });
        }
    }
    let runs = train_all(io, &jobs, files)?;
    let mut out: Vec<Vec<Trained>> = (0..c.games.len()).map(|_| Vec::new()).collect();
    for (k, r) in runs.into_iter().enumerate() {
        out[k / c.seeds.len()].push(r);
    }
    Ok(out)
}

/// One evaluated cell.
struct Row {
    game: usize,
    seed: Option<u64>,
    label: String,
    report: EvalReport,
}

/// Plays every agent on every game (learned ones with each seed's kept net), judges the target.
pub fn run(c: &Config, io: &Io) -> anyhow::Result<Outcome> {
    let per_game = c.plain.len() + c.learned.len() * c.seeds.len();
    let frames: u64 = c.recipe.frames / 1000 * (c.games.len() * c.seeds.len()) as u64;
    io.bar
        .set_length(frames + (c.games.len() * per_game) as u64 * c.episodes);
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
        for n in &c.plain {
            cells.push(EvalCell {
                game,
                agent: n.agent.clone(),
                model: None,
                episodes: c.episodes,
            });
            keys.push((g, None, n.label.clone()));
        }
        for r in &runs[g] {
            for n in &c.learned {
                cells.push(EvalCell {
                    game,
                    agent: n.agent.clone(),
                    model: Some(r.kept.clone()),
                    episodes: c.episodes,
                });
                keys.push((g, Some(r.seed), n.label.clone()));
            }
        }
    }
    let reports = eval_cells(io, &cells, c.eval_seed)?;
    let rows: Vec<Row> = keys
        .into_iter()
        .zip(reports)
        .map(|((game, seed, label), report)| Row {
            game,
            seed,
            label,
            report,
        })
        .collect();
    let csv = table(c, &rows);
    let (met, judged) = judge(c, &rows);
    let mut facts = Vec::new();
    for (g, wg) in c.games.iter().enumerate() {
        let bound = mean_of(&rows, g, &c.plain[0].label);
        for row in rows.iter().filter(|r| r.game == g) {
            facts.push((
                format!(
                    "{}, `{}`{}",
                    wg.name,
                    row.label,
                    row.seed.map_or(String::new(), |s| format!(", net of seed {s}"))
                ),
                format!(
                    "{:.2} hits ({} of the clairvoyant's {bound:.2}), {} at the cap, {:.0} frames and {:.0} net evaluations a decision",
                    row.report.mean_hits,
                    pct(row.report.mean_hits / bound.max(1e-9)),
                    pct(row.report.at_cap),
                    row.report.frames_used.mean,
                    row.report.net_evals.mean
                ),
            ));
        }
    }
    let verdict = format!(
        "target {} (learning + search above both the greedy net and plain search at 1 ms on ≥ {LEARNING_AND_SEARCH_WIN_ON} of 3 windy presets): {}",
        if met { "met" } else { "missed" },
        judged.join("; ")
    );
    let mut lines: Vec<(String, &[pong_agents::learn::EvalPoint])> = Vec::new();
    for (g, rs) in runs.iter().enumerate() {
        for (label, evals) in per_seed(rs) {
            lines.push((format!("{}, {label}", c.games[g].name), evals));
        }
    }
    pong_run::plot::write_chart(
        &io.path("beyond.stochastic-training"),
        &validation_chart("General recipe on the windy games", &lines),
    )?;
    files.extend([
        "beyond.stochastic-training.svg".to_string(),
        "beyond.stochastic-training.png".to_string(),
    ]);
    Ok(Outcome {
        csv: Some(csv),
        chart: Some(sweep_chart(c, &rows)),
        extra_files: files,
        facts,
        notes: vec![format!(
            "Ours. Wind, friction and air resistance as docs/game.md §1.8 defines them; the `-windy` presets and `small` at wind strengths {SWEEP:?} (both components, the presets' friction 0.5 and air resistance 0.0005). `clairvoyant` plans on the episode's realised wind: an upper bound, not a fair player; `oracle` plans on the expected wind and is the fair model-based baseline. Search agents get 1 ms a decision (real time, the network's cost included); the general recipe ({} frames) trains on each game, seeds {:?}. Evaluation episodes {}+i, {} per cell. The target was fixed in code before the runs.",
            c.recipe.frames, c.seeds, c.eval_seed, c.episodes
        )],
        ..Outcome::no_claim(crate::rules::TARGET, verdict)
    })
}

/// Mean hits of `label` on game `g`, over the seeds of its nets.
fn mean_of(rows: &[Row], g: usize, label: &str) -> f64 {
    let xs: Vec<f64> = rows
        .iter()
        .filter(|r| r.game == g && r.label == label)
        .map(|r| r.report.mean_hits)
        .collect();
    if xs.is_empty() {
        f64::NAN
    } else {
        xs.iter().sum::<f64>() / xs.len() as f64
    }
}

/// The best mean among `labels` on game `g`, with its label.
fn best_of<'a>(rows: &[Row], g: usize, labels: impl Iterator<Item = &'a str>) -> (String, f64) {
    labels
        .map(|l| (l.to_string(), mean_of(rows, g, l)))
        .filter(|(_, v)| v.is_finite())
        .fold((String::new(), f64::NEG_INFINITY), |b, x| {
            if x.1 > b.1 {
                x
            } else {
                b
            }
        })
}

/// Whether the target holds, and what was found on each windy preset.
fn judge(c: &Config, rows: &[Row]) -> (bool, Vec<String>) {
    let plain_search = || {
        c.plain
            .iter()
            .filter(|n| n.agent.budget().is_some())
            .map(|n| n.label.as_str())
    };
    let guided = || {
        c.learned
            .iter()
            .filter(|n| n.agent.budget().is_some())
            .map(|n| n.label.as_str())
    };
    let greedy = c
        .learned
        .iter()
        .find(|n| n.agent.budget().is_none())
        .map(|n| n.label.as_str());
    let mut wins = 0;
    let mut said = Vec::new();
    for (g, wg) in c.games.iter().enumerate().filter(|(_, w)| w.preset) {
        let (gl, gv) = best_of(rows, g, guided());
        let (pl, pv) = best_of(rows, g, plain_search());
        let net = greedy.map_or(f64::NAN, |l| mean_of(rows, g, l));
        let bound = mean_of(rows, g, &c.plain[0].label);
        let win = gv > pv && gv > net;
        wins += win as usize;
        said.push(format!(
            "{}: `{gl}` {gv:.2} vs greedy net {net:.2}, `{pl}` {pv:.2} ({}; {} of the clairvoyant's {bound:.2})",
            wg.name,
            if win { "wins" } else { "does not win" },
            pct(gv.max(pv).max(net) / bound.max(1e-9))
        ));
    }
    (wins >= LEARNING_AND_SEARCH_WIN_ON, said)
}

fn table(c: &Config, rows: &[Row]) -> String {
    let mut csv = String::from(
        "game,wind,seed,agent,episodes,mean_hits,ci95,at_cap,of_clairvoyant,frames_used_mean,frames_used_max,net_evals_mean,net_evals_max,wall_decisions_per_s\n",
    );
    for row in rows {
        let g = &c.games[row.game];
        let bound = mean_of(rows, row.game, &c.plain[0].label);
        let hits = row.report.hits();
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            quoted(&g.name),
            g.env.wind,
            row.seed.map_or(String::new(), |s| s.to_string()),
            quoted(&row.label),
            hits.len(),
            row.report.mean_hits,
            ci95(&hits),
            row.report.at_cap,
            row.report.mean_hits / bound.max(1e-9),
            row.report.frames_used.mean,
            row.report.frames_used.max,
            row.report.net_evals.mean,
            row.report.net_evals.max,
            row.report.decisions_per_s
        );
    }
    csv
}

/// Mean hits against the wind strength on `small` (the sweep and `small-windy`), one line per
/// agent.
fn sweep_chart(c: &Config, rows: &[Row]) -> Chart {
    let small: Vec<usize> = c
        .games
        .iter()
        .enumerate()
        .filter(|(_, g)| g.env.rackets == 1 && g.env.balls == 1)
        .map(|(i, _)| i)
        .collect();
    let labels: Vec<&str> = c
        .plain
        .iter()
        .chain(&c.learned)
        .map(|n| n.label.as_str())
        .collect();
    let series = labels
        .iter()
        .enumerate()
        .map(|(i, &l)| {
            let mut pts: Vec<(f64, f64)> = small
                .iter()
                .map(|&g| (c.games[g].env.wind, mean_of(rows, g, l)))
                .filter(|p| p.1.is_finite())
                .collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            Series::line(l, pts, i, true)
        })
        .collect();
    Chart {
        title: "Windy small: mean hits as the wind grows (clairvoyant = bound)".into(),
        x_label: "wind strength σ, px/frame² (horizontal and vertical)".into(),
        y_label: format!("mean hits ({} evaluation episodes)", c.episodes),
        series,
        marks: Vec::new(),
        log_x: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn games_are_the_windy_presets_and_the_sweep() {
        let c = config(Scale::Full, 1);
        let names: Vec<&str> = c.games.iter().map(|g| g.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "small-windy",
                "double-windy",
                "double-2ball-windy",
                "small, wind 0",
                "small, wind 0.1",
                "small, wind 0.3"
            ]
        );
        assert!(c.games[3].env.wind == 0.0 && c.games[3].env.is_windy().eq(&false));
        assert_eq!(c.games[1].env, EnvConfig::preset("double-windy").unwrap());
        assert_eq!(c.plain[0].label, "clairvoyant");
        assert!(c.eval_seed >= EVAL_SEED);
    }
}
