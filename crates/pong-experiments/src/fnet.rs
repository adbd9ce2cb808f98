//! The fail-state network (thesis algorithm 5): the faithful F and an improved one, each on
//! `small` and on a slow racket, measured against exact labels; search with and without
//! pruning by them; and whether pruning pays ([`crate::prune_sweep`]).

use crate::common::{budget_named, env, eval, pm, quoted, scaled_dvn, spent, Named, SPENT_COLUMNS};
use crate::experiment::{Io, ModelRef, Outcome, Scale};
use crate::prune_sweep::{self, PruneMode, Sweep};
use pong_agents::learn::fnet::{Measured, RocPoint, ThresholdRule};
use pong_agents::spec::{Prune, PruneConfig};
use pong_agents::{DvnConfig, Features, FnetConfig, ValueNet};
use pong_env::{EnvConfig, Game};
use pong_run::files::write_text;
use pong_run::plot::{Chart, Series};
use pong_run::Models;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::PathBuf;

/// One F network to train: what it reads, how it is labelled, how its threshold is chosen.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct VariantConfig {
    /// `faithful` or `improved`.
    pub name: String,
    /// Its input features.
    pub features: Features,
    /// Hindsight labels.
    pub hindsight: bool,
    /// Class balancing.
    pub balance: bool,
    /// The threshold: the lowest with at least this validation precision (none: Youden's J).
    pub min_precision: Option<f64>,
}

impl VariantConfig {
    fn rule(&self) -> ThresholdRule {
        match self.min_precision {
            Some(p) => ThresholdRule::MinPrecision(p),
            None => ThresholdRule::Youden,
        }
    }
}

/// Everything the fail-state experiment reads.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// The training settings every variant starts from (features and labels per variant).
    pub training: FnetConfig,
    /// The variants.
    pub variants: Vec<VariantConfig>,
    /// Validation and test states of the measurement.
    pub states: [usize; 2],
    /// The racket speed of the slow-racket env (`small` otherwise).
    pub slow_racket_speed: f64,
    /// The DVN of the collection policy's greedy moves and of RR + DVN.
    pub dvn: ModelRef,
    /// Agents compared with and without pruning on `small`.
    pub search_agents: Vec<Named>,
    /// Episodes of that comparison.
    pub search_episodes: u64,
    /// Pruning modes of the sweep (`false` first).
    pub prune_modes: Vec<PruneMode>,
    /// Frame budgets of the sweep.
    pub prune_budgets: Vec<u64>,
    /// Episodes a point of the sweep.
    pub prune_episodes: u64,
    /// The seed of the verdict rule's resampling.
    pub seed: u64,
    /// Evaluation episode i uses seed `eval_seed + i` (the evaluation range).
    pub eval_seed: u64,
}

/// The config at `scale`.
pub fn config(scale: Scale, seed: u64) -> Config {
    // The smoke test's small batches come from the DVN's smoke settings.
    let batch = scaled_dvn(scale, DvnConfig::small()).batch;
    Config {
        training: FnetConfig {
            episodes: scale.pick(10, 100, 400),
            seed,
            batch,
            ..FnetConfig::default()
        },
        variants: vec![
            VariantConfig {
                name: "faithful".into(),
                features: Features::Obs,
                hindsight: false,
                balance: false,
                min_precision: None,
            },
            VariantConfig {
                name: "improved".into(),
                features: Features::Landing,
                hindsight: true,
                balance: false,
                min_precision: Some(0.97),
            },
        ],
        states: scale.pick([2_000, 4_000], [10_000, 20_000], [20_000, 40_000]),
        slow_racket_speed: 6.0,
        dvn: ModelRef::new("dvn-best.safetensors"),
        // At equal frames, and at equal wall time (1 ms a decision), where F's own cost counts
        // as the thesis meant it: F was built "to speed up the search".
        search_agents: [
            "rollout:horizon=20,budget=300frames",
            "rollout-dvn:horizon=20,budget=300frames",
            "rollout:horizon=20,budget=5600frames",
            "rollout:horizon=20,budget=1ms",
            "rollout-dvn:horizon=20,budget=1ms",
        ]
        .map(|a| budget_named(scale, Named::new(a)))
        .to_vec(),
        // 100 episodes an arm at full scale: paired intervals of about ±0.5 hits where the
        // per-episode differences spread by ~2.5 hits (25 gave ±2).
        search_episodes: scale.pick(2, 20, 100),
        prune_modes: vec![
            PruneMode::new("false", Prune::Off, None),
            PruneMode::new("root", Prune::Root, None),
            PruneMode::new("root,fthreshold=0.5", Prune::Root, Some(0.5)),
            PruneMode::new("true", Prune::Everywhere, None),
        ],
        prune_budgets: scale.pick(
            vec![100, 400],
            vec![50, 100, 200, 300, 400, 600, 800, 1600],
            vec![50, 100, 150, 200, 300, 400, 600, 800, 1200, 1600, 3200],
        ),
        prune_episodes: scale.pick(2, 20, 100),
        seed,
        eval_seed: crate::common::EVAL_SEED + seed,
    }
}

