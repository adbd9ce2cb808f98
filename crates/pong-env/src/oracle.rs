//! Exact reference facts (docs/game.md §1.6): where a ball next lands, whether a racket can still save
//! it, and the oracle player built on them.
//!
//! A ball's path does not depend on the rackets until it reaches the floor, so the number of
//! steps `T` to its next floor contact and its `x_T` there are exact ([`landing`]). In `T`
//! steps a racket can reach any point of `I_T = [max(w/2, c − speed·T), min(W − w/2, c +
//! speed·T)]` to within `speed/2`, and both ends exactly; so when `w/2 + r ≥ speed/2` (every
//! preset) the ball is savable iff `dist(x_T, I_T) ≤ w/2 + r` ([`savable`]).

//!
//! With air resistance or wind (§1.8) the landing is found by flying the balls frame by frame
//! under the wind a [`Foresight`] gives: its expectation (what any player may know: the oracle
//! is then the fair model-based baseline) or the episode's realised wind (the clairvoyant bound).

use crate::game::{Ball, Game, State};
use crate::wind::Noise;
use crate::{MAX_BALLS, MAX_RACKETS};

/// What a player knows of the wind to come (docs/game.md §1.8).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Foresight {
    /// The wind's expectation, as [`Game::step`] models it: all a fair player can know.
    #[default]
    Expected,
    /// The episode's realised wind: a clairvoyant's.
    Realised(Noise),
}

impl Foresight {
    /// One frame of `s` as this foresight sees it.
    pub fn step(&self, game: &Game, s: &mut State, a: usize) -> crate::Step {
        match self {
            Foresight::Expected => game.step(s, a),
            Foresight::Realised(noise) => game.step_noisy(s, a, noise),
        }
    }
}

/// The next floor contact of each ball of `s` (index = ball): [`landing`] for a game whose
/// velocities do not change in flight, and otherwise found by flying the balls frame by frame
/// under the wind `foresight` gives, so that it agrees with [`Game::step`] (or, realised, with
/// the env) to the bit.
pub fn landings(game: &Game, s: &State, foresight: &Foresight) -> [Option<Landing>; MAX_BALLS] {
    let nb = game.n_balls();
    let mut out = [None; MAX_BALLS];
    let cfg = game.config();
    if cfg.air_resistance == 0.0 && !cfg.is_windy() {
        for (l, b) in out.iter_mut().zip(&s.balls[..nb]) {
            *l = landing(game, b);
        }
        return out;
    }
    // |vy| ≥ vy_range[0] in flight: up to the ceiling and back down within 2H/U_min frames.
    let cap = (2.0 * cfg.height / cfg.vy_range[0] as f64).ceil() as u64 + 3;
    let (mut balls, mut w) = (s.balls, s.wind);
    let mut left = nb;
    for t in 1..=cap {
        w = match foresight {
            Foresight::Expected => game.expected_wind(w),
            Foresight::Realised(noise) => game.wind_of(w, noise, s.steps + t - 1),
        };
        for (l, b) in out.iter_mut().zip(balls[..nb].iter_mut()) {
            if l.is_none() && game.fly_in(b, w) {
                *l = Some(Landing { steps: t, x: b.x });
                left -= 1;
            }
        }
        if left == 0 {
            break;
        }
    }
    out
}

/// When and where a ball next touches the floor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Landing {
    /// Steps until the floor contact: the contact happens in the `steps`-th step from now.
    pub steps: u64,
    /// The ball's centre x in that step, px.
    pub x: f64,
}

/// The ball's next floor contact, or `None` if it never comes down (`vy = 0`).
///
/// In closed form when the game and the ball are integral (every preset: then the unfolded
/// path is exact integer arithmetic and equals frame-by-frame flight, which a test checks);
/// otherwise frame by frame with [`Game::fly`], so that it agrees with [`Game::step`] to the bit.
pub fn landing(game: &Game, ball: &Ball) -> Option<Landing> {
    let cfg = game.config();
    let integral = [
        cfg.width,
        cfg.height,
        cfg.ball_radius,
        ball.x,
        ball.y,
        ball.vx,
        ball.vy,
    ]
    .iter()
    .all(|v| v.fract() == 0.0);
    if integral {
        landing_closed_form(game, ball)
    } else {
        landing_by_flight(game, ball)
    }
}

