//! The general recipe's inputs: one vector layout for every game of the family, so that one
//! network can read games of any size with up to `balls` balls and `rackets` rackets.
//!
//! Everything is measured in units of the box (px / W, px / H) and of the game's **time unit**
//! τ = (H − 2r) / mean(vy_range), the frames of one average fall from the ceiling to the floor.
//! The features are formulas of one observation (no history), computed exactly from the rules:
//!
//! - the game: W / 1000, H / 1000, w / W, racket travel in one time unit `speed·τ / W`, the
//!   reach `(w/2 + r) / W`, the balls' drift in one time unit `max|vx|·τ / W`, and the fraction
//!   of ball and racket slots in use;
//! - each racket slot: present, `c / W`; between neighbouring rackets the free gap
//!   `(c₂ − c₁ − w) / W` (a collision is a loss);
//! - each ball slot, balls in the order of their next floor contact (the soonest first):
//!   present, `x / W`, `y / H`, `vx·τ / W`, `vy / mean(vy)`, the landing point `x_T / W` and
//!   the time to it `T / τ` (docs/game.md §1.6), for each racket the offset `(x_T − c) / W`
//!   and the slack `(speed·T + w/2 + r − |x_T − c|) / W` (≥ 0: that racket can still save the
//!   ball), then where and when the ball lands next if it is hit;
//! - between balls landing one after the other: the slack of one racket taking both,
//!   `(speed·(T₂ − T₁) + 2(w/2 + r) − |x₂ − x₁|) / W`.
//!
//! Absent slots are zeros. Times are capped at 4 τ and slacks to [−1, 1].
//!
//! The **plan** inputs ([`write_plan`], `plan-bBrM` in checkpoints) add, after these, the best
//! assignment of the balls' next contacts to rackets: every ball (in landing order) goes to one
//! racket, each racket takes its balls one after the other, and an assignment's slack is the
//! least of its rackets' slacks for their first ball, the one-racket-takes-both slacks of each
//! racket's consecutive balls, and, between two rackets, the room they leave each other
//! (`x_k − x_j + 2(w/2 + r) − w + speed·|T_k − T_j|` for a ball j of the left racket and k of
//! the right: rackets cannot pass each other, a collision is a loss). The inputs: the best
//! assignment's slack (/ W, clamped to [−1, 1]; 1 when no ball comes down), then for each ball
//! slot a one-hot of the racket it goes to. It is the
//! question "which racket takes which ball" answered by formula, so that two-racket games of
//! any size look alike to the net.

use pong_env::oracle::landing;
use pong_env::{Ball, EnvConfig, Game, State, MAX_BALLS};

/// Inputs describing the game itself.
const GAME_INPUTS: usize = 8;
/// Inputs of one ball slot besides its per-racket ones.
const BALL_INPUTS: usize = 9;
/// Times are capped at this many time units.
const MAX_TIME_UNITS: f64 = 4.0;

/// The slot counts of a general feature vector.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Slots {
    /// Ball slots.
    pub balls: usize,
    /// Racket slots.
    pub rackets: usize,
}

impl Slots {
    /// Slots for exactly the balls and rackets of `cfg`.
    pub fn of(cfg: &EnvConfig) -> Self {
        Slots {
            balls: cfg.balls,
            rackets: cfg.rackets,
        }
    }

    /// Whether a game with `cfg`'s balls and rackets fits in these slots.
    pub fn fit(&self, cfg: &EnvConfig) -> bool {
        cfg.balls <= self.balls && cfg.rackets <= self.rackets
    }

    /// The length of the feature vector.
    pub fn len(&self) -> usize {
        let (b, m) = (self.balls, self.rackets);
        GAME_INPUTS + 2 * m + m.saturating_sub(1) + b * (BALL_INPUTS + 2 * m) + b.saturating_sub(1)
    }

    /// The length of the plan inputs after the general ones ([`write_plan`]).
    pub fn plan_len(&self) -> usize {
        1 + self.balls * self.rackets
    }

