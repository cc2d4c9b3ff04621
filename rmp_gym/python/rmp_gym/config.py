"""The configuration objects ``Params``, ``Gains``, ``Targets`` and ``EnvConfig``, and
the dict helpers built on them.

The four classes are the compiled module's: wrappers of the Rust serde structs (the
one source of truth), validated once, when made. ``Params(m_l=0.9)`` merges keywords
(and a dict, ``Params({"m_l": 0.9})``) into the defaults, ``EnvConfig(action={"tau_l":
[5, 5, 5]})`` merges nested sections key by key; ``replace(**changes)`` gives a new,
validated object, ``to_dict()`` plain values, and fields read as attributes
(``p.m_l``, ``config.params`` a ``Params``). They compare by value, pickle, and are
immutable. A bad value raises ``ValueError`` naming the field (``action.tau_l[0] must
be positive ...``, ``dt: invalid type: string "0.02", expected f64``); a section that is
not a dict raises ``TypeError`` naming it. ``Targets`` are checked alone (finite, an
upright ``e2``) and against the parameters' limits where they meet them.

Every physics function, the expert and the envs take these objects, or dicts (read in
Rust, once per call): ``physics.energy(x, params=Params(m_l=0.9))`` and
``physics.energy(x, params={"m_l": 0.9})`` give the same bits.

``EnvConfig.fields()`` (and ``Params.fields()``, ...) is the core's spec of every field:
its path, kind, unit, bound, doc and default, from which the docs, the keyword types
(:class:`EnvConfigKwargs`) and the bound tests are made.

The dict builders ``make_config``, ``default_config``, ``preset_config``, ``make_params``,
``make_gains`` and ``make_targets`` are deprecated aliases (``EnvConfig(...).to_dict()``,
...), kept for one release.

Envs report their configuration read-only (:func:`freeze`): editing it would change
nothing in the env, so it raises ``TypeError``; ``copy.deepcopy`` (or :func:`thaw`) gives
an editable plain copy, and runtime changes go through the envs' ``set_config``.
"""

from __future__ import annotations

import copy
import warnings
from collections.abc import Mapping
from typing import Any, NoReturn

from rmp_gym._config_kwargs import EnvConfigKwargs
from rmp_gym._rmp_gym import EnvConfig, Gains, Params, Targets

__all__ = [
    "EnvConfig",
    "EnvConfigKwargs",
    "FrozenDict",
    "FrozenList",
    "Gains",
    "Params",
    "Targets",
    "default_config",
    "env_config",
    "freeze",
    "make_config",
    "make_gains",
    "make_params",
    "make_targets",
    "preset_config",
    "thaw",
]


def _read_only(self: Any, *args: Any, **kwargs: Any) -> NoReturn:
    raise TypeError(
        "config is read-only: the env would not see the change; use the env's "
        "set_config(...) (applied at the next reset), or copy.deepcopy(config) for a copy"
    )


class FrozenDict(dict):  # type: ignore[type-arg]
    """A read-only ``dict`` (JSON-serialisable, equal to the plain dict it holds)."""

    __setitem__ = __delitem__ = __ior__ = _read_only
    clear = pop = popitem = setdefault = update = _read_only

    def __deepcopy__(self, memo: dict[int, Any]) -> dict[str, Any]:
        return thaw(self)  # type: ignore[no-any-return]

    def copy(self) -> dict[str, Any]:
        return thaw(self)  # type: ignore[no-any-return]

    def __reduce__(self) -> tuple[Any, ...]:
        return (freeze, (thaw(self),))


class FrozenList(list):  # type: ignore[type-arg]
    """A read-only ``list`` (a vector or matrix of a frozen configuration)."""

    __setitem__ = __delitem__ = __iadd__ = __imul__ = _read_only
    append = extend = insert = pop = remove = clear = sort = reverse = _read_only

    def __deepcopy__(self, memo: dict[int, Any]) -> list[Any]:
        return thaw(self)  # type: ignore[no-any-return]

    def copy(self) -> list[Any]:
        return thaw(self)  # type: ignore[no-any-return]

    def __reduce__(self) -> tuple[Any, ...]:
        return (freeze, (thaw(self),))


