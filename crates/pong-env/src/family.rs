//! A family of games: ranges for the parameters of [`EnvConfig`], from which configs are drawn
//! (the general recipe trains one network on a family and is evaluated on configs it never saw).
//!
//! Every parameter is an integer drawn uniformly from its inclusive range, so that every game
//! of the family keeps the exact integer arithmetic of docs/game.md §1.2. `vx_max` gives
//! `vx_range = [−vx_max, vx_max]`; `vy_max` gives `vy_range = [vy_min, vy_max]`. A draw that does
//! not make a valid config (two rackets wider than the box, say) is drawn again.

use crate::config::{fold_line, one_line, path_error, ConfigError, EnvConfig};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;
use serde::{Deserialize, Serialize};

/// Inclusive ranges of every parameter (docs/experiments.md, `beyond.family`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct EnvFamily {
    /// Box width, px.
    pub width: [i64; 2],
    /// Box height, px.
    pub height: [i64; 2],
    /// Racket width, px.
    pub racket_width: [i64; 2],
    /// Racket speed, px per frame.
    pub racket_speed: [i64; 2],
    /// Ball radius, px.
    pub ball_radius: [i64; 2],
    /// Largest |vx| at the start: `vx_range = [−vx_max, vx_max]`.
    pub vx_max: [i64; 2],
    /// Largest upward speed at the start: `vy_range = [vy_min, vy_max]`.
    pub vy_max: [i64; 2],
    /// Smallest upward speed at the start.
    pub vy_min: i64,
    /// Number of balls.
    pub balls: [i64; 2],
    /// Number of rackets.
    pub rackets: [i64; 2],
    /// Hit cap of every game.
    pub hit_cap: u64,
    /// Step cap of every game.
    pub max_steps: u64,
}

impl Default for EnvFamily {
    /// `width` 300–1 000, `height` 150–800, `racket_width` 40–150, `racket_speed` 6–14,
    /// `ball_radius` 5, `vx_range` up to ±3…±7, `vy_range` [1, 2…7], 1–3 balls, 1–2 rackets.
    fn default() -> Self {
        EnvFamily {
            width: [300, 1000],
            height: [150, 800],
            racket_width: [40, 150],
            racket_speed: [6, 14],
            ball_radius: [5, 5],
            vx_max: [3, 7],
            vy_max: [2, 7],
            vy_min: 1,
            balls: [1, 3],
            rackets: [1, 2],
            hit_cap: 15,
            max_steps: 100_000,
        }
    }
}

/// Most draws tried for one valid config.
const MAX_DRAWS: usize = 10_000;

impl EnvFamily {
    /// The family named by `--env-family`: `default`, or a TOML file of ranges (fields it does
    /// not give keep the default's).
    pub fn from_arg(arg: &str) -> Result<Self, ConfigError> {
        if arg == "default" {
            return Ok(Self::default());
        }
        let text = std::fs::read_to_string(arg)
            .map_err(|e| ConfigError::Parse(format!("{}: cannot read: {e}", fold_line(arg))))?;
        Self::from_toml_str(&text).map_err(|e| match e {
            ConfigError::Parse(m) => ConfigError::Parse(format!("{}: {m}", fold_line(arg))),
            other => other,
        })
    }

    /// A family from a TOML document of ranges.
    pub fn from_toml_str(text: &str) -> Result<Self, ConfigError> {
        let de = toml::Deserializer::parse(text).map_err(|e| ConfigError::Parse(one_line(&e)))?;
        let fam: EnvFamily = serde_path_to_error::deserialize(de).map_err(path_error)?;
        fam.validate()?;
        Ok(fam)
    }

