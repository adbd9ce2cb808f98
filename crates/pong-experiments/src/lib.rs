//! pongsearch experiments: every figure of the thesis (ids `fig4.1` … `fig4.9`, `fnet`, `appA`)
//! and ours (`stress`, `play`, and `beyond.*`: the general recipe on every game), each one file with one typed config, run and resumed by
//! [`reproduce`], reported in `report.md` ([`report`]).
//!
//! An experiment's run reads only its config — deserialised from the JSON whose hash decides
//! whether a finished experiment is up to date — and the network files that config names, so a
//! changed setting can never leave stale output.

#![deny(clippy::unwrap_used, clippy::expect_used)]

mod app_a;
mod baselines;
mod beyond;
mod common;
mod curves;
pub mod experiment;
mod fig4_1;
mod fnet;
mod fnet_probe;
mod horizon;
mod planners;
mod play;
mod prune_sweep;
mod record;
pub mod report;
mod rr_alone;
pub mod rules;
mod runner;
pub mod stats;
mod stress;
mod stress_frames;
mod table;
mod unit_store;
pub mod units;
pub mod verify;

pub use experiment::{Agreement, Experiment, Scale};
pub use record::Record;
pub use runner::{reproduce, selection, ExperimentSummary, Options, Summary};

use experiment::Exp;

/// Every experiment, in the order they run (later ones read earlier checkpoints).
pub fn all() -> [&'static dyn Experiment; 27] {
    [
        &FIG41,
        &FIG42,
        &FIG43,
        &FIG44,
        &FIG45,
        &FIG46,
        &FIG45E,
        &FIG46E,
        &FIG47,
        &FIG48,
        &STRESS,
        &FIG49,
        &FNET,
        &APPA,
        &BASELINES,
        &PLAY,
        &B_SMALL,
        &B_LARGE,
        &B_DOUBLE,
        &B_DOUBLE2,
        &B_FAMILY,
        &B_ABLATION,
        &B_STOCHASTIC,
        &B_COORDINATION,
        &B_FNET_DOUBLE,
        &B_PIXELS,
        &PLANNERS,
    ]
}

