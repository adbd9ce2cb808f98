//! Budgets per decision ([`Budget`]), how a decision's use of it is metered ([`Meter`]), and
//! the simulated cost a frame ([`SimCost`]).

use crate::policy::Work;
use std::fmt;
use std::hint::black_box;
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// How much search one decision may do. Written and read as its text (`10ms`, `60iters`,
/// `5600frames`; [`Budget::parse`] and `Display`), in configs too.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Budget {
    /// Wall-clock time per decision.
    Time(Duration),
    /// Playouts per decision (RR) or iterations (MCTS).
    Count(u64),
    /// Frames of work per decision: simulated frames, network evaluations charged at their
    /// cost in frames.
    Frames(u64),
    /// Multiples of greedy's work on the same game and network (`4greedy`): `n` one-step
    /// frames and `n` evaluations of the leaf, `n` the joint actions. A frame budget once the
    /// game and the leaf are known ([`Budget::in_frames`]).
    Greedy(u64),
}

/// Why a budget string was rejected.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum BudgetError {
    /// Not a number with a unit.
    #[error("budget `{0}`: expected e.g. 10ms, 500rollouts, 60iters, 20000frames or 4greedy")]
    Malformed(String),
    /// More than a decision may ever be given.
    #[error("budget `{text}`: at most {max} a decision")]
    TooLarge {
        /// The budget as given.
        text: String,
        /// The largest allowed, with its unit.
        max: &'static str,
    },
}

/// A search agent's budget when none is given.
pub const DEFAULT_BUDGET: Budget = Budget::Time(Duration::from_millis(10));
/// A playout's horizon D when none is given (frames, the first action included).
pub const DEFAULT_HORIZON: u32 = 20;
/// The discount γ a frame of a search agent without a network discount of its own.
pub const DEFAULT_GAMMA: f32 = 0.95;

/// The largest time budget a decision may have.
pub const MAX_TIME: Duration = Duration::from_secs(60);
/// The largest playout or iteration count a decision may have.
pub const MAX_COUNT: u64 = 10_000_000;
/// The largest frame budget a decision may have.
pub const MAX_FRAMES: u64 = 1_000_000_000;

impl Budget {
    /// Parses `10ms`, `500us`, `0.5ms`, `1s`, `250000ns`, `500rollouts`, `60iters`, `20000frames`,
    /// `4greedy`.
    pub fn parse(text: &str) -> Result<Self, BudgetError> {
        let t = text.trim();
        let split = t
            .find(|c: char| !(c.is_ascii_digit() || c == '.'))
            .unwrap_or(t.len());
        let (num, unit) = t.split_at(split);
        let bad = || BudgetError::Malformed(text.to_string());
        let too_large = |max| BudgetError::TooLarge {
            text: text.to_string(),
            max,
        };
        let value: f64 = num.parse().map_err(|_| bad())?;
        if !(value > 0.0 && value.is_finite()) {
            return Err(bad());
        }
        let count = |max: u64, said| {
            if value.fract() != 0.0 {
                Err(bad())
            } else if value > max as f64 {
                Err(too_large(said))
            } else {
                Ok(value as u64)
            }
        };
        let seconds = match unit {
            "s" => value,
            "ms" => value / 1e3,
            "us" | "µs" => value / 1e6,
            "ns" => value / 1e9,
            "rollouts" | "iters" => {
                return Ok(Budget::Count(count(
                    MAX_COUNT,
                    "10000000 rollouts or iterations",
                )?))
            }
            "frames" => return Ok(Budget::Frames(count(MAX_FRAMES, "1000000000 frames")?)),
            "greedy" => {
                return Ok(Budget::Greedy(count(
                    MAX_COUNT,
                    "10000000 times greedy's work",
                )?))
            }
            _ => return Err(bad()),
        };
        if seconds > MAX_TIME.as_secs_f64() {
            return Err(too_large("60 s"));
        }
        match duration_of(value, unit, seconds) {
            // Below a nanosecond: no budget at all, and it would not write back.
            d if d.is_zero() => Err(bad()),
            d => Ok(Budget::Time(d)),
        }
    }
}

impl Budget {
    /// The budget with a multiple of greedy's work made frames: greedy's decision in a game of
    /// `n_actions` joint actions with a leaf costing `leaf` frames an evaluation is `n_actions`
    /// frames and as many evaluations. Other budgets are themselves.
    pub fn in_frames(self, n_actions: usize, leaf: u64) -> Budget {
        match self {
            Budget::Greedy(m) => Budget::Frames(m.saturating_mul(n_actions as u64 * (1 + leaf))),
            b => b,
        }
    }

    /// `ms` milliseconds a decision, as `Budget::parse` reads `{ms}ms`.
    pub fn from_ms(ms: f64) -> Budget {
        Budget::Time(duration_of(ms, "ms", ms / 1e3))
    }
}

/// `value` `unit`s as a duration, exact for a whole number of units (so that a budget written
/// by `Display` reads back to the same nanosecond), else the nearest to `seconds`.
fn duration_of(value: f64, unit: &str, seconds: f64) -> Duration {
    let per_unit: u64 = match unit {
        "s" => 1_000_000_000,
        "ms" => 1_000_000,
        "us" | "µs" => 1_000,
        _ => 1,
    };
    if value.fract() == 0.0 {
        Duration::from_nanos(value as u64 * per_unit)
    } else {
        Duration::from_secs_f64(seconds)
    }
}

impl fmt::Display for Budget {
    /// The text [`Budget::parse`] reads back to the same budget: a time in the largest of
    /// s, ms, us and ns that it is a whole number of.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Budget::Time(d) => write_duration(f, d),
            Budget::Count(n) => write!(f, "{n}iters"),
            Budget::Frames(n) => write!(f, "{n}frames"),
            Budget::Greedy(n) => write!(f, "{n}greedy"),
        }
    }
}

