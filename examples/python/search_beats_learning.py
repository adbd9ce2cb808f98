"""Our search against two learners at a fixed budget.

Each learner (SB3's DQN and the CleanRL-style DQN) trains for the same number of env steps;
the search agent trains not at all and gets a fixed 300 simulated frames a decision (random
rollouts, D = 20, common random numbers). All play the same held-out episodes.

    python examples/python/search_beats_learning.py --steps 30000
"""

import argparse
import os
import sys

import numpy as np

import pongsearch

sys.path.insert(0, os.path.dirname(__file__))
import cleanrl_dqn  # noqa: E402
import sb3_dqn  # noqa: E402


def search_hits(spec, seeds):
    env = pongsearch.PongEnv("small")
    agent = pongsearch.Agent(spec, env=env)
    hits = []
    for s in seeds:
        env.reset(seed=s)
        agent.reset(s)
        while True:
            _, _, terminated, truncated, _ = env.step(agent.act(env))
            if terminated or truncated:
                hits.append(env.hits)
                break
    return float(np.mean(hits))


if __name__ == "__main__":
    p = argparse.ArgumentParser()
    p.add_argument("--steps", type=int, default=30_000)
    args = p.parse_args()
    seeds = range(10_000, 10_030)
    sb3 = sb3_dqn.train(args.steps)
    sb3_hits = sb3_dqn.mean_hits(lambda o: int(sb3.predict(o, deterministic=True)[0]), seeds)
    q = cleanrl_dqn.main(["--total-timesteps", str(args.steps)])
    clean_hits = cleanrl_dqn.mean_hits(q, seeds)
    spec = "rollout:horizon=20,budget=300frames,crn=true"
    ours = search_hits(spec, seeds)
    print(f"SB3 DQN ({args.steps} steps):     {sb3_hits:.2f} mean hits")
    print(f"CleanRL DQN ({args.steps} steps): {clean_hits:.2f} mean hits")
    print(f"{spec} (no training): {ours:.2f} mean hits")
