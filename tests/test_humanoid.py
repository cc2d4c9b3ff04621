"""``rmp_gym.humanoid``: an RMP fitted to Gymnasium's MuJoCo robots.

* **The fit reproduces the robot.** The RMP's total mass, CoM height and centroidal
  inertia, evaluated by the core (``physics.com``, ``physics.centroidal_inertia``) at the
  fitted state, equal the robot's as MuJoCo computes them independently of the fit's own
  sum over bodies: ``data.crb`` of the root body (MuJoCo's composite rigid body, about
  ``subtree_com``) and the feet's lowest points. Measured: 2.6e-16 relative (humanoid's
  inertia), mass and height exact; tolerances 64 ε relative (a few dozen products of
  O(1) numbers, the eigen-solver included). A wrong axis map or mass split is O(1).
* **Infeasible targets** raise ``ValueError`` naming the binding constraint.
* **The task is solved.** ``gym.make_vec("RMPBalance-v0", **fit.env_kwargs)`` with
  ``Theorem1Policy`` on 1000 held-out seeds (first episode of each env, ``is_success``
  at its end): measured 1000/1000 for humanoid, walker2d and hopper (seeds 3e6...;
  development used 1e6 and 2e6). As in ``test_expert.py``, 0 failures in 1000 bounds
  the failure rate by ~0.3 % (rule of three); the issue's threshold is 95 %, and
  ``MIN_SUCCESS = 0.99`` still fails only on a real regression.
* **Variable inertia over a motion**: Gymnasium's humanoid raises and lowers its arms
  (shoulder angles interpolated); the RMP with the fitted parameters reproduces the
  principal moments to round-off where the tracks reach, and flags the rest.
"""

from __future__ import annotations

import importlib
import sys
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

mujoco = pytest.importorskip(
    "mujoco", reason="rmp_gym.humanoid needs the `mujoco` package (pip install mujoco)"
)

import rmp_gym  # noqa: E402
from rmp_gym import humanoid, physics  # noqa: E402

EPS = np.finfo(np.float64).eps
MODELS = ("humanoid.xml", "walker2d_v5.xml", "hopper.xml")
N_STARTS = 1000
HELD_OUT_SEED = 3_000_000
MIN_SUCCESS = 0.99


def _model(name: str) -> Any:
    return mujoco.MjModel.from_xml_path(humanoid.gymnasium_asset(name))


