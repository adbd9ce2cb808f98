//! The fail-state network F — thesis algorithm 5 (SPEC §3.3), the faithful version.
//!
//! States come from play with 80% uniformly random actions and 20% greedy-DVN actions (all
//! random when no DVN is given). Each frame, once the memory holds a batch, one gradient step
//! of binary cross-entropy on labels from eq. 3.3 through a target network: `s` is **not** a
//! fail state (label 0) iff some action leads to a non-terminated `T(s,a)` with `F′(T(s,a))`
//! below the decision threshold (0.5 while training); otherwise it is one (label 1). Every C
//! gradient steps `F′ ← F`.
//!
//! Measured against the truth: [`crate::learn::fnet::exact_label`] is exact (SPEC §1.6; closed
//! form for one racket and one ball, exhaustive search otherwise); held-out states from the same play distribution (other seeds) pick the
//! threshold that maximises TPR − FPR (validation set) and give AUC, precision and recall
//! (test set).

use crate::learn::dvn::DvnConfig;
use crate::learn::value::{greedy_action, Features, Ties, ValueNet};
use crate::learn::{training_game, EpisodeMetrics, Nets, RunLog};
use crate::nn::{loss, Mlp, Output};
use pong_env::{oracle, EnvConfig, Game, State};
use rand::{RngExt, SeedableRng};
use rand_pcg::Pcg64Mcg;

/// Seeds of the validation episodes (threshold choice): `VALIDATION_SEED_BASE + j`.
pub const VALIDATION_SEED_BASE: u64 = 1 << 41;
/// Seeds of the test episodes (AUC, precision, recall): `TEST_SEED_BASE + j`.
pub const TEST_SEED_BASE: u64 = 1 << 42;

/// Fraction of random actions while collecting states (thesis: 0.8).
pub const RANDOM_FRACTION: f64 = 0.8;

/// Joint racket positions a step the exhaustive labels may search.
pub const EXHAUSTIVE_CAP: usize = 20_000;

/// The exact fail-state label of a state: 1.0 iff some ball's next floor contact can no longer
/// be met (SPEC §1.6). Closed form with one racket and one ball; otherwise by exhaustive search over
/// joint racket positions ([`oracle::savable_exhaustive`]), after a cheap first try with one
/// ball (the zone rules playing it out on a copy: if they hit, it is savable); `None` where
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

/// Plays `episodes` episodes from seeds `base + j` with the collection policy and returns
/// every state met (the states before each action).
pub fn collect_states(
    game: &Game,
    dvn: Option<&ValueNet>,
    episodes: u64,
    base: u64,
    max_states: usize,
) -> Vec<State> {
    let mut out = Vec::new();
    let mut v = dvn.cloned();
    let mut rng = Pcg64Mcg::seed_from_u64(crate::agent::agent_seed(base));
    for j in 0..episodes {
        let mut s = game.reset(base + j);
        loop {
            out.push(s);
            if out.len() >= max_states {
                return out;
            }
            let a = act(game, &s, v.as_mut(), &mut rng);
            if game.step(&mut s, a).done() {
                break;
            }
        }
    }
    out
}

fn act(game: &Game, s: &State, dvn: Option<&mut ValueNet>, rng: &mut Pcg64Mcg) -> usize {
    match dvn {
        Some(v) if rng.random::<f64>() >= RANDOM_FRACTION => {
            greedy_action(game, s, v, 0.95, Ties::Random, rng)
        }
        _ => rng.random_range(0..game.n_actions()),
    }
}

/// What a fail-state training run produced.
#[derive(Clone, Debug)]
pub struct FnetOutcome {
    /// The trained network (sigmoid output).
    pub net: Mlp,
    /// What it reads.
    pub features: Features,
    /// One row per episode (`epsilon` holds the random-action fraction).
    pub metrics: Vec<EpisodeMetrics>,
    /// Frames played.
    pub frames: u64,
    /// Wall-clock seconds.
    pub wall_s: f64,
}

