"""DVN training from Python, into the same run directory as ``pongsearch train dvn``."""

from __future__ import annotations

import json
import os
from typing import Any, Optional, Union

from . import _native
from ._config import ConfigLike, config_text


def train_dvn(
    env: ConfigLike = "small",
    out: Optional[Union[str, os.PathLike]] = None,
    *,
    episodes: Optional[int] = None,
    seed: int = 0,
    search: str = "greedy",
    checkpoint_every: int = 20,
    **hyperparameters: Any,
) -> str:
    """Trains a Deep Value Network (thesis algorithm 4) and returns the run directory.

    ``env`` is a preset name, a config dict or a file; ``search`` the acting policy (``greedy``,
    ``rollout-dvn:…``, ``mcts-dvn:…``); other keyword arguments are hyperparameters (``lr``,
    ``batch``, ``hidden``, ``model_based``, … — the fields of a run's ``config.toml``) over the
    thesis table the env gets: 3.3 when it equals preset ``large``, 3.2 otherwise, however it is
    given (``config.toml`` says which, as ``hyperparameters_from``). The directory gets ``model.safetensors`` (best
    weights), ``last.safetensors``, ``metrics.csv``, ``evals.csv``, ``config.toml``, the
    training curve and ``train-state.safetensors``; a run with the same settings already there
    is resumed, and one with other settings is refused (``ValueError``).
    """
    name = env if isinstance(env, str) and env in _native.presets() else "custom"
    if out is None:
        out = os.path.join("runs", f"dvn-{name}-s{seed}")
    hp = dict(hyperparameters)
    hp["seed"] = int(seed)
    if episodes is not None:
        hp["episodes"] = int(episodes)
    return _native.train_dvn(
        config_text(env),
        os.fspath(out),
        json.dumps(hp),
        search=search,
        checkpoint_every=int(checkpoint_every),
        env_name=name,
    )
