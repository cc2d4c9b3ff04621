"""The numpy peer ``reference/numpy_rmp.py`` against the Rust core: the same
derivative, the same RKMK4 steps and the same env step, to round-off.

Tolerances are derived, not tuned. The peer evaluates the same formulas in a different
floating-point association order (einsum, LAPACK's LU instead of the core's adjugate
solve), so every value may differ by a few ulps of the magnitudes it is built from. Each
block of the state (ρ, ρ̇, R_L, Ω_L, …) is compared against ``eps × its scale``, the
largest magnitude the block takes over the batch.
"""

from __future__ import annotations

import numpy as np
import pytest

from reference import numpy_rmp as nr
from rmp_gym import Params, RMPBalanceVectorEnv, physics

EPS = np.finfo(np.float64).eps
N = 64
# The flat layout's blocks: ρ, ρ̇, R_L, Ω_L, R_PL, Ω_PL, s, ṡ.
BLOCKS = [slice(0, 1), slice(1, 2), slice(2, 11), slice(11, 14)]
BLOCKS += [slice(14, 23), slice(23, 26), slice(26, 29), slice(29, 32)]


def _random_rotations(rng: np.random.Generator, n: int) -> np.ndarray:
    """Uniform rotations: QR of Gaussian matrices, signs fixed so that diag(R) > 0
    (Haar on O(3)), then one column flipped where det = −1."""
    q, r = np.linalg.qr(rng.standard_normal((n, 3, 3)))
    q = q * np.sign(np.diagonal(r, axis1=1, axis2=2))[:, None, :]
    q[:, :, 0] *= np.sign(np.linalg.det(q))[:, None]
    return q


def _random_states(rng: np.random.Generator, n: int = N, model: str = "full") -> np.ndarray:
    """Valid flat states (ρ and s within the limits) with rates of order 1, far larger
    than the env's starts, so that every velocity term of the equations matters."""
    p = Params().to_dict()
    x = np.empty((n, 32))
    x[:, 0] = rng.uniform(p["rho_min"], p["rho_max"], n)
    x[:, 1] = rng.normal(0.0, 1.0, n)
    x[:, 2:11] = _random_rotations(rng, n).reshape(n, 9)
    x[:, 11:14] = rng.normal(0.0, 2.0, (n, 3))
    x[:, 14:23] = _random_rotations(rng, n).reshape(n, 9)
    x[:, 23:26] = rng.normal(0.0, 2.0, (n, 3))
    x[:, 26:29] = rng.uniform(p["s_min"], p["s_max"], (n, 3))
    x[:, 29:32] = 0.0 if model == "fixed_masses" else rng.normal(0.0, 0.5, (n, 3))
    return x


def _random_inputs(rng: np.random.Generator, n: int = N) -> np.ndarray:
    """Inputs ``(f_L, τ_L, u_s)`` filling the default action box."""
    return np.column_stack(
        [rng.uniform(0.0, 55.0, n), rng.uniform(-15.0, 15.0, (n, 3)), rng.uniform(-2, 2, (n, 3))]
    )


def _block_errors(got: np.ndarray, ref: np.ndarray) -> np.ndarray:
    """Per block: max |got − ref| over the batch, in units of eps × the block's scale."""
    out = []
    for b in BLOCKS:
        scale = max(np.abs(ref[:, b]).max(), np.finfo(np.float64).tiny)
        out.append(np.abs(got[:, b] - ref[:, b]).max() / (EPS * scale))
    return np.array(out)


def _condition_number(params: nr.Params, flat: np.ndarray) -> float:
    """Largest 2-norm condition number of J_L(ρ) and J_P(s) over the batch: the factor
    by which the 3 × 3 solves of eqs. (10), (11) may amplify a relative perturbation."""
    x = nr.from_flat(flat)
    m = params.m
    j_l = params.j_l0 + (m * x.rho**2)[:, None, None] * np.diag([1.0, 1.0, 0.0])
    q = 2.0 * params.m_p * x.s**2
    j_p = params.j_p0 + (q @ (1.0 - np.eye(3)))[:, :, None] * np.eye(3)
    return float(max(np.linalg.cond(j_l).max(), np.linalg.cond(j_p).max()))


def _core_derivative(flat: np.ndarray, u: np.ndarray, model: str = "full") -> np.ndarray:
    return np.array(
        [
            physics.derivative(x, ui[0], ui[1:4], ui[4:7], model=model)[0].to_array()
            for x, ui in zip(flat, u, strict=True)
        ]
    )


@pytest.mark.parametrize("model", ["full", "fixed_masses"])
def test_derivative_matches_core(model: str) -> None:
    rng = np.random.default_rng(20240611)
    params = nr.default_params()
    flat, u = _random_states(rng, model=model), _random_inputs(rng)
    x = nr.from_flat(flat)
    np.testing.assert_array_equal(nr.to_flat(x), flat)  # the layout round-trips exactly
    d = nr.derivative(x, u[:, 0], u[:, 1:4], u[:, 4:7], params, model)
    got, ref = nr.derivative_to_flat(x, d), _core_derivative(flat, u, model)
    # Each component is a sum of at most ~10 rounded products (eqs. 9–12), each worth
    # ≤ 1 ulp of the block's scale in either order, and the solves of (10), (11) scale
    # that by κ(J): the bound is 2 × 10 × κ ulps (measured: about 1 ulp).
    bound = 2 * 10 * _condition_number(params, flat)
    err = _block_errors(got, ref)
    assert err.max() <= bound, f"errors {np.round(err, 2)} ulps of scale, bound {bound:.1f}"
    assert (err * EPS).max() < 1e-12  # the brief's figure, a much looser check


