//! pongsearch runs on disk, shared by the command line and the Python package: training run
//! directories ([`train`]) that survive being stopped ([`resume`], [`interrupt`]), the
//! checkpoints named by `--model` / `--fnet` ([`Models`]), the revision and machine a run ran
//! at ([`revision`], [`machine`]), one writer per run directory ([`RunLock`]), charts
//! as SVG and PNG ([`plot`]), GIFs of play ([`gif`]), and files written atomically
//! ([`files`]).
#![deny(missing_docs)]
// Runs read files users give: no unwrap or expect on them.
#![deny(clippy::unwrap_used, clippy::expect_used)]

mod error;
pub mod files;
pub mod general;
pub mod gif;
pub mod interrupt;
mod lock;
mod machine;
mod metrics;
mod models;
pub mod observe;
pub mod pixels;
pub mod plot;
pub mod resume;
mod revision;
pub mod train;

pub use error::Error;
pub use lock::{RunLock, RUN_LOCK};
pub use machine::{command_line, machine, shell_quote, Machine};
pub use models::Models;
pub use revision::{git, revision};
