//! `cargo bench -p pong-agents`: the tiny MLP's hot paths on the thesis's 5→64→1 value net
//! (docs/speed.md): single-state forward, batched forward, backward, a whole training step.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use pong_agents::nn::{loss, Adam, AdamConfig, Mlp, MlpShape};
use std::hint::black_box;

const B: usize = 500;

fn net() -> Mlp {
    Mlp::new(MlpShape::thesis_value(5), 0)
}

fn inputs(n: usize) -> Vec<f32> {
    (0..n)
        .map(|i| ((i * 7919) % 1000) as f32 / 1000.0)
        .collect()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("mlp_5_64_1");
    let mut net = net();
    let mut ws = net.workspace(B);
    let x = inputs(5 * B);
    let t = inputs(B);
    let (mut y, mut dz) = (vec![0.0; B], vec![0.0; B]);
    g.bench_function("forward_one", |b| {
        b.iter(|| black_box(net.value(black_box(&x[..5]), &mut ws)))
    });
    g.throughput(Throughput::Elements(B as u64));
    g.bench_function("forward_batch_500", |b| {
        b.iter(|| net.forward_batch(black_box(&x), B, &mut ws, &mut y))
    });
    net.forward_batch(&x, B, &mut ws, &mut y);
    loss::mse(&y, &t, &mut dz);
    g.bench_function("backward_batch_500", |b| {
        b.iter(|| net.backward(black_box(&x), B, &dz, &mut ws))
    });
    let mut adam = Adam::new(AdamConfig::default(), net.params().len());
    g.bench_function("train_step_500", |b| {
        b.iter(|| {
            net.forward_batch(&x, B, &mut ws, &mut y);
            loss::mse(&y, &t, &mut dz);
            net.backward(&x, B, &dz, &mut ws);
            net.update(|p| adam.step(p, &ws.grads));
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
