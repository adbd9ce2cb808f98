//! `pongsearch reproduce` at its tiny smoke-test budget: every output file appears and parses,
//! two runs with the same seed give the same tables (wall-time columns aside), a rerun skips
//! finished experiments, and a bad `--only` is bad input.

mod common;

use common::{pongsearch, TempDir};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::Path;

const IDS: [&str; 12] = [
    "fig4.1", "fig4.2", "fig4.3", "fig4.4", "fig4.5", "fig4.6", "fig4.7", "fig4.8", "stress",
    "fig4.9", "fnet", "appA",
];

fn smoke(dir: &Path, extra: &[&str]) -> common::Output {
    let mut args = vec![
        "reproduce",
        "--smoke",
        "--json",
        "--out",
        dir.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = pongsearch(&args, "");
    assert_eq!(out.code, 0, "stderr: {}", out.stderr);
    out
}

/// A CSV as its header and rows of numbers or words; every row as long as the header.
fn parse_csv(path: &Path) -> (Vec<String>, Vec<Vec<String>>) {
    let fail = |e: csv::Error| -> ! { panic!("{path:?}: {e}") };
    let mut reader = csv::Reader::from_path(path).unwrap_or_else(|e| fail(e));
    let header: Vec<String> = reader
        .headers()
        .unwrap_or_else(|e| fail(e))
        .iter()
        .map(String::from)
        .collect();
    // The reader also refuses a row of another length than the header.
    let rows: Vec<Vec<String>> = reader
        .records()
        .map(|r| {
            r.unwrap_or_else(|e| fail(e))
                .iter()
                .map(String::from)
                .collect()
        })
        .collect();
    assert!(!rows.is_empty(), "{path:?} has no rows");
    (header, rows)
}

/// Every CSV under `dir` (relative path → contents without wall-time columns).
fn tables(dir: &Path) -> BTreeMap<String, Vec<Vec<String>>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "csv") {
                let (header, rows) = parse_csv(&p);
                let keep: Vec<usize> = (0..header.len())
                    .filter(|&i| !header[i].contains("wall"))
                    .collect();
                let mut t = vec![keep.iter().map(|&i| header[i].clone()).collect()];
                t.extend(
                    rows.iter()
                        .map(|r| keep.iter().map(|&i| r[i].clone()).collect()),
                );
                out.insert(p.strip_prefix(dir).unwrap().display().to_string(), t);
            }
        }
    }
    out
}

