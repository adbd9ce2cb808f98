//! What an experiment is: a typed, serialisable config built once from the scale and the seed,
//! and a run that reads only that config (deserialised from the very JSON that is hashed) and
//! the files the config names.

use indicatif::ProgressBar;
use pong_run::plot::Chart;
use pong_run::Models;
use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::cell::RefCell;
use std::path::{Path, PathBuf};

/// Judged by the rules, so defined with them.
pub use crate::rules::Agreement;

/// How much work each experiment does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    /// Seconds: tiny budgets, for the CI smoke test.
    Smoke,
    /// Minutes on 2 cores: fewer seeds and points.
    Quick,
    /// The thesis's settings.
    Full,
}

impl Scale {
    /// Chooses a value by scale.
    pub fn pick<T>(self, smoke: T, quick: T, full: T) -> T {
        match self {
            Scale::Smoke => smoke,
            Scale::Quick => quick,
            Scale::Full => full,
        }
    }
}

/// A network file under the output directory (`models/<name>`) that an experiment reads. Only
/// files named in an experiment's config can be opened by its run, and their contents are
/// hashed with the config.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct ModelRef(pub String);

impl ModelRef {
    /// `models/<name>`.
    pub fn new(name: &str) -> Self {
        ModelRef(format!("models/{name}"))
    }
}

/// What an experiment produced (the runner writes its CSV, chart and record).
pub struct Outcome {
    /// `DIR/<id>.csv` (None: the experiment writes no table, e.g. the GIFs).
    pub csv: Option<String>,
    /// `DIR/<id>.svg` and `.png`.
    pub chart: Option<Chart>,
    /// Further files it wrote itself, relative to DIR.
    pub extra_files: Vec<String>,
    /// Key figures, `(name, value)`, shown in the report.
    pub facts: Vec<(String, String)>,
    /// Our result against the thesis's claim.
    pub agrees: Agreement,
    /// The rule that decided it.
    pub rule: crate::rules::Rule,
    /// One line: why it agrees or not.
    pub verdict: String,
    /// Remarks for the report (settings, calibration, caveats).
    pub notes: Vec<String>,
}

impl Outcome {
    /// The outcome of an experiment with no claim of the thesis to agree or differ with (`rule`:
    /// a measurement, or a target of ours), in one line `verdict`; no files, facts or notes.
    pub fn no_claim(rule: crate::rules::Rule, verdict: String) -> Self {
        Outcome {
            csv: None,
            chart: None,
            extra_files: Vec::new(),
            facts: Vec::new(),
            agrees: Agreement::NoClaim,
            rule,
            verdict,
            notes: Vec::new(),
        }
    }
}

/// What a run may touch besides its config: the output directory, the networks its config
/// names, and its progress bar.
pub struct Io<'a> {
    dir: &'a Path,
    /// The model files the config names (relative to `dir`).
    declared: Vec<String>,
    /// Every model file the run opened.
    opened: RefCell<Vec<String>>,
    /// The experiment's progress bar (its length set by the experiment).
    pub bar: &'a ProgressBar,
    /// The hash of the experiment's config: its training runs resume only runs of that hash.
    hash: String,
    /// Train afresh even where an identical run was saved (`--force`).
    force: bool,
}

impl<'a> Io<'a> {
    /// The run's view of `dir`, allowed to read the models in `declared`.
    pub fn new(dir: &'a Path, declared: Vec<String>, bar: &'a ProgressBar) -> Self {
        Io {
            dir,
            declared,
            opened: RefCell::new(Vec::new()),
            bar,
            hash: String::new(),
            force: false,
        }
    }

    /// The same, for the experiment whose config hashes to `hash`, training afresh if `force`.
    pub fn for_run(mut self, hash: &str, force: bool) -> Self {
        self.hash = hash.to_string();
        self.force = force;
        self
    }

    /// How the experiment's training runs checkpoint and resume: in their own directories under
    /// `models/`, resuming a run of this very experiment config (an interrupted `reproduce`
    /// goes on where it stopped), else starting afresh.
    pub fn run_options(&self) -> pong_run::resume::Options {
        pong_run::resume::Options {
            on_mismatch: pong_run::resume::Mismatch::Restart,
            fresh: self.force,
            tag: Some(self.hash.clone()),
            ..Default::default()
        }
    }

    /// `DIR/<rel>`, for a file the experiment writes.
    pub fn path(&self, rel: &str) -> PathBuf {
        self.dir.join(rel)
    }

    /// `DIR/models/<name>`, a file or run directory the experiment writes.
    pub fn model_out(&self, name: &str) -> PathBuf {
        self.dir.join("models").join(name)
    }

    /// The file of a model the config names; an error if the config does not name it.
    pub fn model_path(&self, m: &ModelRef) -> anyhow::Result<PathBuf> {
        if !self.declared.contains(&m.0) {
            anyhow::bail!(
                "reads {} without naming it in its config (its hash would not cover it)",
                m.0
            );
        }
        self.opened.borrow_mut().push(m.0.clone());
        Ok(self.dir.join(&m.0))
    }

    /// The value network `model` and the fail-state network `fnet`, loaded.
    pub fn models(
        &self,
        model: Option<&ModelRef>,
        fnet: Option<&ModelRef>,
    ) -> anyhow::Result<Models> {
        let model = model.map(|m| self.model_path(m)).transpose()?;
        let fnet = fnet.map(|m| self.model_path(m)).transpose()?;
        Ok(Models::load(model.as_deref(), fnet.as_deref())?)
    }

