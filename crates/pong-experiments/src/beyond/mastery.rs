//! `beyond.small`, `beyond.large`, `beyond.double`, `beyond.double-2ball`: the general recipe on
//! one game, several training seeds, the kept and the final nets played greedily and the kept
//! net guiding search at a real-time budget, against targets fixed before the runs.

pub use super::targets::Target;
use super::{eval_with, pct, per_seed, train_all, validation_chart, Job, Trained, EVAL_SEED};
use crate::common::{env, quoted, Named};
use crate::experiment::{Io, Outcome, Scale};
use crate::stats::ci95;
use pong_agents::learn::general::{GeneralConfig, Inputs, Source};
use pong_agents::Budget;
use pong_env::Game;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// Everything a mastery run reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// The experiment's id (and its models' directory prefix).
    pub id: String,
    /// The env preset.
    pub env: String,
    /// Training seeds, one run each.
    pub seeds: Vec<u64>,
    /// The recipe's settings (its defaults but for `frames`; the seed replaced per run).
    pub recipe: GeneralConfig,
    /// The same recipe on the thesis's raw observation instead of the general inputs (which
    /// hold the oracle's own computations: landing points, slacks), trained beside it for
    /// every seed so that the report shows what the features do and what learning does.
    pub obs_recipe: GeneralConfig,
    /// Greedy evaluation episodes per net.
    pub episodes: u64,
    /// The first evaluation episode's seed.
    pub eval_seed: u64,
    /// Search agents guided by each kept net.
    pub search: Vec<Named>,
    /// Episodes per search agent.
    pub search_episodes: u64,
    /// The target, fixed before the runs.
    pub target: Target,
}

/// One game's experiment before it is scaled.
pub struct Mastery {
    /// Id.
    pub id: &'static str,
    /// Env preset.
    pub env: &'static str,
    /// Training frames at the quick and full scales (the target is for the full run).
    pub frames: [u64; 2],
    /// Training seeds at the smoke, quick and full scales.
    pub seeds: [u64; 3],
    /// Search agents (full and quick runs), real-time budgets.
    pub search: &'static [&'static str],
    /// Episodes per search agent and training seed in the full run (quick: 2).
    pub search_episodes: u64,
}

/// The search agents every mastery experiment tries at 1 ms a decision.
const SEARCH_1MS: &[&str] = &[
    "rollout-dvn:horizon=20,budget=1ms",
    "mcts-dvn:budget=1ms,norm=true",
];

/// `small`: perfect after ≤ 50 000 frames, and the final weights too (no forgetting).
pub const SMALL: Mastery = Mastery {
    id: "beyond.small",
    env: "small",
    frames: [50_000, 50_000],
    seeds: [1, 1, 5],
    search: &[],
    search_episodes: 0,
};
/// `large`: the thesis's "limited" field, mastered by every seed. Greedy play alone is asked;
/// no search is played: an episode to the cap is so long here that search at 1 ms a decision
/// would cost the full run hours (docs/experiments.md has the episode length).
pub const LARGE: Mastery = Mastery {
    id: "beyond.large",
    env: "large",
    frames: [150_000, 300_000],
    seeds: [1, 1, 3],
    search: &[],
    search_episodes: 0,
};
/// `double`: two rackets, one ball, nine joint actions.
pub const DOUBLE: Mastery = Mastery {
    id: "beyond.double",
    env: "double",
    frames: [150_000, 300_000],
    seeds: [1, 1, 3],
    search: SEARCH_1MS,
    // 30 per agent and seed (180 in all, ~4 500 decisions each): the mean, not a share of
    // 100 episodes, is asked.
    search_episodes: 30,
};
/// `double-2ball`: two rackets, two balls.
pub const DOUBLE_2BALL: Mastery = Mastery {
    id: "beyond.double-2ball",
    env: "double-2ball",
    frames: [150_000, 300_000],
    seeds: [1, 1, 3],
    search: SEARCH_1MS,
    // The target is a share of 100 episodes.
    search_episodes: 100,
};

