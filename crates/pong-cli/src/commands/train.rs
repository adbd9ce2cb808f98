//! `pongsearch train dvn|dqn|fnet`: a training run into a directory (see `pong_run::train` for
//! the files it writes).

use crate::args::{NetKind, TrainArgs};
use crate::error::{bad, from_run, load_env};
use pong_agents::learn::fnet::ThresholdRule;
use pong_agents::learn::{DqnConfig, EpisodeMetrics};
use pong_agents::{AgentSpec, Checkpoint, DvnConfig, Features, FnetConfig, ValueNet};
use pong_env::{EnvConfig, Game};
use pong_run::train::{self as runs, TrainedRun};
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::collections::VecDeque;
use std::path::{Path, PathBuf};

#[derive(Serialize)]
struct TrainJson {
    episodes: u64,
    wall_s: f64,
    mean_hits_last50: f64,
    model: String,
    best_episode: u64,
    best_eval_hits: f64,
    frames: u64,
    frames_per_s: f64,
}

#[derive(Serialize)]
struct FnetJson {
    auc: f64,
    precision: f64,
    recall: f64,
    threshold: f32,
    states: usize,
}

/// `base` with a `--config` TOML file over it (fields it does not name keep their values).
fn with_config_file<H: Serialize + DeserializeOwned>(
    base: H,
    path: Option<&str>,
) -> anyhow::Result<H> {
    let Some(path) = path else { return Ok(base) };
    let text = std::fs::read_to_string(path).map_err(|e| bad(format!("--config {path}: {e}")))?;
    runs::overlay(&base, &text).map_err(|e| bad(format!("--config {path}: {e}")))
}

