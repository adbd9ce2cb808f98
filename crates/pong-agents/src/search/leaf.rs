//! The value of a search leaf: nothing, a value network, a cheap stand-in, or any value
//! function of the user's ([`LeafValue`]: a network, a closure, a heuristic), batched.

use crate::value::{PixelNet, ValueNet};
use pong_env::{Game, State};
use std::fmt;

/// A value function a search can use at its leaves: `V` of several states at once (a network
/// evaluates a batch in one pass). Searches call it from one thread; each worker thread has
/// its own copy ([`LeafValue::box_clone`]).
pub trait LeafValue: Send + Sync + fmt::Debug {
    /// `V` of `states` into `out` (the same length).
    fn values(&mut self, game: &Game, states: &[State], out: &mut [f32]);
    /// A copy of this value function, for another agent.
    fn box_clone(&self) -> Box<dyn LeafValue>;
    /// What valuing one state costs a search's budget, in simulated frames (one unless said).
    fn cost(&self) -> u64 {
        1
    }
}

impl Clone for Box<dyn LeafValue> {
    fn clone(&self) -> Self {
        self.box_clone()
    }
}

/// A [`LeafValue`] of a closure `V(game, s)`.
#[derive(Clone)]
pub struct FnLeaf<F>(pub F);

impl<F> fmt::Debug for FnLeaf<F> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("FnLeaf")
    }
}

impl<F> LeafValue for FnLeaf<F>
where
    F: Fn(&Game, &State) -> f32 + Clone + Send + Sync + 'static,
{
    fn values(&mut self, game: &Game, states: &[State], out: &mut [f32]) {
        for (o, s) in out.iter_mut().zip(states) {
            *o = (self.0)(game, s);
        }
    }
    fn box_clone(&self) -> Box<dyn LeafValue> {
        Box::new(self.clone())
    }
}

/// A net over the state's picture as a leaf ([`Leaf::Custom`]): its forward pass dwarfs a
/// dynamic call, and it is charged its cost like any net.
impl LeafValue for PixelNet {
    fn values(&mut self, game: &Game, states: &[State], out: &mut [f32]) {
        PixelNet::values(self, game, states, out)
    }
    fn box_clone(&self) -> Box<dyn LeafValue> {
        Box::new(self.clone())
    }
    fn cost(&self) -> u64 {
        PixelNet::cost(self)
    }
}

/// The value of a search leaf. The built-in values are variants so that the searches' hot
/// loops call them without dynamic dispatch; [`Leaf::Custom`] takes any other.
#[derive(Clone, Debug)]
pub enum Leaf {
    /// No estimate: 0.
    Zero,
    /// A trained value network.
    Dvn(Box<ValueNet>),
    /// `−|c − x|/W` for the first racket and ball: a cheap stand-in for benchmarks.
    Trivial,
    /// Any other value function.
    Custom(Box<dyn LeafValue>),
}

impl Leaf {
    /// A leaf valued by the closure `v(game, s)`.
    pub fn from_fn<F>(v: F) -> Leaf
    where
        F: Fn(&Game, &State) -> f32 + Clone + Send + Sync + 'static,
    {
        Leaf::Custom(Box::new(FnLeaf(v)))
    }

    /// Whether the leaf is valued at all (every variant but [`Leaf::Zero`]): only then does a
    /// search evaluate it, and count and charge the evaluation.
    #[inline]
    pub fn evaluates(&self) -> bool {
        !matches!(self, Leaf::Zero)
    }

    /// What valuing one state costs, in simulated frames: the network's cost
    /// ([`ValueNet::cost`]), one frame for the stand-in, nothing for [`Leaf::Zero`].
    pub fn cost(&self) -> u64 {
        match self {
            Leaf::Zero => 0,
            Leaf::Dvn(v) => v.cost(),
            Leaf::Trivial => 1,
            Leaf::Custom(v) => v.cost(),
        }
    }

    /// `V(s)`.
    #[inline]
    pub fn value(&mut self, game: &Game, s: &State) -> f32 {
        match self {
            Leaf::Zero => 0.0,
            Leaf::Dvn(v) => v.value(game, s),
            Leaf::Trivial => -((s.rackets[0] - s.balls[0].x).abs() / game.config().width) as f32,
            Leaf::Custom(v) => {
                let mut out = [0.0];
                v.values(game, std::slice::from_ref(s), &mut out);
                out[0]
            }
        }
    }
    /// `V` of several states into `out`, batched where the leaf is a network.
    pub fn values(&mut self, game: &Game, states: &[State], out: &mut [f32]) {
        match self {
            Leaf::Dvn(v) => v.values(game, states, out),
            Leaf::Custom(v) => v.values(game, states, out),
            _ => {
                for (o, s) in out.iter_mut().zip(states) {
                    *o = self.value(game, s);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_closure_leaf_values_each_state_and_batches_alike() {
        let (game, s) = crate::search::falling_ball(100.0, 50.0);
        let mut leaf = Leaf::from_fn(|_: &Game, s: &State| s.balls[0].y as f32);
        let mut t = s;
        t.balls[0].y = 70.0;
        let mut out = [0.0; 2];
        leaf.values(&game, &[s, t], &mut out);
        assert_eq!(out, [50.0, 70.0]);
        assert_eq!(leaf.clone().value(&game, &t), 70.0);
    }
}
