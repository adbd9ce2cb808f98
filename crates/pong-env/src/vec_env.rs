//! `VecEnv`: N games stepped together, laid out as a struct of arrays for throughput.
//!
//! Every field of every ball and racket is one contiguous array over the envs (`x[b·n + e]`),
//! so one step is a few loops over `e` that the compiler vectorises: games with one ball are
//! one fused loop (compiled for each number of rackets), other games one loop per phase. Rare
//! work (resets, the miss penalty's division) is left to a scalar pass over the few envs that
//! need it. On x86-64 the step is also compiled for AVX2 and AVX-512 and picked at run time;
//! the default build stays portable (docs/speed.md gives the frame rates of each).
//!
//! Games with any physics option of docs/game.md §1.8 on (friction, air resistance, wind) are
//! stepped env by env with [`Game::step_noisy`], each env holding its episode's [`Noise`].
//!
//! The physics is exactly [`Game::step`]'s: the kernels are built from the same rules for one
//! racket and one ball (`game::Physics`), and differ only in how they lay the frame's phases
//! over the envs, which a test checks state by state for every kernel and instruction set.
//!
//! ## Seeding and auto-reset
//! Env `e`'s `j`-th episode uses seed `S + e + j·n`, so the episodes a vector env plays are the
//! episodes `S, S+1, S+2, …` of a scalar env. Auto-reset follows Gymnasium's "next step" mode:
//! the step after an env's episode ended resets it (its action is ignored, its reward is 0 and
//! both flags are false), so the final state of every episode is observable.

use crate::game::{nearer, Game, State, Step, COLLISION_REWARD, HIT_REWARD};
use crate::wind::Noise;
use crate::{EnvConfig, MAX_RACKETS};

/// An array placed so that its start sits `slot · 320` bytes into a 4 KiB page.
///
/// The step loop stores to one array and then loads from the next. When arrays start at the
/// same offset in their pages (as big allocations do), the CPU takes such a load for one that
/// may depend on the store ("4K aliasing") and waits; staggering the arrays avoids that (docs/speed.md
/// gives what it is worth).
#[derive(Debug)]
struct Lanes<T> {
    buf: Vec<T>,
    off: usize,
    len: usize,
    slot: usize,
}

impl<T: Copy + Default> Lanes<T> {
    fn new(len: usize, slot: usize) -> Self {
        const PAGE: usize = 4096;
        let size = std::mem::size_of::<T>();
        let buf = vec![T::default(); len + PAGE / size];
        let (at, want) = (buf.as_ptr() as usize % PAGE, slot * 320 % PAGE);
        // `at` and `want` are both multiples of `size` (the element's alignment).
        let off = (want + PAGE - at) % PAGE / size;
        Lanes {
            buf,
            off,
            len,
            slot,
        }
    }
}

impl<T: Copy + Default> Clone for Lanes<T> {
    fn clone(&self) -> Self {
        let mut l = Lanes::new(self.len, self.slot);
        l.copy_from_slice(self);
        l
    }
}

impl<T> std::ops::Deref for Lanes<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        &self.buf[self.off..self.off + self.len]
    }
}

impl<T> std::ops::DerefMut for Lanes<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        &mut self.buf[self.off..self.off + self.len]
    }
}

/// An instruction set the vector env's step is compiled for. [`VecEnv::step`] runs the best
/// one the CPU has; [`VecEnv::step_with`] chooses, so that tests can check every build.
#[doc(hidden)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Isa {
    /// The portable build (x86-64's baseline SSE2 on x86-64).
    Baseline,
    /// x86-64 with AVX2.
    Avx2,
    /// x86-64 with AVX-512F.
    Avx512,
}

impl Isa {
    /// Every instruction set there is a build for.
    pub const ALL: [Isa; 3] = [Isa::Baseline, Isa::Avx2, Isa::Avx512];