/// One F network trained and measured against exact labels.
pub(crate) struct Variant {
    /// Its variant's name.
    pub name: String,
    /// The env it was trained on.
    pub env: &'static str,
    /// Its measurement against exact labels.
    pub m: Measured,
    /// Its checkpoint.
    pub path: PathBuf,
    /// Training wall time, s.
    pub wall_s: f64,
}

/// ROC points thinned for tables and charts: a point wherever FPR or TPR moved by ≥ 0.001.
pub(crate) fn thin(roc: &[RocPoint]) -> Vec<RocPoint> {
    let mut out: Vec<RocPoint> = Vec::new();
    for (i, p) in roc.iter().enumerate() {
        let keep = match out.last() {
            None => true,
            Some(q) => {
                i + 1 == roc.len() || (p.fpr - q.fpr).abs() >= 1e-3 || (p.tpr - q.tpr).abs() >= 1e-3
            }
        };
        if keep {
            out.push(*p);
        }
    }
    out
}

/// Trains and measures every variant on `small` and on the slow racket, saving each under
/// `models/fnet-<variant>-<env>.safetensors`.
fn train_variants(c: &Config, io: &Io, dvn: &ValueNet) -> anyhow::Result<Vec<Variant>> {
    let slow = EnvConfig {
        racket_speed: c.slow_racket_speed,
        ..env("small")?
    };
    let mut variants = Vec::new();
    for (env_name, env_cfg) in [("small", env("small")?), ("slow", slow)] {
        let on = Training {
            base: &c.training,
            variants: &c.variants,
            states: c.states,
            dvn: Some(dvn),
        };
        variants.extend(on.train(io, env_name, &env_cfg)?);
    }
    Ok(variants)
}

/// What the F networks of one experiment are trained from.
pub(crate) struct Training<'a> {
    /// The settings every variant starts from.
    pub base: &'a FnetConfig,
    /// The variants.
    pub variants: &'a [VariantConfig],
    /// Validation and test states of the measurement.
    pub states: [usize; 2],
    /// The DVN of the collection policy's greedy moves.
    pub dvn: Option<&'a ValueNet>,
}

impl Training<'_> {
    /// Trains and measures every variant on `env_cfg` (called `env_name`), saving each under
    /// `models/fnet-<variant>-<env_name>.safetensors`.
    pub fn train(
        &self,
        io: &Io,
        env_name: &'static str,
        env_cfg: &EnvConfig,
    ) -> anyhow::Result<Vec<Variant>> {
        let mut out = Vec::new();
        for v in self.variants {
            io.bar.set_message(format!("{} F on {env_name}", v.name));
            let cfg = FnetConfig {
                features: v.features,
                hindsight: v.hindsight,
                balance: v.balance,
                ..self.base.clone()
            };
            let trained = pong_run::train::fnet_measured(
                env_cfg,
                &cfg,
                self.dvn,
                v.rule(),
                self.states,
                &mut |_| io.bar.inc(1),
            )?;
            let path = io.model_out(&format!("fnet-{}-{env_name}.safetensors", v.name));
            trained.checkpoint.save(&path)?;
            out.push(Variant {
                name: v.name.clone(),
                env: env_name,
                m: trained.measured,
                path,
                wall_s: trained.outcome.wall_s,
            });
        }
        Ok(out)
    }
}

impl Variant {
    /// Its fact line: `<name> F on <env>`, then AUC, threshold, precision, recall.
    pub(crate) fn fact(&self) -> (String, String) {
        let m = &self.m;
        (
            format!("{} F on {}", self.name, self.env),
            format!(
                "AUC {:.4}, threshold {:.4}, precision {:.3}, recall {:.3} ({} fail states; {:.0} s training)",
                m.auc, m.threshold, m.precision, m.recall, m.test_positives, self.wall_s
            ),
        )
    }
}

