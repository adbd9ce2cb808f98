//! `planners` (ours): every planner at matched compute — greedy DVN, RR, RR + DVN, MCTS, MCTS +
//! DVN (with and without tree reuse and Q normalisation), and the Gumbel root with and without
//! a DVN — on `small`, `double` and `double-2ball`, at frame budgets and at real-time budgets
//! (the network's forward passes run inside the timed decision, so their cost is charged), each
//! guided by value networks of three strengths.
//!
//! The networks: one general-recipe run per game (`models/planners.<env>-s<seed>/`), validated
//! often; its snapshots are the same net at every strength it went through. The weak and the
//! middle net are the snapshots taken after the warmup (nets that have learnt from something)
//! whose validation score (validation seeds, never the evaluation seeds) is nearest to 10% and
//! 35% of the validation cap of 30 (≈ 3 and ≈ 8 of 15 hits at the evaluation cap), if it lies
//! within half the target of it; otherwise the game has no net of that strength, and the report
//! says so (on `double` even the untrained net validates at 12 of 30). The strong one is the kept
//! net (best validation). Each net's greedy score on the evaluation episodes is in the table, so
//! a cell says what search added to which net.
//!
//! Every planner plays the same episodes (seeds `EVAL_SEED + S + i`); differences between two
//! planners are paired by episode, with a bootstrap 95% interval of the mean difference.

use crate::beyond::{eval_cells, train_all, train_seeds, EvalCell, Job, Trained, EVAL_SEED};
use crate::common::env;
use crate::common::{quoted, spent, Named, SPENT_COLUMNS};
use crate::experiment::{Io, Outcome, Scale};
use crate::stats::{bootstrap_mean_ci, holm, mean, sign_flip_p};
use pong_agents::learn::general::{GeneralConfig, Source};
use pong_agents::Checkpoint;
use pong_agents::{AgentConfig, ValueNet};
use pong_env::Game;
use pong_run::plot::{Chart, Series};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// One game of the table and how its networks are trained.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlannerGame {
    /// The env preset.
    pub env: String,
    /// The general recipe's settings for its networks.
    pub recipe: GeneralConfig,
}

/// Everything the planners table's run reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// The games.
    pub games: Vec<PlannerGame>,
    /// The strengths of net to guide search, as fractions of the validation cap (1: the kept
    /// net, the best validation).
    pub strengths: Vec<f64>,
    /// Planners without a budget (`greedy` needs none). Planners without a network are compared
    /// with RR + DVN on the strong net.
    pub planners: Vec<Named>,
    /// Budgets a decision as multiples of greedy's work on the game's nets (`n` one-step
    /// frames and `n` evaluations, the evaluations charged at the net's cost in frames): every
    /// planner of a game gets the same frames of work, with or without a net.
    pub greedy: Vec<u64>,
    /// Real-time budgets a decision, ms.
    pub time_ms: Vec<f64>,
    /// Episodes per cell, the same for every planner.
    pub episodes: u64,
    /// The first evaluation episode's seed.
    pub eval_seed: u64,
    /// The training seeds of the networks, one run a game each. The first seed's nets are
    /// called `weak`, `middle`, `strong`; another seed's carry it (`strong-s2`).
    pub train_seeds: Vec<u64>,
    /// The hit cap of the evaluation episodes: above the games' 15, so that strong nets are
    /// not all at the cap and planners can be ordered.
    pub hit_cap: u64,
    /// Bootstrap resamples of each interval.
    pub bootstrap: usize,
}

/// The planners, in the table's order; `-dvn` ones and `greedy` are played with every net.
pub const PLANNERS: [&str; 10] = [
    "greedy",
    "rollout:horizon=20",
    "rollout-dvn:horizon=20",
    "mcts",
    "mcts-dvn",
    "mcts-dvn:reuse=true",
    "mcts-dvn:norm=true",
    "mcts-dvn:reuse=true,norm=true",
    "gumbel:horizon=20",
    "gumbel-dvn:horizon=20",
];

