//! Smoke tests of every subcommand, and the bad-input contract: exit code 2, one line on
//! stderr, nothing on stdout, never a panic.

mod common;

use common::{last_json, pongsearch, pongsearch_json, TempDir};

fn assert_bad_input(args: &[&str], stdin: &str, needle: &str) {
    let out = pongsearch(args, stdin);
    assert_eq!(out.code, 2, "{args:?}: stderr {}", out.stderr);
    assert!(out.stdout.is_empty(), "{args:?}: stdout {}", out.stdout);
    assert_eq!(
        out.stderr.trim_end().lines().count(),
        1,
        "{args:?}: {}",
        out.stderr
    );
    assert!(
        out.stderr.contains(needle),
        "{args:?}: `{}` lacks `{needle}`",
        out.stderr
    );
    assert!(!out.stderr.contains("panicked"), "{}", out.stderr);
}

#[test]
fn eval_json_summary() {
    let oracle = ["eval", "--agent", "oracle", "--env", "small"];
    let j = pongsearch_json(&[&oracle[..], &["--episodes", "20", "--seed", "3"]].concat());
    assert_eq!(j["mean_hits"], 15.0);
    assert_eq!(j["std_hits"], 0.0);
    assert_eq!(j["episodes"], 20);
    for key in ["mean_steps", "decisions_per_s", "sim_frames_per_decision"] {
        assert!(j[key].is_number(), "{key}");
    }
    // The oracle makes every hit: every episode ends at the cap.
    assert_eq!(j["at_cap"], 1.0);
}

/// Per decision, `eval --json` says what a planner spent: never more than its frame budget.
#[test]
fn eval_reports_the_work_of_a_decision_within_its_budget() {
    let args = |agent| {
        [
            "eval",
            "--agent",
            agent,
            "--episodes",
            "3",
            "--hit-cap",
            "3",
            "--json",
        ]
    };
    let out = pongsearch(&args("rollout:horizon=20,budget=50frames"), "");
    assert_eq!(out.code, 0, "{}", out.stderr);
    let j = last_json(&out.stdout);
    let (mean, max) = (&j["frames_used"]["mean"], &j["frames_used"]["max"]);
    assert!(max.as_u64().unwrap() <= 50, "{j}");
    assert!(mean.as_f64().unwrap() > 40.0, "{j}");
    assert_eq!(j["net_evals"]["max"], 0);
    assert_eq!(j["work"]["max"], j["frames_used"]["max"]);
    // Every episode of every agent, on request, its agent quoted (the string has commas).
    let dir = TempDir::new("episodes-csv");
    let path = dir.path("e.csv");
    let mut with_csv = args("rollout:horizon=5,budget=50frames").to_vec();
    with_csv.extend(["--agent", "random", "--episodes-csv", &path]);
    let out = pongsearch(&with_csv, "");
    assert_eq!(out.code, 0, "{}", out.stderr);
    let text = std::fs::read_to_string(&path).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + 2 * 3, "{text}");
    assert!(lines[0].starts_with("agent,seed,hits,"), "{text}");
    assert!(
        lines[1].starts_with("\"rollout:horizon=5,budget=50frames\",17592186044416,"),
        "{text}"
    );
    assert!(lines[6].starts_with("random,17592186044418,"), "{text}");
    // Below every root action's one-step value (3 frames on small): refused, naming it.
    let out = pongsearch(&args("rollout:budget=2frames"), "");
    assert_eq!(out.code, 2);
    assert!(out.stderr.contains("3frames"), "{}", out.stderr);
}

#[test]
fn eval_hit_cap_override_and_random_agent() {
    let j = pongsearch_json(&[
        "eval",
        "--agent",
        "oracle",
        "--episodes",
        "5",
        "--hit-cap",
        "40",
    ]);
    assert_eq!(j["mean_hits"], 40.0);
    let j = pongsearch_json(&["eval", "--agent", "random", "--episodes", "50"]);
    assert!(j["mean_hits"].as_f64().unwrap() < 3.0);
}

#[test]
fn eval_reads_config_files() {
    let dir = TempDir::new("eval-config");
    let toml = dir.write("slow.toml", "preset = \"small\"\nracket_speed = 6\n");
    pongsearch_json(&["eval", "--env", &toml, "--episodes", "10"]);
    let json = dir.path("big.json");
    std::fs::write(
        &json,
        serde_json::to_string(&pong_env::EnvConfig::large()).unwrap(),
    )
    .unwrap();
    let j = pongsearch_json(&["eval", "--env", &json, "--episodes", "3"]);
    assert_eq!(j["mean_hits"], 15.0);

    let bad = dir.write("bad.toml", "preset = \"small\"\nracket_width = 400\n");
    assert_bad_input(&["eval", "--env", &bad], "", "racket_width");
    std::fs::write(&bad, "preset = \"small\"\nspeed = 4\n").unwrap();
    assert_bad_input(&["eval", "--env", &bad], "", "speed");
    assert_bad_input(
        &["eval", "--env", &dir.path("missing.toml")],
        "",
        "missing.toml",
    );
}

