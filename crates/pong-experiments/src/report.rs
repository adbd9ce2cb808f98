//! `DIR/report.md`: every experiment's figure beside the thesis's number or claim.

use crate::experiment::{Agreement, Experiment, Scale};
use crate::record::Record;
use pong_run::files::write_text;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// `s`, or `unknown` when a record predates the field.
fn or_unknown(s: &str) -> &str {
    if s.is_empty() {
        "unknown"
    } else {
        s
    }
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
    header(&mut md, &run, &records)?;
    summary(&mut md, &all, &records)?;
    for (exp, (id, rec)) in all.iter().zip(&records) {
        if let Some(r) = rec {
            section(&mut md, *exp, id, r)?;
        }
    }
    let path = dir.join("report.md");
    write_text(&path, &md)?;
    Ok(path)
}

/// The title, the introduction and the table of how the report was made.
fn header(md: &mut String, run: &Invocation, records: &[Entry]) -> anyhow::Result<()> {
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
            "| git revision | `{revision}` (every experiment below ran at it; the summary names each row's) |"
        )?,
        [one] => writeln!(
            md,
            "| git revision | every experiment below ran at `{one}` (this invocation: `{revision}`; the summary names each row's) |"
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
        "| machine | this invocation: {} (each experiment's own machine is in the summary and its section) |",
        pong_run::machine().long()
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
    Ok(())
}

/// The summary table: one row an experiment, each with the revision and machine it ran at.
fn summary(
    md: &mut String,
    all: &[&'static dyn Experiment],
    records: &[Entry],
) -> anyhow::Result<()> {
    writeln!(md, "## Summary\n")?;
    writeln!(
        md,
        "| id | thesis | ours | verdict | rule | wall s | revision | machine |"
    )?;
    writeln!(md, "|---|---|---|---|---|---|---|---|")?;
    for (exp, (id, rec)) in all.iter().zip(records) {
        match rec {
            Some(r) => writeln!(
                md,
                "| [{id}](#{anchor}) | {} | {} | {} | {} | {:.0} | `{}` | {} |",
                exp.thesis(),
                r.verdict,
                verdict_word(r.agrees),
                if r.rule.is_empty() { "ad hoc" } else { &r.rule },
                r.wall_s,
                r.revision,
                r.machine.short(),
                anchor = id.to_lowercase().replace('.', "")
            )?,
            None => writeln!(
                md,
                "| {id} | {} | not run yet (`reproduce --only {id}`) | | | | | |",
                exp.thesis(),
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
    if crate::beyond::targets::JUDGED.contains(&id) {
        writeln!(
            md,
            "- Targets: {}",
            crate::beyond::targets::provenance(&r.revision)
        )?;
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
    writeln!(md, "- Wall time {:.1} s", r.wall_s)?;
    writeln!(md, "- Command: `{}`", r.command)?;
    writeln!(md, "- Revision: `{}`", r.revision)?;
    writeln!(
        md,
        "- Machine: {}, {}/{}",
        r.machine.short(),
        or_unknown(&r.machine.os),
        or_unknown(&r.machine.arch)
    )?;
    writeln!(md, "- Built with: {}\n", or_unknown(&r.machine.rustc))?;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A record of experiment `id` run at `revision` on a CPU named `cpu`.
    fn record(id: &str, revision: &str, cpu: &str) -> Record {
        Record {
            id: id.into(),
            title: String::new(),
            thesis: String::new(),
            config_hash: "h".into(),
            config: serde_json::json!({}),
            files: Vec::new(),
            facts: Vec::new(),
            agrees: Agreement::NoClaim,
            verdict: format!("verdict of {id}"),
            rule: String::new(),
            rule_statistic: String::new(),
            notes: Vec::new(),
            wall_s: 1.0,
            revision: revision.into(),
            command: format!("pongsearch reproduce --only {id} --out '/tmp/x y'"),
            machine: pong_run::Machine {
                cpu: cpu.into(),
                cores: 3,
                rustc: "rustc 9.9.9 (test)".into(),
                os: "testos".into(),
                arch: "testarch".into(),
            },
        }
    }

    #[test]
    fn each_summary_row_and_section_shows_its_own_revision_and_machine() {
        let dir = std::env::temp_dir().join(format!("pongsearch-report-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let ids: Vec<&str> = crate::all().iter().map(|e| e.id()).take(2).collect();
        let (a, b) = (ids[0], ids[1]);
        for r in [
            record(a, "aaaa", "CPU Alpha"),
            record(b, "bbbb+dirty", "CPU Beta"),
        ] {
            std::fs::write(
                dir.join(format!("{}.json", r.id)),
                serde_json::to_string(&r).unwrap(),
            )
            .unwrap();
        }
        let path = write(&dir, Scale::Smoke, 1, "cccc", "pongsearch reproduce", 2.0).unwrap();
        let md = std::fs::read_to_string(path).unwrap();
        let row = |id: &str| {
            md.lines()
                .find(|l| l.starts_with(&format!("| [{id}]")))
                .unwrap_or_else(|| panic!("no row for {id}"))
                .to_string()
        };
        let (ra, rb) = (row(a), row(b));
        assert!(
            ra.contains("`aaaa`") && ra.contains("CPU Alpha, 3 cores"),
            "{ra}"
        );
        assert!(!ra.contains("CPU Beta"), "{ra}");
        assert!(
            rb.contains("`bbbb+dirty`") && rb.contains("CPU Beta, 3 cores"),
            "{rb}"
        );
        assert!(
            md.contains("| id | thesis | ours | verdict | rule | wall s | revision | machine |")
        );
        // The sections: command, revision, machine and rustc.
        let section = &md[md.find(&format!("## {b}\n")).unwrap()..];
        assert!(section.contains(&format!(
            "- Command: `pongsearch reproduce --only {b} --out '/tmp/x y'`"
        )));
        assert!(section.contains("- Revision: `bbbb+dirty`"));
        assert!(section.contains("- Machine: CPU Beta, 3 cores, testos/testarch"));
        assert!(section.contains("- Built with: rustc 9.9.9 (test)"));
        let _ = std::fs::remove_dir_all(dir);
    }
}
