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


def test_each_kind_of_bad_input_has_its_exception_in_python_terms(tmp_path):
    with pytest.raises(pongsearch.ConfigError, match="tiny"):
        pongsearch.PongEnv("tiny")
    with pytest.raises(pongsearch.ConfigError, match="wdth") as e:
        pongsearch.PongEnv({"preset": "small", "wdth": 3})
    assert "line 1 column" not in str(e.value)  # the JSON the dict went through is not the caller's
    with pytest.raises(pongsearch.ConfigError, match="scale"):
        pongsearch.PongEnv("small", obs_type="pixels:scale=0")
    with pytest.raises(pongsearch.AgentError, match="alphazero"):
        pongsearch.Agent("alphazero")
    with pytest.raises(pongsearch.AgentError, match="pass model=PATH") as e:
        pongsearch.Agent("greedy")
    assert "--model" not in str(e.value)
    bad = tmp_path / "bad.safetensors"
    bad.write_bytes(b"not a checkpoint at all")
    with pytest.raises(pongsearch.CheckpointError, match="bad.safetensors"):
        pongsearch.Agent("greedy", model=bad)
    env = pongsearch.PongEnv("small")
    env.reset(seed=0)
    state = env.state
    state["rackets"] = state["rackets"] * 3  # small has one racket
    with pytest.raises(pongsearch.StateError):
        env.state = state
    for err in (pongsearch.ConfigError, pongsearch.AgentError, pongsearch.CheckpointError, pongsearch.StateError):
        assert issubclass(err, ValueError)


def test_a_missing_file_is_the_os_error_open_raises(tmp_path):
    missing = tmp_path / "missing.safetensors"
    with pytest.raises(FileNotFoundError) as e:
        pongsearch.Agent("greedy", model=missing)
    assert e.value.filename == str(missing) and e.value.errno == 2
    with pytest.raises(FileNotFoundError):
        pongsearch.PongEnv(str(tmp_path / "missing.toml"))
    with pytest.raises(FileNotFoundError):
        pongsearch.values(missing, np.zeros((1, 7), dtype=np.float32), env="small")
