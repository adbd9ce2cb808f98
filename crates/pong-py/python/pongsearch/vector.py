"""The native vector env: ``num_envs`` games stepped in Rust in one call, with Gymnasium's three
autoreset modes.

Observations, rewards and flags are numpy arrays allocated once and written in place by
Rust: with ``copy=False`` (the default) every ``step`` and ``reset`` returns the **same**
arrays, so copy whatever you keep past the next call (``obs.copy()``). ``copy=True`` returns
fresh copies, as ``gymnasium.vector.SyncVectorEnv`` does by default.

Seeds: ``reset(seed=s)`` gives env ``i`` the Rust episode ``s + i``; a list gives each env its
own. Env ``i``'s ``j``-th episode after that is the Rust episode ``seed_i + j * 2**32``, so every
env's episodes depend on its own seed only, however the envs are split among vector envs, and
a single ``PongEnv`` replays any of them with ``reset(seed=seed_i + j * 2**32)``.

With ``obs_type="pixels[:scale=S,stack=K]"`` the observations are the single env's pixel
stacks, ``(num_envs, K, H, W)`` uint8, rendered in Rust into one array; an env's stack starts
afresh with each of its episodes.

``info`` holds ``hits`` and ``steps``, every env's counts so far in its episode (with the
masks ``_hits``, ``_steps``): at the step that ends an episode, its final counts.

Autoreset (``autoreset_mode``):

* ``NEXT_STEP`` (default): the step after an env's episode ended resets it — its action is
  ignored, its reward is 0 and its flags are false — and returns the new episode's first
  observation.
* ``SAME_STEP``: an env whose episode ends is reset in that same step; the returned
  observation is the new episode's first, and ``info["final_obs"]`` (an object array, ``None``
  where no episode ended) and ``info["final_info"]`` hold the ended episode's last, with the
  masks ``info["_final_obs"]`` and ``info["_final_info"]``; ``info["final_info"]["hits"]`` and
  ``["steps"]`` are the ended episodes' counts.
* ``DISABLED``: nothing is reset by ``step``; reset ended envs with
  ``reset(options={"reset_mask": mask})`` (stepping an ended env raises ``RuntimeError``).
"""

from __future__ import annotations

from typing import Any, List, Optional, Sequence, Union

import numpy as np
from gymnasium import spaces
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from . import _native
from ._config import ConfigLike, config_text
from ._nocopy import NoCopy
from .envs import PongEnv, _pixel_spec, _seed


# The most envs one vector env holds.
MAX_NUM_ENVS = 1 << 20
# Bytes an env's game, flags and counters take in Rust beside its observation (generously).
_ENV_BYTES = 512


def _check_memory(num_envs: int, space: Any) -> None:
    """Raises ``MemoryError`` if the vector env's arrays cannot be allocated, before Rust tries
    (a failed allocation there would abort the interpreter)."""
    need = num_envs * (_ENV_BYTES + 2 * int(np.prod(space.shape)) * space.dtype.itemsize)
    try:
        probe = np.empty(need, dtype=np.uint8)
    except MemoryError:
        raise MemoryError(
            f"{num_envs} envs need about {need / 1e9:.1f} GB, which cannot be allocated"
        ) from None
    del probe


