//! Training F: [`FnetConfig`] and the trainer.

use super::collect::{Collector, RANDOM_FRACTION};
use super::labels::eq33_label;
use super::measure::Measured;
use crate::learn::error::check;
use crate::learn::state::{get_states, put_states, Array};
use crate::learn::trainer::{episode_config, episodic_trainer, train_to_end};
use crate::learn::trainer::{EpisodeConfig, EpisodeRun};
use crate::learn::Trainer;
use crate::learn::{capped_game, EpisodeMetrics, HyperparameterError};
use crate::learn::{StateError, TrainError, TrainState};
use crate::nn::{loss, Mlp, Output, Workspace};
use crate::value::{Checkpoint, CheckpointKind, Features, ValueNet};
use pong_env::{EnvConfig, Game, State};
use rand::RngExt;
use serde::{Deserialize, Serialize};

// No greedy evaluations while training: F is measured after it.
episode_config!(FnetConfig, |_c| 0);

/// FNV-1a of a net's parameters (which DVN a run collected with).
fn params_hash(params: &[f32]) -> u64 {
    crate::io::fnv1a(&crate::io::f32_bytes(params))
}

/// Decision threshold of the target net inside eq. 3.3 while training.
const TRAINING_THRESHOLD: f32 = 0.5;

/// Every setting of a fail-state training run: the thesis's table 3.2 values for the network,
/// and what is beyond the thesis (all off: the faithful network).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FnetConfig {
    /// Training episodes.
    pub episodes: u64,
    /// Adam learning rate.
    pub lr: f32,
    /// Minibatch size.
    pub batch: usize,
    /// Gradient steps between target-network syncs C.
    pub target_sync: u64,
    /// State memory capacity.
    pub replay: usize,
    /// Collection episodes end after this many hits.
    pub hit_cap: u64,
    /// Hidden layer widths.
    pub hidden: Vec<usize>,
    /// Seed of the run: network init, collection, sampling; episode i uses env seed `seed + i`.
    pub seed: u64,
    /// What F reads: the observation (thesis) or also the balls' landing points relative to
    /// the rackets.
    pub features: Features,
    /// Weight fail-state labels by the batch's ratio of safe to fail labels (class balancing;
    /// at most 100).
    pub balance: bool,
    /// Hindsight labels: a state from which the episode went on to hit every ball before any
    /// miss was saved by the actions played, so it is labelled safe whatever the target net
    /// says (eq. 3.3 labels the others).
    pub hindsight: bool,
}

impl Default for FnetConfig {
    fn default() -> Self {
        FnetConfig {
            episodes: 400,
            lr: 0.001,
            batch: 500,
            target_sync: 100,
            replay: 100_000,
            hit_cap: 15,
            hidden: vec![64],
            seed: 0,
            features: Features::Obs,
            balance: false,
            hindsight: false,
        }
    }
}

impl FnetConfig {
    /// The improved network of `reproduce`: landing features and hindsight labels (class
    /// balancing hurts: the bootstrapped labels run away).
    pub fn improved() -> Self {
        FnetConfig {
            features: Features::Landing,
            hindsight: true,
            ..FnetConfig::default()
        }
    }

    /// Checks every field before anything is built.
    pub fn validate(&self) -> Result<(), HyperparameterError> {
        self.check_run()?;
        check::count("hit_cap", self.hit_cap, u64::MAX)?;
        check::widths("hidden", &self.hidden)?;
        Ok(())
    }
}

/// What a fail-state training run produced.
#[derive(Clone, Debug)]
pub struct FnetOutcome {
    /// The trained network (sigmoid output).
    pub net: Mlp,
    /// What it reads.
    pub features: Features,
    /// One row per episode (`epsilon` holds the random-action fraction).
    pub metrics: Vec<EpisodeMetrics>,
    /// Frames played.
    pub frames: u64,
    /// Wall-clock seconds.
    pub wall_s: f64,
}

