"""The Reaction Mass Pendulum as a MuJoCo model: a throughput peer and an independent
check of the Rust core's equations of motion (Proposition 1 with NOTES.md's errata).

The model
---------
Frames are the paper's: the inertial frame's ``e3`` points **down**, along gravity, so the
MJCF gravity is ``0 0 +g`` and "upright" is ``R_L e3 = −e3`` (the hip at negative world
z). No axis is remapped: every MuJoCo body frame is the paper's frame of that body.

Kinematic tree (world → ... → proof masses)::

    leg   ball joint "ankle" at the origin            R_L = quat(ankle),  Ω_L  = qvel(ankle)
     └ hip    slide joint "rho" along the leg's e3      ρ  = qpos(rho) + RHO_OFFSET (= 0)
        └ pma   ball joint "hip", damping D            R_PL = quat(hip),  Ω_PL = qvel(hip)
           └ m{i}p / m{i}m  slide joints along ±e_i of {P}   s_i = qpos(s{i}p) = qpos(s{i}m)

* MuJoCo's ball-joint ``qvel`` is the child's angular velocity relative to its parent,
  expressed in the child frame (``q̇ = ½ q ⊗ (0, ω)``); that is exactly the paper's
  ``Ω_L`` (eq. 1, parent = inertial frame) and ``Ω_PL`` (eq. 2, parent = leg). The
  cross-check test confirms it against MuJoCo's own body velocities
  (``mj_objectVelocity``: Ω_L for the leg, Ω_P = Ω_PL + R_PLᵀ Ω_L for the PMA).
* The paper puts all the leg's mass at the hip (``T_L = ½ m_L ρ̇² + ½ Ω_Lᵀ(J_L0 −
  m_L ρ² (e3^×)²) Ω_L``): the body ``hip`` carries ``m_L`` with inertia ``J_L0`` about the
  hip. The slide joint does not rotate it, so it turns with ``R_L``.
* The PMA frame ``pma`` carries ``J_P0`` (``fullinertia``); six point-like bodies of
  mass ``m_p`` slide along ``±e_i``. Each pair is linked by a joint equality
  ``s{i}m = s{i}p`` (NOTES.md, erratum 14) so the pair's centre of mass stays at the
  hip, as the Lagrangian (8) assumes. A single slide per pair cannot represent the
  mechanism (MuJoCo moves one body per joint, and one mass of ``2 m_p`` would shift
  the centre of mass), hence two slides and the equality. The equality is a soft
  constraint; its ``solref``/``solimp`` are set from the timestep (time constant
  ``2·timestep``, the smallest MuJoCo accepts; impedance 0.9999, the largest), which
  keeps the pair's asymmetry ``|s{i}p − s{i}m|`` below 1e-10 m at ``timestep = 1e-4``.
  The link's compliance is what limits the agreement with the core: the difference
  scales as the time constant squared (tests/test_mujoco_crosscheck.py), and
  :func:`hard_derivative` solves the links exactly to compare accelerations. At the
  benchmark's ``timestep = 0.01`` (tc = 0.02 s) the asymmetry stays below 1e-6 m and
  Theorem 1's closed loop from the paper's start ends 3 s within 2.4e-6 (any state
  component) of the core's at the same step.
* Artefacts, compensated exactly: MuJoCo wants positive mass and inertia on moving
  bodies, so ``leg`` (at the ankle) gets ``ARTEFACT`` kg and ``ARTEFACT·I`` kg·m²,
  ``pma`` (at the hip) ``ARTEFACT`` kg, each proof mass ``ARTEFACT·I`` kg·m² of
  rotational inertia. All of these sit where they change nothing but an inertia the
  paper already has, so they are subtracted from it: ``hip`` gets ``m_L − ARTEFACT`` and
  ``J_L0 − ARTEFACT·I`` (the leg body's inertia about the ankle turns with ``R_L``
  just like ``J_L0``), ``pma`` gets ``J_P0 − 6·ARTEFACT·I`` (a proof mass translates in
  {P} without rotating relative to it). The MuJoCo model's kinetic and potential
  energy are then the Lagrangian (8)'s, to rounding (``ARTEFACT = 1e-6``).
* Inputs: ``ctrl = (f_L, τ_L1, τ_L2, τ_L3, u_s1, u_s2, u_s3)``, the core's 7-vector.
  ``f_L`` is a motor on ``rho``; ``τ_L`` is three motors on the ankle ball joint with
  ``gear`` ``e1, e2, e3`` (a ball-joint motor's moment arm is its gear axis in the
  child frame, so ``τ_L`` is in {L} as in eq. 10); ``u_s{i}`` is a motor on the fixed
  tendon ``½ (s{i}p + s{i}m)``, which puts ``u_s{i}/2`` on each slide: the generalised
  force on the pair's coordinate ``s_i`` is ``u_s{i}`` (eq. 12, ``2 m_p s̈ = L + u_s``)
  and the link carries no share of it.
* Hip damping: joint damping ``D`` on the ball ``hip``. MuJoCo's passive force is
  ``−D qvel`` on the three dofs, i.e. ``τ_D = −D Ω_PL`` on P in {P} with the reaction
  on the leg (Proposition 1). A diagonal ``D`` goes to ``dof_damping``; a ``D`` with
  off-diagonal terms is refused.
* No geoms, contacts off, no joint limits (the core's ``rho_min`` ... ``s_max`` are
  state-validity bounds, not mechanics).

Run as a script for the throughput figures::

    .venv/bin/python -m reference.mujoco_rmp --envs 1 16 256 4096 --steps 100
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import mujoco
import mujoco.rollout
import numpy as np
from numpy.typing import ArrayLike, NDArray

__all__ = [
    "ARTEFACT",
    "RHO_OFFSET",
    "Layout",
    "closed_loop",
    "full_state_from_state",
    "hard_derivative",
    "layout",
    "make_model",
    "model_xml",
    "qpos_qvel_from_state",
    "rollout",
    "rollout_timed",
    "state_from_full_state",
    "state_from_qpos_qvel",
]

#: Mass (kg) and principal inertia (kg·m²) of each modelling artefact; compensated.
ARTEFACT = 1e-6
#: ``ρ = qpos(rho) + RHO_OFFSET``: the hip body's reference position is the ankle.
RHO_OFFSET = 0.0
#: The full physics state that ``mujoco.rollout`` takes and returns.
STATE_SPEC = mujoco.mjtState.mjSTATE_FULLPHYSICS


def _paper_params(params: dict[str, Any] | None) -> dict[str, Any]:
    """The paper's parameters merged with ``params`` (validated by rmp_gym if present)."""
    try:
        from rmp_gym import Params
    except ImportError:  # the peer stands alone; the defaults are the paper's Section 5
        p: dict[str, Any] = {
            "m_l": 0.882,
            "j_l0": np.diag([0.49, 0.455, 0.315]).tolist(),
            "m_p": 0.32,
            "j_p0": [
                [0.2126, 0.0004, -0.0002],
                [0.0004, 0.2042, 0.0010],
                [-0.0002, 0.0010, 0.2246],
            ],
            "d": (0.03 * np.eye(3)).tolist(),
            "g": 9.81,
        }
        p.update(params or {})
        return p
    return Params(params or {}).to_dict()