static FIG41: Exp<fig4_1::Config> = Exp {
    id: "fig4.1",
    title: "DVN + greedy one-step search, training curve (small)",
    thesis: "400 episodes in 1848 s; the DVN learns, its moving average rises, ε reaches 0.05 near episode 300, fierce misses remain",
    needs: &[],
    timed: false,
    config: fig4_1::config,
    pretrain: None,
    run: fig4_1::run,
};
static FIG42: Exp<curves::CurveConfig> = Exp {
    id: "fig4.2",
    title: "DVN + greedy one-step search, training curve (large)",
    thesis: "500 episodes, lr 1e-4: performance steadily increasing but limited",
    needs: &[],
    timed: false,
    config: |s, seed| curves::FIG42.config(s, seed),
    pretrain: None,
    run: curves::fig4_2,
};
static FIG43: Exp<rr_alone::Config> = Exp {
    id: "fig4.3",
    title: "Random rollouts alone, hits per episode (small, D = 5, 10 ms)",
    thesis: "flat moving average (no learning), about 1 hit per episode",
    needs: &[],
    timed: false,
    config: |s, seed| rr_alone::config("small", 5, s, seed),
    pretrain: None,
    run: rr_alone::run,
};
static FIG44: Exp<rr_alone::Config> = Exp {
    id: "fig4.4",
    title: "Random rollouts alone, hits per episode (large, D = 20, 10 ms)",
    thesis: "D = 20 on large gives about the average of D = 5 on small (≈ 1 hit)",
    needs: &[],
    timed: false,
    config: rr_alone::config_against_small,
    pretrain: None,
    run: rr_alone::run,
};
static FIG45: Exp<curves::CurveConfig> = Exp {
    id: "fig4.5",
    title: "DVN + random rollouts, training curve (small, D = 5, 10 ms)",
    thesis: "400 episodes in 8800 s; against fig. 4.1 the episodes needed and the performance are greatly improved, zero-hit episodes almost completely gone",
    needs: &["fig4.1"],
    timed: false,
    config: |s, seed| curves::FIG45.config(s, seed),
    pretrain: None,
    run: curves::fig4_5,
};
static FIG46: Exp<curves::CurveConfig> = Exp {
    id: "fig4.6",
    title: "DVN + random rollouts, training curve (large, D = 20, 10 ms)",
    thesis: "optimal after about 300 episodes, then catastrophic forgetting, then back towards the optimum",
    needs: &[],
    timed: false,
    config: |s, seed| curves::FIG46.config(s, seed),
    pretrain: None,
    run: curves::fig4_6,
};
static FIG45E: Exp<curves::CurveConfig> = Exp {
    id: "fig4.5-epsilon",
    title: "Ablation (ours) of fig. 4.5: the same training, exploration moves uniformly random and the others by the search's argmax q alone (`explore=epsilon`, not the thesis's algorithm 8)",
    thesis: "(the thesis's claim for fig. 4.5, tested on this variant to show whether the verdict rests on the exploration rule)",
    needs: &["fig4.1"],
    timed: false,
    config: |s, seed| curves::FIG45_EPSILON.config(s, seed),
    pretrain: None,
    run: curves::fig4_5,
};
static FIG46E: Exp<curves::CurveConfig> = Exp {
    id: "fig4.6-epsilon",
    title: "Ablation (ours) of fig. 4.6: the same training with `explore=epsilon`",
    thesis: "(the thesis's claim for fig. 4.6, tested on this variant)",
    needs: &[],
    timed: false,
    config: |s, seed| curves::FIG46_EPSILON.config(s, seed),
    pretrain: None,
    run: curves::fig4_6,
};
static FIG47: Exp<horizon::Config> = Exp {
    id: "fig4.7",
    title:
        "Mean hits against search horizon: random rollouts vs DVN + random rollouts (small, 10 ms)",
    thesis: "DVN + RR near-optimal by D ≈ 10, RR alone needs D ≈ 30; a clear gain at low depths",
    needs: &["fig4.1"],
    timed: false,
    config: horizon::config,
    pretrain: None,
    run: horizon::run,
};
static FIG48: Exp<stress_frames::Config> = Exp {
    id: "fig4.8",
    title: "Stress test: mean hits against time budget with a simulated cost per frame (small)",
    thesis: "DVN + RR at D = 20 best at every budget, RR alone heavily underperforming, greedy DVN weak; shallow RR best when time is scarce",
    needs: &["fig4.1"],
    timed: false,
    config: stress_frames::config,
    pretrain: None,
    run: stress_frames::run,
};
static STRESS: Exp<stress::Config> = Exp {
    id: "stress",
    title: "Stress test on the real clock: time budgets and simulated costs a frame (small)",
    thesis: "(ours, no claim in the thesis) target: with about 200 simulated frames a decision (1 ms at 5 µs a frame), RR alone collapses below 3 hits while DVN + RR at D = 20 holds on at ≥ 14",
    needs: &["fig4.1"],
    timed: true,
    config: stress::config,
    pretrain: None,
    run: stress::run,
};
static FIG49: Exp<curves::CurveConfig> = Exp {
    id: "fig4.9",
    title: "DVN trained with MCTS, 60 simulations a move (small)",
    thesis: "trend upwards, with a lot of catastrophic forgetting",
    needs: &["fig4.1"],
    timed: false,
    config: |s, seed| curves::FIG49.config(s, seed),
    pretrain: None,
    run: curves::fig4_9,
};
static FNET: Exp<fnet::Config> = Exp {
    id: "fnet",
    title: "Fail-state network: ROC against exact labels, search with and without pruning (small)",
    thesis: "not successful enough to make an impact: it learns that states near the floor fail, not where the racket is",
    needs: &["fig4.1"],
    // Its 1 ms arms compare pruned and unpruned search at equal wall time.
    timed: true,
    config: fnet::config,
    pretrain: None,
    run: fnet::run,
};
static APPA: Exp<app_a::Config> = Exp {
    id: "appA",
    title: "Hyperparameter search: total hits in training over learning rate × batch × hidden neurons (small)",
    thesis: "hidden neurons matter most, batch size less; best lr 0.001, batch 500, 64 hidden",
    needs: &[],
    timed: false,
    config: app_a::config,
    pretrain: None,
    run: app_a::run,
};
static BASELINES: Exp<baselines::Config> = Exp {
    id: "baselines",
    title: "Baselines: tabular tables 2.3 and 2.5, oracle and random agent, DQN on small",
    thesis: "tables 2.3 and 2.5 (the 9-state node problem by Q- and V-learning); the oracle, the random agent and a DQN are ours",
    needs: &["fig4.1"],
    timed: false,
    config: baselines::config,
    pretrain: None,
    run: baselines::run,
};
static PLAY: Exp<play::Config> = Exp {
    id: "play",
    title: "Pictures of play",
    thesis: "(no figure in the thesis)",
    needs: &["fig4.1"],
    timed: false,
    config: play::config,
    pretrain: None,
    run: play::run,
};

