//! No decision spends more than its budget: for every planner, with and without a value network
//! and fail-state pruning, on games of 1–4 rackets and 1–4 balls, from random states, a frame
//! budget (or a multiple of greedy's work) bounds a decision's frames plus its network
//! evaluations at their cost in frames, and an iteration budget bounds its playouts or
//! iterations.

use pong_agents::search::{GumbelPrior, Pruner};
use pong_agents::{Agent, Budget, GumbelAgent, GumbelConfig, Leaf, MctsAgent, MctsConfig};
use pong_agents::{Mlp, MlpShape, Output, RolloutAgent, RolloutConfig, ValueNet, Work};
use pong_env::{EnvConfig, Game, State, MAX_BALLS, MAX_RACKETS};
use proptest::prelude::*;

/// `small`'s field widened to `m` rackets and `k` balls.
fn game(m: usize, k: usize) -> Game {
    Game::new(EnvConfig {
        rackets: m,
        balls: k,
        width: 160.0 * (m + 1) as f64,
        ..EnvConfig::small()
    })
    .expect("a valid config")
}

/// A random net on `game`'s observation (`sigmoid` for a fail-state net).
fn net(game: &Game, hidden: usize, sigmoid: bool, seed: u64) -> ValueNet {
    let shape = MlpShape {
        input: game.obs_len(),
        hidden: vec![hidden],
        output: 1,
        out: if sigmoid {
            Output::Sigmoid
        } else {
            Output::Linear
        },
    };
    let (lo, hi) = game.obs_bounds();
    ValueNet::new(Mlp::new(shape, seed), lo, hi, 1)
}

/// The planners under test: 0–1 RR, 2–3 RR pruning at the root and everywhere, 4–5 MCTS,
/// 6 MCTS pruning, 7–8 Gumbel, 9 Gumbel with the greedy prior; odd ones (and 2, 3, 6) with a
/// value network.
const PLANNERS: usize = 10;

/// A planner under test, kept concrete to read its playouts or iterations.
#[allow(clippy::large_enum_variant)]
enum Planner {
    Rollout(RolloutAgent),
    Mcts(MctsAgent),
    Gumbel(GumbelAgent),
}

impl Planner {
    fn agent(&mut self) -> &mut dyn Agent {
        match self {
            Planner::Rollout(a) => a,
            Planner::Mcts(a) => a,
            Planner::Gumbel(a) => a,
        }
    }
    /// Its cheapest decision on `game`.
    fn cheapest(&self, game: &Game) -> u64 {
        match self {
            Planner::Rollout(a) => a.cheapest(game),
            Planner::Mcts(a) => a.cheapest(game),
            Planner::Gumbel(a) => a.cheapest(game),
        }
    }
    /// Playouts or iterations of its last decision.
    fn count(&self) -> u64 {
        match self {
            Planner::Rollout(a) => a.n.iter().map(|&n| n as u64).sum(),
            Planner::Mcts(a) => a.iterations,
            Planner::Gumbel(a) => a.root.n.iter().map(|&n| n as u64).sum(),
        }
    }
}

/// Planner `which` with `budget` on `game`.
fn planner(which: usize, budget: Budget, game: &Game, horizon: u32) -> Planner {
    let dvn = || Leaf::Dvn(Box::new(net(game, 8, false, 3)));
    let pruner = || Pruner::new(net(game, 4, true, 5), 0.5);
    let rr = |leaf| RolloutAgent::new(RolloutConfig::new(horizon, budget), leaf);
    let mcts = |leaf| MctsAgent::new(MctsConfig::new(budget), leaf);
    let gumbel = |leaf| {
        let mut cfg = GumbelConfig::new(budget);
        cfg.horizon = horizon;
        GumbelAgent::new(cfg, leaf)
    };
    match which {
        0 => Planner::Rollout(rr(Leaf::Zero)),
        1 => Planner::Rollout(rr(dvn())),
        2 => Planner::Rollout(rr(dvn()).with_pruner(pruner(), false)),
        3 => Planner::Rollout(rr(dvn()).with_pruner(pruner(), true)),
        4 => Planner::Mcts(mcts(Leaf::Zero)),
        5 => Planner::Mcts(mcts(dvn())),
        6 => Planner::Mcts(mcts(dvn()).with_pruner(pruner(), true)),
        7 => Planner::Gumbel(gumbel(Leaf::Zero)),
        8 => Planner::Gumbel(gumbel(dvn())),
        _ => {
            let mut cfg = GumbelConfig::new(budget);
            (cfg.horizon, cfg.prior) = (horizon, GumbelPrior::Greedy);
            Planner::Gumbel(GumbelAgent::new(cfg, dvn()))
        }
    }
}

