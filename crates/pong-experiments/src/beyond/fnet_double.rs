//! `beyond.fnet-double` (ours; thesis §5.1 asks for "an alternative version of the F-Network …
//! in the double pong environment"): the faithful and the improved fail-state networks of
//! `fnet` trained on `double`, their greedy moves from the kept net of `beyond.double`,
//! measured against exact labels (the exhaustive search over joint racket positions), and
//! their pruning of RR + DVN over frame budgets, the networks' evaluations charged.

use super::mastery::DOUBLE;
use super::EVAL_SEED;
use crate::experiment::{Io, ModelRef, Outcome, Scale};
use crate::fnet::{degenerate, roc_chart, roc_csv, Training, VariantConfig};
use crate::prune_sweep::{self, PruneMode, Sweep};
use pong_agents::{FnetConfig, ValueNet};
use pong_env::Game;
use pong_run::Models;
use serde::{Deserialize, Serialize};

/// Everything the experiment reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// The env preset.
    pub env: String,
    /// The training settings every variant starts from (`fnet`'s).
    pub training: FnetConfig,
    /// The variants (`fnet`'s: faithful and improved).
    pub variants: Vec<VariantConfig>,
    /// Validation and test states of the measurement.
    pub states: [usize; 2],
    /// The DVN of the collection policy's greedy moves and of RR + DVN.
    pub dvn: ModelRef,
    /// Pruning modes of the sweep (`false` first).
    pub prune_modes: Vec<PruneMode>,
    /// Frame budgets of the sweep (above the cheapest pruned decision on nine joint actions).
    pub prune_budgets: Vec<u64>,
    /// Episodes a point of the sweep.
    pub prune_episodes: u64,
    /// Evaluation episode i uses seed `eval_seed + i`.
    pub eval_seed: u64,
}

/// The config at `scale`: `fnet`'s training and variants, the net of `beyond.double`'s first
/// seed.
pub fn config(scale: Scale, seed: u64) -> Config {
    let f = crate::fnet::config(scale, seed);
    let double = DOUBLE.config(scale, seed);
    Config {
        env: double.env.clone(),
        training: f.training,
        variants: f.variants,
        states: f.states,
        dvn: ModelRef::new(&format!(
            "{}-s{}/model.safetensors",
            double.id, double.seeds[0]
        )),
        prune_modes: f.prune_modes,
        prune_budgets: scale.pick(
            vec![1_000],
            vec![1_000, 2_000, 4_000],
            vec![1_000, 1_500, 2_000, 3_000, 4_000, 8_000],
        ),
        prune_episodes: scale.pick(2, 20, 50),
        eval_seed: EVAL_SEED + seed,
    }
}

/// Trains both F networks on double pong, measures them, and sweeps pruning budgets with the
/// improved one.
pub fn run(c: &Config, io: &Io) -> anyhow::Result<Outcome> {
    let dvn_path = io.model_path(&c.dvn)?;
    let dvn = ValueNet::from_checkpoint(&pong_agents::Checkpoint::load(&dvn_path)?);
    let env_cfg = crate::common::env(&c.env)?;
    io.bar.set_length(
        c.variants.len() as u64 * c.training.episodes
            + (c.prune_modes.len() * c.prune_budgets.len()) as u64 * c.prune_episodes,
    );
    let training = Training {
        base: &c.training,
        variants: &c.variants,
        states: c.states,
        dvn: Some(&dvn),
    };
    let variants = training.train(io, "double", &env_cfg)?;
    let csv = roc_csv(&variants);
    let mut facts = vec![(
        "states".to_string(),
        format!(
            "{} episodes of training each; thresholds on {} validation states, figures on {} held-out states (other seeds; {} left out whose exact label was not affordable); 80% random / 20% greedy moves of `{}`",
            c.training.episodes,
            variants[0].m.validation_states,
            variants[0].m.test_states,
            variants[0].m.undecided,
            c.dvn.0
        ),
    )];
    for v in &variants {
        let (key, value) = v.fact();
        facts.push((key, value + degenerate(&v.m)));
    }
    let improved = variants
        .iter()
        .find(|v| v.name == "improved")
        .ok_or_else(|| {
            anyhow::anyhow!("the sweep prunes with the `improved` F, and there is none")
        })?;
    let game = Game::new(env_cfg)?;
    let models = Models::load(Some(&dvn_path), Some(&improved.path))?;
    let stem = "beyond.fnet-double-pruning";
    let (sweep_facts, pays) = prune_sweep::run(
        &Sweep {
            game: &game,
            models: &models,
            budgets: &c.prune_budgets,
            modes: &c.prune_modes,
            episodes: c.prune_episodes,
            seed: c.eval_seed,
            stem,
            title: "Pruning pays? RR + DVN (D = 20) on double pong, improved F",
        },
        io,
    )?;
    facts.extend(sweep_facts);
    let mut extra_files: Vec<String> = ["csv", "svg", "png"]
        .map(|e| format!("{stem}.{e}"))
        .to_vec();
    extra_files.extend(variants.iter().map(|v| io.rel(&v.path)));
    let said: Vec<String> = variants
        .iter()
        .map(|v| {
            format!(
                "{} F AUC {:.4}, precision {:.2}{}",
                v.name,
                v.m.auc,
                v.m.precision,
                degenerate(&v.m)
            )
        })
        .collect();
    Ok(Outcome {
        csv: Some(csv),
        chart: Some(roc_chart(&variants)),
        extra_files,
        facts,
        notes: vec![format!(
            "Ours. The two F networks of `fnet` (docs/experiments.md), trained on double pong (two rackets, nine joint actions); exact labels from the exhaustive search over joint racket positions. The sweep plays RR + DVN with `{}` and the improved F, each network evaluation charged its cost in frames, over {} evaluation episodes a point (seeds {}+i), paired over the same seeds; pruning pays if some mode is significantly ahead somewhere and significantly behind nowhere (Holm-adjusted).",
            c.dvn.0, c.prune_episodes, c.eval_seed
        )],
        ..Outcome::no_claim(
            crate::rules::NONE,
            format!("{}; pruning pays on double (ours): {}", said.join("; "), if pays { "yes" } else { "no" }),
        )
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trains_on_double_with_the_double_net() {
        let c = config(Scale::Full, 1);
        assert_eq!(c.env, "double");
        assert_eq!(c.dvn.0, "models/beyond.double-s1/model.safetensors");
        assert_eq!(c.variants.len(), 2);
        assert_eq!(c.prune_modes[0].label, "false");
    }
}
