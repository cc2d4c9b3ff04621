"""Bad input raises ValueError naming the field, and changes nothing: the env's whole
state (physical states, generators, step counters: the core's snapshot) is the same
before and after, and so is its next step. Random actions far outside the box never
produce NaN."""

from __future__ import annotations

import copy
import functools
import re
from collections import Counter
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
import pytest

import rmp_gym
from rmp_gym import RMPBalanceVectorEnv, Theorem1Policy, physics
from rmp_gym.sb3 import RMPVecEnv

BAD_GAINS = {"a": [1.5, 1.2, 1.8]}  # Theorem 1 needs a3 > a2 > a1 > 0
NOT_SPD = [[0.49, 0.0, 0.0], [0.0, -0.455, 0.0], [0.0, 0.0, 0.315]]


def _core(env: Any) -> Any:
    return env.unwrapped._core


def _made_env() -> Any:
    env = gym.make("RMPBalance-v0", obs_noise_std=0.01)
    env.reset(seed=3)
    env.step(np.zeros(7, dtype=np.float32))
    return env


def raises(field: str) -> Any:
    """``pytest.raises(ValueError)`` whose message contains ``field`` literally."""
    return pytest.raises(ValueError, match=re.escape(field))


def assert_rejected_without_change(
    env: Any, call: Callable[[], Any], field: str, then_step: bool = False
) -> None:
    """``call`` raises ValueError whose message names ``field``, and ``env`` is exactly
    as before: same snapshot (states, generators, counters), same states; with
    ``then_step``, its next step also equals that of a copy taken before the call."""
    snapshot = _core(env).snapshot()
    states = _core(env).states().copy()
    twin = copy.deepcopy(env) if then_step else None
    with raises(field):
        call()
    assert _core(env).snapshot() == snapshot
    np.testing.assert_array_equal(_core(env).states(), states)
    if twin is not None:
        n = _core(env).num_envs
        a = np.full((n, 7), 0.1, dtype=np.float32)
        if isinstance(env, gym.Env):
            a = a[0]
        out, ref = env.step(a), twin.step(a)
        np.testing.assert_array_equal(out[0], ref[0])
        np.testing.assert_array_equal(out[1], ref[1])


# -- actions ---------------------------------------------------------------------------


def test_action_wrong_shape() -> None:
    env = _made_env()
    assert_rejected_without_change(
        env, lambda: env.step(np.zeros(6, dtype=np.float32)), "actions", then_step=True
    )
    assert_rejected_without_change(env, lambda: env.step(np.zeros((1, 7), np.float32)), "actions")
    venv = RMPBalanceVectorEnv(4)
    venv.reset(seed=0)
    assert_rejected_without_change(venv, lambda: venv.step(np.zeros((3, 7), np.float32)), "actions")
    assert_rejected_without_change(venv, lambda: venv.step(np.zeros(28, np.float32)), "actions")
    sb3 = RMPVecEnv(4, seed=0)
    sb3.reset()
    assert_rejected_without_change(sb3, lambda: sb3.step(np.zeros((4, 6), np.float32)), "actions")


def test_action_integer_dtype() -> None:
    env = _made_env()
    assert_rejected_without_change(env, lambda: env.step(np.zeros(7, dtype=np.int64)), "actions")
    assert_rejected_without_change(env, lambda: env.step([0, 0, 0, 0, 0, 0, 0]), "actions")
    venv = RMPBalanceVectorEnv(2)
    venv.reset(seed=0)
    assert_rejected_without_change(
        venv, lambda: venv.step(np.zeros((2, 7), dtype=np.int32)), "actions"
    )


def test_action_nan() -> None:
    env = _made_env()
    a = np.zeros(7, dtype=np.float32)
    a[3] = np.nan
    assert_rejected_without_change(env, lambda: env.step(a), "actions", then_step=True)
    # One NaN anywhere in a batch: no env steps.
    venv = RMPBalanceVectorEnv(8)
    venv.reset(seed=0)
    batch = np.zeros((8, 7), dtype=np.float32)
    batch[5, 2] = np.nan
    assert_rejected_without_change(venv, lambda: venv.step(batch), "actions", then_step=True)


def test_action_inf() -> None:
    env = _made_env()
    a = np.zeros(7, dtype=np.float32)
    a[0] = -np.inf
    assert_rejected_without_change(env, lambda: env.step(a), "actions", then_step=True)
    sb3 = RMPVecEnv(2, seed=0)
    sb3.reset()
    batch = np.zeros((2, 7), dtype=np.float64)
    batch[1, 6] = np.inf
    assert_rejected_without_change(sb3, lambda: sb3.step(batch), "actions")


