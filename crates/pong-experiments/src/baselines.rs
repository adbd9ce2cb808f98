//! Baselines beside the thesis's numbers: its tabular warm-up (tables 2.3 and 2.5), the oracle
//! and the random agent on every preset, and a DQN on `small` against fig. 4.1's DVNs, seed for
//! seed.

use crate::common::{env, eval, pm};
use crate::experiment::{Io, ModelRef, Outcome, Scale};
use crate::stats::{bootstrap_mean_ci, mean};
use pong_agents::learn::tabular;
use pong_agents::AgentConfig;
use pong_agents::DqnConfig;
use pong_env::Game;
use pong_run::Models;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// Everything the baselines' run reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// Presets the oracle and the random agent play.
    pub envs: Vec<String>,
    /// Their episodes on each.
    pub episodes: u64,
    /// The DQN's settings on `small` (the seed replaced per run).
    pub dqn: DqnConfig,
    /// Its training seeds (fig. 4.1's first seeds).
    pub dqn_seeds: Vec<u64>,
    /// Per DQN seed, the same seed's DVN of fig. 4.1: best and final weights.
    pub dvn: Vec<[ModelRef; 2]>,
    /// Greedy evaluation episodes of every network (cap 15), from `greedy_seed`.
    pub greedy_episodes: u64,
    /// The first of those episodes' seeds, and of the oracle's and the random agent's.
    pub greedy_seed: u64,
    /// The seed of the intervals' resampling.
    pub seed: u64,
}

/// The config at `scale`, seeds from `seed`.
pub fn config(scale: Scale, seed: u64) -> Config {
    let small = DqnConfig::small();
    let dqn = match scale {
        Scale::Smoke => DqnConfig {
            episodes: 10,
            batch: 32,
            eval_every: 0,
            eval_episodes: 2,
            ..small
        },
        // As many episodes as the fig. 4.1 DVNs it is compared with.
        Scale::Quick => DqnConfig {
            episodes: crate::curves::FIG41.episodes[1],
            ..small
        },
        Scale::Full => DqnConfig {
            episodes: crate::curves::FIG41.episodes[2],
            ..small
        },
    };
    let seeds: Vec<u64> = (0..scale.pick(1, 3, 5)).map(|k| seed + k).collect();
    Config {
        envs: ["small", "large", "double", "double-2ball"]
            .map(String::from)
            .to_vec(),
        episodes: scale.pick(2, 20, 50),
        dqn,
        dvn: seeds
            .iter()
            .map(|s| {
                [
                    ModelRef::new(&format!("fig4.1-s{s}/model.safetensors")),
                    ModelRef::new(&format!("fig4.1-s{s}/last.safetensors")),
                ]
            })
            .collect(),
        dqn_seeds: seeds,
        greedy_episodes: scale.pick(2, 20, 50),
        greedy_seed: crate::beyond::EVAL_SEED + seed,
        seed,
    }
}

/// The thesis's tables as its extracted text prints them (its table 2.3 reads shifted by a
/// cell at states 5 and 6: its own eqs. 2.19–2.20 give Q(5, 1) = 10 and Q(5, 0) = 9).
const THESIS_Q: [[f64; 9]; 2] = [
    [9.0, 9.0, 10.0, 9.0, 0.0, -11.0, -11.0, -11.0, 0.0],
    [10.0, 10.0, -10.0, 10.0, 0.0, -10.0, -10.0, -10.0, 0.0],
];
const THESIS_V: [f64; 9] = [10.0, 10.0, 10.0, 10.0, 10.0, 0.0, -10.0, -10.0, 0.0];

