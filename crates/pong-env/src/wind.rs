//! The wind of docs/game.md §1.8: the random numbers only the env holds, and the processes
//! that turn them into a wind.
//!
//! An episode's noise is a counter-based stream: draw `i` is SplitMix64's output for counter
//! `key + (i + 1)·γ`, so that the draws of frame `t` (`3t`, `3t + 1`, `3t + 2`) are known
//! without playing the frames before, in any language. The generator is written out here
//! rather than taken from a crate because its exact output is part of the game's contract
//! (docs/game.md gives the same lines): a crate's change of algorithm must not change a game.
//!
//! Planners never see an episode's [`Noise`]: [`crate::Game::step`] moves the wind by its
//! expectation, and [`crate::Game::step_sampled`] draws it from the caller's own generator.

use crate::config::{EnvConfig, WindProcess};

/// SplitMix64's increment, `⌊2⁶⁴/φ⌋`.
const GAMMA: u64 = 0x9E37_79B9_7F4A_7C15;
/// Mixed into an episode seed to make its noise key, so that the key differs from the seed
/// the starting state is drawn with.
const NOISE_SALT: u64 = 0x5749_4E44_0000_0001;
/// Draws each frame takes from the stream (gate, horizontal, vertical), whatever the process.
pub const DRAWS_PER_FRAME: u64 = 3;

/// SplitMix64's output function.
#[inline(always)]
fn mix(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The random numbers of one episode's wind: held by the env, never by an agent.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Noise {
    key: u64,
}

impl Noise {
    /// The noise of the episode with seed `seed` (its start is drawn from the same seed).
    pub fn of_episode(seed: u64) -> Noise {
        Noise {
            key: mix(seed ^ NOISE_SALT),
        }
    }

    /// Noise with key `key` (for `simulate` and tests: the same state under other winds).
    pub fn with_key(key: u64) -> Noise {
        Noise { key }
    }

    /// The key.
    pub fn key(&self) -> u64 {
        self.key
    }

    /// Draw `i` as 64 random bits.
    #[inline(always)]
    fn bits(&self, i: u64) -> u64 {
        mix(self.key.wrapping_add(i.wrapping_add(1).wrapping_mul(GAMMA)))
    }

    /// The three draws of frame `t`: a gate in [0, 1) and two kicks in [−1, 1).
    #[inline]
    pub fn frame(&self, t: u64) -> [f64; 3] {
        let i = t.wrapping_mul(DRAWS_PER_FRAME);
        [
            unit(self.bits(i)),
            signed(self.bits(i + 1)),
            signed(self.bits(i + 2)),
        ]
    }
}

/// 64 random bits as a number in [0, 1): the top 53 bits times 2⁻⁵³ (exact).
#[inline(always)]
pub fn unit(bits: u64) -> f64 {
    (bits >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// 64 random bits as a number in [−1, 1): the top 53 bits times 2⁻⁵², minus 1 (exact).
#[inline(always)]
pub fn signed(bits: u64) -> f64 {
    (bits >> 11) as f64 * (1.0 / (1u64 << 52) as f64) - 1.0
}

/// The constants of a game's wind process.
#[derive(Clone, Copy, Debug)]
pub(crate) struct WindLaw {
    process: WindProcess,
    /// Gust probability or decay rate per frame.
    change: f64,
    /// What the wind keeps of itself in expectation each frame: `1 − change`.
    keep: f64,
    /// Kick sizes, horizontal and vertical: a kick is `amp · u`, `u` uniform in [−1, 1).
    amp: [f64; 2],
}

impl WindLaw {
    /// The law of `cfg`'s wind, `None` without wind.
    pub fn of(cfg: &EnvConfig) -> Option<WindLaw> {
        if !cfg.is_windy() {
            return None;
        }
        let keep = 1.0 - cfg.wind_change;
        // A uniform on [−1, 1) has variance 1/3: gusts `√3·σ·u` have standard deviation σ, and
        // so has the walk `w ← keep·w + σ·√(3·(1 − keep²))·u` once stationary.
        let scale = match cfg.wind_process {
            WindProcess::Gusts => 3.0f64.sqrt(),
            WindProcess::MeanReverting => (3.0 * (1.0 - keep * keep)).sqrt(),
        };
        Some(WindLaw {
            process: cfg.wind_process,
            change: cfg.wind_change,
            keep,
            amp: [cfg.wind * scale, cfg.wind_vertical * scale],
        })
    }

    /// The next wind from `w` given frame draws `d` (gate, horizontal, vertical kicks). A
    /// component whose strength is 0 stays exactly 0.
    #[inline]
    pub fn next(&self, w: [f64; 2], d: [f64; 3]) -> [f64; 2] {
        let mut out = w;
        for k in 0..2 {
            if self.amp[k] == 0.0 {
                continue;
            }
            out[k] = match self.process {
                WindProcess::Gusts if d[0] < self.change => self.amp[k] * d[1 + k],
                WindProcess::Gusts => w[k],
                WindProcess::MeanReverting => self.keep * w[k] + self.amp[k] * d[1 + k],
            };
        }
        out
    }

    /// The next wind's expectation from `w`: both processes keep `1 − wind_change` of it.
    #[inline]
    pub fn expected(&self, w: [f64; 2]) -> [f64; 2] {
        [self.keep * w[0], self.keep * w[1]]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splitmix_matches_its_published_sequence() {
        // SplitMix64 seeded with 0 (Vigna's reference splitmix64.c): its first outputs.
        let n = Noise::with_key(0);
        assert_eq!(n.bits(0), 0xE220_A839_7B1D_CDAF);
        assert_eq!(n.bits(1), 0x6E78_9E6A_A1B9_65F4);
        assert_eq!(n.bits(2), 0x06C4_5D18_8009_454F);
    }

    #[test]
    fn draws_are_in_range_and_frames_apart() {
        let n = Noise::of_episode(7);
        let mut gates = 0.0;
        for t in 0..2000 {
            let [g, x, y] = n.frame(t);
            assert!(
                (0.0..1.0).contains(&g) && (-1.0..1.0).contains(&x) && (-1.0..1.0).contains(&y)
            );
            gates += g;
        }
        assert!((gates / 2000.0 - 0.5).abs() < 0.05);
        assert_ne!(Noise::of_episode(7).frame(0), Noise::of_episode(8).frame(0));
        assert_eq!(n.frame(5)[0], unit(n.bits(15)));
    }

    #[test]
    fn stationary_spread_is_the_strength() {
        for process in [WindProcess::Gusts, WindProcess::MeanReverting] {
            let cfg = EnvConfig {
                wind: 0.5,
                wind_process: process,
                wind_change: 0.1,
                ..EnvConfig::small()
            };
            let law = WindLaw::of(&cfg).unwrap();
            let n = Noise::of_episode(1);
            let (mut w, mut sum2, mut count) = ([0.0, 0.0], 0.0, 0.0);
            for t in 0..200_000 {
                w = law.next(w, n.frame(t));
                if t > 1000 {
                    sum2 += w[0] * w[0];
                    count += 1.0;
                }
                assert_eq!(w[1], 0.0);
            }
            let sd = (sum2 / count).sqrt();
            assert!((sd - 0.5).abs() < 0.03, "{process:?}: sd {sd}");
        }
    }
}
