//! A small convolutional network for pixel observations (docs/game.md §1.9): valid
//! (unpadded) strided convolutions with ReLU, then dense layers with ReLU, then a linear or
//! sigmoid output — PyTorch's `Sequential(Conv2d, ReLU, …, Flatten, Linear, ReLU, …, Linear)`,
//! with its parameter layout: a convolution's weight `[out, in, k, k]` then its bias, a dense
//! layer's weight `[out, in]` then its bias, the flattened input in `(channel, row, column)`
//! order. Batched forward and backward, each input's windows laid out as columns (im2col) so
//! that a convolution is a product of contiguous rows, allocation-free after the workspace is
//! made; one flat parameter vector, so [`super::Adam`] steps it as it steps an MLP.

use super::mlp::dot;
use super::Output;
use serde::{Deserialize, Serialize};

/// One convolution: `out` channels, `kernel × kernel` windows, moved by `stride`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct ConvLayer {
    /// Output channels.
    pub out: usize,
    /// Window side.
    pub kernel: usize,
    /// Step between windows.
    pub stride: usize,
}

/// The shape of a convolutional net.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct CnnShape {
    /// Input `[channels, height, width]`.
    pub input: [usize; 3],
    /// Convolutions, first to last.
    pub convs: Vec<ConvLayer>,
    /// Hidden dense widths after the flatten.
    pub hidden: Vec<usize>,
    /// Outputs.
    pub output: usize,
    /// Output activation.
    pub out: Output,
}

/// A bad [`CnnShape`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CnnShapeError(pub String);

impl std::fmt::Display for CnnShapeError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for CnnShapeError {}

impl CnnShape {
    /// The Atari-style value net for an input of `input`: 16 filters 8×8 stride 4, 32 filters
    /// 4×4 stride 2, 64 hidden units, one linear output.
    pub fn value(input: [usize; 3]) -> Self {
        CnnShape {
            input,
            convs: vec![
                ConvLayer {
                    out: 16,
                    kernel: 8,
                    stride: 4,
                },
                ConvLayer {
                    out: 32,
                    kernel: 4,
                    stride: 2,
                },
            ],
            hidden: vec![64],
            output: 1,
            out: Output::Linear,
        }
    }

    /// `[channels, height, width]` after each convolution (the input first), or why a window
    /// does not fit.
    pub fn maps(&self) -> Result<Vec<[usize; 3]>, CnnShapeError> {
        let mut maps = vec![self.input];
        if self.input.contains(&0) {
            return Err(CnnShapeError(format!("empty input {:?}", self.input)));
        }
        for (i, c) in self.convs.iter().enumerate() {
            let [_, h, w] = maps[i];
            if c.out == 0 || c.kernel == 0 || c.stride == 0 || c.kernel > h || c.kernel > w {
                return Err(CnnShapeError(format!(
                    "convolution {i} ({} filters {}×{} stride {}) does not fit its {h}×{w} input",
                    c.out, c.kernel, c.kernel, c.stride
                )));
            }
            maps.push([
                c.out,
                (h - c.kernel) / c.stride + 1,
                (w - c.kernel) / c.stride + 1,
            ]);
        }
        if self.hidden.contains(&0) || self.output == 0 {
            return Err(CnnShapeError("a dense layer of width 0".into()));
        }
        Ok(maps)
    }

    /// Dense widths: the flattened last map, the hidden widths, the outputs.
    fn dense_widths(&self, maps: &[[usize; 3]]) -> Vec<usize> {
        let last = maps[maps.len() - 1];
        let mut w = vec![last[0] * last[1] * last[2]];
        w.extend(&self.hidden);
        w.push(self.output);
        w
    }
}

/// A convolutional net: its shape and one flat parameter vector.
#[derive(Clone, Debug, PartialEq)]
pub struct Cnn {
    shape: CnnShape,
    maps: Vec<[usize; 3]>,
    dense: Vec<usize>,
    params: Vec<f32>,
    /// Where each layer's weight starts (convolutions, then dense layers); its bias follows.
    offsets: Vec<usize>,
}

