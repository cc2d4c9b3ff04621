"""Figures 5–11 of the paper from the Rust core's Section 5 simulation.

python -m training.plot_paper --out results/paper_scenario.png
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

from rmp_gym import Targets, physics


def main(argv: list[str] | None = None) -> None:
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--out", default="results/paper_scenario.png")
    args = p.parse_args(argv)
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    tr = physics.paper_scenario()
    t, x, u = tr["t"], tr["states"], tr["inputs"]
    tg = Targets().to_dict()
    tilt = np.degrees(np.arctan2(np.hypot(x[:, 8], x[:, 9]), -x[:, 10]))
    r_pl = x[:, 14:23].reshape(-1, 3, 3)
    omega_p = x[:, 23:26] + np.einsum("nji,nj->ni", r_pl, x[:, 11:14])
    panels = [
        ("Fig. 5: ρ − ρ_e (m)", x[:, 0] - tg["rho_e"]),
        ("Fig. 6: tilt Φ (deg)", tilt),
        ("Fig. 7: ρ̇ (m/s)", x[:, 1]),
        ("Fig. 8: Ω_L (rad/s)", x[:, 11:14]),
        ("Fig. 9: Ω_P (rad/s)", omega_p),
        ("Fig. 10: s − s_e (m)", x[:, 26:29] - np.asarray(tg["s_e"])),
        ("Fig. 11: τ_L (N·m)", u[:, 1:4]),
        ("Lyapunov V (log)", tr["lyapunov"]),
    ]
    fig, axes = plt.subplots(4, 2, figsize=(12, 12), sharex=True)
    for ax, (title, y) in zip(axes.flat, panels, strict=True):
        y2 = y.reshape(len(t), -1)
        for j in range(y2.shape[1]):
            ax.plot(t, y2[:, j], lw=1.2, label=f"{j + 1}" if y2.shape[1] > 1 else None)
        if title.startswith("Lyapunov"):
            ax.set_yscale("log")
        if y2.shape[1] > 1:
            ax.legend(fontsize=8, ncol=3)
        ax.set_title(title, fontsize=10)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    fig.suptitle("Section 5: Theorem 1 from Φ(0) = 48.6°, 120 s (RKMK4, h = 1 ms)")
    fig.tight_layout()
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(args.out, dpi=110)
    i60 = int(np.searchsorted(t, 60.0))
    print(f"wrote {args.out}; tilt at 60 s {tilt[i60]:.2e}°, at 120 s {tilt[-1]:.2e}°")


if __name__ == "__main__":
    main()
