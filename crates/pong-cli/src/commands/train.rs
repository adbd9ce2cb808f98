//! `pongsearch train dvn|dqn|fnet`: a training run into a directory (see `pong_run::train` for
//! the files it writes), checkpointed every `--checkpoint-every` episodes and resumable
//! (`--resume`, or the same command again).

use crate::args::{NetKind, ProgressMode, Recipe, TrainArgs};
use crate::error::{bad, from_run, load_env, parse_obs};
use pong_agents::learn::fnet::ThresholdRule;
use pong_agents::learn::general::{GeneralConfig, Source};
use pong_agents::learn::pixels::{pixel_defaults, RECIPE as PIXEL_RECIPE};
use pong_agents::learn::DqnConfig;
use pong_agents::{
    AgentSpec, Checkpoint, CheckpointKind, DvnConfig, Features, FnetConfig, TrainOutcome, ValueNet,
};
use pong_env::family::EnvFamily;
use pong_env::{EnvConfig, Game, PRESETS};
use pong_run::general;
use pong_run::resume::{self, Options, Progress, Saved};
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

impl TrainJson {
    /// The summary of a finished DVN or DQN run of `episodes` episodes.
    fn of<N>(run: &TrainedRun<N>, episodes: u64) -> Self {
        let o = &run.outcome;
        let tail = &o.metrics[o.metrics.len().saturating_sub(50)..];
        TrainJson {
            episodes,
            wall_s: o.wall_s,
            mean_hits_last50: tail.iter().map(|m| m.hits as f64).sum::<f64>()
                / tail.len().max(1) as f64,
            model: run.model.display().to_string(),
            best_episode: o.best_episode,
            best_eval_hits: o.best_hits,
            frames: o.frames,
            frames_per_s: o.frames as f64 / o.wall_s.max(1e-9),
        }
    }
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

/// The hyperparameters of a run counted in episodes: the resumed run's, else `defaults`, with
/// `--config`, `--episodes` and `--seed` over them (`fields` points at the last two).
fn run_config<H: Serialize + DeserializeOwned>(
    args: &TrainArgs,
    base: &Base,
    defaults: H,
    fields: impl FnOnce(&mut H) -> (&mut u64, &mut u64),
) -> anyhow::Result<H> {
    let start = base.get::<H>("config")?.unwrap_or(defaults);
    let mut cfg = with_config_file(start, args.config.as_deref())?;
    let (episodes, seed) = fields(&mut cfg);
    if let Some(e) = args.episodes {
        *episodes = e;
    }
    if let Some(s) = args.seed {
        *seed = s;
    }
    Ok(cfg)
}

/// The name of an env for titles and directory names: the file stem of `--env`, or the preset
/// a resumed run's env is.
fn env_name(arg: Option<&str>, env: &EnvConfig) -> String {
    match arg {
        Some(a) => Path::new(a)
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default(),
        None => PRESETS
            .iter()
            .find(|p| EnvConfig::preset(p).is_ok_and(|c| c == *env))
            .map_or("custom".to_string(), |p| p.to_string()),
    }
}

/// Where a run's settings start from: the resumed checkpoint's, or the defaults.
struct Base<'a> {
    saved: Option<&'a Saved>,
}

impl Base<'_> {
    /// A saved setting (`env`, `config`, `search`, `threshold`), if resuming.
    fn get<T: DeserializeOwned>(&self, key: &str) -> anyhow::Result<Option<T>> {
        let Some(saved) = self.saved else {
            return Ok(None);
        };
        match saved.settings.get(key) {
            Some(v) => Ok(Some(serde_json::from_value(v.clone()).map_err(|e| {
                bad(format!("the checkpoint's {key} cannot be read: {e}"))
            })?)),
            None => Ok(None),
        }
    }

    /// `--env`, else the checkpoint's env, else `small`.
    fn env(&self, arg: Option<&str>) -> anyhow::Result<EnvConfig> {
        match (arg, self.get::<EnvConfig>("env")?) {
            (Some(a), _) => load_env(a),
            (None, Some(env)) => Ok(env),
            (None, None) => Ok(EnvConfig::small()),
        }
    }
}

