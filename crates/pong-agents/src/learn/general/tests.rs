//! Tests of the general recipe: determinism, the exact budget, early validations, families,
//! redrawn rackets, resuming bit for bit, reward units, and settings that name their field.

use super::play::in_reward_units;
use super::targets::resample_rackets;
use super::*;
use crate::learn::{TrainOutcome, TrainState, Trainer};
use crate::nn::Output;
use crate::value::general::Slots;
use pong_env::family::EnvFamily;
use pong_env::{EnvConfig, Game};
use rand::SeedableRng;

fn tiny() -> GeneralConfig {
    GeneralConfig {
        frames: 3_000,
        envs: 4,
        batch: 32,
        hidden: vec![16],
        warmup: 200,
        eval_every: 1_000,
        eval_episodes: 2,
        eval_hit_cap: 3,
        ..GeneralConfig::default()
    }
}

fn run(source: Source, cfg: &GeneralConfig) -> TrainOutcome {
    let mut t = GeneralTrainer::new(source, cfg).unwrap();
    while !t.is_done() {
        t.train_until_episode();
    }
    t.finish()
}

#[test]
fn same_seed_same_run_and_the_budget_is_exact() {
    let cfg = tiny();
    let a = run(Source::Env(EnvConfig::small()), &cfg);
    let b = run(Source::Env(EnvConfig::small()), &cfg);
    assert_eq!(a.last, b.last);
    assert_eq!(a.frames, 3_000);
    assert_eq!(a.grad_steps, (3_000 - 200) / 4);
    assert_eq!(a.evals.len(), 3);
    let strip = |o: &TrainOutcome| {
        o.metrics
            .iter()
            .map(|m| (m.episode, m.hits, m.steps))
            .collect::<Vec<_>>()
    };
    assert_eq!(strip(&a), strip(&b));
    assert!(!a.metrics.is_empty());
}

#[test]
fn early_validations_are_extra_points_and_leave_the_run_unchanged() {
    let cfg = GeneralConfig {
        eval_early_every: 250,
        eval_early_until: 1_000,
        ..tiny()
    };
    assert_eq!(
        [0, 10, 250, 999, 1_000, 1_999].map(|f| cfg.next_validation(f)),
        [250, 250, 500, 1_000, 2_000, 2_000]
    );
    let plain = run(Source::Env(EnvConfig::small()), &tiny());
    let early = run(Source::Env(EnvConfig::small()), &cfg);
    // Validation plays its own seeds: the weights learnt do not move.
    assert_eq!(plain.last, early.last);
    let frames = |o: &TrainOutcome| o.evals.iter().map(|e| e.frames).collect::<Vec<_>>();
    assert_eq!(frames(&plain), [1_000, 2_000, 3_000]);
    assert_eq!(frames(&early), [252, 500, 752, 1_000, 2_000, 3_000]);
    for (every, until, field) in [(0, 1_000, "eval_early_every"), (250, 0, "eval_early_until")] {
        let half = GeneralConfig {
            eval_early_every: every,
            eval_early_until: until,
            ..tiny()
        };
        assert_eq!(half.validate().unwrap_err().field, field);
    }
}

#[test]
fn a_family_run_builds_one_game_per_episode() {
    let mut cfg = tiny();
    cfg.frames = 1_500;
    let fam = EnvFamily::default();
    let mut t = GeneralTrainer::new(Source::Family(fam.clone()), &cfg).unwrap();
    while !t.is_done() {
        t.train_until_episode();
    }
    assert_eq!(t.games.len() as u64, t.next_episode);
    assert_eq!(
        t.features(),
        Features::General(Slots {
            balls: 3,
            rackets: 2
        })
    );
    for (j, g) in t.games.iter().enumerate() {
        assert!(fam.contains(g.game.config()), "{j}");
    }
}

#[test]
fn redrawn_rackets_stay_on_the_floor_in_order_and_apart() {
    let game = Game::new(EnvConfig::double()).unwrap();
    let (lo, hi) = game.racket_bounds();
    let w = game.config().racket_width;
    let mut rng = Pcg64Mcg::seed_from_u64(7);
    let start = game.reset(1);
    let mut moved = 0;
    for _ in 0..200 {
        let mut s = start;
        resample_rackets(&game, &mut s, &mut rng);
        let c = &s.rackets[..2];
        assert!(c.iter().all(|&x| (lo..=hi).contains(&x)), "{c:?}");
        assert!(c[1] - c[0] >= w, "{c:?}");
        assert!(!game.rackets_collide(&s));
        assert_eq!(s.balls, start.balls, "balls untouched");
        moved += usize::from(s.rackets != start.rackets);
    }
    assert!(moved > 190, "{moved}");
}