def _mujoco_crb(model: Any, qpos: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """MuJoCo's own composite inertia of the (single) root subtree about its CoM."""
    data = mujoco.MjData(model)
    data.qpos[:] = qpos
    mujoco.mj_forward(model, data)
    roots = [b for b in range(1, model.nbody) if model.body_parentid[b] == 0]
    assert len(roots) == 1
    c = data.crb[roots[0]]
    inertia = np.array([[c[0], c[3], c[4]], [c[3], c[1], c[5]], [c[4], c[5], c[2]]])
    assert np.abs(c[6:9]).max() <= 64 * EPS * c[9]  # about the CoM: no first moment
    return inertia, data.subtree_com[roots[0]].copy()


def _arms_motion(model: Any, n: int = 101) -> np.ndarray:
    q = humanoid.arms_motion(model, n)
    assert q.shape == (n, model.nq)
    return q


@pytest.mark.parametrize("name", MODELS)
def test_fit_reproduces_mass_com_height_and_ccrb_inertia(name: str) -> None:
    model = _model(name)
    fit = humanoid.fit(model)
    q = model.key_qpos[0] if model.nkey else model.qpos0
    crb, com = _mujoco_crb(model, q)
    mass = float(model.body_subtreemass[0])
    p = fit.params
    # mass
    assert 6 * p["m_p"] + p["m_l"] == pytest.approx(mass, rel=4 * EPS)
    assert fit.mass == pytest.approx(mass, rel=4 * EPS)
    # CoM: the RMP's is ρ above the CoP, upright
    b = physics.com(fit.state, params=p)
    assert np.allclose(b[:2], 0.0, atol=4 * EPS) and -b[2] == pytest.approx(fit.com_height)
    assert np.allclose(fit.robot.com, com, rtol=0, atol=64 * EPS)
    # inertia: the RMP's in {I} against MuJoCo's crb mapped into {I}, and the eigenvalues
    i_rmp = physics.centroidal_inertia(fit.state, params=p)
    target = humanoid.WORLD_TO_RMP @ crb @ humanoid.WORLD_TO_RMP.T
    scale = np.linalg.norm(target)
    assert np.linalg.norm(i_rmp - target) <= 64 * EPS * scale
    lam, lam_mj = np.linalg.eigvalsh(i_rmp), np.linalg.eigvalsh(crb)
    assert np.max(np.abs(lam - lam_mj)) <= max(64 * EPS, fit.residuals["moments"]) * lam_mj[-1]
    assert np.allclose(fit.principal_moments, lam_mj, rtol=64 * EPS, atol=0)
    # the reported residuals are round-off, and honest
    assert fit.residuals["mass"] <= 4 * EPS * mass
    assert fit.residuals["inertia"] <= 64 * EPS
    assert fit.residuals["inertia"] == pytest.approx(
        np.linalg.norm(i_rmp - humanoid.WORLD_TO_RMP @ fit.robot.inertia @ humanoid.WORLD_TO_RMP.T)
        / np.linalg.norm(fit.robot.inertia),
        rel=1e-6,
        abs=EPS,
    )
    # {I}'s e3 is world down, by a proper rotation
    f = humanoid.WORLD_TO_RMP
    assert np.array_equal(f @ [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]) and np.linalg.det(f) == 1.0
    # the tracks lie along the principal axes: R_P = R_L R_PL diagonalises I_c
    r_p = np.asarray(fit.state.r_l) @ np.asarray(fit.state.r_pl)
    assert np.allclose(r_p.T @ r_p, np.eye(3), atol=16 * EPS) and np.linalg.det(r_p) > 0
    off = r_p.T @ i_rmp @ r_p - np.diag(np.diag(r_p.T @ i_rmp @ r_p))
    assert np.abs(off).max() <= 64 * EPS * scale
    # the state is an equilibrium of the fitted RMP, and a valid start of its task
    m_g = (6 * p["m_p"] + p["m_l"]) * p["g"]
    dx, _ = physics.derivative(fit.state, m_g, np.zeros(3), np.zeros(3), params=p)
    assert np.abs(dx.to_array()).max() <= 64 * EPS * max(1.0, p["g"])
    env = gym.make("RMPBalance-v0", **fit.env_kwargs)
    env.reset(seed=0, options={"state": fit.state})


def test_support_point_is_the_soles_lowest_point() -> None:
    """Gymnasium's humanoid stands on two spheres: its lowest point is theirs."""
    model = _model("humanoid.xml")
    data = mujoco.MjData(model)
    data.qpos[:] = model.qpos0
    mujoco.mj_forward(model, data)
    feet = [
        mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, n) for n in ("right_foot", "left_foot")
    ]
    sole = min(data.geom_xpos[g][2] - model.geom_size[g][0] for g in feet)
    robot = humanoid.robot_inertia(model)
    assert robot.support_point[2] == pytest.approx(sole, abs=4 * EPS)
    assert np.array_equal(robot.support_point[:2], robot.com[:2])
    assert robot.com_height == pytest.approx(robot.com[2] - sole, abs=4 * EPS)
    # above the floor: qpos0 floats (the sole, not the floor, is the support plane)
    assert sole > 0.05


def test_fit_reads_paths_models_and_postures() -> None:
    path = humanoid.gymnasium_asset("humanoid.xml")
    a, b = humanoid.fit(path), humanoid.fit(mujoco.MjModel.from_xml_path(path))
    assert np.array_equal(a.principal_moments, b.principal_moments)
    model = _model("humanoid.xml")
    q = _arms_motion(model)[50]  # arms raised
    raised = humanoid.fit(model, q)
    assert np.abs(raised.principal_moments - a.principal_moments).max() > 0.1
    # the default posture is the first keyframe
    model.key_qpos[0] = q
    assert np.array_equal(humanoid.fit(model).principal_moments, raised.principal_moments)


