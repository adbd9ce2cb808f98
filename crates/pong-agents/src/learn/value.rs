//! A value network bound to its observation scaling, and the greedy one-step policy on it.

use crate::nn::{Checkpoint, Mlp, Workspace};
use pong_env::{Game, State, MAX_ACTIONS};
use rand::Rng;

/// Scales raw observations with fixed bounds and evaluates a net on them.
#[derive(Clone, Debug)]
pub struct ValueNet {
    /// The net.
    pub net: Mlp,
    lo: Vec<f32>,
    inv_span: Vec<f32>,
    ws: Workspace,
    raw: Vec<f32>,
    out: Vec<f32>,
    /// Scratch for successor states ([`greedy_action`]).
    succ: Vec<State>,
}

impl ValueNet {
    /// A net whose inputs are min-max scaled with `lo`/`hi`.
    pub fn new(net: Mlp, lo: Vec<f32>, hi: Vec<f32>, batch: usize) -> Self {
        let inv_span = lo
            .iter()
            .zip(&hi)
            .map(|(l, h)| if h > l { 1.0 / (h - l) } else { 0.0 })
            .collect();
        let ws = net.workspace(batch.max(MAX_ACTIONS));
        let out = vec![0.0; batch.max(MAX_ACTIONS) * net.shape().output];
        ValueNet {
            raw: vec![0.0; lo.len() * batch.max(MAX_ACTIONS)],
            lo,
            inv_span,
            ws,
            out,
            net,
            succ: Vec::new(),
        }
    }

    /// The net of a checkpoint with the checkpoint's scaling.
    pub fn from_checkpoint(c: &Checkpoint) -> Self {
        Self::new(c.net.clone(), c.obs_lo.clone(), c.obs_hi.clone(), 1)
    }

    /// Writes the scaled observation of `s` into `out`.
    #[inline]
    pub fn scale(&self, game: &Game, s: &State, out: &mut [f32]) {
        game.observe(s, out);
        for ((o, lo), inv) in out.iter_mut().zip(&self.lo).zip(&self.inv_span) {
            *o = (*o - lo) * inv;
        }
    }

    /// `V(s)` (first output).
    #[inline]
    pub fn value(&mut self, game: &Game, s: &State) -> f32 {
        let d = self.lo.len();
        let mut raw = std::mem::take(&mut self.raw);
        self.scale(game, s, &mut raw[..d]);
        let v = self.net.value(&raw[..d], &mut self.ws);
        self.raw = raw;
        v
    }

    /// All outputs of the net at `s` (e.g. `Q(s, ·)`), into `out`.
    pub fn outputs(&mut self, game: &Game, s: &State, out: &mut [f32]) {
        let d = self.lo.len();
        let mut raw = std::mem::take(&mut self.raw);
        self.scale(game, s, &mut raw[..d]);
        self.net.forward(&raw[..d], &mut self.ws, out);
        self.raw = raw;
    }

    /// `V` of each state in `states` (at most the batch given at construction, or 81), into
    /// `out`, in one batched forward pass.
    pub fn values(&mut self, game: &Game, states: &[State], out: &mut [f32]) {
        let d = self.lo.len();
        let mut raw = std::mem::take(&mut self.raw);
        for (k, s) in states.iter().enumerate() {
            self.scale(game, s, &mut raw[k * d..(k + 1) * d]);
        }
        let n = states.len();
        let mut o = std::mem::take(&mut self.out);
        self.net
            .forward_batch(&raw[..n * d], n, &mut self.ws, &mut o);
        for (dst, src) in out.iter_mut().zip(o.chunks(self.net.shape().output)) {
            *dst = src[0];
        }
        self.out = o;
        self.raw = raw;
    }
}

/// How ties in an argmax are broken (SPEC §4).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Ties {
    /// Uniformly at random among the best, with the agent's RNG.
    #[default]
    Random,
    /// The first best action.
    First,
}

/// `argmax_a scores[a]` with ties broken per `ties`.
pub fn argmax(scores: &[f32], ties: Ties, rng: &mut impl Rng) -> usize {
    let best = scores.iter().copied().fold(f32::NEG_INFINITY, f32::max);
    match ties {
        Ties::First => scores.iter().position(|&s| s == best).unwrap_or(0),
        Ties::Random => {
            let count = scores.iter().filter(|&&s| s == best).count().max(1);
            let mut pick = ((rng.next_u32() as u64 * count as u64) >> 32) as usize;
            for (a, &s) in scores.iter().enumerate() {
                if s == best {
                    if pick == 0 {
                        return a;
                    }
                    pick -= 1;
                }
            }
            0
        }
    }
}

/// The greedy one-step action of SPEC §3.1: `argmax_a r(s,a) + γ·V(T(s,a))`, with `V = 0`
/// for a terminated `T(s,a)` (truncation does not stop the bootstrap).
pub fn greedy_action(
    game: &Game,
    s: &State,
    v: &mut ValueNet,
    gamma: f32,
    ties: Ties,
    rng: &mut impl Rng,
) -> usize {
    let n = game.n_actions();
    // Successor states in the net's scratch (an [State; 81] on the stack is 24 KB to clear).
    let mut next = std::mem::take(&mut v.succ);
    next.clear();
    next.resize(n, *s);
    let mut reward = [0.0f32; MAX_ACTIONS];
    let mut alive = [0.0f32; MAX_ACTIONS];
    for a in 0..n {
        let st = game.step(&mut next[a], a);
        reward[a] = st.reward as f32;
        alive[a] = (!st.terminated) as u8 as f32;
    }
    let mut values = [0.0f32; MAX_ACTIONS];
    v.values(game, &next[..n], &mut values[..n]);
    v.succ = next;
    let mut scores = [0.0f32; MAX_ACTIONS];
    for a in 0..n {
        scores[a] = reward[a] + gamma * alive[a] * values[a];
    }
    argmax(&scores[..n], ties, rng)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn argmax_ties() {
        let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(1);
        assert_eq!(argmax(&[1.0, 3.0, 3.0], Ties::First, &mut rng), 1);
        let mut seen = [0; 3];
        for _ in 0..300 {
            seen[argmax(&[1.0, 3.0, 3.0], Ties::Random, &mut rng)] += 1;
        }
        assert_eq!(seen[0], 0);
        assert!(seen[1] > 100 && seen[2] > 100, "{seen:?}");
    }
}