/// [`landing`] by flying the ball frame by frame.
pub fn landing_by_flight(game: &Game, ball: &Ball) -> Option<Landing> {
    if ball.vy == 0.0 {
        return None;
    }
    let height = game.config().height;
    // Up to the ceiling and back down: at most 2H/|vy| + a few frames.
    let cap = (2.0 * height / ball.vy.abs()).ceil() as u64 + 3;
    let mut b = *ball;
    for t in 1..=cap {
        if game.fly(&mut b) {
            return Some(Landing { steps: t, x: b.x });
        }
    }
    None
}

/// [`landing`] in closed form: mirror reflections unfold the path into a straight line.
fn landing_closed_form(game: &Game, ball: &Ball) -> Option<Landing> {
    let cfg = game.config();
    let r = cfg.ball_radius;
    let floor = cfg.height - r;
    // Falling: y₀ + vy·t ≥ floor. Rising: after the ceiling the ball is at 2r − y₀ + |vy|·t.
    let t = if ball.vy > 0.0 {
        ((floor - ball.y) / ball.vy).ceil()
    } else if ball.vy < 0.0 {
        ((floor - 2.0 * r + ball.y) / -ball.vy).ceil()
    } else {
        return None;
    };
    let t = t.max(1.0);
    // x: fold the unfolded offset u = x₀ − r + vx·t into [0, L], L = W − 2r, period 2L.
    let span = cfg.width - 2.0 * r;
    let u = (ball.x - r + ball.vx * t).rem_euclid(2.0 * span);
    let x = r + if u <= span { u } else { 2.0 * span - u };
    Some(Landing { steps: t as u64, x })
}

/// The racket centres reachable in `t` steps from `c`: `I_t` of docs/game.md §1.6, px.
pub fn reachable(game: &Game, c: f64, t: u64) -> (f64, f64) {
    let (c_min, c_max) = game.racket_bounds();
    let travel = game.config().racket_speed * t as f64;
    ((c - travel).max(c_min), (c + travel).min(c_max))
}

/// Whether a racket at `c` can still reach the ball landing at `l` (docs/game.md §1.6).
pub fn savable_by(game: &Game, c: f64, l: &Landing) -> bool {
    let (lo, hi) = reachable(game, c, l.steps);
    let dist = if l.x < lo {
        lo - l.x
    } else if l.x > hi {
        l.x - hi
    } else {
        0.0
    };
    dist <= game.reach()
}

/// Whether [`savable`] is exact for this game: `w/2 + r ≥ speed/2` (docs/game.md §1.6).
pub fn labels_are_exact(game: &Game) -> bool {
    game.reach() >= game.config().racket_speed / 2.0
}

/// Exact savability for single-racket games: `Some(true)` iff every ball's next floor contact
/// can still be met by the racket. Balls are judged one at a time, so with several balls this
/// is exact only for the first contact; `None` for several rackets (see docs/algorithms.md §3.3).
pub fn savable(game: &Game, s: &State) -> Option<bool> {
    if game.n_rackets() != 1 {
        return None;
    }
    let all = s.balls[..game.n_balls()]
        .iter()
        .all(|b| match landing(game, b) {
            Some(l) => savable_by(game, s.rackets[0], &l),
            None => true,
        });
    Some(all)
}

/// Savability by exhaustive search, for any number of rackets and balls: `Some(true)` iff some
/// sequence of joint actions meets every ball's next floor contact (a racket within
/// `w/2 + r` of it in that step) without two rackets ever overlapping; `None` when the search
/// is not affordable ([`plan_exhaustive`], whose search this is).
pub fn savable_exhaustive(game: &Game, s: &State, max_states: usize) -> Option<bool> {
    match plan_exhaustive_with(game, s, max_states, &Foresight::Expected) {
        Plan::Found(_) => Some(true),
        Plan::Unsavable => Some(false),
        Plan::TooLarge => None,
    }
}

