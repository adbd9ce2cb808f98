//! Random rollout (RR), thesis algorithm 6, and RR + DVN, algorithm 8 (docs/algorithms.md §4).
//!
//! Each playout starts at the root with a first action taken round-robin (so every root
//! action gets a playout before any gets two), then plays uniformly random joint actions until
//! the horizon D (frames, the first included) or termination. Its return is `Σ_t γ^t r_t`, plus
//! `γ^t·V(s_t)` when it ends alive after t frames (RR + DVN): at the horizon, or earlier where
//! the next frame would cross a frame budget (the budget keeps aside the leaf's evaluation and
//! one frame and leaf for each root action still without a playout, so that every root action
//! gets at least its one-step value and no decision spends more than its budget). `q(s0, a0)` is the running mean of the returns of the playouts
//! that began with `a0`; the agent plays `argmax q` (ties per [`Ties`]). Playouts ignore
//! `hit_cap` and `max_steps`. RR + DVN evaluates the leaves of up to [`LEAF_BATCH`] playouts in
//! one batched forward pass.

use super::{
    Budget, Carry, Leaf, Meter, Pruner, SimCost, DEFAULT_BUDGET, DEFAULT_GAMMA, DEFAULT_HORIZON,
};
use crate::policy::{argmax, Ties};
use pong_env::{Game, State, MAX_ACTIONS};
use rand::{Rng, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Playouts whose leaves are evaluated together (RR + DVN).
pub const LEAF_BATCH: usize = 16;

/// Settings of a rollout agent; the fields are named as the AGENT keys of docs/algorithms.md §5.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RolloutConfig {
    /// Horizon D: frames per playout, the first action included (≥ 1).
    pub horizon: u32,
    /// Budget per decision.
    pub budget: Budget,
    /// Discount γ; `None`: the value network's own (general recipe), else [`DEFAULT_GAMMA`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gamma: Option<f32>,
    /// Busy work per simulated frame.
    pub cost: SimCost,
    /// Tie breaking of the final argmax.
    pub ties: Ties,
    /// Common random numbers (`crn=true`): the j-th playout of every root action continues
    /// with the same random actions, so root actions are compared on the same futures (a
    /// classic variance reduction; with a handful of playouts per action it matters).
    pub crn: bool,
    /// Frames one evaluation of the leaf network is charged (`netcost`); `None`: the network's
    /// own cost ([`crate::value::ValueNet::cost`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub netcost: Option<u64>,
    /// How playouts meet a windy game's chance (docs/game.md §1.8): each frame's wind drawn
    /// from the agent's generator (the default) or the expected wind.
    #[serde(skip_serializing_if = "Chance::is_sampled")]
    pub chance: Chance,
}

/// How a search's model meets the wind of a windy game (docs/game.md §1.8; on any other game
/// both are the one deterministic model, and no draw is made).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Chance {
    /// Each simulated frame's wind drawn from the searcher's own generator
    /// ([`pong_env::Game::step_sampled`]): playouts average over the winds to come.
    #[default]
    Sampled,
    /// The expected wind ([`pong_env::Game::step`]): one determinised model.
    Expected,
}

impl Chance {
    /// Whether it is [`Chance::Sampled`] (serde's test for leaving the default out).
    pub fn is_sampled(&self) -> bool {
        *self == Chance::Sampled
    }

    /// Whether it is [`Chance::Expected`].
    pub fn is_expected(&self) -> bool {
        *self == Chance::Expected
    }

    /// One frame of `game` from `s` under joint action `a`, the wind as `self` says.
    #[inline(always)]
    pub fn step(self, game: &Game, s: &mut State, a: usize, rng: &mut Pcg64Mcg) -> pong_env::Step {
        match self {
            Chance::Sampled => game.step_sampled(s, a, rng),
            Chance::Expected => game.step(s, a),
        }
    }
}

impl Default for RolloutConfig {
    fn default() -> Self {
        RolloutConfig::new(DEFAULT_HORIZON, DEFAULT_BUDGET)
    }
}

impl RolloutConfig {
    /// docs/algorithms.md §4's defaults with `horizon` and `budget`: γ = 0.95, no simulated cost, random
    /// ties, no common random numbers.
    pub fn new(horizon: u32, budget: Budget) -> Self {
        RolloutConfig {
            horizon,
            budget,
            gamma: None,
            cost: SimCost::default(),
            ties: Ties::Random,
            crn: false,
            netcost: None,
            chance: Chance::Sampled,
        }
    }
}