/// Our tables beside the thesis's, as CSV rows and a fact line.
fn tables(csv: &mut String) -> anyhow::Result<(String, String)> {
    let q = tabular::q_learning();
    let v = tabular::v_learning();
    let row = |xs: &mut dyn Iterator<Item = f64>| {
        xs.map(|x| format!("{x}")).collect::<Vec<_>>().join(",")
    };
    for a in 0..2 {
        writeln!(
            csv,
            "table 2.3,Q(s;a={a}),ours,{}",
            row(&mut q.iter().map(|r| r[a]))
        )?;
        writeln!(
            csv,
            "table 2.3,Q(s;a={a}),thesis,{}",
            row(&mut THESIS_Q[a].iter().copied())
        )?;
    }
    writeln!(csv, "table 2.5,V(s),ours,{}", row(&mut v.iter().copied()))?;
    writeln!(
        csv,
        "table 2.5,V(s),thesis,{}",
        row(&mut THESIS_V.iter().copied())
    )?;
    let differ: Vec<usize> = (0..9)
        .filter(|&s| (0..2).any(|a| q[s][a] != THESIS_Q[a][s]))
        .map(|s| s + 1)
        .collect();
    let q_same = (0..9)
        .flat_map(|s| (0..2).map(move |a| (s, a)))
        .filter(|&(s, a)| q[s][a] == THESIS_Q[a][s])
        .count();
    let v_same = (0..9).filter(|&s| v[s] == THESIS_V[s]).count();
    Ok((
        format!(
            "{q_same} of 18 cells equal the printed table; the others are at states {differ:?}, where the printed table reads shifted by one cell (the thesis's own eqs. 2.19–2.20 give Q(5, 0) = 9 and Q(5, 1) = 10, as ours)"
        ),
        format!("{v_same} of 9 cells equal"),
    ))
}

/// The oracle, the slack formula (no net) and the random agent on every env of `c`: writes
/// `baselines-agents.csv`, returns one fact an env.
fn oracle_and_random(c: &Config, io: &Io) -> anyhow::Result<Vec<(String, String)>> {
    let mut facts = Vec::new();
    let mut agents = String::from("env,agent,episodes,mean_hits,se,ci_lo,ci_hi\n");
    for name in &c.envs {
        let game = Game::new(env(name)?)?;
        let mut cells = Vec::new();
        let slack = AgentConfig::parse("slack")?;
        for agent in [AgentConfig::Oracle, slack, AgentConfig::Random] {
            let r = eval(
                io,
                &game,
                &agent,
                &Models::default(),
                c.episodes,
                c.greedy_seed,
            )?;
            let hits: Vec<f64> = r.hits();
            let (lo, hi) = bootstrap_mean_ci(&hits, 2000, c.seed);
            writeln!(
                agents,
                "{name},{agent},{},{:.4},{:.4},{lo:.4},{hi:.4}",
                c.episodes,
                r.mean_hits,
                r.stderr_hits()
            )?;
            cells.push(format!("{agent} {:.2} [{lo:.2}, {hi:.2}]", r.mean_hits));
        }
        facts.push((
            format!(
                "{name} (cap {}), {} episodes: mean hits [bootstrap 95% CI]",
                game.config().hit_cap,
                c.episodes
            ),
            cells.join(", "),
        ));
    }
    pong_run::files::write_text(&io.path("baselines-agents.csv"), &agents)?;
    Ok(facts)
}

