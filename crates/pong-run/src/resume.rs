//! Training that survives being stopped: every `checkpoint_every` episodes, and when a stop is
//! requested, the trainer's whole state goes to `DIR/train-state.safetensors` (atomically: a
//! temporary file, fsync, rename, fsync of the directory). A run started again in that
//! directory with the same settings continues from it into exactly the run that was not
//! stopped; one with other settings is refused (the command line) or starts afresh
//! (`reproduce`, whose directories are its own). Nothing already on disk is overwritten by a
//! run that cannot be resumed.

use crate::files::write_atomic;
use crate::interrupt;
use crate::{Error, RunLock};
use pong_agents::learn::{StateError, TrainState, Trainer};
use pong_agents::TrainError;
use serde::Serialize;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// The training checkpoint's file name in a run directory.
pub const CHECKPOINT: &str = "train-state.safetensors";

/// Episodes between checkpoints when nothing else is asked for.
pub const DEFAULT_CHECKPOINT_EVERY: u64 = 20;

/// What to do with a checkpoint of other settings in the run directory.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mismatch {
    /// Refuse to run (nothing on disk is touched).
    Refuse,
    /// Start afresh, replacing it.
    Restart,
}

/// How a run checkpoints and resumes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Options {
    /// Episodes between checkpoints (and one after the last).
    pub checkpoint_every: u64,
    /// A checkpoint of other settings.
    pub on_mismatch: Mismatch,
    /// Fail unless there is a checkpoint to resume from (`--resume`).
    pub require_checkpoint: bool,
    /// Ignore any checkpoint and start afresh.
    pub fresh: bool,
    /// A label that counts as one of the run's settings (`reproduce`: the experiment's config
    /// hash, so that a changed experiment never resumes an old run).
    pub tag: Option<String>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            checkpoint_every: DEFAULT_CHECKPOINT_EVERY,
            on_mismatch: Mismatch::Refuse,
            require_checkpoint: false,
            fresh: false,
            tag: None,
        }
    }
}

impl Options {
    /// `settings` with the tag in them.
    pub(crate) fn tagged(&self, mut settings: Value) -> Value {
        if let (Some(tag), Value::Object(m)) = (&self.tag, &mut settings) {
            m.insert("tag".into(), tag.clone().into());
        }
        settings
    }
}

/// One line of progress, after each episode (`train --progress jsonl`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Progress {
    /// Episodes trained so far.
    pub episode: u64,
    /// Env frames played so far.
    pub env_frames: u64,
    /// Hits in this episode.
    pub hits: u64,
    /// Mean hits of the greedy evaluation after this episode, when there was one.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub eval_mean_hits: Option<f64>,
    /// The checkpoint written after this episode, when one was.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub checkpoint: Option<String>,
}

/// What a checkpoint says it is a run of.
#[derive(Clone, Debug, PartialEq)]
pub struct Saved {
    /// `dvn`, `dqn` or `fnet`.
    pub kind: String,
    /// Its settings: env, config and what else the trainer was built from.
    pub settings: Value,
    /// Episodes trained.
    pub episode: u64,
}

/// The settings a checkpoint records, as they are compared.
pub fn settings_of(st: &TrainState) -> Value {
    let keys = [
        "env",
        "source",
        "recipe",
        "pixels",
        "config",
        "search",
        "threshold",
        "tag",
    ];
    Value::Object(
        keys.iter()
            .filter_map(|k| st.meta.get(*k).map(|v| (k.to_string(), v.clone())))
            .collect(),
    )
}

/// Reads the checkpoint at `path`; the error names the file.
pub fn read_state(path: &Path) -> Result<TrainState, Error> {
    let size = std::fs::metadata(path)
        .map_err(|e| Error::io(path, e))?
        .len();
    if size > pong_agents::learn::state::MAX_STATE_BYTES {
        return Err(Error::Input(format!(
            "{}: {size} bytes, more than a training state can be",
            path.display()
        )));
    }
    let bytes = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    TrainState::from_bytes(&bytes).map_err(|e| damaged(path, e))
}

fn damaged(path: &Path, e: StateError) -> Error {
    Error::Input(format!(
        "{}: not a usable training state: {e} (move it away to start afresh)",
        path.display()
    ))
}

/// The run in `dir`, if a checkpoint is there.
pub fn saved(dir: &Path) -> Result<Option<Saved>, Error> {
    let path = dir.join(CHECKPOINT);
    if !path.exists() {
        return Ok(None);
    }
    let st = read_state(&path)?;
    let kind: String = st.get("kind").map_err(|e| damaged(&path, e))?;
    let episode: u64 = st.get("episode").map_err(|e| damaged(&path, e))?;
    Ok(Some(Saved {
        kind,
        settings: settings_of(&st),
        episode,
    }))
}

