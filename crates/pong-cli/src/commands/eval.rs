//! `pongsearch eval`: an agent over many episodes, in parallel, episode i seeded `S + i`.

use crate::args::EvalArgs;
use crate::error::{bad, from_run, load_env, parse_obs};
use pong_agents::eval::{EpisodeResult, PerDecision};
use pong_agents::{evaluate, AgentSpec};
use pong_env::Game;
use pong_run::Models;
use serde::Serialize;
use std::path::Path;

/// The most episodes one `eval` runs: every episode's result is kept in memory.
const MAX_EPISODES: u64 = 10_000_000;

/// The `--json` summary.
#[derive(Serialize)]
struct EvalJson {
    mean_hits: f64,
    std_hits: f64,
    episodes: u64,
    mean_steps: f64,
    decisions_per_s: f64,
    sim_frames_per_decision: f64,
    /// Frames simulated per decision: mean and most.
    frames_used: PerDecision,
    /// Network evaluations per decision: mean and most.
    net_evals: PerDecision,
    /// Frames of work per decision (frames plus evaluations at their cost): mean and most.
    work: PerDecision,
    /// Fraction of the episodes truncated by the hit cap.
    at_cap: f64,
}

/// The header of `--episodes-csv`.
const EPISODES_HEADER: &str = "agent,seed,hits,steps,terminated,at_cap,frames,net_evals,work,max_frames,max_net_evals,max_work\n";

/// One episode of `agent` as a row of `--episodes-csv`.
fn episode_row(agent: &str, e: &EpisodeResult) -> String {
    let mut w = csv::WriterBuilder::new()
        .has_headers(false)
        .from_writer(Vec::new());
    let fields = [
        agent.to_string(),
        e.seed.to_string(),
        e.hits.to_string(),
        e.steps.to_string(),
        e.terminated.to_string(),
        e.at_cap.to_string(),
        e.sim_frames.to_string(),
        e.net_evals.to_string(),
        e.work.to_string(),
        e.max_frames.to_string(),
        e.max_net_evals.to_string(),
        e.max_work.to_string(),
    ];
    // Writing to memory cannot fail.
    let _ = w.write_record(&fields);
    String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
}

