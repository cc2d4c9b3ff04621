"""LQR's basin beside Theorem 1's: success against the initial tilt, on both tasks.

    python -m training.lqr_basin                    # 3600 episodes per task and controller
    python -m training.lqr_basin --episodes 360     # a quick look

Theorem 1 is almost-global (its only rest states besides the target are saddles);
:class:`rmp_gym.LQRPolicy` is designed on the linearisation at upright, so nothing
guarantees it beyond a neighbourhood of it: how far it reaches is measured here. Its tilt
error is the geodesic one, ``Θ_L = Φ n`` with ``n`` horizontal, so far out it acts as a
PD law on the tilt that the action box saturates. Both meet the same starts, with the
initial tilt uniform in angle (``start.tilt_sampling = "angle"``, so that every bin gets
as many) and everything else as the task draws it:

* ``RMPBalance-v0`` with ``max_tilt_deg = 89`` (the largest it allows; the episode ends
  at 90°, the fall);
* ``RMPSwingUp-v0`` (its preset: tilts up to 180°, no fall, its wider leg-force range);
* both with their actuator limits halved (the benchmark's saturation conditions).

Controllers: ``LQRPolicy`` with the reward's weights (not tuned), Theorem 1 with the
paper's gains and, on RMPBalance-v0, with the tuned ones. Every episode runs to its end;
success is the task's test at that end. Writes ``lqr_basin.png`` and ``lqr_basin.md``.
"""

from __future__ import annotations

import argparse
import itertools
from pathlib import Path
from typing import Any

import numpy as np

from rmp_gym import LQRPolicy, RMPBalanceVectorEnv, RMPSwingUpVectorEnv, Theorem1Policy
from rmp_gym.conditions import CONDITIONS, SWINGUP_CONDITIONS
from rmp_gym.evaluation import wilson
from training.benchmark import TUNED_GAINS, tuned_gains

SEED = 2_000_000  # starts never used to choose anything (LQR's weights are the reward's)
_BALANCE_START = {"start": {"max_tilt_deg": 89.0, "tilt_sampling": "angle"}}
_SWINGUP_START = {"start": {"tilt_sampling": "angle"}}
#: name: (vector env, overrides, largest tilt); the halved limits are the benchmark's
#: saturation conditions, under which lifting the leg from far out takes Theorem 1 and
#: LQR alike past what the ankle can hold (τ_max = 7.5 N·m < m g ρ_e = 9.6 N·m).
TASKS: dict[str, tuple[Any, dict[str, Any], float]] = {
    "RMPBalance-v0": (RMPBalanceVectorEnv, _BALANCE_START, 90.0),
    "RMPBalance-v0, limits halved": (
        RMPBalanceVectorEnv,
        {**_BALANCE_START, **CONDITIONS["saturation"][1]},
        90.0,
    ),
    "RMPSwingUp-v0": (RMPSwingUpVectorEnv, _SWINGUP_START, 180.0),
    "RMPSwingUp-v0, limits halved": (
        RMPSwingUpVectorEnv,
        {**_SWINGUP_START, **SWINGUP_CONDITIONS["swingup_saturation"][1]},
        180.0,
    ),
}


def controllers(task: str) -> dict[str, Any]:
    """Factories ``env -> policy``."""
    out: dict[str, Any] = {"LQR": LQRPolicy, "Theorem 1 (paper)": Theorem1Policy}
    gains = tuned_gains(TUNED_GAINS)
    if task.startswith("RMPBalance-v0") and gains is not None:
        out["Theorem 1 (tuned)"] = lambda env: Theorem1Policy(env, gains=gains)
    return out