    /// Whether this CPU can run the build for this instruction set.
    pub fn is_available(self) -> bool {
        match self {
            Isa::Baseline => true,
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => std::arch::is_x86_feature_detected!("avx2"),
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// The best instruction set this CPU has a build for: what [`VecEnv::step`] runs.
    pub fn best() -> Isa {
        if Isa::Avx512.is_available() {
            Isa::Avx512
        } else if Isa::Avx2.is_available() {
            Isa::Avx2
        } else {
            Isa::Baseline
        }
    }
}

/// The step kernels of the vector env: each game shape runs one (see the module doc).
#[doc(hidden)]
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Kernel {
    /// One ball: the whole step fused into one loop, compiled for each number of rackets.
    OneBall {
        /// Number of rackets.
        rackets: usize,
    },
    /// Several balls: one loop per phase of the step.
    Phases,
    /// Physics options on (docs/game.md §1.8): env by env with the scalar game.
    Scalar,
}

/// N games in struct-of-arrays layout. See the module doc for seeding and auto-reset.
#[derive(Clone, Debug)]
pub struct VecEnv {
    game: Game,
    n: usize,
    /// Base seed of each env: its `j`-th episode uses `base[e] + j · stride`.
    base: Vec<u64>,
    /// Seed distance between an env's consecutive episodes.
    stride: u64,
    /// Ball centre x, `[ball · n + env]`, px.
    x: Lanes<f64>,
    /// Ball centre y, `[ball · n + env]`, px.
    y: Lanes<f64>,
    /// Ball x-velocity, `[ball · n + env]`, px per frame.
    vx: Lanes<f64>,
    /// Ball y-velocity, `[ball · n + env]`, px per frame.
    vy: Lanes<f64>,
    /// Racket centres, `[racket · n + env]`, px.
    c: Lanes<f64>,
    /// Racket displacement of each joint action, `[racket · 81 + action]`, px.
    moves: Vec<f64>,
    /// Hits so far in each env's episode, `[env]`.
    hits: Lanes<u64>,
    /// Frames so far in each env's episode, `[env]`.
    steps: Lanes<u64>,
    /// Episodes started by each env, `[env]` (the current one included).
    episodes: Vec<u64>,
    /// Last step's reward, `[env]`.
    reward: Lanes<f64>,
    /// Last step's terminated flag (0 or 1), `[env]`.
    terminated: Lanes<u8>,
    /// Last step's truncated flag (0 or 1), `[env]`.
    truncated: Lanes<u8>,
    /// Scratch of games with several balls: distance from each env's ball to its nearest
    /// racket, `[env]`, px (one-ball games recompute it for the rare miss).
    nearest: Lanes<f64>,
    /// Scratch: the envs whose rackets collided this step (capacity `n`).
    frozen: Vec<usize>,
    /// Scratch: their states before the balls moved (capacity `n`).
    saved: Vec<State>,
    /// Scratch: whether the env's episode ended on the previous step (0 or 1), `[env]`.
    pending: Lanes<u8>,
    /// The wind now, `[component · n + env]` (zero without wind).
    wind: Vec<f64>,
    /// Each env's episode noise, `[env]`.
    noise: Vec<Noise>,
}

impl VecEnv {
    /// `n` envs of one config; env `e` starts with episode seed `seed + e`, and its `j`-th
    /// episode uses `seed + e + j·n`: the envs play the episodes `seed, seed + 1, …` of a
    /// scalar env between them.
    pub fn new(cfg: EnvConfig, n: usize, seed: u64) -> Result<Self, crate::ConfigError> {
        let base: Vec<u64> = (0..n as u64).map(|e| seed.wrapping_add(e)).collect();
        Self::with_seeds(cfg, &base, n as u64)
    }

    /// One env per seed in `seeds`: env `e`'s `j`-th episode uses seed `seeds[e] + j·stride`
    /// (wrapping), so each env's episodes depend on its own seed only, however the envs are
    /// split among vector envs.
    pub fn with_seeds(
        cfg: EnvConfig,
        seeds: &[u64],
        stride: u64,
    ) -> Result<Self, crate::ConfigError> {
        let n = seeds.len();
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
            base: seeds.to_vec(),
            stride,
            x: Lanes::new(k * n, 0),
            y: Lanes::new(k * n, 1),
            vx: Lanes::new(k * n, 2),
            vy: Lanes::new(k * n, 3),
            c: Lanes::new(m * n, 4),
            moves,
            hits: Lanes::new(n, 5),
            steps: Lanes::new(n, 6),
            episodes: vec![0; n],
            reward: Lanes::new(n, 7),
            terminated: Lanes::new(n, 8),
            truncated: Lanes::new(n, 9),
            nearest: Lanes::new(n, 10),
            frozen: Vec::with_capacity(n * MAX_RACKETS * MAX_RACKETS),
            saved: Vec::with_capacity(n),
            pending: Lanes::new(n, 11),
            wind: vec![0.0; 2 * n],
            noise: vec![Noise::of_episode(0); n],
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
    /// Hits so far in each env's episode.
    pub fn hits(&self) -> &[u64] {
        &self.hits
    }
    /// Frames so far in each env's episode.
    pub fn steps(&self) -> &[u64] {
        &self.steps
    }

    /// The seed of env `e`'s current episode.
    pub fn episode_seed(&self, e: usize) -> u64 {
        self.seed_of(e, self.episodes[e] - 1)
    }

    /// The seed of env `e`'s `j`-th episode.
    fn seed_of(&self, e: usize, j: u64) -> u64 {
        self.base[e].wrapping_add(j.wrapping_mul(self.stride))
    }

    /// Starts env `e`'s next episode now (as the step after an episode's end would), with
    /// reward 0 and both flags false.
    pub fn restart(&mut self, e: usize) {
        self.reset_env(e);
        self.reward[e] = 0.0;
        self.terminated[e] = 0;
        self.truncated[e] = 0;
    }

    /// Starts env `e` afresh from base seed `seed`: its next episodes use `seed + j·stride`.
    pub fn reseed(&mut self, e: usize, seed: u64) {
        self.base[e] = seed;
        self.episodes[e] = 0;
        self.restart(e);
    }

    fn reset_env(&mut self, e: usize) {
        let seed = self.seed_of(e, self.episodes[e]);
        self.episodes[e] += 1;
        let n = self.n;
        let (x, y, vx, vy) = (&mut self.x, &mut self.y, &mut self.vx, &mut self.vy);
        self.game.initial_balls(seed, |b, ball| {
            x[b * n + e] = ball.x;
            y[b * n + e] = ball.y;
            vx[b * n + e] = ball.vx;
            vy[b * n + e] = ball.vy;
        });
        for i in 0..self.game.n_rackets() {
            self.c[i * n + e] = self.game.config().initial_racket(i);
        }
        self.hits[e] = 0;
        self.steps[e] = 0;
        self.wind[e] = 0.0;
        self.wind[n + e] = 0.0;
        self.noise[e] = Noise::of_episode(seed);
    }

    /// Env `e`'s episode noise (for a clairvoyant bound; no fair agent is given it).
    pub fn noise(&self, e: usize) -> &Noise {
        &self.noise[e]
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
        self.wind[e] = s.wind[0];
        self.wind[n + e] = s.wind[1];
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
        s.wind = [self.wind[e], self.wind[n + e]];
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

    /// Writes every env's raw observation (docs/game.md §1.5) into `out`, `[env · obs_len + j]`,
    /// exactly as [`Game::observe`] would.
    ///
    /// # Panics
    /// If `out` holds fewer than `len() · obs_len` values.
    pub fn observe(&self, out: &mut [f32]) {
        let (n, k, m) = (self.n, self.game.n_balls(), self.game.n_rackets());
        let len = 4 * k + m;
        let out = &mut out[..n * len];
        if (k, m) == (1, 1) {
            // Single pong, one pass: each env's five values written together.
            let (x, y, vx, vy, c) = (
                &self.x[..n],
                &self.y[..n],
                &self.vx[..n],
                &self.vy[..n],
                &self.c[..n],
            );
            for (e, o) in out.chunks_exact_mut(5).enumerate() {
                o.copy_from_slice(&[
                    x[e] as f32,
                    y[e] as f32,
                    vx[e] as f32,
                    vy[e] as f32,
                    c[e] as f32,
                ]);
            }
            return;
        }
        for (e, o) in out.chunks_exact_mut(len).enumerate() {
            for b in 0..k {
                let i = b * n + e;
                o[4 * b] = self.x[i] as f32;
                o[4 * b + 1] = self.y[i] as f32;
                o[4 * b + 2] = self.vx[i] as f32;
                o[4 * b + 3] = self.vy[i] as f32;
            }
            for r in 0..m {
                o[4 * k + r] = self.c[r * n + e] as f32;
            }
        }
    }

    /// Writes env `e`'s raw observation into `out` (`obs_len` values).
    pub fn observe_env(&self, e: usize, out: &mut [f32]) {
        self.game.observe(&self.state(e), out);
    }

    /// Steps every env with its joint action, `actions[e] < n_actions` (one per env). Envs
    /// whose episode ended on the previous step are reset instead (see the module doc).
    ///
    /// # Panics
    /// If `actions.len() != len()` or an action is out of range.
    pub fn step(&mut self, actions: &[u32]) {
        self.step_on(actions, Isa::best());
    }

    /// [`VecEnv::step`] on the build for instruction set `isa`, so that a test can run each
    /// build the CPU supports against the scalar game. Returns false, stepping nothing, if the
    /// CPU lacks `isa`.
    ///
    /// # Panics
    /// As [`VecEnv::step`].
    #[doc(hidden)]
    #[must_use]
    pub fn step_with(&mut self, actions: &[u32], isa: Isa) -> bool {
        if !isa.is_available() {
            return false;
        }
        self.step_on(actions, isa);
        true
    }

    /// The step kernel this vector env's game shape runs.
    #[doc(hidden)]
    pub fn kernel(&self) -> Kernel {
        if !self.game.is_plain() {
            return Kernel::Scalar;
        }
        match (self.game.n_balls(), self.game.n_rackets()) {
            (1, m) => Kernel::OneBall { rackets: m },
            _ => Kernel::Phases,
        }
    }

    fn step_on(&mut self, actions: &[u32], isa: Isa) {
        assert_eq!(actions.len(), self.n, "one action per env");
        if self.n == 0 {
            return;
        }
        // One instance per game shape and instruction set, so that each loop gets the
        // registers to itself rather than sharing one function's.
        match self.kernel() {
            Kernel::Scalar => self.step_scalar(actions),
            Kernel::OneBall { rackets: 1 } => self.step_for::<1>(actions, isa),
            Kernel::OneBall { rackets: 2 } => self.step_for::<2>(actions, isa),
            Kernel::OneBall { rackets: 3 } => self.step_for::<3>(actions, isa),
            Kernel::OneBall { rackets: 4 } => self.step_for::<4>(actions, isa),
            _ => self.step_for::<0>(actions, isa),
        }
    }

    /// [`VecEnv::step`] for games of one ball and `M` rackets (`M = 0`: any other game), on
    /// the build for `isa` if the CPU supports it and on the portable one otherwise.
    fn step_for<const M: usize>(&mut self, actions: &[u32], isa: Isa) {
        match isa {
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 if std::arch::is_x86_feature_detected!("avx512f") => {
                // SAFETY: the CPU supports AVX-512F, checked just above.
                unsafe { self.step_avx512::<M>(actions) }
            }
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 if std::arch::is_x86_feature_detected!("avx2") => {
                // SAFETY: the CPU supports AVX2, checked just above.
                unsafe { self.step_avx2::<M>(actions) }
            }
            _ => self.step_kernel::<M>(actions),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    fn step_avx2<const M: usize>(&mut self, actions: &[u32]) {
        self.step_kernel::<M>(actions);
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    fn step_avx512<const M: usize>(&mut self, actions: &[u32]) {
        self.step_kernel::<M>(actions);
    }

    /// [`VecEnv::step_for`], compiled once for each instruction set it dispatches to.
    #[inline(always)]
    fn step_kernel<const M: usize>(&mut self, actions: &[u32]) {
        let n_actions = self.game.n_actions() as u32;
        // A max rather than `all`, so that the check vectorises.
        let max = actions.iter().fold(0, |m, &a| m.max(a));
        assert!(max < n_actions, "action out of range");
        // Envs whose episode ended last step, to reset after the (discarded) physics.
        for ((p, t), u) in self
            .pending
            .iter_mut()
            .zip(self.terminated.iter())
            .zip(self.truncated.iter())
        {
            *p = t | u;
        }
        let one_ball = M > 0;
        if one_ball {
            self.physics_one_ball::<M>(actions);
        } else {
            self.physics_phases(actions);
        }
        // Finish the few envs to reset or whose ball missed. Flags are read eight at a time,
        // so envs with nothing to do cost next to nothing.
        let full = self.n / 8 * 8;
        for lo in (0..full).step_by(8) {
            let word = |f: &[u8]| u64::from_ne_bytes(f[lo..lo + 8].try_into().expect("8 bytes"));
            if word(&self.pending) | word(&self.terminated) != 0 {
                for e in lo..lo + 8 {
                    self.settle(e, one_ball);
                }
            }
        }
        for e in full..self.n {
            self.settle(e, one_ball);
        }
    }

    /// [`VecEnv::step`] env by env with the scalar game and each env's noise.
    fn step_scalar(&mut self, actions: &[u32]) {
        let n_actions = self.game.n_actions() as u32;
        assert!(
            actions.iter().all(|&a| a < n_actions),
            "action out of range"
        );
        for (e, &a) in actions.iter().enumerate() {
            if self.terminated[e] | self.truncated[e] != 0 {
                self.restart(e);
                continue;
            }
            let mut s = self.state(e);
            let st = self.game.step_noisy(&mut s, a as usize, &self.noise[e]);
            self.set_state(e, &s);
            self.reward[e] = st.reward;
            self.terminated[e] = st.terminated as u8;
            self.truncated[e] = st.truncated as u8;
        }
    }

    /// Finishes env `e`'s step: an env whose episode had ended before this step is reset; a
    /// miss with one ball gets its reward (a division, kept out of the vector loop; games with
    /// more balls add it in their own loops).
    #[inline(always)]
    fn settle(&mut self, e: usize, one_ball: bool) {
        if self.pending[e] != 0 {
            self.reset_env(e);
            self.reward[e] = 0.0;
            self.terminated[e] = 0;
            self.truncated[e] = 0;
        } else if one_ball && self.terminated[e] != 0 && self.reward[e] == 0.0 {
            // A miss (a collision has reward −100 already; with one ball no hit shares the
            // step). The distance the step loop found, as `Game::step` takes it: x and the
            // rackets have not moved since.
            let (n, x) = (self.n, self.x[e]);
            let mut d = (x - self.c[e]).abs();
            for i in 1..self.game.n_rackets() {
                d = nearer(d, (x - self.c[i * n + e]).abs());
            }
            self.reward[e] += self.game.physics().miss_reward(d);
        }
    }

    /// One ball and `M` rackets: the whole step in one loop over the envs, everything in
    /// registers. A miss's reward is finished by [`VecEnv::settle`].
    #[inline(always)]
    fn physics_one_ball<const M: usize>(&mut self, actions: &[u32]) {
        let n = self.n;
        let p = *self.game.physics();
        let actions = &actions[..n];
        let (x, y) = (&mut self.x[..n], &mut self.y[..n]);
        let (vx, vy) = (&mut self.vx[..n], &mut self.vy[..n]);
        let mut rackets = self.c[..M * n].chunks_exact_mut(n);
        // (Resliced to `n` so that the loop's indexing needs no bounds checks.)
        let mut cs: [&mut [f64]; M] =
            std::array::from_fn(|_| &mut rackets.next().expect("M rackets")[..n]);
        let (hits, steps) = (&mut self.hits[..n], &mut self.steps[..n]);
        let reward = &mut self.reward[..n];
        let (term, trunc) = (&mut self.terminated[..n], &mut self.truncated[..n]);
        for e in 0..n {
            // 1. Rackets: racket i's move is `speed·(d_i − 1)`, the product `Game` tabulates.
            // (`a < 3^m` fits an `i32`, whose conversion is one instruction.)
            let mut digits = actions[e] as i32;
            let mut ce = [0.0; M];
            for (c, ci_all) in ce.iter_mut().zip(cs.iter_mut()) {
                // (With one racket the action is the digit: no division.)
                let d = if M == 1 { digits } else { digits % 3 };
                digits /= 3;
                *c = p.move_racket(ci_all[e], p.speed * (d as f64 - 1.0));
                ci_all[e] = *c;
            }
            // 2. Collision: then nothing else moves.
            let mut frozen = false;
            for i in 0..M {
                for j in i + 1..M {
                    frozen |= p.collide(ce[i], ce[j]);
                }
            }
            // 3. The ball.
            let (x0, y0, vx0, vy0) = (x[e], y[e], vx[e], vy[e]);
            let (mut xe, mut vxe, mut ye, mut vye) = (x0, vx0, y0, vy0);
            p.side_walls(&mut xe, &mut vxe);
            p.ceiling(&mut ye, &mut vye);
            // 4. The floor.
            let mut d = (xe - ce[0]).abs();
            for &c in &ce[1..] {
                d = nearer(d, (xe - c).abs());
            }
            let on_floor = p.on_floor(ye, vye) & !frozen;
            let hit = on_floor & p.is_hit(d);
            let miss = on_floor & !p.is_hit(d);
            let (yb, vyb) = p.floor_bounce(ye, vye);
            let (ye, vye) = if hit { (yb, vyb) } else { (ye, vye) };
            x[e] = if frozen { x0 } else { xe };
            vx[e] = if frozen { vx0 } else { vxe };
            y[e] = if frozen { y0 } else { ye };
            vy[e] = if frozen { vy0 } else { vye };
            let rw = if hit { HIT_REWARD } else { 0.0 };
            reward[e] = if frozen { COLLISION_REWARD } else { rw };
            // 5. Counters.
            let h = hits[e] + hit as u64;
            let st = steps[e] + 1;
            hits[e] = h;
            steps[e] = st;
            let cut = p.cut(h, st);
            let ended = miss | frozen;
            term[e] = ended as u8;
            trunc[e] = (!ended & cut) as u8;
        }
    }

    /// docs/game.md §1.4 over all envs, one simple loop per phase so that each vectorises. The
    /// phases stay in one function so that the compiler keeps their constants in registers
    /// across them.
    #[inline(always)]
    fn physics_phases(&mut self, actions: &[u32]) {
        let n = self.n;

        let (k, m) = (self.game.n_balls(), self.game.n_rackets());
        let p = *self.game.physics();

        // 1. Rackets.
        if m == 1 {
            // One racket: the move is `speed·(a − 1)`, the same product the table holds.
            for (c, &a) in self.c[..n].iter_mut().zip(actions) {
                *c = p.move_racket(*c, p.speed * (a as f64 - 1.0));
            }
        } else {
            for i in 0..m {
                let mv = &self.moves[i * crate::game::MAX_ACTIONS..][..crate::game::MAX_ACTIONS];
                for (c, &a) in self.c[i * n..][..n].iter_mut().zip(actions) {
                    *c = p.move_racket(*c, mv[a as usize]);
                }
            }
        }
        // 2. Collisions: remember the colliding envs so their balls can be put back.
        self.frozen.clear();
        for i in 0..m {
            for j in i + 1..m {
                for e in 0..n {
                    if p.collide(self.c[i * n + e], self.c[j * n + e]) {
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
            fly_all(xs, &mut self.vx[b * n..][..n], |x, vx| p.side_walls(x, vx));
            let (ys, vys) = (&mut self.y[b * n..][..n], &mut self.vy[b * n..][..n]);
            fly_all(ys, vys, |y, vy| p.ceiling(y, vy));
            for (d, (x, c)) in near.iter_mut().zip(xs.iter().zip(&self.c[..n])) {
                *d = (x - c).abs();
            }
            for i in 1..m {
                for (d, (x, c)) in near.iter_mut().zip(xs.iter().zip(&self.c[i * n..][..n])) {
                    *d = nearer(*d, (x - c).abs());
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
                let on_floor = p.on_floor(*y, *vy);
                let hit = on_floor & p.is_hit(*d);
                let miss = on_floor & !p.is_hit(*d);
                let (yb, vyb) = p.floor_bounce(*y, *vy);
                (*y, *vy) = if hit { (yb, vyb) } else { (*y, *vy) };
                *rw += if hit { HIT_REWARD } else { 0.0 };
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
                    *rw += p.miss_reward(*d);
                }
            }
        }
        // Colliding envs: nothing but the rackets moved, the reward is −100.
        // (`saved` was taken after the rackets moved, so it is exactly the state to restore.)
        for idx in 0..self.frozen.len() {
            let (e, back) = (self.frozen[idx], self.saved[idx]);
            self.set_state(e, &back);
            self.reward[e] = COLLISION_REWARD;
            self.terminated[e] = 1;
        }
        // 5. Counters and truncation.
        let counters = self.steps[..n].iter_mut().zip(&self.hits[..n]);
        for ((st, h), (tr, te)) in
            counters.zip(self.truncated[..n].iter_mut().zip(&self.terminated[..n]))
        {
            *st += 1;
            *tr = ((*te == 0) & p.cut(*h, *st)) as u8;
        }
    }
}

/// Flies one coordinate of every ball through a frame by `fly` (a wall of [`Physics`]):
/// through locals, so that the stores are unconditional and the loop vectorises.
#[inline(always)]
fn fly_all(pos: &mut [f64], vel: &mut [f64], fly: impl Fn(&mut f64, &mut f64)) {
    for (x, v) in pos.iter_mut().zip(vel.iter_mut()) {
        let (mut xe, mut ve) = (*x, *v);
        fly(&mut xe, &mut ve);
        (*x, *v) = (xe, ve);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, RngExt, SeedableRng};

    /// No envs, or one: nothing to step, or a lone env that still auto-resets.
    #[test]
    fn zero_and_one_envs() {
        let mut v = VecEnv::new(EnvConfig::small(), 0, 5).unwrap();
        v.step(&[]);
        assert!(v.is_empty() && v.rewards().is_empty());
        let mut v = VecEnv::new(EnvConfig::small(), 1, 5).unwrap();
        let game = Game::new(EnvConfig::small()).unwrap();
        let mut s = game.reset(5);
        for _ in 0..20_000 {
            v.step(&[1]);
            let st = game.step(&mut s, 1);
            assert_eq!(v.last_step(0), st);
            if st.done() {
                v.step(&[1]);
                assert_eq!(v.state(0), game.reset(6));
                return;
            }
        }
        panic!("standing still, an episode on small ends by a miss or at the hit cap");
    }

    /// With friction, air resistance and wind, each env of a vector env plays the episode a
    /// scalar [`crate::Env`] plays with the same seed, wind included, through auto-resets.
    #[test]
    fn windy_envs_play_the_scalar_envs_episodes() {
        for name in ["small-windy", "double-2ball-windy"] {
            let cfg = EnvConfig::preset(name).unwrap();
            let n = 5;
            let mut v = VecEnv::new(cfg.clone(), n, 40).unwrap();
            assert_eq!(v.kernel(), Kernel::Scalar);
            let mut envs: Vec<crate::Env> = (0..n)
                .map(|e| {
                    let mut env = crate::Env::new(cfg.clone()).unwrap();
                    env.reset(40 + e as u64);
                    env
                })
                .collect();
            let mut episodes = vec![0u64; n];
            let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
            let (mut windy_frames, mut ends) = (0, 0);
            for _ in 0..3000 {
                let acts: Vec<u32> = (0..n)
                    .map(|_| rng.random_range(0..v.game().n_actions() as u32))
                    .collect();
                let pending: Vec<bool> = (0..n).map(|e| v.last_step(e).done()).collect();
                v.step(&acts);
                for (e, env) in envs.iter_mut().enumerate() {
                    if pending[e] {
                        episodes[e] += 1;
                        env.reset(40 + e as u64 + episodes[e] * n as u64);
                    } else {
                        let st = env.step(acts[e] as usize);
                        assert_eq!(v.last_step(e), st, "{name} env {e}");
                        ends += st.done() as u32;
                    }
                    assert_eq!(v.state(e), env.state, "{name} env {e}");
                    windy_frames += (env.state.wind[0] != 0.0) as u32;
                }
            }
            assert!(
                ends > 10 && windy_frames > 1000,
                "{ends} ends, {windy_frames}"
            );
        }
    }

    /// The vector env agrees with the scalar game state by state, including auto-reset.
    #[test]
    fn agrees_with_scalar_game() {
        let mut configs = vec![
            EnvConfig::small(),
            EnvConfig::double(),
            EnvConfig::double_2ball(),
            EnvConfig {
                racket_speed: 3.0,
                hit_cap: 3,
                ..EnvConfig::small()
            },
        ];
        // Random valid configs: non-integer sizes and speeds, any number of rackets and balls
        // the game allows, short caps (so truncation by steps and by hits both happen).
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(77);
        let mut unit = || (rng.next_u32() as f64) / (u32::MAX as f64);
        while configs.len() < 24 {
            let single = configs.len() % 2 == 0;
            let cfg = EnvConfig {
                width: 100.0 + 400.0 * unit(),
                height: 60.0 + 200.0 * unit(),
                rackets: if single {
                    1
                } else {
                    1 + (unit() * (MAX_RACKETS as f64 - 0.01)) as usize
                },
                racket_width: 10.0 + 50.0 * unit(),
                racket_speed: 1.0 + 12.0 * unit(),
                balls: if single {
                    1
                } else {
                    1 + (unit() * (crate::MAX_BALLS as f64 - 0.01)) as usize
                },
                ball_radius: 1.0 + 6.0 * unit(),
                vx_range: [-7, 6],
                vy_range: [1, 7],
                hit_cap: 1 + (unit() * 20.0) as u64,
                max_steps: 20 + (unit() * 400.0) as u64,
                ..EnvConfig::small()
            };
            if cfg.validate().is_ok() {
                configs.push(cfg);
            }
        }
        assert!(configs.iter().any(|c| c.rackets == MAX_RACKETS));
        assert!(configs.iter().any(|c| c.balls == crate::MAX_BALLS));
        for cfg in configs {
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
            // The batched observation is each env's scalar one.
            let d = game.obs_len();
            let mut all = vec![0.0f32; n * d];
            v.observe(&mut all);
            let mut one = vec![0.0f32; d];
            for e in 0..n {
                game.observe(&states[e], &mut one);
                assert_eq!(&all[e * d..(e + 1) * d], &one[..], "env {e}");
            }
            // A clone (its arrays placed anew) plays on exactly as the original.
            let mut w = v.clone();
            for _ in 0..500 {
                let actions: Vec<u32> = (0..n)
                    .map(|_| rng.next_u32() % game.n_actions() as u32)
                    .collect();
                v.step(&actions);
                w.step(&actions);
                for e in 0..n {
                    assert_eq!(w.state(e), v.state(e));
                    assert_eq!(w.last_step(e), v.last_step(e));
                }
            }
        }
    }

    /// With seeds of their own, each env's episodes depend on its own seed only: the same
    /// envs split over two vector envs play what one vector env of all of them plays. A
    /// restart starts the next episode at once; a reseed starts anew from the seed given.
    #[test]
    fn own_seeds_do_not_depend_on_chunking() {
        let cfg = EnvConfig {
            hit_cap: 2,
            ..EnvConfig::double_2ball()
        };
        let seeds: Vec<u64> = (0..6).map(|e| 40 + 3 * e).collect();
        let stride = 1 << 32;
        let mut all = VecEnv::with_seeds(cfg.clone(), &seeds, stride).unwrap();
        let mut a = VecEnv::with_seeds(cfg.clone(), &seeds[..2], stride).unwrap();
        let mut b = VecEnv::with_seeds(cfg.clone(), &seeds[2..], stride).unwrap();
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(3);
        let mut ended = 0;
        for _ in 0..2000 {
            let actions: Vec<u32> = (0..6).map(|_| rng.next_u32() % 9).collect();
            all.step(&actions);
            a.step(&actions[..2]);
            b.step(&actions[2..]);
            for e in 0..6 {
                let (v, i) = if e < 2 { (&a, e) } else { (&b, e - 2) };
                assert_eq!(all.state(e), v.state(i));
                assert_eq!(all.last_step(e), v.last_step(i));
                ended += all.last_step(e).done() as usize;
            }
        }
        assert!(ended > 6);
        let game = Game::new(cfg).unwrap();
        let j = all.episodes[0];
        all.restart(0);
        assert_eq!(all.state(0), game.reset(40 + j * stride));
        assert_eq!(all.last_step(0), Step::default());
        all.reseed(1, 7);
        assert_eq!((all.state(1), all.episode_seed(1)), (game.reset(7), 7));
    }
}