def _fullinertia(j: NDArray[np.float64]) -> str:
    return " ".join(repr(float(v)) for v in (j[0, 0], j[1, 1], j[2, 2], j[0, 1], j[0, 2], j[1, 2]))


def model_xml(
    params: dict[str, Any] | None = None,
    timestep: float = 0.01,
    integrator: str = "RK4",
    energy: bool = False,
    link_timeconst: float | None = None,
) -> str:
    """The MJCF text of the RMP (see the module docstring for the design).

    ``link_timeconst`` is the time constant of the soft pair links (default
    ``2·timestep``, the smallest MuJoCo accepts)."""
    p = _paper_params(params)
    eps = ARTEFACT
    j_l0 = np.asarray(p["j_l0"], dtype=np.float64) - eps * np.eye(3)
    j_p0 = np.asarray(p["j_p0"], dtype=np.float64) - 6 * eps * np.eye(3)
    m_l, m_p, g = float(p["m_l"]), float(p["m_p"]), float(p["g"])
    tc = 2.0 * timestep if link_timeconst is None else float(link_timeconst)
    masses = []
    for i, axis in enumerate(("1 0 0", "0 1 0", "0 0 1"), start=1):
        for sign, name in (("", f"m{i}p"), ("-", f"m{i}m")):
            ax = " ".join(f"{sign}{c}" if c == "1" else c for c in axis.split())
            masses.append(
                f'        <body name="{name}">\n'
                f'          <joint name="s{i}{name[-1]}" type="slide" axis="{ax}"/>\n'
                f'          <inertial pos="0 0 0" mass="{m_p!r}" '
                f'diaginertia="{eps!r} {eps!r} {eps!r}"/>\n'
                f"        </body>"
            )
    bodies = "\n".join(masses)
    equalities = "\n".join(
        f'    <joint name="link{i}" joint1="s{i}m" joint2="s{i}p" polycoef="0 1 0 0 0" '
        f'solref="{tc!r} 1" solimp="0.9999 0.9999 0.001 0.5 2"/>'
        for i in (1, 2, 3)
    )
    tendons = "\n".join(
        f'    <fixed name="s{i}"><joint joint="s{i}p" coef="0.5"/>'
        f'<joint joint="s{i}m" coef="0.5"/></fixed>'
        for i in (1, 2, 3)
    )
    motors = "\n".join(
        [
            '    <motor name="f_l" joint="rho" gear="1"/>',
            '    <motor name="tau_l1" joint="ankle" gear="1 0 0 0 0 0"/>',
            '    <motor name="tau_l2" joint="ankle" gear="0 1 0 0 0 0"/>',
            '    <motor name="tau_l3" joint="ankle" gear="0 0 1 0 0 0"/>',
        ]
        + [f'    <motor name="u_s{i}" tendon="s{i}" gear="1"/>' for i in (1, 2, 3)]
    )
    flags = 'contact="disable"' + (' energy="enable"' if energy else "")
    return f"""<mujoco model="reaction_mass_pendulum">
  <compiler angle="radian" inertiafromgeom="false" autolimits="true"/>
  <option timestep="{timestep!r}" integrator="{integrator}" gravity="0 0 {g!r}"
          tolerance="1e-12" iterations="50" ls_iterations="50">
    <flag {flags}/>
  </option>
  <worldbody>
    <body name="leg">
      <joint name="ankle" type="ball"/>
      <inertial pos="0 0 0" mass="{eps!r}" diaginertia="{eps!r} {eps!r} {eps!r}"/>
      <body name="hip">
        <joint name="rho" type="slide" axis="0 0 1"/>
        <inertial pos="0 0 0" mass="{m_l - eps!r}" fullinertia="{_fullinertia(j_l0)}"/>
        <body name="pma">
          <joint name="hip" type="ball"/>
          <inertial pos="0 0 0" mass="{eps!r}" fullinertia="{_fullinertia(j_p0)}"/>
{bodies}
        </body>
      </body>
    </body>
  </worldbody>
  <equality>
{equalities}
  </equality>
  <tendon>
{tendons}
  </tendon>
  <actuator>
{motors}
  </actuator>
</mujoco>
"""