    /// Never empty (the game's own inputs are always there).
    pub fn is_empty(&self) -> bool {
        false
    }
}

/// The time unit τ of `cfg`: frames of one average fall, `(H − 2r) / mean(vy_range)`.
pub fn time_unit(cfg: &EnvConfig) -> f64 {
    let mean_vy = (cfg.vy_range[0].unsigned_abs() + cfg.vy_range[1].unsigned_abs()) as f64 / 2.0;
    ((cfg.height - 2.0 * cfg.ball_radius) / mean_vy.max(1.0)).max(1.0)
}

/// The discount per frame that discounts by `per_unit` over one time unit of `cfg`.
pub fn gamma_per_frame(cfg: &EnvConfig, per_unit: f64) -> f32 {
    per_unit.powf(1.0 / time_unit(cfg)) as f32
}

/// Where a ball lands after the landing `(x_t, t)` if the racket hits it there: the closed
/// form of docs/game.md §1.6 on the reflected ball (an estimate for games that are not
/// integral: it is an input, not a rule).
fn next_landing(cfg: &EnvConfig, b: &Ball, x_t: f64, t: f64) -> (f64, f64) {
    let r = cfg.ball_radius;
    let span = cfg.width - 2.0 * r;
    let vy = b.vy.abs().max(1e-9);
    // The ball's x-direction at the contact: folding the unfolded path flips it once per wall.
    let u = (b.x - r + b.vx * t).rem_euclid(2.0 * span);
    let vx_t = if u <= span { b.vx } else { -b.vx };
    // Hit: up from about the floor line to the ceiling and back.
    let rise = ((cfg.height - 2.0 * r) * 2.0 / vy).ceil().max(1.0);
    let u2 = (x_t - r + vx_t * rise).rem_euclid(2.0 * span);
    let x2 = r + if u2 <= span { u2 } else { 2.0 * span - u2 };
    (x2, t + rise)
}

/// What a racket at `c` has to spare to save a ball landing at `x_t` once it can travel
/// `travel` px (≥ 0: it can).
fn save_slack(travel: f64, reach: f64, x_t: f64, c: f64) -> f64 {
    travel + reach - (x_t - c).abs()
}

/// What one racket has to spare taking a ball landing at `x1` and, `dt` frames later, one
/// landing at `x2`.
fn both_slack(speed: f64, reach: f64, dt: f64, x1: f64, x2: f64) -> f64 {
    speed * dt + 2.0 * reach - (x2 - x1).abs()
}

/// Writes the general features of `s` into `out` (`slots.len()` values).
pub fn write(game: &Game, slots: Slots, s: &State, out: &mut [f32]) {
    write_with(game, slots, s, out, false);
}

/// Writes the general features of `s`, then its plan inputs, into `out` (`slots.len() +
/// slots.plan_len()` values).
pub fn write_plan(game: &Game, slots: Slots, s: &State, out: &mut [f32]) {
    write_with(game, slots, s, out, true);
}

