//! The game's physics (docs/game.md §1.2–§1.5): state, reset, one step, observation.
//!
//! ## Description
//! One or more rackets slide along the floor of a box; one or more balls fly in it, bounce off
//! the side walls and the ceiling, and must be hit back by a racket when they reach the floor.
//!
//! ## Action space
//! `Discrete(3^m)` for `m` rackets: racket `i`'s move is digit `(a / 3^i) mod 3` of the joint
//! action `a`, with 0 = left, 1 = stay, 2 = right.
//!
//! ## Observation space
//! `[x_1, y_1, vx_1, vy_1, …, x_k, y_k, vx_k, vy_k, c_1, …, c_m]`, length `4k + m`:
//!
//! | entry | min | max |
//! |---|---|---|
//! | `x_b`, `c_i` | 0 | `width` |
//! | `y_b` | 0 | `height` |
//! | `vx_b` | `−max|vx_range|` | `max|vx_range|` |
//! | `vy_b` | `−max vy_range` | `max vy_range` |
//!
//! Networks see it min-max scaled to [0, 1] with these bounds ([`Game::observe_scaled`]).
//!
//! ## Rewards
//! +100 for each hit; a miss gives `−min_i |c_i − x| · 100 / width`; rackets colliding give −100.
//!
//! ## Starting state
//! Each ball `x ~ U_int{r … W−r}`, `y ~ U_int{r … ⌊H/2⌋}`, `vx ~ U_int vx_range`,
//! `vy = −U_int vy_range`, drawn in that order, ball by ball, from a `Pcg64Mcg` seeded with
//! `seed_from_u64(seed)`; rackets evenly spaced, `c_i = W·(i+1)/(m+1)`.
//!
//! ## Episode end
//! Terminated by a miss or a racket collision; truncated (not terminated) once `hits ≥ hit_cap`
//! or `steps ≥ max_steps`.
//!
//! All arithmetic is `f64`, in exactly the order docs/game.md §1.4 writes it, so an independent
//! implementation in double precision agrees bit for bit on every config, integer or not.

use crate::config::{EnvConfig, MAX_BALLS, MAX_RACKETS};
use crate::wind::{Noise, WindLaw};
use rand::{Rng, RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};

/// Most joint actions a game can have: `3^MAX_RACKETS`.
pub const MAX_ACTIONS: usize = 81;

/// One ball: centre in px, velocity in px per frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Ball {
    /// Centre x, px.
    pub x: f64,
    /// Centre y, px (grows down).
    pub y: f64,
    /// x-velocity, px per frame.
    pub vx: f64,
    /// y-velocity, px per frame (negative = moving up).
    pub vy: f64,
}

impl Ball {
    /// A ball at `(x, y)` moving `(vx, vy)` px per frame.
    pub const fn new(x: f64, y: f64, vx: f64, vy: f64) -> Self {
        Ball { x, y, vx, vy }
    }
}

/// The whole state of one game: a fixed-size `Copy` value, so search can copy it cheaply
/// (no heap). Only the first `cfg.balls` balls and `cfg.rackets` rackets are live; the rest
/// stay zero.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State {
    /// Balls; entries at index ≥ `cfg.balls` are unused.
    pub balls: [Ball; MAX_BALLS],
    /// Racket centres, px; entries at index ≥ `cfg.rackets` are unused.
    pub rackets: [f64; MAX_RACKETS],
    /// Hits so far (all balls together).
    pub hits: u64,
    /// Frames so far.
    pub steps: u64,
    /// The wind now, horizontal and vertical, px per frame² (docs/game.md §1.8; zero in a game
    /// without wind). The wind to come is not in the state: only the env's [`Noise`] knows it.
    pub wind: [f64; 2],
}

impl Default for State {
    fn default() -> Self {
        State {
            balls: [Ball::default(); MAX_BALLS],
            rackets: [0.0; MAX_RACKETS],
            hits: 0,
            steps: 0,
            wind: [0.0; 2],
        }
    }
}