/// How a playout ended.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Playout {
    /// Discounted return `Σ_t γ^t r_t`.
    pub ret: f32,
    /// The last state.
    pub last: State,
    /// Alive at its end: then the caller adds `γ^frames·V(last)`.
    pub alive: bool,
    /// Frames played.
    pub frames: u32,
}

/// A playout of at most `horizon` frames from `root`: `step(s, t)` plays frame `t` from `s`
/// (or says, with `None`, that the playout ends before it, alive); the discounted return is
/// summed at `gamma` until termination or the horizon.
#[inline]
fn walk(
    root: &State,
    horizon: u32,
    gamma: f32,
    mut step: impl FnMut(&mut State, u32) -> Option<pong_env::Step>,
) -> Playout {
    let mut s = *root;
    let (mut ret, mut disc) = (0.0f32, 1.0f32);
    for t in 0..horizon {
        let Some(st) = step(&mut s, t) else {
            return Playout {
                ret,
                last: s,
                alive: true,
                frames: t,
            };
        };
        ret += disc * st.reward as f32;
        disc *= gamma;
        if st.terminated {
            return Playout {
                ret,
                last: s,
                alive: false,
                frames: t + 1,
            };
        }
    }
    Playout {
        ret,
        last: s,
        alive: true,
        frames: horizon,
    }
}

/// One playout from `root`: first action `a0`, then uniformly random joint actions from `rng`
/// until `horizon` frames or termination, each frame paying `cost` and counted in `meter`, the
/// wind as `chance` says (drawn from `rng` too when sampled).
#[allow(clippy::too_many_arguments)]
#[inline]
pub(crate) fn random_playout(
    game: &Game,
    root: &State,
    a0: usize,
    horizon: u32,
    gamma: f32,
    cost: &SimCost,
    chance: Chance,
    rng: &mut Pcg64Mcg,
    meter: &mut Meter,
) -> Playout {
    let n = game.n_actions() as u64;
    walk(root, horizon, gamma, |s, t| {
        let a = if t == 0 {
            a0
        } else {
            ((rng.next_u32() as u64 * n) >> 32) as usize
        };
        let st = chance.step(game, s, a, rng);
        cost.pay();
        meter.frames(1);
        Some(st)
    })
}

/// The frames of work the next playout may spend on itself, the leaf it may need (`leaf`)
/// and what later root actions are `owed` kept aside: what a frame budget has left, or while
/// a count or time budget lasts no limit. A root action's first playout (`first`) always gets
/// at least its first frame.
#[inline]
pub(crate) fn allowance(meter: &Meter, first: bool, owed: u64, leaf: u64) -> u64 {
    let left = match meter.left(owed + leaf) {
        Some(left) => left,
        None if meter.more() => u64::MAX,
        None => 0,
    };
    if first {
        left.max(1)
    } else {
        left
    }
}

/// The RR / RR + DVN player.
#[derive(Clone, Debug)]
pub struct RolloutAgent {
    cfg: RolloutConfig,
    /// `cfg`'s discount, resolved.
    gamma: f32,
    leaf: Leaf,
    carry: Carry,
    /// `q` of the last decision, per root action.
    pub q: [f32; MAX_ACTIONS],
    /// Playouts of the last decision, per root action.
    pub n: [u32; MAX_ACTIONS],
    /// Fail-state pruning at the root (`prune=root`), and inside playouts (`prune=true`).
    pruner: Option<Pruner>,
    prune_playouts: bool,
}

impl RolloutAgent {
    /// RR with `leaf = Leaf::Zero`, RR + DVN with `Leaf::Dvn`.
    pub fn new(cfg: RolloutConfig, leaf: Leaf) -> Self {
        RolloutAgent {
            gamma: cfg.gamma.unwrap_or(DEFAULT_GAMMA),
            cfg,
            leaf,
            carry: Carry::default(),
            q: [0.0; MAX_ACTIONS],
            n: [0; MAX_ACTIONS],
            pruner: None,
            prune_playouts: false,
        }
    }

    /// Prunes actions with a fail-state network at the root and, if `playouts`, at every step
    /// of the playouts (`prune=true`; `prune=root` without).
    pub fn with_pruner(mut self, pruner: Pruner, playouts: bool) -> Self {
        self.pruner = Some(pruner);
        self.prune_playouts = playouts;
        self
    }

