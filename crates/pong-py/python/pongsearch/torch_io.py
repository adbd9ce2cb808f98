"""Checkpoints between Rust and PyTorch.

A pongsearch checkpoint is a safetensors file with ``layers.{l}.weight`` (``[out, in]``, as
``torch.nn.Linear.weight``) and ``layers.{l}.bias``, ReLU between layers, a linear (``dvn``,
``dqn``) or sigmoid (``fnet``) output, and metadata that says what the inputs are: the
observation (or the features named by ``features``) min-max scaled with ``obs_lo`` / ``obs_hi``.
:func:`to_torch` gives a ``torch.nn.Sequential`` that takes raw observations (a
:class:`MinMax` layer first) and matches the Rust outputs; :func:`from_torch` writes a
Sequential of that layout back as a checkpoint the Rust agents load.

A convolutional net for pixel observations (``pongsearch-cnn/1``) is stored under the names
of ``torch.nn.Sequential(Conv2d, ReLU, …, Flatten, Linear, …)``'s ``state_dict``:
:func:`cnn_to_torch` builds that Sequential from the file's ``shape`` and loads it,
:func:`cnn_from_torch` writes one.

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


# ------------------------------------------------------------------ convolutional nets


def cnn_to_torch(path: Union[str, os.PathLike]) -> torch.nn.Sequential:
    """The convolutional net at ``path`` (a ``pongsearch-cnn/1`` file, as ``nn::Cnn`` writes
    it) as ``Sequential(Conv2d, ReLU, …, Flatten, Linear, ReLU, …, Linear[, Sigmoid])``
    (float32): its tensors are that Sequential's ``state_dict``, loaded as they are."""
    from safetensors.torch import load_file

    path = os.fspath(path)
    shape = json.loads(_native.cnn_info(path)["shape"])
    channels, height, width = shape["input"]
    modules: list = []
    for conv in shape["convs"]:
        k, s = conv["kernel"], conv["stride"]
        modules += [torch.nn.Conv2d(channels, conv["out"], k, stride=s), torch.nn.ReLU()]
        channels, height, width = conv["out"], (height - k) // s + 1, (width - k) // s + 1
    modules.append(torch.nn.Flatten())
    n = channels * height * width
    for h in shape["hidden"]:
        modules += [torch.nn.Linear(n, h), torch.nn.ReLU()]
        n = h
    modules.append(torch.nn.Linear(n, shape["output"]))
    if shape["out"] == "sigmoid":
        modules.append(torch.nn.Sigmoid())
    model = torch.nn.Sequential(*modules)
    model.load_state_dict(load_file(path))
    return model


def cnn_from_torch(
    model: torch.nn.Sequential,
    path: Union[str, os.PathLike],
    input_shape: tuple,
    extra: Optional[dict] = None,
) -> None:
    """Writes ``model`` — ``Conv2d, ReLU, …, Flatten, Linear, ReLU, …, Linear[, Sigmoid]``,
    convolutions unpadded with square kernels and strides — as a ``pongsearch-cnn/1`` file
    for inputs of ``input_shape`` ``(channels, height, width)``."""
    convs = [m for m in model if isinstance(m, torch.nn.Conv2d)]
    linears = [m for m in model if isinstance(m, torch.nn.Linear)]
    allowed = (torch.nn.Conv2d, torch.nn.ReLU, torch.nn.Flatten, torch.nn.Linear, torch.nn.Sigmoid)
    for m in model:
        if not isinstance(m, allowed):
            raise ValueError(f"cannot write a {type(m).__name__} layer: Conv2d, ReLU, Flatten, Linear, Sigmoid only")
    for c in convs:
        k, s = c.kernel_size, c.stride
        if k[0] != k[1] or s[0] != s[1] or any(c.padding) or c.dilation != (1, 1) or c.groups != 1 or c.bias is None:
            raise ValueError(f"{c}: only unpadded square convolutions with a bias are written")
    if not linears:
        raise ValueError("the model has no Linear layer")
    shape = {
        "input": [int(v) for v in input_shape],
        "convs": [{"out": c.out_channels, "kernel": c.kernel_size[0], "stride": c.stride[0]} for c in convs],
        "hidden": [lin.out_features for lin in linears[:-1]],
        "output": linears[-1].out_features,
        "out": "sigmoid" if any(isinstance(m, torch.nn.Sigmoid) for m in model) else "linear",
    }
    tensors = {}
    for i, c in enumerate(convs):
        tensors[f"{2 * i}.weight"] = c.weight.detach().to(torch.float32).contiguous().cpu()
        tensors[f"{2 * i}.bias"] = c.bias.detach().to(torch.float32).contiguous().cpu()
    for j, lin in enumerate(linears):
        at = 2 * len(convs) + 1 + 2 * j
        tensors[f"{at}.weight"] = lin.weight.detach().to(torch.float32).contiguous().cpu()
        tensors[f"{at}.bias"] = lin.bias.detach().to(torch.float32).contiguous().cpu()
    meta = {str(k): str(v) for k, v in (extra or {}).items()}
    meta.update({"format": "pongsearch-cnn/1", "shape": json.dumps(shape)})
    tmp = os.fspath(path) + ".tmp"
    save_file(tensors, tmp, metadata=meta)
    os.replace(tmp, os.fspath(path))
    # Read back by the Rust loader: a model it would refuse is refused here, not later.
    _native.cnn_info(os.fspath(path))
