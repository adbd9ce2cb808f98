"""Checkpoints between Rust and PyTorch.

A pongsearch checkpoint is a safetensors file with ``layers.{l}.weight`` (``[out, in]``, as
``torch.nn.Linear.weight``) and ``layers.{l}.bias``, ReLU between layers, a linear (``dvn``,
``dqn``) or sigmoid (``fnet``) output, and metadata that says what the inputs are: the
observation (or the features named by ``features``) min-max scaled with ``obs_lo`` / ``obs_hi``.
:func:`to_torch` gives a ``torch.nn.Sequential`` that takes raw observations (a
:class:`MinMax` layer first) and matches the Rust outputs; :func:`from_torch` writes a
Sequential of that layout back as a checkpoint the Rust agents load.

The same by hand, in five lines::

    from safetensors import safe_open
    f = safe_open("model.safetensors", "pt"); meta = f.metadata()
    n = len([k for k in f.keys() if k.endswith(".weight")])
    layers = [torch.nn.Linear(*f.get_tensor(f"layers.{l}.weight").T.shape) for l in range(n)]
    # copy weight/bias into each layer, put ReLU between them; scale inputs by obs_lo/obs_hi
"""

from __future__ import annotations

import json
import os
from typing import Any, Optional, Union

import torch
from safetensors import safe_open
from safetensors.torch import save_file

from . import _native
from ._config import ConfigLike, config_text


class MinMax(torch.nn.Module):
    """``(x - lo) / (hi - lo)``, 0 where ``hi == lo``: a checkpoint's input scaling."""

    def __init__(self, lo: torch.Tensor, hi: torch.Tensor):
        super().__init__()
        span = hi - lo
        inv = torch.where(span > 0, 1.0 / torch.where(span > 0, span, torch.ones_like(span)), torch.zeros_like(span))
        self.register_buffer("lo", lo.clone())
        self.register_buffer("inv_span", inv.to(lo.dtype))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        return (x - self.lo) * self.inv_span


def to_torch(path: Union[str, os.PathLike], scaled_inputs: bool = False) -> torch.nn.Sequential:
    """The checkpoint at ``path`` as a ``torch.nn.Sequential`` (float32). It takes raw inputs
    (observations, or the features the checkpoint reads) unless ``scaled_inputs``."""
    path = os.fspath(path)
    info = json.loads(_native.checkpoint_info(path))
    shape = info["shape"]
    widths = [shape["input"], *shape["hidden"], shape["output"]]
    modules: list = []
    if not scaled_inputs:
        modules.append(MinMax(torch.tensor(info["obs_lo"]), torch.tensor(info["obs_hi"])))
    with safe_open(path, "pt") as f:
        for l in range(len(widths) - 1):
            lin = torch.nn.Linear(widths[l], widths[l + 1])
            with torch.no_grad():
                lin.weight.copy_(f.get_tensor(f"layers.{l}.weight"))
                lin.bias.copy_(f.get_tensor(f"layers.{l}.bias"))
            modules.append(lin)
            if l + 2 < len(widths):
                modules.append(torch.nn.ReLU())
    if shape["out"] == "sigmoid":
        modules.append(torch.nn.Sigmoid())
    return torch.nn.Sequential(*modules)


def from_torch(
    model: torch.nn.Sequential,
    path: Union[str, os.PathLike],
    env: ConfigLike = "small",
    kind: str = "dvn",
    features: str = "obs",
    extra: Optional[dict] = None,
) -> None:
    """Writes ``model`` — ``[MinMax,] Linear, ReLU, …, Linear[, Sigmoid]`` — as a pongsearch
    checkpoint of ``kind`` (``dvn``, ``dqn``, ``fnet``) for ``env``. Without a leading
    :class:`MinMax`, inputs are taken to be scaled with the env's observation bounds."""
    layers = [m for m in model if isinstance(m, torch.nn.Linear)]
    scale = next((m for m in model if isinstance(m, MinMax)), None)
    sigmoid = any(isinstance(m, torch.nn.Sigmoid) for m in model)
    for m in model:
        if not isinstance(m, (torch.nn.Linear, torch.nn.ReLU, torch.nn.Sigmoid, MinMax)):
            raise ValueError(f"cannot write a {type(m).__name__} layer: Linear, ReLU, Sigmoid, MinMax only")
    if not layers:
        raise ValueError("the model has no Linear layer")
    config = json.loads(_native.NativeEnv(config_text(env)).config_json)
    if scale is not None:
        lo = scale.lo.tolist()
        span = scale.inv_span
        hi = [a + (1.0 / s if s > 0 else 0.0) for a, s in zip(lo, span.tolist())]
    else:
        lo, hi = _native.feature_bounds(config_text(env), features)
    tensors = {}
    for l, lin in enumerate(layers):
        tensors[f"layers.{l}.weight"] = lin.weight.detach().to(torch.float32).contiguous().cpu()
        tensors[f"layers.{l}.bias"] = lin.bias.detach().to(torch.float32).contiguous().cpu()
    shape = {
        "input": layers[0].in_features,
        "hidden": [lin.out_features for lin in layers[:-1]],
        "output": layers[-1].out_features,
        "out": "sigmoid" if sigmoid else "linear",
    }
    meta = {
        "format": "pongsearch-mlp/1",
        "kind": kind,
        "shape": json.dumps(shape),
        "env": json.dumps(config),
        "obs_lo": json.dumps([float(v) for v in lo]),
        "obs_hi": json.dumps([float(v) for v in hi]),
        "hyperparameters": "{}",
        "features": features,
        "which": "torch",
    }
    meta.update({k: str(v) for k, v in (extra or {}).items()})
    save_file(tensors, os.fspath(path), metadata=meta)