@pytest.mark.parametrize(
    ("kwargs", "field"),
    [
        ({"s_max": 0.5}, "params.s_max"),
        ({"s_min": 0.2}, "params.s_min"),
        ({"rho_max": 0.5}, "params.rho_max"),
        ({"rho_min": 1.0}, "params.rho_min"),
        ({"pma_fraction": 1.0}, "pma_fraction"),
        ({"base_fraction": 0.0}, "base_fraction"),
        ({"base_fraction": float("nan")}, "base_fraction"),
        ({"qpos": np.zeros(3)}, "qpos"),
        ({"qpos": np.full(24, np.nan)}, "qpos"),
    ],
)
def test_infeasible_or_bad_targets_name_the_constraint(kwargs: dict, field: str) -> None:
    with pytest.raises(ValueError, match=field.replace(".", r"\.")):
        humanoid.fit(humanoid.gymnasium_asset("humanoid.xml"), **kwargs)


def test_a_robot_without_extent_along_an_axis_is_infeasible() -> None:
    line = """<mujoco><compiler inertiafromgeom="false"/><worldbody>
      <body pos="0 0 0.5"><inertial pos="0 0 0" mass="1" diaginertia="0 0 0"/>
        <geom type="sphere" size="0.01"/></body>
      <body pos="0 0 1.5"><inertial pos="0 0 0" mass="1" diaginertia="0 0 0"/>
        <geom type="sphere" size="0.01"/></body>
    </worldbody></mujoco>"""
    with pytest.raises(ValueError, match=r"inertia: .* no extent"):
        humanoid.fit(mujoco.MjModel.from_xml_string(line))
    with pytest.raises(TypeError, match="mjcf"):
        humanoid.fit(42)
    with pytest.raises(ValueError, match="mjcf"):
        humanoid.fit("/no/such/robot.xml")


@pytest.mark.parametrize("name", MODELS)
def test_theorem1_balances_the_fitted_task(name: str) -> None:
    fit = humanoid.fit(_model(name))
    venv = gym.make_vec(
        "RMPBalance-v0", num_envs=N_STARTS, autoreset_mode="Disabled", threads=2, **fit.env_kwargs
    )
    assert venv.config["max_episode_steps"] == fit.env_kwargs["max_episode_steps"]
    expert = rmp_gym.Theorem1Policy(venv)
    obs, _ = venv.reset(seed=HELD_OUT_SEED)
    ended = np.zeros(N_STARTS, dtype=bool)
    success = np.zeros(N_STARTS, dtype=bool)
    for _ in range(fit.env_kwargs["max_episode_steps"]):
        obs, _, terminated, truncated, info = venv.step(expert(obs))
        new = (terminated | truncated) & ~ended
        success[new] = info["is_success"][new]
        ended |= new
    assert ended.all()
    rate = success.mean()
    print(f"\n{name}: Theorem1Policy success {success.sum()}/{N_STARTS} = {rate:.3f}")
    assert rate >= MIN_SUCCESS


def test_env_kwargs_scale_with_the_robot() -> None:
    """Forces ∝ m g, tilt torques ∝ m g ρ, lengths ∝ ρ: the scaled limits are the
    default task's, in units of the robot."""
    fit = humanoid.fit(humanoid.gymnasium_asset("humanoid.xml"))
    c, d = fit.env_kwargs, rmp_gym.EnvConfig().to_dict()
    p = c["params"]
    m_g, rho = (6 * p["m_p"] + p["m_l"]) * p["g"], fit.com_height
    pd = d["params"]
    paper_m_g, paper_rho = (6 * pd["m_p"] + pd["m_l"]) * pd["g"], d["targets"]["rho_e"]
    assert c["action"]["f_l"] == [0.0, pytest.approx(2 * m_g)]
    assert c["action"]["tau_l"][0] / (m_g * rho) == pytest.approx(
        d["action"]["tau_l"][0] / (paper_m_g * paper_rho)
    )
    assert c["action"]["u_s"][0] / m_g == pytest.approx(d["action"]["u_s"][0] / paper_m_g)
    assert c["targets"]["rho_e"] == rho
    assert p["rho_max"] / rho == pytest.approx(pd["rho_max"] / paper_rho)
    assert c["success"]["rho_error"] / rho == pytest.approx(d["success"]["rho_error"] / paper_rho)
    assert c["start"]["max_tilt_deg"] == d["start"]["max_tilt_deg"]
    assert rmp_gym.EnvConfig(c).to_dict() == c  # complete and valid as it stands


