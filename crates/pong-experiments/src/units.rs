//! The experiments as units of work that any driver can run: a local `reproduce`, a Slurm job
//! array, Ray Tune.
//!
//! A unit is one experiment's run, or — for a timed experiment with a
//! [pretrain](crate::Experiment::pretrain) step — that training (`<id>:train`, untimed) and then
//! the run (`<id>`, timed: it wants a machine to itself). A unit runs once its `needs` are done;
//! every unit writes under one units directory (its experiment's files, its networks under
//! `models/`, and nothing another unit writes), takes its lock there (`units/<unit>.lock`),
//! and is up to date when its record (or, for a training unit, its marker
//! `units/<id>:train.json`) matches its config. The local [`reproduce`](crate::reproduce)
//! runs the same units into its `--out` directory, so a units directory is a `reproduce`
//! output directory, and [`from_units`] writes the report of one wherever its units ran.

use crate::experiment::{Experiment, Scale};
use crate::record::Record;
use crate::runner::{self, Options};
pub use crate::unit_store::Refused;
use crate::unit_store::{refused, trained, TRAIN};
use indicatif::ProgressBar;
use serde::{Deserialize, Serialize};
use std::path::Path;
use std::time::Instant;

/// One unit, as `reproduce --list-units` prints it (one JSON object a line).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Unit {
    /// Its id: an experiment id, or `<id>:train`.
    pub unit: String,
    /// The units that must be done before it starts.
    pub needs: Vec<String>,
    /// Complete `pongsearch` arguments that run it (the program name not included).
    pub args: Vec<String>,
    /// Whether it plays against the real clock, so that it wants a machine to itself.
    pub timed: bool,
}

/// The `reproduce` flag of a scale.
fn scale_flag(scale: Scale) -> Option<&'static str> {
    match scale {
        Scale::Smoke => Some("--smoke"),
        Scale::Quick => Some("--quick"),
        Scale::Full => None,
    }
}

/// The units of the experiments `selected` (as [`crate::selection`] gives them, needs first),
/// at `scale` and `seed`, writing under `root`.
pub fn list(selected: &[&dyn Experiment], scale: Scale, seed: u64, root: &Path) -> Vec<Unit> {
    let args = |unit: &str| {
        let mut a = vec!["reproduce".to_string()];
        a.extend(scale_flag(scale).map(String::from));
        a.extend([
            "--seed".into(),
            seed.to_string(),
            "--unit".into(),
            unit.to_string(),
            "--units-dir".into(),
            root.display().to_string(),
        ]);
        a
    };
    let mut units = Vec::new();
    for exp in selected {
        let needs: Vec<String> = exp.needs().iter().map(|n| n.to_string()).collect();
        let mut run_needs = needs.clone();
        if exp.pretrains() {
            let train = format!("{}{TRAIN}", exp.id());
            units.push(Unit {
                unit: train.clone(),
                needs,
                args: args(&train),
                timed: false,
            });
            run_needs.push(train);
        }
        units.push(Unit {
            unit: exp.id().to_string(),
            needs: run_needs,
            args: args(exp.id()),
            timed: exp.timed(),
        });
    }
    units
}

/// What running one unit came to.
#[derive(Clone, Debug, Serialize)]
pub struct UnitOutcome {
    /// The unit.
    pub unit: String,
    /// It was up to date and did not run.
    pub skipped: bool,
    /// Wall-clock seconds when it ran (the training's included in a run's, as in its record).
    pub wall_s: f64,
    /// The experiment's verdict, for a run unit.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub verdict: Option<String>,
}

/// The experiment a unit id names, and whether it is its training unit.
fn parse_unit(unit: &str) -> anyhow::Result<(&'static dyn Experiment, bool)> {
    let (id, train) = match unit.strip_suffix(TRAIN) {
        Some(id) => (id, true),
        None => (unit, false),
    };
    let exp = experiment(id).ok_or_else(|| {
        refused(format!(
            "--unit {unit}: no such unit (reproduce --list-units names them all)"
        ))
    })?;
    if train && !exp.pretrains() {
        return Err(refused(format!(
            "--unit {unit}: {id} has no training unit (it is one unit, `{id}`)"
        )));
    }
    Ok((exp, train))
}

