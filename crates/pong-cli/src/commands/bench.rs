//! `pongsearch bench`: speed of the hot paths, on one core (the calling thread).

// Builds fixed presets and AGENT strings only: nothing a user gives reaches these.
#![allow(clippy::expect_used)]

use crate::args::BenchArgs;
use pong_agents::nn::{loss, Adam, AdamConfig};
use pong_agents::{Agent, Budget, Leaf, MctsAgent, MctsConfig, Mlp, MlpShape, RolloutAgent};
use pong_agents::{RolloutConfig, ValueNet};
use pong_env::bench::{random_actions, vec_steps, RandomPlay};
use pong_env::{EnvConfig, Game, State, VecEnv};
use rand::{RngExt, SeedableRng};
use serde::Serialize;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// The `--json` summary.
#[derive(Serialize)]
struct BenchJson {
    env_steps_per_s: f64,
    vec_env_steps_per_s: f64,
    rollout_frames_per_s: f64,
    mlp_forward_ns: f64,
    mlp_batch_forward_ns_per_state: f64,
    train_step_us: f64,
    mcts_iters_per_s: f64,
    mcts_dvn_iters_per_s: f64,
    /// The trivial-leaf MCTS at 100 000 iterations a decision.
    mcts_iters_per_s_100k: f64,
}

/// A mid-game `small` state: seed 0 after 50 oracle frames.
fn mid_game(game: &Game) -> State {
    let mut s = game.reset(0);
    for _ in 0..50 {
        let a = pong_env::oracle::oracle_action(game, &s);
        game.step(&mut s, a);
    }
    s
}

/// Frames per second simulated inside RR (horizon 20, 20 000-frame budget per decision).
pub fn rollout_frames_per_s(secs: f64) -> f64 {
    let game = Game::new(EnvConfig::small()).expect("preset is valid");
    let s = mid_game(&game);
    let cfg = RolloutConfig::new(20, Budget::Frames(20_000));
    let mut agent = RolloutAgent::new(cfg, Leaf::Zero);
    agent.reset(&game, 0);
    rate(secs, 20_000, || {
        black_box(agent.search(&game, &s));
    })
}

/// MCTS iterations per second from a mid-game state at `iters` iterations a decision.
pub fn mcts_iters_per_s(secs: f64, iters: u64, leaf: Leaf) -> f64 {
    let game = Game::new(EnvConfig::small()).expect("preset is valid");
    let s = mid_game(&game);
    let mut agent = MctsAgent::new(MctsConfig::new(Budget::Count(iters)), leaf);
    agent.reset(&game, 0);
    rate(secs, iters, || {
        black_box(agent.search(&game, &s));
    })
}

/// Runs `chunk` (which does `work` units) repeatedly for about `secs`; units per second.
fn rate(secs: f64, work: u64, mut chunk: impl FnMut()) -> f64 {
    chunk(); // warm-up
    let budget = Duration::from_secs_f64(secs);
    let start = Instant::now();
    let mut done = 0u64;
    while start.elapsed() < budget {
        chunk();
        done += work;
    }
    done as f64 / start.elapsed().as_secs_f64()
}

/// One env on `small`, random actions, through the public step API; resets on episode end.
pub fn env_steps_per_s(secs: f64) -> f64 {
    let game = Game::new(EnvConfig::small()).expect("preset is valid");
    let mut play = RandomPlay::new(&game);
    const CHUNK: u64 = 1 << 20;
    rate(secs, CHUNK, || {
        black_box(play.play(CHUNK));
    })
}

/// 1024 envs on `small` in the vector env, random actions (pre-drawn), with auto-reset.
pub fn vec_env_steps_per_s(secs: f64) -> f64 {
    const N: usize = 1024;
    let mut v = VecEnv::new(EnvConfig::small(), N, 0).expect("preset is valid");
    let actions = random_actions(N, 3);
    rate(secs, (N * 256) as u64, || {
        vec_steps(&mut v, &actions, 256);
        black_box(v.rewards());
    })
}

fn value_net() -> Mlp {
    Mlp::new(MlpShape::thesis_value(5), 0)
}

/// The DVN leaf of the benchmarks: a fresh 5→64→1 net (the same work as a trained one).
fn dvn_leaf() -> Leaf {
    let game = Game::new(EnvConfig::small()).expect("preset is valid");
    let (lo, hi) = game.obs_bounds();
    Leaf::Dvn(Box::new(ValueNet::new(value_net(), lo, hi, 1)))
}

