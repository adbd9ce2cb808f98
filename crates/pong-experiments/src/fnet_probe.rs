//! The fail-state network's mechanism, probed (ours): the thesis explains its F's failure by F
//! not telling racket positions apart. Here each F scores states whose balls are fixed while
//! the racket moves across the field: an F that reads the racket's position gives a high
//! fail-state probability where the racket cannot reach the ball's landing point in time and a
//! low one where it can; an F that does not gives one number whatever the racket's position.

use crate::experiment::Io;
use crate::stats::mean;
use pong_agents::{Agent, OracleAgent, ValueNet};
use pong_env::{oracle, Game, State};
use std::fmt::Write as _;
use std::path::Path;

/// Racket positions tried per state, evenly from the left edge to the right one.
const POSITIONS: usize = 41;
/// States probed: every this many frames of an oracle-played episode …
const EVERY: u64 = 40;
/// … this many of them.
const STATES: usize = 12;

/// How one F responds to the racket's position.
pub struct Response {
    /// Mean over the states of (highest − lowest) F output across racket positions.
    pub spread: f64,
    /// Share of the positions F flags (output at or above its threshold) where the racket can
    /// still reach the landing point in time …
    pub flagged_reachable: f64,
    /// … and where it cannot.
    pub flagged_unreachable: f64,
    /// F's threshold.
    pub threshold: f64,
}

/// F tells racket positions apart when it flags at least this share more of the positions
/// that cannot reach the ball than of those that can.
const APART: f64 = 0.5;

impl Response {
    /// The fact line.
    fn describe(&self) -> String {
        format!(
            "F's output moves by {:.2e} on average as the racket crosses the field with the ball fixed; at its threshold {:.3e} it flags {:.0}% of the positions from which the racket can still reach the landing point and {:.0}% of those from which it cannot ({}: that needs ≥ {:.0} points more flagged where it cannot)",
            self.spread,
            self.threshold,
            100.0 * self.flagged_reachable,
            100.0 * self.flagged_unreachable,
            if self.flagged_unreachable - self.flagged_reachable >= APART {
                "it tells racket positions apart"
            } else {
                "it does not tell racket positions apart"
            },
            100.0 * APART
        )
    }
}

/// States of oracle-played episodes on `game` from episode seed `seed` on, every [`EVERY`]
/// frames, whose ball lands more than a few frames from now.
fn states(game: &Game, seed: u64) -> Vec<State> {
    let mut agent = OracleAgent::default();
    agent.reset(game, seed);
    let mut s = game.reset(seed);
    let mut out = Vec::new();
    for _ in 0..STATES as u64 * EVERY * 100 {
        if out.len() == STATES {
            break;
        }
        let lands_later = oracle::landing(game, &s.balls[0]).is_some_and(|l| l.steps > 5);
        if s.steps.is_multiple_of(EVERY) && lands_later {
            out.push(s);
        }
        let a = agent.act(game, &s);
        if game.step(&mut s, a).done() {
            let next = seed + 1 + s.steps;
            agent.reset(game, next);
            s = game.reset(next);
        }
    }
    out
}

/// Probes every F (`(name, checkpoint, threshold)`) on `game` (one racket, one ball), writes
/// `fnet-probe.csv` (state, racket x, reachable, each F's output) and returns a fact per F.
pub fn run(
    io: &Io,
    game: &Game,
    nets: &[(&str, &Path, f64)],
    seed: u64,
) -> anyhow::Result<Vec<(String, String)>> {
    let cfg = game.config();
    let mut fs = nets
        .iter()
        .map(|(_, p, _)| {
            Ok(ValueNet::from_checkpoint(&pong_agents::Checkpoint::load(
                p,
            )?))
        })
        .collect::<anyhow::Result<Vec<ValueNet>>>()?;
    let mut csv = String::from("state,ball_x,ball_y,landing_x,frames_to_land,racket_x,reachable");
    for (name, _, _) in nets {
        let _ = write!(csv, ",f_{name}");
    }
    csv.push('\n');
    let half = cfg.racket_width / 2.0;
    let reach = half + cfg.ball_radius;
    let mut per_net: Vec<(Vec<f64>, Vec<f64>, Vec<f64>)> = vec![Default::default(); fs.len()];
    for (k, s0) in states(game, seed).iter().enumerate() {
        let Some(land) = oracle::landing(game, &s0.balls[0]) else {
            continue;
        };
        let mut outputs: Vec<Vec<f64>> = vec![Vec::new(); fs.len()];
        for i in 0..POSITIONS {
            let x = half + (cfg.width - 2.0 * half) * i as f64 / (POSITIONS - 1) as f64;
            let mut s = *s0;
            s.rackets[0] = x;
            let travel = cfg.racket_speed * land.steps as f64;
            let reachable = (land.x - x).abs() <= travel + reach;
            let _ = write!(
                csv,
                "{k},{:.1},{:.1},{:.1},{},{x:.1},{reachable}",
                s.balls[0].x, s.balls[0].y, land.x, land.steps
            );
            for (j, f) in fs.iter_mut().enumerate() {
                let p = f.value(game, &s) as f64;
                let _ = write!(csv, ",{p:.6e}");
                outputs[j].push(p);
                let flagged = if p >= nets[j].2 { 1.0 } else { 0.0 };
                if reachable {
                    per_net[j].1.push(flagged);
                } else {
                    per_net[j].2.push(flagged);
                }
            }
            csv.push('\n');
        }
        for (j, o) in outputs.iter().enumerate() {
            let hi = o.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let lo = o.iter().copied().fold(f64::INFINITY, f64::min);
            per_net[j].0.push(hi - lo);
        }
    }
    pong_run::files::write_text(&io.path("fnet-probe.csv"), &csv)?;
    Ok(nets
        .iter()
        .zip(&per_net)
        .map(|((name, _, threshold), (spread, near, far))| {
            let r = Response {
                spread: mean(spread),
                flagged_reachable: mean(near),
                flagged_unreachable: mean(far),
                threshold: *threshold,
            };
            (
                format!("mechanism probe (ours): the {name} F, ball fixed, racket moved (`fnet-probe.csv`)"),
                r.describe(),
            )
        })
        .collect())
}