/// The config at `scale`.
pub fn config(scale: Scale, seed: u64) -> Config {
    let recipe = |frames: u64, every: u64| {
        let r = GeneralConfig {
            frames,
            eval_every: every,
            seed,
            ..GeneralConfig::default()
        };
        match scale {
            Scale::Smoke => GeneralConfig {
                frames: 3_000,
                envs: 4,
                batch: 32,
                warmup: 500,
                eval_every: 1_000,
                eval_episodes: 2,
                ..r
            },
            _ => r,
        }
    };
    let game = |env: &str, frames: [u64; 2], every: [u64; 2], early: [u64; 2]| PlannerGame {
        env: env.into(),
        recipe: GeneralConfig {
            eval_early_every: scale.pick(0, 0, early[0]),
            eval_early_until: scale.pick(0, 0, early[1]),
            ..recipe(
                scale.pick(0, frames[0], frames[1]),
                scale.pick(0, every[0], every[1]),
            )
        },
    };
    Config {
        games: vec![
            game("small", [30_000, 50_000], [1_000, 1_000], [0, 0]),
            // Double pong is learnt within a few thousand frames (validation 21 of 30 after
            // 5 000 on `double`): validations every 250 frames until 15 000 catch the weak
            // and the middle net on the way.
            game("double", [60_000, 300_000], [3_000, 5_000], [250, 15_000]),
            game(
                "double-2ball",
                [60_000, 300_000],
                [3_000, 5_000],
                [250, 15_000],
            ),
        ],
        // Validation scores (cap 30) of 3 and 10.6: what a player missing each ball with a
        // fixed chance scores at cap 30 when it averages 3 and 8 at cap 15.
        strengths: scale.pick(vec![1.0], vec![0.35, 1.0], vec![0.1, 0.35, 1.0]),
        planners: PLANNERS.map(Named::new).to_vec(),
        greedy: scale.pick(vec![2], vec![2, 16], vec![1, 2, 8, 32, 128]),
        // No 10 ms: 1 ms already buys RR + DVN several times the thesis's 10 ms in Python (5 600
        // frames, a budget above; docs/experiments.md gives the counts), and 10 ms cells would
        // make the full run much longer.
        time_ms: scale.pick(vec![], vec![0.25], vec![0.25, 1.0]),
        episodes: scale.pick(2, 3, 50),
        eval_seed: EVAL_SEED + seed,
        train_seeds: (0..scale.pick(1, 2, 3)).map(|k| seed + k).collect(),
        hit_cap: 30,
        bootstrap: 2000,
    }
}

/// A budget of the table.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Budget {
    None,
    /// A multiple of greedy's work on the game's nets.
    Greedy(u64),
    Ms(f64),
}

impl Budget {
    /// `agent` with this budget (`None`: as it is), a greedy decision costing `greedy` frames.
    fn apply(self, agent: &AgentConfig, greedy: u64) -> AgentConfig {
        match self {
            Budget::None => agent.clone(),
            Budget::Greedy(m) => agent
                .clone()
                .with_budget(pong_agents::Budget::Frames(m * greedy)),
            Budget::Ms(ms) => agent.clone().with_budget(pong_agents::Budget::from_ms(ms)),
        }
    }
    /// The budget as the CSV's `budget` column writes it.
    fn column(self) -> String {
        match self {
            Budget::None => "none".into(),
            Budget::Greedy(m) => format!("{m}greedy"),
            Budget::Ms(ms) => format!("{ms}ms"),
        }
    }
    fn label(self) -> String {
        match self {
            Budget::None => "none".into(),
            Budget::Greedy(m) => format!("{m}× greedy"),
            Budget::Ms(ms) => format!("{ms} ms"),
        }
    }
}

/// One network guiding search.
struct Net {
    label: String,
    path: PathBuf,
    validation: f64,
    frames: u64,
}

/// A line of the report's table: what, and its value.
type Fact = (String, String);

/// How far (a fraction of the target) a snapshot's validation score may lie from a strength's
/// target and still stand for it.
const STRENGTH_TOLERANCE: f64 = 0.5;

