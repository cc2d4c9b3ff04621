"""Theorem 1 through the action box solves the default task.

Success rate on 1000 seeded starts, first episode of each env (is_success at its
end). Measured: 1000/1000 (here and with the Rust example
``cargo run --release --example expert_rollout -- 1000 0``).

Margin: with 0 failures in n = 1000 the one-sided 95% upper bound on the true failure
rate is about 3/n = 0.3% (the "rule of three"; the binomial standard error of a
measured 100% is 0 and says nothing). At that rate the number of failures in 1000
starts has mean 3 and standard deviation sqrt(1000 · 0.003 · 0.997) ≈ 1.7, so
``MIN_SUCCESS = 0.99`` (at most 10 failures, 4 standard deviations above the mean)
fails only on a real regression, not on a change of seeds or of rounding.
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

from rmp_gym import RMPBalanceVectorEnv, Theorem1Policy, physics

N_STARTS = 1000
N_STEPS = 1000
MIN_SUCCESS = 0.99


def test_success_rate_on_seeded_starts() -> None:
    venv = RMPBalanceVectorEnv(N_STARTS, autoreset_mode="Disabled", threads=2)
    assert venv.config["max_episode_steps"] == N_STEPS
    expert = Theorem1Policy(venv)
    obs, _ = venv.reset(seed=0)
    ended = np.zeros(N_STARTS, dtype=bool)
    success = np.zeros(N_STARTS, dtype=bool)
    reasons: list[str] = []
    for _ in range(N_STEPS):
        obs, _, terminated, truncated, info = venv.step(expert(obs))
        new = (terminated | truncated) & ~ended
        success[new] = info["is_success"][new]
        reasons += list(info["reason"][new & terminated])
        ended |= new
    assert ended.all()  # every first episode ended, at the latest by truncation
    rate = success.mean()
    print(
        f"\nTheorem1Policy success rate: {success.sum()}/{N_STARTS} = {rate:.3f} "
        f"(terminations: {reasons or 'none'})"
    )
    assert rate >= MIN_SUCCESS, (rate, reasons)


def test_from_the_paper_initial_state() -> None:
    env = gym.make("RMPBalance-v0")
    x0 = physics.paper_initial_state()
    obs, info = env.reset(seed=0, options={"state": x0})
    assert abs(info["tilt_deg"] - 48.6) < 0.05
    expert = Theorem1Policy(env)
    lyapunov = [info["lyapunov"]]
    for t in range(N_STEPS):
        obs, _, terminated, truncated, info = env.step(expert(obs))
        assert not terminated, (t, info["reason"])
        lyapunov.append(info["lyapunov"])
    assert truncated  # the TimeLimit of the registration
    print(f"\nfrom the paper's start: tilt {info['tilt_deg']:.3f}° after {N_STEPS} steps")
    assert info["tilt_deg"] < 2.0
    assert physics.tilt_deg(env.unwrapped.state) < 2.0
    # The saturating, sampled-data law still brings V down overall.
    assert lyapunov[-1] < 0.05 * lyapunov[0]
