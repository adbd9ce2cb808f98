//! Running the experiments into a directory, resumably.
//!
//! Each experiment's config is serialised to JSON together with the scale, the seed, a format
//! number and the hashes of the network files it names. When an experiment finishes,
//! `DIR/<id>.json` records that JSON's hash, the files written, the figures and the verdict; a
//! rerun skips every experiment whose record matches and whose files are all there, so an
//! interrupted run resumes where it stopped. Trained networks live in `DIR/models/`.

use crate::experiment::{models_named, Agreement, Experiment, Io, Scale};
use crate::record::Record;
use crate::stats::fnv1a;
use crate::unit_store;
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use pong_run::files::write_text;
use pong_run::plot::write_chart;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Bumped when an experiment's code changes what it computes: old outputs then rerun.
const FORMAT: u32 = 2;

/// What to run.
#[derive(Clone, Debug)]
pub struct Options {
    /// How much work.
    pub scale: Scale,
    /// The output directory.
    pub out: PathBuf,
    /// Only these experiments (and what they need); all when empty.
    pub only: Vec<String>,
    /// Base seed.
    pub seed: u64,
    /// Rerun experiments even when they are up to date.
    pub force: bool,
    /// Progress bars on stderr (else one line per experiment on stdout).
    pub progress: bool,
    /// The command line, for the records: the whole argv, shell-quoted
    /// ([`pong_run::command_line`]).
    pub command: String,
}

/// What was run.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// The output directory.
    pub out: String,
    /// `DIR/report.md`.
    pub report: String,
    /// How much work.
    pub scale: Scale,
    /// Wall-clock seconds of this invocation.
    pub wall_s: f64,
    /// Each experiment selected.
    pub experiments: Vec<ExperimentSummary>,
}

/// One experiment of a [`Summary`].
#[derive(Clone, Debug, Serialize)]
pub struct ExperimentSummary {
    /// Its id.
    pub id: String,
    /// Its verdict.
    pub agrees: Agreement,
    /// Up to date, not rerun.
    pub skipped: bool,
    /// Wall-clock seconds when it ran.
    pub wall_s: f64,
}

fn style(template: &str) -> ProgressStyle {
    ProgressStyle::with_template(template)
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ")
}

/// Whether `DIR/<id>.json` says the experiment is done with this config and its files exist.
pub(crate) fn finished(dir: &Path, id: &str, hash: &str) -> Option<Record> {
    let rec = Record::read(dir, id)?;
    (rec.config_hash == hash && rec.files.iter().all(|f| dir.join(f).is_file())).then_some(rec)
}

/// The experiments to run: those named (all when none), with what they need, in order.
pub fn selection(only: &[String]) -> Result<Vec<&'static dyn Experiment>, String> {
    let all = crate::all();
    if only.is_empty() {
        return Ok(all.to_vec());
    }
    let mut wanted: Vec<&str> = Vec::new();
    for id in only {
        // `beyond` names every `beyond.*` experiment.
        let family = format!("{id}.");
        let matched: Vec<_> = all
            .iter()
            .filter(|e| e.id() == id.as_str() || e.id().starts_with(&family))
            .collect();
        if matched.is_empty() {
            let ids: Vec<&str> = all.iter().map(|e| e.id()).collect();
            return Err(format!(
                "--only: no experiment `{id}` (ids: {}, or beyond for every beyond.*)",
                ids.join(", ")
            ));
        }
        for e in matched {
            wanted.push(e.id());
            wanted.extend(e.needs());
        }
    }
    Ok(all
        .into_iter()
        .filter(|e| wanted.contains(&e.id()))
        .collect())
}

/// An experiment ready to run: its config, and what its hash covers.
pub(crate) struct Prepared {
    /// What the hash is taken of: format, scale, seed, the config, the named files' hashes.
    pub(crate) hashed: serde_json::Value,
    /// The config alone, as the run gets it.
    pub(crate) config: serde_json::Value,
    /// The network files the config names.
    pub(crate) models: Vec<String>,
    /// The hash of `hashed`.
    pub(crate) hash: String,
}

