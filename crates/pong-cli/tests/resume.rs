//! A training run killed with SIGKILL at random moments, several times, and resumed, ends
//! bitwise equal to the run that was never stopped: weights (best and last), Adam state, replay
//! contents, generators, `metrics.csv` (wall column aside) and `evals.csv`. SIGTERM and SIGINT
//! write a checkpoint and exit with a message saying how to resume.

mod common;

use common::{without_wall, TempDir};
use pong_agents::learn::TrainState;
use rand::{RngExt, SeedableRng};
use std::io::{BufRead, BufReader};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::Duration;

const TINY_DVN: &str =
    "batch = 32\nreplay = 2000\neval_every = 2\neval_episodes = 2\neval_hit_cap = 5\n";
const TINY_FNET: &str = "batch = 32\nreplay = 2000\n";
const TINY_GENERAL: &str =
    "envs = 4\nbatch = 32\nwarmup = 200\neval_every = 1500\neval_episodes = 2\n";

/// The arguments of a tiny run of `kind` into `out`.
fn args(kind: &str, cfg: &str, out: &str, extra: &[&str]) -> Vec<String> {
    let mut a: Vec<String> = ["train", kind].iter().map(|s| s.to_string()).collect();
    // The general recipe's budget is --frames (in `extra`), not episodes.
    if !extra.contains(&"--recipe") {
        a.extend(["--episodes".to_string(), "14".to_string()]);
    }
    a.extend(
        [
            "--seed",
            "5",
            "--config",
            cfg,
            "--out",
            out,
            "--checkpoint-every",
            "2",
            "--progress",
            "jsonl",
        ]
        .iter()
        .map(|s| s.to_string()),
    );
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

fn pongsearch() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_pongsearch"));
    c.env("CI", "true").stderr(Stdio::piped());
    c
}

