"""rmp_gym.LQRPolicy: it balances, it is stabilising, it is yaw-free, batches equal single
calls bit for bit, it refuses changed observations, and bad weights are refused."""

from __future__ import annotations

import pickle
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from stable_baselines3.common.vec_env import DummyVecEnv, VecMonitor, VecNormalize

from rmp_gym import LQRPolicy, RMPBalanceEnv, RMPBalanceVectorEnv, physics
from rmp_gym.sb3 import RMPVecEnv

ENV_ID = "RMPBalance-v0"


def _observations(n: int = 16, steps: int = 5, seed: int = 3) -> np.ndarray:
    """Observations of running episodes: tilted starts, random heading and PMA attitude."""
    env = RMPBalanceVectorEnv(num_envs=n, autoreset_mode="disabled")
    policy = LQRPolicy(env)
    obs, _ = env.reset(seed=seed)
    for _ in range(steps):
        obs, *_ = env.step(policy(obs))
    return obs


def test_balances_the_nominal_task() -> None:
    n = 50
    env = RMPBalanceVectorEnv(num_envs=n, autoreset_mode="disabled")
    policy = LQRPolicy(env)
    obs, _ = env.reset(seed=0)
    alive = np.ones(n, dtype=bool)
    success = np.zeros(n, dtype=bool)
    for _ in range(env.config["max_episode_steps"]):
        obs, _, term, trunc, info = env.step(policy(obs))
        ended = alive & (term | trunc)
        success[ended] = info["is_success"][ended]
        alive &= ~ended
        if not alive.any():
            break
    assert not alive.any()
    assert success.mean() >= 0.95, success.mean()


def test_the_gain_is_stabilising() -> None:
    policy = LQRPolicy()
    v, k = policy.basis, policy.gain
    assert v.shape == (20, 17) and k.shape == (7, 20)
    # The closed loop restricted to the controllable subspace, from the discrete model.
    closed = v.T @ (policy.a_d - policy.b_d @ k) @ v
    eig = np.abs(np.linalg.eigvals(closed))
    assert eig.max() < 1.0, eig.max()
    np.testing.assert_allclose(np.sort(eig), np.sort(np.abs(policy.closed_loop_eigenvalues)))
    # The open loop is not: Proposition 2's divergence, e^{3.4 dt} per step.
    assert np.abs(np.linalg.eigvals(v.T @ policy.a_d @ v)).max() > 1.05


def test_fixed_masses_has_its_own_subspace() -> None:
    policy = LQRPolicy({"model": "fixed_masses"})
    assert policy.basis.shape == (20, 11)
    assert np.abs(policy.closed_loop_eigenvalues).max() < 1.0


def test_two_dof_ankle_is_refused() -> None:
    with pytest.raises(ValueError, match="two-DOF"):
        LQRPolicy({"model": "two_dof_ankle"})


def test_pma_attitude_and_heading_do_not_enter() -> None:
    """The gain on Θ_PL is zero, and turning the whole leg about the vertical (a heading)
    leaves the action unchanged: gravity, the reward and the success test do not see it."""
    policy = LQRPolicy()
    k = np.abs(policy.gain)
    assert k[:, 8:11].max() < 1e-14 * k.max()  # zero to round-off (the rest: up to 670)
    obs = _observations().astype(np.float64)
    turned = obs.copy()
    c, s = np.cos(1.3), np.sin(1.3)
    rz = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])
    turned[:, 2:11] = np.einsum("ij,njk->nik", rz, obs[:, 2:11].reshape(-1, 3, 3)).reshape(-1, 9)
    turned[:, 14:23] = np.eye(3).ravel()  # and another PMA attitude
    np.testing.assert_allclose(policy(turned), policy(obs), atol=1e-6)


def test_actions_invert_the_action_map() -> None:
    """Where nothing saturates, the env applies u_e − K δx (to float32 rounding)."""
    policy = LQRPolicy()
    obs = _observations()
    actions = policy(obs)
    inside = np.all(np.abs(actions) < 0.999, axis=1)
    assert inside.sum() >= 4
    u = physics.actions_to_inputs(actions, policy.config)
    want = policy.u_e - policy.deviation(obs) @ policy.gain.T
    half = np.array([27.5, 15, 15, 15, 2, 2, 2])
    np.testing.assert_allclose(u[inside] / half, want[inside] / half, atol=1e-6)


def test_batch_equals_single_calls_bit_for_bit() -> None:
    policy = LQRPolicy()
    obs = _observations()
    batch = policy(obs)
    rows = np.stack([policy(o) for o in obs])
    assert batch.dtype == np.float32 and batch.shape == (16, 7)
    np.testing.assert_array_equal(batch, rows)
    # And a sub-batch gives the same bits as the whole.
    np.testing.assert_array_equal(policy(obs[3:7]), batch[3:7])


