//! ROC curves, their area, and the rules that pick a decision threshold on them.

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
    /// The lowest threshold (the most recall) whose precision on the validation states is at
    /// least this with 95% confidence — the Wilson score lower bound of `tp / (tp + fp)` — so
    /// that the precision holds on states it has not seen: pruning a savable ball is the costly
    /// mistake.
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
                        wilson_lower(tp, tp + fp) >= p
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

/// The Wilson score lower bound (95%, z = 1.96) of a proportion of `k` successes in `n` trials.
pub fn wilson_lower(k: f64, n: f64) -> f64 {
    if n <= 0.0 {
        return 0.0;
    }
    let z2 = 1.96f64 * 1.96;
    let p = k / n;
    (p + z2 / (2.0 * n) - 1.96 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt()) / (1.0 + z2 / n)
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Scores 0.9, 0.8, 0.7, 0.6, 0.1 with labels 1, 1, 0, 1, 0: precision is 1 down to 0.8,
    /// then 2/3 at 0.7 and 3/4 at 0.6; TPR − FPR is largest (2/3) at 0.8.
    #[test]
    fn threshold_rules_by_hand() {
        let (pts, _) = roc(&[0.9, 0.8, 0.7, 0.6, 0.1], &[1.0, 1.0, 0.0, 1.0, 0.0]);
        assert_eq!(ThresholdRule::Youden.pick(&pts, 3, 5), 0.8);
        // Five states prove no precision of 0.7 with 95% confidence (Wilson lower bounds from
        // the top: 1/1 0.207, 2/2 0.342, 2/3 0.208, 3/4 0.301, 3/5 0.231): only the top score
        // is flagged; a precision of 0.3 is proven down to 0.6.
        assert_eq!(ThresholdRule::MinPrecision(0.7).pick(&pts, 3, 5), 0.9);
        assert_eq!(ThresholdRule::MinPrecision(0.3).pick(&pts, 3, 5), 0.6);
        assert_eq!(ThresholdRule::MinPrecision(1.01).pick(&pts, 3, 5), 0.9);
    }

    /// 200 states scored 1 − i/200; fail states: i < 120 but every 25th, and every 10th
    /// beyond. Plain precision ≥ 0.9 holds down to 0.35 (118 of 131); its Wilson lower bound
    /// only down to 0.395 (117 of 122, bound 0.9076) — numbers from a Python transcription of
    /// the Wilson formula.
    #[test]
    fn min_precision_holds_with_confidence() {
        let scores: Vec<f32> = (0..200).map(|i| 1.0 - i as f32 / 200.0).collect();
        let labels: Vec<f32> = (0..200)
            .map(|i| {
                let fail = (i < 120 && i % 25 != 24) || (i >= 120 && i % 10 == 0);
                if fail {
                    1.0
                } else {
                    0.0
                }
            })
            .collect();
        let (pts, _) = roc(&scores, &labels);
        let th = ThresholdRule::MinPrecision(0.9).pick(&pts, 124, 200);
        assert!((th - 0.395).abs() < 1e-6, "{th}");
        let th = ThresholdRule::MinPrecision(0.85).pick(&pts, 124, 200);
        assert!((th - 0.365).abs() < 1e-6, "{th}");
        assert!((wilson_lower(117.0, 122.0) - 0.9076).abs() < 1e-4);
        assert!((wilson_lower(24.0, 24.0) - 0.8620).abs() < 1e-4);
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
}
