//! What a unit leaves under its units directory besides its experiment's files: its lock
//! (`units/<unit>.lock`), held while it runs, and for a training unit the marker
//! (`units/<id>:train.json`) that says for which config it trained. The runner and the unit
//! drivers both read and write them.

use pong_run::files::write_text;
use pong_run::RunLock;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// A unit that cannot run as asked: no such unit, its needs not done, or another process runs
/// it (bad input to a driver, not a failure of the run).
#[derive(Debug)]
pub struct Refused(pub String);

impl std::fmt::Display for Refused {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Refused {}

pub(crate) fn refused(text: String) -> anyhow::Error {
    anyhow::Error::new(Refused(text))
}

/// The suffix of a timed experiment's training unit.
pub(crate) const TRAIN: &str = ":train";

/// The lock file of `unit` under `root`.
fn lock_path(root: &Path, unit: &str) -> PathBuf {
    root.join("units").join(format!("{unit}.lock"))
}

/// Takes the lock of `unit` under `root`, or says which process runs it.
pub(crate) fn claim(root: &Path, unit: &str) -> anyhow::Result<RunLock> {
    RunLock::acquire(
        &lock_path(root, unit),
        &format!("unit {unit} of {}", root.display()),
    )
    .map_err(|e| match e {
        pong_run::Error::Input(text) => refused(text),
        other => other.into(),
    })
}

/// The marker a finished training unit leaves: the config it trained for and how long it took.
#[derive(Debug, Serialize, Deserialize)]
struct Trained {
    config_hash: String,
    wall_s: f64,
    revision: String,
}

fn marker_path(root: &Path, id: &str) -> PathBuf {
    root.join("units").join(format!("{id}{TRAIN}.json"))
}

/// The wall-clock seconds of `id`'s finished training for the config hashed `hash`, if it is
/// done under `root`.
pub(crate) fn trained(root: &Path, id: &str, hash: &str) -> Option<f64> {
    let text = std::fs::read_to_string(marker_path(root, id)).ok()?;
    let t: Trained = serde_json::from_str(&text).ok()?;
    (t.config_hash == hash).then_some(t.wall_s)
}

/// Leaves the marker of `id`'s finished training for the config hashed `hash`.
pub(crate) fn mark_trained(
    root: &Path,
    id: &str,
    hash: String,
    wall_s: f64,
    revision: &str,
) -> anyhow::Result<()> {
    let marker = Trained {
        config_hash: hash,
        wall_s,
        revision: revision.to_string(),
    };
    write_text(
        &marker_path(root, id),
        &serde_json::to_string_pretty(&marker)?,
    )?;
    Ok(())
}
