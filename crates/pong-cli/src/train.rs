//! `pongsearch train` (SPEC §6) and `pongsearch tabular` (SPEC §3.4).
//!
//! `train dvn|dqn` writes into `--out`:
//! - `model.safetensors`: the weights of the best periodic greedy evaluation (SPEC §3.1: a
//!   faithful run's final weights vary a lot from seed to seed), its metadata saying `which =
//!   best` and the episode; `last.safetensors`: the final weights;
//! - `metrics.csv` (one row per episode: episode, hits, steps, epsilon, mean_loss, wall_s) and
//!   `evals.csv` (episode, mean_hits of each greedy evaluation);
//! - `curve.svg`, `curve.png`: hits per episode, moving average of 50, a mark where ε reaches
//!   its floor (thesis figures 4.1/4.2);
//! - `config.toml`: the env and every hyperparameter of the run.

use crate::cli::{bad, load_env, progress, JsonArg, NetKind, TrainArgs};
use crate::plot::{moving_average, write_chart, Chart, Series};
use pong_agents::io::write_atomic;
use pong_agents::learn::dvn::{self, DvnConfig, TrainOutcome};
use pong_agents::learn::{dqn, tabular as tab, EpisodeMetrics};
use pong_agents::nn::{Checkpoint, Mlp};
use pong_env::{EnvConfig, Game};
use serde::Serialize;
use std::fmt::Write as _;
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
struct RunConfig<'a> {
    kind: &'a str,
    env: &'a EnvConfig,
    hyperparameters: &'a DvnConfig,
    /// What `train fnet` was asked for beyond the hyperparameters.
    #[serde(skip_serializing_if = "Option::is_none")]
    fnet: Option<FnetRun>,
}

/// The fail-state network's options of a run (`train fnet` flags).
#[derive(Serialize)]
struct FnetRun {
    features: &'static str,
    balance: bool,
    hindsight: bool,
    /// The threshold rule: `youden` or `min-precision=P`.
    threshold: String,
}

/// Loads the hyperparameters: the env's preset, a `--config` file over it, then flags.
fn hyperparameters(args: &TrainArgs) -> anyhow::Result<DvnConfig> {
    let mut cfg = DvnConfig::for_env(&args.env);
    if let Some(path) = &args.config {
        let text =
            std::fs::read_to_string(path).map_err(|e| bad(format!("--config {path}: {e}")))?;
        // Fields not in the file keep the preset's values.
        let mut table: toml::Table =
            toml::from_str(&text).map_err(|e| bad(format!("--config {path}: {}", e.message())))?;
        let base = toml::Table::try_from(&cfg)?;
        for (k, v) in base {
            table.entry(k).or_insert(v);
        }
        cfg = table
            .try_into()
            .map_err(|e: toml::de::Error| bad(format!("--config {path}: {}", e.message())))?;
    }
    if let Some(e) = args.episodes {
        cfg.episodes = e;
    }
    cfg.seed = args.seed;
    cfg.model_based |= args.model_based;
    cfg.validate()
        .map_err(|e| bad(format!("hyperparameters: {e}")))?;
    Ok(cfg)
}

pub(crate) fn write_metrics(path: &Path, metrics: &[EpisodeMetrics]) -> anyhow::Result<()> {
    let mut s = String::from("episode,hits,steps,epsilon,mean_loss,wall_s\n");
    for m in metrics {
        writeln!(
            s,
            "{},{},{},{},{},{:.3}",
            m.episode, m.hits, m.steps, m.epsilon, m.mean_loss, m.wall_s
        )?;
    }
    write_atomic(path, s.as_bytes())?;
    Ok(())
}

/// The training curve of thesis figures 4.1/4.2.
pub fn training_chart(
    title: &str,
    metrics: &[EpisodeMetrics],
    floor_episode: Option<u64>,
) -> Chart {
    let hits: Vec<f64> = metrics.iter().map(|m| m.hits as f64).collect();
    let xs = metrics.iter().map(|m| m.episode as f64);
    let ma = moving_average(&hits, 50);
    let mut marks = Vec::new();
    if let Some(k) = floor_episode {
        marks.push((k as f64, "ε reaches its floor".to_string()));
    }
    Chart {
        title: title.to_string(),
        x_label: "episode".into(),
        y_label: "hits".into(),
        series: vec![
            Series::line(
                "hits per episode",
                xs.clone().zip(hits.iter().copied()).collect(),
                0,
                false,
            ),
            Series::line("moving average (50)", xs.zip(ma).collect(), 1, true),
        ],
        marks,
        log_x: false,
    }
}

