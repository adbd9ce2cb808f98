//! Losses and their gradients with respect to the output layer's pre-activation `z_L`
//! (what [`crate::nn::Mlp::backward`] takes).
//!
//! - MSE with a linear output: `L = (1/n) Σ (y_b − t_b)²`, `∂L/∂z_b = 2 (y_b − t_b) / n`.
//! - MSE on one output per row (DQN: the action taken): the same on `y[b, a_b]`, zero
//!   gradient on the other outputs.
//! - Binary cross-entropy with a sigmoid output: `L = −(1/n) Σ t log p + (1 − t) log(1 − p)`
//!   (p clamped to `[1e−7, 1 − 1e−7]` inside the log, as Keras does), `∂L/∂z_b = (p_b − t_b)/n`.

/// Clamp of probabilities inside the BCE logarithm.
pub const BCE_EPS: f32 = 1e-7;

/// MSE of `y` (`[n]`) against `t`; writes `∂L/∂z` into `dz`; returns the loss.
pub fn mse(y: &[f32], t: &[f32], dz: &mut [f32]) -> f32 {
    mse_part(y, t, y.len(), dz)
}

/// The part of an MSE over a batch of `n` rows that comes from the rows `y`/`t` (a slice of
/// the batch): `Σ (y − t)² / n`, and `∂L/∂z = 2 (y − t) / n` into `dz`.
pub fn mse_part(y: &[f32], t: &[f32], n: usize, dz: &mut [f32]) -> f32 {
    let n = n as f32;
    let mut loss = 0.0f32;
    for ((d, y), t) in dz.iter_mut().zip(y).zip(t) {
        let e = y - t;
        loss += e * e;
        *d = 2.0 * e / n;
    }
    loss / n
}

/// MSE of `y[b, a_b]` (`y` is `[n, k]`) against `t_b`; writes `∂L/∂z` (`[n, k]`) into `dz`.
pub fn mse_selected(y: &[f32], k: usize, actions: &[usize], t: &[f32], dz: &mut [f32]) -> f32 {
    let n = t.len() as f32;
    dz[..y.len()].fill(0.0);
    let mut loss = 0.0f32;
    for (b, (&a, &tb)) in actions.iter().zip(t).enumerate() {
        let e = y[b * k + a] - tb;
        loss += e * e;
        dz[b * k + a] = 2.0 * e / n;
    }
    loss / n
}

/// BCE of probabilities `p` (`[n]`) against labels `t ∈ {0, 1}`; writes `∂L/∂z` into `dz`.
pub fn bce(p: &[f32], t: &[f32], dz: &mut [f32]) -> f32 {
    let n = p.len() as f32;
    let mut loss = 0.0f32;
    for ((d, &p), &t) in dz.iter_mut().zip(p).zip(t) {
        let pc = p.clamp(BCE_EPS, 1.0 - BCE_EPS);
        loss -= t * pc.ln() + (1.0 - t) * (1.0 - pc).ln();
        *d = (p - t) / n;
    }
    loss / n
}

/// Weighted BCE: each row's loss and gradient scaled by `w_b` (class balancing).
pub fn bce_weighted(p: &[f32], t: &[f32], w: &[f32], dz: &mut [f32]) -> f32 {
    let n = p.len() as f32;
    let mut loss = 0.0f32;
    for (((d, &p), &t), &w) in dz.iter_mut().zip(p).zip(t).zip(w) {
        let pc = p.clamp(BCE_EPS, 1.0 - BCE_EPS);
        loss -= w * (t * pc.ln() + (1.0 - t) * (1.0 - pc).ln());
        *d = w * (p - t) / n;
    }
    loss / n
}
