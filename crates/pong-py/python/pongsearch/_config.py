"""How a config is given from Python: a preset name, a dict of ``EnvConfig`` fields (complete,
or with ``"preset"`` and overrides) or its JSON text, keyword overrides, or a TOML/JSON file
path."""

from __future__ import annotations

import json
import os
from typing import Any, Mapping, Optional, Union

from . import _native
from ._native import ConfigError

ConfigLike = Union[str, Mapping[str, Any], None]


def config_text(config: ConfigLike = None, overrides: Optional[Mapping[str, Any]] = None) -> str:
    """The config as the native core takes it: a preset name or a JSON document."""
    overrides = dict(overrides or {})
    if config is None:
        config = "small"
    if isinstance(config, os.PathLike):
        config = os.fspath(config)
    if isinstance(config, str) and config.lstrip().startswith("{"):
        try:
            config = json.loads(config)
        except ValueError as e:
            raise ConfigError(f"config: {e}") from None
    if isinstance(config, str):
        if config in _native.presets():
            if not overrides:
                return config
            return json.dumps({"preset": config, **overrides})
        if config.endswith((".toml", ".json")) or os.path.exists(config):
            return _file_config(config, overrides)
        raise ConfigError(
            f"unknown preset {config!r} (expected one of: {', '.join(_native.presets())}, "
            "a dict of config fields, or a .toml/.json file)"
        )
    if isinstance(config, Mapping):
        doc = {**config, **overrides}
        try:
            return json.dumps(doc)
        except (TypeError, ValueError) as e:
            raise ConfigError(f"config: {e}") from None
    raise TypeError(f"config must be a preset name, a dict or a path, not {type(config).__name__}")


def _file_config(path: str, overrides: Mapping[str, Any]) -> str:
    with open(path, "rb") as f:  # a file that cannot be read raises its OSError
        data = f.read()
    if path.endswith(".json"):
        try:
            doc = json.loads(data)
        except ValueError as e:
            raise ConfigError(f"{path}: {e}") from None
    else:
        try:
            import tomllib  # Python 3.11+
        except ImportError:  # pragma: no cover - older Pythons
            import tomli as tomllib  # type: ignore[no-redef]
        try:
            doc = tomllib.loads(data.decode())
        except (ValueError, UnicodeDecodeError) as e:
            raise ConfigError(f"{path}: {e}") from None
    if not isinstance(doc, dict):
        raise ConfigError(f"{path}: not a table of config fields")
    return json.dumps({**doc, **overrides})
