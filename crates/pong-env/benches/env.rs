//! `cargo bench -p pong-env`: env frames per second on `small` with random actions, for one
//! env through the public step API and for the vector env (docs/speed.md), and for
//! each other vector-env kernel's game shape (rackets × balls) with 1024 envs.
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use pong_env::bench::{random_actions, vec_steps, RandomPlay};
use pong_env::{EnvConfig, Game, VecEnv};
use std::hint::black_box;

const FRAMES: u64 = 100_000;

fn single(c: &mut Criterion) {
    let game = Game::new(EnvConfig::small()).unwrap();
    let mut g = c.benchmark_group("env");
    g.throughput(Throughput::Elements(FRAMES));
    g.bench_function("step_small_random", |b| {
        let mut play = RandomPlay::new(&game);
        b.iter(|| {
            black_box(play.play(FRAMES));
        })
    });
    for n in [64usize, 1024, 4096] {
        let mut v = VecEnv::new(EnvConfig::small(), n, 0).unwrap();
        let actions = random_actions(n, 3);
        let steps = FRAMES / n as u64 + 1;
        g.throughput(Throughput::Elements(steps * n as u64));
        g.bench_function(format!("vec_step_small_random_{n}"), |b| {
            b.iter(|| {
                vec_steps(&mut v, &actions, steps as usize);
                black_box(v.rewards());
            })
        });
        // What a Python step of the vector env asks of Rust: the step and the observations.
        let mut obs = vec![0.0f32; n * 5];
        g.bench_function(format!("vec_step_observe_small_random_{n}"), |b| {
            b.iter(|| {
                for t in 0..steps as usize {
                    v.step(&actions[t % actions.len()]);
                    v.observe(&mut obs);
                }
                black_box(&obs);
            })
        });
    }
    g.finish();
}

/// A game of `m` rackets and `k` balls on `small`'s field, widened so that the rackets start
/// apart.
fn shape(m: usize, k: usize) -> EnvConfig {
    EnvConfig {
        rackets: m,
        balls: k,
        width: 380.0 + 100.0 * (m as f64 - 1.0),
        ..EnvConfig::small()
    }
}

/// One bench per kernel: the fused one-ball kernel for each number of rackets, and the phased
/// kernel of games with several balls; also the scalar step of the same shapes.
fn shapes(c: &mut Criterion) {
    let mut g = c.benchmark_group("shapes");
    let n = 1024;
    let steps = FRAMES / n as u64 + 1;
    for (m, k) in [(2, 1), (3, 1), (4, 1), (1, 2), (2, 2), (4, 4)] {
        let cfg = shape(m, k);
        let game = Game::new(cfg.clone()).unwrap();
        let n_actions = game.n_actions() as u32;
        let mut v = VecEnv::new(cfg, n, 0).unwrap();
        let actions = random_actions(n, n_actions);
        g.throughput(Throughput::Elements(steps * n as u64));
        g.bench_function(format!("vec_step_{m}r{k}b_{n}"), |b| {
            b.iter(|| {
                vec_steps(&mut v, &actions, steps as usize);
                black_box(v.rewards());
            })
        });
        g.throughput(Throughput::Elements(FRAMES));
        g.bench_function(format!("step_{m}r{k}b"), |b| {
            let mut play = RandomPlay::new(&game);
            b.iter(|| {
                black_box(play.play(FRAMES));
            })
        });
    }
    g.finish();
}

criterion_group!(benches, single, shapes);
criterion_main!(benches);