/// Builds an experiment's config at `scale` and `seed` and hashes it with the network files it
/// names (they exist once its `needs` have run).
pub(crate) fn prepare(
    dir: &Path,
    exp: &dyn Experiment,
    scale: Scale,
    seed: u64,
) -> anyhow::Result<Prepared> {
    let config = exp.config(scale, seed)?;
    let models = models_named(&config);
    let mut inputs = serde_json::Map::new();
    for m in &models {
        let path = dir.join(m);
        let bytes =
            std::fs::read(&path).map_err(|e| anyhow::anyhow!("reading {}: {e}", path.display()))?;
        inputs.insert(m.clone(), format!("{:016x}", fnv1a(&bytes)).into());
    }
    let hashed = serde_json::json!({
        "format": FORMAT,
        "scale": scale,
        "seed": seed,
        "experiment": config,
        "inputs": inputs,
    });
    let hash = format!("{:016x}", fnv1a(hashed.to_string().as_bytes()));
    Ok(Prepared {
        hashed,
        config,
        models,
        hash,
    })
}

/// Runs one experiment on its config and writes its outputs and its record; `pretrain_s` is
/// the wall-clock time of its pretrain step, if it had one (counted in the record's).
pub(crate) fn run_one(
    exp: &dyn Experiment,
    opts: &Options,
    revision: &str,
    bar: &ProgressBar,
    p: Prepared,
    pretrain_s: Option<f64>,
) -> anyhow::Result<Record> {
    let dir = &opts.out;
    let _lock = crate::unit_store::claim(dir, exp.id())?;
    let t0 = Instant::now();
    // After a pretrain step (which honoured `--force`), the run reads its training back.
    let force = opts.force && pretrain_s.is_none();
    let io = Io::new(dir, p.models, bar).for_run(&p.hash, force);
    let out = exp.run(p.config, &io).map_err(|e| e.context(exp.id()))?;
    let mut files = Vec::new();
    if let Some(csv) = &out.csv {
        write_text(&dir.join(format!("{}.csv", exp.id())), csv)?;
        files.push(format!("{}.csv", exp.id()));
    }
    if let Some(chart) = &out.chart {
        write_chart(&dir.join(exp.id()), chart)?;
        files.push(format!("{}.svg", exp.id()));
        files.push(format!("{}.png", exp.id()));
    }
    files.extend(out.extra_files.iter().cloned());
    let rec = Record {
        id: exp.id().to_string(),
        title: exp.title().to_string(),
        thesis: exp.thesis().to_string(),
        config_hash: p.hash,
        config: p.hashed,
        files,
        facts: out.facts,
        agrees: out.agrees,
        verdict: out.verdict,
        rule: out.rule.id.to_string(),
        rule_statistic: out.rule.text(),
        notes: out.notes,
        wall_s: pretrain_s.unwrap_or(0.0) + t0.elapsed().as_secs_f64(),
        revision: revision.to_string(),
        command: opts.command.clone(),
        machine: pong_run::machine(),
    };
    write_text(
        &dir.join(format!("{}.json", exp.id())),
        &serde_json::to_string_pretty(&rec)?,
    )?;
    Ok(rec)
}

/// A finished job: its experiment's index in the selection, and what came of it.
type Done = (usize, Ended);

/// What a finished job gives back.
enum Ended {
    /// A pretrain step, with its wall-clock seconds.
    Pretrained(anyhow::Result<f64>),
    /// A run, with its record.
    Ran(anyhow::Result<Box<Record>>),
}

/// Where an experiment of the selection is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Stage {
    Waiting,
    /// Its [pretrain](Experiment::pretrain) step runs.
    Training,
    /// Its pretrain step is done; the run waits for the machine.
    Trained,
    Running,
    Done,
}

/// What a job of the runner does.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Step {
    /// An experiment's pretrain step: untimed, beside others.
    Pretrain,
    /// An experiment's run.
    Run,
}

