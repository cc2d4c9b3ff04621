"""The core's config spec (``EnvConfig.fields()``) against the validator, and the
generated environment reference (scripts/env_docs.py) against the spec.

Each bound of the spec is checked against the validator itself: a value just past it is
rejected with a ``ValueError`` naming the field, and an inclusive bound's end point is
accepted. The page lists exactly the spec's fields, each documented, with the task's
defaults; no Rust is parsed.
"""

from __future__ import annotations

import copy
import math
from typing import Any

import pytest

import rmp_gym
from rmp_gym import EnvConfig
from scripts import env_docs

FIELDS = env_docs.config_fields()
DEFAULTS = EnvConfig().to_dict()
LEAVES = {f["path"]: f for f in FIELDS if f["kind"] != "section"}
BOUNDED = [f for f in LEAVES.values() if f["bound"]["kind"] != "any"]


def _flatten(d: dict[str, Any], prefix: str = "") -> list[str]:
    out = []
    for k, v in d.items():
        if isinstance(v, dict):
            out += _flatten(v, f"{prefix}{k}.")
        else:
            out.append(f"{prefix}{k}")
    return out


def _set(cfg: dict[str, Any], path: str, value: Any) -> dict[str, Any]:
    *head, last = path.split(".")
    d = cfg
    for part in head:
        d = d[part]
    d[last] = value
    return cfg


def _like(field: dict[str, Any], value: float) -> Any:
    """``value`` in the shape of the field: a scalar, or in component 0 of a vector (the
    others at their defaults), or in every entry of a matrix."""
    default = field["default"]
    if field["kind"] == "matrix":
        return [[value] * 3 for _ in range(3)]
    if field["kind"] == "vector":
        return [value, *default[1:]]
    return value


def _rejects(path: str, value: Any) -> str:
    with pytest.raises(ValueError) as err:
        EnvConfig(_set(copy.deepcopy(DEFAULTS), path, value))
    return str(err.value)


def _accepted_by_a_task(path: str, value: Any) -> None:
    """``value`` at ``path`` is valid in the defaults of some registered task: a bound
    that another field narrows (``start.max_tilt_deg`` ≤ 89 while ``terminate_on_fall``
    holds) is reached where that field allows it (RMPSwingUp-v0: 180). Another rule across
    fields (``rho_min < rho_max``) may still refuse an end, by its own message."""
    errors = []
    for preset in dict.fromkeys(rmp_gym.TASKS.values()):
        try:
            EnvConfig(_set(EnvConfig.preset(preset).to_dict(), path, value))
            return
        except ValueError as e:
            errors.append(str(e))
    own = [e for e in errors if e.startswith(f"{path} = ") or e.startswith(f"{path}[0] = ")]
    if own:
        pytest.fail(f"{path} = {value!r} rejected by every task: {errors}")


def test_the_spec_lists_every_field_once_each_documented() -> None:
    assert sorted(LEAVES) == sorted(_flatten(DEFAULTS))
    assert len({f["path"] for f in FIELDS}) == len(FIELDS)
    assert [f["path"] for f in FIELDS if not f["doc"].strip()] == []
    for f in LEAVES.values():
        assert f["default"] == env_docs._get(DEFAULTS, f["path"]), f["path"]


def test_every_number_states_a_bound() -> None:
    numeric = [p for p, f in LEAVES.items() if f["kind"] not in ("bool", "choice")]
    assert [p for p in numeric if LEAVES[p]["bound"]["kind"] == "any"] == []


