//! `DIR/report.md`: every experiment's figure beside the thesis's number or claim.

use crate::experiment::{Agreement, Experiment, Scale};
use crate::record::Record;
use pong_run::files::write_text;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The CPU's model name (Linux), else the architecture.
fn cpu() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|s| s.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string())
}

fn verdict_word(a: Agreement) -> &'static str {
    match a {
        Agreement::Agrees => "✅ agrees",
        Agreement::Partly => "🟡 partly",
        Agreement::Differs => "❌ differs",
        Agreement::NoClaim => "➖ no claim (ours)",
    }
}

/// The invocation a report is written for.
struct Invocation<'a> {
    scale: Scale,
    seed: u64,
    revision: &'a str,
    command: &'a str,
    wall_s: f64,
}

/// One experiment id with its record, if it has run.
type Entry<'a> = (&'a str, Option<Record>);

/// Writes `DIR/report.md` from the records found in `dir` (experiments not run yet are listed
/// as such) and returns its path.
pub fn write(
    dir: &Path,
    scale: Scale,
    seed: u64,
    revision: &str,
    command: &str,
    wall_s: f64,
) -> anyhow::Result<PathBuf> {
    let all = crate::all();
    let records: Vec<Entry> = all
        .iter()
        .map(|e| (e.id(), Record::read(dir, e.id())))
        .collect();
    let run = Invocation {
        scale,
        seed,
        revision,
        command,
        wall_s,
    };
    let mut md = String::new();
    let mixed = header(&mut md, &run, &records)?;
    summary(&mut md, &all, &records, mixed)?;
    for (exp, (id, rec)) in all.iter().zip(&records) {
        if let Some(r) = rec {
            section(&mut md, *exp, id, r)?;
        }
    }
    let path = dir.join("report.md");
    write_text(&path, &md)?;
    Ok(path)
}

/// The title, the introduction and the table of how the report was made; returns whether the
/// experiments ran at more than one revision.
fn header(md: &mut String, run: &Invocation, records: &[Entry]) -> anyhow::Result<bool> {
    let Invocation {
        scale,
        seed,
        revision,
        command,
        wall_s,
    } = *run;
    writeln!(md, "# pongsearch: the thesis reproduced\n")?;
    writeln!(
        md,
        "Every experiment of the thesis (figures 4.1–4.9, the F-network, appendix A), each \
         beside the thesis's number or claim, with a one-line verdict computed from the data. \
         Data: `<id>.csv`; pictures: `<id>.svg`, `<id>.png`; records with every setting: \
         `<id>.json`; networks: `models/` in the output directory, each named in the sections \
         below by its path and a content id (the same id wherever it is the same file).\n"
    )?;
    writeln!(md, "| | |\n|---|---|")?;
    writeln!(md, "| command | `{command}` |")?;
    writeln!(md, "| scale | {scale:?} |")?;
    writeln!(
        md,
        "| seeds | training seeds {seed}, {}, …; evaluation episode i uses seed {seed} + i |",
        seed + 1
    )?;
    let mut revisions: Vec<&str> = records
        .iter()
        .filter_map(|(_, r)| r.as_ref().map(|r| r.revision.as_str()))
        .collect();
    revisions.sort_unstable();
    revisions.dedup();
    match revisions.as_slice() {
        [one] if *one == revision => writeln!(
            md,
            "| git revision | `{revision}` (every experiment below ran at it) |"
        )?,
        [one] => writeln!(
            md,
            "| git revision | every experiment below ran at `{one}` (this invocation: `{revision}`) |"
        )?,
        _ => writeln!(
            md,
            "| git revision | the experiments below ran at {} revisions ({}; the summary names each row's); this invocation: `{revision}` |",
            revisions.len(),
            revisions
                .iter()
                .map(|r| format!("`{r}`"))
                .collect::<Vec<_>>()
                .join(", ")
        )?,
    }
    writeln!(
        md,
        "| machine | {} ({} threads), {} |",
        cpu(),
        std::thread::available_parallelism().map_or(1, |n| n.get()),
        std::env::consts::OS
    )?;
    let total: f64 = records
        .iter()
        .filter_map(|(_, r)| r.as_ref())
        .map(|r| r.wall_s)
        .sum();
    writeln!(
        md,
        "| wall time | this invocation {wall_s:.0} s ({:.1} min; experiments already up to date are not rerun); the experiments below took {total:.0} s summed, each when it ran, several at a time where none plays against the clock |",
        wall_s / 60.0
    )?;
    writeln!(
        md,
        "| budgets | simulated frames or MCTS iterations (10 ms of the thesis's Python ≈ 5 600 frames), so reruns with the same seed give the same CSVs apart from wall-time columns |\n"
    )?;
    Ok(revisions.len() > 1)
}