def freeze(value: Any) -> Any:
    """A read-only view of a configuration (nested dicts and lists frozen)."""
    if isinstance(value, Mapping):
        return FrozenDict({k: freeze(v) for k, v in value.items()})
    if isinstance(value, list | tuple):
        return FrozenList(freeze(v) for v in value)
    return value


def thaw(value: Any) -> Any:
    """A plain, editable deep copy of a (frozen or not) configuration."""
    if isinstance(value, Mapping):
        return {k: thaw(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [thaw(v) for v in value]
    return copy.deepcopy(value)


def _merge(base: dict[str, Any], overrides: Any, field: str = "") -> dict[str, Any]:
    """``base`` with ``overrides`` merged in key by key, unvalidated: for scripts that
    combine dicts of overrides before an env reads them (the typed classes merge and
    validate themselves). A section of ``base`` (a dict) can only be overridden by a
    dict (``TypeError`` naming it otherwise)."""
    if not isinstance(overrides, Mapping):
        raise TypeError(f"{field or 'config'}: expected a dict, got {type(overrides).__name__}")
    out: dict[str, Any] = thaw(base)
    for key, value in overrides.items():
        path = f"{field}.{key}" if field else str(key)
        out[key] = _merge(out[key], value, path) if isinstance(out.get(key), dict) else value
    return out


def _deprecated(old: str, new: str) -> None:
    warnings.warn(
        f"rmp_gym.{old} is deprecated (removed in 0.3): use {new}, the typed configuration "
        "that every env, BatchEnv and physics function takes as it is",
        DeprecationWarning,
        stacklevel=3,
    )


def env_config(config: Mapping[str, Any] | EnvConfig | None = None, **overrides: Any) -> EnvConfig:
    """The ``EnvConfig`` of an env's keywords: ``config`` (an ``EnvConfig``, used as the
    base, or a dict merged into the defaults) with the overrides merged in."""
    if isinstance(config, EnvConfig):
        return config.replace(**overrides) if overrides else config
    return EnvConfig(config, **overrides)


# -- the dict builders: deprecated aliases of the typed classes, for one release ----------


def default_config() -> dict[str, Any]:
    """Deprecated: ``EnvConfig().to_dict()``."""
    _deprecated("default_config()", "EnvConfig().to_dict()")
    return EnvConfig().to_dict()


def preset_config(
    name: str, config: Mapping[str, Any] | EnvConfig | None = None, **overrides: Any
) -> dict[str, Any]:
    """Deprecated: ``EnvConfig.preset(name, config, **overrides).to_dict()``."""
    _deprecated("preset_config(...)", "EnvConfig.preset(name, config, **overrides)")
    return EnvConfig.preset(name, config, **overrides).to_dict()


def make_config(
    config: Mapping[str, Any] | EnvConfig | None = None, **overrides: Any
) -> dict[str, Any]:
    """Deprecated: ``EnvConfig(config, **overrides).to_dict()`` (``config.replace(...)``
    for an ``EnvConfig``)."""
    _deprecated("make_config(...)", "EnvConfig(config, **overrides)")
    return env_config(config, **overrides).to_dict()


def make_params(
    params: Mapping[str, Any] | Params | None = None, **overrides: Any
) -> dict[str, Any]:
    """Deprecated: ``Params(params, **overrides).to_dict()``."""
    _deprecated("make_params(...)", "Params(params, **overrides)")
    return Params(params, **overrides).to_dict()


def make_gains(gains: Mapping[str, Any] | Gains | None = None, **overrides: Any) -> dict[str, Any]:
    """Deprecated: ``Gains(gains, **overrides).to_dict()``."""
    _deprecated("make_gains(...)", "Gains(gains, **overrides)")
    return Gains(gains, **overrides).to_dict()


def make_targets(
    targets: Mapping[str, Any] | Targets | None = None,
    params: Mapping[str, Any] | Params | None = None,
    **overrides: Any,
) -> dict[str, Any]:
    """Deprecated: ``Targets(targets, **overrides)``, then ``.validate(params)``."""
    _deprecated("make_targets(...)", "Targets(targets, **overrides).validate(params)")
    t = Targets(targets, **overrides)
    t.validate(params)
    return t.to_dict()
