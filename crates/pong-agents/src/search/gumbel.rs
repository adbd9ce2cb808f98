//! A Gumbel root with sequential halving (docs/algorithms.md §4), in the manner of DeepMind
//! mctx's `gumbel_muzero_policy`, over random playouts.
//!
//! One decision: draw `g(a) = gumbel_scale · Gumbel(0, 1)` for every root action and consider
//! the `k` actions with the largest `g(a) + logits(a)` (Gumbel-top-k: a sample without
//! replacement from the prior `softmax(logits)`). There is no policy network here, so the prior
//! is uniform (`logits = 0`) and the considered set is a uniform sample. Sequential halving then
//! splits the simulation budget `N` into rounds: in each, every surviving action gets
//! `max(1, ⌊N / (⌈log₂ k⌉ · m)⌋)` more simulations (`m` survivors), and after it the best
//! `max(2, ⌊m / 2⌋)` survive by `g + logits + σ(q̂)`. `q̂` are the completed Q values (an
//! unvisited action takes the mixed value of `V(root)` and the visited Q values), rescaled to
//! [0, 1] by their min and max, and `σ(q̂) = (50 + max_a n(a)) · 0.1 · q̂` — mctx's
//! `qtransform_completed_by_mix_value` with its defaults. The visit schedule is mctx's
//! `get_sequence_of_considered_visits`.
//!
//! One simulation of root action `a` is one playout of RR + DVN: `a`, then uniformly random
//! joint actions up to the horizon D, the leaf valued by the network (`gumbel-dvn`) or by 0
//! (`gumbel`); `Q(a)` is the mean return. A round's leaves are evaluated in batches.
//!
//! The move: by default (`final=q`) the best mean Q among the most visited actions, ties broken
//! by the halving score; `final=score` takes mctx's rule, the best `g + logits + σ(q̂)` among
//! them, which samples from an improved policy (what training wants) rather than acting on the
//! estimates (what play wants). With exact values, `final=q` plays the best of the actions it
//! simulated: with every action considered (the default `k`) and a budget of at least one
//! simulation each, the best action. Past the first round the Gumbel noise takes part in the
//! halving, as in mctx, so a nearly-best action can be dropped.
//!
//! Budgets: `N` is the simulation count of a count budget; for frame and time budgets, every
//! considered action gets its first simulation, `N` is then projected from what that first
//! sweep cost, and projected again after every round from the simulations so far (frames are
//! reproducible, time is not); simulations stop when the budget is spent. `V(root)` is one
//! network evaluation; under a frame budget a simulation stops where its next frame would cross
//! the budget (what the considered actions still without a simulation need kept aside), and is
//! valued there by the leaf.

use super::rollout::{allowance, random_playout, Chance, LEAF_BATCH};
use super::{Budget, Carry, Leaf, Meter, SimCost, DEFAULT_BUDGET, DEFAULT_GAMMA, DEFAULT_HORIZON};
use crate::policy::Greedy;
use pong_env::{Game, State, MAX_ACTIONS};
use rand::RngExt;
use rand_pcg::Pcg64Mcg;

/// How the Gumbel root picks its move once the budget is spent.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GumbelFinal {
    /// The best mean Q among the most visited actions.
    #[default]
    Q,
    /// mctx's rule: the best `g + logits + σ(q̂)` among the most visited actions.
    Score,
}

