//! F measured against exact labels on held-out states: threshold on validation states,
//! AUC, precision and recall on test states.

use super::collect::collect_states;
use super::labels::exact_label;
use super::roc::{precision_recall, roc, RocPoint, ThresholdRule};
use crate::value::ValueNet;
use pong_env::{Game, State};

/// Seeds of the validation episodes (threshold choice): `VALIDATION_SEED_BASE + j`.
pub const VALIDATION_SEED_BASE: u64 = 1 << 41;
/// Seeds of the test episodes (AUC, precision, recall): `TEST_SEED_BASE + j`.
pub const TEST_SEED_BASE: u64 = 1 << 42;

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
