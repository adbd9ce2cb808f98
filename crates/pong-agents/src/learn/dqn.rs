//! DQN — thesis algorithm 1 (docs/algorithms.md §3.2), the baseline: the same loop as the DVN with an
//! action-value net `Q(s, ·)` (one output per joint action), ε-greedy on Q, and the target
//! `t = r` if `s'` is terminal, else `r + γ·max_a' Q′(s', a')`, on the output of the action taken.

use super::dvn::{DvnConfig, EVAL_SEED_BASE};
use super::replay::{Batch, ReplayBuffer};
use super::trainer::{episode_config, episodic_trainer, train_to_end, EpisodeRun, Trainer};
use super::{capped_game, EpisodeMetrics, EpsilonSchedule};
use super::{HyperparameterError, StateError, TrainError, TrainOutcome, TrainState};
use crate::eval::evaluate;
use crate::nn::{loss, Mlp, Output, Workspace};
use crate::policy::{argmax, DqnAgent, Ties};
use crate::value::{CheckpointKind, Features, ValueNet};
use pong_env::{EnvConfig, MAX_ACTIONS};
use rand::RngExt;
use serde::{Deserialize, Serialize};

/// Every hyperparameter of a DQN run; the thesis's DVN tables serve it too.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DqnConfig {
    /// Training episodes E.
    pub episodes: u64,
    /// Adam learning rate.
    pub lr: f32,
    /// Minibatch size.
    pub batch: usize,
    /// Gradient steps between target-network syncs C.
    pub target_sync: u64,
    /// Discount γ.
    pub gamma: f32,
    /// Replay memory capacity, transitions.
    pub replay: usize,
    /// ε of the first episode.
    pub eps_start: f64,
    /// ε floor.
    pub eps_end: f64,
    /// Total ε decrease per E episodes (eq. 3.2: 1.5).
    pub eps_decay: f64,
    /// Training episodes end after this many hits.
    pub hit_cap: u64,
    /// Hidden layer widths.
    pub hidden: Vec<usize>,
    /// Episodes between greedy evaluations (0: only at the end).
    pub eval_every: u64,
    /// Episodes per greedy evaluation.
    pub eval_episodes: u64,
    /// Hit cap of the greedy evaluations.
    pub eval_hit_cap: u64,
    /// Seed of the run: network init, exploration, sampling; training episode i uses env seed
    /// `seed + i`.
    pub seed: u64,
}

impl Default for DqnConfig {
    fn default() -> Self {
        Self::small()
    }
}

impl DqnConfig {
    /// The thesis's table 3.2 settings (`small`).
    pub fn small() -> Self {
        DvnConfig::small().into()
    }

    /// The thesis's table 3.3 settings (`large`).
    pub fn large() -> Self {
        DvnConfig::large().into()
    }

    /// The settings of the table the game `env` gets ([`super::TableChoice::for_env`]).
    pub fn for_env(env: &EnvConfig) -> Self {
        DvnConfig::for_env(env).into()
    }

    /// Checks every field before anything is built.
    pub fn validate(&self) -> Result<(), HyperparameterError> {
        self.as_dvn().validate()
    }

    /// The exploration schedule.
    pub fn schedule(&self) -> EpsilonSchedule {
        self.as_dvn().schedule()
    }

    /// The DVN settings with these values (TD(0) targets): the two share their tables and
    /// their checks.
    fn as_dvn(&self) -> DvnConfig {
        shared_fields!(self => DvnConfig { model_based: false })
    }
}

/// A `$to` with every field the DQN and DVN settings share taken from `$from`, and `$extra`
/// (the fields only `$to` has).
macro_rules! shared_fields {
    ($from:expr => $to:ident { $($extra:tt)* }) => {{
        let c = $from;
        $to {
            episodes: c.episodes,
            lr: c.lr,
            batch: c.batch,
            target_sync: c.target_sync,
            gamma: c.gamma,
            replay: c.replay,
            eps_start: c.eps_start,
            eps_end: c.eps_end,
            eps_decay: c.eps_decay,
            hit_cap: c.hit_cap,
            hidden: c.hidden.clone(),
            eval_every: c.eval_every,
            eval_episodes: c.eval_episodes,
            eval_hit_cap: c.eval_hit_cap,
            seed: c.seed,
            $($extra)*
        }
    }};
}
use shared_fields;

impl From<DvnConfig> for DqnConfig {
    /// The DQN settings of a DVN table (the DVN's `model_based` has no DQN counterpart).
    fn from(c: DvnConfig) -> Self {
        shared_fields!(&c => DqnConfig {})
    }
}

episode_config!(DqnConfig, |c| c.eval_every);

/// Mean hits of the greedy policy `argmax Q` on the evaluation seeds, at `hit_cap`.
pub fn q_eval(env: &EnvConfig, net: &Mlp, episodes: u64, hit_cap: u64) -> Result<f64, TrainError> {
    let game = capped_game(env, hit_cap)?;
    let q = ValueNet::with_features(net.clone(), &game, Features::Obs, 1);
    let agent = DqnAgent::new(q, Ties::Random);
    Ok(evaluate(
        &game,
        || Box::new(agent.clone()),
        episodes,
        EVAL_SEED_BASE,
        &|| {},
    )
    .mean_hits)
}