/// The experiment of id `id`.
fn experiment(id: &str) -> Option<&'static dyn Experiment> {
    crate::all().into_iter().find(|e| e.id() == id)
}

/// The record of experiment `exp` if it is done under `root` with its config at `scale` and
/// `seed`.
fn done_record(root: &Path, exp: &dyn Experiment, scale: Scale, seed: u64) -> Option<Record> {
    let p = runner::prepare(root, exp, scale, seed).ok()?;
    runner::finished(root, exp.id(), &p.hash)
}

/// Runs `unit` into `opts.out` (the units directory) once its needs are done there: nothing
/// when it is up to date, else its training or its run. Refuses a unit whose needs are not done
/// and one another process is running.
pub fn run_unit(opts: &Options, unit: &str, bar: &ProgressBar) -> anyhow::Result<UnitOutcome> {
    let (exp, train) = parse_unit(unit)?;
    let root = &opts.out;
    let missing: Vec<&str> = exp
        .needs()
        .iter()
        .filter(|n| {
            experiment(n)
                .and_then(|need| done_record(root, need, opts.scale, opts.seed))
                .is_none()
        })
        .copied()
        .collect();
    if !missing.is_empty() {
        return Err(refused(format!(
            "unit {unit} needs {} done in {} first",
            missing.join(", "),
            root.display()
        )));
    }
    let p = runner::prepare(root, exp, opts.scale, opts.seed)?;
    let revision = pong_run::revision();
    if train {
        if let Some(wall_s) = trained(root, exp.id(), &p.hash).filter(|_| !opts.force) {
            return Ok(UnitOutcome {
                unit: unit.into(),
                skipped: true,
                wall_s,
                verdict: None,
            });
        }
        let wall_s = runner::pretrain(exp, opts, &revision, bar, p)?;
        return Ok(UnitOutcome {
            unit: unit.into(),
            skipped: false,
            wall_s,
            verdict: None,
        });
    }
    if let Some(rec) = runner::finished(root, exp.id(), &p.hash).filter(|_| !opts.force) {
        return Ok(UnitOutcome {
            unit: unit.into(),
            skipped: true,
            wall_s: rec.wall_s,
            verdict: Some(rec.verdict),
        });
    }
    let pretrain_s = if exp.pretrains() {
        Some(trained(root, exp.id(), &p.hash).ok_or_else(|| {
            refused(format!(
                "unit {unit} needs {}{TRAIN} done in {} first",
                exp.id(),
                root.display()
            ))
        })?)
    } else {
        None
    };
    let rec = runner::run_one(exp, opts, &revision, bar, p, pretrain_s)?;
    Ok(UnitOutcome {
        unit: unit.into(),
        skipped: false,
        wall_s: rec.wall_s,
        verdict: Some(rec.verdict),
    })
}

/// Files of a units directory that a report's directory does not take: training states (a
/// report names networks, not the state to go on training them) and locks.
fn left_behind(path: &Path) -> bool {
    let name = path.file_name().and_then(|n| n.to_str()).unwrap_or("");
    // Unit locks are `<unit>.lock`, a run directory's `.lock` (pong_run::RUN_LOCK).
    name == pong_run::resume::CHECKPOINT || name.ends_with(".lock")
}

/// Copies the tree `from` into `to`, leaving out what [`left_behind`] names.
fn copy_tree(from: &Path, to: &Path) -> anyhow::Result<()> {
    let Ok(entries) = std::fs::read_dir(from) else {
        return Ok(());
    };
    for entry in entries {
        let path = entry?.path();
        let dest = to.join(path.file_name().unwrap_or_default());
        if path.is_dir() {
            copy_tree(&path, &dest)?;
        } else if !left_behind(&path) {
            copy_file(&path, &dest)?;
        }
    }
    Ok(())
}