    /// The actions of `s` that survive pruning, into `keep`: steps every action (each step is
    /// a simulated frame) and returns the successors' states and step results.
    fn pruned(
        &mut self,
        game: &Game,
        s: &State,
        meter: &mut Meter,
        succ: &mut [State],
        steps: &mut [pong_env::Step],
        keep: &mut [bool],
    ) -> usize {
        let n = game.n_actions();
        let mut term = [false; MAX_ACTIONS];
        for a in 0..n {
            succ[a] = *s;
            steps[a] = game.step(&mut succ[a], a);
            self.cfg.cost.pay();
            term[a] = steps[a].terminated;
        }
        meter.frames(n as u64);
        match &mut self.pruner {
            Some(p) => p.keep(game, &succ[..n], &term[..n], keep, meter),
            None => {
                keep[..n].fill(true);
                n
            }
        }
    }

    /// One playout from `root` with first action `a0`, spending at most `allowance` frames
    /// of work (frames, and F's evaluations inside pruned playouts).
    #[inline]
    fn playout(
        &mut self,
        game: &Game,
        root: &State,
        a0: usize,
        allowance: u64,
        meter: &mut Meter,
    ) -> Playout {
        let horizon = self.cfg.horizon.min(allowance.min(u32::MAX as u64) as u32);
        if !(self.prune_playouts && self.pruner.is_some()) {
            let (g, cost) = (self.gamma, self.cfg.cost);
            return random_playout(
                game,
                root,
                a0,
                horizon,
                g,
                &cost,
                self.cfg.chance,
                &mut self.carry.rng,
                meter,
            );
        }
        let start = meter.work.cost;
        let gamma = self.gamma;
        walk(root, horizon, gamma, |s, t| {
            if t > 0 {
                let room = allowance.saturating_sub(meter.work.cost - start);
                return self.pruned_step(game, s, room, meter);
            }
            let st = self.cfg.chance.step(game, s, a0, &mut self.carry.rng);
            self.cfg.cost.pay();
            meter.frames(1);
            Some(st)
        })
    }

    /// One playout step among the actions F keeps, by rejection: actions are tried in a
    /// random order, each stepped (a simulated frame) and judged by F (an evaluation), until F
    /// keeps one; the first kept one of a random order is uniform among the kept, and when F
    /// keeps none the last tried (uniform among all) is taken. `None` when the next try would
    /// cost more than `room` frames of work: the playout ends before this step.
    fn pruned_step(
        &mut self,
        game: &Game,
        s: &mut State,
        room: u64,
        meter: &mut Meter,
    ) -> Option<pong_env::Step> {
        let n = game.n_actions();
        let try_cost = 1 + self.pruner.as_ref().map_or(0, Pruner::cost);
        let start = meter.work.cost;
        let sample = self.cfg.chance.is_sampled() && game.is_windy();
        let wind = sample.then(|| self.carry.rng.next_u64());
        let mut order = [0usize; MAX_ACTIONS];
        for (i, o) in order[..n].iter_mut().enumerate() {
            *o = i;
        }
        for i in 0..n {
            if meter.work.cost - start + try_cost > room {
                return None;
            }
            // Fisher–Yates, drawn lazily: position i gets a uniform pick of the rest.
            let j = i + ((self.carry.rng.next_u32() as u64 * (n - i) as u64) >> 32) as usize;
            order.swap(i, j);
            let mut t = *s;
            let st = match wind {
                // Every try of this frame meets the same wind: one draw, replayed.
                Some(w) => game.step_sampled(&mut t, order[i], &mut Pcg64Mcg::seed_from_u64(w)),
                None => game.step(&mut t, order[i]),
            };
            self.cfg.cost.pay();
            meter.frames(1);
            let flagged = match &mut self.pruner {
                Some(p) => p.flags(game, &t, st.terminated, meter),
                None => false,
            };
            if !flagged || i + 1 == n {
                *s = t;
                return Some(st);
            }
        }
        unreachable!("the last action is always taken")
    }

    /// Its generator and simulated frames.
    pub fn carry(&self) -> Carry {
        self.carry.clone()
    }

    /// Goes on from `c` (as saved by [`RolloutAgent::carry`]).
    pub fn set_carry(&mut self, c: Carry) {
        self.carry = c;
    }

    /// The leaf value (to refresh a DVN leaf while it trains).
    pub fn leaf_mut(&mut self) -> &mut Leaf {
        &mut self.leaf
    }

    /// Adds a playout's return to its root action's running mean.
    #[inline]
    fn record(&mut self, a0: usize, g: f32) {
        self.n[a0] += 1;
        self.q[a0] += (g - self.q[a0]) / self.n[a0] as f32;
    }