/// Settings of a Gumbel-root agent; the fields are named as the AGENT keys of
/// docs/algorithms.md §5.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GumbelConfig {
    /// Budget per decision: simulations (`60iters`), frames or time.
    pub budget: Budget,
    /// Root actions considered (`k`; capped by the number of joint actions).
    pub k: usize,
    /// Scale of the Gumbel noise (`gumbel_scale`; 0 makes the search deterministic).
    pub gumbel_scale: f32,
    /// Frames a simulation plays, the root action included (≥ 1).
    pub horizon: u32,
    /// Discount γ; `None`: the value network's own (general recipe), else [`DEFAULT_GAMMA`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gamma: Option<f32>,
    /// Busy work per simulated frame.
    pub cost: SimCost,
    /// How the move is picked.
    #[serde(rename = "final")]
    pub final_move: GumbelFinal,
    /// Frames one evaluation of the leaf network is charged (`netcost`); `None`: the network's
    /// own cost ([`crate::value::ValueNet::cost`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub netcost: Option<u64>,
    /// The prior over root actions (`prior`).
    pub prior: GumbelPrior,
    /// How simulations meet a windy game's chance (`chance`): sampled wind by default.
    #[serde(skip_serializing_if = "Chance::is_sampled")]
    pub chance: Chance,
}

/// The Gumbel root's prior over root actions (there is no policy network).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum GumbelPrior {
    /// Uniform: the considered actions are a uniform sample.
    #[default]
    Uniform,
    /// Greedy's one-step values `r + γ·V(s')` (a frame and an evaluation an action, charged),
    /// min-max rescaled to logits in [0, 5]: the scale σ gives completed Q values before any
    /// visit, so that simulations can overturn the prior as they accumulate.
    Greedy,
}

impl Default for GumbelConfig {
    fn default() -> Self {
        GumbelConfig::new(DEFAULT_BUDGET)
    }
}

impl GumbelConfig {
    /// Defaults with `budget`: every action considered, Gumbel scale 1, horizon 20, γ = 0.95, no
    /// simulated cost, the move by Q.
    pub fn new(budget: Budget) -> Self {
        GumbelConfig {
            budget,
            k: MAX_ACTIONS,
            gumbel_scale: 1.0,
            horizon: DEFAULT_HORIZON,
            gamma: None,
            cost: SimCost::default(),
            final_move: GumbelFinal::Q,
            netcost: None,
            prior: GumbelPrior::Uniform,
            chance: Chance::Sampled,
        }
    }
}

/// The greedy prior's largest logit: σ's scale before any visit, `50 · 0.1`.
const PRIOR_SCALE: f32 = MAXVISIT_INIT * VALUE_SCALE;

/// mctx's `qtransform_completed_by_mix_value` defaults.
const VALUE_SCALE: f32 = 0.1;
const MAXVISIT_INIT: f32 = 50.0;

/// The statistics of one decision at the root.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RootStats {
    /// Joint actions at this root.
    pub n_actions: usize,
    /// Gumbel noise (scaled), per action.
    pub g: [f32; MAX_ACTIONS],
    /// Mean return of the simulations of each action.
    pub q: [f32; MAX_ACTIONS],
    /// Simulations of each action.
    pub n: [u32; MAX_ACTIONS],
    /// `V(root)` (0 without a network).
    pub raw_value: f32,
    /// The prior's logits (all 0: uniform).
    pub logits: [f32; MAX_ACTIONS],
    /// `softmax(logits)`, when the prior is not uniform.
    prior: Option<[f32; MAX_ACTIONS]>,
}

impl RootStats {
    fn new(n_actions: usize, g: [f32; MAX_ACTIONS], raw_value: f32) -> Self {
        RootStats {
            n_actions,
            g,
            q: [0.0; MAX_ACTIONS],
            n: [0; MAX_ACTIONS],
            raw_value,
            logits: [0.0; MAX_ACTIONS],
            prior: None,
        }
    }

    /// The prior `softmax(logits)` instead of the uniform one.
    fn with_logits(mut self, logits: [f32; MAX_ACTIONS]) -> Self {
        let na = self.n_actions;
        let top = logits[..na]
            .iter()
            .copied()
            .fold(f32::NEG_INFINITY, f32::max);
        let mut pi = [0.0f32; MAX_ACTIONS];
        let mut sum = 0.0;
        for a in 0..na {
            pi[a] = (logits[a] - top).exp();
            sum += pi[a];
        }
        for p in &mut pi[..na] {
            *p /= sum;
        }
        self.logits = logits;
        self.prior = Some(pi);
        self
    }