/// How F is trained beyond the thesis (all off: the faithful network).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Improvements {
    /// What F reads: the observation (thesis) or also the balls' landing points relative to
    /// the rackets.
    pub features: Features,
    /// Weight fail-state labels by the batch's ratio of safe to fail labels (class balancing;
    /// at most 100).
    pub balance: bool,
    /// Hindsight labels: a state from which the episode went on to hit every ball before any
    /// miss was saved by the actions played, so it is labelled safe whatever the target net
    /// says (eq. 3.3 labels the others).
    pub hindsight: bool,
}

impl Improvements {
    /// The improved network of `reproduce`: landing features and hindsight labels (class
    /// balancing hurts: the bootstrapped labels run away).
    pub fn improved() -> Self {
        Improvements {
            features: Features::Landing,
            balance: false,
            hindsight: true,
        }
    }
}

/// Trains F on `env` with the DVN's hyperparameters (`cfg`), the 20% greedy actions from `dvn`.
pub fn train(
    env: &EnvConfig,
    cfg: &DvnConfig,
    dvn: Option<&ValueNet>,
    improve: Improvements,
    on_episode: &mut dyn FnMut(&EpisodeMetrics),
) -> FnetOutcome {
    let game = training_game(env, cfg.hit_cap);
    let (d, k) = (improve.features.len(&game), game.n_actions());
    let mut nets = Nets::with_features(&game, cfg, 1, Output::Sigmoid, improve.features);
    let mut weights = vec![1.0f32; cfg.batch];
    let n = cfg.batch;
    let mut ws = nets.online.net.workspace(n);
    let mut target_ws = nets.target.workspace(n * k);
    let mut memory: Vec<State> = Vec::with_capacity(cfg.replay.min(1 << 20));
    let mut next = 0usize;
    // Hindsight: whether each stored state is proven safe, the frame it was stored at, and
    // this episode's states still waiting for their balls to be hit (slot, frame, balls).
    let mut proven: Vec<bool> = Vec::with_capacity(memory.capacity());
    let mut stored_at: Vec<u64> = Vec::with_capacity(memory.capacity());
    let mut waiting: Vec<(usize, u64, u32)> = Vec::new();
    let all_balls = (1u32 << game.n_balls()) - 1;
    let mut v = dvn.cloned();
    let mut rng = Pcg64Mcg::seed_from_u64(crate::agent::agent_seed(cfg.seed));
    let (mut x, mut succ) = (vec![0.0f32; n * d], vec![0.0f32; n * k * d]);
    let mut alive = vec![0.0f32; n * k];
    let mut known = vec![false; n];
    let (mut ft, mut p, mut t, mut dz) = (
        vec![0.0f32; n * k],
        vec![0.0f32; n],
        vec![0.0f32; n],
        vec![0.0f32; n],
    );
    let mut log = RunLog::new(
        &nets.online.net,
        &DvnConfig {
            eval_every: 0,
            ..cfg.clone()
        },
    );
    for ep in 0..cfg.episodes {
        let mut s = game.reset(cfg.seed.wrapping_add(ep));
        loop {
            let slot = if memory.len() < cfg.replay {
                memory.push(s);
                proven.push(false);
                stored_at.push(log.frames);
                memory.len() - 1
            } else {
                memory[next] = s;
                proven[next] = false;
                stored_at[next] = log.frames;
                next = (next + 1) % cfg.replay;
                (next + cfg.replay - 1) % cfg.replay
            };
            let a = act(&game, &s, v.as_mut(), &mut rng);
            let before = s;
            let st = game.step(&mut s, a);
            if improve.hindsight {
                waiting.push((slot, log.frames, all_balls));
                // A ball moving down before the step and up after it was hit at the floor.
                let hit = (0..game.n_balls())
                    .filter(|&i| before.balls[i].vy > 0.0 && s.balls[i].vy < 0.0)
                    .fold(0u32, |m, i| m | 1 << i);
                if hit != 0 && !st.terminated {
                    for w in waiting.iter_mut() {
                        w.2 &= !hit;
                        // (Unless the slot has been overwritten since.)
                        if w.2 == 0 && stored_at[w.0] == w.1 {
                            proven[w.0] = true;
                        }
                    }
                    waiting.retain(|w| w.2 != 0);
                }
                if st.done() {
                    waiting.clear();
                }
            }
            log.frames += 1;
            if memory.len() >= n {
                for (b, safe) in known.iter_mut().enumerate() {
                    let i = rng.random_range(0..memory.len());
                    *safe = improve.hindsight && proven[i];
                    let sb = memory[i];
                    nets.online.scale(&game, &sb, &mut x[b * d..(b + 1) * d]);
                    for a in 0..k {
                        let mut s2 = sb;
                        let st2 = game.step(&mut s2, a);
                        let j = b * k + a;
                        nets.online.scale(&game, &s2, &mut succ[j * d..(j + 1) * d]);
                        alive[j] = (!st2.terminated) as u8 as f32;
                    }
                }
                nets.target
                    .forward_batch(&succ, n * k, &mut target_ws, &mut ft);
                for b in 0..n {
                    t[b] = if known[b] {
                        0.0
                    } else {
                        eq33_label(&alive[b * k..(b + 1) * k], &ft[b * k..(b + 1) * k], 0.5)
                    };
                }
                nets.online.net.forward_batch(&x, n, &mut ws, &mut p);
                let l = if improve.balance {
                    let pos = t.iter().sum::<f32>();
                    let ratio = ((n as f32 - pos) / pos.max(1.0)).clamp(1.0, 100.0);
                    for (w, &tb) in weights.iter_mut().zip(&t) {
                        *w = 1.0 + (ratio - 1.0) * tb;
                    }
                    loss::bce_weighted(&p, &t, &weights, &mut dz)
                } else {
                    loss::bce(&p, &t, &mut dz)
                };
                nets.online.net.backward(&x, n, &dz, &mut ws);
                nets.step(&ws.grads, l, &mut log);
            }
            if st.done() {
                break;
            }
        }
        log.end_episode(
            ep,
            &s,
            RANDOM_FRACTION,
            &nets.online.net,
            |_| 0.0,
            on_episode,
        );
    }
    let out = log.finish(nets.online.net);
    FnetOutcome {
        net: out.last,
        features: improve.features,
        metrics: out.metrics,
        frames: out.frames,
        wall_s: out.wall_s,
    }
}

