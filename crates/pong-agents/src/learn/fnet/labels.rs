//! Fail-state labels: the exact truth of docs/game.md §1.6, and the thesis's bootstrapped eq. 3.3.

use pong_env::{oracle, Game, State};

/// Joint racket positions a step the exhaustive labels may search.
pub const EXHAUSTIVE_CAP: usize = 20_000;

/// The exact fail-state label of a state: 1.0 iff some ball's next floor contact can no longer
/// be met (docs/game.md §1.6). Closed form with one racket and one ball; otherwise by exhaustive search
/// over joint racket positions ([`oracle::savable_exhaustive`]), after a cheap first try with
/// one ball (the zone rules playing it out on a copy: if they hit, it is savable); `None` where
/// the search outgrows [`EXHAUSTIVE_CAP`] positions a step.
pub fn exact_label(game: &Game, s: &State) -> Option<f32> {
    if game.n_rackets() == 1 && game.n_balls() == 1 {
        return oracle::savable(game, s).map(|ok| (!ok) as u8 as f32);
    }
    if game.n_balls() == 1 && oracle::zone_rules_hit(game, s, &mut Vec::new()) {
        return Some(0.0);
    }
    oracle::savable_exhaustive(game, s, EXHAUSTIVE_CAP).map(|ok| (!ok) as u8 as f32)
}

/// Eq. 3.3 for one state, from its successors: `alive[a]` is 1 where `T(s,a)` is not
/// terminated and `f_next[a]` is `F′(T(s,a))`. Returns 0 (not a fail state) iff some action
/// survives into a state scored below `threshold`, else 1.
pub fn eq33_label(alive: &[f32], f_next: &[f32], threshold: f32) -> f32 {
    let safe = alive
        .iter()
        .zip(f_next)
        .any(|(&a, &f)| a > 0.0 && f < threshold);
    (!safe) as u8 as f32
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::{Mlp, MlpShape, Output};
    use crate::value::ValueNet;
    use pong_env::{Ball, EnvConfig};

    #[test]
    fn exact_labels_of_hand_made_states() {
        let game = Game::new(EnvConfig::small()).unwrap();
        let mut s = game.reset(0);
        s.rackets[0] = 190.0;
        // One frame from a miss: the racket reaches 200 at best, the ball lands at 231.
        s.balls[0] = Ball::new(231.0, 172.0, 0.0, 5.0);
        assert_eq!(exact_label(&game, &s), Some(1.0));
        s.balls[0].x = 230.0;
        assert_eq!(exact_label(&game, &s), Some(0.0));
        // A ball far from a fast racket with time to spare.
        s.balls[0] = Ball::new(10.0, 20.0, 0.0, 2.0);
        assert_eq!(exact_label(&game, &s), Some(0.0));
        // Two rackets: by search. Racket 0 cannot reach a ball one frame away at 231 (it gets
        // to 200 at best), but racket 1 at 270 can (260, within w/2 + r = 30); at 100 and 380
        // neither can.
        let double = Game::new(EnvConfig::double()).unwrap();
        let mut t = double.reset(0);
        t.balls[0] = Ball::new(231.0, 172.0, 0.0, 5.0);
        t.rackets[..2].copy_from_slice(&[190.0, 270.0]);
        assert_eq!(exact_label(&double, &t), Some(0.0));
        t.rackets[..2].copy_from_slice(&[100.0, 380.0]);
        assert_eq!(exact_label(&double, &t), Some(1.0));
    }

    /// Eq. 3.3 on a tiny hand-made set, through a target net that calls everything safe
    /// (bias −10 on the sigmoid): a state is a fail state iff every action terminates.
    #[test]
    fn eq_3_3_labels_through_a_safe_target() {
        let game = Game::new(EnvConfig::small()).unwrap();
        let mut s = game.reset(0);
        s.rackets[0] = 190.0;
        s.balls[0] = Ball::new(300.0, 172.0, 0.0, 5.0); // every action misses now
        let mut far = s;
        far.balls[0].y = 100.0; // no action terminates
        let shape = MlpShape {
            input: 5,
            hidden: vec![4],
            output: 1,
            out: Output::Sigmoid,
        };
        let mut net = Mlp::new(shape, 0);
        net.update(|p| p.iter_mut().for_each(|v| *v = 0.0));
        let out_bias = net.n_layers() - 1;
        let (w, b) = (net.weight_out_in(out_bias), vec![-10.0]);
        net.set_layer(out_bias, &w, &b);
        let (lo, hi) = game.obs_bounds();
        let mut target = ValueNet::new(net, lo, hi, 4);
        let label = |st: &State, t: &mut ValueNet| {
            let (mut alive, mut f) = ([0.0f32; 3], [0.0f32; 3]);
            for a in 0..3 {
                let mut s2 = *st;
                alive[a] = (!game.step(&mut s2, a).terminated) as u8 as f32;
                f[a] = t.value(&game, &s2);
            }
            eq33_label(&alive, &f, 0.5)
        };
        assert_eq!(label(&s, &mut target), 1.0);
        assert_eq!(label(&far, &mut target), 0.0);
    }
}