    /// Adds a simulation's return to its action's mean.
    #[inline]
    pub fn record(&mut self, a: usize, ret: f32) {
        self.n[a] += 1;
        self.q[a] += (ret - self.q[a]) / self.n[a] as f32;
    }

    /// `σ(q̂)` for every action: completed by the mixed value, rescaled to [0, 1], scaled by
    /// `(50 + max n) · 0.1` (the mixed value weighs the visited Q values by the prior: equally
    /// under the uniform one).
    pub fn sigma(&self) -> [f32; MAX_ACTIONS] {
        let na = self.n_actions;
        let (mut sum_n, mut sum_q, mut visited, mut max_n) = (0u32, 0.0f32, 0u32, 0u32);
        for a in 0..na {
            if self.n[a] > 0 {
                sum_n += self.n[a];
                sum_q += self.q[a];
                visited += 1;
                max_n = max_n.max(self.n[a]);
            }
        }
        let weighted_q = match (&self.prior, visited > 0) {
            (_, false) => 0.0,
            (None, true) => sum_q / visited as f32,
            (Some(pi), true) => {
                let (mut wq, mut w) = (0.0f32, 0.0f32);
                for a in (0..na).filter(|&a| self.n[a] > 0) {
                    wq += pi[a] * self.q[a];
                    w += pi[a];
                }
                wq / w.max(1e-30)
            }
        };
        let mixed = (self.raw_value + sum_n as f32 * weighted_q) / (sum_n as f32 + 1.0);
        let mut c = [0.0f32; MAX_ACTIONS];
        for a in 0..na {
            c[a] = if self.n[a] > 0 { self.q[a] } else { mixed };
        }
        let lo = c[..na].iter().copied().fold(f32::INFINITY, f32::min);
        let hi = c[..na].iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let scale = (MAXVISIT_INIT + max_n as f32) * VALUE_SCALE / (hi - lo).max(1e-8);
        for v in &mut c[..na] {
            *v = (*v - lo) * scale;
        }
        c
    }

    /// Sorts `actions` by the halving score `g + logits + σ(q̂)`, best first; ties keep their
    /// order.
    fn rank(&self, actions: &mut [usize]) {
        let sigma = self.sigma();
        let score = |a: usize| self.g[a] + self.logits[a] + sigma[a];
        // Insertion sort: at most nine actions, stable, no allocation.
        for i in 1..actions.len() {
            let mut j = i;
            while j > 0 && score(actions[j]) > score(actions[j - 1]) {
                actions.swap(j, j - 1);
                j -= 1;
            }
        }
    }

    /// The move among the most visited of `considered` (ranked best first by the last
    /// halving, which breaks ties).
    fn choose(&self, considered: &[usize], rule: GumbelFinal) -> usize {
        let max_n = considered.iter().map(|&a| self.n[a]).max().unwrap_or(0);
        let sigma = self.sigma();
        let key = |a: usize| match rule {
            GumbelFinal::Q => self.q[a],
            GumbelFinal::Score => self.g[a] + self.logits[a] + sigma[a],
        };
        let mut best = considered[0];
        let mut best_key = f32::NEG_INFINITY;
        for &a in considered {
            if self.n[a] == max_n && key(a) > best_key {
                (best, best_key) = (a, key(a));
            }
        }
        best
    }
}

/// Simulations per survivor in a round of `m` survivors, for `k` considered actions and a
/// budget of `total` simulations (mctx's `num_extra_visits`).
pub fn visits_per_round(k: usize, m: usize, total: u64) -> u64 {
    let log2k = (k.max(2) as f64).log2().ceil() as u64;
    (total / (log2k * m as u64)).max(1)
}

