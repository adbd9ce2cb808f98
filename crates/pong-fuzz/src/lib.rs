//! The fuzz targets: each takes any bytes and must not panic, hang or allocate without bound,
//! whatever the bytes are. `fuzz/` runs them under libFuzzer (`cargo fuzz run <target>`);
//! `tests/` replays the seed corpora and every crash ever found, on the stable toolchain; the
//! `pong-fuzz` binary is a mutation fuzzer of its own for machines without libFuzzer.

use pong_agents::{AgentInputs, AgentSpec, Budget, Checkpoint, CheckpointKind, ValueNet};
use pong_env::{EnvConfig, Game};

/// A fuzz target: any bytes in, no panic.
pub type Target = fn(&[u8]);

/// The targets by name.
pub const TARGETS: [(&str, Target); 4] = [
    ("config", config),
    ("simulate", simulate),
    ("agent", agent),
    ("checkpoint", checkpoint),
];

/// A config document, as TOML and as JSON (complete, or a preset with overrides): a config that
/// parses is valid, builds a game, and steps.
pub fn config(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    for parsed in [
        EnvConfig::from_toml_str(text),
        EnvConfig::from_json_str(text),
    ] {
        match parsed {
            Ok(cfg) => {
                assert!(cfg.validate().is_ok(), "a parsed config is valid");
                let game = Game::new(cfg).expect("a valid config builds a game");
                let mut s = game.reset(data.len() as u64);
                for a in 0..8 {
                    if game.step(&mut s, a % game.n_actions()).done() {
                        break;
                    }
                }
            }
            Err(e) => assert!(!e.to_string().contains('\n'), "one-line error: {e}"),
        }
    }
}

/// A `simulate` request: it is answered or refused in one line.
pub fn simulate(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    match pong_env::simulate::simulate_str(text) {
        Ok(out) => assert!(out.lines().all(|l| l.starts_with("{\"state\""))),
        Err(e) => assert!(!e.to_string().contains('\n'), "one-line error: {e}"),
    }
}

/// An AGENT string: parsed and built (without networks) on single and double pong; an agent
/// with a small enough count budget also plays a few decisions.
pub fn agent(data: &[u8]) {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let Ok(spec) = AgentSpec::parse(text) else {
        return;
    };
    // A parsed agent writes back to a string that parses to the same agent.
    let back = AgentSpec::parse(&spec.to_string());
    assert_eq!(back.as_ref(), Ok(&spec), "`{text}` wrote back as `{spec}`");
    let small_budget =
        matches!(spec.budget(), Some(Budget::Count(n) | Budget::Frames(n)) if n <= 2_000);
    let cheap_cost = !spec.options().iter().any(|(k, _)| *k == "cost");
    for cfg in [EnvConfig::small(), EnvConfig::double()] {
        let game = Game::new(cfg).expect("preset");
        match spec.factory(&game, &AgentInputs::default()) {
            Ok(make) if small_budget && cheap_cost => {
                let mut agent = make();
                agent.reset(&game, 1);
                let mut s = game.reset(1);
                for _ in 0..3 {
                    let a = agent.act(&game, &s);
                    assert!(a < game.n_actions(), "action {a} out of range");
                    if game.step(&mut s, a).done() {
                        break;
                    }
                }
            }
            Ok(_) => {}
            Err(e) => assert!(!e.to_string().contains('\n'), "one-line error: {e}"),
        }
    }
}

/// Checkpoint bytes: a checkpoint that loads can be checked against a game, and one that fits
/// can be evaluated.
pub fn checkpoint(data: &[u8]) {
    let Ok(c) = Checkpoint::from_bytes(data) else {
        return;
    };
    for cfg in [EnvConfig::small(), EnvConfig::double(), c.env.clone()] {
        let game = Game::new(cfg).expect("a loaded checkpoint's env is valid");
        for kind in CheckpointKind::ALL {
            let outputs = if kind == CheckpointKind::Dqn {
                game.n_actions()
            } else {
                1
            };
            if c.check_fits("fuzz", &game, kind, outputs).is_ok() {
                let mut v = ValueNet::from_checkpoint(&c);
                std::hint::black_box(v.value(&game, &game.reset(3)));
            }
        }
    }
}