/// The answer of [`plan_exhaustive`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Plan {
    /// Joint actions from the state up to its first floor contact (empty if no ball comes
    /// down) after which every later next contact can still be met.
    Found(Vec<usize>),
    /// No sequence of joint actions meets every next contact.
    Unsavable,
    /// The set of joint positions outgrew the cap.
    TooLarge,
}

/// One reachable joint position in the search: positions, the index of its predecessor in the
/// previous layer, and the joint action from there.
#[derive(Clone, Copy)]
struct Node {
    pos: [f64; MAX_RACKETS],
    parent: u32,
    action: u8,
}

/// A multiply-rotate hasher for the search's joint positions (bit patterns of f64s): the keys
/// come from the game, not from an adversary, so SipHash's (the std default's) cost buys
/// nothing here (docs/speed.md's table of hand-written hot paths has the difference).
#[derive(Default)]
struct MixHasher(u64);

impl std::hash::Hasher for MixHasher {
    fn finish(&self) -> u64 {
        // The high bits of the product, folded down: hash tables index by the low bits.
        let z = self.0 ^ (self.0 >> 32);
        z ^ (z >> 16)
    }
    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.write_u64(b as u64);
        }
    }
    fn write_u64(&mut self, v: u64) {
        self.0 = (self.0.rotate_left(5) ^ v).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
    fn write_usize(&mut self, v: usize) {
        self.write_u64(v as u64);
    }
}

/// The joint positions of the search from step `from` to step `to`.
struct Layer {
    from: u64,
    to: u64,
    nodes: Vec<Node>,
}

/// Exhaustive search for a plan that meets every ball's next floor contact.
///
/// Balls fly independently of the rackets until they touch the floor ([`landing`]), so the
/// search runs over racket positions only: the set of joint positions reachable after each
/// step (moved and clamped exactly as [`Game::step`] does, colliding ones dropped, those that
/// miss a ball landing in that step dropped), up to the last of the next contacts. Of the
/// positions at the *first* contact that can still meet all later ones, the plan goes to the
/// one nearest the middles of the rackets' zones (the floor split in `m` equal parts), which
/// leaves most room for the balls yet to come; past the first contact a player replans, since
/// the hit ball has a new path. [`Plan::TooLarge`] when a step's set outgrows `max_states`
/// (slow balls with two rackets can need 10⁵ joint positions). One function: the forward sweep
/// and the backward pass share their per-step sets, which a split would have to hand around.
pub fn plan_exhaustive(game: &Game, s: &State, max_states: usize) -> Plan {
    plan_exhaustive_with(game, s, max_states, &Foresight::Expected)
}

