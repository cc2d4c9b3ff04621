"""The helpers every front end over a core ``BatchEnv`` shares: the spaces of a
configuration, the termination reasons and info keys, frame options and rates, seeds.
The front ends' common base classes are in :mod:`rmp_gym.envs._core_backed`."""

from __future__ import annotations

import secrets
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from rmp_gym import _rmp_gym
from rmp_gym.config import dumps

if TYPE_CHECKING:
    from rmp_gym.render import RMPMultiViewRenderer, RMPRenderer

REASONS = _rmp_gym.BatchEnv.reason_names()
INFO_KEYS = ("tilt_deg", "lyapunov", "energy", "is_success", "reason")
NO_LIMIT = 2**32 - 1
"""The core's ``max_episode_steps`` when an outer ``TimeLimit`` owns truncation."""
RESET_ONLY_FIELDS = frozenset({"start", "randomization"})
"""Configuration sections read only when an episode starts."""
_REASON_ARRAY = np.asarray(REASONS, dtype=object)


def reason_strings(codes: NDArray[np.uint8]) -> NDArray[np.object_]:
    """Termination codes as their names (``""`` while running)."""
    return _REASON_ARRAY[codes]


def spaces_for(config: Mapping[str, Any]) -> tuple[spaces.Box, spaces.Box]:
    """Observation and action spaces of a configuration."""
    lo, hi = _rmp_gym.observation_bounds(dumps(dict(config)))
    obs = spaces.Box(lo, hi, dtype=np.float32)
    act = spaces.Box(-1.0, 1.0, (_rmp_gym.ACT_DIM,), dtype=np.float32)
    return obs, act


def render_fps(dt: float) -> int | float:
    """One frame per control step: ``1 / dt`` frames per second (as Gymnasium's MuJoCo
    envs derive it), an ``int`` when whole (50 for the default ``dt = 0.02``)."""
    fps = 1.0 / dt
    whole = round(fps)
    return int(whole) if whole >= 1 and abs(fps - whole) <= 1e-9 * fps else fps


RENDER_OPTIONS = frozenset(
    {"width", "height", "camera", "azimuth_deg", "elevation_deg", "distance"}
    | {"show_tilt_bar", "overlay", "views", "track_half_length", "fit_radius"}
)
"""The options of ``configure_renderer`` and the constructors' ``render_options``."""
_MULTI_VIEW_OPTIONS = frozenset({"width", "height", "views", "overlay"})


def make_renderer(options: Mapping[str, Any]) -> RMPRenderer | RMPMultiViewRenderer:
    """An ``RMPRenderer`` (or ``RMPMultiViewRenderer``, with ``views``) for frame options,
    checked: ``ValueError``/``TypeError`` naming the option."""
    from rmp_gym.render import RMPMultiViewRenderer, RMPRenderer

    for key in options:
        if key not in RENDER_OPTIONS:
            raise ValueError(f"{key}: not a render option (one of {sorted(RENDER_OPTIONS)})")
    if "views" in options:
        for key in options:
            if key not in _MULTI_VIEW_OPTIONS:
                raise ValueError(f"{key}: not an option of several views (views=...)")
        return RMPMultiViewRenderer(**options)
    return RMPRenderer(**options)


def random_seed() -> int:
    """A fresh 63-bit seed from the OS, for envs created without one."""
    return secrets.randbits(63)


def changed_fields(old: Any, new: Any, path: str = "") -> list[str]:
    """Dotted paths of the entries that differ between two configurations."""
    if isinstance(old, Mapping) and isinstance(new, Mapping):
        out: list[str] = []
        for key in sorted(set(old) | set(new)):
            sub = f"{path}.{key}" if path else str(key)
            out += changed_fields(old.get(key), new.get(key), sub)
        return out
    return [] if old == new else [path]
