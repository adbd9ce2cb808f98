//! Fail-state pruning: removing the actions whose successor the fail-state network calls
//! doomed.

use super::Meter;
use crate::value::ValueNet;
use pong_env::{Game, State};

/// Fail-state pruning (docs/algorithms.md §3.3, thesis algorithm 8's `a ← F(s)`): the actions whose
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

    /// What one F evaluation costs, in simulated frames.
    pub fn cost(&self) -> u64 {
        self.f.cost()
    }

    /// Whether F calls the successor `s` a fail state (or it `terminated`): the action into it
    /// would be pruned.
    /// The evaluation is counted in `meter`.
    pub fn flags(&mut self, game: &Game, s: &State, terminated: bool, meter: &mut Meter) -> bool {
        if terminated {
            return true;
        }
        meter.evals(1, self.f.cost());
        self.f.value(game, s) >= self.threshold
    }

    /// Which of the successors `succ` (with their `terminated` flags) to keep, into `keep`;
    /// returns how many are kept (all of them if F would remove every one). The evaluations are
    /// counted in `meter`.
    pub fn keep(
        &mut self,
        game: &Game,
        succ: &[State],
        terminated: &[bool],
        keep: &mut [bool],
        meter: &mut Meter,
    ) -> usize {
        let n = succ.len();
        meter.evals(n as u64, self.f.cost());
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
