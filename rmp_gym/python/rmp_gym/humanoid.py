"""An RMP fitted to a robot: the paper's reduced model of a humanoid (Section 2).

## Description

The Reaction Mass Pendulum stands for a humanoid: its telescopic leg runs from the centre
of pressure (CoP) to the centre of mass (CoM), and its body, a frame with three pairs of
proof masses on tracks along the principal axes, has the robot's centroidal composite
rigid body (CCRB) inertia. :func:`fit` builds that RMP for a MuJoCo model in a posture;
:func:`inertia_trajectory` moves the proof masses (and turns the tracks) so that the RMP,
with the same parameters, keeps the robot's principal moments along a motion: the
paper's "variable inertia" in use.

## What is matched

From MuJoCo's forward kinematics (``mj_forward``) and each body's mass, inertia and pose:

* the total mass ``m = Σ m_b``;
* the CoM ``c`` (MuJoCo's ``subtree_com`` of the world);
* the CCRB inertia about the CoM, ``I = Σ_b R_b J_b R_bᵀ + m_b (|d_b|² 1 − d_b d_bᵀ)``,
  ``d_b = x_b − c`` (parallel-axis theorem over the bodies);
* the CoM height above the **support point**: the ground projection of the CoM onto the
  horizontal plane through the robot's lowest point (the lowest point of its collision
  geoms, each shape's exact support along gravity). At a static posture the ground
  reaction is ``m g`` upward through the CoM, so the CoP (the ZMP) is exactly this
  projection and the RMP's leg, from CoP to CoM, is vertical: the fitted state is an
  equilibrium, upright at ``ρ`` = the CoM height. The plane is the robot's sole, not the
  model's floor (Gymnasium's humanoid floats ~0.1 m above its floor at ``qpos0``).

MuJoCo's world is z-up; the paper's {I} has ``e3`` along gravity. The map is the
rotation ``F = diag(1, −1, −1)`` (π about x): a world vector ``v`` is ``F v`` in {I}, the
inertia ``F I Fᵀ``.

## Modelling choices

* **Mass split.** The six proof masses together carry ``pma_fraction`` of the mass
  (``m_p = pma_fraction · m / 6``), the leg the rest (``m_L``). The default is the paper's
  Section 5 ratio ``6 m_p / m = 1.92 / 2.802 = 0.685``; the paper (Section 2) gives each
  proof mass "about one-sixth of the total mass of the upper body". Where the mass goes
  does not change what is matched (``m``, the CoM, the inertia); it sets how far out the
  proof masses sit (``s_i ∝ 1/√m_p``).
* **Frames' inertias.** ``J_L0 = J_P0 = ½ j0 · 1``, isotropic: diagonal in every frame,
  so the tracks can align with the CCRB principal axes exactly whatever ``R_PL`` is,
  and stay exact along a motion. In the principal frame a pair at ``±s_i`` adds
  ``2 m_p s_i²`` about the two other axes, so the moments are
  ``λ_i = j0 + Σ_{k≠i} 2 m_p s_k²``, solved by
  ``s_i² = (λ_j + λ_k − λ_i − j0) / (4 m_p)``. ``λ_j + λ_k − λ_i = 2 ∫ x_i² dm`` is
  twice the robot's second moment of mass along axis ``i`` (its "thickness"): the pair on
  track ``i`` reproduces it. ``j0`` is ``base_fraction`` (default 0.1) of the smallest
  such thickness, so the proof masses carry 90 % of the thinnest direction and a motion
  may thin it by as much before a track runs out.
* **Limits and scaling.** The rest of the default task is scaled from the paper's robot
  (``ρ_e = 0.35 m``, ``m = 2.802 kg``) by dynamic similarity: lengths by
  ``λ_L = ρ / 0.35``, masses by ``λ_M = m / 2.802``, time by ``λ_T = √(λ_L / λ_g)``
  (``λ_g = g / 9.81``), so rates by ``1/λ_T`` and velocities by ``λ_L/λ_T``. That gives
  the leg limits (``[0.15, 0.65] λ_L``), the start's spreads and rates, the success
  thresholds and the reward scales. The leg force spans ``[0, 2 m g]`` (midpoint ``m g``
  exactly), the tilt torques ``|τ_L,1|, |τ_L,2| ≤ 15 λ_M λ_g λ_L`` N·m (``1.56 m g ρ``,
  against gravity's ``m g ρ sin Φ``), the proof-mass forces ``|u_s,i| ≤ 2 λ_M λ_g`` N.
  The tracks run from ``s_min = 0`` to ``s_max = 2 max s_i`` (the paper's ``s_max`` is
  about twice its targets); the start's ``s_spread`` (``0.02 λ_L``) is cut to half the
  room between the targets and the limits where that is smaller. The control rate stays
  50 Hz (``dt = 0.02``) and the episode lasts ``20 λ_T`` s.
* **Gains by closed-loop rates.** A robot's RMP is not a scaled copy of the paper's: its
  leg's spin inertia ``J_L,33 = J_L0,33`` is tiny next to ``m ρ²`` (0.026 against
  29.6 kg·m² for Gymnasium's humanoid; 0.315 against 0.343 in the paper). So each of
  Theorem 1's gains, and the hip damping, is scaled by the inertia it acts on, keeping
  the paper's rate (gain / inertia) over ``λ_T`` (stiffness: over ``λ_T²``): ``k, γ``
  with ``m``; ``P, G`` with ``m_p``; ``L_Ω,ii`` with ``J_L,ii(ρ_e)``; ``a1, a2`` (whose
  sum is the stiffness about the leg's axis) with ``J_L,33`` and ``a3`` so that
  ``a2 + a3`` is the tilt stiffness with the tilt inertia ``J_L,11(ρ_e)``; ``D`` with
  ``J_L,33`` (it drags the leg's spin, the lightest mode it meets, as in the paper); and
  ``|τ_L,3|``, which no gravity loads, with ``J_L,33`` too. Scaling ``L_Ω,33`` and ``D``
  with ``m ρ²`` instead makes the leg's spin stiff (``L_Ω,33 / J_L,33 ≈ 8000 /s``): the
  first step leaves the velocity bounds.

## Example

```python
import gymnasium as gym
import rmp_gym
from rmp_gym import humanoid

fit = humanoid.fit(humanoid.gymnasium_asset("humanoid.xml"))
print(fit.mass, fit.com_height, fit.principal_moments, fit.residuals)
env = fit.make_env()  # gym.make("RMPBalance-v0", **fit.make_kwargs)
policy = rmp_gym.Theorem1Policy(env)
venv = fit.make_env(num_envs=64)  # gym.make_vec("RMPBalance-v0", 64, **fit.env_kwargs)
```

The robot's episodes are longer than the default task's (``max_episode_steps`` scales
with its time scale). ``gymnasium.make`` takes a ``max_episode_steps`` keyword for its own
``TimeLimit`` and does not pass it on, so ``gym.make("RMPBalance-v0", **fit.env_kwargs)``
truncates at the robot's length while ``env.unwrapped.config`` reports the task's 1000;
:attr:`HumanoidFit.make_kwargs` gives it to both, and ``make_env`` uses them.

MuJoCo is an optional dependency: ``pip install 'rmp-gym[humanoid]'``.
"""