    /// The ranges are ordered and some config of the family is valid.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let ranges: [(&'static str, [i64; 2], i64); 10] = [
            ("width", self.width, 1),
            ("height", self.height, 1),
            ("racket_width", self.racket_width, 1),
            ("racket_speed", self.racket_speed, 1),
            ("ball_radius", self.ball_radius, 1),
            ("vx_max", self.vx_max, 0),
            ("vy_max", self.vy_max, 1),
            ("balls", self.balls, 1),
            ("rackets", self.rackets, 1),
            ("vy_min", [self.vy_min, self.vy_min], 1),
        ];
        for (field, [lo, hi], least) in ranges {
            if lo > hi {
                return Err(ConfigError::Invalid {
                    field,
                    reason: format!("empty range [{lo}, {hi}]"),
                });
            }
            if lo < least {
                return Err(ConfigError::Invalid {
                    field,
                    reason: format!("must be at least {least}, got {lo}"),
                });
            }
            if hi > 1_000_000 {
                return Err(ConfigError::Invalid {
                    field,
                    reason: format!("must be at most 1000000, got {hi}"),
                });
            }
        }
        if self.vy_min > self.vy_max[0] {
            return Err(ConfigError::Invalid {
                field: "vy_min",
                reason: format!(
                    "must be at most vy_max's lower end {}, got {}",
                    self.vy_max[0], self.vy_min
                ),
            });
        }
        // Some draw must succeed: the most permissive corner of the ranges.
        self.corner().validate()
    }

    /// The config drawn with `seed` (the same seed, the same config).
    pub fn sample(&self, seed: u64) -> EnvConfig {
        let mut rng = Pcg64Mcg::seed_from_u64(seed ^ 0x6a09_e667_f3bc_c908);
        let mut pick = |[lo, hi]: [i64; 2]| rng.random_range(lo..=hi);
        for _ in 0..MAX_DRAWS {
            let vx = pick(self.vx_max);
            let cfg = EnvConfig {
                width: pick(self.width) as f64,
                height: pick(self.height) as f64,
                rackets: pick(self.rackets) as usize,
                racket_width: pick(self.racket_width) as f64,
                racket_speed: pick(self.racket_speed) as f64,
                balls: pick(self.balls) as usize,
                ball_radius: pick(self.ball_radius) as f64,
                vx_range: [-vx, vx],
                vy_range: [self.vy_min, pick(self.vy_max)],
                hit_cap: self.hit_cap,
                max_steps: self.max_steps,
                ..EnvConfig::small()
            };
            if cfg.validate().is_ok() {
                return cfg;
            }
        }
        // `validate` checked that the permissive corner is valid; reaching here means the
        // ranges make valid draws very rare.
        self.corner()
    }

    /// The most permissive config of the family: the largest box, the narrowest and slowest
    /// rackets, the fewest balls and rackets, the slowest balls.
    fn corner(&self) -> EnvConfig {
        EnvConfig {
            width: self.width[1] as f64,
            height: self.height[1] as f64,
            rackets: self.rackets[0] as usize,
            racket_width: self.racket_width[0] as f64,
            racket_speed: self.racket_speed[0] as f64,
            balls: self.balls[0] as usize,
            ball_radius: self.ball_radius[0] as f64,
            vx_range: [-self.vx_max[0], self.vx_max[0]],
            vy_range: [self.vy_min, self.vy_max[0]],
            hit_cap: self.hit_cap,
            max_steps: self.max_steps,
            ..EnvConfig::small()
        }
    }

    /// The most balls and rackets a game of the family has.
    pub fn max_counts(&self) -> (usize, usize) {
        (self.balls[1] as usize, self.rackets[1] as usize)
    }

    /// Whether `cfg` lies inside every range of the family.
    pub fn contains(&self, cfg: &EnvConfig) -> bool {
        let within =
            |v: f64, [lo, hi]: [i64; 2]| v.fract() == 0.0 && v >= lo as f64 && v <= hi as f64;
        within(cfg.width, self.width)
            && within(cfg.height, self.height)
            && within(cfg.racket_width, self.racket_width)
            && within(cfg.racket_speed, self.racket_speed)
            && within(cfg.ball_radius, self.ball_radius)
            && within(cfg.balls as f64, self.balls)
            && within(cfg.rackets as f64, self.rackets)
            && cfg.vx_range[0] == -cfg.vx_range[1]
            && within(cfg.vx_range[1] as f64, self.vx_max)
            && cfg.vy_range[0] == self.vy_min
            && within(cfg.vy_range[1] as f64, self.vy_max)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_are_valid_inside_the_ranges_and_repeatable() {
        let fam = EnvFamily::default();
        fam.validate().unwrap();
        let mut balls = [0; 4];
        let mut rackets = [0; 3];
        for seed in 0..500 {
            let c = fam.sample(seed);
            c.validate().unwrap();
            assert!(fam.contains(&c), "{c:?}");
            assert_eq!(c, fam.sample(seed));
            balls[c.balls] += 1;
            rackets[c.rackets] += 1;
        }
        // Every count of balls and rackets is drawn.
        assert!(balls[1..].iter().all(|&n| n > 50), "{balls:?}");
        assert!(rackets[1..].iter().all(|&n| n > 100), "{rackets:?}");
        assert_ne!(fam.sample(1), fam.sample(2));
    }

    #[test]
    fn files_give_other_ranges_and_bad_ones_name_their_field() {
        let fam = EnvFamily::from_toml_str("width = [400, 400]\nballs = [2, 2]").unwrap();
        let c = fam.sample(7);
        assert_eq!((c.width, c.balls), (400.0, 2));
        assert!(!fam.contains(&EnvConfig::small()));
        for (text, needle) in [
            ("width = [500, 400]", "width"),
            ("balls = [0, 2]", "balls"),
            ("speed = [1, 2]", "speed"),
            ("width = 400", "width"),
            ("racket_width = [900, 950]\nwidth = [300, 300]", "racket"),
        ] {
            let e = EnvFamily::from_toml_str(text).unwrap_err().to_string();
            assert!(e.contains(needle), "{text}: {e}");
        }
    }
}
