//! Agents as typed configs: an AGENT string and a JSON config read back to the same agent.

use pong_agents::search::{Backup, Chance, FinalMove, GumbelFinal, GumbelPrior, Selection};
use pong_agents::spec::{
    DqnPlayConfig, Explore, GreedyConfig, MctsAgentConfig, PlainLeaf, Prune, PruneConfig,
    RolloutAgentConfig,
};
use pong_agents::{AgentConfig, Budget, GumbelConfig, MctsConfig, RolloutConfig, SimCost, Ties};
use proptest::prelude::*;
use std::time::Duration;

fn budget() -> impl Strategy<Value = Budget> {
    prop_oneof![
        (1u64..=60_000_000_000).prop_map(|ns| Budget::Time(Duration::from_nanos(ns))),
        (1u64..=10_000_000).prop_map(Budget::Count),
        (1u64..=1_000_000_000).prop_map(Budget::Frames),
    ]
}

fn cost() -> impl Strategy<Value = SimCost> {
    prop_oneof![
        Just(SimCost::default()),
        (1u64..=100_000).prop_map(|ns| SimCost::new(Duration::from_nanos(ns))),
    ]
}

fn ties() -> impl Strategy<Value = Ties> {
    prop_oneof![Just(Ties::Random), Just(Ties::First)]
}

fn unit() -> impl Strategy<Value = f32> {
    (0u32..=1_000_000).prop_map(|x| x as f32 / 1e6)
}

fn prune() -> impl Strategy<Value = PruneConfig> {
    let where_ = prop_oneof![Just(Prune::Off), Just(Prune::Everywhere), Just(Prune::Root)];
    (where_, proptest::option::of(unit()))
        .prop_map(|(prune, fthreshold)| PruneConfig { prune, fthreshold })
}

fn chance() -> impl Strategy<Value = Chance> {
    prop_oneof![Just(Chance::Sampled), Just(Chance::Expected)]
}

fn rollout() -> impl Strategy<Value = RolloutAgentConfig> {
    let search = (
        1u32..500,
        budget(),
        proptest::option::of(unit()),
        cost(),
        ties(),
        any::<bool>(),
    );
    (search, prune(), chance()).prop_map(
        |((horizon, budget, gamma, cost, ties, crn), prune, chance)| RolloutAgentConfig {
            search: RolloutConfig {
                horizon,
                budget,
                gamma,
                cost,
                ties,
                crn,
                netcost: None,
                chance,
            },
            prune,
            explore: None,
        },
    )
}

fn mcts() -> impl Strategy<Value = MctsAgentConfig> {
    let finals = prop_oneof![Just(FinalMove::Visits), Just(FinalMove::Q)];
    let explore = proptest::option::of(prop_oneof![Just(Explore::Epsilon), Just(Explore::Thesis)]);
    let search = (
        budget(),
        0.0f32..1000.0,
        proptest::option::of(unit()),
        any::<bool>(),
        any::<bool>(),
        finals,
        cost(),
        ties(),
    );
    let pieces = (
        1u32..10,
        prop_oneof![
            Just(Selection::Ucb1),
            Just(Selection::Puct),
            Just(Selection::Breadth)
        ],
        prop_oneof![Just(Backup::Mean), Just(Backup::Max), Just(Backup::Bellman)],
        prop_oneof![
            Just((None, None)),
            Just((Some(PlainLeaf::Zero), None)),
            (proptest::option::of(Just(PlainLeaf::Playout)), 1u32..200)
                .prop_map(|(leaf, h)| (leaf, Some(h))),
        ],
        chance(),
    );
    (search, pieces, prune(), explore).prop_map(
        |(
            (budget, c, gamma, reuse, norm, final_move, cost, ties),
            (hold, select, backup, (leaf, horizon), chance),
            prune,
            explore,
        )| {
            MctsAgentConfig {
                search: MctsConfig {
                    budget,
                    c,
                    gamma,
                    reuse,
                    norm,
                    final_move,
                    cost,
                    ties,
                    select,
                    backup,
                    hold,
                    netcost: None,
                    chance,
                },
                prune,
                explore,
                leaf,
                horizon,
            }
        },
    )
}

fn gumbel() -> impl Strategy<Value = GumbelConfig> {
    let finals = prop_oneof![Just(GumbelFinal::Q), Just(GumbelFinal::Score)];
    (
        budget(),
        1usize..100,
        0.0f32..10.0,
        1u32..500,
        proptest::option::of(unit()),
        cost(),
        finals,
        prop_oneof![Just(GumbelPrior::Uniform), Just(GumbelPrior::Greedy)],
        chance(),
    )
        .prop_map(
            |(budget, k, gumbel_scale, horizon, gamma, cost, final_move, prior, chance)| {
                GumbelConfig {
                    budget,
                    k,
                    gumbel_scale,
                    horizon,
                    gamma,
                    cost,
                    final_move,
                    netcost: None,
                    prior,
                    chance,
                }
            },
        )
}

