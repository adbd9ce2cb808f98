//! The CSV files of a run's metrics: `metrics.csv` (a row per episode) and `evals.csv` (a row
//! per greedy evaluation or validation), written the same by every kind of run.

use pong_agents::learn::{EpisodeMetrics, EvalPoint};
use std::fmt::Write as _;

/// `metrics.csv`: one row per episode.
pub fn metrics_csv(metrics: &[EpisodeMetrics]) -> String {
    let mut s = String::from("episode,hits,steps,epsilon,mean_loss,wall_s\n");
    for m in metrics {
        let _ = writeln!(
            s,
            "{},{},{},{},{},{:.3}",
            m.episode, m.hits, m.steps, m.epsilon, m.mean_loss, m.wall_s
        );
    }
    s
}

/// `evals.csv`: one row per periodic greedy evaluation (or validation), with the frames played
/// by then when `frames` (a general run, whose budget is frames).
pub fn evals_csv(evals: &[EvalPoint], frames: bool) -> String {
    let mut s = String::from(if frames {
        "episode,frames,mean_hits\n"
    } else {
        "episode,mean_hits\n"
    });
    for e in evals {
        let _ = if frames {
            writeln!(s, "{},{},{}", e.episode, e.frames, e.mean_hits)
        } else {
            writeln!(s, "{},{}", e.episode, e.mean_hits)
        };
    }
    s
}
