//! The tiny-MLP core: dense layers, losses, Adam, checkpoints.
//!
//! Hand-written on purpose. Measured on this project's machine for an MLP 5→64(ReLU)→1, f32,
//! one core (the learning issue's figures): a plain hand-written Rust MLP does a single-state
//! forward in ~47 ns and a batch-500 training step (forward + backward + Adam, MSE) in ~63 µs;
//! PyTorch 2.15 CPU takes 57 µs and 1042 µs, candle 3.8 µs and 1121 µs, burn-ndarray 29.6 µs
//! and 703 µs, for the same numbers. For nets this small the frameworks' per-op dispatch
//! dominates, so the core is ours: small, exact, allocation-free after construction, and
//! checked against finite differences and an independent reference (see the tests).
//! `cargo bench -p pong-agents` and `pongsearch bench` give this build's figures.

pub mod adam;
pub mod checkpoint;
pub mod loss;
pub mod mlp;
pub mod pair;
pub mod split;

pub use adam::{Adam, AdamConfig};
pub use checkpoint::{Checkpoint, CheckpointError};
pub use mlp::{Mlp, MlpShape, Output, Workspace};
pub use split::SplitWorkspace;
