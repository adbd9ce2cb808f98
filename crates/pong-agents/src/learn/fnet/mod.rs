//! The fail-state network F — thesis algorithm 5 (docs/algorithms.md §3.3), faithful by default.
//!
//! States come from play with 80% uniformly random actions and 20% greedy-DVN actions (all
//! random when no DVN is given; [`collect_states`]). Each frame, once the memory holds a
//! batch, one gradient step of binary cross-entropy on labels from eq. 3.3 through a target
//! network ([`eq33_label`]): `s` is **not** a fail state (label 0) iff some action leads to a
//! non-terminated `T(s,a)` with `F′(T(s,a))` below the decision threshold (0.5 while
//! training); otherwise it is one (label 1). Every C gradient steps `F′ ← F`.
//!
//! Beyond the thesis ([`FnetConfig`]): landing-point input features, class balancing, and
//! hindsight labels (a state from which the episode went on to hit every ball is safe).
//!
//! Measured against the truth ([`measure`]): [`exact_label`] is exact (docs/game.md §1.6); held-out
//! states from the same play distribution (other seeds) pick the threshold (validation set)
//! and give AUC, precision and recall (test set).

mod collect;
mod labels;
mod measure;
mod roc;
mod train;

pub use collect::{collect_states, RANDOM_FRACTION};
pub use labels::{eq33_label, exact_label, EXHAUSTIVE_CAP};
pub use measure::{measure, scores, Measured, TEST_SEED_BASE, VALIDATION_SEED_BASE};
pub use roc::{best_threshold, precision_recall, roc, RocPoint, ThresholdRule};
pub use train::{checkpoint, train, FnetConfig, FnetOutcome, FnetTrainer};