/// The top-level settings that differ between `a` and `b`, as `key: a vs b` (nested values
/// by their first differing field).
fn differences(a: &Value, b: &Value, prefix: &str) -> Vec<String> {
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            let mut keys: Vec<&String> = x.keys().chain(y.keys()).collect();
            keys.sort();
            keys.dedup();
            keys.into_iter()
                .flat_map(|k| {
                    let (va, vb) = (
                        x.get(k).unwrap_or(&Value::Null),
                        y.get(k).unwrap_or(&Value::Null),
                    );
                    differences(va, vb, &format!("{prefix}{k}."))
                })
                .collect()
        }
        _ if a == b => Vec::new(),
        _ => vec![format!(
            "{} {a} there, {b} here",
            prefix.trim_end_matches('.')
        )],
    }
}

/// The state to resume from in `dir` for a `kind` run with `settings`: `None` to start
/// afresh. Refuses (per `opts`) a checkpoint of another kind or other settings, and a damaged
/// one, naming the file.
pub fn open(
    dir: &Path,
    kind: &str,
    settings: &Value,
    opts: &Options,
) -> Result<Option<TrainState>, Error> {
    let path = dir.join(CHECKPOINT);
    if opts.fresh {
        return Ok(None);
    }
    if !path.exists() {
        if opts.require_checkpoint {
            return Err(Error::Input(format!(
                "{}: no training state to resume from",
                path.display()
            )));
        }
        return Ok(None);
    }
    let st = match read_state(&path) {
        Ok(st) => st,
        Err(_) if opts.on_mismatch == Mismatch::Restart => return Ok(None),
        Err(e) => return Err(e),
    };
    let saved_kind: String = st.get("kind").map_err(|e| damaged(&path, e))?;
    let diffs = if saved_kind != kind {
        vec![format!("a `{saved_kind}` run, not `{kind}`")]
    } else {
        differences(&settings_of(&st), settings, "")
    };
    if diffs.is_empty() {
        return Ok(Some(st));
    }
    match opts.on_mismatch {
        Mismatch::Restart => Ok(None),
        Mismatch::Refuse => Err(Error::Input(format!(
            "{}: holds a run with other settings ({}): resume it with the same settings, or choose another --out",
            path.display(),
            diffs.join("; ")
        ))),
    }
}

/// Checks before any work that `dir` can take the run's files: it can be created and written,
/// and its file system has room for about `bytes` (a checkpoint and its temporary copy).
pub fn preflight(dir: &Path, bytes: u64) -> Result<(), Error> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let probe = dir.join(format!(".pongsearch-probe-{}", std::process::id()));
    std::fs::write(&probe, b"probe").map_err(|e| Error::io(dir, e))?;
    let _ = std::fs::remove_file(&probe);
    if let Some(free) = free_bytes(dir) {
        let need = 2 * bytes + (1 << 20);
        if free < need {
            return Err(Error::Input(format!(
                "{}: {:.1} MB free, this run's checkpoints need about {:.1} MB",
                dir.display(),
                free as f64 / 1e6,
                need as f64 / 1e6
            )));
        }
    }
    Ok(())
}

/// [`preflight`], then the run directory's lock ([`RunLock::run_dir`]): the run that holds it
/// is the only writer of `dir` until it drops it (a second process is refused with who holds
/// it).
pub fn claim(dir: &Path, bytes: u64) -> Result<RunLock, Error> {
    preflight(dir, bytes)?;
    RunLock::run_dir(dir)
}

/// Bytes free for an unprivileged writer on the file system of `dir` (None where unknown).
fn free_bytes(dir: &Path) -> Option<u64> {
    #[cfg(unix)]
    {
        use std::os::unix::ffi::OsStrExt;
        let c = std::ffi::CString::new(dir.as_os_str().as_bytes()).ok()?;
        let mut st: libc::statvfs = zeroed_statvfs();
        // SAFETY: `c` is a valid NUL-terminated path and `st` a valid out-pointer for the call.
        let rc = unsafe { libc::statvfs(c.as_ptr(), &mut st) };
        // The fields' integer types differ between platforms.
        #[allow(clippy::unnecessary_cast)]
        let free = st.f_bavail as u64 * st.f_frsize as u64;
        (rc == 0).then_some(free)
    }
    #[cfg(not(unix))]
    {
        let _ = dir;
        None
    }
}

#[cfg(unix)]
fn zeroed_statvfs() -> libc::statvfs {
    // SAFETY: `statvfs` is a plain C struct of integers, for which all zeroes is a valid value.
    unsafe { std::mem::zeroed() }
}

