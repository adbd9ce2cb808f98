//! Monte Carlo tree search, thesis algorithm 9 (docs/algorithms.md §4). As in DeepMind's mctx,
//! nodes are indexed by id, with [`ROOT`] and [`UNEXPANDED`] as named constants; unlike mctx's
//! struct of fixed-size arrays, the [`Tree`] is two growable arrays — node records (the
//! statistics selection and backup read together) and, apart, the game states — that keep
//! their capacity from one decision to the next.
//!
//! One iteration: from the root, follow `argmax_a Q + c·√(ln N / n)` (unvisited children
//! first) down to a node that is a leaf (a miss, a collision or a hit: hits and misses are
//! leaves, as in the thesis) or not yet expanded; expand it — all joint actions at once, each
//! child's value `r + γ·V(s)` (`r` for a terminal child) computed in one batched call of the
//! leaf value — and back its value up: a node's return is `r(edge into it) + γ·(return below)`.
//! The move is the root child with the most visits beyond its first (among as many, the best Q;
//! an unvisited child's Q is its own estimate), or (`final=q`) the best Q. Every iteration is paid for
//! before it starts (an expansion's frames and leaf values), so a frame budget is never
//! crossed; the root's own expansion (every action's one-step value) is always made.
//!
//! Beyond the thesis: `reuse=true` keeps the chosen child's subtree for the next decision, and
//! `norm=true` min-max normalises Q to [0, 1] inside UCB (over the values backed up so far), so
//! that `c` need not match the reward scale (±100). Nothing allocates per iteration once the
//! arrays have grown to the budget.

use super::rollout::{random_playout, Chance};
use super::{Budget, Carry, Leaf, Meter, Pruner, SimCost, DEFAULT_BUDGET, DEFAULT_GAMMA};
use crate::policy::{argmax, Ties};
use pong_env::{Game, State, MAX_ACTIONS};
use rand::RngExt;

/// The root's node id.
pub const ROOT: u32 = 0;
/// `first_child` of a node whose children do not exist yet.
pub const UNEXPANDED: u32 = u32::MAX;

/// How the final move is chosen.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FinalMove {
    /// Most visited root child.
    #[default]
    Visits,
    /// Root child with the best mean value.
    Q,
}

/// The interior selection rule: which child a descent follows.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Selection {
    /// UCB1, `Q + c·√(ln N / n)`, unvisited children first (the thesis).
    #[default]
    Ucb1,
    /// PUCT with a uniform prior over the `A` joint actions, `Q + c·(1/A)·√N / (1 + n)`; an
    /// unvisited child's `Q` is its own value estimate `r + γ·V(s)` (AlphaZero's shape, no
    /// policy network).
    Puct,
    /// Breadth first (ours, not Monte Carlo): the least visited child (the first of equals), so
    /// the tree grows level by level; the move is the root child with the best Bellman value
    /// to the depth at which every root child's subtree is complete, so that every root action
    /// is judged by values from the same depth (a learned value may not be consistent across
    /// depths, and then comparing a deep branch with a shallow one favours the deep one).
    Breadth,
}

/// How a node's value is made from the returns backed up through it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Backup {
    /// Their mean (the thesis).
    #[default]
    Mean,
    /// The best of them: optimistic, as a deterministic game allows.
    Max,
    /// Bellman's: an expanded node's value is the reward into it plus γ times the best value
    /// among its children (an unvisited child's own estimate `r + γ·V(s)`), recomputed on every
    /// backup through it; a node not yet expanded keeps its estimate. Best-first planning, as
    /// a deterministic game allows, with no averaging over the moves a search tried.
    Bellman,
}

