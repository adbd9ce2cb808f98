//! A general-recipe run in a directory (`train dvn --recipe general`), resumable like the
//! others. It writes:
//! - `model.safetensors`: the weights of the best greedy validation (validation seeds
//!   `2^40 + j`, never the evaluation seeds), `last.safetensors`: the final weights; both carry
//!   `recipe = general`, their features (`general-bBrM`, `plan-bBrM` for a family) and
//!   `gamma_unit` (or `gamma_frame`, a fixed discount per frame), so that
//!   `eval --model` uses the discount they were trained with on any game they can read;
//! - `snapshots/frames-<N>.safetensors`: the weights every validation judged, after N frames,
//!   with its score (`validation_hits`): the same net at every strength it went through;
//! - `metrics.csv` (one row per finished episode, in the order they finished), `evals.csv`
//!   (`episode, frames, mean_hits` of every validation), `curve.svg` / `curve.png`;
//! - `config.toml`: what it trained on (an env or a family), the recipe and every setting.

use crate::files::write_text;
use crate::metrics::{evals_csv, metrics_csv};
use crate::plot::{hits_lines, moving_average, write_chart, Chart};
use crate::resume::{self, Options, Progress};
use crate::train::TrainedRun;
use crate::Error;
use pong_agents::learn::general::{self, GeneralConfig, GeneralTrainer, Source};
use pong_agents::learn::{EpisodeMetrics, TrainOutcome, Trainer};
use pong_agents::{Checkpoint, CheckpointKind, Features, Mlp};
use pong_env::Game;
use serde::Serialize;
use std::path::Path;

/// `config.toml` of a general run.
#[derive(Serialize)]
struct RunConfig<'a> {
    kind: &'static str,
    recipe: &'static str,
    revision: String,
    features: String,
    source: &'a Source,
    hyperparameters: &'a GeneralConfig,
}

/// Writes the nets of `trainer`'s validations since the last call into `dir/snapshots/`,
/// before the run's state is saved (so a resumed run has every snapshot of the validations it
/// holds); keeps the first error in `failed`.
fn write_snapshots(trainer: &mut GeneralTrainer, dir: &Path, failed: &mut Option<Error>) {
    let dir = dir.join("snapshots");
    for (point, net) in trainer.take_validated() {
        let path = dir.join(format!("frames-{}.safetensors", point.frames));
        let written = checkpoint(
            &net,
            trainer.source(),
            trainer.config(),
            trainer.features(),
            "snapshot",
            point.frames,
        )
        .and_then(|mut c| {
            c.extra
                .insert("validation_hits".into(), point.mean_hits.to_string());
            std::fs::create_dir_all(&dir).map_err(|source| Error::Io {
                path: dir.display().to_string(),
                source,
            })?;
            Ok(c.save(&path)?)
        });
        if let (Err(e), None) = (written, &failed) {
            *failed = Some(e);
        }
    }
}

/// The checkpoint of a general-recipe net (in reward units) trained on `source`.
pub fn checkpoint(
    net: &Mlp,
    source: &Source,
    cfg: &GeneralConfig,
    features: Features,
    which: &str,
    frames: u64,
) -> Result<Checkpoint, Error> {
    let env = match source {
        Source::Env(c) => c.clone(),
        Source::Family(f) => f.sample(0),
    };
    let game = Game::new(env).map_err(pong_agents::TrainError::from)?;
    let json = serde_json::to_string(cfg).map_err(|e| Error::Input(e.to_string()))?;
    let mut c = Checkpoint::with_features(CheckpointKind::Dvn, net.clone(), &game, features, json);
    c.extra.insert("recipe".into(), general::RECIPE.into());
    match cfg.gamma_frame {
        Some(g) => c.extra.insert("gamma_frame".into(), g.to_string()),
        None => c
            .extra
            .insert("gamma_unit".into(), cfg.gamma_unit.to_string()),
    };
    c.extra.insert("which".into(), which.into());
    c.extra.insert("frames".into(), frames.to_string());
    if let Source::Family(f) = source {
        let family = serde_json::to_string(f).map_err(|e| Error::Input(e.to_string()))?;
        c.extra.insert("family".into(), family);
    }
    Ok(c)
}