/// Why a checkpoint in `dir` cannot be resumed, naming it.
pub(crate) fn state_error(dir: &Path, e: TrainError) -> Error {
    match e {
        TrainError::State(s) => Error::Input(format!(
            "{}: not a usable training state: {s}",
            dir.join(CHECKPOINT).display()
        )),
        other => Error::Train(other),
    }
}

/// The trainer of the run in `dir`: restored from its checkpoint there when it holds a run of
/// these `settings` ([`open`]), else `fresh`, either with `inputs`.
pub(crate) fn start<'i, T: Trainer>(
    dir: &Path,
    settings: &Value,
    opts: &Options,
    inputs: T::Inputs<'i>,
    fresh: impl FnOnce(T::Inputs<'i>) -> Result<T, TrainError>,
) -> Result<T, Error> {
    match open(dir, T::KIND.as_str(), settings, opts)? {
        Some(st) => T::restore(&st, inputs).map_err(|e| state_error(dir, e)),
        None => Ok(fresh(inputs)?),
    }
}

/// What the driver saves beside a trainer's own state: the settings it does not hold
/// (`search`, `threshold`), as `(key, value)`.
pub(crate) type Beside<'a> = &'a [(&'a str, String)];

/// Writes the checkpoint (and the metrics so far) into `dir`; returns its path.
fn checkpoint<T: Trainer>(
    trainer: &T,
    beside: Beside<'_>,
    dir: &Path,
    tag: Option<&str>,
) -> Result<PathBuf, Error> {
    let path = dir.join(CHECKPOINT);
    let bad = |e: StateError| Error::Input(format!("{}: {e}", path.display()));
    let mut st = trainer.save().map_err(bad)?;
    for (key, value) in beside {
        st.put(key, value).map_err(bad)?;
    }
    if let Some(tag) = tag {
        st.put("tag", tag).map_err(bad)?;
    }
    let bytes = st.to_bytes().map_err(bad)?;
    write_atomic(&path, &bytes)?;
    crate::files::write_text(
        &dir.join("metrics.csv"),
        &crate::metrics::metrics_csv(trainer.metrics()),
    )?;
    Ok(path)
}

/// Trains `trainer` to the end of its run, `after_step` after each step, checkpointing into
/// `dir` (its state and `beside`) every `opts.checkpoint_every` episodes, after the last, and
/// when a stop is requested (then it returns [`Error::Interrupted`]).
pub(crate) fn drive<T: Trainer>(
    trainer: &mut T,
    beside: Beside<'_>,
    dir: &Path,
    opts: &Options,
    after_step: &mut dyn FnMut(&mut T),
    on_progress: &mut dyn FnMut(&Progress),
) -> Result<(), Error> {
    let every = opts.checkpoint_every.max(1);
    while !trainer.is_done() {
        let m = trainer.step();
        after_step(trainer);
        let episode = trainer.progress().episodes;
        let stop = interrupt::requested();
        let done = trainer.is_done();
        let due = m.is_some() && episode.is_multiple_of(every);
        let written = if due || done || stop.is_some() {
            Some(checkpoint(trainer, beside, dir, opts.tag.as_deref())?)
        } else {
            None
        };
        if let Some(m) = m {
            on_progress(&Progress {
                episode,
                env_frames: trainer.progress().frames,
                hits: m.hits,
                eval_mean_hits: trainer
                    .evals()
                    .last()
                    .filter(|e| e.episode == episode)
                    .map(|e| e.mean_hits),
                checkpoint: written.map(|p| p.display().to_string()),
            });
        }
        if let (Some(signal), false) = (stop, done) {
            return Err(Error::Interrupted {
                signal,
                at: trainer.progress().to_string(),
                dir: dir.display().to_string(),
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn differences_name_the_fields() {
        let a = serde_json::json!({"config": {"seed": 3, "lr": 0.1}, "env": {"width": 380}});
        let b = serde_json::json!({"config": {"seed": 4, "lr": 0.1}, "env": {"width": 380}});
        assert_eq!(differences(&a, &b, ""), vec!["config.seed 3 there, 4 here"]);
        assert!(differences(&a, &a, "").is_empty());
    }

    #[test]
    fn preflight_refuses_an_unwritable_place() {
        let e = preflight(Path::new("/proc/pongsearch-cannot-be-here"), 1)
            .unwrap_err()
            .to_string();
        assert!(e.contains("/proc/pongsearch-cannot-be-here"), "{e}");
        let dir = std::env::temp_dir().join(format!("pong-preflight-{}", std::process::id()));
        preflight(&dir, 1).unwrap();
        assert!(preflight(&dir, u64::MAX / 4).is_err());
        let _ = std::fs::remove_dir_all(&dir);
    }
}