#[test]
fn smoke_run_writes_every_output_deterministically_and_resumes() {
    let a = TempDir::new("reproduce-a");
    let b = TempDir::new("reproduce-b");
    let out = smoke(&a.0, &[]);
    let summary: Value = serde_json::from_str(out.stdout.lines().last().unwrap()).unwrap();
    let listed: Vec<&str> = summary["experiments"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["id"].as_str().unwrap())
        .collect();
    let report = std::fs::read_to_string(a.0.join("report.md")).unwrap();
    for id in IDS {
        assert!(listed.contains(&id), "{id} not run");
        let (_, rows) = parse_csv(&a.0.join(format!("{id}.csv")));
        assert!(rows.iter().flatten().all(|v| !v.is_empty()), "{id}");
        let svg = std::fs::read_to_string(a.0.join(format!("{id}.svg"))).unwrap();
        assert!(svg.contains("<svg"), "{id}.svg");
        let png = std::fs::read(a.0.join(format!("{id}.png"))).unwrap();
        assert_eq!(&png[1..4], b"PNG", "{id}.png");
        let rec: Value =
            serde_json::from_str(&std::fs::read_to_string(a.0.join(format!("{id}.json"))).unwrap())
                .unwrap();
        assert!(!rec["verdict"].as_str().unwrap().is_empty(), "{id}");
        assert!(report.contains(&format!("## {id}\n")), "report lacks {id}");
        assert!(
            report.contains(&format!("({id}.png)")),
            "report lacks {id}.png"
        );
    }
    for gif in ["play-single.gif", "play-double.gif"] {
        let bytes = std::fs::read(a.0.join(gif)).unwrap();
        assert_eq!(&bytes[..6], b"GIF89a", "{gif}");
        assert!(report.contains(&format!("({gif})")), "report lacks {gif}");
    }
    assert!(report.contains("git revision") && report.contains("machine"));
    // Every file the report links to exists beside it.
    for link in report.split("](").skip(1) {
        let target = &link[..link.find(')').unwrap()];
        if !target.starts_with('#') {
            assert!(
                a.0.join(target).exists(),
                "report links to missing {target}"
            );
        }
    }
    // Every verdict names a fixed rule.
    for e in summary["experiments"].as_array().unwrap() {
        let id = e["id"].as_str().unwrap();
        let rec: Value =
            serde_json::from_str(&std::fs::read_to_string(a.0.join(format!("{id}.json"))).unwrap())
                .unwrap();
        let rule = rec["rule"].as_str().unwrap();
        assert!(!rule.is_empty() && rule != "ad hoc", "{id}: rule `{rule}`");
    }

    // beyond.family plays each config's greedy and oracle on the episodes its record gives.
    let rec: Value =
        serde_json::from_str(&std::fs::read_to_string(a.0.join("beyond.family.json")).unwrap())
            .unwrap();
    let episodes = rec["config"]["experiment"]["episodes"].as_u64().unwrap();
    let (header, rows) = parse_csv(&a.0.join("beyond.family.csv"));
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    let (agent, played) = (col("agent"), col("episodes"));
    for name in ["oracle", "greedy"] {
        let mine: Vec<&Vec<String>> = rows.iter().filter(|r| r[agent] == name).collect();
        assert!(!mine.is_empty(), "beyond.family has no {name} rows");
        for r in mine {
            assert_eq!(
                r[played],
                episodes.to_string(),
                "beyond.family {name}: {r:?}"
            );
        }
    }

    // The same seed elsewhere: the same tables, apart from wall-time columns.
    smoke(&b.0, &[]);
    let (ta, tb) = (tables(&a.0), tables(&b.0));
    assert!(ta.len() > IDS.len(), "{:?}", ta.keys());
    assert_eq!(ta.keys().collect::<Vec<_>>(), tb.keys().collect::<Vec<_>>());
    for (name, t) in &ta {
        assert_eq!(
            t, &tb[name],
            "{name} differs between two runs with the same seed"
        );
    }

    // A rerun finds everything up to date.
    let again = smoke(&a.0, &[]);
    let summary: Value = serde_json::from_str(again.stdout.lines().last().unwrap()).unwrap();
    for e in summary["experiments"].as_array().unwrap() {
        assert_eq!(e["skipped"], true, "{e}");
    }
    // A changed config (another seed) reruns what depends on it.
    let only = smoke(&a.0, &["--only", "fig4.3", "--seed", "2"]);
    let summary: Value = serde_json::from_str(only.stdout.lines().last().unwrap()).unwrap();
    let exps = summary["experiments"].as_array().unwrap();
    assert_eq!(exps.len(), 1);
    assert_eq!(exps[0]["skipped"], false);

    // Every verdict follows from the files beside it by the rule its record prints …
    let dir = a.0.to_str().unwrap();
    let ok = pongsearch(&["reproduce", "--verify", "--json", "--out", dir], "");
    assert_eq!(ok.code, 0, "{}{}", ok.stdout, ok.stderr);
    let v: Value = serde_json::from_str(ok.stdout.lines().last().unwrap()).unwrap();
    assert!(v["recomputed"].as_u64().unwrap() >= 11, "{v}");
    assert_eq!(v["differ"], serde_json::json!([]));
    // … and a verdict whose data were changed afterwards is found out: fig. 4.3's episodes
    // at 5 hits each are no longer "about one".
    let csv = a.0.join("fig4.3.csv");
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let mut changed = format!("{}\n", lines.next().unwrap());
    for l in lines {
        let mut f: Vec<&str> = l.split(',').collect();
        f[2] = "5";
        changed += &format!("{}\n", f.join(","));
    }
    std::fs::write(&csv, changed).unwrap();
    let bad = pongsearch(&["reproduce", "--verify", "--out", dir], "");
    assert_eq!(bad.code, 1, "{}{}", bad.stdout, bad.stderr);
    assert!(bad.stdout.contains("fig4.3") && bad.stderr.contains("fig4.3"));
    // A directory that is not there is bad input.
    let none = a.0.join("nowhere");
    let missing = pongsearch(
        &["reproduce", "--verify", "--out", none.to_str().unwrap()],
        "",
    );
    assert_eq!(missing.code, 2, "{}", missing.stderr);
}

