//! The value layer: a network bound to what it reads from a game state and how those inputs
//! are scaled ([`ValueNet`]), the input [`Features`], and the safetensors [`Checkpoint`] that
//! carries both; a convolutional net that reads a state's picture ([`PixelNet`]) and its file.

mod checkpoint;
mod cnn_file;
mod features;
pub mod general;
mod pixel_net;

pub use checkpoint::{Checkpoint, CheckpointError, CheckpointKind, FORMAT};
pub use cnn_file::{
    cnn_bytes, cnn_from_bytes, load_cnn, save_cnn, CnnFile, CNN_FORMAT, MAX_CNN_PARAMS,
};
pub use features::Features;
pub use pixel_net::PixelNet;

use crate::nn::{Mlp, Workspace};
use pong_env::{Game, State, MAX_ACTIONS};

/// Multiply-adds of a forward pass that cost as much as one simulated frame of the game, for
/// charging a network evaluation to a search's budget ([`ValueNet::cost`]). Fixed, with
/// [`EVAL_FRAMES`], so that frame budgets stay reproducible on any machine; `pongsearch bench`
/// measures what an evaluation costs in frames on the machine at hand, and docs/speed.md
/// has the figures the two were fitted to.
pub const FRAME_MACS: u64 = 200;
/// Frames an evaluation costs besides its multiply-adds: reading and scaling the state's
/// inputs and the call itself.
pub const EVAL_FRAMES: u64 = 4;

/// Values of game states, batched, and what valuing one costs a budget in frames: a value net
/// of either kind ([`ValueNet`], [`PixelNet`]), for the players that value successors.
pub trait StateValues: Clone + Send + Sync + std::fmt::Debug {
    /// `V` of each state in `states` into `out`.
    fn values(&mut self, game: &Game, states: &[State], out: &mut [f32]);
    /// Frames one evaluation is charged.
    fn cost(&self) -> u64;
}

impl StateValues for ValueNet {
    fn values(&mut self, game: &Game, states: &[State], out: &mut [f32]) {
        ValueNet::values(self, game, states, out)
    }
    fn cost(&self) -> u64 {
        ValueNet::cost(self)
    }
}

impl StateValues for PixelNet {
    fn values(&mut self, game: &Game, states: &[State], out: &mut [f32]) {
        PixelNet::values(self, game, states, out)
    }
    fn cost(&self) -> u64 {
        PixelNet::cost(self)
    }
}

/// A net with its input features and their min-max scaling; evaluates game states.
#[derive(Clone, Debug)]
pub struct ValueNet {
    /// The net.
    pub net: Mlp,
    /// What it reads.
    pub features: Features,
    lo: Vec<f32>,
    inv_span: Vec<f32>,
    ws: Workspace,
    raw: Vec<f32>,
    out: Vec<f32>,
    /// [`ValueNet::cost`], computed once.
    cost: u64,
}

impl ValueNet {
    /// A net reading the observation, its inputs min-max scaled with `lo`/`hi`; `batch` is the
    /// most states [`ValueNet::values`] takes at once (at least 81).
    pub fn new(net: Mlp, lo: Vec<f32>, hi: Vec<f32>, batch: usize) -> Self {
        let inv_span = lo
            .iter()
            .zip(&hi)
            .map(|(l, h)| if h > l { 1.0 / (h - l) } else { 0.0 })
            .collect();
        let ws = net.workspace(batch.max(MAX_ACTIONS));
        let out = vec![0.0; batch.max(MAX_ACTIONS) * net.shape().output];
        let widths = net.shape().widths();
        let macs: u64 = widths.windows(2).map(|w| (w[0] * w[1]) as u64).sum();
        ValueNet {
            cost: EVAL_FRAMES + macs.div_ceil(FRAME_MACS),
            raw: vec![0.0; lo.len() * batch.max(MAX_ACTIONS)],
            lo,
            inv_span,
            ws,
            out,
            net,
            features: Features::Obs,
        }
    }

