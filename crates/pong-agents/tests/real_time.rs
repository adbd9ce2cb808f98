//! Budgets charge the leaf's own cost: with a slower value network, a decision's time or frames
//! buy fewer playouts or iterations.

use pong_agents::{Agent, Budget, GumbelAgent, GumbelConfig, Leaf, MctsAgent, MctsConfig};
use pong_agents::{Mlp, MlpShape, Output, RolloutAgent, RolloutConfig, ValueNet};
use pong_env::{EnvConfig, Game};
use std::time::Duration;

/// A DVN leaf with hidden layers `hidden`: its forward pass costs about their product.
fn leaf(game: &Game, hidden: Vec<usize>) -> Leaf {
    let shape = MlpShape {
        input: game.obs_len(),
        hidden,
        output: 1,
        out: Output::Linear,
    };
    let (lo, hi) = game.obs_bounds();
    Leaf::Dvn(Box::new(ValueNet::new(Mlp::new(shape, 3), lo, hi, 1)))
}

/// Playouts or iterations one decision of `budget` buys, for each planner, with `leaf`.
fn work(game: &Game, budget: Budget, leaf: &Leaf) -> [u64; 3] {
    let s = game.reset(11);
    let mut rr = RolloutAgent::new(RolloutConfig::new(5, budget), leaf.clone());
    rr.reset(game, 1);
    rr.act(game, &s);
    let mut mcts = MctsAgent::new(MctsConfig::new(budget), leaf.clone());
    mcts.reset(game, 1);
    mcts.act(game, &s);
    let mut cfg = GumbelConfig::new(budget);
    cfg.horizon = 5;
    let mut gumbel = GumbelAgent::new(cfg, leaf.clone());
    gumbel.reset(game, 1);
    gumbel.act(game, &s);
    [
        rr.n.iter().map(|&n| n as u64).sum(),
        mcts.iterations,
        gumbel.root.n.iter().map(|&n| n as u64).sum(),
    ]
}

#[test]
fn a_slower_leaf_buys_fewer_iterations_in_a_time_budget() {
    let game = Game::new(EnvConfig::small()).unwrap();
    let budget = Budget::Time(Duration::from_millis(30));
    // A 4-unit net against one of two 768-unit layers: ~10⁴ times the arithmetic a state.
    let cheap = work(&game, budget, &leaf(&game, vec![4]));
    let dear = work(&game, budget, &leaf(&game, vec![768, 768]));
    for (i, name) in ["RR + DVN", "MCTS + DVN", "Gumbel + DVN"]
        .iter()
        .enumerate()
    {
        assert!(
            dear[i] * 4 < cheap[i],
            "{name}: {} with the slow leaf, {} with the fast one",
            dear[i],
            cheap[i]
        );
    }
    // A frame budget charges every evaluation its network's cost in frames: the slow leaf
    // buys fewer playouts and iterations there too, and reproducibly so.
    let frames = Budget::Frames(100_000);
    let cheap = work(&game, frames, &leaf(&game, vec![4]));
    let dear = work(&game, frames, &leaf(&game, vec![768, 768]));
    assert_eq!(dear, work(&game, frames, &leaf(&game, vec![768, 768])));
    for i in 0..3 {
        assert!(dear[i] > 0 && dear[i] * 4 < cheap[i], "{dear:?} {cheap:?}");
    }
}
