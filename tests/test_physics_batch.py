"""``physics`` on a batch of states, an ``(N, 32)`` array: row ``i`` of every answer is
the single-state function's answer for state ``i``, bit for bit; bad rows are named.
The equilibrium classification and Proposition 2's rates, against the linearisation."""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest

import rmp_gym
from rmp_gym import RMPBalanceVectorEnv, physics

N = 12


@pytest.fixture(scope="module")
def states() -> np.ndarray:
    env = RMPBalanceVectorEnv(num_envs=N)
    env.reset(seed=4)
    rng = np.random.default_rng(4)
    for _ in range(5):
        env.step(rng.uniform(-1, 1, (N, 7)).astype(np.float32))
    x = env.states()
    assert x.shape == (N, 32)
    return x


PARAMS = {"m_l": 1.7}
GAINS = {"k": 12.0}


@pytest.mark.parametrize(
    ("name", "kwargs"),
    [
        ("energy", {"params": PARAMS}),
        ("lyapunov", {"params": PARAMS, "gains": GAINS}),
        ("lyapunov_rate", {"gains": GAINS}),
        ("tilt_deg", {}),
        ("com", {}),
        ("centroidal_inertia", {"params": PARAMS}),
        ("project_onto_joint", {"model": "two_dof_ankle"}),
    ],
)
def test_state_functions_row_by_row(states: np.ndarray, name: str, kwargs: dict) -> None:
    f = getattr(physics, name)
    if name == "project_onto_joint":
        states = np.stack(
            [physics.project_onto_joint(x, model="two_dof_ankle").to_array() for x in states]
        )
    batch = np.asarray(f(states, **kwargs))
    assert batch.shape[0] == N
    for i, x in enumerate(states):
        one = f(x, **kwargs)
        one = one.to_array() if isinstance(one, physics.State) else np.asarray(one)
        np.testing.assert_array_equal(batch[i], one, err_msg=f"{name} row {i}")


def test_theorem1_and_inputs(states: np.ndarray) -> None:
    f_l, tau_l, u_s = physics.theorem1(states, gains=GAINS)
    assert f_l.shape == (N,) and tau_l.shape == (N, 3) and u_s.shape == (N, 3)
    inputs = np.column_stack([f_l, tau_l, u_s])
    for i, x in enumerate(states):
        f1, t1, s1 = physics.theorem1(x, gains=GAINS)
        np.testing.assert_array_equal(inputs[i], np.concatenate([[f1], t1, s1]))
    # One row of inputs per state, or one input for all.
    for u in (inputs, inputs[0]):
        # A batch in, arrays out (the single-state annotations say State and float).
        stepped: Any = physics.step(states, u, 0.01, substeps=2)
        power: Any = physics.power(states, u)
        dx: Any
        dx, torque = physics.derivative(
            states,
            *(np.column_stack([u[..., 0]]) if u.ndim == 2 else u[:1], u[..., 1:4], u[..., 4:7]),
        )
        assert stepped.shape == (N, 32) and power.shape == (N,) and dx.shape == (N, 32)
        for i, x in enumerate(states):
            ui = u[i] if u.ndim == 2 else u
            np.testing.assert_array_equal(
                stepped[i], physics.step(x, ui, 0.01, substeps=2).to_array()
            )
            assert power[i] == physics.power(x, ui)
            d1, t1 = physics.derivative(x, ui[0], ui[1:4], ui[4:7])
            np.testing.assert_array_equal(dx[i], d1.to_array())
            np.testing.assert_array_equal(torque[i], t1)
    a, b = physics.jacobian(states[:2], inputs[:2])
    assert a.shape == (2, 20, 20) and b.shape == (2, 20, 7)
    np.testing.assert_array_equal(a[1], physics.jacobian(states[1], inputs[1])[0])


