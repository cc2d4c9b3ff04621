"""The generated environment reference (scripts/env_docs.py) against the code it reads.

The page's bounds are read from the Rust `validate()` methods; here each one is checked
against the validator itself: a value just past it is rejected with a `ValueError` naming
the field, and an inclusive bound's end point is accepted. The page's fields are the
config's fields, each documented, with the core's defaults.
"""

from __future__ import annotations

import copy
import math
import re
from typing import Any

import pytest

import rmp_gym
from scripts import env_docs

SRC = env_docs.parse_rust()
DEFAULTS = rmp_gym.default_config()
LEAVES = dict(env_docs._leaves("", SRC.structs[env_docs.ROOT_STRUCT], SRC))
CONFIG_CHECKS = [c for c in SRC.checks if c.path in LEAVES]


def _flatten(d: dict[str, Any], prefix: str = "") -> list[str]:
    out = []
    for k, v in d.items():
        if isinstance(v, dict):
            out += _flatten(v, f"{prefix}{k}.")
        else:
            out.append(f"{prefix}{k}")
    return out


def _with(path: str, value: Any) -> dict[str, Any]:
    cfg = copy.deepcopy(DEFAULTS)
    *head, last = path.split(".")
    d = cfg
    for part in head:
        d = d[part]
    d[last] = value
    return cfg


def _resolve(expr: str) -> float:
    expr = re.sub(r"(\.into\(\)|\s+as\s+\w+)$", "", expr.strip())
    if expr.startswith("-"):
        return -_resolve(expr[1:])
    if (name := expr.split("::")[-1]) in SRC.consts:  # `bounds::MAX_SUBSTEPS`, `OMEGA_LIMIT`
        return _resolve(SRC.consts[name].replace("_", ""))
    if expr in ("f64::MAX", "f64::INFINITY"):
        return math.inf
    if m := re.fullmatch(r"params\.(\w+)", expr):
        return float(DEFAULTS["params"][m.group(1)])
    return float(expr)


def _set_like(default: Any, value: float, per_component: bool) -> Any:
    """``value`` in the shape of ``default``: a scalar, or component 0 (per-component
    checks) or every component of a list."""
    if isinstance(default, list) and default and isinstance(default[0], list):
        return [[value] * 3 for _ in range(3)]
    if isinstance(default, list):
        return [value, *default[1:]] if per_component else [value] * len(default)
    return value


def _accepted_by_a_task(path: str, value: Any) -> None:
    """``value`` at ``path`` is valid in the defaults of some registered task: a bound
    that another field narrows (``start.max_tilt_deg`` ≤ 89 while ``terminate_on_fall``
    holds) is reached where that field allows it (RMPSwingUp-v0: 180)."""
    errors = []
    for preset in dict.fromkeys(rmp_gym.TASKS.values()):
        cfg = rmp_gym.preset_config(preset)
        *head, last = path.split(".")
        d = cfg
        for part in head:
            d = d[part]
        d[last] = value
        try:
            rmp_gym.make_config(cfg)
            return
        except ValueError as e:
            errors.append(str(e))
    # Another rule across fields (ρ_min < ρ_max) may refuse an end by its own message.
    own = [e for e in errors if e.startswith(f"{path} = ")]
    if own:
        pytest.fail(f"{path} = {value!r} rejected by every task: {errors}")


def _rejects(path: str, value: Any) -> str:
    with pytest.raises(ValueError) as err:
        rmp_gym.make_config(_with(path, value))
    return str(err.value)


def test_every_config_field_is_on_the_page_and_documented() -> None:
    assert sorted(LEAVES) == sorted(_flatten(DEFAULTS))
    undocumented = [p for p, f in LEAVES.items() if not f.doc.strip()]
    assert undocumented == []


def test_every_numeric_field_states_a_bound() -> None:
    numeric = [p for p, f in LEAVES.items() if f.type not in SRC.enums and f.type != "bool"]
    bounded = {c.path for c in CONFIG_CHECKS}
    assert [p for p in numeric if p not in bounded] == []


@pytest.mark.parametrize(
    "check", [c for c in CONFIG_CHECKS if c.kind != "rule"], ids=lambda c: f"{c.path}:{c.kind}"
)
def test_bound_matches_the_validator(check: env_docs.Check) -> None:
    default = env_docs._get(DEFAULTS, check.path)
    per = check.per_component
    if check.kind == "positive":
        assert check.path in _rejects(check.path, _set_like(default, 0.0, per))
        assert check.path in _rejects(check.path, _set_like(default, -1.0, per))
    elif check.kind == "range":
        lo, hi = (_resolve(a) for a in check.args[:2])
        step = 1 if isinstance(default, int) else 0.01  # counts are integers
        cast = int if isinstance(default, int) else float
        assert check.path in _rejects(check.path, _set_like(default, cast(lo - step), per))
        if math.isfinite(hi):
            assert check.path in _rejects(check.path, _set_like(default, cast(hi + step), per))
        # inclusive numeric ends pass this check (the lower one unless also `> 0`); another
        # rule across fields (ρ_min < ρ_max) may still refuse them, by its own message
        also_positive = any(c.path == check.path and c.kind == "positive" for c in CONFIG_CHECKS)
        if not any("params." in a for a in check.args):
            ends = [hi] if also_positive else [lo, hi]
            for end in (e for e in ends if math.isfinite(e)):
                _accepted_by_a_task(check.path, _set_like(default, cast(end), per))
    elif check.kind == "finite":
        assert check.path in _rejects(check.path, _set_like(default, math.nan, per))
    elif check.kind == "spd":
        bad = [[-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]
        assert check.path in _rejects(check.path, bad)
        if check.condition:  # "zero, or ...": zero is accepted
            rmp_gym.make_config(_with(check.path, [[0.0] * 3 for _ in range(3)]))
    elif check.kind == "rotation":
        assert check.path in _rejects(check.path, [[2.0, 0, 0], [0, 1.0, 0], [0, 0, 0.5]])
    else:
        pytest.fail(f"no test for check kind {check.kind}")


def test_rules_name_real_fields() -> None:
    rules = [c for c in SRC.checks if c.kind == "rule" and c.path.split(".")[0] in DEFAULTS]
    assert rules, "the validate() parser found no rules"
    groups = {p.rsplit(".", 1)[0] for p in LEAVES} | set(LEAVES)
    assert [c.path for c in rules if c.path not in groups] == []


def test_page_has_every_field_with_its_default() -> None:
    (env_id,) = [e for e in env_docs.env_ids() if e == "RMPBalance-v0"]
    page = env_docs.env_page(env_id, SRC)
    for path in LEAVES:
        row = next(line for line in page.splitlines() if line.startswith(f"| `{path}` |"))
        default = env_docs.format_value(env_docs._get(DEFAULTS, path))
        assert f"`{env_docs._cell(default)}`" in row, (path, row)
    assert "| `start.max_tilt_deg` |" in page and "in [0, 180]" in page
    assert "at most 89 while terminate_on_fall holds" in page
    assert "N·s" in next(line for line in page.splitlines() if "`pushes.impulse`" in line)


def test_units_are_read_from_the_doc_comments() -> None:
    assert env_docs.unit_of("Impulse magnitude range `[min, max]` (N·s), uniform") == "N·s"
    assert env_docs.unit_of("Leg inertia `J_L0` about the CoM, in {L} (kg·m²).") == "kg·m²"
    assert env_docs.unit_of("Largest tilt from upright (degrees); the tilt") == "°"
    assert env_docs.unit_of("Probability of a push at each control step.") == "—"
