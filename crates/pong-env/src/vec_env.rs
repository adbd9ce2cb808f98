//! `VecEnv`: N games stepped together, laid out as a struct of arrays for throughput.
//!
//! Every field of every ball and racket is one contiguous array over the envs (`x[b·n + e]`),
//! so one step is a handful of loops over `e` that the compiler vectorises. On x86-64 the same
//! loops are also compiled for AVX2 and picked at run time when the CPU has it; the default
//! build stays portable. The physics is exactly [`Game::step`]'s (same `f64` operations in the
//! same order), which a test checks state by state.
//!
//! ## Seeding and auto-reset
//! Env `e`'s `j`-th episode uses seed `S + e + j·n`, so the episodes a vector env plays are the
//! episodes `S, S+1, S+2, …` of a scalar env. Auto-reset follows Gymnasium's "next step" mode:
//! the step after an env's episode ended resets it (its action is ignored, its reward is 0 and
//! both flags are false), so the final state of every episode is observable.

use crate::game::{Game, State, Step};
use crate::{EnvConfig, MAX_RACKETS};

/// N games in struct-of-arrays layout. See the module doc for seeding and auto-reset.
#[derive(Clone, Debug)]
pub struct VecEnv {
    game: Game,
    n: usize,
    seed: u64,
    /// Ball centre x, `[ball · n + env]`, px.
    x: Vec<f64>,
    /// Ball centre y, `[ball · n + env]`, px.
    y: Vec<f64>,
    /// Ball x-velocity, `[ball · n + env]`, px per frame.
    vx: Vec<f64>,
    /// Ball y-velocity, `[ball · n + env]`, px per frame.
    vy: Vec<f64>,
    /// Racket centres, `[racket · n + env]`, px.
    c: Vec<f64>,
    /// Racket displacement of each joint action, `[racket · 81 + action]`, px.
    moves: Vec<f64>,
    /// Hits so far in each env's episode, `[env]`.
    hits: Vec<u64>,
    /// Frames so far in each env's episode, `[env]`.
    steps: Vec<u64>,
    /// Episodes started by each env, `[env]` (the current one included).
    episodes: Vec<u64>,
    /// Last step's reward, `[env]`.
    reward: Vec<f64>,
    /// Last step's terminated flag (0 or 1), `[env]`.
    terminated: Vec<u8>,
    /// Last step's truncated flag (0 or 1), `[env]`.
    truncated: Vec<u8>,
    /// Scratch: distance from each env's ball to its nearest racket, `[env]`, px.
    nearest: Vec<f64>,
    /// Scratch: the envs whose rackets collided this step (capacity `n`).
    frozen: Vec<usize>,
    /// Scratch: their states before the balls moved (capacity `n`).
    saved: Vec<State>,
    /// Scratch: whether the env's episode ended on the previous step (0 or 1), `[env]`.
    pending: Vec<u8>,
}

impl VecEnv {
    /// `n` envs of one config; env `e` starts with episode seed `seed + e`.
    pub fn new(cfg: EnvConfig, n: usize, seed: u64) -> Result<Self, crate::ConfigError> {
        let game = Game::new(cfg)?;
        let (k, m) = (game.n_balls(), game.n_rackets());
        let mut moves = vec![0.0; MAX_RACKETS * crate::game::MAX_ACTIONS];
        let mut digits = [1usize; MAX_RACKETS];
        for a in 0..game.n_actions() {
            let mut rest = a;
            for d in digits.iter_mut().take(m) {
                *d = rest % 3;
                rest /= 3;
            }
            for (i, d) in digits.iter().enumerate().take(m) {
                moves[i * crate::game::MAX_ACTIONS + a] =
                    game.config().racket_speed * (*d as f64 - 1.0);
            }
        }
        let mut v = VecEnv {
            n,
            seed,
            x: vec![0.0; k * n],
            y: vec![0.0; k * n],
            vx: vec![0.0; k * n],
            vy: vec![0.0; k * n],
            c: vec![0.0; m * n],
            moves,
            hits: vec![0; n],
            steps: vec![0; n],
            episodes: vec![0; n],
            reward: vec![0.0; n],
            terminated: vec![0; n],
            truncated: vec![0; n],
            nearest: vec![0.0; n],
            frozen: Vec::with_capacity(n * MAX_RACKETS * MAX_RACKETS),
            saved: Vec::with_capacity(n),
            pending: vec![0; n],
            game,
        };
        for e in 0..n {
            v.reset_env(e);
        }
        Ok(v)
    }

