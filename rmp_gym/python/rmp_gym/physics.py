"""The RMP model for control research, named as in the paper.

Every function takes optional ``params``, ``gains``, ``targets`` (typed objects,
:class:`rmp_gym.Params`, :class:`rmp_gym.Gains`, :class:`rmp_gym.Targets`, used as they
are, or dicts, merged into the paper's values in Rust, once per call: the same bits
either way) and ``model`` (``"full"``, ``"fixed_masses"`` or ``"two_dof_ankle"``); the
computation is the Rust core's, bit for bit the one the environments step. Targets are
checked against the limits of the parameters they are used with.

Every function of a state also takes a batch: an ``(N, 32)`` array of flat states (as
``env.states()`` returns), and then answers with arrays whose first axis is ``N`` (a
batch of states in, arrays out, never ``State`` objects), with one input for every row
or one row of inputs per state. One Rust call computes the whole batch, with the
parameters read once, each row checked as a single state is (``ValueError`` naming
``state[i]``); the single state and the batch are the same entry of the core, so a row
of a batch has the bits of the same state alone.

Example::

    from rmp_gym import physics
    x = physics.paper_initial_state()
    f_l, tau_l, u_s = physics.theorem1(x)
    x1 = physics.step(x, (f_l, tau_l, u_s), dt=1e-3)
    physics.classify_equilibrium(x1)  # "not_equilibrium"
    physics.proposition2_rates()  # m g ρ_e / J_L,ii: the upright's divergence rates²
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from rmp_gym import _rmp_gym
from rmp_gym._rmp_gym import EnvConfig, Gains, Params, Targets

__all__ = [
    "STATE_SLICES",
    "State",
    "actions_to_inputs",
    "centroidal_inertia",
    "classify_equilibrium",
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
    "proposition2_rates",
    "step",
    "theorem1",
    "tilt_deg",
]

ParamsLike = Params | Mapping[str, Any] | None
"""Parameters as a :class:`~rmp_gym.Params` or a dict of overrides (``None``: the paper's)."""
GainsLike = Gains | Mapping[str, Any] | None
"""Gains as a :class:`~rmp_gym.Gains` or a dict of overrides (``None``: the paper's)."""
TargetsLike = Targets | Mapping[str, Any] | None
"""Targets as a :class:`~rmp_gym.Targets` or a dict of overrides (``None``: the paper's)."""

_TARGETS = Targets().to_dict()
"""The core's default targets: a ``State``'s attitude and proof-mass positions default to
them (upright, ``R_L = e2``, with the masses at ``s_e``)."""


@dataclass
class State:
    """The RMP state ``(ρ, ρ̇, R_L, Ω_L, R_PL, Ω_PL, s, ṡ)``; ``Ω_L`` in {L}, ``Ω_PL``
    and ``s`` in {P}. ``to_array`` gives the flat 32-value layout of the core. Every field
    but ``rho`` defaults to the core's target at rest: ``r_l`` the upright ``e2``, ``r_pl``
    the identity, ``s`` the masses' ``s_e``, the rates zero."""

    rho: float
    rho_dot: float = 0.0
    r_l: NDArray[np.float64] = field(default_factory=lambda: np.array(_TARGETS["e2"]))
    omega_l: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    r_pl: NDArray[np.float64] = field(default_factory=lambda: np.eye(3))
    omega_pl: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))
    s: NDArray[np.float64] = field(default_factory=lambda: np.array(_TARGETS["s_e"]))
    s_dot: NDArray[np.float64] = field(default_factory=lambda: np.zeros(3))

    def to_array(self) -> NDArray[np.float64]:
        """The core's flat layout (:data:`STATE_SLICES`): ``ρ, ρ̇, R_L (row-major), Ω_L,
        R_PL (row-major), Ω_PL, s, ṡ``. Each field must hold real numbers of its shape
        (``TypeError``/``ValueError`` naming it: a string, a bool or a complex value is
        not converted)."""
        out = np.empty(_rmp_gym.STATE_LEN)
        for name, shape in _FIELD_SHAPES.items():
            value = real_array(getattr(self, name), f"state.{name}", shape)
            out[STATE_SLICES[name]] = value.reshape(-1)
        return out

    @classmethod
    def from_array(cls, a: ArrayLike) -> State:
        """Inverse of :meth:`to_array`."""
        v = real_array(a, "state")
        if v.shape != (_rmp_gym.STATE_LEN,):
            raise ValueError(f"state: expected {_rmp_gym.STATE_LEN} values, got shape {v.shape}")
        fields: dict[str, Any] = {}
        for name, shape in _FIELD_SHAPES.items():
            part = v[STATE_SLICES[name]]
            fields[name] = float(part[0]) if shape == () else part.reshape(shape).copy()
        return cls(**fields)

    @property
    def gamma_l(self) -> NDArray[np.float64]:
        """``Γ_L = R_Lᵀ e3``: gravity seen in the leg frame."""
        return np.asarray(self.r_l)[2, :].copy()

    @property
    def omega_p(self) -> NDArray[np.float64]:
        """``Ω_P = Ω_PL + R_PLᵀ Ω_L`` (eq. 4)."""
        return np.asarray(self.omega_pl) + np.asarray(self.r_pl).T @ np.asarray(self.omega_l)


