//! Building a general run and playing it: `envs` episodes at once, their greedy actions valued
//! in one batched pass, a gradient step every `frames_per_step` frames and a validation every
//! `eval_every`, until the frame budget is spent.

use super::{GeneralConfig, GeneralTrainer, Inputs, RunGame, Scratch, Slot, Source, REWARD_SCALE};
use crate::learn::nets::{Nets, NetsConfig};
use crate::learn::run_log::RunLog;
use crate::learn::{capped_game, EpisodeMetrics, EvalPoint, HyperparameterError};
use crate::learn::{TrainError, Trainer};
use crate::nn::{Mlp, Output, Pair, SplitWorkspace};
use crate::policy::{argmax, Ties};
use crate::value::Features;
use pong_env::{Noise, MAX_ACTIONS};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

impl GeneralTrainer {
    /// A fresh run on `source`.
    pub fn new(source: Source, cfg: &GeneralConfig) -> Result<Self, TrainError> {
        cfg.validate()?;
        if let Source::Family(f) = &source {
            f.validate()?;
        }
        let features = match (cfg.inputs, &source) {
            (Inputs::General, _) => Features::General(source.slots()),
            (Inputs::Plan, _) => Features::Plan(source.slots()),
            (Inputs::Obs, Source::Env(_)) => Features::Obs,
            (Inputs::Obs, Source::Family(_)) => {
                return Err(HyperparameterError {
                    field: "inputs",
                    reason: "obs reads one game's observation; a family needs general".into(),
                }
                .into())
            }
        };
        let first = capped_game(&source.config(cfg.seed, 0), cfg.hit_cap)?;
        let nets = Nets::new(
            &first,
            NetsConfig {
                hidden: &cfg.hidden,
                lr: cfg.lr,
                target_sync: cfg.target_sync,
                seed: cfg.seed,
            },
            1,
            Output::Linear,
            features,
        );
        let d = features.len(&first);
        let succ_rows = cfg.batch * MAX_ACTIONS * cfg.target_samples.max(1) as usize;
        let collect_rows = cfg.envs * MAX_ACTIONS;
        let scratch = Scratch {
            rows: vec![0; cfg.batch],
            x: vec![0.0; cfg.batch * d],
            succ_x: vec![0.0; succ_rows.max(collect_rows) * d],
            succ_r: vec![0.0; succ_rows.max(collect_rows)],
            succ_alive: vec![0.0; succ_rows.max(collect_rows)],
            succ_start: vec![0; cfg.batch.max(cfg.envs) + 1],
            vt: vec![0.0; succ_rows],
            vo: vec![0.0; succ_rows],
            y: vec![0.0; cfg.batch],
            t: vec![0.0; cfg.batch],
            dz: vec![0.0; cfg.batch],
            actions: vec![0; cfg.envs],
            greedy: Vec::with_capacity(cfg.envs),
            values: vec![0.0; collect_rows],
            ws: nets.online.net.workspace(collect_rows),
        };
        let mut t = GeneralTrainer {
            ws: SplitWorkspace::new(&nets.online.net, cfg.batch),
            target_ws: SplitWorkspace::new(&nets.target, succ_rows),
            online_succ_ws: SplitWorkspace::new(&nets.online.net, succ_rows),
            pair: Pair::new(),
            rng: Pcg64Mcg::seed_from_u64(crate::policy::agent_seed(cfg.seed)),
            replay_states: Vec::with_capacity(cfg.replay.min(1 << 20)),
            replay_games: Vec::with_capacity(cfg.replay.min(1 << 20)),
            replay_next: 0,
            slots: Vec::with_capacity(cfg.envs),
            next_episode: 0,
            frames: 0,
            log: RunLog::new(&nets.online.net, u64::MAX, 0),
            next_eval: cfg.next_validation(0),
            validated: Vec::new(),
            games: Vec::new(),
            nets,
            features,
            source,
            cfg: cfg.clone(),
            scratch,
        };
        for _ in 0..cfg.envs {
            let slot = t.start_episode()?;
            t.slots.push(slot);
        }
        Ok(t)
    }

    /// The features the net reads.
    pub fn features(&self) -> Features {
        self.features
    }

    /// The run's config.
    pub fn config(&self) -> &GeneralConfig {
        &self.cfg
    }

    /// What the run trains on.
    pub fn source(&self) -> &Source {
        &self.source
    }

    /// Env frames played so far.
    pub fn frames(&self) -> u64 {
        self.frames
    }

    /// Episodes finished so far.
    pub fn episodes_done(&self) -> u64 {
        self.log.metrics.len() as u64
    }

    /// Env frames at each validation.
    pub fn eval_frames(&self) -> Vec<u64> {
        self.log.evals.iter().map(|e| e.frames).collect()
    }

    /// The online net as it is now, in the game's reward units.
    pub fn online(&self) -> Mlp {
        in_reward_units(&self.nets.online.net)
    }