/// A point of a ROC curve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RocPoint {
    /// Scores at or above this are called fail states.
    pub threshold: f32,
    /// False-positive rate.
    pub fpr: f64,
    /// True-positive rate (recall).
    pub tpr: f64,
}

/// The ROC curve of `scores` against `labels` (1 = fail state), thresholds from high to low,
/// and its area (trapezoids).
pub fn roc(scores: &[f32], labels: &[f32]) -> (Vec<RocPoint>, f64) {
    let mut idx: Vec<usize> = (0..scores.len()).collect();
    idx.sort_by(|&a, &b| scores[b].total_cmp(&scores[a]));
    let pos = labels.iter().filter(|&&l| l > 0.5).count().max(1) as f64;
    let neg = labels.iter().filter(|&&l| l <= 0.5).count().max(1) as f64;
    let mut points = vec![RocPoint {
        threshold: f32::INFINITY,
        fpr: 0.0,
        tpr: 0.0,
    }];
    let (mut tp, mut fp) = (0.0, 0.0);
    let mut i = 0;
    while i < idx.len() {
        let th = scores[idx[i]];
        while i < idx.len() && scores[idx[i]] == th {
            if labels[idx[i]] > 0.5 {
                tp += 1.0;
            } else {
                fp += 1.0;
            }
            i += 1;
        }
        points.push(RocPoint {
            threshold: th,
            fpr: fp / neg,
            tpr: tp / pos,
        });
    }
    let auc = points
        .windows(2)
        .map(|w| (w[1].fpr - w[0].fpr) * (w[1].tpr + w[0].tpr) / 2.0)
        .sum();
    (points, auc)
}

/// The threshold maximising TPR − FPR (Youden's J).
pub fn best_threshold(points: &[RocPoint]) -> f32 {
    points
        .iter()
        .filter(|p| p.threshold.is_finite())
        .max_by(|a, b| (a.tpr - a.fpr).total_cmp(&(b.tpr - b.fpr)))
        .map(|p| p.threshold)
        .unwrap_or(0.5)
}

