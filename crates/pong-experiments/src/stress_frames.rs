//! Figure 4.8: the stress test — mean hits against the time budget with a simulated cost a
//! frame, RR and RR + DVN at three horizons, and the greedy DVN. Time is modelled as frames, so
//! the figure is reproducible to the bit. The DVN's evaluations are charged to the budget at the
//! thesis's cost ratio (a Python network call against a Python frame) and, in a second set of
//! lines, at this project's (the network's own cost in frames).

use crate::common::{env, eval, pm, spent, EVAL_SEED, FRAMES_PER_MS, SPENT_COLUMNS};
use crate::experiment::{Io, ModelRef, Outcome, Scale};
use crate::stats::mean;
use pong_agents::{AgentConfig, Budget, RolloutConfig};
use pong_env::Game;
use pong_run::plot::{moving_average, Chart, Series};
use pong_run::Models;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// Simulated cost a frame in the stress test, µs.
const COST_US: f64 = 5.0;

/// Python frames one DVN call cost the thesis's search, as `scripts/thesis-cost-ratio`
/// measured it on the reference machine (docs/experiments.md, "Budgets").
const THESIS_NET_FRAMES: f64 = 15.7;

/// Everything figure 4.8's run reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// Time budgets a decision, ms.
    pub budgets_ms: Vec<f64>,
    /// Episodes a point.
    pub episodes: u64,
    /// Simulated cost a frame, µs.
    pub cost_us: f64,
    /// Frames the thesis's search got through a millisecond without the cost.
    pub frames_per_ms: f64,
    /// What one DVN call cost the thesis's search in its (Python) frames: a PyTorch call of
    /// the 5→64→1 net on one state against a step of the Python implementation of the rules,
    /// measured by `scripts/thesis-cost-ratio`.
    pub thesis_net_frames: f64,
    /// Horizons D of RR and RR + DVN.
    pub horizons: Vec<u32>,
    /// The DVN (of moderate strength, from fig. 4.1).
    pub dvn: ModelRef,
    /// The seed of the verdict rule's resampling.
    pub seed: u64,
    /// Evaluation episode i uses seed `eval_seed + i` (the evaluation range).
    pub eval_seed: u64,
    /// The verdict rule (part of the config, so that a changed rule reruns the experiment).
    pub rule: String,
}

/// The config at `scale`.
pub fn config(scale: Scale, seed: u64) -> Config {
    Config {
        budgets_ms: scale.pick(
            vec![0.5, 2.0],
            vec![0.25, 0.5, 1.0, 2.0, 3.0, 5.0, 8.0, 12.0, 20.0],
            vec![
                0.25, 0.5, 0.75, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0, 12.0, 15.0, 20.0,
            ],
        ),
        episodes: scale.pick(2, 15, 15),
        cost_us: COST_US,
        frames_per_ms: FRAMES_PER_MS,
        thesis_net_frames: THESIS_NET_FRAMES,
        horizons: vec![20, 50, 100],
        dvn: ModelRef::new("dvn-moderate.safetensors"),
        seed,
        eval_seed: EVAL_SEED + seed,
        rule: crate::rules::BEST_AT_EVERY_BUDGET.id.to_string(),
    }
}

/// Frames a time budget of `ms` buys: `T / (1/frames_per_ms + cost)`.
fn frames(c: &Config, ms: f64) -> u64 {
    (ms * 1000.0 / frame_us(c)).floor() as u64
}

/// A modelled frame's time, µs: a Python frame of the thesis's search plus the simulated cost.
fn frame_us(c: &Config) -> f64 {
    1000.0 / c.frames_per_ms + c.cost_us
}

/// What a DVN evaluation is charged in modelled frames at the thesis's ratio: its Python call's
/// time (which pays no simulated cost) over a modelled frame's, rounded up.
fn thesis_netcost(c: &Config) -> u64 {
    (c.thesis_net_frames * 1000.0 / c.frames_per_ms / frame_us(c)).ceil() as u64
}

/// (legend, moving-average points, colour, mean over budgets) of one agent's line.
type Line = (String, Vec<(f64, f64)>, usize, f64);