/// What one step returned.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Step {
    /// Reward of this step (sum over balls).
    pub reward: f64,
    /// The episode ended in a loss (a miss or a racket collision): the next state has value 0.
    pub terminated: bool,
    /// The episode was cut short by `hit_cap` or `max_steps`: not a loss.
    pub truncated: bool,
}

impl Step {
    /// Terminated or truncated.
    #[inline]
    pub fn done(&self) -> bool {
        self.terminated || self.truncated
    }
}

/// Reward of a ball hit back (docs/game.md §1.4.4).
pub(crate) const HIT_REWARD: f64 = 100.0;
/// Reward of a frame in which rackets collide (docs/game.md §1.4.2).
pub(crate) const COLLISION_REWARD: f64 = -100.0;

/// The constants of a frame (docs/game.md §1.4) and its rules for one racket or one ball, each
/// written once: [`Game::step`] and every kernel of the vector env are built from these, so
/// that they cannot disagree. Each rule has no side effect beyond its arguments, so that inside
/// the kernels' loops it becomes selects and vectorises.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Physics {
    /// `w/2` and `W − w/2`, px: the range of racket centres.
    pub c_min: f64,
    pub c_max: f64,
    /// `w/2 + r`, px: how far from a racket's centre a ball is still hit.
    pub reach: f64,
    /// Ball radius, px: the left wall and the ceiling for ball centres.
    pub r: f64,
    /// `W − r` and `H − r`, px: the right wall and the floor for ball centres.
    pub right: f64,
    pub floor: f64,
    /// `W` and `w`, px.
    pub width: f64,
    pub w: f64,
    /// Racket speed, px per frame.
    pub speed: f64,
    pub hit_cap: u64,
    pub max_steps: u64,
    /// Whether velocities change in flight (air resistance or wind, docs/game.md §1.8).
    pub in_flight: bool,
    /// `1 − air_resistance`: what a ball keeps of its velocity each frame.
    pub keep: f64,
    /// Racket friction: the share of the hitting racket's move added to a hit ball's vx.
    pub friction: f64,
    /// `|vx|` is clamped to this, px per frame.
    pub vx_lim: f64,
    /// `|vy|` is clamped to `[vy_min, vy_max]` in flight, px per frame.
    pub vy_min: f64,
    pub vy_max: f64,
    /// The wind's process, if the game has wind.
    pub wind: Option<WindLaw>,
}

impl Physics {
    fn of(cfg: &EnvConfig) -> Self {
        Physics {
            c_min: cfg.racket_width / 2.0,
            c_max: cfg.width - cfg.racket_width / 2.0,
            reach: cfg.racket_width / 2.0 + cfg.ball_radius,
            r: cfg.ball_radius,
            right: cfg.width - cfg.ball_radius,
            floor: cfg.height - cfg.ball_radius,
            width: cfg.width,
            w: cfg.racket_width,
            speed: cfg.racket_speed,
            hit_cap: cfg.hit_cap,
            max_steps: cfg.max_steps,
            in_flight: cfg.air_resistance > 0.0 || cfg.is_windy(),
            keep: 1.0 - cfg.air_resistance,
            friction: cfg.friction,
            vx_lim: cfg.vx_limit(),
            vy_min: cfg.vy_range[0] as f64,
            vy_max: cfg.max_abs_vy(),
            wind: WindLaw::of(cfg),
        }
    }

    /// §1.8: a ball's velocity after a frame of air resistance and wind `w`, clamped: `|vx| ≤
    /// vx_lim`, `vy_min ≤ |vy| ≤ vy_max` with its sign kept (0 counts as falling), so that a
    /// ball always comes down.
    #[inline(always)]
    pub fn accelerate(&self, vx: &mut f64, vy: &mut f64, w: [f64; 2]) {
        *vx = self.clamp_vx(self.keep * *vx + w[0]);
        let v = self.keep * *vy + w[1];
        let (mag, down) = if v >= 0.0 { (v, true) } else { (-v, false) };
        let mag = if mag < self.vy_min {
            self.vy_min
        } else if mag > self.vy_max {
            self.vy_max
        } else {
            mag
        };
        *vy = if down { mag } else { -mag };
    }

