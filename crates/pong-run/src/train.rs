//! Training runs in a directory, the same whoever asks (`pongsearch train`, `reproduce`,
//! Python's `train_dvn`).
//!
//! A DVN or DQN run ([`dvn`], [`dqn`]) writes into its directory:
//! - `model.safetensors`: the weights of the best periodic greedy evaluation (a faithful run's
//!   final weights vary a lot from seed to seed), metadata `which = best` and the episode;
//!   `last.safetensors`: the final weights;
//! - `metrics.csv` (one row per episode: episode, hits, steps, epsilon, mean_loss, wall_s) and
//!   `evals.csv` (episode, mean_hits of each greedy evaluation);
//! - `curve.svg`, `curve.png`: hits per episode, moving average of 50, a mark where ε reaches
//!   its floor (thesis figures 4.1/4.2);
//! - `config.toml`: the env, every hyperparameter of the run and which thesis table they start
//!   from (`hyperparameters_from`: the table of the preset the env equals, else the default).
//!
//! A fail-state run ([`fnet`]) writes `model.safetensors` (with its threshold), `metrics.csv`,
//! `roc.csv`, `roc.svg`, `roc.png` and `config.toml`.

use crate::files::write_text;
pub use crate::metrics::{evals_csv, metrics_csv};
use crate::plot::{hits_lines, moving_average, write_chart, Chart, Series};
use crate::resume::{self, Options, Progress};
use crate::Error;
use pong_agents::learn::fnet::{self, FnetOutcome, Measured, ThresholdRule};
use pong_agents::learn::{DqnConfig, DqnTrainer, EpisodeMetrics, FnetConfig};
use pong_agents::learn::{FnetTrainer, TableChoice, Trainer};
use pong_agents::TrainOutcome;
use pong_agents::ValueNet;
use pong_agents::{AgentSpec, Checkpoint, CheckpointKind, DvnConfig, DvnTrainer, Mlp};
use pong_env::{EnvConfig, Game};
use serde::de::DeserializeOwned;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// `config.toml` of a run: what was trained, on what, with which settings.
#[derive(Serialize)]
struct RunConfig<'a, H> {
    kind: &'a str,
    /// The git revision of the code that ran (see [`crate::revision`]).
    revision: String,
    /// The acting policy (DVN runs).
    #[serde(skip_serializing_if = "Option::is_none")]
    search: Option<String>,
    /// How the fail-state threshold was chosen: `youden` or `min-precision=P`.
    #[serde(skip_serializing_if = "Option::is_none")]
    threshold: Option<String>,
    /// Which thesis table the hyperparameters start from, and why (DVN and DQN runs).
    #[serde(skip_serializing_if = "Option::is_none")]
    hyperparameters_from: Option<String>,
    env: &'a EnvConfig,
    hyperparameters: &'a H,
}

/// `hyperparameters` with the fields of the TOML document `text` over them (fields it does not
/// name keep their values); the error says what is wrong.
pub fn overlay<H: Serialize + DeserializeOwned>(base: &H, text: &str) -> Result<H, String> {
    let mut table: toml::Table = toml::from_str(text).map_err(|e| one_line(e.message()))?;
    let defaults = toml::Table::try_from(base).map_err(|e| e.to_string())?;
    for (k, v) in defaults {
        table.entry(k).or_insert(v);
    }
    table
        .try_into()
        .map_err(|e: toml::de::Error| one_line(e.message()))
}

fn one_line(text: &str) -> String {
    text.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
}

/// The training curve of thesis figures 4.1/4.2: hits per episode, their moving average of 50,
/// and where ε reaches its floor.
pub fn training_chart(
    title: &str,
    metrics: &[EpisodeMetrics],
    floor_episode: Option<u64>,
) -> Chart {
    let hits: Vec<f64> = metrics.iter().map(|m| m.hits as f64).collect();
    let xs: Vec<f64> = metrics.iter().map(|m| m.episode as f64).collect();
    let ma = moving_average(&hits, 50);
    let mut marks = Vec::new();
    if let Some(k) = floor_episode {
        marks.push((k as f64, "ε reaches its floor".to_string()));
    }
    Chart {
        title: title.to_string(),
        x_label: "episode".into(),
        y_label: "hits".into(),
        series: hits_lines(&xs, &hits, &ma, "moving average (50)"),
        marks,
        log_x: false,
    }
}

