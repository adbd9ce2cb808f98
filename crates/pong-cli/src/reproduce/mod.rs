//! `pongsearch reproduce` (SPEC §5): every experiment of the thesis, each as
//! `DIR/<id>.csv`, `DIR/<id>.svg`, `DIR/<id>.png`, and `DIR/report.md` beside the thesis.
//!
//! Each experiment has a config (a JSON value: its budgets, seeds, episode counts and the hashes
//! of the checkpoints it reads). When an experiment finishes, `DIR/<id>.json` records that
//! config's hash, the files written, the figures and the verdict; a rerun skips every
//! experiment whose record matches its config and whose files are all there, so an interrupted
//! run resumes where it stopped. Trained networks live in `DIR/models/`.
//!
//! Budgets are simulated frames or MCTS iterations, calibrated to what the thesis's time
//! budgets bought (see [`experiments::FRAMES_PER_MS`]), so two runs with the same seed give the
//! same CSVs apart from their wall-time columns.

mod experiments;
mod report;
pub mod stats;

use crate::cli::{bad, ReproduceArgs};
use crate::plot::{write_chart, Chart};
use indicatif::{MultiProgress, ProgressBar, ProgressDrawTarget, ProgressStyle};
use pong_agents::io::write_atomic;
use serde::{Deserialize, Serialize};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Bumped when an experiment's code changes what it computes: old outputs then rerun.
const FORMAT: u32 = 1;

/// How much work each experiment does.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Scale {
    /// Seconds: tiny budgets, for the CI smoke test.
    Smoke,
    /// ≤ 10 minutes on 2 cores: fewer seeds and points.
    Quick,
    /// The thesis's settings (≤ 90 minutes on 2 cores).
    Full,
}

/// How far our result agrees with the thesis.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Agreement {
    Agrees,
    Partly,
    Differs,
}

impl Agreement {
    fn word(self) -> &'static str {
        match self {
            Agreement::Agrees => "agrees",
            Agreement::Partly => "partly agrees",
            Agreement::Differs => "differs",
        }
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
    /// One line: why it agrees or not.
    pub verdict: String,
    /// Remarks for the report (settings, calibration, caveats).
    pub notes: Vec<String>,
}

/// The record `DIR/<id>.json` of a finished experiment.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Record {
    pub id: String,
    pub title: String,
    pub thesis: String,
    pub config_hash: String,
    pub config: serde_json::Value,
    pub files: Vec<String>,
    pub facts: Vec<(String, String)>,
    pub agrees: Agreement,
    pub verdict: String,
    pub notes: Vec<String>,
    pub wall_s: f64,
    pub revision: String,
    pub command: String,
}

/// What an experiment sees.
pub struct Ctx<'a> {
    pub dir: &'a Path,
    pub scale: Scale,
    pub seed: u64,
    /// The experiment's progress bar (its length set by the experiment).
    pub bar: &'a ProgressBar,
}

impl Ctx<'_> {
    /// `DIR/models/<name>`.
    pub fn model(&self, name: &str) -> PathBuf {
        self.dir.join("models").join(name)
    }

    /// The smoke test's cheap hyperparameters (small batches, one greedy evaluation at the
    /// end) over `cfg`; other scales keep `cfg`.
    pub fn dvn(
        &self,
        cfg: pong_agents::learn::dvn::DvnConfig,
    ) -> pong_agents::learn::dvn::DvnConfig {
        if self.scale != Scale::Smoke {
            return cfg;
        }
        pong_agents::learn::dvn::DvnConfig {
            batch: 32,
            eval_every: 0,
            eval_episodes: 2,
            eval_hit_cap: 15,
            ..cfg
        }
    }

    /// A search budget: the thesis's in quick and full runs, a small one in the smoke test.
    pub fn budget(&self, spec: &str) -> String {
        if self.scale != Scale::Smoke {
            return spec.to_string();
        }
        spec.replace("5600frames", "200frames")
            .replace("60iters", "8iters")
    }

    /// Chooses a value by scale.
    pub fn pick<T>(&self, smoke: T, quick: T, full: T) -> T {
        match self.scale {
            Scale::Smoke => smoke,
            Scale::Quick => quick,
            Scale::Full => full,
        }
    }
}