    /// §1.8: `vx` clamped to `[−vx_lim, vx_lim]`.
    #[inline(always)]
    pub fn clamp_vx(&self, vx: f64) -> f64 {
        if vx > self.vx_lim {
            self.vx_lim
        } else if vx < -self.vx_lim {
            -self.vx_lim
        } else {
            vx
        }
    }

    /// §1.4.1: a racket centre `c` moved by `d` px and kept on the floor. (Compares rather
    /// than `clamp` or `max`/`min`, which also handle NaN, which is never there: the same
    /// result in fewer instructions.)
    #[inline(always)]
    pub fn move_racket(&self, c: f64, d: f64) -> f64 {
        let c = c + d;
        let c = if c < self.c_min { self.c_min } else { c };
        if c > self.c_max {
            self.c_max
        } else {
            c
        }
    }

    /// §1.4.2: whether rackets centred at `a` and `b` overlap.
    #[inline(always)]
    pub fn collide(&self, a: f64, b: f64) -> bool {
        (a - b).abs() < self.w
    }

    /// §1.4.3: a ball's x and x-velocity moved through a frame's flight between the side
    /// walls, in place. (In place, so that on a state in memory the rare bounce stays a
    /// predicted branch in the scalar step; the kernels pass locals, which become selects.)
    #[inline(always)]
    pub fn side_walls(&self, x: &mut f64, vx: &mut f64) {
        *x += *vx;
        if *x < self.r {
            *x = 2.0 * self.r - *x;
            *vx = -*vx;
        } else if *x > self.right {
            *x = 2.0 * self.right - *x;
            *vx = -*vx;
        }
    }

    /// §1.4.3: a ball's y and y-velocity moved through a frame's flight below the ceiling, in
    /// place (as [`Physics::side_walls`]).
    #[inline(always)]
    pub fn ceiling(&self, y: &mut f64, vy: &mut f64) {
        *y += *vy;
        if *y < self.r {
            *y = 2.0 * self.r - *y;
            *vy = -*vy;
        }
    }

    /// §1.4.4: whether a ball that has flown reaches the floor this frame.
    #[inline(always)]
    pub fn on_floor(&self, y: f64, vy: f64) -> bool {
        (vy > 0.0) & (y >= self.floor)
    }

    /// §1.4.4: whether a ball on the floor `d` px from the nearest racket centre is hit.
    #[inline(always)]
    pub fn is_hit(&self, d: f64) -> bool {
        d <= self.reach
    }

    /// §1.4.4: a hit ball's y and y-velocity, reflected off the floor.
    #[inline(always)]
    pub fn floor_bounce(&self, y: f64, vy: f64) -> (f64, f64) {
        (2.0 * self.floor - y, -vy)
    }

    /// §1.4.4: the reward of a ball missed by `d` px.
    #[inline(always)]
    pub fn miss_reward(&self, d: f64) -> f64 {
        -d * 100.0 / self.width
    }

    /// §1.4.5: whether an episode with these counts (after the frame) is cut short.
    #[inline(always)]
    pub fn cut(&self, hits: u64, steps: u64) -> bool {
        (hits >= self.hit_cap) | (steps >= self.max_steps)
    }
}

/// The smaller of two distances to rackets, as the nearest-racket search takes it (no NaN).
#[inline(always)]
pub(crate) fn nearer(d: f64, di: f64) -> f64 {
    if di < d {
        di
    } else {
        d
    }
}

