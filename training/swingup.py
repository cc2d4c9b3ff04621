"""RMPSwingUp-v0 measured with Theorem 1: the design sweep, the held-out success rate
and the basin (success against initial tilt).

    python -m training.swingup                  # all three, into results/
    python -m training.swingup --only basin --episodes 9000  # and the held-out rates
    python -m training.swingup --only sweep --episodes 2000

* ``sweep``: the preset against the variants it was chosen over (the paper's leg gains,
  RMPBalance-v0's push-only leg force, weaker ankle torques, shorter episodes, the other
  models), each on the same seeded starts. Besides success it reports how often the
  expert saturates (the law evaluated through a box 1000 times wider) and the time to the
  first balanced step. Writes ``swingup_sweep.md``.
* ``basin``: the preset on seeds never used to choose it, for each model (half as many
  episodes), and tilts uniform in [0°, 180°] (``start.tilt_sampling = "angle"``, so that every
  10° bin gets as many starts), success per bin: ``swingup_basin.png`` and the table in
  ``swingup_basin.md``.

Every episode runs to its end (termination or the 2000-step limit); success is
RMPBalance-v0's criterion at that end.
"""

from __future__ import annotations

import argparse
import itertools
import math
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

import rmp_gym
from rmp_gym import RMPSwingUpVectorEnv, Theorem1Policy, physics
from rmp_gym.evaluation import wilson

SWEEP_SEED = 0  # the starts the preset was chosen on
HELDOUT_SEED = 1_000_000  # starts never used to choose anything
WIDE = 1000.0  # the expert's box widened this much shows what the law asks for


@dataclass
class Run:
    """Per-episode results of Theorem 1 on one configuration."""

    tilt0: np.ndarray  # initial tilt (deg)
    v0: np.ndarray  # initial Lyapunov value V
    success: np.ndarray
    reason: np.ndarray  # termination reason ("" if truncated)
    first_success_s: np.ndarray  # time of the first balanced step (NaN if none)
    saturated_steps: np.ndarray  # steps where the law asked for more than the box gives
    steps: np.ndarray
    v_end: np.ndarray  # V at the end (≈ 5.4 at the two-DOF ankle's second rest state)


def _wide(config: dict[str, Any]) -> dict[str, Any]:
    a = config["action"]
    mid, half = 0.5 * (a["f_l"][0] + a["f_l"][1]), 0.5 * (a["f_l"][1] - a["f_l"][0])
    return {
        **config,
        "action": {
            "f_l": [mid - WIDE * half, mid + WIDE * half],
            "tau_l": [WIDE * t for t in a["tau_l"]],
            "u_s": [WIDE * u for u in a["u_s"]],
        },
    }


def run(n: int, seed: int, threads: int = 2, **overrides: Any) -> Run:
    """``n`` Theorem 1 episodes of RMPSwingUp-v0 (with ``overrides``) from seeds
    ``seed + i``."""
    env = RMPSwingUpVectorEnv(num_envs=n, autoreset_mode="disabled", threads=threads, **overrides)
    cfg = dict(env.config)
    expert = Theorem1Policy(env)
    wide_cfg = _wide(rmp_gym.config.thaw(cfg))
    wide = Theorem1Policy(wide_cfg)
    lim = cfg["action"]
    f0, f1 = lim["f_l"]
    tau, us = np.asarray(lim["tau_l"]), np.asarray(lim["u_s"])
    obs, info = env.reset(seed=seed)
    tilt0, v0 = info["tilt_deg"].copy(), info["lyapunov"].copy()
    alive = np.ones(n, dtype=bool)
    success = np.zeros(n, dtype=bool)
    reason = np.full(n, "", dtype=object)
    first = np.full(n, np.nan)
    sat = np.zeros(n)
    steps = np.zeros(n)
    v_end = np.zeros(n)
    dt = cfg["dt"]
    for k in range(cfg["max_episode_steps"]):
        actions, _ = expert.predict(obs)
        asked = physics.actions_to_inputs(wide.predict(obs)[0], wide_cfg)
        over = (
            (asked[:, 0] < f0 - 1e-6)
            | (asked[:, 0] > f1 + 1e-6)
            | (np.abs(asked[:, 1:4]) > tau * (1 + 1e-6)).any(axis=1)
            | (np.abs(asked[:, 4:7]) > us * (1 + 1e-6)).any(axis=1)
        )
        sat[alive & over] += 1
        steps[alive] += 1
        obs, _, term, trunc, info = env.step(actions)
        newly = alive & info["is_success"] & np.isnan(first)
        first[newly] = (k + 1) * dt
        ended = alive & (term | trunc)
        success[ended] = info["is_success"][ended]
        reason[ended & term] = info["reason"][ended & term]
        v_end[ended] = info["lyapunov"][ended]
        alive &= ~ended
        if not alive.any():
            break
    env.close()
    return Run(tilt0, v0, success, reason, first, sat, steps, v_end)


