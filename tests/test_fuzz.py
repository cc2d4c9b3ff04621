"""Property-based fuzzing (hypothesis) of everything a user passes in: configurations,
states, actions, seeds, physics parameters. Each property says what must hold for every
input: the call either works, and then its outputs are finite and inside their boxes, or
it raises ``ValueError``/``TypeError`` whose message starts with the field path it
rejects, and the env is exactly as before (its core snapshot is unchanged).

CI runs the ``ci`` profile (derandomised, a bounded number of examples, about half a
minute in all); ``HYPOTHESIS_PROFILE=fuzz pytest tests/test_fuzz.py`` searches longer.
"""

from __future__ import annotations

import math
import os
import re
from collections.abc import Iterator
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st

import rmp_gym
from rmp_gym import RMPBalanceVectorEnv, physics
from rmp_gym.sb3 import RMPVecEnv

settings.register_profile(
    "ci",
    max_examples=60,
    derandomize=True,
    deadline=None,
    database=None,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile(
    "fuzz", max_examples=3000, deadline=None, suppress_health_check=[HealthCheck.too_slow]
)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "ci"))

DEFAULT = rmp_gym.EnvConfig().to_dict()


def _paths(d: Any, prefix: str = "") -> Iterator[str]:
    if isinstance(d, dict):
        for k, v in d.items():
            p = f"{prefix}.{k}" if prefix else k
            yield p
            yield from _paths(v, p)


CONFIG_PATHS = set(_paths(DEFAULT))
TOP_FIELDS = ["config", "seed", "state", "actions", "options", "num_envs", "threads", "params"]


def named_field(message: str) -> str:
    """The field path a message starts with (``params.j_l0[1]: ...`` → ``params.j_l0``)."""
    head = re.split(r"[\s:=]", message.strip(), maxsplit=1)[0]
    return re.sub(r"\[\d+\]", "", head)


def assert_names_a_field(err: BaseException, allowed: set[str]) -> None:
    field = named_field(str(err))
    ok = field in allowed or any(field == a.split(".")[0] for a in allowed)
    assert ok, f"{type(err).__name__} does not start with a field path: {err}"


# -- values of every kind, the nasty ones often ------------------------------------------

finite = st.floats(allow_nan=False, allow_infinity=False)
anything_numeric = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0.0, -0.0, 1e-300, -1.0, 1e308, -1e308, 2.0**64, float("nan")]),
    st.integers(min_value=-(2**70), max_value=2**70),
)
junk = st.one_of(
    anything_numeric,
    st.booleans(),
    st.none(),
    st.text(max_size=5),
    st.lists(finite, max_size=4),
    st.dictionaries(st.text(max_size=4), finite, max_size=2),
)


def _leaf_paths(d: Any, prefix: str = "") -> Iterator[tuple[str, Any]]:
    for k, v in d.items():
        p = f"{prefix}.{k}" if prefix else k
        if isinstance(v, dict):
            yield from _leaf_paths(v, p)
        else:
            yield p, v


LEAVES = dict(_leaf_paths(DEFAULT))


@st.composite
def mutated_value(draw: st.DrawFn, default: Any) -> Any:
    """A value near the default's kind (scaled, an entry changed) or junk."""
    if isinstance(default, bool):
        return draw(st.one_of(st.booleans(), junk))
    if isinstance(default, int | float):
        return draw(st.one_of(st.floats(-1e3, 1e3).map(lambda f: f * default), junk))
    if isinstance(default, list):
        arr = np.array(default, dtype=object)
        flat = arr.reshape(-1)
        i = draw(st.integers(0, len(flat) - 1))
        flat[i] = draw(anything_numeric)
        return draw(st.one_of(st.just(arr.tolist()), junk))
    return draw(junk)


@st.composite
def config_overrides(draw: st.DrawFn) -> tuple[dict[str, Any], set[str]]:
    """1–3 fields of the configuration changed, as keyword arguments."""
    paths = draw(st.lists(st.sampled_from(sorted(LEAVES)), min_size=1, max_size=3, unique=True))
    kwargs: dict[str, Any] = {}
    for path in paths:
        *head, last = path.split(".")
        node = kwargs
        for part in head:
            node = node.setdefault(part, {})
        node[last] = draw(mutated_value(LEAVES[path]))
    if draw(st.booleans()) and draw(st.integers(0, 9)) == 0:
        kwargs[draw(st.sampled_from(["bogus", "start"]))] = {"nope": 1.0}
    return kwargs, set(paths)


