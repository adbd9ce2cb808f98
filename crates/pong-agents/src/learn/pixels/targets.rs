//! The pixel recipe's learning step: replayed states get the model-based target
//! `max_a [r(s,a) + γ^k·V′(T(s,a))]` over every joint action, each successor rendered for the
//! target net; on a windy game each action's term is the mean over `target_samples` successors
//! of sampled winds (as in the general recipe).

use super::PixelTrainer;
use crate::learn::general::{action_value, samples_on, Held};
use crate::nn::loss;
use rand::RngExt;

impl PixelTrainer {
    /// One gradient step on replayed states with model-based targets.
    pub(super) fn gradient_step(&mut self) {
        let n = self.cfg.batch;
        let len = self.online.net.input_len();
        let game = &self.game;
        let samples = samples_on(game, self.cfg.target_samples);
        let sampled = self.cfg.target_samples > 0 && game.is_windy();
        let sc = &mut self.scratch;
        for r in sc.rows.iter_mut() {
            *r = self.rng.random_range(0..self.replay.len());
        }
        let mut k = 0;
        for (b, &row) in sc.rows.iter().enumerate() {
            let s = self.replay[row];
            self.online
                .input(game, &s, &mut sc.x[b * len..(b + 1) * len]);
            sc.succ_start[b] = k;
            let held = Held {
                game,
                gamma: self.gamma,
                frames: self.cfg.target_frames,
                sampled,
            };
            for a in 0..game.n_actions() * samples {
                let (s2, ret, disc) = held.successor(&s, a / samples, &mut self.rng);
                self.online
                    .input(game, &s2, &mut sc.succ_x[k * len..(k + 1) * len]);
                sc.succ_r[k] = ret;
                sc.succ_alive[k] = disc;
                k += 1;
            }
        }
        sc.succ_start[n] = k;
        sc.succ.forward(&self.target, &sc.succ_x, k, &mut sc.vt);
        for b in 0..n {
            let mut best = f32::NEG_INFINITY;
            for j in (sc.succ_start[b]..sc.succ_start[b + 1]).step_by(samples) {
                best = best.max(action_value(&sc.succ_r, &sc.succ_alive, &sc.vt, j, samples));
            }
            sc.t[b] = best;
        }
        let done = (self.frames as f64 / self.cfg.frames as f64).min(1.0) as f32;
        self.adam.cfg.lr = self.cfg.lr * (1.0 + (self.cfg.lr_end - 1.0) * done);
        // Forward and backward of the two halves on two threads; the gradient is their sum.
        let net = &self.online.net;
        let h = n.div_ceil(2);
        let (xa, xb) = sc.x.split_at(h * len);
        let [wa, wb] = &mut sc.train.0;
        let (ya, yb) = sc.y.split_at_mut(h);
        rayon::join(
            || net.forward(xa, h, wa, ya),
            || net.forward(xb, n - h, wb, yb),
        );
        let l = loss::mse(&sc.y, &sc.t, &mut sc.dz);
        let (da, db) = sc.dz.split_at(h);
        let [ga, gb] = &mut sc.grads;
        ga.fill(0.0);
        gb.fill(0.0);
        rayon::join(
            || net.backward(xa, wa, da, ga),
            || net.backward(xb, wb, db, gb),
        );
        for (a, b) in ga.iter_mut().zip(gb.iter()) {
            *a += *b;
        }
        let adam = &mut self.adam;
        let grads = &sc.grads[0];
        self.online.net.update(|p| adam.step(p, grads));
        self.log.step(l);
        if self.log.grad_steps.is_multiple_of(self.cfg.target_sync) {
            self.target.set_params(self.online.net.params());
        }
    }
}
