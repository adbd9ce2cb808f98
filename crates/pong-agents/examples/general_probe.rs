//! Trains the general recipe on one env and evaluates the kept and the final nets greedily.
//!
//!     cargo run --release -p pong-agents --example general_probe -- small 50000 1 [key=value …]
//!
//! Keys are fields of `GeneralConfig` (numbers only) — for trying settings quickly.

use pong_agents::learn::general::{GeneralConfig, GeneralTrainer, Source};
use pong_agents::learn::Trainer;
use pong_agents::value::general::gamma_per_frame;
use pong_agents::value::ValueNet;
use pong_agents::{evaluate, Mlp};
use pong_agents::{GreedyAgent, Ties};
use pong_env::{EnvConfig, Game};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let env = EnvConfig::from_arg(&args[1]).expect("env");
    let mut cfg = GeneralConfig {
        frames: args[2].parse().expect("frames"),
        seed: args[3].parse().expect("seed"),
        ..GeneralConfig::default()
    };
    let mut json = serde_json::to_value(&cfg).unwrap();
    for kv in &args[4..] {
        let (k, v) = kv.split_once('=').expect("key=value");
        json[k] = serde_json::from_str(v).expect("value");
    }
    cfg = serde_json::from_value(json).expect("config");
    let start = Instant::now();
    let mut t = GeneralTrainer::new(Source::Env(env.clone()), &cfg).expect("trainer");
    let features = t.features();
    while !t.is_done() {
        t.train_until_episode();
    }
    let evals: Vec<(u64, f64)> = t.evals().iter().map(|e| (e.frames, e.mean_hits)).collect();
    let out = t.finish();
    let wall = start.elapsed().as_secs_f64();
    println!(
        "trained {} frames, {} episodes, {} grad steps in {wall:.1} s",
        out.frames,
        out.metrics.len(),
        out.grad_steps
    );
    println!("validations: {evals:?}");
    let game = Game::new(env.clone()).unwrap();
    let gamma = gamma_per_frame(&env, cfg.gamma_unit);
    let eval = |net: &Mlp| {
        let v = ValueNet::with_features(net.clone(), &game, features, 1);
        let agent = GreedyAgent::new(v, gamma, Ties::Random);
        let r = evaluate(&game, || Box::new(agent.clone()), 100, 1_000_000, &|| {});
        (r.mean_hits, r.at_cap)
    };
    let (bh, bc) = eval(&out.best);
    let (lh, lc) = eval(&out.last);
    println!("greedy on 100 episodes (seeds 1e6…): kept {bh:.2} ({:.0}% at cap), final {lh:.2} ({:.0}% at cap)", bc * 100.0, lc * 100.0);
}
