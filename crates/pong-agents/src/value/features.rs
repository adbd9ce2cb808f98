//! What a network reads from a game state: the observation of docs/game.md §1.5, the observation
//! with each ball's next floor contact computed from it, or the general recipe's inputs for any
//! game of the family, with or without the assignment of balls to rackets ([`super::general`]).

use super::general::{self, Slots};
use pong_env::{Game, State};
use serde::{Deserialize, Serialize};

/// What a network reads from a state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Features {
    /// The observation of docs/game.md §1.5.
    #[default]
    Obs,
    /// The observation, then for each ball its next floor contact relative to each racket
    /// (`x_land − c_i`, px) and how far a racket can travel until then (`steps · racket_speed`,
    /// px, at most `W`): the improved fail-state network's inputs.
    Landing,
    /// The general recipe's inputs ([`super::general`]), for games with at most these many
    /// balls and rackets; already scaled (their bounds are [0, 1]).
    General(Slots),
    /// The general inputs, then the best assignment of balls to rackets
    /// ([`super::general::write_plan`]); already scaled.
    Plan(Slots),
}

impl Features {
    /// The name kept in checkpoint metadata (`features`): `obs`, `landing`, or `general-bBrM`
    /// (B ball slots, M racket slots).
    pub fn name(self) -> String {
        match self {
            Features::Obs => "obs".into(),
            Features::Landing => "landing".into(),
            Features::General(s) => format!("general-b{}r{}", s.balls, s.rackets),
            Features::Plan(s) => format!("plan-b{}r{}", s.balls, s.rackets),
        }
    }

    /// The ball and racket slots of general or plan features (`None`: one game's own inputs).
    pub fn slots(self) -> Option<Slots> {
        match self {
            Features::General(s) | Features::Plan(s) => Some(s),
            _ => None,
        }
    }

    /// The inverse of [`Features::name`].
    pub fn parse(text: &str) -> Option<Self> {
        match text {
            "obs" => Some(Features::Obs),
            "landing" => Some(Features::Landing),
            _ => {
                let (make, rest): (fn(Slots) -> Features, _) =
                    if let Some(rest) = text.strip_prefix("general-b") {
                        (Features::General, rest)
                    } else {
                        (Features::Plan, text.strip_prefix("plan-b")?)
                    };
                let (b, m) = rest.split_once('r')?;
                let slots = Slots {
                    balls: b.parse().ok()?,
                    rackets: m.parse().ok()?,
                };
                let ok = (1..=pong_env::MAX_BALLS).contains(&slots.balls)
                    && (1..=pong_env::MAX_RACKETS).contains(&slots.rackets);
                ok.then_some(make(slots))
            }
        }
    }

    /// Whether these features can describe `game` (general features: it has no more balls and
    /// rackets than their slots).
    pub fn serves(self, game: &Game) -> bool {
        self.slots().is_none_or(|s| s.fit(game.config()))
    }

    /// Inputs a net reading these features of `game` takes.
    pub fn len(self, game: &Game) -> usize {
        match self {
            Features::Obs => game.obs_len(),
            Features::Landing => game.obs_len() + game.n_balls() * (game.n_rackets() + 1),
            Features::General(s) => s.len(),
            Features::Plan(s) => s.len() + s.plan_len(),
        }
    }

    /// Bounds of every input, for min-max scaling.
    pub fn bounds(self, game: &Game) -> (Vec<f32>, Vec<f32>) {
        if self.slots().is_some() {
            let n = self.len(game);
            return (vec![0.0; n], vec![1.0; n]);
        }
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
        match self {
            Features::General(slots) => return general::write(game, slots, s, out),
            Features::Plan(slots) => return general::write_plan(game, slots, s, out),
            _ => {}
        }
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A ball falling straight down at x = 350 from y = 162 (vy = 5) meets the floor
    /// (y ≥ 175) on its 3rd step; the racket at 190 can travel 3 · 10 px by then.
    #[test]
    fn landing_features_by_hand() {
        let game = Game::new(pong_env::EnvConfig::small()).unwrap();
        let mut s = game.reset(0);
        s.balls[0] = pong_env::Ball::new(350.0, 162.0, 0.0, 5.0);
        s.rackets[0] = 190.0;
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
        let general = Features::General(Slots {
            balls: 3,
            rackets: 2,
        });
        assert_eq!(general.name(), "general-b3r2");
        for bad in ["general-b0r1", "general-b3", "general-bxr1", "general-b9r1"] {
            assert_eq!(Features::parse(bad), None, "{bad}");
        }
        let plan = Features::Plan(Slots {
            balls: 2,
            rackets: 1,
        });
        assert_eq!(plan.name(), "plan-b2r1");
        for f in [Features::Obs, Features::Landing, general, plan] {
            assert_eq!(Features::parse(&f.name()), Some(f));
        }
        assert_eq!(Features::Obs.len(&game), o);
    }
}