#[test]
fn unknown_experiment_is_bad_input() {
    let dir = TempDir::new("reproduce-bad");
    let out = pongsearch(
        &[
            "reproduce",
            "--smoke",
            "--only",
            "fig9.9",
            "--out",
            dir.0.to_str().unwrap(),
        ],
        "",
    );
    assert_eq!(out.code, 2);
    assert!(out.stdout.is_empty());
    assert!(out.stderr.contains("fig9.9") && out.stderr.contains("fig4.1"));
    assert_eq!(out.stderr.trim_end().lines().count(), 1);
}

/// The units of an experiment, each run by the Slurm array script with its task id set by
/// hand, in a random order that respects their needs, then merged by `--from-units`: the same
/// CSVs as the local `reproduce` of that experiment. A unit whose needs are not done, and one
/// another process holds, are refused (exit 2) and write nothing.
#[test]
fn units_run_in_any_order_by_the_slurm_script_give_the_local_run() {
    use rand::{RngExt, SeedableRng};
    let d = TempDir::new("units");
    let (root, merged, local) = (d.0.join("root"), d.0.join("merged"), d.0.join("local"));
    let s = |p: &Path| p.to_str().unwrap().to_string();
    let listed = pongsearch(
        &[
            "reproduce",
            "--smoke",
            "--only",
            "fig4.7",
            "--list-units",
            "--units-dir",
            &s(&root),
        ],
        "",
    );
    assert_eq!(listed.code, 0, "{}", listed.stderr);
    let units_file = d.write("units.jsonl", &listed.stdout);
    let units: Vec<Value> = listed
        .stdout
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let ids: Vec<&str> = units.iter().map(|u| u["unit"].as_str().unwrap()).collect();
    assert_eq!(ids, ["fig4.1", "fig4.7"]);
    let task = |k: usize| {
        let o = std::process::Command::new("bash")
            .arg(common::repo_root().join("examples/slurm/unit.sbatch"))
            .arg(&units_file)
            .env("SLURM_ARRAY_TASK_ID", k.to_string())
            .env("PONGSEARCH", env!("CARGO_BIN_EXE_pongsearch"))
            .env("CI", "true")
            .output()
            .unwrap();
        (
            o.status.code(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    // fig4.7 before fig4.1 is refused.
    let (code, stderr) = task(1);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("needs fig4.1"), "{stderr}");
    assert!(!root.join("fig4.7.json").exists());
    // A unit another process runs is refused.
    let lock_path = root.join("units").join("fig4.1.lock");
    std::fs::create_dir_all(lock_path.parent().unwrap()).unwrap();
    let held = std::fs::File::create(&lock_path).unwrap();
    held.try_lock().unwrap();
    let (code, stderr) = task(0);
    assert_eq!(code, Some(2), "{stderr}");
    assert!(stderr.contains("being written by"), "{stderr}");
    drop(held);
    // Any order in which every unit's needs come first.
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    let mut done: Vec<String> = Vec::new();
    while done.len() < units.len() {
        let ready: Vec<usize> = (0..units.len())
            .filter(|&k| !done.iter().any(|x| x == ids[k]))
            .filter(|&k| {
                units[k]["needs"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .all(|n| done.iter().any(|x| x == n.as_str().unwrap()))
            })
            .collect();
        let k = ready[rng.random_range(0..ready.len())];
        let (code, stderr) = task(k);
        assert_eq!(code, Some(0), "{}: {stderr}", ids[k]);
        done.push(ids[k].to_string());
    }
    let from = pongsearch(
        &[
            "reproduce",
            "--smoke",
            "--only",
            "fig4.7",
            "--from-units",
            &s(&root),
            "--out",
            &s(&merged),
        ],
        "",
    );
    assert_eq!(from.code, 0, "{}", from.stderr);
    smoke(&local, &["--only", "fig4.7"]);
    let (m, l) = (tables(&merged), tables(&local));
    assert!(
        m.contains_key("fig4.7.csv") && m.contains_key("fig4.1.csv"),
        "{:?}",
        m.keys()
    );
    assert_eq!(m.keys().collect::<Vec<_>>(), l.keys().collect::<Vec<_>>());
    for (name, t) in &m {
        assert_eq!(t, &l[name], "{name}: units and the local run differ");
    }
    let report = std::fs::read_to_string(merged.join("report.md")).unwrap();
    for link in report.split("](").skip(1) {
        let target = &link[..link.find(')').unwrap()];
        if !target.starts_with('#') && !target.starts_with("http") {
            assert!(merged.join(target).exists(), "report links {target}");
        }
    }
    let ok = pongsearch(&["reproduce", "--verify", "--out", &s(&merged)], "");
    assert_eq!(ok.code, 0, "{}{}", ok.stdout, ok.stderr);
    // Units not done are named.
    let missing = pongsearch(
        &[
            "reproduce",
            "--smoke",
            "--only",
            "fig4.3",
            "--from-units",
            &s(&root),
            "--out",
            &s(&merged),
        ],
        "",
    );
    assert_eq!(missing.code, 2, "{}", missing.stderr);
    assert!(missing.stderr.contains("fig4.3"), "{}", missing.stderr);
}

/// `examples/slurm/submit.sh` against a stand-in `sbatch` that records its calls: one job array
/// a wave (its size the wave's units, timed waves `--exclusive`), each after the one before it
/// (`afterok` on the id `--parsable` printed, cluster name cut off), then the report's job.
#[test]
fn the_slurm_submission_runs_each_wave_after_the_one_before() {
    let d = TempDir::new("sbatch");
    let (root, out, fake) = (d.0.join("root"), d.0.join("out"), d.0.join("bin"));
    std::fs::create_dir_all(&fake).unwrap();
    let log = d.0.join("sbatch.log");
    let sbatch = fake.join("sbatch");
    std::fs::write(
        &sbatch,
        "#!/usr/bin/env bash\n\
         n=$(( $(cat \"$SBATCH_LOG\" 2>/dev/null | wc -l) + 1 ))\n\
         printf '%s\\t' \"$@\" >>\"$SBATCH_LOG\"; echo >>\"$SBATCH_LOG\"\n\
         echo \"$((100 + n));testcluster\"\n",
    )
    .unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&sbatch, std::fs::Permissions::from_mode(0o755)).unwrap();
    let path = format!("{}:{}", fake.display(), std::env::var("PATH").unwrap());
    let o = std::process::Command::new("bash")
        .arg(common::repo_root().join("examples/slurm/submit.sh"))
        .args([&root, &out])
        .args(["--smoke", "--only", "fig4.1,fig4.7,planners"])
        .env("PATH", path)
        .env("SBATCH_LOG", &log)
        .env("PONGSEARCH", env!("CARGO_BIN_EXE_pongsearch"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let calls: Vec<Vec<String>> = std::fs::read_to_string(&log)
        .unwrap()
        .lines()
        .map(|l| {
            l.split('\t')
                .filter(|a| !a.is_empty())
                .map(String::from)
                .collect()
        })
        .collect();
    let has = |c: &[String], a: &str| c.iter().any(|x| x == a);
    // Waves: 00 untimed (fig4.1, planners:train), 01 timed (planners), 01 untimed (fig4.7).
    assert_eq!(calls.len(), 4, "{calls:?}");
    let wave = |c: &[String]| {
        let file = Path::new(c.last().unwrap());
        let units = std::fs::read_to_string(file).unwrap();
        let ids: Vec<String> = units
            .lines()
            .map(|l| {
                serde_json::from_str::<Value>(l).unwrap()["unit"]
                    .as_str()
                    .unwrap()
                    .into()
            })
            .collect();
        (file.file_name().unwrap().to_str().unwrap().to_string(), ids)
    };
    assert_eq!(
        wave(&calls[0]),
        (
            "00-untimed.jsonl".into(),
            vec!["fig4.1".into(), "planners:train".into()]
        )
    );
    assert_eq!(
        wave(&calls[1]),
        ("01-timed.jsonl".into(), vec!["planners".into()])
    );
    assert_eq!(
        wave(&calls[2]),
        ("01-untimed.jsonl".into(), vec!["fig4.7".into()])
    );
    assert!(
        has(&calls[0], "--array=0-1%16") && !calls[0].iter().any(|a| a.starts_with("--dependency"))
    );
    assert!(has(&calls[1], "--array=0-0%16") && has(&calls[1], "--dependency=afterok:101"));
    assert!(has(&calls[1], "--exclusive") && !has(&calls[2], "--exclusive"));
    assert!(has(&calls[2], "--dependency=afterok:102"));
    let report = &calls[3];
    assert!(has(report, "--dependency=afterok:103"), "{report:?}");
    assert!(
        report.iter().any(|a| a.ends_with("report.sbatch")),
        "{report:?}"
    );
    assert!(
        has(report, "--smoke") && has(report, "fig4.1,fig4.7,planners"),
        "{report:?}"
    );
    for c in &calls[..3] {
        assert!(c.iter().any(|a| a.ends_with("unit.sbatch")), "{c:?}");
    }
}
