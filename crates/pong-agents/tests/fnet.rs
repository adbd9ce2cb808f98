//! The fail-state network with hindsight labels learns the exact fail states of single pong.

use pong_agents::learn::fnet::{self, ThresholdRule};
use pong_agents::{Features, FnetConfig, ValueNet};
use pong_env::{EnvConfig, Game};

fn auc(features: Features, seed: u64) -> f64 {
    let env = EnvConfig::small();
    let cfg = FnetConfig {
        episodes: 150,
        seed,
        features,
        hindsight: true,
        ..FnetConfig::default()
    };
    let out = fnet::train(&env, &cfg, None, &mut |_| {}).unwrap();
    let game = Game::new(env).unwrap();
    let f = ValueNet::with_features(out.net, &game, features, 1);
    fnet::measure(&game, None, &f, 2_000, 4_000, ThresholdRule::Youden).auc
}

/// Seed 0 is one where the thesis's labels (eq. 3.3 alone) run away to "everything fails"
/// (`pongsearch train fnet --env small`, with the observation or the landing features; the
/// fnet report gives the AUCs): hindsight labels must learn the fail states all the same.
#[test]
fn hindsight_labels_learn_the_fail_states() {
    for features in [Features::Obs, Features::Landing] {
        let a = auc(features, 0);
        assert!(a > 0.95, "{features:?}: AUC {a}");
    }
}