    /// Evaluates deferred leaves in one batch and records their playouts (`owners`: root
    /// action, return and the leaf's weight `γ^t`).
    fn flush(&mut self, game: &Game, leaves: &[State], owners: &[(usize, f32, f32)]) {
        let mut values = [0.0f32; LEAF_BATCH];
        let m = leaves.len();
        self.leaf.values(game, leaves, &mut values[..m]);
        for (&(a0, ret, weight), v) in owners.iter().zip(&values[..m]) {
            self.record(a0, ret + weight * v);
        }
    }

    /// The least budget a decision can be given in `game`: every root action's one-step value
    /// (a frame and a leaf each), after F has judged them all when pruning.
    pub fn cheapest(&self, game: &Game) -> u64 {
        let n = game.n_actions() as u64;
        let prune = self.pruner.as_ref().map_or(0, |p| n * (1 + p.cost()));
        prune + n * (1 + self.leaf_cost())
    }

    /// What one leaf evaluation is charged, in frames (`netcost`, else the leaf's own cost).
    fn leaf_cost(&self) -> u64 {
        match self.cfg.netcost {
            Some(k) if self.leaf.evaluates() => k,
            _ => self.leaf.cost(),
        }
    }

    /// Searches from `root` and returns `argmax q`.
    pub fn search(&mut self, game: &Game, root: &State) -> usize {
        let n_actions = game.n_actions();
        self.q[..n_actions].fill(0.0);
        self.n[..n_actions].fill(0);
        let leaf_cost = self.leaf_cost();
        let mut meter = Meter::start(self.cfg.budget.in_frames(n_actions, leaf_cost));
        let mut leaves = [State::default(); LEAF_BATCH];
        let mut owners = [(0usize, 0.0f32, 0.0f32); LEAF_BATCH];
        let mut m = 0;
        let mut k = 0usize;
        // Root actions F keeps (all without pruning), played round-robin.
        let mut roots = [0usize; MAX_ACTIONS];
        let n_roots = if self.pruner.is_some() && n_actions <= 9 {
            let (mut succ, mut steps, mut keep) = (
                [State::default(); 9],
                [pong_env::Step::default(); 9],
                [true; 9],
            );
            self.pruned(game, root, &mut meter, &mut succ, &mut steps, &mut keep);
            let mut c = 0;
            for a in 0..n_actions {
                if keep[a] {
                    roots[c] = a;
                    c += 1;
                }
            }
            c
        } else {
            for (a, r) in roots.iter_mut().enumerate().take(n_actions) {
                *r = a;
            }
            n_actions
        };
        if n_roots == 1 && n_actions > 1 {
            // F leaves one action: nothing to search.
            self.q[..n_actions].fill(f32::NEG_INFINITY);
            self.q[roots[0]] = 0.0;
            self.carry.work += meter.work;
            return roots[0];
        }
        if n_roots < n_actions {
            // Pruned root actions can never be chosen.
            for a in 0..n_actions {
                self.q[a] = f32::NEG_INFINITY;
            }
            for &a in &roots[..n_roots] {
                self.q[a] = 0.0;
            }
        }
        // Common random numbers: playout j of every root action draws from stream j.
        // The agent's own stream is set aside meanwhile and restored for the final argmax.
        let crn_base = if self.cfg.crn {
            self.carry.rng.next_u64()
        } else {
            0
        };
        let own_rng = self.cfg.crn.then(|| self.carry.rng.clone());
        loop {
            let first = k < n_roots;
            let owed = (n_roots.saturating_sub(k + 1)) as u64 * (1 + leaf_cost);
            let allowed = allowance(&meter, first, owed, leaf_cost);
            if allowed == 0 {
                break;
            }
            let a0 = roots[k % n_roots];
            if self.cfg.crn {
                let j = (k / n_roots) as u64;
                self.carry.rng =
                    Pcg64Mcg::seed_from_u64(crn_base ^ j.wrapping_mul(0x9E37_79B9_7F4A_7C15));
            }
            k += 1;
            let p = self.playout(game, root, a0, allowed, &mut meter);
            meter.count += 1;
            if !(p.alive && self.leaf.evaluates()) {
                self.record(a0, p.ret);
                continue;
            }
            meter.evals(1, leaf_cost);
            let weight = self.gamma.powi(p.frames as i32);
            if let Leaf::Trivial = self.leaf {
                let v = self.leaf.value(game, &p.last);
                self.record(a0, p.ret + weight * v);
                continue;
            }
            leaves[m] = p.last;
            owners[m] = (a0, p.ret, weight);
            m += 1;
            if m == LEAF_BATCH {
                self.flush(game, &leaves, &owners);
                m = 0;
            }
        }
        if m > 0 {
            self.flush(game, &leaves[..m], &owners[..m]);
        }
        if let Some(r) = own_rng {
            self.carry.rng = r;
        }
        self.carry.work += meter.work;
        argmax(&self.q[..n_actions], self.cfg.ties, &mut self.carry.rng)
    }
}

