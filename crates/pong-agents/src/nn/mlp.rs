//! A small multilayer perceptron: dense layers, ReLU on every hidden layer, a linear or sigmoid
//! output (docs/algorithms.md §2).
//!
//! Maths, for layer `l` with input `a_{l−1}` (width `n_in`) and output width `n_out`:
//! `z_l = a_{l−1}·W_l + b_l`, `a_l = relu(z_l)` for hidden layers, `a_L = σ(z_L)` or `z_L` at
//! the output. Shapes: a batch of `B` inputs is `[B, n_in]` row-major; so are activations.
//!
//! Storage: all parameters of the net live in one flat `Vec<f32>` (Adam and target-network
//! sync are then single loops), layer by layer, weights then bias. A layer's weights are kept
//! in whichever orientation makes its inner loop contiguous: wide layers (`n_out ≥ 8`) as
//! `[n_in, n_out]`, so that `z += a_i · W[i, :]` is an axpy over outputs; narrow ones (the
//! value head) as `[n_out, n_in]`, so that `z_j = W[j, :]·a` is a dot product.
//!
//! Forward passes of layers whose width is a multiple of 16 read a tiled mirror of the weights,
//! `[n_out/T, n_in, T]` (T = 64, 32 or 16), so that a tile of T outputs stays in registers
//! while every input is added in; the backward pass stays on the wide layout, which is faster
//! there (docs/speed.md's table of hand-written hot paths, `cargo bench -p pong-agents`). The
//! mirror is refreshed by every method that changes the parameters ([`Mlp::update`],
//! [`Mlp::copy_params_from`], [`Mlp::set_layer`]).
//!
//! Checkpoints always use PyTorch's `[n_out, n_in]` ([`Mlp::weight_out_in`]).
//!
//! Nothing here allocates after construction: forward passes and training steps write into a
//! caller-owned [`Workspace`].

use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};

/// Activation of the output layer (hidden layers are always ReLU).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Output {
    /// `a = z` (value networks, Q-networks).
    Linear,
    /// `a = 1 / (1 + e^{−z})` (the fail-state network).
    Sigmoid,
}

/// The shape of a net.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct MlpShape {
    /// Input width.
    pub input: usize,
    /// Hidden widths, first to last (thesis: `[64]`).
    pub hidden: Vec<usize>,
    /// Output width (1 for V and F, `3^m` for DQN).
    pub output: usize,
    /// Output activation.
    pub out: Output,
}

impl MlpShape {
    /// `input → hidden… (ReLU) → output`, the output through `out`.
    pub fn new(input: usize, hidden: &[usize], output: usize, out: Output) -> Self {
        MlpShape {
            input,
            hidden: hidden.to_vec(),
            output,
            out,
        }
    }

    /// The thesis's value network (figure 3.1): `input → 64 (ReLU) → 1`, linear output.
    pub fn thesis_value(input: usize) -> Self {
        MlpShape::new(input, &[64], 1, Output::Linear)
    }

    /// Widths of every layer's activations, input first.
    pub fn widths(&self) -> Vec<usize> {
        let mut w = vec![self.input];
        w.extend(&self.hidden);
        w.push(self.output);
        w
    }
}

/// Below this output width a layer stores its weights `[n_out, n_in]` (dot products).
const NARROW: usize = 8;
/// Output tile widths of tiled layers, widest first: a layer uses the widest that divides its
/// width (wider tiles keep more outputs in registers, so consecutive inputs' adds do not wait
/// on each other).
const TILES: [usize; 3] = [64, 32, 16];

#[derive(Clone, Copy, Debug, PartialEq)]
struct Layer {
    n_in: usize,
    n_out: usize,
    /// Offset of the weights in `params`.
    w: usize,
    /// Offset of the bias in `params`.
    b: usize,
    /// Weights stored `[n_out, n_in]` (else `[n_in, n_out]`).
    narrow: bool,
    /// Offset of the tiled forward mirror in `tiled`, for widths that are multiples of a tile.
    tiled: Option<usize>,
    /// Tile width of the mirror (one of `TILES`).
    tile: usize,
}

