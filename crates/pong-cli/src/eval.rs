//! `pongsearch eval` (SPEC §6): an agent over many episodes, in parallel, seeded `S + i`.

use crate::cli::{bad, load_env, progress, EvalArgs};
use pong_agents::{evaluate, AgentSpec};
use pong_env::Game;
use serde::Serialize;

/// The `--json` summary (SPEC §6).
#[derive(Serialize)]
struct EvalJson {
    mean_hits: f64,
    std_hits: f64,
    episodes: u64,
    mean_steps: f64,
    decisions_per_s: f64,
    sim_frames_per_decision: f64,
}

pub fn run(args: EvalArgs) -> anyhow::Result<()> {
    let spec = AgentSpec::parse(&args.agent).map_err(|e| bad(format!("--agent: {e}")))?;
    let mut cfg = load_env(&args.env)?;
    if let Some(k) = args.hit_cap {
        cfg.hit_cap = k;
    }
    let game = Game::new(cfg).map_err(|e| bad(format!("--hit-cap: {e}")))?;
    if args.episodes == 0 {
        return Err(bad("--episodes must be at least 1"));
    }
    if args.seed.checked_add(args.episodes).is_none() {
        return Err(bad("--seed + --episodes overflows a 64-bit seed"));
    }
    let factory = spec.factory().map_err(|e| bad(format!("--agent: {e}")))?;
    let bar = progress(args.episodes, args.json, "eval");
    let report = evaluate(&game, factory, args.episodes, args.seed, &|| bar.inc(1));
    bar.finish_and_clear();

    let cfg = game.config();
    println!("agent        {spec}");
    println!(
        "env          {} ({}×{} px, {} racket(s), {} ball(s), hit cap {})",
        args.env, cfg.width, cfg.height, cfg.rackets, cfg.balls, cfg.hit_cap
    );
    println!(
        "episodes     {} (seeds {}…{})",
        args.episodes,
        args.seed,
        args.seed + args.episodes - 1
    );
    println!(
        "mean hits    {:.3} ± {:.3} (std {:.3}, min {}, max {})",
        report.mean_hits,
        report.stderr_hits(),
        report.std_hits,
        report.episodes.iter().map(|e| e.hits).min().unwrap_or(0),
        report.episodes.iter().map(|e| e.hits).max().unwrap_or(0),
    );
    println!("mean steps   {:.1}", report.mean_steps);
    println!("decisions/s  {:.0} per core", report.decisions_per_s);
    println!(
        "sim frames   {:.1} per decision",
        report.sim_frames_per_decision
    );
    if args.json {
        let j = EvalJson {
            mean_hits: report.mean_hits,
            std_hits: report.std_hits,
            episodes: args.episodes,
            mean_steps: report.mean_steps,
            decisions_per_s: report.decisions_per_s,
            sim_frames_per_decision: report.sim_frames_per_decision,
        };
        println!("{}", serde_json::to_string(&j)?);
    }
    Ok(())
}