/// Settings of an MCTS agent; the fields are named as the AGENT keys of docs/algorithms.md §5.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MctsConfig {
    /// Budget per decision (iterations, frames or time).
    pub budget: Budget,
    /// UCB exploration constant c (thesis: √2; 100 on exploration moves).
    pub c: f32,
    /// Discount γ of backed-up returns; `None`: the value network's own (general recipe),
    /// else [`DEFAULT_GAMMA`].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gamma: Option<f32>,
    /// Keep the chosen child's subtree for the next decision.
    pub reuse: bool,
    /// Min-max normalise Q to [0, 1] inside UCB.
    pub norm: bool,
    /// How the move is chosen.
    #[serde(rename = "final")]
    pub final_move: FinalMove,
    /// Busy work per simulated frame.
    pub cost: SimCost,
    /// Tie breaking (UCB and the final move).
    pub ties: Ties,
    /// The interior selection rule.
    pub select: Selection,
    /// How returns are backed up into a node's value.
    pub backup: Backup,
    /// Frames each edge of the tree holds its joint action (≥ 1): a net trained on actions held
    /// for k frames (the general recipe's `target_frames`) values states consistently only at
    /// that step.
    pub hold: u32,
    /// Frames one evaluation of the leaf network is charged (`netcost`); `None`: the network's
    /// own cost ([`crate::value::ValueNet::cost`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub netcost: Option<u64>,
    /// How plain MCTS's playouts meet a windy game's chance; the tree's edges always step the
    /// expected wind (a determinised tree). Expected by default: with sampled playouts every
    /// new node's one playout carries the wind's variance too, and on validation episodes of
    /// the windy presets MCTS played worse with them (docs/algorithms.md §4).
    #[serde(skip_serializing_if = "Chance::is_expected")]
    pub chance: Chance,
}

impl Default for MctsConfig {
    fn default() -> Self {
        MctsConfig::new(DEFAULT_BUDGET)
    }
}

impl MctsConfig {
    /// docs/algorithms.md §4's defaults with `budget`: c = √2, γ = 0.95, no reuse, no normalisation, the
    /// final move by visits, no simulated cost, random ties.
    pub fn new(budget: Budget) -> Self {
        MctsConfig {
            budget,
            c: std::f32::consts::SQRT_2,
            gamma: None,
            reuse: false,
            norm: false,
            final_move: FinalMove::Visits,
            cost: SimCost::default(),
            ties: Ties::Random,
            select: Selection::Ucb1,
            backup: Backup::Mean,
            hold: 1,
            netcost: None,
            chance: Chance::Expected,
        }
    }
}

/// One node's statistics, kept together: selection reads a node's children (consecutive ids,
/// so consecutive records) and backup walks parents, each touching every field of a node.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Node {
    /// Parent node id (`ROOT`'s is `ROOT`).
    pub parent: u32,
    /// Id of the first child; the children of a node are `n_actions` consecutive ids, in action
    /// order. `UNEXPANDED` until expanded.
    pub first_child: u32,
    /// Visit count N.
    pub visits: u32,
    /// Sum of backed-up returns; with `backup=max`, the best of them (one field either way,
    /// so that a node stays small in a tree of millions).
    pub value_sum: f32,
    /// Reward of the edge into the node.
    pub reward: f32,
    /// The node's own value estimate `r + γ·V(s)` (`r` if terminal), set at creation.
    pub value: f32,
    /// Miss, collision or hit: never expanded.
    pub leaf: bool,
    /// Removed by fail-state pruning: never selected.
    pub pruned: bool,
}

/// The search tree: node records and, apart (176 bytes each, read only at expansion), the
/// game states, both indexed by node id.
#[derive(Clone, Debug, Default)]
pub struct Tree {
    /// Game state at each node.
    pub state: Vec<State>,
    /// Statistics of each node.
    pub node: Vec<Node>,
}

impl Tree {
    /// Number of nodes.
    pub fn len(&self) -> usize {
        self.node.len()
    }
    /// Whether the tree is empty.
    pub fn is_empty(&self) -> bool {
        self.node.is_empty()
    }

    fn clear(&mut self) {
        self.state.clear();
        self.node.clear();
    }