/// A family's defaults turn on the three settings, a single game's leave them off (so the
/// single-game experiments keep their nets); on, they change what a family run learns.
#[test]
fn the_family_settings_change_family_runs_only() {
    let fam = Source::Family(EnvFamily::default());
    let env = Source::Env(EnvConfig::small());
    assert_eq!(GeneralConfig::for_source(&env), GeneralConfig::default());
    let family = GeneralConfig::for_source(&fam);
    assert_eq!((family.target_eps, family.racket_resample), (0.1, 0.5));
    assert_eq!(family.inputs, Inputs::Plan);
    let on = GeneralConfig {
        inputs: Inputs::Plan,
        target_eps: family.target_eps,
        racket_resample: family.racket_resample,
        frames: 1_500,
        ..tiny()
    };
    let off = GeneralConfig {
        target_eps: 0.0,
        racket_resample: 0.0,
        ..on.clone()
    };
    assert_ne!(run(fam.clone(), &on).last, run(fam, &off).last);
}

/// Sampled-wind targets change what a windy run learns and nothing on a calm game (whose
/// successor is certain, so no wind is drawn); a windy game gets them by default, and a run
/// that draws them still resumes bit for bit.
#[test]
fn sampled_targets_act_on_windy_games_only() {
    let cfg = |k: u32| GeneralConfig {
        target_samples: k,
        frames: 1_500,
        ..tiny()
    };
    let calm = Source::Env(EnvConfig::small());
    assert_eq!(
        run(calm.clone(), &cfg(0)).last,
        run(calm.clone(), &cfg(4)).last
    );
    let windy = Source::Env(EnvConfig::preset("small-windy").unwrap());
    let sampled = run(windy.clone(), &cfg(4));
    assert_ne!(run(windy.clone(), &cfg(0)).last, sampled.last);
    assert_eq!(
        GeneralConfig::for_source(&windy).target_samples,
        WINDY_TARGET_SAMPLES
    );
    assert_eq!(GeneralConfig::for_source(&calm).target_samples, 0);
    let mut t = GeneralTrainer::new(windy, &cfg(4)).unwrap();
    t.train_until_episode();
    let bytes = t.save().unwrap().to_bytes().unwrap();
    let mut t = GeneralTrainer::restore(&TrainState::from_bytes(&bytes).unwrap(), ()).unwrap();
    while !t.is_done() {
        t.train_until_episode();
    }
    assert_eq!(t.finish().last, sampled.last);
}

#[test]
fn resumes_bit_for_bit() {
    let cfg = tiny();
    let straight = run(Source::Env(EnvConfig::double()), &cfg);
    let mut t = GeneralTrainer::new(Source::Env(EnvConfig::double()), &cfg).unwrap();
    for _ in 0..3 {
        t.train_until_episode();
    }
    let bytes = t.save().unwrap().to_bytes().unwrap();
    drop(t);
    let mut t = GeneralTrainer::restore(&TrainState::from_bytes(&bytes).unwrap(), ()).unwrap();
    while !t.is_done() {
        t.train_until_episode();
    }
    let resumed = t.finish();
    assert_eq!(resumed.last, straight.last);
    assert_eq!(resumed.best, straight.best);
    assert_eq!(resumed.evals, straight.evals);
    let strip = |o: &TrainOutcome| {
        o.metrics
            .iter()
            .map(|m| (m.episode, m.hits, m.steps, m.epsilon, m.mean_loss))
            .collect::<Vec<_>>()
    };
    assert_eq!(strip(&resumed), strip(&straight));
}

#[test]
fn saved_nets_speak_reward_units() {
    let net = Mlp::new(crate::nn::MlpShape::new(3, &[4], 1, Output::Linear), 1);
    let scaled = in_reward_units(&net);
    let x = [0.2, 0.5, 0.9];
    let (mut w1, mut w2) = (net.workspace(1), scaled.workspace(1));
    let (a, b) = (net.value(&x, &mut w1), scaled.value(&x, &mut w2));
    assert!(
        (b - a / REWARD_SCALE).abs() < 1e-4 * b.abs().max(1.0),
        "{a} {b}"
    );
}

#[test]
fn bad_settings_name_their_field() {
    let default_with = |change: fn(&mut GeneralConfig)| {
        let mut c = GeneralConfig::default();
        change(&mut c);
        c
    };
    for (cfg, field) in [
        (default_with(|c| c.frames = 0), "frames"),
        (default_with(|c| c.gamma_unit = 1.5), "gamma_unit"),
        (default_with(|c| c.target_samples = 65), "target_samples"),
        (default_with(|c| c.batch = 300_000), "batch"),
        (default_with(|c| c.envs = 0), "envs"),
        // Its training episodes would reach the validation seeds.
        (
            default_with(|c| c.seed = crate::seeds::VALIDATION - 10),
            "seed",
        ),
    ] {
        assert_eq!(cfg.validate().unwrap_err().field, field);
    }
}