/// A validated config with the constants every step needs precomputed. Stepping is a method
/// of the game on a caller-owned [`State`], so one game serves any number of states.
#[derive(Clone, Debug)]
pub struct Game {
    cfg: EnvConfig,
    n_balls: usize,
    n_rackets: usize,
    n_actions: usize,
    phys: Physics,
    /// `racket_speed·(d_i − 1)` of each racket for each joint action, px.
    moves: [[f64; MAX_RACKETS]; MAX_ACTIONS],
    /// Inclusive integer ranges of a ball's initial x and y (§1.2), px.
    x_draw: (i64, i64),
    y_draw: (i64, i64),
    /// Lower observation bounds (§1.5).
    obs_lo: Vec<f32>,
    /// `1 / (hi − lo)` of each observation entry.
    obs_inv_span: Vec<f32>,
}

impl Game {
    /// Builds a game from a config, validating it first.
    pub fn new(cfg: EnvConfig) -> Result<Self, crate::ConfigError> {
        cfg.validate()?;
        let n_rackets = cfg.rackets;
        let n_actions = 3usize.pow(n_rackets as u32);
        let mut moves = [[0.0; MAX_RACKETS]; MAX_ACTIONS];
        for (a, mv) in moves.iter_mut().enumerate().take(n_actions) {
            for (i, m) in mv.iter_mut().enumerate().take(n_rackets) {
                let d = (a / 3usize.pow(i as u32)) % 3;
                *m = cfg.racket_speed * (d as f64 - 1.0);
            }
        }
        let (mut obs_lo, mut obs_hi) = (Vec::new(), Vec::new());
        let (vx, vy) = (cfg.vx_limit(), cfg.max_abs_vy());
        for _ in 0..cfg.balls {
            obs_lo.extend([0.0, 0.0, -vx, -vy]);
            obs_hi.extend([cfg.width, cfg.height, vx, vy]);
        }
        for _ in 0..n_rackets {
            obs_lo.push(0.0);
            obs_hi.push(cfg.width);
        }
        let obs_inv_span = obs_lo
            .iter()
            .zip(&obs_hi)
            .map(|(lo, hi)| {
                if hi > lo {
                    (1.0 / (hi - lo)) as f32
                } else {
                    0.0
                }
            })
            .collect();
        Ok(Game {
            n_balls: cfg.balls,
            n_rackets,
            n_actions,
            phys: Physics::of(&cfg),
            moves,
            x_draw: (
                cfg.ball_radius.ceil() as i64,
                (cfg.width - cfg.ball_radius).floor() as i64,
            ),
            y_draw: (
                cfg.ball_radius.ceil() as i64,
                (cfg.height / 2.0).floor() as i64,
            ),
            obs_lo: obs_lo.into_iter().map(|v| v as f32).collect(),
            obs_inv_span,
            cfg,
        })
    }

    /// The constants and rules of one frame, which the vector env's kernels share.
    pub(crate) fn physics(&self) -> &Physics {
        &self.phys
    }
    /// The config this game was built from.
    pub fn config(&self) -> &EnvConfig {
        &self.cfg
    }
    /// Number of balls.
    pub fn n_balls(&self) -> usize {
        self.n_balls
    }
    /// Number of rackets.
    pub fn n_rackets(&self) -> usize {
        self.n_rackets
    }
    /// Number of joint actions, `3^rackets`.
    pub fn n_actions(&self) -> usize {
        self.n_actions
    }
    /// Length of the observation vector, `4·balls + rackets`.
    pub fn obs_len(&self) -> usize {
        4 * self.n_balls + self.n_rackets
    }
    /// `w/2 + r`, px: a ball whose centre is this close to a racket's centre is hit.
    pub fn reach(&self) -> f64 {
        self.phys.reach
    }
    /// The range of racket centres, `[w/2, W − w/2]` in px.
    pub fn racket_bounds(&self) -> (f64, f64) {
        (self.phys.c_min, self.phys.c_max)
    }
    /// The joint action in which racket `i` makes move `moves[i]` (0 left, 1 stay, 2 right).
    pub fn joint_action(&self, moves: &[usize]) -> usize {
        moves.iter().rev().fold(0, |a, &d| a * 3 + d)
    }
    /// The joint action where every racket stays.
    pub fn stay_action(&self) -> usize {
        (self.n_actions - 1) / 2
    }