super::search_agent!(RolloutAgent);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::policy::Agent;
    use pong_env::EnvConfig;

    fn agent(horizon: u32, budget: Budget, leaf: Leaf) -> RolloutAgent {
        let mut a = RolloutAgent::new(
            RolloutConfig {
                horizon,
                budget,
                gamma: Some(0.95),
                cost: SimCost::default(),
                ties: Ties::First,
                crn: false,
                netcost: None,
                chance: Chance::Sampled,
            },
            leaf,
        );
        a.reset(&Game::new(EnvConfig::small()).unwrap(), 7);
        a
    }

    /// RR of horizon `horizon` and `playouts` playouts pruning terminal successors at the root
    /// and, if `everywhere`, inside its playouts.
    fn pruning(horizon: u32, playouts: u64, game: &Game, everywhere: bool) -> RolloutAgent {
        agent(horizon, Budget::Count(playouts), Leaf::Zero)
            .with_pruner(crate::search::safe_everywhere(game), everywhere)
    }

    /// A ball one frame from the floor at x = 225, racket at 190: moving right (to 200) hits
    /// (|225 − 200| = 25 ≤ 30), staying (35) or moving left (45) misses with reward −35·100/380
    /// and −45·100/380. With D = 1 every playout is exactly that one frame.
    #[test]
    fn one_frame_from_a_miss() {
        let (game, s) = crate::search::falling_ball(225.0, 172.0);
        let mut a = agent(1, Budget::Count(30), Leaf::Zero);
        assert_eq!(a.search(&game, &s), 2);
        assert_eq!(&a.n[..3], &[10, 10, 10]);
        assert_eq!(a.q[2], 100.0);
        assert!((a.q[0] - (-45.0 * 100.0 / 380.0)).abs() < 1e-4);
        assert!((a.q[1] - (-35.0 * 100.0 / 380.0)).abs() < 1e-4);
    }

    /// Returns computed by hand: D = 3 from a ball three frames above the floor, far from any
    /// racket reach. Every playout misses at its third frame; the miss distance depends only on
    /// the racket's path, so q(a0) is the mean over the 9 equally likely continuations.
    #[test]
    fn rollout_values_by_hand() {
        let (game, s) = crate::search::falling_ball(350.0, 162.0);
        let mut a = agent(3, Budget::Count(3 * 9000), Leaf::Zero);
        a.search(&game, &s);
        // Racket after 3 moves: 190 + 10·(d0 + d1 + d2); reward at t = 2 discounted by 0.95².
        for a0 in 0..3i32 {
            let mut mean = 0.0f64;
            for d1 in -1..=1i32 {
                for d2 in -1..=1i32 {
                    let c = 190.0 + 10.0 * ((a0 - 1) + d1 + d2) as f64;
                    mean += 0.95f64.powi(2) * -(350.0 - c) * 100.0 / 380.0 / 9.0;
                }
            }
            let got = a.q[a0 as usize] as f64;
            assert!((got - mean).abs() < 0.3, "a0 {a0}: {got} vs {mean}");
        }
    }

    /// On a windy game sampled playouts draw their winds, so their values differ from the
    /// expected-wind model's; on a game without wind the two are one model, bit for bit.
    #[test]
    fn sampled_wind_moves_playouts_only_on_windy_games() {
        let q = |cfg: EnvConfig, chance: Chance| {
            let game = Game::new(cfg).unwrap();
            // A ball that lands within the horizon, out of the racket's reach: every playout
            // ends in a miss whose reward is its distance, which the wind moves.
            let mut s = game.reset(3);
            s.balls[0] = pong_env::Ball {
                x: 330.0,
                y: 120.0,
                vx: 0.0,
                vy: 4.0,
            };
            s.rackets[0] = 100.0;
            s.wind = [0.0, 0.0];
            let mut a = agent(20, Budget::Count(300), Leaf::Zero);
            a.cfg.chance = chance;
            a.reset(&game, 7);
            a.search(&game, &s);
            a.q
        };
        assert_eq!(
            q(EnvConfig::small(), Chance::Sampled),
            q(EnvConfig::small(), Chance::Expected)
        );
        let windy = EnvConfig::preset("small-windy").unwrap();
        assert_ne!(
            q(windy.clone(), Chance::Sampled),
            q(windy, Chance::Expected)
        );
    }

    /// Pruned playouts: the ball lands in 2 frames at x = 240 with the racket at 190; only
    /// right-right reaches it (|240 − 210| = 30). With terminal successors pruned inside the
    /// playouts, every playout after "right" hits at its second frame (return 0.95 · 100),
    /// while after "stay" or "left" every second action misses, so none is pruned there.
    #[test]
    fn pruned_playouts_step_only_kept_actions() {
        let (game, s) = crate::search::falling_ball(240.0, 167.0);
        let mut a = pruning(2, 300, &game, true);
        assert_eq!(a.search(&game, &s), 2);
        assert_eq!(a.q[2], 95.0);
        assert!(a.q[0] < 0.0 && a.q[1] < 0.0);
        // Without pruning inside playouts, "right" is followed by a random second move.
        let mut b = pruning(2, 300, &game, false);
        b.search(&game, &s);
        assert!(b.q[2] < 50.0, "{}", b.q[2]);
    }

    /// One frame from a miss with pruning of terminal successors: only "right" is left, so it
    /// is played without a playout (the three root frames are all the search costs).
    #[test]
    fn pruning_removes_the_missing_root_actions() {
        let (game, s) = crate::search::falling_ball(225.0, 172.0);
        let mut a = pruning(3, 12, &game, true);
        assert_eq!(a.search(&game, &s), 2);
        assert_eq!(&a.n[..3], &[0, 0, 0]);
        assert_eq!(a.sim_frames(), 3);
        assert_eq!((a.q[0], a.q[1]), (f32::NEG_INFINITY, f32::NEG_INFINITY));
        // Two frames from the floor no successor is terminal yet: all three are searched.
        let (game, s) = crate::search::falling_ball(240.0, 167.0);
        let mut b = pruning(2, 12, &game, false);
        b.search(&game, &s);
        assert_eq!(&b.n[..3], &[4, 4, 4]);
    }

    /// Common random numbers: from a ball three frames above the floor far from the racket,
    /// every playout misses at its third frame by `350 − c`, `c = 190 + 10·(d0 + d1 + d2)`.
    /// With the same continuation (d1, d2) for every first move d0, each step of d0 moves every
    /// playout's miss by 10 px: q rises by exactly 10·100/380·0.95² from action to action.
    /// Without, the continuations differ and so do the gaps.
    #[test]
    fn common_random_numbers_compare_actions_on_the_same_futures() {
        let (game, s) = crate::search::falling_ball(350.0, 162.0);
        let step = 10.0 * 100.0 / 380.0 * 0.95f32 * 0.95;
        let gaps = |crn: bool| {
            let mut a = agent(3, Budget::Count(15), Leaf::Zero);
            a.cfg.crn = crn;
            a.search(&game, &s);
            assert_eq!(&a.n[..3], &[5, 5, 5]);
            (a.q[1] - a.q[0], a.q[2] - a.q[1])
        };
        let (g1, g2) = gaps(true);
        assert!(
            (g1 - step).abs() < 1e-3 && (g2 - step).abs() < 1e-3,
            "{g1} {g2}"
        );
        let (h1, h2) = gaps(false);
        assert!(
            (h1 - step).abs() > 1e-2 || (h2 - step).abs() > 1e-2,
            "{h1} {h2}"
        );
    }

    #[test]
    fn frame_budget_is_exact_and_reproducible() {
        let game = Game::new(EnvConfig::small()).unwrap();
        let s = game.reset(3);
        let mut a = agent(20, Budget::Frames(2000), Leaf::Zero);
        let first = a.search(&game, &s);
        let (q, n) = (a.q, a.n);
        let mut b = agent(20, Budget::Frames(2000), Leaf::Zero);
        assert_eq!(b.search(&game, &s), first);
        assert_eq!((b.q, b.n), (q, n));
        // Playouts until the budget is spent: 2000 frames of 20 → 100 playouts.
        assert_eq!(n[..3].iter().sum::<u32>(), 100);
    }
}