/// The figure: search alone dashed, DVN + search solid, a colour per D, as in the thesis.
fn chart(c: &Config, lines: &[Line], n_rr: usize, greedy_hits: f64) -> Chart {
    let mut series: Vec<Series> = lines
        .iter()
        .enumerate()
        .map(|(i, (name, pts, color, _))| {
            let line = Series::line(name, pts.clone(), *color, i >= n_rr);
            if i < n_rr {
                line.dashed()
            } else {
                line
            }
        })
        .collect();
    let budgets = &c.budgets_ms;
    let (b0, b1) = (budgets[0], *budgets.last().unwrap_or(&1.0));
    series.push(Series::line(
        &format!("greedy DVN ({greedy_hits:.2})"),
        vec![(b0, greedy_hits), (b1, greedy_hits)],
        7,
        true,
    ));
    Chart {
        title: format!(
            "Stress test: {} µs simulated cost a frame, {} episodes a point, moving average of 5 budgets",
            c.cost_us, c.episodes
        ),
        x_label: "time budget per decision (ms)".into(),
        y_label: "mean hits".into(),
        series,
        marks: vec![],
        log_x: false,
    }
}

/// RR and RR + DVN at every horizon and budget.
struct Swept {
    /// The CSV's rows so far (with its header).
    csv: String,
    /// One drawn line a search and horizon (moving average of 5).
    lines: Vec<Line>,
    /// Mean hits over the three smallest budgets, per line.
    first3: Vec<f64>,
    /// Hits per episode at every budget, per line (the rule pairs them by episode).
    per_episode: Vec<(String, Vec<Vec<f64>>)>,
    /// Per line, `(work spent per decision, mean hits, standard error)` at every budget.
    spent_points: Vec<Vec<(f64, f64, f64)>>,
}

/// The figure again with the budget actually spent on the x-axis: each point a budget's mean
/// work per decision (simulated frames plus network evaluations at their charge) and its mean
/// hits (not averaged over budgets), ± one standard error.
fn spent_chart(
    c: &Config,
    lines: &[Line],
    spent: &[Vec<(f64, f64, f64)>],
    greedy: &pong_agents::EvalReport,
) -> Chart {
    let n_rr = c.horizons.len();
    let mut series: Vec<Series> = lines
        .iter()
        .zip(spent)
        .enumerate()
        .map(|(i, ((name, _, color, _), pts))| {
            let line = Series::line(
                name,
                pts.iter().map(|p| (p.0, p.1)).collect(),
                *color,
                i >= n_rr,
            )
            .with_errors(pts.iter().map(|p| (p.0, p.1 - p.2, p.1 + p.2)).collect());
            if i < n_rr {
                line.dashed()
            } else {
                line
            }
        })
        .collect();
    series.push(
        Series::line(
            "greedy DVN",
            vec![(greedy.work.mean, greedy.mean_hits)],
            7,
            true,
        )
        .with_errors(vec![(
            greedy.work.mean,
            greedy.mean_hits - greedy.stderr_hits(),
            greedy.mean_hits + greedy.stderr_hits(),
        )]),
    );
    Chart {
        title: format!(
            "Stress test by the budget spent: {} episodes a point, ± one standard error",
            c.episodes
        ),
        x_label: "work spent per decision (modelled frames: simulated frames + DVN evaluations at their charge)".into(),
        y_label: "mean hits".into(),
        series,
        marks: vec![],
        log_x: true,
    }
}

