"""The single-state RMP model for control research, named as in the paper.

Every function takes optional ``params``, ``gains``, ``targets`` (dicts, merged into the
paper's values) and ``model`` (``"full"``, ``"fixed_masses"`` or ``"two_dof_ankle"``);
the computation is the Rust core's, bit for bit the one the environments step.

Example::

    from rmp_gym import physics
    x = physics.paper_initial_state()
    f_l, tau_l, u_s = physics.theorem1(x)
    x1 = physics.step(x, (f_l, tau_l, u_s), dt=1e-3)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rmp_gym import _rmp_gym
from rmp_gym.config import dumps, make_gains, make_params, make_targets

__all__ = [
    "State",
    "centroidal_inertia",
    "closed_loop",
    "com",
    "derivative",
    "energy",
    "jacobian",
    "lyapunov",
    "lyapunov_rate",
    "paper_initial_state",
    "paper_scenario",
    "power",
    "project_onto_joint",
    "step",
    "theorem1",
    "tilt_deg",
]

Params = dict[str, Any] | None


@dataclass
class State:
    """The RMP state ``(ρ, ρ̇, R_L, Ω_L, R_PL, Ω_PL, s, ṡ)``; ``Ω_L`` in {L}, ``Ω_PL``
    and ``s`` in {P}. ``to_array`` gives the flat 32-value layout of the core."""

    rho: float
    rho_dot: float = 0.0
    r_l: NDArray[np.float64] = field(default_factory=lambda: np.diag([-1.0, 1.0, -1.0]))
    omega_l: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    r_pl: NDArray[np.float64] = field(default_factory=lambda: np.eye(3))
    omega_pl: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    s: NDArray[np.float64] = field(default_factory=lambda: np.array([0.0735, 0.0525, 0.0588]))
    s_dot: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))

    def to_array(self) -> NDArray[np.float64]:
        """Flat layout: ``ρ, ρ̇, R_L (row-major), Ω_L, R_PL (row-major), Ω_PL, s, ṡ``.
        Each field must hold real numbers of its shape (``TypeError``/``ValueError``
        naming it: a string, a bool or a complex value is not converted)."""
        parts = [
            real_array(getattr(self, name), f"state.{name}", shape)
            for name, shape in _FIELD_SHAPES.items()
        ]
        return np.concatenate([p.reshape(-1) for p in parts])

    @classmethod
    def from_array(cls, a: ArrayLike) -> State:
        """Inverse of :meth:`to_array`."""
        v = real_array(a, "state")
        if v.shape != (32,):
            raise ValueError(f"state: expected 32 values, got shape {v.shape}")
        return cls(
            rho=float(v[0]),
            rho_dot=float(v[1]),
            r_l=v[2:11].reshape(3, 3).copy(),
            omega_l=v[11:14].copy(),
            r_pl=v[14:23].reshape(3, 3).copy(),
            omega_pl=v[23:26].copy(),
            s=v[26:29].copy(),
            s_dot=v[29:32].copy(),
        )

    @property
    def gamma_l(self) -> NDArray[np.float64]:
        """``Γ_L = R_Lᵀ e3``: gravity seen in the leg frame."""
        return np.asarray(self.r_l)[2, :].copy()

    @property
    def omega_p(self) -> NDArray[np.float64]:
        """``Ω_P = Ω_PL + R_PLᵀ Ω_L`` (eq. 4)."""
        return np.asarray(self.omega_pl) + np.asarray(self.r_pl).T @ np.asarray(self.omega_l)


StateLike = State | ArrayLike

_FIELD_SHAPES: dict[str, tuple[int, ...]] = {
    "rho": (),
    "rho_dot": (),
    "r_l": (3, 3),
    "omega_l": (3,),
    "r_pl": (3, 3),
    "omega_pl": (3,),
    "s": (3,),
    "s_dot": (3,),
}


def real_array(value: Any, field: str, shape: tuple[int, ...] | None = None) -> NDArray[np.float64]:
    """``value`` as float64 if it holds real numbers (ints or floats, not bools, strings,
    complex numbers or objects): ``TypeError`` naming ``field`` otherwise, and
    ``ValueError`` if its size does not fit ``shape`` (a ``(3, 3)`` field may be given as
    9 values)."""
    a = np.asarray(value)
    if a.dtype.kind not in "fiu":
        raise TypeError(f"{field}: expected real numbers, got {a.dtype} ({value!r:.60})")
    a = np.array(a, dtype=np.float64)
    if shape is not None:
        if a.size != int(np.prod(shape)) or (shape == () and a.ndim != 0):
            raise ValueError(f"{field}: expected shape {shape}, got {a.shape}")
        a = a.reshape(shape)
    return a


def as_state_array(state: StateLike | dict[str, Any]) -> NDArray[np.float64]:
    """A state as the core's contiguous 32 × float64 array (validating the shape and
    that it holds real numbers: nothing is parsed from strings or cut from complex
    values)."""
    if isinstance(state, State):
        return state.to_array()
    if isinstance(state, dict):
        unknown = set(state) - set(State.__dataclass_fields__)
        if unknown:
            raise ValueError(
                f"state: unknown field(s) {sorted(unknown)}, "
                f"expected {list(State.__dataclass_fields__)}"
            )
        if "rho" not in state:
            raise ValueError("state: missing field 'rho'")
        return State(**state).to_array()
    a = real_array(state, "state")
    if a.shape != (32,):
        raise ValueError(f"state: expected a State or 32 values, got shape {a.shape}")
    return np.ascontiguousarray(a)


def _input(u: Any) -> NDArray[np.float64]:
    if isinstance(u, tuple) and len(u) == 3:
        f_l, tau_l, u_s = u
        u = np.concatenate(
            [
                real_array(f_l, "input.f_l", ()).reshape(1),
                real_array(tau_l, "input.tau_l", (3,)),
                real_array(u_s, "input.u_s", (3,)),
            ]
        )
    a = np.ascontiguousarray(real_array(u, "input"))
    if a.shape != (7,):
        raise ValueError(f"input: expected (f_l, tau_l, u_s) or 7 values, got shape {a.shape}")
    return a


def _p(params: Params) -> str | None:
    return None if params is None else dumps(make_params(params))


def _g(gains: Params) -> str | None:
    return None if gains is None else dumps(make_gains(gains))


def _t(targets: Params, params: Params) -> str | None:
    return None if targets is None else dumps(make_targets(targets, params))


def paper_initial_state() -> State:
    """Section 5's initial state (``R_L(0)`` projected onto SO(3), ``Φ(0) = 48.6°``)."""
    return State.from_array(_rmp_gym.paper_initial_state())