/// A progress reporter: a bar whose message is the moving average of the last 50 episodes'
/// hits, or one JSON line an episode.
fn progress(
    len: u64,
    args: &TrainArgs,
    kind: &'static str,
) -> (indicatif::ProgressBar, impl FnMut(&Progress)) {
    let quiet = args.json || args.progress != ProgressMode::Auto;
    let bar = crate::progress::bar(len, quiet, kind);
    let shown = bar.clone();
    let jsonl = args.progress == ProgressMode::Jsonl;
    let mut recent = VecDeque::new();
    let on_progress = move |p: &Progress| {
        if jsonl {
            if let Ok(line) = serde_json::to_string(p) {
                println!("{line}");
            }
        }
        recent.push_back(p.hits as f64);
        if recent.len() > 50 {
            recent.pop_front();
        }
        shown.set_message(format!(
            "{kind} {:.1} hits",
            recent.iter().sum::<f64>() / recent.len() as f64
        ));
        shown.set_position(p.episode);
    };
    (bar, on_progress)
}

/// Runs `train` with the [`progress`] reporter of a `kind` run of `len` episodes, and makes
/// the error of an interrupted run say how to resume it from `out`.
fn run_shown<R>(
    len: u64,
    args: &TrainArgs,
    kind: &'static str,
    out: &Path,
    train: impl FnOnce(&mut dyn FnMut(&Progress)) -> Result<R, pong_run::Error>,
) -> anyhow::Result<R> {
    let (bar, mut on_progress) = progress(len, args, kind);
    let run = train(&mut on_progress);
    bar.finish_and_clear();
    run.map_err(|e| interrupted(e, kind, out))
}

pub fn run(args: TrainArgs) -> anyhow::Result<()> {
    let dvn_only = [
        (args.search.is_some(), "--search"),
        (args.model_based, "--model-based"),
        (args.recipe.is_some(), "--recipe"),
    ];
    // A pixel run is a general-recipe run: the same flags apply.
    let pixels = parse_obs(args.obs.as_deref())?;
    let general = args.recipe == Some(Recipe::General) || pixels.is_some();
    let general_only = [
        (args.frames.is_some(), "--frames"),
        (args.env_family.is_some(), "--env-family"),
    ];
    let not_general = [
        (
            args.episodes.is_some(),
            "--episodes (its budget is --frames)",
        ),
        (args.search.is_some(), "--search"),
        (
            args.model_based,
            "--model-based (its targets are model-based)",
        ),
    ];
    for (given, flag) in general_only {
        if given && !general {
            return Err(bad(format!(
                "{flag} applies to train dvn --recipe general only"
            )));
        }
    }
    for (given, flag) in not_general {
        if given && general {
            return Err(bad(format!("{flag} does not apply to --recipe general")));
        }
    }
    let fnet_only = [
        (args.model.is_some(), "--model"),
        (args.features.is_some(), "--features"),
        (args.balance, "--balance"),
        (args.hindsight, "--hindsight"),
        (args.min_precision.is_some(), "--min-precision"),
    ];
    for (given, flag) in dvn_only {
        if given && args.kind != NetKind::Dvn {
            return Err(bad(format!("{flag} applies to train dvn only")));
        }
    }
    for (given, flag) in fnet_only {
        if given && args.kind != NetKind::Fnet {
            return Err(bad(format!("{flag} applies to train fnet only")));
        }
    }
    if let Some(p) = args.min_precision.filter(|p| !(0.0..=1.0).contains(p)) {
        return Err(bad(format!("--min-precision {p}: must be in [0, 1]")));
    }
    if args.checkpoint_every == 0 {
        return Err(bad("--checkpoint-every must be at least 1"));
    }
    let kind = match args.kind {
        NetKind::Dvn => "dvn",
        NetKind::Dqn => "dqn",
        NetKind::Fnet => "fnet",
    };
    let out: PathBuf = args.out.clone().map(PathBuf::from).unwrap_or_else(|| {
        let env = args.env.as_deref().unwrap_or("small");
        let name = env_name(Some(env), &EnvConfig::small());
        PathBuf::from(format!("runs/{kind}-{name}-s{}", args.seed.unwrap_or(0)))
    });
    let saved = if args.resume {
        let saved = resume::saved(&out).map_err(from_run)?.ok_or_else(|| {
            bad(format!(
                "--resume: no training state in {} ({})",
                out.display(),
                resume::CHECKPOINT
            ))
        })?;
        if saved.kind != kind {
            return Err(bad(format!(
                "--resume: {} holds a `{}` run, not `{kind}`",
                out.display(),
                saved.kind
            )));
        }
        Some(saved)
    } else {
        None
    };
    let base = Base {
        saved: saved.as_ref(),
    };
    let opts = Options {
        checkpoint_every: args.checkpoint_every,
        require_checkpoint: args.resume,
        ..Options::default()
    };
    pong_run::interrupt::install()
        .map_err(|e| anyhow::anyhow!("installing signal handlers: {e}"))?;
    if pixels.is_some() {
        if args.kind != NetKind::Dvn {
            return Err(bad(
                "--obs pixels: only train dvn learns from pixels (with the general recipe)",
            ));
        }
        if args.recipe == Some(Recipe::Thesis) || args.env_family.is_some() {
            return Err(bad(
                "--obs pixels trains one game with the general recipe (no --recipe thesis, no --env-family)",
            ));
        }
    }
    match args.kind {
        NetKind::Dvn if pixels.is_some() || base_recipe(&base) == Some(PIXEL_RECIPE) => {
            train_pixels(&args, &base, pixels, &opts, &out)
        }
        NetKind::Dvn if general || base_is_general(&base) => {
            train_general(&args, &base, &opts, &out)
        }
        NetKind::Dvn => train_dvn(&args, &base, &opts, &out),
        NetKind::Dqn => train_dqn(&args, &base, &opts, &out),
        NetKind::Fnet => train_fnet(&args, &base, &opts, &out),
    }
}