fn write_with(game: &Game, slots: Slots, s: &State, out: &mut [f32], plan: bool) {
    let cfg = game.config();
    let w = cfg.width;
    let h = cfg.height;
    let tau = time_unit(cfg);
    let reach = game.reach();
    let speed = cfg.racket_speed;
    let mean_vy = tau.recip() * (h - 2.0 * cfg.ball_radius);
    let (nb, nm) = (game.n_balls(), game.n_rackets());
    out[..slots.len()].fill(0.0);
    out[0] = (w / 1000.0) as f32;
    out[1] = (h / 1000.0) as f32;
    out[2] = (cfg.racket_width / w) as f32;
    out[3] = (speed * tau / w).min(MAX_TIME_UNITS) as f32;
    out[4] = (reach / w) as f32;
    out[5] = (cfg.max_abs_vx() * tau / w).min(MAX_TIME_UNITS) as f32;
    out[6] = (nb as f64 / slots.balls as f64) as f32;
    out[7] = (nm as f64 / slots.rackets as f64) as f32;
    let mut k = GAME_INPUTS;
    for i in 0..slots.rackets {
        if i < nm {
            out[k] = 1.0;
            out[k + 1] = (s.rackets[i] / w) as f32;
        }
        k += 2;
    }
    for i in 0..slots.rackets.saturating_sub(1) {
        if i + 1 < nm {
            out[k] = ((s.rackets[i + 1] - s.rackets[i] - cfg.racket_width) / w) as f32;
        }
        k += 1;
    }
    // Balls in the order of their next floor contact.
    let mut order = [(0.0f64, 0.0f64, 0usize); MAX_BALLS];
    for (j, b) in s.balls[..nb].iter().enumerate() {
        let (x_t, t) = landing(game, b).map_or((b.x, f64::INFINITY), |l| (l.x, l.steps as f64));
        order[j] = (t, x_t, j);
    }
    let order = &mut order[..nb];
    order.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.2.cmp(&b.2)));
    let per_ball = BALL_INPUTS + 2 * slots.rackets;
    for (slot, &(t, x_t, j)) in order.iter().enumerate() {
        let b = &s.balls[j];
        let o = &mut out[k + slot * per_ball..k + (slot + 1) * per_ball];
        let t_units = (t / tau).min(MAX_TIME_UNITS);
        o[0] = 1.0;
        o[1] = (b.x / w) as f32;
        o[2] = (b.y / h) as f32;
        o[3] = (b.vx * tau / w) as f32;
        o[4] = (b.vy / mean_vy) as f32;
        o[5] = (x_t / w) as f32;
        o[6] = t_units as f32;
        let (x2, t2) = if t.is_finite() {
            next_landing(cfg, b, x_t, t)
        } else {
            (b.x, f64::INFINITY)
        };
        o[7] = (x2 / w) as f32;
        o[8] = ((t2 - t.min(t2)) / tau).min(MAX_TIME_UNITS) as f32;
        for i in 0..nm {
            let c = s.rackets[i];
            let travel = if t.is_finite() { speed * t } else { w };
            o[BALL_INPUTS + 2 * i] = ((x_t - c) / w) as f32;
            o[BALL_INPUTS + 2 * i + 1] =
                (save_slack(travel, reach, x_t, c) / w).clamp(-1.0, 1.0) as f32;
        }
    }
    k += slots.balls * per_ball;
    for pair in order.windows(2) {
        let (t1, x1, _) = pair[0];
        let (t2, x2, _) = pair[1];
        let dt = if t2.is_finite() { t2 - t1 } else { w / speed };
        out[k] = (both_slack(speed, reach, dt, x1, x2) / w).clamp(-1.0, 1.0) as f32;
        k += 1;
    }
    if plan {
        k = slots.len();
        let p = &mut out[k..k + slots.plan_len()];
        p.fill(0.0);
        write_assignment(cfg, reach, s, order, slots.rackets, p);
    }
}