/// [`plan_exhaustive`] with the balls' landings as `foresight` sees them ([`landings`]).
pub fn plan_exhaustive_with(
    game: &Game,
    s: &State,
    max_states: usize,
    foresight: &Foresight,
) -> Plan {
    let (m, nb) = (game.n_rackets(), game.n_balls());
    let lands = landings(game, s, foresight);
    let steps = lands[..nb].iter().flatten().map(|l| l.steps);
    let (Some(first), Some(horizon)) = (steps.clone().min(), steps.max()) else {
        return Plan::Found(Vec::new());
    };
    let (lo, hi) = game.racket_bounds();
    let v = game.config().racket_speed;
    let w = game.config().racket_width;
    let reach = game.reach();
    let n_actions = game.n_actions();
    let key = |p: &[f64; MAX_RACKETS]| {
        let mut k = [0u64; MAX_RACKETS];
        for i in 0..m {
            k[i] = p[i].to_bits();
        }
        k
    };
    // Between contacts "all stay" is always allowed, so the sets only grow; once a step adds
    // nothing, they stay the same until the next contact, and the search jumps there. A layer
    // is the set from its first step to its last, reached from the previous layer by its
    // nodes' actions in its first step, and then held by staying.
    let stay = (n_actions - 1) / 2;
    let contact = |t: u64| lands[..nb].iter().flatten().any(|l| l.steps == t);
    let mut layers: Vec<Layer> = vec![Layer {
        from: 0,
        to: 0,
        nodes: vec![Node {
            pos: s.rackets,
            parent: 0,
            action: 0,
        }],
    }];
    let mut seen: std::collections::HashSet<_, std::hash::BuildHasherDefault<MixHasher>> =
        Default::default();
    let mut t = 1;
    while t <= horizon {
        let last = &layers[layers.len() - 1].nodes;
        let mut next = Vec::with_capacity(last.len() * 2);
        seen.clear();
        for (k, p) in last.iter().enumerate() {
            for a in 0..n_actions {
                let mut q = p.pos;
                let mut code = a;
                for c in q[..m].iter_mut() {
                    let d = (code % 3) as f64 - 1.0;
                    code /= 3;
                    *c = (*c + v * d).clamp(lo, hi);
                }
                let collide = (0..m).any(|i| (i + 1..m).any(|j| (q[i] - q[j]).abs() < w));
                if collide {
                    continue;
                }
                let saves = lands[..nb]
                    .iter()
                    .flatten()
                    .filter(|l| l.steps == t)
                    .all(|l| q[..m].iter().any(|&c| (l.x - c).abs() <= reach));
                if saves && seen.insert(key(&q)) {
                    next.push(Node {
                        pos: q,
                        parent: k as u32,
                        action: a as u8,
                    });
                }
            }
        }
        if next.is_empty() {
            return Plan::Unsavable;
        }
        if next.len() > max_states {
            return Plan::TooLarge;
        }
        if !contact(t) && next.len() == last.len() {
            // A fixed point: hold it until just before the next contact.
            let until = (t + 1..=horizon)
                .find(|&u| contact(u))
                .unwrap_or(horizon + 1)
                - 1;
            let n = layers.len() - 1;
            layers[n].to = until;
            t = until + 1;
            continue;
        }
        layers.push(Layer {
            from: t,
            to: t,
            nodes: next,
        });
        t += 1;
    }
    // Which nodes at the first contact lead on to the last layer: mark back from it. The first
    // contact starts a layer of its own (a contact is never jumped over).
    let first_layer = layers
        .iter()
        .position(|l| l.from == first)
        .expect("a contact starts a layer");
    let mut live: Vec<bool> = vec![true; layers[layers.len() - 1].nodes.len()];
    for j in (first_layer + 1..layers.len()).rev() {
        let mut up = vec![false; layers[j - 1].nodes.len()];
        for (n, &alive) in layers[j].nodes.iter().zip(&live) {
            if alive {
                up[n.parent as usize] = true;
            }
        }
        live = up;
    }
    let zone = game.config().width / m as f64;
    let off_centre = |n: &Node| -> f64 {
        (0..m)
            .map(|i| (n.pos[i] - (i as f64 + 0.5) * zone).abs())
            .sum()
    };
    let mut best = None;
    for (k, n) in layers[first_layer].nodes.iter().enumerate() {
        if live[k] && best.is_none_or(|(_, d)| off_centre(n) < d) {
            best = Some((k, off_centre(n)));
        }
    }
    let Some((mut k, _)) = best else {
        unreachable!("the last layer is non-empty, so some first-contact node leads to it")
    };
    let mut plan = vec![stay; first as usize];
    for j in (1..=first_layer).rev() {
        let n = layers[j].nodes[k];
        plan[layers[j].from as usize - 1] = n.action as usize;
        k = n.parent as usize;
    }
    Plan::Found(plan)
}

/// The oracle player with planning for several rackets or balls: it follows a plan of
/// [`plan_exhaustive`] from the state after each hit (and at the start), so it never misses a
/// ball whose next contact, with every other ball's, could still be met from there. Between
/// hits the balls fly as predicted, so the plan stays exact; after a hit, or if the state is
/// not the one the plan expects, it replans. Where no plan exists (unsavable) or the search is
/// too large it plays [`oracle_action`] until the next hit. With one racket and one ball it is
/// [`oracle_action`] (exact already). With one ball and several rackets it first plays
/// [`oracle_action`] forward to the contact on a copy, and searches only if that misses (the
/// zone rules almost always suffice, and a search costs milliseconds).
#[derive(Clone, Debug, Default)]
pub struct Planner {
    /// What the planner knows of the wind to come.
    foresight: Foresight,
    plan: Vec<usize>,
    next: usize,
    /// The state the plan expects next; `None` forces a replan.
    expect: Option<State>,
    /// No plan until the next hit: play [`oracle_action`].
    fallback: bool,
}

