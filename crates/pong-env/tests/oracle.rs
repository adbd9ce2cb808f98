//! The exact facts of docs/game.md §1.6 against brute force, and the oracle against them.

use pong_env::oracle::{
    labels_are_exact, landing, oracle_action, plan_exhaustive, savable, savable_exhaustive, Plan,
    Planner,
};
use pong_env::{EnvConfig, Game, State};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

fn slow(speed: f64) -> EnvConfig {
    EnvConfig {
        racket_speed: speed,
        ..EnvConfig::small()
    }
}

/// Savable by brute force: every racket position reachable in T steps (as a set), then
/// whether one of them is within reach of the landing point.
fn savable_brute_force(game: &Game, s: &State) -> bool {
    let l = landing(game, &s.balls[0]).unwrap();
    let (lo, hi) = game.racket_bounds();
    let speed = game.config().racket_speed;
    let mut set = vec![s.rackets[0]];
    for _ in 0..l.steps {
        let mut next: Vec<f64> = set
            .iter()
            .flat_map(|&c| [-speed, 0.0, speed].map(|d| (c + d).clamp(lo, hi)))
            .collect();
        next.sort_by(f64::total_cmp);
        next.dedup();
        set = next;
    }
    set.iter().any(|c| (l.x - c).abs() <= game.reach())
}

fn random_state(game: &Game, rng: &mut Pcg64Mcg) -> State {
    let mut s = game.reset(rng.random_range(0..u64::MAX));
    s.rackets[0] = rng.random_range(25..=355) as f64;
    s.balls[0].y = rng.random_range(5..=175) as f64;
    if rng.random_bool(0.5) {
        s.balls[0].vy = -s.balls[0].vy;
    }
    s
}

#[test]
fn exact_labels_equal_brute_force() {
    let mut rng = Pcg64Mcg::seed_from_u64(5);
    for speed in [2.0, 3.0, 6.0, 10.0] {
        let game = Game::new(slow(speed)).unwrap();
        assert!(labels_are_exact(&game));
        let (mut yes, mut no) = (0, 0);
        for _ in 0..1500 {
            let s = random_state(&game, &mut rng);
            let exact = savable(&game, &s).unwrap();
            assert_eq!(
                exact,
                savable_brute_force(&game, &s),
                "speed {speed}: {s:?}"
            );
            if exact {
                yes += 1
            } else {
                no += 1
            }
        }
        assert!(
            yes > 50 && no > 50,
            "speed {speed}: {yes} savable, {no} not"
        );
    }
}

/// Every miss of the oracle was already decided: the state after the last hit (or the first
/// state) was unsavable. So the oracle saves every ball that can be saved.
#[test]
fn oracle_only_misses_unsavable_balls() {
    for speed in [2.0, 3.0, 4.0, 6.0] {
        let game = Game::new(EnvConfig {
            hit_cap: 50,
            ..slow(speed)
        })
        .unwrap();
        let mut misses = 0;
        for seed in 0..300 {
            let mut s = game.reset(seed);
            let mut decided = savable(&game, &s).unwrap();
            loop {
                let a = oracle_action(&game, &s);
                let st = game.step(&mut s, a);
                if st.terminated {
                    assert!(
                        !decided,
                        "speed {speed}, seed {seed}: missed a savable ball"
                    );
                    misses += 1;
                    break;
                }
                if st.truncated {
                    break;
                }
                if st.reward > 0.0 {
                    decided = savable(&game, &s).unwrap();
                }
            }
        }
        if speed <= 3.0 {
            assert!(
                misses > 0,
                "speed {speed}: the test must see unsavable balls"
            );
        }
    }
}

/// With several balls or rackets, the oracle still never misses on `double`, and on
/// `double-2ball` it misses far less than random play.
#[test]
fn oracle_on_double_pong() {
    let game = Game::new(EnvConfig::double_2ball()).unwrap();
    let mut hits = 0;
    for seed in 0..200 {
        let mut s = game.reset(seed);
        loop {
            let a = oracle_action(&game, &s);
            if game.step(&mut s, a).done() {
                break;
            }
        }
        hits += s.hits;
    }
    assert!(
        hits as f64 / 200.0 > 12.0,
        "double-2ball oracle mean hits {}",
        hits as f64 / 200.0
    );
}

