//! Finite-difference gradient checks of every layer kind and loss: the analytic gradient of
//! [`Mlp::backward`] against central differences of the loss, computed in f64 by an
//! independent forward pass from the PyTorch-layout weights. Relative error < 1e-3.

use pong_agents::nn::{loss, Mlp, MlpShape, Output};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

#[derive(Clone, Copy, Debug)]
enum Loss {
    Mse,
    MseSelected,
    Bce,
}

/// The net's outputs in f64 (independent of the f32 kernels).
fn forward_f64(net: &Mlp, x: &[f32]) -> Vec<f64> {
    let mut a: Vec<f64> = x.iter().map(|&v| v as f64).collect();
    for l in 0..net.n_layers() {
        let (n_out, n_in) = net.layer_dims(l);
        let (w, b) = (net.weight_out_in(l), net.bias(l));
        let mut z: Vec<f64> = (0..n_out)
            .map(|j| {
                b[j] as f64
                    + (0..n_in)
                        .map(|i| w[j * n_in + i] as f64 * a[i])
                        .sum::<f64>()
            })
            .collect();
        if l + 1 < net.n_layers() {
            z.iter_mut().for_each(|v| *v = v.max(0.0));
        } else if net.shape().out == Output::Sigmoid {
            z.iter_mut().for_each(|v| *v = 1.0 / (1.0 + (-*v).exp()));
        }
        a = z;
    }
    a
}

fn loss_f64(net: &Mlp, x: &[f32], n: usize, t: &[f32], acts: &[usize], kind: Loss) -> f64 {
    let (d, k) = (net.shape().input, net.shape().output);
    let mut total = 0.0;
    for b in 0..n {
        let y = forward_f64(net, &x[b * d..(b + 1) * d]);
        total += match kind {
            Loss::Mse => (y[0] - t[b] as f64).powi(2),
            Loss::MseSelected => (y[acts[b]] - t[b] as f64).powi(2),
            Loss::Bce => {
                let (p, t) = (y[0], t[b] as f64);
                -(t * p.ln() + (1.0 - t) * (1.0 - p).ln())
            }
        };
        let _ = k;
    }
    total / n as f64
}

fn check(shape: MlpShape, kind: Loss, seed: u64) {
    let n = 6;
    let mut net = Mlp::new(shape.clone(), seed);
    let mut rng = Pcg64Mcg::seed_from_u64(seed + 100);
    // Non-zero biases, so that every parameter matters.
    net.update(|params| {
        for p in params {
            *p += rng.random_range(-0.1..0.1);
        }
    });
    let x: Vec<f32> = (0..n * shape.input)
        .map(|_| rng.random_range(0.0..1.0))
        .collect();
    let t: Vec<f32> = (0..n)
        .map(|_| match kind {
            Loss::Bce => rng.random_range(0..2) as f32,
            _ => rng.random_range(-2.0..2.0),
        })
        .collect();
    let acts: Vec<usize> = (0..n).map(|_| rng.random_range(0..shape.output)).collect();

    let mut ws = net.workspace(n);
    let mut y = vec![0.0; n * shape.output];
    net.forward_batch(&x, n, &mut ws, &mut y);
    let mut dz = vec![0.0; n * shape.output];
    let l32 = match kind {
        Loss::Mse => loss::mse(&y, &t, &mut dz),
        Loss::MseSelected => loss::mse_selected(&y, shape.output, &acts, &t, &mut dz),
        Loss::Bce => loss::bce(&y, &t, &mut dz),
    };
    let l64 = loss_f64(&net, &x, n, &t, &acts, kind);
    assert!(
        (l32 as f64 - l64).abs() < 1e-4 * (1.0 + l64.abs()),
        "loss {l32} vs {l64}"
    );
    net.backward(&x, n, &dz, &mut ws);
    let analytic = ws.grads.clone();

    // A small step: the loss is evaluated in f64 and the step actually taken is measured in
    // f64, so the only error left is a ReLU kink crossed, which a small step makes unlikely.
    let h = 1e-4f32;
    let mut worst = 0.0f64;
    for k in 0..net.params().len() {
        let p0 = net.params()[k];
        let (mut plus, mut minus) = (net.clone(), net.clone());
        plus.update(|p| p[k] = p0 + h);
        minus.update(|p| p[k] = p0 - h);
        let step = (plus.params()[k] as f64) - (minus.params()[k] as f64);
        let numeric = (loss_f64(&plus, &x, n, &t, &acts, kind)
            - loss_f64(&minus, &x, n, &t, &acts, kind))
            / step;
        let a = analytic[k] as f64;
        let err = (a - numeric).abs() / (a.abs().max(numeric.abs()) + 1e-4);
        worst = worst.max(err);
        assert!(
            err < 1e-3,
            "{shape:?} {kind:?}: param {k}: analytic {a} vs numeric {numeric}"
        );
    }
    assert!(worst < 1e-3);
}

#[test]
fn value_net_mse() {
    check(MlpShape::new(5, &[64], 1, Output::Linear), Loss::Mse, 1);
}

#[test]
fn deep_net_with_narrow_and_wide_hidden_layers() {
    check(
        MlpShape::new(4, &[16, 5, 12], 1, Output::Linear),
        Loss::Mse,
        2,
    );
}

#[test]
fn q_net_selected_mse_narrow_and_wide_heads() {
    check(
        MlpShape::new(5, &[32], 3, Output::Linear),
        Loss::MseSelected,
        3,
    );
    check(
        MlpShape::new(6, &[16], 9, Output::Linear),
        Loss::MseSelected,
        4,
    );
}

#[test]
fn fail_net_bce() {
    check(MlpShape::new(5, &[24], 1, Output::Sigmoid), Loss::Bce, 5);
}

/// Batched and one-state forward passes against the f64 reference, on nets of every layer
/// kind (tiled, wide, narrow heads; no hidden layer).
#[test]
fn forward_matches_the_f64_reference() {
    for s in [
        MlpShape::new(5, &[64], 1, Output::Linear),
        MlpShape::new(10, &[32, 16], 9, Output::Linear),
        MlpShape::new(5, &[64], 1, Output::Sigmoid),
        MlpShape::new(3, &[], 2, Output::Linear),
    ] {
        let net = Mlp::new(s.clone(), 3);
        let mut ws = net.workspace(7);
        let mut rng = Pcg64Mcg::seed_from_u64(1);
        let x: Vec<f32> = (0..7 * s.input)
            .map(|_| rng.random_range(0.0..1.0))
            .collect();
        let mut out = vec![0.0; 7 * s.output];
        net.forward_batch(&x, 7, &mut ws, &mut out);
        for b in 0..7 {
            let want = forward_f64(&net, &x[b * s.input..(b + 1) * s.input]);
            for (j, w) in want.iter().enumerate() {
                let got = out[b * s.output + j] as f64;
                assert!(
                    (got - w).abs() < 1e-5 * (1.0 + w.abs()),
                    "{s:?}: {got} vs {w}"
                );
            }
            let mut one = vec![0.0; s.output];
            net.forward(&x[b * s.input..(b + 1) * s.input], &mut ws, &mut one);
            assert_eq!(&one[..], &out[b * s.output..(b + 1) * s.output]);
        }
    }
}
