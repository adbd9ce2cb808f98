//! Argmax over actions with ties broken as docs/algorithms.md §4 says.

use rand::Rng;

/// How ties in an argmax are broken (docs/algorithms.md §4).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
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