impl Mastery {
    /// The config at `scale`, training seeds `seed, seed + 1, …`.
    pub fn config(&self, scale: Scale, seed: u64) -> Config {
        let [s, q, f] = self.seeds;
        let smoke = scale == Scale::Smoke;
        let recipe = GeneralConfig {
            frames: scale.pick(3_000, self.frames[0], self.frames[1]),
            ..GeneralConfig::default()
        };
        let recipe = if smoke {
            GeneralConfig {
                envs: 4,
                batch: 32,
                warmup: 500,
                eval_every: 1_500,
                eval_episodes: 2,
                ..recipe
            }
        } else {
            recipe
        };
        Config {
            id: self.id.to_string(),
            env: self.env.to_string(),
            seeds: (0..scale.pick(s, q, f)).map(|k| seed + k).collect(),
            recipe: recipe.clone(),
            episodes: scale.pick(3, 30, 100),
            eval_seed: EVAL_SEED + seed,
            search: self
                .search
                .iter()
                .map(|a| {
                    let named = Named::new(a);
                    if smoke {
                        let agent = named.agent.clone().with_budget(Budget::Greedy(2));
                        named.with_agent(agent)
                    } else {
                        named
                    }
                })
                .collect(),
            search_episodes: scale.pick(2, 2, self.search_episodes),
            target: super::targets::of_game(self.env),
            obs_recipe: GeneralConfig {
                inputs: Inputs::Obs,
                ..recipe
            },
        }
    }
}

/// One evaluated row.
struct Row {
    seed: u64,
    net: &'static str,
    agent: String,
    report: pong_agents::EvalReport,
}

/// Every seed's run of the recipe, and of the same recipe on the raw observation
/// (`models/<id>-obs-s<seed>/`), side by side.
fn train(c: &Config, io: &Io, files: &mut Vec<String>) -> anyhow::Result<[Vec<Trained>; 2]> {
    let source = Source::Env(Game::new(env(&c.env)?)?.config().clone());
    let source = &source;
    let obs_prefix = format!("{}-obs", c.id);
    let jobs: Vec<Job> = [(c.id.as_str(), &c.recipe), (&obs_prefix, &c.obs_recipe)]
        .into_iter()
        .flat_map(|(prefix, recipe)| {
            c.seeds.iter().map(move |&seed| Job {
                prefix,
                name: &c.env,
                source,
                recipe,
                seed,
                pixels: None,
            })
        })
        .collect();
    let mut runs = train_all(io, &jobs, files)?;
    let obs = runs.split_off(c.seeds.len());
    Ok([runs, obs])
}

/// The training alone (the runner's pretrain step of the timed games).
pub fn pretrain(c: &Config, io: &Io) -> anyhow::Result<()> {
    io.bar
        .set_length(2 * c.recipe.frames / 1000 * c.seeds.len() as u64);
    train(c, io, &mut Vec::new()).map(drop)
}