/// Joint positions a step the planning oracle may search before it gives up.
pub const PLAN_MAX_STATES: usize = 50_000;

/// Plays [`oracle_action`] from `s` on a copy until a hit or the end of the episode, pushing
/// its moves onto `moves`; true if it hit (then `s`'s first contact was savable).
pub fn zone_rules_hit(game: &Game, s: &State, moves: &mut Vec<usize>) -> bool {
    zone_rules_hit_with(game, s, moves, &Foresight::Expected)
}

/// [`zone_rules_hit`] played as `foresight` sees the game.
pub fn zone_rules_hit_with(
    game: &Game,
    s: &State,
    moves: &mut Vec<usize>,
    foresight: &Foresight,
) -> bool {
    let mut t = *s;
    loop {
        let a = oracle_action_with(game, &t, foresight);
        moves.push(a);
        let st = foresight.step(game, &mut t, a);
        if t.hits != s.hits && !st.terminated {
            return true;
        }
        if st.done() {
            return false;
        }
    }
}

impl Planner {
    /// [`zone_rules_hit`] into the plan.
    fn zone_rules_hit(&mut self, game: &Game, s: &State) -> bool {
        self.plan.clear();
        zone_rules_hit_with(game, s, &mut self.plan, &self.foresight)
    }

    /// A plan by [`plan_exhaustive`], or the fallback.
    fn plan_by_search(&mut self, game: &Game, s: &State) {
        match plan_exhaustive_with(game, s, PLAN_MAX_STATES, &self.foresight) {
            Plan::Found(p) => self.plan = p,
            Plan::Unsavable | Plan::TooLarge => {
                self.plan.clear();
                self.fallback = true;
            }
        }
    }

    /// Forgets any plan (a new episode).
    pub fn reset(&mut self) {
        *self = Planner::default();
    }

    /// Forgets any plan and plans from now on with `foresight` (a new episode).
    pub fn reset_with(&mut self, foresight: Foresight) {
        *self = Planner {
            foresight,
            ..Planner::default()
        };
    }

    /// The joint action to play in `s`.
    pub fn action(&mut self, game: &Game, s: &State) -> usize {
        if game.n_rackets() == 1 && game.n_balls() == 1 {
            return oracle_action_with(game, s, &self.foresight);
        }
        if self.expect.as_ref() != Some(s) {
            self.fallback = false;
            self.next = 0;
            if game.n_balls() == 1 && self.zone_rules_hit(game, s) {
                // The plan is the zone rules' own moves.
            } else {
                self.plan_by_search(game, s);
            }
        }
        let a = match self.plan.get(self.next) {
            Some(&a) if !self.fallback => {
                self.next += 1;
                a
            }
            _ => oracle_action_with(game, s, &self.foresight),
        };
        let mut t = *s;
        let st = self.foresight.step(game, &mut t, a);
        // A hit gives its ball a new path: replan then. Without a plan, keep the fallback.
        self.expect =
            if st.done() || t.hits != s.hits || (!self.fallback && self.next >= self.plan.len()) {
                None
            } else {
                Some(t)
            };
        a
    }
}

