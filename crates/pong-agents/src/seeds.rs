//! Episode seeds in three disjoint ranges — training, validation (choosing among checkpoints)
//! and evaluation (what is reported) — so that no reported number is measured on an episode a
//! network learnt from or was chosen on.

/// The first validation seed: a trainer's periodic greedy validation plays `VALIDATION + j`,
/// and the fail-state network's validation and test states come from above it. Training
/// episodes (a run of seed S plays S, S + 1, …) stay below it.
pub const VALIDATION: u64 = 1 << 40;

/// The first evaluation seed: experiments and `pongsearch eval` play `EVALUATION + i` unless
/// told otherwise.
pub const EVALUATION: u64 = 1 << 44;

/// Which range `seed` lies in: `"training"`, `"validation"` or `"evaluation"`.
pub fn range_of(seed: u64) -> &'static str {
    if seed < VALIDATION {
        "training"
    } else if seed < EVALUATION {
        "validation"
    } else {
        "evaluation"
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ranges_are_apart() {
        assert_eq!(range_of(VALIDATION - 1), "training");
        assert_eq!(range_of(VALIDATION), "validation");
        assert_eq!(range_of(EVALUATION), "evaluation");
    }
}
