"""Compute every number that the physics page (docs/physics.md) states.

    python scripts/physics_facts.py          # prints them, one per line

``tests/test_physics_facts.py`` recomputes them, checks the claims they support (rank 17,
which directions are uncontrollable, the second rest state and its stability), and checks
that the page states each number as printed here.

Frames and coordinates are those of ``rmp_gym.physics``: the tangent coordinates of the
linearisation are ``(δρ, δρ̇, Θ_L, δΩ_L, Θ_PL, δΩ_PL, δs, δṡ)`` (20), ``Θ`` a right
perturbation ``R exp(Θ^×)``; ``Ω_L`` in {L}, ``Ω_PL`` and ``s`` in {P}.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

import rmp_gym
from rmp_gym import physics

# Slices of the 20 tangent coordinates.
RHO, RHO_DOT, TH_L, OM_L, TH_PL, OM_PL, S, S_DOT = (
    slice(0, 1),
    slice(1, 2),
    slice(2, 5),
    slice(5, 8),
    slice(8, 11),
    slice(11, 14),
    slice(14, 17),
    slice(17, 20),
)
# Relative singular-value threshold for the controllability rank. The Jacobian is by
# central differences (step 6e-6), so its entries carry errors near 1e-9 relative; the
# gap in the spectrum below (about 1e-2 against 1e-7) is far from this threshold.
RANK_TOL = 1e-5


def rot_x(a: float) -> NDArray[np.float64]:
    c, s = np.cos(a), np.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(b: float) -> NDArray[np.float64]:
    c, s = np.cos(b), np.sin(b)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def cardan(alpha: float, beta: float) -> NDArray[np.float64]:
    """The two-DOF ankle's attitudes ``R_L = exp(α e1^×) exp(β e2^×)`` (the Remark)."""
    return rot_x(alpha) @ rot_y(beta)