/// The test ROC curves of `variants`, thinned: `variant,env,threshold,fpr,tpr`.
pub(crate) fn roc_csv(variants: &[Variant]) -> String {
    let mut csv = String::from("variant,env,threshold,fpr,tpr\n");
    for v in variants {
        for p in thin(&v.m.test_roc) {
            let _ = writeln!(
                csv,
                "{},{},{},{},{}",
                v.name, v.env, p.threshold, p.fpr, p.tpr
            );
        }
    }
    csv
}

/// " — degenerate: failed" for a net whose threshold flags no fail state among the test
/// states (recall 0, or precision 0): whatever its AUC, it prunes nothing that is a fail state.
pub(crate) fn degenerate(m: &Measured) -> &'static str {
    if m.recall <= 0.0 || m.precision <= 0.0 {
        " (degenerate: its threshold finds no fail state, failed)"
    } else {
        ""
    }
}

/// Per search agent: its spec, its hits per episode pruned by the faithful F and unpruned.
type PrunedHits = Vec<(String, Vec<f64>, Vec<f64>)>;

/// Search on `small` with and without pruning inside playouts by each `small` F; writes
/// `fnet-search.csv` and returns a fact line per agent and the faithful F's paired hits.
fn search_with_pruning(
    c: &Config,
    io: &Io,
    dvn_path: &std::path::Path,
    variants: &[Variant],
) -> anyhow::Result<(Vec<(String, String)>, PrunedHits)> {
    let small = Game::new(env("small")?)?;
    let n = c.search_episodes;
    let mut search = format!("agent,fnet,mean_hits,se,{SPENT_COLUMNS},wall_decisions_per_s\n");
    let by_f = [
        Models::load(Some(dvn_path), None)?,
        Models::load(Some(dvn_path), Some(&variants[0].path))?,
        Models::load(Some(dvn_path), Some(&variants[1].path))?,
    ];
    let mut facts = Vec::new();
    let mut faithful = Vec::new();
    for Named { label: a, agent } in &c.search_agents {
        let mut cells = Vec::new();
        let mut hits: Vec<Vec<f64>> = Vec::new();
        for (f, models) in [None, Some(&variants[0]), Some(&variants[1])]
            .into_iter()
            .zip(&by_f)
        {
            let spec = match f {
                Some(_) => agent.clone().with_prune(PruneConfig {
                    prune: Prune::Everywhere,
                    fthreshold: None,
                }),
                None => agent.clone(),
            };
            let r = eval(io, &small, &spec, models, n, c.eval_seed)?;
            hits.push(r.hits());
            let name = f.map_or("none", |v| v.name.as_str());
            writeln!(
                search,
                "{},{name},{:.4},{:.4},{},{:.0}",
                quoted(a),
                r.mean_hits,
                r.stderr_hits(),
                spent(&r),
                r.decisions_per_s
            )?;
            cells.push(format!(
                "{name}: {} hits, {:.0} frames, {:.0} decisions/s",
                pm(r.mean_hits, r.stderr_hits()),
                r.sim_frames_per_decision,
                r.decisions_per_s
            ));
        }
        facts.push((format!("small, `{a}`, pruning by"), cells.join("; ")));
        faithful.push((format!("`{a}`"), hits[1].clone(), hits[0].clone()));
    }
    write_text(&io.path("fnet-search.csv"), &search)?;
    crate::table::write_episodes(
        io,
        "fnet-episodes.csv",
        &["agent", "arm"],
        faithful.iter().flat_map(|(a, pruned, plain)| {
            [
                (vec![a.clone(), "pruned".to_string()], &pruned[..]),
                (vec![a.clone(), "unpruned".to_string()], &plain[..]),
            ]
        }),
    )?;
    Ok((facts, faithful))
}

/// The ROC point at a variant's chosen threshold (the first point at or below it).
fn chosen(v: &Variant) -> Option<RocPoint> {
    v.m.test_roc
        .iter()
        .find(|p| p.threshold <= v.m.threshold)
        .copied()
}