/// The next job to start, if any. While fewer than `lanes` jobs run: the first waiting
/// experiment whose needs are done, untimed (its run) or timed with a pretrain step (that
/// step). Else — with nothing running and none of those ready — the first timed run whose
/// training is done (or that has none); nothing beside a timed run.
fn next_to_start(
    selected: &[&dyn Experiment],
    stage: &[Stage],
    lanes: usize,
) -> Option<(usize, Step)> {
    use Stage::{Running, Training, Waiting};
    let busy = |k: &usize| matches!(stage[*k], Running | Training);
    let running: Vec<usize> = (0..stage.len()).filter(busy).collect();
    if running
        .iter()
        .any(|&k| stage[k] == Running && selected[k].timed())
    {
        return None;
    }
    let needs_done = |k: usize| {
        selected[k].needs().iter().all(|need| {
            selected
                .iter()
                .zip(stage)
                .all(|(e, s)| e.id() != *need || *s == Stage::Done)
        })
    };
    let untimed = (0..stage.len()).find(|&k| {
        let e = selected[k];
        stage[k] == Waiting && (!e.timed() || e.pretrains()) && needs_done(k)
    });
    match untimed {
        Some(k) if running.len() < lanes => {
            let step = if selected[k].timed() {
                Step::Pretrain
            } else {
                Step::Run
            };
            Some((k, step))
        }
        None if running.is_empty() => (0..stage.len())
            .find(|&k| {
                let e = selected[k];
                e.timed()
                    && (stage[k] == Stage::Trained
                        || (stage[k] == Waiting && !e.pretrains() && needs_done(k)))
            })
            .map(|k| (k, Step::Run)),
        _ => None,
    }
}

/// `f()`, with a panic turned into an error naming the experiment.
fn guarded<T>(id: &str, what: &str, f: impl FnOnce() -> anyhow::Result<T>) -> anyhow::Result<T> {
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(f))
        .unwrap_or_else(|_| Err(anyhow::anyhow!("{id}: the {what} panicked")))
}

/// The terminal: progress bars and a line per experiment, or (without bars) `say`.
struct Screen<'a> {
    multi: MultiProgress,
    overall: ProgressBar,
    progress: bool,
    say: &'a dyn Fn(&str),
}

impl Screen<'_> {
    fn line(&self, text: String) {
        if self.progress {
            let _ = self.multi.println(&text);
        } else {
            (self.say)(&text);
        }
    }

    /// A progress bar for experiment `id`.
    fn bar(&self, id: &str) -> ProgressBar {
        let bar = self.multi.add(ProgressBar::new(1));
        bar.set_style(style(
            "{prefix:>9} [{bar:30}] {pos}/{len} {msg} {elapsed}<{eta}",
        ));
        bar.set_prefix(id.to_string());
        bar
    }
}

/// Runs the selected experiments into `opts.out` (skipping those up to date), then writes
/// `report.md`; `say` gets a line per experiment.
pub fn reproduce(opts: &Options, say: &dyn Fn(&str)) -> anyhow::Result<Summary> {
    let selected = selection(&opts.only).map_err(|e| anyhow::anyhow!(e))?;
    let dir = &opts.out;
    std::fs::create_dir_all(dir.join("models"))
        .map_err(|e| anyhow::anyhow!("{}: {e}", dir.display()))?;
    let revision = pong_run::revision();
    let start = Instant::now();
    let multi = MultiProgress::with_draw_target(if opts.progress {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    });
    let overall = multi.add(ProgressBar::new(selected.len() as u64));
    overall.set_style(style(
        "{prefix:>9} [{bar:30}] {pos}/{len} experiments {elapsed_precise}",
    ));
    overall.set_prefix("reproduce");
    let screen = Screen {
        multi,
        overall,
        progress: opts.progress,
        say,
    };
    screen.line(format!(
        "pongsearch reproduce ({:?} scale, seed {}) → {}/report.md",
        opts.scale,
        opts.seed,
        dir.display()
    ));
    let summary = run_selection(&selected, opts, &revision, &screen)?;
    screen.overall.finish_and_clear();
    let wall_s = start.elapsed().as_secs_f64();
    let report =
        crate::report::write(dir, opts.scale, opts.seed, &revision, &opts.command, wall_s)?;
    screen.line(format!(
        "wrote {} ({} experiments, {:.0} s)",
        report.display(),
        summary.len(),
        wall_s
    ));
    Ok(Summary {
        out: dir.display().to_string(),
        report: report.display().to_string(),
        scale: opts.scale,
        wall_s,
        experiments: summary,
    })
}

