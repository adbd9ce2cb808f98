//! A run of the general recipe on pixels in a directory (`train dvn --obs pixels[:…]`),
//! resumable like the others. It writes:
//! - `model.safetensors`: the CNN of the best greedy validation (seeds `2^40 + j`), and
//!   `last.safetensors`: the final one, both CNN files (`pongsearch-cnn/1`, PyTorch's
//!   `Sequential` names) whose metadata says what the net sees (`pixels`), the discount it was
//!   trained with (`gamma_unit` or `gamma_frame`), the env, the recipe and the frames;
//! - `metrics.csv`, `evals.csv`, `curve.svg` / `curve.png`, `config.toml`, as a general run.

use crate::general::{best_frames, write_run_files};
use crate::resume::{self, Options, Progress};
use crate::train::TrainedRun;
use crate::Error;
use pong_agents::learn::general::GeneralConfig;
use pong_agents::learn::pixels::{PixelTrainer, RECIPE};
use pong_agents::learn::Trainer;
use pong_agents::nn::Cnn;
use pong_agents::value::save_cnn;
use pong_env::pixels::PixelConfig;
use pong_env::EnvConfig;
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::Path;

/// `config.toml` of a pixel run.
#[derive(Serialize)]
struct RunConfig<'a> {
    kind: &'static str,
    recipe: &'static str,
    revision: String,
    pixels: String,
    env: &'a EnvConfig,
    hyperparameters: &'a GeneralConfig,
}

/// The metadata of a CNN file of this run: what the net sees and was trained with.
fn meta(
    env: &EnvConfig,
    cfg: &GeneralConfig,
    pixels: PixelConfig,
    which: &str,
    frames: u64,
) -> Result<BTreeMap<String, String>, Error> {
    let mut m = BTreeMap::new();
    m.insert("kind".into(), "dvn".into());
    m.insert("recipe".into(), RECIPE.into());
    m.insert("pixels".into(), pixels.to_string());
    m.insert("env".into(), json(env)?);
    m.insert("config".into(), json(cfg)?);
    match cfg.gamma_frame {
        Some(g) => m.insert("gamma_frame".into(), g.to_string()),
        None => m.insert("gamma_unit".into(), cfg.gamma_unit.to_string()),
    };
    m.insert("which".into(), which.into());
    m.insert("frames".into(), frames.to_string());
    Ok(m)
}

/// `v` as JSON text.
fn json<T: Serialize>(v: &T) -> Result<String, Error> {
    serde_json::to_string(v).map_err(|e| Error::Input(e.to_string()))
}

/// Trains a value CNN on `pixels` of `env` with the general recipe and writes the run into
/// `dir`, checkpointing and resuming per `opts`; `on_progress` sees every finished episode.
pub fn train(
    name: &str,
    env: &EnvConfig,
    cfg: &GeneralConfig,
    pixels: PixelConfig,
    dir: &Path,
    opts: &Options,
    on_progress: &mut dyn FnMut(&Progress),
) -> Result<TrainedRun<Cnn>, Error> {
    cfg.validate().map_err(pong_agents::TrainError::from)?;
    let settings = opts.tagged(serde_json::json!({
        "env": env,
        "config": cfg,
        "recipe": RECIPE,
        "pixels": pixels.to_string(),
    }));
    let state_bytes = (pong_agents::learn::state::STATE_WIDTH * 8) as u64;
    let _lock = resume::claim(dir, cfg.replay as u64 * state_bytes + (1 << 22))?;
    let mut trainer = resume::start(dir, &settings, opts, (), |()| {
        PixelTrainer::new(env.clone(), cfg, pixels)
    })?;
    resume::drive(&mut trainer, &[], dir, opts, &mut |_| {}, on_progress)?;
    let outcome = trainer.finish();
    let model = dir.join("model.safetensors");
    let best = meta(env, cfg, pixels, "best", best_frames(&outcome))?;
    save_cnn(&outcome.best, &best, &model)?;
    let last = meta(env, cfg, pixels, "last", outcome.frames)?;
    save_cnn(&outcome.last, &last, &dir.join("last.safetensors"))?;
    let run_cfg = RunConfig {
        kind: "dvn",
        recipe: RECIPE,
        revision: crate::revision(),
        pixels: pixels.to_string(),
        env,
        hyperparameters: cfg,
    };
    let title = format!(
        "DVN on pixels ({pixels}), general recipe, on {name}: seed {}, {} frames, {:.0} s",
        cfg.seed, outcome.frames, outcome.wall_s
    );
    write_run_files(dir, &outcome, &run_cfg, &title)?;
    Ok(TrainedRun { outcome, model })
}