pub(crate) fn save(
    path: &Path,
    kind: &str,
    net: &Mlp,
    game: &Game,
    cfg: &DvnConfig,
    which: &str,
    episode: u64,
) -> anyhow::Result<()> {
    let mut c = Checkpoint::new(kind, net.clone(), game, serde_json::to_string(cfg)?);
    c.extra.insert("which".into(), which.into());
    c.extra.insert("episode".into(), episode.to_string());
    c.save(path)?;
    Ok(())
}

/// Measures a trained F against exact labels (`states`: validation and test counts) and makes
/// its checkpoint: the threshold, AUC, features and balancing in the metadata.
pub(crate) fn measured_fnet(
    game: &Game,
    dvn: Option<&pong_agents::learn::ValueNet>,
    cfg: &DvnConfig,
    outcome: &pong_agents::learn::fnet::FnetOutcome,
    improve: pong_agents::learn::fnet::Improvements,
    states: [usize; 2],
    rule: pong_agents::learn::fnet::ThresholdRule,
) -> anyhow::Result<(Checkpoint, pong_agents::learn::fnet::Measured)> {
    use pong_agents::learn::{fnet, ValueNet};
    let f = ValueNet::with_features(outcome.net.clone(), game, outcome.features, 1);
    let m = fnet::measure(game, dvn, &f, states[0], states[1], rule);
    let mut c = Checkpoint::new(
        "fnet",
        outcome.net.clone(),
        game,
        serde_json::to_string(cfg)?,
    );
    (c.obs_lo, c.obs_hi) = outcome.features.bounds(game);
    c.extra.insert("threshold".into(), m.threshold.to_string());
    c.extra.insert("auc".into(), m.auc.to_string());
    c.extra
        .insert("features".into(), outcome.features.name().into());
    c.extra
        .insert("balance".into(), improve.balance.to_string());
    c.extra
        .insert("hindsight".into(), improve.hindsight.to_string());
    Ok((c, m))
}

#[derive(Serialize)]
struct FnetJson {
    auc: f64,
    precision: f64,
    recall: f64,
    threshold: f32,
    states: usize,
}

