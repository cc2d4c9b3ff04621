"""What the Python package reads from the core instead of writing it again: the default
``physics.State``, the registered episode lengths, the envs' keywords (one per
``EnvConfig`` field) and the version."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np

import rmp_gym
from rmp_gym import _rmp_gym, physics


def test_state_defaults_are_the_core_targets_at_rest() -> None:
    _, _, targets, _ = (json.loads(s) for s in _rmp_gym.defaults_json())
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
        steps = json.loads(_rmp_gym.preset_json(preset))["max_episode_steps"]
        assert gym.spec(env_id).max_episode_steps == steps