/// The snapshot (index into `snaps`: frames, validation score; sorted by frames) that stands for
/// validation score `target`: the nearest among those taken after `warmup` frames (a net that
/// has learnt from something; the earliest wins a tie), if it lies within
/// [`STRENGTH_TOLERANCE`] of the target. `Err` holds the nearest one when none does.
fn nearest_snapshot(
    snaps: &[(u64, f64)],
    target: f64,
    warmup: u64,
) -> Result<usize, Option<usize>> {
    let nearest = snaps
        .iter()
        .enumerate()
        .filter(|(_, s)| s.0 > warmup)
        .min_by(|a, b| (a.1 .1 - target).abs().total_cmp(&(b.1 .1 - target).abs()))
        .map(|(i, _)| i);
    match nearest {
        Some(i) if (snaps[i].1 - target).abs() <= STRENGTH_TOLERANCE * target => Ok(i),
        other => Err(other),
    }
}

/// The nets of a game: the snapshot standing for each strength below 1 and the kept net for
/// 1.0, with a line for each strength no snapshot stands for.
fn pick_nets(
    dir: &Path,
    kept: &Path,
    strengths: &[f64],
    cap: f64,
    warmup: u64,
) -> anyhow::Result<(Vec<Net>, Vec<Fact>)> {
    let mut snaps = Vec::new();
    if let Ok(entries) = std::fs::read_dir(dir.join("snapshots")) {
        for e in entries.flatten() {
            let path = e.path();
            if path.extension().is_some_and(|x| x == "safetensors") {
                let c = Checkpoint::load(&path)?;
                let hits = c
                    .extra
                    .get("validation_hits")
                    .and_then(|v| v.parse::<f64>().ok());
                let frames = c.extra.get("frames").and_then(|v| v.parse::<u64>().ok());
                if let (Some(h), Some(f)) = (hits, frames) {
                    snaps.push((f, h, path));
                }
            }
        }
    }
    // An order that does not depend on the directory's.
    snaps.sort_by_key(|s| s.0);
    let scores: Vec<(u64, f64)> = snaps.iter().map(|s| (s.0, s.1)).collect();
    let kept_ck = Checkpoint::load(kept)?;
    let kept_frames = kept_ck
        .extra
        .get("frames")
        .and_then(|v| v.parse().ok())
        .unwrap_or(0);
    let kept_hits = snaps
        .iter()
        .find(|s| s.0 == kept_frames)
        .map_or(f64::NAN, |s| s.1);
    let mut out = Vec::new();
    let mut missing = Vec::new();
    for &s in strengths {
        if s >= 1.0 {
            out.push(Net {
                label: "strong".into(),
                path: kept.to_path_buf(),
                validation: kept_hits,
                frames: kept_frames,
            });
            continue;
        }
        let label = if s < 0.2 { "weak" } else { "middle" };
        let target = s * cap;
        match nearest_snapshot(&scores, target, warmup) {
            Ok(i) => out.push(Net {
                label: label.into(),
                path: snaps[i].2.clone(),
                validation: snaps[i].1,
                frames: snaps[i].0,
            }),
            Err(nearest) => missing.push((
                label.to_string(),
                format!(
                    "none: no snapshot after the warmup validated within {:.0}% of {target:.1} of {cap}{}",
                    STRENGTH_TOLERANCE * 100.0,
                    nearest.map_or(String::new(), |i| format!(
                        " (nearest: {:.2} after {} frames)",
                        snaps[i].1, snaps[i].0
                    ))
                ),
            )),
        }
    }
    Ok((out, missing))
}

/// One cell's episodes.
struct Cell {
    env: String,
    net: String,
    planner: String,
    budget: Budget,
    hits: Vec<f64>,
    report: pong_agents::EvalReport,
}

/// The prefix of game `g`'s network run: `models/planners.<env>-s<seed>/`.
fn net_prefix(g: &PlannerGame) -> String {
    format!("planners.{}", g.env)
}

/// The network run of game `g` (models/planners.<env>-s<seed>/), listing the files written.
fn train_game(
    c: &Config,
    g: &PlannerGame,
    game: &Game,
    io: &Io,
    files: &mut Vec<String>,
) -> anyhow::Result<Vec<Trained>> {
    let source = Source::Env(game.config().clone());
    let prefix = net_prefix(g);
    train_seeds(
        io,
        &prefix,
        &g.env,
        &source,
        &g.recipe,
        &c.train_seeds,
        files,
    )
}