/// Precision and recall along a variant's ROC curve on the test states.
fn pr_points(v: &Variant) -> Vec<(f64, f64)> {
    let pos = v.m.test_positives as f64;
    let neg = (v.m.test_states - v.m.test_positives) as f64;
    thin(&v.m.test_roc)
        .iter()
        .filter(|p| p.tpr > 0.0)
        .map(|p| (p.tpr, p.tpr * pos / (p.tpr * pos + p.fpr * neg)))
        .collect()
}

/// The precision–recall chart of every variant, its chosen threshold marked.
fn pr_chart(variants: &[Variant]) -> Chart {
    let mut series = Vec::new();
    for (i, v) in variants.iter().enumerate() {
        let line = Series::line(
            &format!("{} F on {}", v.name, v.env),
            pr_points(v),
            i,
            v.name == "improved",
        );
        series.push(if v.env == "slow" { line.dashed() } else { line });
    }
    for (i, v) in variants.iter().enumerate() {
        series.push(Series::line(
            &format!(
                "its threshold {:.3}: recall {:.2}, precision {:.2}",
                v.m.threshold, v.m.recall, v.m.precision
            ),
            vec![(v.m.recall, v.m.precision)],
            i,
            true,
        ));
    }
    Chart {
        title: "Fail-state networks: precision against recall (held-out states)".into(),
        x_label: "recall (true-positive rate)".into(),
        y_label: "precision".into(),
        series,
        marks: vec![],
        log_x: false,
    }
}

/// The ROC chart of every variant.
pub(crate) fn roc_chart(variants: &[Variant]) -> Chart {
    let mut series: Vec<Series> = variants
        .iter()
        .enumerate()
        .map(|(i, v)| {
            let line = Series::line(
                &format!(
                    "{} F on {} (AUC {:.3}, precision {:.2})",
                    v.name, v.env, v.m.auc, v.m.precision
                ),
                thin(&v.m.test_roc).iter().map(|p| (p.fpr, p.tpr)).collect(),
                i,
                v.name == "improved",
            );
            if v.env == "slow" {
                line.dashed()
            } else {
                line
            }
        })
        .collect();
    for (i, v) in variants.iter().enumerate() {
        if let Some(p) = chosen(v) {
            series.push(Series::line(
                &format!("threshold {:.3} ({} F on {})", v.m.threshold, v.name, v.env),
                vec![(p.fpr, p.tpr)],
                i,
                true,
            ));
        }
    }
    series.push(Series::line(
        "chance",
        vec![(0.0, 0.0), (1.0, 1.0)],
        7,
        false,
    ));
    Chart {
        title: "Fail-state networks against exact labels (held-out states)".into(),
        x_label: "false-positive rate".into(),
        y_label: "true-positive rate".into(),
        series,
        marks: vec![],
        log_x: false,
    }
}