/// Runs to the end; panics unless it succeeds.
fn run_to_end(a: &[String]) {
    let out = pongsearch().args(a).stdout(Stdio::null()).output().unwrap();
    assert!(
        out.status.success(),
        "{a:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// Starts the run and kills it (SIGKILL) a random while after its `after`-th progress line;
/// returns how many progress lines it printed.
fn run_and_kill(a: &[String], after: usize, wait_us: u64) -> usize {
    let mut child = pongsearch().args(a).stdout(Stdio::piped()).spawn().unwrap();
    let stdout = child.stdout.take().unwrap();
    let mut lines = BufReader::new(stdout).lines();
    let mut seen = 0;
    while seen < after {
        match lines.next() {
            Some(Ok(_)) => seen += 1,
            _ => break,
        }
    }
    std::thread::sleep(Duration::from_micros(wait_us));
    let _ = child.kill();
    let _ = child.wait();
    seen
}

/// A training state without its wall-clock entries.
fn timeless(path: &Path) -> TrainState {
    let mut st = TrainState::from_bytes(&std::fs::read(path).unwrap()).unwrap();
    st.meta.remove("log.wall_s");
    if let Some(serde_json::Value::Array(rows)) = st.meta.get_mut("log.metrics") {
        for r in rows {
            r["wall_s"] = 0.0.into();
        }
    }
    st
}

/// Every output of the two runs agrees (wall time aside).
fn assert_same_runs(a: &Path, b: &Path, files: &[&str]) {
    assert_eq!(
        timeless(&a.join("train-state.safetensors")),
        timeless(&b.join("train-state.safetensors"))
    );
    assert_eq!(
        without_wall(&a.join("metrics.csv")),
        without_wall(&b.join("metrics.csv"))
    );
    for f in files {
        assert_eq!(
            std::fs::read(a.join(f)).unwrap(),
            std::fs::read(b.join(f)).unwrap(),
            "{f} differs"
        );
    }
}

/// Trains straight; then the same run killed three times at random moments and resumed (twice
/// by rerunning the command, once with `--resume`); both end alike.
fn killed_runs_resume_bitwise(kind: &str, cfg_text: &str, extra: &[&str], files: &[&str]) {
    let dir = TempDir::new(&format!("resume-{kind}-{}", extra.len()));
    let cfg = dir.write("hp.toml", cfg_text);
    let (straight, killed) = (dir.path("straight"), dir.path("killed"));
    run_to_end(&args(kind, &cfg, &straight, extra));
    let mut rng = rand_pcg::Pcg64Mcg::seed_from_u64(kind.len() as u64 + extra.len() as u64);
    let a = args(kind, &cfg, &killed, extra);
    let mut printed = 0;
    for _ in 0..3 {
        let after = rng.random_range(1..4usize);
        printed += run_and_kill(&a, after, rng.random_range(0..20_000u64));
    }
    assert!(printed >= 3, "the killed runs made no progress");
    let mut resume = vec![
        "train",
        kind,
        "--resume",
        "--out",
        &killed,
        "--progress",
        "none",
    ];
    if let Some(i) = extra.iter().position(|x| *x == "--model") {
        resume.extend(["--model", extra[i + 1]]);
    }
    let resume: Vec<String> = resume.iter().map(|s| s.to_string()).collect();
    run_to_end(&resume);
    assert_same_runs(Path::new(&straight), Path::new(&killed), files);
}

const VALUE_FILES: [&str; 3] = ["model.safetensors", "last.safetensors", "evals.csv"];

#[test]
fn dvn_resumes_bitwise_after_sigkill() {
    killed_runs_resume_bitwise("dvn", TINY_DVN, &[], &VALUE_FILES);
}

#[test]
fn dvn_acting_by_search_resumes_bitwise_after_sigkill() {
    killed_runs_resume_bitwise(
        "dvn",
        TINY_DVN,
        &["--search", "rollout-dvn:horizon=4,budget=40frames"],
        &VALUE_FILES,
    );
}

#[test]
fn general_recipe_resumes_bitwise_after_sigkill() {
    killed_runs_resume_bitwise(
        "dvn",
        TINY_GENERAL,
        &["--recipe", "general", "--frames", "6000"],
        &VALUE_FILES,
    );
}

#[test]
fn dqn_resumes_bitwise_after_sigkill() {
    killed_runs_resume_bitwise("dqn", TINY_DVN, &[], &VALUE_FILES);
}

#[test]
fn fnet_resumes_bitwise_after_sigkill() {
    killed_runs_resume_bitwise(
        "fnet",
        TINY_FNET,
        &["--hindsight"],
        &["model.safetensors", "roc.csv"],
    );
}

/// SIGTERM and SIGINT: the current episode ends, a checkpoint is written, the exit code is the
/// shell's 128 + signal and stderr says how to resume; resuming then finishes the run.
#[test]
fn signals_checkpoint_and_say_how_to_resume() {
    let dir = TempDir::new("resume-signals");
    let cfg = dir.write("hp.toml", TINY_DVN);
    for (signal, code) in [("TERM", 143), ("INT", 130)] {
        let out = dir.path(signal);
        let mut child = pongsearch()
            .args(args("dvn", &cfg, &out, &[]))
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        let mut lines = BufReader::new(child.stdout.take().unwrap()).lines();
        lines.next();
        Command::new("kill")
            .args([&format!("-{signal}"), &child.id().to_string()])
            .status()
            .unwrap();
        let rest: Vec<String> = lines.map_while(Result::ok).collect();
        let status = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&status.stderr).to_string();
        if status.status.success() {
            // The run finished before the signal arrived: nothing to check.
            continue;
        }
        assert_eq!(status.status.code(), Some(code), "{stderr}");
        assert!(
            stderr.contains("resume with: pongsearch train dvn --resume --out"),
            "{stderr}"
        );
        assert_eq!(stderr.trim_end().lines().count(), 1, "{stderr}");
        let last: serde_json::Value = serde_json::from_str(rest.last().unwrap()).unwrap();
        assert!(last["checkpoint"].is_string(), "{last}");
        run_to_end(&[
            "train".into(),
            "dvn".into(),
            "--resume".into(),
            "--out".into(),
            out.clone(),
        ]);
        let st = timeless(&Path::new(&out).join("train-state.safetensors"));
        assert_eq!(st.get::<u64>("episode").unwrap(), 14);
    }
}

/// A checkpoint of other settings is never overwritten: the run is refused and the file kept.
#[test]
fn other_settings_are_refused_and_nothing_is_lost() {
    let dir = TempDir::new("resume-other");
    let cfg = dir.write("hp.toml", TINY_DVN);
    let out = dir.path("run");
    run_to_end(&args("dvn", &cfg, &out, &[]));
    let before = std::fs::read(Path::new(&out).join("train-state.safetensors")).unwrap();
    let mut other = args("dvn", &cfg, &out, &[]);
    other[5] = "6".into(); // --seed 6
    let o = pongsearch().args(&other).output().unwrap();
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("config.seed 5 there, 6 here"), "{stderr}");
    let after = std::fs::read(Path::new(&out).join("train-state.safetensors")).unwrap();
    assert_eq!(before, after);
    // A damaged checkpoint is named and kept too.
    let path = Path::new(&out).join("train-state.safetensors");
    std::fs::write(&path, &before[..before.len() / 2]).unwrap();
    let o = pongsearch()
        .args(args("dvn", &cfg, &out, &[]))
        .output()
        .unwrap();
    assert_eq!(o.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("train-state.safetensors"), "{stderr}");
    assert_eq!(std::fs::read(&path).unwrap().len(), before.len() / 2);
}