/// What runs the simulations of one decision: the agent, or a hand-built root in tests.
pub(crate) trait Simulations {
    /// Whether the budget allows another simulation, `done` having run.
    fn more(&self, done: u64) -> bool;
    /// The total simulations to plan for: known from the start for a count budget, projected
    /// from the cost of the first `done` simulations otherwise (`None` before any ran).
    fn total(&self, done: u64) -> Option<u64>;
    /// Runs one simulation of root action `a`; its return reaches `stats` now or at `flush`.
    /// `owed`: how many considered actions after `a` still wait for their first simulation (a
    /// frame budget keeps their cost aside).
    fn simulate(&mut self, a: usize, owed: usize, stats: &mut RootStats);
    /// Records every simulation still pending.
    fn flush(&mut self, stats: &mut RootStats);
}

/// Sequential halving over the `k` root actions of `stats` with the largest `g`: runs the
/// rounds and returns the move; `on_round` sees each round's survivors, best first, before
/// they are simulated.
pub(crate) fn sequential_halving(
    stats: &mut RootStats,
    k: usize,
    rule: GumbelFinal,
    sims: &mut impl Simulations,
    mut on_round: impl FnMut(&[usize]),
) -> usize {
    let na = stats.n_actions;
    let mut order = [0usize; MAX_ACTIONS];
    for (a, o) in order[..na].iter_mut().enumerate() {
        *o = a;
    }
    // Gumbel-top-k: nothing is visited yet and the prior is uniform, so this ranks by g.
    stats.rank(&mut order[..na]);
    let k = k.clamp(1, na);
    if k == 1 {
        return order[0];
    }
    let (mut m, mut done) = (k, 0u64);
    let mut total = sims.total(0);
    'rounds: loop {
        on_round(&order[..m]);
        // Before the total is known, round one is planned one sweep at a time.
        let mut per = total.map_or(1, |t| visits_per_round(k, m, t));
        let mut sweep = 0;
        while sweep < per {
            for (i, &a) in order[..m].iter().enumerate() {
                // A frame or time budget's first sweep always runs (its total is not known
                // yet), as RR gives every root action its first playout.
                let allowed = total.is_none_or(|t| done < t && sims.more(done));
                if done > 0 && !allowed {
                    break 'rounds;
                }
                let owed = if total.is_none() { m - i - 1 } else { 0 };
                sims.simulate(a, owed, stats);
                done += 1;
            }
            sweep += 1;
            if total.is_none() {
                sims.flush(stats);
                let t = sims.total(done).unwrap_or(done).max(done);
                total = Some(t);
                per = visits_per_round(k, m, t);
            }
        }
        sims.flush(stats);
        // Re-plan from what the simulations have cost so far (a time budget's first sweep
        // also paid for warming up; a count budget's total never changes).
        if let Some(again) = sims.total(done) {
            total = Some(again.max(done));
        }
        if total.is_some_and(|t| done >= t) {
            break;
        }
        stats.rank(&mut order[..m]);
        m = (m / 2).max(2);
    }
    sims.flush(stats);
    stats.rank(&mut order[..m]);
    stats.choose(&order[..m], rule)
}

/// The `gumbel` / `gumbel-dvn` player.
#[derive(Clone, Debug)]
pub struct GumbelAgent {
    cfg: GumbelConfig,
    /// `cfg`'s discount, resolved.
    gamma: f32,
    leaf: Leaf,
    carry: Carry,
    /// The root statistics of the last decision.
    pub root: RootStats,
    /// The greedy prior's one-step values and their scratch.
    prior: Greedy,
}

/// One decision's simulations by the agent: playouts with batched leaves.
struct Playouts<'a> {
    cfg: &'a GumbelConfig,
    gamma: f32,
    leaf: &'a mut Leaf,
    rng: &'a mut Pcg64Mcg,
    game: &'a Game,
    root: &'a State,
    meter: Meter,
    /// The budget, in frames where it was a multiple of greedy's work.
    budget: Budget,
    leaves: [State; LEAF_BATCH],
    /// Root action, return and the leaf's weight `γ^t`.
    owners: [(usize, f32, f32); LEAF_BATCH],
    pending: usize,
    /// Simulations started, per root action.
    started: [u32; MAX_ACTIONS],
    /// What one leaf evaluation is charged, in frames.
    leaf_cost: u64,
}