/// The ring memory of collected states, with what hindsight knows of each.
#[derive(Clone, Debug)]
struct Memory {
    capacity: usize,
    states: Vec<State>,
    /// Proven safe: the episode went on to hit every ball after it.
    proven: Vec<bool>,
    /// The frame each slot was stored at (to tell an overwritten slot).
    stored_at: Vec<u64>,
    next: usize,
}

impl Memory {
    fn new(capacity: usize) -> Self {
        let reserve = capacity.min(1 << 20);
        Memory {
            capacity,
            states: Vec::with_capacity(reserve),
            proven: Vec::with_capacity(reserve),
            stored_at: Vec::with_capacity(reserve),
            next: 0,
        }
    }

    /// Stores `s` at frame `frame`; returns its slot.
    fn push(&mut self, s: State, frame: u64) -> usize {
        if self.states.len() < self.capacity {
            self.states.push(s);
            self.proven.push(false);
            self.stored_at.push(frame);
            self.states.len() - 1
        } else {
            let slot = self.next;
            self.states[slot] = s;
            self.proven[slot] = false;
            self.stored_at[slot] = frame;
            self.next = (self.next + 1) % self.capacity;
            slot
        }
    }
}

/// A fail-state training run, one episode per [`FnetTrainer::train_episode`].
pub struct FnetTrainer {
    run: EpisodeRun<FnetConfig>,
    /// Hash of the collection policy's DVN weights (0: none), to refuse resuming with another.
    dvn_hash: u64,
    ws: Workspace,
    target_ws: Workspace,
    memory: Memory,
    /// This episode's states still waiting for their balls to be hit: (slot, frame, balls).
    waiting: Vec<(usize, u64, u32)>,
    collector: Collector,
    /// Batch inputs `[batch, d]` and every action's successor `[batch · actions, d]`.
    x: Vec<f32>,
    succ: Vec<f32>,
    alive: Vec<f32>,
    /// Rows labelled safe by hindsight.
    known: Vec<bool>,
    ft: Vec<f32>,
    p: Vec<f32>,
    t: Vec<f32>,
    dz: Vec<f32>,
    weights: Vec<f32>,
}

impl FnetTrainer {
    /// A fresh run on `env` (its `hit_cap` replaced by `cfg.hit_cap`), the 20% greedy moves from
    /// `dvn`.
    pub fn new(
        env: &EnvConfig,
        cfg: &FnetConfig,
        dvn: Option<&ValueNet>,
    ) -> Result<Self, TrainError> {
        cfg.validate()?;
        let game = capped_game(env, cfg.hit_cap)?;
        let (d, k, n) = (cfg.features.len(&game), game.n_actions(), cfg.batch);
        let run = EpisodeRun::new(env, game, cfg, 1, Output::Sigmoid, cfg.features);
        Ok(FnetTrainer {
            dvn_hash: dvn.map_or(0, |v| params_hash(v.net.params())),
            ws: run.nets.online.net.workspace(n),
            target_ws: run.nets.target.workspace(n * k),
            memory: Memory::new(cfg.replay),
            waiting: Vec::new(),
            collector: Collector::new(dvn),
            x: vec![0.0; n * d],
            succ: vec![0.0; n * k * d],
            alive: vec![0.0; n * k],
            known: vec![false; n],
            ft: vec![0.0; n * k],
            p: vec![0.0; n],
            t: vec![0.0; n],
            dz: vec![0.0; n],
            weights: vec![1.0; n],
            run,
        })
    }

    /// Episodes trained so far.
    pub fn episodes_done(&self) -> u64 {
        self.run.episode
    }

    /// The run's config.
    pub fn config(&self) -> &FnetConfig {
        &self.run.cfg
    }