def make_model(
    params: dict[str, Any] | None = None,
    timestep: float = 0.01,
    integrator: str = "RK4",
    energy: bool = False,
    link_timeconst: float | None = None,
) -> mujoco.MjModel:
    """The RMP as an ``MjModel`` (``params`` merged into the paper's, as ``rmp_gym.Params``).

    ``energy=True`` turns on MuJoCo's own energy computation (``data.energy``)."""
    p = _paper_params(params)
    d = np.asarray(p["d"], dtype=np.float64)
    if np.any(d != np.diag(np.diag(d))):
        raise ValueError("params.d: MuJoCo joint damping is per dof; D must be diagonal")
    model = mujoco.MjModel.from_xml_string(
        model_xml(p, timestep, integrator, energy, link_timeconst)
    )
    adr = model.jnt_dofadr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, "hip")]
    model.dof_damping[adr : adr + 3] = np.diag(d)
    return model


@dataclass(frozen=True)
class Layout:
    """Addresses of the paper's coordinates in ``qpos`` / ``qvel``."""

    ankle_q: int
    ankle_v: int
    rho_q: int
    rho_v: int
    hip_q: int
    hip_v: int
    s_q: tuple[tuple[int, int], ...]  # (plus, minus) qpos address of each pair
    s_v: tuple[tuple[int, int], ...]


