//! Building a pixel run and playing it: `envs` episodes at once, their greedy actions valued
//! in one forward pass over the successors' pictures, a gradient step every `frames_per_step`
//! frames and a greedy validation every `eval_every`, until the frame budget is spent.

use super::{unsupported, Halves, PixelTrainer, Scratch, Slot};
use crate::eval::play_episode;
use crate::learn::general::{GeneralConfig, REWARD_SCALE};
use crate::learn::run_log::RunLog;
use crate::learn::{capped_game, EpisodeMetrics, EvalPoint, TrainError, EVAL_SEED_BASE};
use crate::nn::{Adam, AdamConfig, Cnn, CnnShape};
use crate::policy::{argmax, GreedyAgent, Ties};
use crate::value::PixelNet;
use pong_env::pixels::{PixelConfig, PixelRenderer};
use pong_env::{EnvConfig, Game, Noise, MAX_ACTIONS};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use rayon::prelude::*;
use std::collections::BTreeMap;

impl PixelTrainer {
    /// A fresh run on `env`, its net seeing `pixels`.
    pub fn new(
        env: EnvConfig,
        cfg: &GeneralConfig,
        pixels: PixelConfig,
    ) -> Result<Self, TrainError> {
        let shape = Self::check(&env, cfg, pixels)?;
        let game = capped_game(&env, cfg.hit_cap)?;
        let net = Cnn::new(shape, cfg.seed)
            .map_err(|e| TrainError::Pixels(format!("{pixels}: {}", e.0)))?;
        let online = PixelNet::new(net.clone(), &game, pixels, BTreeMap::new())
            .map_err(TrainError::Pixels)?;
        let len = net.input_len();
        // One game: its own joint actions size the buffers (a picture is ~17 500 inputs).
        let (na, samples) = (game.n_actions(), cfg.target_samples.max(1) as usize);
        let succ_rows = cfg.batch * na * samples;
        let collect_rows = cfg.envs * na;
        let rows = succ_rows.max(collect_rows);
        let scratch = Scratch {
            rows: vec![0; cfg.batch],
            x: vec![0.0; cfg.batch * len],
            succ_x: vec![0.0; rows * len],
            succ_r: vec![0.0; rows],
            succ_alive: vec![0.0; rows],
            succ_start: vec![0; cfg.batch.max(cfg.envs) + 1],
            vt: vec![0.0; rows],
            y: vec![0.0; cfg.batch],
            t: vec![0.0; cfg.batch],
            dz: vec![0.0; cfg.batch],
            grads: [vec![0.0; net.params().len()], vec![0.0; net.params().len()]],
            actions: vec![0; cfg.envs],
            greedy: Vec::with_capacity(cfg.envs),
            values: vec![0.0; rows],
            train: Halves::new(&net, cfg.batch),
            succ: Halves::new(&net, rows),
        };
        let adam = Adam::new(
            AdamConfig {
                lr: cfg.lr,
                ..AdamConfig::default()
            },
            net.params().len(),
        );
        let mut t = PixelTrainer {
            gamma: cfg.gamma_on(game.config()),
            rng: Pcg64Mcg::seed_from_u64(crate::policy::agent_seed(cfg.seed)),
            replay: Vec::with_capacity(cfg.replay.min(1 << 20)),
            replay_next: 0,
            slots: Vec::with_capacity(cfg.envs),
            next_episode: 0,
            frames: 0,
            log: RunLog::new(&net, u64::MAX, 0),
            next_eval: cfg.next_validation(0),
            target: net,
            adam,
            online,
            game,
            env,
            cfg: cfg.clone(),
            pixels,
            scratch,
        };
        for _ in 0..cfg.envs {
            let slot = t.start_episode();
            t.slots.push(slot);
        }
        Ok(t)
    }

    /// Checks a run's settings before anything is built: the config, and that `pixels` of
    /// `env` make a picture the value net's convolutions fit (its shape).
    pub fn check(
        env: &EnvConfig,
        cfg: &GeneralConfig,
        pixels: PixelConfig,
    ) -> Result<CnnShape, TrainError> {
        cfg.validate()?;
        unsupported(cfg)?;
        let game = Game::new(env.clone())?;
        let renderer = PixelRenderer::new(&game, pixels).map_err(|e| TrainError::Pixels(e.0))?;
        let shape = CnnShape::value(renderer.shape());
        shape
            .maps()
            .map_err(|e| TrainError::Pixels(format!("{pixels}: {}", e.0)))?;
        Ok(shape)
    }

    pub(super) fn start_episode(&mut self) -> Slot {
        let j = self.next_episode;
        self.next_episode += 1;
        let seed = self.cfg.seed.wrapping_add(j);
        Slot {
            episode: j,
            state: self.game.reset(seed),
            noise: Noise::of_episode(seed),
        }
    }