/// Plays the oracle and the random agent, trains the DQNs and compares them with fig. 4.1's
/// DVNs.
pub fn run(c: &Config, io: &Io) -> anyhow::Result<Outcome> {
    io.bar.set_length(
        3 * c.episodes * c.envs.len() as u64
            + c.dqn.episodes * c.dqn_seeds.len() as u64
            + 4 * c.greedy_episodes * c.dqn_seeds.len() as u64,
    );
    let mut csv = String::from("what,row,source,s1,s2,s3,s4,s5,s6,s7,s8,s9\n");
    let (q_line, v_line) = tables(&mut csv)?;
    let mut facts = vec![
        (
            "table 2.3 (Q-learning, 9-state node problem)".to_string(),
            q_line,
        ),
        ("table 2.5 (V-learning)".to_string(), v_line),
    ];
    facts.extend(oracle_and_random(c, io)?);

    // DQN on small, each seed against fig. 4.1's DVN of the same seed, greedily.
    let small_env = env("small")?;
    let small = Game::new(small_env.clone())?;
    let mut dqn_rows = String::from("seed,net,weights,mean_hits\n");
    let mut scores: [Vec<f64>; 4] = Default::default(); // dqn best, dqn final, dvn best, dvn final
    let mut files = vec![
        "baselines-agents.csv".to_string(),
        "baselines-dqn.csv".to_string(),
    ];
    let dirs: Vec<std::path::PathBuf> = c
        .dqn_seeds
        .iter()
        .map(|seed| io.model_out(&format!("baselines-dqn-s{seed}")))
        .collect();
    // Independent seeded runs, trained side by side (the results do not depend on the thread
    // count).
    io.bar
        .set_message(format!("DQN, {} seeds", c.dqn_seeds.len()));
    let (opts, bar) = (io.run_options(), io.bar);
    c.dqn_seeds
        .par_iter()
        .zip(&dirs)
        .map(|(&seed, dir)| {
            let cfg = DqnConfig {
                seed,
                ..c.dqn.clone()
            };
            let on_progress = &mut |_: &pong_run::resume::Progress| bar.inc(1);
            pong_run::train::dqn("small", &small_env, &cfg, dir, &opts, on_progress).map(|_| ())
        })
        .collect::<Result<Vec<()>, _>>()?;
    for ((&seed, dvn), dir) in c.dqn_seeds.iter().zip(&c.dvn).zip(&dirs) {
        let nets = [
            ("dqn", "best", dir.join("model.safetensors")),
            ("dqn", "final", dir.join("last.safetensors")),
            ("dvn", "best", io.model_path(&dvn[0])?),
            ("dvn", "final", io.model_path(&dvn[1])?),
        ];
        for (k, (net, weights, path)) in nets.iter().enumerate() {
            let agent = if *net == "dqn" {
                AgentConfig::Dqn(Default::default())
            } else {
                AgentConfig::greedy()
            };
            let models = Models::load(Some(path), None)?;
            let r = eval(
                io,
                &small,
                &agent,
                &models,
                c.greedy_episodes,
                c.greedy_seed,
            )?;
            writeln!(dqn_rows, "{seed},{net},{weights},{:.4}", r.mean_hits)?;
            scores[k].push(r.mean_hits);
        }
        for f in ["model.safetensors", "last.safetensors", "metrics.csv"] {
            files.push(io.rel(&dir.join(f)));
        }
    }
    pong_run::files::write_text(&io.path("baselines-dqn.csv"), &dqn_rows)?;
    for (k, weights) in ["best", "final"].iter().enumerate() {
        let d: Vec<f64> = scores[k]
            .iter()
            .zip(&scores[k + 2])
            .map(|(a, b)| a - b)
            .collect();
        let (lo, hi) = bootstrap_mean_ci(&d, 2000, c.greedy_seed ^ k as u64);
        facts.push((
            format!(
                "DQN against fig. 4.1's DVN on small, {weights} weights ({} seeds, {} greedy episodes each, cap 15)",
                d.len(),
                c.greedy_episodes
            ),
            format!(
                "DQN {:.2}, DVN {:.2}; paired difference {:+.2} [{lo:.2}, {hi:.2}]",
                mean(&scores[k]),
                mean(&scores[k + 2]),
                mean(&d)
            ),
        ));
    }
    let (dqn_final, dvn_final) = (mean(&scores[1]), mean(&scores[3]));
    let verdict = format!(
        "tables 2.3 and 2.5 recomputed; oracle and random agent on {} presets; DQN on small, final weights {} vs the DVN's {} (greedy, cap 15)",
        c.envs.len(),
        pm(dqn_final, crate::stats::se(&scores[1])),
        pm(dvn_final, crate::stats::se(&scores[3]))
    );
    Ok(Outcome {
        csv: Some(csv),
        extra_files: files,
        facts,
        notes: vec![
            "The DQN (a Q-network with one output per action, thesis §2.6) uses fig. 4.1's hyperparameters and episodes; it is ours, the thesis trained none. `baselines-agents.csv`: the oracle and the random agent on every preset; `baselines-dqn.csv`: each network's greedy score.".into(),
        ],
        ..Outcome::no_claim(crate::rules::NONE, verdict)
    })
}