def summary_row(name: str, r: Run) -> str:
    n = len(r.success)
    k = int(r.success.sum())
    lo, hi = wilson(k, n)
    reasons = {x: int((r.reason == x).sum()) for x in sorted(set(r.reason)) if x}
    ends = ", ".join(f"{x} {c}" for x, c in reasons.items()) or "—"
    t = r.first_success_s[~np.isnan(r.first_success_s)]
    p50, p99, pmax = np.percentile(t, [50, 99, 100]) if len(t) else (math.nan,) * 3
    sat_ep = float((r.saturated_steps > 0).mean())
    sat_steps = float(r.saturated_steps.sum() / r.steps.sum())
    second = int((r.success & (r.v_end > 1.0)).sum())
    return (
        f"| {name} | {n} | {100 * k / n:.1f} % [{100 * lo:.1f}, {100 * hi:.1f}] | {ends} | "
        f"{p50:.2f} / {p99:.2f} / {pmax:.2f} | {100 * sat_ep:.1f} % | {100 * sat_steps:.2f} % | "
        f"{second} |"
    )


HEAD = (
    "| configuration | episodes | success (95 % CI) | terminations | first balanced step, "
    "median / 99 % / max (s) | episodes saturating | steps saturated | successes at V > 1 |\n"
    "|---|---|---|---|---|---|---|---|\n"
)

#: The variants the preset was chosen over (overrides of RMPSwingUp-v0's defaults).
SWEEP: dict[str, dict[str, Any]] = {
    "preset: k = 400, γ = 67, f_L ∈ [−55, 55] N, τ_max = 15 N·m, 2000 steps": {},
    "paper's leg gains k = 0.91, γ = 1.4": {"gains": {"k": 0.91, "gamma": 1.4}},
    "k = 30, γ = 18.3 (critically damped, no V bound on ρ)": {"gains": {"k": 30.0, "gamma": 18.3}},
    "RMPBalance-v0's push-only leg, f_L ∈ [0, 55] N": {"action": {"f_l": [0.0, 55.0]}},
    "τ_max = 7.5 N·m (below m g ρ_e = 9.6 N·m)": {"action": {"tau_l": [7.5, 7.5, 7.5]}},
    "τ_max = 10 N·m": {"action": {"tau_l": [10.0, 10.0, 10.0]}},
    "1000 steps (20 s)": {"max_episode_steps": 1000},
    "750 steps (15 s)": {"max_episode_steps": 750},
}

MODELS: dict[str, dict[str, Any]] = {
    "full": {},
    "fixed_masses": {"model": "fixed_masses"},
    "two_dof_ankle": {"model": "two_dof_ankle"},
}


def _rotation(axis: np.ndarray, angle: float) -> np.ndarray:
    a = axis / np.linalg.norm(axis)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + np.sin(angle) * k + (1 - np.cos(angle)) * (k @ k)


#: The closed loop's saddles (docs/physics.md, after eq. 40): R_L = E2 Q_L with Q_L
#: a critical point of trace(A − A Q_L) other than I.
SADDLES = {
    "hanging, Q_L = diag(−1, 1, −1)": np.diag([-1.0, 1.0, -1.0]),
    "hanging, Q_L = diag(1, −1, −1)": np.diag([1.0, -1.0, -1.0]),
    "upright, heading off by π, Q_L = diag(−1, −1, 1)": np.diag([-1.0, -1.0, 1.0]),
}


