//! `pongsearch bench`: speed of the hot paths, on one core (the calling thread).

// Builds fixed presets and AGENT strings only: nothing a user gives reaches these.
#![allow(clippy::expect_used)]

use crate::args::BenchArgs;
use pong_agents::nn::{loss, Adam, AdamConfig};
use pong_agents::value::general::Slots;
use pong_agents::{Agent, Budget, Leaf, MctsAgent, MctsConfig, Mlp, MlpShape, RolloutAgent};
use pong_agents::{Features, Output, RolloutConfig, ValueNet};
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
    /// What one evaluation of a value network costs, in frames of its game: measured here,
    /// and as search budgets charge it.
    net_eval_frames: Vec<NetCost>,
}

/// One network's evaluation cost in frames of its game.
#[derive(Serialize)]
struct NetCost {
    /// The network and game.
    net: &'static str,
    /// Measured: a state's evaluation in batches of 16 (RR + DVN's leaf batches) over one env
    /// frame, both timed here.
    measured: f64,
    /// Measured in batches of the game's joint actions (an MCTS expansion, a greedy decision).
    measured_expansion: f64,
    /// What a search's budget charges ([`ValueNet::cost`]).
    charged: u64,
}

/// A fresh net of `hidden` widths reading `features` of `game` (the work of a trained one).
fn net_on(game: &Game, hidden: Vec<usize>, features: Features) -> ValueNet {
    let shape = MlpShape {
        input: features.len(game),
        hidden,
        output: 1,
        out: Output::Linear,
    };
    ValueNet::with_features(Mlp::new(shape, 0), game, features, 16)
}

/// `net`'s evaluation of a state of `game` in batches of `batch`, against one frame of `game`.
fn net_cost(secs: f64, what: &'static str, game: &Game, net: ValueNet) -> NetCost {
    let frames = frames_per_s(secs, game);
    NetCost {
        net: what,
        measured: frames / evals_per_s(secs, game, net.clone(), 16),
        measured_expansion: frames / evals_per_s(secs, game, net.clone(), game.n_actions()),
        charged: net.cost(),
    }
}

/// States of `game` a second that `net` evaluates in batches of `batch`.
fn evals_per_s(secs: f64, game: &Game, mut net: ValueNet, batch: usize) -> f64 {
    let mut play = RandomPlay::new(game);
    let states: Vec<State> = (0..1024).map(|_| *play.play(1)).collect();
    let mut out = [0.0f32; 16];
    let mut i = 0;
    rate(secs, (batch * 64) as u64, || {
        for _ in 0..64 {
            let states = &states[(i % 64) * batch..(i % 64 + 1) * batch];
            net.values(game, states, &mut out[..batch]);
            black_box(&out);
            i += 1;
        }
    })
}

/// Frames a second of `game` under random joint actions, reset at each episode's end.
fn frames_per_s(secs: f64, game: &Game) -> f64 {
    let mut play = RandomPlay::new(game);
    const CHUNK: u64 = 1 << 20;
    rate(secs, CHUNK, || {
        black_box(play.play(CHUNK));
    })
}

/// The nets whose evaluation cost `bench` measures: the thesis's DVN on `small` and the
/// general recipe's on `double` and on `double-2ball`.
fn net_costs(secs: f64) -> Vec<NetCost> {
    let small = Game::new(EnvConfig::small()).expect("preset is valid");
    let double = Game::new(EnvConfig::double()).expect("preset is valid");
    let two = Game::new(EnvConfig::double_2ball()).expect("preset is valid");
    let general = |g: &Game| {
        let slots = Slots {
            balls: g.config().balls,
            rackets: g.config().rackets,
        };
        net_on(g, vec![64, 64], Features::General(slots))
    };
    vec![
        net_cost(
            secs,
            "thesis DVN 5→64→1 on small",
            &small,
            net_on(&small, vec![64], Features::Obs),
        ),
        net_cost(secs, "general 64-64 on double", &double, general(&double)),
        net_cost(secs, "general 64-64 on double-2ball", &two, general(&two)),
    ]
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
    frames_per_s(
        secs,
        &Game::new(EnvConfig::small()).expect("preset is valid"),
    )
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
        net_eval_frames: net_costs(args.seconds),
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
    println!("a net evaluation in frames of its game: measured (batches of 16, of an expansion), charged");
    for c in &j.net_eval_frames {
        println!(
            "  {:<34} {:>9.1} {:>6.1} {:>6}",
            c.net, c.measured, c.measured_expansion, c.charged
        );
    }
    if args.json {
        println!("{}", serde_json::to_string(&j)?);
    }
    Ok(())
}