    /// The initial state of episode `seed` (see the module doc for the exact draw).
    pub fn reset(&self, seed: u64) -> State {
        let mut s = State::default();
        self.initial_balls(seed, |b, ball| s.balls[b] = ball);
        for (i, r) in s.rackets.iter_mut().enumerate().take(self.n_rackets) {
            *r = self.cfg.initial_racket(i);
        }
        s
    }

    /// The balls of episode `seed`'s initial state, passed to `f` in index order: the balls
    /// [`Game::reset`] puts in its state, without building one.
    #[inline]
    pub fn initial_balls(&self, seed: u64, mut f: impl FnMut(usize, Ball)) {
        let mut rng = Pcg64Mcg::seed_from_u64(seed);
        let c = &self.cfg;
        let ((x_lo, x_hi), (y_lo, y_hi)) = (self.x_draw, self.y_draw);
        for b in 0..self.n_balls {
            let x = rng.random_range(x_lo..=x_hi) as f64;
            let y = rng.random_range(y_lo..=y_hi) as f64;
            let vx = rng.random_range(c.vx_range[0]..=c.vx_range[1]) as f64;
            let vy = -(rng.random_range(c.vy_range[0]..=c.vy_range[1]) as f64);
            f(b, Ball { x, y, vx, vy });
        }
    }

    /// Moves one ball one frame through the side walls and the ceiling (docs/game.md §1.4.3), ignoring
    /// the floor. Returns whether the ball now touches the floor (§1.4.4 fires).
    #[inline(always)]
    pub fn fly(&self, b: &mut Ball) -> bool {
        let p = &self.phys;
        p.side_walls(&mut b.x, &mut b.vx);
        p.ceiling(&mut b.y, &mut b.vy);
        p.on_floor(b.y, b.vy)
    }

    /// Whether the game is §1.4's exactly (every option of §1.8 off).
    pub fn is_plain(&self) -> bool {
        self.cfg.is_plain()
    }

    /// Whether the game has wind, so that [`Game::step`] is a model of it, not the game.
    pub fn is_windy(&self) -> bool {
        self.phys.wind.is_some()
    }

    /// Moves one ball one frame under wind `w` (docs/game.md §1.8, then §1.4.3): the flight of
    /// [`Game::step`] for games whose velocities change in flight. Returns whether the ball now
    /// touches the floor.
    #[inline(always)]
    pub fn fly_in(&self, b: &mut Ball, w: [f64; 2]) -> bool {
        if self.phys.in_flight {
            self.phys.accelerate(&mut b.vx, &mut b.vy, w);
        }
        self.fly(b)
    }

    /// The wind of the frame after one with wind `w`, as [`Game::step`] models it: its
    /// expectation (the wind of a game without wind stays zero).
    #[inline]
    pub fn expected_wind(&self, w: [f64; 2]) -> [f64; 2] {
        match &self.phys.wind {
            Some(law) => law.expected(w),
            None => w,
        }
    }

    /// The wind of frame `t` after a frame with wind `w`, drawn from an episode's noise.
    #[inline]
    pub fn wind_of(&self, w: [f64; 2], noise: &Noise, t: u64) -> [f64; 2] {
        match &self.phys.wind {
            Some(law) => law.next(w, noise.frame(t)),
            None => w,
        }
    }

    /// One frame (docs/game.md §1.4, §1.8) with joint action `a` (`a < n_actions`, checked in
    /// debug builds), the wind moved by its expectation: the game itself when it has no wind,
    /// and otherwise the model a planner may use (it cannot see the episode's noise).
    #[inline]
    pub fn step(&self, s: &mut State, a: usize) -> Step {
        if let Some(law) = &self.phys.wind {
            s.wind = law.expected(s.wind);
        }
        self.frame(s, a)
    }