def layout(model: mujoco.MjModel) -> Layout:
    """Where each coordinate of the paper sits in this model's ``qpos``/``qvel``."""

    def jnt(name: str) -> tuple[int, int]:
        j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        return int(model.jnt_qposadr[j]), int(model.jnt_dofadr[j])

    (aq, av), (rq, rv), (hq, hv) = jnt("ankle"), jnt("rho"), jnt("hip")
    pairs = [(jnt(f"s{i}p"), jnt(f"s{i}m")) for i in (1, 2, 3)]
    return Layout(
        aq,
        av,
        rq,
        rv,
        hq,
        hv,
        tuple((pq, mq) for (pq, _), (mq, _) in pairs),
        tuple((pv, mv) for (_, pv), (_, mv) in pairs),
    )


def _quat(r: ArrayLike) -> NDArray[np.float64]:
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, np.ascontiguousarray(r, dtype=np.float64).reshape(9))
    return q


def _mat(q: ArrayLike) -> NDArray[np.float64]:
    r = np.empty(9)
    qn = np.asarray(q, dtype=np.float64)
    mujoco.mju_quat2Mat(r, qn / np.linalg.norm(qn))
    return r


def qpos_qvel_from_state(
    model: mujoco.MjModel, state: ArrayLike
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """The flat 32-value state (``ρ, ρ̇, R_L, Ω_L, R_PL, Ω_PL, s, ṡ``) as ``(qpos, qvel)``."""
    x = np.asarray(state, dtype=np.float64).reshape(32)
    lay = layout(model)
    qpos, qvel = np.zeros(model.nq), np.zeros(model.nv)
    qpos[lay.rho_q], qvel[lay.rho_v] = x[0] - RHO_OFFSET, x[1]
    qpos[lay.ankle_q : lay.ankle_q + 4] = _quat(x[2:11])
    qvel[lay.ankle_v : lay.ankle_v + 3] = x[11:14]
    qpos[lay.hip_q : lay.hip_q + 4] = _quat(x[14:23])
    qvel[lay.hip_v : lay.hip_v + 3] = x[23:26]
    for i in range(3):
        qpos[list(lay.s_q[i])] = x[26 + i]
        qvel[list(lay.s_v[i])] = x[29 + i]
    return qpos, qvel


def state_from_qpos_qvel(
    model: mujoco.MjModel, qpos: ArrayLike, qvel: ArrayLike
) -> NDArray[np.float64]:
    """Inverse of :func:`qpos_qvel_from_state`; ``s_i`` is the mean of its pair."""
    qp, qv = np.asarray(qpos, dtype=np.float64), np.asarray(qvel, dtype=np.float64)
    lay = layout(model)
    x = np.empty(32)
    x[0], x[1] = qp[lay.rho_q] + RHO_OFFSET, qv[lay.rho_v]
    x[2:11] = _mat(qp[lay.ankle_q : lay.ankle_q + 4])
    x[11:14] = qv[lay.ankle_v : lay.ankle_v + 3]
    x[14:23] = _mat(qp[lay.hip_q : lay.hip_q + 4])
    x[23:26] = qv[lay.hip_v : lay.hip_v + 3]
    for i in range(3):
        x[26 + i] = qp[list(lay.s_q[i])].mean()
        x[29 + i] = qv[list(lay.s_v[i])].mean()
    return x


def hard_derivative(
    model: mujoco.MjModel, state: ArrayLike, ctrl: ArrayLike
) -> tuple[float, NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]:
    """``(ρ̈, Ω̇_L, Ω̇_PL, s̈)`` of the model with the pair links made **hard**.

    MuJoCo's equality constraints are soft: ``data.qacc`` leaks ``1 − d = 1e-4`` of
    the unconstrained pair acceleration. This solves the exact constrained problem
    instead, from MuJoCo's own mass matrix and forces: ``[M Jᵀ; J 0] [q̈; −λ] =
    [qfrc_smooth; 0]``, with ``J`` the rows ``e(s{i}m) − e(s{i}p)`` (the links are
    linear in ``qpos``, so ``J̇ q̇ = 0``). Every dynamic term is MuJoCo's."""
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:] = qpos_qvel_from_state(model, state)
    data.ctrl[:] = np.asarray(ctrl, dtype=np.float64).reshape(model.nu)
    mujoco.mj_forward(model, data)
    nv, lay = model.nv, layout(model)
    mass = np.zeros((nv, nv))
    mujoco.mj_fullM(model, data, mass)
    jac = np.zeros((3, nv))
    for i, (vp, vm) in enumerate(lay.s_v):
        jac[i, vm], jac[i, vp] = 1.0, -1.0
    kkt = np.block([[mass, jac.T], [jac, np.zeros((3, 3))]])
    qacc = np.linalg.solve(kkt, np.concatenate([data.qfrc_smooth, np.zeros(3)]))[:nv]
    s_ddot = np.array([qacc[list(v)].mean() for v in lay.s_v])
    return (
        float(qacc[lay.rho_v]),
        qacc[lay.ankle_v : lay.ankle_v + 3].copy(),
        qacc[lay.hip_v : lay.hip_v + 3].copy(),
        s_ddot,
    )