def test_energy_matches_core() -> None:
    rng = np.random.default_rng(7)
    flat = _random_states(rng)
    got = nr.energy(nr.from_flat(flat), nr.default_params())
    ref = np.array([physics.energy(x) for x in flat])
    # A sum of four quadratic forms and a product: a few ulps of its largest term.
    scale = np.abs(ref).max()
    assert np.abs(got - ref).max() <= 16 * EPS * scale


def test_rkmk4_100_steps_match_core() -> None:
    """100 RKMK4 steps of the env's h = 0.01 s (1 s) under held random inputs."""
    rng = np.random.default_rng(11)
    params = nr.default_params()
    flat, u = _random_states(rng), _random_inputs(rng)
    n_steps, dt = 100, 1.0
    h = dt / n_steps  # the core computes h = dt / substeps: the same double
    inputs = nr.Inputs(u[:, 0], u[:, 1:4], u[:, 4:7])

    def integrate(start: np.ndarray) -> np.ndarray:
        x = nr.from_flat(start)
        for _ in range(n_steps):
            x = nr.rkmk4_step(x, inputs, h, params)
        return nr.to_flat(x)

    got = integrate(flat)
    # One core call of 100 substeps (physics.step validates only the start state).
    ref = np.array(
        [
            physics.step(x, ui, dt, substeps=n_steps).to_array()
            for x, ui in zip(flat, u, strict=True)
        ]
    )
    # Round-off growth: each step adds a few ulps of the state (the derivative's ≈ 1 ulp
    # enters scaled by h; the retraction's products and sums add ≲ 8 ulps), and the flow
    # amplifies what is added by at most its sensitivity G over the interval (the
    # inverted leg alone grows like exp(√(m g ρ / J_L) t) ≈ e³ in 1 s). G is measured:
    # the growth of a random perturbation of relative size 1e-9, which follows the
    # dominant mode. Bound: n_steps × 8 ulps × G.
    delta = 1e-9 * rng.standard_normal(flat.shape) * np.abs(flat).max(axis=0)
    delta[:, 2:11] = delta[:, 14:23] = 0.0  # keep the rotations on SO(3)
    perturbed = integrate(flat + delta)
    growth = float(
        max(
            (np.abs(perturbed - got)[:, b].max() / np.abs(got[:, b]).max())
            / (np.abs(delta).max() / np.abs(flat).max())
            for b in BLOCKS
        )
    )
    bound = n_steps * 8 * max(growth, 1.0)
    err = _block_errors(got, ref)
    assert err.max() <= bound, f"errors {np.round(err, 1)} ulps of scale, bound {bound:.0f}"
    assert (err * EPS).max() < 1e-10
    # The peer's RKMK4 keeps the rotations on SO(3) with no re-orthonormalisation.
    r = nr.from_flat(got).r_l
    assert np.abs(np.swapaxes(r, 1, 2) @ r - np.eye(3)).max() < 1e-13


def test_actions_to_inputs_clip_in_float32() -> None:
    limits = nr.default_action_limits()
    a = np.array([[2.0, -3.0, 0.5, 1.0, -1.0, 0.1, 0.0]], dtype=np.float32)
    u = nr.actions_to_inputs(a, limits)
    assert u.f_l[0] == limits.f_l[1]  # clipped to 1: f_max
    np.testing.assert_array_equal(u.tau_l[0], [-15.0, 7.5, 15.0])
    # 0.1 is first a float32, then widened: not the double 0.1.
    assert u.u_s[0, 1] == float(np.float32(0.1)) * 2.0 != 0.2
    assert u.u_s[0, 0] == -2.0 and u.u_s[0, 2] == 0.0


def test_env_step_matches_vector_env() -> None:
    """One control step of RMPBalanceVectorEnv (2 RKMK4 substeps of 0.01 s) from its own
    reset states, actions outside the box included (they are clipped)."""
    venv = RMPBalanceVectorEnv(
        num_envs=N,
        threads=1,
        autoreset_mode="disabled",
        obs_noise_std=0.0,
        pushes={"probability": 0.0},
        randomization={"mass_frac": 0.0, "inertia_frac": 0.0},
    )
    venv.reset(seed=123)
    before = venv.states().copy()
    rng = np.random.default_rng(5)
    actions = rng.uniform(-1.2, 1.2, (N, 7)).astype(np.float32)
    venv.step(actions)
    after = venv.states()

    cfg = venv.config
    batch = nr.NumpyRMPBatch(
        params=nr.params_from_dict(cfg["params"]),
        action_limits=nr.action_limits_from_dict(cfg["action"]),
        dt=cfg["dt"],
        substeps=cfg["substeps"],
        model=cfg["model"],
    )
    np.testing.assert_array_equal(batch.reset(before), before)
    batch.step(actions)
    got = batch.states()
    # Two steps of the bound above (G ≈ 1 over 0.02 s). An action widened from the double
    # instead of the float32 would miss by ~1e-8 of the input, far above this.
    err = _block_errors(got, after)
    assert err.max() <= 2 * 8, f"errors {np.round(err, 2)} ulps of scale"
    # The functional form gives the same as the class.
    again = nr.step(nr.from_flat(before), actions, batch.params, batch.action_limits, cfg["dt"], 2)
    np.testing.assert_array_equal(nr.to_flat(again), got)