/// The networks' training alone, every game's side by side (the runner's pretrain step).
pub fn pretrain(c: &Config, io: &Io) -> anyhow::Result<()> {
    io.bar.set_length(
        c.games.iter().map(|g| g.recipe.frames / 1000).sum::<u64>() * c.train_seeds.len() as u64,
    );
    let mut sources = Vec::new();
    for g in &c.games {
        sources.push((
            Source::Env(Game::new(env(&g.env)?)?.config().clone()),
            net_prefix(g),
        ));
    }
    let jobs: Vec<Job> = c
        .games
        .iter()
        .zip(&sources)
        .flat_map(|(g, (source, prefix))| {
            c.train_seeds.iter().map(move |&seed| Job {
                prefix,
                name: &g.env,
                source,
                recipe: &g.recipe,
                seed,
                pixels: None,
            })
        })
        .collect();
    train_all(io, &jobs, &mut Vec::new()).map(drop)
}

/// Trains the networks, plays every cell and writes the table.
pub fn run(c: &Config, io: &Io) -> anyhow::Result<Outcome> {
    let budgets: Vec<Budget> = c
        .greedy
        .iter()
        .map(|&m| Budget::Greedy(m))
        .chain(c.time_ms.iter().map(|&ms| Budget::Ms(ms)))
        .collect();
    let with_net = |p: &Named| p.agent.uses_net();
    let is_greedy = |p: &Named| matches!(p.agent, AgentConfig::Greedy(_));
    let per_game: u64 = c
        .planners
        .iter()
        .map(|p| {
            let nets = if with_net(p) { c.strengths.len() } else { 1 } as u64;
            let b = if is_greedy(p) { 1 } else { budgets.len() } as u64;
            nets * b * c.episodes
        })
        .sum();
    let seeds = c.train_seeds.len() as u64;
    let train: u64 = c.games.iter().map(|g| g.recipe.frames / 1000).sum::<u64>() * seeds;
    io.bar
        .set_length(train + per_game * seeds * c.games.len() as u64);
    let mut files = Vec::new();
    let mut cells: Vec<Cell> = Vec::new();
    let mut facts = vec![("episodes a cell".to_string(), c.episodes.to_string())];
    for g in &c.games {
        let game = Game::new(pong_env::EnvConfig {
            hit_cap: c.hit_cap,
            ..env(&g.env)?
        })?;
        let prefix = net_prefix(g);
        let runs = train_game(c, g, &game, io, &mut files)?;
        let Some(run) = runs.first() else {
            anyhow::bail!("no network trained for {}", g.env);
        };
        let cap = g.recipe.eval_hit_cap as f64;
        // Every seed's nets; the first seed's keep the plain strength names.
        let mut nets = Vec::new();
        for (k, r) in runs.iter().enumerate() {
            let dir = io.model_out(&format!("{prefix}-s{}", r.seed));
            let (mut picked, missing) =
                pick_nets(&dir, &r.kept, &c.strengths, cap, g.recipe.warmup)?;
            let named = |label: &str| {
                if k == 0 {
                    label.to_string()
                } else {
                    format!("{label}-s{}", r.seed)
                }
            };
            for (label, why) in missing {
                facts.push((format!("{} {} net", g.env, named(&label)), why));
            }
            for n in &mut picked {
                n.label = named(&n.label);
            }
            nets.extend(picked);
        }
        for n in &nets {
            facts.push((
                format!("{} {} net", g.env, n.label),
                format!(
                    "`{}` (after {} frames, validation {:.2} of {cap})",
                    io.rel(&n.path),
                    n.frames,
                    n.validation
                ),
            ));
            files.push(io.rel(&n.path));
        }
        // Greedy's work on this game's nets (they share one architecture): the unit of its
        // budgets, so that planners with and without a net get the same frames of work.
        let kept = pong_agents::Checkpoint::load(&run.kept)?;
        let greedy = game.n_actions() as u64 * (1 + ValueNet::from_checkpoint(&kept).cost());
        facts.push((
            format!("{} greedy's work", g.env),
            format!("{greedy} frames a decision"),
        ));
        // Every cell of the game, then all of them played side by side.
        let mut todo: Vec<(String, Budget, Option<&Net>, AgentConfig)> = Vec::new();
        for p in &c.planners {
            let nets_for: Vec<Option<&Net>> = if with_net(p) {
                nets.iter().map(Some).collect()
            } else {
                vec![None]
            };
            for net in nets_for {
                let bs: &[Budget] = if is_greedy(p) {
                    &[Budget::None]
                } else {
                    &budgets
                };
                for &b in bs {
                    todo.push((p.label.clone(), b, net, b.apply(&p.agent, greedy)));
                }
            }
        }
        io.bar
            .set_message(format!("{}: {} cells", g.env, todo.len()));
        let agents: Vec<EvalCell> = todo
            .iter()
            .map(|(_, _, net, spec)| EvalCell {
                game: &game,
                agent: spec.clone(),
                model: net.map(|n| n.path.clone()),
                episodes: c.episodes,
            })
            .collect();
        let reports = eval_cells(io, &agents, c.eval_seed)?;
        for ((planner, budget, net, _), report) in todo.into_iter().zip(reports) {
            cells.push(Cell {
                env: g.env.clone(),
                net: net.map_or("none".into(), |n| n.label.clone()),
                planner,
                budget,
                hits: report.hits(),
                report,
            });
        }
    }
    let csv = table_csv(&cells, c)?;
    let (headline, wins) = headlines(&cells, &budgets, c);
    facts.extend(wins);
    facts.push(not_below_greedy(&cells, c));
    // The report's chart: the first game's strong net; then every other game and strength.
    let first = c.games.first().map_or("small", |g| g.env.as_str());
    let main = chart(&cells, &budgets, first, "strong", c);
    for g in &c.games {
        let mut nets: Vec<&str> = Vec::new();
        for x in cells.iter().filter(|x| x.env == g.env && x.net != "none") {
            if !nets.contains(&x.net.as_str()) {
                nets.push(&x.net);
            }
        }
        for net in nets {
            let base = match net {
                "strong" if g.env == first => continue,
                "strong" => format!("planners-{}", g.env),
                _ => format!("planners-{}-{net}", g.env),
            };
            let drawn = chart(&cells, &budgets, &g.env, net, c);
            pong_run::plot::write_chart(&io.path(&base), &drawn)?;
            files.push(format!("{base}.svg"));
            files.push(format!("{base}.png"));
        }
    }
    let chart = main;
    let fractions = c
        .strengths
        .iter()
        .filter(|&&s| s < 1.0)
        .map(|s| format!("{:.0}%", s * 100.0))
        .collect::<Vec<_>>()
        .join(" and ");
    Ok(Outcome {
        csv: Some(csv),
        chart: Some(chart),
        extra_files: files,
        facts,
        notes: vec![format!(
            "Every planner plays the same {} episodes a cell (seeds from {}, hit cap {}). Budgets are multiples of greedy's work on the game's nets (`Ngreedy`: N times a greedy decision's frames and network evaluations, each evaluation charged the net's cost in frames); every frame a planner simulates and every network evaluation it makes is charged to that budget, which no decision exceeds, and `frames_used` and `net_evals` say what each planner really spent a decision. Real-time cells (`wall_` columns) charge everything a decision does, the network's forward passes included. `diff_vs_rr_dvn` is the mean of the per-episode differences against RR + DVN at the same net and budget, with a bootstrap 95% interval ({} resamples); `p_vs_rr_dvn` is its two-sided paired sign-flip permutation p-value and `p_holm` that p-value adjusted by Holm's method over every planner compared with RR + DVN on the same game, net and budget (significant at 5% when below 0.05). The nets: one general-recipe run per game and training seed (seeds {:?}; the first seed's nets are `weak`, `middle`, `strong`, another seed's carry it, e.g. `strong-s2`); the weaker nets are the snapshots whose validation score is nearest {} of the validation cap, strong the kept net (the best validation).",
            c.episodes, c.eval_seed, c.hit_cap, c.bootstrap, c.train_seeds, fractions
        )],
        ..Outcome::no_claim(crate::rules::NONE, headline)
    })
}