impl Layer {
    /// Offset within the layer's weights of `W[j, i]` (output j, input i).
    #[inline]
    fn index(&self, j: usize, i: usize) -> usize {
        if self.narrow {
            j * self.n_in + i
        } else {
            i * self.n_out + j
        }
    }
}

/// A multilayer perceptron; see the module doc for the maths and the storage.
#[derive(Clone, Debug, PartialEq)]
pub struct Mlp {
    shape: MlpShape,
    layers: Vec<Layer>,
    params: Vec<f32>,
    /// Tiled copies of the weights of tiled layers, `[n_out/tile, n_in, tile]` each.
    tiled: Vec<f32>,
}

/// Scratch buffers for forward passes and training steps of one net, for batches of up to
/// `capacity` inputs. Reused across calls; nothing is allocated per call.
#[derive(Clone, Debug)]
pub struct Workspace {
    capacity: usize,
    /// Activations of every layer, input excluded: `acts[l]` is `[capacity, width_l]`.
    acts: Vec<Vec<f32>>,
    /// Gradient w.r.t. the current layer's `z`, `[capacity, max width]`.
    dz: Vec<f32>,
    /// Gradient w.r.t. the previous layer's activations, `[capacity, max width]`.
    da: Vec<f32>,
    /// Gradient of the loss w.r.t. every parameter, laid out as [`Mlp::params`].
    pub grads: Vec<f32>,
}

/// `Σ a_i b_i` with eight independent partial sums, so that the loop vectorises (a single
/// running sum is a serial chain of dependent adds).
#[inline(always)]
pub(super) fn dot(a: &[f32], b: &[f32]) -> f32 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut acc = [0.0f32; 8];
    let mut ca = a.chunks_exact(8);
    let mut cb = b.chunks_exact(8);
    for (x, y) in (&mut ca).zip(&mut cb) {
        for k in 0..8 {
            acc[k] += x[k] * y[k];
        }
    }
    let mut tail = 0.0;
    for (x, y) in ca.remainder().iter().zip(cb.remainder()) {
        tail += x * y;
    }
    ((acc[0] + acc[4]) + (acc[1] + acc[5])) + ((acc[2] + acc[6]) + (acc[3] + acc[7])) + tail
}

/// `y += alpha · x`.
#[inline(always)]
fn axpy(alpha: f32, x: &[f32], y: &mut [f32]) {
    for (yi, xi) in y.iter_mut().zip(x) {
        *yi += alpha * xi;
    }
}

/// `out = bias + a·W` for a tiled layer (`W` as `[n_out/T, n_in, T]`): one tile of `T`
/// outputs accumulates in registers while every input is added in.
#[inline(always)]
fn tiled_row<const T: usize>(a: &[f32], wt: &[f32], bias: &[f32], out: &mut [f32]) {
    let tiles = out
        .chunks_exact_mut(T)
        .zip(bias.chunks_exact(T))
        .zip(wt.chunks_exact(a.len() * T));
    for ((oc, bc), wc) in tiles {
        let mut acc = [0.0f32; T];
        acc.copy_from_slice(bc);
        for (ai, wr) in a.iter().zip(wc.chunks_exact(T)) {
            for k in 0..T {
                acc[k] += ai * wr[k];
            }
        }
        oc.copy_from_slice(&acc);
    }
}

#[inline(always)]
fn sigmoid(z: f32) -> f32 {
    1.0 / (1.0 + (-z).exp())
}