/// Trains the variants, compares search with and without pruning, and sweeps pruning budgets.
pub fn run(c: &Config, io: &Io) -> anyhow::Result<Outcome> {
    anyhow::ensure!(
        c.variants.len() == 2,
        "the fnet experiment compares two variants"
    );
    let dvn_path = io.model_path(&c.dvn)?;
    let dvn_net = ValueNet::from_checkpoint(&pong_agents::Checkpoint::load(&dvn_path)?);
    io.bar.set_length(
        4 * c.training.episodes
            + 3 * c.search_episodes * c.search_agents.len() as u64
            + (c.prune_modes.len() as u64) * c.prune_episodes * c.prune_budgets.len() as u64,
    );
    let variants = train_variants(c, io, &dvn_net)?;
    let csv = roc_csv(&variants);
    let mut facts = vec![(
        "states".into(),
        format!(
            "{} episodes of training each; thresholds on {} validation states, figures on {} held-out states (other seeds); 80% random / 20% greedy-DVN play",
            c.training.episodes, variants[0].m.validation_states, variants[0].m.test_states
        ),
    )];
    facts.extend(variants.iter().map(Variant::fact));
    let (search_facts, faithful) = search_with_pruning(c, io, &dvn_path, &variants)?;
    facts.extend(search_facts);
    let probed: Vec<(&str, &std::path::Path, f64)> = variants
        .iter()
        .filter(|v| v.env == "small")
        .map(|v| (v.name.as_str(), v.path.as_path(), f64::from(v.m.threshold)))
        .collect();
    facts.extend(crate::fnet_probe::run(
        io,
        &Game::new(env("small")?)?,
        &probed,
        c.eval_seed,
    )?);
    let judged = crate::rules::no_impact(&faithful);
    pong_run::plot::write_chart(&io.path("fnet-pr"), &pr_chart(&variants))?;

    // Pruning pays? RR + DVN on the slow racket with the improved F of the slow racket.
    let slow = Game::new(EnvConfig {
        racket_speed: c.slow_racket_speed,
        ..env("small")?
    })?;
    let with_f = Models::load(Some(&dvn_path), Some(&variants[3].path))?;
    let (sweep_facts, pays) = prune_sweep::run(
        &Sweep {
            game: &slow,
            models: &with_f,
            budgets: &c.prune_budgets,
            modes: &c.prune_modes,
            episodes: c.prune_episodes,
            seed: c.eval_seed,
            stem: "fnet-pruning",
            title: "Pruning pays? RR + DVN (D = 20) on the slow racket (speed 6), improved F",
        },
        io,
    )?;
    facts.extend(sweep_facts);

    let (fa, im) = (&variants[0].m, &variants[1].m);
    let mut extra_files: Vec<String> = [
        "fnet-search.csv",
        "fnet-episodes.csv",
        "fnet-probe.csv",
        "fnet-pruning.csv",
        "fnet-pruning.svg",
        "fnet-pruning.png",
        "fnet-pr.svg",
        "fnet-pr.png",
    ]
    .map(String::from)
    .to_vec();
    extra_files.extend(variants.iter().map(|v| io.rel(&v.path)));
    Ok(Outcome {
        csv: Some(csv),
        chart: Some(roc_chart(&variants)),
        extra_files,
        facts,
        agrees: judged.agrees,
        rule: judged.rule,
        verdict: format!(
            "faithful F pruning RR's playouts on small: {}. The faithful F: AUC {:.4}, precision {:.2} at its threshold{}; with the balls' landing points as inputs and hindsight labels (ours): AUC {:.4}, precision {:.2}{}; pruning pays on the slow racket (ours): {}",
            judged.detail,
            fa.auc,
            fa.precision,
            degenerate(fa),
            im.auc,
            im.precision,
            degenerate(im),
            if pays { "yes" } else { "no" }
        ),
        notes: vec![
            "Faithful: thesis algorithm 5 (labels from eq. 3.3 through a target net, BCE), threshold maximising TPR − FPR. Improved: the same training with each ball's landing point relative to the racket and the racket's reach until then as extra inputs, hindsight labels (a state from which the episode went on to hit every ball before a miss is labelled safe; eq. 3.3 labels the rest), threshold the lowest with ≥ 97% precision on the validation states. Eq. 3.3 alone only ever learns \"safe\" from a successor the target net already calls safe, so a net that calls everything a fail state stays so: with training seed 0 instead of 1 the faithful F ends at AUC 0.500 (`pongsearch train fnet --model models/dvn-best.safetensors --seed 0`); hindsight labels anchor the safe side (the same run with `--hindsight`: AUC 0.996). Pruning inside playouts (`prune=true`) is lazy: a random action is stepped and replaced only if F flags its successor, so it costs about one frame a step. Root pruning (`prune=root`) removes flagged root actions (never all); when one is left it is played without a playout. At the root a false alarm costs little while another action is kept, so `fthreshold=0.5` (F's own probability) prunes more than the 97%-precision threshold. Hit differences are paired over the same episode seeds; frame savings compare with the unpruned curve interpolated between budgets. Class balancing was tried and hurts (bootstrapped labels run away: AUC 0.58 with the observation, 0.77 with landing features, `train fnet --balance`). Slow racket: `small` with `racket_speed = 6`. The DVN for the 20% greedy moves and for RR + DVN is `models/dvn-best.safetensors` (trained on `small`).".into(),
        ],
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thinned_roc_keeps_its_ends_and_shape() {
        let pts: Vec<RocPoint> = (0..=10_000)
            .map(|i| RocPoint {
                threshold: 1.0 - i as f32 / 10_000.0,
                fpr: i as f64 / 10_000.0,
                tpr: (i as f64 / 10_000.0).sqrt(),
            })
            .collect();
        let t = thin(&pts);
        assert!(t.len() < 2_100 && t.len() > 500, "{}", t.len());
        assert_eq!(t.first(), pts.first());
        assert_eq!(t.last(), pts.last());
    }
}