def derivative(
    state: StateLike,
    f_l: float,
    tau_l: ArrayLike,
    u_s: ArrayLike,
    *,
    params: Params = None,
    model: str | None = None,
) -> tuple[State, NDArray[np.float64]]:
    """The time derivative (eqs. 1–12) as a :class:`State` of rates (``Ṙ = R Ω^×``),
    and the two-DOF ankle's constraint torque (zero for the other models)."""
    dx, torque = _rmp_gym.derivative(
        as_state_array(state), _input((f_l, tau_l, u_s)), _p(params), model
    )
    return State.from_array(dx), torque


def step(
    state: StateLike,
    input: Any,
    dt: float,
    *,
    params: Params = None,
    model: str | None = None,
    integrator: str | None = None,
    substeps: int = 1,
) -> State:
    """Advance by ``dt`` under the held ``input`` (``(f_l, tau_l, u_s)`` or 7 values), in
    ``substeps`` RKMK4 steps (or ``integrator="rk4"``)."""
    if int(substeps) < 1:
        raise ValueError(f"substeps: must be at least 1, got {substeps}")
    x = _rmp_gym.step(
        as_state_array(state), _input(input), dt, _p(params), model, integrator, substeps
    )
    return State.from_array(x)


def project_onto_joint(
    state: StateLike, *, params: Params = None, model: str | None = None
) -> State:
    """The state put back onto the model's joints, as the environments do after every
    control step. The two-DOF ankle's joint is held by the equations at the acceleration
    level only, so RKMK4's truncation error lets ``R_L`` drift off the Cardan family
    (``(R_L)₁₂ ≠ 0``) and ``Ω_L`` off the allowed rates (``nᵀ Ω_L ≠ 0``) by about 1e-10 a
    step; this sets ``R_L`` to the attitude of its own Cardan angles and removes
    ``nᵀ Ω_L`` by the ankle impulse that is smallest in the leg's kinetic energy, which
    leaves the PMA's inertial rate unchanged. The other models' states come back as
    they are."""
    return State.from_array(_rmp_gym.project_onto_joint(as_state_array(state), _p(params), model))


