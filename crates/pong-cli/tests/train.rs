//! Smoke tests of `train` and `tabular`, with tiny budgets: every output file appears and
//! parses, the same seed gives the same metrics at 1 and 2 threads, and a checkpoint that does
//! not fit is a clear error.

mod common;

use common::{last_json, pongsearch_json, run, without_wall, TempDir};
use serde_json::Value;
use std::path::Path;
use std::process::Command;

const TINY: &str =
    "batch = 32\nreplay = 2000\neval_every = 2\neval_episodes = 2\neval_hit_cap = 5\n";

fn train(dir: &TempDir, out: &str, threads: &str, extra: &[&str]) -> (Value, String) {
    let cfg = dir.write("tiny.toml", TINY);
    let out_dir = dir.path(out);
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_pongsearch"));
    cmd.args([
        "train",
        "dvn",
        "--env",
        "small",
        "--episodes",
        "6",
        "--seed",
        "3",
        "--config",
        &cfg,
        "--out",
        &out_dir,
        "--json",
    ])
    .args(extra)
    .env("RAYON_NUM_THREADS", threads);
    let o = run(&mut cmd, "");
    assert_eq!(o.code, 0, "{}", o.stderr);
    (last_json(&o.stdout), out_dir)
}

/// `train dvn|dqn --env FILE` starts from the thesis table of the preset FILE's game equals,
/// however it is named, and `config.toml` says which and why.
#[test]
fn the_table_follows_the_game_not_the_argument() {
    let dir = TempDir::new("table");
    let tiny = dir.write("tiny.toml", TINY);
    let large = dir.write("large.toml", "preset = \"large\"\n");
    let wider = dir.write("wider.toml", "preset = \"large\"\nwidth = 1200\n");
    let thesis_large = (1e-4, 8, 0.8, "large preset (thesis table 3.3)");
    let default = (1e-3, 100, 1.0, "default (the values of thesis table 3.2)");
    for (i, (kind, env, want)) in [
        ("dvn", &large, thesis_large),
        ("dqn", &large, thesis_large),
        ("dvn", &wider, default),
    ]
    .into_iter()
    .enumerate()
    {
        let out = dir.path(&format!("{kind}-{i}"));
        let args = ["train", kind, "--env", env, "--episodes", "1"];
        pongsearch_json(&[&args[..], &["--config", &tiny, "--out", &out]].concat());
        let text = std::fs::read_to_string(format!("{out}/config.toml")).unwrap();
        let c: toml::Table = toml::from_str(&text).unwrap();
        let h = c["hyperparameters"].as_table().unwrap();
        let (lr, sync, eps, from) = want;
        assert!(
            (h["lr"].as_float().unwrap() - lr).abs() < 1e-9,
            "{kind} {env}: {text}"
        );
        assert_eq!(h["target_sync"].as_integer(), Some(sync), "{text}");
        assert!(
            (h["eps_start"].as_float().unwrap() - eps).abs() < 1e-9,
            "{text}"
        );
        let note = c["hyperparameters_from"].as_str().unwrap();
        assert!(note.starts_with(from), "{kind} {env}: {note}");
    }
}

#[test]
fn train_dvn_writes_everything_and_is_thread_independent() {
    let dir = TempDir::new("train");
    let (j, out1) = train(&dir, "one", "1", &[]);
    for key in ["episodes", "wall_s", "mean_hits_last50", "model"] {
        assert!(!j[key].is_null(), "{key} missing from {j}");
    }
    assert_eq!(j["episodes"], 6);
    for f in [
        "model.safetensors",
        "last.safetensors",
        "metrics.csv",
        "evals.csv",
        "curve.svg",
        "curve.png",
        "config.toml",
    ] {
        let p = format!("{out1}/{f}");
        assert!(
            std::fs::metadata(&p).map(|m| m.len() > 0).unwrap_or(false),
            "{p} missing"
        );
    }
    let metrics = without_wall(&Path::new(&out1).join("metrics.csv"));
    assert_eq!(metrics[0], "episode,hits,steps,epsilon,mean_loss");
    assert_eq!(metrics.len(), 7);
    let c =
        pong_agents::Checkpoint::load(std::path::Path::new(&format!("{out1}/model.safetensors")))
            .unwrap();
    assert_eq!(c.kind, pong_agents::CheckpointKind::Dvn);
    assert_eq!(c.extra["which"], "best");

    let (_, out2) = train(&dir, "two", "2", &[]);
    assert_eq!(metrics, without_wall(&Path::new(&out2).join("metrics.csv")));

    // The model-based target and DQN run too.
    train(&dir, "mb", "2", &["--model-based"]);
    let cfg = dir.path("tiny.toml");
    let dqn = dir.path("dqn");
    pongsearch_json(&[
        "train",
        "dqn",
        "--episodes",
        "4",
        "--config",
        &cfg,
        "--out",
        &dqn,
    ]);
    let model = dir.path("dqn/model.safetensors");
    pongsearch_json(&[
        "eval",
        "--agent",
        "dqn",
        "--model",
        &model,
        "--episodes",
        "3",
    ]);

    // A DVN checkpoint on a double-pong env, or as a dqn: one clear line, exit 2.
    let dvn = format!("{out1}/model.safetensors");
    for (args, needle) in [
        (
            vec![
                "eval", "--agent", "greedy", "--env", "double", "--model", &dvn,
            ],
            "does not fit the env",
        ),
        (vec!["eval", "--agent", "dqn", "--model", &dvn], "dqn"),
        (
            vec!["eval", "--agent", "greedy", "--model", &cfg],
            "not a valid pongsearch checkpoint",
        ),
        (vec!["eval", "--agent", "greedy"], "--model"),
    ] {
        let o = common::pongsearch(&args, "");
        assert_eq!(o.code, 2, "{args:?}: {}", o.stderr);
        assert!(o.stdout.is_empty());
        assert_eq!(o.stderr.trim_end().lines().count(), 1, "{}", o.stderr);
        assert!(o.stderr.contains(needle), "{args:?}: {}", o.stderr);
    }
}

