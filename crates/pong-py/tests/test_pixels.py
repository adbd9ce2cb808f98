"""Pixel observations: Gymnasium's checker passes on the pixel ids, a stack holds the last
frames, the native vector env gives the single env's pixels, and Stable-Baselines3's DQN with
``CnnPolicy`` steps on them."""

import warnings

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import pongsearch

PIXEL_IDS = ["pongsearch/SmallPixels-v0", "pongsearch/LargePixels-v0", "pongsearch/DoublePixels-v0"]


@pytest.mark.parametrize("env_id", PIXEL_IDS)
def test_check_env_passes_without_warnings_on_pixel_ids(env_id):
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        env = gym.make(env_id).unwrapped
        check_env(env)
    space = env.observation_space
    assert space.dtype == np.uint8 and space.shape[0] == 4
    assert (space.low == 0).all() and (space.high == 255).all()


def test_any_id_takes_obs_type_and_its_settings():
    env = gym.make("pongsearch/Double2BallWindy-v0", obs_type="pixels:scale=2,stack=3").unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env)
    # double: a 480 x 180 box and the 4-pixel floor zone, halved.
    assert env.observation_space.shape == (3, 92, 240)
    with pytest.raises(ValueError, match="scale"):
        pongsearch.PongEnv("small", obs_type="pixels:scale=0")
    with pytest.raises(ValueError, match="obs_type"):
        pongsearch.PongEnv("small", obs_type="rgb")


def test_a_stack_holds_the_last_frames_and_starts_from_the_first():
    env = pongsearch.PongEnv("small", obs_type="pixels:scale=4,stack=3")
    obs, _ = env.reset(seed=7)
    assert obs.shape == (3, 46, 95)
    assert (obs[0] == obs[1]).all() and (obs[1] == obs[2]).all()
    frames = [obs[-1].copy()]
    for _ in range(4):
        obs, *_ = env.step(1)
        assert (obs[:-1] == np.stack(frames[-2:])).all() if len(frames) >= 2 else True
        frames.append(obs[-1].copy())
    assert not (frames[-1] == frames[-2]).all(), "the ball moved"
    # The ball is the brightest thing on the screen.
    assert obs.max() > 160


@pytest.mark.parametrize("config", ["small", "double-windy"])
def test_the_vector_env_gives_the_single_envs_pixels(config):
    n, steps = 3, 400
    vec = pongsearch.PongVecEnv(n, config, obs_type="pixels:scale=3,stack=2", hit_cap=2)
    singles = [pongsearch.PongEnv(config, obs_type="pixels:scale=3,stack=2", hit_cap=2) for _ in range(n)]
    obs, _ = vec.reset(seed=11)
    expected = [s.reset(seed=11 + i)[0] for i, s in enumerate(singles)]
    assert obs.dtype == np.uint8 and obs.shape == (n,) + singles[0].observation_space.shape
    assert all((obs[i] == expected[i]).all() for i in range(n))
    rng = np.random.default_rng(0)
    episodes = [0] * n
    done = [False] * n
    ended = 0
    for _ in range(steps):
        actions = rng.integers(0, vec.single_action_space.n, size=n)
        obs, _, term, trunc, _ = vec.step(actions)
        for i, s in enumerate(singles):
            if done[i]:
                # NEXT_STEP: this step started env i's next episode.
                episodes[i] += 1
                want, _ = s.reset(seed=11 + i + episodes[i] * pongsearch.EPISODE_STRIDE)
                done[i] = False
            else:
                want, _, t, u, _ = s.step(int(actions[i]))
                assert (t, u) == (bool(term[i]), bool(trunc[i]))
                done[i] = t or u
                ended += int(done[i])
            assert (obs[i] == want).all(), (i, episodes[i])
    assert ended > 0, "some episodes ended and restarted"


def test_make_vec_on_a_pixel_id_is_the_native_vector_env():
    envs = gym.make_vec("pongsearch/SmallPixels-v0", num_envs=2)
    assert isinstance(envs.unwrapped, pongsearch.PongVecEnv)
    obs, _ = envs.reset(seed=0)
    assert obs.shape == (2, 4, 46, 95) and obs.dtype == np.uint8
    assert envs.single_observation_space.contains(obs[0])


def test_sb3_dqn_with_a_cnn_policy_steps_on_pixels():
    pytest.importorskip("stable_baselines3")
    torch = pytest.importorskip("torch")
    from stable_baselines3 import DQN

    torch.set_num_threads(1)
    env = gym.make("pongsearch/SmallPixels-v0")
    model = DQN(
        "CnnPolicy",
        env,
        buffer_size=1_000,
        learning_starts=100,
        batch_size=16,
        train_freq=4,
        seed=0,
        verbose=0,
    )
    model.learn(total_timesteps=300)
    obs, _ = env.reset(seed=1)
    action, _ = model.predict(obs, deterministic=True)
    assert env.action_space.contains(int(action))


@pytest.mark.parametrize("config", ["small", "double-windy"])
def test_the_cli_renders_the_pixels_the_env_hands_out(tmp_path, pongsearch_bin, config):
    import subprocess

    obs_type, seed, frames = "pixels:scale=4,stack=3", 9, 400
    out = tmp_path / "obs.npy"
    subprocess.run(
        [pongsearch_bin, "render", "--agent", "oracle", "--env", config, "--seed", str(seed),
         "--frames", str(frames), "--hit-cap", "2", "--obs", obs_type, "--out", str(out)],
        check=True, capture_output=True,
    )
    seen = np.load(out)
    env = pongsearch.PongEnv(config, obs_type=obs_type, hit_cap=2)
    agent = pongsearch.Agent("oracle", env=config)
    assert seen.shape == (frames, *env.observation_space.shape) and seen.dtype == np.uint8
    obs, _ = env.reset(seed=seed)
    episode = 0
    for k in range(frames):
        assert (seen[k] == obs).all(), f"frame {k}"
        obs, _, terminated, truncated, _ = env.step(agent.act(env))
        if terminated or truncated:
            episode += 1
            obs, _ = env.reset(seed=seed + episode)
    assert episode >= 1, "the frames cross an episode's end"


def test_a_pixel_net_from_the_cli_plays_in_python_and_loads_into_torch(tmp_path, pongsearch_bin):
    import subprocess

    cfg = tmp_path / "tiny.toml"
    cfg.write_text("frames = 400\nenvs = 2\nbatch = 4\nreplay = 300\nwarmup = 100\n"
                   "eval_every = 400\neval_episodes = 1\neval_hit_cap = 1\n")
    out = tmp_path / "run"
    subprocess.run(
        [pongsearch_bin, "train", "dvn", "--obs", "pixels:scale=8,stack=2", "--config", str(cfg),
         "--out", str(out), "--json"],
        check=True, capture_output=True,
    )
    model = out / "model.safetensors"
    env = pongsearch.PongEnv("small")
    env.reset(seed=4)
    for spec in ["greedy", "rollout-dvn:horizon=5,budget=4000frames"]:
        agent = pongsearch.Agent(spec, model=model, env="small")
        assert agent.act(env) in range(3)
    with pytest.raises(ValueError, match="does not fit"):
        pongsearch.Agent("greedy", model=model, env="large")
    # Without an env the agent plays the one the net was trained on.
    assert pongsearch.Agent("greedy", model=model).act(env) in range(3)
    torch = pytest.importorskip("torch")
    from pongsearch import torch_io

    seq = torch_io.cnn_to_torch(model)
    assert seq(torch.zeros(1, 2, 23, 47)).shape == (1, 1)
