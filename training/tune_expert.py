"""Tune Theorem 1's gains for RMPBalance-v0 by a grid search on held-out seeds.

    python -m training.tune_expert                     # writes rmp_gym/data/theorem1_tuned.yml
    python -m training.tune_expert --objective robust  # writes rmp_gym/data/theorem1_robust.yml

The paper's gains were chosen for one 120 s simulation; the task asks for balance within
20 s at 50 Hz under actuator limits. The search scales the paper's gains (k and γ of the
leg length, L_Ω, A, and P, G of the masses) on a grid. Every candidate satisfies
Theorem 1's hypotheses (validated in Rust). Two objectives, both on starts seeded
100 000 + i (disjoint from the benchmark's seeds 0 + i):

- ``nominal`` (``theorem1_tuned``): the highest mean return on 64 nominal starts,
  subject to no falls;
- ``robust`` (``theorem1_robust``): the highest mean success rate over the benchmark's
  five randomised conditions (nominal, saturation, pushes, mismatch, noise; 64 starts
  each), ties broken by the mean return, subject to no nominal falls. Sensor noise is
  what separates the two: the attitude gain ``A`` turns the noise on ``R_L`` into ankle
  torque, and the torque into a jitter of ``Ω_L`` that fails the success test's
  ‖Ω_L‖ ≤ 0.1 rad/s; a smaller ``A`` with a larger ``L_Ω`` keeps the pushes' recovery.
"""

from __future__ import annotations

import argparse
import itertools
from collections.abc import Iterator
from typing import Any

import numpy as np
import yaml

from rmp_gym import Gains, Theorem1Policy
from rmp_gym.conditions import CONDITIONS
from rmp_gym.evaluation import run_episodes
from training.benchmark import ROBUST_GAINS, TUNED_GAINS

SEED, EPISODES = 100_000, 64
#: The conditions of the robust objective: all but the paper's one start.
ROBUST_CONDITIONS = ("nominal", "saturation", "pushes", "mismatch", "noise")

#: The scale grids: (k, L_Ω, A, P) of each objective; γ scales as √k and G as √P.
GRIDS: dict[str, tuple[list[float], ...]] = {
    "nominal": ([1.0, 5.0, 20.0, 50.0], [1.0, 2.0, 4.0], [1.0, 3.0, 8.0, 16.0], [1.0, 4.0]),
    "robust": ([20.0, 50.0], [2.0, 4.0, 6.0, 8.0], [2.0, 4.0, 6.0, 8.0, 12.0], [1.0, 4.0]),
}


def candidates(objective: str = "nominal") -> Iterator[tuple[dict[str, float], dict[str, Any]]]:
    base = Gains().to_dict()
    for k, lw, a, pg in itertools.product(*GRIDS[objective]):
        g = dict(base)
        g["k"] = base["k"] * k
        g["gamma"] = base["gamma"] * np.sqrt(k)
        g["l_omega"] = (np.asarray(base["l_omega"]) * lw).tolist()
        g["a"] = (np.asarray(base["a"]) * a).tolist()
        g["p"] = (np.asarray(base["p"]) * pg).tolist()
        g["g"] = (np.asarray(base["g"]) * np.sqrt(pg)).tolist()
        yield {"k_scale": k, "l_omega_scale": lw, "a_scale": a, "pg_scale": pg}, Gains(g).to_dict()


def score(gains: dict[str, Any], objective: str) -> tuple[float, dict[str, Any]]:
    """The objective's score of ``gains`` (higher is better; −∞ if a nominal start
    falls) and what it saw."""
    policy = lambda env: Theorem1Policy(env, gains=gains)  # noqa: E731
    if objective == "nominal":
        ep, _ = run_episodes(policy, {}, EPISODES, SEED, False)
        ret = float(ep.ret.mean())
        return (ret if not ep.fell.any() else -np.inf), {
            "mean_return": ret,
            "success": float(ep.success.mean()),
        }
    success: dict[str, float] = {}
    returns, fell = [], False
    for cond in ROBUST_CONDITIONS:
        ep, _ = run_episodes(policy, CONDITIONS[cond][1], EPISODES, SEED, False)
        success[cond] = float(ep.success.mean())
        returns.append(float(ep.ret.mean()))
        fell |= cond == "nominal" and bool(ep.fell.any())
    mean_success, mean_return = float(np.mean(list(success.values()))), float(np.mean(returns))
    seen = {"mean_success": mean_success, "mean_return": mean_return, "success": success}
    # Success first; the return (≤ 1000 per episode) breaks ties.
    return (mean_success + mean_return * 1e-6 if not fell else -np.inf), seen


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--objective", choices=sorted(GRIDS), default="nominal")
    args = p.parse_args(argv)
    best = None
    for label, gains in candidates(args.objective):
        value, seen = score(gains, args.objective)
        print(f"{label}: {seen}", flush=True)
        if best is None or value > best[0]:
            best = (value, label, gains, seen)
    assert best is not None
    value, label, gains, seen = best
    out = TUNED_GAINS if args.objective == "nominal" else ROBUST_GAINS
    how = f"grid search (tune_expert.py), {EPISODES} starts seeded {SEED}+i"
    if args.objective == "robust":
        how += f" in each of {', '.join(ROBUST_CONDITIONS)}"
    record: dict[str, Any] = {"how": how, "scales": label}
    if "mean_success" in seen:
        record["mean_success"] = round(seen["mean_success"], 4)
    record |= {"mean_return": round(seen["mean_return"], 2), "success": seen["success"]}
    record["gains"] = gains
    out.write_text(yaml.safe_dump(record, sort_keys=False))
    print(f"best {label}: {seen} -> {out}")


if __name__ == "__main__":
    main()