/// Buffers of a batched forward and backward pass, for up to `capacity` inputs.
#[derive(Clone, Debug)]
pub struct CnnWorkspace {
    capacity: usize,
    /// Activations after each layer (ReLU applied; the output's as `out` says), per input.
    acts: Vec<Vec<f32>>,
    /// Gradient with respect to each layer's output, per input.
    grads: Vec<Vec<f32>>,
    /// The inputs of the last forward pass.
    n: usize,
    /// One input's windows laid out as columns (`[in·k·k, out_h·out_w]`, im2col), and their
    /// gradient: the convolution is then a matrix product over contiguous rows.
    cols: Vec<f32>,
    dcols: Vec<f32>,
}

impl Cnn {
    /// A net of `shape` whose weights and biases are drawn from `U(−1/√fan_in, 1/√fan_in)`
    /// (PyTorch's default bounds for `Conv2d` and `Linear`) with `seed`.
    pub fn new(shape: CnnShape, seed: u64) -> Result<Self, CnnShapeError> {
        use rand::{RngExt, SeedableRng};
        let maps = shape.maps()?;
        let dense = shape.dense_widths(&maps);
        let mut offsets = Vec::new();
        let mut n = 0;
        let mut fans = Vec::new();
        for (i, c) in shape.convs.iter().enumerate() {
            offsets.push(n);
            let fan_in = maps[i][0] * c.kernel * c.kernel;
            fans.push((c.out * fan_in, c.out, fan_in));
            n += c.out * fan_in + c.out;
        }
        for w in dense.windows(2) {
            offsets.push(n);
            fans.push((w[0] * w[1], w[1], w[0]));
            n += w[0] * w[1] + w[1];
        }
        let mut params = vec![0.0f32; n];
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
        for (&at, &(weights, biases, fan_in)) in offsets.iter().zip(&fans) {
            let bound = 1.0 / (fan_in as f32).sqrt();
            for p in &mut params[at..at + weights + biases] {
                *p = rng.random_range(-bound..bound);
            }
        }
        Ok(Cnn {
            shape,
            maps,
            dense,
            params,
            offsets,
        })
    }

    /// Its shape.
    pub fn shape(&self) -> &CnnShape {
        &self.shape
    }

    /// Every parameter, in PyTorch's order (see the module docs).
    pub fn params(&self) -> &[f32] {
        &self.params
    }

    /// Changes the parameters in place (an optimiser step, a copy).
    pub fn update(&mut self, f: impl FnOnce(&mut [f32])) {
        f(&mut self.params);
    }

    /// Sets every parameter; false if `params` has the wrong length.
    pub fn set_params(&mut self, params: &[f32]) -> bool {
        if params.len() != self.params.len() {
            return false;
        }
        self.params.copy_from_slice(params);
        true
    }

    /// Multiply-adds of one input's forward pass.
    pub fn macs(&self) -> u64 {
        let convs = self.shape.convs.iter().enumerate().map(|(l, c)| {
            let [_, ho, wo] = self.maps[l + 1];
            (c.out * ho * wo * self.col_rows(l)) as u64
        });
        let dense = self.dense.windows(2).map(|w| (w[0] * w[1]) as u64);
        convs.chain(dense).sum()
    }

    /// Multiplies every output by `f` (the last layer's weights and biases; a linear output
    /// only: a trainer's scaled rewards back in the game's units).
    pub fn scale_output(&mut self, f: f32) {
        let w = &self.dense[self.dense.len() - 2..];
        let last = w[0] * w[1] + w[1];
        let n = self.params.len();
        for p in &mut self.params[n - last..] {
            *p *= f;
        }
    }

    /// Inputs per sample, `channels · height · width`.
    pub fn input_len(&self) -> usize {
        let [c, h, w] = self.shape.input;
        c * h * w
    }

