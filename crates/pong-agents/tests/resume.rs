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

/// A run of `fresh()` trained straight to its end, and again stopped after each episode count
/// of `stops` and restored from its saved bytes with `inputs()` (as a fresh process would): both
/// end in the same state.
fn resumes<'a, T: Trainer>(
    fresh: impl Fn() -> T,
    stops: &[u64],
    inputs: impl Fn() -> T::Inputs<'a>,
    what: &str,
) {
    let to_end = |t: &mut T| {
        while !t.is_done() {
            t.step();
        }
    };
    let mut straight = fresh();
    to_end(&mut straight);
    let want = timeless(&straight.save().unwrap());
    let mut t = fresh();
    for &stop in stops {
        while t.progress().episodes < stop {
            t.step();
        }
        t = T::restore(&through_bytes(&t.save().unwrap()), inputs()).unwrap();
        assert_eq!(t.progress().episodes, stop, "{what}");
    }
    to_end(&mut t);
    assert_eq!(timeless(&t.save().unwrap()), want, "{what}");
}

/// DVN acting with `search`, stopped after 3 episodes and again after 5.
fn dvn_resumes(search: &str, cfg: &DvnConfig) {
    let env = EnvConfig::small();
    let spec = AgentSpec::parse(search).unwrap();
    let actor = || spec.actor(&env, cfg).unwrap();
    let fresh = || DvnTrainer::new(&env, cfg, actor()).unwrap();
    resumes(fresh, &[3, 5], actor, search);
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
    resumes(|| DqnTrainer::new(&env, &cfg).unwrap(), &[4], || (), "dqn");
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
    let fresh = || FnetTrainer::new(&env, &cfg, None).unwrap();
    resumes(fresh, &[5], || None, "fnet");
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
