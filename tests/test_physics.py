"""``rmp_gym.physics`` at Python level: the API's shapes and types, and the model's
identities: power balance, Lyapunov decrease, the paper's scenario, linearisation."""

from __future__ import annotations

import numpy as np
import pytest

from rmp_gym import RMPBalanceVectorEnv, physics

MODELS = ("full", "fixed_masses", "two_dof_ankle")


def _moving_state(model: str = "full") -> physics.State:
    """The paper's start with every rate non-zero (ṡ = 0 for fixed masses)."""
    if model == "two_dof_ankle":
        # Its states lie on the joint's manifold (R_L of the Cardan family, Ω_L ⊥ n(β)),
        # which the paper's start does not; take one of the env's starts instead.
        venv = RMPBalanceVectorEnv(1, model=model, start={"omega_l_max": 0.5})
        venv.reset(seed=0)
        return physics.State.from_array(venv.states()[0])
    x = physics.paper_initial_state()
    x.rho_dot = 0.05
    x.omega_l = np.array([0.3, -0.2, 0.1])
    x.omega_pl = np.array([0.4, 0.1, -0.3])
    x.s_dot = np.zeros(3) if model == "fixed_masses" else np.array([0.02, -0.01, 0.03])
    return x


def test_state_round_trip_and_properties() -> None:
    x = _moving_state()
    a = x.to_array()
    assert a.shape == (32,) and a.dtype == np.float64
    y = physics.State.from_array(a)
    np.testing.assert_array_equal(y.to_array(), a)
    np.testing.assert_array_equal(x.gamma_l, x.r_l[2, :])
    np.testing.assert_allclose(x.omega_p, x.omega_pl + x.r_pl.T @ x.omega_l)
    with pytest.raises(ValueError, match="state"):
        physics.State.from_array(np.zeros(31))
    # A dict of fields and a flat array are accepted wherever a State is.
    d = {"rho": x.rho, "r_l": x.r_l, "r_pl": x.r_pl, "s": x.s}
    assert physics.energy(d) == physics.energy(physics.State(**d))


def test_state_layout_is_the_documented_one() -> None:
    """The core's layout, exported once (``STATE_SLICES``), is the one the docs give, and
    ``physics.State`` has exactly its fields, in its order."""
    assert physics.STATE_SLICES == {
        "rho": slice(0, 1),
        "rho_dot": slice(1, 2),
        "r_l": slice(2, 11),
        "omega_l": slice(11, 14),
        "r_pl": slice(14, 23),
        "omega_pl": slice(23, 26),
        "s": slice(26, 29),
        "s_dot": slice(29, 32),
    }
    assert list(physics.State.__dataclass_fields__) == list(physics.STATE_SLICES)
    x = _moving_state()
    a = x.to_array()
    np.testing.assert_array_equal(a[2:11], x.r_l.ravel())  # row-major
    np.testing.assert_array_equal(a[23:26], x.omega_pl)


def test_api_smoke() -> None:
    x = _moving_state()
    u = np.array([27.0, 0.5, -0.3, 0.1, 0.2, -0.1, 0.05])
    dx, torque = physics.derivative(x, u[0], u[1:4], u[4:7])
    assert isinstance(dx, physics.State) and torque.shape == (3,)
    np.testing.assert_array_equal(torque, 0.0)  # no constraint in the full model
    assert dx.rho == x.rho_dot
    np.testing.assert_array_equal(dx.s, x.s_dot)
    np.testing.assert_allclose(
        dx.r_l, x.r_l @ np.array([[0, -0.1, -0.2], [0.1, 0, -0.3], [0.2, 0.3, 0]]), atol=1e-15
    )
    x1 = physics.step(x, u, 0.01)
    x2 = physics.step(x, (u[0], u[1:4], u[4:7]), 0.01)
    assert isinstance(x1, physics.State)
    np.testing.assert_array_equal(x1.to_array(), x2.to_array())
    np.testing.assert_allclose(x1.r_l.T @ x1.r_l, np.eye(3), atol=1e-12)  # stays on SO(3)
    assert not np.array_equal(physics.step(x, u, 0.01, integrator="rk4").to_array(), x1.to_array())
    for value in (
        physics.energy(x),
        physics.power(x, u),
        physics.lyapunov(x),
        physics.lyapunov_rate(x),
        physics.tilt_deg(x),
    ):
        assert isinstance(value, float) and np.isfinite(value)
    f_l, tau_l, u_s = physics.theorem1(x)
    assert isinstance(f_l, float) and tau_l.shape == (3,) and u_s.shape == (3,)
    assert physics.lyapunov_rate(x) < 0.0  # eq. (39) with rates