/// The oracle player (docs/game.md §1.6): each racket moves toward the exact intercept of the ball it
/// serves.
///
/// With one racket and one ball it moves toward `x_T` until it is within `speed/2`, so it saves
/// every ball that can be saved. With several balls or rackets (our extension):
/// - the floor is split into `m` equal zones, racket `i` owning `[i·W/m, (i+1)·W/m]`, and a
///   racket's target is clamped so that it stays inside its zone (`[i·W/m + w/2, (i+1)·W/m −
///   w/2]`); zones are at least `w` wide, so clamped rackets never collide, yet together they
///   still cover the whole floor;
/// - with as many balls as rackets, racket i instead serves the i-th landing from the left
///   (rackets cannot pass each other): the racket of the first ball to land goes straight to
///   it, the others keep a racket width away from it (on `double-2ball`, 1000 episodes: 13.32
///   mean hits, against 12.72 with zones);
/// - otherwise each racket serves the ball that lands first in its zone among those it can
///   still save (the first one if it can save none); with no ball landing in its zone it waits
///   under the first ball to land anywhere, clamped to its zone;
/// - a move that would make two rackets overlap is replaced by staying.
pub fn oracle_action(game: &Game, s: &State) -> usize {
    oracle_action_with(game, s, &Foresight::Expected)
}

/// [`oracle_action`] with the balls' landings as `foresight` sees them ([`landings`]).
pub fn oracle_action_with(game: &Game, s: &State, foresight: &Foresight) -> usize {
    let m = game.n_rackets();
    let cfg = game.config();
    let (w, width, speed) = (cfg.racket_width, cfg.width, cfg.racket_speed);
    let zone = width / m as f64;
    let landings = landings(game, s, foresight);
    let landings = &landings[..game.n_balls()];
    let first_anywhere = landings.iter().flatten().min_by_key(|l| l.steps);

    let mut moves = [1usize; MAX_RACKETS];
    let n_landing = landings.iter().flatten().count();
    if m > 1 && n_landing == m {
        // As many balls as rackets: racket i takes the i-th landing from the left (rackets
        // cannot pass each other). The racket of the ball that lands first goes straight to it;
        // the others keep a racket width away from it, outward.
        let mut ls = [Landing { steps: 0, x: 0.0 }; MAX_RACKETS];
        for (d, l) in ls.iter_mut().zip(landings.iter().flatten()) {
            *d = *l;
        }
        let ls = &mut ls[..m];
        ls.sort_by(|a, b| a.x.total_cmp(&b.x));
        let first = (0..m).min_by_key(|&i| ls[i].steps).unwrap_or(0);
        let mut xs = [0.0f64; MAX_RACKETS];
        for (x, l) in xs.iter_mut().zip(ls.iter()) {
            *x = l.x;
        }
        let (c_min, c_max) = game.racket_bounds();
        xs[first] = xs[first].clamp(c_min, c_max);
        for i in first + 1..m {
            xs[i] = xs[i].max(xs[i - 1] + w);
        }
        for i in (0..first).rev() {
            xs[i] = xs[i].min(xs[i + 1] - w);
        }
        for (i, mv) in moves.iter_mut().enumerate().take(m) {
            let d = xs[i].clamp(c_min, c_max) - s.rackets[i];
            *mv = if d > speed / 2.0 {
                2
            } else if d < -speed / 2.0 {
                0
            } else {
                1
            };
        }
        avoid_collisions(game, s, &mut moves[..m]);
        return game.joint_action(&moves[..m]);
    }
    for (i, mv) in moves.iter_mut().enumerate().take(m) {
        let c = s.rackets[i];
        let in_zone =
            |l: &&Landing| m == 1 || (((l.x / zone).floor().max(0.0) as usize).min(m - 1) == i);
        // The balls landing in this racket's zone, earliest first (stable: ties keep ball order).
        let mut mine = [Landing { steps: 0, x: 0.0 }; crate::MAX_BALLS];
        let mut count = 0;
        for l in landings.iter().flatten().filter(in_zone) {
            mine[count] = *l;
            count += 1;
        }
        let mine = &mut mine[..count];
        mine.sort_by_key(|l| l.steps);
        let target = mine
            .iter()
            .find(|l| savable_by(game, c, l))
            .or(mine.first())
            .or(first_anywhere)
            .map(|l| l.x);
        let Some(mut target) = target else { continue };
        if m > 1 {
            target = target.clamp(i as f64 * zone + w / 2.0, (i + 1) as f64 * zone - w / 2.0);
        }
        let d = target - c;
        *mv = if d > speed / 2.0 {
            2
        } else if d < -speed / 2.0 {
            0
        } else {
            1
        };
    }
    if m > 1 {
        avoid_collisions(game, s, &mut moves[..m]);
    }
    game.joint_action(&moves[..m])
}

