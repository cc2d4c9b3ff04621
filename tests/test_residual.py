"""The residual-expert option (``residual={"enabled": True, "scale": k}``): part of the
configuration, so ``gym.make``, the vector env and SB3's ``RMPVecEnv`` build it from
keyword arguments and report it; a zero action is the Theorem 1 expert exactly."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

from rmp_gym import RMPBalanceVectorEnv, Theorem1Policy
from rmp_gym.sb3 import RMPVecEnv

ON = {"residual": {"enabled": True, "scale": 1.0}}
NOISY = {"obs_noise_std": 0.01, "pushes": {"probability": 0.02, "impulse": [0.5, 1.5]}}


def test_config_carries_the_option() -> None:
    env = gym.make("rmp_gym:RMPBalance-v0", **ON)
    assert env.unwrapped.config["residual"] == {"enabled": True, "scale": 1.0}
    assert RMPVecEnv(2, residual={"enabled": True}).config["residual"]["scale"] == 1.0
    assert RMPBalanceVectorEnv(2).config["residual"]["enabled"] is False


@pytest.mark.parametrize("bad", [-0.5, 3.0, float("nan")])
def test_scale_is_bounded(bad: float) -> None:
    with pytest.raises(ValueError, match=r"residual\.scale"):
        RMPVecEnv(2, residual={"enabled": True, "scale": bad})


def test_zero_action_is_the_expert() -> None:
    """A residual env stepped with zeros runs the expert's trajectory bit for bit."""
    n, steps = 6, 150
    plain = RMPBalanceVectorEnv(n, autoreset_mode="same_step", **NOISY)
    resid = RMPBalanceVectorEnv(n, autoreset_mode="same_step", **NOISY, **ON)
    expert = Theorem1Policy(plain)
    obs, _ = plain.reset(seed=3)
    obs_r, _ = resid.reset(seed=3)
    np.testing.assert_array_equal(obs, obs_r)
    zeros = np.zeros((n, 7), dtype=np.float32)
    for _ in range(steps):
        obs, r, term, trunc, _ = plain.step(expert(obs))
        obs_r, r_r, term_r, trunc_r, _ = resid.step(zeros)
        np.testing.assert_array_equal(obs, obs_r)
        np.testing.assert_array_equal(r, r_r)
        np.testing.assert_array_equal(term | trunc, term_r | trunc_r)
    np.testing.assert_array_equal(plain.states(), resid.states())


def test_residual_changes_the_action() -> None:
    """A non-zero residual moves the trajectory away from the expert's."""
    a = RMPBalanceVectorEnv(2, **ON)
    b = RMPBalanceVectorEnv(2)
    a.reset(seed=0)
    b.reset(seed=0)
    push = np.full((2, 7), 0.3, dtype=np.float32)
    a.step(push)
    b.step(push)
    assert not np.array_equal(a.states(), b.states())