/// The reference planner of the paired differences.
const REFERENCE: &str = "rollout-dvn:horizon=20";

/// The CSV: one row per cell, with the paired difference against RR + DVN where it exists.
fn table_csv(cells: &[Cell], c: &Config) -> anyhow::Result<String> {
    let mut s = format!(
        "env,net,planner,budget,mean_hits,ci_lo,ci_hi,at_cap,{SPENT_COLUMNS},diff_vs_rr_dvn,diff_lo,diff_hi,p_vs_rr_dvn,p_holm,wall_decisions_per_s\n",
    );
    // Each cell's per-episode differences against RR + DVN at the same net (the strong one for
    // planners without a net) and budget, and the family of comparisons it belongs to.
    let paired: Vec<Option<(Vec<f64>, String)>> = cells
        .iter()
        .map(|cell| {
            let ref_net = if cell.net == "none" {
                "strong"
            } else {
                cell.net.as_str()
            };
            let r = cells.iter().find(|r| {
                r.env == cell.env
                    && r.planner == REFERENCE
                    && r.budget == cell.budget
                    && r.net == ref_net
            })?;
            if cell.planner == REFERENCE || r.hits.len() != cell.hits.len() {
                return None;
            }
            let d = cell.hits.iter().zip(&r.hits).map(|(a, b)| a - b).collect();
            Some((
                d,
                format!("{} {ref_net} {}", cell.env, cell.budget.column()),
            ))
        })
        .collect();
    let p: Vec<Option<f64>> = paired
        .iter()
        .enumerate()
        .map(|(i, x)| {
            x.as_ref()
                .map(|(d, _)| sign_flip_p(d, c.bootstrap, c.eval_seed ^ (i as u64) << 2))
        })
        .collect();
    // Holm within each family: every planner against RR + DVN on one game, net and budget.
    let mut p_holm: Vec<Option<f64>> = vec![None; cells.len()];
    let mut families: Vec<&str> = Vec::new();
    for (_, family) in paired.iter().flatten() {
        if !families.contains(&family.as_str()) {
            families.push(family);
        }
    }
    for family in families {
        let members: Vec<usize> = (0..cells.len())
            .filter(|&i| paired[i].as_ref().is_some_and(|(_, f)| f == family))
            .collect();
        let ps: Vec<f64> = members.iter().filter_map(|&i| p[i]).collect();
        for (&i, adjusted) in members.iter().zip(holm(&ps)) {
            p_holm[i] = Some(adjusted);
        }
    }
    for (i, cell) in cells.iter().enumerate() {
        let (lo, hi) = bootstrap_mean_ci(&cell.hits, c.bootstrap, c.eval_seed ^ i as u64);
        let diff = match (&paired[i], p[i], p_holm[i]) {
            (Some((d, _)), Some(p), Some(ph)) => {
                let (dlo, dhi) = bootstrap_mean_ci(d, c.bootstrap, c.eval_seed ^ (i as u64) << 1);
                format!("{:.3},{dlo:.3},{dhi:.3},{p:.4},{ph:.4}", mean(d))
            }
            _ => ",,,,".into(),
        };
        let budget = cell.budget.column();
        let wall = matches!(cell.budget, Budget::Ms(_));
        writeln!(
            s,
            "{},{},{},{},{:.3},{lo:.3},{hi:.3},{:.3},{},{diff},{}",
            cell.env,
            cell.net,
            quoted(&cell.planner),
            budget,
            cell.report.mean_hits,
            cell.report.at_cap,
            spent(&cell.report),
            if wall {
                format!("{:.0}", cell.report.decisions_per_s)
            } else {
                String::new()
            }
        )?;
    }
    Ok(s)
}

