//! Search with 3 and 4 rackets (27 and 81 joint actions, past the 9 of double pong that search
//! sizes its common case for): rollouts, MCTS and Gumbel search, built from their specs, play
//! legal joint actions, the same ones for the same seed and frame or iteration budget, and
//! find the one joint action that saves every ball in a state where exactly one does.

use pong_agents::{AgentInputs, AgentSpec};
use pong_env::{Ball, EnvConfig, Game, State};

/// Searches with frame or iteration budgets, so that their decisions do not depend on the clock.
const SEARCHES: [&str; 5] = [
    "rollout:horizon=5,budget=3000frames",
    "mcts:budget=150iters",
    "mcts:budget=150iters,reuse=true,norm=true,final=q",
    "gumbel:horizon=5,budget=3000frames",
    "gumbel:horizon=5,budget=60iters,k=8",
];

/// `small`'s field widened to `m` rackets and `k` balls, rackets 160 px apart at the start.
fn config(m: usize, k: usize) -> EnvConfig {
    EnvConfig {
        rackets: m,
        balls: k,
        width: 160.0 * (m + 1) as f64,
        hit_cap: 20,
        ..EnvConfig::small()
    }
}

/// The joint actions an agent built from `spec` plays over one episode (at most `steps`).
fn play(game: &Game, spec: &str, seed: u64, steps: usize) -> Vec<usize> {
    let factory = AgentSpec::parse(spec)
        .and_then(|s| s.factory(game, &AgentInputs::default()))
        .unwrap_or_else(|e| panic!("{spec}: {e}"));
    let mut agent = factory();
    agent.reset(game, seed);
    let mut s = game.reset(seed);
    let mut actions = Vec::new();
    for _ in 0..steps {
        let a = agent.act(game, &s);
        assert!(
            a < game.n_actions(),
            "{spec}: action {a} of {}",
            game.n_actions()
        );
        actions.push(a);
        if game.step(&mut s, a).done() {
            break;
        }
    }
    actions
}

#[test]
fn decisions_are_legal_and_repeatable() {
    for (m, k) in [(3, 1), (3, 2), (4, 1), (4, 2)] {
        let game = Game::new(config(m, k)).unwrap();
        for spec in SEARCHES {
            for seed in [1, 2] {
                let first = play(&game, spec, seed, 40);
                let again = play(&game, spec, seed, 40);
                assert_eq!(
                    first, again,
                    "{spec} on {m} rackets, {k} balls, seed {seed}"
                );
            }
        }
    }
}

/// Every ball lands on the next frame, each just out of its own racket's reach on one side,
/// so that each racket must move one particular way: racket `i` right if `i` is even, left
/// if odd. The other rackets are far away, and moving so does not make rackets collide.
fn one_way_out(game: &Game) -> (State, usize) {
    let cfg = game.config();
    let m = game.n_rackets();
    let floor = cfg.height - cfg.ball_radius;
    let mut s = game.reset(0);
    let mut moves = vec![1; m];
    for i in 0..m {
        let (side, mv) = if i % 2 == 0 { (1.0, 2) } else { (-1.0, 0) };
        moves[i] = mv;
        s.balls[i] = Ball {
            // 5 px beyond the reach; a move of the racket brings it 10 px closer.
            x: s.rackets[i] + side * (game.reach() + 5.0),
            y: floor - 2.0,
            vx: 0.0,
            vy: 3.0,
        };
    }
    let save = game.joint_action(&moves);
    // The state is what it is meant to be: exactly one joint action loses no ball.
    let survivors: Vec<usize> = (0..game.n_actions())
        .filter(|&a| {
            let mut t = s;
            let st = game.step(&mut t, a);
            !st.terminated && t.hits == m as u64
        })
        .collect();
    assert_eq!(survivors, vec![save], "the hand-made state has one way out");
    (s, save)
}

#[test]
fn finds_the_only_joint_action_that_saves_every_ball() {
    for m in [3, 4] {
        let game = Game::new(config(m, m)).unwrap();
        let (s, save) = one_way_out(&game);
        // Gumbel search with k < n_actions samples which actions to consider, so it is
        // not asked to find a single one of 27 or 81.
        for spec in SEARCHES.iter().filter(|s| !s.contains("k=")) {
            let factory = AgentSpec::parse(spec)
                .and_then(|sp| sp.factory(&game, &AgentInputs::default()))
                .unwrap();
            for seed in [3, 4] {
                let mut agent = factory();
                agent.reset(&game, seed);
                assert_eq!(
                    agent.act(&game, &s),
                    save,
                    "{spec}, {m} rackets, seed {seed}"
                );
            }
        }
    }
}
