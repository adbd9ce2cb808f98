//! pongsearch runs on disk, shared by the command line and the Python package: training run
//! directories ([`train`]), the checkpoints named by `--model` / `--fnet` ([`Models`]), charts
//! as SVG and PNG ([`plot`]), GIFs of play ([`gif`]), and files written atomically
//! ([`files`]).
#![deny(missing_docs)]

mod error;
pub mod files;
pub mod gif;
mod models;
pub mod plot;
pub mod train;

pub use error::Error;
pub use models::Models;