impl Simulations for Playouts<'_> {
    fn more(&self, _done: u64) -> bool {
        self.meter.more() && self.meter.fits(1 + self.leaf_cost)
    }
    fn total(&self, done: u64) -> Option<u64> {
        match self.budget {
            Budget::Count(n) => Some(n),
            _ if done == 0 => None,
            Budget::Frames(f) | Budget::Greedy(f) => {
                let spent = self.meter.work.cost;
                let per = (spent as f64 / done as f64).max(1.0);
                Some(done + (f.saturating_sub(spent) as f64 / per) as u64)
            }
            Budget::Time(d) => {
                let used = self.meter.elapsed().as_secs_f64();
                let per = (used / done as f64).max(1e-9);
                let left = (d.as_secs_f64() - used).max(0.0);
                Some(done + (left / per).min(super::budget::MAX_COUNT as f64) as u64)
            }
        }
    }
    fn simulate(&mut self, a: usize, owed: usize, stats: &mut RootStats) {
        let leaf = self.leaf_cost;
        let first = self.started[a] == 0;
        self.started[a] += 1;
        let allowed = allowance(&self.meter, first, owed as u64 * (1 + leaf), leaf);
        let horizon = self.cfg.horizon.min(allowed.min(u32::MAX as u64) as u32);
        let p = random_playout(
            self.game,
            self.root,
            a,
            horizon,
            self.gamma,
            &self.cfg.cost,
            self.cfg.chance,
            self.rng,
            &mut self.meter,
        );
        self.meter.count += 1;
        if !(p.alive && self.leaf.evaluates()) {
            stats.record(a, p.ret);
            return;
        }
        self.meter.evals(1, leaf);
        self.leaves[self.pending] = p.last;
        self.owners[self.pending] = (a, p.ret, self.gamma.powi(p.frames as i32));
        self.pending += 1;
        if self.pending == LEAF_BATCH {
            self.flush(stats);
        }
    }
    fn flush(&mut self, stats: &mut RootStats) {
        let m = self.pending;
        if m == 0 {
            return;
        }
        let mut values = [0.0f32; LEAF_BATCH];
        self.leaf
            .values(self.game, &self.leaves[..m], &mut values[..m]);
        for (&(a, ret, weight), v) in self.owners[..m].iter().zip(&values[..m]) {
            stats.record(a, ret + weight * v);
        }
        self.pending = 0;
    }
}

impl GumbelAgent {
    /// `gumbel` with `Leaf::Zero`, `gumbel-dvn` with `Leaf::Dvn`.
    pub fn new(cfg: GumbelConfig, leaf: Leaf) -> Self {
        let gamma = cfg.gamma.unwrap_or(DEFAULT_GAMMA);
        GumbelAgent {
            gamma,
            cfg,
            leaf,
            carry: Carry::default(),
            root: RootStats::new(0, [0.0; MAX_ACTIONS], 0.0),
            prior: Greedy::new(gamma, crate::policy::Ties::First),
        }
    }

    /// Its generator and simulated frames.
    pub fn carry(&self) -> Carry {
        self.carry.clone()
    }

    /// Goes on from `c` (as saved by [`GumbelAgent::carry`]).
    pub fn set_carry(&mut self, c: Carry) {
        self.carry = c;
    }

    /// What one leaf evaluation is charged, in frames (`netcost`, else the leaf's own cost).
    fn leaf_cost(&self) -> u64 {
        match self.cfg.netcost {
            Some(k) if self.leaf.evaluates() => k,
            _ => self.leaf.cost(),
        }
    }

