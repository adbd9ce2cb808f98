"""What a new user tripped over, each fixed: copies and pickles refused clearly instead of
sharing a game, NaN observations and vector envs refused by ``Agent.act``, a reproducible
default budget for search agents, and a bound on ``num_envs`` with allocation failures as
``MemoryError``."""

import copy
import pickle
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

import pongsearch


def _objects():
    return [
        pongsearch.PongEnv("small"),
        pongsearch.PongVecEnv(2, "small"),
        pongsearch.Agent("oracle"),
    ]


@pytest.mark.parametrize("how", [copy.copy, copy.deepcopy, pickle.dumps])
def test_copies_and_pickles_are_refused_saying_how_to_make_another(how):
    for obj in _objects():
        with pytest.raises(TypeError, match="cannot be .*construct|cannot be .*make another"):
            how(obj)
    # Through Gymnasium's wrappers too.
    with pytest.raises(TypeError, match="cannot be"):
        copy.deepcopy(gym.make("pongsearch/Small-v0"))


def test_an_env_is_never_shared_by_a_copy():
    env = pongsearch.PongEnv("small")
    env.reset(seed=1)
    with pytest.raises(TypeError):
        copy.copy(env)
    env.step(0)  # the original still works


def test_nan_and_infinite_observations_are_refused():
    env = pongsearch.PongEnv("small")
    obs, _ = env.reset(seed=0)
    agent = pongsearch.Agent("oracle")
    assert agent.act(obs) in range(3)
    for bad in (np.nan, np.inf, -np.inf):
        x = obs.copy()
        x[1] = bad
        with pytest.raises(ValueError, match="NaN or infinite"):
            agent.act(x)


def test_act_on_a_vector_env_says_what_to_pass():
    vec = pongsearch.PongVecEnv(3, "small")
    obs, _ = vec.reset(seed=0)
    agent = pongsearch.Agent("oracle")
    with pytest.raises(TypeError, match="vector env"):
        agent.act(vec)
    assert [agent.act(row) for row in obs] == [agent.act(row) for row in obs]


def test_search_agents_default_to_a_frame_budget_and_decide_reproducibly():
    a, b = pongsearch.Agent("rollout"), pongsearch.Agent("rollout")
    assert "budget=5600frames" in a.spec
    # Asked for, the command line's default (10 ms of real time, which the canonical string
    # leaves out) is kept.
    assert pongsearch.Agent("rollout:budget=10ms").spec == "rollout"
    assert "budget=60iters" in pongsearch.Agent("mcts:budget=60iters").spec
    env = pongsearch.PongEnv("small")
    env.reset(seed=3)
    moves = []
    for _ in range(40):
        x, y = a.act(env), b.act(env)
        moves.append((x, y))
        env.step(x)
    assert all(x == y for x, y in moves)
    assert a.sim_frames == b.sim_frames and a.work <= 40 * 5600


def test_num_envs_is_bounded_and_a_failed_allocation_is_a_memory_error():
    with pytest.raises(ValueError, match="num_envs"):
        pongsearch.PongVecEnv(10**7, "small")
    # Under an address-space limit, a vector env too big for it raises MemoryError instead of
    # aborting the interpreter.
    code = (
        "import resource, pongsearch\n"
        "resource.setrlimit(resource.RLIMIT_AS, (3 << 30, 3 << 30))\n"
        "try:\n"
        "    pongsearch.PongVecEnv(1 << 20, 'small', obs_type='pixels')\n"
        "except MemoryError as e:\n"
        "    print('MemoryError', e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.startswith("MemoryError"), out.stdout + out.stderr


def test_the_renders_episode_counter_counts_episodes():
    env = pongsearch.PongEnv("small", render_mode="rgb_array")
    env.reset(seed=5)
    first = env.render()
    env.reset(seed=5)
    second = env.render()
    # The same state, drawn with episode 2 instead of 1: only the counters differ.
    assert first.shape == second.shape and (first != second).any()
    differs = np.argwhere((first != second).any(axis=2))
    assert differs[:, 0].max() < 20, "only the counters' rows change"


def test_one_agent_used_from_two_threads_takes_turns():
    import threading

    agent = pongsearch.Agent("rollout:budget=3000frames")
    obs, _ = pongsearch.PongEnv("small").reset(seed=0)
    errors, moves = [], []

    def play():
        try:
            for _ in range(60):
                moves.append(agent.act(obs))
        except Exception as e:  # noqa: BLE001 - the test reports any
            errors.append(e)

    threads = [threading.Thread(target=play) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    assert len(moves) == 120 and set(moves) <= {0, 1, 2}


def test_ctrl_c_stops_train_dvn_after_its_episode_with_the_checkpoint_written(tmp_path):
    import signal
    import time

    out = tmp_path / "run"
    # Python's own Ctrl-C handler, as in a terminal: a child inherits an ignored SIGINT from
    # its parent (some test runners and libraries ignore it), and then Python installs none.
    code = (
        "import signal\n"
        "signal.signal(signal.SIGINT, signal.default_int_handler)\n"
        "import pongsearch\n"
        f"pongsearch.train_dvn('small', {str(out)!r}, episodes=100000, checkpoint_every=1)\n"
    )
    proc = subprocess.Popen([sys.executable, "-c", code], stderr=subprocess.PIPE, text=True)
    # Wait until it trains (its first episode's checkpoint is written), then press Ctrl-C.
    state = out / "train-state.safetensors"
    for _ in range(1200):
        if state.exists() or proc.poll() is not None:
            break
        time.sleep(0.1)
    assert state.exists(), "the run never wrote its first checkpoint"
    proc.send_signal(signal.SIGINT)
    # 100 000 episodes take an hour: stopping at all shows the signal was seen.
    _, err = proc.communicate(timeout=120)
    assert "KeyboardInterrupt" in err, err
    assert (out / "train-state.safetensors").exists()