static PLANNERS: Exp<planners::Config> = Exp {
    id: "planners",
    title: "Every planner at matched compute (frames and real time), nets of up to three strengths, on small, double and double-2ball",
    thesis: "(ours) the thesis compared RR with RR + DVN only, and MCTS at one budget",
    needs: &[],
    timed: true,
    config: planners::config,
    pretrain: Some(planners::pretrain),
    run: planners::run,
};

static B_SMALL: Exp<beyond::mastery::Config> = Exp {
    id: "beyond.small",
    title: "General recipe on small: perfect play from ≤ 50 000 frames, final weights included",
    thesis: "(ours) the thesis's DVN needs ~560 000 frames, and its final weights forget",
    needs: &[],
    timed: false,
    config: |s, seed| beyond::mastery::SMALL.config(s, seed),
    pretrain: None,
    run: beyond::mastery::run,
};
static B_LARGE: Exp<beyond::mastery::Config> = Exp {
    id: "beyond.large",
    title: "General recipe on large: every training seed masters the field",
    thesis: "(ours) on large the thesis's DVN was \"steadily increasing but limited\"",
    needs: &[],
    timed: false,
    config: |s, seed| beyond::mastery::LARGE.config(s, seed),
    pretrain: None,
    run: beyond::mastery::run,
};
static B_DOUBLE: Exp<beyond::mastery::Config> = Exp {
    id: "beyond.double",
    title: "General recipe on double pong (two rackets, one ball), greedy and with search at 1 ms",
    thesis: "(ours) the thesis never trained a DVN for double pong",
    needs: &[],
    timed: true,
    config: |s, seed| beyond::mastery::DOUBLE.config(s, seed),
    pretrain: Some(beyond::mastery::pretrain),
    run: beyond::mastery::run,
};
static B_DOUBLE2: Exp<beyond::mastery::Config> = Exp {
    id: "beyond.double-2ball",
    title: "General recipe on double pong with two balls, greedy and with search at 1 ms",
    thesis: "(ours) not studied in the thesis",
    needs: &[],
    timed: true,
    config: |s, seed| beyond::mastery::DOUBLE_2BALL.config(s, seed),
    pretrain: Some(beyond::mastery::pretrain),
    run: beyond::mastery::run,
};
static B_FAMILY: Exp<beyond::family::Config> = Exp {
    id: "beyond.family",
    title: "One network for a family of games, played on configs it never saw",
    thesis: "(ours) not studied in the thesis",
    needs: &[],
    timed: true,
    config: beyond::family::config,
    pretrain: Some(beyond::family::pretrain),
    run: beyond::family::run,
};
static B_STOCHASTIC: Exp<beyond::stochastic::Config> = Exp {
    id: "beyond.stochastic",
    title: "Windy games (friction, air resistance, stochastic wind): planners and the learned DVN against the clairvoyant bound",
    thesis: "(ours) the thesis's further research (§5.1): friction, air resistance, stochastic winds",
    needs: &[],
    timed: true,
    config: beyond::stochastic::config,
    pretrain: Some(beyond::stochastic::pretrain),
    run: beyond::stochastic::run,
};
static B_PIXELS: Exp<beyond::pixels::Config> = Exp {
    id: "beyond.pixels",
    title: "A value net on pixels (a CNN) against MLPs on the observation and on the general features",
    thesis: "(ours) the thesis's further research (§5.1): a convolutional network on an image of the game",
    needs: &[],
    timed: true,
    config: beyond::pixels::config,
    pretrain: Some(beyond::pixels::pretrain),
    run: beyond::pixels::run,
};
static B_COORDINATION: Exp<beyond::coordination::Config> = Exp {
    id: "beyond.coordination",
    title: "Coordination of the two rackets in double pong: who takes the ball, collisions, distance kept",
    thesis: "(ours) the thesis's further research (§5.1): the coordination and cooperation of the rackets",
    needs: &["beyond.double", "beyond.double-2ball"],
    // Frame budgets: nothing here plays against the clock.
    timed: false,
    config: beyond::coordination::config,
    pretrain: None,
    run: beyond::coordination::run,
};
static B_FNET_DOUBLE: Exp<beyond::fnet_double::Config> = Exp {
    id: "beyond.fnet-double",
    title: "Fail-state networks on double pong: ROC against exact labels, pruning at matched frame budgets",
    thesis: "(ours) the thesis's further research (§5.1): an alternative F-Network in the double pong environment",
    needs: &["beyond.double"],
    // Frame budgets: nothing here plays against the clock.
    timed: false,
    config: beyond::fnet_double::config,
    pretrain: None,
    run: beyond::fnet_double::run,
};
static B_ABLATION: Exp<beyond::ablation::Config> = Exp {
    id: "beyond.ablation",
    title: "Ablation of the general recipe on large: time scale, inputs, targets, width",
    thesis: "(ours) not studied in the thesis",
    needs: &[],
    timed: false,
    config: beyond::ablation::config,
    pretrain: None,
    run: beyond::ablation::run,
};