    /// A net reading `features` of `game`, scaled with their bounds.
    pub fn with_features(net: Mlp, game: &Game, features: Features, batch: usize) -> Self {
        let (lo, hi) = features.bounds(game);
        ValueNet {
            features,
            ..Self::new(net, lo, hi, batch)
        }
    }

    /// The net of a checkpoint with the checkpoint's scaling and features (metadata
    /// `features`; the observation when absent).
    pub fn from_checkpoint(c: &Checkpoint) -> Self {
        ValueNet {
            features: c.features(),
            ..Self::new(c.net.clone(), c.obs_lo.clone(), c.obs_hi.clone(), 1)
        }
    }

    /// What evaluating one state costs in simulated frames: [`EVAL_FRAMES`] plus the forward
    /// pass's multiply-adds over [`FRAME_MACS`], rounded up.
    pub fn cost(&self) -> u64 {
        self.cost
    }

    /// Writes the scaled inputs of `s` into `out`.
    #[inline]
    pub fn scale(&self, game: &Game, s: &State, out: &mut [f32]) {
        self.features.write(game, s, out);
        for ((o, lo), inv) in out.iter_mut().zip(&self.lo).zip(&self.inv_span) {
            *o = (*o - lo) * inv;
        }
    }

    /// `V(s)` (first output).
    #[inline]
    pub fn value(&mut self, game: &Game, s: &State) -> f32 {
        let d = self.lo.len();
        let mut raw = std::mem::take(&mut self.raw);
        self.scale(game, s, &mut raw[..d]);
        let v = self.net.value(&raw[..d], &mut self.ws);
        self.raw = raw;
        v
    }

    /// All outputs of the net at `s` (e.g. `Q(s, ·)`), into `out`.
    pub fn outputs(&mut self, game: &Game, s: &State, out: &mut [f32]) {
        let d = self.lo.len();
        let mut raw = std::mem::take(&mut self.raw);
        self.scale(game, s, &mut raw[..d]);
        self.net.forward(&raw[..d], &mut self.ws, out);
        self.raw = raw;
    }

    /// `V` of each state in `states` (at most the batch given at construction, or 81), into
    /// `out`, in one batched forward pass.
    pub fn values(&mut self, game: &Game, states: &[State], out: &mut [f32]) {
        let d = self.lo.len();
        let mut raw = std::mem::take(&mut self.raw);
        for (k, s) in states.iter().enumerate() {
            self.scale(game, s, &mut raw[k * d..(k + 1) * d]);
        }
        let n = states.len();
        let mut o = std::mem::take(&mut self.out);
        self.net
            .forward_batch(&raw[..n * d], n, &mut self.ws, &mut o);
        for (dst, src) in out.iter_mut().zip(o.chunks(self.net.shape().output)) {
            *dst = src[0];
        }
        self.out = o;
        self.raw = raw;
    }
}

#[cfg(test)]
mod tests {
    use super::{Checkpoint, CnnFile};
    use std::path::Path;

    /// Every checkpoint under docs/ still loads.
    #[test]
    fn the_checkpoints_in_docs_load() {
        fn walk(dir: &Path, found: &mut Vec<std::path::PathBuf>) {
            for e in std::fs::read_dir(dir).into_iter().flatten().flatten() {
                let p = e.path();
                if p.is_dir() {
                    walk(&p, found);
                } else if p.extension().is_some_and(|x| x == "safetensors") {
                    found.push(p);
                }
            }
        }
        let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs");
        let mut found = Vec::new();
        walk(&docs, &mut found);
        assert!(!found.is_empty(), "no checkpoints under {}", docs.display());
        for p in found {
            // Git LFS pointers and the like are not checkpoints.
            if std::fs::metadata(&p).unwrap().len() < 200 {
                continue;
            }
            // A pixel value net's CNN file is read as one.
            if CnnFile::is_one(&p) {
                CnnFile::load(&p).unwrap_or_else(|e| panic!("{e}"));
            } else {
                Checkpoint::load(&p).unwrap_or_else(|e| panic!("{e}"));
            }
        }
    }
}