pub fn run(args: EvalArgs) -> anyhow::Result<()> {
    let specs = args
        .agent
        .iter()
        .map(|a| AgentSpec::parse(a).map_err(|e| bad(format!("--agent: {e}"))))
        .collect::<anyhow::Result<Vec<_>>>()?;
    let mut cfg = load_env(&args.env)?;
    if let Some(k) = args.hit_cap {
        cfg.hit_cap = k;
    }
    let game = Game::new(cfg).map_err(|e| bad(format!("--hit-cap: {e}")))?;
    if args.episodes == 0 {
        return Err(bad("--episodes must be at least 1"));
    }
    if args.episodes > MAX_EPISODES {
        return Err(bad(format!(
            "--episodes must be at most {MAX_EPISODES}, got {} (every episode's result is kept)",
            args.episodes
        )));
    }
    if args.seed.checked_add(args.episodes).is_none() {
        return Err(bad("--seed + --episodes overflows a 64-bit seed"));
    }
    let models = Models::load(
        args.model.as_deref().map(Path::new),
        args.fnet.as_deref().map(Path::new),
    )
    .map_err(from_run)?;
    check_obs(args.obs.as_deref(), args.model.as_deref(), &models)?;
    let inputs = models.inputs();
    let factories = specs
        .iter()
        .map(|s| {
            s.factory(&game, &inputs)
                .map_err(|e| bad(format!("--agent {s}: {e}")))
        })
        .collect::<anyhow::Result<Vec<_>>>()?;

    let cfg = game.config();
    println!(
        "env {} ({}×{} px, {} racket(s), {} ball(s), hit cap {}), {} episodes (seeds {}…{})",
        args.env,
        cfg.width,
        cfg.height,
        cfg.rackets,
        cfg.balls,
        cfg.hit_cap,
        args.episodes,
        args.seed,
        args.seed + args.episodes - 1
    );
    let width = specs
        .iter()
        .map(|s| s.to_string().chars().count())
        .max()
        .unwrap_or(0)
        .max(20);
    println!(
        "{:<width$} {:>16} {:>7} {:>5} {:>5} {:>7} {:>10} {:>14} {:>11} {:>10} {:>10}",
        "agent",
        "mean hits ± se",
        "std",
        "min",
        "max",
        "at cap",
        "mean steps",
        "decisions/s",
        "sim frames",
        "net evals",
        "work"
    );
    let mut summaries = Vec::new();
    let mut episodes_csv = String::from(EPISODES_HEADER);
    for (spec, factory) in specs.iter().zip(factories) {
        let bar = crate::progress::bar(args.episodes, args.json, spec.name());
        let report = evaluate(&game, factory, args.episodes, args.seed, &|| bar.inc(1));
        bar.finish_and_clear();
        for e in &report.episodes {
            episodes_csv.push_str(&episode_row(&spec.to_string(), e));
        }
        let hits = report.episodes.iter().map(|e| e.hits);
        println!(
            "{:<width$} {:>16} {:>7.3} {:>5} {:>5} {:>6.1}% {:>10.1} {:>14.0} {:>11.1} {:>10.1} {:>10.1}",
            spec.to_string(),
            format!("{:.3} ± {:.3}", report.mean_hits, report.stderr_hits()),
            report.std_hits,
            hits.clone().min().unwrap_or(0),
            hits.max().unwrap_or(0),
            100.0 * report.at_cap,
            report.mean_steps,
            report.decisions_per_s,
            report.sim_frames_per_decision,
            report.net_evals.mean,
            report.work.mean,
        );
        summaries.push(EvalJson {
            mean_hits: report.mean_hits,
            std_hits: report.std_hits,
            episodes: args.episodes,
            mean_steps: report.mean_steps,
            decisions_per_s: report.decisions_per_s,
            sim_frames_per_decision: report.sim_frames_per_decision,
            frames_used: report.frames_used,
            net_evals: report.net_evals,
            work: report.work,
            at_cap: report.at_cap,
        });
    }
    println!(
        "(decisions/s per core; sim frames, net evals and work (frames plus evaluations at \
         their cost in frames) per decision; se = standard error of the mean)"
    );
    if let Some(path) = &args.episodes_csv {
        pong_agents::io::write_atomic(Path::new(path), episodes_csv.as_bytes())
            .map_err(|e| bad(format!("--episodes-csv {path}: {e}")))?;
    }
    if args.json {
        // One object per agent, the last agent's on the last line.
        for j in &summaries {
            println!("{}", serde_json::to_string(j)?);
        }
    }
    Ok(())
}

/// Refuses an `--obs` that is not what `--model` sees.
fn check_obs(obs: Option<&str>, model: Option<&str>, models: &Models) -> anyhow::Result<()> {
    let Some(text) = obs else { return Ok(()) };
    let want = parse_obs(Some(text))?;
    let path = model.unwrap_or("");
    let seen = models
        .pixels()
        .map(|f| f.meta.get("pixels").cloned().unwrap_or_default());
    match (want, seen) {
        (Some(_), None) if model.is_none() => Err(bad(format!(
            "--obs {text}: give --model, a value net on pixels (train dvn --obs pixels)"
        ))),
        (Some(_), None) => Err(bad(format!(
            "--obs {text}: --model {path} is a net of vector inputs, not of pixels"
        ))),
        (Some(p), Some(theirs)) if theirs != p.to_string() => Err(bad(format!(
            "--obs {text}: --model {path} was trained on {theirs}"
        ))),
        (None, Some(theirs)) => Err(bad(format!(
            "--obs {text}: --model {path} is a value net on {theirs}"
        ))),
        _ => Ok(()),
    }
}