from __future__ import annotations

import itertools
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

try:
    import mujoco
except ImportError as exc:  # pragma: no cover - exercised only without mujoco
    raise ImportError(
        "rmp_gym.humanoid needs MuJoCo to read robot models: "
        "pip install 'rmp-gym[humanoid]' (or pip install 'mujoco>=3.2')"
    ) from exc

from rmp_gym import physics
from rmp_gym.config import EnvConfig, Params

__all__ = [
    "MAX_MOTION_SAMPLES",
    "MAX_QPOS",
    "WORLD_TO_RMP",
    "HumanoidFit",
    "InertiaTrajectory",
    "RobotInertia",
    "arms_motion",
    "fit",
    "gymnasium_asset",
    "inertia_trajectory",
    "robot_inertia",
]

#: ``F``: MuJoCo's z-up world axes to the paper's {I} (``e3`` along gravity), π about x.
WORLD_TO_RMP = np.diag([1.0, -1.0, -1.0])

_DEFAULT = EnvConfig().to_dict()
_PAPER_RHO_E = float(_DEFAULT["targets"]["rho_e"])
_PAPER_MASS = 6.0 * float(_DEFAULT["params"]["m_p"]) + float(_DEFAULT["params"]["m_l"])
_PAPER_G = float(_DEFAULT["params"]["g"])
_PAPER_PMA_FRACTION = 6.0 * float(_DEFAULT["params"]["m_p"]) / _PAPER_MASS

_PLANE, _HFIELD, _SPHERE, _CAPSULE, _ELLIPSOID, _CYLINDER, _BOX, _MESH = range(8)


def gymnasium_asset(name: str) -> str:
    """The path of one of the MJCF models that ship with Gymnasium (``"humanoid.xml"``,
    ``"walker2d_v5.xml"``, ``"hopper.xml"``, ...)."""
    import gymnasium

    path = Path(gymnasium.__file__).parent / "envs" / "mujoco" / "assets" / name
    if not path.is_file():
        raise ValueError(f"name: no Gymnasium MuJoCo asset {name!r} at {path.parent}")
    return str(path)


# -- the robot: mass, CoM, CCRB inertia, support point ---------------------------------


@dataclass(frozen=True)
class RobotInertia:
    """A robot's mass properties in one posture, in MuJoCo's world axes (z up).

    :ivar mass: total mass (kg).
    :ivar com: centre of mass (m).
    :ivar inertia: CCRB inertia about the CoM (kg·m², 3 × 3).
    :ivar support_point: the CoM's projection onto the plane of the lowest point (m).
    :ivar com_height: CoM height above that plane (m).
    """

    mass: float
    com: NDArray[np.float64]
    inertia: NDArray[np.float64]
    support_point: NDArray[np.float64]
    com_height: float


