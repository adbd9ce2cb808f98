//! Search under a budget (SPEC §4): one core over two small traits — the game model
//! ([`pong_env::Game`] on a `Copy` [`pong_env::State`]) and a [`Leaf`] value function — with
//! random rollout ([`rollout`]) and Monte Carlo tree search ([`mcts`]) as thin policies on it.
//!
//! Budgets per decision ([`Budget`]): wall-clock time, rollouts, simulated frames, or MCTS
//! iterations. Frame and iteration budgets are bit-for-bit reproducible; time budgets are
//! realistic. A time budget is checked before each playout or iteration, so a decision may
//! overrun by one. [`SimCost`] adds a fixed amount of busy CPU work to every simulated frame
//! (the thesis's stress-test dummy loop), calibrated once per process.

pub mod mcts;
pub mod rollout;

use crate::learn::ValueNet;
use pong_env::{Game, State};
use std::hint::black_box;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// How much search one decision may do.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Budget {
    /// Wall-clock time per decision.
    Time(Duration),
    /// Playouts per decision (RR) or iterations (MCTS).
    Count(u64),
    /// Simulated frames per decision.
    Frames(u64),
}

impl Budget {
    /// Parses `10ms`, `500us`, `0.5ms`, `1s`, `500rollouts`, `60iters`, `20000frames`.
    pub fn parse(text: &str) -> Result<Self, String> {
        let t = text.trim();
        let split = t
            .find(|c: char| !(c.is_ascii_digit() || c == '.'))
            .unwrap_or(t.len());
        let (num, unit) = t.split_at(split);
        let bad =
            || format!("budget `{text}`: expected e.g. 10ms, 500rollouts, 60iters or 20000frames");
        let value: f64 = num.parse().map_err(|_| bad())?;
        if !(value > 0.0 && value.is_finite()) {
            return Err(bad());
        }
        let count = || {
            if value.fract() == 0.0 {
                Ok(value as u64)
            } else {
                Err(bad())
            }
        };
        match unit {
            "s" => Ok(Budget::Time(Duration::from_secs_f64(value))),
            "ms" => Ok(Budget::Time(Duration::from_secs_f64(value / 1e3))),
            "us" | "µs" => Ok(Budget::Time(Duration::from_secs_f64(value / 1e6))),
            "rollouts" | "iters" => Ok(Budget::Count(count()?)),
            "frames" => Ok(Budget::Frames(count()?)),
            _ => Err(bad()),
        }
    }
}

/// Tracks one decision's use of its budget.
#[derive(Clone, Copy, Debug)]
pub struct Meter {
    budget: Budget,
    start: Instant,
    /// Playouts or iterations done.
    pub count: u64,
    /// Frames simulated.
    pub frames: u64,
}

impl Meter {
    /// Starts metering a decision.
    pub fn start(budget: Budget) -> Self {
        Meter {
            budget,
            start: Instant::now(),
            count: 0,
            frames: 0,
        }
    }
    /// Whether the budget allows another playout or iteration.
    #[inline]
    pub fn more(&self) -> bool {
        match self.budget {
            Budget::Time(d) => self.start.elapsed() < d,
            Budget::Count(n) => self.count < n,
            Budget::Frames(n) => self.frames < n,
        }
    }
}

/// Busy CPU work per simulated frame (the thesis's stress test).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SimCost {
    /// Work units per frame (0: free).
    units: u64,
    /// The cost it stands for.
    pub per_frame: Duration,
}

/// Work units of [`burn`] per microsecond on this machine, measured once per process.
fn units_per_us() -> f64 {
    static CAL: OnceLock<f64> = OnceLock::new();
    *CAL.get_or_init(|| {
        let mut best = f64::INFINITY;
        for _ in 0..5 {
            let n = 200_000;
            let t = Instant::now();
            burn(n);
            best = best.min(t.elapsed().as_secs_f64() / n as f64);
        }
        1e-6 / best.max(1e-12)
    })
}

/// `n` units of dependent integer work that the optimiser cannot remove.
#[inline(never)]
pub fn burn(n: u64) {
    let mut x = black_box(0x9E37_79B9_7F4A_7C15u64);
    for _ in 0..n {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
    }
    black_box(x);
}

impl SimCost {
    /// A cost of `per_frame` per simulated frame (calibrated on first use).
    pub fn new(per_frame: Duration) -> Self {
        if per_frame.is_zero() {
            return SimCost::default();
        }
        let units = (per_frame.as_secs_f64() * 1e6 * units_per_us()).round() as u64;
        SimCost { units, per_frame }
    }
    /// Pays for one simulated frame.
    #[inline]
    pub fn pay(&self) {
        if self.units > 0 {
            burn(self.units);
        }
    }
}

/// Fail-state pruning (SPEC §3.3, thesis algorithm 8's `a ← F(s)`): the actions whose
/// successor the fail-state network scores at or above its threshold, or whose successor is
/// terminal, are removed — unless that would remove all of them.
#[derive(Clone, Debug)]
pub struct Pruner {
    f: Box<ValueNet>,
    threshold: f32,
    scores: Vec<f32>,
}