/// Saves `net`, trained on `game` with `hyperparameters`, as a `kind` checkpoint that says
/// `which` weights it holds (`best`, `last`) and after how many episodes.
pub fn save_net<H: Serialize>(
    path: &Path,
    kind: CheckpointKind,
    net: &Mlp,
    game: &Game,
    hyperparameters: &H,
    which: &str,
    episode: u64,
) -> Result<(), Error> {
    let json = serde_json::to_string(hyperparameters).map_err(|e| Error::Input(e.to_string()))?;
    let mut c = Checkpoint::new(kind, net.clone(), game, json);
    c.extra.insert("which".into(), which.into());
    c.extra.insert("episode".into(), episode.to_string());
    c.save(path)?;
    Ok(())
}

fn write_config<H: Serialize>(dir: &Path, cfg: &RunConfig<'_, H>) -> Result<(), Error> {
    let text = toml::to_string(cfg).map_err(|e| Error::Input(e.to_string()))?;
    write_text(&dir.join("config.toml"), &text)
}

/// A DVN or DQN run on disk (its nets MLPs, or CNNs for a pixel run).
pub struct TrainedRun<N = pong_agents::Mlp> {
    /// What the trainer produced.
    pub outcome: TrainOutcome<N>,
    /// `model.safetensors`: the best weights.
    pub model: PathBuf,
}

/// What a DVN or DQN run was, for its files.
struct ValueRun<'a, H> {
    kind: CheckpointKind,
    env_name: &'a str,
    env: &'a EnvConfig,
    /// The game trained on (the env at the training hit cap).
    game: Game,
    cfg: &'a H,
    seed: u64,
    search: Option<String>,
    /// The first episode at the ε floor.
    floor: u64,
}

/// Writes every file of a finished DVN or DQN run into `dir`.
fn write_value_run<H: Serialize>(
    dir: &Path,
    run: ValueRun<'_, H>,
    outcome: TrainOutcome,
) -> Result<TrainedRun, Error> {
    let (kind, game, cfg) = (run.kind, &run.game, run.cfg);
    let model = dir.join("model.safetensors");
    let episodes = outcome.metrics.len() as u64;
    save_net(
        &model,
        kind,
        &outcome.best,
        game,
        cfg,
        "best",
        outcome.best_episode,
    )?;
    let last = dir.join("last.safetensors");
    save_net(&last, kind, &outcome.last, game, cfg, "last", episodes)?;
    write_text(&dir.join("metrics.csv"), &metrics_csv(&outcome.metrics))?;
    write_text(&dir.join("evals.csv"), &evals_csv(&outcome.evals, false))?;
    let run_cfg = RunConfig {
        kind: kind.as_str(),
        revision: crate::revision(),
        search: run.search,
        threshold: None,
        hyperparameters_from: Some(TableChoice::for_env(run.env).note),
        env: run.env,
        hyperparameters: cfg,
    };
    write_config(dir, &run_cfg)?;
    let title = format!(
        "{} on {}: seed {}, {:.0} s",
        kind.as_str().to_uppercase(),
        run.env_name,
        run.seed,
        outcome.wall_s
    );
    write_chart(
        &dir.join("curve"),
        &training_chart(&title, &outcome.metrics, Some(run.floor)),
    )?;
    Ok(TrainedRun { outcome, model })
}

/// Bytes a checkpoint of a run with this replay memory and net takes, roughly.
fn checkpoint_bytes(replay: usize, row_bytes: usize, params: usize, episodes: u64) -> u64 {
    (replay * row_bytes + 5 * 4 * params) as u64 + 160 * episodes
}

/// The number of parameters of a net with these widths.
fn n_params(widths: &[usize]) -> usize {
    widths.windows(2).map(|w| (w[0] + 1) * w[1]).sum()
}