#[cfg(test)]
mod tests {
    use super::*;

    /// Every setting a run reads comes from its config, and the runner hands the run the JSON
    /// it hashed: so that JSON must hold the whole config (no field skipped or defaulted on the
    /// way), at every scale.
    #[test]
    fn evaluation_and_training_seeds_are_apart_in_every_config() {
        use pong_agents::seeds::{range_of, VALIDATION};
        /// Every number under a key named `key` anywhere in `v`.
        fn numbers(v: &serde_json::Value, key: &str, out: &mut Vec<u64>) {
            match v {
                serde_json::Value::Object(m) => {
                    for (k, x) in m {
                        if k == key {
                            match x {
                                serde_json::Value::Array(a) => {
                                    out.extend(a.iter().filter_map(|n| n.as_u64()))
                                }
                                n => out.extend(n.as_u64()),
                            }
                        }
                        numbers(x, key, out);
                    }
                }
                serde_json::Value::Array(a) => a.iter().for_each(|x| numbers(x, key, out)),
                _ => {}
            }
        }
        for exp in all() {
            for scale in [Scale::Smoke, Scale::Quick, Scale::Full] {
                for base in [1, 1000] {
                    let json = exp.config(scale, base).unwrap();
                    let mut eval = Vec::new();
                    for key in ["eval_seed", "greedy_seed"] {
                        numbers(&json, key, &mut eval);
                    }
                    for s in eval {
                        assert_eq!(range_of(s), "evaluation", "{} {scale:?}: {s}", exp.id());
                    }
                    // Choices (which net a later experiment reads) are made on validation
                    // episodes.
                    let mut picks = Vec::new();
                    numbers(&json, "pick_seed", &mut picks);
                    for s in picks {
                        assert_eq!(range_of(s), "validation", "{} {scale:?}: {s}", exp.id());
                    }
                    // Training runs: seed S plays episodes S, S + 1, … (at most a few
                    // thousand), far below the validation range.
                    let mut train = Vec::new();
                    for key in ["seed", "seeds", "train_seed", "dqn_seeds"] {
                        numbers(&json, key, &mut train);
                    }
                    for s in train {
                        assert!(
                            s < VALIDATION / 2,
                            "{} {scale:?}: training seed {s}",
                            exp.id()
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn every_config_round_trips_through_its_hashed_json() {
        for exp in all() {
            for scale in [Scale::Smoke, Scale::Quick, Scale::Full] {
                let json = exp.config(scale, 7).unwrap();
                let text = json.to_string();
                let back: serde_json::Value = serde_json::from_str(&text).unwrap();
                assert_eq!(back, json, "{} at {scale:?}", exp.id());
                // A different seed changes every config (its episodes or training seeds).
                let other = exp.config(scale, 8).unwrap();
                assert_ne!(other, json, "{} ignores the seed", exp.id());
            }
        }
    }

    /// Whether a config plays against the clock: a `…_ms` list that is not empty (unless
    /// `frames_per_ms` turns its milliseconds into frames, as fig. 4.8 does), or an agent
    /// config (an object with an `agent` field, read as a typed [`pong_agents::AgentConfig`])
    /// whose budget is a time.
    fn plays_against_the_clock(v: &serde_json::Value) -> bool {
        use serde_json::Value;
        match v {
            Value::Array(a) => a.iter().any(plays_against_the_clock),
            Value::Object(o) if o.contains_key("agent") && !o["agent"].is_object() => {
                let agent: pong_agents::AgentConfig =
                    serde_json::from_value(v.clone()).expect("an agent config reads back");
                matches!(agent.budget(), Some(pong_agents::Budget::Time(_)))
            }
            Value::Object(o) => o.iter().any(|(k, x)| {
                let modelled = o.contains_key("frames_per_ms");
                (k.ends_with("_ms") && !modelled && x.as_array().is_some_and(|a| !a.is_empty()))
                    || plays_against_the_clock(x)
            }),
            _ => false,
        }
    }

    /// The runner gives a timed experiment the machine to itself, so every experiment that
    /// measures against the clock must say it is timed (and only those).
    #[test]
    fn experiments_that_play_against_the_clock_are_timed() {
        for exp in all() {
            let clock = [Scale::Quick, Scale::Full]
                .iter()
                .any(|&s| plays_against_the_clock(&exp.config(s, 1).unwrap()));
            assert_eq!(exp.timed(), clock, "{}", exp.id());
        }
        let timed = pong_agents::AgentConfig::parse("rollout-dvn:budget=1ms").unwrap();
        let framed = pong_agents::AgentConfig::parse("rollout:budget=5600frames").unwrap();
        let agent = serde_json::json!({"search": [{"label": "x", "agent": timed}]});
        assert!(plays_against_the_clock(&agent));
        assert!(!plays_against_the_clock(
            &serde_json::json!({"a": framed, "time_ms": [], "label": "budget=1ms"})
        ));
    }

    /// The experiments that read a network name it in their config (so its hash covers it).
    /// Whether a config trains general-recipe networks (it has a `recipe` with frames).
    fn trains(v: &serde_json::Value) -> bool {
        match v {
            serde_json::Value::Object(o) => o.iter().any(|(k, x)| {
                (k == "recipe" && x.get("frames").and_then(|f| f.as_u64()) > Some(0)) || trains(x)
            }),
            serde_json::Value::Array(a) => a.iter().any(trains),
            _ => false,
        }
    }

    /// A timed experiment that trains must do it in its pretrain step, beside the other
    /// experiments, not while it has the machine to itself.
    #[test]
    fn timed_experiments_train_in_their_pretrain_step() {
        for exp in all() {
            let quick = exp.config(Scale::Quick, 1).unwrap();
            if exp.timed() && trains(&quick) {
                assert!(exp.pretrains(), "{} trains while timed", exp.id());
            }
            if exp.pretrains() {
                assert!(exp.timed() && trains(&quick), "{}", exp.id());
            }
        }
    }

    #[test]
    fn readers_of_networks_name_them() {
        let named = |id: &str| {
            let exp = all().into_iter().find(|e| e.id() == id).unwrap();
            experiment::models_named(&exp.config(Scale::Full, 1).unwrap())
        };
        assert_eq!(named("fig4.7"), vec!["models/dvn-moderate.safetensors"]);
        assert_eq!(named("fig4.8"), vec!["models/dvn-moderate.safetensors"]);
        assert_eq!(named("stress"), vec!["models/dvn-moderate.safetensors"]);
        assert_eq!(named("fnet"), vec!["models/dvn-best.safetensors"]);
        assert!(named("fig4.3").is_empty());
    }

    #[test]
    fn ids_are_unique_and_needs_come_first() {
        let ids: Vec<&str> = all().iter().map(|e| e.id()).collect();
        for (i, exp) in all().iter().enumerate() {
            assert!(!ids[..i].contains(&exp.id()), "{} twice", exp.id());
            for need in exp.needs() {
                let at = ids.iter().position(|id| id == need).unwrap();
                assert!(at < i, "{} needs {need}, which runs later", exp.id());
            }
        }
    }
}
