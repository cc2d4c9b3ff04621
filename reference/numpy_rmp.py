"""A plain numpy implementation of the RMP, batched over N envs: the peer that the
Rust core is timed against (issue "Throughput").

This is the reference a user would otherwise write: the equations of Proposition 1
(with the errata of ``NOTES.md``) vectorised with broadcasting, ``einsum`` and batched
``np.linalg.solve``, and the RKMK4 integrator of ``rmp_core/src/integrator.rs``, with no
Python loop over envs. It mirrors the core's arithmetic closely enough to agree with
``rmp_gym.physics`` to round-off (``tests/test_numpy_reference.py``), but makes no
attempt to be fast beyond what whole-array numpy gives.

Conventions (``NOTES.md``): ``e3`` points along gravity; ``Γ_L = R_Lᵀ e3`` is the third
row of ``R_L``; ``Ω_L`` is in {L}, ``Ω_PL`` and ``s`` in {P}; ``Ṙ = R Ω^×`` (eqs. 1, 2).

A batch of states is a :class:`BatchState` of arrays ``rho (N,)``, ``rho_dot (N,)``,
``r_l (N,3,3)``, ``omega_l (N,3)``, ``r_pl (N,3,3)``, ``omega_pl (N,3)``, ``s (N,3)``,
``s_dot (N,3)``; :func:`from_flat` / :func:`to_flat` convert from / to the core's flat
``(N, 32)`` layout (``ρ, ρ̇, R_L`` row-major, ``Ω_L, R_PL`` row-major, ``Ω_PL, s, ṡ``).

Example::

    import numpy as np
    from rmp_gym import RMPBalanceVectorEnv
    from reference.numpy_rmp import NumpyRMPBatch

    venv = RMPBalanceVectorEnv(num_envs=256)
    venv.reset(seed=0)
    batch = NumpyRMPBatch()
    batch.reset(venv.states())
    batch.step(np.zeros((256, 7), dtype=np.float32))
    flat = batch.states()  # (256, 32)
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "ActionLimits",
    "BatchState",
    "Derivative",
    "Inputs",
    "NumpyRMPBatch",
    "Params",
    "action_limits_from_dict",
    "actions_to_inputs",
    "default_action_limits",
    "default_params",
    "derivative",
    "derivative_to_flat",
    "dexp_inv",
    "energy",
    "from_flat",
    "hat",
    "params_from_dict",
    "rkmk4_step",
    "so3_exp",
    "step",
    "to_flat",
]

F64 = NDArray[np.float64]
STATE_DIM = 32
ACT_DIM = 7
MODELS = ("full", "fixed_masses")


# --------------------------------------------------------------------------- data


class Params(NamedTuple):
    """Physical parameters (Section 3.2.2) as floats and (3, 3) arrays."""

    m_l: float
    j_l0: F64
    m_p: float
    j_p0: F64
    d: F64
    g: float

    @property
    def m(self) -> float:
        """Total mass ``m = 6 m_p + m_L`` (``m_p`` is each proof mass, NOTES.md)."""
        return 6.0 * self.m_p + self.m_l


class ActionLimits(NamedTuple):
    """``f_L ∈ [f_min, f_max]``, ``|τ_L,i| ≤ τ_max,i``, ``|u_s,i| ≤ u_max,i``."""

    f_l: tuple[float, float]
    tau_l: F64
    u_s: F64


class BatchState(NamedTuple):
    """N states ``(ρ, ρ̇, R_L, Ω_L, R_PL, Ω_PL, s, ṡ)``."""

    rho: F64
    rho_dot: F64
    r_l: F64
    omega_l: F64
    r_pl: F64
    omega_pl: F64
    s: F64
    s_dot: F64


class Inputs(NamedTuple):
    """N inputs of Proposition 1: ``f_L (N,)``, ``τ_L (N,3)`` in {L}, ``u_s (N,3)`` in {P}."""

    f_l: F64
    tau_l: F64
    u_s: F64


class Derivative(NamedTuple):
    """The state derivative, split as in ``rmp_core::model::Derivative``: the rates
    that move the rotations (``Ṙ_L = R_L Ω_L^×``, ``Ṙ_PL = R_PL Ω_PL^×``) are kept as
    body rates; :func:`derivative_to_flat` gives the flat ``Ṙ`` layout."""

    rho_dot: F64
    rho_ddot: F64
    omega_l: F64
    omega_l_dot: F64
    omega_pl: F64
    omega_pl_dot: F64
    s_dot: F64
    s_ddot: F64


def params_from_dict(p: dict[str, Any]) -> Params:
    """Params from the core's serde dict (``rmp_gym.Params().to_dict()``; matrices row-major)."""

    def mat(key: str) -> F64:
        return np.array(p[key], dtype=np.float64).reshape(3, 3)

    return Params(
        m_l=float(p["m_l"]),
        j_l0=mat("j_l0"),
        m_p=float(p["m_p"]),
        j_p0=mat("j_p0"),
        d=mat("d"),
        g=float(p["g"]),
    )