    /// The layers' parameter tensors in order, `(shape, slice)`: weight then bias of each
    /// convolution, then of each dense layer (PyTorch's `state_dict` order and shapes).
    pub fn tensors(&self) -> Vec<(Vec<usize>, &[f32])> {
        let mut out = Vec::new();
        for (i, c) in self.shape.convs.iter().enumerate() {
            let (at, cin) = (self.offsets[i], self.maps[i][0]);
            let nw = c.out * cin * c.kernel * c.kernel;
            out.push((
                vec![c.out, cin, c.kernel, c.kernel],
                &self.params[at..at + nw],
            ));
            out.push((vec![c.out], &self.params[at + nw..at + nw + c.out]));
        }
        for (j, w) in self.dense.windows(2).enumerate() {
            let at = self.offsets[self.shape.convs.len() + j];
            out.push((vec![w[1], w[0]], &self.params[at..at + w[0] * w[1]]));
            out.push((
                vec![w[1]],
                &self.params[at + w[0] * w[1]..at + w[0] * w[1] + w[1]],
            ));
        }
        out
    }

    /// A workspace for batches of up to `capacity` inputs.
    pub fn workspace(&self, capacity: usize) -> CnnWorkspace {
        let mut sizes: Vec<usize> = self.maps[1..].iter().map(|[c, h, w]| c * h * w).collect();
        sizes.extend(&self.dense[1..]);
        let cols = (0..self.shape.convs.len())
            .map(|l| self.col_rows(l) * self.maps[l + 1][1] * self.maps[l + 1][2])
            .max()
            .unwrap_or(0);
        CnnWorkspace {
            capacity,
            acts: sizes.iter().map(|s| vec![0.0; s * capacity]).collect(),
            grads: sizes.iter().map(|s| vec![0.0; s * capacity]).collect(),
            n: 0,
            cols: vec![0.0; cols],
            dcols: vec![0.0; cols],
        }
    }

    /// Rows of convolution `l`'s column matrix: `in · k · k`.
    fn col_rows(&self, l: usize) -> usize {
        let k = self.shape.convs[l].kernel;
        self.maps[l][0] * k * k
    }

    /// Visits every entry of convolution `l`'s column matrix with the input value it holds:
    /// `f(column index, input index)`, row `(ch, ky, kx)`, column `(y, x)` (im2col's layout).
    #[inline(always)]
    fn windows(&self, l: usize, mut f: impl FnMut(usize, usize)) {
        let c = self.shape.convs[l];
        let [ci, hi, wi] = self.maps[l];
        let [_, ho, wo] = self.maps[l + 1];
        let (kk, s) = (c.kernel, c.stride);
        let mut j = 0;
        for ch in 0..ci {
            for ky in 0..kk {
                for kx in 0..kk {
                    for y in 0..ho {
                        let row = ch * hi * wi + (y * s + ky) * wi + kx;
                        for x in 0..wo {
                            f(j, row + x * s);
                            j += 1;
                        }
                    }
                }
            }
        }
    }

    /// im2col: row `(ch, ky, kx)` of `cols` holds, for every output position, the input value
    /// its window sees there.
    fn im2col(&self, l: usize, inp: &[f32], cols: &mut [f32]) {
        self.windows(l, |j, i| cols[j] = inp[i]);
    }

    /// col2im: adds the gradient of every column entry back onto the input value it came from.
    fn col2im(&self, l: usize, dcols: &[f32], dinp: &mut [f32]) {
        self.windows(l, |j, i| dinp[i] += dcols[j]);
    }