def _load(mjcf: Any) -> mujoco.MjModel:
    if isinstance(mjcf, mujoco.MjModel):
        return mjcf
    if isinstance(mjcf, str | os.PathLike):
        path = Path(mjcf)
        if not path.is_file():
            raise ValueError(f"mjcf: no such file {str(path)!r}")
        return mujoco.MjModel.from_xml_path(str(path))
    raise TypeError(f"mjcf: expected a path or a mujoco.MjModel, got {type(mjcf).__name__}")


MAX_QPOS = 1e3
"""Largest magnitude of a posture's coordinate (m or rad; a quaternion's are at most 1):
the env's length bound (``rmp_core::bounds::MAX_LENGTH``). Past it MuJoCo's kinematics
lose every digit and the moments cannot be decomposed."""
MAX_MOTION_SAMPLES = 100_000
"""Most postures :func:`arms_motion` generates (about 22 MB for the humanoid's 28
coordinates)."""


def _posture(
    model: mujoco.MjModel, qpos: ArrayLike | None, field: str = "qpos"
) -> NDArray[np.float64]:
    if qpos is None:
        return np.array(model.key_qpos[0] if model.nkey > 0 else model.qpos0, dtype=np.float64)
    raw = np.asarray(qpos)
    if raw.dtype.kind not in "iuf":  # complex, bool, strings, objects: not coerced
        raise TypeError(f"{field}: expected real numbers, got dtype {raw.dtype}")
    q = raw.astype(np.float64)
    if q.shape != (model.nq,):
        raise ValueError(f"{field}: expected {model.nq} values (model.nq), got shape {q.shape}")
    if not np.all(np.isfinite(q)):
        raise ValueError(f"{field}: contains a non-finite value")
    if np.any(np.abs(q) > MAX_QPOS):
        i = int(np.argmax(np.abs(q) > MAX_QPOS))
        raise ValueError(f"{field}[{i}] = {q[i]} is outside [-{MAX_QPOS:g}, {MAX_QPOS:g}]")
    return q


def _gravity(model: mujoco.MjModel) -> float:
    g = np.asarray(model.opt.gravity, dtype=np.float64)
    norm = float(np.linalg.norm(g))
    if not (norm > 0.0 and np.allclose(g / norm, [0.0, 0.0, -1.0], atol=1e-12)):
        raise ValueError(f"model.opt.gravity: must point along −z, got {g.tolist()}")
    return norm


def _lowest_point(model: mujoco.MjModel, data: mujoco.MjData) -> float:
    """The lowest world z of the robot's collision geoms (every geom if none collides):
    each convex shape's exact support along −z; meshes from their vertices; height
    fields and SDFs from their bounding box."""
    geoms = [g for g in range(model.ngeom) if model.geom_bodyid[g] != 0]
    colliding = [g for g in geoms if model.geom_contype[g] or model.geom_conaffinity[g]]
    low = math.inf
    for g in colliding or geoms:
        kind = int(model.geom_type[g])
        if kind == _PLANE:
            continue
        rot = data.geom_xmat[g].reshape(3, 3)
        u = rot[2, :]  # world z in the geom frame
        size = model.geom_size[g]
        if kind == _SPHERE:
            reach = size[0]
        elif kind == _CAPSULE:
            reach = size[0] + size[1] * abs(u[2])
        elif kind == _ELLIPSOID:
            reach = float(np.linalg.norm(size * u))
        elif kind == _CYLINDER:
            reach = size[0] * math.hypot(u[0], u[1]) + size[1] * abs(u[2])
        elif kind == _BOX:
            reach = float(np.abs(u) @ size)
        elif kind == _MESH:
            mesh = int(model.geom_dataid[g])
            adr, n = model.mesh_vertadr[mesh], model.mesh_vertnum[mesh]
            reach = float(np.max(-(model.mesh_vert[adr : adr + n] @ u)))
            low = min(low, float(data.geom_xpos[g][2]) - reach)
            continue
        else:
            centre, half = model.geom_aabb[g][:3], model.geom_aabb[g][3:]
            reach = float(np.abs(u) @ half - centre @ u)
        low = min(low, float(data.geom_xpos[g][2]) - reach)
    if not math.isfinite(low):
        raise ValueError("mjcf: the robot has no geoms to stand on (no support point)")
    return low


def robot_inertia(mjcf: Any, qpos: ArrayLike | None = None) -> RobotInertia:
    """Total mass, CoM, CCRB inertia about the CoM and support point of a MuJoCo model
    in a posture (default: its first keyframe, else ``qpos0``); see the module docs."""
    model = _load(mjcf)
    data = mujoco.MjData(model)
    data.qpos[:] = _posture(model, qpos)
    mujoco.mj_forward(model, data)
    return _robot_inertia(model, data)