/// One experiment of SPEC §5.
pub struct Experiment {
    pub id: &'static str,
    pub title: &'static str,
    /// The thesis's number or claim it is compared with.
    pub thesis: &'static str,
    /// Experiments whose outputs (checkpoints) it reads.
    pub needs: &'static [&'static str],
    /// Its config; may read the checkpoints of `needs` (they exist when it is called).
    pub config: fn(&Ctx) -> anyhow::Result<serde_json::Value>,
    pub run: fn(&Ctx) -> anyhow::Result<Outcome>,
}

fn style(template: &str) -> ProgressStyle {
    ProgressStyle::with_template(template)
        .unwrap_or_else(|_| ProgressStyle::default_bar())
        .progress_chars("=> ")
}

/// The git revision of the working tree the binary runs in (`+dirty` with local changes).
fn revision() -> String {
    let git = |args: &[&str]| {
        std::process::Command::new("git")
            .args(args)
            .output()
            .ok()
            .filter(|o| o.status.success())
            .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
    };
    match git(&["rev-parse", "--short=12", "HEAD"]) {
        Some(rev) => {
            let dirty = git(&["status", "--porcelain", "--untracked-files=no"])
                .is_some_and(|s| !s.is_empty());
            if dirty {
                format!("{rev}+dirty")
            } else {
                rev
            }
        }
        None => format!("unknown (pongsearch {})", env!("CARGO_PKG_VERSION")),
    }
}

/// Whether `DIR/<id>.json` says the experiment is done with this config and its files exist.
fn finished(dir: &Path, id: &str, hash: &str) -> Option<Record> {
    let text = std::fs::read_to_string(dir.join(format!("{id}.json"))).ok()?;
    let rec: Record = serde_json::from_str(&text).ok()?;
    (rec.config_hash == hash && rec.files.iter().all(|f| dir.join(f).is_file())).then_some(rec)
}

/// The experiments to run: those named (all when none), with what they need, in order.
fn selection(only: &[String]) -> anyhow::Result<Vec<&'static Experiment>> {
    let all = experiments::ALL;
    if only.is_empty() {
        return Ok(all.iter().collect());
    }
    let mut wanted: Vec<&str> = Vec::new();
    for id in only {
        let e = all.iter().find(|e| e.id == id.as_str()).ok_or_else(|| {
            let ids: Vec<&str> = all.iter().map(|e| e.id).collect();
            bad(format!(
                "--only: no experiment `{id}` (ids: {})",
                ids.join(", ")
            ))
        })?;
        wanted.push(e.id);
        wanted.extend(e.needs);
    }
    Ok(all.iter().filter(|e| wanted.contains(&e.id)).collect())
}

#[derive(Serialize)]
struct RunJson<'a> {
    out: String,
    report: String,
    scale: Scale,
    wall_s: f64,
    experiments: Vec<ExpJson<'a>>,
}

#[derive(Serialize)]
struct ExpJson<'a> {
    id: &'a str,
    agrees: Agreement,
    skipped: bool,
    wall_s: f64,
}