/// Takes the lock of the run directory `out` (once every setting is checked, so that bad input
/// creates nothing) for the whole command, its summary file included; says so when the run goes
/// on from a checkpoint already there.
fn claim(out: &Path, json: bool) -> anyhow::Result<pong_run::RunLock> {
    let lock = pong_run::RunLock::run_dir(out).map_err(from_run)?;
    if let Some(s) = resume::saved(out).map_err(from_run)? {
        if !json {
            println!(
                "resuming the run in {} after episode {}",
                out.display(),
                s.episode
            );
        }
    }
    Ok(lock)
}

fn train_dvn(args: &TrainArgs, base: &Base, opts: &Options, out: &Path) -> anyhow::Result<()> {
    let env = base.env(args.env.as_deref())?;
    let mut cfg = run_config(args, base, DvnConfig::for_env(&env), |c| {
        (&mut c.episodes, &mut c.seed)
    })?;
    cfg.model_based |= args.model_based;
    cfg.validate().map_err(bad)?;
    let search_text = match (&args.search, base.get::<String>("search")?) {
        (Some(s), _) => s.clone(),
        (None, Some(s)) => s,
        (None, None) => "greedy".into(),
    };
    let search = AgentSpec::parse(&search_text).map_err(|e| bad(format!("--search: {e}")))?;
    search
        .actor(&env, &cfg)
        .map_err(|e| bad(format!("--search: {e}")))?;
    let _lock = claim(out, args.json)?;
    let name = env_name(args.env.as_deref(), &env);
    let run = run_shown(cfg.episodes, args, "dvn", out, |on_progress| {
        runs::dvn(&name, &env, &cfg, &search, out, opts, on_progress)
    })?;
    let summary = ValueSummary {
        kind: "dvn",
        env: &name,
        seed: cfg.seed,
        episodes: cfg.episodes,
        eval_hit_cap: cfg.eval_hit_cap,
        eval_episodes: cfg.eval_episodes,
        search: Some(&search_text),
    };
    report_value_run(args, &summary, &run, out)
}

/// The recipe of the run being resumed, if it names one.
fn base_recipe<'b>(base: &Base<'b>) -> Option<&'b str> {
    base.saved?.settings.get("recipe")?.as_str()
}