def full_state_from_state(model: mujoco.MjModel, state: ArrayLike) -> NDArray[np.float64]:
    """The 32-value state as MuJoCo's full physics state (what ``rollout`` takes), time 0."""
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:] = qpos_qvel_from_state(model, state)
    out = np.empty(mujoco.mj_stateSize(model, STATE_SPEC))
    mujoco.mj_getState(model, data, out, STATE_SPEC)
    return out


def state_from_full_state(model: mujoco.MjModel, full: ArrayLike) -> NDArray[np.float64]:
    """A full physics state (or an array of them, last axis) as 32-value state(s)."""
    f = np.asarray(full, dtype=np.float64)
    if f.ndim > 1:
        flat = f.reshape(-1, f.shape[-1])
        return np.stack([state_from_full_state(model, v) for v in flat]).reshape(
            (*f.shape[:-1], 32)
        )
    # mjSTATE_FULLPHYSICS starts with time, then qpos, then qvel.
    return state_from_qpos_qvel(
        model, f[1 : 1 + model.nq], f[1 + model.nq : 1 + model.nq + model.nv]
    )


def rollout(
    model: mujoco.MjModel,
    initial_states: ArrayLike,
    controls: ArrayLike,
    *,
    nthread: int = 1,
    repeats: int = 1,
) -> tuple[NDArray[np.float64], float]:
    """Roll out ``controls`` (N, T, nu) from full physics states ``initial_states``
    (N, nstate) with ``mujoco.rollout.rollout``; returns the states (N, T, nstate) after
    each step and the best wall time in seconds over ``repeats`` calls.

    ``nthread = 1`` runs in the calling thread; ``nthread > 1`` hands one ``MjData`` per
    thread to rollout's thread pool (a persistent pool, created before timing)."""
    states, wall, _ = rollout_timed(
        model, initial_states, controls, nthread=nthread, repeats=repeats
    )
    return states, wall


def rollout_timed(
    model: mujoco.MjModel,
    initial_states: ArrayLike,
    controls: ArrayLike,
    *,
    nthread: int = 1,
    repeats: int = 1,
) -> tuple[NDArray[np.float64], float, float]:
    """:func:`rollout`, also returning the process CPU time (all threads) of the call
    with the best wall time: on a shared machine, CPU time per step is the figure that
    other load disturbs least (for one thread)."""
    x0 = np.ascontiguousarray(initial_states, dtype=np.float64)
    u = np.ascontiguousarray(controls, dtype=np.float64)
    n, t = u.shape[0], u.shape[1]
    datas = [mujoco.MjData(model) for _ in range(max(1, nthread))]
    out = np.empty((n, t, x0.shape[-1]))
    data_arg: Any = datas if nthread > 1 else datas[0]
    kw: dict[str, Any] = {"state": out, "persistent_pool": nthread > 1}
    mujoco.rollout.rollout(model, data_arg, x0[:1], u[:1, :1], **kw | {"state": None})  # warm
    best, best_cpu = np.inf, np.inf
    for _ in range(max(1, repeats)):
        c0, t0 = time.process_time(), time.perf_counter()
        mujoco.rollout.rollout(model, data_arg, x0, u, **kw)
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        if wall < best:
            best, best_cpu = wall, cpu
    if nthread > 1:
        mujoco.rollout.shutdown_persistent_pool()
    return out, best, best_cpu