def saddle_escapes(n: int, threads: int, offsets_deg: tuple[float, ...]) -> str:
    """Time to the first balanced step from rest at ``offset`` from each saddle (a
    rotation about a random axis), ``ρ = ρ_e``, ``s = s_e``: the slowest starts."""
    cfg = rmp_gym.EnvConfig.preset("swing_up").to_dict()
    e2 = np.asarray(cfg["targets"]["e2"])
    rng = np.random.default_rng(7)
    lines = [
        "| saddle | offset (°) | episodes | success | first balanced step, median / max (s) |",
        "|---|---|---|---|---|",
    ]
    for name, q in SADDLES.items():
        for off in offsets_deg:
            env = RMPSwingUpVectorEnv(num_envs=n, autoreset_mode="disabled", threads=threads)
            x = np.tile(rmp_gym.physics.paper_initial_state().to_array(), (n, 1))
            for i in range(n):
                r_l = e2 @ q @ _rotation(rng.normal(size=3), np.radians(off))
                x[i, 0] = cfg["targets"]["rho_e"]
                x[i, 1] = 0.0
                x[i, 2:11] = r_l.ravel()
                x[i, 11:14] = 0.0
                x[i, 14:23] = np.eye(3).ravel()
                x[i, 23:26] = 0.0
                x[i, 26:29] = cfg["targets"]["s_e"]
                x[i, 29:32] = 0.0
            obs, _ = env.reset(seed=0, options={"state": x})
            expert = Theorem1Policy(env)
            first = np.full(n, np.nan)
            success = np.zeros(n, dtype=bool)
            for k in range(cfg["max_episode_steps"]):
                obs, _, term, trunc, info = env.step(expert.predict(obs)[0])
                first[info["is_success"] & np.isnan(first)] = (k + 1) * cfg["dt"]
                success = info["is_success"]
                if (term | trunc).any():
                    break
            env.close()
            t = first[~np.isnan(first)]
            med, mx = (f"{np.median(t):.2f}", f"{t.max():.2f}") if len(t) else ("—", "—")
            lines.append(
                f"| {name} | {off:g} | {n} | {100 * success.mean():.0f} % | {med} / {mx} |"
            )
    return (
        "From rest near the closed loop's saddles (offset: a rotation of R_L about a random "
        "axis; at the saddle itself the law commands no torque and the RMP stays):\n\n"
        + "\n".join(lines)
        + "\n"
    )


