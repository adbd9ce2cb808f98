//! The MCTS agent's tests: golden trees worked by hand, budgets, and the pluggable pieces.

use super::*;
use crate::policy::{Agent, Work};
use pong_env::EnvConfig;

fn agent(iters: u64, reuse: bool) -> MctsAgent {
    let cfg = MctsConfig {
        reuse,
        ties: Ties::First,
        ..MctsConfig::new(Budget::Count(iters))
    };
    MctsAgent::new(cfg, Leaf::Zero)
}

/// The agent of [`agent`] with `budget` after one search from the ball of
/// [`crate::search::falling_ball`] at `(x, y)`, and its move.
fn searched(x: f64, y: f64, budget: Budget) -> (MctsAgent, usize) {
    let (game, s) = crate::search::falling_ball(x, y);
    let mut m = agent(0, false);
    m.cfg.budget = budget;
    m.reset(&game, 1);
    let moved = m.search(&game, &s);
    (m, moved)
}

/// Two frames from the floor at x = 240 (see the rollout test): only right-right hits. With
/// the root expanded and one iteration, whichever child that first visit went to (a random
/// one), the move is the best estimate, as greedy's: a first visit says nothing.
#[test]
fn one_visit_does_not_decide_the_move() {
    let (game, s) = crate::search::falling_ball(240.0, 167.0);
    let leaf = Leaf::from_fn(|_: &Game, s: &State| -(s.rackets[0] - s.balls[0].x).abs() as f32);
    for seed in 0..20 {
        let mut m = MctsAgent::new(MctsConfig::new(Budget::Count(1)), leaf.clone());
        m.reset(&game, seed);
        assert_eq!(m.search(&game, &s), 2, "seed {seed}");
        assert_eq!(m.iterations, 1);
    }
}

/// `hold=2`: every edge plays its action for two frames, so the root's expansion alone
/// sees right-right's hit (a leaf worth γ·100, the reward at the second frame) where a
/// one-frame edge sees nothing yet.
#[test]
fn held_edges_look_further() {
    let (game, s) = crate::search::falling_ball(240.0, 167.0);
    let cfg = MctsConfig {
        hold: 2,
        gamma: Some(0.95),
        ..MctsConfig::new(Budget::Count(0))
    };
    let mut m = MctsAgent::new(cfg, Leaf::Zero);
    m.reset(&game, 1);
    assert_eq!(m.search(&game, &s), 2);
    let first = m.tree.node[ROOT as usize].first_child as usize;
    let right = &m.tree.node[first + 2];
    assert!(right.leaf && (right.value - 95.0).abs() < 1e-4, "{right:?}");
    assert_eq!(m.work().frames, 6);
}

/// `backup=bellman`: an expanded node's value is its reward plus γ times its best child's,
/// not a mean; and `select=breadth` judges every root child at the depth all are complete.
#[test]
fn bellman_values_and_breadth_first_moves() {
    let (game, s) = crate::search::falling_ball(250.0, 167.0);
    for (select, backup) in [
        (Selection::Ucb1, Backup::Bellman),
        (Selection::Breadth, Backup::Mean),
    ] {
        let cfg = MctsConfig {
            select,
            backup,
            gamma: Some(0.95),
            ties: Ties::First,
            ..MctsConfig::new(Budget::Count(3))
        };
        let mut m = MctsAgent::new(cfg, Leaf::Zero);
        m.reset(&game, 1);
        // Every root child expanded into its terminal grandchildren: misses by 40 at best
        // (right-right), and the best root move is right.
        assert_eq!(m.search(&game, &s), 2, "{select:?} {backup:?}");
        assert_eq!(m.tree.len(), 1 + 3 + 9);
        let first = m.tree.node[ROOT as usize].first_child;
        let right = first + 2;
        let best = m.value_to_depth(right, 3, 1);
        assert!(
            (best - 0.95 * (-40.0 * 100.0 / 380.0)).abs() < 1e-4,
            "{best}"
        );
        if backup == Backup::Bellman {
            assert!((m.tree.node[right as usize].value_sum - best).abs() < 1e-6);
        }
    }
}

