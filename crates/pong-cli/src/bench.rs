//! `pongsearch bench` (SPEC §7): speed of the hot paths, on one core (the calling thread).

use crate::cli::BenchArgs;
use pong_env::{EnvConfig, Game, VecEnv};
use rand::{Rng, SeedableRng};
use serde::Serialize;
use std::hint::black_box;
use std::time::{Duration, Instant};

/// The `--json` summary; fields of SPEC §6 that this build cannot measure yet are absent.
#[derive(Serialize)]
struct BenchJson {
    env_steps_per_s: f64,
    vec_env_steps_per_s: f64,
}

/// Runs `chunk` (which does `work` units) repeatedly for about `secs`; units per second.
fn rate(secs: f64, work: u64, mut chunk: impl FnMut()) -> f64 {
    chunk(); // warm-up
    let budget = Duration::from_secs_f64(secs);
    let start = Instant::now();
    let mut done = 0u64;
    while start.elapsed() < budget {
        chunk();
        done += work;
    }
    done as f64 / start.elapsed().as_secs_f64()
}

/// One env on `small`, random actions, through the public step API; resets on episode end.
pub fn env_steps_per_s(secs: f64) -> f64 {
    let game = Game::new(EnvConfig::small()).expect("preset is valid");
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
    let mut s = game.reset(0);
    let mut episode = 0;
    const CHUNK: u64 = 1 << 20;
    rate(secs, CHUNK, || {
        for _ in 0..CHUNK {
            let a = ((rng.next_u32() as u64 * 3) >> 32) as usize;
            if game.step(&mut s, a).done() {
                episode += 1;
                s = game.reset(episode);
            }
        }
        black_box(&s);
    })
}

/// 1024 envs on `small` in the vector env, random actions (pre-drawn), with auto-reset.
pub fn vec_env_steps_per_s(secs: f64) -> f64 {
    const N: usize = 1024;
    let mut v = VecEnv::new(EnvConfig::small(), N, 0).expect("preset is valid");
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(2);
    let actions: Vec<Vec<u32>> = (0..64)
        .map(|_| (0..N).map(|_| rng.next_u32() % 3).collect())
        .collect();
    rate(secs, (N * 256) as u64, || {
        for t in 0..256 {
            v.step(&actions[t % actions.len()]);
        }
        black_box(v.rewards());
    })
}

pub fn run(args: BenchArgs) -> anyhow::Result<()> {
    if !(args.seconds > 0.0 && args.seconds.is_finite()) {
        return Err(crate::cli::bad("--seconds must be a positive number"));
    }
    let j = BenchJson {
        env_steps_per_s: env_steps_per_s(args.seconds),
        vec_env_steps_per_s: vec_env_steps_per_s(args.seconds),
    };
    println!("one core, small preset, random actions");
    println!("env steps/s          {:>8.1} M", j.env_steps_per_s / 1e6);
    println!(
        "vec env steps/s      {:>8.1} M  (1024 envs)",
        j.vec_env_steps_per_s / 1e6
    );
    if args.json {
        println!("{}", serde_json::to_string(&j)?);
    }
    Ok(())
}