def default_params(**overrides: Any) -> Params:
    """The core's default parameters (the paper's Section 5), read from ``rmp_gym``."""
    import rmp_gym

    return params_from_dict(rmp_gym.Params(**overrides).to_dict())


def action_limits_from_dict(a: dict[str, Any]) -> ActionLimits:
    """Limits from the config's ``"action"`` dict."""
    f0, f1 = a["f_l"]
    return ActionLimits(
        f_l=(float(f0), float(f1)),
        tau_l=np.array(a["tau_l"], dtype=np.float64),
        u_s=np.array(a["u_s"], dtype=np.float64),
    )


def default_action_limits() -> ActionLimits:
    """The default task's actuator limits, read from ``rmp_gym``."""
    from rmp_gym import EnvConfig

    return action_limits_from_dict(EnvConfig().action)


def from_flat(flat: ArrayLike) -> BatchState:
    """A :class:`BatchState` from the flat ``(N, 32)`` layout (copies)."""
    x = np.array(flat, dtype=np.float64, ndmin=2)
    if x.ndim != 2 or x.shape[1] != STATE_DIM:
        raise ValueError(f"states: expected shape (N, {STATE_DIM}), got {x.shape}")
    n = x.shape[0]
    return BatchState(
        rho=x[:, 0].copy(),
        rho_dot=x[:, 1].copy(),
        r_l=x[:, 2:11].reshape(n, 3, 3).copy(),
        omega_l=x[:, 11:14].copy(),
        r_pl=x[:, 14:23].reshape(n, 3, 3).copy(),
        omega_pl=x[:, 23:26].copy(),
        s=x[:, 26:29].copy(),
        s_dot=x[:, 29:32].copy(),
    )


def to_flat(x: BatchState) -> F64:
    """The flat ``(N, 32)`` layout of a :class:`BatchState`."""
    n = x.rho.shape[0]
    return np.concatenate(
        [
            x.rho[:, None],
            x.rho_dot[:, None],
            x.r_l.reshape(n, 9),
            x.omega_l,
            x.r_pl.reshape(n, 9),
            x.omega_pl,
            x.s,
            x.s_dot,
        ],
        axis=1,
    )


# ------------------------------------------------------------------------ SO(3)


def hat(v: F64) -> F64:
    """``v ↦ v^×`` for ``v`` of shape (..., 3): ``v^× w = v × w``."""
    z = np.zeros_like(v[..., 0])
    x, y, w = v[..., 0], v[..., 1], v[..., 2]
    return np.stack(
        [
            np.stack([z, -w, y], axis=-1),
            np.stack([w, z, -x], axis=-1),
            np.stack([-y, x, z], axis=-1),
        ],
        axis=-2,
    )


#: Below this |θ|² the series are exact to round-off (rmp_core::math::SERIES_T2).
SERIES_T2 = 1e-2


