"""Agents from Python: any AGENT string of the command line (``random``, ``oracle``,
``greedy``, ``dqn``, ``rollout``, ``rollout-dvn``, ``mcts``, ``mcts-dvn``, ``gumbel``,
``gumbel-dvn`` with their options), searching in Rust."""

from __future__ import annotations

import json
import os
from typing import Any, Optional, Union

import numpy as np

from . import _native
from ._config import ConfigLike, config_text
from ._nocopy import NoCopy

# Search agents without a budget of their own think this many simulated frames a move: about
# what the thesis's 10 ms of Python bought, and the same on every machine (a time budget is
# not reproducible).
DEFAULT_FRAMES = 5600
_SEARCHES = ("rollout", "rollout-dvn", "mcts", "mcts-dvn", "gumbel", "gumbel-dvn")


def _with_default_budget(spec: str) -> str:
    """``spec`` with ``budget=5600frames`` if it names a search and gives no budget."""
    name, _, opts = spec.strip().partition(":")
    keys = [kv.split("=", 1)[0].strip() for kv in opts.split(",") if kv.strip()]
    if name.strip() not in _SEARCHES or "budget" in keys:
        return spec
    return f"{name}:{opts + ',' if opts.strip() else ''}budget={DEFAULT_FRAMES}frames"


def _model_env(model: str) -> str:
    """The env a checkpoint or a pixel net's CNN file was trained on, as JSON."""
    try:
        meta = _native.cnn_info(model)
    except ValueError:
        return json.dumps(json.loads(_native.checkpoint_info(model))["env"])
    if "env" not in meta:
        raise _native.CheckpointError(f"{model}: the CNN file names no env; pass env=…")
    return meta["env"]


def _env_config(env: Any, model: Optional[str]) -> str:
    """The config the agent plays: given, taken from an env, or the model's own."""
    if env is None:
        if model is None:
            return "small"
        return _model_env(model)
    inner = getattr(env, "unwrapped", env)
    if hasattr(inner, "_core") and hasattr(inner, "config"):
        return json.dumps(inner.config)
    return config_text(env)


class Agent(NoCopy):
    """An agent of an AGENT string, e.g. ``Agent("mcts-dvn:budget=60iters", model="model.safetensors")``.

    ``env`` is the game it plays: a preset name, a config dict, a ``PongEnv`` (or a wrapper of
    one), or ``None`` for the model's own env (``small`` without a model). ``model`` is a value
    or Q network checkpoint (or the CNN file of a pixel value net), ``fnet`` a fail-state
    network (for ``prune=…``). A search without ``budget=…`` thinks ``DEFAULT_FRAMES``
    simulated frames a move (network evaluations charged), so that its play is reproducible;
    give ``budget=10ms`` for the command line's real-time default.
    """

    _remake = "make another with Agent(spec, model=…, env=…)"

    def __init__(
        self,
        spec: str,
        model: Optional[Union[str, os.PathLike]] = None,
        env: Any = None,
        fnet: Optional[Union[str, os.PathLike]] = None,
        seed: int = 0,
    ):
        model = None if model is None else os.fspath(model)
        fnet = None if fnet is None else os.fspath(fnet)
        self._config = _env_config(env, model)
        self._core = _native.NativeAgent(_with_default_budget(spec), self._config, model, fnet)
        self._core.reset(int(seed))

    @property
    def spec(self) -> str:
        """The AGENT string, normalised."""
        return self._core.spec

    @property
    def sim_frames(self) -> int:
        """Frames its search simulated since the last ``reset``."""
        return self._core.sim_frames

    @property
    def net_evals(self) -> int:
        """States its networks evaluated since the last ``reset``."""
        return self._core.net_evals

    @property
    def work(self) -> int:
        """Its decisions' work since the last ``reset``, in frames: simulated frames plus every
        network evaluation at its cost in frames (what a frame budget is spent by)."""
        return self._core.work

    def reset(self, seed: int) -> None:
        """Starts an episode: the agent's own randomness reseeded from ``seed`` (as in Rust)."""
        self._core.reset(int(seed))

    def act(self, obs_or_state: Any) -> int:
        """The joint action for an observation (a numpy array), an exact state (a dict, as
        ``PongEnv.state`` gives it) or a ``PongEnv`` (its exact state)."""
        x = obs_or_state
        if hasattr(x, "num_envs"):
            raise TypeError(
                "Agent.act takes one env's observation, state or PongEnv, not a vector env: "
                "call it on each row of the vector env's observations"
            )
        inner = getattr(x, "unwrapped", None)
        if inner is not None and hasattr(inner, "_core") and hasattr(inner, "state"):
            return self._core.act_state_json(json.dumps(inner.state))
        if isinstance(x, dict):
            return self._core.act_state_json(json.dumps(x))
        obs = np.ascontiguousarray(x, dtype=np.float32)
        if obs.ndim != 1:
            raise ValueError(f"an observation is one row of values, got shape {obs.shape}")
        if not np.isfinite(obs).all():
            raise ValueError("the observation has NaN or infinite values")
        return self._core.act_obs(obs)