StateLike = State | ArrayLike

STATE_SLICES: dict[str, slice] = dict(_rmp_gym.STATE_SLICES)
"""Where each field of :class:`State` lies in the core's flat 32-value layout, in its
order: ``x[STATE_SLICES["r_l"]].reshape(3, 3)`` is ``R_L`` (row-major)."""
_FIELD_SHAPES: dict[str, tuple[int, ...]] = dict(_rmp_gym.STATE_SHAPES)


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


def as_states(state: Any) -> NDArray[np.float64]:
    """One state (a :class:`State`, a dict of its fields, or 32 values) as the core's
    ``(32,)`` array, or a batch (any 2-D array-like of real numbers) as ``(N, 32)``; the
    core checks the shape (``ValueError`` naming ``state``)."""
    if isinstance(state, State | dict):
        return as_state_array(state)
    a = real_array(state, "state")
    return as_state_array(a) if a.ndim == 1 else a


def _component(value: Any, field: str, width: int, states: NDArray[np.float64]) -> Any:
    """One part of an ``(f_l, tau_l, u_s)`` input: ``width`` values (any shape of that
    size), or, for a batch of ``n`` states, one row of them per state (``(n, width)``;
    ``(n,)`` for ``f_l``)."""
    a = real_array(value, field)
    n = len(states) if states.ndim == 2 else None
    if n is not None and a.ndim >= 1 and a.shape[0] == n and a.size == n * width and n != 1:
        return a.reshape(n, width)  # one row per state
    if a.size == width:
        return a.reshape(width)
    rows = "" if n is None else f" or shape ({n}, {width})"
    raise ValueError(f"{field}: expected {width} values{rows}, got shape {a.shape}")


def _inputs(u: Any, states: NDArray[np.float64]) -> NDArray[np.float64]:
    """An input as ``(f_l, tau_l, u_s)`` or 7 values, held for every state of a batch, or
    one per state (``(N, 7)``, or its parts with a first axis ``N``)."""
    if isinstance(u, tuple) and len(u) == 3:
        parts = [
            _component(v, f"input.{name}", w, states)
            for v, name, w in zip(u, ("f_l", "tau_l", "u_s"), (1, 3, 3), strict=True)
        ]
        if any(p.ndim == 2 for p in parts):
            parts = [np.broadcast_to(p, (len(states), p.shape[-1])) for p in parts]
        return np.ascontiguousarray(np.concatenate(parts, axis=-1))
    return np.ascontiguousarray(real_array(u, "input"))


def paper_initial_state() -> State:
    """Section 5's initial state (``R_L(0)`` projected onto SO(3), ``Φ(0) = 48.6°``)."""
    return State.from_array(_rmp_gym.paper_initial_state())