fn copy_file(from: &Path, to: &Path) -> anyhow::Result<()> {
    let bytes = std::fs::read(from).map_err(|e| anyhow::anyhow!("{}: {e}", from.display()))?;
    pong_run::files::write_atomic(to, &bytes)?;
    Ok(())
}

/// Writes into `opts.out` the outputs and the report of the experiments `opts.only` selects,
/// from the finished units in `root` (wherever they ran): every experiment's files and record,
/// and the networks under `models/`. Refuses, naming them, units not done there.
pub fn from_units(root: &Path, opts: &Options) -> anyhow::Result<crate::Summary> {
    let start = Instant::now();
    let selected = crate::selection(&opts.only).map_err(|e| anyhow::anyhow!(e))?;
    let mut records = Vec::new();
    let mut missing = Vec::new();
    for exp in &selected {
        match done_record(root, *exp, opts.scale, opts.seed) {
            Some(rec) => records.push(rec),
            None => missing.push(exp.id()),
        }
    }
    if !missing.is_empty() {
        return Err(refused(format!(
            "--from-units {}: units not done there (with these settings): {}",
            root.display(),
            missing.join(", ")
        )));
    }
    let out = &opts.out;
    std::fs::create_dir_all(out).map_err(|e| anyhow::anyhow!("{}: {e}", out.display()))?;
    let same = std::fs::canonicalize(root).ok() == std::fs::canonicalize(out).ok();
    if !same {
        for rec in &records {
            for f in rec
                .files
                .iter()
                .cloned()
                .chain([format!("{}.json", rec.id)])
            {
                copy_file(&root.join(&f), &out.join(&f))?;
            }
        }
        copy_tree(&root.join("models"), &out.join("models"))?;
    }
    let revision = pong_run::revision();
    let wall_s = start.elapsed().as_secs_f64();
    let report =
        crate::report::write(out, opts.scale, opts.seed, &revision, &opts.command, wall_s)?;
    Ok(crate::Summary {
        out: out.display().to_string(),
        report: report.display().to_string(),
        scale: opts.scale,
        wall_s,
        experiments: records
            .iter()
            .map(|r| crate::ExperimentSummary {
                id: r.id.clone(),
                agrees: r.agrees,
                skipped: true,
                wall_s: r.wall_s,
            })
            .collect(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_timed_experiment_with_training_is_two_units_and_needs_come_first() {
        let selected = crate::selection(&["planners".to_string(), "fig4.7".to_string()]).unwrap();
        let units = list(&selected, Scale::Quick, 3, Path::new("/r"));
        let pos = |u: &str| units.iter().position(|x| x.unit == u);
        for u in &units {
            for n in &u.needs {
                assert!(
                    pos(n).unwrap() < pos(&u.unit).unwrap(),
                    "{n} after {}",
                    u.unit
                );
            }
            let tail = [
                "--seed",
                "3",
                "--unit",
                u.unit.as_str(),
                "--units-dir",
                "/r",
            ];
            assert_eq!(u.args[..2], ["reproduce", "--quick"]);
            assert_eq!(u.args[2..], tail.map(String::from));
        }
        for exp in &selected {
            let run = &units[pos(exp.id()).unwrap()];
            assert_eq!(run.timed, exp.timed(), "{}", exp.id());
            let train = format!("{}{TRAIN}", exp.id());
            assert_eq!(pos(&train).is_some(), exp.pretrains(), "{}", exp.id());
            if exp.pretrains() {
                assert!(run.needs.contains(&train));
                assert!(!units[pos(&train).unwrap()].timed);
            }
        }
        assert!(
            selected.iter().any(|e| e.timed() && e.pretrains()),
            "the test covers a training unit"
        );
        assert!(parse_unit("fig4.1:train").is_err());
        assert!(parse_unit("nothing").is_err());
    }
}
