"""The wheel of scripts/build-wheel installs and works where there is no Rust toolchain.

The wheel is given by ``PONGSEARCH_WHEEL`` (scripts/test-all builds it); without it the test is
skipped. It is installed into a fresh virtual environment by pip with a ``PATH`` that holds no
``cargo`` and no ``rustc`` and with binary packages only (nothing may be compiled), then used
from a directory outside the checkout: Gymnasium's ``check_env``, a vector-env step, a search
agent, and the ``pongsearch`` command the wheel carries.
"""

import os
import shutil
import subprocess
import venv
from pathlib import Path

import pytest

WHEEL = os.environ.get("PONGSEARCH_WHEEL")

USE = r"""
import warnings
warnings.simplefilter("error")
import gymnasium as gym, numpy as np, pongsearch, pongsearch.tune
from gymnasium.utils.env_checker import check_env
assert "site-packages" in pongsearch.__file__, pongsearch.__file__
for env_id in ("pongsearch/Small-v0", "pongsearch/Double2Ball-v0", "pongsearch/SmallPixels-v0"):
    check_env(gym.make(env_id).unwrapped)
envs = gym.make_vec("pongsearch/Small-v0", num_envs=8)
obs, _ = envs.reset(seed=3)
obs, rew, term, trunc, info = envs.step(np.ones(8, dtype=np.int64))
assert obs.shape[0] == 8 and np.isfinite(obs).all()
agent = pongsearch.Agent("rollout:budget=300frames")
env = gym.make("pongsearch/Small-v0")
env.reset(seed=0)
assert env.action_space.contains(agent.act(env))
print(pongsearch.tune.find_binary())
"""


def rustless_path():
    """This machine's ``PATH`` without every directory that holds ``cargo`` or ``rustc``."""
    keep = []
    for d in os.environ.get("PATH", "").split(os.pathsep):
        if d and not any(os.path.exists(os.path.join(d, tool)) for tool in ("cargo", "rustc")):
            keep.append(d)
    return os.pathsep.join(keep)


@pytest.mark.skipif(not WHEEL, reason="PONGSEARCH_WHEEL names no wheel (scripts/build-wheel)")
def test_the_wheel_installs_and_runs_without_rust(tmp_path):
    wheel = Path(WHEEL).resolve()
    assert wheel.suffix == ".whl" and "abi3" in wheel.name, wheel.name
    env_dir = tmp_path / "venv"
    venv.create(env_dir, with_pip=True)
    bindir = env_dir / "bin"
    path = os.pathsep.join([str(bindir), rustless_path()])
    assert shutil.which("cargo", path=path) is None and shutil.which("rustc", path=path) is None
    env = {k: v for k, v in os.environ.items() if not k.startswith(("CARGO", "RUSTUP", "PONGSEARCH"))}
    env.update(PATH=path, PIP_DISABLE_PIP_VERSION_CHECK="1")
    env.pop("VIRTUAL_ENV", None)
    run = lambda *args: subprocess.run(  # noqa: E731
        args, cwd=tmp_path, env=env, check=True, capture_output=True, text=True
    )
    run(str(bindir / "python"), "-m", "pip", "install", "-q", "--only-binary=:all:", str(wheel))

    used = run(str(bindir / "python"), "-c", USE)
    binary = used.stdout.strip().splitlines()[-1]
    assert binary.startswith(str(env_dir)), binary  # the wheel's own, not this checkout's

    version = run(str(bindir / "pongsearch"), "--version").stdout
    assert version.startswith("pongsearch "), version
    played = run(
        str(bindir / "pongsearch"), "eval", "--env", "small", "--agent", "oracle",
        "--episodes", "2", "--json",
    ).stdout  # fmt: skip
    assert '"mean_hits"' in played.splitlines()[-1], played