def closed_loop(
    model: mujoco.MjModel,
    state: ArrayLike,
    law: Any,
    duration: float,
    hold: float,
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Sampled-data closed loop: every ``hold`` seconds, ``ctrl = law(x)`` from the
    model's own state ``x`` (32 values), held (zero-order hold) over ``hold /
    model.opt.timestep`` MuJoCo steps. Returns the states at each sample, the first
    the initial one, ``(K + 1, 32)``, and the inputs ``(K, 7)``."""
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:] = qpos_qvel_from_state(model, state)
    sub = round(hold / model.opt.timestep)
    if abs(sub * model.opt.timestep - hold) > 1e-12 * hold:
        raise ValueError("hold must be a whole number of timesteps")
    k = round(duration / hold)
    xs, us = np.empty((k + 1, 32)), np.empty((k, 7))
    xs[0] = state_from_qpos_qvel(model, data.qpos, data.qvel)
    for j in range(k):
        us[j] = np.asarray(law(xs[j]), dtype=np.float64).reshape(7)
        data.ctrl[:] = us[j]
        mujoco.mj_step(model, data, nstep=sub)
        xs[j + 1] = state_from_qpos_qvel(model, data.qpos, data.qvel)
    return xs, us


def _paper_start() -> NDArray[np.float64]:
    try:
        from rmp_gym import physics
    except ImportError:
        x = np.zeros(32)
        x[0], x[2:11], x[14:23] = 0.41, np.diag([-1.0, 1.0, -1.0]).ravel(), np.eye(3).ravel()
        x[26:29] = [0.05145, 0.03675, 0.04116]
        return x
    return physics.paper_initial_state().to_array()


def main(argv: Sequence[str] | None = None) -> None:
    ap = argparse.ArgumentParser(description="Throughput of mujoco.rollout on the RMP model")
    ap.add_argument("--envs", type=int, nargs="+", default=[1, 16, 256, 4096])
    ap.add_argument("--steps", type=int, default=100)
    ap.add_argument("--timestep", type=float, default=0.01)
    ap.add_argument("--integrator", default="RK4")
    ap.add_argument("--threads", type=int, nargs="+", default=[1, 2])
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    model = make_model(timestep=args.timestep, integrator=args.integrator)
    x0 = full_state_from_state(model, _paper_start())
    m, g = float(model.body_subtreemass[1]), 9.81
    print(
        f"mujoco {mujoco.__version__}, integrator {args.integrator}, "
        f"timestep {args.timestep}, {args.steps} steps, best of {args.repeats}"
    )
    print(
        f"{'envs':>6} {'threads':>7} {'wall s':>9} {'cpu s':>9} "
        f"{'env-steps/s':>12} {'per cpu-s':>10}"
    )
    rng = np.random.default_rng(0)
    for n in args.envs:
        u = np.zeros((n, args.steps, model.nu))
        u[..., 0] = m * g + rng.normal(0.0, 1.0, (n, args.steps))
        u[..., 1:] = rng.normal(0.0, 0.1, (n, args.steps, model.nu - 1))
        for nt in args.threads:
            _, sec, cpu = rollout_timed(
                model, np.tile(x0, (n, 1)), u, nthread=nt, repeats=args.repeats
            )
            steps = n * args.steps
            print(
                f"{n:>6} {nt:>7} {sec:>9.4f} {cpu:>9.4f} {steps / sec:>12.0f} {steps / cpu:>10.0f}"
            )


if __name__ == "__main__":
    main()
