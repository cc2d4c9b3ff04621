"""Build `EnvConfig`, `Params`, `Gains` and `Targets` from keyword arguments.

The Rust serde structs are the one source of truth: Python merges keyword arguments
into their defaults, sends them as JSON, and gets back the complete, validated
configuration (an unknown key or a bad value raises ``ValueError`` naming the field).
"""

from __future__ import annotations

import copy
import json
from typing import Any

import numpy as np

from rmp_gym import _rmp_gym

_PARAMS, _GAINS, _TARGETS, _CONFIG = (json.loads(s) for s in _rmp_gym.defaults_json())


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_jsonable(v) for v in value]
    return value


def _merge(base: dict[str, Any], overrides: dict[str, Any]) -> dict[str, Any]:
    out = copy.deepcopy(base)
    for key, value in overrides.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = _merge(out[key], value)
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


def make_config(config: dict[str, Any] | None = None, **overrides: Any) -> dict[str, Any]:
    """The complete, validated configuration: defaults, then ``config``, then keyword
    overrides, merged key by key (nested dicts too)."""
    merged = _merge(_merge(_CONFIG, config or {}), overrides)
    _check_finite(merged, "")
    return json.loads(_rmp_gym.validate_config(json.dumps(merged)))


def make_params(params: dict[str, Any] | None = None, **overrides: Any) -> dict[str, Any]:
    """Complete, validated physical parameters (defaults: the paper's Section 5)."""
    merged = _merge(_merge(_PARAMS, params or {}), overrides)
    _check_finite(merged, "params")
    return json.loads(_rmp_gym.validate_params(json.dumps(merged)))


def make_gains(gains: dict[str, Any] | None = None, **overrides: Any) -> dict[str, Any]:
    """Complete, validated Theorem 1 gains (defaults: the paper's Section 5)."""
    merged = _merge(_merge(_GAINS, gains or {}), overrides)
    _check_finite(merged, "gains")
    return json.loads(_rmp_gym.validate_gains(json.dumps(merged)))


def make_targets(
    targets: dict[str, Any] | None = None, params: dict[str, Any] | None = None, **overrides: Any
) -> dict[str, Any]:
    """Complete, validated targets ``rho_e``, ``s_e``, ``e2`` (checked against ``params``)."""
    merged = _merge(_merge(_TARGETS, targets or {}), overrides)
    _check_finite(merged, "targets")
    return json.loads(_rmp_gym.validate_targets(json.dumps(merged), dumps(make_params(params))))


def dumps(d: dict[str, Any] | None) -> str | None:
    """JSON for the compiled module (``None`` stays ``None``: the defaults)."""
    return None if d is None else json.dumps(_jsonable(d))
