"""Tune Theorem 1's gains for RMPBalance-v0 by a grid search on held-out seeds.

    python -m training.tune_expert            # writes rmp_gym/data/theorem1_tuned.yml

The paper's gains were chosen for one 120 s simulation; the task asks for balance within
20 s at 50 Hz under actuator limits. The search scales the paper's gains (k and γ of the
leg length, L_Ω, A, and P, G of the masses) on a grid and keeps the set with the highest
mean return on 64 starts seeded 100 000 + i (disjoint from the benchmark's seeds 0 + i),
subject to no falls. Every candidate satisfies Theorem 1's hypotheses (validated in Rust).
"""

from __future__ import annotations

import itertools

import numpy as np
import yaml

from rmp_gym import Theorem1Policy, make_gains
from training.benchmark import TUNED_GAINS, run_episodes

SEED, EPISODES = 100_000, 64


def candidates():
    base = make_gains()
    for k, lw, a, pg in itertools.product(
        [1.0, 5.0, 20.0, 50.0], [1.0, 2.0, 4.0], [1.0, 3.0, 8.0, 16.0], [1.0, 4.0]
    ):
        g = dict(base)
        g["k"] = base["k"] * k
        g["gamma"] = base["gamma"] * np.sqrt(k)
        g["l_omega"] = (np.asarray(base["l_omega"]) * lw).tolist()
        g["a"] = (np.asarray(base["a"]) * a).tolist()
        g["p"] = (np.asarray(base["p"]) * pg).tolist()
        g["g"] = (np.asarray(base["g"]) * np.sqrt(pg)).tolist()
        yield {"k_scale": k, "l_omega_scale": lw, "a_scale": a, "pg_scale": pg}, make_gains(g)


def main() -> None:
    best = None
    for label, gains in candidates():
        policy = lambda env, g=gains: Theorem1Policy(env, gains=g)  # noqa: E731
        ep, _ = run_episodes(policy, {}, EPISODES, SEED, False)
        score = float(ep.ret.mean()) if not ep.fell.any() else -np.inf
        print(
            f"{label}: return {ep.ret.mean():.1f}, success {ep.success.mean():.2f}, "
            f"falls {int(ep.fell.sum())}"
        )
        if best is None or score > best[0]:
            best = (score, label, gains, float(ep.success.mean()))
    assert best is not None
    score, label, gains, success = best
    TUNED_GAINS.write_text(
        yaml.safe_dump(
            {
                "how": f"grid search (tune_expert.py), {EPISODES} starts seeded {SEED}+i",
                "scales": label,
                "mean_return": round(score, 2),
                "success": success,
                "gains": gains,
            },
            sort_keys=False,
        )
    )
    print(f"best {label}: return {score:.1f}, success {success:.2f} -> {TUNED_GAINS}")


if __name__ == "__main__":
    main()