/// `$name`, which runs `$imp` compiled for AVX2 (as `$avx2`) on a CPU that has it, and as
/// built otherwise: `$imp` is `#[inline(always)]`, so each gets its own code.
macro_rules! with_avx2 {
    (
        $(#[$doc:meta])*
        $vis:vis fn $name:ident / $avx2:ident => $imp:ident($($arg:ident: $t:ty),* $(,)?);
    ) => {
        $(#[$doc])*
        $vis fn $name(&self, $($arg: $t),*) {
            #[cfg(target_arch = "x86_64")]
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU has AVX2 (checked just above).
                return unsafe { self.$avx2($($arg),*) };
            }
            self.$imp($($arg),*)
        }

        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2")]
        fn $avx2(&self, $($arg: $t),*) {
            self.$imp($($arg),*)
        }
    };
}

impl Mlp {
    /// A net with He-uniform hidden layers (`U(±√(6/n_in))`), a Glorot-uniform output layer
    /// (`U(±√(6/(n_in + n_out)))`) and zero biases, drawn from `Pcg64Mcg::seed_from_u64(seed)`.
    pub fn new(shape: MlpShape, seed: u64) -> Self {
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let widths = shape.widths();
        let mut layers = Vec::new();
        let mut params = Vec::new();
        let mut tiled_len = 0;
        for (l, pair) in widths.windows(2).enumerate() {
            let (n_in, n_out) = (pair[0], pair[1]);
            let last = l + 2 == widths.len();
            let bound = if last {
                (6.0 / (n_in + n_out) as f32).sqrt()
            } else {
                (6.0 / n_in as f32).sqrt()
            };
            let w = params.len();
            params.extend((0..n_in * n_out).map(|_| rng.random_range(-bound..bound)));
            let b = params.len();
            params.extend(std::iter::repeat_n(0.0, n_out));
            let tile = TILES.into_iter().find(|t| n_out % t == 0).unwrap_or(0);
            let tiled = (n_out >= NARROW && tile > 0).then_some(tiled_len);
            if tiled.is_some() {
                tiled_len += n_in * n_out;
            }
            layers.push(Layer {
                n_in,
                n_out,
                w,
                b,
                narrow: n_out < NARROW,
                tiled,
                tile,
            });
        }
        let mut net = Mlp {
            shape,
            layers,
            params,
            tiled: vec![0.0; tiled_len],
        };
        net.refresh_tiled();
        net
    }

    /// Rebuilds the tiled forward mirror from `params`.
    fn refresh_tiled(&mut self) {
        for ly in &self.layers {
            let Some(t) = ly.tiled else { continue };
            for j in 0..ly.n_out {
                for i in 0..ly.n_in {
                    let tw = ly.tile;
                    self.tiled[t + (j / tw) * ly.n_in * tw + i * tw + j % tw] =
                        self.params[ly.w + ly.index(j, i)];
                }
            }
        }
    }

    /// Changes the parameters through `f` (e.g. an optimiser step), then refreshes what depends
    /// on them.
    pub fn update(&mut self, f: impl FnOnce(&mut [f32])) {
        f(&mut self.params);
        self.refresh_tiled();
    }

    /// Sets every parameter from `params` (laid out as [`Mlp::params`]); false if the length
    /// does not match.
    pub fn set_params(&mut self, params: &[f32]) -> bool {
        if params.len() != self.params.len() {
            return false;
        }
        self.update(|p| p.copy_from_slice(params));
        true
    }

    /// Copies every parameter of `other`, a net of the same shape (target-network sync).
    pub fn copy_params_from(&mut self, other: &Mlp) {
        assert_eq!(
            self.shape, other.shape,
            "copy between nets of different shapes"
        );
        self.params.copy_from_slice(&other.params);
        self.tiled.copy_from_slice(&other.tiled);
    }

    /// The net's shape.
    pub fn shape(&self) -> &MlpShape {
        &self.shape
    }
    /// Every parameter, layer by layer (weights in storage orientation, then bias).
    pub fn params(&self) -> &[f32] {
        &self.params
    }
    /// Number of layers (hidden + output).
    pub fn n_layers(&self) -> usize {
        self.layers.len()
    }

    /// Layer `l`'s weights as `[n_out, n_in]` row-major (PyTorch's `nn.Linear.weight`).
    pub fn weight_out_in(&self, l: usize) -> Vec<f32> {
        let ly = self.layers[l];
        let w = &self.params[ly.w..ly.w + ly.n_in * ly.n_out];
        let mut out = vec![0.0; w.len()];
        for i in 0..ly.n_in {
            for j in 0..ly.n_out {
                out[j * ly.n_in + i] = w[ly.index(j, i)];
            }
        }
        out
    }

    /// Layer `l`'s bias, `[n_out]`.
    pub fn bias(&self, l: usize) -> &[f32] {
        let ly = self.layers[l];
        &self.params[ly.b..ly.b + ly.n_out]
    }

    /// `(n_out, n_in)` of layer `l`.
    pub fn layer_dims(&self, l: usize) -> (usize, usize) {
        (self.layers[l].n_out, self.layers[l].n_in)
    }

    /// Sets layer `l` from `[n_out, n_in]` weights and a bias (checkpoint loading).
    pub fn set_layer(&mut self, l: usize, weight_out_in: &[f32], bias: &[f32]) {
        let ly = self.layers[l];
        assert_eq!(weight_out_in.len(), ly.n_in * ly.n_out);
        assert_eq!(bias.len(), ly.n_out);
        for j in 0..ly.n_out {
            for i in 0..ly.n_in {
                self.params[ly.w + ly.index(j, i)] = weight_out_in[j * ly.n_in + i];
            }
        }
        self.params[ly.b..ly.b + ly.n_out].copy_from_slice(bias);
        self.refresh_tiled();
    }

    /// A workspace for batches of up to `capacity` inputs.
    pub fn workspace(&self, capacity: usize) -> Workspace {
        let capacity = capacity.max(1);
        let max_w = *self.shape.widths().iter().max().unwrap_or(&1);
        Workspace {
            capacity,
            acts: self
                .layers
                .iter()
                .map(|l| vec![0.0; capacity * l.n_out])
                .collect(),
            dz: vec![0.0; capacity * max_w],
            da: vec![0.0; capacity * max_w],
            grads: vec![0.0; self.params.len()],
        }
    }

    /// One layer for one input row: `z = a·W + b`, then the layer's activation, into `out`.
    #[inline(always)]
    fn layer_row(&self, ly: &Layer, last: bool, a: &[f32], out: &mut [f32]) {
        let w = &self.params[ly.w..ly.w + ly.n_in * ly.n_out];
        let bias = &self.params[ly.b..ly.b + ly.n_out];
        let out = &mut out[..ly.n_out];
        let a = &a[..ly.n_in];
        if let Some(t) = ly.tiled {
            let wt = &self.tiled[t..t + ly.n_in * ly.n_out];
            match ly.tile {
                64 => tiled_row::<64>(a, wt, bias, out),
                32 => tiled_row::<32>(a, wt, bias, out),
                _ => tiled_row::<16>(a, wt, bias, out),
            }
        } else if ly.narrow {
            for (j, o) in out.iter_mut().enumerate() {
                *o = bias[j] + dot(&w[j * ly.n_in..(j + 1) * ly.n_in], a);
            }
        } else {
            out.copy_from_slice(bias);
            for (i, &ai) in a.iter().enumerate() {
                axpy(ai, &w[i * ly.n_out..(i + 1) * ly.n_out], out);
            }
        }
        if !last {
            for o in out.iter_mut() {
                *o = o.max(0.0);
            }
        } else if self.shape.out == Output::Sigmoid {
            for o in out.iter_mut() {
                *o = sigmoid(*o);
            }
        }
    }

    with_avx2! {
        /// Forward pass of a batch: `x` is `[n, input]`, `out` gets `[n, output]`. Keeps every
        /// layer's activations in `ws` for [`Mlp::backward`].
        pub fn forward_batch / forward_batch_avx2 => forward_batch_impl(
            x: &[f32],
            n: usize,
            ws: &mut Workspace,
            out: &mut [f32],
        );
    }

    #[inline(always)]
    fn forward_batch_impl(&self, x: &[f32], n: usize, ws: &mut Workspace, out: &mut [f32]) {
        assert!(
            n <= ws.capacity,
            "batch {n} exceeds workspace capacity {}",
            ws.capacity
        );
        let n_in = self.shape.input;
        assert!(x.len() >= n * n_in && out.len() >= n * self.shape.output);
        let last = self.layers.len() - 1;
        for (l, ly) in self.layers.iter().enumerate() {
            let (prev, rest) = ws.acts.split_at_mut(l);
            let dst = &mut rest[0];
            for b in 0..n {
                let a = if l == 0 {
                    &x[b * n_in..(b + 1) * n_in]
                } else {
                    &prev[l - 1][b * ly.n_in..(b + 1) * ly.n_in]
                };
                self.layer_row(ly, l == last, a, &mut dst[b * ly.n_out..(b + 1) * ly.n_out]);
            }
        }
        let k = self.shape.output;
        out[..n * k].copy_from_slice(&ws.acts[last][..n * k]);
    }

    /// Forward pass of one input into `out` (`[output]`); allocates nothing.
    pub fn forward(&self, x: &[f32], ws: &mut Workspace, out: &mut [f32]) {
        self.forward_batch(x, 1, ws, out);
    }

    /// Forward pass of one input of a single-output net.
    #[inline]
    pub fn value(&self, x: &[f32], ws: &mut Workspace) -> f32 {
        let mut out = [0.0f32];
        self.forward_batch(x, 1, ws, &mut out);
        out[0]
    }

    with_avx2! {
        /// Backward pass after [`Mlp::forward_batch`] on the same `x` and `n`: `dz_out` is
        /// `∂loss/∂z_L`, `[n, output]` (the pre-activation of the output layer, see
        /// [`crate::nn::loss`]). Writes `∂loss/∂θ` into `ws.grads` (overwriting it).
        pub fn backward / backward_avx2 => backward_impl(
            x: &[f32],
            n: usize,
            dz_out: &[f32],
            ws: &mut Workspace,
        );
    }

    #[inline(always)]
    fn backward_impl(&self, x: &[f32], n: usize, dz_out: &[f32], ws: &mut Workspace) {
        let n_in0 = self.shape.input;
        let k = self.shape.output;
        ws.grads.fill(0.0);
        ws.dz[..n * k].copy_from_slice(&dz_out[..n * k]);
        for l in (0..self.layers.len()).rev() {
            let ly = self.layers[l];
            let (n_in, n_out) = (ly.n_in, ly.n_out);
            let w = &self.params[ly.w..ly.w + n_in * n_out];
            let (gw, gb) = ws.grads[ly.w..ly.b + n_out].split_at_mut(n_in * n_out);
            let need_da = l > 0;
            for b in 0..n {
                let a_prev = if l == 0 {
                    &x[b * n_in0..(b + 1) * n_in0]
                } else {
                    &ws.acts[l - 1][b * n_in..(b + 1) * n_in]
                };
                let dz = &ws.dz[b * n_out..(b + 1) * n_out];
                axpy(1.0, dz, gb);
                let da = &mut ws.da[b * n_in..(b + 1) * n_in];
                if ly.narrow {
                    if need_da {
                        da.fill(0.0);
                    }
                    for (j, &dzj) in dz.iter().enumerate() {
                        let wj = &w[j * n_in..(j + 1) * n_in];
                        axpy(dzj, a_prev, &mut gw[j * n_in..(j + 1) * n_in]);
                        if need_da {
                            axpy(dzj, wj, da);
                        }
                    }
                } else {
                    for (i, &ai) in a_prev.iter().enumerate() {
                        axpy(ai, dz, &mut gw[i * n_out..(i + 1) * n_out]);
                        if need_da {
                            da[i] = dot(&w[i * n_out..(i + 1) * n_out], dz);
                        }
                    }
                }
            }
            if need_da {
                // Through the ReLU of layer l − 1: dz = da ⊙ [a > 0], without a branch.
                let acts = &ws.acts[l - 1][..n * n_in];
                for ((dz, da), a) in ws.dz[..n * n_in]
                    .iter_mut()
                    .zip(&ws.da[..n * n_in])
                    .zip(acts)
                {
                    *dz = da * ((*a > 0.0) as u8 as f32);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checkpoint_layout_round_trips() {
        let net = Mlp::new(MlpShape::new(5, &[64], 3, Output::Linear), 9);
        let mut other = Mlp::new(MlpShape::new(5, &[64], 3, Output::Linear), 10);
        for l in 0..net.n_layers() {
            other.set_layer(l, &net.weight_out_in(l), net.bias(l));
        }
        assert_eq!(net, other);
    }

    #[test]
    fn init_is_seeded_and_bounded() {
        let s = MlpShape::new(5, &[64], 1, Output::Linear);
        assert_eq!(Mlp::new(s.clone(), 1), Mlp::new(s.clone(), 1));
        assert_ne!(Mlp::new(s.clone(), 1), Mlp::new(s.clone(), 2));
        let net = Mlp::new(s, 1);
        let bound = (6.0f32 / 5.0).sqrt();
        assert!(net.weight_out_in(0).iter().all(|w| w.abs() <= bound));
        assert!(net.bias(0).iter().all(|&b| b == 0.0));
    }
}
