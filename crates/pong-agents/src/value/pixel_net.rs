//! A convolutional value net that reads a state's picture ([`PixelNet`]): the net of a CNN
//! file, the pixel settings it was trained on, and the discount it was trained with.

use super::checkpoint::discount;
use super::{CheckpointError, EVAL_FRAMES, FRAME_MACS};
use crate::nn::{Cnn, CnnWorkspace};
use pong_env::pixels::{PixelConfig, PixelRenderer};
use pong_env::{Game, State};
use std::collections::BTreeMap;

/// The states valued in one forward pass; more are valued in turns.
const BATCH: usize = 32;

/// A CNN over the pixel stack of a state ([`PixelRenderer::state_stack`], grey levels / 255),
/// with the renderer and buffers it needs: values states one at a time or batched.
#[derive(Clone, Debug)]
pub struct PixelNet {
    /// The net; its input is `[stack, height, width]` of `pixels` on the game.
    pub net: Cnn,
    /// How the game is drawn for it.
    pub pixels: PixelConfig,
    /// The file's metadata (the discount it was trained with, what it was trained on).
    pub meta: BTreeMap<String, String>,
    renderer: PixelRenderer,
    bytes: Vec<u8>,
    x: Vec<f32>,
    out: Vec<f32>,
    ws: CnnWorkspace,
    cost: u64,
}

impl PixelNet {
    /// `net` reading `pixels` of `game`; an error says why the net's input does not fit.
    pub fn new(
        net: Cnn,
        game: &Game,
        pixels: PixelConfig,
        meta: BTreeMap<String, String>,
    ) -> Result<Self, String> {
        let renderer = PixelRenderer::new(game, pixels).map_err(|e| e.0)?;
        if renderer.shape() != net.shape().input || net.shape().output != 1 {
            return Err(format!(
                "the net reads {:?} with {} output(s); {pixels} on this game is {:?} with one",
                net.shape().input,
                net.shape().output,
                renderer.shape()
            ));
        }
        let len = renderer.len();
        Ok(PixelNet {
            cost: EVAL_FRAMES + net.macs().div_ceil(FRAME_MACS),
            ws: net.workspace(BATCH),
            bytes: vec![0; len],
            x: vec![0.0; BATCH * len],
            out: vec![0.0; BATCH],
            renderer,
            net,
            pixels,
            meta,
        })
    }

    /// The net of a CNN file's contents (its `pixels` entry says how it sees) on `game`.
    pub fn from_file(
        path: &str,
        net: Cnn,
        meta: BTreeMap<String, String>,
        game: &Game,
    ) -> Result<Self, CheckpointError> {
        let mismatch = |reason: String| CheckpointError::Mismatch {
            path: path.to_string(),
            reason,
        };
        let text = meta
            .get("pixels")
            .ok_or_else(|| mismatch("has no `pixels` entry: it is no pixel value net".into()))?;
        let pixels = PixelConfig::parse(text).map_err(|e| mismatch(e.0))?;
        for key in ["gamma_unit", "gamma_frame"] {
            discount(&meta, key).map_err(mismatch)?;
        }
        Self::new(net, game, pixels, meta).map_err(|e| mismatch(format!("does not fit: {e}")))
    }

    /// The discount per frame it was trained with on `game` (metadata `gamma_frame`, else
    /// `gamma_unit` per fall of the ball), if it says.
    pub fn gamma_for(&self, game: &Game) -> Option<f32> {
        if let Ok(Some(g)) = discount(&self.meta, "gamma_frame") {
            return Some(g as f32);
        }
        let unit = discount(&self.meta, "gamma_unit").ok()??;
        Some(super::general::gamma_per_frame(game.config(), unit))
    }

    /// What evaluating one state costs in simulated frames: [`EVAL_FRAMES`] plus the forward
    /// pass's multiply-adds over [`FRAME_MACS`], rounded up (the rule of every net).
    pub fn cost(&self) -> u64 {
        self.cost
    }

    /// Writes the net's input of `s` into `out` (length `stack · height · width`).
    pub fn input(&mut self, game: &Game, s: &State, out: &mut [f32]) {
        self.renderer.state_stack(game, s, &mut self.bytes);
        for (o, &b) in out.iter_mut().zip(&self.bytes) {
            *o = b as f32 * (1.0 / 255.0);
        }
    }

    /// `V` of each state in `states` into `out`, [`BATCH`] states a forward pass.
    pub fn values(&mut self, game: &Game, states: &[State], out: &mut [f32]) {
        let len = self.bytes.len();
        for (chunk, dst) in states.chunks(BATCH).zip(out.chunks_mut(BATCH)) {
            let mut x = std::mem::take(&mut self.x);
            for (s, row) in chunk.iter().zip(x.chunks_exact_mut(len)) {
                self.input(game, s, row);
            }
            let n = chunk.len();
            self.net
                .forward(&x[..n * len], n, &mut self.ws, &mut self.out[..n]);
            dst.copy_from_slice(&self.out[..n]);
            self.x = x;
        }
    }
}
