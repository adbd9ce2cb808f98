//! The value of a search leaf: nothing, a value network, or a cheap stand-in.

use crate::value::ValueNet;
use pong_env::{Game, State};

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