/// Trains, evaluates and judges.
pub fn run(c: &Config, io: &Io) -> anyhow::Result<Outcome> {
    let game = Game::new(env(&c.env)?)?;
    let work =
        2 * c.recipe.frames / 1000 + 4 * c.episodes + c.search.len() as u64 * c.search_episodes;
    io.bar.set_length(work * c.seeds.len() as u64 + c.episodes);
    let mut files = Vec::new();
    let [runs, obs_runs] = train(c, io, &mut files)?;
    let mut rows = Vec::new();
    // The raw-observation nets, greedily: what learning does without the oracle's features.
    for r in &obs_runs {
        for (net, report) in r.greedy_reports(io, &game, c.episodes, c.eval_seed)? {
            rows.push(Row {
                seed: r.seed,
                net: if net == "kept" {
                    "kept (obs)"
                } else {
                    "last (obs)"
                },
                agent: "greedy".into(),
                report,
            });
        }
    }
    for r in &runs {
        for (net, report) in r.greedy_reports(io, &game, c.episodes, c.eval_seed)? {
            rows.push(Row {
                seed: r.seed,
                net,
                agent: "greedy".into(),
                report,
            });
        }
        for Named { label, agent } in &c.search {
            let report = eval_with(
                io,
                &game,
                agent,
                Some(&r.kept),
                c.search_episodes,
                c.eval_seed,
            )?;
            rows.push(Row {
                seed: r.seed,
                net: "kept",
                agent: label.clone(),
                report,
            });
        }
    }
    // The search part of a target, tried without any net: where plain search meets it too,
    // that part shows nothing the net adds.
    let asks_search = c.target.search_mean.is_some() || c.target.search_at_cap.is_some();
    let mut plain_meets = Vec::new();
    for Named { label, agent } in c.search.iter().filter(|_| asks_search) {
        let plain = Named::new(&label.replacen("-dvn:", ":", 1));
        // A budget in multiples of greedy's work means nothing without a net (the smoke
        // scale's).
        if plain.agent.uses_net() || matches!(agent.budget(), Some(Budget::Greedy(_))) {
            continue;
        }
        let report = eval_with(
            io,
            &game,
            &plain.agent,
            None,
            c.search_episodes,
            c.eval_seed,
        )?;
        let meets = c
            .target
            .search_mean
            .is_none_or(|t| report.mean_hits >= t - 1e-9)
            && c.target
                .search_at_cap
                .is_none_or(|t| report.at_cap >= t - 1e-9);
        if meets {
            plain_meets.push(format!(
                "`{}` {:.2} hits, {} at the cap",
                plain.label,
                report.mean_hits,
                pct(report.at_cap)
            ));
        }
        rows.push(Row {
            seed: 0,
            net: "none",
            agent: plain.label,
            report,
        });
    }
    // Greedy on the slack formula alone: what the net adds over its inputs.
    rows.push(Row {
        seed: 0,
        net: "none",
        agent: "slack".into(),
        report: eval_with(
            io,
            &game,
            &pong_agents::AgentConfig::parse("slack")?,
            None,
            c.episodes,
            c.eval_seed,
        )?,
    });
    let (met, misses) = judge(&c.target, &runs, &rows);
    let mut csv = String::from(
        "seed,net,agent,episodes,mean_hits,ci95,at_cap,sim_frames_per_decision,wall_decisions_per_s\n",
    );
    for row in &rows {
        let hits: Vec<f64> = row.report.hits();
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{}",
            row.seed,
            row.net,
            quoted(&row.agent),
            hits.len(),
            row.report.mean_hits,
            ci95(&hits),
            row.report.at_cap,
            row.report.sim_frames_per_decision,
            row.report.decisions_per_s
        );
    }
    let facts = rows
        .iter()
        .map(|row| {
            (
                format!("seed {}, {} net, `{}`", row.seed, row.net, row.agent),
                format!(
                    "{:.2} hits, {} at the cap ({} episodes{})",
                    row.report.mean_hits,
                    pct(row.report.at_cap),
                    row.report.episodes.len(),
                    if row.report.sim_frames_per_decision > 0.0 {
                        format!(
                            ", {:.0} simulated frames a decision",
                            row.report.sim_frames_per_decision
                        )
                    } else {
                        String::new()
                    }
                ),
            )
        })
        .chain(runs.iter().map(|r| {
            (
                format!("training, seed {}", r.seed),
                r.described(c.recipe.frames),
            )
        }))
        .collect();
    let title = format!(
        "General recipe on {}: greedy validation while training",
        c.env
    );
    let mut verdict = if met {
        format!("target met ({})", describe(&c.target))
    } else {
        format!("target missed: {}", misses.join("; "))
    };
    let greedy_of = |net: &str| {
        let v: Vec<f64> = rows
            .iter()
            .filter(|x| x.net == net && x.agent == "greedy")
            .map(|x| x.report.mean_hits)
            .collect();
        crate::stats::mean(&v)
    };
    let slack = rows
        .iter()
        .find(|x| x.agent == "slack")
        .map_or(0.0, |x| x.report.mean_hits);
    verdict += &format!(
        "; side by side (ours, no target): kept nets greedy {:.2} on the general inputs, {:.2} on the raw observation with the same recipe and frames; greedy on the slack formula alone, no net, {slack:.2}",
        greedy_of("kept"),
        greedy_of("kept (obs)")
    );
    if !plain_meets.is_empty() {
        verdict += &format!(
            "; the search part is met by plain search without a net too ({}), so it does not show what the net adds",
            plain_meets.join(", ")
        );
    }
    Ok(Outcome {
        csv: Some(csv),
        chart: Some(validation_chart(&title, &per_seed(&runs))),
        extra_files: files,
        facts,
        notes: vec![format!(
            "Ours: the thesis never trained a DVN on {}{}. Evaluation episodes use seeds {}+i, never seen in training or selection; the kept net is the best greedy validation on seeds 2^40+j. Time budgets depend on the machine and its load; the CSV gives the simulated frames each decision bought. The target is set for the full run ({} frames a seed here).",
            c.env,
            if c.env == "large" { " that was more than \"limited\"" } else { "" },
            c.eval_seed,
            c.recipe.frames
        )],
        ..Outcome::no_claim(crate::rules::TARGET, verdict)
    })
}

/// The target in words.
fn describe(t: &Target) -> String {
    let mut parts = Vec::new();
    if let Some(v) = t.kept_greedy {
        parts.push(format!("kept net greedy ≥ {v}"));
    }
    if let Some(v) = t.kept_at_cap {
        parts.push(format!("≥ {} of its episodes at the cap", pct(v)));
    }
    if let Some(v) = t.last_greedy {
        parts.push(format!("final weights greedy ≥ {v}"));
    }
    if let Some(v) = t.search_mean {
        parts.push(format!("search at 1 ms ≥ {v}"));
    }
    if let Some(v) = t.search_at_cap {
        parts.push(format!(
            "search at 1 ms at the cap in ≥ {} of episodes",
            pct(v)
        ));
    }
    format!("{}, for every seed", parts.join(", "))
}