/// The summary table: one row an experiment, with a revision column when they differ.
fn summary(
    md: &mut String,
    all: &[&'static dyn Experiment],
    records: &[Entry],
    mixed: bool,
) -> anyhow::Result<()> {
    writeln!(md, "## Summary\n")?;
    let (rev_head, rev_sep) = if mixed {
        (" revision |", "---|")
    } else {
        ("", "")
    };
    writeln!(
        md,
        "| id | thesis | ours | verdict | rule | wall s |{rev_head}"
    )?;
    writeln!(md, "|---|---|---|---|---|---|{rev_sep}")?;
    for (exp, (id, rec)) in all.iter().zip(records) {
        match rec {
            Some(r) => writeln!(
                md,
                "| [{id}](#{anchor}) | {} | {} | {} | {} | {:.0} |{}",
                exp.thesis(),
                r.verdict,
                verdict_word(r.agrees),
                if r.rule.is_empty() { "ad hoc" } else { &r.rule },
                r.wall_s,
                if mixed {
                    format!(" `{}` |", r.revision)
                } else {
                    String::new()
                },
                anchor = id.to_lowercase().replace('.', "")
            )?,
            None => writeln!(
                md,
                "| {id} | {} | not run yet (`reproduce --only {id}`) | | | |{}",
                exp.thesis(),
                if mixed { " |" } else { "" }
            )?,
        }
    }
    writeln!(md)?;
    Ok(())
}

/// One experiment's section: claim, verdict, rule, inputs, pictures, files, facts and notes.
fn section(md: &mut String, exp: &dyn Experiment, id: &str, r: &Record) -> anyhow::Result<()> {
    writeln!(md, "## {id}\n")?;
    writeln!(md, "**{}**\n", exp.title())?;
    writeln!(md, "- Thesis: {}", exp.thesis())?;
    writeln!(md, "- Ours: {} — {}", verdict_word(r.agrees), r.verdict)?;
    if !r.rule.is_empty() {
        writeln!(md, "- Rule `{}`: {}", r.rule, r.rule_statistic)?;
    }
    if let Some(inputs) = r.config.get("inputs").and_then(|v| v.as_object()) {
        if !inputs.is_empty() {
            let named: Vec<String> = inputs
                .iter()
                .map(|(path, id)| format!("`{path}` (id `{}`)", id.as_str().unwrap_or("?")))
                .collect();
            writeln!(md, "- Networks and files read: {}", named.join(", "))?;
        }
    }
    writeln!(
        md,
        "- Wall time {:.1} s (revision `{}`)\n",
        r.wall_s, r.revision
    )?;
    for f in &r.files {
        if f.ends_with(".png") || f.ends_with(".gif") {
            writeln!(md, "![{id}]({f})\n")?;
        }
    }
    let links: Vec<String> = r
        .files
        .iter()
        .filter(|f| !f.starts_with("models/"))
        .map(|f| format!("[{f}]({f})"))
        .collect();
    writeln!(md, "Files: {}\n", links.join(" · "))?;
    if !r.facts.is_empty() {
        writeln!(md, "| figure | value |\n|---|---|")?;
        for (k, v) in &r.facts {
            writeln!(md, "| {k} | {v} |")?;
        }
        writeln!(md)?;
    }
    for n in &r.notes {
        writeln!(md, "{n}\n")?;
    }
    Ok(())
}
