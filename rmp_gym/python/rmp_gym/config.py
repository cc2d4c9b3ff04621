"""Build `EnvConfig`, `Params`, `Gains` and `Targets` from keyword arguments.

The Rust serde structs are the one source of truth: Python merges keyword arguments
into their defaults, sends them as JSON, and gets back the complete, validated
configuration (an unknown key or a bad value raises ``ValueError`` naming the field;
a section that is not a dict raises ``TypeError`` naming it).

Envs report their configuration read-only (:func:`freeze`): editing it would change
nothing in the env, so it raises ``TypeError``; ``copy.deepcopy`` (or :func:`thaw`) gives
an editable plain copy, and runtime changes go through the envs' ``set_config``.
"""

from __future__ import annotations

import copy
import json
from collections.abc import Mapping
from typing import Any, NoReturn, overload

import numpy as np

from rmp_gym import _rmp_gym

_PARAMS, _GAINS, _TARGETS, _CONFIG = (json.loads(s) for s in _rmp_gym.defaults_json())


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


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, Mapping):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    return value


def _check_mapping(value: Any, field: str) -> None:
    if not isinstance(value, Mapping):
        raise TypeError(f"{field}: expected a dict, got {type(value).__name__} {value!r}")


def _merge(base: dict[str, Any], overrides: Any, field: str = "") -> dict[str, Any]:
    """``base`` with ``overrides`` merged in key by key; a section of ``base`` (a dict)
    can only be overridden by a dict (``TypeError`` naming it otherwise)."""
    _check_mapping(overrides, field or "config")
    out: dict[str, Any] = thaw(base)
    for key, value in overrides.items():
        path = f"{field}.{key}" if field else str(key)
        if isinstance(out.get(key), dict):
            _check_mapping(value, path)
            out[key] = _merge(out[key], value, path)
        else:
            out[key] = _jsonable(value)
    return out


def _check_finite(value: Any, field: str) -> None:
    """JSON has no NaN or infinity (the core's parser would reject the whole document
    without naming the field): raise ``ValueError`` naming the first such entry."""
    if isinstance(value, dict):
        for k, v in value.items():
            _check_finite(v, f"{field}.{k}" if field else str(k))
    elif isinstance(value, list):
        for i, v in enumerate(value):
            _check_finite(v, f"{field}[{i}]")
    elif isinstance(value, float) and not np.isfinite(value):
        raise ValueError(f"{field} must be finite, got {value}")


def default_config() -> dict[str, Any]:
    """The default task's configuration (a fresh copy)."""
    return copy.deepcopy(_CONFIG)


def preset_config(
    name: str, config: dict[str, Any] | None = None, **overrides: Any
) -> dict[str, Any]:
    """The complete, validated configuration of a named task of the core
    (``EnvConfig::preset``: ``"balance"``, RMPBalance-v0's defaults, or ``"swing_up"``,
    RMPSwingUp-v0's), with ``config`` and keyword overrides merged in as by
    :func:`make_config`. ``ValueError`` naming ``preset`` for an unknown name."""
    if not isinstance(name, str):
        raise TypeError(f"preset: expected a str, got {type(name).__name__} {name!r}")
    base = json.loads(_rmp_gym.preset_json(name))
    return make_config(_merge(base, {} if config is None else config), **overrides)


def make_config(config: dict[str, Any] | None = None, **overrides: Any) -> dict[str, Any]:
    """The complete, validated configuration: defaults, then ``config``, then keyword
    overrides, merged key by key (nested dicts too)."""
    merged = _merge(_merge(_CONFIG, {} if config is None else config), overrides)
    _check_finite(merged, "")
    return json.loads(_rmp_gym.validate_config(json.dumps(merged)))


def make_params(params: dict[str, Any] | None = None, **overrides: Any) -> dict[str, Any]:
    """Complete, validated physical parameters (defaults: the paper's Section 5)."""
    merged = _merge(
        _merge(_PARAMS, {} if params is None else params, "params"), overrides, "params"
    )
    _check_finite(merged, "params")
    return json.loads(_rmp_gym.validate_params(json.dumps(merged)))


def make_gains(gains: dict[str, Any] | None = None, **overrides: Any) -> dict[str, Any]:
    """Complete, validated Theorem 1 gains (defaults: the paper's Section 5)."""
    merged = _merge(_merge(_GAINS, {} if gains is None else gains, "gains"), overrides, "gains")
    _check_finite(merged, "gains")
    return json.loads(_rmp_gym.validate_gains(json.dumps(merged)))


def make_targets(
    targets: dict[str, Any] | None = None, params: dict[str, Any] | None = None, **overrides: Any
) -> dict[str, Any]:
    """Complete, validated targets ``rho_e``, ``s_e``, ``e2`` (checked against ``params``)."""
    merged = _merge(
        _merge(_TARGETS, {} if targets is None else targets, "targets"), overrides, "targets"
    )
    _check_finite(merged, "targets")
    return json.loads(_rmp_gym.validate_targets(json.dumps(merged), dumps(make_params(params))))


@overload
def dumps(d: Mapping[str, Any]) -> str: ...
@overload
def dumps(d: None) -> None: ...
@overload
def dumps(d: Mapping[str, Any] | None) -> str | None: ...
def dumps(d: Mapping[str, Any] | None) -> str | None:
    """JSON for the compiled module (``None`` stays ``None``: the defaults)."""
    return None if d is None else json.dumps(_jsonable(d))
