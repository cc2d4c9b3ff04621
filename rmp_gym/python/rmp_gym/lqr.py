"""Discrete-time LQR about the upright equilibrium, the linear baseline beside Theorem 1.

:class:`LQRPolicy` balances the RMP with the gain of the standard linear-quadratic
regulator of Proposition 2's linearisation, through the same action box and with the same
interface as :class:`rmp_gym.Theorem1Policy`::

    from rmp_gym import LQRPolicy, RMPBalanceVectorEnv
    env = RMPBalanceVectorEnv(num_envs=8)
    policy = LQRPolicy(env)
    obs, _ = env.reset(seed=0)
    obs, *_ = env.step(policy(obs))

It needs scipy (``pip install "rmp-gym[control]"``): ``scipy.linalg.expm`` for the
zero-order hold and ``scipy.linalg.solve_discrete_are`` for the Riccati equation.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rmp_gym import physics
from rmp_gym.experts import _config_of, observation_batch

__all__ = ["LQRPolicy", "controllable_basis", "default_weights"]

#: Tangent coordinates of ``physics.jacobian``, in order: (δρ, δρ̇, Θ_L, δΩ_L, Θ_PL,
#: δΩ_PL, δs, δṡ).
COORDINATES = (
    ["rho", "rho_dot"]
    + [f"theta_l{i}" for i in range(3)]
    + [f"omega_l{i}" for i in range(3)]
    + [f"theta_pl{i}" for i in range(3)]
    + [f"omega_pl{i}" for i in range(3)]
    + [f"s{i}" for i in range(3)]
    + [f"s_dot{i}" for i in range(3)]
)
_THETA_PL = slice(8, 11)
_MASSES = slice(14, 20)
#: Relative singular-value threshold of the controllable basis: the Jacobian is by
#: central differences (~1e-11); the kept directions have relative singular values of at
#: least 0.7, the dropped ones are at round-off (docs/physics.md).
RANK_TOL = 1e-8


def _scipy_linalg() -> Any:
    try:
        import scipy.linalg
    except ImportError as e:  # an optional dependency
        raise ImportError(
            'LQRPolicy needs scipy: pip install "rmp-gym[control]" (or scipy>=1.10)'
        ) from e
    return scipy.linalg


def default_weights(config: Mapping[str, Any]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The diagonal weights ``(q, r)`` of the reward's quadratic terms, per control step,
    in the tangent coordinates (``q``, 20) and the physical inputs (``r``, 7), from the
    configuration's ``reward`` weights ``w`` and action limits:

    * ``δρ``: ``w_rho / rho_scale²``; ``δs``: ``w_s / s_scale²`` each;
    * ``δρ̇``, ``δΩ_L``, ``δΩ_PL``, ``δṡ``: ``w_velocity`` times the motion term's own
      factors (``1/0.5²``, 1, ``1/2²``, ``1/0.5²``);
    * ``Θ_L``: ``w_tilt / tilt_scale²`` (radians) for the three components. The reward's
      tilt term is linear in the tilt; this is the quadratic that meets it at the tilt
      scale. The yaw component is measured as zero (see :class:`LQRPolicy`), so its weight
      only keeps the Riccati problem well posed (an unweighted yaw angle would be an
      undamped mode);
    * ``Θ_PL``: 0, the reward does not see the proof-mass assembly's attitude;
    * ``r``: ``w_effort / 7`` per squared action unit, ``(w_effort / 7) / h_j²`` per squared
      physical unit, ``h_j`` the half-width of input ``j``'s range.
    """
    w = config["reward"]
    lim = config["action"]
    v = w["velocity"]
    tilt = w["tilt"] / np.radians(w["tilt_scale_deg"]) ** 2
    q = np.array(
        [w["rho"] / w["rho_scale"] ** 2, v / 0.25]
        + [tilt] * 3
        + [v] * 3
        + [0.0] * 3
        + [v / 4] * 3
        + [w["s"] / w["s_scale"] ** 2] * 3
        + [4 * v] * 3
    )
    f0, f1 = lim["f_l"]
    half = np.array([(f1 - f0) / 2, *lim["tau_l"], *lim["u_s"]], dtype=np.float64)
    r = w["effort"] / 7 / half**2
    return q, r


