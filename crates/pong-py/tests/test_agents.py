"""Agents from Python search in Rust, from an observation, an exact state or an env."""

import numpy as np

import pongsearch


def _play(agent, env_name, seed, episodes=3):
    env = pongsearch.PongEnv(env_name)
    hits = []
    for k in range(episodes):
        env.reset(seed=seed + k)
        agent.reset(seed + k)
        while True:
            _, _, term, trunc, _ = env.step(agent.act(env))
            if term or trunc:
                hits.append(env.hits)
                break
    return hits


def test_the_oracle_and_search_play_well_and_reproducibly():
    assert _play(pongsearch.Agent("oracle"), "small", 0) == [15, 15, 15]
    rr = pongsearch.Agent("rollout:horizon=30,budget=3000frames,crn=true")
    a = _play(rr, "small", 7)
    b = _play(pongsearch.Agent("rollout:horizon=30,budget=3000frames,crn=true"), "small", 7)
    assert a == b
    assert np.mean(a) > np.mean(_play(pongsearch.Agent("random"), "small", 7))


def test_observation_state_and_env_give_the_same_action():
    env = pongsearch.PongEnv("double")
    obs, _ = env.reset(seed=4)
    acts = []
    for x in (obs, env.state, env):
        agent = pongsearch.Agent("mcts:budget=200iters", env="double", seed=1)
        acts.append(agent.act(x))
    assert len(set(acts)) == 1


def test_an_agent_reports_the_work_of_its_decisions_within_its_budget():
    env = pongsearch.PongEnv("small")
    env.reset(seed=2)
    agent = pongsearch.Agent("rollout:horizon=20,budget=50frames")
    agent.reset(2)
    agent.act(env)
    # No network: the work is the frames, at most the budget.
    assert 0 < agent.sim_frames == agent.work <= 50
    assert agent.net_evals == 0
