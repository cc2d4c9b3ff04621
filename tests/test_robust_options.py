"""The robust-distribution options from Python: per-episode actuator limits
(``randomization.actuator_frac``) and observation noise (``randomization.noise_frac``),
and the reward's action-rate and success terms (``reward.action_rate``,
``reward.success``) are config fields, reported back, bounded, and rebuilt from the
reported config; the rate term charges a change of action and nothing else."""

from __future__ import annotations

import numpy as np
import pytest

from rmp_gym import RMPBalanceVectorEnv
from rmp_gym.sb3 import RMPVecEnv

ROBUST = {
    "randomization": {"actuator_frac": 0.5, "noise_frac": 1.0},
    "obs_noise_std": 0.02,
    "reward": {"tilt": 0.3, "action_rate": 0.1, "success": 0.1},
}


def test_fields_are_reported_and_rebuild_the_env() -> None:
    venv = RMPVecEnv(4, seed=0, **ROBUST)
    cfg = venv.config
    assert cfg["randomization"]["actuator_frac"] == 0.5
    assert cfg["reward"]["action_rate"] == 0.1
    assert cfg["randomization"]["noise_frac"] == 1.0
    assert cfg["reward"]["success"] == 0.1
    again = RMPVecEnv(4, seed=0, **cfg)
    a = np.full((4, 7), 0.2, dtype=np.float32)
    venv.reset()
    again.reset()
    for _ in range(20):
        o1, r1, *_ = venv.step(a)
        o2, r2, *_ = again.step(a)
        np.testing.assert_array_equal(o1, o2)
        np.testing.assert_array_equal(r1, r2)


@pytest.mark.parametrize(
    ("kw", "field"),
    [
        ({"randomization": {"actuator_frac": 0.95}}, "randomization.actuator_frac"),
        ({"randomization": {"noise_frac": 1.5}}, "randomization.noise_frac"),
        ({"randomization": {"noise_frac": float("nan")}}, "randomization.noise_frac"),
        ({"reward": {"tilt": 0.4, "success": -0.1}}, "reward.success"),
        ({"reward": {"success": 0.1}}, "reward"),
        ({"reward": {"tilt": 0.4, "action_rate": -0.1}}, "reward.action_rate"),
        ({"reward": {"action_rate": 0.1}}, "reward"),  # the weights would sum past 1
    ],
)
def test_bounds(kw: dict, field: str) -> None:
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        RMPBalanceVectorEnv(2, **kw)


def test_rate_term_charges_changes_only() -> None:
    rate = RMPBalanceVectorEnv(1, reward={"tilt": 0.4, "action_rate": 0.1})
    none = RMPBalanceVectorEnv(1, reward={"tilt": 0.4})
    rate.reset(seed=5)
    none.reset(seed=5)
    steady = np.full((1, 7), 0.1, dtype=np.float32)
    for k in range(10):
        a = steady if k < 5 else -steady if k % 2 else steady
        _, r1, *_ = rate.step(a)
        _, r2, *_ = none.step(a)
        if k < 5:
            assert r1[0] == r2[0]  # a constant action costs no rate
        else:
            want = 0.1 * min(1.0, 7 * 0.2**2 / 7)
            assert abs((r2[0] - r1[0]) - want) < 1e-6
