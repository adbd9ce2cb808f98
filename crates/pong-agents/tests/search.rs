//! Search agents with frame or iteration budgets give identical episodes at 1 and 2 threads,
//! on single and double pong, with and without a value-network leaf.

use pong_agents::eval::{evaluate, EpisodeResult};
use pong_agents::ValueNet;
use pong_agents::{Agent, AgentConfig};
use pong_agents::{GumbelAgent, Leaf, MctsAgent, RolloutAgent};
use pong_agents::{Mlp, MlpShape, Output};
use pong_env::{EnvConfig, Game};

fn leaf(game: &Game, dvn: bool) -> Leaf {
    if !dvn {
        return Leaf::Zero;
    }
    let shape = MlpShape {
        input: game.obs_len(),
        hidden: vec![16],
        output: 1,
        out: Output::Linear,
    };
    let (lo, hi) = game.obs_bounds();
    Leaf::Dvn(Box::new(ValueNet::new(Mlp::new(shape, 5), lo, hi, 1)))
}

fn episodes(game: &Game, spec: &str, dvn: bool, threads: usize) -> Vec<EpisodeResult> {
    let spec = AgentConfig::parse(spec).unwrap();
    let make = || -> Box<dyn Agent> {
        match &spec {
            AgentConfig::Rollout(r) | AgentConfig::RolloutDvn(r) => {
                Box::new(RolloutAgent::new(r.search.clone(), leaf(game, dvn)))
            }
            AgentConfig::Gumbel(g) | AgentConfig::GumbelDvn(g) => {
                Box::new(GumbelAgent::new(g.clone(), leaf(game, dvn)))
            }
            AgentConfig::Mcts(m) | AgentConfig::MctsDvn(m) => {
                Box::new(MctsAgent::new(m.search.clone(), leaf(game, dvn)))
            }
            other => panic!("not a search agent: {other}"),
        }
    };
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    let r = pool.install(|| evaluate(game, make, 6, 40, &|| {}));
    r.episodes
        .into_iter()
        .map(|e| EpisodeResult { wall_s: 0.0, ..e })
        .collect()
}

#[test]
fn frame_and_iteration_budgets_are_thread_independent() {
    for cfg in [
        EnvConfig {
            hit_cap: 3,
            ..EnvConfig::small()
        },
        EnvConfig {
            hit_cap: 3,
            ..EnvConfig::double()
        },
    ] {
        let game = Game::new(cfg).unwrap();
        for (spec, dvn) in [
            ("rollout:horizon=10,budget=300frames", false),
            ("rollout-dvn:horizon=4,budget=200frames", true),
            ("mcts:budget=30iters", false),
            ("mcts-dvn:budget=30iters,reuse=true,norm=true", true),
            ("gumbel:horizon=10,budget=300frames", false),
            ("gumbel-dvn:horizon=4,budget=40iters,k=4", true),
        ] {
            let one = episodes(&game, spec, dvn, 1);
            let two = episodes(&game, spec, dvn, 2);
            assert_eq!(one, two, "{spec}");
            assert!(one.iter().all(|e| e.sim_frames > 0), "{spec}");
        }
    }
}
