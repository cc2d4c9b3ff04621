"""The RMP fitted to Gymnasium's robots: the fit's numbers, Theorem 1 on the fitted tasks,
and the humanoid's principal moments over a motion against the RMP's.

    python -m training.plot_humanoid            # results/humanoid_fit.md, humanoid_inertia.png
    python -m training.plot_humanoid --episodes 200 --out results/quick

Writes ``humanoid_fit.md`` (per robot: mass, CoM height, CCRB principal moments, the
fitted parameters and residuals; then benchmark rows of Theorem 1 on each fitted task,
same columns as ``training/benchmark.py``, episodes seeded ``seed + i``) and
``humanoid_inertia.png`` (the arms-raised-and-lowered motion of
:func:`rmp_gym.humanoid.arms_motion`: the humanoid's moments against the RMP's, the
proof-mass positions ``s(t)`` on their tracks, and the same motion with tracks too short
for the raised arms, the flagged samples shaded).
"""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any

import numpy as np

from rmp_gym import Theorem1Policy, humanoid
from rmp_gym.evaluation import markdown, run_episodes, summarize

ROBOTS = ("humanoid.xml", "walker2d_v5.xml", "hopper.xml")
SHORT_TRACKS = 0.95  # m: s_max for the panel whose raised arms leave the tracks


def _vec(v: Any, fmt: str = ".4g") -> str:
    return "(" + ", ".join(f"{float(x):{fmt}}" for x in np.asarray(v).ravel()) + ")"


def fit_table(fits: dict[str, humanoid.HumanoidFit]) -> str:
    rows = [
        ("total mass m (kg)", lambda f: f"{f.mass:.4f}"),
        ("CoM height ρ_e (m)", lambda f: f"{f.com_height:.4f}"),
        ("CCRB principal moments λ (kg·m²)", lambda f: _vec(f.principal_moments)),
        ("m_L (kg)", lambda f: f"{f.params['m_l']:.4f}"),
        ("m_p, each of six (kg)", lambda f: f"{f.params['m_p']:.4f}"),
        ("J_L0 = J_P0 = ½ j0 · 1, j0 (kg·m²)", lambda f: f"{f.base_inertia:.4g}"),
        ("s_e (m)", lambda f: _vec(f.state.s)),
        ("tracks [s_min, s_max] (m)", lambda f: _vec([f.params["s_min"], f.params["s_max"]])),
        ("leg [ρ_min, ρ_max] (m)", lambda f: _vec([f.params["rho_min"], f.params["rho_max"]])),
        ("scale λ_L, λ_M, λ_T", lambda f: _vec(list(f.scale.values()), ".3f")),
        ("episode (steps at 50 Hz)", lambda f: str(f.env_kwargs["max_episode_steps"])),
        ("residual: mass (kg)", lambda f: f"{f.residuals['mass']:.1e}"),
        ("residual: CoM height (m)", lambda f: f"{f.residuals['com_height']:.1e}"),
        ("residual: inertia ‖ΔI‖/‖I‖", lambda f: f"{f.residuals['inertia']:.1e}"),
        ("residual: moments ‖Δλ‖∞ / λ_3", lambda f: f"{f.residuals['moments']:.1e}"),
    ]
    head = "| | " + " | ".join(fits) + " |\n|---|" + "---|" * len(fits) + "\n"
    body = "".join(
        f"| {name} | " + " | ".join(g(f) for f in fits.values()) + " |\n" for name, g in rows
    )
    return head + body


