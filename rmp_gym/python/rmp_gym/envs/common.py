"""The helpers every front end over a core ``BatchEnv`` shares: the spaces of a
configuration, the termination reasons and info keys, frame options and rates, seeds.
The front ends' common base classes are in :mod:`rmp_gym.envs.base`."""

from __future__ import annotations

import secrets
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from rmp_gym import _rmp_gym
from rmp_gym.config import EnvConfig

if TYPE_CHECKING:
    from rmp_gym.render import RMPMultiViewRenderer, RMPRenderer

REASONS = _rmp_gym.BatchEnv.reason_names()
INFO_KEYS: tuple[str, ...] = _rmp_gym.INFO_KEYS
"""The core's info keys (``reward_terms``, a dict, follows them)."""
NO_LIMIT = 2**32 - 1
"""The core's ``max_episode_steps`` when an outer ``TimeLimit`` owns truncation."""
RESET_ONLY_FIELDS = frozenset({"start", "randomization"})
"""Configuration sections read only when an episode starts."""
_REASON_ARRAY = np.asarray(REASONS, dtype=object)


def reason_strings(codes: NDArray[np.uint8]) -> NDArray[np.object_]:
    """Termination codes as their names (``""`` while running)."""
    return _REASON_ARRAY[codes]


def spaces_for(config: EnvConfig | Mapping[str, Any]) -> tuple[spaces.Box, spaces.Box]:
    """Observation and action spaces of a configuration."""
    lo, hi = _rmp_gym.observation_bounds(config)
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


# -- the constructors' configuration keywords ----------------------------------------------

CONFIG_FIELDS: dict[str, tuple[str, str]] = {
    "model": ("str", '``"full"``, ``"fixed_masses"`` (``s`` held), ``"two_dof_ankle"``'),
    "params": ("dict", "physical parameters (Section 5's); merged key by key"),
    "targets": ("dict", "``rho_e``, ``s_e`` and the upright attitude ``e2``"),
    "integrator": ("str", '``"rkmk4"`` (on SO(3)) or ``"rk4"``'),
    "dt": (
        "float",
        "control step (s); ``metadata['render_fps'] = 1/dt``; an episode lasts "
        "``max_episode_steps · dt``: change both (a ``dt`` alone is warned of)",
    ),
    "substeps": ("int", "integrator steps per control step"),
    "max_episode_steps": (
        "int",
        "truncation (in control steps, so ``max_episode_steps · dt`` seconds), when the env "
        "truncates itself",
    ),
    "terminate_on_fall": ("bool", "end the episode when the tilt reaches 90°"),
    "action": ("dict", "actuator limits ``f_l`` (N), ``tau_l`` (N·m), ``u_s`` (N)"),
    "start": ("dict", "the start distribution (tilt, spreads, rates)"),
    "randomization": ("dict", "``mass_frac``, ``inertia_frac``, ``actuator_frac``"),
    "pushes": ("dict", "random impulses: ``probability``, ``impulse``"),
    "obs_noise_std": ("float", "Gaussian observation noise"),
    "reward": ("dict", "weights and scales of the reward's terms"),
    "success": ("dict", "the ``is_success`` thresholds"),
    "gains": ("dict", "Theorem 1's gains (the expert's, the residual's)"),
    "residual": ("dict", "``enabled``, ``scale``: act on top of Theorem 1"),
}
"""Every ``EnvConfig`` field, in the core's order, with its type and meaning: the
keyword-only parameters of every env constructor (a test keeps both lists equal to the
core's fields)."""


class EpisodeDurationWarning(UserWarning):
    """``dt`` was changed without ``max_episode_steps``: an episode lasts
    ``max_episode_steps · dt`` seconds, so its duration changed with it."""


def _given(out: Mapping[str, Any], name: str) -> Any:
    """A field a constructor was given, as a keyword or in a ``config`` dict."""
    if out.get(name) is not None:
        return out[name]
    config = out.get("config")
    return config.get(name) if isinstance(config, Mapping) else None