class PongVecEnv(NoCopy, VectorEnv):
    """``num_envs`` games of one config (see the module docs)."""

    _remake = "make another with PongVecEnv(num_envs, config, …) or gymnasium.make_vec"

    metadata = {"render_modes": ["rgb_array"], "autoreset_mode": AutoresetMode.NEXT_STEP}

    def __init__(
        self,
        num_envs: int = 1,
        config: ConfigLike = "small",
        autoreset_mode: Union[str, AutoresetMode] = AutoresetMode.NEXT_STEP,
        copy: bool = False,
        render_mode: Optional[str] = None,
        obs_type: str = "state",
        **overrides: Any,
    ):
        if not isinstance(num_envs, (int, np.integer)) or not 1 <= num_envs <= MAX_NUM_ENVS:
            raise ValueError(f"num_envs must be an integer from 1 to {MAX_NUM_ENVS}, got {num_envs!r}")
        self.num_envs = int(num_envs)
        self._config = config_text(config, overrides)
        self.obs_type = obs_type
        probe = PongEnv(self._config, obs_type=obs_type)
        _check_memory(self.num_envs, probe.observation_space)
        self._core = _native.NativeVecEnv(self._config, list(range(self.num_envs)), _pixel_spec(obs_type))
        self.autoreset_mode = (
            autoreset_mode if isinstance(autoreset_mode, AutoresetMode) else AutoresetMode(autoreset_mode)
        )
        self.metadata = {**self.metadata, "autoreset_mode": self.autoreset_mode}
        self._disabled = self.autoreset_mode == AutoresetMode.DISABLED
        self._same_step = self.autoreset_mode == AutoresetMode.SAME_STEP
        self.copy = copy
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode {render_mode!r}: expected 'rgb_array' or None")
        self.render_mode = render_mode
        self.config = probe.config
        self.single_observation_space = probe.observation_space
        self.single_action_space = probe.action_space
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        # The arrays Rust writes every step into (allocated once, by the core).
        self._observations, self._rewards, self._terminations, self._truncations = self._core.buffers()
        self._hits, self._steps = self._core.counters()
        self._all = np.ones(self.num_envs, dtype=np.bool_)
        self._actions = np.zeros((self.num_envs,), dtype=np.int64)

    # ---------------------------------------------------------------- reset

    def _seeds(self, seed: Union[int, Sequence[Optional[int]], None]) -> List[Optional[int]]:
        if seed is None:
            return [None] * self.num_envs
        if isinstance(seed, (int, np.integer)):
            base = _seed(seed)
            return [_seed(base + i) for i in range(self.num_envs)]
        seeds = list(seed)
        if len(seeds) != self.num_envs:
            raise ValueError(
                f"If seeds are passed as a list the length must match num_envs={self.num_envs} "
                f"but got length={len(seeds)}."
            )
        return [None if s is None else _seed(s) for s in seeds]

    def reset(
        self,
        *,
        seed: Union[int, Sequence[Optional[int]], None] = None,
        options: Optional[dict] = None,
    ):
        super().reset(seed=seed if isinstance(seed, (int, np.integer)) or seed is None else None)
        seeds = self._seeds(seed)
        options = dict(options or {})
        mask = options.pop("reset_mask", None)
        if mask is not None:
            mask = _check_mask(mask, self.num_envs)
            for e in np.flatnonzero(mask):
                if seeds[e] is None:
                    self._core.restart(int(e))
                else:
                    self._core.reseed(int(e), seeds[e])
        else:
            for e, s in enumerate(seeds):
                if s is None:
                    s = int(self.np_random.integers(0, 2**63))
                self._core.reseed(e, s)
        self._core.publish_all()
        obs = self._observations.copy() if self.copy else self._observations
        return obs, self._info()

    # ---------------------------------------------------------------- step

    def step(self, actions):
        a = actions
        if not (a.__class__ is np.ndarray and a.dtype == np.int64 and a.flags.c_contiguous):
            a = self._as_actions(actions)
        self._core.step(a, self._disabled)
        infos: dict = {}
        if self._same_step:
            ended = np.flatnonzero(self._terminations | self._truncations)
            if ended.size:
                infos = self._reset_ended(ended)
        infos.update(self._info())
        if self.copy:
            return (
                self._observations.copy(),
                self._rewards.copy(),
                self._terminations.copy(),
                self._truncations.copy(),
                infos,
            )
        return self._observations, self._rewards, self._terminations, self._truncations, infos

    def _as_actions(self, actions) -> np.ndarray:
        """`actions` as a contiguous int64 array of one action an env (checked)."""
        a = np.asarray(actions)
        if a.shape != (self.num_envs,):
            raise ValueError(f"actions of shape {a.shape}, expected ({self.num_envs},)")
        if not np.issubdtype(a.dtype, np.integer):
            raise TypeError(f"actions must be integers, got dtype {a.dtype}")
        np.copyto(self._actions, a, casting="unsafe")
        return self._actions

    def _reset_ended(self, ended: np.ndarray) -> dict:
        """SAME_STEP: keeps the ended envs' last observations, then starts their next episodes."""
        final_obs = np.full(self.num_envs, None, dtype=object)
        mask = np.zeros(self.num_envs, dtype=np.bool_)
        mask[ended] = True
        # The ended episodes' counters, before their next episodes start.
        final_info = {
            "hits": np.where(mask, self._hits, 0),
            "_hits": mask.copy(),
            "steps": np.where(mask, self._steps, 0),
            "_steps": mask.copy(),
        }
        for e in ended:
            final_obs[e] = self._observations[e].copy()
            self._core.restart(int(e))
        self._core.publish_obs()
        return {
            "final_obs": final_obs,
            "_final_obs": mask,
            "final_info": final_info,
            "_final_info": mask.copy(),
        }

    def _info(self) -> dict:
        """Every env's hits and frames so far in its episode (copies: they outlive the step)."""
        return {"hits": self._hits.copy(), "_hits": self._all, "steps": self._steps.copy(), "_steps": self._all}

    # ---------------------------------------------------------------- the rest

    def episode_seed(self, env: int) -> int:
        """The Rust episode seed env ``env`` is playing."""
        return self._core.episode_seed(env)

    def state(self, env: int) -> dict:
        """Env ``env``'s exact state (as ``PongEnv.state``)."""
        import json

        return json.loads(self._core.state_json(env))

    def render(self):
        if self.render_mode != "rgb_array":
            return None
        frames = []
        single = PongEnv(self._config, render_mode="rgb_array")
        for e in range(self.num_envs):
            single.state = self.state(e)
            frames.append(single.render())
        return tuple(frames)


def _check_mask(mask: Any, n: int) -> np.ndarray:
    if not isinstance(mask, np.ndarray):
        raise TypeError(f"`options['reset_mask']` must be a numpy array, got {type(mask)}")
    if mask.shape != (n,):
        raise ValueError(f"`options['reset_mask']` must have shape `({n},)`, got {mask.shape}")
    if mask.dtype != np.bool_:
        raise TypeError(f"`options['reset_mask']` must have `dtype=np.bool_`, got {mask.dtype}")
    if not np.any(mask):
        raise ValueError(
            "`options['reset_mask']` must contain a boolean array with at least one True value, "
            f"got reset_mask={mask}"
        )
    return mask
