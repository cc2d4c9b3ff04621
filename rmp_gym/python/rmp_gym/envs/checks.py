"""Validation at the envs' boundary: every check raises ``ValueError``/``TypeError``
naming the field, before anything changes."""

from __future__ import annotations

from collections.abc import Collection, Mapping
from typing import Any

import numpy as np
from numpy.typing import NDArray

from rmp_gym import _rmp_gym
from rmp_gym.config import EnvConfig
from rmp_gym.physics import as_state_array

SEED_LIMIT = 2**64
"""Seeds are integers in ``[0, 2**64)``, the core's ``u64``."""


def check_actions(actions: Any, shape: tuple[int, ...]) -> NDArray[np.float32]:
    """Validate an action batch: a floating array of ``shape``; returns it as contiguous
    float32. Non-finite values are rejected by the core, before any state changes.

    A wider float (float64) is clipped to the box before it is rounded to float32: a
    finite action past float32's range is clipped like any other out-of-box action (the
    core clips to the same values), rather than overflowing to ``inf`` and being refused;
    a non-finite one is refused here, by the same rule as the core's."""
    a = np.asarray(actions)
    if a.dtype.kind != "f":
        raise ValueError(f"actions: expected a floating-point array, got dtype {a.dtype}")
    if a.shape != shape:
        raise ValueError(f"actions: expected shape {shape}, got {a.shape}")
    if a.dtype.itemsize > 4:
        bad = ~np.isfinite(a)
        if bad.any():
            k = int(np.flatnonzero(bad)[0])
            env, comp = divmod(k, shape[-1])
            where = f"env {env}, component {comp}" if len(shape) == 2 else f"component {comp}"
            raise ValueError(f"actions: non-finite value at {where}")
        a = np.clip(a, -1.0, 1.0)
    return np.ascontiguousarray(a, dtype=np.float32)


def check_seed(seed: Any, offset: int = 0, field: str = "seed") -> int | None:
    """A seed as an int in ``[0, 2**64 − offset)`` (``None`` passes), so that the seeds
    ``seed + i`` of ``offset + 1`` envs are all valid; ``ValueError`` naming ``field``
    otherwise (a float, a string or a bool included: nothing is coerced)."""
    if seed is None:
        return None
    if isinstance(seed, bool | np.bool_) or not isinstance(seed, int | np.integer):
        raise ValueError(f"{field}: expected a non-negative int, got {seed!r}")
    if not 0 <= int(seed) < SEED_LIMIT - offset:
        raise ValueError(f"{field}: {seed} is outside [0, 2**64 - {offset + 1}]")
    return int(seed)


_COUNT_LIMITS = {"num_envs": _rmp_gym.MAX_ENVS, "threads": _rmp_gym.MAX_THREADS}


def check_count(value: Any, field: str) -> int:
    """An int given as an int (``numpy`` integers too): ``TypeError`` naming ``field``
    for a bool, a float or a string instead of truncating or parsing it, and
    ``ValueError`` outside ``[1, bound]`` with the core's bound (``rmp_core::bounds``:
    ``MAX_ENVS``, ``MAX_THREADS``), which the core checks again."""
    if isinstance(value, bool | np.bool_) or not isinstance(value, int | np.integer):
        raise TypeError(f"{field}: expected an int, got {type(value).__name__} {value!r}")
    limit = _COUNT_LIMITS.get(field)
    if int(value) < 1 or (limit is not None and int(value) > limit):
        raise ValueError(f"{field}: {value} is outside [1, {limit}]")
    return int(value)


def check_options(options: Any, allowed: Collection[str]) -> Mapping[str, Any]:
    """Reset options: ``None`` or a dict whose keys are among ``allowed`` (an unknown key
    would be silently ignored otherwise)."""
    if options is None:
        return {}
    if not isinstance(options, Mapping):
        raise TypeError(f"options: expected a dict or None, got {type(options).__name__}")
    unknown = sorted(str(k) for k in options if k not in allowed)
    if unknown:
        raise ValueError(f"options: unknown key(s) {unknown}, expected some of {sorted(allowed)}")
    return options


def checked_state(
    state: Any, config: EnvConfig | Mapping[str, Any], field: str = "state"
) -> NDArray[np.float64]:
    """A start state as the core's 32 float64 values, validated against ``config``'s
    limits and model exactly as a reset from it would be (``ValueError`` naming the
    field; prefixed with ``field`` when it is not plain ``"state"``)."""
    try:
        x = as_state_array(state)
        if isinstance(config, EnvConfig):
            _rmp_gym.validate_state(x, config.params, config.model)
        else:
            _rmp_gym.validate_state(x, config["params"], str(config["model"]))
    except (TypeError, ValueError) as e:
        if field == "state":
            raise
        raise type(e)(f"{field}: {e}") from None
    return x


def checked_state_batch(
    states: Any,
    config: EnvConfig | Mapping[str, Any],
    num_envs: int,
    selected: NDArray[np.bool_],
) -> NDArray[np.float64]:
    """``options["state"]`` of a vector env: an ``(N, 32)`` array whose rows of the
    envs to reset (``selected``) are validated; the other rows are not read."""
    a = np.asarray(states)
    if a.dtype.kind not in "fiu":
        raise TypeError(f"options.state: expected real numbers, got dtype {a.dtype}")
    if a.shape != (num_envs, _rmp_gym.STATE_LEN):
        raise ValueError(
            f"options.state: expected shape ({num_envs}, {_rmp_gym.STATE_LEN}), got {a.shape}"
        )
    out = np.array(a, dtype=np.float64)
    for i in np.flatnonzero(selected):
        out[i] = checked_state(out[i], config, f"options.state[{i}]")
    return out