    /// Number of envs.
    pub fn len(&self) -> usize {
        self.n
    }
    /// Whether there are no envs.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }
    /// The game every env plays.
    pub fn game(&self) -> &Game {
        &self.game
    }
    /// Last step's rewards, one per env.
    pub fn rewards(&self) -> &[f64] {
        &self.reward
    }
    /// Last step's terminated flags (0 or 1), one per env.
    pub fn terminated(&self) -> &[u8] {
        &self.terminated
    }
    /// Last step's truncated flags (0 or 1), one per env.
    pub fn truncated(&self) -> &[u8] {
        &self.truncated
    }

    /// The seed of env `e`'s current episode.
    pub fn episode_seed(&self, e: usize) -> u64 {
        self.seed + e as u64 + (self.episodes[e] - 1) * self.n as u64
    }

    fn reset_env(&mut self, e: usize) {
        let seed = self.seed + e as u64 + self.episodes[e] * self.n as u64;
        self.episodes[e] += 1;
        let s = self.game.reset(seed);
        self.set_state(e, &s);
    }

    /// Overwrites env `e` with state `s` (its episode seed is unchanged).
    pub fn set_state(&mut self, e: usize, s: &State) {
        let n = self.n;
        for (b, ball) in s.balls[..self.game.n_balls()].iter().enumerate() {
            self.x[b * n + e] = ball.x;
            self.y[b * n + e] = ball.y;
            self.vx[b * n + e] = ball.vx;
            self.vy[b * n + e] = ball.vy;
        }
        for i in 0..self.game.n_rackets() {
            self.c[i * n + e] = s.rackets[i];
        }
        self.hits[e] = s.hits;
        self.steps[e] = s.steps;
    }

    /// Env `e`'s current state as a scalar [`State`].
    pub fn state(&self, e: usize) -> State {
        let n = self.n;
        let mut s = State::default();
        for (b, ball) in s.balls[..self.game.n_balls()].iter_mut().enumerate() {
            ball.x = self.x[b * n + e];
            ball.y = self.y[b * n + e];
            ball.vx = self.vx[b * n + e];
            ball.vy = self.vy[b * n + e];
        }
        for i in 0..self.game.n_rackets() {
            s.rackets[i] = self.c[i * n + e];
        }
        s.hits = self.hits[e];
        s.steps = self.steps[e];
        s
    }

    /// Last step's result of env `e`.
    pub fn last_step(&self, e: usize) -> Step {
        Step {
            reward: self.reward[e],
            terminated: self.terminated[e] != 0,
            truncated: self.truncated[e] != 0,
        }
    }

    /// Writes every env's raw observation (SPEC §1.5) into `out`, `[env · obs_len + j]`.
    pub fn observe(&self, out: &mut [f32]) {
        let len = self.game.obs_len();
        let mut s_buf = [0.0f32; 4 * crate::MAX_BALLS + MAX_RACKETS];
        for (e, o) in out.chunks_exact_mut(len).enumerate().take(self.n) {
            self.game.observe(&self.state(e), &mut s_buf[..len]);
            o.copy_from_slice(&s_buf[..len]);
        }
    }