def so3_exp(theta: F64) -> F64:
    """Rodrigues' formula ``exp(θ^×) = I + (sin t / t) θ^× + ((1 − cos t)/t²) (θ^×)²``,
    ``t = |θ|``, with Taylor series through t⁸ below ``t² = 0.01`` (as ``rmp_core::math``)."""
    t2 = np.einsum("ni,ni->n", theta, theta)
    small = t2 < SERIES_T2
    ts2 = np.where(small, 1.0, t2)  # 1.0: a placeholder, so that nothing divides by 0
    t = np.sqrt(ts2)
    a_series = 1.0 - t2 * (1 / 6) * (
        1.0 - t2 * (1 / 20) * (1.0 - t2 * (1 / 42) * (1.0 - t2 * (1 / 72)))
    )
    b_series = 0.5 * (
        1.0 - t2 * (1 / 12) * (1.0 - t2 * (1 / 30) * (1.0 - t2 * (1 / 56) * (1.0 - t2 * (1 / 90))))
    )
    a = np.where(small, a_series, np.sin(t) / t)
    b = np.where(small, b_series, (1.0 - np.cos(t)) / ts2)
    k = hat(theta)
    return np.eye(3) + k * a[:, None, None] + (k @ k) * b[:, None, None]


def dexp_inv(theta: F64, omega: F64) -> F64:
    """Inverse right-trivialised differential of ``exp``:
    ``Ω + ½ θ×Ω + c(|θ|) θ×(θ×Ω)``, ``c(t) = 1/t² − (1 + cos t)/(2 t sin t)``,
    with its Taylor series through t⁶ below ``t² = 0.01``."""
    t2 = np.einsum("ni,ni->n", theta, theta)
    small = t2 < SERIES_T2
    ts2 = np.where(small, 1.0, t2)
    t = np.sqrt(ts2)
    c = np.where(
        small,
        1.0 / 12.0 + t2 * (1.0 / 720.0 + t2 * (1.0 / 30240.0 + t2 * (1.0 / 1209600.0))),
        1.0 / ts2 - (1.0 + np.cos(t)) / (2.0 * t * np.sin(t)),
    )
    tw = np.cross(theta, omega)
    return omega + tw * 0.5 + np.cross(theta, tw) * c[:, None]


# ---------------------------------------------------------------- equations of motion


# (v @ _PAIR)_i = Σ_{j ≠ i} v_j: the diagonals of K_P (eq. 5), N and L (eq. 12).
_PAIR = np.array([[0.0, 1.0, 1.0], [1.0, 0.0, 1.0], [1.0, 1.0, 0.0]])


def _matvec(a: F64, v: F64) -> F64:
    """``A v`` for a batch ``A (N,3,3)`` or a single ``A (3,3)`` and ``v (N,3)``."""
    return np.einsum("...ij,...j->...i", a, v)


def _tmatvec(a: F64, v: F64) -> F64:
    """``Aᵀ v`` for ``A (N,3,3)``, ``v (N,3)``."""
    return np.einsum("nji,nj->ni", a, v)


def _solve(a: F64, b: F64) -> F64:
    """Batched ``A x = b`` (numpy ≥ 2 wants ``b`` as a stack of columns)."""
    return np.asarray(np.linalg.solve(a, b[..., None])[..., 0], dtype=np.float64)


