"""The single Gymnasium env: one Pong game of the family, exactly as the Rust ``Game`` plays it.

## Description
One or more rackets slide along the floor of a box; one or more balls fly in it, bounce off
the side walls and the ceiling, and must be hit back when they reach the floor. The rules are
in the repository's ``docs/game.md``.

## Action Space
``Discrete(3**rackets)``: racket ``i``'s move is digit ``(a // 3**i) % 3`` of the joint action,
0 left, 1 stay, 2 right.

## Observation Space
``Box`` of float32, ``[x_1, y_1, vx_1, vy_1, …, c_1, …]`` (``4·balls + rackets`` values), the raw
positions (px) and velocities (px a frame) as the Rust game computes them:

| entry | min | max |
|---|---|---|
| ``x_b``, ``c_i`` | 0 | ``width`` |
| ``y_b`` | 0 | ``height + max vy`` (a missed ball's last step dips below the floor) |
| ``vx_b`` | ``-max |vx_range|`` | ``max |vx_range|`` |
| ``vy_b`` | ``-max vy_range`` | ``max vy_range`` |

With ``obs_type="pixels"`` (or ``"pixels:scale=S,stack=K"``) an observation is instead the
picture of the game without its counters, in grey levels (background 0, walls 64, floor zone
96, rackets 160, balls 255), shrunk by ``S`` (each pixel the rounded mean of an ``S×S`` block;
default 4) and stacked over the last ``K`` frames (default 4; oldest first, the stack filled
with the first frame at reset): ``Box(0, 255, (K, H, W), uint8)``, channels first as PyTorch and
Stable-Baselines3 expect (``docs/game.md`` §1.9).

## Rewards
+100 a hit; a miss gives ``-min_i |c_i - x| * 100 / width``; rackets colliding give -100.

## Starting State
``reset(seed=s)`` is the Rust episode ``s`` (``Game::reset(s)``), bit for bit. Without a seed,
the episode seed is drawn from the env's ``np_random``.

## Info
``{"hits": …, "steps": …}``: the episode's hits and frames so far (after its last step, its
final counts).

## Episode End
Terminated by a miss or a racket collision; truncated (not terminated) at ``hit_cap`` hits or
``max_steps`` frames.

## Arguments
``config``: a preset name (``small``, ``large``, ``double``, ``double-2ball``), a dict of
``EnvConfig`` fields (or ``{"preset": …, …overrides}``), or a TOML/JSON file; keyword arguments
override fields. ``obs_type``: ``"state"`` (the default) or ``"pixels[:scale=S,stack=K]"``.
``render_mode``: ``"rgb_array"`` (the picture ``pongsearch render`` draws), or
``"human"`` where pygame is installed (a window; off screen without a display).

## Version History
* v0: the first version.
"""

from __future__ import annotations

import importlib.util
import json
import os
from typing import Any, Optional, SupportsInt

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from . import _native
from ._config import ConfigLike, config_text
from ._nocopy import NoCopy


# "human" is offered where pygame is installed (it draws the window).
_RENDER_MODES = ["rgb_array"] + (["human"] if importlib.util.find_spec("pygame") else [])


class PongEnv(NoCopy, gym.Env):
    """One game of the pongsearch family (see the module docs)."""

    _remake = "make another with PongEnv(config, …) or gymnasium.make, and reset it with the same seed"

    metadata = {"render_modes": _RENDER_MODES, "render_fps": 30}

    def __init__(
        self,
        config: ConfigLike = "small",
        render_mode: Optional[str] = None,
        obs_type: str = "state",
        **overrides: Any,
    ):
        self._core = _native.NativeEnv(config_text(config, overrides))
        self.config: dict = json.loads(self._core.config_json)
        self.action_space = spaces.Discrete(self._core.n_actions)
        self.obs_type = obs_type
        self._pixels = _pixel_spec(obs_type)
        if self._pixels is None:
            lo, hi = self._core.observation_bounds()
            self.observation_space = spaces.Box(
                np.asarray(lo, dtype=np.float32), np.asarray(hi, dtype=np.float32), dtype=np.float32
            )
        else:
            shape = tuple(self._core.use_pixels(self._pixels))
            self.observation_space = spaces.Box(0, 255, shape, dtype=np.uint8)
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise _native.ConfigError(
                f"render_mode {render_mode!r}: expected one of {self.metadata['render_modes']} or None"
            )
        self.render_mode = render_mode
        self.episode_seed: Optional[int] = None
        self._window = None
        self._clock = None

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        super().reset(seed=seed)
        if seed is None:
            episode = int(self.np_random.integers(0, 2**63))
        else:
            episode = _seed(seed)
        self.episode_seed = episode
        obs = self._core.reset(episode)
        if self._pixels is not None:
            obs = self._core.pixel_obs()
        if self.render_mode == "human":
            self.render()
        return obs, self._info()

    def step(self, action: SupportsInt):
        obs, reward, terminated, truncated = self._core.step(action)
        if self._pixels is not None:
            obs = self._core.pixel_obs()
        if self.render_mode == "human":
            self.render()
        return obs, reward, terminated, truncated, self._info()

    def _info(self) -> dict:
        """Hits and frames so far in this episode (at its last step, its final counts)."""
        return {"hits": self._core.hits, "steps": self._core.steps}

    @property
    def hits(self) -> int:
        """Hits so far in this episode."""
        return self._core.hits

    @property
    def state(self) -> dict:
        """The exact state: ``{"balls": [{"x", "y", "vx", "vy"}, …], "rackets": […], "hits", "steps"}``."""
        return json.loads(self._core.state_json())

    @state.setter
    def state(self, value: dict) -> None:
        self._core.set_state_json(json.dumps(value))

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array'")
            return None
        frame = self._core.render()
        if self.render_mode == "rgb_array":
            return frame
        return self._show(frame)

    def _show(self, frame: np.ndarray) -> None:
        try:
            import pygame
        except ImportError as e:
            raise gym.error.DependencyNotInstalled(
                'render_mode="human" needs pygame: pip install pygame'
            ) from e
        if self._window is None:
            if not (os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")):
                # No display: draw off screen rather than fail.
                os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
            pygame.init()
            pygame.display.init()
            self._window = pygame.display.set_mode((frame.shape[1], frame.shape[0]))
            self._clock = pygame.time.Clock()
        surface = pygame.surfarray.make_surface(np.transpose(frame, (1, 0, 2)))
        self._window.blit(surface, (0, 0))
        pygame.event.pump()
        pygame.display.flip()
        self._clock.tick(self.metadata["render_fps"])
        return None

    def close(self) -> None:
        if self._window is not None:
            import pygame

            pygame.display.quit()
            pygame.quit()
            self._window = None


def _pixel_spec(obs_type: Any) -> Optional[str]:
    """``None`` for state observations, else the pixel spec the Rust core reads."""
    if not isinstance(obs_type, str):
        raise TypeError(f"obs_type must be a string, not {type(obs_type).__name__}")
    if obs_type == "state":
        return None
    if obs_type == "pixels" or obs_type.startswith("pixels:"):
        return obs_type
    raise _native.ConfigError(f"obs_type {obs_type!r}: expected 'state' or 'pixels[:scale=S,stack=K]'")


def _seed(seed: Any) -> int:
    """A Rust episode seed: a non-negative integer below 2**64."""
    try:
        s = int(seed)
    except (TypeError, ValueError):
        raise TypeError(f"seed must be an integer, not {type(seed).__name__}") from None
    if not 0 <= s < 2**64:
        raise ValueError(f"seed {s} is out of range: seeds are integers in [0, 2**64)")
    return s