/// Trains a DVN on `env` with `cfg`, acting with `search` (`greedy`, `rollout-dvn:…`,
/// `mcts-dvn:…`), and writes the run into `dir`, checkpointing and resuming per `opts`;
/// `on_progress` sees every episode as it ends.
pub fn dvn(
    env_name: &str,
    env: &EnvConfig,
    cfg: &DvnConfig,
    search: &AgentSpec,
    dir: &Path,
    opts: &Options,
    on_progress: &mut dyn FnMut(&Progress),
) -> Result<TrainedRun, Error> {
    let actor = search.actor(env, cfg)?;
    let game = capped(env, cfg.hit_cap)?;
    let settings =
        opts.tagged(serde_json::json!({"env": env, "config": cfg, "search": search.to_string()}));
    let row = (2 * game.obs_len() + 3) * 4 + if cfg.model_based { 176 } else { 0 };
    let params = n_params(&[&[game.obs_len()][..], &cfg.hidden, &[1]].concat());
    let _lock = resume::claim(dir, checkpoint_bytes(cfg.replay, row, params, cfg.episodes))?;
    let mut trainer = resume::start(dir, &settings, opts, actor, |actor| {
        DvnTrainer::new(env, cfg, actor)
    })?;
    let beside = [("search", search.to_string())];
    resume::drive(&mut trainer, &beside, dir, opts, &mut |_| {}, on_progress)?;
    let run = ValueRun {
        kind: CheckpointKind::Dvn,
        env_name,
        env,
        game,
        cfg,
        seed: cfg.seed,
        search: Some(search.to_string()),
        floor: cfg.schedule().floor_episode(cfg.episodes),
    };
    write_value_run(dir, run, trainer.finish())
}

/// Trains a DQN on `env` with `cfg` and writes the run into `dir`, checkpointing and resuming
/// per `opts`.
pub fn dqn(
    env_name: &str,
    env: &EnvConfig,
    cfg: &DqnConfig,
    dir: &Path,
    opts: &Options,
    on_progress: &mut dyn FnMut(&Progress),
) -> Result<TrainedRun, Error> {
    let game = capped(env, cfg.hit_cap)?;
    let settings = opts.tagged(serde_json::json!({"env": env, "config": cfg}));
    let row = (2 * game.obs_len() + 3) * 4;
    let params = n_params(&[&[game.obs_len()][..], &cfg.hidden, &[game.n_actions()]].concat());
    let _lock = resume::claim(dir, checkpoint_bytes(cfg.replay, row, params, cfg.episodes))?;
    let mut trainer = resume::start(dir, &settings, opts, (), |()| DqnTrainer::new(env, cfg))?;
    resume::drive(&mut trainer, &[], dir, opts, &mut |_| {}, on_progress)?;
    let run = ValueRun {
        kind: CheckpointKind::Dqn,
        env_name,
        env,
        game,
        cfg,
        seed: cfg.seed,
        search: None,
        floor: cfg.schedule().floor_episode(cfg.episodes),
    };
    write_value_run(dir, run, trainer.finish())
}

fn capped(env: &EnvConfig, hit_cap: u64) -> Result<Game, Error> {
    let game = Game::new(EnvConfig {
        hit_cap,
        ..env.clone()
    })
    .map_err(pong_agents::TrainError::from)?;
    Ok(game)
}

/// The threshold rule's name in `config.toml`.
fn rule_name(rule: ThresholdRule) -> String {
    match rule {
        ThresholdRule::Youden => "youden".into(),
        ThresholdRule::MinPrecision(p) => format!("min-precision={p}"),
    }
}

/// Held-out states of a fail-state measurement (validation, test): exact labels are cheap in
/// closed form with one racket and one ball, an exhaustive search otherwise.
pub fn held_out_states(game: &Game) -> [usize; 2] {
    if game.n_rackets() == 1 && game.n_balls() == 1 {
        [20_000, 40_000]
    } else {
        [2_000, 4_000]
    }
}

/// A trained and measured fail-state network.
pub struct TrainedFnet {
    /// What the trainer produced.
    pub outcome: FnetOutcome,
    /// Its measurement against exact labels.
    pub measured: Measured,
    /// Its checkpoint (threshold and AUC in the metadata).
    pub checkpoint: Checkpoint,
}

/// Measures a trained F against exact labels on `states` held-out states (validation, test)
/// with threshold rule `rule`, and makes its checkpoint.
fn measured(
    env: &EnvConfig,
    cfg: &FnetConfig,
    dvn: Option<&ValueNet>,
    rule: ThresholdRule,
    states: [usize; 2],
    outcome: FnetOutcome,
) -> Result<TrainedFnet, Error> {
    let game = Game::new(env.clone()).map_err(pong_agents::TrainError::from)?;
    let f = ValueNet::with_features(outcome.net.clone(), &game, outcome.features, 1);
    let measured = fnet::measure(&game, dvn, &f, states[0], states[1], rule);
    let checkpoint = fnet::checkpoint(&game, cfg, &outcome, &measured);
    Ok(TrainedFnet {
        outcome,
        measured,
        checkpoint,
    })
}