def derivative(
    state: StateLike,
    f_l: float,
    tau_l: ArrayLike,
    u_s: ArrayLike,
    *,
    params: ParamsLike = None,
    model: str | None = None,
) -> tuple[State, NDArray[np.float64]]:
    """The time derivative (eqs. 1–12) as a :class:`State` of rates (``Ṙ = R Ω^×``),
    and the two-DOF ankle's constraint torque (zero for the other models). A batch
    gives ``(N, 32)`` rates and ``(N, 3)`` torques."""
    x = as_states(state)
    dx, torque = _rmp_gym.derivative(x, _inputs((f_l, tau_l, u_s), x), params, model)
    return (State.from_array(dx) if x.ndim == 1 else dx), torque  # type: ignore[return-value]


def step(
    state: StateLike,
    input: Any,
    dt: float,
    *,
    params: ParamsLike = None,
    model: str | None = None,
    integrator: str | None = None,
    substeps: int = 1,
) -> State:
    """Advance by ``dt`` under the held ``input`` (``(f_l, tau_l, u_s)`` or 7 values), in
    ``substeps`` RKMK4 steps (or ``integrator="rk4"``). A batch gives ``(N, 32)``."""
    if int(substeps) < 1:
        raise ValueError(f"substeps: must be at least 1, got {substeps}")
    x = as_states(state)
    out = _rmp_gym.step(x, _inputs(input, x), dt, params, model, integrator, substeps)
    return State.from_array(out) if x.ndim == 1 else out  # type: ignore[return-value]


def project_onto_joint(
    state: StateLike, *, params: ParamsLike = None, model: str | None = None
) -> State:
    """The state put back onto the model's joints, as the environments do after every
    control step. The two-DOF ankle's joint is held by the equations at the acceleration
    level only, so RKMK4's truncation error lets ``R_L`` drift off the Cardan family
    (``(R_L)₁₂ ≠ 0``) and ``Ω_L`` off the allowed rates (``nᵀ Ω_L ≠ 0``) by about 1e-10 a
    step; this sets ``R_L`` to the attitude of its own Cardan angles and removes
    ``nᵀ Ω_L`` by the ankle impulse that is smallest in the leg's kinetic energy, which
    leaves the PMA's inertial rate unchanged. The other models' states come back as
    they are. A batch gives ``(N, 32)``."""
    x = as_states(state)
    out = _rmp_gym.project_onto_joint(x, params, model)
    return State.from_array(out) if x.ndim == 1 else out  # type: ignore[return-value]


def energy(state: StateLike, *, params: ParamsLike = None) -> float:
    """``E = T + V_grav`` from the Lagrangian (8); ``(N,)`` for a batch."""
    return _rmp_gym.energy(as_states(state), params)  # type: ignore[no-any-return]


def power(
    state: StateLike, input: Any, *, params: ParamsLike = None, model: str | None = None
) -> float:
    """``f_L ρ̇ + τ_Lᵀ Ω_L + u_sᵀ ṡ − Ω_PLᵀ D Ω_PL``, which equals ``dE/dt``; ``(N,)``
    for a batch."""
    x = as_states(state)
    return _rmp_gym.power(x, _inputs(input, x), params, model)  # type: ignore[no-any-return]


def lyapunov(
    state: StateLike,
    *,
    params: ParamsLike = None,
    gains: GainsLike = None,
    targets: TargetsLike = None,
) -> float:
    """Theorem 1's Morse–Lyapunov function ``V = V_L + V_P`` (eqs. 32, 34); ``(N,)``
    for a batch."""
    return _rmp_gym.lyapunov(as_states(state), params, gains, targets)  # type: ignore[no-any-return]


