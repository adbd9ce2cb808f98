//! `pongsearch reproduce`: every experiment, resumably, into a directory with its report.

use crate::args::ReproduceArgs;
use crate::error::{bad, from_run};
use pong_experiments::{reproduce, Options, Scale};
use std::io::Write as _;
use std::path::PathBuf;

/// The largest base seed: experiments add training-seed and episode offsets to it, and the
/// training runs add their evaluation seeds (2^40 + j).
const MAX_SEED: u64 = 1 << 62;

pub fn run(args: ReproduceArgs) -> anyhow::Result<()> {
    if args.verify {
        return verify(&args);
    }
    let scale = if args.smoke {
        Scale::Smoke
    } else if args.quick {
        Scale::Quick
    } else {
        Scale::Full
    };
    let selected = pong_experiments::selection(&args.only).map_err(bad)?;
    if args.seed > MAX_SEED {
        return Err(bad(format!(
            "--seed must be at most {MAX_SEED} (experiments use seeds S + k), got {}",
            args.seed
        )));
    }
    if args.list_units {
        return list_units(&args, &selected, scale);
    }
    if args.units_dir.is_some() && args.unit.is_none() {
        return Err(bad(
            "--units-dir goes with --list-units or --unit (a local run writes into --out)",
        ));
    }
    let out = PathBuf::from(args.units_dir.as_deref().unwrap_or(&args.out));
    std::fs::create_dir_all(out.join("models"))
        .map_err(|e| bad(format!("--out {}: {e}", out.display())))?;
    pong_run::resume::preflight(&out, 0).map_err(from_run)?;
    let opts = Options {
        scale,
        out,
        only: args.only.clone(),
        seed: args.seed,
        force: args.force,
        progress: crate::progress::visible(args.json),
        command: pong_run::command_line(),
    };
    pong_run::interrupt::install()
        .map_err(|e| anyhow::anyhow!("installing signal handlers: {e}"))?;
    if let Some(unit) = &args.unit {
        return run_unit(&args, &opts, unit);
    }
    if let Some(root) = &args.from_units {
        let root = PathBuf::from(root);
        if !root.is_dir() {
            return Err(bad(format!(
                "--from-units {}: no such directory",
                root.display()
            )));
        }
        let summary = pong_experiments::units::from_units(&root, &opts).map_err(refusal)?;
        println!(
            "wrote {} from the units in {} ({} experiments)",
            summary.report,
            root.display(),
            summary.experiments.len()
        );
        if args.json {
            println!("{}", serde_json::to_string(&summary)?);
        }
        return Ok(());
    }
    let summary = reproduce(&opts, &|line| println!("{line}")).map_err(|e| {
        let e = refusal(e);
        crate::error::stopped(
            e,
            "finished experiments and training checkpoints are kept: run the same command again to resume",
        )
    })?;
    if args.json {
        println!("{}", serde_json::to_string(&summary)?);
    }
    Ok(())
}

/// A unit refused (unknown, its needs not done, run by another process) as bad input.
fn refusal(e: anyhow::Error) -> anyhow::Error {
    if e.chain().any(|c| {
        c.downcast_ref::<pong_experiments::units::Refused>()
            .is_some()
    }) {
        bad(format!("{e:#}"))
    } else {
        e
    }
}

/// `reproduce --list-units --units-dir ROOT`: one JSON object a line, needs first.
fn list_units(
    args: &ReproduceArgs,
    selected: &[&'static dyn pong_experiments::Experiment],
    scale: Scale,
) -> anyhow::Result<()> {
    let root = args.units_dir.as_deref().unwrap_or_default();
    // Absolute, so that a unit runs the same from whatever directory a driver starts it in.
    let root = std::path::absolute(root).map_err(|e| bad(format!("--units-dir {root}: {e}")))?;
    let mut stdout = std::io::stdout().lock();
    for unit in pong_experiments::units::list(selected, scale, args.seed, &root) {
        writeln!(stdout, "{}", serde_json::to_string(&unit)?)?;
    }
    Ok(())
}

/// `reproduce --unit UNIT --units-dir ROOT`: one unit, once its needs are done.
fn run_unit(args: &ReproduceArgs, opts: &Options, unit: &str) -> anyhow::Result<()> {
    let bar = if opts.progress {
        crate::progress::bar(1, false, unit)
    } else {
        indicatif::ProgressBar::hidden()
    };
    let done = pong_experiments::units::run_unit(opts, unit, &bar);
    bar.finish_and_clear();
    let done = done.map_err(|e| {
        let e = refusal(e);
        crate::error::stopped(
            e,
            "training checkpoints are kept: run the same command again to resume",
        )
    })?;
    let what = match (&done.verdict, done.skipped) {
        (Some(v), true) => format!("up to date ({:.0} s when run): {v}", done.wall_s),
        (None, true) => format!("up to date ({:.0} s when run)", done.wall_s),
        (Some(v), false) => format!("{:.1} s  {v}", done.wall_s),
        (None, false) => format!("{:.1} s  trained", done.wall_s),
    };
    println!("{unit} {what}");
    if args.json {
        println!("{}", serde_json::to_string(&done)?);
    }
    Ok(())
}

/// `reproduce --verify --out DIR`: one line an experiment, exit 1 if a verdict differs.
fn verify(args: &ReproduceArgs) -> anyhow::Result<()> {
    let dir = PathBuf::from(&args.out);
    if !dir.is_dir() {
        return Err(bad(format!("--out {}: no such directory", dir.display())));
    }
    let checks = pong_experiments::verify::verify(&dir).map_err(|e| bad(format!("{e:#}")))?;
    for c in &checks {
        if !args.json {
            println!("{:<20} {:<21} {}", c.id, c.status, c.message);
        }
    }
    let failed: Vec<&str> = checks
        .iter()
        .filter(|c| c.failed())
        .map(|c| c.id.as_str())
        .collect();
    let recomputed = checks
        .iter()
        .filter(|c| c.status != "not judged by a rule")
        .count();
    if args.json {
        println!(
            "{}",
            serde_json::json!({"checks": checks, "recomputed": recomputed, "differ": failed})
        );
    } else {
        println!(
            "{recomputed} verdicts recomputed from {}: {} differ{}",
            dir.display(),
            failed.len(),
            if failed.is_empty() {
                String::new()
            } else {
                format!(" ({})", failed.join(", "))
            }
        );
    }
    if failed.is_empty() {
        Ok(())
    } else {
        Err(anyhow::anyhow!(
            "{} verdicts do not follow from their data: {}",
            failed.len(),
            failed.join(", ")
        ))
    }
}
