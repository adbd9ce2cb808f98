//! Pieces several experiments share: presets, evaluation with progress, budgets, verdict
//! helpers.

use crate::experiment::{Io, Scale};
use pong_agents::{evaluate, AgentConfig, Budget, DvnConfig, EvalReport};
use pong_env::{EnvConfig, Game};
use pong_run::Models;
use serde::{Deserialize, Serialize};

/// Simulated frames the thesis's Python search got through per millisecond: the speed of a
/// plain Python step of the game (`tests/reference/pong_ref.py`, one rollout copying the
/// state), so that its 10 ms a decision is ≈ 5 600 frames (docs/experiments.md, "Budgets").
pub const FRAMES_PER_MS: f64 = 560.0;
/// The thesis's 10 ms per decision, in frames.
pub const THESIS_10MS: u64 = 5600;

/// The CSV columns of what a planner spent a decision: the frames it simulated (mean, most),
/// the network evaluations (mean, most) and the work in frames that budgets are spent by
/// (mean, most). Written by [`spent`].
pub const SPENT_COLUMNS: &str =
    "sim_frames_per_decision,frames_used_max,net_evals_mean,net_evals_max,work_mean,work_max";

/// `r`'s values of [`SPENT_COLUMNS`].
pub fn spent(r: &EvalReport) -> String {
    format!(
        "{:.1},{},{:.1},{},{:.1},{}",
        r.sim_frames_per_decision,
        r.frames_used.max,
        r.net_evals.mean,
        r.net_evals.max,
        r.work.mean,
        r.work.max
    )
}

/// The first evaluation seed, before the reproduce seed is added: the evaluation range
/// ([`pong_agents::seeds`]), apart from every training and validation episode by construction.
pub const EVAL_SEED: u64 = pong_agents::seeds::EVALUATION;

/// A preset by name.
pub fn env(name: &str) -> anyhow::Result<EnvConfig> {
    Ok(EnvConfig::preset(name)?)
}

/// Evaluates `agent` on `game` over episodes `seed, seed + 1, …`, a tick of the progress bar an
/// episode.
pub fn eval(
    io: &Io,
    game: &Game,
    agent: &AgentConfig,
    models: &Models,
    episodes: u64,
    seed: u64,
) -> anyhow::Result<EvalReport> {
    seeds_in(seed, "evaluation")?;
    play(io, game, agent, models, episodes, seed)
}

/// The same on validation episodes, for a choice (which net a later experiment reads): never
/// made on the evaluation episodes that later judge it.
pub fn validate(
    io: &Io,
    game: &Game,
    agent: &AgentConfig,
    models: &Models,
    episodes: u64,
    seed: u64,
) -> anyhow::Result<EvalReport> {
    seeds_in(seed, "validation")?;
    play(io, game, agent, models, episodes, seed)
}

fn play(
    io: &Io,
    game: &Game,
    agent: &AgentConfig,
    models: &Models,
    episodes: u64,
    seed: u64,
) -> anyhow::Result<EvalReport> {
    pong_run::interrupt::check()?;
    let factory = agent.factory(game, &models.inputs())?;
    Ok(evaluate(game, factory, episodes, seed, &|| io.bar.inc(1)))
}

/// Refuses to evaluate on `seed` unless it is an evaluation seed: no experiment reports a
/// number measured on an episode a network was trained or chosen on.
pub fn evaluation_seeds(seed: u64) -> anyhow::Result<()> {
    seeds_in(seed, "evaluation")
}

/// Refuses to play from `seed` unless it lies in `range` ([`pong_agents::seeds::range_of`]):
/// numbers reported come from evaluation seeds, choices from validation seeds.
fn seeds_in(seed: u64, range: &str) -> anyhow::Result<()> {
    let got = pong_agents::seeds::range_of(seed);
    anyhow::ensure!(
        got == range,
        "an experiment played episode seed {seed}, a {got} seed, where it needs a {range} seed (validation seeds start at {}, evaluation seeds at {EVAL_SEED})",
        pong_agents::seeds::VALIDATION
    );
    Ok(())
}

/// An agent written as an AGENT string in an experiment's own code. Every experiment's config
/// is built at every scale by the tests (`every_config_round_trips_through_its_hashed_json`),
/// so a string that does not parse fails them.
#[allow(clippy::expect_used)]
pub fn agent(text: &str) -> AgentConfig {
    AgentConfig::parse(text).expect("an experiment's own agent string parses")
}

/// An agent of a config with the label its CSV rows, plots and report give it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Named {
    /// The label.
    pub label: String,
    /// The agent.
    pub agent: AgentConfig,
}

impl Named {
    /// `agent` in place of this one, labelled with its own AGENT string if it differs.
    pub fn with_agent(self, agent: AgentConfig) -> Self {
        if agent == self.agent {
            return self;
        }
        Named {
            label: agent.to_string(),
            agent,
        }
    }

    /// The agent of the AGENT string `text`, labelled with that string.
    pub fn new(text: &str) -> Self {
        Named {
            label: text.to_string(),
            agent: agent(text),
        }
    }
}

/// [`budget`] of a named agent, relabelled when the smoke test shrinks its budget.
pub fn budget_named(scale: Scale, named: Named) -> Named {
    let agent = budget(scale, named.agent.clone());
    named.with_agent(agent)
}

/// A search budget: the thesis's in quick and full runs, a small one in the smoke test (where a
/// time budget becomes frames, so that two smoke runs give the same tables).
pub fn budget(scale: Scale, agent: AgentConfig) -> AgentConfig {
    match (scale, agent.budget()) {
        (Scale::Smoke, Some(Budget::Frames(5600))) => agent.with_budget(Budget::Frames(200)),
        (Scale::Smoke, Some(Budget::Time(_))) => agent.with_budget(Budget::Frames(100)),
        (Scale::Smoke, Some(Budget::Count(60))) => agent.with_budget(Budget::Count(8)),
        _ => agent,
    }
}

/// The smoke test's cheap hyperparameters (small batches, one greedy evaluation at the end)
/// over `cfg`; other scales keep `cfg`.
pub fn scaled_dvn(scale: Scale, cfg: DvnConfig) -> DvnConfig {
    if scale != Scale::Smoke {
        return cfg;
    }
    DvnConfig {
        batch: 32,
        eval_every: 0,
        eval_episodes: 2,
        eval_hit_cap: 15,
        ..cfg
    }
}

/// `mean ± err` with two decimals.
pub fn pm(mean: f64, err: f64) -> String {
    format!("{mean:.2} ± {err:.2}")
}

/// `field` as one CSV field in double quotes, any quote inside doubled: the tables quote
/// their AGENT strings and other words always, whether or not they hold a comma.
pub fn quoted(field: &str) -> String {
    let mut w = csv::WriterBuilder::new()
        .quote_style(csv::QuoteStyle::Always)
        .terminator(csv::Terminator::Any(b'\n'))
        .from_writer(Vec::new());
    // Writing into memory fails only if memory runs out.
    let _ = w.write_record([field]).and_then(|()| Ok(w.flush()?));
    let text = String::from_utf8_lossy(w.get_ref());
    text.strip_suffix('\n').unwrap_or(&text).to_string()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoted_fields() {
        assert_eq!(quoted("greedy"), "\"greedy\"");
        assert_eq!(
            quoted("rollout:horizon=20,budget=300frames"),
            "\"rollout:horizon=20,budget=300frames\""
        );
        assert_eq!(quoted("say \"hi\""), "\"say \"\"hi\"\"\"");
        assert_eq!(quoted(""), "\"\"");
        assert_eq!(quoted("two\nlines"), "\"two\nlines\"");
    }
}
