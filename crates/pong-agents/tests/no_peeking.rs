//! No fair agent reads the wind to come (docs/game.md §1.8): from the same state, with the same
//! seed, every agent makes the same decisions whatever the episode's noise — until the two
//! episodes' states part, which they do (the noise is real). Only the clairvoyant bound, which
//! is handed the noise, may decide otherwise.

use pong_agents::search::GumbelPrior;
use pong_agents::{Agent, Budget, ClairvoyantAgent, DqnAgent, GreedyAgent, GumbelAgent};
use pong_agents::{GumbelConfig, Leaf, MctsAgent, MctsConfig, Mlp, MlpShape, OracleAgent};
use pong_agents::{Output, RandomAgent, RolloutAgent, RolloutConfig, SlackAgent, Ties, ValueNet};
use pong_env::{Env, EnvConfig, Game, Noise};

/// A random net on `game`'s observation with `outputs` outputs.
fn net(game: &Game, outputs: usize, seed: u64) -> ValueNet {
    let shape = MlpShape {
        input: game.obs_len(),
        hidden: vec![8],
        output: outputs,
        out: Output::Linear,
    };
    let (lo, hi) = game.obs_bounds();
    ValueNet::new(Mlp::new(shape, seed), lo, hi, 1)
}

/// Every agent kind, by name (planners with and without a network).
fn agents(game: &Game) -> Vec<(&'static str, Box<dyn Agent>)> {
    let budget = Budget::Frames(400);
    let dvn = || Leaf::Dvn(Box::new(net(game, 1, 3)));
    let mut gumbel_greedy = GumbelConfig::new(budget);
    gumbel_greedy.prior = GumbelPrior::Greedy;
    vec![
        ("random", Box::new(RandomAgent::default())),
        ("oracle", Box::new(OracleAgent::default())),
        ("slack", Box::new(SlackAgent::new(Ties::Random))),
        (
            "greedy",
            Box::new(GreedyAgent::new(net(game, 1, 3), 0.99, Ties::Random)),
        ),
        (
            "dqn",
            Box::new(DqnAgent::new(net(game, game.n_actions(), 4), Ties::Random)),
        ),
        (
            "rollout",
            Box::new(RolloutAgent::new(
                RolloutConfig::new(20, budget),
                Leaf::Zero,
            )),
        ),
        (
            "rollout-dvn",
            Box::new(RolloutAgent::new(RolloutConfig::new(20, budget), dvn())),
        ),
        (
            "mcts",
            Box::new(MctsAgent::new(MctsConfig::new(budget), Leaf::Zero)),
        ),
        (
            "mcts-dvn",
            Box::new(MctsAgent::new(MctsConfig::new(budget), dvn())),
        ),
        (
            "gumbel",
            Box::new(GumbelAgent::new(GumbelConfig::new(budget), Leaf::Zero)),
        ),
        (
            "gumbel-dvn",
            Box::new(GumbelAgent::new(gumbel_greedy, dvn())),
        ),
    ]
}

/// The decisions `agent` makes in the episode of seed `seed` played under `noise`, up to
/// `frames` frames, and the states it saw.
fn play(
    game: &Game,
    agent: &mut dyn Agent,
    seed: u64,
    noise: Noise,
    frames: usize,
) -> Vec<(pong_env::State, usize)> {
    let mut env = Env::new(game.config().clone()).unwrap();
    env.reset_with_noise(seed, noise);
    agent.reset(game, seed);
    agent.foresee(&noise);
    let mut out = Vec::new();
    for _ in 0..frames {
        let s = env.state;
        let a = agent.act(game, &s);
        out.push((s, a));
        if env.step(a).done() {
            break;
        }
    }
    out
}

#[test]
fn fair_agents_decide_the_same_whatever_the_wind_to_come() {
    for preset in ["small-windy", "double-2ball-windy"] {
        let game = Game::new(EnvConfig::preset(preset).unwrap()).unwrap();
        let (mut parted, mut compared) = (0, 0);
        for (name, mut agent) in agents(&game) {
            for seed in 11u64..15 {
                let a = play(&game, agent.as_mut(), seed, Noise::with_key(1), 120);
                let b = play(&game, agent.as_mut(), seed, Noise::with_key(2), 120);
                // Decisions agree for as long as the states do.
                for ((sa, da), (sb, db)) in a.iter().zip(&b) {
                    if sa != sb {
                        parted += 1;
                        break;
                    }
                    assert_eq!(
                        da, db,
                        "{name} on {preset}, seed {seed}: peeked at the wind"
                    );
                    compared += 1;
                }
            }
        }
        assert!(
            parted > 10,
            "{preset}: the two winds never parted the episodes"
        );
        assert!(compared > 400, "{preset}: {compared} decisions compared");
    }
}

#[test]
fn the_clairvoyant_sees_the_wind_and_the_fair_oracle_does_not() {
    // On a windy game the clairvoyant plans on the realised wind: over some episodes it
    // decides otherwise than the oracle from the same states, and it misses less.
    let game = Game::new(EnvConfig::preset("small-windy").unwrap()).unwrap();
    let (mut seer, mut fair) = (0u64, 0u64);
    for seed in 0..20u64 {
        let noise = Noise::of_episode(seed);
        let episode = |agent: &mut dyn Agent| {
            let mut env = Env::new(game.config().clone()).unwrap();
            env.reset_with_noise(seed, noise);
            agent.reset(&game, seed);
            agent.foresee(&noise);
            while !env.step(agent.act(&game, &env.state)).done() {}
            env.state.hits
        };
        seer += episode(&mut ClairvoyantAgent::default());
        fair += episode(&mut OracleAgent::default());
    }
    assert!(seer > fair, "clairvoyant {seer} hits, oracle {fair}");
}
