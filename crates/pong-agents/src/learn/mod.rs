//! Learning (SPEC §3): replay, exploration schedule, the Deep Value Network and DQN trainers,
//! and the tabular warm-up.

pub mod dqn;
pub mod dvn;
pub mod fnet;
pub mod replay;
pub mod schedule;
pub mod tabular;
pub mod value;

pub use replay::ReplayBuffer;
pub use value::ValueNet;

/// One row of `metrics.csv`: what one training episode did.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct EpisodeMetrics {
    /// Episode index, from 0.
    pub episode: u64,
    /// Hits in the episode.
    pub hits: u64,
    /// Frames in the episode.
    pub steps: u64,
    /// Exploration rate during the episode.
    pub epsilon: f64,
    /// Mean training loss over the episode's gradient steps (0 before training starts).
    pub mean_loss: f64,
    /// Wall-clock seconds since training started, at the end of the episode.
    pub wall_s: f64,
}

/// A periodic greedy evaluation during training.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct EvalPoint {
    /// Episodes trained when it ran.
    pub episode: u64,
    /// Mean hits of the greedy policy on the fixed evaluation seeds.
    pub mean_hits: f64,
}

/// The bookkeeping both trainers share: per-episode metrics, periodic greedy evaluations, and
/// the weights of the best evaluation (ties: the later one).
pub(crate) struct RunLog {
    start: std::time::Instant,
    metrics: Vec<EpisodeMetrics>,
    evals: Vec<EvalPoint>,
    best: crate::nn::Mlp,
    best_hits: f64,
    best_episode: u64,
    loss_sum: f64,
    loss_n: u64,
    /// Frames played.
    pub frames: u64,
    /// Gradient steps taken.
    pub grad_steps: u64,
    /// Frames the acting policy simulated.
    pub sim_frames: u64,
    /// Episodes between greedy evaluations (0: only after the last).
    eval_every: u64,
    /// Episodes in the run.
    episodes: u64,
}

impl RunLog {
    pub(crate) fn new(net: &crate::nn::Mlp, cfg: &dvn::DvnConfig) -> Self {
        RunLog {
            eval_every: cfg.eval_every,
            episodes: cfg.episodes,
            start: std::time::Instant::now(),
            metrics: Vec::new(),
            evals: Vec::new(),
            best: net.clone(),
            best_hits: f64::NEG_INFINITY,
            best_episode: 0,
            loss_sum: 0.0,
            loss_n: 0,
            frames: 0,
            grad_steps: 0,
            sim_frames: 0,
        }
    }

    /// Records one gradient step's loss.
    pub(crate) fn step(&mut self, loss: f32) {
        self.grad_steps += 1;
        self.loss_sum += loss as f64;
        self.loss_n += 1;
    }

    /// Closes episode `ep` (final state `s`, exploration `eps`): its metrics row, and a greedy
    /// evaluation of `net` by `eval` every `eval_every` episodes and after the last.
    pub(crate) fn end_episode(
        &mut self,
        ep: u64,
        s: &pong_env::State,
        eps: f64,
        net: &crate::nn::Mlp,
        eval: impl Fn(&crate::nn::Mlp) -> f64,
        on_episode: &mut dyn FnMut(&EpisodeMetrics),
    ) {
        let m = EpisodeMetrics {
            episode: ep,
            hits: s.hits,
            steps: s.steps,
            epsilon: eps,
            mean_loss: if self.loss_n > 0 {
                self.loss_sum / self.loss_n as f64
            } else {
                0.0
            },
            wall_s: self.start.elapsed().as_secs_f64(),
        };
        (self.loss_sum, self.loss_n) = (0.0, 0);
        on_episode(&m);
        self.metrics.push(m);
        if (self.eval_every > 0 && (ep + 1).is_multiple_of(self.eval_every))
            || ep + 1 == self.episodes
        {
            let hits = eval(net);
            self.evals.push(EvalPoint {
                episode: ep + 1,
                mean_hits: hits,
            });
            if hits >= self.best_hits {
                (self.best, self.best_hits, self.best_episode) = (net.clone(), hits, ep + 1);
            }
        }
    }

    /// The outcome, with `last` as the final weights.
    pub(crate) fn finish(self, last: crate::nn::Mlp) -> dvn::TrainOutcome {
        dvn::TrainOutcome {
            wall_s: self.start.elapsed().as_secs_f64(),
            metrics: self.metrics,
            evals: self.evals,
            last,
            best: self.best,
            best_episode: self.best_episode,
            best_hits: self.best_hits,
            frames: self.frames,
            grad_steps: self.grad_steps,
            sim_frames: self.sim_frames,
        }
    }
}

/// `env` with hit cap `hit_cap`: the game a trainer plays, or evaluates on.
pub(crate) fn training_game(env: &pong_env::EnvConfig, hit_cap: u64) -> pong_env::Game {
    pong_env::Game::new(pong_env::EnvConfig {
        hit_cap,
        ..env.clone()
    })
    .expect("config was validated")
}

/// The networks of a trainer — the online net (with its input scaling), its target copy and
/// Adam — built and stepped the same way by the DVN, DQN and fail-state trainers.
pub(crate) struct Nets {
    /// The net being trained.
    pub online: ValueNet,
    /// The target net V′ (Q′, F′).
    pub target: crate::nn::Mlp,
    adam: crate::nn::Adam,
    target_sync: u64,
}

impl Nets {
    /// Fresh nets for `game`: `cfg.hidden` hidden widths, `output` outputs, seeded by `cfg.seed`.
    pub(crate) fn new(
        game: &pong_env::Game,
        cfg: &dvn::DvnConfig,
        output: usize,
        out: crate::nn::Output,
    ) -> Self {
        Self::with_features(game, cfg, output, out, value::Features::Obs)
    }

    /// [`Nets::new`] reading `features`.
    pub(crate) fn with_features(
        game: &pong_env::Game,
        cfg: &dvn::DvnConfig,
        output: usize,
        out: crate::nn::Output,
        features: value::Features,
    ) -> Self {
        let shape = crate::nn::MlpShape {
            input: features.len(game),
            hidden: cfg.hidden.clone(),
            output,
            out,
        };
        let online =
            ValueNet::with_features(crate::nn::Mlp::new(shape, cfg.seed), game, features, 1);
        let adam = crate::nn::Adam::new(
            crate::nn::AdamConfig {
                lr: cfg.lr,
                ..crate::nn::AdamConfig::default()
            },
            online.net.params().len(),
        );
        Nets {
            target: online.net.clone(),
            online,
            adam,
            target_sync: cfg.target_sync,
        }
    }

    /// One gradient step with `grads` (of loss `loss`), recorded in `log`; every
    /// `target_sync` steps the target copies the online net.
    pub(crate) fn step(&mut self, grads: &[f32], loss: f32, log: &mut RunLog) {
        let adam = &mut self.adam;
        self.online.net.update(|p| adam.step(p, grads));
        log.step(loss);
        if log.grad_steps.is_multiple_of(self.target_sync) {
            self.target.copy_params_from(&self.online.net);
        }
    }
}