    fn push(&mut self, s: State, parent: u32, reward: f32, value: f32, leaf: bool) -> u32 {
        let id = self.node.len() as u32;
        self.state.push(s);
        self.node.push(Node {
            parent,
            first_child: UNEXPANDED,
            visits: 0,
            value_sum: 0.0,
            reward,
            value,
            leaf,
            pruned: false,
        });
        id
    }

    /// Mean backed-up return of a node (0 if unvisited).
    pub fn q(&self, node: u32) -> f32 {
        let n = &self.node[node as usize];
        if n.visits == 0 {
            0.0
        } else {
            n.value_sum / n.visits as f32
        }
    }
}

/// The MCTS / MCTS + DVN player.
#[derive(Clone, Debug)]
pub struct MctsAgent {
    cfg: MctsConfig,
    /// `cfg`'s discount, resolved.
    gamma: f32,
    leaf: Leaf,
    carry: Carry,
    /// The tree of the current decision.
    pub tree: Tree,
    spare: Tree,
    /// Root child chosen at the last decision (for reuse).
    chosen: Option<u32>,
    /// Iterations of the last decision.
    pub iterations: u64,
    q_min: f32,
    q_max: f32,
    /// Scratch queue of [`MctsAgent::reroot`].
    queue: Vec<(u32, u32)>,
    /// Fail-state pruning at expansion (`prune=true`), of the root only (`prune=root`).
    pruner: Option<Pruner>,
    prune_everywhere: bool,
    /// Without a leaf value: the frames of the random playout that values a new node (its
    /// discounted return), or `None` for the zero value.
    playout: Option<u32>,
}

impl MctsAgent {
    /// MCTS with `leaf` as the value of expanded nodes (`Leaf::Zero`: reward only).
    pub fn new(cfg: MctsConfig, leaf: Leaf) -> Self {
        MctsAgent {
            gamma: cfg.gamma.unwrap_or(DEFAULT_GAMMA),
            cfg,
            leaf,
            carry: Carry::default(),
            tree: Tree::default(),
            spare: Tree::default(),
            chosen: None,
            iterations: 0,
            q_min: f32::INFINITY,
            q_max: f32::NEG_INFINITY,
            queue: Vec::new(),
            pruner: None,
            prune_everywhere: false,
            playout: None,
        }
    }

    /// Values a new node by a random playout of `horizon` frames from it (its discounted
    /// return) where the leaf is [`Leaf::Zero`]: classic MCTS's leaf evaluation, its frames
    /// charged to the budget.
    pub fn with_playout_leaf(mut self, horizon: u32) -> Self {
        self.playout = Some(horizon);
        self
    }

    /// What one leaf evaluation is charged, in frames (`netcost`, else the leaf's own cost).
    fn leaf_cost(&self) -> u64 {
        match self.cfg.netcost {
            Some(k) if self.leaf.evaluates() => k,
            _ => self.leaf.cost(),
        }
    }

    /// The playout horizon valuing new nodes, if a playout does.
    fn playout_horizon(&self) -> Option<u32> {
        self.playout.filter(|_| !self.leaf.evaluates())
    }

    /// Its settings, to change between decisions (the thesis's training switches `c` and the
    /// final move on exploration moves).
    pub fn config_mut(&mut self) -> &mut MctsConfig {
        &mut self.cfg
    }

    /// Prunes children with a fail-state network at every expansion (`everywhere`,
    /// `prune=true`) or at the root's only (`prune=root`).
    pub fn with_pruner(mut self, pruner: Pruner, everywhere: bool) -> Self {
        self.pruner = Some(pruner);
        self.prune_everywhere = everywhere;
        self
    }

    /// Its generator and simulated frames.
    pub fn carry(&self) -> Carry {
        self.carry.clone()
    }

    /// Goes on from `c` (as saved by [`MctsAgent::carry`]) with an empty tree: the next
    /// decision searches afresh.
    pub fn set_carry(&mut self, c: Carry) {
        self.carry = c;
        self.chosen = None;
        self.tree.clear();
    }