/// `d` in the largest of s, ms, us and ns that it is a whole number of.
fn write_duration(f: &mut fmt::Formatter<'_>, d: Duration) -> fmt::Result {
    let ns = d.as_nanos();
    for (unit, per) in [("s", 1_000_000_000), ("ms", 1_000_000), ("us", 1_000)] {
        if ns.is_multiple_of(per) {
            return write!(f, "{}{unit}", ns / per);
        }
    }
    write!(f, "{ns}ns")
}

impl std::str::FromStr for Budget {
    type Err = BudgetError;
    fn from_str(text: &str) -> Result<Self, BudgetError> {
        Budget::parse(text)
    }
}

/// Serde for a type that is written and read as its text (`Display` and `FromStr`).
macro_rules! serde_as_text {
    ($t:ty) => {
        impl serde::Serialize for $t {
            fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                s.collect_str(self)
            }
        }

        impl<'de> serde::Deserialize<'de> for $t {
            fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
                let text = String::deserialize(d)?;
                text.parse().map_err(serde::de::Error::custom)
            }
        }
    };
}

serde_as_text!(Budget);
serde_as_text!(SimCost);

/// Tracks one decision's use of its budget. A frame budget is spent by simulated frames and by
/// network evaluations, each charged its network's cost in frames, so that planners which call
/// a network more are charged for it; the search asks [`Meter::left`] before it plays a frame
/// or calls a network, so that no decision ever spends more than its frame budget.
#[derive(Clone, Copy, Debug)]
pub struct Meter {
    budget: Budget,
    start: Instant,
    /// Playouts or iterations done.
    pub count: u64,
    /// Frames, network evaluations and their cost so far.
    pub work: Work,
}

impl Meter {
    /// Starts metering a decision of `budget` (a multiple of greedy's work already made frames
    /// by [`Budget::in_frames`]; unresolved, it counts as that many frames).
    pub fn start(budget: Budget) -> Self {
        Meter {
            budget,
            start: Instant::now(),
            count: 0,
            work: Work::default(),
        }
    }
    /// Time since the decision began.
    pub fn elapsed(&self) -> Duration {
        self.start.elapsed()
    }
    /// Counts `n` simulated frames.
    #[inline]
    pub fn frames(&mut self, n: u64) {
        self.work += Work::frames(n);
    }
    /// Counts `states` evaluations of a network that costs `per_state` frames each.
    #[inline]
    pub fn evals(&mut self, states: u64, per_state: u64) {
        self.work += Work::evals(states, per_state);
    }
    /// Frames of work a frame budget has left after keeping `reserve` aside (`None` for count
    /// and time budgets).
    #[inline]
    pub fn left(&self, reserve: u64) -> Option<u64> {
        match self.budget {
            Budget::Frames(n) | Budget::Greedy(n) => {
                Some(n.saturating_sub(self.work.cost + reserve))
            }
            _ => None,
        }
    }
    /// Whether `cost` more frames of work fit in the budget: always under count and time
    /// budgets (they end by [`Meter::more`]).
    #[inline]
    pub fn fits(&self, cost: u64) -> bool {
        self.left(0).is_none_or(|left| cost <= left)
    }
    /// Whether a count or time budget allows another playout or iteration (a frame budget:
    /// whether any of it is left; the search asks [`Meter::fits`] for what it means to do).
    #[inline]
    pub fn more(&self) -> bool {
        match self.budget {
            Budget::Time(d) => self.start.elapsed() < d,
            Budget::Count(n) => self.count < n,
            Budget::Frames(n) | Budget::Greedy(n) => self.work.cost < n,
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
fn burn(n: u64) {
    let mut x = black_box(0x9E37_79B9_7F4A_7C15u64);
    for _ in 0..n {
        x = x
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
    }
    black_box(x);
}

impl fmt::Display for SimCost {
    /// `0` when free, else the cost a frame as a time (`50us`), as the `cost` option reads it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if self.per_frame.is_zero() {
            write!(f, "0")
        } else {
            write_duration(f, self.per_frame)
        }
    }
}

impl std::str::FromStr for SimCost {
    type Err = BudgetError;
    /// `0` (with or without a unit) or a time a frame (`50us`).
    fn from_str(text: &str) -> Result<Self, BudgetError> {
        let num = text.trim_end_matches(|c: char| c.is_ascii_alphabetic() || c == 'µ');
        if num.trim().parse::<f64>().is_ok_and(|x| x == 0.0) {
            return Ok(SimCost::default());
        }
        match Budget::parse(text)? {
            Budget::Time(d) => Ok(SimCost::new(d)),
            _ => Err(BudgetError::Malformed(text.to_string())),
        }
    }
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
        assert_eq!(Budget::parse("4greedy").unwrap(), Budget::Greedy(4));
        // Four greedy decisions on double pong (9 joint actions) with a 7-frame leaf.
        assert_eq!(Budget::Greedy(4).in_frames(9, 7), Budget::Frames(4 * 9 * 8));
        assert_eq!(Budget::Count(5).in_frames(9, 7), Budget::Count(5));
        for bad in [
            "",
            "ms",
            "10",
            "-3ms",
            "1.5frames",
            "0.5greedy",
            "10parsecs",
            "nanms",
            "infms",
            "0.000000001us",
        ] {
            assert!(
                matches!(Budget::parse(bad), Err(BudgetError::Malformed(_))),
                "{bad}"
            );
        }
        for huge in [
            "61s",
            "100000000000000000000ms",
            "99999999999999999999999frames",
            "20000000iters",
        ] {
            assert!(
                matches!(Budget::parse(huge), Err(BudgetError::TooLarge { .. })),
                "{huge}"
            );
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
