"""The Rust core against an independent MuJoCo model of the same mechanism
(``reference/mujoco_rmp.py``): instantaneous accelerations, a passive swing and
Theorem 1's closed loop.

What limits the agreement (measured with the scripts behind this file's numbers; every
figure is a max over the trajectory, the core's states at a 1e-4 s step being exact to
~1e-15 there):

* MuJoCo's RK4 is 4th order on this model (ball joints included): with the pair links'
  time constant held at 2e-3 s, its self-convergence error in Ω_L over the passive 2 s
  is 1.7e-11 at h = 1e-3 and 1.0e-12 at h = 5e-4, and below 6e-14 for h ≤ 2e-4. The
  core's RKMK4 at dt = 1e-3 gives 1.7e-11 likewise (1.1e-8 at 5e-3, 6.7e-10 at 2.5e-3).
* What remains at small h is the **soft** pair links (MuJoCo equality constraints): a
  pair's two masses drift apart by up to ~(1 − d) a / k ∝ tc², where tc = 2h is the
  link's time constant (the smallest MuJoCo accepts) and 1 − d = 1e-4 its leak. The
  MuJoCo-vs-core difference does not depend on h at fixed tc and scales as tc²: passive
  Ω_L difference 5.1e-10 / 1.3e-10 / 3.2e-11 at tc = 4e-4 / 2e-4 / 1e-4 (h = tc/2), the
  pair asymmetry 3.3e-10 / 8.3e-11 / 2.1e-11 m. With the links made hard (solving
  MuJoCo's own M, forces and link Jacobian exactly), MuJoCo's accelerations equal the
  core's equations to 1e-14: the equations and the model are the same mechanism.

The tolerances below are 5× the differences measured at h = 1e-4 (tc = 2e-4), and each
trajectory test also checks that halving h (tc) shrinks the difference by more than 3×
(the tc² law gives 4×), so a residual that does not converge, an equation error, fails.
"""

from __future__ import annotations

import numpy as np
import pytest

mujoco = pytest.importorskip(
    "mujoco", reason="the MuJoCo cross-check needs the `mujoco` package (pip install mujoco)"
)

from reference import mujoco_rmp as mr  # noqa: E402
from rmp_gym import Params, physics  # noqa: E402

P = Params().to_dict()
M_TOTAL = 6 * P["m_p"] + P["m_l"]
FIELDS = ("rho", "gamma_l", "omega_l", "omega_p", "s", "energy")


def _axis_angle(axis: list[float], angle: float) -> np.ndarray:
    a = np.asarray(axis, dtype=np.float64) / np.linalg.norm(axis)
    k = np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])
    return np.eye(3) + np.sin(angle) * k + (1.0 - np.cos(angle)) * k @ k


def _moving(x: physics.State) -> physics.State:
    x.rho_dot = 0.05
    x.omega_l = np.array([0.3, -0.2, 0.1])
    x.omega_pl = np.array([0.4, 0.1, -0.3])
    x.s_dot = np.array([0.02, -0.01, 0.03])
    return x


def _swing_start() -> np.ndarray:
    """30° from hanging (about [1, 0.5, 0], then 0.7 rad about e3), every rate non-zero."""
    x = physics.paper_initial_state()
    x.r_l = _axis_angle([0, 0, 1], 0.7) @ _axis_angle([1, 0.5, 0], np.radians(30.0))
    return _moving(x).to_array()


def _features(xs: np.ndarray) -> dict[str, np.ndarray]:
    r_l = xs[:, 2:11].reshape(-1, 3, 3)
    r_pl = xs[:, 14:23].reshape(-1, 3, 3)
    omega_l = xs[:, 11:14]
    return {
        "rho": xs[:, 0],
        "gamma_l": r_l[:, 2, :],  # Γ_L = R_Lᵀ e3
        "omega_l": omega_l,
        "omega_p": xs[:, 23:26] + np.einsum("kji,kj->ki", r_pl, omega_l),
        "s": xs[:, 26:29],
        "energy": np.array([physics.energy(x) for x in xs]),
    }


def _differences(a: np.ndarray, b: np.ndarray) -> dict[str, float]:
    fa, fb = _features(a), _features(b)
    return {k: float(np.max(np.abs(fa[k] - fb[k]))) for k in FIELDS}


def _law(x: np.ndarray) -> np.ndarray:
    f_l, tau_l, u_s = physics.theorem1(x)
    return np.concatenate([[f_l], tau_l, u_s])


# --- the model --------------------------------------------------------------------------