/// A DQN training run, one episode per [`DqnTrainer::train_episode`].
pub struct DqnTrainer {
    run: EpisodeRun<DqnConfig>,
    ws: Workspace,
    target_ws: Workspace,
    replay: ReplayBuffer,
    batch: Batch,
    /// `Q(s, ·)` and `Q′(s', ·)` of the batch, `∂L/∂z`: `[batch, actions]` each.
    y: Vec<f32>,
    qt: Vec<f32>,
    dz: Vec<f32>,
    /// Targets, `[batch]`.
    t: Vec<f32>,
    obs: Vec<f32>,
    next_obs: Vec<f32>,
}

impl DqnTrainer {
    /// A fresh run on `env` (its `hit_cap` replaced by `cfg.hit_cap`).
    pub fn new(env: &EnvConfig, cfg: &DqnConfig) -> Result<Self, TrainError> {
        cfg.validate()?;
        let game = capped_game(env, cfg.hit_cap)?;
        let (d, k, n) = (game.obs_len(), game.n_actions(), cfg.batch);
        let run = EpisodeRun::new(env, game, cfg, k, Output::Linear, Features::Obs);
        Ok(DqnTrainer {
            ws: run.nets.online.net.workspace(n),
            target_ws: run.nets.target.workspace(n),
            replay: ReplayBuffer::new(cfg.replay, d, false),
            batch: Batch::default(),
            y: vec![0.0; n * k],
            qt: vec![0.0; n * k],
            dz: vec![0.0; n * k],
            t: vec![0.0; n],
            obs: vec![0.0; d],
            next_obs: vec![0.0; d],
            run,
        })
    }

    /// Episodes trained so far.
    pub fn episodes_done(&self) -> u64 {
        self.run.episode
    }

    /// The run's config.
    pub fn config(&self) -> &DqnConfig {
        &self.run.cfg
    }

    /// Plays and learns the next episode (ε-greedy on Q); returns its metrics row.
    pub fn train_episode(&mut self) -> &EpisodeMetrics {
        let cfg = &self.run.cfg;
        let eps = cfg.schedule().epsilon(self.run.episode, cfg.episodes);
        let (k, n) = (self.run.game.n_actions(), cfg.batch);
        let mut q = [0.0f32; MAX_ACTIONS];
        let mut s = self.run.reset();
        let noise = self.run.noise();
        loop {
            let run = &mut self.run;
            let game = &run.game;
            let a = if run.rng.random::<f64>() < eps {
                run.rng.random_range(0..k)
            } else {
                run.nets.online.outputs(game, &s, &mut q[..k]);
                argmax(&q[..k], Ties::Random, &mut run.rng)
            };
            run.nets.online.scale(game, &s, &mut self.obs);
            let before = s;
            let st = game.step_noisy(&mut s, a, &noise);
            run.nets.online.scale(game, &s, &mut self.next_obs);
            self.replay.push(
                &self.obs,
                a,
                st.reward as f32,
                &self.next_obs,
                st.terminated,
                &before,
            );
            run.log.frames += 1;
            if self.replay.len() >= n {
                self.gradient_step();
            }
            if st.done() {
                break;
            }
        }
        let eval = |env: &EnvConfig, cfg: &DqnConfig, net: &Mlp| {
            q_eval(env, net, cfg.eval_episodes, cfg.eval_hit_cap).unwrap_or(f64::NAN)
        };
        self.run.end_episode(&s, eps, eval)
    }

    fn gradient_step(&mut self) {
        let run = &mut self.run;
        let (k, n, gamma) = (run.game.n_actions(), run.cfg.batch, run.cfg.gamma);
        self.replay.sample(n, &mut run.rng, &mut self.batch);
        let b = &self.batch;
        run.nets
            .target
            .forward_batch(&b.next_obs, n, &mut self.target_ws, &mut self.qt);
        for i in 0..n {
            let max_q = self.qt[i * k..(i + 1) * k]
                .iter()
                .copied()
                .fold(f32::NEG_INFINITY, f32::max);
            self.t[i] = b.reward[i] + gamma * (1.0 - b.terminated[i]) * max_q;
        }
        run.nets
            .online
            .net
            .forward_batch(&b.obs, n, &mut self.ws, &mut self.y);
        let l = loss::mse_selected(&self.y, k, &b.action, &self.t, &mut self.dz);
        run.nets
            .online
            .net
            .backward(&b.obs, n, &self.dz, &mut self.ws);
        run.nets.step(&self.ws.grads, l, &mut run.log);
    }
}

impl Trainer for DqnTrainer {
    type Inputs<'a> = ();
    type Outcome = TrainOutcome;
    const KIND: CheckpointKind = CheckpointKind::Dqn;

    fn restore(st: &TrainState, (): ()) -> Result<Self, TrainError> {
        let (env, cfg) = EpisodeRun::saved_setup(st, Self::KIND, "a DQN run")?;
        let mut t = Self::new(&env, &cfg)?;
        t.replay.restore(st, "replay")?;
        t.run.restore(st)?;
        Ok(t)
    }

    fn save(&self) -> Result<TrainState, StateError> {
        let mut st = self.run.save_header(Self::KIND)?;
        self.replay.save(&mut st, "replay")?;
        self.run.save_nets_and_log(&mut st)?;
        Ok(st)
    }

    episodic_trainer!(evaluated);
}

/// Trains a DQN on `env` (its `hit_cap` replaced by `cfg.hit_cap`).
pub fn train(
    env: &EnvConfig,
    cfg: &DqnConfig,
    on_episode: &mut dyn FnMut(&EpisodeMetrics),
) -> Result<TrainOutcome, TrainError> {
    Ok(train_to_end(DqnTrainer::new(env, cfg)?, on_episode))
}
