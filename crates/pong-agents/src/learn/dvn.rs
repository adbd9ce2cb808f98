//! Deep Value Network training — thesis algorithm 4, exactly as SPEC §3.1.
//!
//! Each frame: the action of the acting policy (greedy one-step on V by default; any search
//! policy can be plugged in), replaced with probability ε by a uniform random action; the
//! transition `(s, a, r, s', terminated)` goes to the replay memory; once the memory holds a
//! batch, one gradient step on `(t − V(s))²` with `t = r` if `s'` is terminal, else
//! `r + γ·V′(s')` (bootstrapping through truncation); every C gradient steps `V′ ← V`.
//! Episodes are capped at `hit_cap` hits; ε follows eq. 3.2 per episode.
//!
//! Beyond the thesis: `model_based` replaces the TD(0) target with
//! `max_a [r(s,a) + γ·V′(T(s,a))]` (the game is known, so every action's successor can be
//! evaluated), and the greedy policy is evaluated every `eval_every` episodes on fixed seeds so
//! that the best weights are kept beside the last (the thesis's "catastrophic forgetting").

use crate::learn::replay::{Batch, ReplayBuffer};
use crate::learn::schedule::EpsilonSchedule;
use crate::learn::value::{greedy_action, Ties, ValueNet};
use crate::learn::{training_game, EpisodeMetrics, EvalPoint, Nets, RunLog};
use crate::nn::{loss, Mlp, MlpShape, Output, SplitWorkspace};
use pong_env::{EnvConfig, Game, State};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};

/// Seeds of the periodic greedy evaluation: `EVAL_SEED_BASE + j`, far from training seeds.
pub const EVAL_SEED_BASE: u64 = 1 << 40;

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

    /// The preset for an env preset name (`large` for `large`, `small` otherwise).
    pub fn for_env(name: &str) -> Self {
        if name == "large" {
            Self::large()
        } else {
            Self::small()
        }
    }

    /// Checks every field before anything is built.
    pub fn validate(&self) -> Result<(), String> {
        let positive = [
            ("episodes", self.episodes as f64),
            ("lr", self.lr as f64),
            ("batch", self.batch as f64),
            ("target_sync", self.target_sync as f64),
            ("replay", self.replay as f64),
            ("hit_cap", self.hit_cap as f64),
            ("eval_episodes", self.eval_episodes as f64),
            ("eval_hit_cap", self.eval_hit_cap as f64),
        ];
        for (name, v) in positive {
            if !(v > 0.0 && v.is_finite()) {
                return Err(format!("{name} must be positive"));
            }
        }
        if !(0.0..=1.0).contains(&self.gamma) {
            return Err("gamma must be in [0, 1]".into());
        }
        if !(0.0..=1.0).contains(&self.eps_start) || !(0.0..=1.0).contains(&self.eps_end) {
            return Err("eps_start and eps_end must be in [0, 1]".into());
        }
        if self.hidden.contains(&0) {
            return Err("hidden widths must be positive".into());
        }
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

/// The acting policy during training: the action in `s` given the current online net (ε
/// exploration is applied on top by the trainer). Returns the action and the frames its search
/// simulated.
pub type Actor<'a> = dyn FnMut(&Game, &State, &mut ValueNet, &mut Pcg64Mcg) -> (usize, u64) + 'a;

/// The greedy one-step actor (thesis algorithm 7).
pub fn greedy_actor(
    gamma: f32,
) -> impl FnMut(&Game, &State, &mut ValueNet, &mut Pcg64Mcg) -> (usize, u64) {
    move |game, s, v, rng| {
        (
            greedy_action(game, s, v, gamma, Ties::Random, rng),
            game.n_actions() as u64,
        )
    }
}

/// An actor that searches with `spec` (`rollout-dvn` or `mcts-dvn`: thesis algorithms 8 and 9
/// while training, figures 4.5/4.6 and 4.9), its leaf value being the online DVN as it trains
/// (the weights are copied into the search's net before every decision).
pub fn search_actor(
    spec: &crate::AgentSpec,
    env: &EnvConfig,
    cfg: &DvnConfig,
) -> Result<Box<Actor<'static>>, crate::SpecError> {
    use crate::search::{mcts::MctsAgent, rollout::RolloutAgent, Leaf};
    use crate::Agent;
    let game = Game::new(env.clone()).expect("config was validated");
    let (lo, hi) = game.obs_bounds();
    let shape = MlpShape {
        input: game.obs_len(),
        hidden: cfg.hidden.clone(),
        output: 1,
        out: Output::Linear,
    };
    let leaf = || {
        Leaf::Dvn(Box::new(ValueNet::new(
            Mlp::new(shape.clone(), 0),
            lo.clone(),
            hi.clone(),
            1,
        )))
    };
    /// An actor around a search agent whose DVN leaf follows the online net.
    fn acting<A: Agent + 'static>(
        mut agent: A,
        leaf_of: fn(&mut A) -> &mut Leaf,
        game: &Game,
        seed: u64,
    ) -> Box<Actor<'static>> {
        agent.reset(game, seed);
        Box::new(move |game, s, online, _rng| {
            if let Leaf::Dvn(v) = leaf_of(&mut agent) {
                v.net.copy_params_from(&online.net);
            }
            let before = agent.sim_frames();
            let a = agent.act(game, s);
            (a, agent.sim_frames() - before)
        })
    }
    match spec.name.as_str() {
        "greedy" => Ok(Box::new(greedy_actor(cfg.gamma))),
        "rollout-dvn" => {
            let agent = RolloutAgent::new(spec.rollout_config()?, leaf());
            Ok(acting(agent, RolloutAgent::leaf_mut, &game, cfg.seed))
        }
        "mcts-dvn" => {
            let agent = MctsAgent::new(spec.mcts_config()?, leaf());
            Ok(acting(agent, MctsAgent::leaf_mut, &game, cfg.seed))
        }
        other => Err(crate::SpecError::BadOption {
            agent: other.to_string(),
            reason: "train dvn --search takes greedy, rollout-dvn or mcts-dvn".into(),
        }),
    }
}

