"""The native vector env, tested against Gymnasium's description of each autoreset mode
(https://farama.org/Vector-Autoreset-Mode) on envs whose episodes end at different steps."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode

import pongsearch

# Episodes that end quickly and at different steps: a slow racket misses most balls.
FAST = {"preset": "small", "racket_speed": 2, "hit_cap": 2}


def _single_episode(seed, actions):
    """What a single env plays from the Rust episode `seed` with `actions` until it ends."""
    env = pongsearch.PongEnv(FAST)
    obs, _ = env.reset(seed=seed)
    out = [(obs, 0.0, False, False)]
    for a in actions:
        obs, r, term, trunc, _ = env.step(a)
        out.append((obs, r, term, trunc))
        if term or trunc:
            break
    return out


def test_make_vec_gives_the_native_vector_env():
    envs = gym.make_vec("pongsearch/Small-v0", num_envs=3)
    assert isinstance(envs, pongsearch.PongVecEnv)
    assert envs.observation_space.shape == (3, 5)
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    envs = gym.make_vec("pongsearch/Small-v0", num_envs=2, autoreset_mode=AutoresetMode.SAME_STEP)
    assert envs.autoreset_mode == AutoresetMode.SAME_STEP


def test_next_step_resets_on_the_step_after_the_end():
    n = 4
    envs = pongsearch.PongVecEnv(n, FAST)
    obs, info = envs.reset(seed=10)
    assert set(info) == {"hits", "_hits", "steps", "_steps"}
    assert (info["hits"] == 0).all() and (info["steps"] == 0).all() and info["_hits"].all()
    rng = np.random.default_rng(0)
    ended = set()
    for _ in range(600):
        obs, rew, term, trunc, info = envs.step(rng.integers(0, 3, size=n))
        # Every env's counts so far; at the step that ends an episode, its final ones.
        for e in range(n):
            state = envs.state(e)
            assert (info["hits"][e], info["steps"][e]) == (state["hits"], state["steps"])
        done = term | trunc
        if not done.any():
            continue
        ended |= set(np.flatnonzero(done).tolist())
        # The next step resets the ended envs: their actions are ignored, rewards 0, flags
        # false, and their observations are the first of their next episodes.
        obs, rew, term, trunc, _ = envs.step(rng.integers(0, 3, size=n))
        for e in np.flatnonzero(done):
            assert rew[e] == 0.0 and not term[e] and not trunc[e]
            seed = envs.episode_seed(int(e))
            np.testing.assert_array_equal(obs[e], pongsearch.PongEnv(FAST).reset(seed=seed)[0])
    assert len(ended) >= 2, "episodes must end during the test"


def test_same_step_resets_at_once_and_keeps_the_final_observation():
    n = 5
    envs = pongsearch.PongVecEnv(n, FAST, autoreset_mode="SameStep")
    envs.reset(seed=20)
    rng = np.random.default_rng(1)
    history = {e: [] for e in range(n)}
    seeds = {e: 20 + e for e in range(n)}
    checked = 0
    for t in range(400):
        actions = rng.integers(0, 3, size=n)
        obs, rew, term, trunc, info = envs.step(actions)
        done = term | trunc
        for e in range(n):
            history[e].append(int(actions[e]))
        if done.any():
            assert set(np.flatnonzero(info["_final_obs"])) == set(np.flatnonzero(done))
            assert info["_final_info"].tolist() == done.tolist()
            for e in np.flatnonzero(done):
                single = pongsearch.PongEnv(FAST)
                single.reset(seed=seeds[e])
                for a in history[e]:
                    *_, single_info = single.step(a)
                assert info["final_info"]["_hits"][e]
                assert info["final_info"]["hits"][e] == single_info["hits"]
                assert info["final_info"]["steps"][e] == single_info["steps"] == len(history[e])
                assert info["hits"][e] == 0, "the next episode has begun"
                played = _single_episode(seeds[e], history[e])
                assert len(played) == len(history[e]) + 1
                final_obs, final_r, final_term, final_trunc = played[-1]
                np.testing.assert_array_equal(info["final_obs"][e], final_obs)
                assert (rew[e], term[e], trunc[e]) == (final_r, final_term, final_trunc)
                # The returned observation is already the next episode's first.
                seeds[e] = envs.episode_seed(int(e))
                np.testing.assert_array_equal(obs[e], pongsearch.PongEnv(FAST).reset(seed=seeds[e])[0])
                history[e] = []
                checked += 1
            for e in np.flatnonzero(~done):
                assert info["final_obs"][e] is None
    assert checked >= 3


def test_disabled_needs_reset_mask_and_refuses_to_step_an_ended_env():
    n = 3
    envs = pongsearch.PongVecEnv(n, FAST, autoreset_mode=AutoresetMode.DISABLED)
    envs.reset(seed=30)
    rng = np.random.default_rng(2)
    for _ in range(400):
        obs, rew, term, trunc, info = envs.step(rng.integers(0, 3, size=n))
        done = term | trunc
        if done.any():
            with pytest.raises(RuntimeError, match="reset_mask"):
                envs.step(rng.integers(0, 3, size=n))
            before = obs.copy()
            obs, info = envs.reset(options={"reset_mask": done})
            for e in range(n):
                if done[e]:
                    seed = envs.episode_seed(e)
                    np.testing.assert_array_equal(obs[e], pongsearch.PongEnv(FAST).reset(seed=seed)[0])
                else:
                    np.testing.assert_array_equal(obs[e], before[e])
            envs.step(rng.integers(0, 3, size=n))
            break
    else:
        pytest.fail("no episode ended")
    for bad, err in [(np.ones(n), TypeError), (np.ones(n + 1, bool), ValueError), (np.zeros(n, bool), ValueError)]:
        with pytest.raises(err):
            envs.reset(options={"reset_mask": bad})


def _trajectories(chunks, steps=300, seed=50):
    """Per-env (obs, reward, flags) of 6 envs run as vector envs of the given sizes."""
    rng = np.random.default_rng(3)
    actions = rng.integers(0, 3, size=(steps, 6))
    out = []
    start = 0
    for size in chunks:
        envs = pongsearch.PongVecEnv(size, FAST, copy=True)
        obs, _ = envs.reset(seed=seed + start)
        rows = [[(obs[i], 0.0, False, False)] for i in range(size)]
        for t in range(steps):
            o, r, te, tr, _ = envs.step(actions[t, start : start + size])
            for i in range(size):
                rows[i].append((o[i], r[i], te[i], tr[i]))
        out += rows
        start += size
    return out


def test_the_same_seeds_give_the_same_trajectories_however_the_envs_are_split():
    whole = _trajectories([6])
    for chunks in ([3, 3], [1, 2, 3], [1] * 6):
        split = _trajectories(chunks)
        for a, b in zip(whole, split):
            for x, y in zip(a, b):
                np.testing.assert_array_equal(x[0], y[0])
                assert x[1:] == y[1:]


def test_a_seed_list_gives_each_env_its_own_episodes():
    envs = pongsearch.PongVecEnv(3, "double")
    obs, _ = envs.reset(seed=[5, 900, 5])
    np.testing.assert_array_equal(obs[0], obs[2])
    np.testing.assert_array_equal(obs[1], pongsearch.PongEnv("double").reset(seed=900)[0])


def test_buffers_are_written_in_place_unless_copy():
    envs = pongsearch.PongVecEnv(2, "small")
    obs, _ = envs.reset(seed=0)
    obs2, rew, term, trunc, _ = envs.step(np.array([0, 2]))
    assert obs2 is obs
    copied = pongsearch.PongVecEnv(2, "small", copy=True)
    a, _ = copied.reset(seed=0)
    b, *_ = copied.step(np.array([0, 2]))
    assert a is not b


def test_windy_vector_envs_play_the_episodes_of_single_envs():
    # The wind to come is each env's own (its episode seed's): the native vector env and
    # single envs with the same seeds play the same windy episodes.
    envs = pongsearch.PongVecEnv(3, "small-windy")
    envs.reset(seed=[10, 11, 12])
    singles = [pongsearch.PongEnv("small-windy") for _ in range(3)]
    for i, env in enumerate(singles):
        env.reset(seed=10 + i)
    live, rng, steps = [True] * 3, np.random.default_rng(0), 0
    while any(live):
        actions = rng.integers(0, 3, size=3)
        obs, reward, terminated, truncated, _ = envs.step(actions)
        for i, env in enumerate(singles):
            if not live[i]:
                continue
            o, r, te, tr, _ = env.step(int(actions[i]))
            np.testing.assert_array_equal(obs[i], o)
            assert (reward[i], terminated[i], truncated[i]) == (r, te, tr)
            live[i] = not (te or tr)
            steps += 1
    assert steps > 30