/// Whether every seed meets the target, and the misses in words.
fn judge(t: &Target, runs: &[Trained], rows: &[Row]) -> (bool, Vec<String>) {
    let mut misses = Vec::new();
    for r in runs {
        let of = |net: &str, greedy: bool| {
            rows.iter()
                .filter(|x| x.seed == r.seed && x.net == net && (x.agent == "greedy") == greedy)
                .map(|x| &x.report)
                .max_by(|a, b| a.mean_hits.total_cmp(&b.mean_hits))
        };
        let mut check = |what: &str, got: Option<f64>, want: Option<f64>| {
            if let Some(want) = want {
                match got {
                    Some(g) if g >= want - 1e-9 => {}
                    Some(g) => misses.push(format!("seed {}: {what} {g:.3} < {want}", r.seed)),
                    None => misses.push(format!("seed {}: {what} not measured", r.seed)),
                }
            }
        };
        check(
            "kept greedy",
            of("kept", true).map(|x| x.mean_hits),
            t.kept_greedy,
        );
        check(
            "kept greedy at cap",
            of("kept", true).map(|x| x.at_cap),
            t.kept_at_cap,
        );
        check(
            "final greedy",
            of("last", true).map(|x| x.mean_hits),
            t.last_greedy,
        );
        check(
            "best search",
            of("kept", false).map(|x| x.mean_hits),
            t.search_mean,
        );
        let best_cap = rows
            .iter()
            .filter(|x| x.seed == r.seed && x.net == "kept" && x.agent != "greedy")
            .map(|x| x.report.at_cap)
            .fold(None, |m: Option<f64>, v| Some(m.map_or(v, |m| m.max(v))));
        check("best search at cap", best_cap, t.search_at_cap);
    }
    (misses.is_empty(), misses)
}

#[cfg(test)]
mod tests {
    use super::*;
    use pong_agents::eval::EpisodeResult;
    use pong_agents::EvalReport;

    /// A report whose episodes scored `hits` (cap 15).
    fn report(hits: &[u64]) -> EvalReport {
        EvalReport::from_episodes(
            hits.iter()
                .enumerate()
                .map(|(i, &h)| EpisodeResult {
                    seed: i as u64,
                    hits: h,
                    steps: 100,
                    reward: 0.0,
                    terminated: h < 15,
                    truncated: h >= 15,
                    at_cap: h >= 15,
                    ..Default::default()
                })
                .collect(),
        )
    }

    fn run(seed: u64) -> Trained {
        Trained {
            seed,
            kept: "k".into(),
            last: "l".into(),
            evals: Vec::new(),
            wall_s: 0.0,
            episodes: 0,
        }
    }

    fn row(seed: u64, net: &'static str, agent: &str, hits: &[u64]) -> Row {
        Row {
            seed,
            net,
            agent: agent.into(),
            report: report(hits),
        }
    }

    #[test]
    fn every_seed_must_meet_every_rule() {
        let t = Target {
            kept_greedy: Some(14.5),
            kept_at_cap: Some(0.95),
            search_at_cap: Some(0.9),
            ..Target::default()
        };
        let perfect = [15u64; 20];
        let mut one_miss = [15u64; 20];
        one_miss[0] = 3; // mean 14.4, 95% at the cap
        let rows = |kept: &[u64]| {
            vec![
                row(1, "kept", "greedy", &perfect),
                row(1, "kept", "rr", &perfect),
                row(2, "kept", "greedy", kept),
                row(2, "kept", "mcts", &[15, 15, 15, 15, 15, 15, 15, 15, 15, 0]),
                row(2, "kept", "rr", &perfect),
            ]
        };
        let runs = [run(1), run(2)];
        assert_eq!(judge(&t, &runs, &rows(&perfect)), (true, vec![]));
        // Seed 2's greedy mean falls below 14.5: the whole target is missed, and says where.
        let (met, misses) = judge(&t, &runs, &rows(&one_miss));
        assert!(!met);
        assert_eq!(misses.len(), 1, "{misses:?}");
        assert!(
            misses[0].starts_with("seed 2: kept greedy 14.400"),
            "{misses:?}"
        );
        // A rule nobody measured is a miss, not a pass.
        let t = Target {
            last_greedy: Some(14.5),
            ..Target::default()
        };
        let (met, misses) = judge(&t, &runs, &rows(&perfect));
        assert!(!met);
        assert!(
            misses.iter().all(|m| m.contains("not measured")),
            "{misses:?}"
        );
    }
}
