//! Choosing the weights: greedy validation episodes on seeds `2^40 + j` (and, for a family,
//! configs drawn from those seeds), never the evaluation seeds.

use super::{GeneralConfig, GeneralTrainer, Source};
use crate::eval::play_episode;
use crate::learn::{capped_game, EvalPoint, EVAL_SEED_BASE};
use crate::nn::Mlp;
use crate::policy::{GreedyAgent, Ties};
use crate::value::{Features, ValueNet};
use rayon::prelude::*;

impl GeneralTrainer {
    /// Greedy validation of the online net; keeps the best weights.
    pub(super) fn validate(&mut self) {
        let net = self.online();
        let hits = validation_hits(
            &self.source,
            &net,
            self.features,
            &self.cfg,
            self.cfg.eval_episodes,
        );
        let episodes = self.episodes_done();
        let point = EvalPoint {
            episode: episodes,
            mean_hits: hits,
            frames: self.frames,
        };
        self.log.push_eval(point.clone(), &net);
        self.validated.push((point, net));
    }
}

/// Mean hits of the greedy policy of `net` (reward units, general `features`) over validation
/// episodes `0..episodes` of `source` (seeds `2^40 + j`).
pub fn validation_hits(
    source: &Source,
    net: &Mlp,
    features: Features,
    cfg: &GeneralConfig,
    episodes: u64,
) -> f64 {
    let total: u64 = (0..episodes)
        .into_par_iter()
        .map(|j| {
            let Ok(game) = capped_game(&source.validation_config(j), cfg.eval_hit_cap) else {
                return 0;
            };
            let v = ValueNet::with_features(net.clone(), &game, features, 1);
            let gamma = cfg.gamma_on(game.config());
            let mut agent = GreedyAgent::new(v, gamma, Ties::Random);
            play_episode(&game, &mut agent, EVAL_SEED_BASE + j).hits
        })
        .sum();
    total as f64 / episodes.max(1) as f64
}