    /// One frame of the episode whose noise is `noise`: the env's step. Equal to
    /// [`Game::step`] in a game without wind.
    #[inline]
    pub fn step_noisy(&self, s: &mut State, a: usize, noise: &Noise) -> Step {
        if let Some(law) = &self.phys.wind {
            s.wind = law.next(s.wind, noise.frame(s.steps));
        }
        self.frame(s, a)
    }

    /// One frame with the wind drawn from the caller's generator `rng` (three draws a frame,
    /// as the env takes them): a planner's sample of what the episode may do.
    #[inline]
    pub fn step_sampled(&self, s: &mut State, a: usize, rng: &mut impl Rng) -> Step {
        if let Some(law) = &self.phys.wind {
            let d = [
                crate::wind::unit(rng.next_u64()),
                crate::wind::signed(rng.next_u64()),
                crate::wind::signed(rng.next_u64()),
            ];
            s.wind = law.next(s.wind, d);
        }
        self.frame(s, a)
    }

    /// §1.4 and §1.8 after the wind has been moved.
    #[inline(always)]
    fn frame(&self, s: &mut State, a: usize) -> Step {
        debug_assert!(a < self.n_actions, "action {a} out of range");
        let (m, p) = (self.n_rackets, &self.phys);
        let mv = &self.moves[a];
        let before = s.rackets;
        for (c, d) in s.rackets[..m].iter_mut().zip(&mv[..m]) {
            *c = p.move_racket(*c, *d);
        }
        if m > 1 && self.rackets_collide(s) {
            s.steps += 1;
            return Step {
                reward: COLLISION_REWARD,
                terminated: true,
                truncated: false,
            };
        }
        let mut reward = 0.0;
        let mut terminated = false;
        for b in s.balls[..self.n_balls].iter_mut() {
            if self.fly_in(b, s.wind) {
                let mut nearest = (b.x - s.rackets[0]).abs();
                let mut hitter = 0;
                for (i, &c) in s.rackets[..m].iter().enumerate().skip(1) {
                    let d = (b.x - c).abs();
                    if d < nearest {
                        (nearest, hitter) = (d, i);
                    }
                }
                if p.is_hit(nearest) {
                    (b.y, b.vy) = p.floor_bounce(b.y, b.vy);
                    if p.friction > 0.0 {
                        let push = s.rackets[hitter] - before[hitter];
                        b.vx = p.clamp_vx(b.vx + p.friction * push);
                    }
                    reward += HIT_REWARD;
                    s.hits += 1;
                } else {
                    reward += p.miss_reward(nearest);
                    terminated = true;
                }
            }
        }
        s.steps += 1;
        let truncated = !terminated && p.cut(s.hits, s.steps);
        Step {
            reward,
            terminated,
            truncated,
        }
    }

    /// Whether two rackets overlap, `|c_i − c_j| < w` (docs/game.md §1.4.2).
    #[inline]
    pub fn rackets_collide(&self, s: &State) -> bool {
        let (m, p) = (self.n_rackets, &self.phys);
        (0..m).any(|i| (i + 1..m).any(|j| p.collide(s.rackets[i], s.rackets[j])))
    }

    /// The raw observation (docs/game.md §1.5) into `out` (length [`Game::obs_len`]).
    #[inline]
    pub fn observe(&self, s: &State, out: &mut [f32]) {
        let k = self.n_balls;
        for (o, b) in out.chunks_exact_mut(4).zip(&s.balls[..k]) {
            o.copy_from_slice(&[b.x as f32, b.y as f32, b.vx as f32, b.vy as f32]);
        }
        for (o, &c) in out[4 * k..].iter_mut().zip(&s.rackets[..self.n_rackets]) {
            *o = c as f32;
        }
    }