/// The check "a search on a net does no worse than greedy on the same net, at every budget of at
/// least twice greedy's work": for MCTS + DVN (every variant) and Gumbel + DVN, the paired
/// per-episode difference against greedy with a bootstrap 95% interval; the check holds in a
/// cell when the interval's upper end is ≥ 0.
fn not_below_greedy(cells: &[Cell], c: &Config) -> (String, String) {
    let (mut held, mut failed) = (0, Vec::new());
    for x in cells {
        let searches = x.planner.starts_with("mcts-dvn") || x.planner.starts_with("gumbel-dvn");
        if !searches || !matches!(x.budget, Budget::Greedy(m) if m >= 2) {
            continue;
        }
        let Some(g) = cells
            .iter()
            .find(|g| g.env == x.env && g.net == x.net && g.planner == "greedy")
        else {
            continue;
        };
        let d: Vec<f64> = x.hits.iter().zip(&g.hits).map(|(a, b)| a - b).collect();
        let (lo, hi) = bootstrap_mean_ci(&d, c.bootstrap, c.eval_seed ^ 7);
        if hi >= 0.0 {
            held += 1;
        } else {
            failed.push(format!(
                "{} {} net, {} at {}: {:+.2} [{lo:.2}, {hi:.2}]",
                x.env,
                x.net,
                x.planner,
                x.budget.label(),
                mean(&d)
            ));
        }
    }
    (
        "search with a net against greedy on the same net, budgets ≥ 2× greedy (paired, bootstrap 95%; holds when the upper end is ≥ 0)".into(),
        format!(
            "holds in {held} of {} cells{}",
            held + failed.len(),
            if failed.is_empty() {
                String::new()
            } else {
                format!("; below greedy: {}", failed.join("; "))
            }
        ),
    )
}

