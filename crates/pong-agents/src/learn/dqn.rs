//! DQN — thesis algorithm 1 (SPEC §3.2), the baseline: the same loop as the DVN with an
//! action-value net `Q(s, ·)` (one output per joint action), ε-greedy on Q, and the target
//! `t = r` if `s'` is terminal, else `r + γ·max_a' Q′(s', a')`, on the output of the action taken.

use crate::learn::dvn::{TrainOutcome, EVAL_SEED_BASE};
use crate::learn::replay::{Batch, ReplayBuffer};
use crate::learn::value::{argmax, Ties, ValueNet};
use crate::learn::{training_game, EpisodeMetrics, Nets, RunLog};
use crate::nn::{loss, Mlp, Output};
use pong_env::{EnvConfig, MAX_ACTIONS};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// DQN uses the DVN's hyperparameters (the thesis's tables); `model_based` does not apply.
pub type DqnConfig = crate::learn::dvn::DvnConfig;

/// Mean hits of the greedy policy `argmax Q` on the evaluation seeds, at `hit_cap`.
pub fn q_eval(env: &EnvConfig, net: &Mlp, episodes: u64, hit_cap: u64) -> f64 {
    let game = training_game(env, hit_cap);
    let (lo, hi) = game.obs_bounds();
    let agent = crate::agent::DqnAgent::new(ValueNet::new(net.clone(), lo, hi, 1), Ties::Random);
    crate::eval::evaluate(
        &game,
        || Box::new(agent.clone()),
        episodes,
        EVAL_SEED_BASE,
        &|| {},
    )
    .mean_hits
}

/// Trains a DQN on `env` (its `hit_cap` replaced by `cfg.hit_cap`).
pub fn train(
    env: &EnvConfig,
    cfg: &DqnConfig,
    on_episode: &mut dyn FnMut(&EpisodeMetrics),
) -> TrainOutcome {
    let game = training_game(env, cfg.hit_cap);
    let (d, k) = (game.obs_len(), game.n_actions());
    let mut nets = Nets::new(&game, cfg, k, Output::Linear);
    let mut ws = nets.online.net.workspace(cfg.batch);
    let mut target_ws = nets.target.workspace(cfg.batch);
    let mut replay = ReplayBuffer::new(cfg.replay, d, false);
    let mut rng = Pcg64Mcg::seed_from_u64(crate::agent::agent_seed(cfg.seed));
    let schedule = cfg.schedule();
    let n = cfg.batch;
    let mut batch = Batch::default();
    let (mut y, mut qt, mut dz) = (
        vec![0.0f32; n * k],
        vec![0.0f32; n * k],
        vec![0.0f32; n * k],
    );
    let mut t = vec![0.0f32; n];
    let (mut obs, mut next_obs) = (vec![0.0f32; d], vec![0.0f32; d]);
    let mut q = [0.0f32; MAX_ACTIONS];
    let mut log = RunLog::new(&nets.online.net, cfg);

    for ep in 0..cfg.episodes {
        let eps = schedule.epsilon(ep, cfg.episodes);
        let mut s = game.reset(cfg.seed.wrapping_add(ep));
        loop {
            let a = if rng.random::<f64>() < eps {
                rng.random_range(0..k)
            } else {
                nets.online.outputs(&game, &s, &mut q[..k]);
                argmax(&q[..k], Ties::Random, &mut rng)
            };
            nets.online.scale(&game, &s, &mut obs);
            let before = s;
            let st = game.step(&mut s, a);
            nets.online.scale(&game, &s, &mut next_obs);
            replay.push(&obs, a, st.reward as f32, &next_obs, st.terminated, &before);
            log.frames += 1;
            if replay.len() >= n {
                replay.sample(n, &mut rng, &mut batch);
                nets.target
                    .forward_batch(&batch.next_obs, n, &mut target_ws, &mut qt);
                for b in 0..n {
                    let max_q = qt[b * k..(b + 1) * k]
                        .iter()
                        .copied()
                        .fold(f32::NEG_INFINITY, f32::max);
                    t[b] = batch.reward[b] + cfg.gamma * (1.0 - batch.terminated[b]) * max_q;
                }
                nets.online
                    .net
                    .forward_batch(&batch.obs, n, &mut ws, &mut y);
                let l = loss::mse_selected(&y, k, &batch.action, &t, &mut dz);
                nets.online.net.backward(&batch.obs, n, &dz, &mut ws);
                nets.step(&ws.grads, l, &mut log);
            }
            if st.done() {
                break;
            }
        }
        let eval = |net: &Mlp| q_eval(env, net, cfg.eval_episodes, cfg.eval_hit_cap);
        log.end_episode(ep, &s, eps, &nets.online.net, eval, on_episode);
    }
    log.finish(nets.online.net)
}