/// The exhaustive search equals the closed form where that is exact (one racket, one ball).
#[test]
fn exhaustive_search_equals_the_closed_form_for_one_racket() {
    let mut rng = Pcg64Mcg::seed_from_u64(9);
    for speed in [2.0, 6.0, 10.0] {
        let game = Game::new(slow(speed)).unwrap();
        for _ in 0..400 {
            let s = random_state(&game, &mut rng);
            assert_eq!(
                savable_exhaustive(&game, &s, 1 << 20),
                savable(&game, &s),
                "speed {speed}: {s:?}"
            );
        }
    }
}

/// Brute force through `Game::step`: some sequence of joint actions over `steps` frames that
/// never terminates.
fn survives(game: &Game, s: &State, steps: u64) -> bool {
    if steps == 0 {
        return true;
    }
    (0..game.n_actions()).any(|a| {
        let mut t = *s;
        !game.step(&mut t, a).terminated && survives(game, &t, steps - 1)
    })
}

/// Two rackets, two balls a few frames above the floor: the search over racket positions
/// agrees with trying every joint action sequence through `Game::step`.
#[test]
fn exhaustive_search_equals_brute_force_on_double_pong() {
    let game = Game::new(EnvConfig::double_2ball()).unwrap();
    let mut rng = Pcg64Mcg::seed_from_u64(11);
    let (mut yes, mut no) = (0, 0);
    for _ in 0..300 {
        let mut s = game.reset(rng.random_range(0..u64::MAX));
        s.rackets[0] = rng.random_range(25..=200) as f64;
        s.rackets[1] = s.rackets[0] + rng.random_range(50..=250) as f64;
        s.rackets[1] = s.rackets[1].min(455.0);
        // Each ball meets the floor within 1–4 steps (9⁴ action sequences at most).
        for b in &mut s.balls[..2] {
            b.vy = b.vy.abs();
            let k = rng.random_range(1..=4) as f64;
            b.y = 175.0 - (k - 0.5) * b.vy;
        }
        if game.rackets_collide(&s) {
            continue;
        }
        let horizon = s.balls[..2]
            .iter()
            .map(|b| landing(&game, b).unwrap().steps)
            .max()
            .unwrap();
        let exact = savable_exhaustive(&game, &s, 1 << 20).unwrap();
        assert_eq!(exact, survives(&game, &s, horizon), "{s:?}");
        if exact {
            yes += 1
        } else {
            no += 1
        }
    }
    assert!(yes > 30 && no > 30, "{yes} savable, {no} not");
}

/// How a player's misses split by the exhaustive search from the state after the last hit (or
/// the reset): (savable, unsavable, undecided, mean hits) over `episodes` episodes.
fn misses(
    game: &Game,
    episodes: u64,
    mut player: impl FnMut(&State, bool) -> usize,
) -> (u32, u32, u32, f64) {
    let (mut savable_misses, mut unsavable, mut undecided, mut hits) = (0, 0, 0, 0);
    for seed in 0..episodes {
        let mut s = game.reset(seed);
        let mut decided = s;
        let mut first = true;
        loop {
            let a = player(&s, first);
            first = false;
            let st = game.step(&mut s, a);
            if st.terminated {
                match savable_exhaustive(game, &decided, 50_000) {
                    Some(true) => savable_misses += 1,
                    Some(false) => unsavable += 1,
                    None => undecided += 1,
                }
                break;
            }
            if st.truncated {
                break;
            }
            if st.reward > 0.0 {
                decided = s;
            }
        }
        hits += s.hits;
    }
    (
        savable_misses,
        unsavable,
        undecided,
        hits as f64 / episodes as f64,
    )
}

/// `double-2ball` with fast balls and slow rackets, where misses are common.
fn fast_double_2ball() -> Game {
    Game::new(EnvConfig {
        racket_speed: 5.0,
        vx_range: [-12, 12],
        vy_range: [6, 10],
        ..EnvConfig::double_2ball()
    })
    .unwrap()
}

/// [`misses`] of the planning oracle, a fresh plan each episode.
fn planner_misses(game: &Game, episodes: u64) -> (u32, u32, u32, f64) {
    let mut planner = Planner::default();
    misses(game, episodes, |s, first| {
        if first {
            planner.reset();
        }
        planner.action(game, s)
    })
}