def assert_outputs_in_box(env: Any, obs: Any, reward: Any = None) -> None:
    space = env.observation_space
    assert np.all(np.isfinite(obs)) and space.contains(np.asarray(obs, dtype=np.float32))
    if reward is not None:
        r = np.asarray(reward, dtype=np.float64)
        assert np.all(np.isfinite(r)) and np.all((r >= 0) & (r <= 1))


@given(config_overrides(), st.integers(0, 2**32))
def test_any_config_builds_a_working_env_or_names_the_field(
    case: tuple[dict[str, Any], set[str]], seed: int
) -> None:
    kwargs, _ = case
    try:
        # The env itself: `gym.make` keeps `max_episode_steps` for its own TimeLimit.
        env = rmp_gym.RMPBalanceEnv(**kwargs)
    except (ValueError, TypeError) as err:
        assert_names_a_field(err, CONFIG_PATHS | {"bogus", "config", "start.nope"})
        return
    obs, _ = env.reset(seed=seed)
    assert_outputs_in_box(env, obs)
    rng = np.random.default_rng(seed)
    for _ in range(20):
        a = rng.uniform(-2, 2, 7).astype(np.float32)
        obs, reward, terminated, truncated, info = env.step(a)
        assert_outputs_in_box(env, obs, reward)
        assert not math.isnan(info["energy"]) and not math.isnan(info["lyapunov"])
        if terminated or truncated:
            obs, _ = env.reset()


# -- states ------------------------------------------------------------------------------


def _rotation(q: list[float]) -> np.ndarray:
    w, x, y, z = np.asarray(q) / np.linalg.norm(q)
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


quaternion = st.lists(st.floats(-1, 1), min_size=4, max_size=4).filter(
    lambda q: np.linalg.norm(q) > 0.1
)


@st.composite
def states(draw: st.DrawFn) -> np.ndarray:
    """Plausible states (random attitudes, values near the limits) with, often, one
    component replaced by anything."""
    x = physics.paper_initial_state()
    x.rho = draw(st.floats(0.1, 0.7))
    x.r_l = _rotation(draw(quaternion))
    x.r_pl = _rotation(draw(quaternion))
    x.omega_l = np.array(draw(st.lists(st.floats(-60, 60), min_size=3, max_size=3)))
    x.s = np.array(draw(st.lists(st.floats(-0.05, 0.2), min_size=3, max_size=3)))
    a = x.to_array()
    if draw(st.booleans()):
        a[draw(st.integers(0, 31))] = draw(anything_numeric.map(float))
    return a


def _made_env() -> Any:
    env = gym.make("RMPBalance-v0", obs_noise_std=0.01, pushes={"probability": 0.2})
    env.reset(seed=5)
    env.step(np.zeros(7, np.float32))
    return env