    /// The leaf value (to refresh a DVN leaf while it trains).
    pub fn leaf_mut(&mut self) -> &mut Leaf {
        &mut self.leaf
    }

    /// Creates the children of `node` (all joint actions) with their values. The children's
    /// states are stepped in place in the tree and their values computed in one batched call
    /// on that contiguous slice: no scratch, no copy beyond the parent state's.
    fn expand(&mut self, game: &Game, node: u32, meter: &mut Meter) {
        // Scratch sized for the common case (see `select`).
        if game.n_actions() <= 9 {
            self.expand_with(game, node, meter, &mut [false; 9], &mut [0.0; 9]);
        } else {
            self.expand_with(
                game,
                node,
                meter,
                &mut [false; MAX_ACTIONS],
                &mut [0.0; MAX_ACTIONS],
            );
        }
    }

    #[inline]
    fn expand_with(
        &mut self,
        game: &Game,
        node: u32,
        meter: &mut Meter,
        term: &mut [bool],
        values: &mut [f32],
    ) {
        let n = game.n_actions();
        let parent = self.tree.state[node as usize];
        let first = self.tree.len() as u32;
        let hold = self.cfg.hold.max(1);
        // Per child: the discount of its state's value (γ to the frames its edge played).
        let mut reach = [0.0f32; MAX_ACTIONS];
        for a in 0..n {
            let id = self.tree.push(parent, node, 0.0, 0.0, false) as usize;
            let (mut ret, mut disc) = (0.0f32, 1.0f32);
            let (mut terminated, mut hit) = (false, false);
            for _ in 0..hold {
                let st = game.step(&mut self.tree.state[id], a);
                self.cfg.cost.pay();
                meter.frames(1);
                ret += disc * st.reward as f32;
                disc *= self.gamma;
                terminated = st.terminated;
                hit = self.tree.state[id].hits > parent.hits;
                if terminated || hit {
                    break;
                }
            }
            let rec = &mut self.tree.node[id];
            rec.reward = ret;
            rec.leaf = terminated || hit;
            term[a] = terminated;
            reach[a] = disc;
        }
        let f = first as usize;
        if self.leaf.evaluates() {
            meter.evals(n as u64, self.leaf_cost());
        }
        self.leaf
            .values(game, &self.tree.state[f..f + n], &mut values[..n]);
        if let Some(horizon) = self.playout_horizon() {
            for a in (0..n).filter(|&a| !term[a]) {
                let first = self.carry.rng.random_range(0..n);
                let s = self.tree.state[f + a];
                let (g, cost, chance) = (self.gamma, &self.cfg.cost, self.cfg.chance);
                let rng = &mut self.carry.rng;
                values[a] =
                    random_playout(game, &s, first, horizon, g, cost, chance, rng, meter).ret;
            }
        }
        for a in 0..n {
            let rec = &mut self.tree.node[f + a];
            rec.value = if term[a] {
                rec.reward
            } else {
                rec.reward + reach[a] * values[a]
            };
        }
        if let Some(p) = self
            .pruner
            .as_mut()
            .filter(|_| self.prune_everywhere || node == ROOT)
        {
            let mut keep = [true; MAX_ACTIONS];
            let states = &self.tree.state[f..f + n];
            p.keep(game, states, &term[..n], &mut keep[..n], meter);
            for a in 0..n {
                self.tree.node[f + a].pruned = !keep[a];
            }
        }
        self.tree.node[node as usize].first_child = first;
    }

    /// The value of a visited node under `backup`.
    #[inline]
    fn node_q(&self, rec: &Node) -> f32 {
        match self.cfg.backup {
            Backup::Mean => rec.value_sum / rec.visits as f32,
            Backup::Max | Backup::Bellman => rec.value_sum,
        }
    }

