//! Ctrl-C (SIGINT) and SIGTERM as requests: a long run sees them between two episodes, writes
//! its checkpoint and stops with a message saying how to resume. A second signal of the same
//! kind ends the process at once.

/// Carried by the errors a stop request becomes, so defined with them.
pub use crate::error::Signal;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};

/// The signal received (0: none).
fn received() -> &'static Arc<AtomicUsize> {
    static RECEIVED: OnceLock<Arc<AtomicUsize>> = OnceLock::new();
    RECEIVED.get_or_init(|| Arc::new(AtomicUsize::new(0)))
}

/// Turns SIGINT and SIGTERM into requests (see [`requested`]); call once, early.
pub fn install() -> std::io::Result<()> {
    #[cfg(unix)]
    {
        use signal_hook::consts::{SIGINT, SIGTERM};
        use std::sync::atomic::AtomicBool;
        for sig in [SIGINT, SIGTERM] {
            let seen = Arc::new(AtomicBool::new(false));
            // A second signal ends the process with the shell's code for it, 128 + signal.
            signal_hook::flag::register_conditional_shutdown(sig, 128 + sig, seen.clone())?;
            signal_hook::flag::register(sig, seen)?;
            signal_hook::flag::register_usize(sig, received().clone(), sig as usize)?;
        }
    }
    Ok(())
}

/// The signal that asked the program to stop, if one did.
pub fn requested() -> Option<Signal> {
    match received().load(Ordering::SeqCst) {
        0 => None,
        n => Some(Signal(n as i32)),
    }
}

/// [`crate::Error::Stopped`] if a stop was requested: for work between two steps.
pub fn check() -> Result<(), crate::Error> {
    match requested() {
        Some(signal) => Err(crate::Error::Stopped { signal }),
        None => Ok(()),
    }
}

/// A stop request from the embedding program (the Python package, when Python saw Ctrl-C;
/// tests): as if `signal` had arrived.
pub fn request(signal: i32) {
    received().store(signal as usize, Ordering::SeqCst);
}

/// Forgets a stop request once it has been handled, so that the next run goes on (for an
/// embedding program that lives on after a stopped run).
pub fn clear() {
    received().store(0, Ordering::SeqCst);
}
