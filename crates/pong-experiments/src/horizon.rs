//! Figure 4.7: mean hits against the search horizon, RR against RR + DVN, at the thesis's
//! 10 ms (5 600 frames) a decision, with the DVN of moderate strength.

use crate::common::{both, env, eval, pm, THESIS_10MS};
use crate::experiment::{Io, ModelRef, Outcome, Scale};
use crate::stats::mean;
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
    /// Episode i uses seed `seed + i`.
    pub seed: u64,
}

/// The config at `scale`.
pub fn config(scale: Scale, seed: u64) -> Config {
    Config {
        horizons: scale.pick(
            vec![1, 5],
            vec![1, 2, 3, 5, 8, 10, 15, 20, 30, 40, 50, 60],
            (1..=60).collect(),
        ),
        episodes: scale.pick(2, 25, 25),
        budget_frames: scale.pick(200, THESIS_10MS, THESIS_10MS),
        dvn: ModelRef::new("dvn-moderate.safetensors"),
        seed,
    }
}

/// Sweeps the horizons with and without the DVN.
pub fn run(c: &Config, io: &Io) -> anyhow::Result<Outcome> {
    let game = Game::new(env("small")?)?;
    let hs = &c.horizons;
    let n = c.episodes;
    io.bar.set_length(n * (2 * hs.len() as u64 + 1));
    let dvn = io.models(Some(&c.dvn), None)?;
    let greedy = eval(io, &game, "greedy", &dvn, n, c.seed)?;
    let mut csv = String::from("horizon,agent,mean_hits,se,episodes,sim_frames_per_decision\n");
    let mut rr = Vec::new();
    let mut dv = Vec::new();
    for &h in hs {
        for (name, out) in [("rollout", &mut rr), ("rollout-dvn", &mut dv)] {
            let spec = format!("{name}:horizon={h},budget={}frames", c.budget_frames);
            let r = eval(io, &game, &spec, &dvn, n, c.seed)?;
            writeln!(
                csv,
                "{h},{name},{:.4},{:.4},{n},{:.1}",
                r.mean_hits,
                r.stderr_hits(),
                r.sim_frames_per_decision
            )?;
            out.push((h as f64, r.mean_hits, r.stderr_hits()));
        }
    }
    let series = |name: &str, pts: &[(f64, f64, f64)], color| {
        let mut s = Series::line(name, pts.iter().map(|p| (p.0, p.1)).collect(), color, true);
        s.band = pts.iter().map(|p| (p.0, p.1 - p.2, p.1 + p.2)).collect();
        s
    };
    let x1 = *hs.last().unwrap_or(&1) as f64;
    let chart = Chart {
        title: format!(
            "Single pong, {} frames (10 ms) a decision, {n} episodes a point (band: ± se)",
            c.budget_frames
        ),
        x_label: "search horizon D".into(),
        y_label: "mean hits".into(),
        series: vec![
            series("search (RR)", &rr, 0),
            series("DVN + search (RR + DVN)", &dv, 3),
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
    let first_at =
        |pts: &[(f64, f64, f64)], level: f64| pts.iter().find(|p| p.1 >= level).map(|p| p.0 as u32);
    let show = |d: Option<u32>| d.map(|d| d.to_string()).unwrap_or("never".into());
    let (d_dvn, d_rr) = (first_at(&dv, 14.0), first_at(&rr, 14.0));
    let low: Vec<usize> = (0..hs.len()).filter(|&i| hs[i] <= 10).collect();
    let gain = mean(&low.iter().map(|&i| dv[i].1 - rr[i].1).collect::<Vec<_>>());
    let near10 = d_dvn.is_some_and(|d| d <= 15);
    let sooner = match (d_dvn, d_rr) {
        (Some(a), Some(b)) => a < b,
        (Some(_), None) => true,
        _ => false,
    };
    Ok(Outcome {
        csv: Some(csv),
        chart: Some(chart),
        extra_files: vec![],
        facts: vec![
            ("episodes a point".into(), n.to_string()),
            ("budget".into(), format!("{} simulated frames a decision (10 ms of the thesis's Python)", c.budget_frames)),
            ("DVN".into(), format!("moderate ({}), greedy alone {}", c.dvn.0, pm(greedy.mean_hits, greedy.stderr_hits()))),
            ("first D with ≥ 14 mean hits: RR + DVN / RR".into(), format!("{} / {} (thesis ≈ 10 / ≈ 30)", show(d_dvn), show(d_rr))),
            ("mean gain of the DVN at D ≤ 10".into(), format!("{gain:+.2} hits")),
        ],
        agrees: both(near10 && sooner, gain > 1.0),
        rule: crate::rules::AD_HOC,
        verdict: format!(
            "RR + DVN reaches 14 hits at D = {}, RR alone at D = {} (thesis ≈ 10 and ≈ 30); the DVN adds {gain:+.2} hits on average at D ≤ 10",
            show(d_dvn),
            show(d_rr)
        ),
        notes: vec![],
    })
}