def lyapunov_rate(state: StateLike, *, params: ParamsLike = None, gains: GainsLike = None) -> float:
    """Eq. (39): ``−(γρ̇² + Ω_Lᵀ L_Ω Ω_L + Ω_PLᵀ D Ω_PL + ṡᵀ G ṡ)``; ``(N,)`` for a
    batch."""
    return _rmp_gym.lyapunov_rate(as_states(state), params, gains)  # type: ignore[no-any-return]


def theorem1(
    state: StateLike,
    *,
    params: ParamsLike = None,
    gains: GainsLike = None,
    targets: TargetsLike = None,
) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    """Theorem 1's law (eqs. 28–30): ``(f_l, tau_l, u_s)``; for a batch ``(N,)``,
    ``(N, 3)``, ``(N, 3)``."""
    return _rmp_gym.theorem1(as_states(state), params, gains, targets)  # type: ignore[no-any-return]


def tilt_deg(state: StateLike) -> float:
    """Tilt of the leg from upright, ``arccos(−e3ᵀ Γ_L)``, in degrees; ``(N,)`` for a
    batch."""
    return _rmp_gym.tilt_deg(as_states(state))  # type: ignore[no-any-return]


def jacobian(
    state: StateLike, input: Any, *, params: ParamsLike = None, model: str | None = None
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The linearisation ``(A, B)`` (20 × 20, 20 × 7) in local coordinates
    ``(δρ, δρ̇, Θ_L, δΩ_L, Θ_PL, δΩ_PL, δs, δṡ)``, by central differences; for a
    batch ``(N, 20, 20)`` and ``(N, 20, 7)``."""
    x = as_states(state)
    return _rmp_gym.jacobian(x, _inputs(input, x), params, model)  # type: ignore[no-any-return]


def closed_loop(
    state: StateLike | None = None,
    *,
    params: ParamsLike = None,
    gains: GainsLike = None,
    targets: TargetsLike = None,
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
        params,
        gains,
        targets,
        duration,
        h,
        record_every,
        model,
        integrator,
    )


def paper_scenario(**kwargs: Any) -> dict[str, NDArray[np.float64]]:
    """Section 5: the paper's start, gains and 120 s at 1 ms, recorded at 100 Hz."""
    return closed_loop(None, **kwargs)


def com(state: StateLike, *, params: ParamsLike = None) -> NDArray[np.float64]:
    """The centre of mass ``b = ρ R_L e3`` in {I}, relative to the CoP (eq. 3); ``e3``
    points down, so upright puts it at ``(0, 0, −ρ)``; ``(N, 3)`` for a batch."""
    return _rmp_gym.com(as_states(state), params)  # type: ignore[no-any-return]


def centroidal_inertia(state: StateLike, *, params: ParamsLike = None) -> NDArray[np.float64]:
    """The whole RMP's centroidal (composite rigid body, "locked") inertia about its CoM,
    in {I}, 3 × 3: ``R_L J_L0 R_Lᵀ + R_P J_P(s) R_Pᵀ``, ``R_P = R_L R_PL``, ``J_P(s) =
    J_P0 + K_P(s)`` (from the Lagrangian (8): with the hip and the tracks locked, the
    kinetic energy is ``½ m |ḃ|² + ½ ωᵀ I_c ω``); ``(N, 3, 3)`` for a batch."""
    return _rmp_gym.centroidal_inertia(as_states(state), params)  # type: ignore[no-any-return]


EQUILIBRIA: tuple[str, ...] = tuple(_rmp_gym.equilibrium_names())
"""The equilibrium classes of :func:`classify_equilibrium` (eqs. 20, 21)."""


def classify_equilibrium(state: StateLike, *, tol: float = 1e-9) -> Any:
    """Which equilibrium manifold the state is on (eqs. 20, 21): ``"inverted"`` (E2: at
    rest, every rate at most ``tol``, with ``Γ_L = −e3`` to within ``tol``: upright, held
    by ``f_L = m g``), ``"hanging"`` (E1: ``Γ_L = +e3``) or ``"not_equilibrium"``. The
    core's ``analysis::classify_equilibrium``; an ``(N,)`` array of those names for a
    batch.

    Example::

        >>> physics.classify_equilibrium(physics.State(rho=0.35))
        'inverted'
    """
    if not (isinstance(tol, int | float) and not isinstance(tol, bool)):
        raise TypeError(f"tol: expected a real number, got {type(tol).__name__}")
    codes = _rmp_gym.classify_equilibrium(as_states(state), float(tol))
    if isinstance(codes, float):
        return EQUILIBRIA[int(codes)]
    return np.asarray(EQUILIBRIA, dtype=object)[np.asarray(codes, dtype=np.intp)]


def proposition2_rates(
    rho_e: float | None = None, *, params: ParamsLike = None
) -> NDArray[np.float64]:
    """Proposition 2 (eqs. 22, 23): ``m g ρ_e / J_L,ii(ρ_e)`` for ``i = 1, 2`` (1/s²), the
    leg's tilt eigenvalues being ``λ = ±√(…)`` (real: divergent) at the inverted
    equilibrium and ``±i√(…)`` at the hanging one. ``rho_e``: the leg length (m;
    default the paper's target ``ρ_e = 0.35``).

    Example::

        >>> np.sqrt(physics.proposition2_rates())  # the upright RMP diverges at ≈ 3.4 /s
        array([3.3979..., 3.4716...])
    """
    if rho_e is None:
        targets = Targets()
        targets.validate(params)
        rho_e = targets.rho_e
    if isinstance(rho_e, bool) or not isinstance(rho_e, int | float | np.floating):
        raise TypeError(f"rho_e: expected a real number, got {type(rho_e).__name__}")
    return np.array(_rmp_gym.proposition2_rates(float(rho_e), params))


def actions_to_inputs(
    actions: ArrayLike,
    config: EnvConfig | Mapping[str, Any] | None = None,
    **overrides: Any,
) -> NDArray[np.float64]:
    """The physical inputs ``[f_L, τ_L (3), u_s (3)]`` that actions of the box
    ``[-1, 1]^7`` command under an env configuration's actuator limits (``action``):
    ``f_L = f_min + (a_0 + 1)/2 (f_max − f_min)``, ``τ_L,i = a_i τ_max,i``,
    ``u_s,i = a_{3+i} u_max,i``, after clipping to the box, as the envs apply them (the
    core's ``env::action::action_to_input``, bit for bit). ``actions``: 7 values or an
    ``(N, 7)`` batch of floats (rounded to float32, as the envs take them, after clipping a
    wider float; a non-finite value is a ``ValueError``); ``config`` and ``overrides``: an
    env configuration (an :class:`rmp_gym.EnvConfig` or a dict, ``env.unwrapped.config``
    say), merged into the defaults as by ``EnvConfig(config, **overrides)``. Returns
    float64 values of the same shape; the input of episodes with
    ``randomization.actuator_frac`` differs by that episode's draw.

    Example::

        >>> physics.actions_to_inputs(np.zeros(7))  # f_L mid-range, no torque or force
        array([27.5,  0. ,  0. ,  0. ,  0. ,  0. ,  0. ])
    """
    a = np.asarray(actions)
    if a.dtype.kind != "f":
        raise ValueError(f"actions: expected a floating-point array, got dtype {a.dtype}")
    single = a.ndim == 1
    if a.shape[-1:] != (_rmp_gym.ACT_DIM,) or a.ndim not in (1, 2):
        raise ValueError(f"actions: expected shape (7,) or (N, 7), got {a.shape}")
    if a.dtype.itemsize > 4:
        if not np.all(np.isfinite(a)):
            raise ValueError("actions: contains a non-finite value")
        a = np.clip(a, -1.0, 1.0)
    batch = np.ascontiguousarray(a.reshape(-1, _rmp_gym.ACT_DIM), dtype=np.float32)
    full = config if isinstance(config, EnvConfig) and not overrides else None
    if full is None:
        full = EnvConfig(config, **overrides)
    u = _rmp_gym.actions_to_inputs(batch, full)
    return u[0] if single else u
