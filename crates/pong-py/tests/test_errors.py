"""Bad input raises a Python exception with a clear message, never a crash."""

import gymnasium as gym
import numpy as np
import pytest

import pongsearch


def test_wrong_actions():
    env = gym.make("pongsearch/Small-v0")
    env.reset(seed=0)
    with pytest.raises(ValueError, match="out of range"):
        env.step(3)
    with pytest.raises(ValueError, match="out of range"):
        env.step(-1)
    with pytest.raises(TypeError):
        env.step(1.5)
    envs = pongsearch.PongVecEnv(3, "small")
    envs.reset(seed=0)
    with pytest.raises(ValueError, match="shape"):
        envs.step(np.array([0, 1]))
    with pytest.raises(ValueError, match=r"actions\[1\] = 7"):
        envs.step(np.array([0, 7, 1]))
    with pytest.raises(TypeError, match="integers"):
        envs.step(np.array([0.5, 1.0, 1.0]))


def test_bad_configs():
    with pytest.raises(ValueError, match="tiny"):
        pongsearch.PongEnv("tiny")
    with pytest.raises(ValueError, match="racket_width"):
        gym.make("pongsearch/Pong-v0", config={"preset": "small", "racket_width": 400})
    with pytest.raises(ValueError, match="wdth"):
        pongsearch.PongEnv({"preset": "small", "wdth": 3})
    with pytest.raises(ValueError, match="width"):
        pongsearch.PongEnv({"preset": "small", "width": float("nan")})
    with pytest.raises(ValueError, match="num_envs"):
        pongsearch.PongVecEnv(0, "small")
    with pytest.raises(ValueError, match="seed"):
        pongsearch.PongEnv().reset(seed=2**70)


def test_bad_agents_and_checkpoints(tmp_path):
    with pytest.raises(ValueError, match="alphazero"):
        pongsearch.Agent("alphazero")
    with pytest.raises(ValueError, match="--model|trained network"):
        pongsearch.Agent("greedy")
    bad = tmp_path / "bad.safetensors"
    bad.write_bytes(b"not a checkpoint at all")
    with pytest.raises(ValueError, match="bad.safetensors"):
        pongsearch.Agent("greedy", model=bad)
    with pytest.raises(ValueError):
        pongsearch.Agent("random").act(np.zeros(7, dtype=np.float32))


def test_a_checkpoint_that_does_not_fit(tmp_path):
    run = pongsearch.train_dvn("small", tmp_path / "run", episodes=2, batch=32, replay=500, eval_episodes=1)
    model = f"{run}/model.safetensors"
    with pytest.raises(ValueError, match="does not fit"):
        pongsearch.Agent("greedy", model=model, env="double")
    with pytest.raises(ValueError, match="dqn"):
        pongsearch.Agent("dqn", model=model)
