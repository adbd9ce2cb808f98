//! `beyond.coordination` (ours; thesis §5.1 asks to "study the coordination and cooperation of
//! the rackets"): how the two rackets of double pong share the work under each player — the
//! exhaustive oracle, greedy on the slack formula, the general recipe's nets of
//! `beyond.double` and `beyond.double-2ball` played greedily, and every planner with and
//! without those nets at one matched frame budget (the net's evaluations charged). Measured
//! frame by frame ([`pong_agents::Coordination`]): each racket's share of the hits, how often
//! the racket nearer the landing point took the ball, collisions and near-collisions, and the
//! distance the rackets keep.

use super::mastery::{DOUBLE, DOUBLE_2BALL};
use super::{models_for, pct, EVAL_SEED};
use crate::common::{env, quoted, Named};
use crate::experiment::{Io, ModelRef, Outcome, Scale};
use pong_agents::{evaluate_coordination, Budget, Coordination, EvalReport};
use pong_env::Game;
use pong_run::plot::{Chart, Series};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;

/// One game and the nets trained on it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CoordGame {
    /// The env preset.
    pub env: String,
    /// The kept nets of its mastery experiment, one per training seed.
    pub nets: Vec<ModelRef>,
}

/// Everything the experiment reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// `double` and `double-2ball`.
    pub games: Vec<CoordGame>,
    /// Agents without a network.
    pub plain: Vec<Named>,
    /// Agents guided by each game's nets.
    pub learned: Vec<Named>,
    /// Episodes per agent, game and net.
    pub episodes: u64,
    /// The first evaluation episode's seed.
    pub eval_seed: u64,
}

/// The frame budget of every planner (frames and network evaluations at their cost).
pub const BUDGET_FRAMES: u64 = 2_000;

/// The config at `scale`, reading the nets of the mastery runs of seed `seed`.
pub fn config(scale: Scale, seed: u64) -> Config {
    let games = [&DOUBLE, &DOUBLE_2BALL]
        .into_iter()
        .map(|m| {
            let c = m.config(scale, seed);
            CoordGame {
                env: c.env.clone(),
                nets: c
                    .seeds
                    .iter()
                    .map(|s| ModelRef::new(&format!("{}-s{s}/model.safetensors", c.id)))
                    .collect(),
            }
        })
        .collect();
    let frames = scale.pick(1_000, BUDGET_FRAMES, BUDGET_FRAMES);
    let named = |list: &[&str]| -> Vec<Named> {
        list.iter()
            .map(|a| {
                let n = Named::new(a);
                match n.agent.budget() {
                    Some(_) => {
                        let agent = n.agent.clone().with_budget(Budget::Frames(frames));
                        n.with_agent(agent)
                    }
                    None => n,
                }
            })
            .collect()
    };
    Config {
        games,
        plain: named(&[
            "oracle",
            "slack",
            "rollout:crn=true",
            "mcts:norm=true",
            "gumbel",
        ]),
        learned: named(&[
            "greedy",
            "rollout-dvn:crn=true",
            "mcts-dvn:norm=true",
            "gumbel-dvn",
        ]),
        episodes: scale.pick(2, 10, 50),
        eval_seed: EVAL_SEED + seed,
    }
}

/// One measured cell.
struct Row {
    game: usize,
    net: Option<usize>,
    label: String,
    report: EvalReport,
    coord: Coordination,
}

