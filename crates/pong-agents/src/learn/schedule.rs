//! The exploration schedule of thesis eq. 3.2: `ε_{k+1} = ε_k − 1.5/E` while `ε_k > 0.05`,
//! then `0.05` (E = number of training episodes).

use serde::{Deserialize, Serialize};

/// Linear ε decay per episode (eq. 3.2).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpsilonSchedule {
    /// ε of the first episode (thesis: 1 on `small`, 0.8 on `large`).
    pub start: f64,
    /// Floor reached and kept (thesis: 0.05).
    pub end: f64,
    /// Total decrease per `episodes` episodes (thesis: 1.5, i.e. `ε −= 1.5/E` each episode).
    pub decay: f64,
}

impl EpsilonSchedule {
    /// ε of episode `k` (from 0) of `episodes`.
    pub fn epsilon(&self, k: u64, episodes: u64) -> f64 {
        let step = self.decay / episodes.max(1) as f64;
        let mut eps = self.start;
        for _ in 0..k {
            if eps > self.end {
                eps -= step;
            } else {
                break;
            }
        }
        if eps > self.end {
            eps
        } else {
            self.end
        }
    }

    /// The first episode whose ε is the floor.
    pub fn floor_episode(&self, episodes: u64) -> u64 {
        (0..=episodes)
            .find(|&k| self.epsilon(k, episodes) <= self.end)
            .unwrap_or(episodes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decays_linearly_to_the_floor() {
        let s = EpsilonSchedule {
            start: 1.0,
            end: 0.05,
            decay: 1.5,
        };
        assert_eq!(s.epsilon(0, 400), 1.0);
        assert!((s.epsilon(100, 400) - 0.625).abs() < 1e-12);
        // 0.95 / (1.5/400) = 253.3: episode 254 is the first at the floor.
        assert_eq!(s.floor_episode(400), 254);
        assert_eq!(s.epsilon(399, 400), 0.05);
    }
}