    /// The outputs of `n` inputs `x` (`[n, channels, height, width]`) into `out`
    /// (`[n, outputs]`).
    pub fn forward(&self, x: &[f32], n: usize, ws: &mut CnnWorkspace, out: &mut [f32]) {
        assert!(
            n <= ws.capacity,
            "batch {n} above the workspace's {}",
            ws.capacity
        );
        assert_eq!(x.len(), n * self.input_len(), "input length");
        ws.n = n;
        let nc = self.shape.convs.len();
        for l in 0..nc {
            let (before, rest) = ws.acts.split_at_mut(l);
            let input: &[f32] = if l == 0 { x } else { &before[l - 1] };
            self.conv_forward(l, input, n, &mut rest[0], &mut ws.cols);
        }
        let nd = self.dense.len() - 1;
        for j in 0..nd {
            let l = nc + j;
            let (before, rest) = ws.acts.split_at_mut(l);
            let input: &[f32] = if l == 0 { x } else { &before[l - 1] };
            let last = j + 1 == nd;
            self.dense_forward(j, input, n, &mut rest[0], last);
        }
        let k = self.shape.output;
        out[..n * k].copy_from_slice(&ws.acts[nc + nd - 1][..n * k]);
    }

    fn conv_forward(&self, l: usize, input: &[f32], n: usize, out: &mut [f32], cols: &mut [f32]) {
        let [ci, hi, wi] = self.maps[l];
        let [co, ho, wo] = self.maps[l + 1];
        let (rows, p) = (self.col_rows(l), ho * wo);
        let at = self.offsets[l];
        let (wts, bias) = self.params[at..].split_at(co * rows);
        let cols = &mut cols[..rows * p];
        for b in 0..n {
            self.im2col(l, &input[b * ci * hi * wi..(b + 1) * ci * hi * wi], cols);
            let o = &mut out[b * co * p..(b + 1) * co * p];
            for f in 0..co {
                let of = &mut o[f * p..(f + 1) * p];
                of.fill(bias[f]);
                // out[f, :] += W[f, j] · cols[j, :]: contiguous rows, so it vectorises.
                for (&w, col) in wts[f * rows..(f + 1) * rows]
                    .iter()
                    .zip(cols.chunks_exact(p))
                {
                    for (ov, &a) in of.iter_mut().zip(col) {
                        *ov += w * a;
                    }
                }
                for v in of.iter_mut() {
                    *v = v.max(0.0);
                }
            }
        }
    }

    fn dense_forward(&self, j: usize, input: &[f32], n: usize, out: &mut [f32], last: bool) {
        let (din, dout) = (self.dense[j], self.dense[j + 1]);
        let at = self.offsets[self.shape.convs.len() + j];
        let (wts, rest) = self.params[at..].split_at(din * dout);
        let bias = &rest[..dout];
        for b in 0..n {
            let xi = &input[b * din..(b + 1) * din];
            for (o, ov) in out[b * dout..(b + 1) * dout].iter_mut().enumerate() {
                let z = bias[o] + dot(&wts[o * din..(o + 1) * din], xi);
                *ov = if !last {
                    z.max(0.0)
                } else {
                    match self.shape.out {
                        Output::Linear => z,
                        Output::Sigmoid => 1.0 / (1.0 + (-z).exp()),
                    }
                };
            }
        }
    }