def controllable_basis(
    a: NDArray[np.float64], b: NDArray[np.float64], tol: float = RANK_TOL
) -> NDArray[np.float64]:
    """An orthonormal basis (columns) of ``span[B, AB, A²B, …]``, the controllable
    subspace, from the SVD of the controllability matrix grown one Krylov step at a time
    and orthonormalised at each (the raw ``[B AB … A¹⁹B]`` is graded so steeply that its
    17th singular value is lost to round-off). ``tol``: relative to the largest singular
    value."""
    scale = np.linalg.norm(a, 2) or 1.0
    u, s, _ = np.linalg.svd(b, full_matrices=False)
    basis = u[:, s > tol * s[0]]
    while True:
        u, s, _ = np.linalg.svd(np.hstack([basis, a @ basis / scale]), full_matrices=False)
        grown = u[:, s > tol * s[0]]
        if grown.shape[1] == basis.shape[1]:
            return basis
        basis = grown


def _weights(value: ArrayLike | None, name: str, n: int, default: NDArray[np.float64]) -> Any:
    if value is None:
        return default
    a = np.asarray(value)
    if a.dtype.kind not in "fiu":
        raise ValueError(f"{name}: expected real numbers, got {a.dtype}")
    a = np.array(a, dtype=np.float64)
    if a.shape != (n,):
        raise ValueError(f"{name}: expected {n} diagonal weights, got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: contains a non-finite value")
    if name == "q" and np.any(a < 0):
        raise ValueError(f"q: weights must be non-negative, got {a.min()}")
    if name == "r" and np.any(a <= 0):
        raise ValueError(f"r: weights must be positive, got {a.min()}")
    return a


