//! Figure 4.7: mean hits against the search horizon, RR against RR + DVN, at the thesis's
//! 10 ms (5 600 frames) a decision, with the DVN of moderate strength.

use crate::common::{env, eval, pm, spent, EVAL_SEED, SPENT_COLUMNS, THESIS_10MS};
use crate::experiment::{Io, ModelRef, Outcome, Scale};
use crate::stats::mean;
use pong_agents::{AgentConfig, Budget, RolloutConfig};
use pong_env::Game;
use pong_run::plot::{Chart, Series};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// Everything figure 4.7's run reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// The horizons D.
    pub horizons: Vec<u32>,
    /// Episodes a point.
    pub episodes: u64,
    /// Simulated frames a decision.
    pub budget_frames: u64,
    /// The DVN (of moderate strength, from fig. 4.1).
    pub dvn: ModelRef,
    /// The seed of the verdict rule's resampling.
    pub seed: u64,
    /// Evaluation episode i uses seed `eval_seed + i` (the evaluation range).
    pub eval_seed: u64,
}

/// The config at `scale`.
pub fn config(scale: Scale, seed: u64) -> Config {
    Config {
        horizons: scale.pick(
            vec![1, 5],
            vec![1, 2, 3, 5, 10, 20, 30, 50],
            (1..=60).collect(),
        ),
        episodes: scale.pick(2, 10, 25),
        budget_frames: scale.pick(200, THESIS_10MS, THESIS_10MS),
        dvn: ModelRef::new("dvn-moderate.safetensors"),
        seed,
        eval_seed: EVAL_SEED + seed,
    }
}

/// Sweeps the horizons with and without the DVN.
pub fn run(c: &Config, io: &Io) -> anyhow::Result<Outcome> {
    let game = Game::new(env("small")?)?;
    let hs = &c.horizons;
    let n = c.episodes;
    io.bar.set_length(n * (2 * hs.len() as u64 + 1));
    let dvn = io.models(Some(&c.dvn), None)?;
    let greedy = eval(io, &game, &AgentConfig::greedy(), &dvn, n, c.eval_seed)?;
    let mut csv = format!("horizon,agent,mean_hits,se,episodes,{SPENT_COLUMNS}\n");
    let mut rr = Vec::new();
    let mut dv = Vec::new();
    // Per-episode hits, [horizon][0: RR, 1: RR + DVN].
    let mut episodes: Vec<[Vec<f64>; 2]> = Vec::new();
    for &h in hs {
        let mut both_hits: [Vec<f64>; 2] = [Vec::new(), Vec::new()];
        for (k, (name, out)) in [("rollout", &mut rr), ("rollout-dvn", &mut dv)]
            .into_iter()
            .enumerate()
        {
            let budget = Budget::Frames(c.budget_frames);
            let agent = AgentConfig::rollout(k == 1, RolloutConfig::new(h, budget));
            let r = eval(io, &game, &agent, &dvn, n, c.eval_seed)?;
            writeln!(
                csv,
                "{h},{name},{:.4},{:.4},{n},{}",
                r.mean_hits,
                r.stderr_hits(),
                spent(&r)
            )?;
            out.push((h as f64, r.mean_hits, r.stderr_hits()));
            both_hits[k] = r.hits();
        }
        episodes.push(both_hits);
    }
    // Bands: bootstrap 95% intervals of each point's mean over its episodes (inside [0, 15]).
    let series = |name: &str, pts: &[(f64, f64, f64)], k: usize, color| {
        let mut s = Series::line(name, pts.iter().map(|p| (p.0, p.1)).collect(), color, true);
        s.band = pts
            .iter()
            .zip(&episodes)
            .map(|(p, e)| {
                let (lo, hi) = crate::stats::bootstrap_mean_ci(&e[k], 1000, p.0 as u64);
                (p.0, lo, hi)
            })
            .collect();
        s
    };
    let x1 = *hs.last().unwrap_or(&1) as f64;
    let chart = Chart {
        title: format!(
            "Single pong, {} frames (10 ms) a decision, {n} episodes a point (band: bootstrap 95% CI)",
            c.budget_frames
        ),
        x_label: "search horizon D".into(),
        y_label: "mean hits".into(),
        series: vec![
            series("search (RR)", &rr, 0, 0),
            series("DVN + search (RR + DVN)", &dv, 1, 3),
            Series::line(
                &format!("greedy DVN alone ({:.2})", greedy.mean_hits),
                vec![(1.0, greedy.mean_hits), (x1, greedy.mean_hits)],
                2,
                false,
            ),
        ],
        marks: vec![],
        log_x: false,
    };
    let points: Vec<crate::rules::HorizonPoint> = hs
        .iter()
        .zip(&episodes)
        .map(|(&horizon, [rr, dvn])| crate::rules::HorizonPoint { horizon, rr, dvn })
        .collect();
    let judged = crate::rules::dvn_shortens_horizon(&points, c.seed);
    let episodes_file = crate::table::write_episodes(
        io,
        "fig4.7-episodes.csv",
        &["horizon", "agent"],
        points.iter().flat_map(|p| {
            [
                (vec![p.horizon.to_string(), "rollout".into()], p.rr),
                (vec![p.horizon.to_string(), "rollout-dvn".into()], p.dvn),
            ]
        }),
    )?;
    let low: Vec<usize> = (0..hs.len()).filter(|&i| hs[i] <= 10).collect();
    let gain = mean(&low.iter().map(|&i| dv[i].1 - rr[i].1).collect::<Vec<_>>());
    Ok(Outcome {
        csv: Some(csv),
        chart: Some(chart),
        extra_files: vec![episodes_file],
        facts: vec![
            ("episodes a point".into(), n.to_string()),
            (
                "budget".into(),
                format!(
                    "{} simulated frames a decision (10 ms of the thesis's Python)",
                    c.budget_frames
                ),
            ),
            (
                "DVN".into(),
                format!(
                    "moderate ({}), greedy alone {}",
                    c.dvn.0,
                    pm(greedy.mean_hits, greedy.stderr_hits())
                ),
            ),
            (
                "mean gain of the DVN at D ≤ 10".into(),
                format!("{gain:+.2} hits"),
            ),
        ],
        agrees: judged.agrees,
        rule: judged.rule,
        verdict: judged.detail,
        notes: vec![],
    })
}