/// Which planner wins each env × net × budget, by how much over the runner-up (paired), as
/// facts, and one line for the verdict.
fn headlines(cells: &[Cell], budgets: &[Budget], c: &Config) -> (String, Vec<(String, String)>) {
    let mut facts = Vec::new();
    let mut wins: std::collections::BTreeMap<String, usize> = Default::default();
    let mut total = 0;
    for g in &c.games {
        let nets: Vec<String> = {
            let mut v: Vec<String> = Vec::new();
            for x in cells.iter().filter(|x| x.env == g.env && x.net != "none") {
                if !v.contains(&x.net) {
                    v.push(x.net.clone());
                }
            }
            v
        };
        for net in &nets {
            let greedy = cells
                .iter()
                .find(|x| x.env == g.env && x.net == *net && x.planner == "greedy");
            let mut line = Vec::new();
            for &b in budgets {
                let mut here: Vec<&Cell> = cells
                    .iter()
                    .filter(|x| {
                        x.env == g.env && x.budget == b && (x.net == *net || x.net == "none")
                    })
                    .collect();
                here.extend(greedy);
                here.sort_by(|a, b| b.report.mean_hits.total_cmp(&a.report.mean_hits));
                let Some(top) = here.first().map(|x| x.report.mean_hits) else {
                    continue;
                };
                let tied: Vec<&str> = here
                    .iter()
                    .filter(|x| x.report.mean_hits == top)
                    .map(|x| x.planner.as_str())
                    .collect();
                total += 1;
                if tied.len() > 1 {
                    *wins.entry("(tie)".into()).or_default() += 1;
                    line.push(format!(
                        "{}: {} tie at {top:.2} ({})",
                        b.label(),
                        tied.len(),
                        tied.join(", ")
                    ));
                } else if let [first, second, ..] = here[..] {
                    let d: Vec<f64> = first
                        .hits
                        .iter()
                        .zip(&second.hits)
                        .map(|(a, b)| a - b)
                        .collect();
                    let (lo, hi) = bootstrap_mean_ci(&d, c.bootstrap, c.eval_seed);
                    *wins.entry(first.planner.clone()).or_default() += 1;
                    line.push(format!(
                        "{}: {} {top:.2} (+{:.2} [{lo:.2}, {hi:.2}] over {})",
                        b.label(),
                        first.planner,
                        mean(&d),
                        second.planner
                    ));
                }
            }
            let g_hits = greedy.map_or(f64::NAN, |x| x.report.mean_hits);
            facts.push((
                format!("{} {net} net (greedy {g_hits:.2}): best per budget", g.env),
                line.join("; "),
            ));
        }
    }
    let mut ranked: Vec<(String, usize)> = wins.into_iter().collect();
    ranked.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let head = ranked
        .iter()
        .map(|(p, n)| format!("{p} {n}"))
        .collect::<Vec<_>>()
        .join(", ");
    (
        format!("best planner per env × net × budget cell ({total} cells; \"(tie)\": several share the best mean): {head}"),
        facts,
    )
}

/// A chart line's (x, y) points.
type Points = Vec<(f64, f64)>;

