//! `train dvn --obs pixels` with a tiny budget: the run writes CNN files that say what they
//! see; `eval` plays one greedily and as the leaf of every search, charging its evaluations;
//! `--obs` that does not fit the model, the game or the command is a one-line error.

mod common;

use common::{last_json, metadata, pongsearch, pongsearch_json, TempDir};

const TINY: &str = "frames = 600\nenvs = 3\nbatch = 5\nreplay = 400\nwarmup = 100\n\
                    eval_every = 300\neval_episodes = 2\neval_hit_cap = 2\n";
const OBS: &str = "pixels:scale=8,stack=2";

fn one_line_error(o: &common::Output, says: &str) {
    assert_eq!(o.code, 2, "{}", o.stderr);
    assert_eq!(o.stderr.trim().lines().count(), 1, "{}", o.stderr);
    assert!(o.stderr.contains(says), "{}", o.stderr);
}

#[test]
fn a_pixel_net_trains_and_plays_greedily_and_as_every_searchs_leaf() {
    let dir = TempDir::new("pixels");
    let cfg = dir.write("tiny.toml", TINY);
    let out = dir.path("run");
    let j = pongsearch_json(&[
        "train", "dvn", "--obs", OBS, "--config", &cfg, "--out", &out, "--seed", "3",
    ]);
    assert_eq!(j["frames"], 600);
    let model = format!("{out}/model.safetensors");
    let meta = metadata(&model);
    assert_eq!(meta["format"], "pongsearch-cnn/1");
    assert_eq!(meta["pixels"], OBS);
    assert_eq!(meta["recipe"], "general-pixels");
    assert_eq!(meta["gamma_unit"], "0.5");
    for f in [
        "last.safetensors",
        "metrics.csv",
        "evals.csv",
        "config.toml",
        "curve.png",
    ] {
        assert!(std::path::Path::new(&format!("{out}/{f}")).exists(), "{f}");
    }
    // `--resume` alone finds the run's pixels in its checkpoint.
    let again = pongsearch_json(&["train", "dvn", "--resume", "--out", &out]);
    assert_eq!(again["frames"], 600);
    let other = pongsearch(
        &[
            "train",
            "dvn",
            "--obs",
            "pixels:scale=8,stack=3",
            "--config",
            &cfg,
            "--out",
            &out,
        ],
        "",
    );
    one_line_error(&other, "other settings");
    let toml = std::fs::read_to_string(format!("{out}/config.toml")).unwrap();
    assert!(toml.contains(&format!("pixels = \"{OBS}\"")), "{toml}");
    for agent in [
        "greedy",
        "rollout-dvn:horizon=5,budget=20000frames",
        "mcts-dvn:budget=20000frames",
        "gumbel-dvn:budget=20000frames",
    ] {
        let o = pongsearch(
            &[
                "eval",
                "--model",
                &model,
                "--obs",
                OBS,
                "--agent",
                agent,
                "--episodes",
                "2",
                "--hit-cap",
                "2",
                "--json",
            ],
            "",
        );
        assert_eq!(o.code, 0, "{agent}: {}", o.stderr);
        let r = last_json(&o.stdout);
        // Every evaluation is charged the net's cost: 4 + ⌈122 944 MACs / 200⌉ = 619 frames.
        let (evals, frames, work) = (
            r["net_evals"]["mean"].as_f64().unwrap(),
            r["frames_used"]["mean"].as_f64().unwrap(),
            r["work"]["mean"].as_f64().unwrap(),
        );
        assert!(evals >= 1.0, "{agent}: {r}");
        // (MCTS also charges a frame for a descent that ends in a terminal leaf.)
        let charged = frames + 619.0 * evals;
        assert!(work >= charged - 1e-6 * work, "{agent}: {r}");
        if !agent.starts_with("mcts") {
            assert!((work - charged).abs() < 1e-6 * work, "{agent}: {r}");
        }
        if agent != "greedy" {
            assert!(
                r["work"]["max"].as_f64().unwrap() <= 20000.0,
                "{agent}: {r}"
            );
        }
    }
}

#[test]
fn obs_that_does_not_fit_is_a_one_line_error() {
    let dir = TempDir::new("pixels-bad");
    let cfg = dir.write("tiny.toml", TINY);
    let out = dir.path("run");
    pongsearch_json(&[
        "train", "dvn", "--obs", OBS, "--config", &cfg, "--out", &out,
    ]);
    let model = format!("{out}/model.safetensors");
    let eval = |extra: &[&str]| {
        pongsearch(
            &[&["eval", "--agent", "greedy", "--episodes", "1"], extra].concat(),
            "",
        )
    };
    one_line_error(
        &eval(&["--model", &model, "--obs", "pixels:scale=4"]),
        "trained on",
    );
    one_line_error(
        &eval(&["--model", &model, "--obs", "vector"]),
        "value net on",
    );
    one_line_error(&eval(&["--obs", OBS]), "give --model");
    one_line_error(
        &eval(&["--model", &model, "--env", "large"]),
        "does not fit",
    );
    one_line_error(
        &eval(&["--model", &model, "--obs", "rgb"]),
        "expected vector or pixels",
    );
    let dqn = pongsearch(
        &[
            "eval",
            "--agent",
            "dqn",
            "--model",
            &model,
            "--episodes",
            "1",
        ],
        "",
    );
    one_line_error(&dqn, "pixel value net");
    let train = |extra: &[&str]| {
        let out = dir.path("other");
        pongsearch(&[&["train"], extra, &["--out", &out]].concat(), "")
    };
    one_line_error(&train(&["dqn", "--obs", OBS]), "only train dvn");
    one_line_error(
        &train(&["dvn", "--obs", "pixels:scale=16"]),
        "pixels:scale=16",
    );
    one_line_error(
        &train(&["dvn", "--obs", OBS, "--recipe", "thesis"]),
        "general recipe",
    );
}