/// Trains F on `env` with `cfg` (its 20% greedy moves from `dvn`), measures it against exact
/// labels on `states` held-out states (validation, test) with threshold rule `rule`, and
/// returns it, writing nothing.
pub fn fnet_measured(
    env: &EnvConfig,
    cfg: &FnetConfig,
    dvn: Option<&ValueNet>,
    rule: ThresholdRule,
    states: [usize; 2],
    on_episode: &mut dyn FnMut(&EpisodeMetrics),
) -> Result<TrainedFnet, Error> {
    let outcome = fnet::train(env, cfg, dvn, on_episode)?;
    measured(env, cfg, dvn, rule, states, outcome)
}

/// Trains F (checkpointing and resuming per `opts`), measures it ([`fnet_measured`], on
/// [`held_out_states`]) and writes the run into `dir`.
pub fn fnet(
    env: &EnvConfig,
    cfg: &FnetConfig,
    dvn: Option<&ValueNet>,
    rule: ThresholdRule,
    dir: &Path,
    opts: &Options,
    on_progress: &mut dyn FnMut(&Progress),
) -> Result<TrainedFnet, Error> {
    let game = Game::new(env.clone()).map_err(pong_agents::TrainError::from)?;
    let settings =
        opts.tagged(serde_json::json!({"env": env, "config": cfg, "threshold": rule_name(rule)}));
    let params = n_params(&[&[cfg.features.len(&game)][..], &cfg.hidden, &[1]].concat());
    let _lock = resume::claim(dir, checkpoint_bytes(cfg.replay, 186, params, cfg.episodes))?;
    let mut trainer = resume::start(dir, &settings, opts, dvn, |dvn| {
        FnetTrainer::new(env, cfg, dvn)
    })?;
    let beside = [("threshold", rule_name(rule))];
    resume::drive(&mut trainer, &beside, dir, opts, &mut |_| {}, on_progress)?;
    let run = measured(
        env,
        cfg,
        dvn,
        rule,
        held_out_states(&game),
        trainer.finish(),
    )?;
    let m = &run.measured;
    run.checkpoint.save(&dir.join("model.safetensors"))?;
    write_text(&dir.join("metrics.csv"), &metrics_csv(&run.outcome.metrics))?;
    let mut csv = String::from("threshold,fpr,tpr\n");
    for p in &m.test_roc {
        let _ = writeln!(csv, "{},{},{}", p.threshold, p.fpr, p.tpr);
    }
    write_text(&dir.join("roc.csv"), &csv)?;
    let run_cfg = RunConfig {
        kind: "fnet",
        revision: crate::revision(),
        search: None,
        threshold: Some(rule_name(rule)),
        hyperparameters_from: None,
        env,
        hyperparameters: cfg,
    };
    write_config(dir, &run_cfg)?;
    let at = m
        .test_roc
        .iter()
        .rev()
        .find(|p| p.threshold >= m.threshold)
        .map(|p| (p.fpr, p.tpr))
        .unwrap_or((0.0, 0.0));
    let chart = Chart {
        title: format!(
            "F-network ROC against exact labels: AUC {:.3}, threshold {:.3}",
            m.auc, m.threshold
        ),
        x_label: "false-positive rate".into(),
        y_label: "true-positive rate".into(),
        series: vec![
            Series::line(
                "F-network (test states)",
                m.test_roc.iter().map(|p| (p.fpr, p.tpr)).collect(),
                0,
                true,
            ),
            Series::line("chance", vec![(0.0, 0.0), (1.0, 1.0)], 1, false),
        ],
        marks: vec![(at.0, format!("threshold {:.3}", m.threshold))],
        log_x: false,
    };
    write_chart(&dir.join("roc"), &chart)?;
    Ok(run)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn overlay_keeps_unnamed_fields_and_names_bad_ones() {
        let base = DvnConfig::small();
        let cfg = overlay(&base, "batch = 32\nlr = 0.01\n").unwrap();
        assert_eq!((cfg.batch, cfg.lr, cfg.episodes), (32, 0.01, base.episodes));
        let e = overlay(&base, "bach = 32\n").unwrap_err();
        assert!(e.contains("bach") && !e.contains('\n'), "{e}");
        let e = overlay(&base, "batch = 'many'\n").unwrap_err();
        assert!(!e.contains('\n'), "{e}");
    }
}