    /// Builds the game of episode `j` (a family draws a new one), returns its index.
    pub(super) fn game_for(&mut self, j: u64) -> Result<u32, TrainError> {
        if matches!(self.source, Source::Env(_)) && !self.games.is_empty() {
            return Ok(0);
        }
        let game = capped_game(&self.source.config(self.cfg.seed, j), self.cfg.hit_cap)?;
        let gamma = self.cfg.gamma_on(game.config());
        self.games.push(RunGame { game, gamma });
        Ok((self.games.len() - 1) as u32)
    }

    fn start_episode(&mut self) -> Result<Slot, TrainError> {
        let j = self.next_episode;
        self.next_episode += 1;
        let g = self.game_for(j)?;
        let state = self.games[g as usize]
            .game
            .reset(self.cfg.seed.wrapping_add(j));
        Ok(Slot {
            episode: j,
            game: g,
            state,
            noise: Noise::of_episode(self.cfg.seed.wrapping_add(j)),
        })
    }

    /// Plays and learns until the next episode finishes (its metrics), or until the frame
    /// budget is spent (then `None`).
    pub fn train_until_episode(&mut self) -> Option<EpisodeMetrics> {
        let before = self.log.metrics.len();
        while !self.is_done() && self.log.metrics.len() == before {
            self.collect_step();
            let due = (self.frames.saturating_sub(self.cfg.warmup)) / self.cfg.frames_per_step;
            let ready =
                self.replay_states.len() >= self.cfg.batch && self.frames >= self.cfg.warmup;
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

    /// One frame of every episode being played (fewer at the end of the budget).
    fn collect_step(&mut self) {
        let eps = self.cfg.epsilon(self.frames);
        let n = (self.slots.len() as u64).min(self.cfg.frames - self.frames) as usize;
        let d = self.features.len(&self.games[0].game);
        let sc = &mut self.scratch;
        // Which slots explore, and the successors of the others, valued in one pass.
        sc.greedy.clear();
        let actions = &mut sc.actions;
        let mut k = 0;
        for (i, slot) in self.slots[..n].iter().enumerate() {
            let g = &self.games[slot.game as usize];
            let na = g.game.n_actions();
            if self.rng.random::<f64>() < eps {
                actions[i] = self.rng.random_range(0..na);
                continue;
            }
            sc.greedy.push(i);
            sc.succ_start[sc.greedy.len() - 1] = k;
            for a in 0..na {
                let mut s2 = slot.state;
                let st = g.game.step(&mut s2, a);
                self.nets
                    .online
                    .scale(&g.game, &s2, &mut sc.succ_x[k * d..(k + 1) * d]);
                sc.succ_r[k] = st.reward as f32 * REWARD_SCALE;
                sc.succ_alive[k] = (!st.terminated) as u8 as f32 * g.gamma;
                k += 1;
            }
        }
        sc.succ_start[sc.greedy.len()] = k;
        if k > 0 {
            self.nets.online.net.forward_batch(
                &sc.succ_x[..k * d],
                k,
                &mut sc.ws,
                &mut sc.values[..k],
            );
        }
        for (gi, &i) in sc.greedy.iter().enumerate() {
            let (a0, a1) = (sc.succ_start[gi], sc.succ_start[gi + 1]);
            let mut scores = [0.0f32; MAX_ACTIONS];
            for (j, a) in (a0..a1).enumerate() {
                scores[j] = sc.succ_r[a] + sc.succ_alive[a] * sc.values[a];
            }
            actions[i] = argmax(&scores[..a1 - a0], Ties::Random, &mut self.rng);
        }
        for i in 0..n {
            let slot = self.slots[i];
            // Remember the state: the model gives its successors when it is replayed.
            if self.replay_states.len() < self.cfg.replay {
                self.replay_states.push(slot.state);
                self.replay_games.push(slot.game);
            } else {
                self.replay_states[self.replay_next] = slot.state;
                self.replay_games[self.replay_next] = slot.game;
            }
            self.replay_next = (self.replay_next + 1) % self.cfg.replay;
            let mut s = slot.state;
            let st = self.games[slot.game as usize].game.step_noisy(
                &mut s,
                self.scratch.actions[i],
                &slot.noise,
            );
            self.frames += 1;
            self.log.frames += 1;
            if st.done() {
                self.log.push_episode(slot.episode, &s, eps);
                // Games were validated when the run started: a new episode always starts.
                match self.start_episode() {
                    Ok(next) => self.slots[i] = next,
                    Err(_) => self.slots[i].state = s,
                }
            } else {
                self.slots[i].state = s;
            }
        }
    }

    /// The validations since the last call, each with the weights it judged (in reward units):
    /// snapshots of the net at every strength it went through.
    pub fn take_validated(&mut self) -> Vec<(EvalPoint, Mlp)> {
        std::mem::take(&mut self.validated)
    }
}

/// `net` trained on rewards scaled by [`REWARD_SCALE`], as a net in the game's reward units.
pub(super) fn in_reward_units(net: &Mlp) -> Mlp {
    let mut out = net.clone();
    let l = out.n_layers() - 1;
    let w: Vec<f32> = out
        .weight_out_in(l)
        .iter()
        .map(|v| v / REWARD_SCALE)
        .collect();
    let b: Vec<f32> = out.bias(l).iter().map(|v| v / REWARD_SCALE).collect();
    out.set_layer(l, &w, &b);
    out
}
