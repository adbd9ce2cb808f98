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

#[cfg(test)]
mod tests {
    use super::*;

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
}