/// One frame from a miss (see the rollout test): moving right hits (+100, a leaf), the
/// other two miss (terminal leaves). After the three first visits UCB keeps choosing the
/// hit: with Q = 100 against ≈ −10, `c·√(ln N / n)` never closes the gap.
#[test]
fn golden_tree_one_frame_from_a_miss() {
    let (m, moved) = searched(225.0, 172.0, Budget::Count(10));
    assert_eq!(moved, 2);
    let first = m.tree.node[ROOT as usize].first_child as usize;
    let visits: Vec<u32> = (0..3).map(|a| m.tree.node[first + a].visits).collect();
    assert_eq!(visits, vec![1, 1, 8]);
    assert_eq!(m.tree.node[ROOT as usize].visits, 10);
    assert_eq!(m.tree.len(), 4, "leaves are never expanded");
    assert!((m.tree.q(first as u32) - (-45.0 * 100.0 / 380.0)).abs() < 1e-4);
    assert_eq!(m.tree.q(first as u32 + 2), 100.0);
}

/// A frame budget ends even when every root child is a leaf (nothing left to expand): each
/// iteration that ends on a leaf costs one frame of work, and none starts unless an
/// expansion's three frames would still fit.
#[test]
fn a_frame_budget_ends_when_every_path_is_a_leaf() {
    let (m, moved) = searched(225.0, 172.0, Budget::Frames(40));
    assert_eq!(moved, 2);
    // 3 frames expanding the root, then one a leaf-bound iteration while 3 are left.
    assert_eq!(m.iterations, 35);
    assert_eq!(m.tree.len(), 4);
    assert_eq!(
        m.work(),
        Work {
            frames: 3,
            net_evals: 0,
            cost: 38
        }
    );
}

/// Two levels, worked by hand: the ball lands in two frames at x = 250 with the racket at
/// 190. Only right-right reaches 210 (|250 − 210| = 40 > 30: still a miss) — so every path
/// misses, the least badly by moving right twice; the best root move is right.
#[test]
fn two_frames_from_a_miss_prefers_the_smallest_miss() {
    let (m, moved) = searched(250.0, 167.0, Budget::Count(200));
    assert_eq!(moved, 2);
    // Root, 3 children, each expanded into 3 terminal grandchildren.
    assert_eq!(m.tree.len(), 1 + 3 + 9);
    let first = m.tree.node[ROOT as usize].first_child;
    // Q(right) → its best grandchild is right again: miss by 40, discounted once.
    let right = first + 2;
    let best_grandchild = m.tree.node[right as usize].first_child + 2;
    assert!((m.tree.node[best_grandchild as usize].value - (-40.0 * 100.0 / 380.0)).abs() < 1e-4);
}

#[test]
fn reuse_keeps_the_chosen_subtree() {
    let game = Game::new(EnvConfig::small()).unwrap();
    let mut s = game.reset(5);
    let mut m = agent(300, true);
    m.reset(&game, 2);
    let a = m.search(&game, &s);
    let chosen = m.chosen.unwrap();
    let kept_visits = m.tree.node[chosen as usize].visits;
    assert!(kept_visits > 1);
    game.step(&mut s, a);
    m.search(&game, &s);
    // The new root started with the chosen child's visits, then 300 more iterations.
    assert_eq!(m.tree.node[ROOT as usize].visits, kept_visits + 300);
    // Same results as a fresh tree would give on the same state? Not required; but the
    // reused tree's root children must be the states one step from the new root.
    let first = m.tree.node[ROOT as usize].first_child as usize;
    for act in 0..3 {
        let mut t = s;
        game.step(&mut t, act);
        assert_eq!(m.tree.state[first + act], t);
    }
}

#[test]
fn iteration_budget_is_reproducible() {
    let game = Game::new(EnvConfig::double()).unwrap();
    let s = game.reset(9);
    let run = || {
        let mut m = agent(500, false);
        m.reset(&game, 4);
        let a = m.search(&game, &s);
        (a, m.tree.node.clone(), m.tree.len())
    };
    assert_eq!(run(), run());
}

