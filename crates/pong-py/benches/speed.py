"""Speed of the Python package (a benchmark, not a test): the native vector env stepped from
Python, the single env through ``gymnasium.make`` and its default wrappers (and how much of a
step is Python's), and Stable-Baselines3's DQN on our env against a plain Python env.

    python crates/pong-py/benches/speed.py [--seconds 3] [--sb3-steps 5000]
"""

import argparse
import os
import random
import sys
import time

import gymnasium as gym
import numpy as np
from gymnasium import spaces

import pongsearch


def rate(seconds, work, fn):
    fn()  # warm-up
    done, start = 0, time.perf_counter()
    while time.perf_counter() - start < seconds:
        fn()
        done += work
    return done / (time.perf_counter() - start)


def vector_rate(n, seconds):
    envs = pongsearch.PongVecEnv(n, "small")
    envs.reset(seed=0)
    acts = [np.random.default_rng(i).integers(0, 3, size=n) for i in range(16)]
    k = [0]

    def step():
        envs.step(acts[k[0] % 16])
        k[0] += 1

    core = envs._core

    def core_step():
        core.step(acts[k[0] % 16], False)
        k[0] += 1

    return rate(seconds, n, step), rate(seconds, n, core_step)


def single_rate(seconds):
    env = gym.make("pongsearch/Small-v0")
    env.reset(seed=0)
    actions = np.random.default_rng(0).integers(0, 3, size=4096).tolist()
    k = [0]

    def loop(step, reset):
        def run():
            for a in actions:
                if step(a)[2:4] != (False, False):
                    reset()
        return run

    wrapped = rate(seconds, len(actions), loop(env.step, lambda: env.reset()))
    raw = env.unwrapped
    bare = rate(seconds, len(actions), loop(raw.step, lambda: raw.reset()))
    core = raw._core
    native = rate(seconds, len(actions), loop(core.step, lambda: core.reset(0)))
    del k
    return wrapped, bare, native


class PlainPythonPong(gym.Env):
    """The game of `tests/reference/pong_ref.py` (plain Python) as a Gymnasium env."""

    metadata = {"render_modes": []}

    def __init__(self):
        sys.path.insert(0, os.path.join(os.path.dirname(__file__), "../../../tests/reference"))
        import pong_ref

        self._ref = pong_ref
        self.cfg = pong_ref.load_config("small")
        self.action_space = spaces.Discrete(3)
        self.observation_space = pongsearch.PongEnv("small").observation_space

    def _obs(self):
        b = self.st["balls"][0]
        return np.array([b["x"], b["y"], b["vx"], b["vy"], self.st["rackets"][0]], dtype=np.float32)

    def reset(self, *, seed=None, options=None):
        super().reset(seed=seed)
        r = random.Random(seed)
        ball = dict(x=float(r.randint(5, 375)), y=float(r.randint(5, 90)), vx=float(r.randint(-5, 5)), vy=-float(r.randint(1, 5)))
        self.st = {"balls": [ball], "rackets": [190.0], "hits": 0, "steps": 0}
        return self._obs(), {}

    def step(self, action):
        reward, term, trunc = self._ref.step(self.cfg, self.st, int(action))
        return self._obs(), reward, term, trunc, {}


def sb3_rate(env, steps):
    import torch
    from stable_baselines3 import DQN

    torch.set_num_threads(1)
    model = DQN("MlpPolicy", env, learning_starts=1000, train_freq=4, policy_kwargs={"net_arch": [64]}, seed=0, device="cpu")
    start = time.perf_counter()
    model.learn(total_timesteps=steps)
    return steps / (time.perf_counter() - start)


if __name__ == "__main__":
    p = argparse.ArgumentParser()
    p.add_argument("--seconds", type=float, default=3.0)
    p.add_argument("--sb3-steps", type=int, default=5000)
    args = p.parse_args()
    for n in (64, 1024, 4096):
        py, core = vector_rate(n, args.seconds)
        print(f"vector env, {n} envs: {py / 1e6:.1f} M env-steps/s through PongVecEnv.step, {core / 1e6:.1f} M calling the core directly")
    wrapped, bare, native = single_rate(args.seconds)
    print(f"single env: {wrapped / 1e3:.0f} k steps/s through gymnasium.make, {bare / 1e3:.0f} k PongEnv.step, {native / 1e3:.0f} k the native core")
    print(f"  per step: {1e6 / wrapped:.2f} µs in all, of which {1e6 / wrapped - 1e6 / bare:.2f} µs Gymnasium's wrappers, {1e6 / bare - 1e6 / native:.2f} µs PongEnv's Python, {1e6 / native:.2f} µs the native call")
    if args.sb3_steps:
        ours = sb3_rate(gym.make("pongsearch/Small-v0"), args.sb3_steps)
        plain = sb3_rate(PlainPythonPong(), args.sb3_steps)
        print(f"SB3 DQN: {ours:.0f} steps/s on pongsearch/Small-v0, {plain:.0f} on a plain Python env ({1e6 / ours:.0f} vs {1e6 / plain:.0f} µs a step)")