def sweep(n: int, threads: int, out: Path) -> str:
    rows = []
    for name, over in SWEEP.items():
        t0 = time.perf_counter()
        rows.append(summary_row(name, run(n, SWEEP_SEED, threads, **over)))
        print(rows[-1], f"({time.perf_counter() - t0:.0f} s)")
    text = (
        f"Theorem 1 on RMPSwingUp-v0 and variants, {n} episodes each from the same seeded "
        f"starts (seeds {SWEEP_SEED}+i; `python -m training.swingup --only sweep "
        f"--episodes {n}`). Saturating: the law asked for an input outside the actuator "
        "limits. Successes at V > 1: balanced at a rest state other than the target "
        "(the two-DOF ankle's second one, V = 5.4).\n\n"
        + HEAD
        + "\n".join(rows)
        + "\n\n"
        + saddle_escapes(max(1, n // 40), threads, (10.0, 1.0, 0.01, 1e-4, 1e-6))
    )
    (out / "swingup_sweep.md").write_text(text)
    return text


def heldout(n: int, threads: int) -> str:
    rows = []
    for name, over in MODELS.items():
        rows.append(summary_row(f"model={name}", run(n, HELDOUT_SEED, threads, **over)))
        print(rows[-1])
    return (
        f"Held-out starts (seeds {HELDOUT_SEED}+i, never used to choose the preset), "
        f"{n} episodes per model (`python -m training.swingup --only basin "
        f"--episodes {2 * n}`):\n\n" + HEAD + "\n".join(rows) + "\n"
    )


#: Variants drawn beside the preset in the basin plot: what its choices buy.
BASIN_VARIANTS: dict[str, dict[str, Any]] = {
    "τ_max = 7.5 N·m (saturates below m g ρ_e)": {"action": {"tau_l": [7.5, 7.5, 7.5]}},
    "RMPBalance-v0's push-only leg, f_L ∈ [0, 55] N": {"action": {"f_l": [0.0, 55.0]}},
    "paper's leg gains k = 0.91, γ = 1.4": {"gains": {"k": 0.91, "gamma": 1.4}},
}


def _binned(r: Run, edges: np.ndarray) -> list[dict[str, Any]]:
    rows = []
    for a, b in itertools.pairwise(edges):
        m = (r.tilt0 >= a) & ((r.tilt0 < b) if b < edges[-1] else (r.tilt0 <= b))
        k, c = int(r.success[m].sum()), int(m.sum())
        t = r.first_success_s[m & ~np.isnan(r.first_success_s)]
        rows.append(
            {
                "a": a,
                "b": b,
                "n": c,
                "k": k,
                "rate": k / max(c, 1),
                "ci": wilson(k, c),
                "t50": float(np.median(t)) if len(t) else math.nan,
                "t99": float(np.percentile(t, 99)) if len(t) else math.nan,
                "v0": float(np.median(r.v0[m])) if c else math.nan,
            }
        )
    return rows


def basin(n: int, threads: int, out: Path, bin_deg: float = 10.0) -> str:
    seed = HELDOUT_SEED + 500_000
    angle = {"start": {"tilt_sampling": "angle"}}
    r = run(n, seed, threads, **angle)
    edges = np.arange(0.0, 180.0 + bin_deg, bin_deg)
    bins = _binned(r, edges)
    n_var = max(1, n // 3)
    variants = {
        name: _binned(run(n_var, seed, threads, **angle, **over), edges)  # disjoint sections
        for name, over in BASIN_VARIANTS.items()
    }
    short = ["τ 7.5", "f_L ≥ 0", "paper k"]
    lines = [
        "| initial tilt (°) | episodes | success (95 % CI) | first balanced step, median / "
        "99 % (s) | median V(0) | " + " | ".join(f"{s} ({n_var} ep.)" for s in short) + " |",
        "|---|---|---|---|---|" + "---|" * len(short),
    ]
    for i, b in enumerate(bins):
        others = " | ".join(f"{100 * v[i]['rate']:.0f} %" for v in variants.values())
        lines.append(
            f"| {b['a']:.0f}–{b['b']:.0f} | {b['n']} | {100 * b['rate']:.1f} % "
            f"[{100 * b['ci'][0]:.1f}, {100 * b['ci'][1]:.1f}] | {b['t50']:.2f} / "
            f"{b['t99']:.2f} | {b['v0']:.2f} | {others} |"
        )
    k, nn = int(r.success.sum()), len(r.success)
    w = wilson(k, nn)
    total = (
        f"All {nn}: {k} successes, {100 * k / nn:.2f} % [{100 * w[0]:.2f}, "
        f"{100 * w[1]:.2f}]; largest initial tilt {r.tilt0.max():.2f}°, "
        f"{int((r.tilt0 > 150).sum())} starts past 150°."
    )
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    centers = [0.5 * (b["a"] + b["b"]) for b in bins]
    fig, (ax, ax_t) = plt.subplots(
        2, 1, figsize=(7.5, 6.5), sharex=True, gridspec_kw={"height_ratios": [3, 2]}
    )

    def curve(rows: list[dict[str, Any]], label: str, style: str) -> None:
        rate = np.array([b["rate"] for b in rows])
        lo = np.array([b["ci"][0] for b in rows])
        hi = np.array([b["ci"][1] for b in rows])
        ax.errorbar(
            centers,
            100 * rate,
            yerr=[100 * np.maximum(0.0, rate - lo), 100 * np.maximum(0.0, hi - rate)],
            fmt=style,
            capsize=3,
            label=label,
        )

    curve(bins, f"preset ({n} episodes)", "o-")
    for (name, rows), style in zip(variants.items(), ["s--", "^--", "v--"], strict=True):
        curve(rows, f"{name} ({n_var})", style)
    ax.set_ylim(-5, 105)
    ax.set_ylabel(f"success per {bin_deg:.0f}° bin (%, 95 % CI)")
    ax.set_title("RMPSwingUp-v0: Theorem 1's basin against the initial tilt")
    ax.grid(alpha=0.3)
    ax.legend(loc="lower left", fontsize=8)
    ax_t.plot(centers, [b["t50"] for b in bins], "o-", label="median")
    ax_t.plot(centers, [b["t99"] for b in bins], "o:", label="99th percentile")
    ax_t.set_ylabel("first balanced step (s)")
    ax_t.set_xlabel("initial tilt Φ(0) (°); 180° = hanging")
    ax_t.set_xlim(0, 180)
    ax_t.grid(alpha=0.3)
    ax_t.legend(fontsize=8, title="preset", title_fontsize=8)
    fig.tight_layout()
    fig.savefig(out / "swingup_basin.png", dpi=110)
    plt.close(fig)
    return (
        f"Basin: {nn} Theorem 1 episodes of RMPSwingUp-v0 with the initial tilt uniform in "
        f'[0°, 180°] (`start.tilt_sampling = "angle"`; seeds {seed}+i; '
        f"`python -m training.swingup --only basin --episodes {nn}`), everything else as "
        f"the preset draws it; the last columns: the variants of the plot on the first "
        f"{n_var} of those seeds.\n\n" + "\n".join(lines) + f"\n\n{total}\n"
    )


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    p.add_argument("--only", choices=["sweep", "basin"], default=None)
    p.add_argument("--episodes", type=int, default=None, help="per configuration")
    p.add_argument("--threads", type=int, default=2)
    p.add_argument("--out", default="results")
    args = p.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.only in (None, "sweep"):
        print(sweep(args.episodes or 2000, args.threads, out))
    if args.only in (None, "basin"):
        n = args.episodes or 9000
        text = basin(n, args.threads, out) + "\n" + heldout(max(1, n // 2), args.threads)
        (out / "swingup_basin.md").write_text(text)
        print(text)


if __name__ == "__main__":
    main()