    /// The observation min-max scaled to [0, 1] with the bounds of docs/game.md §1.5, into `out`.
    #[inline]
    pub fn observe_scaled(&self, s: &State, out: &mut [f32]) {
        self.observe(s, out);
        for ((o, lo), inv) in out.iter_mut().zip(&self.obs_lo).zip(&self.obs_inv_span) {
            *o = (*o - lo) * inv;
        }
    }

    /// Lower and upper observation bounds (docs/game.md §1.5), for checkpoints.
    pub fn obs_bounds(&self) -> (Vec<f32>, Vec<f32>) {
        let hi = self
            .obs_lo
            .iter()
            .zip(&self.obs_inv_span)
            .map(|(lo, inv)| if *inv > 0.0 { lo + 1.0 / inv } else { *lo })
            .collect();
        (self.obs_lo.clone(), hi)
    }
}

/// A game with its current state and its episode's noise: the Gymnasium-shaped interface
/// (`reset`, then `step`).
#[derive(Clone, Debug)]
pub struct Env {
    /// The game being played.
    pub game: Game,
    /// The current state.
    pub state: State,
    /// The episode's wind to come (docs/game.md §1.8): the env's alone.
    noise: Noise,
}

impl Env {
    /// A new env, in the state of episode seed 0 until [`Env::reset`] is called.
    pub fn new(cfg: EnvConfig) -> Result<Self, crate::ConfigError> {
        let game = Game::new(cfg)?;
        let state = game.reset(0);
        Ok(Env {
            game,
            state,
            noise: Noise::of_episode(0),
        })
    }
    /// Starts episode `seed` (its start and its wind); seeding happens here and only here.
    pub fn reset(&mut self, seed: u64) -> &State {
        self.reset_with_noise(seed, Noise::of_episode(seed))
    }
    /// Starts episode `seed` with the wind of `noise` instead of the episode's own.
    pub fn reset_with_noise(&mut self, seed: u64, noise: Noise) -> &State {
        self.state = self.game.reset(seed);
        self.noise = noise;
        &self.state
    }
    /// The episode's noise (for a clairvoyant bound; no fair agent is given it).
    pub fn noise(&self) -> &Noise {
        &self.noise
    }
    /// One frame with joint action `a`.
    #[inline]
    pub fn step(&mut self, a: usize) -> Step {
        self.game.step_noisy(&mut self.state, a, &self.noise)
    }
}