/// Trains with the general recipe on `source` and writes the run into `dir`, checkpointing and
/// resuming per `opts`; `on_progress` sees every finished episode.
pub fn train(
    name: &str,
    source: &Source,
    cfg: &GeneralConfig,
    dir: &Path,
    opts: &Options,
    on_progress: &mut dyn FnMut(&Progress),
) -> Result<TrainedRun, Error> {
    cfg.validate().map_err(pong_agents::TrainError::from)?;
    let settings = opts.tagged(serde_json::json!({
        "source": source,
        "config": cfg,
        "recipe": general::RECIPE,
    }));
    // The replay memory holds game states (f64) and their game's index.
    let state_bytes = (pong_agents::learn::state::STATE_WIDTH * 8 + 8) as u64;
    let params: u64 = 1 << 20;
    let _lock = resume::claim(dir, cfg.replay as u64 * state_bytes + params)?;
    let mut trainer = resume::start(dir, &settings, opts, (), |()| {
        GeneralTrainer::new(source.clone(), cfg)
    })?;
    let features = trainer.features();
    let mut failed = None;
    let mut snapshots = |t: &mut GeneralTrainer| write_snapshots(t, dir, &mut failed);
    resume::drive(&mut trainer, &[], dir, opts, &mut snapshots, on_progress)?;
    if let Some(e) = failed {
        return Err(e);
    }
    let outcome = trainer.finish();
    let model = dir.join("model.safetensors");
    let best_frames = best_frames(&outcome);
    checkpoint(&outcome.best, source, cfg, features, "best", best_frames)?.save(&model)?;
    checkpoint(&outcome.last, source, cfg, features, "last", outcome.frames)?
        .save(&dir.join("last.safetensors"))?;
    let run_cfg = RunConfig {
        kind: "dvn",
        recipe: general::RECIPE,
        revision: crate::revision(),
        features: features.name(),
        source,
        hyperparameters: cfg,
    };
    let title = format!(
        "DVN, general recipe, on {name}: seed {}, {} frames, {:.0} s",
        cfg.seed, outcome.frames, outcome.wall_s
    );
    write_run_files(dir, &outcome, &run_cfg, &title)?;
    Ok(TrainedRun { outcome, model })
}

/// The frames trained when the kept (best) validation ran: the last of the best score's.
pub(crate) fn best_frames<N>(o: &TrainOutcome<N>) -> u64 {
    o.evals
        .iter()
        .rev()
        .find(|e| e.mean_hits == o.best_hits)
        .map_or(o.frames, |e| e.frames)
}

/// The files of a finished run counted in frames besides its nets: `metrics.csv`,
/// `evals.csv`, `config.toml` (`run_cfg`) and the curve titled `title`.
pub(crate) fn write_run_files<N>(
    dir: &Path,
    outcome: &TrainOutcome<N>,
    run_cfg: &impl Serialize,
    title: &str,
) -> Result<(), Error> {
    write_text(&dir.join("metrics.csv"), &metrics_csv(&outcome.metrics))?;
    write_text(&dir.join("evals.csv"), &evals_csv(&outcome.evals, true))?;
    let text = toml::to_string(run_cfg).map_err(|e| Error::Input(e.to_string()))?;
    write_text(&dir.join("config.toml"), &text)?;
    write_chart(&dir.join("curve"), &curve(title, &outcome.metrics))
}

/// Hits per episode in the order the episodes ended, with a moving average of 50.
pub(crate) fn curve(title: &str, metrics: &[EpisodeMetrics]) -> Chart {
    let xs: Vec<f64> = (1..=metrics.len()).map(|i| i as f64).collect();
    let hits: Vec<f64> = metrics.iter().map(|m| m.hits as f64).collect();
    let ma = moving_average(&hits, 50);
    Chart {
        title: title.to_string(),
        x_label: "episodes, in the order they ended".into(),
        y_label: "hits".into(),
        series: hits_lines(&xs, &hits, &ma, "moving average (50 episodes)"),
        marks: Vec::new(),
        log_x: false,
    }
}

/// The env a general run of `source` names in messages.
pub fn describe(source: &Source) -> String {
    match source {
        Source::Env(c) => format!(
            "{}×{} box, {} racket(s), {} ball(s)",
            c.width, c.height, c.rackets, c.balls
        ),
        Source::Family(f) => {
            let (b, m) = f.max_counts();
            format!("a family of games (up to {b} balls and {m} rackets)")
        }
    }
}