#[test]
fn eval_bad_input() {
    assert_bad_input(&["eval", "--env", "tiny"], "", "tiny");
    assert_bad_input(&["eval", "--agent", "alphazero"], "", "alphazero");
    assert_bad_input(&["eval", "--agent", "oracle:horizon=3"], "", "horizon");
    assert_bad_input(&["eval", "--episodes", "0"], "", "episodes");
    assert_bad_input(&["eval", "--hit-cap", "0"], "", "hit_cap");
    assert_bad_input(&["eval", "--episodes", "x"], "", "episodes");
    assert_bad_input(&["eval", "--episodes", "1000000000000"], "", "at most");
}

#[test]
fn numbers_too_large_to_ever_finish() {
    assert_bad_input(&["bench", "--seconds", "1e9"], "", "--seconds");
    assert_bad_input(&["bench", "--seconds", "NaN"], "", "--seconds");
    assert_bad_input(
        &["render", "--frames", "100000000", "--out", "x.gif"],
        "",
        "--frames",
    );
    assert_bad_input(
        &[
            "reproduce",
            "--seed",
            "18446744073709551615",
            "--out",
            "unused",
        ],
        "",
        "--seed",
    );
    assert!(!std::path::Path::new("x.gif").exists());
}

#[test]
fn simulate_bad_input() {
    assert_bad_input(&["simulate"], "{\"config\": ", "malformed");
    assert_bad_input(
        &["simulate"],
        r#"{"config": "tiny", "seed": 0, "actions": []}"#,
        "tiny",
    );
    assert_bad_input(
        &["simulate"],
        r#"{"config": {"preset": "small", "height": 0}, "seed": 0, "actions": []}"#,
        "height",
    );
    assert_bad_input(
        &["simulate"],
        r#"{"config": "double", "seed": 0, "actions": [9]}"#,
        "actions[0]",
    );
    assert_bad_input(&["simulate"], "", "malformed");
}

#[test]
fn simulate_from_a_seed_and_a_state() {
    let out = pongsearch(
        &["simulate"],
        r#"{"config": {"preset": "small"}, "seed": 4, "actions": [0, 1, 2]}"#,
    );
    assert_eq!(out.code, 0, "{}", out.stderr);
    assert_eq!(out.stdout.lines().count(), 3);
    let first = last_json(out.stdout.lines().next().unwrap());
    assert_eq!(first["state"]["rackets"][0], 180.0);
    assert_eq!(first["state"]["steps"], 1);
}

#[test]
fn bench_json() {
    let j = pongsearch_json(&["bench", "--seconds", "0.05"]);
    assert!(j["env_steps_per_s"].as_f64().unwrap() > 0.0);
    assert!(j["vec_env_steps_per_s"].as_f64().unwrap() > 0.0);
}

#[test]
fn eval_search_agents_smoke() {
    for agent in [
        "rollout:horizon=5,budget=100frames",
        "rollout:horizon=3,budget=50rollouts,cost=1us",
        "rollout:horizon=3,budget=50rollouts,cost=0us",
        "mcts:budget=20iters",
        "mcts:budget=20iters,reuse=true,norm=true,final=q,c=2",
        "rollout:horizon=5,budget=1ms",
    ] {
        let j = pongsearch_json(&[
            "eval",
            "--agent",
            agent,
            "--episodes",
            "2",
            "--hit-cap",
            "2",
        ]);
        assert!(
            j["sim_frames_per_decision"].as_f64().unwrap() > 0.0,
            "{agent}"
        );
    }
    for (agent, needle) in [
        ("rollout:budget=abc", "budget"),
        ("rollout:horizon=0", "horizon"),
        ("mcts:reuse=maybe", "reuse"),
        ("mcts-dvn:horizon=3", "horizon"),
        ("rollout:cost=100frames", "cost"),
        ("mcts-dvn:budget=10iters", "--model"),
    ] {
        assert_bad_input(&["eval", "--agent", agent], "", needle);
    }
}

#[test]
fn render_writes_a_gif_and_rejects_bad_input() {
    let dir = TempDir::new("render");
    let gif = dir.0.join("play.gif");
    let out = pongsearch(
        &[
            "render",
            "--agent",
            "oracle",
            "--env",
            "double",
            "--frames",
            "40",
            "--out",
            gif.to_str().unwrap(),
        ],
        "",
    );
    assert_eq!(out.code, 0, "{}", out.stderr);
    assert_eq!(&std::fs::read(&gif).unwrap()[..6], b"GIF89a");
    let path = gif.to_str().unwrap();
    assert_bad_input(
        &["render", "--agent", "greedy", "--out", path],
        "",
        "--model",
    );
    assert_bad_input(
        &[
            "render", "--agent", "oracle", "--frames", "0", "--out", path,
        ],
        "",
        "--frames",
    );
}
