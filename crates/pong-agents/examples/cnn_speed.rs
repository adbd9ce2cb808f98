//! Forward and training-step time of the pixel value net (`CnnShape::value` on `small`'s
//! default pixels, 4×46×95), for comparison with PyTorch on the same shapes
//! (`crates/pong-py/benches/cnn_speed.py`), run one after the other on one core.
//!
//! `cargo run --release -p pong-agents --example cnn_speed`

use pong_agents::nn::{loss, Adam, AdamConfig, Cnn, CnnShape};
use std::time::Instant;

fn main() {
    let net = Cnn::new(CnnShape::value([4, 46, 95]), 0).expect("shape");
    let len = net.input_len();
    for batch in [1usize, 32, 256] {
        let x: Vec<f32> = (0..batch * len)
            .map(|k| ((k * 7919) % 256) as f32 / 255.0)
            .collect();
        let mut ws = net.workspace(batch);
        let mut y = vec![0.0; batch];
        let reps = (2048 / batch).max(8);
        net.forward(&x, batch, &mut ws, &mut y);
        let t = Instant::now();
        for _ in 0..reps {
            net.forward(&x, batch, &mut ws, &mut y);
        }
        let fwd = t.elapsed().as_secs_f64() / reps as f64;
        let mut train = net.clone();
        let mut adam = Adam::new(AdamConfig::default(), train.params().len());
        let mut grads = vec![0.0; train.params().len()];
        let target = vec![0.5f32; batch];
        let mut dz = vec![0.0; batch];
        let step = |train: &mut Cnn,
                    adam: &mut Adam,
                    grads: &mut Vec<f32>,
                    ws: &mut _,
                    y: &mut Vec<f32>,
                    dz: &mut Vec<f32>| {
            train.forward(&x, batch, ws, y);
            loss::mse(y, &target, dz);
            grads.fill(0.0);
            train.backward(&x, ws, dz, grads);
            train.update(|p| adam.step(p, grads));
        };
        step(&mut train, &mut adam, &mut grads, &mut ws, &mut y, &mut dz);
        let reps = (512 / batch).max(4);
        let t = Instant::now();
        for _ in 0..reps {
            step(&mut train, &mut adam, &mut grads, &mut ws, &mut y, &mut dz);
        }
        let stp = t.elapsed().as_secs_f64() / reps as f64;
        println!(
            "batch {batch:>3}: forward {:>9.1} us ({:.1} us a state), train step {:>9.1} us",
            fwd * 1e6,
            fwd * 1e6 / batch as f64,
            stp * 1e6
        );
    }
}
