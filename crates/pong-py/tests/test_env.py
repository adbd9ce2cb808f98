"""The single env: Gymnasium's checker passes without a warning, and play equals the Rust
`pongsearch simulate` value for value."""

import json
import subprocess
import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import pongsearch

PRESET_IDS = [
    "pongsearch/Small-v0",
    "pongsearch/Large-v0",
    "pongsearch/Double-v0",
    "pongsearch/Double2Ball-v0",
    "pongsearch/SmallWindy-v0",
    "pongsearch/DoubleWindy-v0",
    "pongsearch/Double2BallWindy-v0",
]

# Non-preset configs: non-integer sizes and speeds, three rackets, three balls.
OTHER_CONFIGS = [
    {"preset": "small", "racket_speed": 6.5, "width": 400.5, "vy_range": [1, 7]},
    {"preset": "double", "rackets": 3, "width": 700, "racket_width": 60},
    {"preset": "double-2ball", "balls": 3, "ball_radius": 3.25, "vx_range": [-4, 6], "hit_cap": 40},
]


@pytest.mark.parametrize("env_id", PRESET_IDS)
def test_check_env_passes_without_warnings_on_presets(env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make(env_id).unwrapped)


@pytest.mark.parametrize("config", OTHER_CONFIGS)
def test_check_env_passes_without_warnings_on_other_configs(config):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(gym.make("pongsearch/Pong-v0", config=config).unwrapped)


def test_rgb_array_is_the_rendered_picture():
    env = gym.make("pongsearch/Small-v0", render_mode="rgb_array")
    env.reset(seed=3)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.shape == (184, 380, 3)
    # The red floor zone along the bottom.
    assert tuple(frame[-1, 100]) == (214, 39, 40)


def _simulate(binary, config, seed, actions):
    request = {"config": config, "seed": seed, "actions": actions}
    out = subprocess.run(
        [binary, "simulate"], input=json.dumps(request), capture_output=True, text=True, check=True
    )
    return [json.loads(line) for line in out.stdout.splitlines()]


def _obs_of(state):
    obs = []
    for b in state["balls"]:
        obs += [b["x"], b["y"], b["vx"], b["vy"]]
    return np.asarray(obs + state["rackets"], dtype=np.float32)


@pytest.mark.parametrize("env_id", PRESET_IDS)
def test_python_play_equals_rust_simulate(pongsearch_bin, env_id):
    env = gym.make(env_id)
    preset = env.unwrapped.config
    rng = np.random.default_rng(11)
    steps, seed = 0, 100
    while steps < 1000:
        obs, _ = env.reset(seed=seed)
        actions = rng.integers(0, env.action_space.n, size=1000 - steps).tolist()
        lines = _simulate(pongsearch_bin, preset, seed, actions)
        for a, line in zip(actions, lines):
            obs, reward, terminated, truncated, _ = env.step(a)
            steps += 1
            assert reward == line["reward"]
            assert (terminated, truncated) == (line["terminated"], line["truncated"])
            np.testing.assert_array_equal(obs, _obs_of(line["state"]))
            assert env.unwrapped.state == line["state"]
            if terminated or truncated:
                break
        seed += 1


def test_reset_with_a_seed_is_that_rust_episode_and_np_random_seeds_the_rest():
    env = pongsearch.PongEnv("double-2ball")
    a, _ = env.reset(seed=7)
    b, _ = env.reset(seed=7)
    np.testing.assert_array_equal(a, b)
    assert env.episode_seed == 7
    env.reset(seed=5)
    first = [env.reset()[0] for _ in range(3)]
    env.reset(seed=5)
    again = [env.reset()[0] for _ in range(3)]
    for x, y in zip(first, again):
        np.testing.assert_array_equal(x, y)


def test_info_has_the_hits_and_steps_so_far():
    env = pongsearch.PongEnv("small")
    _, info = env.reset(seed=4)
    assert info == {"hits": 0, "steps": 0}
    oracle = pongsearch.Agent("oracle", env="small")
    hits = 0
    for t in range(1, 400):
        _, r, term, trunc, info = env.step(oracle.act(env))
        hits += int(r >= 100)
        assert info == {"hits": hits, "steps": t}
        if term or trunc:
            break
    assert hits > 0