def test_bad_rows_are_named(states: np.ndarray) -> None:
    bad = states.copy()
    bad[3, 0] = -1.0  # ρ < 0
    for f in (physics.energy, physics.lyapunov, physics.theorem1, physics.power):
        args = (bad, np.zeros(7)) if f is physics.power else (bad,)
        with pytest.raises(ValueError, match=r"state\[3\]"):
            f(*args)
    with pytest.raises(ValueError, match=r"\(N, 32\)"):
        physics.energy(np.zeros((2, 31)))
    with pytest.raises(TypeError, match="state"):
        physics.energy(np.array([["a"] * 32]))
    with pytest.raises(ValueError, match="input"):
        physics.step(states, np.zeros((N - 1, 7)), 0.01)
    assert physics.energy(np.zeros((0, 32))).shape == (0,)


def test_equilibrium_classification() -> None:
    upright = physics.State(rho=0.35)
    hanging = physics.State(rho=0.35, r_l=np.eye(3))
    moving = physics.State(rho=0.35, omega_l=np.array([0.0, 1e-6, 0.0]))
    assert physics.classify_equilibrium(upright) == "inverted"
    assert physics.classify_equilibrium(hanging) == "hanging"
    assert physics.classify_equilibrium(moving) == "not_equilibrium"
    assert physics.classify_equilibrium(moving, tol=1e-5) == "inverted"
    assert physics.classify_equilibrium(physics.paper_initial_state()) == "not_equilibrium"
    batch = np.stack([x.to_array() for x in (upright, hanging, moving)])
    assert list(physics.classify_equilibrium(batch)) == ["inverted", "hanging", "not_equilibrium"]
    assert set(physics.EQUILIBRIA) == {"inverted", "hanging", "not_equilibrium"}
    with pytest.raises(ValueError, match="tol"):
        physics.classify_equilibrium(upright, tol=-1.0)


@pytest.mark.parametrize("rho_e", [0.35, 0.3])
def test_proposition2_rates(rho_e: float) -> None:
    """``m g ρ_e / J_L,ii(ρ_e)`` from the parameters (``J_L = J_L0 + m ρ² diag(1, 1, 0)``,
    eq. 8), and the eigenvalues ``±√(…)`` of the leg block ``(Θ_L, δΩ_L)`` of the
    linearisation at the inverted equilibrium (central differences of the dynamics)."""
    rates = physics.proposition2_rates(rho_e)
    p = rmp_gym.Params().to_dict()
    m = p["m_l"] + 6 * p["m_p"]
    j = np.diag(np.asarray(p["j_l0"], dtype=float).reshape(3, 3))[:2] + m * rho_e**2
    np.testing.assert_allclose(rates, m * p["g"] * rho_e / j, rtol=1e-14)
    x = physics.State(rho=rho_e)
    a, _ = physics.jacobian(x, (m * p["g"], np.zeros(3), np.zeros(3)))
    eig = np.linalg.eigvals(a[2:8, 2:8])
    positive = np.sort(eig.real[eig.real > 1e-3])
    np.testing.assert_allclose(positive, np.sort(np.sqrt(rates)), rtol=1e-7)
    assert physics.classify_equilibrium(x) == "inverted"
    np.testing.assert_array_equal(physics.proposition2_rates(), physics.proposition2_rates(0.35))
    with pytest.raises(ValueError, match="rho_e"):
        physics.proposition2_rates(-1.0)


def test_input_parts_take_any_shape_of_their_size_and_batches_name_the_part(
    states: np.ndarray,
) -> None:
    x = physics.State.from_array(states[0])
    f_l, tau_l, u_s = physics.theorem1(x)
    flat = physics.step(x, (f_l, tau_l, u_s), 0.01).to_array()
    column = physics.step(x, (np.array([f_l]), tau_l.reshape(3, 1), u_s.reshape(1, 3)), 0.01)
    np.testing.assert_array_equal(column.to_array(), flat)
    with pytest.raises(ValueError, match=r"^input\.tau_l: expected 3 values or shape"):
        physics.step(states, (f_l, np.zeros((2, 3)), u_s), 0.01)
    with pytest.raises(ValueError, match=r"^input: expected shape \(7,\) or"):
        physics.step(states, np.zeros((2, 7)), 0.01)