def test_single_vector_and_sb3_envs() -> None:
    single = gym.make(ENV_ID)
    obs, _ = single.reset(seed=1)
    policy = LQRPolicy(single)
    for _ in range(50):
        obs, _, terminated, _, _ = single.step(policy(obs))
        assert not terminated
    assert LQRPolicy(RMPBalanceEnv()).config == policy.config
    venv = RMPVecEnv(num_envs=4, seed=0)
    sb3 = LQRPolicy(venv)
    o = venv.reset()
    actions, state = sb3.predict(o, state=None, deterministic=True)
    assert actions.shape == (4, 7) and state is None
    _, _, dones, _ = venv.step(actions)
    assert not dones.any()
    assert LQRPolicy(VecNormalize(venv, norm_obs=False)).config == sb3.config


def test_determinism_and_pickling() -> None:
    obs = _observations()
    a, b = LQRPolicy(), LQRPolicy()
    np.testing.assert_array_equal(a.gain, b.gain)
    np.testing.assert_array_equal(a(obs), b(obs))
    c = pickle.loads(pickle.dumps(a))
    np.testing.assert_array_equal(c.gain, a.gain)
    np.testing.assert_array_equal(c(obs), a(obs))


@pytest.mark.parametrize(
    "make",
    [
        lambda: VecNormalize(RMPVecEnv(2, seed=0)),
        lambda: VecNormalize(VecMonitor(RMPVecEnv(2, seed=0))),
        lambda: DummyVecEnv([lambda: gym.wrappers.NormalizeObservation(gym.make(ENV_ID))]),
        lambda: gym.wrappers.NormalizeObservation(gym.make(ENV_ID)),
        lambda: gym.wrappers.TransformObservation(gym.make(ENV_ID), lambda o: 2 * o, None),
        lambda: gym.wrappers.vector.NormalizeObservation(gym.make_vec(ENV_ID, num_envs=2)),
    ],
)
def test_refuses_changed_observations(make: Any) -> None:
    with pytest.raises(ValueError, match="LQR needs raw"):
        LQRPolicy(make())


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"q": -np.ones(20)}, "q"),
        ({"q": np.ones(19)}, "q"),
        ({"q": np.full(20, np.nan)}, "q"),
        ({"q": ["a"] * 20}, "q"),
        ({"r": np.zeros(7)}, "r"),
        ({"r": -np.ones(7)}, "r"),
        ({"r": np.ones((7, 7))}, "r"),
        ({"r": np.full(7, np.inf)}, "r"),
    ],
)
def test_bad_weights_are_refused(kwargs: dict[str, Any], name: str) -> None:
    with pytest.raises(ValueError, match=f"^{name}:"):
        LQRPolicy(**kwargs)


def test_weights_that_do_not_see_the_tilt_are_refused() -> None:
    q = LQRPolicy().q.copy()
    q[2:8] = 0.0  # neither the tilt nor the leg's rates: the upright's divergence unseen
    with pytest.raises(ValueError, match="q, r"):
        LQRPolicy(q=q)


def test_gain_is_insensitive_to_the_jacobians_error(monkeypatch: pytest.MonkeyPatch) -> None:
    """Relative perturbations of 1e-10 of the Jacobian's entries (its round-off level)
    move the gain by less than 1e-8 relative: the Riccati solution is well conditioned."""
    k0 = LQRPolicy().gain
    exact = physics.jacobian
    rng = np.random.default_rng(0)
    for _ in range(5):
        ea, eb = rng.standard_normal((20, 20)), rng.standard_normal((20, 7))

        def perturbed(*args: Any, ea: Any = ea, eb: Any = eb, **kw: Any) -> Any:
            a, b = exact(*args, **kw)
            return a * (1 + 1e-10 * ea), b * (1 + 1e-10 * eb)

        monkeypatch.setattr(physics, "jacobian", perturbed)
        k = LQRPolicy().gain
        assert np.linalg.norm(k - k0) / np.linalg.norm(k0) < 1e-8


def test_benchmark_has_lqr_rows(monkeypatch: pytest.MonkeyPatch) -> None:
    """The benchmark builds LQR per condition (its action box) and it balances there."""
    from training import benchmark

    class Args:  # a user's model: no shipped methods; and no PPO loaded (slow)
        model, vecnormalize, allow_pickle = "given.zip", None, False

    monkeypatch.setattr(benchmark, "learned_policy", lambda *args, **kw: None)
    assert benchmark.make_policies(Args())["lqr"] is LQRPolicy  # type: ignore[arg-type]
    ep, _ = benchmark.run_episodes(LQRPolicy, benchmark.CONDITIONS["saturation"][1], 8, 0, False)
    assert ep.success.all() and not ep.ended.any()