/// Runs `selected`, each once its needs are done.
///
/// Experiments run side by side, twice as many at once as rayon has threads, each as a job of
/// rayon's pool (so that the trainers inside them use one thread each, see `Pair::new`, and
/// the machine runs no more compute threads than it has cores). A [timed](Experiment::timed)
/// one plays against the clock, so its run has the machine to itself: it runs on this thread,
/// once everything untimed that can run has run. Its [pretrain](Experiment::pretrain) step
/// (training, no clock) runs earlier, beside the others, like an untimed experiment; its run
/// then reads the finished training back. Each experiment is deterministic, so the order in which they
/// finish changes only their `wall_*` numbers. After a failure nothing new starts, and the
/// experiments still running finish, so that their outputs stay whole.
fn run_selection(
    selected: &[&'static dyn Experiment],
    opts: &Options,
    revision: &str,
    screen: &Screen,
) -> anyhow::Result<Vec<ExperimentSummary>> {
    let dir = &opts.out;
    let n = selected.len();
    let mut summary: Vec<Option<ExperimentSummary>> = vec![None; n];
    let mut stage = vec![Stage::Waiting; n];
    let (tx, rx) = std::sync::mpsc::channel::<Done>();
    // Twice as many untimed jobs as threads: a thread whose job waits on its own parallel
    // parts (a straggling seed) then finds another job to work on.
    let lanes = 2 * rayon::current_num_threads().max(1);
    let mut failure: Option<anyhow::Error> = None;
    let mut pretrain_s: Vec<Option<f64>> = vec![None; n];
    loop {
        while failure.is_none() {
            let Some((i, step)) = next_to_start(selected, &stage, lanes) else {
                break;
            };
            let exp = selected[i];
            let prepared = match prepare(dir, exp, opts.scale, opts.seed) {
                Ok(p) => p,
                Err(e) => {
                    failure = Some(e);
                    break;
                }
            };
            if let Some(rec) = finished(dir, exp.id(), &prepared.hash).filter(|_| !opts.force) {
                screen.line(format!(
                    "{:<7} up to date ({:.0} s when run): {}",
                    exp.id(),
                    rec.wall_s,
                    rec.verdict
                ));
                summary[i] = Some(ExperimentSummary {
                    id: exp.id().into(),
                    agrees: rec.agrees,
                    skipped: true,
                    wall_s: rec.wall_s,
                });
                stage[i] = Stage::Done;
                screen.overall.inc(1);
                continue;
            }
            let (tx, opts, revision) = (tx.clone(), opts.clone(), revision.to_string());
            let trained = pretrain_s[i];
            if step == Step::Pretrain {
                if let Some(wall_s) = crate::unit_store::trained(dir, exp.id(), &prepared.hash)
                    .filter(|_| !opts.force)
                {
                    pretrain_s[i] = Some(wall_s);
                    stage[i] = Stage::Trained;
                    continue;
                }
                let bar = screen.bar(exp.id());
                bar.set_message("training");
                stage[i] = Stage::Training;
                rayon::spawn(move || {
                    let ended = Ended::Pretrained(guarded(exp.id(), "training", || {
                        pretrain(exp, &opts, &revision, &bar, prepared)
                    }));
                    bar.finish_and_clear();
                    let _ = tx.send((i, ended));
                });
                continue;
            }
            let bar = screen.bar(exp.id());
            stage[i] = Stage::Running;
            let job = move || {
                let ended = Ended::Ran(guarded(exp.id(), "run", || {
                    run_one(exp, &opts, &revision, &bar, prepared, trained).map(Box::new)
                }));
                bar.finish_and_clear();
                let _ = tx.send((i, ended));
            };
            if exp.timed() {
                // Alone on the machine: run here, off rayon's workers, so that its training
                // may use a helper thread.
                job();
            } else {
                rayon::spawn(job);
            }
        }
        if !stage
            .iter()
            .any(|s| matches!(s, Stage::Running | Stage::Training))
        {
            break;
        }
        let Ok((k, ended)) = rx.recv() else { break };
        match ended {
            Ended::Pretrained(Ok(wall_s)) => {
                pretrain_s[k] = Some(wall_s);
                stage[k] = Stage::Trained;
            }
            Ended::Ran(Ok(rec)) => {
                stage[k] = Stage::Done;
                screen.overall.inc(1);
                screen.line(format!(
                    "{:<7} {:>6.1} s  {}: {}",
                    rec.id,
                    rec.wall_s,
                    rec.agrees.word(),
                    rec.verdict
                ));
                summary[k] = Some(ExperimentSummary {
                    id: rec.id.clone(),
                    agrees: rec.agrees,
                    skipped: false,
                    wall_s: rec.wall_s,
                });
            }
            Ended::Pretrained(Err(e)) | Ended::Ran(Err(e)) => {
                stage[k] = Stage::Done;
                screen.overall.inc(1);
                failure.get_or_insert(e);
            }
        }
    }
    if let Some(e) = failure {
        return Err(e);
    }
    summary
        .into_iter()
        .collect::<Option<_>>()
        .ok_or_else(|| anyhow::anyhow!("an experiment's needs are not in the selection"))
}

/// Runs the pretrain step of `exp` (under its unit's lock) and leaves its marker; returns its
/// wall-clock seconds.
pub(crate) fn pretrain(
    exp: &dyn Experiment,
    opts: &Options,
    revision: &str,
    bar: &ProgressBar,
    p: Prepared,
) -> anyhow::Result<f64> {
    let root = &opts.out;
    let _lock = unit_store::claim(root, &format!("{}{}", exp.id(), unit_store::TRAIN))?;
    let t0 = Instant::now();
    let io = Io::new(root, p.models, bar).for_run(&p.hash, opts.force);
    exp.pretrain(p.config, &io)
        .map_err(|e| e.context(exp.id()))?;
    let wall_s = t0.elapsed().as_secs_f64();
    unit_store::mark_trained(root, exp.id(), p.hash, wall_s, revision)?;
    Ok(wall_s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::experiment::Outcome;

    /// An experiment that only has a place in the schedule: id, needs, timed, pretrains.
    struct Fake(&'static str, &'static [&'static str], bool, bool);

    impl Experiment for Fake {
        fn id(&self) -> &'static str {
            self.0
        }
        fn title(&self) -> &'static str {
            ""
        }
        fn thesis(&self) -> &'static str {
            ""
        }
        fn needs(&self) -> &'static [&'static str] {
            self.1
        }
        fn timed(&self) -> bool {
            self.2
        }
        fn pretrains(&self) -> bool {
            self.3
        }
        fn config(&self, _: Scale, _: u64) -> anyhow::Result<serde_json::Value> {
            anyhow::bail!("not runnable")
        }
        fn run(&self, _: serde_json::Value, _: &Io) -> anyhow::Result<Outcome> {
            anyhow::bail!("not runnable")
        }
    }

    /// An experiment that runs: no claim, no files.
    struct Measures;

    impl Experiment for Measures {
        fn id(&self) -> &'static str {
            "measures"
        }
        fn title(&self) -> &'static str {
            "a measurement"
        }
        fn thesis(&self) -> &'static str {
            ""
        }
        fn needs(&self) -> &'static [&'static str] {
            &[]
        }
        fn timed(&self) -> bool {
            false
        }
        fn config(&self, _: Scale, seed: u64) -> anyhow::Result<serde_json::Value> {
            Ok(serde_json::json!({ "seed": seed }))
        }
        fn run(&self, _: serde_json::Value, _: &Io) -> anyhow::Result<Outcome> {
            Ok(Outcome::no_claim(crate::rules::NONE, "measured".into()))
        }
    }

    #[test]
    fn a_record_carries_the_revision_machine_and_command_it_ran_with() {
        let dir = std::env::temp_dir().join(format!("pongsearch-record-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let opts = Options {
            scale: Scale::Smoke,
            out: dir.clone(),
            only: Vec::new(),
            seed: 7,
            force: false,
            progress: false,
            command: "pongsearch reproduce --smoke --out '/tmp/a b'".into(),
        };
        let prepared = prepare(&dir, &Measures, Scale::Smoke, 7).unwrap();
        let bar = ProgressBar::hidden();
        run_one(&Measures, &opts, "0123456789ab+dirty", &bar, prepared, None).unwrap();
        let rec = Record::read(&dir, "measures").unwrap();
        assert_eq!(rec.revision, "0123456789ab+dirty");
        assert_eq!(rec.command, opts.command);
        assert_eq!(rec.machine, pong_run::machine());
        assert!(rec.machine.cores >= 1 && rec.machine.rustc.starts_with("rustc "));
        // On disk, under its own keys.
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(dir.join("measures.json")).unwrap())
                .unwrap();
        for key in ["cpu", "cores", "rustc", "os", "arch"] {
            assert!(json["machine"].get(key).is_some(), "no machine.{key}");
        }
        let _ = std::fs::remove_dir_all(dir);
    }

    #[test]
    fn a_record_written_before_machines_were_recorded_still_reads() {
        let dir = std::env::temp_dir().join(format!("pongsearch-old-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let old = serde_json::json!({
            "id": "old", "title": "", "thesis": "", "config_hash": "h", "config": {},
            "files": [], "facts": [], "agrees": "no claim", "verdict": "v", "notes": [],
            "wall_s": 1.0, "revision": "abc", "command": "pongsearch reproduce"
        });
        std::fs::write(dir.join("old.json"), old.to_string()).unwrap();
        let rec = Record::read(&dir, "old").expect("an old record parses");
        assert_eq!(rec.machine, pong_run::Machine::default());
        assert_eq!(rec.machine.short(), "unknown");
        let _ = std::fs::remove_dir_all(dir);
        // And so do the committed reports' records.
        let docs = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/full");
        for entry in std::fs::read_dir(&docs).into_iter().flatten().flatten() {
            let path = entry.path();
            if path.extension().is_some_and(|e| e == "json") {
                let id = path.file_stem().unwrap().to_string_lossy().to_string();
                assert!(
                    Record::read(&docs, &id).is_some(),
                    "{} no longer parses",
                    path.display()
                );
            }
        }
    }

    #[test]
    fn untimed_run_side_by_side_and_timed_ones_alone_after_their_needs() {
        use Stage::{Done as D, Running as R, Waiting as W};
        let (a, b, t, c) = (
            Fake("a", &[], false, false),
            Fake("b", &["a"], false, false),
            Fake("t", &["a"], true, false),
            Fake("c", &[], false, false),
        );
        let sel: [&dyn Experiment; 4] = [&a, &b, &t, &c];
        let next = |stage: [Stage; 4], lanes| next_to_start(&sel, &stage, lanes);
        let run = |k| Some((k, Step::Run));
        assert_eq!(next([W, W, W, W], 2), run(0));
        // b waits for a; t is timed; c fills the second lane.
        assert_eq!(next([R, W, W, W], 2), run(3));
        assert_eq!(next([R, W, W, W], 1), None);
        assert_eq!(next([R, W, W, R], 2), None);
        assert_eq!(next([D, W, W, R], 2), run(1));
        // t waits while anything runs, and while an untimed experiment is ready.
        assert_eq!(next([D, R, W, D], 2), None);
        assert_eq!(next([D, W, W, D], 1), run(1));
        assert_eq!(next([D, D, W, D], 2), run(2));
        // Nothing starts beside a timed experiment.
        assert_eq!(next([D, W, R, W], 2), None);
        assert_eq!(next([D, D, D, D], 2), None);
    }

    #[test]
    fn a_timed_experiments_training_runs_beside_others_and_its_run_alone() {
        use Stage::{Done as D, Running as R, Trained as T, Training as G, Waiting as W};
        let (a, t, u, c) = (
            Fake("a", &[], false, false),
            Fake("t", &[], true, true),
            Fake("u", &["a"], true, true),
            Fake("c", &[], false, false),
        );
        let sel: [&dyn Experiment; 4] = [&a, &t, &u, &c];
        let next = |stage: [Stage; 4], lanes| next_to_start(&sel, &stage, lanes);
        // t's training takes the second lane, before c (selection order); u's waits for a.
        assert_eq!(next([R, W, W, W], 2), Some((1, Step::Pretrain)));
        assert_eq!(next([R, G, W, W], 2), None);
        assert_eq!(next([R, T, W, W], 2), Some((3, Step::Run)));
        assert_eq!(next([D, T, W, R], 2), Some((2, Step::Pretrain)));
        // A trained run waits for every job, training ones included, and for untimed work.
        assert_eq!(next([D, T, G, D], 2), None);
        assert_eq!(next([D, T, W, D], 2), Some((2, Step::Pretrain)));
        assert_eq!(next([D, T, T, D], 2), Some((1, Step::Run)));
        // Nothing starts beside a timed run, not even training.
        assert_eq!(next([D, R, T, W], 2), None);
        assert_eq!(next([W, R, W, W], 2), None);
    }
}
