//! Adam (Kingma & Ba 2015) in the form Keras implements it, whose defaults the thesis used:
//!
//! ```text
//! t ← t + 1,  α_t = lr · √(1 − β₂ᵗ) / (1 − β₁ᵗ)
//! m ← m + (1 − β₁)(g − m),  v ← v + (1 − β₂)(g² − v)
//! θ ← θ − α_t · m / (√v + ε)
//! ```
//! Defaults β₁ = 0.9, β₂ = 0.999, ε = 1e−7. One flat parameter vector, one loop.

use serde::{Deserialize, Serialize};

/// Adam's hyperparameters.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct AdamConfig {
    /// Learning rate.
    pub lr: f32,
    /// Decay of the first moment.
    pub beta1: f32,
    /// Decay of the second moment.
    pub beta2: f32,
    /// Added to √v.
    pub eps: f32,
}

impl Default for AdamConfig {
    fn default() -> Self {
        AdamConfig {
            lr: 0.001,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-7,
        }
    }
}

/// Adam's state for one parameter vector.
#[derive(Clone, Debug)]
pub struct Adam {
    /// Hyperparameters.
    pub cfg: AdamConfig,
    m: Vec<f32>,
    v: Vec<f32>,
    t: u64,
}

impl Adam {
    /// Fresh state for `n` parameters.
    pub fn new(cfg: AdamConfig, n: usize) -> Self {
        Adam {
            cfg,
            m: vec![0.0; n],
            v: vec![0.0; n],
            t: 0,
        }
    }

    /// Steps taken so far.
    pub fn steps(&self) -> u64 {
        self.t
    }

    /// The first and second moments and the step count, for saving a training state.
    pub fn moments(&self) -> (&[f32], &[f32], u64) {
        (&self.m, &self.v, self.t)
    }

    /// Restores moments and step count saved by [`Adam::moments`]; false if their lengths do
    /// not match this optimiser's.
    pub fn restore(&mut self, m: &[f32], v: &[f32], t: u64) -> bool {
        if m.len() != self.m.len() || v.len() != self.v.len() {
            return false;
        }
        self.m.copy_from_slice(m);
        self.v.copy_from_slice(v);
        self.t = t;
        true
    }

    /// One update of `params` with gradient `grads`.
    pub fn step(&mut self, params: &mut [f32], grads: &[f32]) {
        self.t += 1;
        let c = self.cfg;
        let t = self.t as i32;
        let alpha = (c.lr as f64 * (1.0 - (c.beta2 as f64).powi(t)).sqrt()
            / (1.0 - (c.beta1 as f64).powi(t))) as f32;
        let (b1, b2) = (1.0 - c.beta1, 1.0 - c.beta2);
        for (((p, g), m), v) in params
            .iter_mut()
            .zip(grads)
            .zip(self.m.iter_mut())
            .zip(self.v.iter_mut())
        {
            *m += b1 * (g - *m);
            *v += b2 * (g * g - *v);
            *p -= alpha * *m / (v.sqrt() + c.eps);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Three Adam steps on fixed parameters and gradients, against numbers computed once with
    /// this independent Python script (plain float64, Keras's update rule):
    ///
    /// ```python
    /// import math
    /// lr, b1, b2, eps = 0.01, 0.9, 0.999, 1e-7
    /// p = [0.5, -1.25, 2.0, 0.0]
    /// grads = [[0.1, -0.2, 3.0, 0.0], [0.05, 0.3, -1.0, 1e-4], [-0.4, 0.1, 0.5, 2.0]]
    /// m = [0.0] * 4; v = [0.0] * 4
    /// for t, g in enumerate(grads, 1):
    ///     a = lr * math.sqrt(1 - b2 ** t) / (1 - b1 ** t)
    ///     for i in range(4):
    ///         m[i] += (1 - b1) * (g[i] - m[i]); v[i] += (1 - b2) * (g[i] ** 2 - v[i])
    ///         p[i] -= a * m[i] / (math.sqrt(v[i]) + eps)
    /// print(p)
    /// # [0.48489337203278915, -1.2460304684414991, 1.9819435787985706, -0.013601678126276422]
    /// ```
    #[test]
    fn matches_reference_numbers() {
        let mut p = [0.5f32, -1.25, 2.0, 0.0];
        let grads = [
            [0.1f32, -0.2, 3.0, 0.0],
            [0.05, 0.3, -1.0, 1e-4],
            [-0.4, 0.1, 0.5, 2.0],
        ];
        let mut adam = Adam::new(
            AdamConfig {
                lr: 0.01,
                ..AdamConfig::default()
            },
            4,
        );
        for g in &grads {
            adam.step(&mut p, g);
        }
        let want = [
            0.48489337203278915f64,
            -1.2460304684414991,
            1.9819435787985706,
            -0.013601678126276422,
        ];
        for (got, want) in p.iter().zip(want) {
            assert!((*got as f64 - want).abs() < 2e-6, "{got} vs {want}");
        }
        assert_eq!(adam.steps(), 3);
    }
}