/// Replaces moves by "stay" until no two rackets would overlap after the step.
fn avoid_collisions(game: &Game, s: &State, moves: &mut [usize]) {
    let m = moves.len();
    let cfg = game.config();
    let (c_min, c_max) = game.racket_bounds();
    for _ in 0..m {
        let mut next = [0.0f64; MAX_RACKETS];
        for i in 0..m {
            next[i] =
                (s.rackets[i] + cfg.racket_speed * (moves[i] as f64 - 1.0)).clamp(c_min, c_max);
        }
        let mut clash = false;
        for i in 0..m {
            for j in i + 1..m {
                if (next[i] - next[j]).abs() < cfg.racket_width {
                    moves[i] = 1;
                    moves[j] = 1;
                    clash = true;
                }
            }
        }
        if !clash {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::game::one_ball;
    use crate::EnvConfig;

    #[test]
    fn landing_counts_the_contact_step() {
        let g = Game::new(EnvConfig::small()).unwrap();
        // y = 172, vy = 5: the first step reaches 177 ≥ 175.
        let l = landing(&g, &one_ball(100.0, 172.0, 3.0, 5.0, 190.0).balls[0]).unwrap();
        assert_eq!(l, Landing { steps: 1, x: 103.0 });
        // Going up from y = 20 at 5 px: 15, 10, 5, then 0 → reflect to 10 (step 4), ... the
        // ball climbs to y = 10 and falls 165 px more: steps 4 + 33 = 37 reaching y = 175.
        let l = landing(&g, &one_ball(100.0, 20.0, 0.0, -5.0, 190.0).balls[0]).unwrap();
        assert_eq!(l.steps, 37);
    }

    #[test]
    fn closed_form_landing_equals_flight() {
        for cfg in [EnvConfig::small(), EnvConfig::large()] {
            let g = Game::new(cfg).unwrap();
            let (w, h) = (g.config().width as i64, g.config().height as i64);
            let mut n = 0;
            for x in (5..=w - 5).step_by(7) {
                for y in (5..=h - 5).step_by(11) {
                    for vx in -5..=5 {
                        for vy in [-5, -3, -1, 1, 2, 5] {
                            let b = Ball::new(x as f64, y as f64, vx as f64, vy as f64);
                            assert_eq!(landing(&g, &b), landing_by_flight(&g, &b), "{b:?}");
                            n += 1;
                        }
                    }
                }
            }
            assert!(n > 10_000);
        }
    }

    #[test]
    fn one_frame_from_a_miss_is_unsavable() {
        let g = Game::new(EnvConfig::small()).unwrap();
        // (x, y, vy, racket, savable)
        let cases = [
            // The racket reaches 200 next step: a ball at 231 is 31 > 30 away.
            (231.0, 172.0, 5.0, 190.0, false),
            (230.0, 172.0, 5.0, 190.0, true),
            // Clamped at the right wall: the racket stops at 355 and still covers x ≤ 385.
            (370.0, 172.0, 5.0, 355.0, true),
            // A ball far from a fast racket: 40 steps × 10 px cover the floor.
            (10.0, 20.0, 4.0, 355.0, true),
        ];
        for (x, y, vy, c, want) in cases {
            let s = one_ball(x, y, 0.0, vy, c);
            assert_eq!(savable(&g, &s), Some(want), "{x} {y} {vy} {c}");
        }
    }

    #[test]
    fn oracle_moves_toward_the_intercept() {
        let g = Game::new(EnvConfig::small()).unwrap();
        assert_eq!(
            oracle_action(&g, &one_ball(300.0, 100.0, 0.0, 5.0, 190.0)),
            2
        );
        assert_eq!(
            oracle_action(&g, &one_ball(50.0, 100.0, 0.0, 5.0, 190.0)),
            0
        );
        assert_eq!(
            oracle_action(&g, &one_ball(194.0, 100.0, 0.0, 5.0, 190.0)),
            1
        );
    }
}
