//! A batch in two fixed halves on two threads (a [`Pair`]). The split does not depend on
//! the number of threads (one thread runs both halves in turn), so the results are the same at
//! any thread count; they differ from a one-piece batch only in the order gradients are summed.

use super::pair::{join2, Pair};
use super::{Mlp, Workspace};

/// Workspaces for the two halves of batches of up to `capacity` rows.
#[derive(Clone, Debug)]
pub(crate) struct SplitWorkspace {
    halves: [Workspace; 2],
    /// Summed gradient of the whole batch, laid out as [`Mlp::params`].
    pub(crate) grads: Vec<f32>,
}

fn halves(n: usize) -> (usize, usize) {
    (n / 2, n - n / 2)
}

impl SplitWorkspace {
    /// Workspaces for `net` and batches of up to `capacity` rows.
    pub(crate) fn new(net: &Mlp, capacity: usize) -> Self {
        let (_, big) = halves(capacity);
        SplitWorkspace {
            halves: [net.workspace(big), net.workspace(big)],
            grads: vec![0.0; net.params().len()],
        }
    }

    /// Forward pass of `n` rows of `x` into `out`, half on each thread.
    pub(crate) fn forward(
        &mut self,
        pair: Option<&mut Pair>,
        net: &Mlp,
        x: &[f32],
        n: usize,
        out: &mut [f32],
    ) {
        let (d, k) = (net.shape().input, net.shape().output);
        let (na, nb) = halves(n);
        let (xa, xb) = x[..n * d].split_at(na * d);
        let (oa, ob) = out[..n * k].split_at_mut(na * k);
        let [wa, wb] = &mut self.halves;
        join2(
            pair,
            || net.forward_batch(xa, na, wa, oa),
            || net.forward_batch(xb, nb, wb, ob),
        );
    }

    /// Forward pass, loss and backward pass of `n` rows, half on each thread, the gradient of the
    /// whole batch summed into `self.grads`. `loss(y, rows, dz)` gets a half's outputs and the
    /// range of its rows in the batch, writes `∂L/∂z` for them (scaled for the whole batch) and
    /// returns that half's share of the loss.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn loss_and_grad<L>(
        &mut self,
        pair: Option<&mut Pair>,
        net: &Mlp,
        x: &[f32],
        n: usize,
        y: &mut [f32],
        dz: &mut [f32],
        loss: L,
    ) -> f32
    where
        L: Fn(&[f32], std::ops::Range<usize>, &mut [f32]) -> f32 + Sync,
    {
        let (d, k) = (net.shape().input, net.shape().output);
        let (na, _) = halves(n);
        let (xa, xb) = x[..n * d].split_at(na * d);
        let (ya, yb) = y[..n * k].split_at_mut(na * k);
        let (da, db) = dz[..n * k].split_at_mut(na * k);
        let [wa, wb] = &mut self.halves;
        let half = |x: &[f32],
                    rows: std::ops::Range<usize>,
                    ws: &mut Workspace,
                    y: &mut [f32],
                    dz: &mut [f32]| {
            let m = rows.len();
            net.forward_batch(x, m, ws, y);
            let l = loss(y, rows, dz);
            net.backward(x, m, dz, ws);
            l
        };
        let (la, lb) = join2(
            pair,
            || half(xa, 0..na, wa, ya, da),
            || half(xb, na..n, wb, yb, db),
        );
        for ((g, a), b) in self.grads.iter_mut().zip(&wa.grads).zip(&wb.grads) {
            *g = a + b;
        }
        la + lb
    }
}