def _robot_inertia(model: mujoco.MjModel, data: mujoco.MjData) -> RobotInertia:
    mass = float(np.sum(model.body_mass[1:]))
    if not mass > 0.0:
        raise ValueError(f"mjcf: the robot's total mass must be positive, got {mass}")
    com = data.subtree_com[0].copy()
    inertia = np.zeros((3, 3))
    for b in range(1, model.nbody):
        rot = data.ximat[b].reshape(3, 3)
        d = data.xipos[b] - com
        inertia += rot @ np.diag(model.body_inertia[b]) @ rot.T
        inertia += model.body_mass[b] * (d @ d * np.eye(3) - np.outer(d, d))
    inertia = 0.5 * (inertia + inertia.T)
    low = _lowest_point(model, data)
    support = np.array([com[0], com[1], low])
    return RobotInertia(mass, com, inertia, support, float(com[2] - low))


# -- the fit ---------------------------------------------------------------------------


@dataclass(frozen=True)
class HumanoidFit:
    """An RMP fitted to a robot (see :func:`fit`).

    :ivar params: the RMP parameters (complete, validated, as ``Params(...).to_dict()``).
    :ivar state: the matching equilibrium: upright (``R_L = E2``), ``ρ`` = CoM height,
        ``R_PL`` aligning track ``i`` with the ``i``-th principal axis (ascending moments),
        ``s`` reproducing the moments, at rest.
    :ivar env_kwargs: a complete ``RMPBalance-v0`` configuration for the robot's size
        (``gym.make_vec("RMPBalance-v0", n, **fit.env_kwargs)``; for ``gym.make``, whose
        ``TimeLimit`` takes ``max_episode_steps``, :attr:`make_kwargs` or
        :meth:`make_env`).
    :ivar residuals: the fit's errors, measured on the RMP by the core: ``mass`` (kg),
        ``com_height`` (m), ``inertia`` (‖I_RMP − F I Fᵀ‖_F / ‖I‖_F) and ``moments``
        (max |λ_RMP − λ| / λ_max).
    :ivar robot: the robot's mass properties in MuJoCo's world axes.
    :ivar principal_moments: the CCRB principal moments ``λ_1 ≤ λ_2 ≤ λ_3`` (kg·m²).
    :ivar principal_axes: their axes as the columns of a rotation, in world axes.
    :ivar scale: the similarity factors ``length``, ``mass``, ``time`` from the paper's RMP.
    :ivar base_inertia: ``j0``, the isotropic part ``J_L0 + J_P0 = j0 1`` (kg·m²).
    """

    params: dict[str, Any]
    state: physics.State
    env_kwargs: dict[str, Any]
    residuals: dict[str, float]
    robot: RobotInertia
    principal_moments: NDArray[np.float64]
    principal_axes: NDArray[np.float64]
    scale: dict[str, float]
    base_inertia: float

    @property
    def make_kwargs(self) -> dict[str, Any]:
        """The keywords of ``gymnasium.make("RMPBalance-v0", **fit.make_kwargs)``: the
        configuration as ``config`` and its ``max_episode_steps`` for make's
        ``TimeLimit`` too, so that ``env.spec.max_episode_steps`` and
        ``env.unwrapped.config["max_episode_steps"]`` agree."""
        steps = self.env_kwargs["max_episode_steps"]
        return {"config": dict(self.env_kwargs), "max_episode_steps": steps}

    def make_env(self, num_envs: int | None = None, **kwargs: Any) -> Any:
        """``RMPBalance-v0`` for the robot: ``gymnasium.make`` with :attr:`make_kwargs`,
        or with ``num_envs`` the native vector env of ``gymnasium.make_vec`` (which
        truncates itself); ``kwargs`` are further env keywords (``render_mode``,
        ``autoreset_mode``, ``threads``, config fields)."""
        import gymnasium as gym

        if num_envs is None:
            return gym.make("RMPBalance-v0", **{**self.make_kwargs, **kwargs})
        return gym.make_vec(
            "RMPBalance-v0", num_envs, "vector_entry_point", **{**self.env_kwargs, **kwargs}
        )

    @property
    def mass(self) -> float:
        """The robot's (and the RMP's) total mass (kg)."""
        return self.robot.mass

    @property
    def com_height(self) -> float:
        """The robot's CoM height above its support point (m), the RMP's ``ρ``."""
        return self.robot.com_height