def run(
    make_env: Any, overrides: dict[str, Any], factory: Any, n: int, threads: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``n`` episodes from seeds ``SEED + i``: initial tilt (deg), success, fell."""
    env = make_env(num_envs=n, autoreset_mode="disabled", threads=threads, **overrides)
    policy = factory(env)
    obs, info = env.reset(seed=SEED)
    tilt0 = info["tilt_deg"].copy()
    alive = np.ones(n, dtype=bool)
    success, fell = np.zeros(n, dtype=bool), np.zeros(n, dtype=bool)
    for _ in range(env.config["max_episode_steps"]):
        obs, _, term, trunc, info = env.step(policy.predict(obs)[0])
        ended = alive & (term | trunc)
        success[ended] = info["is_success"][ended]
        fell[ended & term] = info["reason"][ended & term] == "fell"
        alive &= ~ended
        if not alive.any():
            break
    env.close()
    return tilt0, success, fell


def binned(tilt0: np.ndarray, success: np.ndarray, edges: np.ndarray) -> list[dict[str, Any]]:
    rows = []
    for a, b in itertools.pairwise(edges):
        m = (tilt0 >= a) & ((tilt0 < b) if b < edges[-1] else (tilt0 <= b))
        k, c = int(success[m].sum()), int(m.sum())
        rows.append({"a": a, "b": b, "n": c, "k": k, "rate": k / max(c, 1), "ci": wilson(k, c)})
    return rows


def edge_of_basin(rows: list[dict[str, Any]], level: float = 0.95) -> float:
    """The upper edge of the last bin up to which every bin succeeds at ``level``."""
    edge = 0.0
    for r in rows:
        if r["rate"] < level:
            break
        edge = r["b"]
    return edge


def main(argv: list[str] | None = None) -> str:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--episodes", type=int, default=3600, help="per task and controller")
    p.add_argument("--bin", type=float, default=5.0, help="bin width (deg)")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--out", default="results")
    args = p.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    results: dict[str, dict[str, list[dict[str, Any]]]] = {}
    totals: list[str] = []
    for task, (make_env, overrides, top) in TASKS.items():
        edges = np.arange(0.0, top + args.bin / 2, args.bin)
        results[task] = {}
        for name, factory in controllers(task).items():
            tilt0, success, fell = run(make_env, overrides, factory, args.episodes, args.threads)
            rows = binned(tilt0, success, edges)
            results[task][name] = rows
            k, n = int(success.sum()), len(success)
            lo, hi = wilson(k, n)
            totals.append(
                f"| {task} | {name} | {n} | {100 * k / n:.1f} % [{100 * lo:.1f}, "
                f"{100 * hi:.1f}] | {100 * fell.mean():.1f} % | {edge_of_basin(rows):.0f}° |"
            )
            print(totals[-1])
    lines = [
        f"Success against the initial tilt (`python -m training.lqr_basin --episodes "
        f"{args.episodes}`): {args.episodes} episodes per task and controller, seeds "
        f"{SEED}+i (the same starts for every controller), initial tilt uniform in angle, "
        "everything else as the task draws it. LQR: `rmp_gym.LQRPolicy` with the reward's "
        "weights; basin edge: the largest tilt up to which every "
        f"{args.bin:g}° bin succeeds in at least 95 % of its episodes.\n",
        "| task | controller | episodes | success (95 % CI) | falls | basin edge |",
        "|---|---|---|---|---|---|",
        *totals,
        "",
    ]
    for task, per in results.items():
        names = list(per)
        lines += [
            f"{task}, success per bin:\n",
            "| initial tilt (°) | episodes | " + " | ".join(names) + " |",
            "|---|---|" + "---|" * len(names),
        ]
        first = per[names[0]]
        for i, b in enumerate(first):
            cells = " | ".join(f"{100 * per[nm][i]['rate']:.0f} %" for nm in names)
            lines.append(f"| {b['a']:.0f}–{b['b']:.0f} | {b['n']} | {cells} |")
        lines.append("")
    text = "\n".join(lines)
    (out / "lqr_basin.md").write_text(text)
    plot(results, out / "lqr_basin.png", args.episodes)
    print(text)
    return text


def plot(results: dict[str, dict[str, list[dict[str, Any]]]], path: Path, n: int) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(2, 2, figsize=(12, 8.5), sharey=True)
    for ax, (task, per) in zip(axes.T.flat, results.items(), strict=True):
        # Larger markers first, so that equal rates (lines on top of each other) show.
        styles = [("o-", 8), ("s--", 5), ("^:", 3)]
        for (name, rows), (style, ms) in zip(per.items(), styles, strict=False):
            centers = [0.5 * (r["a"] + r["b"]) for r in rows]
            rate = np.array([r["rate"] for r in rows])
            lo = np.array([r["ci"][0] for r in rows])
            hi = np.array([r["ci"][1] for r in rows])
            ax.errorbar(
                centers,
                100 * rate,
                yerr=[100 * np.maximum(0.0, rate - lo), 100 * np.maximum(0.0, hi - rate)],
                fmt=style,
                capsize=2,
                ms=ms,
                label=name,
            )
        ax.set_title(f"{task} ({n} episodes per controller)", fontsize=10)
        ax.set_xlabel("initial tilt Φ(0) (°)")
        ax.set_xlim(0, rows[-1]["b"])
        ax.set_ylim(-5, 105)
        ax.grid(alpha=0.3)
        ax.legend(loc="lower left", fontsize=8)
    for ax in axes[:, 0]:
        ax.set_ylabel("success per bin (%, 95 % CI)")
    fig.suptitle("LQR beside Theorem 1: success against the initial tilt (same starts)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
