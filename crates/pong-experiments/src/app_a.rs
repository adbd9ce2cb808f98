//! Appendix A: total hits in training over learning rate × batch × hidden neurons (`small`).

use crate::common::{env, scaled_dvn};
use crate::experiment::{Io, Outcome, Scale};
use crate::rules::{spread, Cell};
use crate::stats::mean;
use pong_agents::learn::dvn;
use pong_agents::{DvnConfig, GreedyActor};
use pong_run::plot::{Chart, Marker, Series};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// Everything appendix A's run reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// Learning rates.
    pub lr: Vec<f32>,
    /// Batch sizes.
    pub batch: Vec<usize>,
    /// Hidden widths (one hidden layer).
    pub hidden: Vec<usize>,
    /// Training episodes a cell.
    pub episodes: u64,
    /// Hyperparameters of every cell apart from the three swept.
    pub base: DvnConfig,
}

/// The config at `scale`, every cell trained with seed `seed`.
pub fn config(scale: Scale, seed: u64) -> Config {
    let lr = vec![0.01, 0.001, 0.0001];
    let (batch, hidden, episodes) = match scale {
        Scale::Smoke => (vec![32], vec![8, 64], 6),
        Scale::Quick => (vec![500], vec![16, 64], 150),
        Scale::Full => (vec![100, 250, 500], vec![16, 32, 64], 500),
    };
    Config {
        lr,
        batch,
        hidden,
        episodes,
        base: scaled_dvn(
            scale,
            DvnConfig {
                episodes,
                seed,
                ..DvnConfig::small()
            },
        ),
    }
}

/// Trains every cell of the grid.
pub fn run(c: &Config, io: &Io) -> anyhow::Result<Outcome> {
    let env_cfg = env("small")?;
    io.bar
        .set_length((c.lr.len() * c.batch.len() * c.hidden.len()) as u64 * c.episodes);
    let grid: Vec<(f32, usize, usize)> =
        c.lr.iter()
            .flat_map(|&lr| {
                c.batch
                    .iter()
                    .flat_map(move |&batch| c.hidden.iter().map(move |&h| (lr, batch, h)))
            })
            .collect();
    // The cells are independent seeded runs: trained side by side, their results do not
    // depend on the thread count.
    let runs = grid
        .par_iter()
        .map(|&(lr, batch, h)| {
            let cfg = DvnConfig {
                lr,
                batch,
                hidden: vec![h],
                ..c.base.clone()
            };
            let actor = Box::new(GreedyActor::new(cfg.gamma));
            dvn::train(&env_cfg, &cfg, actor, &mut |_| io.bar.inc(1))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let mut csv = String::from("lr,batch,hidden,total_hits,mean_hits_last50,wall_s\n");
    let mut cells: Vec<Cell> = Vec::new();
    for (&(lr, batch, h), out) in grid.iter().zip(&runs) {
        let total: u64 = out.metrics.iter().map(|m| m.hits).sum();
        let tail = &out.metrics[out.metrics.len().saturating_sub(50)..];
        let last50 = mean(&tail.iter().map(|m| m.hits as f64).collect::<Vec<_>>());
        writeln!(
            csv,
            "{lr},{batch},{h},{total},{last50:.3},{:.2}",
            out.wall_s
        )?;
        cells.push((lr, batch, h, total as f64));
    }
    let mut series = Vec::new();
    for (i, &lr) in c.lr.iter().enumerate() {
        for (j, &batch) in c.batch.iter().enumerate() {
            let pts: Vec<(f64, f64)> = cells
                .iter()
                .filter(|cell| cell.0 == lr && cell.1 == batch)
                .map(|cell| (cell.2 as f64, cell.3))
                .collect();
            // Colour: the learning rate; marker shape and line: the batch size (the largest
            // thick, the others thin, alternately dashed), the same for every learning rate.
            let last = j + 1 == c.batch.len();
            let line = Series::line(&format!("lr {lr}, batch {batch}"), pts, i, last)
                .with_marker(Marker::nth(j));
            series.push(if !last && j % 2 == 0 {
                line.dashed()
            } else {
                line
            });
        }
    }
    let chart = Chart {
        title: format!(
            "Appendix A: total hits in {} training episodes (seed {})",
            c.episodes, c.base.seed
        ),
        x_label: "hidden neurons (colour: learning rate; marker and line: batch size)".into(),
        y_label: "total hits".into(),
        series,
        marks: vec![],
        log_x: false,
    };
    let best = cells
        .iter()
        .max_by(|a, b| a.3.total_cmp(&b.3))
        .copied()
        .unwrap_or((0.0, 0, 0, 0.0));
    // Spread of the marginal means over each factor: which matters most.
    let (s_lr, s_batch, s_hidden) = (
        spread(&cells, &|cell| cell.0 as f64),
        spread(&cells, &|cell| cell.1 as f64),
        spread(&cells, &|cell| cell.2 as f64),
    );
    let judged = crate::rules::hyperparameters(&cells);
    Ok(Outcome {
        csv: Some(csv),
        chart: Some(chart),
        extra_files: vec![],
        facts: vec![
            ("grid".into(), format!("lr {:?} × batch {:?} × hidden {:?}, {} episodes, seed {}", c.lr, c.batch, c.hidden, c.episodes, c.base.seed)),
            ("best cell".into(), format!("lr {}, batch {}, hidden {}: {} hits", best.0, best.1, best.2, best.3)),
            ("spread of marginal means: lr / batch / hidden".into(), format!("{s_lr:.0} / {s_batch:.0} / {s_hidden:.0} hits")),
        ],
        agrees: judged.agrees,
        rule: judged.rule,
        verdict: judged.detail,
        notes: vec!["One training seed per cell, as in the thesis; the thesis's batch and hidden levels are not stated in its text, these are ours.".into()],
    })
}
