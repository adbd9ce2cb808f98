//! The stress table on the real clock (ours, not the thesis's): every agent at every time
//! budget and simulated cost a frame, its DVN's own cost charged to the budget.

use crate::common::{env, eval, quoted, Named, EVAL_SEED};
use crate::experiment::{Io, ModelRef, Outcome, Scale};
use pong_agents::{Budget, SimCost};
use pong_env::Game;
use pong_run::plot::{Chart, Series};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::time::Duration;

/// Everything the stress table's run reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// Time budgets a decision, ms.
    pub budgets_ms: Vec<f64>,
    /// Simulated costs a frame, µs.
    pub costs_us: Vec<u32>,
    /// Episodes a point.
    pub episodes: u64,
    /// The agents, `budget` and `cost` appended: RR, RR + DVN, RR + DVN with common random
    /// numbers across root actions.
    pub agents: Vec<Named>,
    /// The DVN of the `-dvn` agents.
    pub dvn: ModelRef,
    /// Evaluation episode i uses seed `eval_seed + i` (the evaluation range).
    pub eval_seed: u64,
    /// The verdict rule (part of the config, so that a changed rule reruns the experiment).
    pub rule: String,
}

/// The config at `scale`.
pub fn config(scale: Scale, seed: u64) -> Config {
    Config {
        // Up to 5 ms: 10 and 20 ms would make the run 4.5 times longer (~3 000 decisions an episode).
        budgets_ms: scale.pick(vec![0.1], vec![1.0], vec![0.5, 1.0, 2.0, 5.0]),
        costs_us: vec![0, 5, 50],
        episodes: scale.pick(1, 2, 4),
        agents: [
            "rollout:horizon=20",
            "rollout-dvn:horizon=20",
            "rollout-dvn:horizon=20,crn=true",
        ]
        .map(Named::new)
        .to_vec(),
        dvn: ModelRef::new("dvn-moderate.safetensors"),
        eval_seed: EVAL_SEED + seed,
        rule: crate::rules::TARGET.id.to_string(),
    }
}

/// How far apart in x (relative) the chart draws neighbouring series.
const NUDGE: f64 = 0.025;

/// The factor by which the chart shifts the `i`-th of `n` series in x: symmetric around 1,
/// [`NUDGE`] apart (the data are unchanged; only where they are drawn).
fn nudge(i: usize, n: usize) -> f64 {
    1.0 + NUDGE * (i as f64 - (n as f64 - 1.0) / 2.0)
}

/// Per agent and cost: (budget ms, hits, frames a decision) at each budget.
type Row = (usize, u32, Vec<(f64, f64, f64)>);