    /// Plays and learns until the next episode finishes (its metrics), or until the frame
    /// budget is spent (then `None`).
    pub fn train_until_episode(&mut self) -> Option<EpisodeMetrics> {
        let before = self.log.metrics.len();
        while !self.is_done() && self.log.metrics.len() == before {
            self.collect_step();
            let due = (self.frames.saturating_sub(self.cfg.warmup)) / self.cfg.frames_per_step;
            let ready = self.replay.len() >= self.cfg.batch && self.frames >= self.cfg.warmup;
            while ready && self.log.grad_steps < due {
                self.gradient_step();
            }
            if self.frames >= self.next_eval || self.is_done() {
                self.validate();
                self.next_eval = self.cfg.next_validation(self.frames);
            }
        }
        (self.log.metrics.len() > before).then(|| self.log.metrics[before].clone())
    }

    pub(super) fn is_done(&self) -> bool {
        self.frames >= self.cfg.frames
    }

    /// One frame of every episode being played (fewer at the end of the budget).
    fn collect_step(&mut self) {
        let eps = self.cfg.epsilon(self.frames);
        let n = (self.slots.len() as u64).min(self.cfg.frames - self.frames) as usize;
        let len = self.online.net.input_len();
        let na = self.game.n_actions();
        let sc = &mut self.scratch;
        sc.greedy.clear();
        let mut k = 0;
        for (i, slot) in self.slots[..n].iter().enumerate() {
            if self.rng.random::<f64>() < eps {
                sc.actions[i] = self.rng.random_range(0..na);
                continue;
            }
            sc.greedy.push(i);
            sc.succ_start[sc.greedy.len() - 1] = k;
            for a in 0..na {
                let mut s2 = slot.state;
                let st = self.game.step(&mut s2, a);
                self.online
                    .input(&self.game, &s2, &mut sc.succ_x[k * len..(k + 1) * len]);
                sc.succ_r[k] = st.reward as f32 * REWARD_SCALE;
                sc.succ_alive[k] = (!st.terminated) as u8 as f32 * self.gamma;
                k += 1;
            }
        }
        sc.succ_start[sc.greedy.len()] = k;
        if k > 0 {
            sc.succ
                .forward(&self.online.net, &sc.succ_x, k, &mut sc.values);
        }
        for (gi, &i) in sc.greedy.iter().enumerate() {
            let (a0, a1) = (sc.succ_start[gi], sc.succ_start[gi + 1]);
            let mut scores = [0.0f32; MAX_ACTIONS];
            for (j, a) in (a0..a1).enumerate() {
                scores[j] = sc.succ_r[a] + sc.succ_alive[a] * sc.values[a];
            }
            sc.actions[i] = argmax(&scores[..a1 - a0], Ties::Random, &mut self.rng);
        }
        for i in 0..n {
            let slot = self.slots[i];
            if self.replay.len() < self.cfg.replay {
                self.replay.push(slot.state);
            } else {
                self.replay[self.replay_next] = slot.state;
            }
            self.replay_next = (self.replay_next + 1) % self.cfg.replay;
            let mut s = slot.state;
            let st = self
                .game
                .step_noisy(&mut s, self.scratch.actions[i], &slot.noise);
            self.frames += 1;
            self.log.frames += 1;
            if st.done() {
                self.log.push_episode(slot.episode, &s, eps);
                self.slots[i] = self.start_episode();
            } else {
                self.slots[i].state = s;
            }
        }
    }

    /// Greedy validation of the online net on seeds `2^40 + j`; keeps the best weights.
    fn validate(&mut self) {
        let net = self.online();
        let hits = validation_hits(&self.env, &net, self.pixels, &self.cfg);
        let point = EvalPoint {
            episode: self.episodes_done(),
            mean_hits: hits,
            frames: self.frames,
        };
        self.log.push_eval(point, &net);
    }
}

/// Mean hits of the greedy policy of `net` (reward units, seeing `pixels`) over the run's
/// validation episodes (seeds `2^40 + j`), in parallel.
fn validation_hits(env: &EnvConfig, net: &Cnn, pixels: PixelConfig, cfg: &GeneralConfig) -> f64 {
    let Ok(game) = capped_game(env, cfg.eval_hit_cap) else {
        return 0.0;
    };
    let gamma = cfg.gamma_on(game.config());
    let total: u64 = (0..cfg.eval_episodes)
        .into_par_iter()
        .map(|j| {
            let Ok(v) = PixelNet::new(net.clone(), &game, pixels, BTreeMap::new()) else {
                return 0;
            };
            let mut agent = GreedyAgent::new(v, gamma, Ties::Random);
            play_episode(&game, &mut agent, EVAL_SEED_BASE + j).hits
        })
        .sum();
    total as f64 / cfg.eval_episodes.max(1) as f64
}
