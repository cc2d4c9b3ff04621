"""The helpers every front end over a core ``BatchEnv`` shares: the spaces of a
configuration, the termination reasons and info keys, frame options and rates, seeds.
The front ends' common base classes are in :mod:`rmp_gym.envs.base`."""

from __future__ import annotations

import re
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


class EpisodeDurationWarning(UserWarning):
    """``dt`` was changed without ``max_episode_steps``: an episode lasts
    ``max_episode_steps · dt`` seconds, so its duration changed with it."""


def _given(config: Any, overrides: Mapping[str, Any], name: str) -> Any:
    """A field a constructor was given, as a keyword or in a ``config`` dict."""
    if overrides.get(name) is not None:
        return overrides[name]
    return config.get(name) if isinstance(config, Mapping) else None


def warn_episode_duration(
    config: Any, overrides: Mapping[str, Any], preset: str, stacklevel: int = 4
) -> None:
    """Warn (:class:`EpisodeDurationWarning`) when ``dt`` is set to another value than the
    task's without ``max_episode_steps``: the episode's length in steps stays, so its
    duration in seconds changes (at ``dt = 0.01`` the default 1000 steps are 10 s, not
    20 s). A whole ``EnvConfig`` given as ``config`` is a complete task, not warned of."""
    if isinstance(config, EnvConfig):
        return
    dt = _given(config, overrides, "dt")
    if dt is None or _given(config, overrides, "max_episode_steps") is not None:
        return
    task = EnvConfig.preset(preset)
    if not isinstance(dt, int | float) or isinstance(dt, bool) or dt == task.dt:
        return  # the task's own, or a bad type, which the config refuses naming it
    try:
        EnvConfig(dt=dt)
    except ValueError:
        return  # out of bounds (dt ≥ MIN_DT, ≤ MAX_DT): the config refuses it, naming it
    steps, base = task.max_episode_steps, task.dt
    import warnings

    warnings.warn(
        f"dt: {dt} s without max_episode_steps, so an episode still lasts {steps} control "
        f"steps: {steps * dt:g} s, not the task's {steps * base:g} s at dt = {base}. Give "
        f"max_episode_steps too (round({steps * base:g} / dt) = {round(steps * base / dt)} "
        "keeps the duration); under gymnasium.make, pass it to make, whose TimeLimit "
        "truncates, and in config={'max_episode_steps': N}, so that the env's config "
        "reports it",
        EpisodeDurationWarning,
        stacklevel=stacklevel,
    )


def config_from(
    config: EnvConfig | Mapping[str, Any] | None,
    overrides: Mapping[str, Any],
    preset: str = "balance",
) -> EnvConfig:
    """The configuration a constructor was given, read once: the task ``preset``
    (``EnvConfig.preset``), then ``config`` (a whole ``EnvConfig``, or a dict merged in
    key by key), then each keyword of ``overrides`` that is not ``None`` (``None``: the
    default). An unknown keyword or a bad value is the ``EnvConfig``'s ``ValueError``/
    ``TypeError`` naming it. A ``dt`` without ``max_episode_steps`` is warned of
    (:func:`warn_episode_duration`)."""
    given = {k: v for k, v in overrides.items() if v is not None}
    out = EnvConfig.preset(preset, config, **given)
    warn_episode_duration(config, given, preset, stacklevel=4)
    return out


def _type_name(field: Mapping[str, Any]) -> str:
    kind = field["kind"]
    return {"choice": "str", "section": "dict"}.get(kind, kind)


def _summary(field: Mapping[str, Any], fields: list[dict[str, Any]]) -> str:
    """A field's doc, first paragraph, with its choices or a section's keys."""
    text = " ".join(field["doc"].split("\n\n", 1)[0].split())
    text = re.sub(r"\[`(?:\w+::)*(\w+)`\]", r"`\1`", text)
    if field["kind"] == "choice":
        text += " One of " + ", ".join(f'``"{c["name"]}"``' for c in field["choices"]) + "."
    elif field["kind"] == "section":
        prefix = field["path"] + "."
        keys = [f["path"][len(prefix) :] for f in fields if f["path"].startswith(prefix)]
        text += " Keys: " + ", ".join(f"``{k}``" for k in keys) + "."
    return text.replace("|", "\\|")


def keyword_table(defaults: EnvConfig) -> str:
    """The Type/Default/Description table of the configuration keywords, one row per
    top-level field of the core's spec (``EnvConfig.fields()``), with the defaults of a
    task (a section's default: its entries, merged into by a dict)."""
    fields = list(EnvConfig.fields())
    values = defaults.to_dict()
    rows = ["| Parameter | Type | Default | Description |", "|---|---|---|---|"]
    for f in fields:
        if "." in f["path"]:
            continue
        value = values[f["path"]]
        shown = "the task's (see ``config``)" if isinstance(value, Mapping) else f"``{value!r}``"
        rows.append(f"| ``{f['path']}`` | ``{_type_name(f)}`` | {shown} | {_summary(f, fields)} |")
    return "\n".join(rows)


def with_keyword_table(doc: str | None, defaults: EnvConfig) -> str:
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