/// The zone-and-order rules of [`oracle_action`] miss savable balls on `double-2ball`: the
/// reason the oracle plans there ([`Planner`]).
#[test]
fn zone_oracle_misses_savable_balls_on_double_2ball() {
    let game = Game::new(EnvConfig::double_2ball()).unwrap();
    let (savable_misses, unsavable, undecided, hits) =
        misses(&game, 200, |s, _| oracle_action(&game, s));
    println!(
        "double-2ball, 200 episodes: zone oracle {hits:.2} hits, misses {savable_misses} savable, {unsavable} unsavable, {undecided} undecided"
    );
    assert!(savable_misses > 10, "{savable_misses} savable misses");
    assert!(undecided * 10 <= savable_misses + unsavable + undecided);
}

/// The planning oracle only misses balls that could not be saved from the state after the
/// last hit: none on `double-2ball` (every episode reaches the hit cap), and on a
/// `double-2ball` with fast balls and slow rackets, where misses are common, every one of them
/// unsavable.
#[test]
fn planning_oracle_only_misses_unsavable_balls() {
    let game = Game::new(EnvConfig::double_2ball()).unwrap();
    let (savable_misses, unsavable, undecided, hits) = planner_misses(&game, 30);
    assert_eq!((savable_misses, unsavable, undecided), (0, 0, 0));
    assert!(hits >= 15.0, "{hits}");

    let game = fast_double_2ball();
    let (savable_misses, unsavable, undecided, hits) = planner_misses(&game, 30);
    println!("fast double-2ball: planner {hits:.2} hits, misses {savable_misses} savable, {unsavable} unsavable, {undecided} undecided");
    assert_eq!(savable_misses, 0);
    assert!(unsavable >= 5, "{unsavable} unsavable misses");
    assert!(undecided * 10 <= unsavable + undecided);
}

/// With one ball and two rackets, on `double` with fast balls and slow rackets, the zone rules
/// miss a few savable balls and the planning oracle none.
#[test]
fn planning_oracle_only_misses_unsavable_balls_with_one_ball() {
    for speed in [3.0, 5.0] {
        let game = Game::new(EnvConfig {
            racket_speed: speed,
            vx_range: [-12, 12],
            vy_range: [6, 10],
            ..EnvConfig::double()
        })
        .unwrap();
        let zone = misses(&game, 300, |s, _| oracle_action(&game, s));
        let (savable_misses, unsavable, undecided, hits) = planner_misses(&game, 300);
        println!("fast double, racket speed {speed}: zone oracle {zone:?}; planner {hits:.2} hits, misses {savable_misses} savable, {unsavable} unsavable, {undecided} undecided");
        assert_eq!(savable_misses, 0);
        assert!(
            unsavable >= 10 && undecided == 0,
            "{unsavable} unsavable, {undecided} undecided"
        );
    }
}

/// A plan, stepped through [`Game::step`], meets the first contact with a hit and never ends
/// the episode before it, on random states of a `double-2ball` with fast balls and slow
/// rackets.
#[test]
fn plans_hold_when_played() {
    let game = fast_double_2ball();
    let mut rng = Pcg64Mcg::seed_from_u64(12);
    let (mut found, mut unsavable) = (0, 0);
    for _ in 0..100 {
        let mut s = game.reset(rng.random_range(0..u64::MAX));
        s.rackets[0] = rng.random_range(25..=200) as f64;
        s.rackets[1] = (s.rackets[0] + rng.random_range(60..=250) as f64).min(455.0);
        if game.rackets_collide(&s) {
            continue;
        }
        match plan_exhaustive(&game, &s, 1 << 20) {
            Plan::Found(plan) => {
                found += 1;
                let first = s.balls[..2]
                    .iter()
                    .map(|b| landing(&game, b).unwrap().steps)
                    .min()
                    .unwrap();
                assert_eq!(plan.len() as u64, first);
                let hits = s.hits;
                for (k, &a) in plan.iter().enumerate() {
                    let st = game.step(&mut s, a);
                    assert!(!st.terminated, "step {k} of {}", plan.len());
                }
                assert!(s.hits > hits, "the first contact is a hit");
            }
            Plan::Unsavable => unsavable += 1,
            Plan::TooLarge => panic!("cap of 2^20 positions reached"),
        }
    }
    println!("{found} plans, {unsavable} unsavable");
    assert!(
        found > 20 && unsavable > 0,
        "{found} plans, {unsavable} unsavable"
    );
}