# -- reset states ----------------------------------------------------------------------


def test_reset_rotation_not_a_rotation() -> None:
    x = physics.paper_initial_state()
    x.r_l = 1.1 * x.r_l
    env = _made_env()
    assert_rejected_without_change(env, lambda: env.reset(options={"state": x}), "state.r_l")
    # Also with a seed: the env is not reseeded by a rejected reset.
    assert_rejected_without_change(
        env, lambda: env.reset(seed=99, options={"state": x}), "state.r_l", then_step=True
    )
    y = physics.paper_initial_state()
    y.r_pl = np.diag([1.0, 1.0, -1.0])  # orthogonal, det −1
    assert_rejected_without_change(env, lambda: env.reset(options={"state": y}), "state.r_pl")


def test_reset_leg_length_out_of_range() -> None:
    env = _made_env()
    p = env.unwrapped.config["params"]
    for rho in (p["rho_max"] + 0.01, p["rho_min"] - 0.01, float("nan")):
        x = physics.paper_initial_state()
        x.rho = rho
        assert_rejected_without_change(
            env, functools.partial(env.reset, options={"state": x}), "state.rho"
        )
    x = physics.paper_initial_state()
    x.s = np.array([0.05, p["s_max"] + 0.01, 0.05])
    assert_rejected_without_change(env, lambda: env.reset(options={"state": x}), "state.s[1]")


def test_reset_malformed_state() -> None:
    env = _made_env()
    for bad in (np.zeros(31), {"rho": 0.35, "rho_ddot": 0.0}, {"rho_dot": 0.0}):
        assert_rejected_without_change(
            env, functools.partial(env.reset, options={"state": bad}), "state", then_step=True
        )
    x = physics.paper_initial_state().to_array()
    x[12] = np.inf
    assert_rejected_without_change(env, lambda: env.reset(options={"state": x}), "state.omega_l")
    fixed = gym.make("RMPBalance-v0", model="fixed_masses")
    fixed.reset(seed=0)
    y = physics.paper_initial_state()
    y.s_dot = np.array([0.0, 0.1, 0.0])
    assert_rejected_without_change(fixed, lambda: fixed.reset(options={"state": y}), "s_dot")


def test_vector_reset_arguments() -> None:
    venv = RMPBalanceVectorEnv(4, autoreset_mode="Disabled")
    venv.reset(seed=0)
    venv.step(np.zeros((4, 7), np.float32))
    assert_rejected_without_change(venv, lambda: venv.reset(seed=[1, 2, 3]), "seed")
    assert_rejected_without_change(
        venv, lambda: venv.reset(options={"reset_mask": np.ones(5, dtype=bool)}), "reset_mask"
    )
    assert_rejected_without_change(
        venv, lambda: venv.reset(options={"reset_mask": [1, 0, 1, 0]}), "reset_mask"
    )


def test_unknown_kernel() -> None:
    venv = RMPBalanceVectorEnv(4)
    venv.reset(seed=0)
    kernel = venv.kernel

    def set_kernel(name: str) -> None:
        venv.kernel = name

    assert_rejected_without_change(venv, lambda: set_kernel("avx9000"), "kernel")
    assert venv.kernel == kernel


# -- configuration ---------------------------------------------------------------------


