//! Figures 4.3 and 4.4: random rollouts alone, hits per episode (no learning).

use crate::common::{both, budget, env, eval, pm, THESIS_10MS};
use crate::experiment::{Io, Outcome, Scale};
use crate::stats::{mean, se};
use pong_env::Game;
use pong_run::plot::{moving_average, Chart, Series};
use pong_run::Models;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// Everything an RR-alone run reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// The env preset.
    pub env: String,
    /// The search horizon D.
    pub horizon: u32,
    /// The agent, its budget scaled.
    pub agent: String,
    /// Episodes.
    pub episodes: u64,
    /// Episode i uses seed `seed + i`.
    pub seed: u64,
}

/// The config of RR alone on `env_name` at horizon `horizon`.
pub fn config(env_name: &str, horizon: u32, scale: Scale, seed: u64) -> Config {
    let episodes = match env_name {
        "small" => scale.pick(4, 200, 400),
        _ => scale.pick(3, 100, 500),
    };
    Config {
        env: env_name.to_string(),
        horizon,
        agent: budget(
            scale,
            &format!("rollout:horizon={horizon},budget={THESIS_10MS}frames"),
        ),
        episodes,
        seed,
    }
}

/// Plays the episodes and judges "about one hit, flat".
pub fn run(c: &Config, io: &Io) -> anyhow::Result<Outcome> {
    let game = Game::new(env(&c.env)?)?;
    let n = c.episodes;
    io.bar.set_length(n);
    let r = eval(io, &game, &c.agent, &Models::default(), n, c.seed)?;
    let hits: Vec<f64> = r.episodes.iter().map(|e| e.hits as f64).collect();
    let ma = moving_average(&hits, 50);
    let mut csv = String::from("episode,seed,hits,steps,sim_frames,ma50\n");
    for (i, e) in r.episodes.iter().enumerate() {
        writeln!(
            csv,
            "{i},{},{},{},{},{:.4}",
            e.seed, e.hits, e.steps, e.sim_frames, ma[i]
        )?;
    }
    let (m, err) = (mean(&hits), se(&hits));
    let half = hits.len() / 2;
    let (a, b) = (mean(&hits[..half]), mean(&hits[half..]));
    let chart = Chart {
        title: format!(
            "RR alone on {}, D = {}, {THESIS_10MS} frames (10 ms): {m:.2} ± {err:.2} hits",
            c.env, c.horizon
        ),
        x_label: "episode".into(),
        y_label: "hits".into(),
        series: vec![
            Series::line(
                "hits per episode",
                (0..hits.len())
                    .map(|i| i as f64)
                    .zip(hits.iter().copied())
                    .collect(),
                0,
                false,
            ),
            Series::line(
                "moving average (50)",
                (0..ma.len())
                    .map(|i| i as f64)
                    .zip(ma.iter().copied())
                    .collect(),
                1,
                true,
            ),
        ],
        marks: vec![],
        log_x: false,
    };
    let near_one = (0.4..=2.0).contains(&m);
    // Flat: the halves differ by less than two standard errors of their difference.
    let se_diff = (se(&hits[..half]).powi(2) + se(&hits[half..]).powi(2)).sqrt();
    let flat = (a - b).abs() <= 2.0 * se_diff.max(0.05);
    Ok(Outcome {
        csv: Some(csv),
        chart: Some(chart),
        extra_files: vec![],
        facts: vec![
            ("agent".into(), format!("`{}`", c.agent)),
            ("episodes".into(), n.to_string()),
            ("mean hits ± se".into(), pm(m, err)),
            (
                "first half / second half".into(),
                format!("{a:.2} / {b:.2}"),
            ),
            (
                "simulated frames per decision".into(),
                format!("{:.0}", r.sim_frames_per_decision),
            ),
        ],
        agrees: both(near_one, flat),
        rule: crate::rules::AD_HOC,
        verdict: format!(
            "{m:.2} ± {err:.2} hits per episode (thesis ≈ 1), first/second half {a:.2}/{b:.2} ({})",
            if flat {
                "flat: no learning"
            } else {
                "not flat"
            }
        ),
        notes: vec![],
    })
}