/// A state `steps` random frames after the reset of episode `seed` (the last one alive).
fn state(game: &Game, seed: u64, steps: u32) -> State {
    let mut s = game.reset(seed);
    let mut x = seed | 1;
    for _ in 0..steps {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        let mut t = s;
        if game
            .step(&mut t, (x % game.n_actions() as u64) as usize)
            .done()
        {
            break;
        }
        s = t;
    }
    s
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn no_decision_exceeds_its_budget(
        rackets in 1..=MAX_RACKETS,
        balls in 1..=MAX_BALLS,
        which in 0..PLANNERS,
        kind in 0..3usize,
        size in 0u64..4000,
        horizon in 1u32..30,
        seed in 0u64..1000,
        steps in 0u32..80,
    ) {
        let game = game(rackets, balls);
        let s = state(&game, seed, steps);
        // The cheapest decision does not depend on the budget: find it, then budget above it.
        let cheapest = planner(which, Budget::Count(1), &game, horizon).cheapest(&game);
        let budget = match kind {
            0 => Budget::Frames(cheapest + size),
            1 => Budget::Count(1 + size % 60),
            _ => Budget::Greedy(1 + size % 20),
        };
        // Greedy's work: n frames and n evaluations of the planner's net, if it has one.
        let with_net = [1, 2, 3, 5, 6, 8, 9].contains(&which);
        let leaf = if with_net { net(&game, 8, false, 3).cost() } else { 0 };
        let in_frames = budget.in_frames(game.n_actions(), leaf);
        prop_assume!(!matches!(in_frames, Budget::Frames(n) if n < cheapest));
        let mut p = planner(which, budget, &game, horizon);
        p.agent().reset(&game, seed);
        for _ in 0..2 {
            let before = p.agent().work();
            let a = p.agent().act(&game, &s);
            prop_assert!(a < game.n_actions());
            let spent: Work = p.agent().work() - before;
            prop_assert!(spent.cost >= spent.frames + spent.net_evals);
            let done = p.count();
            match in_frames {
                Budget::Frames(n) => prop_assert!(
                    spent.cost <= n,
                    "planner {which}: {spent:?} over {n} frames (cheapest {cheapest})"
                ),
                Budget::Count(c) => {
                    // RR gives each root action still without a playout a one-frame one.
                    let most = match p {
                        Planner::Rollout(_) => c.max(game.n_actions() as u64),
                        _ => c,
                    };
                    prop_assert!(done <= most, "planner {which}: {done} of {c}");
                }
                Budget::Time(_) | Budget::Greedy(_) => unreachable!(),
            }
        }
    }
}

/// `netcost` is what one evaluation of the leaf network is charged, in place of its own cost;
/// an agent without a network refuses it.
#[test]
fn netcost_is_what_an_evaluation_is_charged() {
    let game = game(1, 1);
    let s = state(&game, 3, 10);
    for netcost in [None, Some(0), Some(50)] {
        let leaf = Leaf::Dvn(Box::new(net(&game, 8, false, 3)));
        let own = leaf.cost();
        let mut cfg = RolloutConfig::new(5, Budget::Frames(1000));
        cfg.netcost = netcost;
        let mut a = RolloutAgent::new(cfg, leaf);
        a.reset(&game, 1);
        a.act(&game, &s);
        let w = a.work();
        assert!(w.net_evals > 0 && w.cost <= 1000, "{w:?}");
        assert_eq!(w.cost, w.frames + netcost.unwrap_or(own) * w.net_evals);
    }
    assert!(pong_agents::AgentConfig::parse("rollout:netcost=5").is_err());
    assert!(pong_agents::AgentConfig::parse("mcts-dvn:netcost=5").is_ok());
}