    /// Steps every env with its joint action, `actions[e] < n_actions` (one per env). Envs
    /// whose episode ended on the previous step are reset instead (see the module doc).
    ///
    /// # Panics
    /// If `actions.len() != len()` or an action is out of range.
    pub fn step(&mut self, actions: &[u32]) {
        assert_eq!(actions.len(), self.n, "one action per env");
        let n_actions = self.game.n_actions() as u32;
        assert!(
            actions.iter().all(|&a| a < n_actions),
            "action out of range"
        );
        // Envs whose episode ended last step, to reset after the (discarded) physics.
        let mut any_pending = 0u8;
        for ((p, t), u) in self
            .pending
            .iter_mut()
            .zip(&self.terminated)
            .zip(&self.truncated)
        {
            *p = t | u;
            any_pending |= *p;
        }
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the CPU supports AVX2, checked just above.
                unsafe { self.physics_avx2(actions) };
            } else {
                self.physics(actions);
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        self.physics(actions);
        for e in 0..self.n {
            if any_pending == 0 || self.pending[e] == 0 {
                continue;
            }
            self.reset_env(e);
            self.reward[e] = 0.0;
            self.terminated[e] = 0;
            self.truncated[e] = 0;
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn physics_avx2(&mut self, actions: &[u32]) {
        self.physics(actions);
    }

    /// SPEC §1.4 over all envs, one simple loop per phase so that each vectorises.
    #[inline(always)]
    fn physics(&mut self, actions: &[u32]) {
        let n = self.n;
        let (k, m) = (self.game.n_balls(), self.game.n_rackets());
        let cfg = self.game.config();
        let (c_min, c_max) = self.game.racket_bounds();
        let reach = self.game.reach();
        let r = cfg.ball_radius;
        let right = cfg.width - r;
        let floor = cfg.height - r;
        let (width, w, speed) = (cfg.width, cfg.racket_width, cfg.racket_speed);
        let (hit_cap, max_steps) = (cfg.hit_cap, cfg.max_steps);

        // 1. Rackets.
        if m == 1 {
            // One racket: the move is `speed·(a − 1)`, the same product the table holds.
            for (c, &a) in self.c[..n].iter_mut().zip(actions) {
                *c = (*c + speed * (a as f64 - 1.0)).max(c_min).min(c_max);
            }
        } else {
            for i in 0..m {
                let mv = &self.moves[i * crate::game::MAX_ACTIONS..][..crate::game::MAX_ACTIONS];
                for (c, &a) in self.c[i * n..][..n].iter_mut().zip(actions) {
                    *c = (*c + mv[a as usize]).max(c_min).min(c_max);
                }
            }
        }
        // 2. Collisions: remember the colliding envs so their balls can be put back.
        self.frozen.clear();
        for i in 0..m {
            for j in i + 1..m {
                for e in 0..n {
                    if (self.c[i * n + e] - self.c[j * n + e]).abs() < w {
                        self.frozen.push(e);
                    }
                }
            }
        }
        if !self.frozen.is_empty() {
            self.frozen.sort_unstable();
            self.frozen.dedup();
            self.saved.clear();
            for &e in &self.frozen {
                let s = self.state(e);
                self.saved.push(s);
            }
        }
        self.reward[..n].fill(0.0);
        self.terminated[..n].fill(0);
        // 3 and 4. Balls and floor.
        let near = &mut self.nearest[..n];
        for b in 0..k {
            let xs = &mut self.x[b * n..][..n];
            let vxs = &mut self.vx[b * n..][..n];
            for (x, vx) in xs.iter_mut().zip(vxs.iter_mut()) {
                let nx = *x + *vx;
                let (lo, hi) = (nx < r, nx > right);
                *x = if lo {
                    2.0 * r - nx
                } else if hi {
                    2.0 * right - nx
                } else {
                    nx
                };
                *vx = if lo | hi { -*vx } else { *vx };
            }
            let ys = &mut self.y[b * n..][..n];
            let vys = &mut self.vy[b * n..][..n];
            for (y, vy) in ys.iter_mut().zip(vys.iter_mut()) {
                let ny = *y + *vy;
                let top = ny < r;
                *y = if top { 2.0 * r - ny } else { ny };
                *vy = if top { -*vy } else { *vy };
            }
            for (d, (x, c)) in near.iter_mut().zip(xs.iter().zip(&self.c[..n])) {
                *d = (x - c).abs();
            }
            for i in 1..m {
                for (d, (x, c)) in near.iter_mut().zip(xs.iter().zip(&self.c[i * n..][..n])) {
                    let di = (x - c).abs();
                    *d = if di < *d { di } else { *d };
                }
            }
            let out = self
                .reward
                .iter_mut()
                .zip(self.terminated.iter_mut())
                .zip(self.hits.iter_mut());
            for ((((rw, t), h), (y, vy)), d) in out
                .zip(ys.iter_mut().zip(vys.iter_mut()))
                .zip(near.iter_mut())
            {
                let on_floor = (*vy > 0.0) & (*y >= floor);
                let hit = on_floor & (*d <= reach);
                let miss = on_floor & (*d > reach);
                *y = if hit { 2.0 * floor - *y } else { *y };
                *vy = if hit { -*vy } else { *vy };
                *rw += if hit { 100.0 } else { 0.0 };
                *h += hit as u64;
                *t |= miss as u8;
                // Marks this ball's misses for the pass below.
                *d = if miss { *d } else { -1.0 };
            }
            // Misses are rare: their division runs in a scalar pass rather than in every lane.
            // (At most one ball per env lands per step and rewards are added ball by ball in
            // index order, as in `Game::step`.)
            for (rw, d) in self.reward[..n].iter_mut().zip(near.iter()) {
                if *d >= 0.0 {
                    *rw += -*d * 100.0 / width;
                }
            }
        }
        // Colliding envs: nothing but the rackets moved, the reward is −100.
        // (`saved` was taken after the rackets moved, so it is exactly the state to restore.)
        for idx in 0..self.frozen.len() {
            let (e, back) = (self.frozen[idx], self.saved[idx]);
            self.set_state(e, &back);
            self.reward[e] = -100.0;
            self.terminated[e] = 1;
        }
        // 5. Counters and truncation.
        let counters = self.steps[..n].iter_mut().zip(&self.hits[..n]);
        for ((st, h), (tr, te)) in
            counters.zip(self.truncated[..n].iter_mut().zip(&self.terminated[..n]))
        {
            *st += 1;
            let cut = (*h >= hit_cap) | (*st >= max_steps);
            *tr = ((*te == 0) & cut) as u8;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The vector env agrees with the scalar game state by state, including auto-reset.
    #[test]
    fn agrees_with_scalar_game() {
        for cfg in [
            EnvConfig::small(),
            EnvConfig::double(),
            EnvConfig::double_2ball(),
            EnvConfig {
                racket_speed: 3.0,
                hit_cap: 3,
                ..EnvConfig::small()
            },
        ] {
            let n = 37;
            let mut v = VecEnv::new(cfg.clone(), n, 100).unwrap();
            let game = Game::new(cfg).unwrap();
            let mut states: Vec<State> = (0..n).map(|e| game.reset(100 + e as u64)).collect();
            let mut seeds: Vec<u64> = (0..n as u64).map(|e| 100 + e).collect();
            let mut done = vec![false; n];
            let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(9);
            let mut episodes_ended = 0;
            for _ in 0..3000 {
                let actions: Vec<u32> = (0..n)
                    .map(|_| rng.next_u32() % game.n_actions() as u32)
                    .collect();
                v.step(&actions);
                for e in 0..n {
                    let expect = if done[e] {
                        seeds[e] += n as u64;
                        states[e] = game.reset(seeds[e]);
                        Step::default()
                    } else {
                        game.step(&mut states[e], actions[e] as usize)
                    };
                    done[e] = expect.done();
                    episodes_ended += done[e] as usize;
                    assert_eq!(v.last_step(e), expect, "env {e}");
                    assert_eq!(v.state(e), states[e], "env {e}");
                    assert_eq!(v.episode_seed(e), seeds[e]);
                }
            }
            assert!(episodes_ended > n, "the test must cover auto-resets");
        }
    }
}
