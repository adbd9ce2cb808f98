"""Stable-Baselines3's DQN trains on Small-v0 and beats the random policy on held-out seeds.

Budget: 20 000 env steps, observations rescaled to [0, 1], rewards / 100, γ = 0.99 (45 s on
this project's 2-core machine on a slow day). When written it reached 0.80 mean hits on seeds
10 000…10 019 against random's 0.20 (with 30 000 steps the same run fell back to 0.25: DQN is
not steady here, which is why the comparison is against random play)."""

import gymnasium as gym
import numpy as np
import pytest

sb3 = pytest.importorskip("stable_baselines3")
torch = pytest.importorskip("torch")

from gymnasium.wrappers import RescaleObservation, TransformReward  # noqa: E402

import pongsearch  # noqa: E402,F401


def _make():
    env = gym.make("pongsearch/Small-v0")
    env = RescaleObservation(env, np.zeros(5, np.float32), np.ones(5, np.float32))
    return TransformReward(env, lambda r: r / 100.0)


def _mean_hits(policy, seeds):
    env = _make()
    hits = []
    for s in seeds:
        obs, _ = env.reset(seed=s)
        while True:
            obs, _, term, trunc, _ = env.step(policy(obs))
            if term or trunc:
                hits.append(env.unwrapped.hits)
                break
    return float(np.mean(hits))


def test_sb3_dqn_beats_random():
    torch.set_num_threads(1)
    model = sb3.DQN(
        "MlpPolicy",
        _make(),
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
        seed=0,
        device="cpu",
    )
    model.learn(total_timesteps=20_000)
    seeds = range(10_000, 10_020)
    rng = np.random.default_rng(0)
    random_hits = _mean_hits(lambda obs: int(rng.integers(0, 3)), seeds)
    dqn_hits = _mean_hits(lambda obs: int(model.predict(obs, deterministic=True)[0]), seeds)
    assert dqn_hits > random_hits + 0.3, (dqn_hits, random_hits)