    /// Plays and learns the next episode; returns its metrics row.
    pub fn train_episode(&mut self) -> &EpisodeMetrics {
        let all_balls = (1u32 << self.run.game.n_balls()) - 1;
        let mut s = self.run.reset();
        let noise = self.run.noise();
        loop {
            let run = &mut self.run;
            let game = &run.game;
            let slot = self.memory.push(s, run.log.frames);
            let a = self.collector.act(game, &s, &mut run.rng);
            let before = s;
            let st = game.step_noisy(&mut s, a, &noise);
            if run.cfg.hindsight {
                self.waiting.push((slot, run.log.frames, all_balls));
                // A ball moving down before the step and up after it was hit at the floor.
                let hit = (0..game.n_balls())
                    .filter(|&i| before.balls[i].vy > 0.0 && s.balls[i].vy < 0.0)
                    .fold(0u32, |m, i| m | 1 << i);
                if hit != 0 && !st.terminated {
                    let memory = &mut self.memory;
                    for w in self.waiting.iter_mut() {
                        w.2 &= !hit;
                        // (Unless the slot has been overwritten since.)
                        if w.2 == 0 && memory.stored_at[w.0] == w.1 {
                            memory.proven[w.0] = true;
                        }
                    }
                    self.waiting.retain(|w| w.2 != 0);
                }
                if st.done() {
                    self.waiting.clear();
                }
            }
            run.log.frames += 1;
            if self.memory.states.len() >= run.cfg.batch {
                self.gradient_step();
            }
            if st.done() {
                break;
            }
        }
        self.run.end_episode(&s, RANDOM_FRACTION, |_, _, _| 0.0)
    }

    /// One gradient step on a sampled batch, labelled by hindsight or eq. 3.3.
    fn gradient_step(&mut self) {
        let run = &mut self.run;
        let (game, n, nets) = (&run.game, run.cfg.batch, &mut run.nets);
        let (d, k) = (run.cfg.features.len(game), game.n_actions());
        let memory = &self.memory;
        for (b, safe) in self.known.iter_mut().enumerate() {
            let i = run.rng.random_range(0..memory.states.len());
            *safe = run.cfg.hindsight && memory.proven[i];
            let sb = memory.states[i];
            nets.online
                .scale(game, &sb, &mut self.x[b * d..(b + 1) * d]);
            for a in 0..k {
                let mut s2 = sb;
                let st2 = game.step(&mut s2, a);
                let j = b * k + a;
                nets.online
                    .scale(game, &s2, &mut self.succ[j * d..(j + 1) * d]);
                self.alive[j] = (!st2.terminated) as u8 as f32;
            }
        }
        nets.target
            .forward_batch(&self.succ, n * k, &mut self.target_ws, &mut self.ft);
        for b in 0..n {
            self.t[b] = if self.known[b] {
                0.0
            } else {
                eq33_label(
                    &self.alive[b * k..(b + 1) * k],
                    &self.ft[b * k..(b + 1) * k],
                    TRAINING_THRESHOLD,
                )
            };
        }
        nets.online
            .net
            .forward_batch(&self.x, n, &mut self.ws, &mut self.p);
        let l = if run.cfg.balance {
            let pos = self.t.iter().sum::<f32>();
            let ratio = ((n as f32 - pos) / pos.max(1.0)).clamp(1.0, 100.0);
            for (w, &tb) in self.weights.iter_mut().zip(&self.t) {
                *w = 1.0 + (ratio - 1.0) * tb;
            }
            loss::bce_weighted(&self.p, &self.t, &self.weights, &mut self.dz)
        } else {
            loss::bce(&self.p, &self.t, &mut self.dz)
        };
        nets.online.net.backward(&self.x, n, &self.dz, &mut self.ws);
        nets.step(&self.ws.grads, l, &mut run.log);
    }
}

impl Trainer for FnetTrainer {
    type Inputs<'a> = Option<&'a ValueNet>;
    type Outcome = FnetOutcome;
    const KIND: CheckpointKind = CheckpointKind::Fnet;

