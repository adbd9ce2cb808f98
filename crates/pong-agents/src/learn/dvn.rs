//! Deep Value Network training — thesis algorithm 4, exactly as docs/algorithms.md §3.1.
//!
//! Each frame: the action of the acting policy (greedy one-step on V by default; any search
//! policy can be plugged in as an [`Actor`]), replaced with probability ε by a uniform random
//! action; the transition `(s, a, r, s', terminated)` goes to the replay memory; once the
//! memory holds a batch, one gradient step on `(t − V(s))²` with `t = r` if `s'` is terminal,
//! else `r + γ·V′(s')` (bootstrapping through truncation); every C gradient steps `V′ ← V`.
//! Episodes are capped at `hit_cap` hits; ε follows eq. 3.2 per episode.
//!
//! Beyond the thesis: `model_based` replaces the TD(0) target with
//! `max_a [r(s,a) + γ·V′(T(s,a))]` (the game is known, so every action's successor can be
//! evaluated), and the greedy policy is evaluated every `eval_every` episodes on fixed seeds so
//! that the best weights are kept beside the last (the thesis's "catastrophic forgetting").

use super::error::check;
use super::replay::{Batch, ReplayBuffer};
use super::tables::{Table, TableChoice};
use super::trainer::{episode_config, episodic_trainer, train_to_end, EpisodeConfig, EpisodeRun};
use super::Trainer;
use super::{capped_game, Actor, EpisodeMetrics, EpsilonSchedule};
use super::{HyperparameterError, StateError, TrainError, TrainOutcome, TrainState};
use crate::eval::evaluate;
use crate::nn::{loss, Mlp, Output, Pair, SplitWorkspace};
use crate::policy::{GreedyAgent, Ties};
use crate::value::{CheckpointKind, Features, ValueNet};
use pong_env::{EnvConfig, Game};
use rand::RngExt;
use serde::{Deserialize, Serialize};

/// Seeds of the periodic greedy validation: `EVAL_SEED_BASE + j`, the validation range
/// ([`crate::seeds`]).
pub const EVAL_SEED_BASE: u64 = crate::seeds::VALIDATION;

/// Most training episodes a run may ask for.
pub const MAX_EPISODES: u64 = 10_000_000;
/// Most transitions a replay memory may hold.
pub const MAX_REPLAY: usize = 10_000_000;

/// Every hyperparameter of a DVN run (thesis tables 3.2 and 3.3), one line each.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DvnConfig {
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
    /// Use the model-based target `max_a [r + γ V′(T(s,a))]` instead of TD(0).
    pub model_based: bool,
    /// Episodes between greedy evaluations (0: only at the end).
    pub eval_every: u64,
    /// Episodes per greedy evaluation.
    pub eval_episodes: u64,
    /// Hit cap of the greedy evaluations (higher than `hit_cap`, to tell good policies apart).
    pub eval_hit_cap: u64,
    /// Seed of the run: network init, exploration, sampling; training episode i uses env seed
    /// `seed + i`.
    pub seed: u64,
}

impl Default for DvnConfig {
    fn default() -> Self {
        Self::small()
    }
}

impl DvnConfig {
    /// Thesis table 3.2 (`small`).
    pub fn small() -> Self {
        DvnConfig {
            episodes: 400,
            lr: 0.001,
            batch: 500,
            target_sync: 100,
            gamma: 0.95,
            replay: 100_000,
            eps_start: 1.0,
            eps_end: 0.05,
            eps_decay: 1.5,
            hit_cap: 15,
            hidden: vec![64],
            model_based: false,
            eval_every: 10,
            eval_episodes: 10,
            eval_hit_cap: 100,
            seed: 0,
        }
    }

    /// Thesis table 3.3 (`large`): lr 1e-4, C = 8, ε₀ = 0.8, 500 episodes.
    pub fn large() -> Self {
        DvnConfig {
            episodes: 500,
            lr: 0.0001,
            target_sync: 8,
            eps_start: 0.8,
            ..Self::small()
        }
    }

    /// The settings of `table`.
    pub fn table(table: Table) -> Self {
        match table {
            Table::Small => Self::small(),
            Table::Large => Self::large(),
        }
    }

    /// The settings of the table the game `env` gets ([`TableChoice::for_env`]).
    pub fn for_env(env: &EnvConfig) -> Self {
        Self::table(TableChoice::for_env(env).table)
    }

