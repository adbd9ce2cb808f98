//! Tests of the pixel recipe: the exact budget, the same run on one thread as on two,
//! resuming bit for bit, reward units, a windy game's sampled targets, and refused settings.

use super::*;
use crate::learn::{TrainOutcome, TrainState, Trainer};
use crate::nn::Cnn;

/// A picture of 2 × 23 × 47 (small at scale 8): the value net's convolutions just fit.
fn small_pixels() -> PixelConfig {
    PixelConfig { scale: 8, stack: 2 }
}

fn tiny() -> GeneralConfig {
    GeneralConfig {
        frames: 600,
        envs: 3,
        batch: 5,
        replay: 400,
        warmup: 100,
        eval_every: 300,
        eval_episodes: 2,
        eval_hit_cap: 2,
        ..GeneralConfig::default()
    }
}

fn finish(mut t: PixelTrainer) -> TrainOutcome<Cnn> {
    while !Trainer::is_done(&t) {
        t.train_until_episode();
    }
    t.finish()
}

fn run(env: EnvConfig, cfg: &GeneralConfig) -> TrainOutcome<Cnn> {
    finish(PixelTrainer::new(env, cfg, small_pixels()).unwrap())
}

fn rows(o: &TrainOutcome<Cnn>) -> Vec<(u64, u64, u64, f64, f64)> {
    o.metrics
        .iter()
        .map(|m| (m.episode, m.hits, m.steps, m.epsilon, m.mean_loss))
        .collect()
}

#[test]
fn the_budget_is_exact_and_the_net_learns_something() {
    let cfg = tiny();
    let o = run(EnvConfig::small(), &cfg);
    assert_eq!(o.frames, 600);
    assert_eq!(o.grad_steps, (600 - 100) / 4);
    assert_eq!(o.evals.len(), 2);
    assert_ne!(o.last, Cnn::new(o.last.shape().clone(), cfg.seed).unwrap());
    assert!(o.metrics.iter().all(|m| m.mean_loss.is_finite()));
}

#[test]
fn one_thread_and_two_give_the_same_run() {
    let cfg = tiny();
    let pool = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
    };
    let one = pool(1).install(|| run(EnvConfig::small(), &cfg));
    let two = pool(2).install(|| run(EnvConfig::small(), &cfg));
    assert_eq!(one.last, two.last);
    assert_eq!(one.evals, two.evals);
    assert_eq!(rows(&one), rows(&two));
}

#[test]
fn resumes_bit_for_bit() {
    let cfg = tiny();
    let straight = run(EnvConfig::small(), &cfg);
    let mut t = PixelTrainer::new(EnvConfig::small(), &cfg, small_pixels()).unwrap();
    while t.episodes_done() < 3 {
        t.train_until_episode();
    }
    let bytes = t.save().unwrap().to_bytes().unwrap();
    drop(t);
    let st = TrainState::from_bytes(&bytes).unwrap();
    let resumed = finish(PixelTrainer::restore(&st, ()).unwrap());
    assert_eq!(resumed.last, straight.last);
    assert_eq!(resumed.best, straight.best);
    assert_eq!(resumed.evals, straight.evals);
    assert_eq!(rows(&resumed), rows(&straight));
}

#[test]
fn the_saved_net_speaks_reward_units() {
    let game = Game::new(EnvConfig::small()).unwrap();
    let t = PixelTrainer::new(EnvConfig::small(), &tiny(), small_pixels()).unwrap();
    let s = game.reset(4);
    let mut scaled = t.online.clone();
    let mut saved = PixelNet::new(t.online(), &game, small_pixels(), Default::default()).unwrap();
    let (mut a, mut b) = ([0.0], [0.0]);
    scaled.values(&game, &[s], &mut a);
    saved.values(&game, &[s], &mut b);
    let want = a[0] / super::super::general::REWARD_SCALE;
    assert!(
        (b[0] - want).abs() <= 1e-4 * want.abs().max(1.0),
        "{} {want}",
        b[0]
    );
}

#[test]
fn a_windy_games_targets_sample_and_a_calm_games_do_not() {
    let windy = EnvConfig::preset("small-windy").unwrap();
    let k = |n| GeneralConfig {
        target_samples: n,
        ..tiny()
    };
    assert_ne!(run(windy.clone(), &k(0)).last, run(windy, &k(3)).last);
    assert_eq!(
        run(EnvConfig::small(), &k(0)).last,
        run(EnvConfig::small(), &k(3)).last
    );
}

#[test]
fn settings_it_does_not_have_and_pictures_too_small_are_refused() {
    let env = EnvConfig::small();
    let cfg = GeneralConfig {
        double_q: true,
        ..tiny()
    };
    let e = PixelTrainer::new(env.clone(), &cfg, small_pixels())
        .err()
        .unwrap();
    assert!(e.to_string().contains("double_q"), "{e}");
    let e = PixelTrainer::new(
        env,
        &tiny(),
        PixelConfig {
            scale: 16,
            stack: 2,
        },
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("pixels:scale=16"), "{e}");
}