@given(states())
@settings(suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
def test_any_start_state_is_used_or_refused_without_change(x: np.ndarray) -> None:
    env = _made_env()
    before = env.unwrapped._core.snapshot()
    try:
        obs, _ = env.reset(options={"state": x})
    except (ValueError, TypeError) as err:
        assert named_field(str(err)).startswith("state"), err
        assert env.unwrapped._core.snapshot() == before
        return
    assert_outputs_in_box(env, obs)
    np.testing.assert_array_equal(env.unwrapped.state, x)


# -- actions -----------------------------------------------------------------------------

action_arrays = st.one_of(
    st.lists(anything_numeric.map(float), min_size=7, max_size=7).map(np.array),
    st.tuples(
        st.sampled_from([np.float16, np.float32, np.float64]),
        st.lists(st.floats(width=16, allow_nan=True, allow_infinity=True), min_size=7, max_size=7),
    ).map(lambda t: np.array(t[1], dtype=t[0])),
    st.lists(finite, min_size=0, max_size=9).map(np.array),
    junk,
)


@given(action_arrays)
def test_any_action_steps_in_the_box_or_is_refused_without_change(action: Any) -> None:
    env = _made_env()
    before = env.unwrapped._core.snapshot()
    try:
        obs, reward, *_ = env.step(action)
    except (ValueError, TypeError) as err:
        assert named_field(str(err)) == "actions", err
        assert env.unwrapped._core.snapshot() == before
        return
    assert_outputs_in_box(env, obs, reward)


@given(st.lists(anything_numeric.map(float), min_size=3 * 7, max_size=3 * 7))
def test_any_action_batch_of_the_vector_envs(values: list[float]) -> None:
    batch = np.array(values).reshape(3, 7)
    for venv in (RMPBalanceVectorEnv(3), RMPVecEnv(3, seed=0)):
        venv.reset() if isinstance(venv, RMPVecEnv) else venv.reset(seed=0)
        before = venv._core.snapshot()
        try:
            out = venv.step(batch)
        except (ValueError, TypeError) as err:
            assert named_field(str(err)) == "actions", err
            assert venv._core.snapshot() == before
            continue
        assert np.all(np.isfinite(out[0])) and np.all((out[1] >= 0) & (out[1] <= 1))


# -- seeds and counts --------------------------------------------------------------------

seeds = st.one_of(
    st.integers(min_value=-(2**70), max_value=2**70),
    st.floats(allow_nan=True),
    st.booleans(),
    st.text(max_size=3),
    st.none(),
    st.just(np.int64(3)),
    st.just(np.uint64(2**64 - 1)),
)


@given(seeds)
def test_any_seed_seeds_or_is_refused_without_change(seed: Any) -> None:
    env = _made_env()
    before = env.unwrapped._core.snapshot()
    valid = seed is None or (
        isinstance(seed, int | np.integer) and not isinstance(seed, bool) and 0 <= int(seed) < 2**64
    )
    try:
        env.reset(seed=seed)
    except (ValueError, TypeError) as err:
        assert not valid, f"valid seed {seed!r} refused: {err}"
        assert named_field(str(err)) == "seed", err
        assert env.unwrapped._core.snapshot() == before
        return
    assert valid, f"seed {seed!r} accepted"


@given(seeds)
def test_any_sb3_seed(seed: Any) -> None:
    venv = RMPVecEnv(2, seed=0)
    venv.reset()
    try:
        venv.seed(seed)
    except (ValueError, TypeError) as err:
        assert named_field(str(err)) == "seed", err
        venv.reset()  # still usable
        return
    venv.reset()


@given(st.one_of(st.integers(-5, 2**70), junk), st.one_of(st.integers(-5, 600), junk))
def test_any_env_and_thread_count(num_envs: Any, threads: Any) -> None:
    assume(not (isinstance(num_envs, int) and 64 < num_envs <= rmp_gym._rmp_gym.MAX_ENVS))
    try:
        venv = RMPBalanceVectorEnv(num_envs=num_envs, threads=threads)
    except (ValueError, TypeError, OverflowError) as err:
        assert named_field(str(err)) in ("num_envs", "threads"), err
        return
    venv.reset(seed=0)
    assert venv.num_envs == num_envs and venv.threads == threads


# -- physics -----------------------------------------------------------------------------

PARAM_LEAVES = {k.removeprefix("params."): v for k, v in LEAVES.items() if k.startswith("params.")}


@given(st.sampled_from(sorted(PARAM_LEAVES)), st.data())
def test_any_physics_parameter(key: str, data: st.DataObject) -> None:
    value = data.draw(mutated_value(PARAM_LEAVES[key]))
    x = physics.paper_initial_state()
    try:
        e = physics.energy(x, params={key: value})
        v = physics.lyapunov(x, params={key: value})
        _, tau_l, _ = physics.theorem1(x, params={key: value})
    except (ValueError, TypeError) as err:
        assert named_field(str(err)).startswith(("params", "state")), err
        return
    assert not math.isnan(e) and not math.isnan(v)
    assert np.all(np.isfinite(tau_l)) or not np.all(np.isfinite(x.to_array()))


if __name__ == "__main__":  # pragma: no cover
    pytest.main([__file__, "-q"])
