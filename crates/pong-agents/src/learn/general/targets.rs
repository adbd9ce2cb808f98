//! The general recipe's learning step: replayed states (their rackets redrawn for a family)
//! get the model-based target `max_a [r(s,a) + γ·V′(T(s,a))]` over every joint action; on a
//! windy game with `target_samples = K`, each action's term is the mean over K successors of
//! sampled winds.

use super::{GeneralTrainer, REWARD_SCALE};
use crate::nn::loss;
use pong_env::{Game, State};
use rand::RngExt;
use rand_pcg::Pcg64Mcg;

impl GeneralTrainer {
    /// One gradient step on replayed states with model-based targets.
    pub(super) fn gradient_step(&mut self) {
        let n = self.cfg.batch;
        let d = self.features.len(&self.games[0].game);
        let sc = &mut self.scratch;
        let len = self.replay_states.len();
        for r in sc.rows.iter_mut() {
            *r = self.rng.random_range(0..len);
        }
        let mut k = 0;
        for (b, &row) in sc.rows.iter().enumerate() {
            let g = &self.games[self.replay_games[row] as usize];
            let mut s = self.replay_states[row];
            let p = self.cfg.racket_resample;
            if p > 0.0 && self.rng.random_bool(p) {
                resample_rackets(&g.game, &mut s, &mut self.rng);
            }
            self.nets
                .online
                .scale(&g.game, &s, &mut sc.x[b * d..(b + 1) * d]);
            sc.succ_start[b] = k;
            let samples = samples_on(&g.game, self.cfg.target_samples);
            let sampled = self.cfg.target_samples > 0 && g.game.is_windy();
            let held = Held {
                game: &g.game,
                gamma: g.gamma,
                frames: self.cfg.target_frames,
                sampled,
            };
            for a in 0..g.game.n_actions() * samples {
                let (s2, ret, disc) = held.successor(&s, a / samples, &mut self.rng);
                self.nets
                    .online
                    .scale(&g.game, &s2, &mut sc.succ_x[k * d..(k + 1) * d]);
                sc.succ_r[k] = ret;
                sc.succ_alive[k] = disc;
                k += 1;
            }
        }
        sc.succ_start[n] = k;
        let (games, replay_games) = (&self.games, &self.replay_games);
        let samples_of = |row: usize| {
            samples_on(
                &games[replay_games[row] as usize].game,
                self.cfg.target_samples,
            )
        };
        self.target_ws.forward(
            self.pair.as_mut(),
            &self.nets.target,
            &sc.succ_x[..k * d],
            k,
            &mut sc.vt[..k],
        );
        if self.cfg.double_q {
            self.online_succ_ws.forward(
                self.pair.as_mut(),
                &self.nets.online.net,
                &sc.succ_x[..k * d],
                k,
                &mut sc.vo[..k],
            );
            for b in 0..n {
                let k = samples_of(sc.rows[b]);
                let (mut best, mut at) = (f32::NEG_INFINITY, sc.succ_start[b]);
                for j in (sc.succ_start[b]..sc.succ_start[b + 1]).step_by(k) {
                    let v = action_value(&sc.succ_r, &sc.succ_alive, &sc.vo, j, k);
                    if v > best {
                        (best, at) = (v, j);
                    }
                }
                sc.t[b] = action_value(&sc.succ_r, &sc.succ_alive, &sc.vt, at, k);
            }
        } else {
            for b in 0..n {
                let k = samples_of(sc.rows[b]);
                let mut best = f32::NEG_INFINITY;
                for j in (sc.succ_start[b]..sc.succ_start[b + 1]).step_by(k) {
                    best = best.max(action_value(&sc.succ_r, &sc.succ_alive, &sc.vt, j, k));
                }
                sc.t[b] = best;
            }
        }
        if self.cfg.target_eps > 0.0 {
            let eps = self.cfg.target_eps as f32;
            for b in 0..n {
                let k = samples_of(sc.rows[b]);
                let succ = (sc.succ_start[b]..sc.succ_start[b + 1]).step_by(k);
                let count = succ.len() as f32;
                let sum: f32 = succ
                    .map(|j| action_value(&sc.succ_r, &sc.succ_alive, &sc.vt, j, k))
                    .sum();
                sc.t[b] = (1.0 - eps) * sc.t[b] + eps * sum / count;
            }
        }
        let done = (self.frames as f64 / self.cfg.frames as f64).min(1.0) as f32;
        self.nets.adam.cfg.lr = self.cfg.lr * (1.0 + (self.cfg.lr_end - 1.0) * done);
        let t = &sc.t;
        let l = self.ws.loss_and_grad(
            self.pair.as_mut(),
            &self.nets.online.net,
            &sc.x,
            n,
            &mut sc.y,
            &mut sc.dz,
            |y, rows, dz| loss::mse_part(y, &t[rows], n, dz),
        );
        self.nets.step(&self.ws.grads, l, &mut self.log);
    }
}

/// An action held for a target's frames on a game with its discount per frame, the wind of
/// each frame sampled from the trainer's generator or expected.
pub(crate) struct Held<'a> {
    pub game: &'a Game,
    pub gamma: f32,
    pub frames: u64,
    pub sampled: bool,
}

impl Held<'_> {
    /// The state after holding `a` from `s`, the discounted scaled reward on the way and the
    /// discount left for the successor's value (0 if the episode ended).
    #[inline]
    pub fn successor(&self, s: &State, a: usize, rng: &mut Pcg64Mcg) -> (State, f32, f32) {
        let mut s2 = *s;
        let (mut ret, mut disc) = (0.0f32, 1.0f32);
        for _ in 0..self.frames {
            let st = if self.sampled {
                self.game.step_sampled(&mut s2, a, rng)
            } else {
                self.game.step(&mut s2, a)
            };
            ret += disc * st.reward as f32 * REWARD_SCALE;
            if st.terminated {
                disc = 0.0;
                break;
            }
            disc *= self.gamma;
        }
        (s2, ret, disc)
    }
}

/// Successors per action on `game` with `target_samples` asked: one on a game without wind or
/// with the expected wind (0), else that many.
pub(crate) fn samples_on(game: &Game, target_samples: u32) -> usize {
    if game.is_windy() {
        target_samples.max(1) as usize
    } else {
        1
    }
}

/// The target term of the action whose `k` successors start at `j`: `r + γ^k·v` of the one
/// successor, or their mean.
#[inline]
pub(crate) fn action_value(r: &[f32], alive: &[f32], v: &[f32], j: usize, k: usize) -> f32 {
    if k == 1 {
        return r[j] + alive[j] * v[j];
    }
    (j..j + k).map(|i| r[i] + alive[i] * v[i]).sum::<f32>() / k as f32
}

/// Moves the rackets of `s` to places drawn uniformly over the floor, in their order and apart
/// (unchanged if 16 draws all overlap).
pub(super) fn resample_rackets(game: &Game, s: &mut State, rng: &mut Pcg64Mcg) {
    let (lo, hi) = game.racket_bounds();
    let m = game.n_rackets();
    let w = game.config().racket_width;
    let mut c = [0.0f64; pong_env::MAX_RACKETS];
    for _ in 0..16 {
        for v in c[..m].iter_mut() {
            *v = rng.random_range(lo..=hi);
        }
        c[..m].sort_by(f64::total_cmp);
        if c[..m].windows(2).all(|p| p[1] - p[0] >= w) {
            s.rackets[..m].copy_from_slice(&c[..m]);
            return;
        }
    }
}
