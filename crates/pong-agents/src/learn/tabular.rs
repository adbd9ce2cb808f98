//! The thesis's tabular warm-up (§2.4–2.5, docs/algorithms.md §3.4): a 9-state node problem solved by
//! Q-learning (eq. 2.11) and V-learning (eq. 2.21) with γ = α = 1, swept until nothing changes.
//!
//! States 1…9; 6 and 9 are terminal (value 0). In 1, 2, 4, 5, 7, 8 action 0 stays put with
//! reward −1 and action 1 moves on with reward 0, except 5 → 6 (+10) and 8 → 9 (−10); the
//! chains are 1 → 2 → 3, 4 → 5 → 6 and 7 → 8 → 9. In 3, action 0 leads to 4 and action 1 to 7,
//! both with reward 0.
//!
//! The converged tables (derived by hand, and what the tests assert; the extracted text of the
//! thesis's table 2.3 lost a cell of state 5):
//!
//! | s | 1 | 2 | 3 | 4 | 5 | 6 | 7 | 8 | 9 |
//! |---|---|---|---|---|---|---|---|---|---|
//! | Q(s,0) | 9 | 9 | 10 | 9 | 9 | 0 | −11 | −11 | 0 |
//! | Q(s,1) | 10 | 10 | −10 | 10 | 10 | 0 | −10 | −10 | 0 |
//! | V(s) (table 2.5) | 10 | 10 | 10 | 10 | 10 | 0 | −10 | −10 | 0 |

/// `(next state, reward)` of action `a` in state `s` (1-based), or `None` in a terminal state.
pub fn transition(s: usize, a: usize) -> Option<(usize, f64)> {
    match (s, a) {
        (6 | 9, _) => None,
        (3, 0) => Some((4, 0.0)),
        (3, 1) => Some((7, 0.0)),
        (_, 0) => Some((s, -1.0)),
        (5, 1) => Some((6, 10.0)),
        (8, 1) => Some((9, -10.0)),
        (_, _) => Some((s + 1, 0.0)),
    }
}

/// Q-learning with γ = α = 1 (eq. 2.11: `Q(s,a) ← r + max_a' Q(s',a')`), all action-values
/// starting at 0, swept over states 9 … 1 until a sweep changes nothing. `q[s-1] = [Q(s,0), Q(s,1)]`.
pub fn q_learning() -> [[f64; 2]; 9] {
    let mut q = [[0.0f64; 2]; 9];
    loop {
        let mut changed = false;
        for s in (1..=9).rev() {
            for a in 0..2 {
                if let Some((s2, r)) = transition(s, a) {
                    let target = r + q[s2 - 1][0].max(q[s2 - 1][1]);
                    if target != q[s - 1][a] {
                        q[s - 1][a] = target;
                        changed = true;
                    }
                }
            }
        }
        if !changed {
            return q;
        }
    }
}

/// V-learning with γ = α = 1 (eq. 2.21: `V(s) ← max_a [r(a) + V(T(s,a))]`), non-terminal
/// values starting at −1 as in the thesis, swept until a sweep changes nothing.
pub fn v_learning() -> [f64; 9] {
    let mut v = [-1.0f64; 9];
    v[5] = 0.0;
    v[8] = 0.0;
    loop {
        let mut changed = false;
        for s in (1..=9).rev() {
            let best = (0..2)
                .filter_map(|a| transition(s, a))
                .map(|(s2, r)| r + v[s2 - 1])
                .fold(f64::NEG_INFINITY, f64::max);
            if best.is_finite() && best != v[s - 1] {
                v[s - 1] = best;
                changed = true;
            }
        }
        if !changed {
            return v;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn q_table_is_table_2_3() {
        let q = q_learning();
        let a0 = [9.0, 9.0, 10.0, 9.0, 9.0, 0.0, -11.0, -11.0, 0.0];
        let a1 = [10.0, 10.0, -10.0, 10.0, 10.0, 0.0, -10.0, -10.0, 0.0];
        for s in 0..9 {
            assert_eq!(q[s], [a0[s], a1[s]], "state {}", s + 1);
        }
    }

    #[test]
    fn v_table_is_table_2_5() {
        assert_eq!(
            v_learning(),
            [10.0, 10.0, 10.0, 10.0, 10.0, 0.0, -10.0, -10.0, 0.0]
        );
    }
}
