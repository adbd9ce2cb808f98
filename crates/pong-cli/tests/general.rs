//! `train dvn --recipe general` with tiny budgets: the run writes a checkpoint that records its
//! recipe, features and discount; `eval` plays it on any game its slots can read and refuses
//! the others with exit 2; misused flags are one-line errors.

mod common;

use common::{last_json, metadata, pongsearch, pongsearch_json, TempDir};
use serde_json::Value;

const TINY: &str = "envs = 4\nbatch = 32\nwarmup = 200\neval_every = 1000\neval_episodes = 2\n";

/// Trains a tiny general-recipe run with `flags` into `dir/name`; returns its JSON summary and
/// its directory.
fn train_general(dir: &TempDir, name: &str, flags: &[&str]) -> (Value, String) {
    let cfg = dir.write("tiny.toml", TINY);
    let out = dir.path(name);
    let train = [
        "train", "dvn", "--recipe", "general", "--config", &cfg, "--out", &out,
    ];
    (pongsearch_json(&[&train[..], flags].concat()), out)
}

/// `eval` of `model` acting by `agent` on `env`, two episodes.
fn eval(model: &str, agent: &str, env: &str) -> common::Output {
    let args = ["--model", model, "--agent", agent, "--env", env];
    pongsearch(
        &[&["eval"], &args[..], &["--episodes", "2", "--json"]].concat(),
        "",
    )
}

#[test]
fn a_general_net_plays_every_game_its_slots_read() {
    let dir = TempDir::new("general");
    let flags = ["--env", "double", "--frames", "3000", "--seed", "2"];
    let (j, out) = train_general(&dir, "run", &flags);
    assert_eq!(j["frames"], 3000);
    let model = format!("{out}/model.safetensors");
    let meta = metadata(&model);
    assert_eq!(meta["recipe"], "general");
    assert_eq!(meta["features"], "general-b1r2");
    assert_eq!(meta["gamma_unit"], "0.5");
    for f in [
        "last.safetensors",
        "metrics.csv",
        "evals.csv",
        "config.toml",
        "curve.svg",
    ] {
        assert!(std::path::Path::new(&format!("{out}/{f}")).exists(), "{f}");
    }
    let evals = std::fs::read_to_string(format!("{out}/evals.csv")).unwrap();
    assert!(evals.starts_with("episode,frames,mean_hits\n"), "{evals}");
    // The net reads games of other sizes with at most one ball and two rackets.
    for env in ["double", "small", "large"] {
        for agent in [
            "greedy",
            "rollout-dvn:horizon=5,budget=2000frames",
            "mcts-dvn:budget=8iters",
        ] {
            let o = eval(&model, agent, env);
            assert_eq!(o.code, 0, "{agent} on {env}: {}", o.stderr);
            let r = last_json(&o.stdout);
            assert!(r["at_cap"].as_f64().unwrap() <= 1.0);
        }
    }
    // Two balls do not fit in one ball slot.
    let o = eval(&model, "greedy", "double-2ball");
    assert_eq!(o.code, 2, "{}", o.stderr);
    assert_eq!(o.stderr.trim().lines().count(), 1, "{}", o.stderr);
    assert!(o.stderr.contains("ball"), "{}", o.stderr);
}

#[test]
fn a_family_net_has_slots_for_the_whole_family() {
    let dir = TempDir::new("general-family");
    let flags = ["--env-family", "default", "--frames", "2000", "--seed", "1"];
    let (_, out) = train_general(&dir, "fam", &flags);
    let model = format!("{out}/model.safetensors");
    // A family's defaults read the plan inputs; its config records the family's settings.
    assert_eq!(metadata(&model)["features"], "plan-b3r2");
    let saved = std::fs::read_to_string(format!("{out}/config.toml")).unwrap();
    assert!(saved.contains("target_eps = 0.1"), "{saved}");
    assert!(saved.contains("racket_resample = 0.5"), "{saved}");
    let o = eval(&model, "greedy", "double-2ball");
    assert_eq!(o.code, 0, "{}", o.stderr);
    // A family file with an empty range is refused before any work.
    let fam = dir.write("bad-family.toml", "width = [900, 300]\n");
    let o = pongsearch(
        &[
            "train",
            "dvn",
            "--recipe",
            "general",
            "--env-family",
            &fam,
            "--out",
            &dir.path("never"),
        ],
        "",
    );
    assert_eq!(o.code, 2, "{}", o.stderr);
    assert!(o.stderr.contains("width"), "{}", o.stderr);
    assert!(!std::path::Path::new(&dir.path("never")).exists());
}

#[test]
fn misused_recipe_flags_are_one_line_errors() {
    let dir = TempDir::new("general-flags");
    let out = dir.path("x");
    let cases: &[(&[&str], &str)] = &[
        (&["train", "dvn", "--frames", "1000"], "--frames"),
        (&["train", "dvn", "--env-family", "default"], "--env-family"),
        (
            &["train", "dvn", "--recipe", "general", "--episodes", "5"],
            "--episodes",
        ),
        (
            &[
                "train",
                "dvn",
                "--recipe",
                "general",
                "--search",
                "rollout-dvn",
            ],
            "--search",
        ),
        (
            &[
                "train",
                "dvn",
                "--recipe",
                "general",
                "--env",
                "small",
                "--env-family",
                "default",
            ],
            "--env",
        ),
        (&["train", "dqn", "--recipe", "general"], "--recipe"),
        (&["train", "dvn", "--recipe", "magic"], "magic"),
        (
            &["train", "dvn", "--recipe", "general", "--frames", "0"],
            "frames",
        ),
    ];
    for (args, word) in cases {
        let mut all: Vec<&str> = args.to_vec();
        all.extend(["--out", &out]);
        let o = pongsearch(&all, "");
        assert_eq!(o.code, 2, "{args:?}: {}", o.stderr);
        assert!(o.stderr.contains(word), "{args:?}: {}", o.stderr);
        assert!(!o.stderr.contains("panicked"), "{args:?}: {}", o.stderr);
        assert!(!std::path::Path::new(&out).exists(), "{args:?} wrote {out}");
    }
}