def test_invalid_params() -> None:
    with raises("params.m_p"):
        gym.make("RMPBalance-v0", params={"m_p": -1})
    with raises("params.m_p"):
        RMPBalanceVectorEnv(2, params={"m_p": -1})
    with raises("params.m_p"):
        RMPVecEnv(2, params={"m_p": -1})
    with raises("params.j_l0"):
        gym.make("RMPBalance-v0", params={"j_l0": NOT_SPD})
    with raises("params.j_l0"):
        rmp_gym.Params(j_l0=[[1.0, 0.2, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])  # asym.
    with raises("params.m_p"):
        physics.energy(physics.paper_initial_state(), params={"m_p": -1})
    with raises("params.j_l0"):
        physics.step(physics.paper_initial_state(), np.zeros(7), 0.01, params={"j_l0": NOT_SPD})


def test_invalid_gains() -> None:
    x = physics.paper_initial_state()
    for call in (
        lambda: gym.make("RMPBalance-v0", gains=BAD_GAINS),
        lambda: RMPBalanceVectorEnv(2, gains=BAD_GAINS),
        lambda: Theorem1Policy(gains=BAD_GAINS),
        lambda: Theorem1Policy(RMPBalanceVectorEnv(2), gains=BAD_GAINS),
        lambda: physics.theorem1(x, gains=BAD_GAINS),
        lambda: physics.lyapunov(x, gains=BAD_GAINS),
        lambda: physics.lyapunov_rate(x, gains=BAD_GAINS),
        lambda: physics.closed_loop(x, gains=BAD_GAINS, duration=0.01),
        lambda: rmp_gym.Gains(BAD_GAINS),
    ):
        with raises("gains.a"):
            call()
    with raises("gains.k"):
        physics.theorem1(x, gains={"k": -1.0})


def test_unknown_config_key() -> None:
    for kwargs, name in (
        ({"obs_noise": 0.1}, "obs_noise"),
        ({"params": {"m_leg": 1.0}}, "m_leg"),
        ({"start": {"max_tilt": 10}}, "max_tilt"),
    ):
        for make in (
            lambda kw: gym.make("RMPBalance-v0", **kw),
            lambda kw: RMPBalanceVectorEnv(2, **kw),
            lambda kw: RMPVecEnv(2, **kw),
            lambda kw: rmp_gym.EnvConfig(kw),
        ):
            with raises(name):
                make(kwargs)
    with raises("kp"):
        physics.theorem1(physics.paper_initial_state(), gains={"kp": 1.0})


def test_invalid_config_values() -> None:
    for kwargs, field in (
        ({"dt": -0.01}, "dt"),
        ({"substeps": 0}, "substeps"),
        ({"obs_noise_std": float("nan")}, "obs_noise_std"),
        ({"params": {"m_l": float("inf")}}, "params.m_l"),
        ({"action": {"tau_l": [15.0, float("nan"), 15.0]}}, "action.tau_l[1]"),
        ({"action": {"f_l": [10.0, 5.0]}}, "action.f_l"),
        ({"start": {"max_tilt_deg": 95.0}}, "start.max_tilt_deg"),
        ({"pushes": {"probability": 1.5}}, "pushes.probability"),
        ({"reward": {"tilt": 0.9}}, "reward"),
        ({"model": "bogus"}, "bogus"),
        ({"integrator": "euler"}, "euler"),
    ):
        with raises(field):
            gym.make("RMPBalance-v0", **kwargs)
    with raises("render_mode"):
        rmp_gym.RMPBalanceEnv(render_mode="human")
    with raises("render_mode"):
        RMPBalanceVectorEnv(2, render_mode="human")


# -- the expert and physics ------------------------------------------------------------


def test_expert_bad_observation() -> None:
    expert = Theorem1Policy()
    obs = np.zeros(32, dtype=np.float32)
    for bad in (
        np.zeros(31, np.float32),
        np.zeros((2, 31), np.float32),
        np.zeros((2, 2, 32), np.float32),
        np.zeros(32, np.int64),
        np.full(32, np.nan, np.float32),
    ):
        before = bad.copy()
        with raises("observation"):
            expert.predict(bad)
        np.testing.assert_array_equal(bad, before)
    assert expert(obs).shape == (7,)


def _bad_states() -> list[tuple[np.ndarray, str]]:
    p = rmp_gym.Params().to_dict()
    good = physics.paper_initial_state().to_array()
    cases = []
    x = good.copy()
    x[physics.STATE_SLICES["r_l"]] *= 1.1
    cases.append((x, "state.r_l"))
    x = good.copy()
    r_pl = physics.STATE_SLICES["r_pl"]
    x[r_pl] = -x[r_pl]  # det −1
    cases.append((x, "state.r_pl"))
    x = good.copy()
    x[0] = p["rho_max"] + 0.1
    cases.append((x, "state.rho"))
    x = good.copy()
    x[28] = p["s_min"] - 0.01
    cases.append((x, "state.s[2]"))
    x = good.copy()
    x[24] = np.nan
    cases.append((x, "state.omega_pl"))
    x = good.copy()
    x[1] = np.inf
    cases.append((x, "state.rho_dot"))
    cases.append((good[:31].copy(), "state"))
    return cases


PHYSICS_CALLS: dict[str, Callable[[np.ndarray], Any]] = {
    "step": lambda x: physics.step(x, np.zeros(7), 0.01),
    "derivative": lambda x: physics.derivative(x, 27.0, np.zeros(3), np.zeros(3)),
    "energy": physics.energy,
    "power": lambda x: physics.power(x, np.zeros(7)),
    "lyapunov": physics.lyapunov,
    "lyapunov_rate": physics.lyapunov_rate,
    "theorem1": physics.theorem1,
    "jacobian": lambda x: physics.jacobian(x, np.zeros(7)),
    "closed_loop": lambda x: physics.closed_loop(x, duration=0.01),
}


@pytest.mark.parametrize("name", PHYSICS_CALLS)
def test_physics_bad_states(name: str) -> None:
    call = PHYSICS_CALLS[name]
    for x, field in _bad_states():
        before = x.copy()
        with raises(field):
            call(x)
        np.testing.assert_array_equal(x, before)  # the caller's array is untouched


def test_physics_bad_inputs_and_steps() -> None:
    x = physics.paper_initial_state()
    for call, field in (
        (lambda: physics.step(x, np.zeros(6), 0.01), "input"),
        (lambda: physics.step(x, np.full(7, np.nan), 0.01), "input"),
        (lambda: physics.step(x, np.zeros(7), 0.0), "dt"),
        (lambda: physics.step(x, np.zeros(7), float("nan")), "dt"),
        (lambda: physics.step(x, np.zeros(7), 0.01, substeps=0), "substeps"),
        (lambda: physics.step(x, np.zeros(7), 0.01, substeps=-1), "substeps"),
        (lambda: physics.step(x, np.zeros(7), 0.01, model="bogus"), "model"),
        (lambda: physics.step(x, np.zeros(7), 0.01, integrator="euler"), "integrator"),
        (lambda: physics.derivative(x, np.inf, np.zeros(3), np.zeros(3)), "input"),
        (lambda: physics.closed_loop(x, h=0.0), "h"),
        (lambda: physics.closed_loop(x, h=1e-3, record_every=1e-4), "record_every"),
        (lambda: physics.closed_loop(x, duration=-1.0), "duration"),
        (lambda: physics.lyapunov(x, targets={"rho_e": 2.0}), "targets.rho_e"),
        (lambda: physics.energy({"rho": 0.35, "rho_ddot": 1.0}), "state"),
    ):
        with raises(field):
            call()
    np.testing.assert_array_equal(x.to_array(), physics.paper_initial_state().to_array())


# -- no NaN, whatever the actions ------------------------------------------------------


@pytest.mark.parametrize(
    "config",
    [
        {},
        # Actuators far stronger than the model can take, with a coarse step.
        {
            "action": {"f_l": [-2000.0, 2000.0], "tau_l": [2000.0] * 3, "u_s": [2000.0] * 3},
            "dt": 0.1,
            "substeps": 1,
            "max_episode_steps": 1000,
        },
    ],
    ids=["default", "violent"],
)
def test_random_actions_never_give_nan(config: dict[str, Any]) -> None:
    n, steps = 100, 1000
    venv = RMPBalanceVectorEnv(n, threads=2, **config)
    obs, _ = venv.reset(seed=0)
    rng = np.random.default_rng(0)
    reasons: Counter[str] = Counter()
    for _ in range(steps):
        actions = rng.uniform(-3.0, 3.0, (n, 7)).astype(np.float32)  # clipped by the env
        obs, reward, terminated, _, info = venv.step(actions)
        assert np.all(np.isfinite(obs))
        assert np.all(np.isfinite(reward))
        assert np.all((reward >= 0.0) & (reward <= 1.0))
        assert venv.observation_space.contains(obs)
        reasons.update(info["reason"][terminated])
    assert np.all(np.isfinite(venv.states()))
    assert sum(reasons.values()) > n  # plenty of episode ends on the way


@pytest.mark.parametrize("seed", [-1, 2**64, 1.5, True])
def test_bad_seed_is_rejected_before_anything_changes(seed) -> None:
    from rmp_gym import physics

    env = gym.make("RMPBalance-v0").unwrapped
    env.reset(seed=3)
    env.step(np.zeros(7, dtype=np.float32))
    before = env._core.snapshot()
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=seed, options={"state": physics.paper_initial_state()})
    with pytest.raises(ValueError, match="seed"):
        env.reset(seed=seed)
    assert env._core.snapshot() == before
    venv = RMPBalanceVectorEnv(num_envs=2)
    venv.reset(seed=0)
    before = venv._core.snapshot()
    with pytest.raises(ValueError, match="seed"):
        venv.reset(seed=seed if seed != 2**64 else 2**64 - 1)  # seed + 1 overflows too
    assert venv._core.snapshot() == before
