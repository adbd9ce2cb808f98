"""Stable-Baselines3's DQN trains on Small-v0 and beats the random policy on held-out seeds.

Budget: 20 000 env steps, observations rescaled to [0, 1], rewards / 100, γ = 0.99 (45 s on
this project's 2-core machine on a slow day). When written it reached 0.80 mean hits on seeds
10 000…10 019 against random's 0.20 (with 30 000 steps the same run fell back to 0.25: DQN is
not steady here, which is why the comparison is against random play)."""

import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")
torch = pytest.importorskip("torch")

# The example's environment and scoring, so that the test checks what the example runs.
sys.path.insert(0, str(Path(__file__).resolve().parents[3] / "examples" / "python"))
from sb3_dqn import mean_hits as _mean_hits, train as _train  # noqa: E402


def test_sb3_dqn_beats_random():
    torch.set_num_threads(1)
    model = _train(20_000, seed=0)
    seeds = range(10_000, 10_020)
    rng = np.random.default_rng(0)
    random_hits = _mean_hits(lambda obs: int(rng.integers(0, 3)), seeds)
    dqn_hits = _mean_hits(lambda obs: int(model.predict(obs, deterministic=True)[0]), seeds)
    assert dqn_hits > random_hits + 0.3, (dqn_hits, random_hits)