def warn_episode_duration(out: Mapping[str, Any], preset: str = "balance") -> None:
    """Warn (:class:`EpisodeDurationWarning`) when ``dt`` is set to another value than the
    task's without ``max_episode_steps``: the episode's length in steps stays, so its
    duration in seconds changes (at ``dt = 0.01`` the default 1000 steps are 10 s, not
    20 s). A whole ``EnvConfig`` given as ``config`` is a complete task, not warned of."""
    from rmp_gym.config import preset_config

    if isinstance(out.get("config"), EnvConfig):
        return
    dt = _given(out, "dt")
    if dt is None or _given(out, "max_episode_steps") is not None:
        return
    task = preset_config(preset)
    if not isinstance(dt, int | float) or isinstance(dt, bool) or dt == task["dt"]:
        return  # the task's own, or a bad type, which the config refuses naming it
    try:
        EnvConfig(dt=dt)
    except ValueError:
        return  # out of bounds (dt ≥ MIN_DT, ≤ MAX_DT): the config refuses it, naming it
    steps, base = task["max_episode_steps"], task["dt"]
    import warnings

    warnings.warn(
        f"dt: {dt} s without max_episode_steps, so an episode still lasts {steps} control "
        f"steps: {steps * dt:g} s, not the task's {steps * base:g} s at dt = {base}. Give "
        f"max_episode_steps too (round({steps * base:g} / dt) = {round(steps * base / dt)} "
        "keeps the duration); under gymnasium.make, pass it to make, whose TimeLimit "
        "truncates, and in config={'max_episode_steps': N}, so that the env's config "
        "reports it",
        EpisodeDurationWarning,
        stacklevel=4,
    )


def config_keywords(
    given: Mapping[str, Any], unknown: Mapping[str, Any], preset: str = "balance"
) -> dict[str, Any]:
    """The configuration a constructor was given: ``config`` (a whole ``EnvConfig`` or
    dict) and each ``EnvConfig`` keyword of its ``locals()`` that is not ``None``
    (``None``: the task's default, or ``config``'s), then any ``unknown`` keyword, which
    the ``EnvConfig`` refuses naming it. A ``dt`` without ``max_episode_steps`` is warned
    of (:func:`warn_episode_duration`, against the task ``preset``'s defaults)."""
    names = ("config", *CONFIG_FIELDS)
    out = {k: given[k] for k in names if given.get(k) is not None}
    out.update(unknown)
    warn_episode_duration(out, preset)
    return out


def keyword_table(defaults: Mapping[str, Any]) -> str:
    """The Type/Default/Description table of the configuration keywords, with the
    defaults of a task (a section's default: its entries, merged into by a dict)."""
    rows = ["| Parameter | Type | Default | Description |", "|---|---|---|---|"]
    for name, (kind, what) in CONFIG_FIELDS.items():
        value = defaults[name]
        shown = "the task's (see ``config``)" if isinstance(value, Mapping) else f"``{value!r}``"
        rows.append(f"| ``{name}`` | ``{kind}`` | {shown} | {what} |")
    return "\n".join(rows)


def with_keyword_table(doc: str | None, defaults: Mapping[str, Any]) -> str:
    """An env's docstring with its keyword table (:func:`keyword_table`) ending the
    Arguments section (before ``## Vectorized environment``), as Gymnasium's MuJoCo envs
    tabulate theirs."""
    doc = doc or ""
    table = (
        "Keyword-only, one per ``EnvConfig`` field (``None``, or a keyword left out: the "
        "task's default; a dict is merged into the default section; an unknown keyword "
        "is a ``ValueError`` naming it):\n\n" + keyword_table(defaults) + "\n\n"
    )
    mark = "## Vectorized environment"
    if mark in doc:
        return doc.replace(mark, table + mark, 1)
    return doc.rstrip() + "\n\n" + table