    /// Checks every field before anything is built.
    pub fn validate(&self) -> Result<(), HyperparameterError> {
        self.check_run()?;
        check::unit("gamma", self.gamma as f64)?;
        check::unit("eps_start", self.eps_start)?;
        check::unit("eps_end", self.eps_end)?;
        check::finite("eps_decay", self.eps_decay)?;
        check::count("hit_cap", self.hit_cap, u64::MAX)?;
        check::widths("hidden", &self.hidden)?;
        check::count("eval_episodes", self.eval_episodes, MAX_EPISODES)?;
        check::count("eval_hit_cap", self.eval_hit_cap, u64::MAX)?;
        Ok(())
    }

    /// The exploration schedule.
    pub fn schedule(&self) -> EpsilonSchedule {
        EpsilonSchedule {
            start: self.eps_start,
            end: self.eps_end,
            decay: self.eps_decay,
        }
    }
}

/// Mean hits of the greedy policy of `net` (reading the observation) on the evaluation seeds,
/// at `hit_cap`.
pub fn greedy_eval(
    env: &EnvConfig,
    net: &Mlp,
    gamma: f32,
    episodes: u64,
    hit_cap: u64,
) -> Result<f64, TrainError> {
    let game = capped_game(env, hit_cap)?;
    let v = ValueNet::with_features(net.clone(), &game, Features::Obs, 1);
    let agent = GreedyAgent::new(v, gamma, Ties::Random);
    let report = evaluate(
        &game,
        || Box::new(agent.clone()),
        episodes,
        EVAL_SEED_BASE,
        &|| {},
    );
    Ok(report.mean_hits)
}

/// Checks the settings every episode trainer's config has: `episodes`, `lr`, `batch` (at most
/// the memory), `target_sync` and the memory `replay`.
pub(crate) fn check_run(
    seed: u64,
    episodes: u64,
    lr: f32,
    batch: usize,
    target_sync: u64,
    replay: usize,
) -> Result<(), HyperparameterError> {
    check::count("episodes", episodes, MAX_EPISODES)?;
    let last = crate::seeds::VALIDATION - MAX_EPISODES;
    let why = "training episodes S, S + 1, … stay below the validation seeds at 2^40";
    check::at_most("seed", seed, last, why)?;
    check::positive("lr", lr as f64)?;
    check::count("batch", batch as u64, replay.min(MAX_REPLAY) as u64)?;
    check::count("target_sync", target_sync, u64::MAX)?;
    check::count("replay", replay as u64, MAX_REPLAY as u64)
}

episode_config!(DvnConfig, |c| c.eval_every);

/// The buffers of one gradient step, allocated once.
#[derive(Clone, Debug)]
struct Scratch {
    batch: Batch,
    /// `V(s)` of the batch, `[batch]`.
    y: Vec<f32>,
    /// Targets, `[batch]`.
    t: Vec<f32>,
    /// `∂L/∂z`, `[batch]`.
    dz: Vec<f32>,
    /// `V′` of the target rows, `[target rows]`.
    vt: Vec<f32>,
    /// Model-based targets: every action's successor of every row, its reward and whether it
    /// is alive, `[batch · actions]`.
    succ_obs: Vec<f32>,
    succ_r: Vec<f32>,
    succ_alive: Vec<f32>,
    /// The current and the next observation, scaled.
    obs: Vec<f32>,
    next_obs: Vec<f32>,
}

/// A DVN training run, one episode per [`DvnTrainer::train_episode`].
pub struct DvnTrainer {
    run: EpisodeRun<DvnConfig>,
    /// The acting policy.
    actor: Box<dyn Actor>,
    ws: SplitWorkspace,
    target_ws: SplitWorkspace,
    replay: ReplayBuffer,
    scratch: Scratch,
    /// The batch runs in two halves on two threads (see `nn::split`).
    pair: Option<Pair>,
}

impl DvnTrainer {
    /// A fresh run on `env` (its `hit_cap` replaced by `cfg.hit_cap`), acting with `actor`.
    pub fn new(
        env: &EnvConfig,
        cfg: &DvnConfig,
        actor: Box<dyn Actor>,
    ) -> Result<Self, TrainError> {
        cfg.validate()?;
        let game = capped_game(env, cfg.hit_cap)?;
        let d = game.obs_len();
        let n_actions = game.n_actions();
        let run = EpisodeRun::new(env, game, cfg, 1, Output::Linear, Features::Obs);
        let nets = &run.nets;
        let ws = SplitWorkspace::new(&nets.online.net, cfg.batch);
        let target_rows = if cfg.model_based {
            cfg.batch * n_actions
        } else {
            cfg.batch
        };
        let target_ws = SplitWorkspace::new(&nets.target, target_rows);
        let succ_rows = if cfg.model_based { target_rows } else { 0 };
        let scratch = Scratch {
            batch: Batch::default(),
            y: vec![0.0; cfg.batch],
            t: vec![0.0; cfg.batch],
            dz: vec![0.0; cfg.batch],
            vt: vec![0.0; target_rows],
            succ_obs: vec![0.0; succ_rows * d],
            succ_r: vec![0.0; succ_rows],
            succ_alive: vec![0.0; succ_rows],
            obs: vec![0.0; d],
            next_obs: vec![0.0; d],
        };
        Ok(DvnTrainer {
            run,
            actor,
            replay: ReplayBuffer::new(cfg.replay, d, cfg.model_based),
            ws,
            target_ws,
            scratch,
            pair: Pair::new(),
        })
    }