/// Whether the run being resumed is a general-recipe run.
fn base_is_general(base: &Base) -> bool {
    base.saved.is_some_and(|s| {
        s.settings.get("recipe").and_then(|r| r.as_str())
            == Some(pong_agents::learn::general::RECIPE)
    })
}

fn train_general(args: &TrainArgs, base: &Base, opts: &Options, out: &Path) -> anyhow::Result<()> {
    if args.recipe == Some(Recipe::Thesis) {
        return Err(bad(format!(
            "--recipe thesis: {} holds a general-recipe run",
            out.display()
        )));
    }
    let source = match (
        &args.env_family,
        args.env.as_deref(),
        base.get::<Source>("source")?,
    ) {
        (Some(f), _, _) => Source::Family(
            EnvFamily::from_arg(f).map_err(|e| bad(format!("--env-family {f}: {e}")))?,
        ),
        (None, Some(e), _) => Source::Env(load_env(e)?),
        (None, None, Some(saved)) => saved,
        (None, None, None) => Source::Env(EnvConfig::small()),
    };
    let cfg = frames_config(args, base, || GeneralConfig::for_source(&source))?;
    let _lock = claim(out, args.json)?;
    let name = match &args.env_family {
        Some(f) => format!("family {f}"),
        None => match &source {
            Source::Env(env) => env_name(args.env.as_deref(), env),
            Source::Family(_) => "family".to_string(),
        },
    };
    let (bar, mut on_progress) = frames_progress(cfg.frames, args);
    let run = general::train(&name, &source, &cfg, out, opts, &mut on_progress);
    bar.finish_and_clear();
    let run = run.map_err(|e| interrupted(e, "dvn", out))?;
    let what = format!(
        "(general recipe) on {name} ({})",
        general::describe(&source)
    );
    report_frames_run(&what, &run, &cfg, out, args.json)
}

/// The summary of a run counted in frames (general recipe, pixels): `what` it trained on.
fn report_frames_run<N>(
    what: &str,
    run: &TrainedRun<N>,
    cfg: &GeneralConfig,
    out: &Path,
    json: bool,
) -> anyhow::Result<()> {
    let o = &run.outcome;
    let j = TrainJson::of(run, o.metrics.len() as u64);
    let last50 = j.mean_hits_last50;
    println!(
        "trained dvn {what} for {} frames, {} episodes (seed {}) in {:.1} s",
        o.frames,
        o.metrics.len(),
        cfg.seed,
        o.wall_s
    );
    let best = format!(
        "best greedy validation   {:.2} hits (cap {}, {} episodes on validation seeds) after {} episodes",
        o.best_hits, cfg.eval_hit_cap, cfg.eval_episodes, o.best_episode
    );
    print_value_run(o, &j, last50, &best, out, json)
}

/// The settings of a run counted in frames: the resumed run's, else `defaults`, with
/// `--config`, `--frames` and `--seed` over them, checked.
fn frames_config(
    args: &TrainArgs,
    base: &Base,
    defaults: impl FnOnce() -> GeneralConfig,
) -> anyhow::Result<GeneralConfig> {
    let start = base
        .get::<GeneralConfig>("config")?
        .unwrap_or_else(defaults);
    let mut cfg = with_config_file(start, args.config.as_deref())?;
    if let Some(f) = args.frames {
        cfg.frames = f;
    }
    if let Some(s) = args.seed {
        cfg.seed = s;
    }
    cfg.validate().map_err(bad)?;
    Ok(cfg)
}

/// A progress reporter for a run counted in frames: a bar, or one JSON line an episode.
fn frames_progress(
    frames: u64,
    args: &TrainArgs,
) -> (indicatif::ProgressBar, impl FnMut(&Progress)) {
    let quiet = args.json || args.progress != ProgressMode::Auto;
    let bar = crate::progress::bar(frames, quiet, "dvn");
    let shown = bar.clone();
    let jsonl = args.progress == ProgressMode::Jsonl;
    let on_progress = move |p: &Progress| {
        if jsonl {
            if let Ok(line) = serde_json::to_string(p) {
                println!("{line}");
            }
        }
        shown.set_message(format!("dvn episode {}, {} hits", p.episode, p.hits));
        shown.set_position(p.env_frames);
    };
    (bar, on_progress)
}

