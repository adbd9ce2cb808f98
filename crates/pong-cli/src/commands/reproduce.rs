//! `pongsearch reproduce`: every experiment, resumably, into a directory with its report.

use crate::args::ReproduceArgs;
use crate::error::{bad, from_run};
use pong_experiments::{reproduce, Options, Scale};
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
    pong_experiments::selection(&args.only).map_err(bad)?;
    if args.seed > MAX_SEED {
        return Err(bad(format!(
            "--seed must be at most {MAX_SEED} (experiments use seeds S + k), got {}",
            args.seed
        )));
    }
    let out = PathBuf::from(&args.out);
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
    let summary = reproduce(&opts, &|line| println!("{line}")).map_err(|e| {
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