    /// The model files opened so far.
    pub fn opened(&self) -> Vec<String> {
        self.opened.borrow().clone()
    }

    /// `path` relative to the output directory, for the record's file list.
    pub fn rel(&self, path: &Path) -> String {
        path.strip_prefix(self.dir)
            .unwrap_or(path)
            .display()
            .to_string()
    }
}

/// One experiment, with its config type hidden behind JSON.
pub trait Experiment: Sync {
    /// Its id (`fig4.1`, …).
    fn id(&self) -> &'static str;
    /// What it shows.
    fn title(&self) -> &'static str;
    /// The thesis's number or claim it is compared with.
    fn thesis(&self) -> &'static str;
    /// Experiments whose outputs (checkpoints) it reads.
    fn needs(&self) -> &'static [&'static str];
    /// Whether it plays against the clock (budgets in milliseconds), so that it must have the
    /// machine to itself.
    fn timed(&self) -> bool;
    /// Its config at `scale` and `seed`, as JSON.
    fn config(&self, scale: Scale, seed: u64) -> anyhow::Result<serde_json::Value>;
    /// Whether it has a [pretrain](Experiment::pretrain) step.
    fn pretrains(&self) -> bool {
        false
    }
    /// The training a timed experiment does before it plays against the clock, run beside
    /// other experiments. Its runs are saved resumably, so [`Experiment::run`] then finds them
    /// finished and reads them back.
    fn pretrain(&self, _config: serde_json::Value, _io: &Io) -> anyhow::Result<()> {
        Ok(())
    }
    /// Runs it on `config` (JSON of its config type).
    fn run(&self, config: serde_json::Value, io: &Io) -> anyhow::Result<Outcome>;
}

/// An experiment with config type `C`.
pub struct Exp<C> {
    /// See [`Experiment::id`].
    pub id: &'static str,
    /// See [`Experiment::title`].
    pub title: &'static str,
    /// See [`Experiment::thesis`].
    pub thesis: &'static str,
    /// See [`Experiment::needs`].
    pub needs: &'static [&'static str],
    /// See [`Experiment::timed`].
    pub timed: bool,
    /// The config at a scale and seed.
    pub config: fn(Scale, u64) -> C,
    /// See [`Experiment::pretrain`] (None: nothing to train first).
    pub pretrain: Option<fn(&C, &Io) -> anyhow::Result<()>>,
    /// The run, reading only the config and the files it names.
    pub run: fn(&C, &Io) -> anyhow::Result<Outcome>,
}

impl<C: Serialize + DeserializeOwned + Sync> Experiment for Exp<C> {
    fn id(&self) -> &'static str {
        self.id
    }
    fn title(&self) -> &'static str {
        self.title
    }
    fn thesis(&self) -> &'static str {
        self.thesis
    }
    fn needs(&self) -> &'static [&'static str] {
        self.needs
    }
    fn timed(&self) -> bool {
        self.timed
    }
    fn config(&self, scale: Scale, seed: u64) -> anyhow::Result<serde_json::Value> {
        Ok(serde_json::to_value((self.config)(scale, seed))?)
    }
    fn pretrains(&self) -> bool {
        self.pretrain.is_some()
    }
    fn pretrain(&self, config: serde_json::Value, io: &Io) -> anyhow::Result<()> {
        let Some(pretrain) = self.pretrain else {
            return Ok(());
        };
        let c: C = serde_json::from_value(config)?;
        pretrain(&c, io)
    }
    fn run(&self, config: serde_json::Value, io: &Io) -> anyhow::Result<Outcome> {
        let c: C = serde_json::from_value(config)?;
        (self.run)(&c, io)
    }
}

/// Every model file named in a config (string values under `models/`), sorted.
pub fn models_named(config: &serde_json::Value) -> Vec<String> {
    fn walk(v: &serde_json::Value, out: &mut Vec<String>) {
        match v {
            serde_json::Value::String(s) if s.starts_with("models/") => out.push(s.clone()),
            serde_json::Value::Array(a) => a.iter().for_each(|x| walk(x, out)),
            serde_json::Value::Object(o) => o.values().for_each(|x| walk(x, out)),
            _ => {}
        }
    }
    let mut out = Vec::new();
    walk(config, &mut out);
    out.sort();
    out.dedup();
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_run_can_open_only_the_models_its_config_names() {
        let dir = std::env::temp_dir();
        let bar = ProgressBar::hidden();
        let cfg = serde_json::json!({"dvn": "models/dvn-moderate.safetensors", "n": 3,
                                     "more": [{"f": "models/f.safetensors"}]});
        let named = models_named(&cfg);
        assert_eq!(
            named,
            vec!["models/dvn-moderate.safetensors", "models/f.safetensors"]
        );
        let io = Io::new(&dir, named, &bar);
        assert!(io
            .model_path(&ModelRef::new("dvn-moderate.safetensors"))
            .is_ok());
        let e = io
            .model_path(&ModelRef::new("dvn-best.safetensors"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("dvn-best") && e.contains("config"), "{e}");
        assert_eq!(io.opened(), vec!["models/dvn-moderate.safetensors"]);
    }
}