pub fn run(args: ReproduceArgs) -> anyhow::Result<()> {
    let scale = if args.smoke {
        Scale::Smoke
    } else if args.quick {
        Scale::Quick
    } else {
        Scale::Full
    };
    let selected = selection(&args.only)?;
    let dir = PathBuf::from(&args.out);
    std::fs::create_dir_all(dir.join("models"))
        .map_err(|e| bad(format!("--out {}: {e}", dir.display())))?;
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    let revision = revision();
    let start = Instant::now();

    let visible = !args.json && std::io::stderr().is_terminal() && std::env::var_os("CI").is_none();
    let multi = MultiProgress::with_draw_target(if visible {
        ProgressDrawTarget::stderr()
    } else {
        ProgressDrawTarget::hidden()
    });
    let say = |line: String| {
        if visible {
            let _ = multi.println(line);
        } else {
            println!("{line}");
        }
    };
    let overall = multi.add(ProgressBar::new(selected.len() as u64));
    overall.set_style(style(
        "{prefix:>9} [{bar:30}] {pos}/{len} experiments {elapsed_precise}",
    ));
    overall.set_prefix("reproduce");
    say(format!(
        "pongsearch reproduce ({scale:?} scale, seed {}) → {}/report.md",
        args.seed,
        dir.display()
    ));

    let mut summary = Vec::new();
    for exp in &selected {
        let bar = multi.add(ProgressBar::new(1));
        bar.set_style(style(
            "{prefix:>9} [{bar:30}] {pos}/{len} {msg} {elapsed}<{eta}",
        ));
        bar.set_prefix(exp.id);
        let ctx = Ctx {
            dir: &dir,
            scale,
            seed: args.seed,
            bar: &bar,
        };
        let config = serde_json::json!({
            "format": FORMAT,
            "scale": scale,
            "seed": args.seed,
            "experiment": (exp.config)(&ctx)?,
        });
        let hash = format!("{:016x}", stats::fnv1a(config.to_string().as_bytes()));
        if !args.force {
            if let Some(rec) = finished(&dir, exp.id, &hash) {
                say(format!(
                    "{:<7} up to date ({:.0} s when run): {}",
                    exp.id, rec.wall_s, rec.verdict
                ));
                summary.push((exp.id, rec.agrees, true, rec.wall_s));
                bar.finish_and_clear();
                overall.inc(1);
                continue;
            }
        }
        let t0 = Instant::now();
        let out = (exp.run)(&ctx).map_err(|e| anyhow::anyhow!("{}: {e:#}", exp.id))?;
        let mut files = Vec::new();
        if let Some(csv) = &out.csv {
            write_atomic(&dir.join(format!("{}.csv", exp.id)), csv.as_bytes())?;
            files.push(format!("{}.csv", exp.id));
        }
        if let Some(chart) = &out.chart {
            write_chart(&dir.join(exp.id), chart)?;
            files.push(format!("{}.svg", exp.id));
            files.push(format!("{}.png", exp.id));
        }
        files.extend(out.extra_files.iter().cloned());
        let rec = Record {
            id: exp.id.to_string(),
            title: exp.title.to_string(),
            thesis: exp.thesis.to_string(),
            config_hash: hash,
            config,
            files,
            facts: out.facts,
            agrees: out.agrees,
            verdict: out.verdict,
            notes: out.notes,
            wall_s: t0.elapsed().as_secs_f64(),
            revision: revision.clone(),
            command: command.clone(),
        };
        write_atomic(
            &dir.join(format!("{}.json", exp.id)),
            serde_json::to_string_pretty(&rec)?.as_bytes(),
        )?;
        bar.finish_and_clear();
        overall.inc(1);
        say(format!(
            "{:<7} {:>6.1} s  {}: {}",
            exp.id,
            rec.wall_s,
            rec.agrees.word(),
            rec.verdict
        ));
        summary.push((exp.id, rec.agrees, false, rec.wall_s));
    }
    overall.finish_and_clear();
    let wall_s = start.elapsed().as_secs_f64();
    let report = report::write(&dir, scale, args.seed, &revision, &command, wall_s)?;
    say(format!(
        "wrote {} ({} experiments, {:.0} s)",
        report.display(),
        summary.len(),
        wall_s
    ));
    if args.json {
        let j = RunJson {
            out: dir.display().to_string(),
            report: report.display().to_string(),
            scale,
            wall_s,
            experiments: summary
                .iter()
                .map(|&(id, agrees, skipped, wall_s)| ExpJson {
                    id,
                    agrees,
                    skipped,
                    wall_s,
                })
                .collect(),
        };
        println!("{}", serde_json::to_string(&j)?);
    }
    Ok(())
}
