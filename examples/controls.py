"""Controls research with ``rmp_gym.physics``: Theorem 1, the linearisation, Prop. 2.

Shows, for the full RMP model with the paper's parameters and gains (Sec. 5):

1. Theorem 1's closed loop from the paper's start (``physics.closed_loop``): the tilt
   goes to 0 and the Lyapunov function ``V`` (eq. 33) decreases (its largest increase
   between records is printed: round-off of the integrator, not a rise);
2. the linearisation ``(A, B) = physics.jacobian(x_e, u_e)`` at the upright equilibrium
   (eq. 21, ``f_L = m g``), its controllability rank by orthonormalised Krylov steps
   ``B, AB, A²B, …`` (17 of 20: the PMA's angular momentum is unreachable, see the docs'
   physics page), and its unstable eigenvalues;
3. Proposition 2's rates ``m g ρ_e / J_L,ii`` (eqs. 22, 23): ``±√`` of them are the leg's
   divergence rates at upright, which the linearisation's eigenvalues approach.

With matplotlib installed, the closed loop is plotted to ``--png`` (default
``controls.png``). Run ``python examples/controls.py`` (the paper's 120 s) or
``--smoke`` (20 s, for CI). The last line is ``controllability rank: 17 of 20``.
"""

from __future__ import annotations

import argparse

import numpy as np
from numpy.typing import NDArray

import rmp_gym
from rmp_gym import physics


def reachable_rank(a: NDArray[np.float64], b: NDArray[np.float64], tol: float = 1e-5) -> int:
    """Dimension of ``span[B, AB, A²B, …]``, grown one orthonormalised Krylov step at a
    time (better conditioned than the raw ``[B AB … A¹⁹B]``). ``tol`` is relative to the
    largest singular value: the Jacobian is by central differences, accurate to ~1e-9."""
    scale = np.linalg.norm(a, 2)
    u, s, _ = np.linalg.svd(b, full_matrices=False)
    basis = u[:, s > tol * s[0]]
    while True:
        u, s, _ = np.linalg.svd(np.hstack([basis, a @ basis / scale]), full_matrices=False)
        grown = u[:, s > tol * s[0]]
        if grown.shape[1] == basis.shape[1]:
            return int(basis.shape[1])
        basis = grown


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--smoke", action="store_true", help="20 s instead of 120 s (CI)")
    ap.add_argument("--png", default="controls.png", help="plot file (needs matplotlib)")
    args = ap.parse_args()
    duration = 20.0 if args.smoke else 120.0

    # 1. Theorem 1 from the paper's start, 1 ms steps, recorded every 10 ms.
    run = physics.closed_loop(duration=duration)
    t, v, states = run["t"], run["lyapunov"], run["states"]
    tilt = physics.tilt_deg(states)  # a batch of states in, an array out
    rise = float(np.max(np.diff(v)))
    print(f"closed loop: {len(t)} records over {t[-1]:.1f} s")
    print(f"tilt: {tilt[0]:.2f} deg -> {tilt[-1]:.4f} deg")
    print(f"V: {v[0]:.4f} -> {v[-1]:.3e}, largest rise between records {rise:.1e}")
    assert v[-1] < 1e-2 * v[0] and rise <= 1e-9 * v[0], "V should decrease"

    # 2. Linearisation at upright under the holding input f_L = m g.
    p, targets = rmp_gym.Params().to_dict(), rmp_gym.Targets().to_dict()
    x_e = physics.State(
        rho=targets["rho_e"], r_l=np.array(targets["e2"]), s=np.array(targets["s_e"])
    )
    u_e = np.zeros(7)
    u_e[0] = (6 * p["m_p"] + p["m_l"]) * p["g"]
    a, b = physics.jacobian(x_e, u_e)
    eig = np.linalg.eigvals(a)
    unstable = np.sort(eig.real[eig.real > 1e-6])
    print(f"linearisation: A {a.shape}, B {b.shape}; unstable eigenvalues {unstable.round(3)}")

    # 3. Proposition 2.
    rates = physics.proposition2_rates()
    print(
        f"Proposition 2: m g rho_e / J_L,ii = {rates.round(3)} 1/s^2, "
        f"sqrt {np.sqrt(rates).round(3)} 1/s"
    )

    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib not installed: no plot")
    else:
        fig, (ax1, ax2) = plt.subplots(2, 1, sharex=True, figsize=(6, 5))
        ax1.plot(t, tilt)
        ax1.set_ylabel("tilt from upright (deg)")
        ax2.semilogy(t, np.maximum(v, 1e-16))
        ax2.set_ylabel("V (eq. 33)")
        ax2.set_xlabel("t (s)")
        ax1.set_title("Theorem 1 from the paper's start")
        fig.tight_layout()
        fig.savefig(args.png, dpi=100)
        print(f"plot: {args.png}")
    print(f"controllability rank: {reachable_rank(a, b)} of {a.shape[0]}")


if __name__ == "__main__":
    main()