    /// The child of an expanded node that the selection rule picks.
    fn select(&mut self, game: &Game, node: u32) -> u32 {
        let n = game.n_actions();
        // Scores on the stack, sized for the common case: clearing an 81-wide array on every
        // level of every descent costs more than the scoring of 3 children.
        if n <= 9 {
            let mut scores = [0.0f32; 9];
            self.select_into(node, &mut scores[..n])
        } else {
            let mut scores = [0.0f32; MAX_ACTIONS];
            self.select_into(node, &mut scores[..n])
        }
    }

    #[inline]
    fn select_into(&mut self, node: u32, scores: &mut [f32]) -> u32 {
        let n = scores.len();
        let rec = &self.tree.node[node as usize];
        let first = rec.first_child;
        let span = self.q_max - self.q_min;
        let norm = |q: f32| match (self.cfg.norm, span > 0.0) {
            (false, _) => q,
            (true, true) => (q - self.q_min) / span,
            (true, false) => 0.5,
        };
        let children = &self.tree.node[first as usize..first as usize + n];
        match self.cfg.select {
            Selection::Ucb1 => {
                let ln_n = (rec.visits.max(1) as f32).ln();
                for (score, child) in scores.iter_mut().zip(children) {
                    let visits = child.visits;
                    *score = if child.pruned {
                        f32::NEG_INFINITY
                    } else if visits == 0 {
                        f32::INFINITY
                    } else {
                        norm(self.node_q(child)) + self.cfg.c * (ln_n / visits as f32).sqrt()
                    };
                }
            }
            Selection::Breadth => {
                for (score, child) in scores.iter_mut().zip(children) {
                    *score = if child.pruned || child.leaf {
                        f32::NEG_INFINITY
                    } else {
                        -(child.visits as f32)
                    };
                }
                if scores.iter().all(|&x| x == f32::NEG_INFINITY) {
                    // Only leaves below: revisit the first one that is not pruned.
                    for (score, child) in scores.iter_mut().zip(children) {
                        *score = if child.pruned { f32::NEG_INFINITY } else { 0.0 };
                    }
                }
                return first + argmax(scores, Ties::First, &mut self.carry.rng) as u32;
            }
            Selection::Puct => {
                let scale = self.cfg.c * (rec.visits as f32).sqrt() / n as f32;
                for (score, child) in scores.iter_mut().zip(children) {
                    let q = if child.visits == 0 {
                        child.value
                    } else {
                        self.node_q(child)
                    };
                    *score = if child.pruned {
                        f32::NEG_INFINITY
                    } else {
                        norm(q) + scale / (1 + child.visits) as f32
                    };
                }
            }
        }
        first + argmax(scores, self.cfg.ties, &mut self.carry.rng) as u32
    }

    /// The Bellman value of `node` (see [`Backup::Bellman`]), its `n` children valued by
    /// their own Bellman values or, unvisited, their estimates.
    fn bellman(&self, node: u32, n: usize) -> f32 {
        let rec = &self.tree.node[node as usize];
        if rec.leaf || rec.first_child == UNEXPANDED {
            return rec.value;
        }
        let first = rec.first_child as usize;
        let best = self.tree.node[first..first + n]
            .iter()
            .filter(|c| !c.pruned)
            .map(|c| if c.visits == 0 { c.value } else { c.value_sum })
            .fold(f32::NEG_INFINITY, f32::max);
        if best == f32::NEG_INFINITY {
            return rec.value;
        }
        rec.reward + self.edge_gamma() * best
    }

    /// The discount of an expanded node's edge: γ to the frames it holds its action.
    fn edge_gamma(&self) -> f32 {
        self.gamma.powi(self.cfg.hold.max(1) as i32)
    }