/// `train fnet`: the faithful F-network (thesis algorithm 5), measured against exact labels.
fn run_fnet(args: &TrainArgs, env: &EnvConfig, cfg: &DvnConfig, out: &Path) -> anyhow::Result<()> {
    use pong_agents::learn::fnet;
    let game = Game::new(env.clone())?;
    // Exact labels in closed form for one racket and one ball; by exhaustive search (about a
    // millisecond a state or more) otherwise, on fewer held-out states.
    let held_out = if game.n_rackets() == 1 && game.n_balls() == 1 {
        [20_000, 40_000]
    } else {
        [2_000, 4_000]
    };
    let dvn = match &args.model {
        Some(path) => {
            let c = Checkpoint::load(Path::new(path)).map_err(bad)?;
            c.check_fits(path, &game, "dvn", 1).map_err(bad)?;
            Some(pong_agents::learn::ValueNet::from_checkpoint(&c))
        }
        None => None,
    };
    // (`run` has checked the value.)
    let rule = match args.min_precision {
        Some(p) => fnet::ThresholdRule::MinPrecision(p),
        None => fnet::ThresholdRule::Youden,
    };
    let bar = progress(cfg.episodes, args.json, "fnet");
    let improve = fnet::Improvements {
        features: pong_agents::learn::value::Features::parse(&args.features)
            .ok_or_else(|| bad(format!("--features {}: obs or landing", args.features)))?,
        balance: args.balance,
        hindsight: args.hindsight,
    };
    let outcome = fnet::train(env, cfg, dvn.as_ref(), improve, &mut |_| bar.inc(1));
    bar.finish_and_clear();
    let (c, m) = measured_fnet(&game, dvn.as_ref(), cfg, &outcome, improve, held_out, rule)?;
    let (auc, threshold, precision, recall) = (m.auc, m.threshold, m.precision, m.recall);
    let test_roc = &m.test_roc;
    let model = out.join("model.safetensors");
    c.save(&model)?;
    write_metrics(&out.join("metrics.csv"), &outcome.metrics)?;
    let mut csv = String::from("threshold,fpr,tpr\n");
    for p in test_roc {
        writeln!(csv, "{},{},{}", p.threshold, p.fpr, p.tpr)?;
    }
    write_atomic(&out.join("roc.csv"), csv.as_bytes())?;
    let run_cfg = RunConfig {
        kind: "fnet",
        env,
        hyperparameters: cfg,
        fnet: Some(FnetRun {
            features: outcome.features.name(),
            balance: improve.balance,
            hindsight: improve.hindsight,
            threshold: match rule {
                fnet::ThresholdRule::Youden => "youden".into(),
                fnet::ThresholdRule::MinPrecision(p) => format!("min-precision={p}"),
            },
        }),
    };
    write_atomic(
        &out.join("config.toml"),
        toml::to_string(&run_cfg)?.as_bytes(),
    )?;
    let at = test_roc
        .iter()
        .rev()
        .find(|p| p.threshold >= threshold)
        .map(|p| (p.fpr, p.tpr))
        .unwrap_or((0.0, 0.0));
    let chart = Chart {
        title: format!(
            "F-network ROC against exact labels: AUC {auc:.3}, threshold {threshold:.3}"
        ),
        x_label: "false-positive rate".into(),
        y_label: "true-positive rate".into(),
        series: vec![
            Series::line(
                "F-network (test states)",
                test_roc.iter().map(|p| (p.fpr, p.tpr)).collect(),
                0,
                true,
            ),
            Series::line("chance", vec![(0.0, 0.0), (1.0, 1.0)], 1, false),
        ],
        marks: vec![(at.0, format!("threshold {threshold:.3}"))],
        log_x: false,
    };
    write_chart(&out.join("roc"), &chart)?;
    println!(
        "trained fnet on {} for {} episodes (seed {}) in {:.1} s, {} frames",
        args.env, cfg.episodes, args.seed, outcome.wall_s, outcome.frames
    );
    println!(
        "against exact labels on {} held-out states ({} fail states): AUC {auc:.4}, threshold {threshold:.4} (chosen on {} validation states), precision {precision:.4}, recall {recall:.4}",
        m.test_states, m.test_positives, m.validation_states
    );
    if m.undecided > 0 {
        println!(
            "{} collected states left out: their exhaustive label needs more than {} joint racket positions a step",
            m.undecided,
            fnet::EXHAUSTIVE_CAP
        );
    }
    println!(
        "wrote {}/{{model.safetensors,metrics.csv,roc.csv,roc.svg,roc.png,config.toml}}",
        out.display()
    );
    if args.json {
        let j = FnetJson {
            auc,
            precision,
            recall,
            threshold,
            states: m.test_states,
        };
        println!("{}", serde_json::to_string(&j)?);
    }
    Ok(())
}