    /// The game being trained on (hit cap `cfg.hit_cap`).
    pub fn game(&self) -> &Game {
        &self.run.game
    }

    /// Episodes trained so far.
    pub fn episodes_done(&self) -> u64 {
        self.run.episode
    }

    /// The online net as it is now.
    pub fn online(&self) -> &ValueNet {
        &self.run.nets.online
    }

    /// The run's config.
    pub fn config(&self) -> &DvnConfig {
        &self.run.cfg
    }

    /// Plays and learns the next episode; returns its metrics row.
    pub fn train_episode(&mut self) -> &EpisodeMetrics {
        self.actor.start_episode();
        let cfg = &self.run.cfg;
        let eps = cfg.schedule().epsilon(self.run.episode, cfg.episodes);
        let n_actions = self.run.game.n_actions();
        let mut s = self.run.reset();
        let noise = self.run.noise();
        loop {
            let run = &mut self.run;
            let a = if run.rng.random::<f64>() < eps {
                match self.actor.explore(&run.game, &s, &mut run.nets.online) {
                    Some((a, sim)) => {
                        run.log.sim_frames += sim;
                        a
                    }
                    None => run.rng.random_range(0..n_actions),
                }
            } else {
                let (a, sim) = self
                    .actor
                    .act(&run.game, &s, &mut run.nets.online, &mut run.rng);
                run.log.sim_frames += sim;
                a
            };
            let (game, sc) = (&run.game, &mut self.scratch);
            run.nets.online.scale(game, &s, &mut sc.obs);
            let before = s;
            let st = game.step_noisy(&mut s, a, &noise);
            run.nets.online.scale(game, &s, &mut sc.next_obs);
            self.replay.push(
                &sc.obs,
                a,
                st.reward as f32,
                &sc.next_obs,
                st.terminated,
                &before,
            );
            run.log.frames += 1;
            if self.replay.len() >= run.cfg.batch {
                self.gradient_step();
            }
            if st.done() {
                break;
            }
        }
        let eval = |env: &EnvConfig, cfg: &DvnConfig, net: &Mlp| {
            greedy_eval(env, net, cfg.gamma, cfg.eval_episodes, cfg.eval_hit_cap)
                .unwrap_or(f64::NAN)
        };
        self.run.end_episode(&s, eps, eval)
    }

    /// One gradient step on a sampled batch (TD(0) or model-based targets).
    fn gradient_step(&mut self) {
        let run = &mut self.run;
        let (cfg, game, nets) = (&run.cfg, &run.game, &mut run.nets);
        let sc = &mut self.scratch;
        let n = cfg.batch;
        let n_actions = game.n_actions();
        let d = game.obs_len();
        self.replay.sample(n, &mut run.rng, &mut sc.batch);
        if cfg.model_based {
            for b in 0..n {
                for a in 0..n_actions {
                    let mut s2 = sc.batch.states[b];
                    let st2 = game.step(&mut s2, a);
                    let k = b * n_actions + a;
                    nets.online
                        .scale(game, &s2, &mut sc.succ_obs[k * d..(k + 1) * d]);
                    sc.succ_r[k] = st2.reward as f32;
                    sc.succ_alive[k] = (!st2.terminated) as u8 as f32;
                }
            }
            self.target_ws.forward(
                self.pair.as_mut(),
                &nets.target,
                &sc.succ_obs,
                n * n_actions,
                &mut sc.vt,
            );
            for b in 0..n {
                let mut best_t = f32::NEG_INFINITY;
                for a in 0..n_actions {
                    let k = b * n_actions + a;
                    best_t = best_t.max(sc.succ_r[k] + cfg.gamma * sc.succ_alive[k] * sc.vt[k]);
                }
                sc.t[b] = best_t;
            }
        } else {
            self.target_ws.forward(
                self.pair.as_mut(),
                &nets.target,
                &sc.batch.next_obs,
                n,
                &mut sc.vt,
            );
            for b in 0..n {
                sc.t[b] =
                    sc.batch.reward[b] + cfg.gamma * (1.0 - sc.batch.terminated[b]) * sc.vt[b];
            }
        }
        let t = &sc.t;
        let l = self.ws.loss_and_grad(
            self.pair.as_mut(),
            &nets.online.net,
            &sc.batch.obs,
            n,
            &mut sc.y,
            &mut sc.dz,
            |y, rows, dz| loss::mse_part(y, &t[rows], n, dz),
        );
        nets.step(&self.ws.grads, l, &mut run.log);
    }
}