def test_model_mass_artefacts_and_conventions() -> None:
    model = mr.make_model(timestep=1e-4, energy=True)
    assert (model.nq, model.nv, model.nu, model.neq) == (15, 13, 7, 3)
    # All the mass is the paper's m, the only extra being ARTEFACT kg at the fixed ankle.
    assert abs(model.body_subtreemass[1] - M_TOTAL - mr.ARTEFACT) < 1e-12
    x = _moving(physics.paper_initial_state()).to_array()
    qpos, qvel = mr.qpos_qvel_from_state(model, x)
    np.testing.assert_allclose(mr.state_from_qpos_qvel(model, qpos, qvel), x, atol=1e-15)
    full = mr.full_state_from_state(model, x)
    np.testing.assert_allclose(mr.state_from_full_state(model, full), x, atol=1e-15)

    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:] = qpos, qvel
    mujoco.mj_forward(model, data)
    st = physics.State.from_array(x)
    leg, pma = (mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, n) for n in ("leg", "pma"))
    # Frames: body rotations are R_L and R_L R_PL.
    np.testing.assert_allclose(data.xmat[leg].reshape(3, 3), st.r_l, atol=1e-15)
    np.testing.assert_allclose(data.xmat[pma].reshape(3, 3), st.r_l @ st.r_pl, atol=1e-15)
    # Ball-joint qvel is the body-frame rate: MuJoCo's own body velocity (XBODY: the
    # body frame, not its principal-inertia frame), local coordinates,
    # is Ω_L for the leg and Ω_P = Ω_PL + R_PLᵀ Ω_L (eq. 4) for the PMA.
    vel = np.zeros(6)
    mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_XBODY, leg, vel, 1)
    np.testing.assert_allclose(vel[:3], st.omega_l, atol=1e-15)
    mujoco.mj_objectVelocity(model, data, mujoco.mjtObj.mjOBJ_XBODY, pma, vel, 1)
    np.testing.assert_allclose(vel[:3], st.omega_p, atol=1e-15)
    # The artefacts are compensated: MuJoCo's energy is the Lagrangian (8)'s, gravity +e3.
    assert abs(data.energy.sum() - physics.energy(x)) < 1e-12
    # Pure damping torque on the hip: −D Ω_PL on its three dofs.
    lay = mr.layout(model)
    np.testing.assert_allclose(
        data.qfrc_damper[lay.hip_v : lay.hip_v + 3], -0.03 * st.omega_pl, atol=1e-15
    )


@pytest.mark.parametrize("seed", range(4))
def test_accelerations_equal_the_equations(seed: int) -> None:
    """With the links hard, MuJoCo's accelerations are Proposition 1's (measured 1e-14);
    MuJoCo's soft ``qacc`` leaks 1 − d = 1e-4 of the unconstrained pair accelerations
    (measured ≤ 2.5e-4 here)."""
    rng = np.random.default_rng(seed)
    model = mr.make_model(timestep=1e-4)
    x = physics.paper_initial_state()
    x.r_l = _axis_angle(rng.normal(size=3), rng.uniform(0, np.pi)) @ x.r_l
    x.r_pl = _axis_angle(rng.normal(size=3), rng.uniform(0, 1)) @ x.r_pl
    x.rho = rng.uniform(0.2, 0.6)
    x.rho_dot = rng.normal(0, 0.3)
    x.omega_l, x.omega_pl = rng.normal(0, 1.0, 3), rng.normal(0, 1.0, 3)
    x.s, x.s_dot = rng.uniform(0.01, 0.14, 3), rng.normal(0, 0.1, 3)
    u = np.concatenate([[M_TOTAL * 9.81 + rng.normal(0, 5)], rng.normal(0, 2, 6)])
    dx, _ = physics.derivative(x, u[0], u[1:4], u[4:7])
    rho_ddot, omega_l_dot, omega_pl_dot, s_ddot = mr.hard_derivative(model, x.to_array(), u)
    assert abs(rho_ddot - dx.rho_dot) < 1e-11
    np.testing.assert_allclose(omega_l_dot, dx.omega_l, rtol=0, atol=1e-11)
    np.testing.assert_allclose(omega_pl_dot, dx.omega_pl, rtol=0, atol=1e-11)
    np.testing.assert_allclose(s_ddot, dx.s_dot, rtol=0, atol=1e-11)
    # The soft model as MuJoCo steps it.
    data = mujoco.MjData(model)
    data.qpos[:], data.qvel[:] = mr.qpos_qvel_from_state(model, x.to_array())
    data.ctrl[:] = u
    mujoco.mj_forward(model, data)
    lay = mr.layout(model)
    np.testing.assert_allclose(data.qacc[lay.ankle_v : lay.ankle_v + 3], dx.omega_l, atol=2e-3)
    np.testing.assert_allclose(data.qacc[lay.hip_v : lay.hip_v + 3], dx.omega_pl, atol=2e-3)


# --- trajectories -----------------------------------------------------------------------

