"""pongsearch: learning + search on a family of Pong games, with a Rust core.

Three lines to start::

    import gymnasium as gym, pongsearch
    env = gym.make("pongsearch/Small-v0")
    obs, info = env.reset(seed=0)

- Gymnasium ids ``pongsearch/Small-v0``, ``Large-v0``, ``Double-v0``, ``Double2Ball-v0``, the
  windy ones ``SmallWindy-v0``, ``DoubleWindy-v0``, ``Double2BallWindy-v0`` (friction, air
  resistance and stochastic wind), the pixel ones ``SmallPixels-v0``, ``LargePixels-v0``,
  ``DoublePixels-v0`` (``obs_type="pixels"`` on any id), and ``pongsearch/Pong-v0`` with
  ``config={…any EnvConfig field…}``; ``gymnasium.make_vec`` gives
  the native vector env (:class:`PongVecEnv`).
- :class:`Agent`: any AGENT string (``"mcts-dvn:budget=60iters"``), searching in Rust.
- :func:`train_dvn`: a Deep Value Network training run, as ``pongsearch train dvn`` makes it.
- :mod:`pongsearch.torch_io`: checkpoints to and from ``torch.nn.Sequential``.
- Exceptions: :class:`ConfigError` (an env config, pixel spec or training setting),
  :class:`AgentError` (an AGENT string), :class:`CheckpointError` (a network file that is
  damaged or does not fit), :class:`StateError` (a game state), each a ``ValueError``; a file
  that cannot be read raises the ``OSError`` ``open`` would (``FileNotFoundError``, …).
- :mod:`pongsearch.tune`: command-line runs as Ray Tune trials and Ray tasks (the ``tune``
  extra; not imported here).
"""

from gymnasium.envs.registration import register, registry

from . import _native
from ._native import (
    EPISODE_STRIDE,
    AgentError,
    CheckpointError,
    ConfigError,
    StateError,
    __version__,
)
from .agents import Agent
from .envs import PongEnv
from .training import train_dvn
from .vector import PongVecEnv

__all__ = [
    "Agent",
    "AgentError",
    "CheckpointError",
    "ConfigError",
    "EPISODE_STRIDE",
    "PongEnv",
    "PongVecEnv",
    "StateError",
    "__version__",
    "features",
    "presets",
    "train_dvn",
    "values",
]

_IDS = {
    "pongsearch/Small-v0": "small",
    "pongsearch/Large-v0": "large",
    "pongsearch/Double-v0": "double",
    "pongsearch/Double2Ball-v0": "double-2ball",
    "pongsearch/SmallWindy-v0": "small-windy",
    "pongsearch/DoubleWindy-v0": "double-windy",
    "pongsearch/Double2BallWindy-v0": "double-2ball-windy",
}
# Pixel observations (docs/game.md §1.9): the picture, shrunk by 4, the last 4 frames.
_PIXEL_IDS = {
    "pongsearch/SmallPixels-v0": "small",
    "pongsearch/LargePixels-v0": "large",
    "pongsearch/DoublePixels-v0": "double",
}

for _id, _kwargs in [(i, {"config": p}) for i, p in _IDS.items()] + [
    (i, {"config": p, "obs_type": "pixels"}) for i, p in _PIXEL_IDS.items()
]:
    if _id not in registry:
        register(
            id=_id,
            entry_point="pongsearch.envs:PongEnv",
            vector_entry_point="pongsearch.vector:PongVecEnv",
            kwargs=_kwargs,
        )
if "pongsearch/Pong-v0" not in registry:
    register(
        id="pongsearch/Pong-v0",
        entry_point="pongsearch.envs:PongEnv",
        vector_entry_point="pongsearch.vector:PongVecEnv",
    )


def presets() -> list:
    """The names of the preset configs."""
    return list(_native.presets())


def values(model, obs, env=None):
    """The outputs of the checkpoint ``model`` on rows of raw observations ``obs`` of ``env``
    (default: the checkpoint's env), as the Rust agents compute them: ``[n, outputs]``."""
    import json
    import os

    import numpy as np

    from ._config import config_text

    path = os.fspath(model)
    config = json.dumps(json.loads(_native.checkpoint_info(path))["env"]) if env is None else config_text(env)
    return _native.values(path, config, np.ascontiguousarray(obs, dtype=np.float32))


def features(obs, env="small", name="obs"):
    """The raw input features ``name`` (``obs``, ``landing``) of rows of observations of ``env``."""
    import numpy as np

    from ._config import config_text

    return _native.features(config_text(env), np.ascontiguousarray(obs, dtype=np.float32), name)
