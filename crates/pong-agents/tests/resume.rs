//! A run saved between two episodes and restored from its bytes continues into exactly the run
//! that was not stopped: weights, Adam, replay, generators and metrics (wall time aside) equal.

use pong_agents::learn::{DqnConfig, DqnTrainer, FnetTrainer, TrainState, Trainer};
use pong_agents::{AgentSpec, DvnConfig, DvnTrainer, Features, FnetConfig};
use pong_env::EnvConfig;

/// `st` without its wall-clock entries.
fn timeless(st: &TrainState) -> TrainState {
    let mut st = st.clone();
    st.meta.remove("log.wall_s");
    if let Some(serde_json::Value::Array(rows)) = st.meta.get_mut("log.metrics") {
        for r in rows {
            r["wall_s"] = 0.0.into();
        }
    }
    st
}

fn through_bytes(st: &TrainState) -> TrainState {
    TrainState::from_bytes(&st.to_bytes().unwrap()).unwrap()
}

fn dvn_cfg() -> DvnConfig {
    DvnConfig {
        episodes: 8,
        batch: 32,
        replay: 600,
        eval_every: 3,
        eval_episodes: 2,
        eval_hit_cap: 5,
        seed: 11,
        ..DvnConfig::small()
    }
}

/// DVN acting with `search`, stopped after `stop` episodes (and again after `stop + 2`).
fn dvn_resumes(search: &str, cfg: &DvnConfig) {
    let env = EnvConfig::small();
    let spec = AgentSpec::parse(search).unwrap();
    let actor = spec.actor(&env, cfg).unwrap();
    let mut straight = DvnTrainer::new(&env, cfg, actor).unwrap();
    while !straight.is_done() {
        straight.train_episode();
    }
    let want = timeless(&straight.save().unwrap());

    let actor = spec.actor(&env, cfg).unwrap();
    let mut t = DvnTrainer::new(&env, cfg, actor).unwrap();
    for stop in [3, 5] {
        while t.episodes_done() < stop {
            t.train_episode();
        }
        let saved = through_bytes(&t.save().unwrap());
        // A fresh process: a new actor, the trainer from the bytes.
        let actor = spec.actor(&env, cfg).unwrap();
        t = DvnTrainer::restore(&saved, actor).unwrap();
        assert_eq!(t.episodes_done(), stop);
    }
    while !t.is_done() {
        t.train_episode();
    }
    assert_eq!(timeless(&t.save().unwrap()), want, "{search}");
}

#[test]
fn dvn_resumes_bit_for_bit() {
    dvn_resumes("greedy", &dvn_cfg());
    dvn_resumes(
        "greedy",
        &DvnConfig {
            model_based: true,
            ..dvn_cfg()
        },
    );
}

#[test]
fn dvn_acting_by_search_resumes_bit_for_bit() {
    dvn_resumes("rollout-dvn:horizon=4,budget=60frames", &dvn_cfg());
    dvn_resumes("mcts-dvn:budget=10iters,reuse=true", &dvn_cfg());
    dvn_resumes("mcts-dvn:budget=10iters,explore=thesis", &dvn_cfg());
}

#[test]
fn dqn_resumes_bit_for_bit() {
    let env = EnvConfig::small();
    let cfg = DqnConfig {
        episodes: 7,
        batch: 32,
        replay: 500,
        eval_every: 2,
        eval_episodes: 2,
        eval_hit_cap: 5,
        seed: 4,
        ..DqnConfig::small()
    };
    let mut straight = DqnTrainer::new(&env, &cfg).unwrap();
    while !straight.is_done() {
        straight.train_episode();
    }
    let want = timeless(&straight.save().unwrap());
    let mut t = DqnTrainer::new(&env, &cfg).unwrap();
    while t.episodes_done() < 4 {
        t.train_episode();
    }
    let mut t = DqnTrainer::restore(&through_bytes(&t.save().unwrap()), ()).unwrap();
    while !t.is_done() {
        t.train_episode();
    }
    assert_eq!(timeless(&t.save().unwrap()), want);
}

#[test]
fn fnet_resumes_bit_for_bit() {
    let env = EnvConfig::small();
    let cfg = FnetConfig {
        episodes: 8,
        batch: 32,
        replay: 400,
        seed: 2,
        features: Features::Landing,
        hindsight: true,
        ..FnetConfig::default()
    };
    let mut straight = FnetTrainer::new(&env, &cfg, None).unwrap();
    while !straight.is_done() {
        straight.train_episode();
    }
    let want = timeless(&straight.save().unwrap());
    let mut t = FnetTrainer::new(&env, &cfg, None).unwrap();
    while t.episodes_done() < 5 {
        t.train_episode();
    }
    let mut t = FnetTrainer::restore(&through_bytes(&t.save().unwrap()), None).unwrap();
    while !t.is_done() {
        t.train_episode();
    }
    assert_eq!(timeless(&t.save().unwrap()), want);
}

#[test]
fn a_state_of_another_kind_or_shape_is_refused() {
    let env = EnvConfig::small();
    let cfg = DqnConfig {
        episodes: 2,
        batch: 32,
        replay: 500,
        eval_episodes: 1,
        ..DqnConfig::small()
    };
    let mut t = DqnTrainer::new(&env, &cfg).unwrap();
    t.train_episode();
    let st = t.save().unwrap();
    let spec = AgentSpec::parse("greedy").unwrap();
    let actor = spec.actor(&env, &dvn_cfg()).unwrap();
    let e = DvnTrainer::restore(&st, actor).err().unwrap().to_string();
    assert!(e.contains("dqn"), "{e}");
    let mut bad = st.clone();
    bad.put_array(
        "online",
        pong_agents::learn::state::Array::F32(vec![0.0; 3]),
    );
    assert!(DqnTrainer::restore(&bad, ()).is_err());
    let mut bad = st.clone();
    bad.put("episode", 99u64).unwrap();
    assert!(DqnTrainer::restore(&bad, ()).is_err());
}