def plot(path: Path, traj: humanoid.InertiaTrajectory, short: humanoid.InertiaTrajectory) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    u = np.linspace(0.0, 1.0, len(traj.moments))  # motion phase
    fig, axes = plt.subplots(3, 1, figsize=(8, 10), sharex=True)
    colours = ("C0", "C1", "C2")
    ax = axes[0]
    for i, c in enumerate(colours):
        ax.plot(u, traj.moments[:, i], c=c, lw=2, label=f"humanoid λ{i + 1}")
        ax.plot(u[::4], traj.rmp_moments[::4, i], "o", c=c, ms=4, mfc="none", label=f"RMP {i + 1}")
    ax.set_yscale("log")
    ax.set_ylabel("principal moment (kg·m²)")
    ax.set_title("Gymnasium humanoid, arms lowered → raised → lowered: CCRB moments vs RMP")
    ax.legend(ncol=3, fontsize=8)
    ax = axes[1]
    p = traj.fit.params
    for i, c in enumerate(colours):
        ax.plot(u, traj.s[:, i], c=c, label=f"s{i + 1}")
    for lim in (p["s_min"], p["s_max"]):
        ax.axhline(lim, c="k", ls="--", lw=1)
    ax.set_ylabel("proof-mass position s (m)")
    ax.set_title(f"s(t) with the fitted parameters (tracks [{p['s_min']:g}, {p['s_max']:.3g}] m)")
    ax.legend(fontsize=8)
    ax = axes[2]
    for i, c in enumerate(colours):
        ax.plot(u, short.moments[:, i], c=c, lw=2)
        ax.plot(u, short.rmp_moments[:, i], c=c, ls=":", lw=2)
    out = ~short.in_range
    ax.fill_between(u, 0, 1, where=out, color="r", alpha=0.12, transform=ax.get_xaxis_transform())
    ax.set_yscale("log")
    ax.set_ylabel("principal moment (kg·m²)")
    ax.set_xlabel("motion phase")
    ax.set_title(
        f"tracks cut to s_max = {SHORT_TRACKS} m: humanoid (solid) vs RMP (dotted); "
        f"shaded: out of range ({out.sum()}/{len(out)})",
        fontsize=9,
    )
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawTextHelpFormatter)
    ap.add_argument("--episodes", type=int, default=1000, help="Theorem 1 episodes per robot")
    ap.add_argument("--seed", type=int, default=3_000_000)
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--out", default="results")
    args = ap.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)

    fits = {
        name.removesuffix(".xml"): humanoid.fit(humanoid.gymnasium_asset(name)) for name in ROBOTS
    }
    rows = [
        summarize(
            "theorem1",
            "paper-sized (default)",
            run_episodes(Theorem1Policy, {}, args.episodes, args.seed, False, args.threads)[0],
        )
    ]
    for name, f in fits.items():
        ep, _ = run_episodes(
            Theorem1Policy, f.env_kwargs, args.episodes, args.seed, False, args.threads
        )
        rows.append(summarize("theorem1", f"{name}-sized", ep))

    model = humanoid.gymnasium_asset("humanoid.xml")
    motion = humanoid.arms_motion(model)
    traj = humanoid.inertia_trajectory(model, motion)
    short = humanoid.inertia_trajectory(
        model, motion, humanoid.fit(model, motion[0], s_max=SHORT_TRACKS)
    )
    plot(out / "humanoid_inertia.png", traj, short)
    gap = float(np.max(np.abs(traj.rmp_moments - traj.moments) / traj.moments.max()))

    text = (
        "# The RMP fitted to Gymnasium's robots\n\n"
        "`python -m training.plot_humanoid` "
        f"(`rmp_gym.humanoid.fit` at each model's default posture).\n\n{fit_table(fits)}\n"
        f"## Theorem 1 on the fitted tasks\n\n{args.episodes} episodes per task, seeds "
        f'{args.seed}+i, `gym.make_vec("RMPBalance-v0", **fit.env_kwargs)` and '
        "`Theorem1Policy` (columns as in `benchmark.md`; effort and torques in each robot's "
        f"units).\n\n{markdown(rows)}\n"
        "## Variable inertia over a motion\n\n"
        f"`humanoid.arms_motion` ({len(motion)} postures), `inertia_trajectory` with the fit "
        f"of its first posture: {int(traj.in_range.sum())}/{len(motion)} samples on the "
        f"tracks; ‖λ_RMP − λ‖∞ / λ_max = {gap:.1e}. With the tracks cut to "
        f"s_max = {SHORT_TRACKS} m, {int((~short.in_range).sum())}/{len(motion)} samples "
        "are flagged out of range.\n\n![moments over the motion](humanoid_inertia.png)\n"
    )
    (out / "humanoid_fit.md").write_text(text, encoding="utf-8")
    print(text)


if __name__ == "__main__":
    main()