@pytest.mark.parametrize("model", MODELS)
def test_power_balance(model: str) -> None:
    """dE/dt = power along the flow: the change of E over a step h equals the
    trapezoidal integral of the power to O(h²) (error ≈ h²/12 · max|P̈|, P̈ estimated
    from the same trajectory), and halving h divides the error by about 4."""
    x0 = _moving_state(model)
    u = np.array([20.0, 0.8, -0.5, 0.3, 0.4, -0.3, 0.2])

    def residuals(h: float, n: int) -> tuple[np.ndarray, float]:
        xs = [x0]
        for _ in range(n):
            xs.append(physics.step(xs[-1], u, h, model=model))
        e = np.array([physics.energy(x) for x in xs])
        p = np.array([physics.power(x, u, model=model) for x in xs])
        res = (e[1:] - e[:-1]) / h - 0.5 * (p[1:] + p[:-1])
        p_ddot = np.abs(np.diff(p, 2)).max() / h**2
        return res, p_ddot

    h = 2e-3
    res, p_ddot = residuals(h, 50)
    roundoff = 64 * np.finfo(float).eps * 30.0 / h  # |E| ≲ 30 J
    tol = 2.0 * h**2 / 12.0 * p_ddot + roundoff
    assert np.abs(res).max() <= tol, (np.abs(res).max(), tol)
    res_half, _ = residuals(h / 2, 100)
    ratio = np.abs(res[:10]).max() / np.abs(res_half[:20]).max()
    assert 3.0 < ratio < 5.0, ratio  # second order


def test_power_of_the_damper() -> None:
    """With no input the only power is the damper's −Ω_PLᵀ D Ω_PL (D = 0.03 I)."""
    x = _moving_state()
    assert physics.power(x, np.zeros(7)) == pytest.approx(-0.03 * x.omega_pl @ x.omega_pl)
    x.omega_pl = np.zeros(3)
    x.rho_dot, x.omega_l, x.s_dot = 0.0, np.zeros(3), np.zeros(3)
    assert physics.power(x, np.array([30.0, 1, 1, 1, 1, 1, 1])) == 0.0


@pytest.mark.parametrize("integrator", ["rkmk4", "rk4"])
def test_lyapunov_decreases_along_closed_loop(integrator: str) -> None:
    run = physics.closed_loop(
        _moving_state(), duration=10.0, h=1e-3, record_every=0.01, integrator=integrator
    )
    t, v = run["t"], run["lyapunov"]
    assert t[0] == 0.0 and t[-1] == pytest.approx(10.0)
    assert run["states"].shape == (len(t), 32) and run["inputs"].shape == (len(t), 7)
    # Non-increasing up to the integration error (V ≈ 2 J, h⁴ ≈ 1e-12).
    assert np.diff(v).max() <= 1e-9
    assert v[-1] < 0.1 * v[0]
    # The recorded V is physics.lyapunov of the recorded state, V̇ ≤ 0 along it.
    for k in range(0, len(t), 100):
        assert v[k] == pytest.approx(physics.lyapunov(run["states"][k]), rel=1e-12)
        assert physics.lyapunov_rate(run["states"][k]) <= 0.0
    # The recorded inputs are Theorem 1 of the recorded states.
    f_l, tau_l, u_s = physics.theorem1(run["states"][50])
    np.testing.assert_allclose(run["inputs"][50], np.concatenate([[f_l], tau_l, u_s]))


def test_paper_scenario() -> None:
    x0 = physics.paper_initial_state()
    assert physics.tilt_deg(x0) == pytest.approx(48.6, abs=0.05)
    np.testing.assert_allclose(x0.r_l.T @ x0.r_l, np.eye(3), atol=1e-12)  # projected on SO(3)
    run = physics.paper_scenario()
    assert len(run["t"]) == 12001 and run["t"][-1] == pytest.approx(120.0)
    np.testing.assert_array_equal(run["states"][0], x0.to_array())
    assert physics.tilt_deg(run["states"][0]) == pytest.approx(48.6, abs=0.05)
    tilt = np.array([physics.tilt_deg(x) for x in run["states"][::100]])
    assert tilt[-1] < 1e-3  # upright at the end of the 120 s
    assert np.diff(run["lyapunov"]).max() <= 1e-9
    e = run["energy"]
    assert np.all(np.isfinite(e))


def test_jacobian() -> None:
    x = physics.paper_initial_state()
    u = np.concatenate([[27.0], np.zeros(6)])
    a, b = physics.jacobian(x, u)
    assert a.shape == (20, 20) and b.shape == (20, 7)
    assert np.all(np.isfinite(a)) and np.all(np.isfinite(b))
    # δρ̇ is the rate of δρ, δṡ that of δs; f_L pushes along the leg only.
    assert a[0, 1] == pytest.approx(1.0)
    np.testing.assert_allclose(a[0, [0, *range(2, 20)]], 0.0, atol=1e-9)
    np.testing.assert_allclose(a[14:17, 17:20], np.eye(3), atol=1e-9)
    assert b[1, 0] > 0.0
    np.testing.assert_allclose(b[0, :], 0.0, atol=1e-9)
    for model in MODELS[1:]:
        a_m, b_m = physics.jacobian(_moving_state(model), u, model=model)
        assert a_m.shape == (20, 20) and b_m.shape == (20, 7)
    a_fm, b_fm = physics.jacobian(x, u, model="fixed_masses")
    np.testing.assert_allclose(b_fm[17:20, 4:7], 0.0, atol=1e-9)  # u_s moves nothing
    np.testing.assert_allclose(a_fm[17:20, :], 0.0, atol=1e-9)
