//! One writer per run directory: a process that writes a run (a `train` directory, a unit of
//! `reproduce`) first takes an exclusive lock on a lock file, and a second process given the
//! same run is refused instead of writing beside it.
//!
//! The lock is the operating system's advisory file lock (`flock` on Unix), held by the open
//! file: it goes when the process ends, however it ends (a SIGKILL included), so no stale lock
//! ever has to be cleared by hand. The lock file itself stays; it holds the pid of the last
//! holder, for the refusal's message only. Within one process the lock is re-entrant (the
//! command line holds a run's lock while the run it calls takes it again), so it keeps other
//! processes out, not other threads.

use crate::Error;
use std::collections::HashMap;
use std::fs::{File, OpenOptions, TryLockError};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// A lock file this process holds: the open file that holds the lock, and how many guards of
/// it are alive. The file closes (and the lock goes) with the last guard, whichever it is.
#[derive(Debug)]
struct Held {
    guards: usize,
    _file: File,
}

/// The lock files this process holds, by canonical path.
static HELD: Mutex<Option<HashMap<PathBuf, Held>>> = Mutex::new(None);

fn held<T>(f: impl FnOnce(&mut HashMap<PathBuf, Held>) -> T) -> T {
    let mut guard = HELD.lock().unwrap_or_else(|p| p.into_inner());
    f(guard.get_or_insert_with(HashMap::new))
}

/// The lock file of a training run directory.
pub const RUN_LOCK: &str = ".lock";

/// A held lock; dropping it (or ending the process) releases it.
#[derive(Debug)]
pub struct RunLock {
    path: PathBuf,
}

impl Drop for RunLock {
    fn drop(&mut self) {
        // The entry leaves the registry (its file closing) under the registry's mutex, so no
        // guard of this process is ever handed out for a lock already let go.
        held(|m| {
            if let Some(h) = m.get_mut(&self.path) {
                h.guards -= 1;
                if h.guards == 0 {
                    m.remove(&self.path);
                }
            }
        });
    }
}

impl RunLock {
    /// Takes the lock on the lock file `path` (creating it and its directory), or says who
    /// holds it: `what` names what the lock guards, for the message.
    pub fn acquire(path: &Path, what: &str) -> Result<RunLock, Error> {
        let dir = path.parent().unwrap_or(Path::new("."));
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        let canonical = std::fs::canonicalize(dir)
            .map_err(|e| Error::io(dir, e))?
            .join(path.file_name().unwrap_or_default());
        let mut registry = HELD.lock().unwrap_or_else(|p| p.into_inner());
        let registry = registry.get_or_insert_with(HashMap::new);
        if let Some(h) = registry.get_mut(&canonical) {
            h.guards += 1;
            return Ok(RunLock { path: canonical });
        }
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(path)
            .map_err(|e| Error::io(path, e))?;
        match file.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                let mut holder = String::new();
                let _ = file.read_to_string(&mut holder);
                let holder = holder.trim();
                let by = if holder.is_empty() {
                    "another process".to_string()
                } else {
                    format!("process {holder}")
                };
                return Err(Error::Input(format!(
                    "{what} is being written by {by} (lock {}); wait for it to finish or stop it",
                    path.display()
                )));
            }
            Err(TryLockError::Error(e)) => return Err(Error::io(path, e)),
        }
        // The pid is a courtesy for the message above; failing to write it changes nothing.
        let _ = file.set_len(0);
        let _ = file.seek(SeekFrom::Start(0));
        let _ = write!(file, "{}", std::process::id());
        let _ = file.flush();
        registry.insert(
            canonical.clone(),
            Held {
                guards: 1,
                _file: file,
            },
        );
        Ok(RunLock { path: canonical })
    }

    /// The lock of the training run directory `dir` (`DIR/.lock`).
    pub fn run_dir(dir: &Path) -> Result<RunLock, Error> {
        Self::acquire(
            &dir.join(RUN_LOCK),
            &format!("the run in {}", dir.display()),
        )
    }

    /// The lock file held.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Whether a file lock on `path` can be taken now by an open file of its own (as another
    /// process would take it).
    fn free(path: &Path) -> bool {
        let f = File::open(path).unwrap();
        let ok = f.try_lock().is_ok();
        drop(f);
        ok
    }

    #[test]
    fn the_lock_keeps_others_out_until_this_process_lets_go() {
        let dir = std::env::temp_dir().join(format!("pong-run-lock-{}", std::process::id()));
        let path = dir.join(RUN_LOCK);
        let first = RunLock::run_dir(&dir).unwrap();
        assert!(!free(&path), "held");
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            std::process::id().to_string()
        );
        // Re-entrant in this process: a second guard, and the lock stays until both are gone.
        let second = RunLock::run_dir(&dir.join("..").join(dir.file_name().unwrap())).unwrap();
        assert_eq!(second.path(), first.path());
        drop(first);
        assert!(!free(&path), "still held by the second guard");
        drop(second);
        assert!(free(&path), "let go");
        let again = RunLock::run_dir(&dir).unwrap();
        drop(again);
        let _ = std::fs::remove_dir_all(&dir);
    }
}
