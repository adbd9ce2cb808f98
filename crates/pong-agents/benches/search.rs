//! `cargo bench -p pong-agents --bench search`: RR frames and MCTS iterations per second on
//! one core from a mid-game `small` state (docs/speed.md).
use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use pong_agents::ValueNet;
use pong_agents::{Agent, Budget, MctsConfig, RolloutConfig};
use pong_agents::{Leaf, MctsAgent, RolloutAgent};
use pong_agents::{Mlp, MlpShape};
use pong_env::{oracle, EnvConfig, Game, State};
use std::hint::black_box;

fn mid_game(game: &Game) -> State {
    let mut s = game.reset(0);
    for _ in 0..50 {
        let a = oracle::oracle_action(game, &s);
        game.step(&mut s, a);
    }
    s
}

fn dvn_leaf(game: &Game) -> Leaf {
    let shape = MlpShape::thesis_value(5);
    let (lo, hi) = game.obs_bounds();
    Leaf::Dvn(Box::new(ValueNet::new(Mlp::new(shape, 0), lo, hi, 1)))
}

fn bench(c: &mut Criterion) {
    let game = Game::new(EnvConfig::small()).unwrap();
    let s = mid_game(&game);
    let mut g = c.benchmark_group("search");
    g.throughput(Throughput::Elements(20_000));
    let cfg = RolloutConfig::new(20, Budget::Frames(20_000));
    let mut rr = RolloutAgent::new(cfg, Leaf::Zero);
    rr.reset(&game, 0);
    g.bench_function("rollout_20000_frames", |b| {
        b.iter(|| black_box(rr.search(&game, &s)))
    });
    for (name, iters, leaf) in [
        ("mcts_1000_iters_trivial_leaf", 1000u64, Leaf::Trivial),
        ("mcts_1000_iters_dvn_leaf", 1000, dvn_leaf(&game)),
        ("mcts_100000_iters_trivial_leaf", 100_000, Leaf::Trivial),
    ] {
        g.throughput(Throughput::Elements(iters));
        let mut m = MctsAgent::new(MctsConfig::new(Budget::Count(iters)), leaf);
        m.reset(&game, 0);
        g.bench_function(name, |b| b.iter(|| black_box(m.search(&game, &s))));
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
