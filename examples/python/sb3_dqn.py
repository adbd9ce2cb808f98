"""Stable-Baselines3's DQN on ``pongsearch/Small-v0``.

Observations are rescaled to [0, 1] and rewards divided by 100 (the env's are pixels and
±100), γ = 0.99.

    python examples/python/sb3_dqn.py --steps 50000
"""

import argparse

import gymnasium as gym
import numpy as np
from gymnasium.wrappers import RescaleObservation, TransformReward
from stable_baselines3 import DQN

import pongsearch  # noqa: F401


def make_env():
    env = gym.make("pongsearch/Small-v0")
    d = env.observation_space.shape[0]
    env = RescaleObservation(env, np.zeros(d, np.float32), np.ones(d, np.float32))
    return TransformReward(env, lambda r: r / 100.0)


def mean_hits(policy, seeds):
    env = make_env()
    hits = []
    for s in seeds:
        obs, _ = env.reset(seed=s)
        while True:
            obs, _, terminated, truncated, _ = env.step(policy(obs))
            if terminated or truncated:
                hits.append(env.unwrapped.hits)
                break
    return float(np.mean(hits))


def train(steps: int, seed: int = 0) -> DQN:
    model = DQN(
        "MlpPolicy",
        make_env(),
        learning_rate=1e-3,
        buffer_size=50_000,
        learning_starts=1_000,
        batch_size=64,
        train_freq=4,
        target_update_interval=500,
        exploration_fraction=0.2,
        exploration_final_eps=0.02,
        gamma=0.99,
        policy_kwargs={"net_arch": [64]},
        seed=seed,
        device="cpu",
    )
    return model.learn(total_timesteps=steps)


if __name__ == "__main__":
    p = argparse.ArgumentParser()
    p.add_argument("--steps", type=int, default=50_000)
    args = p.parse_args()
    model = train(args.steps)
    seeds = range(10_000, 10_050)
    print(f"SB3 DQN after {args.steps} steps: {mean_hits(lambda o: int(model.predict(o, deterministic=True)[0]), seeds):.2f} mean hits")