    /// Backs the value of `node` up to the root (`n` joint actions).
    fn backup(&mut self, mut node: u32, n: usize) {
        let backup = self.cfg.backup;
        let edge_gamma = self.edge_gamma();
        let mut g = self.tree.node[node as usize].value;
        loop {
            let bellman = match backup {
                Backup::Bellman => self.bellman(node, n),
                _ => 0.0,
            };
            let rec = &mut self.tree.node[node as usize];
            rec.visits += 1;
            rec.value_sum = match backup {
                Backup::Mean => rec.value_sum + g,
                Backup::Max if rec.visits == 1 => g,
                Backup::Max => rec.value_sum.max(g),
                Backup::Bellman => bellman,
            };
            if self.cfg.norm && node != ROOT {
                let rec = &self.tree.node[node as usize];
                let q = self.node_q(rec);
                self.q_min = self.q_min.min(q);
                self.q_max = self.q_max.max(q);
            }
            if node == ROOT {
                return;
            }
            node = self.tree.node[node as usize].parent;
            g = self.tree.node[node as usize].reward + edge_gamma * g;
        }
    }

    /// Copies the subtree of `child` into a fresh tree rooted at it.
    fn reroot(&mut self, child: u32, n_actions: usize) {
        self.spare.clear();
        let mut queue = std::mem::take(&mut self.queue);
        queue.clear();
        queue.push((child, ROOT));
        let mut head = 0;
        while head < queue.len() {
            let (old, new_parent) = queue[head];
            head += 1;
            let o = old as usize;
            let id = self.spare.len() as u32;
            self.spare.state.push(self.tree.state[o]);
            self.spare.node.push(Node {
                parent: new_parent,
                first_child: UNEXPANDED,
                ..self.tree.node[o]
            });
            let first = self.tree.node[o].first_child;
            if first != UNEXPANDED {
                // BFS: a node's children are dequeued one after another, so they get
                // consecutive new ids again.
                queue.extend((first..first + n_actions as u32).map(|c| (c, id)));
            }
        }
        self.queue = queue;
        // Rebuild `first_child`: children of a node are consecutive in BFS order.
        for id in 1..self.spare.len() {
            let p = self.spare.node[id].parent as usize;
            if self.spare.node[p].first_child == UNEXPANDED {
                self.spare.node[p].first_child = id as u32;
            }
        }
        self.spare.node[0].parent = ROOT;
        std::mem::swap(&mut self.tree, &mut self.spare);
    }

    /// The most an iteration can cost: an expansion's frames and leaf values (and F's
    /// judgements, when `pruning`).
    fn iteration_cost(&self, game: &Game, pruning: bool) -> u64 {
        let n = game.n_actions() as u64;
        let prune = match &self.pruner {
            Some(p) if pruning => n * p.cost(),
            _ => 0,
        };
        let leaf = self.playout_horizon().map_or(self.leaf_cost(), u64::from);
        n * (u64::from(self.cfg.hold.max(1)) + leaf) + prune
    }

    /// The least budget a decision can be given in `game`: the root's expansion.
    pub fn cheapest(&self, game: &Game) -> u64 {
        self.iteration_cost(game, self.pruner.is_some())
    }

