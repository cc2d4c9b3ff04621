"""What the Python package reads from the core instead of writing it again: the default
``physics.State``, the registered episode lengths, the envs' keywords (one per
``EnvConfig`` field) and the version."""

from __future__ import annotations

import importlib.metadata
import inspect
import re
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import rmp_gym
import rmp_gym.config
from rmp_gym import physics
from rmp_gym.sb3 import RMPVecEnv


def test_state_defaults_are_the_core_targets_at_rest() -> None:
    targets = rmp_gym.Targets().to_dict()
    x = physics.State(rho=0.3)
    np.testing.assert_array_equal(x.r_l, targets["e2"])
    np.testing.assert_array_equal(x.s, targets["s_e"])
    np.testing.assert_array_equal(x.r_pl, np.eye(3))
    for rate in (x.rho_dot, x.omega_l, x.omega_pl, x.s_dot):
        np.testing.assert_array_equal(rate, 0.0)
    # Each State has its own arrays.
    y = physics.State(rho=0.3)
    y.s[0] = 1.0
    assert x.s[0] == targets["s_e"][0]


def test_registered_episode_lengths_are_the_presets() -> None:
    for env_id, preset in rmp_gym.TASKS.items():
        steps = rmp_gym.EnvConfig.preset(preset).max_episode_steps
        assert gym.spec(env_id).max_episode_steps == steps


CONSTRUCTORS = {
    "RMPBalanceEnv": (rmp_gym.RMPBalanceEnv, "balance"),
    "RMPBalanceVectorEnv": (rmp_gym.RMPBalanceVectorEnv, "balance"),
    "RMPSwingUpEnv": (rmp_gym.RMPSwingUpEnv, "swing_up"),
    "RMPSwingUpVectorEnv": (rmp_gym.RMPSwingUpVectorEnv, "swing_up"),
    "RMPVecEnv": (RMPVecEnv, "balance"),
}


@pytest.mark.parametrize("name", CONSTRUCTORS)
def test_signature_takes_every_config_field(name: str) -> None:
    """``config=`` and then ``**overrides: Unpack[EnvConfigKwargs]``, whose keys are the
    core's top-level fields in its order, so that a new field cannot be left out of a
    constructor; the docstring's table shows each with the task's default."""
    cls, preset = CONSTRUCTORS[name]
    task = rmp_gym.EnvConfig.preset(preset).to_dict()
    params = inspect.signature(cls).parameters
    keywords = [p for p in params.values() if p.kind is inspect.Parameter.KEYWORD_ONLY]
    assert [p.name for p in keywords] == ["config"]
    rest = list(params.values())[-1]
    assert rest.kind is inspect.Parameter.VAR_KEYWORD
    assert rest.annotation == "Unpack[EnvConfigKwargs]"
    top = [f["path"] for f in rmp_gym.EnvConfig.fields() if "." not in f["path"]]
    assert list(rmp_gym.EnvConfigKwargs.__annotations__) == top == list(task)
    if name in ("RMPBalanceEnv", "RMPSwingUpEnv"):  # the table shows the task's values
        doc = cls.__doc__ or ""
        for field, value in task.items():
            assert f"| ``{field}`` | " in doc, field
            if not isinstance(value, dict):
                assert f"``{value!r}``" in doc, field


@pytest.mark.parametrize("name", CONSTRUCTORS)
def test_keywords_reach_the_config(name: str) -> None:
    cls, preset = CONSTRUCTORS[name]
    env = cls(dt=0.01, max_episode_steps=500, start={"max_tilt_deg": 20.0}, params=None)
    want = rmp_gym.EnvConfig.preset(
        preset, dt=0.01, max_episode_steps=500, start={"max_tilt_deg": 20.0}
    ).to_dict()
    assert rmp_gym.config.thaw(env.config) == want
    assert rmp_gym.config.thaw(cls().config) == rmp_gym.EnvConfig.preset(preset).to_dict()
    with pytest.raises(ValueError, match=r"^dtt: unknown field `dtt`, expected one of `model`"):
        cls(dtt=0.01)
    with pytest.raises((TypeError, ValueError), match=r"^dt: "):
        cls(dt="0.02")
    # config= a whole EnvConfig, with a field on top.
    typed = rmp_gym.EnvConfig.preset(preset, dt=0.01)
    env = cls(config=typed, max_episode_steps=30)
    assert (
        rmp_gym.config.thaw(env.config)
        == rmp_gym.EnvConfig.preset(preset, dt=0.01, max_episode_steps=30).to_dict()
    )


def test_one_version() -> None:
    """Cargo.toml's workspace version is the one source: the compiled module reports it,
    the Python package's metadata takes it (``dynamic = ["version"]``), and the
    citation names it."""
    root = Path(__file__).resolve().parents[1]
    # (tomllib is Python 3.11+; the package supports 3.10.)
    cargo_toml = (root / "Cargo.toml").read_text()
    found = re.search(r'\[workspace\.package\]\nversion = "([^"]+)"', cargo_toml)
    assert found is not None
    cargo = found.group(1)
    pyproject = (root / "pyproject.toml").read_text()
    assert 'dynamic = ["version"]' in pyproject
    assert re.search(r"^version\s*=", pyproject, re.MULTILINE) is None
    assert rmp_gym.__version__ == cargo
    assert importlib.metadata.version("rmp-gym") == cargo
    assert f"\nversion: {cargo}\n" in (root / "CITATION.cff").read_text()