/// The file stem of `--env` (a preset name stays as it is), for titles and directory names.
fn env_name(arg: &str) -> String {
    Path::new(arg)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// A progress bar whose message is the moving average of the last 50 episodes' hits.
fn episode_progress(
    len: u64,
    quiet: bool,
    kind: &'static str,
) -> (indicatif::ProgressBar, impl FnMut(&EpisodeMetrics)) {
    let bar = crate::progress::bar(len, quiet, kind);
    let shown = bar.clone();
    let mut recent = VecDeque::new();
    let on_episode = move |m: &EpisodeMetrics| {
        recent.push_back(m.hits as f64);
        if recent.len() > 50 {
            recent.pop_front();
        }
        shown.set_message(format!(
            "{kind} {:.1} hits",
            recent.iter().sum::<f64>() / recent.len() as f64
        ));
        shown.inc(1);
    };
    (bar, on_episode)
}

pub fn run(args: TrainArgs) -> anyhow::Result<()> {
    let env = load_env(&args.env)?;
    if args.model.is_some() && args.kind != NetKind::Fnet {
        return Err(bad(
            "--model applies to train fnet only (the DVN of its 20% greedy actions)",
        ));
    }
    if args.search.is_some() && args.kind != NetKind::Dvn {
        return Err(bad("--search applies to train dvn only"));
    }
    if args.model_based && args.kind != NetKind::Dvn {
        return Err(bad("--model-based applies to train dvn only"));
    }
    if args.kind != NetKind::Fnet
        && (args.balance
            || args.hindsight
            || args.min_precision.is_some()
            || args.features != "obs")
    {
        return Err(bad(
            "--features, --balance, --hindsight and --min-precision apply to train fnet only",
        ));
    }
    if let Some(p) = args.min_precision.filter(|p| !(0.0..=1.0).contains(p)) {
        return Err(bad(format!("--min-precision {p}: must be in [0, 1]")));
    }
    let kind = match args.kind {
        NetKind::Dvn => "dvn",
        NetKind::Dqn => "dqn",
        NetKind::Fnet => "fnet",
    };
    let out: PathBuf = args.out.clone().map(PathBuf::from).unwrap_or_else(|| {
        PathBuf::from(format!(
            "runs/{kind}-{}-s{}",
            env_name(&args.env),
            args.seed
        ))
    });
    match args.kind {
        NetKind::Dvn => train_dvn(&args, &env, &out),
        NetKind::Dqn => train_dqn(&args, &env, &out),
        NetKind::Fnet => train_fnet(&args, &env, &out),
    }
}

fn make_out(out: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(out).map_err(|e| bad(format!("--out {}: {e}", out.display())))
}

fn train_dvn(args: &TrainArgs, env: &EnvConfig, out: &Path) -> anyhow::Result<()> {
    let mut cfg = with_config_file(DvnConfig::for_env(&args.env), args.config.as_deref())?;
    if let Some(e) = args.episodes {
        cfg.episodes = e;
    }
    cfg.seed = args.seed;
    cfg.model_based |= args.model_based;
    cfg.validate().map_err(bad)?;
    let search = AgentSpec::parse(args.search.as_deref().unwrap_or("greedy"))
        .map_err(|e| bad(format!("--search: {e}")))?;
    search
        .actor(env, &cfg)
        .map_err(|e| bad(format!("--search: {e}")))?;
    make_out(out)?;
    let (bar, mut on_episode) = episode_progress(cfg.episodes, args.json, "dvn");
    let run = runs::dvn(
        &env_name(&args.env),
        env,
        &cfg,
        &search,
        out,
        &mut on_episode,
    )
    .map_err(from_run)?;
    bar.finish_and_clear();
    report_value_run(
        args,
        "dvn",
        cfg.episodes,
        cfg.eval_hit_cap,
        cfg.eval_episodes,
        &run,
        out,
    )?;
    Ok(())
}

fn train_dqn(args: &TrainArgs, env: &EnvConfig, out: &Path) -> anyhow::Result<()> {
    let mut cfg = with_config_file(DqnConfig::for_env(&args.env), args.config.as_deref())?;
    if let Some(e) = args.episodes {
        cfg.episodes = e;
    }
    cfg.seed = args.seed;
    cfg.validate().map_err(bad)?;
    make_out(out)?;
    let (bar, mut on_episode) = episode_progress(cfg.episodes, args.json, "dqn");
    let run = runs::dqn(&env_name(&args.env), env, &cfg, out, &mut on_episode).map_err(from_run)?;
    bar.finish_and_clear();
    report_value_run(
        args,
        "dqn",
        cfg.episodes,
        cfg.eval_hit_cap,
        cfg.eval_episodes,
        &run,
        out,
    )?;
    Ok(())
}

/// Prints a finished DVN or DQN run (and its JSON line with `--json`).
fn report_value_run(
    args: &TrainArgs,
    kind: &str,
    episodes: u64,
    eval_hit_cap: u64,
    eval_episodes: u64,
    run: &TrainedRun,
    out: &Path,
) -> anyhow::Result<()> {
    let o = &run.outcome;
    let tail = &o.metrics[o.metrics.len().saturating_sub(50)..];
    let last50 = tail.iter().map(|m| m.hits as f64).sum::<f64>() / tail.len().max(1) as f64;
    let j = TrainJson {
        episodes,
        wall_s: o.wall_s,
        mean_hits_last50: last50,
        model: run.model.display().to_string(),
        best_episode: o.best_episode,
        best_eval_hits: o.best_hits,
        frames: o.frames,
        frames_per_s: o.frames as f64 / o.wall_s.max(1e-9),
    };
    println!(
        "trained {kind} on {} for {episodes} episodes (seed {}) in {:.1} s",
        args.env, args.seed, o.wall_s
    );
    if kind == "dvn" {
        println!(
            "acting        {}, {:.1} simulated frames per decision",
            args.search.as_deref().unwrap_or("greedy"),
            o.sim_frames as f64 / o.frames.max(1) as f64
        );
    }
    println!(
        "frames        {} ({:.0} per second, {} gradient steps)",
        o.frames, j.frames_per_s, o.grad_steps
    );
    println!("hits, last 50 episodes   {last50:.2}");
    println!(
        "best greedy evaluation   {:.2} hits (cap {eval_hit_cap}, {eval_episodes} episodes) after episode {}",
        o.best_hits, o.best_episode
    );
    println!(
        "wrote {}/{{model,last}}.safetensors, metrics.csv, evals.csv, curve.svg, curve.png, config.toml",
        out.display()
    );
    if args.json {
        println!("{}", serde_json::to_string(&j)?);
    }
    Ok(())
}

fn train_fnet(args: &TrainArgs, env: &EnvConfig, out: &Path) -> anyhow::Result<()> {
    let mut cfg = with_config_file(FnetConfig::default(), args.config.as_deref())?;
    if let Some(e) = args.episodes {
        cfg.episodes = e;
    }
    cfg.seed = args.seed;
    cfg.features = Features::parse(&args.features)
        .ok_or_else(|| bad(format!("--features {}: obs or landing", args.features)))?;
    cfg.balance |= args.balance;
    cfg.hindsight |= args.hindsight;
    cfg.validate().map_err(bad)?;
    let game = Game::new(env.clone()).map_err(bad)?;
    let dvn = match &args.model {
        Some(path) => {
            let c = Checkpoint::load(Path::new(path)).map_err(bad)?;
            c.check_fits(path, &game, "dvn", 1).map_err(bad)?;
            Some(ValueNet::from_checkpoint(&c))
        }
        None => None,
    };
    let rule = match args.min_precision {
        Some(p) => ThresholdRule::MinPrecision(p),
        None => ThresholdRule::Youden,
    };
    make_out(out)?;
    let bar = crate::progress::bar(cfg.episodes, args.json, "fnet");
    let run =
        runs::fnet(env, &cfg, dvn.as_ref(), rule, out, &mut |_| bar.inc(1)).map_err(from_run)?;
    bar.finish_and_clear();
    let m = &run.measured;
    println!(
        "trained fnet on {} for {} episodes (seed {}) in {:.1} s, {} frames",
        args.env, cfg.episodes, args.seed, run.outcome.wall_s, run.outcome.frames
    );
    println!(
        "against exact labels on {} held-out states ({} fail states): AUC {:.4}, threshold {:.4} (chosen on {} validation states), precision {:.4}, recall {:.4}",
        m.test_states, m.test_positives, m.auc, m.threshold, m.validation_states, m.precision, m.recall
    );
    if m.undecided > 0 {
        println!(
            "{} collected states left out: their exhaustive label needs more than {} joint racket positions a step",
            m.undecided,
            pong_agents::learn::fnet::EXHAUSTIVE_CAP
        );
    }
    println!(
        "wrote {}/{{model.safetensors,metrics.csv,roc.csv,roc.svg,roc.png,config.toml}}",
        out.display()
    );
    if args.json {
        let j = FnetJson {
            auc: m.auc,
            precision: m.precision,
            recall: m.recall,
            threshold: m.threshold,
            states: m.test_states,
        };
        println!("{}", serde_json::to_string(&j)?);
    }
    Ok(())
}