/// Plays RR and RR + DVN at every horizon and budget of `c`, the DVN's evaluations charged at
/// the thesis's ratio and at `dvn_cost`, its own cost in frames.
fn sweep(c: &Config, io: &Io, game: &Game, dvn: &Models, dvn_cost: u64) -> anyhow::Result<Swept> {
    let budgets = &c.budgets_ms;
    let (n, hs) = (c.episodes, &c.horizons);
    let mut csv =
        format!("budget_ms,frames,agent,netcost,horizon,mean_hits,se,ma5,{SPENT_COLUMNS}\n");
    let mut lines: Vec<Line> = Vec::new();
    let mut first3 = Vec::new();
    let mut per_episode: Vec<(String, Vec<Vec<f64>>)> = Vec::new();
    let mut spent_points = Vec::new();
    // RR, RR + DVN charged at the thesis's ratio, RR + DVN charged the net's own cost.
    let kinds = [
        ("rollout", None, "search"),
        ("rollout-dvn", Some(thesis_netcost(c)), "DVN + search"),
        ("rollout-dvn", None, "DVN + search, our net cost"),
    ];
    for (k, &(name, netcost, label)) in kinds.iter().enumerate() {
        for (j, &h) in hs.iter().enumerate() {
            let mut pts = Vec::new();
            let mut ses = Vec::new();
            let mut hits = Vec::new();
            let mut spent_rows = Vec::new();
            let mut by_spent = Vec::new();
            for &ms in budgets {
                let budget = Budget::Frames(frames(c, ms));
                let search = RolloutConfig {
                    netcost,
                    ..RolloutConfig::new(h, budget)
                };
                let agent = AgentConfig::rollout(k > 0, search);
                let r = eval(io, game, &agent, dvn, n, c.eval_seed)?;
                pts.push((ms, r.mean_hits));
                ses.push(r.stderr_hits());
                hits.push(r.hits());
                spent_rows.push(spent(&r));
                by_spent.push((r.work.mean, r.mean_hits, r.stderr_hits()));
            }
            let ys: Vec<f64> = pts.iter().map(|p| p.1).collect();
            let ma = moving_average(&ys, 5);
            let charged = match (k, netcost) {
                (0, _) => "0".to_string(),
                (_, Some(n)) => n.to_string(),
                (_, None) => dvn_cost.to_string(),
            };
            for (i, &(ms, y)) in pts.iter().enumerate() {
                writeln!(
                    csv,
                    "{ms},{},{name},{charged},{h},{y:.4},{:.4},{:.4},{}",
                    frames(c, ms),
                    ses[i],
                    ma[i],
                    spent_rows[i]
                )?;
            }
            per_episode.push((format!("{label}, D = {h}"), hits));
            spent_points.push(by_spent);
            lines.push((
                format!("{label}, D = {h}"),
                budgets.iter().copied().zip(ma).collect(),
                if k == 2 {
                    [4, 5, 6][j % 3]
                } else {
                    [3, 0, 2][j % 3]
                },
                mean(&ys),
            ));
            first3.push(mean(&ys[..ys.len().min(3)]));
        }
    }
    Ok(Swept {
        csv,
        lines,
        first3,
        per_episode,
        spent_points,
    })
}