class LQRPolicy:
    """Discrete-time LQR about the upright equilibrium of the env's task, acting through
    the action box.

    **Design.** At the equilibrium ``x_e`` of the task's targets (eq. 21: ``ρ = ρ_e``,
    ``R_L = E2``, ``R_PL = I``, ``s = s_e``, at rest) under ``u_e = (m g, 0, 0)`` with the
    task's nominal parameters, ``(A, B) = physics.jacobian(x_e, u_e)`` in the tangent
    coordinates ``δx = (δρ, δρ̇, Θ_L, δΩ_L, Θ_PL, δΩ_PL, δs, δṡ)``. The zero-order hold at
    the control period ``dt`` gives ``[[A_d, B_d], [0, I]] = expm([[A, B], [0, 0]] dt)``.
    The linearisation reaches 17 of the 20 directions (``fixed_masses``: 11); the three
    others are the proof-mass assembly's angular momentum, ``w = J_P δΩ_P + D Θ_PL``,
    conserved whatever the input (docs/physics.md). With ``V`` (20 × 17) an orthonormal
    basis of the controllable subspace (:func:`controllable_basis`), the Riccati equation
    is solved there: ``P = DARE(Vᵀ A_d V, Vᵀ B_d, Vᵀ Q V, R)`` (``scipy.linalg.
    solve_discrete_are``), ``K_c = (R + B_cᵀ P B_c)⁻¹ B_cᵀ P A_c``, and the input is

        ``u = u_e − K_c Vᵀ Π δx``,   ``Π = I − E (W E)⁻¹ W``,

    where the rows of ``W`` span the uncontrollable functionals (the complement of ``V``)
    and the columns of ``E`` are the equilibrium's free directions, ``Θ_PL`` (and, with
    ``fixed_masses``, the frozen ``δs``, ``δṡ``). ``Π`` moves the deviation onto the
    controllable subspace along ``E``: it is the deviation from the rest state that the
    PMA's angular momentum leads to, ``Θ_PL = −D⁻¹ J_P δΩ_P``, not from ``R_PL = I``,
    which no input can reach. An orthogonal projection (``Vᵀ δx``) would treat the PMA's
    spin as a leg rate of the opposite sign (gains of ±13.5 on ``Ω_L`` and ``Ω_PL``
    alike) and steer towards a state it cannot reach. With ``Π`` the gain on ``Θ_PL`` is zero
    to round-off (the random PMA attitude of the starts does not enter) and on ``Ω_PL``
    0.27; linearising at a random ``R_PL`` instead of ``I`` changes the gain by at most
    0.36 in the ``Ω_PL`` columns and 0.02 elsewhere (three draws, against 27 on ``Ω_L``).

    **Yaw.** The starts have a uniform heading, and gravity does not see it (the dynamics
    depend on ``R_L`` only through ``Γ_L = R_Lᵀ e3``; the reward and the success test do
    not either). A deviation from ``E2`` itself would put yaw errors of up to π into a
    linear law. The deviation is taken from the upright attitude of the current heading
    instead, ``R_0 = R_z(ψ) E2`` with ``R_L = S R_0`` and ``S`` the rotation about a
    horizontal axis (swing–twist): ``Θ_L = log(R_0ᵀ R_L) = Φ (e3 × Γ_L) / ‖e3 × Γ_L‖``
    (``Φ`` the tilt), whose yaw component is zero; the yaw rate is still damped. The
    linearisation is the same at every heading (``R_0ᵀ e3 = −e3``), so one gain serves.

    **Deviation of an observation** (float32, as the env makes it; computed in float64):
    ``(ρ − ρ_e, ρ̇, Θ_L, Ω_L, Θ_PL, Ω_PL, s − s_e, ṡ)``, ``Θ_PL`` as above (its gain is
    zero), then ``u = u_e − K δx``, ``K = K_c Vᵀ Π`` (7 × 20), mapped into the action box
    by the inverse of the env's action map (``physics.actions_to_inputs``:
    ``a_0 = 2 (f_L − f_min)/(f_max − f_min) − 1``, ``a_i = τ_L,i/τ_max,i``,
    ``a_{3+i} = u_s,i/u_max,i``) and clipped to ``[-1, 1]``.

    **Weights.** ``q`` (20) and ``r`` (7) are diagonal weights per control step, in the
    reward's units (:func:`default_weights`: the reward's quadratic terms, so that the
    LQR's stage cost is the reward's, to second order, as far as it is quadratic).

    **Accuracy.** ``physics.jacobian`` is by central differences of step ε = 6e-6: a
    truncation error of O(ε²) ≈ 1e-11 and a round-off error of O(ε_mach/ε) ≈ 1e-10
    relative to the entries (its exactly known entries: ``∂(δρ)/∂(δρ̇) = 1`` comes out
    exact, ``∂ρ̈/∂f_L = 1/m`` within 1.6e-10 relative). That error reaches the gain through
    the Riccati solution, whose sensitivity was measured: random relative perturbations of
    the entries of ``A`` and ``B`` of 1e-10 move ``K`` by at most 4.2e-10 relative
    (Frobenius norm, 20 draws; ``tests/test_lqr.py`` checks that it stays below 1e-8).
    So the gain is accurate to about 1e-9 relative, far below the float32 rounding of the
    actions (6e-8).

    :param env: as for :class:`rmp_gym.Theorem1Policy`: an RMP env (wrapped or not), its
        native vector env, a Gymnasium or SB3 vector env of it, or a configuration;
        ``None``: the default task. Wrappers that change the observations are refused.
    :param q: 20 non-negative state weights in the order of ``COORDINATES``; ``None``: the
        reward's (:func:`default_weights`).
    :param r: 7 positive input weights (``f_L``, ``τ_L``, ``u_s``, physical units);
        ``None``: the reward's.

    Attributes: ``config`` (the task), ``q``, ``r``, ``gain`` (``K``, 7 × 20),
    ``value_matrix`` (``M = (VᵀΠ)ᵀ P (VᵀΠ)``, 20 × 20: the cost-to-go ``δxᵀ M δx`` of a
    deviation, in the reward's units per control step summed over the future; the
    terminal cost of :class:`rmp_gym.MPPIPolicy`),
    ``u_e`` (7), ``a_d``, ``b_d`` (the discrete model), ``basis`` (``V``) and
    ``closed_loop_eigenvalues`` (of ``A_c − B_c K_c``, inside the unit circle).
    """

    def __init__(self, env: Any = None, q: ArrayLike | None = None, r: ArrayLike | None = None):
        self.config = _config_of(env, "LQR")
        dq, dr = default_weights(self.config)
        self.q = _weights(q, "q", 20, dq)
        self.r = _weights(r, "r", 7, dr)
        self._design()

    def _design(self) -> None:
        linalg = _scipy_linalg()
        cfg = self.config
        model = cfg["model"]
        if model == "two_dof_ankle":
            raise ValueError(
                "env: LQRPolicy supports the models 'full' and 'fixed_masses'; the two-DOF "
                "ankle's joint makes some tangent directions inadmissible"
            )
        p, t = cfg["params"], cfg["targets"]
        x_e = physics.State(rho=t["rho_e"], r_l=np.array(t["e2"]), s=np.array(t["s_e"]))
        u_e = np.zeros(7)
        u_e[0] = (6 * p["m_p"] + p["m_l"]) * p["g"]
        a, b = physics.jacobian(x_e, u_e, params=p, model=model)
        n, m = b.shape
        aug = np.zeros((n + m, n + m))
        aug[:n, :n], aug[:n, n:] = a, b
        phi = linalg.expm(aug * cfg["dt"])
        a_d, b_d = phi[:n, :n], phi[:n, n:]
        v = controllable_basis(a, b)
        w = linalg.null_space(v.T).T
        free = list(range(20))[_THETA_PL] + (
            list(range(20))[_MASSES] if model == "fixed_masses" else []
        )
        e = np.eye(n)[:, free]
        we = w @ e
        if we.shape[0] != we.shape[1] or np.linalg.cond(we) > 1e8:
            raise ValueError(
                f"env: the linearisation's uncontrollable directions ({w.shape[0]}) are not "
                f"the equilibrium's free ones ({len(free)}); LQR is not defined for this task"
            )
        proj = np.eye(n) - e @ np.linalg.solve(we, w)
        a_c, b_c = v.T @ a_d @ v, v.T @ b_d
        q_c = v.T @ np.diag(self.q) @ v
        r_m = np.diag(self.r)
        try:
            p_c = linalg.solve_discrete_are(a_c, b_c, q_c, r_m)
        except (np.linalg.LinAlgError, ValueError) as err:
            raise ValueError(
                f"q, r: the Riccati equation has no stabilising solution ({err}); give "
                "positive weights to the tilt, leg-length and rate coordinates"
            ) from err
        k_c = np.linalg.solve(r_m + b_c.T @ p_c @ b_c, b_c.T @ p_c @ a_c)
        self.closed_loop_eigenvalues = np.linalg.eigvals(a_c - b_c @ k_c)
        if not np.all(np.abs(self.closed_loop_eigenvalues) < 1):
            raise ValueError("q, r: the Riccati gain does not stabilise the linearisation")
        self.gain = k_c @ v.T @ proj
        # The cost-to-go of the deviation δx: zᵀ P z with z = Vᵀ Π δx (symmetrised).
        to_c = v.T @ proj
        m_full = to_c.T @ p_c @ to_c
        self.value_matrix = 0.5 * (m_full + m_full.T)
        self.u_e, self.a_d, self.b_d, self.basis = u_e, a_d, b_d, v
        lim = cfg["action"]
        f0, f1 = lim["f_l"]
        self._offset = np.array([f0 + 0.5 * (f1 - f0), 0, 0, 0, 0, 0, 0], dtype=np.float64)
        self._half = np.array([0.5 * (f1 - f0), *lim["tau_l"], *lim["u_s"]], dtype=np.float64)

    def deviation(self, observation: NDArray[np.floating]) -> NDArray[np.float64]:
        """The tangent deviations ``(N, 20)`` of observations ``(N, 32)`` from the upright
        equilibrium at the current heading (``Θ_PL`` set to zero: its gain is zero)."""
        o = np.asarray(observation, dtype=np.float64)
        g = o[:, 8:11]  # Γ_L = R_Lᵀ e3, the third row of R_L
        h = np.hypot(g[:, 0], g[:, 1])
        tilt = np.arctan2(h, -g[:, 2])
        with np.errstate(invalid="ignore", divide="ignore"):
            f = np.where(h > 0, tilt / h, 1.0)
        dx = np.zeros((len(o), 20))
        dx[:, 0:2] = o[:, 0:2]
        dx[:, 2] = -f * g[:, 1]
        dx[:, 3] = f * g[:, 0]
        dx[:, 5:8] = o[:, 11:14]
        dx[:, 11:14] = o[:, 23:26]
        dx[:, 14:20] = o[:, 26:32]
        return dx

    def predict(
        self,
        observation: NDArray[np.floating] | dict[str, Any],
        state: tuple[np.ndarray, ...] | None = None,
        episode_start: np.ndarray | None = None,
        deterministic: bool = True,
    ) -> tuple[NDArray[np.float32], tuple[np.ndarray, ...] | None]:
        """Actions for one observation ``(32,)`` or a batch ``(N, 32)``; ``state`` is
        passed through (the law is memoryless). Each row's action depends on that row
        alone, bit for bit."""
        batch, single = observation_batch(observation)
        dx = self.deviation(batch)
        # Summed coordinate by coordinate, elementwise (not a BLAS product, whose blocking
        # may depend on N): a batch gives each row the bits that row gives alone.
        k_dx = np.zeros((len(dx), 7))
        for j in range(dx.shape[1]):
            k_dx += dx[:, j : j + 1] * self.gain[:, j]
        u = self.u_e - k_dx
        a = (u - self._offset) / self._half
        actions = np.clip(a, -1.0, 1.0).astype(np.float32)
        return (actions[0] if single else actions), state

    def __call__(self, observation: NDArray[np.floating]) -> NDArray[np.float32]:
        return self.predict(observation)[0]

    def __getstate__(self) -> dict[str, Any]:
        return {"config": self.config, "q": self.q, "r": self.r}

    def __setstate__(self, d: dict[str, Any]) -> None:
        self.config, self.q, self.r = d["config"], d["q"], d["r"]
        self._design()