/// A state of one ball at `(x, y)` moving `(vx, vy)` and the first racket at `c`, for tests.
#[cfg(test)]
pub(crate) fn one_ball(x: f64, y: f64, vx: f64, vy: f64, c: f64) -> State {
    let mut s = State::default();
    s.balls[0] = Ball { x, y, vx, vy };
    s.rackets[0] = c;
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> Game {
        Game::new(EnvConfig::small()).unwrap()
    }

    #[test]
    fn wall_and_ceiling_reflections() {
        let g = small();
        let mut s = one_ball(7.0, 8.0, -4.0, -5.0, 190.0);
        g.step(&mut s, 1);
        // x: 7 − 4 = 3 < 5 → 10 − 3 = 7; y: 8 − 5 = 3 < 5 → 7.
        assert_eq!(
            s.balls[0],
            Ball {
                x: 7.0,
                y: 7.0,
                vx: 4.0,
                vy: 5.0
            }
        );
        let mut s = one_ball(373.0, 50.0, 4.0, 1.0, 190.0);
        g.step(&mut s, 1);
        // 377 > 375 → 750 − 377 = 373.
        assert_eq!((s.balls[0].x, s.balls[0].vx), (373.0, -4.0));
    }

    #[test]
    fn hit_miss_and_truncation() {
        let g = small();
        // A ball landing on the racket: y 172 + 5 = 177 ≥ 175 → 350 − 177 = 173.
        let mut s = one_ball(200.0, 172.0, 0.0, 5.0, 190.0);
        let st = g.step(&mut s, 1);
        assert_eq!(
            st,
            Step {
                reward: 100.0,
                terminated: false,
                truncated: false
            }
        );
        assert_eq!((s.balls[0].y, s.balls[0].vy, s.hits), (173.0, -5.0, 1));
        // A miss 100 px right of the racket: reward −100·100/380.
        let mut s = one_ball(300.0, 172.0, 0.0, 5.0, 190.0);
        let st = g.step(&mut s, 2);
        assert!(st.terminated && !st.truncated);
        assert_eq!(st.reward, -(100.0f64) * 100.0 / 380.0);
        // The 15th hit truncates.
        let mut s = one_ball(200.0, 172.0, 0.0, 5.0, 190.0);
        s.hits = 14;
        let st = g.step(&mut s, 1);
        assert!(st.truncated && !st.terminated);
    }

    #[test]
    fn reach_is_inclusive() {
        let g = small();
        // |x − c| = 30 = w/2 + r: still a hit.
        let mut s = one_ball(220.0, 172.0, 0.0, 5.0, 190.0);
        assert_eq!(g.step(&mut s, 1).reward, 100.0);
        let mut s = one_ball(221.0, 172.0, 0.0, 5.0, 190.0);
        assert!(g.step(&mut s, 1).terminated);
    }

    #[test]
    fn racket_collision_terminates_and_freezes_balls() {
        let g = Game::new(EnvConfig::double()).unwrap();
        let mut s = g.reset(3);
        s.rackets[0] = 200.0;
        s.rackets[1] = 255.0;
        let before = s.balls[0];
        // Racket 0 right (digit 2), racket 1 stays (digit 1): a = 2 + 3·1 = 5 → 210 vs 255.
        let st = g.step(&mut s, g.joint_action(&[2, 1]));
        assert_eq!(
            st,
            Step {
                reward: -100.0,
                terminated: true,
                truncated: false
            }
        );
        assert_eq!(s.balls[0], before);
        assert_eq!(s.rackets[0], 210.0);
    }

    #[test]
    fn joint_action_digits() {
        let g = Game::new(EnvConfig::double()).unwrap();
        assert_eq!(g.n_actions(), 9);
        assert_eq!(g.joint_action(&[0, 2]), 6);
        assert_eq!(g.stay_action(), 4);
        let mut s = g.reset(0);
        let (c0, c1) = (s.rackets[0], s.rackets[1]);
        g.step(&mut s, 6);
        assert_eq!((s.rackets[0], s.rackets[1]), (c0 - 10.0, c1 + 10.0));
    }

    #[test]
    fn reset_follows_spec_ranges() {
        let g = small();
        for seed in 0..500 {
            let s = g.reset(seed);
            let b = s.balls[0];
            assert!((5.0..=375.0).contains(&b.x) && (5.0..=90.0).contains(&b.y));
            assert!((-5.0..=5.0).contains(&b.vx) && (-5.0..=-1.0).contains(&b.vy));
            assert_eq!(b.x.fract(), 0.0);
            assert_eq!(s.rackets[0], 190.0);
        }
        assert_ne!(g.reset(1), g.reset(2));
        assert_eq!(g.reset(7), g.reset(7));
    }

    #[test]
    fn observation_layout_and_scaling() {
        let g = Game::new(EnvConfig::double_2ball()).unwrap();
        let s = g.reset(5);
        let mut raw = vec![0.0; g.obs_len()];
        let mut scaled = vec![0.0; g.obs_len()];
        g.observe(&s, &mut raw);
        g.observe_scaled(&s, &mut scaled);
        assert_eq!(raw.len(), 10);
        assert_eq!(raw[4], s.balls[1].x as f32);
        assert_eq!(raw[9], 320.0);
        assert_eq!(scaled[9], 320.0 / 480.0);
        // vx in [−5, 5] → (vx + 5)/10.
        assert!((scaled[2] - (raw[2] + 5.0) / 10.0).abs() < 1e-6);
        assert!(scaled.iter().all(|v| (0.0..=1.0).contains(v)));
    }
}