/// What a training run produced.
#[derive(Clone, Debug)]
pub struct TrainOutcome {
    /// One row per episode.
    pub metrics: Vec<EpisodeMetrics>,
    /// The periodic greedy evaluations.
    pub evals: Vec<EvalPoint>,
    /// Final weights.
    pub last: Mlp,
    /// Weights of the best greedy evaluation (ties: the later one).
    pub best: Mlp,
    /// Episodes trained when the best weights were taken.
    pub best_episode: u64,
    /// Mean hits of the best greedy evaluation.
    pub best_hits: f64,
    /// Frames played.
    pub frames: u64,
    /// Gradient steps taken.
    pub grad_steps: u64,
    /// Frames the acting policy simulated.
    pub sim_frames: u64,
    /// Wall-clock seconds.
    pub wall_s: f64,
}

/// Mean hits of the greedy policy of `net` on the evaluation seeds, at `hit_cap`.
pub fn greedy_eval(env: &EnvConfig, net: &Mlp, gamma: f32, episodes: u64, hit_cap: u64) -> f64 {
    let game = training_game(env, hit_cap);
    let (lo, hi) = game.obs_bounds();
    let agent =
        crate::agent::GreedyAgent::new(ValueNet::new(net.clone(), lo, hi, 1), gamma, Ties::Random);
    let report = crate::eval::evaluate(
        &game,
        || Box::new(agent.clone()),
        episodes,
        EVAL_SEED_BASE,
        &|| {},
    );
    report.mean_hits
}

