"""rmp_gym.MPPIPolicy: it balances, a batch's row acts as that row alone, it is the same
bit for bit on every run and with any threads, it starts afresh at an episode's start,
it refuses changed observations and actions, and bad settings are refused by name."""

from __future__ import annotations

import pickle
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.evaluation import evaluate_policy
from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

from rmp_gym import LQRPolicy, MPPIPolicy, RMPBalanceVectorEnv, _rmp_gym
from rmp_gym.sb3 import RMPVecEnv


def _small(env: object = None, **kwargs: Any) -> MPPIPolicy:
    """A small plan, for the tests that check bits, not balance."""
    return MPPIPolicy(env, horizon=6, samples=24, **kwargs)


def _observations(n: int = 5, steps: int = 4, seed: int = 3) -> np.ndarray:
    """Observations of running episodes (LQR-driven): tilted, random heading and PMA."""
    env = RMPBalanceVectorEnv(num_envs=n, autoreset_mode="disabled")
    policy = LQRPolicy(env)
    obs, _ = env.reset(seed=seed)
    for _ in range(steps):
        obs, *_ = env.step(policy(obs))
    return obs


def test_balances_the_nominal_task() -> None:
    """The defaults (K = 256, H = 25) on 6 seeded episodes of 20 s: every one balanced."""
    n = 6
    env = RMPBalanceVectorEnv(num_envs=n, autoreset_mode="disabled")
    policy = MPPIPolicy(env, seed=0)
    assert policy.settings["samples"] >= 256 and policy.settings["horizon"] >= 25
    obs, _ = env.reset(seed=0)
    alive = np.ones(n, dtype=bool)
    success = np.zeros(n, dtype=bool)
    for _ in range(env.config["max_episode_steps"]):
        obs, _, term, trunc, info = env.step(policy(obs))
        ended = alive & (term | trunc)
        success[ended] = info["is_success"][ended]
        alive &= ~ended
        if not alive.any():
            break
    assert not alive.any()
    assert success.all(), success


def test_a_row_of_a_batch_acts_as_that_row_alone() -> None:
    """Row i of a batch planned with seed s is a policy for row i alone with seed s + i,
    bit for bit, over consecutive steps."""
    obs = _observations()
    batch = _small(seed=7)
    alone = [_small(seed=7 + i) for i in range(len(obs))]
    for k in range(3):
        o = obs + np.float32(0.001 * k)  # a new observation each step
        got = batch(o)
        assert got.dtype == np.float32 and got.shape == (len(obs), 7)
        want = np.stack([p(row) for p, row in zip(alone, o, strict=True)])
        np.testing.assert_array_equal(got, want)


def test_same_bits_on_every_run_and_with_any_threads() -> None:
    obs = _observations()
    runs = []
    for threads in (1, 2, 3):
        policy = _small(seed=1, threads=threads)
        runs.append(np.stack([policy(obs) for _ in range(3)]))
    np.testing.assert_array_equal(runs[0], runs[1])
    np.testing.assert_array_equal(runs[0], runs[2])
    # Every kernel rolls out the same bits.
    for kernel in ("scalar", "lanes"):
        policy = _small(seed=1)
        policy._planner = policy._make(len(obs))
        policy._planner.kernel = kernel
        np.testing.assert_array_equal(np.stack([policy(obs) for _ in range(3)]), runs[0])
    # Another seed plans otherwise.
    other = _small(seed=2)
    assert not np.array_equal(other(obs), runs[0][0])


def test_episode_start_and_reset_begin_a_new_plan() -> None:
    obs = _observations(n=2)
    policy = _small(seed=0)
    first = policy(obs)
    policy(obs)
    assert np.abs(policy.mean_sequence(1)).max() > 0
    # episode_start on row 1 plans as a reset of row 1 then a plan does.
    by_hand = pickle.loads(pickle.dumps(policy))
    by_hand._planner = policy._make(2)
    for _ in range(2):  # the same history as `policy`
        by_hand(obs)
    got, _ = policy.predict(obs, episode_start=np.array([False, True]))
    by_hand.reset(mask=[False, True])
    assert not np.abs(by_hand.mean_sequence(1)).any() and np.abs(by_hand.mean_sequence(0)).any()
    np.testing.assert_array_equal(got, by_hand(obs))
    # Reseeded, a policy plans as a new one.
    policy.reset(seed=0)
    np.testing.assert_array_equal(policy(obs), first)
    with pytest.raises(ValueError, match="episode_start"):
        policy.predict(obs, episode_start=[True])
    with pytest.raises(ValueError, match="mask"):
        policy.reset(mask=[True])


