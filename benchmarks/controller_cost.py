"""The cost of each controller per control step, beside the env step it drives.

    python -m benchmarks.controller_cost              # N = 1 and 256, 7 interleaved repeats
    python -m benchmarks.controller_cost --repeats 3  # a quick look

For each controller (Theorem 1 with the paper's and the robust gains, LQR, MPPI with its
defaults on one thread, and the shipped learned policies, each evaluated as the benchmark
evaluates it: deterministic actions on raw observations) it times ``predict`` on a batch
of ``N`` observations of the benchmark's envs, and the vector env's ``step`` for scale.
The repeats are interleaved (each repeat times every row in turn), so load from other jobs
falls on all rows alike; the table gives medians, and the ratio to the env step is the
median of per-repeat ratios.
Writes ``results/controller_cost.md``.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import numpy as np

import rmp_gym
from rmp_gym import policies

ROOT = Path(__file__).resolve().parents[1]


def controllers(env: Any) -> dict[str, Callable[[np.ndarray], Any]]:
    """Each controller's ``predict`` on a batch of raw observations of ``env``."""
    out: dict[str, Callable[[np.ndarray], Any]] = {
        "theorem1_paper": rmp_gym.Theorem1Policy(env).predict,
        "theorem1_robust": rmp_gym.Theorem1Policy(
            env, gains=policies.theorem1_robust_gains()
        ).predict,
        "lqr": rmp_gym.LQRPolicy(env).predict,
        # K = 256 sequences of H = 25 steps rolled out per row (one thread).
        "mppi": rmp_gym.MPPIPolicy(env).predict,
    }
    for name in ("ppo_fast", "ppo_residual"):
        if name in policies.available():
            out[name] = policies.load(name).predict
    return out


def time_call(f: Callable[[], Any], seconds: float) -> float:
    """Seconds per call of ``f``, over at least ``seconds`` of calls."""
    f()
    n, t0 = 0, time.perf_counter()
    while True:
        f()
        n += 1
        t = time.perf_counter() - t0
        if t >= seconds:
            return t / n


def measure(n: int, repeats: int, seconds: float) -> dict[str, list[float]]:
    env = rmp_gym.RMPBalanceVectorEnv(num_envs=n, threads=1)
    obs, _ = env.reset(seed=0)
    zero = np.zeros((n, 7), dtype=np.float32)

    def call(predict: Callable[..., Any]) -> Callable[[], Any]:
        return lambda: predict(obs, deterministic=True)

    rows: dict[str, Callable[[], Any]] = {"env step": lambda: env.step(zero)}
    rows |= {name: call(predict) for name, predict in controllers(env).items()}
    times: dict[str, list[float]] = {k: [] for k in rows}
    for _ in range(repeats):
        for name, f in rows.items():
            times[name].append(time_call(f, seconds))
    return times


def main(argv: list[str] | None = None) -> str:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--sizes", type=int, nargs="+", default=[1, 256])
    p.add_argument("--repeats", type=int, default=7)
    p.add_argument("--seconds", type=float, default=0.3, help="of calls per row and repeat")
    p.add_argument("--out", type=Path, default=ROOT / "results" / "controller_cost.md")
    args = p.parse_args(argv)
    import torch

    torch.set_num_threads(1)
    results = {n: measure(n, args.repeats, args.seconds) for n in args.sizes}
    head = "| controller | " + " | ".join(f"N = {n}: µs per call | × env step" for n in args.sizes)
    lines = [
        "# The cost of each controller per control step",
        "",
        f"`python -m benchmarks.controller_cost --repeats {args.repeats}`: "
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} logical cores, "
        f"1 thread (env and torch), load average {os.getloadavg()[0]:.1f} after the run. "
        f"Median over {args.repeats} interleaved repeats of `predict` on a batch of N raw "
        "observations (deterministic actions, as the benchmark asks), and of the vector "
        "env's `step` for scale; the ratio is the median of per-repeat ratios.",
        "",
        head + " |",
        "|---|" + "---|---|" * len(args.sizes),
    ]
    for name in results[args.sizes[0]]:
        cells = []
        for n in args.sizes:
            t = results[n]
            ratio = statistics.median(a / b for a, b in zip(t[name], t["env step"], strict=True))
            cells += [f"{1e6 * statistics.median(t[name]):,.1f}", f"{ratio:.2f}"]
        lines.append(f"| {name} | " + " | ".join(cells) + " |")
    text = "\n".join(lines) + "\n"
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    print(text)
    return text


if __name__ == "__main__":
    main()
