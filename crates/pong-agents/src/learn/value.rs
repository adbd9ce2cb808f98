//! A value network bound to its observation scaling, and the greedy one-step policy on it.

use crate::nn::{Checkpoint, Mlp, Workspace};
use pong_env::{Game, State, MAX_ACTIONS};
use rand::Rng;

/// What a network reads from a state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Features {
    /// The observation of SPEC §1.5.
    #[default]
    Obs,
    /// The observation, then for each ball its next floor contact relative to each racket
    /// (`x_land − c_i`, px) and how far a racket can travel until then (`steps · racket_speed`,
    /// px, at most `W`): the improved fail-state network's inputs.
    Landing,
}

impl Features {
    /// The name kept in checkpoint metadata (`features`).
    pub fn name(self) -> &'static str {
        match self {
            Features::Obs => "obs",
            Features::Landing => "landing",
        }
    }

    /// The inverse of [`Features::name`].
    pub fn parse(text: &str) -> Option<Self> {
        match text {
            "obs" => Some(Features::Obs),
            "landing" => Some(Features::Landing),
            _ => None,
        }
    }

    /// Inputs a net reading these features of `game` takes.
    pub fn len(self, game: &Game) -> usize {
        game.obs_len()
            + match self {
                Features::Obs => 0,
                Features::Landing => game.n_balls() * (game.n_rackets() + 1),
            }
    }

    /// Bounds of every input, for min-max scaling.
    pub fn bounds(self, game: &Game) -> (Vec<f32>, Vec<f32>) {
        let (mut lo, mut hi) = game.obs_bounds();
        if self == Features::Landing {
            let w = game.config().width as f32;
            for _ in 0..game.n_balls() {
                for _ in 0..game.n_rackets() {
                    lo.push(-w);
                    hi.push(w);
                }
                lo.push(0.0);
                hi.push(w);
            }
        }
        (lo, hi)
    }

    /// Writes the raw (unscaled) features of `s` into `out` (`len(game)` values).
    #[inline]
    pub fn write(self, game: &Game, s: &State, out: &mut [f32]) {
        let o = game.obs_len();
        game.observe(s, &mut out[..o]);
        if self == Features::Landing {
            let cfg = game.config();
            let mut k = o;
            for b in &s.balls[..game.n_balls()] {
                let landing = pong_env::oracle::landing(game, b);
                for &c in &s.rackets[..game.n_rackets()] {
                    out[k] = landing.map_or(0.0, |l| (l.x - c) as f32);
                    k += 1;
                }
                out[k] = landing.map_or(cfg.width, |l| {
                    (l.steps as f64 * cfg.racket_speed).min(cfg.width)
                }) as f32;
                k += 1;
            }
        }
    }
}

/// Scales raw observations with fixed bounds and evaluates a net on them.
#[derive(Clone, Debug)]
pub struct ValueNet {
    /// The net.
    pub net: Mlp,
    /// What it reads.
    pub features: Features,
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
            features: Features::Obs,
            succ: Vec::new(),
        }
    }

    /// A net reading `features` of `game`, scaled with their bounds.
    pub fn with_features(net: Mlp, game: &Game, features: Features, batch: usize) -> Self {
        let (lo, hi) = features.bounds(game);
        ValueNet {
            features,
            ..Self::new(net, lo, hi, batch)
        }
    }

    /// The net of a checkpoint with the checkpoint's scaling and features (metadata
    /// `features`; the observation when absent).
    pub fn from_checkpoint(c: &Checkpoint) -> Self {
        ValueNet {
            features: c.features(),
            ..Self::new(c.net.clone(), c.obs_lo.clone(), c.obs_hi.clone(), 1)
        }
    }

    /// Writes the scaled inputs of `s` into `out`.
    #[inline]
    pub fn scale(&self, game: &Game, s: &State, out: &mut [f32]) {
        self.features.write(game, s, out);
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
    match ties {
        Ties::First => {
            let best = scores.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            scores.iter().position(|&s| s == best).unwrap_or(0)
        }
        Ties::Random => {
            // The best score and how many share it, in one pass (NaNs never count, as with
            // `f32::max`).
            let (mut best, mut count) = (f32::NEG_INFINITY, 0usize);
            for &s in scores {
                if s > best {
                    (best, count) = (s, 1);
                } else if s == best {
                    count += 1;
                }
            }
            let count = count.max(1);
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

    /// A ball falling straight down at x = 350 from y = 162 (vy = 5) meets the floor
    /// (y ≥ 175) on its 3rd step; the racket at 190 can travel 3 · 10 px by then.
    #[test]
    fn landing_features_by_hand() {
        let (game, mut s) = crate::search::falling_ball(350.0, 162.0);
        let f = Features::Landing;
        let o = game.obs_len();
        assert_eq!(f.len(&game), o + 2);
        let mut out = vec![0.0; f.len(&game)];
        f.write(&game, &s, &mut out);
        let mut obs = vec![0.0; o];
        game.observe(&s, &mut obs);
        assert_eq!(&out[..o], &obs[..]);
        assert_eq!(out[o], 160.0);
        assert_eq!(out[o + 1], 30.0);
        // Far from the floor the racket's reach saturates at W.
        s.balls[0].y = 20.0;
        s.balls[0].vy = -1.0;
        f.write(&game, &s, &mut out);
        assert_eq!(out[o + 1], 380.0);
        let (lo, hi) = f.bounds(&game);
        assert_eq!((lo.len(), hi.len()), (o + 2, o + 2));
        assert!(lo.iter().zip(&hi).all(|(l, h)| l < h));
        // Names round-trip; a plain net reads the observation only.
        for f in [Features::Obs, Features::Landing] {
            assert_eq!(Features::parse(f.name()), Some(f));
        }
        assert_eq!(Features::Obs.len(&game), o);
    }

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