/// What a network's evaluation is charged (`netcost`), for the agents with a network.
fn netcost() -> impl Strategy<Value = Option<u64>> {
    proptest::option::of(0u64..100_000)
}

fn agent() -> impl Strategy<Value = AgentConfig> {
    prop_oneof![
        Just(AgentConfig::Random),
        Just(AgentConfig::Oracle),
        (proptest::option::of(unit()), ties())
            .prop_map(|(gamma, ties)| AgentConfig::Greedy(GreedyConfig { gamma, ties })),
        ties().prop_map(|ties| AgentConfig::Dqn(DqnPlayConfig { ties })),
        ties().prop_map(|ties| AgentConfig::Slack(DqnPlayConfig { ties })),
        rollout().prop_map(AgentConfig::Rollout),
        (
            rollout(),
            netcost(),
            proptest::option::of(prop_oneof![Just(Explore::Epsilon), Just(Explore::Thesis)])
        )
            .prop_map(|(mut r, k, explore)| {
                (r.search.netcost, r.explore) = (k, explore);
                AgentConfig::RolloutDvn(r)
            }),
        mcts().prop_map(AgentConfig::Mcts),
        (mcts(), netcost()).prop_map(|(mut m, k)| {
            m.search.netcost = k;
            AgentConfig::MctsDvn(MctsAgentConfig {
                leaf: None,
                horizon: None,
                ..m
            })
        }),
        gumbel().prop_map(AgentConfig::Gumbel),
        (gumbel(), netcost())
            .prop_map(|(g, netcost)| AgentConfig::GumbelDvn(GumbelConfig { netcost, ..g })),
    ]
}

proptest! {
    #[test]
    fn an_agent_string_reads_back_to_the_same_config(a in agent()) {
        let text = a.to_string();
        let back = AgentConfig::parse(&text);
        prop_assert_eq!(back.as_ref(), Ok(&a), "{}", text);
        // The written form is canonical: writing it again gives the same string.
        prop_assert_eq!(back.map(|b| b.to_string()).ok(), Some(text));
    }

    #[test]
    fn a_json_config_reads_back_to_the_same_config(a in agent()) {
        let json = serde_json::to_string(&a).unwrap();
        let back: AgentConfig = serde_json::from_str(&json).unwrap();
        prop_assert_eq!(back, a, "{}", json);
    }
}

#[test]
fn strings_are_written_with_their_keys_in_order_and_defaults_left_out() {
    for (given, written) in [
        (
            "rollout:budget=5600frames,horizon=20",
            "rollout:budget=5600frames",
        ),
        (
            "rollout-dvn:crn=true,horizon=5",
            "rollout-dvn:horizon=5,crn=true",
        ),
        (
            "mcts-dvn:norm=true,reuse=true,budget=0.25ms",
            "mcts-dvn:budget=250us,reuse=true,norm=true",
        ),
        ("mcts:c=1.4142135", "mcts"),
        (
            "mcts:backup=max,select=puct,c=2",
            "mcts:c=2,select=puct,backup=max",
        ),
        ("mcts:select=ucb1,backup=mean", "mcts"),
        (
            "gumbel-dvn:horizon=20,k=4,final=score",
            "gumbel-dvn:final=score,k=4",
        ),
        ("greedy:gamma=0.99", "greedy:gamma=0.99"),
        ("rollout:cost=0us,budget=1s", "rollout:budget=1s"),
        ("rollout:cost=50us", "rollout:cost=50us"),
        (
            "mcts-dvn:explore=thesis,budget=60iters",
            "mcts-dvn:budget=60iters,explore=thesis",
        ),
    ] {
        let a = AgentConfig::parse(given).unwrap();
        assert_eq!(a.to_string(), written, "{given}");
    }
}

#[test]
fn json_configs_name_the_agent_and_take_defaults_for_what_they_leave_out() {
    let a: AgentConfig =
        serde_json::from_str(r#"{"agent": "mcts-dvn", "budget": "60iters", "norm": true}"#)
            .unwrap();
    assert_eq!(
        a,
        AgentConfig::parse("mcts-dvn:budget=60iters,norm=true").unwrap()
    );
    let json = serde_json::to_value(AgentConfig::parse("rollout:horizon=5").unwrap()).unwrap();
    assert_eq!(json["agent"], "rollout");
    assert_eq!(json["horizon"], 5);
    assert_eq!(json["budget"], "10ms");
    for bad in [
        r#"{"agent": "alphazero"}"#,
        r#"{"agent": "mcts", "budget": "ten"}"#,
        r#"{"agent": "rollout", "cost": "5frames"}"#,
        r#"{"agent": "rollout", "horizn": 5}"#,
        r#"{"agent": "mcts", "norm": true, "bogus": 1}"#,
    ] {
        assert!(serde_json::from_str::<AgentConfig>(bad).is_err(), "{bad}");
    }
    // Ranges are checked where a config is used, whichever way it was read.
    let wide: AgentConfig = serde_json::from_str(r#"{"agent": "gumbel", "k": 0}"#).unwrap();
    assert!(wide.validate().is_err());
}
