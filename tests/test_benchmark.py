"""The learned-vs-Lyapunov benchmark and the shipped PPO policy (issue: Learned vs Lyapunov)."""

from __future__ import annotations

import csv
import math

import numpy as np
import pytest

from rmp_gym.evaluation import ZeroPolicy, run_episodes, wilson
from training import benchmark
from training.common import SHIPPED_MODEL, shipped_policy

# Measured with `python -m training.benchmark --episodes 200` (results/benchmark.md): the
# shipped policy succeeds on SHIPPED_NOMINAL_SUCCESS of the 200 nominal episodes seeded 0 + i.
# The test reruns exactly those episodes, so the figure is reproduced unless the policy,
# the env or the physics changed; the margin (3 binomial standard errors of the measured
# rate at n = 200, at least 2 episodes) absorbs float differences across machines
# (torch kernels) that can flip a borderline episode, and nothing more.
SHIPPED_NOMINAL_SUCCESS = 0.99
N_NOMINAL = 200


def _margin(p: float, n: int) -> float:
    return max(3.0 * math.sqrt(max(p * (1.0 - p), 1.0 / n) / n), 2.0 / n)


@pytest.mark.slow
def test_benchmark_end_to_end_is_reproducible(tmp_path):
    args = ["--episodes", "3", "--envelope", "0", "2", "--envelope-episodes", "2"]
    args += ["--planner-episodes", "1"]
    rows_a = benchmark.main([*args, "--out", str(tmp_path / "a")])
    rows_b = benchmark.main([*args, "--out", str(tmp_path / "b"), "--no-plots"])
    assert rows_a == rows_b, "same seeds must give the same table"
    both = set(benchmark.CONDITIONS) | set(benchmark.SWINGUP_CONDITIONS)
    assert {r["condition"] for r in rows_a} == both
    for name in ("benchmark.md", "benchmark.csv", "episodes.csv", "time_plots.png", "envelope.png"):
        assert (tmp_path / "a" / name).stat().st_size > 0, name
    with open(tmp_path / "a" / "episodes.csv") as f:
        eps = list(csv.DictReader(f))
    policies = {r["policy"] for r in rows_a if r["condition"] in benchmark.CONDITIONS}
    swing = {r["policy"] for r in rows_a if r["condition"] in benchmark.SWINGUP_CONDITIONS}
    assert {"theorem1_paper", "zero"} <= policies
    assert {"theorem1_swingup", "lqr_swingup", "zero"} <= swing
    assert set(benchmark.PLANNERS) <= policies
    # 3 episodes per randomised condition (a planner: 1), 1 from the paper's start, for
    # every policy
    planners = len(benchmark.PLANNERS)
    per_policy = 3 * (len(benchmark.CONDITIONS) - 1) + 1
    assert len(eps) == (len(policies) - planners) * per_policy + planners * len(
        benchmark.CONDITIONS
    ) + len(swing) * 3 * len(benchmark.SWINGUP_CONDITIONS)
    with open(tmp_path / "a" / "benchmark.csv") as f:
        envelope = {r["policy"] for r in csv.DictReader(f) if r["condition"].startswith("push ")}
    assert envelope == policies - set(benchmark.PLANNERS)
    md = (tmp_path / "a" / "benchmark.md").read_text()
    assert "| condition | policy |" in md and "nominal" in md


def test_zero_action_falls_and_expert_balances():
    zero, _ = run_episodes(ZeroPolicy(), {}, 8, 0, False)
    assert zero.ended.all() and not zero.success.any()
    expert, _ = run_episodes(benchmark.Theorem1Policy, {}, 8, 0, False)
    assert expert.success.all() and not expert.ended.any()
    assert np.all(expert.settle_s < 20.0)


def test_swingup_rows_use_the_swingup_task():
    _, overrides, paper = benchmark.condition("swingup_pushes")
    assert not paper and overrides["start"]["max_tilt_deg"] == 180.0
    assert overrides["pushes"]["probability"] == 0.01
    pushed, _ = run_episodes(benchmark.Theorem1Policy, overrides, 8, 0, False)
    assert not pushed.ended.any()  # pushed about, never past a limit, never "fell"
    nominal = benchmark.condition("swingup_nominal")[1]
    expert, _ = run_episodes(benchmark.Theorem1Policy, nominal, 8, 0, False)
    assert expert.success.all()
    zero, _ = run_episodes(ZeroPolicy(), nominal, 8, 0, False)
    assert not zero.success.any()


def test_wilson_interval():
    lo, hi = wilson(50, 100)
    assert lo < 0.5 < hi and hi - lo == pytest.approx(0.19, abs=0.01)
    assert wilson(0, 10)[0] == 0.0 and wilson(10, 10)[1] == 1.0


@pytest.mark.skipif(not SHIPPED_MODEL.exists(), reason="no shipped policy in rmp_gym/data/policies")
@pytest.mark.slow
def test_shipped_policy_nominal_success():
    ep, _ = run_episodes(shipped_policy(), {}, N_NOMINAL, 0, False)
    rate = float(ep.success.mean())
    print(f"shipped PPO nominal success: {rate:.3f} over {N_NOMINAL} episodes")
    assert rate >= SHIPPED_NOMINAL_SUCCESS - _margin(SHIPPED_NOMINAL_SUCCESS, N_NOMINAL)


def test_residual_policy_rows_are_of_the_applied_action():
    """A policy acting through the residual expert is run on residual envs: a zero
    correction gives exactly the expert's episodes, effort and chatter included."""
    zero = ZeroPolicy()
    zero.env_options = {"residual": {"enabled": True, "scale": 1.0}}
    noisy = {"obs_noise_std": 0.02}
    resid, _ = run_episodes(zero, noisy, 8, 0, False)
    expert, _ = run_episodes(benchmark.Theorem1Policy, noisy, 8, 0, False)
    for field in ("success", "ret", "effort", "chatter", "peak_tau", "settle_s"):
        np.testing.assert_array_equal(getattr(resid, field), getattr(expert, field), field)