def derivative(
    state: BatchState,
    f_l: ArrayLike,
    tau_l: ArrayLike,
    u_s: ArrayLike,
    params: Params,
    model: str = "full",
) -> Derivative:
    """The time derivative of N states under held inputs: Proposition 1 (eqs. 1–12,
    with NOTES.md errata 1–3) for ``model="full"``; Corollary 1 (eqs. 24–27: ``ṡ = 0``,
    ``u_s`` ignored) for ``model="fixed_masses"``."""
    if model not in MODELS:
        raise ValueError(f"model: expected one of {MODELS}, got {model!r}")
    p = params
    m = p.m
    f_l = np.asarray(f_l, dtype=np.float64)
    tau_l = np.asarray(tau_l, dtype=np.float64)
    u_s = np.asarray(u_s, dtype=np.float64)
    rho, rho_dot, w = state.rho, state.rho_dot, state.omega_l
    gamma = state.r_l[:, 2, :]  # Γ_L = R_Lᵀ e3, the third row of R_L
    s = state.s
    s_dot = np.zeros_like(state.s_dot) if model == "fixed_masses" else state.s_dot

    # Eq. (9): m ρ̈ = −m ρ Ω_Lᵀ (e3^×)² Ω_L + m g e3ᵀ Γ_L + f_L, (e3^×)² = −diag(1, 1, 0).
    rho_ddot = rho * (w[:, 0] ** 2 + w[:, 1] ** 2) + p.g * gamma[:, 2] + f_l / m

    # Hip damping τ_D = −D Ω_PL in {P}; the leg feels −R_PL τ_D (Proposition 1).
    tau_d = -_matvec(p.d, state.omega_pl)

    # Eq. (8): J_L(ρ) = J_L0 − m ρ² (e3^×)² = J_L0 + m ρ² diag(1, 1, 0).
    j_l = np.broadcast_to(p.j_l0, (rho.shape[0], 3, 3)).copy()
    mr2 = m * rho * rho
    j_l[:, 0, 0] += mr2
    j_l[:, 1, 1] += mr2

    # Eq. (10): J_L Ω̇_L = J_L Ω_L × Ω_L + 2 m ρ ρ̇ (e3^×)² Ω_L + m g ρ e3 × Γ_L
    #                     − R_PL τ_D + τ_L.
    w_xy = w * np.array([1.0, 1.0, 0.0])  # −(e3^×)² Ω_L
    e3_x_gamma = np.stack([-gamma[:, 1], gamma[:, 0], np.zeros_like(rho)], axis=1)
    leg_rhs = (
        np.cross(_matvec(j_l, w), w)
        - w_xy * (2.0 * m * rho * rho_dot)[:, None]
        + e3_x_gamma * (m * p.g * rho)[:, None]
        - _matvec(state.r_pl, tau_d)
    )
    omega_l_dot = _solve(j_l, leg_rhs + tau_l)

    # Eq. (4): Ω_P = Ω_PL + R_PLᵀ Ω_L.
    r_pl_t_w = _tmatvec(state.r_pl, w)
    omega_p = state.omega_pl + r_pl_t_w

    # Eqs. (5), (8): J_P(s) = J_P0 + K_P(s), K_P = 2 m_p diag(s2² + s3², s1² + s3², s1² + s2²)
    # (NOTES.md, erratum 2); N = dK_P/dt = 4 m_p diag(s2ṡ2 + s3ṡ3, s1ṡ1 + s3ṡ3, s1ṡ1 + s2ṡ2).
    q = (2.0 * p.m_p) * s * s
    j_p = p.j_p0 + (q @ _PAIR)[:, :, None] * np.eye(3)
    n_diag = ((4.0 * p.m_p) * s * s_dot) @ _PAIR

    # Eq. (11): J_P Ω̇_P = J_P Ω_P × Ω_P − N(s, ṡ) Ω_P + τ_D.
    omega_p_dot = _solve(j_p, np.cross(_matvec(j_p, omega_p), omega_p) - n_diag * omega_p + tau_d)

    # Differentiate eq. (4) (NOTES.md, erratum 3; d/dt R_PLᵀ = −Ω_PL^× R_PLᵀ):
    # Ω̇_PL = Ω̇_P − R_PLᵀ Ω̇_L + Ω_PL × (R_PLᵀ Ω_L).
    omega_pl_dot = (
        omega_p_dot - _tmatvec(state.r_pl, omega_l_dot) + np.cross(state.omega_pl, r_pl_t_w)
    )

    # Eq. (12), an acceleration equation (NOTES.md, erratum 1): 2 m_p s̈ = L(s, Ω_P) + u_s,
    # L = 2 m_p (s1 (Ω2² + Ω3²), s2 (Ω3² + Ω1²), s3 (Ω1² + Ω2²)).
    if model == "fixed_masses":
        s_ddot = np.zeros_like(s)
    else:
        s_ddot = s * ((omega_p * omega_p) @ _PAIR) + u_s / (2.0 * p.m_p)

    return Derivative(
        rho_dot=rho_dot.copy(),
        rho_ddot=rho_ddot,
        omega_l=w.copy(),
        omega_l_dot=omega_l_dot,
        omega_pl=state.omega_pl.copy(),
        omega_pl_dot=omega_pl_dot,
        s_dot=s_dot.copy(),
        s_ddot=s_ddot,
    )