# Passive swing, 2 s at h = 1e-4 (tc = 2e-4) against the core at dt = 1e-4, measured:
# ρ 6.0e-11 m, Γ_L 4.0e-11, Ω_L 1.3e-10 rad/s, Ω_P 6.0e-11 rad/s, s 6.5e-12 m,
# E 1.6e-9 J (E from −9.66 to −6.28 J, the work of f_L; |Ω_L| ≤ 1.8 rad/s, s ≤ 0.14 m;
# the tilt from hanging swings between 6° and 30°); the pair asymmetry is 8.3e-11 m.
PASSIVE_TOL = {
    "rho": 3e-10,
    "gamma_l": 2e-10,
    "omega_l": 7e-10,
    "omega_p": 3e-10,
    "s": 3e-11,
    "energy": 8e-9,
}
# Theorem 1, 3 s, hold 1e-3 s, h = 1e-4 against the core at 1e-3 in 10 substeps, measured:
# ρ 6.8e-12, Γ_L 7.1e-12, Ω_L 1.5e-9 (the links settling at the first hold, when the
# control jumps from zero; 1e-11 after 10 ms), Ω_P 1.4e-10, s 8.8e-13, E 2.0e-10, and
# the inputs each computes from its own state 4.5e-9.
CLOSED_LOOP_TOL = {
    "rho": 4e-11,
    "gamma_l": 4e-11,
    "omega_l": 8e-9,
    "omega_p": 7e-10,
    "s": 5e-12,
    "energy": 1e-9,
}


def _passive(h: float, x0: np.ndarray, u: np.ndarray, duration: float, every: float):
    model = mr.make_model(timestep=h)
    n, k = round(duration / h), round(every / h)
    states, _ = mr.rollout(model, mr.full_state_from_state(model, x0)[None], np.tile(u, (1, n, 1)))
    full = states[0, k - 1 :: k]
    lay = mr.layout(model)
    qpos = full[:, 1 : 1 + model.nq]
    asym = max(float(np.max(np.abs(qpos[:, a] - qpos[:, b]))) for a, b in lay.s_q)
    return np.vstack([x0, mr.state_from_full_state(model, full)]), asym


def test_passive_swing_agrees() -> None:
    """τ_L = u_s = 0 and a constant axial load f_L = −m g (the hanging leg's balance, so ρ
    stays within 0.28–0.41 m); D = 0.03 I damps the hip."""
    x0, every, duration = _swing_start(), 0.01, 2.0
    u = np.zeros(7)
    u[0] = -M_TOTAL * P["g"]
    path = [x0]
    for _ in range(round(duration / every)):
        path.append(physics.step(path[-1], u, every, substeps=100).to_array())
    core = np.array(path)
    fine, asym = _passive(1e-4, x0, u, duration, every)
    coarse, _ = _passive(2e-4, x0, u, duration, every)
    d_fine, d_coarse = _differences(fine, core), _differences(coarse, core)
    for k in FIELDS:
        assert d_fine[k] < PASSIVE_TOL[k], (k, d_fine[k])
        assert d_coarse[k] > 3.0 * d_fine[k], (k, d_coarse[k], d_fine[k])
    assert asym < 5e-10  # the pairs stay linked (measured 8.3e-11 m)
    # A real swing: f_L does 3.4 J of work on the leg, which both simulators agree on.
    assert np.ptp(_features(core)["energy"]) > 3.0


def test_theorem1_closed_loop_agrees() -> None:
    """From the paper's start, each simulator computes Theorem 1's input from its own state
    every 1 ms and holds it (zero-order hold) over the interval."""
    x0, hold, duration = physics.paper_initial_state().to_array(), 1e-3, 3.0
    path, core_u = [x0], []
    for _ in range(round(duration / hold)):
        core_u.append(_law(path[-1]))
        path.append(physics.step(path[-1], core_u[-1], hold, substeps=10).to_array())
    core = np.array(path)
    fine, fine_u = mr.closed_loop(mr.make_model(timestep=1e-4), x0, _law, duration, hold)
    coarse, _ = mr.closed_loop(mr.make_model(timestep=2e-4), x0, _law, duration, hold)
    d_fine, d_coarse = _differences(fine, core), _differences(coarse, core)
    for k in FIELDS:
        assert d_fine[k] < CLOSED_LOOP_TOL[k], (k, d_fine[k])
        assert d_coarse[k] > 3.0 * d_fine[k], (k, d_coarse[k], d_fine[k])
    np.testing.assert_allclose(fine_u, np.array(core_u), rtol=0, atol=3e-8)
    # Both balance: the tilt falls from 48.6° to about 3.4° in 3 s.
    assert abs(physics.tilt_deg(core[0]) - 48.6) < 0.05
    assert abs(physics.tilt_deg(fine[-1]) - physics.tilt_deg(core[-1])) < 1e-8
    assert physics.tilt_deg(fine[-1]) < 4.0