pub fn run(args: TrainArgs) -> anyhow::Result<()> {
    let env = load_env(&args.env)?;
    let cfg = hyperparameters(&args)?;
    let kind = match args.kind {
        NetKind::Dvn => "dvn",
        NetKind::Dqn => "dqn",
        NetKind::Fnet => "fnet",
    };
    if args.model.is_some() && args.kind != NetKind::Fnet {
        return Err(bad(
            "--model applies to train fnet only (the DVN of its 20% greedy actions)",
        ));
    }
    if args.search.is_some() && args.kind != NetKind::Dvn {
        return Err(bad("--search applies to train dvn only"));
    }
    if let Some(p) = args.min_precision.filter(|p| !(0.0..=1.0).contains(p)) {
        return Err(bad(format!("--min-precision {p}: must be in [0, 1]")));
    }
    let search = match &args.search {
        Some(s) => pong_agents::AgentSpec::parse(s).map_err(|e| bad(format!("--search: {e}")))?,
        None => pong_agents::AgentSpec::parse("greedy").expect("valid"),
    };
    let mut actor =
        dvn::search_actor(&search, &env, &cfg).map_err(|e| bad(format!("--search: {e}")))?;
    let env_name = Path::new(&args.env)
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let out: PathBuf = args
        .out
        .clone()
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(format!("runs/{kind}-{env_name}-s{}", args.seed)));
    std::fs::create_dir_all(&out).map_err(|e| bad(format!("--out {}: {e}", out.display())))?;
    if args.kind == NetKind::Fnet {
        return run_fnet(&args, &env, &cfg, &out);
    }

    let bar = progress(cfg.episodes, args.json, kind);
    let mut recent = std::collections::VecDeque::new();
    let mut on_episode = |m: &EpisodeMetrics| {
        recent.push_back(m.hits as f64);
        if recent.len() > 50 {
            recent.pop_front();
        }
        bar.set_message(format!(
            "{kind} {:.1} hits",
            recent.iter().sum::<f64>() / recent.len() as f64
        ));
        bar.inc(1);
    };
    let outcome: TrainOutcome = match args.kind {
        NetKind::Dvn => dvn::train(&env, &cfg, actor.as_mut(), &mut on_episode),
        _ => dqn::train(&env, &cfg, &mut on_episode),
    };
    bar.finish_and_clear();

    let game = Game::new(EnvConfig {
        hit_cap: cfg.hit_cap,
        ..env.clone()
    })?;
    let model = out.join("model.safetensors");
    save(
        &model,
        kind,
        &outcome.best,
        &game,
        &cfg,
        "best",
        outcome.best_episode,
    )?;
    save(
        &out.join("last.safetensors"),
        kind,
        &outcome.last,
        &game,
        &cfg,
        "last",
        cfg.episodes,
    )?;
    write_metrics(&out.join("metrics.csv"), &outcome.metrics)?;
    let mut evals = String::from("episode,mean_hits\n");
    for e in &outcome.evals {
        writeln!(evals, "{},{}", e.episode, e.mean_hits)?;
    }
    write_atomic(&out.join("evals.csv"), evals.as_bytes())?;
    let run_cfg = RunConfig {
        kind,
        env: &env,
        hyperparameters: &cfg,
        fnet: None,
    };
    write_atomic(
        &out.join("config.toml"),
        toml::to_string(&run_cfg)?.as_bytes(),
    )?;
    let floor = cfg.schedule().floor_episode(cfg.episodes);
    let title = format!(
        "{} on {env_name}: seed {}, {:.0} s",
        kind.to_uppercase(),
        args.seed,
        outcome.wall_s
    );
    write_chart(
        &out.join("curve"),
        &training_chart(&title, &outcome.metrics, Some(floor)),
    )?;

    let tail = &outcome.metrics[outcome.metrics.len().saturating_sub(50)..];
    let last50 = tail.iter().map(|m| m.hits as f64).sum::<f64>() / tail.len().max(1) as f64;
    let j = TrainJson {
        episodes: cfg.episodes,
        wall_s: outcome.wall_s,
        mean_hits_last50: last50,
        model: model.display().to_string(),
        best_episode: outcome.best_episode,
        best_eval_hits: outcome.best_hits,
        frames: outcome.frames,
        frames_per_s: outcome.frames as f64 / outcome.wall_s.max(1e-9),
    };
    println!(
        "trained {kind} on {} for {} episodes (seed {}) in {:.1} s",
        args.env, cfg.episodes, args.seed, outcome.wall_s
    );
    if args.kind == NetKind::Dvn {
        println!(
            "acting        {search}, {:.1} simulated frames per decision",
            outcome.sim_frames as f64 / outcome.frames.max(1) as f64
        );
    }
    println!(
        "frames        {} ({:.0} per second, {} gradient steps)",
        outcome.frames, j.frames_per_s, outcome.grad_steps
    );
    println!("hits, last 50 episodes   {last50:.2}");
    println!(
        "best greedy evaluation   {:.2} hits (cap {}, {} episodes) after episode {}",
        outcome.best_hits, cfg.eval_hit_cap, cfg.eval_episodes, outcome.best_episode
    );
    println!("wrote {}/{{model,last}}.safetensors, metrics.csv, evals.csv, curve.svg, curve.png, config.toml", out.display());
    if args.json {
        println!("{}", serde_json::to_string(&j)?);
    }
    Ok(())
}

#[derive(Serialize)]
struct TabularJson {
    q: Vec<[f64; 2]>,
    v: Vec<f64>,
}

pub fn tabular(args: JsonArg) -> anyhow::Result<()> {
    let q = tab::q_learning();
    let v = tab::v_learning();
    println!("the thesis's node problem (γ = α = 1), converged");
    print!("{:<8}", "s");
    (1..=9).for_each(|s| print!("{s:>6}"));
    println!();
    for (name, row) in [
        ("Q(s,0)", q.iter().map(|r| r[0]).collect::<Vec<_>>()),
        ("Q(s,1)", q.iter().map(|r| r[1]).collect()),
        ("V(s)", v.to_vec()),
    ] {
        print!("{name:<8}");
        row.iter().for_each(|x| print!("{x:>6}"));
        println!();
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string(&TabularJson {
                q: q.to_vec(),
                v: v.to_vec()
            })?
        );
    }
    Ok(())
}