    /// Searches from `root` and returns the move.
    pub fn search(&mut self, game: &Game, root: &State) -> usize {
        let n = game.n_actions();
        let mut meter = Meter::start(self.cfg.budget.in_frames(n, self.leaf_cost()));
        let reusable = self.cfg.reuse
            && self.chosen.is_some_and(|c| {
                (c as usize) < self.tree.len() && self.tree.state[c as usize] == *root
            });
        match (reusable, self.chosen) {
            (true, Some(c)) => self.reroot(c, n),
            _ => {
                self.tree.clear();
                self.tree.push(*root, ROOT, 0.0, 0.0, false);
                self.q_min = f32::INFINITY;
                self.q_max = f32::NEG_INFINITY;
            }
        }
        // The root's expansion is the cheapest complete decision (every root action's one-step
        // value): it is always made.
        if self.tree.node[ROOT as usize].first_child == UNEXPANDED {
            self.expand(game, ROOT, &mut meter);
        }
        let mut iterations = 0u64;
        let iteration = self.iteration_cost(game, self.prune_everywhere);
        while meter.more() && meter.fits(iteration) {
            let mut node = ROOT;
            while !self.tree.node[node as usize].leaf
                && self.tree.node[node as usize].first_child != UNEXPANDED
            {
                node = self.select(game, node);
            }
            if !self.tree.node[node as usize].leaf {
                self.expand(game, node, &mut meter);
            } else {
                // A descent to a leaf simulates nothing; it is charged a frame of work, so that
                // a frame budget ends even when every path of the tree ends in hits and misses.
                meter.work.cost += 1;
            }
            self.backup(node, n);
            iterations += 1;
            meter.count += 1;
        }
        self.iterations = iterations;
        self.carry.work += meter.work;
        let first = self.tree.node[ROOT as usize].first_child;
        let children = &self.tree.node[first as usize..first as usize + n];
        // Visits beyond a child's first: UCB gives every child its first in turn, in random
        // order, so a first visit says nothing about the move.
        let beyond_first = |c: &Node| c.visits.saturating_sub(1);
        let most = children
            .iter()
            .filter(|c| !c.pruned)
            .map(beyond_first)
            .max()
            .unwrap_or(0);
        let mut scores = [0.0f32; MAX_ACTIONS];
        for (score, c) in scores.iter_mut().zip(children) {
            // A child never visited is judged by its own estimate `r + γ·V(s)`.
            let q = if c.visits == 0 {
                c.value
            } else {
                self.node_q(c)
            };
            *score = match self.cfg.final_move {
                _ if c.pruned => f32::NEG_INFINITY,
                // The most visited; among as many visits, the best value.
                FinalMove::Visits if beyond_first(c) < most => f32::NEG_INFINITY,
                FinalMove::Visits | FinalMove::Q => q,
            };
        }
        if self.cfg.select == Selection::Breadth {
            let depth = (0..n)
                .filter(|&a| !children[a].pruned)
                .map(|a| self.complete_depth(first + a as u32, n))
                .min()
                .unwrap_or(0);
            for (a, score) in scores[..n].iter_mut().enumerate() {
                if !children[a].pruned {
                    *score = self.value_to_depth(first + a as u32, n, depth);
                }
            }
        }
        let a = argmax(&scores[..n], self.cfg.ties, &mut self.carry.rng);
        self.chosen = Some(first + a as u32);
        a
    }

    /// How many levels below `node` are completely expanded (a leaf counts as complete to any
    /// depth; `u32::MAX` for a subtree of leaves).
    fn complete_depth(&self, node: u32, n: usize) -> u32 {
        let rec = &self.tree.node[node as usize];
        if rec.leaf {
            return u32::MAX;
        }
        if rec.first_child == UNEXPANDED {
            return 0;
        }
        let first = rec.first_child;
        (0..n as u32)
            .filter(|&a| !self.tree.node[(first + a) as usize].pruned)
            .map(|a| self.complete_depth(first + a, n))
            .min()
            .map_or(0, |d| d.saturating_add(1))
    }

    /// The Bellman value of `node` looking `depth` levels down: its own estimate at depth 0,
    /// at a leaf or where the tree ends, else the reward into it plus γ times its best child's.
    fn value_to_depth(&self, node: u32, n: usize, depth: u32) -> f32 {
        let rec = &self.tree.node[node as usize];
        if depth == 0 || rec.leaf || rec.first_child == UNEXPANDED {
            return rec.value;
        }
        let first = rec.first_child;
        let best = (0..n as u32)
            .filter(|&a| !self.tree.node[(first + a) as usize].pruned)
            .map(|a| self.value_to_depth(first + a, n, depth - 1))
            .fold(f32::NEG_INFINITY, f32::max);
        if best == f32::NEG_INFINITY {
            rec.value
        } else {
            rec.reward + self.edge_gamma() * best
        }
    }
}

super::search_agent!(MctsAgent);

#[cfg(test)]
mod tests;