/// Two processes given one run directory never both write it: while a run holds it, a second
/// is refused (exit 2, naming the holder) and leaves the files as they were; once the first is
/// killed, the lock is gone with it and the run resumes. A finished run leaves its summary in
/// `result.json`, the object `--json` prints.
#[test]
fn one_run_directory_has_one_writer() {
    let dir = TempDir::new("resume-lock");
    let cfg = dir.write("hp.toml", TINY_DVN);
    let out = dir.path("run");
    let mut long = args("dvn", &cfg, &out, &[]);
    long[3] = "100000".into(); // --episodes
    let mut first = pongsearch()
        .args(&long)
        .stdout(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(first.stdout.take().unwrap()).lines();
    // Wait for its first checkpoint.
    for line in lines.by_ref() {
        if line.unwrap().contains("\"checkpoint\"") {
            break;
        }
    }
    let state = Path::new(&out).join("train-state.safetensors");
    let second = pongsearch().args(&long).output().unwrap();
    assert_eq!(second.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&second.stderr);
    assert!(
        stderr.contains("being written by process") && stderr.contains(&first.id().to_string()),
        "{stderr}"
    );
    assert_eq!(stderr.trim().lines().count(), 1, "{stderr}");
    let _ = first.kill();
    let _ = first.wait();
    let before = std::fs::read(&state).unwrap();
    // The killed run's lock went with it: a run of other settings in its directory is now
    // refused for its settings, not for the lock, and the checkpoint is kept.
    let mut short = long.clone();
    short[3] = "14".into();
    let o = pongsearch().args(&short).output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        !stderr.contains("being written") && stderr.contains("episodes 100000 there, 14 here"),
        "{stderr}"
    );
    assert_eq!(std::fs::read(&state).unwrap(), before);
    std::fs::remove_dir_all(&out).unwrap();
    let mut json = short.clone();
    json.push("--json".into());
    let o = pongsearch().args(&json).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let printed = String::from_utf8_lossy(&o.stdout)
        .lines()
        .last()
        .unwrap()
        .to_string();
    let written = std::fs::read_to_string(Path::new(&out).join("result.json")).unwrap();
    assert_eq!(written.trim(), printed);
    let v: serde_json::Value = serde_json::from_str(&printed).unwrap();
    assert_eq!(v["episodes"], 14);
}
