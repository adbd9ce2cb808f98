//! The tiny-MLP core: dense layers, losses, Adam; and a small convolutional net for pixel
//! observations ([`Cnn`], PyTorch's `Conv2d`/`Linear` layout).
//!
//! Hand-written on purpose: for nets this small (the thesis's 5→64→1) the per-op dispatch of
//! PyTorch, candle or burn dominates, so the core is ours — small, exact, allocation-free after
//! construction, and checked against finite differences and an independent reference (see the
//! tests). docs/speed.md gives the measurements behind that choice.

mod adam;
mod cnn;
pub mod loss;
mod mlp;
mod pair;
mod split;

pub use adam::{Adam, AdamConfig};
pub use cnn::{Cnn, CnnShape, CnnShapeError, CnnWorkspace, ConvLayer};
pub use mlp::{Mlp, MlpShape, Output, Workspace};
pub(crate) use pair::Pair;
pub(crate) use split::SplitWorkspace;

/// A net's parameters as one flat vector: what a trainer keeps of its best weights and saves
/// to resume, whatever the net's kind.
pub trait Weights: Clone + Send + Sync {
    /// Every parameter.
    fn params(&self) -> &[f32];
    /// Sets every parameter; false if `params` has the wrong length.
    fn set_params(&mut self, params: &[f32]) -> bool;
}

impl Weights for Mlp {
    fn params(&self) -> &[f32] {
        Mlp::params(self)
    }
    fn set_params(&mut self, params: &[f32]) -> bool {
        Mlp::set_params(self, params)
    }
}

impl Weights for Cnn {
    fn params(&self) -> &[f32] {
        Cnn::params(self)
    }
    fn set_params(&mut self, params: &[f32]) -> bool {
        Cnn::set_params(self, params)
    }
}