@pytest.mark.parametrize("field", BOUNDED, ids=lambda f: f"{f['path']}:{f['bound']['kind']}")
def test_bound_matches_the_validator(field: dict[str, Any]) -> None:
    path, b = field["path"], field["bound"]
    kind = b["kind"]
    if kind in ("range", "count", "positive"):
        lo = 0.0 if kind == "positive" else b["min"]
        hi = b["max"]
        step, cast = (1, int) if kind == "count" else (0.01, float)
        assert path in _rejects(path, _like(field, cast(lo - step)))
        if kind == "positive":
            assert path in _rejects(path, _like(field, 0.0))
        if math.isfinite(hi):
            assert path in _rejects(path, _like(field, cast(hi + step)))
        if kind != "count":  # a count has no NaN
            assert path in _rejects(path, _like(field, math.nan))
        # The inclusive ends pass (not a positive field's 0).
        for end in (hi,) if kind == "positive" else (lo, hi):
            if math.isfinite(end):
                _accepted_by_a_task(path, _like(field, cast(end)))
    elif kind == "finite":
        assert path in _rejects(path, _like(field, math.nan))
    elif kind in ("spd", "spd_or_zero"):
        bad = [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
        assert path in _rejects(path, bad)
        assert path in _rejects(path, [[1.0, 0.5, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
        zero = [[0.0] * 3 for _ in range(3)]
        if kind == "spd_or_zero":
            EnvConfig(_set(copy.deepcopy(DEFAULTS), path, zero))
        else:
            assert path in _rejects(path, zero)
    elif kind == "rotation":
        assert path in _rejects(path, [[2.0, 0, 0], [0, 1.0, 0], [0, 0, 0.5]])
    else:
        pytest.fail(f"no test for bound kind {kind}")


def test_every_choice_is_accepted_and_nothing_else() -> None:
    for f in (f for f in LEAVES.values() if f["kind"] == "choice"):
        for c in f["choices"]:
            assert c["doc"]
            EnvConfig(_set(copy.deepcopy(DEFAULTS), f["path"], c["name"]))
        assert f["path"] in _rejects(f["path"], "no_such_choice")


def test_page_has_every_field_with_its_default_unit_and_bound() -> None:
    page = env_docs.env_page("RMPBalance-v0", FIELDS)
    for path, f in LEAVES.items():
        row = next(line for line in page.splitlines() if line.startswith(f"| `{path}` |"))
        default = env_docs.format_value(env_docs._get(DEFAULTS, path))
        assert f"`{env_docs._cell(default)}`" in row, (path, row)
        assert f"| {env_docs.unit_of(f)} |" in row, (path, row)
        assert env_docs._cell(env_docs.describe(f)) in row, (path, row)
    row = next(line for line in page.splitlines() if line.startswith("| `start.max_tilt_deg` |"))
    assert "in [0, 180]" in row and "at most 89 while `terminate_on_fall` holds" in row
    assert "N·s" in next(line for line in page.splitlines() if "`pushes.impulse`" in line)
    swing = env_docs.env_page("RMPSwingUp-v0", FIELDS)
    assert "| `start.max_tilt_deg` |" in swing and "| `180` |" in next(
        line for line in swing.splitlines() if line.startswith("| `start.max_tilt_deg` |")
    )


def test_bounds_and_units_read_as_a_person_writes_them() -> None:
    by = {f["path"]: f for f in FIELDS}
    assert env_docs.describe(by["dt"]) == "in [1e−06, 1]"
    assert env_docs.describe(by["substeps"]) == f"in [1, {rmp_gym._rmp_gym.MAX_SUBSTEPS}]"
    assert env_docs.describe(by["obs_noise_std"]) == "≥ 0"
    assert env_docs.describe(by["action.tau_l"]) == "each component in (0, 1000000000]"
    assert env_docs.describe(by["params.d"]).startswith("zero, or symmetric positive definite")
    # A rule across fields is stated beside the bound, where the validator's code checks it.
    assert env_docs.describe(by["targets.rho_e"]) == "finite; in [params.rho_min, params.rho_max]"
    assert env_docs.describe(by["params.rho_max"]).endswith("; more than rho_min")
    with pytest.raises(ValueError, match=r"^params\.rho_max: must exceed rho_min"):
        EnvConfig(params={"rho_min": 0.5, "rho_max": 0.4})
    assert env_docs.unit_of(by["start.max_tilt_deg"]) == "°"
    assert env_docs.unit_of(by["pushes.probability"]) == "—"