/// Trains a DVN on `env` (its `hit_cap` is replaced by `cfg.hit_cap`), acting with `actor`.
/// `on_episode` sees every episode's metrics as it ends.
pub fn train(
    env: &EnvConfig,
    cfg: &DvnConfig,
    actor: &mut Actor<'_>,
    on_episode: &mut dyn FnMut(&EpisodeMetrics),
) -> TrainOutcome {
    let game = training_game(env, cfg.hit_cap);
    let d = game.obs_len();
    let n_actions = game.n_actions();
    let mut nets = Nets::new(&game, cfg, 1, Output::Linear);
    let mut ws = SplitWorkspace::new(&nets.online.net, cfg.batch);
    let target_rows = if cfg.model_based {
        cfg.batch * n_actions
    } else {
        cfg.batch
    };
    let mut target_ws = SplitWorkspace::new(&nets.target, target_rows);
    let mut replay = ReplayBuffer::new(cfg.replay, d, cfg.model_based);
    let mut rng = Pcg64Mcg::seed_from_u64(crate::agent::agent_seed(cfg.seed));
    let schedule = cfg.schedule();

    let mut batch = Batch::default();
    let mut y = vec![0.0f32; cfg.batch];
    let mut t = vec![0.0f32; cfg.batch];
    let mut dz = vec![0.0f32; cfg.batch];
    let mut vt = vec![0.0f32; target_rows];
    let mut succ_obs = vec![0.0f32; target_rows * d];
    let mut succ_r = vec![0.0f32; target_rows];
    let mut succ_alive = vec![0.0f32; target_rows];
    let (mut obs, mut next_obs) = (vec![0.0f32; d], vec![0.0f32; d]);

    let mut log = RunLog::new(&nets.online.net, cfg);

    // The batch runs in two halves on two threads (see `nn::split`): on the 400-episode
    // `small` run this took the wall time from 52.5 s (halves in turn) to 44.9 s.
    let pair = crate::nn::pair::Pair::new();
    for ep in 0..cfg.episodes {
        let eps = schedule.epsilon(ep, cfg.episodes);
        let mut s = game.reset(cfg.seed.wrapping_add(ep));
        loop {
            let a = if rng.random::<f64>() < eps {
                rng.random_range(0..n_actions)
            } else {
                let (a, sim) = actor(&game, &s, &mut nets.online, &mut rng);
                log.sim_frames += sim;
                a
            };
            nets.online.scale(&game, &s, &mut obs);
            let before = s;
            let st = game.step(&mut s, a);
            nets.online.scale(&game, &s, &mut next_obs);
            replay.push(&obs, a, st.reward as f32, &next_obs, st.terminated, &before);
            log.frames += 1;

            if replay.len() >= cfg.batch {
                replay.sample(cfg.batch, &mut rng, &mut batch);
                let n = cfg.batch;
                if cfg.model_based {
                    for b in 0..n {
                        for a in 0..n_actions {
                            let mut s2 = batch.states[b];
                            let st2 = game.step(&mut s2, a);
                            let k = b * n_actions + a;
                            nets.online
                                .scale(&game, &s2, &mut succ_obs[k * d..(k + 1) * d]);
                            succ_r[k] = st2.reward as f32;
                            succ_alive[k] = (!st2.terminated) as u8 as f32;
                        }
                    }
                    target_ws.forward(
                        pair.as_ref(),
                        &nets.target,
                        &succ_obs,
                        n * n_actions,
                        &mut vt,
                    );
                    for b in 0..n {
                        let mut best_t = f32::NEG_INFINITY;
                        for a in 0..n_actions {
                            let k = b * n_actions + a;
                            best_t = best_t.max(succ_r[k] + cfg.gamma * succ_alive[k] * vt[k]);
                        }
                        t[b] = best_t;
                    }
                } else {
                    target_ws.forward(pair.as_ref(), &nets.target, &batch.next_obs, n, &mut vt);
                    for b in 0..n {
                        t[b] = batch.reward[b] + cfg.gamma * (1.0 - batch.terminated[b]) * vt[b];
                    }
                }
                let t = &t;
                let l = ws.loss_and_grad(
                    pair.as_ref(),
                    &nets.online.net,
                    &batch.obs,
                    n,
                    &mut y,
                    &mut dz,
                    |y, rows, dz| loss::mse_part(y, &t[rows], n, dz),
                );
                nets.step(&ws.grads, l, &mut log);
            }
            if st.done() {
                break;
            }
        }
        let eval =
            |net: &Mlp| greedy_eval(env, net, cfg.gamma, cfg.eval_episodes, cfg.eval_hit_cap);
        log.end_episode(ep, &s, eps, &nets.online.net, eval, on_episode);
    }
    log.finish(nets.online.net)
}

#[cfg(test)]
mod tests {
    use super::*;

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
            let mut actor = greedy_actor(cfg.gamma);
            train(&EnvConfig::small(), &cfg, &mut actor, &mut |_| {})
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
}