    /// The least budget a decision can be given in `game`: `V(root)`, the greedy prior's
    /// one-step values, and every considered action's one-step value (a frame and a leaf each).
    pub fn cheapest(&self, game: &Game) -> u64 {
        let k = self.cfg.k.clamp(1, game.n_actions()) as u64;
        let leaf = self.leaf_cost();
        let prior = match self.cfg.prior {
            GumbelPrior::Greedy => game.n_actions() as u64 * (1 + leaf),
            GumbelPrior::Uniform => 0,
        };
        leaf + prior + k * (1 + leaf)
    }

    /// The greedy prior's logits: every root action's `r + γ·V(s')` (`r` where it ends the
    /// episode), min-max rescaled to [0, [`PRIOR_SCALE`]]; charged to `meter`.
    fn greedy_logits(
        &mut self,
        game: &Game,
        root: &State,
        meter: &mut Meter,
    ) -> [f32; MAX_ACTIONS] {
        let n = game.n_actions();
        let (leaf, cost) = (&mut self.leaf, self.cfg.cost);
        let mut q = [0.0f32; MAX_ACTIONS];
        let value = |succ: &[State], out: &mut [f32]| {
            if leaf.evaluates() {
                leaf.values(game, succ, out);
            }
        };
        self.prior.one_step(game, root, value, &mut q[..n]);
        (0..n).for_each(|_| cost.pay());
        meter.frames(n as u64);
        if self.leaf.evaluates() {
            meter.evals(n as u64, self.leaf_cost());
        }
        let lo = q[..n].iter().copied().fold(f32::INFINITY, f32::min);
        let hi = q[..n].iter().copied().fold(f32::NEG_INFINITY, f32::max);
        let scale = PRIOR_SCALE / (hi - lo).max(1e-8);
        for v in &mut q[..n] {
            *v = (*v - lo) * scale;
        }
        q
    }

    /// Searches from `root` and returns the move.
    pub fn search(&mut self, game: &Game, root: &State) -> usize {
        let na = game.n_actions();
        let mut g = [0.0f32; MAX_ACTIONS];
        for v in &mut g[..na] {
            // Gumbel(0, 1) = −ln(−ln U), U uniform in (0, 1).
            let u: f64 = self.carry.rng.random::<f64>().clamp(1e-300, 1.0 - 1e-16);
            *v = self.cfg.gumbel_scale * (-(-u.ln()).ln()) as f32;
        }
        let leaf_cost = self.leaf_cost();
        let budget = self.cfg.budget.in_frames(na, leaf_cost);
        let mut meter = Meter::start(budget);
        let raw = if self.leaf.evaluates() {
            meter.evals(1, leaf_cost);
            self.leaf.value(game, root)
        } else {
            0.0
        };
        let mut stats = RootStats::new(na, g, raw);
        if self.cfg.prior == GumbelPrior::Greedy {
            let logits = self.greedy_logits(game, root, &mut meter);
            stats = stats.with_logits(logits);
        }
        let mut sims = Playouts {
            cfg: &self.cfg,
            gamma: self.gamma,
            leaf: &mut self.leaf,
            rng: &mut self.carry.rng,
            game,
            root,
            meter,
            budget,
            leaves: [State::default(); LEAF_BATCH],
            owners: [(0, 0.0, 0.0); LEAF_BATCH],
            pending: 0,
            started: [0; MAX_ACTIONS],
            leaf_cost,
        };
        let a = sequential_halving(
            &mut stats,
            self.cfg.k,
            self.cfg.final_move,
            &mut sims,
            |_| {},
        );
        self.carry.work += sims.meter.work;
        self.root = stats;
        a
    }
}

super::search_agent!(GumbelAgent);

#[cfg(test)]
mod tests {
    use super::*;
    use crate::policy::Agent;
    use pong_env::EnvConfig;

    /// A hand-built root: every simulation of action `a` returns `q[a]` (an exact value
    /// function); the budget is `n` simulations.
    struct Fixed {
        q: Vec<f32>,
        n: u64,
        done: u64,
    }