/// How F's decision threshold is chosen on the validation states.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ThresholdRule {
    /// Maximise TPR − FPR (the thesis's choice on the ROC curve).
    Youden,
    /// The lowest threshold whose precision is at least this (the most recall for that
    /// precision): pruning a savable ball is the costly mistake.
    MinPrecision(f64),
}

impl ThresholdRule {
    /// The threshold on a ROC curve of `positives` fail states among `total` states.
    pub fn pick(self, points: &[RocPoint], positives: usize, total: usize) -> f32 {
        match self {
            ThresholdRule::Youden => best_threshold(points),
            ThresholdRule::MinPrecision(p) => {
                let (pos, neg) = (positives as f64, (total - positives) as f64);
                points
                    .iter()
                    .filter(|q| q.threshold.is_finite() && q.tpr > 0.0)
                    .filter(|q| {
                        let (tp, fp) = (q.tpr * pos, q.fpr * neg);
                        tp / (tp + fp) >= p
                    })
                    .map(|q| q.threshold)
                    .fold(None, |m: Option<f32>, t| Some(m.map_or(t, |m| m.min(t))))
                    // No threshold is that precise: flag only the highest score.
                    .unwrap_or_else(|| {
                        points
                            .iter()
                            .find(|q| q.threshold.is_finite())
                            .map_or(1.0, |q| q.threshold)
                    })
            }
        }
    }
}

/// Precision and recall of "score ≥ threshold" against labels.
pub fn precision_recall(scores: &[f32], labels: &[f32], threshold: f32) -> (f64, f64) {
    let (mut tp, mut fp, mut fn_) = (0.0, 0.0, 0.0);
    for (&s, &l) in scores.iter().zip(labels) {
        match (s >= threshold, l > 0.5) {
            (true, true) => tp += 1.0,
            (true, false) => fp += 1.0,
            (false, true) => fn_ += 1.0,
            _ => {}
        }
    }
    let precision = if tp + fp > 0.0 { tp / (tp + fp) } else { 0.0 };
    let recall = if tp + fn_ > 0.0 { tp / (tp + fn_) } else { 0.0 };
    (precision, recall)
}

/// F's scores on `states`.
pub fn scores(game: &Game, f: &mut ValueNet, states: &[State]) -> Vec<f32> {
    states.iter().map(|s| f.value(game, s)).collect()
}

/// F measured against exact labels on held-out states.
#[derive(Clone, Debug)]
pub struct Measured {
    /// The test ROC curve.
    pub test_roc: Vec<RocPoint>,
    /// Area under it.
    pub auc: f64,
    /// The decision threshold, chosen on the validation states.
    pub threshold: f32,
    /// Precision of `score ≥ threshold` on the test states.
    pub precision: f64,
    /// Recall of it.
    pub recall: f64,
    /// Validation states.
    pub validation_states: usize,
    /// Test states.
    pub test_states: usize,
    /// Fail states among the test states.
    pub test_positives: usize,
    /// Collected states left out because their exact label was not affordable (validation and
    /// test together; several rackets or balls only).
    pub undecided: usize,
}