/// Sweeps the budgets for every agent and horizon.
pub fn run(c: &Config, io: &Io) -> anyhow::Result<Outcome> {
    let game = Game::new(env("small")?)?;
    let budgets = &c.budgets_ms;
    let n = c.episodes;
    let hs = &c.horizons;
    io.bar
        .set_length(n * (3 * hs.len() * budgets.len()) as u64 + n);
    let dvn = io.models(Some(&c.dvn), None)?;
    let dvn_cost = match dvn.inputs().model {
        Some((_, ck)) => pong_agents::ValueNet::from_checkpoint(ck).cost(),
        None => anyhow::bail!("fig4.8 needs its DVN"),
    };
    let greedy = eval(io, &game, &AgentConfig::greedy(), &dvn, n, c.eval_seed)?;
    let Swept {
        mut csv,
        lines,
        first3,
        per_episode,
        spent_points,
    } = sweep(c, io, &game, &dvn, dvn_cost)?;
    pong_run::plot::write_chart(
        &io.path("fig4.8-spent"),
        &spent_chart(c, &lines, &spent_points, &greedy),
    )?;
    for &ms in budgets {
        writeln!(
            csv,
            "{ms},0,greedy,{dvn_cost},0,{:.4},{:.4},{:.4},{}",
            greedy.mean_hits,
            greedy.stderr_hits(),
            greedy.mean_hits,
            spent(&greedy)
        )?;
    }
    let n_rr = hs.len();
    let chart = chart(c, &lines, n_rr, greedy.mean_hits);
    let best = lines
        .iter()
        .max_by(|a, b| a.3.total_cmp(&b.3))
        .map(|l| l.0.clone())
        .unwrap_or_default();
    let dvn20 = lines[n_rr].3;
    let rr_best = lines[..n_rr].iter().map(|l| l.3).fold(0.0, f64::max);
    let dvn_worst = lines[n_rr..2 * n_rr]
        .iter()
        .map(|l| l.3)
        .fold(f64::INFINITY, f64::min);
    let rr_below = rr_best < dvn_worst;
    // The thesis: with little time the shallow RR (D = 20) beats the deeper ones.
    let scarce_best = (0..n_rr)
        .max_by(|&a, &b| first3[a].total_cmp(&first3[b]))
        .map(|i| hs[i])
        .unwrap_or(20);
    // The rule: DVN + search at D = 20 against every other line and the greedy DVN, per budget.
    let greedy_hits: Vec<f64> = greedy.hits();
    let target = per_episode[n_rr].1.clone();
    // Against the other lines at the thesis's cost ratio (not its own variant with the cheaper
    // net) and the greedy DVN.
    let mut others: Vec<(String, Vec<Vec<f64>>)> = per_episode
        .iter()
        .enumerate()
        .filter(|(i, _)| *i != n_rr && *i < 2 * n_rr)
        .map(|(_, l)| l.clone())
        .collect();
    others.push(("greedy DVN".into(), vec![greedy_hits; budgets.len()]));
    let labels: Vec<String> = budgets.iter().map(|ms| format!("{ms} ms")).collect();
    let judged = crate::rules::best_at_every_budget(&labels, &target, &others, c.seed);
    // Every line's hits per episode and budget, with its part in the rule.
    let role = |i: usize| match i {
        i if i == n_rr => "target",
        i if i < 2 * n_rr => "other",
        _ => "not judged",
    };
    let mut rows: Vec<(Vec<String>, &[f64])> = Vec::new();
    for (i, (name, hits)) in per_episode.iter().enumerate() {
        for (label, h) in labels.iter().zip(hits) {
            rows.push((vec![label.clone(), name.clone(), role(i).into()], h));
        }
    }
    let greedy_line = &others[others.len() - 1];
    for (label, h) in labels.iter().zip(&greedy_line.1) {
        rows.push((
            vec![label.clone(), greedy_line.0.clone(), "other".into()],
            h,
        ));
    }
    let episodes_file =
        crate::table::write_episodes(io, "fig4.8-episodes.csv", &["budget", "line", "role"], rows)?;
    let agrees = judged.agrees;
    let mut facts = vec![
        ("episodes a point".into(), n.to_string()),
        (
            "frames a budget buys".into(),
            budgets
                .iter()
                .map(|&ms| format!("{ms} ms → {}", frames(c, ms)))
                .collect::<Vec<_>>()
                .join(", "),
        ),
        (
            "greedy DVN".into(),
            pm(greedy.mean_hits, greedy.stderr_hits()),
        ),
        (
            "a DVN evaluation is charged".into(),
            format!(
                "{} modelled frames at the thesis's ratio ({} Python frames a call), {dvn_cost} at ours",
                thesis_netcost(c),
                c.thesis_net_frames
            ),
        ),
    ];
    for l in &lines {
        facts.push((
            format!("{} (mean over budgets)", l.0),
            format!("{:.2}", l.3),
        ));
    }
    Ok(Outcome {
        csv: Some(csv),
        chart: Some(chart),
        extra_files: vec![
            episodes_file,
            "fig4.8-spent.svg".into(),
            "fig4.8-spent.png".into(),
        ],
        facts,
        agrees,
        rule: judged.rule,
        verdict: format!(
            "DVN + search D = 20 {}; best on average over budgets: {best}; every RR below every RR + DVN on average: {}; greedy DVN {:.2} vs RR + DVN D = 20 {dvn20:.2}; at the 3 smallest budgets the best RR has D = {scarce_best} (thesis: 20)",
            judged.detail,
            if rr_below { "yes" } else { "no" },
            greedy.mean_hits
        ),
        notes: vec![format!(
            "Time budgets are modelled as frames: T buys T / (1/{} ms + {} µs) frames, so the figure is reproducible. Every DVN evaluation is charged to that budget: at the thesis's ratio, a Python call of the net costing {} Python frames (`scripts/thesis-cost-ratio`), so {} modelled frames; the lines \"our net cost\" charge the net's own cost in frames of this implementation ({dvn_cost}) and are left out of the rule. `eval --agent rollout-dvn:horizon=20,budget=2ms,cost=5us` runs the same against the clock.",
            c.frames_per_ms, c.cost_us, c.thesis_net_frames, thesis_netcost(c)
        )],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// T / (1/560 ms + 5 µs): 1 ms → 1000 / 6.7857 = 147.4, 20 ms → 2947.4 frames.
    #[test]
    fn stress_budgets_in_frames() {
        let c = config(Scale::Full, 1);
        assert_eq!(frames(&c, 1.0), 147);
        assert_eq!(frames(&c, 20.0), 2947);
        assert_eq!(crate::common::THESIS_10MS as f64, 10.0 * FRAMES_PER_MS);
        // A 15.7-frame Python call: 15.7 · 1.786 µs = 28.0 µs over 6.786 µs a frame → 5.
        assert_eq!(thesis_netcost(&c), 5);
    }
}