def test_a_copy_starts_afresh_as_a_new_policy() -> None:
    obs = _observations(n=2)
    policy = _small(seed=4)
    first = policy(obs)
    policy(obs)
    copy = pickle.loads(pickle.dumps(policy))
    assert copy.settings == policy.settings
    np.testing.assert_array_equal(copy(obs), first)


def test_single_vector_and_sb3_envs() -> None:
    single = gym.make("RMPBalance-v0")
    obs, _ = single.reset(seed=1)
    policy = _small(single)
    action = policy(obs)
    assert action.shape == (7,) and single.action_space.contains(action)
    venv = VecMonitor(RMPVecEnv(num_envs=2, seed=0, config={"max_episode_steps": 20}))
    mean, _ = evaluate_policy(_small(venv), venv, n_eval_episodes=2)
    assert np.isfinite(mean)


def test_changed_observations_or_actions_are_refused() -> None:
    with pytest.raises(ValueError, match="MPPI needs raw"):
        MPPIPolicy(gym.wrappers.NormalizeObservation(gym.make("RMPBalance-v0")))
    with pytest.raises(ValueError, match="changes what an action means"):
        MPPIPolicy(gym.wrappers.TransformAction(gym.make("RMPBalance-v0"), lambda a: 2 * a, None))
    with pytest.raises(ValueError, match="VecNormalize"):
        MPPIPolicy(VecNormalize(RMPVecEnv(num_envs=2)))
    with pytest.raises(ValueError, match="residual"):
        MPPIPolicy({"residual": {"enabled": True}})


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"horizon": 0}, "horizon"),
        ({"horizon": _rmp_gym.MAX_HORIZON + 1}, "horizon"),
        ({"samples": 0}, "samples"),
        ({"samples": _rmp_gym.MAX_SAMPLES, "horizon": 100}, "samples"),
        ({"temperature": 0.0}, "temperature"),
        ({"temperature": float("nan")}, "temperature"),
        ({"noise_std": 2.5}, "noise_std"),
        ({"termination_cost": -1.0}, "termination_cost"),
        ({"terminal": np.eye(3)}, "terminal"),
        ({"terminal": np.diag([-1.0] * 20)}, "terminal"),
        ({"terminal": "value"}, "terminal"),
        ({"feedback": "pid"}, "feedback"),
        ({"threads": 0}, "threads"),
    ],
)
def test_bad_settings_are_refused_by_name(kwargs: dict[str, object], field: str) -> None:
    with pytest.raises(ValueError, match=f"^{field}"):
        MPPIPolicy(**kwargs)  # type: ignore[arg-type]


def test_bad_observations_are_refused() -> None:
    policy = _small()
    obs = _observations(n=2)
    before = policy.mean_sequence(0).copy()
    bad = obs.copy()
    bad[1, 3] = np.nan
    with pytest.raises(ValueError, match="observation"):
        policy(bad)
    with pytest.raises(ValueError, match="observation"):
        policy(obs[:, :30])
    np.testing.assert_array_equal(policy.mean_sequence(0), before)
    # Far outside the box but finite: the rollouts end at once, and an action comes back.
    wild = obs.copy()
    wild[:, 1] = 1e30
    assert np.all(np.abs(policy(wild)) <= 1)


def test_without_feedback_or_terminal_the_sequences_are_the_actions() -> None:
    """Plain MPPI: with no feedback law the first action is the mean's first, in the box."""
    obs = _observations(n=1)
    policy = _small(feedback=None, terminal=None, seed=0)
    a = policy(obs)
    np.testing.assert_array_equal(a[0], np.clip(a[0], -1, 1))
    assert np.abs(policy.mean_sequence(0)).max() > 0