/// `train dvn --obs pixels[:…]`: a value CNN on one game's pixels, general recipe.
fn train_pixels(
    args: &TrainArgs,
    base: &Base,
    pixels: Option<pong_env::pixels::PixelConfig>,
    opts: &Options,
    out: &Path,
) -> anyhow::Result<()> {
    let env = base.env(args.env.as_deref())?;
    let pixels = match (pixels, base.get::<String>("pixels")?) {
        (Some(p), _) => p,
        (None, Some(saved)) => pong_env::pixels::PixelConfig::parse(&saved)
            .map_err(|e| bad(format!("the checkpoint's pixels: {}", e.0)))?,
        (None, None) => Default::default(),
    };
    let cfg = frames_config(args, base, || pixel_defaults(&env))?;
    // Checks the pixels on this game (and every setting) before anything is written.
    pong_agents::learn::PixelTrainer::check(&env, &cfg, pixels).map_err(bad)?;
    let _lock = claim(out, args.json)?;
    let name = env_name(args.env.as_deref(), &env);
    let (bar, mut on_progress) = frames_progress(cfg.frames, args);
    let run = pong_run::pixels::train(&name, &env, &cfg, pixels, out, opts, &mut on_progress);
    bar.finish_and_clear();
    let run = run.map_err(|e| interrupted(e, "dvn", out))?;
    let what = format!("on pixels ({pixels}, general recipe) on {name}");
    report_frames_run(&what, &run, &cfg, out, args.json)
}

/// A finished run's summary in its directory: the JSON object `--json` prints, so that a
/// driver that only sees the directory (a sweep, a cluster job) reads the same numbers.
const RESULT: &str = "result.json";

fn write_result(out: &Path, line: &str) -> anyhow::Result<()> {
    pong_run::files::write_text(&out.join(RESULT), &format!("{line}\n")).map_err(from_run)
}

/// The lines every DVN or DQN run ends with, and its JSON with `--json`.
fn print_value_run<N>(
    o: &TrainOutcome<N>,
    j: &TrainJson,
    last50: f64,
    best: &str,
    out: &Path,
    json: bool,
) -> anyhow::Result<()> {
    println!(
        "frames        {} ({:.0} per second, {} gradient steps)",
        o.frames, j.frames_per_s, o.grad_steps
    );
    println!("hits, last 50 episodes   {last50:.2}");
    println!("{best}");
    let line = serde_json::to_string(j)?;
    write_result(out, &line)?;
    println!(
        "wrote {}/{{model,last}}.safetensors, metrics.csv, evals.csv, curve.svg, curve.png, config.toml, {RESULT}, {}",
        out.display(),
        resume::CHECKPOINT
    );
    if json {
        println!("{line}");
    }
    Ok(())
}

fn train_dqn(args: &TrainArgs, base: &Base, opts: &Options, out: &Path) -> anyhow::Result<()> {
    let env = base.env(args.env.as_deref())?;
    let cfg = run_config(args, base, DqnConfig::for_env(&env), |c| {
        (&mut c.episodes, &mut c.seed)
    })?;
    cfg.validate().map_err(bad)?;
    let _lock = claim(out, args.json)?;
    let name = env_name(args.env.as_deref(), &env);
    let run = run_shown(cfg.episodes, args, "dqn", out, |on_progress| {
        runs::dqn(&name, &env, &cfg, out, opts, on_progress)
    })?;
    let summary = ValueSummary {
        kind: "dqn",
        env: &name,
        seed: cfg.seed,
        episodes: cfg.episodes,
        eval_hit_cap: cfg.eval_hit_cap,
        eval_episodes: cfg.eval_episodes,
        search: None,
    };
    report_value_run(args, &summary, &run, out)
}