impl Trainer for DvnTrainer {
    type Inputs<'a> = Box<dyn Actor>;
    type Outcome = TrainOutcome;
    const KIND: CheckpointKind = CheckpointKind::Dvn;

    /// The run saved in `st`, its acting policy `actor` going on from its saved state.
    fn restore(st: &TrainState, mut actor: Box<dyn Actor>) -> Result<Self, TrainError> {
        let (env, cfg) = EpisodeRun::saved_setup(st, Self::KIND, "a DVN run")?;
        actor.restore(st.get::<Option<String>>("actor")?.as_deref())?;
        let mut t = Self::new(&env, &cfg, actor)?;
        t.replay.restore(st, "replay")?;
        t.run.restore(st)?;
        Ok(t)
    }

    /// The whole state between episodes, the acting policy's included.
    fn save(&self) -> Result<TrainState, StateError> {
        let mut st = self.run.save_header(Self::KIND)?;
        st.put("actor", self.actor.save()?)?;
        self.replay.save(&mut st, "replay")?;
        self.run.save_nets_and_log(&mut st)?;
        Ok(st)
    }

    episodic_trainer!(evaluated);
}

/// Trains a DVN on `env` (its `hit_cap` replaced by `cfg.hit_cap`), acting with `actor`;
/// `on_episode` sees every episode's metrics as it ends.
pub fn train(
    env: &EnvConfig,
    cfg: &DvnConfig,
    actor: Box<dyn Actor>,
    on_episode: &mut dyn FnMut(&EpisodeMetrics),
) -> Result<TrainOutcome, TrainError> {
    Ok(train_to_end(DvnTrainer::new(env, cfg, actor)?, on_episode))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::learn::GreedyActor;

    #[test]
    fn same_seed_same_run() {
        let cfg = DvnConfig {
            episodes: 6,
            batch: 32,
            eval_every: 3,
            eval_episodes: 2,
            eval_hit_cap: 5,
            ..DvnConfig::small()
        };
        let run = || {
            let actor = Box::new(GreedyActor::new(cfg.gamma));
            train(&EnvConfig::small(), &cfg, actor, &mut |_| {}).unwrap()
        };
        let (a, b) = (run(), run());
        let strip = |o: &TrainOutcome| {
            o.metrics
                .iter()
                .map(|m| (m.hits, m.steps, m.epsilon, m.mean_loss))
                .collect::<Vec<_>>()
        };
        assert_eq!(strip(&a), strip(&b));
        assert_eq!(a.last, b.last);
        assert!(a.grad_steps > 0);
        assert_eq!(a.evals.len(), 2);
    }

    #[test]
    fn bad_hyperparameters_name_their_field() {
        let small_with = |change: fn(&mut DvnConfig)| {
            let mut c = DvnConfig::small();
            change(&mut c);
            c
        };
        let bad = [
            (small_with(|c| c.episodes = 0), "episodes"),
            (small_with(|c| c.lr = f32::NAN), "lr"),
            (
                small_with(|c| {
                    c.batch = 200_001;
                    c.replay = 200_000;
                }),
                "batch",
            ),
            (small_with(|c| c.gamma = 1.5), "gamma"),
            (small_with(|c| c.replay = usize::MAX), "replay"),
            (small_with(|c| c.hidden = vec![0]), "hidden"),
            (small_with(|c| c.episodes = u64::MAX), "episodes"),
            // Its training episodes would reach the validation seeds.
            (small_with(|c| c.seed = crate::seeds::VALIDATION), "seed"),
        ];
        for (cfg, field) in bad {
            let e = cfg.validate().unwrap_err();
            assert_eq!(e.field, field, "{e}");
        }
        let env = EnvConfig {
            width: -1.0,
            ..EnvConfig::small()
        };
        assert!(matches!(
            DvnTrainer::new(&env, &DvnConfig::small(), Box::new(GreedyActor::new(0.95))),
            Err(TrainError::Env(_))
        ));
    }
}
