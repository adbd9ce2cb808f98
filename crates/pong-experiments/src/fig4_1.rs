//! Figure 4.1: DVN + greedy one-step search on `small`, and the two networks later
//! experiments read — one of moderate strength (figs. 4.7, 4.8) and the best one.

use crate::curves::{curve_outcome, first_last, greedy_scores, train_seeds, CurveConfig, FIG41};
use crate::experiment::{Io, Outcome, Scale};
use crate::stats::mean;
use pong_run::files::write_atomic;
use serde::{Deserialize, Serialize};

/// Everything figure 4.1's run reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// The training curves.
    pub curve: CurveConfig,
    /// A seed's final weights are "of moderate strength" when their greedy score on the pick
    /// episodes is in this range (else the seed closest to its middle is taken).
    pub moderate: [f64; 2],
    /// The pick's episodes use seeds `pick_seed + i`, in the validation range: the networks
    /// later experiments read are chosen there, never on the evaluation episodes they are
    /// then judged on.
    pub pick_seed: u64,
}

/// The config at `scale`, training seeds from `seed`.
pub fn config(scale: Scale, seed: u64) -> Config {
    Config {
        curve: FIG41.config(scale, seed),
        moderate: [4.0, 13.0],
        // Above the trainers' own validation episodes (2^40 + j).
        pick_seed: pong_agents::seeds::VALIDATION + (1 << 32) + seed,
    }
}

/// Trains the seeds, picks the moderate and the best network, and judges the curve.
pub fn run(c: &Config, io: &Io) -> anyhow::Result<Outcome> {
    let mut files = Vec::new();
    let runs = train_seeds(&c.curve, io, &mut files)?;
    let (first, last) = first_last(&runs);
    let (mut out, b) = curve_outcome(&c.curve, &runs, files);
    greedy_scores(&c.curve, io, &runs, &mut out)?;
    anyhow::ensure!(
        c.curve.greedy_episodes > 0,
        "fig4.1 needs greedy episodes to pick the DVN of moderate strength"
    );
    let game = pong_env::Game::new(crate::common::env(&c.curve.env)?)?;
    let scores = runs
        .iter()
        .map(|r| {
            let last = io
                .model_out(&format!("{}-s{}", c.curve.id, r.seed))
                .join("last.safetensors");
            let rep = crate::common::validate(
                io,
                &game,
                &pong_agents::AgentConfig::greedy(),
                &pong_run::Models::load(Some(&last), None)?,
                c.curve.greedy_episodes,
                c.pick_seed,
            )?;
            Ok(rep.mean_hits)
        })
        .collect::<anyhow::Result<Vec<f64>>>()?;
    let [lo, hi] = c.moderate;
    let middle = (lo + hi) / 2.0;
    let moderate = scores
        .iter()
        .position(|&g| (lo..=hi).contains(&g))
        .unwrap_or_else(|| {
            (0..scores.len())
                .min_by(|&a, &b| {
                    (scores[a] - middle)
                        .abs()
                        .total_cmp(&(scores[b] - middle).abs())
                })
                .unwrap_or(0)
        });
    let best = (0..runs.len())
        .max_by(|&a, &b| {
            runs[a]
                .best_hits
                .total_cmp(&runs[b].best_hits)
                .then(b.cmp(&a))
        })
        .unwrap_or(0);
    let copy = |from: &str, seed: u64, to: &str, files: &mut Vec<String>| -> anyhow::Result<()> {
        let src = io.model_out(&format!("{}-s{seed}", c.curve.id)).join(from);
        write_atomic(&io.model_out(to), &std::fs::read(src)?)?;
        files.push(format!("models/{to}"));
        Ok(())
    };
    copy(
        "last.safetensors",
        runs[moderate].seed,
        "dvn-moderate.safetensors",
        &mut out.extra_files,
    )?;
    copy(
        "model.safetensors",
        runs[best].seed,
        "dvn-best.safetensors",
        &mut out.extra_files,
    )?;
    out.facts.push((
        "DVN of moderate strength (figs. 4.7, 4.8)".into(),
        format!(
            "final weights of seed {}, greedy {:.2}/15 on {} validation episodes (seeds {}+i; the pick is never made on evaluation episodes)",
            runs[moderate].seed, scores[moderate], c.curve.greedy_episodes, c.pick_seed
        ),
    ));
    out.facts.push((
        "best DVN (fnet, pictures)".into(),
        format!(
            "seed {}, best weights ({:.1} hits at cap 100)",
            runs[best].seed, runs[best].best_hits
        ),
    ));
    let hits: Vec<Vec<f64>> = runs
        .iter()
        .map(|r| r.metrics.iter().map(|m| m.hits as f64).collect())
        .collect();
    let judged = crate::rules::learns(&hits);
    out.agrees = judged.agrees;
    out.rule = judged.rule;
    let ma = format!(
        "{:.2} [{:.2}, {:.2}]",
        b.mean.last().unwrap_or(&0.0),
        b.lo.last().unwrap_or(&0.0),
        b.hi.last().unwrap_or(&0.0)
    );
    out.verdict = format!(
        "{}; mean hits {first:.2} in the first 50 episodes → {last:.2} in the last 50 (moving average {ma}); {:.0} s a run vs the thesis's 1848 s",
        judged.detail,
        mean(&runs.iter().map(|r| r.wall_s).collect::<Vec<_>>())
    );
    Ok(out)
}