/// With `backup=max` a node's value is the best return backed up through it: its own
/// estimate (its first backup) or its reward plus `γ` times its best visited child's.
#[test]
fn max_backup_keeps_the_best_return() {
    let (game, s) = crate::search::falling_ball(225.0, 120.0);
    let cfg = MctsConfig {
        backup: Backup::Max,
        ties: Ties::First,
        ..MctsConfig::new(Budget::Count(40))
    };
    let mut m = MctsAgent::new(cfg, Leaf::Trivial);
    m.reset(&game, 1);
    m.search(&game, &s);
    assert!(m.tree.len() > 1 + game.n_actions(), "the tree grew");
    let n = game.n_actions() as u32;
    let mut checked = 0;
    for (id, rec) in m.tree.node.iter().enumerate() {
        if rec.first_child == UNEXPANDED {
            continue;
        }
        let children = &m.tree.node[rec.first_child as usize..(rec.first_child + n) as usize];
        let below = children
            .iter()
            .filter(|c| c.visits > 0)
            .map(|c| rec.reward + 0.95 * c.value_sum)
            .fold(f32::NEG_INFINITY, f32::max);
        // The root was expanded before any backup; every other node's first backup was
        // its own estimate.
        let want = if id == ROOT as usize {
            below
        } else {
            below.max(rec.value)
        };
        assert_eq!(rec.value_sum, want, "node {id}");
        checked += 1;
    }
    assert!(checked > 1);
}

/// Each selection rule and backup finds the one move that hits the ball in time.
#[test]
fn every_selection_and_backup_finds_the_hit() {
    let (game, s) = crate::search::falling_ball(225.0, 172.0);
    for select in [Selection::Ucb1, Selection::Puct, Selection::Breadth] {
        for backup in [Backup::Mean, Backup::Max, Backup::Bellman] {
            for final_move in [FinalMove::Visits, FinalMove::Q] {
                let cfg = MctsConfig {
                    select,
                    backup,
                    final_move,
                    ties: Ties::First,
                    ..MctsConfig::new(Budget::Count(30))
                };
                let mut m = MctsAgent::new(cfg, Leaf::Zero);
                m.reset(&game, 1);
                assert_eq!(
                    m.search(&game, &s),
                    2,
                    "{select:?} {backup:?} {final_move:?}"
                );
            }
        }
    }
}

/// A leaf value of one's own plugs in: a closure computing the built-in stand-in's formula
/// grows the same tree and makes the same moves.
#[test]
fn a_closure_leaf_searches_as_the_built_in_one() {
    let game = Game::new(EnvConfig::double()).unwrap();
    let trivial =
        |g: &Game, s: &State| -((s.rackets[0] - s.balls[0].x).abs() / g.config().width) as f32;
    let cfg = MctsConfig::new(Budget::Count(300));
    let mut a = MctsAgent::new(cfg.clone(), Leaf::Trivial);
    let mut b = MctsAgent::new(cfg, Leaf::from_fn(trivial));
    a.reset(&game, 3);
    b.reset(&game, 3);
    let mut s = game.reset(3);
    for _ in 0..20 {
        let (x, y) = (a.act(&game, &s), b.act(&game, &s));
        assert_eq!(x, y);
        assert_eq!(a.tree.node, b.tree.node);
        if game.step(&mut s, x).done() {
            break;
        }
    }
}

#[test]
fn pruned_children_are_never_visited() {
    let (game, mut s) = crate::search::falling_ball(225.0, 172.0);
    let cfg = MctsConfig {
        ties: Ties::First,
        ..MctsConfig::new(Budget::Count(10))
    };
    let mut m =
        MctsAgent::new(cfg, Leaf::Zero).with_pruner(crate::search::safe_everywhere(&game), true);
    m.reset(&game, 1);
    assert_eq!(m.search(&game, &s), 2);
    let first = m.tree.node[ROOT as usize].first_child as usize;
    let visits: Vec<u32> = (0..3).map(|a| m.tree.node[first + a].visits).collect();
    assert_eq!(visits, vec![0, 0, 10]);

    // Every action terminal: pruning would remove all, so none is removed.
    s.balls[0].x = 300.0;
    m.search(&game, &s);
    let first = m.tree.node[ROOT as usize].first_child as usize;
    assert!((0..3).all(|a| !m.tree.node[first + a].pruned && m.tree.node[first + a].visits > 0));
}
