//! Every vector-env kernel on every instruction-set build this CPU runs, against the scalar
//! game bit for bit: states, rewards, flags, episode seeds and observations, through
//! auto-resets, for every rackets × balls count up to `MAX_RACKETS` × `MAX_BALLS`.
//!
//! One test per instruction set, so that `cargo test -p pong-env --test kernels -- --show-output`
//! says which builds ran and which this CPU lacks.

use pong_env::{EnvConfig, Game, Isa, Kernel, State, Step, VecEnv, MAX_BALLS, MAX_RACKETS};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;
use std::collections::BTreeSet;

/// What the runs of one shape went through, so that a test can require each case be covered.
#[derive(Debug, Default)]
struct Seen {
    hits: u64,
    misses: u64,
    collisions: u64,
    cut_by_hits: u64,
    cut_by_steps: u64,
    resets: u64,
}

/// Configs of `m` rackets and `k` balls: one with integer sizes and a short step cap, one whose rackets are as wide
/// as they may be (so that episodes reach the hit cap), and the rest random, with fractional
/// sizes and speeds and short caps, so that hits, misses, collisions and both kinds of
/// truncation all happen.
fn configs(m: usize, k: usize, rng: &mut Pcg64Mcg) -> Vec<EnvConfig> {
    let small = EnvConfig {
        rackets: m,
        balls: k,
        width: 380.0 + 100.0 * (m as f64 - 1.0),
        hit_cap: 6,
        // Short enough that most episodes are cut by it, long enough for fast balls to land.
        max_steps: 40,
        ..EnvConfig::small()
    };
    let wide = EnvConfig {
        racket_width: small.width / (m + 1) as f64 * 0.999,
        racket_speed: 3.5,
        height: 47.5,
        hit_cap: 3,
        max_steps: 900,
        ..small.clone()
    };
    let mut out = vec![small, wide];
    let mut unit = || (rng.next_u32() as f64) / (u32::MAX as f64);
    while out.len() < 6 {
        let width = 100.0 + 400.0 * unit();
        // Up to nearly the initial gap between rackets, so that rackets often reach the balls.
        let slot = width / (m + 1) as f64;
        let cfg = EnvConfig {
            width,
            height: 30.0 + 150.0 * unit(),
            rackets: m,
            racket_width: slot * (0.2 + 0.79 * unit()),
            racket_speed: 0.5 + 12.0 * unit(),
            balls: k,
            ball_radius: 0.5 + 6.0 * unit(),
            vx_range: [-(unit() * 9.0) as i64, (unit() * 9.0) as i64],
            vy_range: [1, 1 + (unit() * 8.0) as i64],
            hit_cap: 1 + (unit() * 6.0) as u64,
            max_steps: 10 + (unit() * 300.0) as u64,
            ..EnvConfig::small()
        };
        if cfg.validate().is_ok() {
            out.push(cfg);
        }
    }
    out
}

/// Whether two states are equal bit for bit (`==` on `f64` would take −0 for 0).
fn same_bits(a: &State, b: &State) -> bool {
    let balls = a.balls.iter().zip(&b.balls).all(|(p, q)| {
        [p.x, p.y, p.vx, p.vy]
            .iter()
            .zip([q.x, q.y, q.vx, q.vy])
            .all(|(u, v)| u.to_bits() == v.to_bits())
    });
    let rackets = a
        .rackets
        .iter()
        .zip(&b.rackets)
        .all(|(u, v)| u.to_bits() == v.to_bits());
    balls && rackets && a.hits == b.hits && a.steps == b.steps
}

/// `s` with one ball about to land at (or a half pixel either side of) the very edge of a
/// racket's reach, where `<=` and `<` differ; `None` if that spot is outside the box.
fn landing_at_reach(game: &Game, s: &State, rng: &mut Pcg64Mcg) -> Option<State> {
    let cfg = game.config();
    let (r, floor) = (cfg.ball_radius, cfg.height - cfg.ball_radius);
    let mut s = *s;
    let b = rng.next_u32() as usize % game.n_balls();
    let c = s.rackets[rng.next_u32() as usize % game.n_rackets()];
    let side = if rng.next_u32().is_multiple_of(2) {
        1.0
    } else {
        -1.0
    };
    let offset = [0.0, 0.0, 0.5, -0.5][rng.next_u32() as usize % 4];
    let ball = &mut s.balls[b];
    ball.vy = ball.vy.abs();
    ball.x = c + side * (game.reach() + offset) - ball.vx;
    ball.y = floor - ball.vy / 2.0;
    let inside = |v: f64, hi: f64| v >= r && v <= hi;
    (inside(ball.x, cfg.width - r) && inside(ball.x + ball.vx, cfg.width - r) && ball.y >= r)
        .then_some(s)
}

