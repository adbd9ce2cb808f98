//! Invariants of the game (docs/game.md §1), checked with proptest over random valid configs, seeds
//! and action sequences.

use pong_env::{EnvConfig, Game, MAX_BALLS, MAX_RACKETS};
use proptest::prelude::*;

fn config() -> impl Strategy<Value = EnvConfig> {
    (
        (
            100u32..800,
            40u32..600,
            1usize..=MAX_RACKETS,
            1usize..=MAX_BALLS,
        ),
        (4u32..60, 1u32..20, 1u32..8),
        (0i64..8, 0i64..8, 1i64..8),
        (1u64..40, 20u64..3000),
    )
        .prop_filter_map(
            "valid config",
            |((w, h, m, k), (rw, sp, r), (vl, vh, vy), (cap, max))| {
                let cfg = EnvConfig {
                    width: w as f64,
                    height: h as f64,
                    rackets: m,
                    racket_width: rw as f64,
                    racket_speed: sp as f64,
                    balls: k,
                    ball_radius: r as f64,
                    vx_range: [-vl, vh],
                    vy_range: [1, vy],
                    hit_cap: cap,
                    max_steps: max,
                    ..EnvConfig::small()
                };
                cfg.validate().ok().map(|_| cfg)
            },
        )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    /// Balls stay in the box, speeds keep their magnitude at every bounce, and an episode ends
    /// by termination or truncation, never both, truncating exactly at the caps.
    #[test]
    fn invariants_hold(cfg in config(), seed in any::<u64>(), actions in prop::collection::vec(any::<u8>(), 1..3000)) {
        let game = Game::new(cfg.clone()).unwrap();
        let (w, h, r) = (cfg.width, cfg.height, cfg.ball_radius);
        let mut s = game.reset(seed);
        let speeds: Vec<(f64, f64)> = s.balls[..cfg.balls].iter().map(|b| (b.vx.abs(), b.vy.abs())).collect();
        for (t, a) in actions.iter().enumerate() {
            let a = *a as usize % game.n_actions();
            let st = game.step(&mut s, a);
            prop_assert!(!(st.terminated && st.truncated));
            prop_assert_eq!(s.steps, t as u64 + 1);
            for (b, &(vx, vy)) in s.balls[..cfg.balls].iter().zip(&speeds) {
                prop_assert_eq!((b.vx.abs(), b.vy.abs()), (vx, vy));
                prop_assert!(b.x >= r && b.x <= w - r, "x = {} outside [{r}, {}]", b.x, w - r);
                prop_assert!(b.y >= r, "y = {} above the ceiling", b.y);
                if !st.terminated {
                    prop_assert!(b.y <= h - r, "y = {} below the floor without a miss", b.y);
                }
            }
            for c in &s.rackets[..cfg.rackets] {
                prop_assert!(*c >= cfg.racket_width / 2.0 && *c <= w - cfg.racket_width / 2.0);
            }
            if !st.terminated {
                let cut = s.hits >= cfg.hit_cap || s.steps >= cfg.max_steps;
                prop_assert_eq!(st.truncated, cut);
            }
            if st.done() {
                break;
            }
        }
    }

    /// Two resets with the same seed give identical episodes; different seeds differ.
    #[test]
    fn seeding_is_deterministic(cfg in config(), seed in 0u64..u64::MAX - 1) {
        let game = Game::new(cfg.clone()).unwrap();
        let play = |seed: u64| {
            let mut s = game.reset(seed);
            let mut trace = vec![s];
            for t in 0..200 {
                let st = game.step(&mut s, t % game.n_actions());
                trace.push(s);
                if st.done() { break; }
            }
            trace
        };
        prop_assert_eq!(play(seed), play(seed));
        // Different seeds: the initial states differ for almost every pair; over a few
        // neighbouring seeds at least one must.
        let first = game.reset(seed);
        prop_assert!((1..5).any(|d| game.reset(seed.wrapping_add(d)) != first));
    }
}