    /// The run saved in `st`, its 20% greedy moves from `dvn` (the DVN it was started with).
    fn restore(st: &TrainState, dvn: Option<&ValueNet>) -> Result<Self, TrainError> {
        let (env, cfg) = EpisodeRun::saved_setup(st, Self::KIND, "a fail-state run")?;
        let mut t = Self::new(&env, &cfg, dvn)?;
        let saved: String = st.get("dvn_hash")?;
        if saved != format!("{:016x}", t.dvn_hash) {
            return Err(StateError(
                "was collected with another DVN (--model) than the one given".into(),
            )
            .into());
        }
        let len: usize = st.get("memory.len")?;
        let next: usize = st.get("memory.next")?;
        if len > t.run.cfg.replay || (next != 0 && next >= len) {
            return Err(
                StateError(format!("memory: {len} states (next {next}) do not fit")).into(),
            );
        }
        let m = &mut t.memory;
        m.states = get_states(st, "memory.states", len)?;
        m.proven = st
            .u8s("memory.proven", len)?
            .iter()
            .map(|&p| p != 0)
            .collect();
        m.stored_at = st.u64s("memory.stored_at", len)?.to_vec();
        m.next = next;
        t.run.restore(st)?;
        Ok(t)
    }

    fn save(&self) -> Result<TrainState, StateError> {
        let mut st = self.run.save_header(Self::KIND)?;
        st.put("dvn_hash", format!("{:016x}", self.dvn_hash))?;
        let m = &self.memory;
        st.put("memory.next", m.next)?;
        st.put("memory.len", m.states.len())?;
        put_states(&mut st, "memory.states", &m.states);
        st.put_array(
            "memory.proven",
            Array::U8(m.proven.iter().map(|&p| p as u8).collect()),
        );
        st.put_array("memory.stored_at", Array::U64(m.stored_at.clone()));
        self.run.save_nets_and_log(&mut st)?;
        Ok(st)
    }

    episodic_trainer!();

    /// None: F is measured against exact labels after training, not evaluated during it.
    fn evals(&self) -> &[crate::learn::EvalPoint] {
        &[]
    }

    /// The trained network and the run's metrics.
    fn finish(self) -> FnetOutcome {
        let features = self.run.cfg.features;
        let out = self.run.finish();
        FnetOutcome {
            net: out.last,
            features,
            metrics: out.metrics,
            frames: out.frames,
            wall_s: out.wall_s,
        }
    }
}

/// Trains F on `env`, the 20% greedy moves from `dvn`; `on_episode` sees every episode's
/// metrics as it ends.
pub fn train(
    env: &EnvConfig,
    cfg: &FnetConfig,
    dvn: Option<&ValueNet>,
    on_episode: &mut dyn FnMut(&EpisodeMetrics),
) -> Result<FnetOutcome, TrainError> {
    Ok(train_to_end(FnetTrainer::new(env, cfg, dvn)?, on_episode))
}

/// The checkpoint of a trained F on `game`, with what was measured of it in its metadata:
/// `threshold` (the one search prunes with), `auc`, `features`, `balance`, `hindsight`.
pub fn checkpoint(
    game: &Game,
    cfg: &FnetConfig,
    outcome: &FnetOutcome,
    m: &Measured,
) -> Checkpoint {
    let hyperparameters = serde_json::to_string(cfg).unwrap_or_default();
    let mut c = Checkpoint::new(
        CheckpointKind::Fnet,
        outcome.net.clone(),
        game,
        hyperparameters,
    );
    (c.obs_lo, c.obs_hi) = outcome.features.bounds(game);
    let meta = [
        ("threshold", m.threshold.to_string()),
        ("auc", m.auc.to_string()),
        ("features", outcome.features.name()),
        ("balance", cfg.balance.to_string()),
        ("hindsight", cfg.hindsight.to_string()),
    ];
    for (k, v) in meta {
        c.extra.insert(k.into(), v);
    }
    c
}