/// Plays `cfg` with `n` envs on `isa` and the same episodes on scalar games, comparing every
/// step. Actions are drawn at random, each racket staying still with probability `stay`.
fn compare(cfg: &EnvConfig, n: usize, isa: Isa, stay: f64, rng: &mut Pcg64Mcg, seen: &mut Seen) {
    let game = Game::new(cfg.clone()).expect("valid config");
    let seed0 = rng.next_u64() >> 1;
    let mut v = VecEnv::new(cfg.clone(), n, seed0).expect("valid config");
    let mut seeds: Vec<u64> = (0..n as u64).map(|e| seed0 + e).collect();
    let mut states: Vec<State> = seeds.iter().map(|&s| game.reset(s)).collect();
    let mut done = vec![false; n];
    let d = game.obs_len();
    let (mut all, mut one) = (vec![0.0f32; n * d], vec![0.0f32; d]);
    let m = game.n_rackets();
    let ctx = |e: usize, t: usize| format!("{isa:?} {cfg:?} n={n} env {e} step {t}");
    for t in 0..1500 {
        let actions: Vec<u32> = (0..n)
            .map(|_| {
                let moves: Vec<usize> = (0..m)
                    .map(|_| {
                        if (rng.next_u32() as f64) < stay * u32::MAX as f64 {
                            1
                        } else {
                            (rng.next_u32() % 3) as usize
                        }
                    })
                    .collect();
                game.joint_action(&moves) as u32
            })
            .collect();
        let mut actions = actions;
        for e in 0..n {
            if !done[e] && rng.next_u32().is_multiple_of(40) {
                if let Some(s) = landing_at_reach(&game, &states[e], rng) {
                    states[e] = s;
                    v.set_state(e, &s);
                    actions[e] = game.stay_action() as u32;
                }
            }
        }
        assert!(v.step_with(&actions, isa), "{isa:?} is available");
        for e in 0..n {
            let before = states[e];
            let expect = if done[e] {
                seeds[e] += n as u64;
                states[e] = game.reset(seeds[e]);
                seen.resets += 1;
                Step::default()
            } else {
                game.step(&mut states[e], actions[e] as usize)
            };
            if !done[e] {
                let hits = states[e].hits - before.hits;
                seen.hits += hits;
                let collided = expect.reward == -100.0 && expect.terminated && hits == 0;
                seen.collisions += collided as u64;
                seen.misses += (expect.terminated && !collided) as u64;
                if expect.truncated {
                    if states[e].hits >= cfg.hit_cap {
                        seen.cut_by_hits += 1;
                    } else {
                        seen.cut_by_steps += 1;
                    }
                }
            }
            done[e] = expect.done();
            let got = v.last_step(e);
            assert_eq!(
                got.reward.to_bits(),
                expect.reward.to_bits(),
                "reward {} vs {}: {}",
                got.reward,
                expect.reward,
                ctx(e, t)
            );
            assert_eq!(
                (got.terminated, got.truncated),
                (expect.terminated, expect.truncated),
                "{}",
                ctx(e, t)
            );
            assert_eq!(v.rewards()[e].to_bits(), expect.reward.to_bits());
            assert_eq!(v.terminated()[e], expect.terminated as u8);
            assert_eq!(v.truncated()[e], expect.truncated as u8);
            let s = v.state(e);
            assert!(
                same_bits(&s, &states[e]),
                "{}\nvec    {s:?}\nscalar {:?}",
                ctx(e, t),
                states[e]
            );
            assert_eq!(v.episode_seed(e), seeds[e], "{}", ctx(e, t));
        }
        v.observe(&mut all);
        for e in 0..n {
            game.observe(&states[e], &mut one);
            let row = &all[e * d..(e + 1) * d];
            assert!(
                row.iter()
                    .zip(&one)
                    .all(|(a, b)| a.to_bits() == b.to_bits()),
                "observation {row:?} vs {one:?}: {}",
                ctx(e, t)
            );
        }
    }
}

/// Runs every shape's kernel on `isa` against the scalar game, or says why not.
fn every_kernel_on(isa: Isa) {
    if !isa.is_available() {
        println!("{isa:?}: skipped, this CPU lacks it");
        let mut v = VecEnv::new(EnvConfig::small(), 3, 0).expect("preset");
        assert!(
            !v.step_with(&[1, 1, 1], isa),
            "an unavailable build never runs"
        );
        return;
    }
    let mut kernels = BTreeSet::new();
    let mut rng = Pcg64Mcg::seed_from_u64(26);
    for m in 1..=MAX_RACKETS {
        for k in 1..=MAX_BALLS {
            let mut seen = Seen::default();
            for (i, cfg) in configs(m, k, &mut rng).iter().enumerate() {
                // Lane counts around the 8-env blocks the step reads flags in, with a tail.
                let n = [8, 16, 1, 13, 37, 5][i];
                let stay = [0.0, 1.0, 0.6, 0.9, 0.97, 0.3][i];
                let probe = VecEnv::new(cfg.clone(), 1, 0).expect("valid config");
                kernels.insert(probe.kernel());
                compare(cfg, n, isa, stay, &mut rng, &mut seen);
            }
            let what = format!("{isa:?} {m} rackets {k} balls, seen {seen:?}");
            assert!(seen.hits > 0 && seen.misses > 0, "{what}: hits and misses");
            assert!(
                seen.cut_by_hits > 0 && seen.cut_by_steps > 0,
                "{what}: caps"
            );
            assert!(seen.resets > 0, "{what}: auto-resets");
            assert!(m == 1 || seen.collisions > 0, "{what}: racket collisions");
        }
    }
    let expected: BTreeSet<Kernel> = (1..=MAX_RACKETS)
        .map(|rackets| Kernel::OneBall { rackets })
        .chain([Kernel::Phases])
        .collect();
    assert_eq!(kernels, expected, "every kernel is reached");
    println!("{isa:?}: ran kernels {kernels:?} against the scalar game");
}

#[test]
fn baseline_build_matches_scalar_game() {
    every_kernel_on(Isa::Baseline);
}

#[test]
fn avx2_build_matches_scalar_game() {
    every_kernel_on(Isa::Avx2);
}

#[test]
fn avx512_build_matches_scalar_game() {
    every_kernel_on(Isa::Avx512);
}

/// `VecEnv::step` runs the best build there is, and it is one of those the tests above run.
#[test]
fn default_step_runs_the_best_build() {
    let best = Isa::best();
    assert!(best.is_available());
    assert!(Isa::ALL
        .iter()
        .all(|&isa| !isa.is_available() || isa <= best));
    println!("VecEnv::step runs {best:?}");
}