    impl Simulations for Fixed {
        fn more(&self, done: u64) -> bool {
            done < self.n
        }
        fn total(&self, _done: u64) -> Option<u64> {
            Some(self.n)
        }
        fn simulate(&mut self, a: usize, _owed: usize, stats: &mut RootStats) {
            self.done += 1;
            stats.record(a, self.q[a]);
        }
        fn flush(&mut self, _stats: &mut RootStats) {}
    }

    fn root(g: &[f32], raw: f32) -> RootStats {
        let mut gs = [0.0; MAX_ACTIONS];
        gs[..g.len()].copy_from_slice(g);
        RootStats::new(g.len(), gs, raw)
    }

    /// The golden test, worked by hand. Returns q = [10, 30, 0, 20], noise g = [0.3, −0.2,
    /// 1.1, 0], k = 3, 12 simulations (⌈log₂ 3⌉ = 2). Gumbel-top-3 considers [2, 0, 3] (by g;
    /// action 1, the best, is not considered). Round one: ⌊12 / (2·3)⌋ = 2 simulations each.
    /// Then the unvisited action 1 takes the mixed value (0 + 6·10) / 7; completed q rescaled
    /// by min 0 and max 20 and scaled by 50 + 2 = 52 × 0.1: σ = [2.6, 2.23, 0, 5.2]; scores
    /// g + σ: action 3 5.2, action 0 2.9, action 2 1.1, so [3, 0] survive and get ⌊12 / (2·2)⌋ = 3
    /// more each. The move: the better Q of the two most visited, action 3.
    #[test]
    fn golden_halving_on_a_hand_built_root() {
        let mut stats = root(&[0.3, -0.2, 1.1, 0.0], 0.0);
        let mut sims = Fixed {
            q: vec![10.0, 30.0, 0.0, 20.0],
            n: 12,
            done: 0,
        };
        let mut rounds = Vec::new();
        let a = sequential_halving(&mut stats, 3, GumbelFinal::Q, &mut sims, |s| {
            rounds.push(s.to_vec())
        });
        assert_eq!(rounds, vec![vec![2, 0, 3], vec![3, 0]]);
        assert_eq!(&stats.n[..4], &[5, 0, 2, 5]);
        assert_eq!(a, 3);
        assert_eq!(sims.done, 12);
        let sigma = {
            let mut s = root(&[0.3, -0.2, 1.1, 0.0], 0.0);
            for (a, q) in [(0, 10.0), (2, 0.0), (3, 20.0)] {
                s.record(a, q);
                s.record(a, q);
            }
            s.sigma()
        };
        let want = [2.6, 60.0 / 7.0 / 20.0 * 5.2, 0.0, 5.2];
        for (got, want) in sigma.iter().zip(want) {
            assert!((got - want).abs() < 1e-5, "{sigma:?}");
        }
        // mctx's own final rule agrees here: g + σ is largest for action 3 too.
        let mut stats = root(&[0.3, -0.2, 1.1, 0.0], 0.0);
        let mut sims = Fixed {
            q: vec![10.0, 30.0, 0.0, 20.0],
            n: 12,
            done: 0,
        };
        assert_eq!(
            sequential_halving(&mut stats, 3, GumbelFinal::Score, &mut sims, |_| {}),
            3
        );
    }

