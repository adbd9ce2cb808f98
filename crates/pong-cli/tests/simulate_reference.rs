//! `pongsearch simulate` agrees step for step, to the bit, with the independent Python
//! implementation of docs/game.md §1.4 and §1.8 in `tests/reference/pong_ref.py`, on the presets
//! and on random valid configs (several rackets and balls, other sizes and speeds, non-integer
//! values), without and with friction, air resistance and wind.

mod common;

use common::{pongsearch, repo_root, run};
use pong_env::{oracle, Ball, EnvConfig, Game, Noise, State, WindProcess};
use rand::{Rng, RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use serde_json::{json, Value};
use std::process::Command;

fn random_config(rng: &mut Pcg64Mcg) -> Option<EnvConfig> {
    let integral = rng.random_bool(0.5);
    let num = |rng: &mut Pcg64Mcg, lo: f64, hi: f64| {
        let v = rng.random_range(lo..hi);
        if integral {
            v.round()
        } else {
            (v * 8.0).round() / 8.0 + 0.1
        }
    };
    let rackets = rng.random_range(1..=3usize);
    let width = num(rng, 150.0, 700.0);
    let cfg = EnvConfig {
        width,
        height: num(rng, 60.0, 500.0),
        rackets,
        racket_width: num(rng, 10.0, width / (rackets as f64 + 1.0)),
        racket_speed: num(rng, 1.0, 15.0),
        balls: rng.random_range(1..=3usize),
        ball_radius: num(rng, 1.0, 8.0),
        vx_range: [-rng.random_range(0..8i64), rng.random_range(0..8i64)],
        vy_range: [1, rng.random_range(1..8i64)],
        hit_cap: rng.random_range(1..30u64),
        max_steps: rng.random_range(50..400u64),
        ..EnvConfig::small()
    };
    cfg.validate().ok().map(|_| cfg)
}

/// `cfg` with random physics options of docs/game.md §1.8, each on or off.
fn with_physics(cfg: EnvConfig, rng: &mut Pcg64Mcg) -> EnvConfig {
    let on = |rng: &mut Pcg64Mcg, lo: f64, hi: f64| {
        if rng.random_bool(0.7) {
            rng.random_range(lo..hi)
        } else {
            0.0
        }
    };
    let cfg = EnvConfig {
        friction: on(rng, 0.0, 1.0),
        air_resistance: on(rng, 0.0, 0.05),
        wind: on(rng, 0.0, 0.5),
        wind_vertical: on(rng, 0.0, 0.3),
        wind_process: if rng.random_bool(0.5) {
            WindProcess::Gusts
        } else {
            WindProcess::MeanReverting
        },
        wind_change: rng.random_range(0.001..1.0),
        ..cfg
    };
    cfg.validate().expect("physics options in range");
    cfg
}

/// A state from `reset`, with every value nudged off the integers when the config is not
/// integral, and the balls sometimes started near the floor so that hits and misses happen.
fn random_state(game: &Game, rng: &mut Pcg64Mcg) -> State {
    let mut s = game.reset(rng.next_u64());
    let cfg = game.config();
    for b in s.balls[..game.n_balls()].iter_mut() {
        if rng.random_bool(0.5) {
            *b = Ball {
                x: b.x,
                y: cfg.height
                    - cfg.ball_radius
                    - rng.random_range(0.0..20.0f64).min(cfg.height / 2.0),
                vx: b.vx,
                vy: -b.vy,
            };
        }
        if cfg.width.fract() != 0.0 {
            b.x = (b.x + rng.random_range(-0.49..0.49))
                .clamp(cfg.ball_radius, cfg.width - cfg.ball_radius);
            b.vx += rng.random_range(-0.3..0.3);
        }
    }
    s
}

fn state_json(game: &Game, s: &State) -> Value {
    let balls: Vec<Value> = s.balls[..game.n_balls()]
        .iter()
        .map(|b| json!({"x": b.x, "y": b.y, "vx": b.vx, "vy": b.vy}))
        .collect();
    let mut doc = json!({"balls": balls, "rackets": s.rackets[..game.n_rackets()].to_vec(), "hits": s.hits, "steps": s.steps});
    if game.is_windy() {
        doc["wind"] = json!(s.wind);
    }
    doc
}

/// Actions from the oracle (long episodes with hits) or uniformly random (misses, collisions),
/// played under the wind of `noise`.
fn actions(game: &Game, start: &State, noise: &Noise, rng: &mut Pcg64Mcg, n: usize) -> Vec<usize> {
    let use_oracle = rng.random_bool(0.5);
    let mut s = *start;
    let mut out = Vec::with_capacity(n);
    for _ in 0..n {
        let a = if use_oracle && rng.random_bool(0.9) {
            oracle::oracle_action(game, &s)
        } else {
            rng.random_range(0..game.n_actions())
        };
        out.push(a);
        if game.step_noisy(&mut s, a, noise).done() {
            break;
        }
    }
    out
}

fn lines(text: &str) -> Vec<Value> {
    text.lines()
        .map(|l| serde_json::from_str(l).expect("a JSON line"))
        .collect()
}

/// Plays each case in `simulate` and in the reference, step for step; returns the counts of
/// steps, hits, misses and truncations.
fn agree_on(cases: Vec<(Value, EnvConfig)>, rng: &mut Pcg64Mcg) -> [usize; 4] {
    let reference = repo_root().join("tests/reference/pong_ref.py");
    let (mut steps, mut hits, mut misses, mut truncations) = (0, 0, 0, 0);
    for (config_doc, cfg) in cases {
        let game = Game::new(cfg).unwrap();
        let mut start = random_state(&game, rng);
        let key = rng.next_u64();
        if game.is_windy() && rng.random_bool(0.5) {
            start.wind = [rng.random_range(-0.3..0.3), rng.random_range(-0.3..0.3)];
        }
        let acts = actions(&game, &start, &Noise::with_key(key), rng, 2000);
        let input = json!({"config": config_doc, "state": state_json(&game, &start),
            "noise": key, "actions": acts})
        .to_string();
        let ours = pongsearch(&["simulate"], &input);
        assert_eq!(ours.code, 0, "{}", ours.stderr);
        let theirs = run(Command::new("python3").arg(&reference), &input);
        assert_eq!(
            theirs.code, 0,
            "python3 reference failed: {}",
            theirs.stderr
        );
        let (a, b) = (lines(&ours.stdout), lines(&theirs.stdout));
        assert_eq!(a.len(), b.len(), "different episode lengths for {input}");
        for (i, (x, y)) in a.iter().zip(&b).enumerate() {
            assert_eq!(x, y, "step {i} differs for {input}");
        }
        steps += a.len();
        hits += a
            .iter()
            .filter(|l| l["reward"].as_f64().unwrap() > 0.0)
            .count();
        let last = a.last().unwrap();
        misses += last["terminated"].as_bool().unwrap() as usize;
        truncations += last["truncated"].as_bool().unwrap() as usize;
    }
    [steps, hits, misses, truncations]
}

#[test]
fn simulate_matches_the_python_reference() {
    let mut rng = Pcg64Mcg::seed_from_u64(2026);
    let mut cases = Vec::new();
    for name in pong_env::PRESETS {
        for _ in 0..4 {
            cases.push((json!(name), EnvConfig::preset(name).unwrap()));
        }
    }
    while cases.len() < 120 {
        if let Some(cfg) = random_config(&mut rng) {
            cases.push((serde_json::to_value(&cfg).unwrap(), cfg));
        }
    }
    let [steps, hits, misses, truncations] = agree_on(cases, &mut rng);
    // The cases must exercise every kind of step.
    assert!(
        steps > 10_000 && hits > 100 && misses > 20 && truncations > 10,
        "steps {steps}, hits {hits}, misses {misses}, truncations {truncations}"
    );
}

#[test]
fn simulate_matches_the_python_reference_with_friction_air_and_wind() {
    let mut rng = Pcg64Mcg::seed_from_u64(2027);
    let mut cases = Vec::new();
    while cases.len() < 110 {
        if let Some(cfg) = random_config(&mut rng) {
            let cfg = with_physics(cfg, &mut rng);
            if !cfg.is_plain() {
                cases.push((serde_json::to_value(&cfg).unwrap(), cfg));
            }
        }
    }
    let windy = cases.iter().filter(|(_, c)| c.is_windy()).count();
    let [steps, hits, misses, truncations] = agree_on(cases, &mut rng);
    assert!(windy > 60, "{windy} windy configs");
    // Strong random winds shorten episodes: fewer steps, but every kind of step still.
    assert!(
        steps > 5_000 && hits > 50 && misses > 20 && truncations > 10,
        "steps {steps}, hits {hits}, misses {misses}, truncations {truncations}"
    );
}