fn random_inputs(n: usize) -> Vec<f32> {
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
    (0..n).map(|_| rng.random_range(0.0..1.0)).collect()
}

/// Nanoseconds per single-state forward of the thesis's 5→64→1 value net.
pub fn mlp_forward_ns(secs: f64) -> f64 {
    let net = value_net();
    let mut ws = net.workspace(1);
    let x = random_inputs(5 * 64);
    const CHUNK: u64 = 1 << 14;
    let per_s = rate(secs, CHUNK, || {
        let mut acc = 0.0;
        for i in 0..CHUNK as usize {
            acc += net.value(&x[(i % 64) * 5..(i % 64) * 5 + 5], &mut ws);
        }
        black_box(acc);
    });
    1e9 / per_s
}

/// Nanoseconds per state of a batch-500 forward.
pub fn mlp_batch_forward_ns_per_state(secs: f64) -> f64 {
    const B: usize = 500;
    let net = value_net();
    let mut ws = net.workspace(B);
    let x = random_inputs(5 * B);
    let mut out = vec![0.0; B];
    let per_s = rate(secs, B as u64, || {
        net.forward_batch(&x, B, &mut ws, &mut out);
        black_box(&out);
    });
    1e9 / per_s
}

/// Microseconds per DVN training step: batch-500 forward, MSE, backward and Adam.
pub fn train_step_us(secs: f64) -> f64 {
    const B: usize = 500;
    let mut net = value_net();
    let mut ws = net.workspace(B);
    let mut adam = Adam::new(AdamConfig::default(), net.params().len());
    let x = random_inputs(5 * B);
    let t = random_inputs(B);
    let (mut y, mut dz) = (vec![0.0; B], vec![0.0; B]);
    let per_s = rate(secs, 1, || {
        net.forward_batch(&x, B, &mut ws, &mut y);
        loss::mse(&y, &t, &mut dz);
        net.backward(&x, B, &dz, &mut ws);
        net.update(|p| adam.step(p, &ws.grads));
    });
    1e6 / per_s
}

pub fn run(args: BenchArgs) -> anyhow::Result<()> {
    if !(args.seconds > 0.0 && args.seconds <= 3600.0) {
        return Err(crate::error::bad(format!(
            "--seconds must be a number of seconds above 0 and at most 3600, got {}",
            args.seconds
        )));
    }
    let j = BenchJson {
        env_steps_per_s: env_steps_per_s(args.seconds),
        vec_env_steps_per_s: vec_env_steps_per_s(args.seconds),
        rollout_frames_per_s: rollout_frames_per_s(args.seconds),
        mlp_forward_ns: mlp_forward_ns(args.seconds),
        mlp_batch_forward_ns_per_state: mlp_batch_forward_ns_per_state(args.seconds),
        train_step_us: train_step_us(args.seconds),
        mcts_iters_per_s: mcts_iters_per_s(args.seconds, 1000, Leaf::Trivial),
        mcts_dvn_iters_per_s: mcts_iters_per_s(args.seconds, 1000, dvn_leaf()),
        mcts_iters_per_s_100k: mcts_iters_per_s(args.seconds, 100_000, Leaf::Trivial),
    };
    println!("one core; env figures on the small preset with random actions");
    let rows = [
        ("env steps/s (one env)", j.env_steps_per_s / 1e6, "M"),
        (
            "env steps/s (vector env, 1024)",
            j.vec_env_steps_per_s / 1e6,
            "M",
        ),
        (
            "RR frames/s (horizon 20)",
            j.rollout_frames_per_s / 1e6,
            "M",
        ),
        (
            "MCTS iters/s (1000/decision, -|c-x|/W)",
            j.mcts_iters_per_s / 1e6,
            "M",
        ),
        (
            "MCTS iters/s (100000/decision)",
            j.mcts_iters_per_s_100k / 1e6,
            "M",
        ),
        (
            "MCTS+DVN iters/s (1000/decision)",
            j.mcts_dvn_iters_per_s / 1e6,
            "M",
        ),
        ("MLP 5→64→1 forward, one state", j.mlp_forward_ns, "ns"),
        (
            "MLP batch-500 forward, per state",
            j.mlp_batch_forward_ns_per_state,
            "ns",
        ),
        ("DVN train step (batch 500)", j.train_step_us, "µs"),
    ];
    for (what, v, unit) in rows {
        println!("{what:<36} {v:>9.1} {unit}");
    }
    if args.json {
        println!("{}", serde_json::to_string(&j)?);
    }
    Ok(())
}