/// A run error, with how to resume when a signal stopped it.
fn interrupted(e: pong_run::Error, kind: &str, out: &Path) -> anyhow::Error {
    let how = format!(
        "resume with: pongsearch train {kind} --resume --out {}",
        out.display()
    );
    crate::error::stopped(from_run(e), &how)
}

/// What a DVN or DQN run was, for its summary.
struct ValueSummary<'a> {
    kind: &'a str,
    env: &'a str,
    seed: u64,
    episodes: u64,
    eval_hit_cap: u64,
    eval_episodes: u64,
    search: Option<&'a str>,
}

/// Prints a finished DVN or DQN run (and its JSON line with `--json`).
fn report_value_run(
    args: &TrainArgs,
    s: &ValueSummary,
    run: &TrainedRun,
    out: &Path,
) -> anyhow::Result<()> {
    let o = &run.outcome;
    let j = TrainJson::of(run, s.episodes);
    let last50 = j.mean_hits_last50;
    println!(
        "trained {} on {} for {} episodes (seed {}) in {:.1} s",
        s.kind, s.env, s.episodes, s.seed, o.wall_s
    );
    if let Some(search) = s.search {
        println!(
            "acting        {search}, {:.1} simulated frames per decision",
            o.sim_frames as f64 / o.frames.max(1) as f64
        );
    }
    let best = format!(
        "best greedy evaluation   {:.2} hits (cap {}, {} episodes) after episode {}",
        o.best_hits, s.eval_hit_cap, s.eval_episodes, o.best_episode
    );
    print_value_run(o, &j, last50, &best, out, args.json)
}

fn train_fnet(args: &TrainArgs, base: &Base, opts: &Options, out: &Path) -> anyhow::Result<()> {
    let env = base.env(args.env.as_deref())?;
    let mut cfg = run_config(args, base, FnetConfig::default(), |c| {
        (&mut c.episodes, &mut c.seed)
    })?;
    if let Some(f) = &args.features {
        cfg.features =
            Features::parse(f).ok_or_else(|| bad(format!("--features {f}: obs or landing")))?;
    }
    cfg.balance |= args.balance;
    cfg.hindsight |= args.hindsight;
    cfg.validate().map_err(bad)?;
    let game = Game::new(env.clone()).map_err(bad)?;
    let dvn = match &args.model {
        Some(path) => {
            let c = Checkpoint::load(Path::new(path)).map_err(bad)?;
            c.check_fits(path, &game, CheckpointKind::Dvn, 1)
                .map_err(bad)?;
            Some(ValueNet::from_checkpoint(&c))
        }
        None => None,
    };
    let rule = match (args.min_precision, base.get::<String>("threshold")?) {
        (Some(p), _) => ThresholdRule::MinPrecision(p),
        (None, Some(saved)) => match saved.strip_prefix("min-precision=") {
            Some(p) => ThresholdRule::MinPrecision(
                p.parse()
                    .map_err(|_| bad(format!("the checkpoint's threshold rule `{saved}`")))?,
            ),
            None => ThresholdRule::Youden,
        },
        (None, None) => ThresholdRule::Youden,
    };
    let _lock = claim(out, args.json)?;
    let run = run_shown(cfg.episodes, args, "fnet", out, |on_progress| {
        runs::fnet(&env, &cfg, dvn.as_ref(), rule, out, opts, on_progress)
    })?;
    let m = &run.measured;
    println!(
        "trained fnet on {} for {} episodes (seed {}) in {:.1} s, {} frames",
        env_name(args.env.as_deref(), &env),
        cfg.episodes,
        cfg.seed,
        run.outcome.wall_s,
        run.outcome.frames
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
    let j = FnetJson {
        auc: m.auc,
        precision: m.precision,
        recall: m.recall,
        threshold: m.threshold,
        states: m.test_states,
    };
    let line = serde_json::to_string(&j)?;
    write_result(out, &line)?;
    println!(
        "wrote {}/{{model.safetensors,metrics.csv,roc.csv,roc.svg,roc.png,config.toml,{RESULT},{}}}",
        out.display(),
        resume::CHECKPOINT
    );
    if args.json {
        println!("{line}");
    }
    Ok(())
}