/// Picks F's threshold by `rule` on up to `validation` states (episodes from
/// [`VALIDATION_SEED_BASE`]) and measures AUC, precision and recall on up to `test` states
/// (episodes from [`TEST_SEED_BASE`]), both from the collection policy (`dvn` as in training),
/// against [`exact_label`]; states whose label is not affordable are left out and counted.
pub fn measure(
    game: &Game,
    dvn: Option<&ValueNet>,
    f: &ValueNet,
    validation: usize,
    test: usize,
    rule: ThresholdRule,
) -> Measured {
    let mut f = f.clone();
    // Episodes enough to fill the state counts (an episode has at least a few dozen frames).
    let labelled = |base: u64, max: usize| {
        let all = collect_states(game, dvn, (max / 10).max(1) as u64, base, max);
        let n = all.len();
        let (mut states, mut labels) = (Vec::with_capacity(n), Vec::with_capacity(n));
        for s in all {
            if let Some(l) = exact_label(game, &s) {
                states.push(s);
                labels.push(l);
            }
        }
        let undecided = n - states.len();
        (states, labels, undecided)
    };
    let (val_states, val_labels, val_undecided) = labelled(VALIDATION_SEED_BASE, validation);
    let (test_states, test_labels, test_undecided) = labelled(TEST_SEED_BASE, test);
    let (val_roc, _) = roc(&scores(game, &mut f, &val_states), &val_labels);
    let val_pos = val_labels.iter().filter(|&&l| l > 0.5).count();
    let threshold = rule.pick(&val_roc, val_pos, val_labels.len());
    let test_scores = scores(game, &mut f, &test_states);
    let (test_roc, auc) = roc(&test_scores, &test_labels);
    let (precision, recall) = precision_recall(&test_scores, &test_labels, threshold);
    Measured {
        test_roc,
        auc,
        threshold,
        precision,
        recall,
        validation_states: val_states.len(),
        test_states: test_states.len(),
        test_positives: test_labels.iter().filter(|&&l| l > 0.5).count(),
        undecided: val_undecided + test_undecided,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::MlpShape;
    use pong_env::Ball;

    /// Scores 0.9, 0.8, 0.7, 0.6, 0.1 with labels 1, 1, 0, 1, 0: precision is 1 down to 0.8,
    /// then 2/3 at 0.7 and 3/4 at 0.6; TPR − FPR is largest (2/3) at 0.8.
    #[test]
    fn threshold_rules_by_hand() {
        let (pts, _) = roc(&[0.9, 0.8, 0.7, 0.6, 0.1], &[1.0, 1.0, 0.0, 1.0, 0.0]);
        assert_eq!(ThresholdRule::Youden.pick(&pts, 3, 5), 0.8);
        assert_eq!(ThresholdRule::MinPrecision(0.95).pick(&pts, 3, 5), 0.8);
        assert_eq!(ThresholdRule::MinPrecision(0.7).pick(&pts, 3, 5), 0.6);
        // Nothing is that precise: only the top score is flagged.
        assert_eq!(ThresholdRule::MinPrecision(1.01).pick(&pts, 3, 5), 0.9);
    }

    #[test]
    fn roc_of_a_perfect_and_a_useless_score() {
        let labels = [1.0, 1.0, 0.0, 0.0];
        let (pts, auc) = roc(&[0.9, 0.8, 0.2, 0.1], &labels);
        assert!((auc - 1.0).abs() < 1e-12);
        let th = best_threshold(&pts);
        assert_eq!(th, 0.8);
        assert_eq!(
            precision_recall(&[0.9, 0.8, 0.2, 0.1], &labels, th),
            (1.0, 1.0)
        );
        let (_, auc) = roc(&[0.5, 0.5, 0.5, 0.5], &labels);
        assert!((auc - 0.5).abs() < 1e-12);
    }

    #[test]
    fn exact_labels_of_hand_made_states() {
        let game = Game::new(EnvConfig::small()).unwrap();
        let mut s = game.reset(0);
        s.rackets[0] = 190.0;
        // One frame from a miss: the racket reaches 200 at best, the ball lands at 231.
        s.balls[0] = Ball {
            x: 231.0,
            y: 172.0,
            vx: 0.0,
            vy: 5.0,
        };
        assert_eq!(exact_label(&game, &s), Some(1.0));
        s.balls[0].x = 230.0;
        assert_eq!(exact_label(&game, &s), Some(0.0));
        // A ball far from a fast racket with time to spare.
        s.balls[0] = Ball {
            x: 10.0,
            y: 20.0,
            vx: 0.0,
            vy: 2.0,
        };
        assert_eq!(exact_label(&game, &s), Some(0.0));
        // Two rackets: by search. Racket 0 cannot reach a ball one frame away at 231 (it gets
        // to 200 at best), but racket 1 at 270 can (260, within w/2 + r = 30); at 100 and 380
        // neither can.
        let double = Game::new(EnvConfig::double()).unwrap();
        let mut t = double.reset(0);
        t.balls[0] = Ball {
            x: 231.0,
            y: 172.0,
            vx: 0.0,
            vy: 5.0,
        };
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
        s.balls[0] = Ball {
            x: 300.0,
            y: 172.0,
            vx: 0.0,
            vy: 5.0,
        }; // every action misses now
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