#[test]
fn train_bad_hyperparameters() {
    let dir = TempDir::new("train-bad");
    let cfg = dir.write("bad.toml", "learning_rate = 3\n");
    let o = common::pongsearch(
        &["train", "dvn", "--config", &cfg, "--out", &dir.path("x")],
        "",
    );
    assert_eq!(o.code, 2, "{}", o.stderr);
    assert!(o.stderr.contains("learning_rate"), "{}", o.stderr);
    std::fs::write(&cfg, "gamma = 3.0\n").unwrap();
    let o = common::pongsearch(
        &["train", "dvn", "--config", &cfg, "--out", &dir.path("x")],
        "",
    );
    assert_eq!(o.code, 2);
    assert!(o.stderr.contains("gamma"), "{}", o.stderr);
    // Refused before any training: nothing is written.
    let o = common::pongsearch(
        &[
            "train",
            "fnet",
            "--min-precision",
            "2",
            "--out",
            &dir.path("f"),
        ],
        "",
    );
    assert_eq!(o.code, 2);
    assert!(o.stderr.contains("--min-precision"), "{}", o.stderr);
    assert!(!std::path::Path::new(&dir.path("f")).exists());
}

#[test]
fn tabular_json_is_tables_2_3_and_2_5() {
    let j = pongsearch_json(&["tabular"]);
    let q: Vec<[f64; 2]> = serde_json::from_value(j["q"].clone()).unwrap();
    assert_eq!(q[4], [9.0, 10.0]);
    assert_eq!(q[6], [-11.0, -10.0]);
    let v: Vec<f64> = serde_json::from_value(j["v"].clone()).unwrap();
    assert_eq!(
        v,
        vec![10.0, 10.0, 10.0, 10.0, 10.0, 0.0, -10.0, -10.0, 0.0]
    );
}

#[test]
fn train_fnet_reports_against_exact_labels() {
    let dir = TempDir::new("fnet");
    let cfg = dir.path("tiny.toml");
    // The fail-state trainer has no greedy evaluations: its config refuses their fields.
    std::fs::write(&cfg, TINY).unwrap();
    let o = common::pongsearch(&["train", "fnet", "--episodes", "5", "--config", &cfg], "");
    assert_eq!(o.code, 2, "{}", o.stderr);
    assert!(o.stderr.contains("unknown field `eval_"), "{}", o.stderr);
    std::fs::write(&cfg, "batch = 32\nreplay = 2000\n").unwrap();
    let out = dir.path("f");
    let j = pongsearch_json(&[
        "train",
        "fnet",
        "--episodes",
        "5",
        "--config",
        &cfg,
        "--out",
        &out,
    ]);
    for key in ["auc", "precision", "recall", "threshold", "states"] {
        assert!(j[key].is_number(), "{key} missing from {j}");
    }
    let auc = j["auc"].as_f64().unwrap();
    assert!((0.0..=1.0).contains(&auc));
    for f in [
        "model.safetensors",
        "metrics.csv",
        "roc.csv",
        "roc.svg",
        "roc.png",
    ] {
        assert!(std::path::Path::new(&format!("{out}/{f}")).exists(), "{f}");
    }
    let c =
        pong_agents::Checkpoint::load(std::path::Path::new(&format!("{out}/model.safetensors")))
            .unwrap();
    assert_eq!(c.kind, pong_agents::CheckpointKind::Fnet);
    assert!(c.extra["threshold"].parse::<f32>().is_ok());
    // Two rackets: labels by exhaustive search, on 2 000 / 4 000 held-out states.
    let g = dir.path("g");
    let j = pongsearch_json(&[
        "train",
        "fnet",
        "--env",
        "double",
        "--episodes",
        "1",
        "--out",
        &g,
    ]);
    assert_eq!(j["states"].as_u64(), Some(4000), "{j}");
    assert!((0.0..=1.0).contains(&j["auc"].as_f64().unwrap()));
}