    /// Adds to `grads` (length of [`Cnn::params`]) the gradient of the loss whose gradient with
    /// respect to the outputs of the last [`Cnn::forward`] is `dout` (`[n, outputs]`, with
    /// respect to the pre-activation for a sigmoid output, as the BCE loss gives it). `x` is
    /// that forward pass's input.
    pub fn backward(&self, x: &[f32], ws: &mut CnnWorkspace, dout: &[f32], grads: &mut [f32]) {
        let n = ws.n;
        let nc = self.shape.convs.len();
        let nd = self.dense.len() - 1;
        let top = nc + nd - 1;
        ws.grads[top][..n * self.shape.output].copy_from_slice(&dout[..n * self.shape.output]);
        for j in (0..nd).rev() {
            let l = nc + j;
            let (gb, ga) = ws.grads.split_at_mut(l);
            let input: &[f32] = if l == 0 { x } else { &ws.acts[l - 1] };
            let dinput = if l == 0 { None } else { Some(&mut gb[l - 1]) };
            self.dense_backward(j, input, n, &ga[0], dinput, grads);
            if l > 0 {
                // Through the ReLU of the layer below.
                let below = &ws.acts[l - 1];
                for (g, a) in gb[l - 1][..n * self.width_of(l - 1)].iter_mut().zip(below) {
                    if *a <= 0.0 {
                        *g = 0.0;
                    }
                }
            }
        }
        for l in (0..nc).rev() {
            let (gb, ga) = ws.grads.split_at_mut(l);
            let input: &[f32] = if l == 0 { x } else { &ws.acts[l - 1] };
            let dinput = if l == 0 { None } else { Some(&mut gb[l - 1]) };
            let (cols, dcols) = (&mut ws.cols, &mut ws.dcols);
            self.conv_backward(l, input, n, &ga[0], dinput, grads, cols, dcols);
            if l > 0 {
                let below = &ws.acts[l - 1];
                for (g, a) in gb[l - 1][..n * self.width_of(l - 1)].iter_mut().zip(below) {
                    if *a <= 0.0 {
                        *g = 0.0;
                    }
                }
            }
        }
    }

    /// Values per input after layer `l` (convolutions, then dense layers).
    fn width_of(&self, l: usize) -> usize {
        let nc = self.shape.convs.len();
        if l < nc {
            let [c, h, w] = self.maps[l + 1];
            c * h * w
        } else {
            self.dense[l - nc + 1]
        }
    }