/// The plan inputs (module docs) of balls `order` (`(T, x_T, ball)`, landing order) into `p`.
fn write_assignment(
    cfg: &EnvConfig,
    reach: f64,
    s: &State,
    order: &[(f64, f64, usize)],
    racket_slots: usize,
    p: &mut [f32],
) {
    let (w, speed) = (cfg.width, cfg.racket_speed);
    let nm = cfg.rackets;
    // Only balls that come down take part.
    let nb = order.iter().take_while(|o| o.0.is_finite()).count();
    if nb == 0 {
        p[0] = 1.0;
        return;
    }
    // Rackets left to right (they cannot pass each other).
    let mut by_x: [usize; pong_env::MAX_RACKETS] = std::array::from_fn(|i| i);
    by_x[..nm].sort_by(|&a, &b| s.rackets[a].total_cmp(&s.rackets[b]));
    let mut best = (f64::NEG_INFINITY, [0usize; MAX_BALLS]);
    let mut assign = [0usize; MAX_BALLS];
    for code in 0..nm.pow(nb as u32) {
        // Ball j goes to the racket `assign[j]` places from the left.
        let mut c = code;
        for a in assign[..nb].iter_mut() {
            *a = c % nm;
            c /= nm;
        }
        let mut slack = f64::INFINITY;
        // Each racket's latest ball so far.
        let mut last: [Option<usize>; pong_env::MAX_RACKETS] = [None; pong_env::MAX_RACKETS];
        for j in 0..nb {
            let r = assign[j];
            let (t, x_t, _) = order[j];
            slack = slack.min(match last[r] {
                None => save_slack(speed * t, reach, x_t, s.rackets[by_x[r]]),
                Some(i) => both_slack(speed, reach, t - order[i].0, order[i].1, x_t),
            });
            last[r] = Some(j);
            for (i, &other) in assign[..j].iter().enumerate() {
                if other != r {
                    // Ball i's racket and ball j's must leave each other room.
                    let (left, right) = if other < r { (i, j) } else { (j, i) };
                    let ((tl, xl, _), (tr, xr, _)) = (order[left], order[right]);
                    let room = xr - xl + 2.0 * reach - cfg.racket_width + speed * (tr - tl).abs();
                    slack = slack.min(room);
                }
            }
        }
        if slack > best.0 {
            best = (slack, assign);
        }
    }
    p[0] = (best.0 / w).clamp(-1.0, 1.0) as f32;
    for (slot, &r) in best.1[..nb].iter().enumerate() {
        p[1 + slot * racket_slots + by_x[r]] = 1.0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A ball falling straight down at x = 350 from y = 162 (vy = 5) on `small` meets the
    /// floor in 3 steps (docs/game.md §1.6); the racket at 190 can travel 30 px by then, its
    /// reach is 30 px, so its slack is (30 + 30 − 160) / 380.
    #[test]
    fn one_ball_by_hand() {
        let game = Game::new(EnvConfig::small()).unwrap();
        let slots = Slots::of(game.config());
        assert_eq!(slots.len(), 8 + 2 + 11);
        let mut s = game.reset(0);
        s.balls[0] = Ball::new(350.0, 162.0, 0.0, 5.0);
        s.rackets[0] = 190.0;
        let mut f = vec![f32::NAN; slots.len()];
        write(&game, slots, &s, &mut f);
        let tau = 170.0 / 3.0;
        assert_eq!(time_unit(game.config()), tau);
        let near = |a: f32, b: f64| (a as f64 - b).abs() < 1e-6;
        assert!(near(f[0], 0.38) && near(f[1], 0.18) && near(f[2], 50.0 / 380.0));
        assert!(near(f[3], (10.0 * tau / 380.0).min(4.0)) && near(f[4], 30.0 / 380.0));
        assert!(near(f[6], 1.0) && near(f[7], 1.0));
        assert!(near(f[8], 1.0) && near(f[9], 190.0 / 380.0));
        let b = &f[10..];
        assert!(near(b[0], 1.0) && near(b[1], 350.0 / 380.0) && near(b[2], 162.0 / 180.0));
        assert!(near(b[5], 350.0 / 380.0) && near(b[6], 3.0 / tau));
        // Straight up and down again: it lands at the same x, 2·170/5 = 68 frames later.
        assert!(near(b[7], 350.0 / 380.0) && near(b[8], 68.0 / tau), "{b:?}");
        assert!(near(b[9], 160.0 / 380.0));
        assert!(near(b[10], (30.0 + 30.0 - 160.0) / 380.0));
        assert!(f.iter().all(|v| v.is_finite()));
    }

    /// `double-2ball` read in three ball slots, its balls falling straight down at x = 100 from
    /// y = 20 (vy = 2) and at x = 300 from y = 160 (vy = 5); the rackets at 160 and 320.
    fn two_falling_balls() -> (Game, Slots, State) {
        let game = Game::new(EnvConfig::double_2ball()).unwrap();
        let slots = Slots {
            balls: 3,
            rackets: 2,
        };
        let mut s = game.reset(3);
        s.balls[0] = Ball::new(100.0, 20.0, 0.0, 2.0);
        s.balls[1] = Ball::new(300.0, 160.0, 0.0, 5.0);
        (game, slots, s)
    }

    /// Two balls and two rackets in three ball slots: the soonest ball comes first, the empty
    /// slot is zeros, and the pair slack is that of one racket taking both.
    #[test]
    fn balls_in_landing_order_and_empty_slots() {
        let (game, slots, s) = two_falling_balls();
        let len = slots.len();
        assert_eq!(len, 8 + 4 + 1 + 3 * 13 + 2);
        let mut f = vec![0.0; len];
        write(&game, slots, &s, &mut f);
        let first = 8 + 4 + 1;
        let per = 9 + 4;
        assert_eq!(f[first + 1], 300.0 / 480.0, "the soonest ball first");
        assert_eq!(f[first + per + 1], 100.0 / 480.0);
        assert!(f[first + 2 * per..first + 3 * per]
            .iter()
            .all(|&v| v == 0.0));
        assert!((f[6] - 2.0 / 3.0).abs() < 1e-6 && f[7] == 1.0);
        // The ball at y = 160 lands in 3 steps, the one at y = 20 in (175 − 20) / 2 → 78.
        let pair = f[len - 2];
        let want = (10.0 * 75.0 + 2.0 * 30.0 - 200.0) / 480.0f64;
        assert!((pair as f64 - want.clamp(-1.0, 1.0)).abs() < 1e-6, "{pair}");
        assert_eq!(f[len - 1], 0.0, "no third ball");
        // The racket gap: the rackets start at 160 and 320, 50 px wide.
        assert!((f[12] - 110.0 / 480.0).abs() < 1e-6);
    }

    /// The ball at 300 lands in 3 steps, the one at 100 in 78 (as above). The left racket (160)
    /// cannot reach 300 in time (30 + 30 − 140 < 0); the right one (320) can, with 40 px to
    /// spare, and then the left one has ample time for 100: the best plan has slack 40 / 480,
    /// the soonest ball to the right racket, the other to the left.
    #[test]
    fn plan_inputs_by_hand() {
        let (game, slots, mut s) = two_falling_balls();
        assert_eq!(slots.plan_len(), 7);
        let n = slots.len();
        let mut f = vec![f32::NAN; n + slots.plan_len()];
        write_plan(&game, slots, &s, &mut f);
        let mut g = vec![0.0; n];
        write(&game, slots, &s, &mut g);
        assert_eq!(&f[..n], &g[..], "the general inputs come first, unchanged");
        let p = &f[n..];
        assert!((p[0] - 40.0 / 480.0).abs() < 1e-6, "{p:?}");
        assert_eq!(&p[1..], &[0.0, 1.0, 1.0, 0.0, 0.0, 0.0]);
        // The one-hots name rackets by index, whatever their order on the floor.
        s.rackets.swap(0, 1);
        write_plan(&game, slots, &s, &mut f);
        assert_eq!(&f[n + 1..], &[1.0, 0.0, 0.0, 1.0, 0.0, 0.0]);
        // Neither racket reaches 300 in time (the right one at 455: 30 + 30 − 155): the best
        // plan is the least bad, and its slack is negative.
        s.rackets[0] = 160.0;
        s.rackets[1] = 455.0;
        write_plan(&game, slots, &s, &mut f);
        assert!((f[n] + 80.0 / 480.0).abs() < 1e-6, "{}", f[n]);
        assert_eq!(&f[n + 1..], &[1.0, 0.0, 1.0, 0.0, 0.0, 0.0]);
    }

    #[test]
    fn slots_fit_and_discount_spans_one_fall() {
        let slots = Slots {
            balls: 2,
            rackets: 1,
        };
        assert!(slots.fit(&EnvConfig::small()));
        assert!(!slots.fit(&EnvConfig::double()));
        let g = gamma_per_frame(&EnvConfig::large(), 0.5);
        let tau = time_unit(&EnvConfig::large());
        assert!(((g as f64).powf(tau) - 0.5).abs() < 1e-4);
    }
}