def test_inertia_trajectory_reproduces_the_moments_over_a_motion() -> None:
    model = _model("humanoid.xml")
    q = _arms_motion(model)
    tr = humanoid.inertia_trajectory(model, q)
    p = tr.fit.params
    assert tr.in_range.all()
    # the humanoid's moments at each posture, from MuJoCo's own composite inertia
    for t in range(0, len(q), 10):
        crb, _ = _mujoco_crb(model, q[t])
        lam_mj = np.linalg.eigvalsh(crb)
        assert np.allclose(np.sort(tr.moments[t]), lam_mj, rtol=64 * EPS, atol=0)
        x = physics.State(rho=tr.rho[t], r_l=tr.fit.state.r_l, r_pl=tr.r_pl[t], s=tr.s[t])
        lam_rmp = np.linalg.eigvalsh(physics.centroidal_inertia(x, params=p))
        assert np.max(np.abs(lam_rmp - lam_mj)) <= 64 * EPS * lam_mj[-1]
    assert np.max(np.abs(tr.rmp_moments - tr.moments)) <= 64 * EPS * tr.moments.max()
    # the motion really changes the inertia, and R_PL(t) turns smoothly with the axes
    assert np.ptp(tr.moments, axis=0).max() > 1.0
    steps = np.einsum("tji,tjk->tik", tr.r_pl[:-1], tr.r_pl[1:])
    angle = np.arccos(np.clip((np.trace(steps, axis1=1, axis2=2) - 1) / 2, -1, 1))
    assert angle.max() < np.radians(2.0)
    # the first posture is the fit's
    assert np.allclose(tr.s[0], tr.fit.state.s, rtol=1e-12)


def test_inertia_trajectory_flags_what_the_tracks_cannot_reach() -> None:
    model = _model("humanoid.xml")
    q = _arms_motion(model)
    fit = humanoid.fit(model, q[0], s_max=0.95)  # too short for the raised arms
    tr = humanoid.inertia_trajectory(model, q, fit)
    assert tr.fit is fit
    assert 0 < tr.in_range.sum() < len(q)
    out = ~tr.in_range
    assert np.all(np.any(tr.s[out] > fit.params["s_max"], axis=1))
    assert np.all(tr.s[tr.in_range] <= fit.params["s_max"])
    ok = np.abs(tr.rmp_moments - tr.moments)
    assert ok[tr.in_range].max() <= 64 * EPS * tr.moments.max()
    assert ok[out].max(axis=1).min() > 0.0  # clipped to the track: the RMP falls short
    with pytest.raises(ValueError, match="qpos_traj"):
        humanoid.inertia_trajectory(model, q[:, :5], fit)


def test_missing_mujoco_gives_a_clear_import_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(sys.modules, "mujoco", None)
    monkeypatch.delitem(sys.modules, "rmp_gym.humanoid")
    with pytest.raises(ImportError, match=r"rmp-gym\[humanoid\]"):
        importlib.import_module("rmp_gym.humanoid")


def test_made_env_reports_the_time_limit_it_has() -> None:
    """``fit.make_env()`` (``gym.make`` with ``fit.make_kwargs``): the TimeLimit's
    ``max_episode_steps`` and the env's config agree, at the robot's length (not the
    task's 1000); the vector env's too. ``gym.make(**fit.env_kwargs)`` alone did not."""
    fit = humanoid.fit(humanoid.gymnasium_asset("humanoid.xml"))
    steps = fit.env_kwargs["max_episode_steps"]
    assert steps != rmp_gym.EnvConfig().max_episode_steps
    env = fit.make_env()
    assert env.spec is not None and env.spec.max_episode_steps == steps
    assert env.unwrapped.config["max_episode_steps"] == steps
    assert env.unwrapped.config == rmp_gym.EnvConfig(fit.env_kwargs).to_dict()
    venv = fit.make_env(num_envs=2)
    assert venv.unwrapped.config["max_episode_steps"] == steps
    # The TimeLimit truncates at the robot's length.
    policy = rmp_gym.Theorem1Policy(env)
    obs, _ = env.reset(seed=0)
    n, truncated = 0, False
    while not truncated:
        obs, _, terminated, truncated, _ = env.step(policy(obs))
        n += 1
        assert not terminated and n <= steps
    assert n == steps