def derivative_to_flat(state: BatchState, d: Derivative) -> F64:
    """The derivative in the flat ``(N, 32)`` layout of ``rmp_gym.physics.derivative``:
    ``Ṙ_L = R_L Ω_L^×`` and ``Ṙ_PL = R_PL Ω_PL^×`` (eqs. 1, 2) in the rotation slots."""
    return to_flat(
        BatchState(
            rho=d.rho_dot,
            rho_dot=d.rho_ddot,
            r_l=state.r_l @ hat(d.omega_l),
            omega_l=d.omega_l_dot,
            r_pl=state.r_pl @ hat(d.omega_pl),
            omega_pl=d.omega_pl_dot,
            s=d.s_dot,
            s_dot=d.s_ddot,
        )
    )


def energy(state: BatchState, params: Params) -> F64:
    """``E = T + V`` of the Lagrangian (8): ``T = ½ m ρ̇² + ½ Ω_Lᵀ J_L(ρ) Ω_L
    + ½ Ω_Pᵀ J_P(s) Ω_P + m_p ṡᵀ ṡ``, ``V = −m g ρ e3ᵀ Γ_L`` (eq. 7)."""
    p = params
    m = p.m
    rho, w = state.rho, state.omega_l
    mr2 = m * rho * rho
    j_l = p.j_l0 + mr2[:, None, None] * np.diag([1.0, 1.0, 0.0])
    omega_p = state.omega_pl + _tmatvec(state.r_pl, w)
    j_p = p.j_p0 + (((2.0 * p.m_p) * state.s**2) @ _PAIR)[:, :, None] * np.eye(3)
    kinetic = (
        0.5 * m * state.rho_dot**2
        + 0.5 * np.einsum("ni,ni->n", w, _matvec(j_l, w))
        + 0.5 * np.einsum("ni,ni->n", omega_p, _matvec(j_p, omega_p))
        + p.m_p * np.einsum("ni,ni->n", state.s_dot, state.s_dot)
    )
    potential = -m * p.g * rho * state.r_l[:, 2, 2]
    return kinetic + potential


# ------------------------------------------------------------------------ RKMK4

# A tangent increment is a BatchState-shaped tuple with the rotation slots holding
# Lie-algebra vectors Θ (N, 3) instead of matrices.


def _stage_rate(d: Derivative, offset: BatchState | None) -> BatchState:
    """The Lie-algebra rate of a stage: rotation rates corrected by ``dexp⁻¹`` at the
    stage's offset ``Θ`` (none for the first stage)."""
    if offset is None:
        th_l, th_pl = d.omega_l, d.omega_pl
    else:
        th_l, th_pl = dexp_inv(offset.r_l, d.omega_l), dexp_inv(offset.r_pl, d.omega_pl)
    return BatchState(
        d.rho_dot, d.rho_ddot, th_l, d.omega_l_dot, th_pl, d.omega_pl_dot, d.s_dot, d.s_ddot
    )


def _scale(k: BatchState, c: float) -> BatchState:
    return BatchState(*(v * c for v in k))


def _add(a: BatchState, b: BatchState) -> BatchState:
    return BatchState(*(u + v for u, v in zip(a, b, strict=True)))


def _retract(y: BatchState, t: BatchState) -> BatchState:
    """``y ⊕ Θ``: rotations by ``R exp(Θ^×)``, everything else by addition."""
    return BatchState(
        rho=y.rho + t.rho,
        rho_dot=y.rho_dot + t.rho_dot,
        r_l=y.r_l @ so3_exp(t.r_l),
        omega_l=y.omega_l + t.omega_l,
        r_pl=y.r_pl @ so3_exp(t.r_pl),
        omega_pl=y.omega_pl + t.omega_pl,
        s=y.s + t.s,
        s_dot=y.s_dot + t.s_dot,
    )