/// Plays every cell against the clock. The numbers depend on the machine and its load, so every
/// result column is named `wall_…`.
pub fn run(c: &Config, io: &Io) -> anyhow::Result<Outcome> {
    let game = Game::new(env("small")?)?;
    let n = c.episodes;
    let dvn = io.models(Some(&c.dvn), None)?;
    io.bar
        .set_length(n * (c.agents.len() * c.costs_us.len() * c.budgets_ms.len()) as u64);
    let mut csv = String::from(
        "budget_ms,cost_us,agent,wall_mean_hits,wall_se,wall_sim_frames_per_decision,wall_decisions_per_s\n",
    );
    let mut series = Vec::new();
    let mut at: Vec<Row> = Vec::new();
    let names = ["RR", "RR + DVN", "RR + DVN, CRN"];
    for (
        k,
        Named {
            label: agent,
            agent: spec,
        },
    ) in c.agents.iter().enumerate()
    {
        for (j, &cost) in c.costs_us.iter().enumerate() {
            let mut pts = Vec::new();
            let mut errs = Vec::new();
            for &ms in &c.budgets_ms {
                io.bar
                    .set_message(format!("{agent} at {ms} ms, {cost} µs a frame"));
                let cell = spec
                    .clone()
                    .with_budget(Budget::from_ms(ms))
                    .with_cost(SimCost::new(Duration::from_micros(cost.into())));
                let r = eval(io, &game, &cell, &dvn, n, c.eval_seed)?;
                writeln!(
                    csv,
                    "{ms},{cost},{},{:.4},{:.4},{:.1},{:.0}",
                    quoted(agent),
                    r.mean_hits,
                    r.stderr_hits(),
                    r.sim_frames_per_decision,
                    r.decisions_per_s
                )?;
                pts.push((ms, r.mean_hits, r.sim_frames_per_decision));
                errs.push((ms, r.mean_hits, r.stderr_hits()));
            }
            let name = names.get(k).copied().unwrap_or(agent.as_str());
            // Drawn offset in x, the i-th series by the factor `nudge(i)`, so that series
            // with equal values (many hold 15 hits) stay visible side by side; the CSV and
            // the facts keep the budgets as run.
            let shift = nudge(series.len(), c.agents.len() * c.costs_us.len());
            let line = Series::line(
                &format!("{name}, D = 20, {cost} µs a frame"),
                pts.iter().map(|p| (p.0 * shift, p.1)).collect(),
                j + 3 * k,
                k > 0,
            )
            .with_errors(
                errs.iter()
                    .map(|&(ms, m, se)| (ms * shift, m - se, m + se))
                    .collect(),
            );
            series.push(if k == 0 { line.dashed() } else { line });
            at.push((k, cost, pts));
        }
    }
    let chart = Chart {
        title: format!("Stress test on the real clock ({n} episodes a point)"),
        x_label: format!(
            "time budget per decision (ms; series drawn offset by up to ±{:.0}% in x to stay visible)",
            100.0 * (NUDGE * ((c.agents.len() * c.costs_us.len()) as f64 - 1.0) / 2.0)
        ),
        y_label: "mean hits (bars: ±1 standard error)".into(),
        series,
        marks: vec![],
        log_x: true,
    };
    let pick = |agent: usize, cost: u32, ms: f64| {
        at.iter()
            .find(|(k, c, _)| *k == agent && *c == cost)
            .and_then(|(_, _, pts)| pts.iter().find(|p| p.0 == ms).copied())
    };
    let mut facts = vec![("episodes a point".into(), n.to_string())];
    for (k, cost, pts) in &at {
        facts.push((
            format!("{}, {cost} µs a frame", c.agents[*k].label),
            pts.iter()
                .map(|(ms, h, f)| format!("{ms} ms: {h:.2} ({f:.0} frames)"))
                .collect::<Vec<_>>()
                .join("; "),
        ));
    }
    // Ours, not the thesis's: the target (RR collapses, RR + DVN holds on at 1 ms and 5 µs a
    // frame) is judged, the verdict is "no claim".
    let verdict = match (pick(0, 5, 1.0), pick(1, 5, 1.0), pick(2, 5, 1.0)) {
        (Some(rr), Some(dvn), Some(crn)) => {
            let collapses = rr.1 < 3.0;
            let holds = dvn.1 >= 14.0 || crn.1 >= 14.0;
            format!(
                "target {}: at 1 ms and 5 µs a frame ({:.0} frames a decision): RR {:.2} hits ({}), RR + DVN (D = 20) {:.2}, with common random numbers {:.2} ({})",
                if collapses && holds { "met" } else { "missed" },
                dvn.2,
                rr.1,
                if collapses { "collapses below 3" } else { "does not collapse" },
                dvn.1,
                crn.1,
                if holds { "holds ≥ 14" } else { "below 14" }
            )
        }
        _ => "the 1 ms, 5 µs point is not in this scale's table".to_string(),
    };
    Ok(Outcome {
        csv: Some(csv),
        chart: Some(chart),
        facts,
        notes: vec![format!(
            "Against the real clock: `budget=T ms,cost=C us`, the busy loop calibrated once per process; episodes run on all cores at once, one per core. Results depend on the machine and on its load, so the table's result columns are named `wall_…`. The DVN is `{}`, as in fig. 4.8 (which models time as frames); here its forward pass is charged to the budget. `crn=true` (common random numbers): the j-th playout of every root action continues with the same random actions, so the actions are compared on the same futures.",
            c.dvn.0
        )],
        ..Outcome::no_claim(crate::rules::TARGET, verdict)
    })
}