    fn dense_backward(
        &self,
        j: usize,
        input: &[f32],
        n: usize,
        dout: &[f32],
        mut dinput: Option<&mut Vec<f32>>,
        grads: &mut [f32],
    ) {
        let (din, dw) = (self.dense[j], self.dense[j + 1]);
        let at = self.offsets[self.shape.convs.len() + j];
        let wts = &self.params[at..at + din * dw];
        let (gw, gbias) = grads[at..at + din * dw + dw].split_at_mut(din * dw);
        if let Some(d) = dinput.as_deref_mut() {
            d[..n * din].fill(0.0);
        }
        for b in 0..n {
            let xi = &input[b * din..(b + 1) * din];
            for o in 0..dw {
                let g = dout[b * dw + o];
                gbias[o] += g;
                for (gwi, xv) in gw[o * din..(o + 1) * din].iter_mut().zip(xi) {
                    *gwi += g * xv;
                }
                if let Some(d) = dinput.as_deref_mut() {
                    for (dv, w) in d[b * din..(b + 1) * din]
                        .iter_mut()
                        .zip(&wts[o * din..(o + 1) * din])
                    {
                        *dv += g * w;
                    }
                }
            }
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn conv_backward(
        &self,
        l: usize,
        input: &[f32],
        n: usize,
        dout: &[f32],
        mut dinput: Option<&mut Vec<f32>>,
        grads: &mut [f32],
        cols: &mut [f32],
        dcols: &mut [f32],
    ) {
        let [ci, hi, wi] = self.maps[l];
        let [co, ho, wo] = self.maps[l + 1];
        let (rows, p) = (self.col_rows(l), ho * wo);
        let at = self.offsets[l];
        let wts = &self.params[at..at + co * rows];
        let (gw, gbias) = grads[at..at + co * rows + co].split_at_mut(co * rows);
        let (cols, dcols) = (&mut cols[..rows * p], &mut dcols[..rows * p]);
        if let Some(d) = dinput.as_deref_mut() {
            d[..n * ci * hi * wi].fill(0.0);
        }
        let len = ci * hi * wi;
        for b in 0..n {
            self.im2col(l, &input[b * len..(b + 1) * len], cols);
            let go = &dout[b * co * p..(b + 1) * co * p];
            for (f, gf) in go.chunks_exact(p).enumerate() {
                gbias[f] += gf.iter().sum::<f32>();
                // dW[f, j] += dout[f, :] · cols[j, :].
                for (g, col) in gw[f * rows..(f + 1) * rows]
                    .iter_mut()
                    .zip(cols.chunks_exact(p))
                {
                    *g += dot(gf, col);
                }
            }
            if let Some(d) = dinput.as_deref_mut() {
                // dcols[j, :] = Σ_f W[f, j] · dout[f, :], then back onto the input.
                dcols.fill(0.0);
                for (f, gf) in go.chunks_exact(p).enumerate() {
                    for (&w, dc) in wts[f * rows..(f + 1) * rows]
                        .iter()
                        .zip(dcols.chunks_exact_mut(p))
                    {
                        for (d, &g) in dc.iter_mut().zip(gf) {
                            *d += w * g;
                        }
                    }
                }
                self.col2im(l, dcols, &mut d[b * len..(b + 1) * len]);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::loss;

    fn small_shape() -> CnnShape {
        CnnShape {
            input: [2, 9, 11],
            convs: vec![
                ConvLayer {
                    out: 3,
                    kernel: 3,
                    stride: 2,
                },
                ConvLayer {
                    out: 2,
                    kernel: 2,
                    stride: 1,
                },
            ],
            hidden: vec![5],
            output: 2,
            out: Output::Linear,
        }
    }

    fn inputs(n: usize, len: usize, seed: u64) -> Vec<f32> {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(seed);
        (0..n * len)
            .map(|_| rng.random_range(0.0..1.0f32))
            .collect()
    }

    /// The first convolution of `net` on `x`, the plain way: every output position summed
    /// from its bias over the window in `(channel, ky, kx)` order, then the ReLU.
    fn plain_first_conv(net: &Cnn, x: &[f32]) -> Vec<f32> {
        let c = net.shape.convs[0];
        let [ci, hi, wi] = net.maps[0];
        let [co, ho, wo] = net.maps[1];
        let rows = ci * c.kernel * c.kernel;
        let (wts, bias) = net.params.split_at(co * rows);
        let mut out = vec![0.0f32; co * ho * wo];
        for f in 0..co {
            for y in 0..ho {
                for xo in 0..wo {
                    let mut a = bias[f];
                    let mut j = 0;
                    for ch in 0..ci {
                        for ky in 0..c.kernel {
                            for kx in 0..c.kernel {
                                let at =
                                    ch * hi * wi + (y * c.stride + ky) * wi + xo * c.stride + kx;
                                a += wts[f * rows + j] * x[at];
                                j += 1;
                            }
                        }
                    }
                    out[f * ho * wo + y * wo + xo] = a.max(0.0);
                }
            }
        }
        out
    }

    #[test]
    fn the_convolution_sums_bit_for_bit_as_the_plain_loop() {
        // im2col and the row-by-row product keep each sum's order: window `(ch, ky, kx)`.
        let shape = CnnShape {
            input: [3, 15, 19],
            convs: vec![ConvLayer {
                out: 6,
                kernel: 3,
                stride: 2,
            }],
            hidden: vec![4],
            output: 1,
            out: Output::Linear,
        };
        let net = Cnn::new(shape, 5).unwrap();
        let x = inputs(2, net.input_len(), 9);
        let mut ws = net.workspace(2);
        let mut y = [0.0; 2];
        net.forward(&x, 2, &mut ws, &mut y);
        let len = net.input_len();
        let per = 6 * 7 * 9;
        for b in 0..2 {
            let want = plain_first_conv(&net, &x[b * len..(b + 1) * len]);
            assert_eq!(&ws.acts[0][b * per..(b + 1) * per], &want[..], "input {b}");
        }
    }

    #[test]
    fn shapes_follow_pytorchs_arithmetic() {
        let s = CnnShape::value([4, 46, 95]);
        // (46 − 8) / 4 + 1 = 10, (95 − 8) / 4 + 1 = 22; (10 − 4) / 2 + 1 = 4, (22 − 4) / 2 + 1 = 10.
        assert_eq!(
            s.maps().unwrap(),
            vec![[4, 46, 95], [16, 10, 22], [32, 4, 10]]
        );
        let net = Cnn::new(s, 0).unwrap();
        let shapes: Vec<Vec<usize>> = net.tensors().iter().map(|t| t.0.clone()).collect();
        assert_eq!(
            shapes,
            vec![
                vec![16, 4, 8, 8],
                vec![16],
                vec![32, 16, 4, 4],
                vec![32],
                vec![64, 1280],
                vec![64],
                vec![1, 64],
                vec![1]
            ]
        );
        assert!(CnnShape::value([4, 6, 95]).maps().is_err());
    }

    /// One output by hand: a 1×3×3 input, one 2×2 filter of stride 1, then a dense layer.
    #[test]
    fn forward_by_hand() {
        let shape = CnnShape {
            input: [1, 3, 3],
            convs: vec![ConvLayer {
                out: 1,
                kernel: 2,
                stride: 1,
            }],
            hidden: vec![],
            output: 1,
            out: Output::Linear,
        };
        let mut net = Cnn::new(shape, 0).unwrap();
        // Filter [[1, 0], [0, −1]], bias 0.5; dense weights [1, 2, 3, 4], bias −1.
        net.set_params(&[1.0, 0.0, 0.0, -1.0, 0.5, 1.0, 2.0, 3.0, 4.0, -1.0]);
        let x = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0];
        // Every window gives a − d + 0.5 = −4 + 0.5 < 0: ReLU makes the map 0; out = −1.
        let mut ws = net.workspace(1);
        let mut out = [0.0];
        net.forward(&x, 1, &mut ws, &mut out);
        assert_eq!(out[0], -1.0);
        // Filter [[0, 0], [0, 1]]: windows give d + 0.5 = 5.5, 6.5, 8.5, 9.5.
        net.set_params(&[0.0, 0.0, 0.0, 1.0, 0.5, 1.0, 2.0, 3.0, 4.0, -1.0]);
        net.forward(&x, 1, &mut ws, &mut out);
        assert_eq!(out[0], 5.5 + 2.0 * 6.5 + 3.0 * 8.5 + 4.0 * 9.5 - 1.0);
    }

    /// The analytic gradient of a mean squared error agrees with central finite differences
    /// (in f64 terms, to the precision f32 allows) at every parameter.
    #[test]
    fn gradients_agree_with_finite_differences() {
        let net = Cnn::new(small_shape(), 3).unwrap();
        let n = 3;
        let x = inputs(n, net.input_len(), 9);
        let target = [0.3f32, -0.2, 0.8, 0.1, -0.5, 0.4];
        let loss_of = |net: &Cnn| -> f64 {
            let mut ws = net.workspace(n);
            let mut y = vec![0.0; n * 2];
            net.forward(&x, n, &mut ws, &mut y);
            y.iter()
                .zip(&target)
                .map(|(a, b)| ((a - b) as f64).powi(2))
                .sum::<f64>()
                / (n * 2) as f64
        };
        let mut ws = net.workspace(n);
        let mut y = vec![0.0; n * 2];
        net.forward(&x, n, &mut ws, &mut y);
        let mut dz = vec![0.0; n * 2];
        loss::mse_part(&y, &target, n * 2, &mut dz);
        let mut grads = vec![0.0; net.params().len()];
        net.backward(&x, &mut ws, &dz, &mut grads);
        // Central differences in f32 lose digits, and a step may cross a ReLU's kink: errors
        // are judged against the gradient's scale, and most parameters must agree closely.
        let h = 3e-3f32;
        let scale = grads.iter().fold(0.0f64, |m, g| m.max(g.abs() as f64));
        let (mut worst, mut close) = (0.0f64, 0);
        for i in 0..net.params().len() {
            let mut up = net.clone();
            up.update(|p| p[i] += h);
            let mut down = net.clone();
            down.update(|p| p[i] -= h);
            let numeric = (loss_of(&up) - loss_of(&down)) / (2.0 * h as f64);
            let err = (numeric - grads[i] as f64).abs() / scale;
            worst = worst.max(err);
            close += usize::from(err < 2e-3);
        }
        assert!(scale > 1e-3, "a gradient to check: {scale}");
        assert!(worst < 5e-2, "worst error {worst} of the gradient's scale");
        assert!(
            close * 100 >= 95 * net.params().len(),
            "{close} of {} close",
            net.params().len()
        );
    }

    /// The same net, weights and inputs in PyTorch 2.16 (float64): `Sequential(Conv2d(2, 3, 3,
    /// stride=2), ReLU, Conv2d(3, 2, 2), ReLU, Flatten, Linear(24, 5), ReLU, Linear(5, 2))`,
    /// parameter `i` (in `parameters()` order) `0.4·sin(1.7 i + 0.3)`, input element `k`
    /// `0.5 + 0.5·cos(0.37 k)`, `n = 2`, loss `((y − t)²).mean()` with `t = [[0.3, −0.2],
    /// [0.8, 0.1]]`; the outputs and each tensor's gradient sum as it printed them.
    #[test]
    fn matches_pytorch_on_the_same_weights() {
        let mut net = Cnn::new(small_shape(), 0).unwrap();
        let params: Vec<f32> = (0..220)
            .map(|i| 0.4 * (1.7 * i as f64 + 0.3).sin() as f32)
            .collect();
        assert!(net.set_params(&params));
        let n = 2;
        let x: Vec<f32> = (0..n * 2 * 9 * 11)
            .map(|k| (0.5 + 0.5 * (0.37 * k as f64).cos()) as f32)
            .collect();
        let mut ws = net.workspace(n);
        let mut y = [0.0f32; 4];
        net.forward(&x, n, &mut ws, &mut y);
        let torch_y = [-0.022733086, 0.297524967, -0.061471314, 0.301653982];
        for (a, b) in y.iter().zip(torch_y) {
            assert!((*a as f64 - b).abs() < 1e-6, "{y:?}");
        }
        let t = [0.3f32, -0.2, 0.8, 0.1];
        let mut dz = [0.0f32; 4];
        let l = loss::mse_part(&y, &t, 4, &mut dz);
        assert!((l as f64 - 0.283621222).abs() < 1e-6);
        let mut grads = vec![0.0; 220];
        net.backward(&x, &mut ws, &dz, &mut grads);
        let torch_sums = [
            -0.280387003,
            -0.033064067,
            0.150519692,
            0.088477962,
            -0.210612654,
            -0.045732776,
            -0.154396496,
            -0.242512726,
        ];
        let mut at = 0;
        for ((shape, _), want) in net.tensors().iter().zip(torch_sums) {
            let len: usize = shape.iter().product();
            let sum: f64 = grads[at..at + len].iter().map(|&g| g as f64).sum();
            assert!((sum - want).abs() < 1e-5, "{shape:?}: {sum} vs {want}");
            at += len;
        }
        assert!((grads[219] as f64 - 0.349589474).abs() < 1e-6);
    }

    #[test]
    fn a_batch_is_its_inputs_one_by_one() {
        let net = Cnn::new(small_shape(), 5).unwrap();
        let n = 4;
        let x = inputs(n, net.input_len(), 1);
        let mut ws = net.workspace(n);
        let mut all = vec![0.0; n * 2];
        net.forward(&x, n, &mut ws, &mut all);
        for b in 0..n {
            let mut one = [0.0; 2];
            let len = net.input_len();
            net.forward(&x[b * len..(b + 1) * len], 1, &mut ws, &mut one);
            assert_eq!(&all[b * 2..b * 2 + 2], &one);
        }
    }
}