    /// With a fixed ranking (no noise, Q falling with the action index), the visits each rank
    /// gets equal those of mctx's `get_sequence_of_considered_visits` (the numbers printed by
    /// that Python function, each simulation given to the best-ranked action with the
    /// considered visit count).
    #[test]
    fn visit_counts_match_mctx() {
        let cases: [(usize, u64, &[u32]); 7] = [
            (9, 9, &[1, 1, 1, 1, 1, 1, 1, 1, 1]),
            (9, 40, &[15, 14, 3, 3, 1, 1, 1, 1, 1]),
            (9, 100, &[37, 37, 8, 8, 2, 2, 2, 2, 2]),
            (3, 10, &[5, 4, 1]),
            (4, 16, &[6, 6, 2, 2]),
            (8, 50, &[15, 15, 6, 6, 2, 2, 2, 2]),
            (2, 7, &[4, 3]),
        ];
        for (k, n, want) in cases {
            let mut stats = root(&vec![0.0; k], 0.0);
            let mut sims = Fixed {
                q: (0..k).map(|a| 100.0 - a as f32).collect(),
                n,
                done: 0,
            };
            let a = sequential_halving(&mut stats, k, GumbelFinal::Q, &mut sims, |_| {});
            assert_eq!(&stats.n[..k], want, "k {k}, {n} simulations");
            assert_eq!(a, 0);
        }
    }

    fn agent(budget: Budget, k: usize, scale: f32, seed: u64) -> GumbelAgent {
        let mut cfg = GumbelConfig::new(budget);
        (cfg.k, cfg.gumbel_scale, cfg.horizon) = (k, scale, 1);
        let mut a = GumbelAgent::new(cfg, Leaf::Zero);
        a.reset(&Game::new(EnvConfig::small()).unwrap(), seed);
        a
    }

    /// One frame from a miss (the RR test's state) with D = 1: every simulation's return is
    /// exact, q = [−45·100/380, −35·100/380, 100]. Once the budget covers every root action,
    /// the move is the best one whatever the noise; below that it is the best of the actions
    /// simulated, which the Gumbel noise picks uniformly.
    #[test]
    fn exact_values_give_the_best_considered_action() {
        let (game, s) = crate::search::falling_ball(225.0, 172.0);
        let exact = [-45.0 * 100.0 / 380.0, -35.0 * 100.0 / 380.0, 100.0f32];
        let mut considered = [0u32; 3];
        for seed in 0..300 {
            for k in 1..=3 {
                let mut a = agent(Budget::Count(3), k, 1.0, seed);
                let m = a.search(&game, &s);
                if k == 3 {
                    assert_eq!(m, 2, "seed {seed}");
                }
                let mut b = agent(Budget::Count(k as u64), 3, 1.0, seed);
                let m = b.search(&game, &s);
                let visited: Vec<usize> = (0..3).filter(|&a| b.root.n[a] > 0).collect();
                assert_eq!(visited.len(), k);
                let best = *visited
                    .iter()
                    .max_by(|&&x, &&y| exact[x].total_cmp(&exact[y]))
                    .unwrap();
                assert_eq!(m, best, "seed {seed}, budget {k}");
                for &v in &visited {
                    assert!((b.root.q[v] - exact[v]).abs() < 1e-4);
                    if k == 1 {
                        considered[v] += 1;
                    }
                }
            }
            // Past one sweep, without noise, halving keeps the best.
            let mut c = agent(Budget::Count(40), 3, 0.0, seed);
            assert_eq!(c.search(&game, &s), 2);
        }
        // A budget of one simulation visits a uniformly drawn action.
        assert!(considered.iter().all(|&c| c > 70), "{considered:?}");
    }

    #[test]
    fn frame_budgets_are_reproducible_and_spent() {
        let game = Game::new(EnvConfig::small()).unwrap();
        let s = game.reset(3);
        let run = || {
            let mut cfg = GumbelConfig::new(Budget::Frames(2000));
            cfg.horizon = 20;
            let mut a = GumbelAgent::new(cfg, Leaf::Trivial);
            a.reset(&game, 5);
            (a.search(&game, &s), a.root, a.work())
        };
        let (m, root, work) = run();
        assert_eq!(run(), (m, root, work));
        // 2 000 frames of work, a simulation 20 frames and its leaf (one frame for the
        // stand-in), V(root) one more: 95 simulations, the first sweep planning the rest.
        assert_eq!(root.n[..3].iter().sum::<u32>(), 95);
        assert_eq!(work.cost, 1996);
        assert_eq!((work.frames, work.net_evals), (1900, 96));
    }
}