/// Mean hits of `env` against the work spent a decision, one line per planner (the planners
/// with a network on `net`, those without beside them; greedy, which does not search, as a
/// flat line), log-scaled.
fn chart(cells: &[Cell], budgets: &[Budget], env: &str, net: &str, c: &Config) -> Chart {
    let multiples: Vec<u64> = budgets
        .iter()
        .filter_map(|b| match b {
            Budget::Greedy(m) => Some(*m),
            _ => None,
        })
        .collect();
    let on_net = |x: &Cell| x.net == net || x.net == "none";
    let mut planners: Vec<&str> = Vec::new();
    for x in cells.iter().filter(|x| x.env == env) {
        if !planners.contains(&x.planner.as_str()) {
            planners.push(&x.planner);
        }
    }
    // Each point at the work its planner actually spent a decision (not the nominal budget).
    let point = |planner: &str, b: Budget| {
        cells
            .iter()
            .find(|x| x.env == env && x.planner == planner && x.budget == b && on_net(x))
            .map(|x| (x.report.work.mean.max(1.0), x.report.mean_hits))
    };
    // Its bootstrap 95% interval, as the CSV's `ci_lo`, `ci_hi` (the same resamples).
    let interval = |planner: &str, b: Budget| {
        cells
            .iter()
            .enumerate()
            .find(|(_, x)| x.env == env && x.planner == planner && x.budget == b && on_net(x))
            .map(|(i, x)| {
                let (lo, hi) = bootstrap_mean_ci(&x.hits, c.bootstrap, c.eval_seed ^ i as u64);
                (x.report.work.mean.max(1.0), lo, hi)
            })
    };
    // (colour, planner, points) of every planner but greedy.
    let lines: Vec<(usize, &str, Points)> = planners
        .iter()
        .enumerate()
        .filter(|(_, p)| **p != "greedy")
        .map(|(i, p)| {
            let pts = multiples
                .iter()
                .filter_map(|&m| point(p, Budget::Greedy(m)))
                .collect();
            (i, *p, pts)
        })
        .collect();
    let xs = lines.iter().flat_map(|l| l.2.iter().map(|p| p.0));
    let (lo, hi) = xs.fold((f64::INFINITY, 0.0f64), |(lo, hi), x| {
        (lo.min(x), hi.max(x))
    });
    let mut series = Vec::new();
    for (i, planner, pts) in lines {
        if !pts.is_empty() {
            let errors = multiples
                .iter()
                .filter_map(|&m| interval(planner, Budget::Greedy(m)))
                .collect();
            series
                .push(Series::line(planner, pts, i, !planner.contains("-dvn")).with_errors(errors));
        }
    }
    let greedy = planners.iter().position(|p| *p == "greedy");
    if let (Some(i), Some((_, h))) = (greedy, point("greedy", Budget::None)) {
        if lo <= hi {
            series.push(Series::line("greedy", vec![(lo, h), (hi, h)], i, true).dashed());
        }
    }
    Chart {
        title: format!("Planners at matched work on {env} ({net} net)"),
        x_label: "work spent a decision: frames + network evaluations at their cost (log scale)"
            .into(),
        y_label: "mean hits (bars: bootstrap 95% interval)".into(),
        series,
        marks: vec![],
        log_x: true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_strength_is_the_nearest_learnt_snapshot_within_half_its_target() {
        // frames, validation; warmup 2 000: the first two are the untrained net.
        let snaps = [
            (1_000, 3.0),
            (2_000, 3.0),
            (3_000, 13.0),
            (4_000, 9.0),
            (5_000, 12.0),
        ];
        // 9.0 and 12.0 are as near: the earlier wins.
        assert_eq!(nearest_snapshot(&snaps, 10.5, 2_000), Ok(3));
        // 3.0 only before the warmup; the nearest learnt one (9.0) is too far.
        assert_eq!(nearest_snapshot(&snaps, 3.0, 2_000), Err(Some(3)));
        assert_eq!(nearest_snapshot(&snaps, 3.0, 0), Ok(0));
        // A tie goes to the earlier snapshot.
        assert_eq!(nearest_snapshot(&snaps, 12.5, 2_000), Ok(2));
        assert_eq!(nearest_snapshot(&snaps, 11.0, 2_000), Ok(4));
        assert_eq!(nearest_snapshot(&snaps, 10.5, 9_000), Err(None));
    }
}
