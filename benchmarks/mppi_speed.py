"""How fast MPPI plans: control steps per second against samples × horizon, and its
rollout steps per second beside the batched env's env-steps per second.

    python -m benchmarks.mppi_speed              # 5 interleaved repeats
    python -m benchmarks.mppi_speed --repeats 3  # a quick look

For each ``(K, H, threads)`` it times ``MPPIPolicy.predict`` on one observation of the
default task (the default plan: the LQR feedback and cost-to-go), and the vector env's
``step`` of ``N = 1024`` envs on one thread in the same repeats. A control step rolls out
``K·H`` env steps, so ``K·H × control steps/s`` is the planner's rollout rate; its ratio to
the env's env-steps/s is the overhead of planning (the noise, the weights, and the reward
and checks of every rollout step, against the env's observation and info). Real time at
``dt = 0.02`` is 50 control steps/s. Repeats are interleaved so that load from other jobs
falls on all rows alike; the table gives medians. Writes ``results/mppi_speed.md``.
"""

from __future__ import annotations

import argparse
import functools
import os
import platform
import statistics
from pathlib import Path

import numpy as np

import rmp_gym
from benchmarks.controller_cost import time_call

ROOT = Path(__file__).resolve().parents[1]
#: (samples K, horizon H, threads): the default plan, the issue's floor, and the stretch.
PLANS = [(64, 25, 1), (256, 25, 1), (256, 50, 1), (1024, 25, 1), (1024, 50, 1), (1024, 50, 2)]
ENV_N = 1024


def main(argv: list[str] | None = None) -> str:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--seconds", type=float, default=1.0, help="timing per row and repeat")
    p.add_argument("--out", default=str(ROOT / "results" / "mppi_speed.md"))
    args = p.parse_args(argv)
    env = rmp_gym.RMPBalanceVectorEnv(num_envs=ENV_N, threads=1)
    env.reset(seed=0)
    zero = np.zeros((ENV_N, 7), dtype=np.float32)
    single = rmp_gym.RMPBalanceVectorEnv(num_envs=1)
    obs, _ = single.reset(seed=0)
    planners = {
        plan: rmp_gym.MPPIPolicy(single, samples=plan[0], horizon=plan[1], threads=plan[2])
        for plan in PLANS
    }
    env_times: list[float] = []
    times: dict[tuple[int, int, int], list[float]] = {plan: [] for plan in PLANS}
    for _ in range(args.repeats):
        env_times.append(time_call(lambda: env.step(zero), args.seconds))
        for plan, policy in planners.items():
            times[plan].append(time_call(functools.partial(policy, obs), args.seconds))
    env_rate = ENV_N / statistics.median(env_times)
    rows = []
    for (k, h, threads), t in times.items():
        steps = 1 / statistics.median(t)
        rollout = k * h * steps
        ratios = [k * h / ti / (ENV_N / te) for ti, te in zip(t, env_times, strict=True)]
        rows.append(
            f"| {k} | {h} | {threads} | {k * h:,} | {steps:,.0f} | "
            f"{'yes' if steps >= 50 else 'no'} | {rollout / 1e6:.2f} | "
            f"{statistics.median(ratios):.2f} |"
        )
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    text = (
        "# MPPI: control steps per second\n\n"
        f"`python -m benchmarks.mppi_speed --repeats {args.repeats}`: {platform.machine()}, "
        f"{os.cpu_count()} logical cores, load average {load:.1f} after the run. Median over "
        f"{args.repeats} interleaved repeats of `MPPIPolicy.predict` on one observation of "
        "the default task (the LQR feedback and cost-to-go), and of the vector env's step of "
        f"{ENV_N} envs on one thread: {env_rate / 1e6:.2f} M env-steps/s. Real time at "
        "dt = 0.02 s is 50 control steps/s. Rollout steps/s = K·H × control steps/s; the "
        "last column is its ratio to the env's env-steps/s (1: planning costs what "
        "stepping the env does).\n\n"
        "| samples K | horizon H | threads | K·H | control steps/s | real time | "
        "M rollout steps/s | × env-steps/s |\n|---|---|---|---|---|---|---|---|\n"
        + "\n".join(rows)
        + "\n"
    )
    Path(args.out).write_text(text)
    print(text)
    return text


if __name__ == "__main__":
    main()