def _principal(inertia_rmp: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    moments, axes = np.linalg.eigh(inertia_rmp)
    if np.linalg.det(axes) < 0.0:
        axes[:, 2] = -axes[:, 2]
    return moments, axes


def _thickness(moments: NDArray[np.float64]) -> NDArray[np.float64]:
    """``λ_j + λ_k − λ_i = 2 ∫ x_i² dm`` for each principal axis ``i``."""
    return np.sum(moments) - 2.0 * moments


def _track_positions(moments: NDArray[np.float64], j0: float, m_p: float) -> NDArray[np.float64]:
    """``s_i² = (λ_j + λ_k − λ_i − j0) / (4 m_p)``; NaN where that is negative."""
    s2 = (_thickness(moments) - j0) / (4.0 * m_p)
    with np.errstate(invalid="ignore"):
        return np.where(s2 >= 0.0, np.sqrt(np.maximum(s2, 0.0)), np.nan)


def _fraction(name: str, value: float) -> float:
    v = float(value)
    if not (math.isfinite(v) and 0.0 < v < 1.0):
        raise ValueError(f"{name}: must lie strictly between 0 and 1, got {value}")
    return v


def _scaled(x: Any, factor: float) -> Any:
    return (np.asarray(x, dtype=np.float64) * factor).tolist()


def fit(
    mjcf: Any,
    qpos: ArrayLike | None = None,
    *,
    pma_fraction: float = _PAPER_PMA_FRACTION,
    base_fraction: float = 0.1,
    s_min: float = 0.0,
    s_max: float | None = None,
    rho_min: float | None = None,
    rho_max: float | None = None,
) -> HumanoidFit:
    """Fit an RMP to a MuJoCo model in a posture.

    :param mjcf: an MJCF path or a ``mujoco.MjModel``.
    :param qpos: the posture (``model.nq`` values); default: the model's first keyframe,
        else ``qpos0``.
    :param pma_fraction: share of the mass in the six proof masses (default: the paper's
        0.685).
    :param base_fraction: share of the thinnest direction's ``2 ∫ x² dm`` given to the
        isotropic frames ``J_L0 + J_P0`` (default 0.1).
    :param s_min: the tracks' inner limit (m).
    :param s_max: the tracks' outer limit (m); default ``2 max s_i``.
    :param rho_min: shortest leg (m); default ``0.15 λ_L``.
    :param rho_max: longest leg (m); default ``0.65 λ_L``.
    :raises ValueError: for a bad argument, or an RMP that cannot reproduce the robot;
        the message names the binding constraint (``params.s_max``, ``params.s_min``,
        ``params.rho_min``, ``params.rho_max``, ``inertia`` for moments that no
        positive ``J_L0 + J_P0`` and real ``s`` can make).

    Example::

        fit = fit(gymnasium_asset("humanoid.xml"))
        fit.residuals["inertia"]  # ~1e-16
    """
    pma = _fraction("pma_fraction", pma_fraction)
    base = _fraction("base_fraction", base_fraction)
    model = _load(mjcf)
    g = _gravity(model)
    data = mujoco.MjData(model)
    data.qpos[:] = _posture(model, qpos)
    mujoco.mj_forward(model, data)
    robot = _robot_inertia(model, data)
    rho = robot.com_height
    if not rho > 0.0:
        raise ValueError(f"com height: the CoM must lie above the lowest point, got {rho} m")

    inertia_rmp = WORLD_TO_RMP @ robot.inertia @ WORLD_TO_RMP.T
    try:
        moments, axes_rmp = _principal(inertia_rmp)
    except np.linalg.LinAlgError as e:
        raise ValueError(f"qpos: the posture's inertia cannot be decomposed ({e})") from None
    thickness = _thickness(moments)
    # λ_j + λ_k − λ_i = 2 ∫ x_i² dm ≥ 0 for any body; at round-off it is zero.
    if not np.all(thickness > 16.0 * np.finfo(np.float64).eps * np.sum(moments)):
        i = int(np.argmin(thickness))
        raise ValueError(
            f"inertia: principal moments {moments.tolist()} give λ_j + λ_k − λ_i = "
            f"2 ∫ x_i² dm = {thickness[i]:.3g} on axis {i + 1}: the robot has no extent "
            "along it, which proof masses and a positive J_L0 + J_P0 cannot make"
        )
    j0 = base * float(np.min(thickness))
    m = robot.mass
    m_p, m_l = pma * m / 6.0, (1.0 - pma) * m
    s = _track_positions(moments, j0, m_p)

    scale_l, scale_m = rho / _PAPER_RHO_E, m / _PAPER_MASS
    scale_g = g / _PAPER_G
    scale_t = math.sqrt(scale_l / scale_g)
    force = scale_m * scale_g
    lo_s = float(s_min)
    hi_s = 2.0 * float(np.max(s)) if s_max is None else float(s_max)
    if np.min(s) < lo_s:
        i = int(np.argmin(s))
        raise ValueError(
            f"params.s_min: track {i + 1} needs s = {s[i]:.4g} m < s_min = {lo_s} m "
            f"(principal moment {moments[i]:.4g} kg·m²)"
        )
    if np.max(s) > hi_s:
        i = int(np.argmax(s))
        raise ValueError(
            f"params.s_max: track {i + 1} needs s = {s[i]:.4g} m > s_max = {hi_s} m "
            f"(principal moment {moments[i]:.4g} kg·m²)"
        )
    paper = _DEFAULT["params"]
    lo_r = paper["rho_min"] * scale_l if rho_min is None else float(rho_min)
    hi_r = paper["rho_max"] * scale_l if rho_max is None else float(rho_max)
    if rho < lo_r:
        raise ValueError(f"params.rho_min: the CoM height {rho:.4g} m < rho_min = {lo_r} m")
    if rho > hi_r:
        raise ValueError(f"params.rho_max: the CoM height {rho:.4g} m > rho_max = {hi_r} m")
    params = Params(
        m_l=m_l,
        m_p=m_p,
        j_l0=0.5 * j0 * np.eye(3),
        j_p0=0.5 * j0 * np.eye(3),
        d=_hip_damping(
            {"m_l": m_l, "m_p": m_p, "j_l0": 0.5 * j0 * np.eye(3), "j_p0": 0.5 * j0 * np.eye(3)},
            rho,
            s,
            scale_t,
        ),
        g=g,
        rho_min=lo_r,
        rho_max=hi_r,
        s_min=lo_s,
        s_max=hi_s,
    ).to_dict()

    e2 = np.asarray(_DEFAULT["targets"]["e2"], dtype=np.float64)
    state = physics.State(rho=rho, r_l=e2.copy(), r_pl=e2.T @ axes_rmp, s=s.copy())
    env_kwargs = _env_kwargs(params, state, scale_l, force, scale_t)
    residuals = _residuals(params, state, m, rho, inertia_rmp, moments)
    return HumanoidFit(
        params=params,
        state=state,
        env_kwargs=env_kwargs,
        residuals=residuals,
        robot=robot,
        principal_moments=moments,
        principal_axes=WORLD_TO_RMP.T @ axes_rmp,
        scale={"length": scale_l, "mass": scale_m, "time": scale_t},
        base_inertia=j0,
    )


_fit = fit  # `inertia_trajectory`'s argument `fit` shadows the function


def _leg_and_pma_inertia(
    params: dict[str, Any], rho: float, s: ArrayLike
) -> tuple[NDArray[np.float64], float]:
    """``diag J_L(ρ)`` (eq. 8) and the PMA's mean moment ``tr J_P(s) / 3``."""
    m = 6.0 * params["m_p"] + params["m_l"]
    j_l = np.diag(np.asarray(params["j_l0"], dtype=np.float64)) + m * rho**2 * np.array(
        [1.0, 1.0, 0.0]
    )
    s2 = np.asarray(s, dtype=np.float64) ** 2
    j_p = np.trace(np.asarray(params["j_p0"], dtype=np.float64)) + 4.0 * params["m_p"] * s2.sum()
    return j_l, float(j_p) / 3.0


#: The paper's ``diag J_L(ρ_e)`` and mean PMA moment at ``s_e``, the reference of the rates.
_PAPER_J_L, _PAPER_J_P = _leg_and_pma_inertia(
    _DEFAULT["params"], _DEFAULT["targets"]["rho_e"], _DEFAULT["targets"]["s_e"]
)


def _hip_damping(params: dict[str, Any], rho: float, s: ArrayLike, time: float) -> Any:
    """``D`` in the paper's ratio to the leg's spin inertia ``J_L,33``, over ``λ_T``: the
    hip damper drags the leg's spin (the lightest mode it meets) as the paper's does,
    and keeps its ratio to ``L_Ω,33``."""
    leg, _ = _leg_and_pma_inertia(params, rho, s)
    return _scaled(_DEFAULT["params"]["d"], leg[2] / _PAPER_J_L[2] / time)


def _env_kwargs(
    params: dict[str, Any], state: physics.State, length: float, force: float, time: float
) -> dict[str, Any]:
    """The default task scaled to the robot (module docs, "Limits and scaling")."""
    d = _DEFAULT
    s_e = np.asarray(state.s, dtype=np.float64)
    room = float(np.min(np.minimum(s_e - params["s_min"], params["s_max"] - s_e)))
    start = d["start"]
    speed, rate = length / time, 1.0 / time
    gains = d["gains"]
    m = 6.0 * params["m_p"] + params["m_l"]
    mass = m / _PAPER_MASS
    pair = params["m_p"] / d["params"]["m_p"]
    # Leg inertia per axis of {L} (tilt, tilt, spin) against the paper's, over λ_T²:
    # what turns a rate² (stiffness / inertia) of the paper's into one of this robot's.
    leg, _ = _leg_and_pma_inertia(params, state.rho, s_e)
    leg = leg / _PAPER_J_L
    tilt, spin = 0.5 * (leg[0] + leg[1]), leg[2]
    a = np.asarray(gains["a"], dtype=np.float64)
    a_spin = a[:2] * spin / time**2  # a1 + a2: the stiffness about the leg's axis
    a_tilt = (a[1] + a[2]) * tilt / time**2 - a_spin[1]  # a2 + a3 (and a1 + a3): tilt
    a3 = max(a_tilt, a_spin[1] * a[2] / a[1])  # keep a3 > a2 > a1 > 0
    tau = np.asarray(d["action"]["tau_l"], dtype=np.float64)
    tau_l = [tau[0] * force * length, tau[1] * force * length, tau[2] * spin / time**2]
    config = EnvConfig(
        params=params,
        targets={"rho_e": state.rho, "s_e": s_e.tolist(), "e2": d["targets"]["e2"]},
        max_episode_steps=round(d["max_episode_steps"] * time),
        action={
            "f_l": [0.0, 2.0 * m * params["g"]],
            "tau_l": tau_l,
            "u_s": _scaled(d["action"]["u_s"], force),
        },
        start={
            "rho_spread": start["rho_spread"] * length,
            "s_spread": min(start["s_spread"] * length, 0.5 * room),
            "rho_dot_max": start["rho_dot_max"] * speed,
            "omega_l_max": start["omega_l_max"] * rate,
            "omega_pl_max": start["omega_pl_max"] * rate,
            "s_dot_max": start["s_dot_max"] * speed,
        },
        success={
            "rho_error": d["success"]["rho_error"] * length,
            "omega_l": d["success"]["omega_l"] * rate,
        },
        reward={
            "rho_scale": d["reward"]["rho_scale"] * length,
            "s_scale": d["reward"]["s_scale"] * length,
        },
        gains={
            "k": gains["k"] * mass / time**2,
            "gamma": gains["gamma"] * mass / time,
            "l_omega": (np.asarray(gains["l_omega"]) * np.sqrt(np.outer(leg, leg)) / time).tolist(),
            "a": [a_spin[0], a_spin[1], a3],
            "p": _scaled(gains["p"], pair / time**2),
            "g": _scaled(gains["g"], pair / time),
        },
    ).to_dict()
    return config


def _residuals(
    params: dict[str, Any],
    state: physics.State,
    mass: float,
    rho: float,
    inertia_rmp: NDArray[np.float64],
    moments: NDArray[np.float64],
) -> dict[str, float]:
    """The fit's errors, each measured on the RMP by the core's own functions."""
    i_c = physics.centroidal_inertia(state, params=params)
    b = physics.com(state, params=params)
    return {
        "mass": abs(6.0 * params["m_p"] + params["m_l"] - mass),
        "com_height": abs(-b[2] - rho) + float(np.hypot(b[0], b[1])),
        "inertia": float(np.linalg.norm(i_c - inertia_rmp) / np.linalg.norm(inertia_rmp)),
        "moments": float(np.max(np.abs(np.linalg.eigvalsh(i_c) - moments)) / moments[-1]),
    }


# -- variable inertia along a motion ---------------------------------------------------


@dataclass(frozen=True)
class InertiaTrajectory:
    """The RMP's proof masses following a robot's motion (see :func:`inertia_trajectory`).

    Arrays have one row per posture; moments and positions are in track order (track
    ``i`` follows the principal axis it was aligned with at the fit, continuously).

    :ivar s: the proof-mass positions that reproduce the moments (m; NaN where no real
        position does).
    :ivar r_pl: the PMA attitudes ``R_PL(t)`` aligning the tracks with the axes.
    :ivar rho: the CoM height above the support point, the leg length (m).
    :ivar moments: the robot's CCRB principal moments (kg·m²).
    :ivar rmp_moments: the RMP's moments at ``s`` clipped into ``[s_min, s_max]`` (from
        the core's ``centroidal_inertia``); equal to ``moments`` where ``in_range``.
    :ivar in_range: whether every ``s_i`` lies on the tracks ``[s_min, s_max]``.
    :ivar fit: the fit whose parameters are kept.
    """

    s: NDArray[np.float64]
    r_pl: NDArray[np.float64]
    rho: NDArray[np.float64]
    moments: NDArray[np.float64]
    rmp_moments: NDArray[np.float64]
    in_range: NDArray[np.bool_]
    fit: HumanoidFit


def _follow(
    axes: NDArray[np.float64], moments: NDArray[np.float64], previous: NDArray[np.float64]
) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Order and sign the eigenvectors to stay closest to ``previous`` (tracks keep their
    axes through crossings of the moments); a proper rotation."""
    best, best_score = None, -math.inf
    for perm in itertools.permutations(range(3)):
        score = float(np.sum(np.abs(np.einsum("ij,ij->j", previous, axes[:, perm]))))
        if score > best_score:
            best, best_score = perm, score
    assert best is not None
    v = axes[:, best].copy()
    v *= np.where(np.einsum("ij,ij->j", previous, v) < 0.0, -1.0, 1.0)
    if np.linalg.det(v) < 0.0:  # only if an axis is orthogonal to its predecessor
        v[:, 2] = -v[:, 2]
    return v, moments[list(best)]


def inertia_trajectory(
    mjcf: Any, qpos_traj: ArrayLike, fit: HumanoidFit | None = None
) -> InertiaTrajectory:
    """The proof-mass positions ``s(t)`` and PMA attitudes ``R_PL(t)`` that reproduce the
    robot's CCRB principal moments along a posture trajectory, with the parameters of
    ``fit`` (default: :func:`fit` of the trajectory's first posture).

    The leg stays upright (``R_L = E2``); ``R_PL(t) = E2ᵀ V(t)`` with ``V(t)`` the
    principal axes in {I}, each track following its own axis continuously; then ``s(t)``
    solves ``λ_i = j0 + Σ_{k≠i} 2 m_p s_k²``. Samples that need an ``s_i`` outside
    ``[s_min, s_max]`` (or no real one) are flagged in ``in_range``.

    :param qpos_traj: postures, ``T × model.nq``.
    """
    model = _load(mjcf)
    q = np.asarray(qpos_traj, dtype=np.float64)
    if q.ndim != 2 or q.shape[1] != model.nq or q.shape[0] == 0:
        raise ValueError(f"qpos_traj: expected shape (T, {model.nq}) with T ≥ 1, got {q.shape}")
    if fit is None:
        fit = _fit(model, q[0])
    p = fit.params
    j0, m_p = fit.base_inertia, p["m_p"]
    e2 = np.asarray(fit.state.r_l, dtype=np.float64)
    data = mujoco.MjData(model)
    n = q.shape[0]
    out_s, out_r = np.empty((n, 3)), np.empty((n, 3, 3))
    rho, moments, rmp = np.empty(n), np.empty((n, 3)), np.empty((n, 3))
    ok = np.empty(n, dtype=bool)
    axes_prev = e2 @ np.asarray(fit.state.r_pl, dtype=np.float64)  # R_P at the fit
    for t in range(n):
        data.qpos[:] = _posture(model, q[t], f"qpos_traj[{t}]")
        mujoco.mj_forward(model, data)
        robot = _robot_inertia(model, data)
        lam, axes = np.linalg.eigh(WORLD_TO_RMP @ robot.inertia @ WORLD_TO_RMP.T)
        axes, lam = _follow(axes, lam, axes_prev)
        axes_prev = axes
        s = _track_positions(lam, j0, m_p)
        ok[t] = bool(np.all(np.isfinite(s)) and np.all(s >= p["s_min"]) and np.all(s <= p["s_max"]))
        s_on = np.clip(np.nan_to_num(s, nan=p["s_min"]), p["s_min"], p["s_max"])
        r_pl = e2.T @ axes
        x = physics.State(
            rho=float(np.clip(robot.com_height, p["rho_min"], p["rho_max"])),
            r_l=e2,
            r_pl=r_pl,
            s=s_on,
        )
        i_c = physics.centroidal_inertia(x, params=p)
        rmp[t] = np.einsum("ji,jk,ki->i", axes, i_c, axes)  # the tracks' moments
        out_s[t], out_r[t], rho[t], moments[t] = s, r_pl, robot.com_height, lam
    return InertiaTrajectory(out_s, out_r, rho, moments, rmp, ok, fit)


def arms_motion(mjcf: Any, n: int = 101) -> NDArray[np.float64]:
    """A generated motion of Gymnasium's humanoid (``humanoid.xml``), ``n × nq``: from
    ``qpos0`` with the arms lowered to the sides (``shoulder1, shoulder2 = 60°, −85°``),
    raised overhead (``−85°, 0°``) and lowered again, both shoulders' hinges interpolated
    with a raised cosine (the left arm mirrors the right)."""
    if isinstance(n, bool | np.bool_) or not isinstance(n, int | np.integer):
        raise TypeError(f"n: expected an int, got {type(n).__name__} {n!r}")
    if not 2 <= int(n) <= MAX_MOTION_SAMPLES:
        raise ValueError(f"n: {n} is outside [2, {MAX_MOTION_SAMPLES}]")
    model = _load(mjcf)

    def adr(name: str) -> int:
        j = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, name)
        if j < 0:
            raise ValueError(f"mjcf: no joint {name!r} (not Gymnasium's humanoid)")
        return int(model.jnt_qposadr[j])

    u = 0.5 - 0.5 * np.cos(np.linspace(0.0, 2.0 * np.pi, int(n)))
    down, up = np.radians([60.0, -85.0]), np.radians([-85.0, 0.0])
    angles = down + np.outer(u, up - down)
    q = np.tile(model.qpos0, (int(n), 1))
    for side, sign in (("right", 1.0), ("left", -1.0)):
        q[:, adr(f"{side}_shoulder1")] = sign * angles[:, 0]
        q[:, adr(f"{side}_shoulder2")] = sign * angles[:, 1]
    return q