def controllable_basis(
    a: NDArray[np.float64], b: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """An orthonormal basis of the reachable subspace ``span[B, AB, A²B, …]``, built by
    orthonormalised Krylov steps (better conditioned than the raw matrix ``[B AB …]``),
    and the relative singular values of the last step (the rank gap)."""
    scale = np.linalg.norm(a, 2)
    u, s, _ = np.linalg.svd(b, full_matrices=False)
    basis = u[:, s > RANK_TOL * s[0]]
    while True:
        grown = np.hstack([basis, a @ basis / scale])
        u, s, _ = np.linalg.svd(grown, full_matrices=False)
        new = u[:, s > RANK_TOL * s[0]]
        if new.shape[1] == basis.shape[1]:
            return basis, s / s[0]
        basis = new


def upright(r_pl: NDArray[np.float64] | None = None) -> physics.State:
    t = rmp_gym.Targets().to_dict()
    return physics.State(
        rho=t["rho_e"],
        r_l=np.array(t["e2"]),
        r_pl=np.eye(3) if r_pl is None else r_pl,
        s=np.array(t["s_e"]),
    )


def hover_input() -> NDArray[np.float64]:
    p = rmp_gym.Params().to_dict()
    m = 6 * p["m_p"] + p["m_l"]
    return np.array([m * p["g"], 0, 0, 0, 0, 0, 0], dtype=np.float64)


def pma_momentum_rows(state: physics.State) -> NDArray[np.float64]:
    """The three linear functionals ``w = J_P(s_e) δΩ_P + D Θ_PL`` of the tangent
    coordinates, with ``δΩ_P = δΩ_PL + R_PLᵀ δΩ_L`` (eq. 4): the PMA's angular momentum
    in {P} plus the hip damper's accumulated relative rotation."""
    p = rmp_gym.Params().to_dict()
    s = np.asarray(state.s)
    j_p = np.array(p["j_p0"]) + 2 * p["m_p"] * np.diag(
        [s[1] ** 2 + s[2] ** 2, s[0] ** 2 + s[2] ** 2, s[0] ** 2 + s[1] ** 2]
    )
    w = np.zeros((3, 20))
    w[:, OM_PL] = j_p
    w[:, OM_L] = j_p @ np.asarray(state.r_pl).T
    w[:, TH_PL] = np.array(p["d"])
    return w


def linearisation_facts(model: str = "full", seed: int = 0) -> dict[str, Any]:
    """Rank of the linearisation at upright, at rest, under ``f_L = m g``, for ``R_PL = I``
    and for a random ``R_PL``; and how well the PMA-momentum functionals explain the
    missing directions."""
    out: dict[str, Any] = {}
    rng = np.random.default_rng(seed)
    q, r = np.linalg.qr(rng.standard_normal((3, 3)))
    random_r_pl = q @ np.diag(np.sign(np.diag(r)))
    if np.linalg.det(random_r_pl) < 0:
        random_r_pl[:, 0] *= -1
    for name, r_pl in (("identity", np.eye(3)), ("random", random_r_pl)):
        x = upright(r_pl)
        a, b = physics.jacobian(x, hover_input(), model=model)
        basis, sv = controllable_basis(a, b)
        w = pma_momentum_rows(x)
        out[name] = {
            "rank": basis.shape[1],
            "gap": (float(sv[basis.shape[1] - 1]), float(sv[basis.shape[1]])),
            # ‖wᵀA‖, ‖wᵀB‖ relative to ‖w‖‖A‖, ‖w‖‖B‖: zero means conserved by the
            # linear dynamics and untouched by the inputs.
            "w_a": float(np.linalg.norm(w @ a) / (np.linalg.norm(w) * np.linalg.norm(a))),
            "w_b": float(np.linalg.norm(w @ b) / (np.linalg.norm(w) * np.linalg.norm(b))),
            # how far the functionals are from annihilating the reachable subspace
            "w_basis": float(np.linalg.norm(w @ basis) / np.linalg.norm(w)),
            "a": a,
            "b": b,
        }
    return out


def unstable_rates() -> dict[str, Any]:
    """Proposition 2 at the upright equilibrium: the leg block's ``√(m g ρ_e / J_L,ii)``
    and the positive real eigenvalues of the whole linearisation (with the hip damping)."""
    p = rmp_gym.Params().to_dict()
    t = rmp_gym.Targets().to_dict()
    m = 6 * p["m_p"] + p["m_l"]
    j_l = np.array(p["j_l0"]) + m * t["rho_e"] ** 2 * np.diag([1.0, 1.0, 0.0])
    predicted = [float(np.sqrt(m * p["g"] * t["rho_e"] / j_l[i, i])) for i in (0, 1)]
    a, _ = physics.jacobian(upright(), hover_input())
    ev = np.linalg.eigvals(a)
    positive = sorted(float(e.real) for e in ev if e.real > 1e-6 and abs(e.imag) < 1e-9)
    return {"predicted": predicted, "positive": positive}


def second_rest_state() -> dict[str, Any]:
    """The two-DOF ankle's rest state ``R_L = diag(1, −1, −1)``, ``(α, β) = (π, 0)``, under
    Theorem 1."""
    g = rmp_gym.Gains().to_dict()
    a1, a2, a3 = g["a"]
    t = rmp_gym.Targets().to_dict()
    r_l = cardan(np.pi, 0.0)
    x = physics.State(rho=t["rho_e"], r_l=r_l, s=np.array(t["s_e"]))
    f_l, tau_l, u_s = physics.theorem1(x)
    dx, _ = physics.derivative(x, f_l, tau_l, u_s, model="two_dof_ankle")
    e2 = np.array(t["e2"])
    a_mat = np.diag(g["a"])

    def attitude_term(r: NDArray[np.float64]) -> float:
        """``trace(A − A Q_L)``, ``Q_L = E2ᵀ R_L`` (the argument of Φ in eq. 32)."""
        return float(np.trace(a_mat - a_mat @ e2.T @ r))

    def hessian(f: Any, n: int, h: float = 1e-4) -> NDArray[np.float64]:
        e = np.eye(n) * h
        out = np.zeros((n, n))
        for i in range(n):
            for j in range(n):
                d2 = f(e[i] + e[j]) - f(e[i] - e[j]) - f(-e[i] + e[j]) + f(-e[i] - e[j])
                out[i, j] = d2 / (4 * h * h)
        return out

    h_cardan = hessian(lambda d: attitude_term(cardan(np.pi + d[0], d[1])), 2)

    def so3(d: NDArray[np.float64]) -> float:
        th = np.linalg.norm(d)
        k = np.array([[0, -d[2], d[1]], [d[2], 0, -d[0]], [-d[1], d[0], 0]]) / max(th, 1e-300)
        return attitude_term(r_l @ (np.eye(3) + np.sin(th) * k + (1 - np.cos(th)) * k @ k))

    h_so3 = hessian(so3, 3)
    # Closed loops from near the rest state: the two-DOF ankle returns to it, the full
    # model (free to turn about the vertical) leaves it for the target.
    x2 = physics.State(rho=t["rho_e"], r_l=cardan(np.pi + 0.3, -0.2), s=np.array(t["s_e"]))
    run2 = physics.closed_loop(x2, model="two_dof_ankle", duration=60.0, record_every=1.0)
    c, s = np.cos(0.05), np.sin(0.05)
    spin = r_l @ np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    xf = physics.State(rho=t["rho_e"], r_l=spin, s=np.array(t["s_e"]))
    runf = physics.closed_loop(xf, model="full", duration=60.0, record_every=1.0)
    return {
        "V": physics.lyapunov(x),
        "V_formula": 2 * (a1 + a2),
        "tilt_deg": physics.tilt_deg(x),
        "f_l": f_l,
        "tau_l": np.asarray(tau_l),
        "u_s": np.asarray(u_s),
        "rate_norm": float(np.linalg.norm(physics.as_state_array(dx))),
        "hessian_cardan": np.linalg.eigvalsh(h_cardan),
        "hessian_so3": np.linalg.eigvalsh(h_so3),
        "two_dof_V0": float(run2["lyapunov"][0]),
        "two_dof_V60": float(run2["lyapunov"][-1]),
        "two_dof_R60": run2["states"][-1][physics.STATE_SLICES["r_l"]].reshape(3, 3),
        "full_V0": float(runf["lyapunov"][0]),
        "full_V60": float(runf["lyapunov"][-1]),
        "trace_a": a1 + a2 + a3,
    }


def env_starts(num_envs: int = 100_000, seed: int = 0) -> dict[float, dict[str, float]]:
    """The two-DOF ankle env's starts: the largest V, and the Cardan branch
    (``cos α = R_L[1, 1] > 0``, ``cos β = R_L[0, 0] < 0``) they lie on."""
    import gymnasium as gym

    out = {}
    for tilt in (50.0, 89.0):
        venv = gym.make_vec(
            "RMPBalance-v0", num_envs=num_envs, model="two_dof_ankle", start={"max_tilt_deg": tilt}
        )
        try:
            _, info = venv.reset(seed=seed)
            states = venv.unwrapped.states()  # type: ignore[attr-defined]
        finally:
            venv.close()
        out[tilt] = {
            "max_V": float(np.max(info["lyapunov"])),
            "max_tilt": float(np.max(info["tilt_deg"])),
            "min_cos_alpha": float(np.min(states[:, 2 + 4])),
            "max_cos_beta": float(np.max(states[:, 2 + 0])),
        }
    return out


def main() -> None:
    np.set_printoptions(precision=4, suppress=True)
    lin = linearisation_facts()
    for name, d in lin.items():
        print(
            f"full model, R_PL {name}: rank {d['rank']} of 20; "
            f"(relative singular values {d['gap'][0]:.1e} kept, {d['gap'][1]:.1e} dropped); "
            f"|wA|={d['w_a']:.1e} |wB|={d['w_b']:.1e} |w basis|={d['w_basis']:.1e}"
        )
    print(f"fixed_masses: rank {linearisation_facts('fixed_masses')['identity']['rank']} of 20")
    ur = unstable_rates()
    print(
        f"unstable rates: predicted {ur['predicted'][0]:.3f} {ur['predicted'][1]:.3f} 1/s; "
        f"linearisation {' '.join(f'{v:.3f}' for v in ur['positive'])} 1/s"
    )
    sr = second_rest_state()
    print(
        f"second rest state: V = {sr['V']:.4f} (2(a1+a2) = {sr['V_formula']:.4f}), "
        f"tilt {sr['tilt_deg']:.1f}°, f_L = {sr['f_l']:.4f} N, "
        f"|τ_L| = {np.linalg.norm(sr['tau_l']):.1e}, |u_s| = {np.linalg.norm(sr['u_s']):.1e}, "
        f"|ẋ| = {sr['rate_norm']:.1e}"
    )
    print(
        f"Hessian of trace(A − A Q_L): Cardan (α, β) {sr['hessian_cardan']}, "
        f"SO(3) {sr['hessian_so3']}"
    )
    print(
        f"two-DOF from (π + 0.3, −0.2): V {sr['two_dof_V0']:.4f} -> {sr['two_dof_V60']:.4f} at 60 s"
    )
    print(
        f"full from a 0.05 rad turn about the leg axis: V {sr['full_V0']:.4f} -> "
        f"{sr['full_V60']:.1e} at 60 s"
    )
    print(f"trace(A) = a1 + a2 + a3 = {sr['trace_a']:.4f}")
    for tilt, d in env_starts().items():
        print(
            f"env starts, max_tilt_deg = {tilt:g}: max V {d['max_V']:.3f}, "
            f"max tilt {d['max_tilt']:.2f}°, "
            f"min cos α {d['min_cos_alpha']:.4f}, max cos β {d['max_cos_beta']:.4f}"
        )


if __name__ == "__main__":
    main()