/// Plays every agent on both games and tabulates how the rackets share the work.
pub fn run(c: &Config, io: &Io) -> anyhow::Result<Outcome> {
    use rayon::prelude::*;
    let games: Vec<Game> = c
        .games
        .iter()
        .map(|g| Ok(Game::new(env(&g.env)?)?))
        .collect::<anyhow::Result<_>>()?;
    let mut cells = Vec::new();
    for (g, cg) in c.games.iter().enumerate() {
        for n in &c.plain {
            cells.push((g, None, n));
        }
        for k in 0..cg.nets.len() {
            for n in &c.learned {
                cells.push((g, Some(k), n));
            }
        }
    }
    io.bar.set_length(cells.len() as u64 * c.episodes);
    let mut made = Vec::new();
    for &(g, net, n) in &cells {
        let path = net
            .map(|k| io.model_path(&c.games[g].nets[k]))
            .transpose()?;
        let models = models_for(&n.agent, path.as_deref())?;
        made.push(n.agent.factory(&games[g], &models.inputs())?);
    }
    crate::common::evaluation_seeds(c.eval_seed)?;
    let bar = io.bar;
    let rows: Vec<Row> = cells
        .par_iter()
        .zip(&made)
        .map(|(&(g, net, n), make)| {
            pong_run::interrupt::check()?;
            let (episodes, coord) =
                evaluate_coordination(&games[g], make, c.episodes, c.eval_seed, &|| bar.inc(1));
            Ok(Row {
                game: g,
                net,
                label: n.label.clone(),
                report: EvalReport::from_episodes(episodes),
                coord,
            })
        })
        .collect::<anyhow::Result<_>>()?;
    let mut facts = Vec::new();
    for r in &rows {
        let cg = &c.games[r.game];
        facts.push((
            format!(
                "{}, `{}`{}",
                cg.env,
                r.label,
                r.net.map_or(String::new(), |k| format!(", net {}", cg.nets[k].0))
            ),
            format!(
                "{:.2} hits; left racket {} of the hits, the nearer racket took {}; {} of the episodes ended in a collision, {} of the frames within a frame of one; rackets {:.0} px apart on average",
                r.report.mean_hits,
                pct(r.coord.share_of(0)),
                pct(r.coord.nearer_share()),
                pct(r.coord.collision_rate()),
                pct(r.coord.close_share()),
                r.coord.mean_distance()
            ),
        ));
    }
    let extra = format!("beyond.coordination-{}", c.games[1].env);
    pong_run::plot::write_chart(&io.path(&extra), &chart(c, &rows, 1))?;
    let oracle = rows.iter().find(|r| r.game == 0 && r.net.is_none());
    let verdict = match oracle {
        Some(o) => format!(
            "on double the oracle's nearer racket takes {} of the balls and they keep {:.0} px apart; see the table for every player",
            pct(o.coord.nearer_share()),
            o.coord.mean_distance()
        ),
        None => "see the table".to_string(),
    };
    Ok(Outcome {
        csv: Some(table(c, &rows)),
        chart: Some(chart(c, &rows, 0)),
        extra_files: vec![format!("{extra}.svg"), format!("{extra}.png")],
        facts,
        notes: vec![format!(
            "Ours. Every planner gets {} frames of work a decision (a network evaluation charged its cost in frames), so none is clock-bound; nets are the kept nets of beyond.double and beyond.double-2ball. A hit is the left or the right racket's by the game's own rule (the racket nearest the ball); the nearer racket is the one nearest the landing point when the ball last left the floor (or at the start). Near-collision: a frame after which two rackets' gap is below twice the racket speed. Evaluation episodes {}+i, {} per cell.",
            c.plain.iter().find_map(|n| n.agent.budget()).map_or("no".into(), |b| b.to_string()),
            c.eval_seed,
            c.episodes
        )],
        ..Outcome::no_claim(crate::rules::NONE, verdict)
    })
}

fn table(c: &Config, rows: &[Row]) -> String {
    let mut csv = String::from(
        "game,net,agent,episodes,mean_hits,hits_left,hits_right,left_share,nearer_share,collision_rate,close_share,mean_distance_px,mean_distance_of_width,frames_used_mean,net_evals_mean\n",
    );
    for r in rows {
        let cg = &c.games[r.game];
        let width = env(&cg.env).map_or(f64::NAN, |e| e.width);
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            cg.env,
            r.net.map_or(String::new(), |k| cg.nets[k].0.clone()),
            quoted(&r.label),
            r.coord.episodes,
            r.report.mean_hits,
            r.coord.hits_by_racket[0],
            r.coord.hits_by_racket[1],
            r.coord.share_of(0),
            r.coord.nearer_share(),
            r.coord.collision_rate(),
            r.coord.close_share(),
            r.coord.mean_distance(),
            r.coord.mean_distance() / width,
            r.report.frames_used.mean,
            r.report.net_evals.mean
        );
    }
    csv
}

/// On game `g`: the share of hits the nearer racket made against the distance the rackets keep
/// (in widths of the box), a point per player (nets' points per seed).
fn chart(c: &Config, rows: &[Row], g: usize) -> Chart {
    let width = env(&c.games[g].env).map_or(f64::NAN, |e| e.width);
    let series = rows
        .iter()
        .filter(|r| r.game == g && r.coord.hits() > 0)
        .enumerate()
        .map(|(i, r)| {
            let p = (r.coord.nearer_share(), r.coord.mean_distance() / width);
            let name = format!("{} ({:.1} hits)", r.label, r.report.mean_hits);
            Series::line(&name, vec![p], i, r.net.is_some())
        })
        .collect();
    Chart {
        title: format!(
            "{}: who takes the ball, and how far apart the rackets keep",
            c.games[g].env
        ),
        x_label: "share of hits made by the racket nearer the landing point".into(),
        y_label: "mean distance between the rackets / width".into(),
        series,
        marks: Vec::new(),
        log_x: false,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_the_mastery_nets_of_both_double_games() {
        let c = config(Scale::Quick, 1);
        let envs: Vec<&str> = c.games.iter().map(|g| g.env.as_str()).collect();
        assert_eq!(envs, ["double", "double-2ball"]);
        assert_eq!(
            c.games[0].nets[0].0,
            "models/beyond.double-s1/model.safetensors"
        );
        let budgets: Vec<_> = c
            .plain
            .iter()
            .chain(&c.learned)
            .filter_map(|n| n.agent.budget())
            .collect();
        assert!(
            budgets.iter().all(|b| *b == Budget::Frames(BUDGET_FRAMES)),
            "{budgets:?}"
        );
    }
}
