//! Figures 4.3 and 4.4: random rollouts alone, hits per episode (no learning).

use crate::common::{budget, env, eval, pm, EVAL_SEED, THESIS_10MS};
use crate::experiment::{Io, Outcome, Scale};
use crate::stats::{mean, se};
use pong_agents::{AgentConfig, Budget, RolloutConfig};
use pong_env::Game;
use pong_run::plot::{hits_lines, moving_average, Chart};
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
    pub agent: AgentConfig,
    /// Episodes.
    pub episodes: u64,
    /// The seed of the verdict rule's resampling.
    pub seed: u64,
    /// Evaluation episode i uses seed `eval_seed + i` (the evaluation range).
    pub eval_seed: u64,
    /// The run whose average this one is claimed to match (fig. 4.4 against fig. 4.3): played
    /// here again from its own config, so its episodes are fig. 4.3's, hit for hit.
    pub reference: Option<Box<Config>>,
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
            AgentConfig::rollout(
                false,
                RolloutConfig::new(horizon, Budget::Frames(THESIS_10MS)),
            ),
        ),
        episodes,
        seed,
        eval_seed: EVAL_SEED + seed,
        reference: None,
    }
}

/// Fig. 4.4's config: RR alone on `large` at D = 20, judged against fig. 4.3's run.
pub fn config_against_small(scale: Scale, seed: u64) -> Config {
    Config {
        reference: Some(Box::new(config("small", 5, scale, seed))),
        ..config("large", 20, scale, seed)
    }
}

/// Where a run with a reference (fig. 4.4, the only one) writes the reference's hits per
/// episode, for the verdict check.
pub const REFERENCE_FILE: &str = "fig4.4-reference.csv";

/// Hits per episode of `c`'s agent on its env.
fn play(c: &Config, io: &Io) -> anyhow::Result<pong_agents::EvalReport> {
    let game = Game::new(env(&c.env)?)?;
    eval(
        io,
        &game,
        &c.agent,
        &Models::default(),
        c.episodes,
        c.eval_seed,
    )
}

/// Plays the episodes and judges them: "flat, about one hit" alone, or "a similar average" to
/// the reference run.
pub fn run(c: &Config, io: &Io) -> anyhow::Result<Outcome> {
    let n = c.episodes;
    io.bar
        .set_length(n + c.reference.as_ref().map_or(0, |r| r.episodes));
    let r = play(c, io)?;
    let hits: Vec<f64> = r.hits();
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
    let xs: Vec<f64> = (0..hits.len()).map(|i| i as f64).collect();
    let chart = Chart {
        title: format!(
            "RR alone on {}, D = {}, {THESIS_10MS} frames (10 ms): {m:.2} ± {err:.2} hits",
            c.env, c.horizon
        ),
        x_label: "episode".into(),
        y_label: "hits".into(),
        series: hits_lines(&xs, &hits, &ma, "moving average (50)"),
        marks: vec![],
        log_x: false,
    };
    let mut facts = vec![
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
    ];
    let mut extra_files = vec![];
    let judged = match &c.reference {
        None => crate::rules::flat_about_one(&hits, c.seed),
        Some(reference) => {
            let rr = play(reference, io)?;
            let ref_hits: Vec<f64> = rr.hits();
            facts.push((
                format!(
                    "reference: `{}` on {}, {} episodes (fig. 4.3's run)",
                    reference.agent, reference.env, reference.episodes
                ),
                pm(mean(&ref_hits), se(&ref_hits)),
            ));
            extra_files.push(crate::table::write_episodes(
                io,
                REFERENCE_FILE,
                &["run"],
                [(vec!["reference".to_string()], &ref_hits[..])],
            )?);
            crate::rules::similar_average(&hits, &ref_hits, c.seed)
        }
    };
    Ok(Outcome {
        csv: Some(csv),
        chart: Some(chart),
        extra_files,
        facts,
        agrees: judged.agrees,
        rule: judged.rule,
        verdict: format!(
            "{m:.2} ± {err:.2} hits per episode, first/second half {a:.2}/{b:.2}; {}",
            judged.detail
        ),
        notes: vec![],
    })
}