def rkmk4_step(
    state: BatchState, inputs: Inputs, h: float, params: Params, model: str = "full"
) -> BatchState:
    """One Runge–Kutta–Munthe-Kaas step of order 4 and size ``h`` under inputs held
    over the step: stages in the Lie algebra with ``dexp⁻¹``-corrected rates, classical
    RK4 weights, each rotation advanced as ``R exp(Θ^×)`` (stays on SO(3))."""

    def rate(x: BatchState, offset: BatchState | None) -> BatchState:
        return _stage_rate(derivative(x, *inputs, params, model), offset)

    k1 = rate(state, None)
    o2 = _scale(k1, 0.5 * h)
    k2 = rate(_retract(state, o2), o2)
    o3 = _scale(k2, 0.5 * h)
    k3 = rate(_retract(state, o3), o3)
    o4 = _scale(k3, h)
    k4 = rate(_retract(state, o4), o4)
    incr = _scale(_add(_add(k1, _scale(_add(k2, k3), 2.0)), k4), h / 6.0)
    return _retract(state, incr)


# ---------------------------------------------------------------- env step


def actions_to_inputs(actions: ArrayLike, limits: ActionLimits) -> Inputs:
    """Actions in ``[-1, 1]^7`` to inputs as ``rmp_core/src/env/action.rs``: clip in
    float32, then in float64 ``f_L = f_min + ½ (a0 + 1)(f_max − f_min)``,
    ``τ_L,i = a_i τ_max,i``, ``u_s,i = a_{3+i} u_max,i``."""
    a32 = np.asarray(actions, dtype=np.float32).reshape(-1, ACT_DIM)
    a = np.clip(a32, np.float32(-1.0), np.float32(1.0)).astype(np.float64)
    f0, f1 = limits.f_l
    return Inputs(
        f_l=f0 + 0.5 * (a[:, 0] + 1.0) * (f1 - f0),
        tau_l=a[:, 1:4] * limits.tau_l,
        u_s=a[:, 4:7] * limits.u_s,
    )


def step(
    state: BatchState,
    actions: ArrayLike,
    params: Params,
    action_limits: ActionLimits,
    dt: float = 0.02,
    substeps: int = 2,
    model: str = "full",
) -> BatchState:
    """One control step of the env's physics: the actions' inputs held over ``dt``, in
    ``substeps`` RKMK4 steps of ``h = dt / substeps`` (no pushes, nominal parameters;
    the env's termination, reward and observation are not part of this peer)."""
    u = actions_to_inputs(actions, action_limits)
    h = dt / substeps
    x = state
    for _ in range(substeps):  # over substeps, not over envs
        x = rkmk4_step(x, u, h, params, model)
    return x


class NumpyRMPBatch:
    """N RMPs stepped together in numpy: reset from flat states, step with actions."""

    def __init__(
        self,
        params: Params | None = None,
        action_limits: ActionLimits | None = None,
        dt: float = 0.02,
        substeps: int = 2,
        model: str = "full",
    ) -> None:
        if model not in MODELS:
            raise ValueError(f"model: expected one of {MODELS}, got {model!r}")
        self.params = default_params() if params is None else params
        self.action_limits = default_action_limits() if action_limits is None else action_limits
        self.dt, self.substeps, self.model = float(dt), int(substeps), model
        self.state: BatchState | None = None

    @property
    def num_envs(self) -> int:
        return 0 if self.state is None else int(self.state.rho.shape[0])

    def reset(self, flat_states: ArrayLike) -> F64:
        """Start from the given ``(N, 32)`` states; returns them as stored."""
        self.state = from_flat(flat_states)
        return self.states()

    def step(self, actions: ArrayLike) -> BatchState:
        """Advance every env by one control step under its row of ``actions (N, 7)``."""
        if self.state is None:
            raise RuntimeError("reset before step")
        self.state = step(
            self.state, actions, self.params, self.action_limits, self.dt, self.substeps, self.model
        )
        return self.state

    def states(self) -> F64:
        """Current states, ``(N, 32)``."""
        if self.state is None:
            raise RuntimeError("reset before states")
        return to_flat(self.state)