impl Pruner {
    /// Pruning with network `f` (sigmoid output) at `threshold`.
    pub fn new(f: ValueNet, threshold: f32) -> Self {
        Pruner {
            f: Box::new(f),
            threshold,
            scores: vec![0.0; pong_env::MAX_ACTIONS],
        }
    }

    /// Whether F calls the successor `s` a fail state (or it `terminated`): the action into it
    /// would be pruned.
    pub fn flags(&mut self, game: &Game, s: &State, terminated: bool) -> bool {
        terminated || self.f.value(game, s) >= self.threshold
    }

    /// Which of the successors `succ` (with their `terminated` flags) to keep, into `keep`;
    /// returns how many are kept (all of them if F would remove every one).
    pub fn keep(
        &mut self,
        game: &Game,
        succ: &[State],
        terminated: &[bool],
        keep: &mut [bool],
    ) -> usize {
        let n = succ.len();
        self.f.values(game, succ, &mut self.scores[..n]);
        let mut kept = 0;
        for a in 0..n {
            keep[a] = !terminated[a] && self.scores[a] < self.threshold;
            kept += keep[a] as usize;
        }
        if kept == 0 {
            keep[..n].fill(true);
            kept = n;
        }
        kept
    }
}

/// The value of a search leaf.
#[derive(Clone, Debug)]
pub enum Leaf {
    /// No estimate: 0.
    Zero,
    /// A trained value network.
    Dvn(Box<ValueNet>),
    /// `−|c − x|/W` for the first racket and ball: a cheap stand-in for benchmarks.
    Trivial,
}

impl Leaf {
    /// `V(s)`.
    #[inline]
    pub fn value(&mut self, game: &Game, s: &State) -> f32 {
        match self {
            Leaf::Zero => 0.0,
            Leaf::Dvn(v) => v.value(game, s),
            Leaf::Trivial => -((s.rackets[0] - s.balls[0].x).abs() / game.config().width) as f32,
        }
    }
    /// `V` of several states into `out`, batched where the leaf is a network.
    pub fn values(&mut self, game: &Game, states: &[State], out: &mut [f32]) {
        match self {
            Leaf::Dvn(v) => v.values(game, states, out),
            _ => {
                for (o, s) in out.iter_mut().zip(states) {
                    *o = self.value(game, s);
                }
            }
        }
    }
}

/// `small` with its ball at `(x, y)` falling straight down at 5 px a frame and the racket at
/// 190: the hand-checkable states of the search tests. For tests.
#[cfg(test)]
pub(crate) fn falling_ball(x: f64, y: f64) -> (Game, State) {
    let game = Game::new(pong_env::EnvConfig::small()).expect("preset");
    let mut s = game.reset(0);
    s.balls[0] = pong_env::Ball {
        x,
        y,
        vx: 0.0,
        vy: 5.0,
    };
    s.rackets[0] = 190.0;
    (game, s)
}

/// A fail-state pruner whose net calls every state safe (F ≈ 0), so that exactly the terminal
/// successors are pruned: for tests.
#[cfg(test)]
pub(crate) fn safe_everywhere(game: &Game) -> Pruner {
    use crate::nn::{Mlp, MlpShape, Output};
    let shape = MlpShape {
        input: game.obs_len(),
        hidden: vec![4],
        output: 1,
        out: Output::Sigmoid,
    };
    let mut net = Mlp::new(shape, 0);
    net.update(|p| p.iter_mut().for_each(|v| *v = 0.0));
    let w = net.weight_out_in(1);
    net.set_layer(1, &w, &[-10.0]);
    let (lo, hi) = game.obs_bounds();
    Pruner::new(ValueNet::new(net, lo, hi, 4), 0.5)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn budgets_parse() {
        assert_eq!(
            Budget::parse("10ms").unwrap(),
            Budget::Time(Duration::from_millis(10))
        );
        assert_eq!(
            Budget::parse("0.5ms").unwrap(),
            Budget::Time(Duration::from_micros(500))
        );
        assert_eq!(Budget::parse("500rollouts").unwrap(), Budget::Count(500));
        assert_eq!(Budget::parse("60iters").unwrap(), Budget::Count(60));
        assert_eq!(Budget::parse("20000frames").unwrap(), Budget::Frames(20000));
        for bad in ["", "ms", "10", "-3ms", "1.5frames", "10parsecs"] {
            assert!(Budget::parse(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn sim_cost_scales_with_its_duration() {
        let (a, b) = (
            SimCost::new(Duration::from_micros(5)),
            SimCost::new(Duration::from_micros(50)),
        );
        assert!(a.units > 0);
        let ratio = b.units as f64 / a.units as f64;
        assert!((ratio - 10.0).abs() < 0.01, "{ratio}");
        assert_eq!(SimCost::new(Duration::ZERO).units, 0);
    }
}