def energy(state: StateLike, *, params: Params = None) -> float:
    """``E = T + V_grav`` from the Lagrangian (8)."""
    return _rmp_gym.energy(as_state_array(state), _p(params))


def power(
    state: StateLike, input: Any, *, params: Params = None, model: str | None = None
) -> float:
    """``f_L ρ̇ + τ_Lᵀ Ω_L + u_sᵀ ṡ − Ω_PLᵀ D Ω_PL``, which equals ``dE/dt``."""
    return _rmp_gym.power(as_state_array(state), _input(input), _p(params), model)


def lyapunov(
    state: StateLike, *, params: Params = None, gains: Params = None, targets: Params = None
) -> float:
    """Theorem 1's Morse–Lyapunov function ``V = V_L + V_P`` (eqs. 32, 34)."""
    return _rmp_gym.lyapunov(as_state_array(state), _p(params), _g(gains), _t(targets, params))


def lyapunov_rate(state: StateLike, *, params: Params = None, gains: Params = None) -> float:
    """Eq. (39): ``−(γρ̇² + Ω_Lᵀ L_Ω Ω_L + Ω_PLᵀ D Ω_PL + ṡᵀ G ṡ)``."""
    return _rmp_gym.lyapunov_rate(as_state_array(state), _p(params), _g(gains))


def theorem1(
    state: StateLike, *, params: Params = None, gains: Params = None, targets: Params = None
) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    """Theorem 1's law (eqs. 28–30): ``(f_l, tau_l, u_s)``."""
    return _rmp_gym.theorem1(as_state_array(state), _p(params), _g(gains), _t(targets, params))


def tilt_deg(state: StateLike) -> float:
    """Tilt of the leg from upright, ``arccos(−e3ᵀ Γ_L)``, in degrees."""
    return _rmp_gym.tilt_deg(as_state_array(state))


def jacobian(
    state: StateLike, input: Any, *, params: Params = None, model: str | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The linearisation ``(A, B)`` (20 × 20, 20 × 7) in local coordinates
    ``(δρ, δρ̇, Θ_L, δΩ_L, Θ_PL, δΩ_PL, δs, δṡ)``, by central differences."""
    return _rmp_gym.jacobian(as_state_array(state), _input(input), _p(params), model)


def closed_loop(
    state: StateLike | None = None,
    *,
    params: Params = None,
    gains: Params = None,
    targets: Params = None,
    duration: float = 120.0,
    h: float = 1e-3,
    record_every: float = 0.01,
    model: str | None = None,
    integrator: str | None = None,
) -> dict[str, NDArray[np.float64]]:
    """Theorem 1's closed loop, recorded: ``t``, ``states`` (T × 32), ``inputs`` (T × 7),
    ``lyapunov``, ``energy``."""
    x0 = None if state is None else as_state_array(state)
    return _rmp_gym.closed_loop(
        x0,
        _p(params),
        _g(gains),
        _t(targets, params),
        duration,
        h,
        record_every,
        model,
        integrator,
    )


def paper_scenario(**kwargs: Any) -> dict[str, NDArray[np.float64]]:
    """Section 5: the paper's start, gains and 120 s at 1 ms, recorded at 100 Hz."""
    return closed_loop(None, **kwargs)


def com(state: StateLike, *, params: Params = None) -> NDArray[np.float64]:
    """The centre of mass ``b = ρ R_L e3`` in {I}, relative to the CoP (eq. 3); ``e3``
    points down, so upright puts it at ``(0, 0, −ρ)``."""
    return _rmp_gym.com(as_state_array(state), _p(params))


def centroidal_inertia(state: StateLike, *, params: Params = None) -> NDArray[np.float64]:
    """The whole RMP's centroidal (composite rigid body, "locked") inertia about its CoM,
    in {I}, 3 × 3: ``R_L J_L0 R_Lᵀ + R_P J_P(s) R_Pᵀ``, ``R_P = R_L R_PL``, ``J_P(s) =
    J_P0 + K_P(s)`` (from the Lagrangian (8): with the hip and the tracks locked, the
    kinetic energy is ``½ m |ḃ|² + ½ ωᵀ I_c ω``)."""
    return _rmp_gym.centroidal_inertia(as_state_array(state), _p(params))
